"""Benchmark motive's BVH reader, forward kinematics and writer.

Usage::

    python scripts/bench_bvh.py [FILE.bvh] [--repeats N]

Default file: ``cmu_01_01.bvh`` from the shared data folder
(``$MOTIVE_SHARED_DATA`` or ``../shared/data`` beside the repository).
Times the best of N runs of read, forward kinematics (all frames, all joints)
and write, in frames per second, then motive's retargeting onto the default
body and fitting into simple movements (segmentation and movement values,
and separately the error report that re-samples the fit). When ``pybvh`` and ``bvhio`` are importable
(``pip install motive[bench]``) the same work is timed with them in the same
process and the ratios printed. bvhio's forward kinematics is a Python loop per
frame, so it is timed on the first ``--bvhio-fk-frames`` frames and scaled.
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


def bench_motive(path: Path, out: Path, repeats: int) -> dict[str, float]:
    b = read_bvh(path)
    return {
        "read": best(lambda: read_bvh(path), repeats),
        "fk": best(lambda: forward_kinematics(b), repeats),
        "write": best(lambda: write_bvh(b, out), repeats),
    }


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


def bench_pybvh(path: Path, out: Path, repeats: int) -> dict[str, float] | None:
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

    return {
        "read": best(read, repeats),
        "fk": best(fk, repeats),
        "write": best(lambda: pybvh.write_bvh_file(b, out), repeats),
    }


def bench_bvhio(path: Path, out: Path, repeats: int, fk_frames: int, n_frames: int) -> dict[str, float] | None:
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

    return {
        "read": best(lambda: bvhio.readAsBvh(str(path)), repeats),
        "fk": best(fk, max(1, repeats // 2)) * n_frames / max(k, 1),
        "write": best(lambda: bvhio.writeBvh(str(out), container), repeats),
    }


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("file", nargs="?", type=Path, default=shared_data() / "bvh-samples" / "cmu_01_01.bvh")
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--bvhio-fk-frames", type=int, default=200)
    ap.add_argument("--tolerance", type=float, default=5.0, help="fitting tolerance, degrees RMS (default 5)")
    args = ap.parse_args(argv)
    if not args.file.exists():
        print(f"no BVH file at {args.file} (set MOTIVE_SHARED_DATA)", file=sys.stderr)
        return 2
    b = read_bvh(args.file)
    F = b.n_frames
    print(f"{args.file.name}: {F} frames, {b.n_joints} joints, {b.n_channels} channels; best of {args.repeats}")
    results: dict[str, dict[str, float]] = {}
    with tempfile.TemporaryDirectory() as d:
        out = Path(d) / "out.bvh"
        results["motive"] = bench_motive(args.file, out, args.repeats)
        r = bench_pybvh(args.file, out, args.repeats)
        if r is not None:
            results["pybvh"] = r
        r = bench_bvhio(args.file, out, args.repeats, args.bvhio_fk_frames, F)
        if r is not None:
            results["bvhio"] = r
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
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
