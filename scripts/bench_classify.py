"""Benchmark: classify many closed movements against every class of the shipped library.

Movements are seeded random members of the library's open definitions (raise,
wave, point, nod, ...) and its closed exemplars, each applied from the rest
pose or one of the library's poses, and classified in batches
(``Classifier.classify_many``; ``--single`` for one at a time). Prints
movements per second and the share of time spent sampling, checking criteria
and parsing. Measure on one core: ``OPENBLAS_NUM_THREADS=1``.

    .venv/bin/python scripts/bench_classify.py            # 10,000 movements
    .venv/bin/python scripts/bench_classify.py -n 2000
    .venv/bin/python scripts/bench_classify.py --single
    OPENBLAS_NUM_THREADS=1 .venv/bin/python scripts/bench_classify.py --repeat 3   # best of three
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from motive.recognition import Classifier  # noqa: E402
from motive.recognition.classes import LIBRARY_DIR  # noqa: E402
from motive.recognition.grammar import GRAMMAR_DIR, default_grammar  # noqa: E402
from motive.notation import read_paths  # noqa: E402


def movements(n: int, seed: int = 0) -> list:
    doc = read_paths([LIBRARY_DIR])
    pool = []
    for e in doc.movements:
        mv = e.movement
        if not hasattr(mv, "tracks"):
            continue
        pool.append(mv)
    poses = [None] + [p.pose for p in doc.poses]
    out = []
    per = max(1, n // len(pool) + 1)
    for k, mv in enumerate(pool):
        members = mv.members(per, seed + k) if mv.is_open else [mv] * per
        for i, m in enumerate(members):
            out.append((m, poses[(i + k) % len(poses)]))
    return out[:n]


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("-n", type=int, default=10_000, help="movements to classify (default 10000)")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--single", action="store_true",
                    help="classify one movement at a time (Classifier.classify) instead of in batches (classify_many)")
    ap.add_argument("--repeat", type=int, default=1,
                    help="runs, each with a fresh classifier and grammar (cold parse caches); the best is reported last")
    args = ap.parse_args(argv)
    work = movements(args.n, args.seed)
    best = None
    for run in range(max(1, args.repeat)):
        clf = Classifier(LIBRARY_DIR, grammar=default_grammar(GRAMMAR_DIR))  # a fresh grammar: nothing parsed yet
        clf.classify(work[0][0], work[0][1], explain=False)  # warm the code paths
        clf.timings.reset()
        hits = 0
        t0 = time.perf_counter()
        if args.single:
            for mv, pose in work:
                r = clf.classify(mv, pose, explain=False)
                hits += bool(r.matches)
        else:
            for r in clf.classify_many([w[0] for w in work], [w[1] for w in work], explain=False):
                hits += bool(r.matches)
        wall = time.perf_counter() - t0
        tm = clf.timings
        if best is None or wall < best[0]:
            best = (wall, tm.sampling, tm.criteria, tm.parsing, hits, len(clf.classes))
        if args.repeat > 1:
            print(f"run {run + 1}: {len(work) / wall:,.0f} movements/s")
    wall, sampling, criteria, parsing, hits, n_classes = best
    other = max(0.0, wall - sampling - criteria - parsing)
    load = ", ".join(f"{x:.2f}" for x in os.getloadavg()) if hasattr(os, "getloadavg") else "n/a"
    print(f"{len(work)} movements x {n_classes} classes in {wall:.2f} s: {len(work) / wall:,.0f} movements/s "
          f"({hits} with at least one class; {'one at a time' if args.single else 'in batches'}; "
          f"{'best of ' + str(args.repeat) + '; ' if args.repeat > 1 else ''}load average {load})")
    for name, v in (("sampling", sampling), ("criteria", criteria), ("parsing", parsing), ("other", other)):
        print(f"  {name:9s} {v:7.3f} s  {100 * v / wall:5.1f}%")
    return 0


if __name__ == "__main__":
    sys.exit(main())
