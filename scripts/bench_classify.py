"""Benchmark: classify many closed movements against every class of the shipped library, and spot gestures
in a long recording.

Movements are seeded random members of the library's open definitions (raise,
wave, point, nod, ...) and its closed exemplars, each applied from the rest
pose or one of the library's poses, and classified one at a time
(``Recogniser.classify``: sampling, detectors, parse, criteria) or as a list
(``classify_many``, the same path). The baseline, run in the same process on
the same movements, is sampling them alone (``motive.sample`` at the same
rate): the ratio says what recognition costs on top of the kinematics.

``--explain`` instead times each movement three ways, taking turns in
the same process: sampling it alone (the baseline), ``classify(...,
explain=False)`` and ``classify(..., explain=True)`` with the explanation
read (``Result.to_dict()`` and every match's ``lines()``, so that the lazy
text is built); it prints the milliseconds per movement of each and the
ratios (classify / sampling, explained / not).

``--spot MINUTES`` instead builds a recording of that length at 120 Hz
(the library's exemplars one after another with rests between, sampled
and concatenated) and times ``Recogniser.find`` on it, against sampling it.

    .venv/bin/python scripts/bench_classify.py            # 2,000 movements
    .venv/bin/python scripts/bench_classify.py -n 500 --many
    .venv/bin/python scripts/bench_classify.py -n 300 --explain --cpu
    .venv/bin/python scripts/bench_classify.py --spot 10
    OPENBLAS_NUM_THREADS=1 .venv/bin/python scripts/bench_classify.py --repeat 3   # best of three
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

import numpy as np  # noqa: E402

from motive import Trajectory, default_body, sample  # noqa: E402
from motive.notation import read_paths  # noqa: E402
from motive.recognition import Recogniser  # noqa: E402
from motive.recognition.classes import LIBRARY_DIR  # noqa: E402


def movements(n: int, seed: int = 0) -> list:
    doc = read_paths([LIBRARY_DIR])
    pool = [e.movement for e in doc.movements if hasattr(e.movement, "tracks")]
    poses = [None] + [p.pose for p in doc.poses]
    out = []
    per = max(1, n // len(pool) + 1)
    for k, mv in enumerate(pool):
        members = mv.members(per, seed + k) if mv.is_open else [mv] * per
        for i, m in enumerate(members):
            out.append((m, poses[(i + k) % len(poses)]))
    return out[:n]


def recording(minutes: float, rate: float = 120.0) -> Trajectory:
    """The library's exemplars one after another with 2 s rests, ``minutes`` long, sampled at ``rate`` Hz."""
    rec = Recogniser(LIBRARY_DIR)
    body = default_body()
    parts = []
    for mv, pose, b in rec.classes.exemplars.values():
        if pose is None:
            parts.append(sample(mv, body, times=np.arange(0.0, mv.end + 2.0, 1.0 / rate)))
    times, local, glob, pos = [], [], [], []
    clock, k = 0.0, 0
    while clock < minutes * 60.0:
        p = parts[k % len(parts)]
        times.append(p.times + clock)
        local.append(p.local)
        glob.append(p.orientations)
        pos.append(p.positions)
        clock += float(p.times[-1]) + 1.0 / rate
        k += 1
    return Trajectory(np.concatenate(times), body.joints, np.concatenate(local), np.concatenate(glob),
                      np.concatenate(pos), body, parts[0].movement)


def explain_cost(work: list, body, clock, repeat: int, load: str, cpu: bool) -> int:
    """Per movement, in turns: sampling, classify without explanations, classify with them (read)."""
    rec = Recogniser(LIBRARY_DIR)
    for mv, pose in work[:5]:  # warm the code paths and the parse memo of both kinds
        rec.classify(mv, pose, explain=False)
        rec.classify(mv, pose, explain=True).to_dict()
    tot = {"sampling": 0.0, "classify": 0.0, "classify, explained": 0.0}
    for _ in range(repeat):
        for mv, pose in work:
            t0 = clock()
            rec.trajectory(mv, pose, body)
            t1 = clock()
            rec.classify(mv, pose, explain=False)
            t2 = clock()
            r = rec.classify(mv, pose, explain=True)
            r.to_dict()
            for m in r.matches:
                m.lines()
            t3 = clock()
            tot["sampling"] += t1 - t0
            tot["classify"] += t2 - t1
            tot["classify, explained"] += t3 - t2
    n = len(work) * repeat
    print(f"{len(work)} movements x {len(rec.classes)} classes, {repeat} round(s), taking turns "
          f"({'CPU' if cpu else 'wall'} time; load average {load}):")
    for k, v in tot.items():
        print(f"  {k:20s} {1000 * v / n:7.2f} ms per movement ({n / v:,.0f}/s)")
    base = tot["sampling"]
    print(f"classify costs {tot['classify'] / base:.2f}x the sampling; explained {tot['classify, explained'] / base:.2f}x; "
          f"explanations on cost {tot['classify, explained'] / tot['classify']:.2f}x explanations off")
    return 0


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("-n", type=int, default=2000, help="movements to classify (default 2000)")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--many", action="store_true", help="classify_many on the whole list instead of one at a time")
    ap.add_argument("--explain", action="store_true",
                    help="time classify with and without explanations against sampling, movement by movement")
    ap.add_argument("--spot", type=float, metavar="MINUTES", help="time find() on a recording this long (120 Hz)")
    ap.add_argument("--repeat", type=int, default=1, help="runs; the best is reported")
    ap.add_argument("--cpu", action="store_true",
                    help="time in CPU seconds of this process (time.process_time), steadier on a shared machine")
    args = ap.parse_args(argv)
    clock = time.process_time if args.cpu else time.perf_counter
    load = ", ".join(f"{x:.2f}" for x in os.getloadavg()) if hasattr(os, "getloadavg") else "n/a"
    if args.spot:
        traj = recording(args.spot)
        rec = Recogniser(LIBRARY_DIR)
        best = None
        for _ in range(max(1, args.repeat)):
            t0 = time.perf_counter()
            base = sample(traj.movement, traj.body, times=traj.times[: min(len(traj.times), 1000)])  # warm
            t1 = clock()
            spans = rec.find(traj)
            t2 = clock()
            if best is None or t2 - t1 < best[0]:
                best = (t2 - t1, len(spans))
        print(f"spotting a {args.spot:g}-minute recording ({len(traj.times):,} samples at 120 Hz, every class): "
              f"{best[0]:.2f} s{' of CPU' if args.cpu else ''}, {best[1]} occurrences (load average {load})")
        return 0
    work = movements(args.n, args.seed)
    body = default_body()
    if args.explain:
        return explain_cost(work, body, clock, max(1, args.repeat), load, args.cpu)
    best = None
    for run in range(max(1, args.repeat)):
        rec = Recogniser(LIBRARY_DIR)
        rec.classify(work[0][0], work[0][1], explain=False)  # warm the code paths
        rec.timings.reset()
        t0 = clock()
        for mv, pose in work:
            rec.trajectory(mv, pose, body)
        base = clock() - t0
        hits = 0
        t0 = clock()
        if args.many:
            for r in rec.classify_many([w[0] for w in work], [w[1] for w in work], explain=False):
                hits += bool(r.matches)
        else:
            for mv, pose in work:
                hits += bool(rec.classify(mv, pose, explain=False).matches)
        wall = clock() - t0
        tm = rec.timings
        if best is None or wall < best[0]:
            best = (wall, base, tm.sampling, tm.events, tm.parsing, tm.criteria, hits, len(rec.classes))
    wall, base, sampling, events, parsing, criteria, hits, n_classes = best
    print(f"{len(work)} movements x {n_classes} classes in {wall:.2f} s: {len(work) / wall:,.0f} movements/s "
          f"({hits} with at least one class; {'classify_many' if args.many else 'one at a time'}; {'CPU' if args.cpu else 'wall'} time; load average {load})")
    print(f"baseline, sampling the same movements alone: {len(work) / base:,.0f} movements/s; "
          f"recognition costs {wall / base:.1f}x the sampling")
    # (the stages are timed on the wall clock: with --cpu their shares are of their own sum)
    whole = (sampling + events + parsing) if args.cpu else wall
    for name, v in (("sampling", sampling), ("events", events), ("parse+decide", parsing)):
        print(f"  {name:13s} {v:7.3f} s  {100 * v / whole:5.1f}%")
    return 0


if __name__ == "__main__":
    sys.exit(main())
