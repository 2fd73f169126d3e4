"""Benchmark motive's BVH reader, forward kinematics and writer.

Usage::

    python scripts/bench_bvh.py [FILE.bvh] [--repeats N]

Default file: ``cmu_01_01.bvh`` from the shared data folder
(``$MOTIVE_SHARED_DATA`` or ``../shared/data`` beside the repository).
Times the best of N runs of read, forward kinematics (all frames, all joints)
and write, in frames per second, then motive's retargeting onto the default
body and fitting into simple movements (segmentation and movement values,
and separately the error report that re-samples the fit), and last the time
per clip of reading, retargeting and forward kinematics on the body over a
folder of clips (``--clips``, default the Bandai clips). When ``pybvh`` and
``bvhio`` are importable (``pip install motive[bench]``) the same work is
timed with them in the same process, the libraries taking turns in every
repeat, and the ratios printed. bvhio's forward kinematics is a Python loop
per frame, so it is timed on the first ``--bvhio-fk-frames`` frames and scaled.
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
import warnings
from collections.abc import Callable
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from motive.mocap.bvh import forward_kinematics, read_bvh, write_bvh  # noqa: E402
from motive.mocap.fit import fit_error, fit_tracks  # noqa: E402
from motive.mocap.retarget import retarget_bvh  # noqa: E402


def shared_data() -> Path:
    env = os.environ.get("MOTIVE_SHARED_DATA")
    return Path(env) if env else Path(__file__).resolve().parents[2] / "shared" / "data"


def best(fn: Callable[[], object], repeats: int) -> float:
    t_best = float("inf")
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        t_best = min(t_best, time.perf_counter() - t0)
    return t_best


def best_interleaved(jobs: dict[str, dict[str, Callable[[], object]]], repeats: int) -> dict[str, dict[str, float]]:
    """Best time of every job, the libraries' runs of one operation taking turns in each repeat.

    On a loaded machine a library timed in a quiet moment would otherwise win
    by luck; taking turns exposes every library to the same load.
    """
    out = {lib: {op: float("inf") for op in ops} for lib, ops in jobs.items()}
    ops = list(dict.fromkeys(op for o in jobs.values() for op in o))
    for _ in range(repeats):
        for op in ops:
            for lib, o in jobs.items():
                if op in o:
                    t0 = time.perf_counter()
                    o[op]()
                    out[lib][op] = min(out[lib][op], time.perf_counter() - t0)
    return out


def jobs_motive(path: Path, out: Path) -> dict[str, Callable[[], object]]:
    b = read_bvh(path)
    return {"read": lambda: read_bvh(path), "fk": lambda: forward_kinematics(b), "write": lambda: write_bvh(b, out)}


def bench_capture(path: Path, repeats: int, tolerance: float) -> tuple[dict[str, float], str]:
    """Retargeting and fitting times (seconds) and a one-line summary of the fit."""
    b = read_bvh(path)
    r = retarget_bvh(b)
    fit = fit_tracks(r.local, r.fitted_joints, b.frame_time, r.body, tolerance_deg=tolerance, report=False)
    times = {
        "retarget": best(lambda: retarget_bvh(b), repeats),
        "fit": best(lambda: fit_tracks(r.local, r.fitted_joints, b.frame_time, r.body, tolerance_deg=tolerance,
                                       report=False), repeats),
        "report": best(lambda: fit_error(fit.movement, r.body, r.local, r.fitted_joints, b.frame_time, fit.initial,
                                         tolerance), repeats),
    }
    rep = fit_error(fit.movement, r.body, r.local, r.fitted_joints, b.frame_time, fit.initial, tolerance)
    summary = (f"fit of {len(r.fitted_joints)} joints at {tolerance:g} deg: {rep.step_count} simple movements, "
               f"worst RMS {rep.worst_rms_deg:.2f} deg, worst frame {max(rep.max_deg):.1f} deg "
               f"(skeleton {r.skeleton})")
    return times, summary


def bench_clips(folder: Path, limit: int | None) -> str:
    """Per-clip time of what a recogniser needs from a capture: read, retarget, forward kinematics on the body.

    ``read_bvh(path, strict=False)``, ``retarget_bvh(bvh)`` and
    ``Retargeted.positions()`` (body-frame orientations and positions), no
    fitting; one pass over the folder's clips on one core.
    """
    files = sorted(folder.glob("*.bvh"))[:limit]
    if not files:
        return f"no .bvh clips in {folder}"
    from motive.mocap import bvh_parse

    stages = {"read": 0.0, "retarget": 0.0, "fk": 0.0}
    cached = 0.0
    anew = 0.0  # the same reads with the hierarchy parsed again for every clip (the baseline of its cache)
    frames = 0
    for f in files:
        f.read_bytes()  # both reads below find the file in memory: the ratio is the parsing's, not the disk's
        bvh_parse._HIERARCHIES.clear()
        t0 = time.perf_counter()
        read_bvh(f, strict=False)
        anew += time.perf_counter() - t0
        if f == files[0]:
            anew = 0.0  # (the first clip's cached read is timed against nothing: both leave it out)
        t0 = time.perf_counter()
        b = read_bvh(f, strict=False)
        t1 = time.perf_counter()
        r = retarget_bvh(b)
        t2 = time.perf_counter()
        r.positions()
        t3 = time.perf_counter()
        stages["read"] += t1 - t0
        cached += (t1 - t0) if f != files[0] else 0.0
        stages["retarget"] += t2 - t1
        stages["fk"] += t3 - t2
        frames += b.n_frames
    n = len(files)
    total = sum(stages.values())
    parts = ", ".join(f"{k} {v / n * 1e3:.2f} ms" for k, v in stages.items())
    ratio = f"; read with the hierarchy parsed anew for every clip {anew / max(1, n - 1) * 1e3:.2f} ms, the cached " \
            f"reads {cached / anew:.2f}x of that" if n > 1 and anew > 0 else ""
    return (f"{n} clips of {folder.name} ({frames / n:.0f} frames each on average): {total / n * 1e3:.2f} ms per clip "
            f"({parts}), {n / total:.0f} clips/s on one core{ratio}")


def jobs_pybvh(path: Path, out: Path) -> dict[str, Callable[[], object]] | None:
    try:
        import pybvh
    except ImportError:
        return None

    def read() -> object:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            return pybvh.read_bvh_file(path, world_up="+y")

    b = read()

    def fk() -> object:
        b._invalidate_motion_caches()  # pybvh caches FK; time the computation
        return b.joint_positions()

    return {"read": read, "fk": fk, "write": lambda: pybvh.write_bvh_file(b, out)}


def jobs_bvhio(path: Path, out: Path, fk_frames: int, n_frames: int) -> tuple[dict[str, Callable[[], object]], float] | None:
    """bvhio's jobs and the factor its fk time is scaled by (its fk is timed on the first ``fk_frames`` frames)."""
    try:
        import bvhio
    except ImportError:
        return None
    container = bvhio.readAsBvh(str(path))
    root = bvhio.readAsHierarchy(str(path))
    joints = [j for j, _, _ in root.layout()]
    k = min(fk_frames, n_frames)

    def fk() -> object:
        pos = []
        for f in range(k):
            root.loadPose(f)
            pos.append([tuple(j.PositionWorld) for j in joints])
        return pos

    return ({"read": lambda: bvhio.readAsBvh(str(path)), "fk": fk,
             "write": lambda: bvhio.writeBvh(str(out), container)}, n_frames / max(k, 1))


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("file", nargs="?", type=Path, default=shared_data() / "bvh-samples" / "cmu_01_01.bvh")
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--bvhio-fk-frames", type=int, default=200)
    ap.add_argument("--tolerance", type=float, default=5.0, help="fitting tolerance, degrees RMS (default 5)")
    ap.add_argument("--no-bvhio", action="store_true", help="leave bvhio out (it is slow)")
    ap.add_argument("--clips", type=Path, default=shared_data() / "bandai-dev",
                    help="folder of clips for the per-clip read + retarget + FK figure (default: bandai-dev)")
    ap.add_argument("--clip-limit", type=int, default=None, metavar="N", help="time only the first N clips")
    args = ap.parse_args(argv)
    if not args.file.exists():
        print(f"no BVH file at {args.file} (set MOTIVE_SHARED_DATA)", file=sys.stderr)
        return 2
    b = read_bvh(args.file)
    F = b.n_frames
    print(f"{args.file.name}: {F} frames, {b.n_joints} joints, {b.n_channels} channels; best of {args.repeats}")
    with tempfile.TemporaryDirectory() as d:
        jobs = {"motive": jobs_motive(args.file, Path(d) / "motive.bvh")}
        pj = jobs_pybvh(args.file, Path(d) / "pybvh.bvh")
        if pj is not None:
            jobs["pybvh"] = pj
        bj = jobs_bvhio(args.file, Path(d) / "bvhio.bvh", args.bvhio_fk_frames, F)
        if bj is not None and not args.no_bvhio:
            jobs["bvhio"] = bj[0]
        results = best_interleaved(jobs, args.repeats)
        if "bvhio" in results:
            results["bvhio"]["fk"] *= bj[1]  # type: ignore[index]
    for v in results.values():
        v["read+fk"] = v["read"] + v["fk"]
    cols = ["read", "fk", "read+fk", "write"]
    print(f"\n{'library':<8} " + " ".join(f"{c + ' ms':>11} {c + ' fps':>13}" for c in cols))
    for name, v in results.items():
        print(f"{name:<8} " + " ".join(f"{v[c] * 1e3:>11.2f} {F / v[c]:>13,.0f}" for c in cols))
    others = [n for n in results if n != "motive"]
    if others:
        print("\nspeed-up of motive (other time / motive time):")
        print(f"{'vs':<8} " + " ".join(f"{c:>11}" for c in cols))
        for name in others:
            print(f"{name:<8} " + " ".join(f"{results[name][c] / results['motive'][c]:>10.1f}x" for c in cols))
    else:
        print("\n(pybvh / bvhio not installed: pip install 'motive[bench]' for comparisons)")
    if "bvhio" in results:
        print(f"bvhio fk timed on {min(args.bvhio_fk_frames, F)} frames and scaled to {F}.")
    try:
        cap, summary = bench_capture(args.file, args.repeats, args.tolerance)
    except ValueError as exc:  # a skeleton no preset maps
        print(f"\nretarget/fit skipped: {exc}")
        return 0
    cap["fit+report"] = cap["fit"] + cap["report"]
    print(f"\n{'motive':<12} {'ms':>9} {'frames/s':>12}")
    for k in ("retarget", "fit", "report", "fit+report"):
        print(f"{k:<12} {cap[k] * 1e3:>9.2f} {F / cap[k]:>12,.0f}")
    print(summary)
    if args.clips.is_dir():
        print("\nper clip, read + retarget + FK on the body (no fitting):")
        print(bench_clips(args.clips, args.clip_limit))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
