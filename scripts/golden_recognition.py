#!/usr/bin/env python3
"""Record (or check) what the recogniser answers on a fixed set of inputs: a guard for speed work.

The inputs: a fixed slice of :func:`motive.generate.style_suite` (every
``--stride``-th of ``--n`` items, over all labels), every clip of
``/work/shared/data/bandai-dev`` or ``--bvh DIR`` (skipped when absent) and
``--recordings`` generated recordings spotted with ``find``. For each, the
ranked matches (name, probability, evidence, start, end), the event stream
(token, start, end, confidence) and the spans. ``--check FILE`` compares
against a recorded file: names, tokens exactly; numbers to ``--tol``
(default 1e-9, relative and absolute).

    PYTHONPATH=$PWD .venv/bin/python scripts/golden_recognition.py --write /tmp/golden.json
    PYTHONPATH=$PWD .venv/bin/python scripts/golden_recognition.py --check /tmp/golden.json
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

BVH_DIR = Path("/work/shared/data/bandai-dev")


def _result(res) -> dict:
    return {"matches": [[m.name, m.probability, m.evidence, m.start, m.end] for m in res.matches],
            "events": [[e.token, e.start, e.end, e.confidence, e.amount] for e in res.events]}


def record(n: int, stride: int, bvh: Path | None, recordings: int, many: bool) -> dict:
    from motive.generate import recording, style_suite
    from motive.recognition import default_recogniser

    rec = default_recogniser()
    out: dict = {"suite": [], "bvh": {}, "recordings": []}
    items = [g for k, g in enumerate(style_suite(n)) if k % stride == 0]
    if many:
        # the batched path on movements of one body at a time
        by_body: dict[str, list[int]] = {}
        for k, g in enumerate(items):
            by_body.setdefault(g.body.name, []).append(k)
        res: list = [None] * len(items)
        for name, ks in by_body.items():
            got = rec.classify_many([items[k].movement for k in ks], [items[k].initial for k in ks], items[ks[0]].body)
            for k, r in zip(ks, got):
                res[k] = r
        out["suite"] = [[g.label, _result(r)] for g, r in zip(items, res)]
    else:
        out["suite"] = [[g.label, _result(rec.classify(g.movement, g.initial, g.body, explain=False))] for g in items]
    if bvh is not None and bvh.is_dir():
        from motive.mocap import load_trajectory

        paths = sorted(bvh.glob("*.bvh"))
        if many:
            for k in range(0, len(paths), 16):
                chunk = paths[k:k + 16]
                for p, r in zip(chunk, rec.classify_many([load_trajectory(str(p)) for p in chunk])):
                    out["bvh"][p.name] = _result(r)
        else:
            for p in paths:
                out["bvh"][p.name] = _result(rec.classify(load_trajectory(str(p)), explain=False))
    for seed in range(recordings):
        r = recording(seed)
        spans = rec.find(r.movement, initial=r.initial, body=r.body)
        out["recordings"].append([[s.name, s.start, s.end, s.probability] for s in spans])
    return out


def _diff(a, b, tol: float, where: str, out: list[str]) -> None:
    if len(out) > 40:
        return
    if isinstance(a, (list, tuple)) and isinstance(b, (list, tuple)):
        if len(a) != len(b):
            out.append(f"{where}: length {len(a)} != {len(b)}")
            return
        for k, (x, y) in enumerate(zip(a, b)):
            _diff(x, y, tol, f"{where}[{k}]", out)
    elif isinstance(a, dict) and isinstance(b, dict):
        if set(a) != set(b):
            out.append(f"{where}: keys differ: {sorted(set(a) ^ set(b))[:5]}")
            return
        for k in a:
            _diff(a[k], b[k], tol, f"{where}.{k}", out)
    elif isinstance(a, float) or isinstance(b, float):
        if a is None or b is None or not math.isclose(float(a), float(b), rel_tol=tol, abs_tol=tol):
            out.append(f"{where}: {a!r} != {b!r}")
    elif a != b:
        out.append(f"{where}: {a!r} != {b!r}")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    g = ap.add_mutually_exclusive_group(required=True)
    g.add_argument("--write", type=Path)
    g.add_argument("--check", type=Path)
    ap.add_argument("-n", type=int, default=1050, help="suite size the slice is taken from")
    ap.add_argument("--stride", type=int, default=7, help="every stride-th suite item (default 7: 150 of 1050)")
    ap.add_argument("--bvh", type=Path, default=BVH_DIR)
    ap.add_argument("--no-bvh", action="store_true")
    ap.add_argument("--recordings", type=int, default=2)
    ap.add_argument("--many", action="store_true", help="classify the suite slice and the clips with classify_many")
    ap.add_argument("--tol", type=float, default=1e-9)
    args = ap.parse_args(argv)
    t0 = time.perf_counter()
    got = record(args.n, args.stride, None if args.no_bvh else args.bvh, args.recordings, args.many)
    wall = time.perf_counter() - t0
    if args.write:
        args.write.write_text(json.dumps(got))
        print(f"wrote {args.write}: {len(got['suite'])} suite items, {len(got['bvh'])} clips, "
              f"{len(got['recordings'])} recordings ({wall:.1f} s)")
        return 0
    want = json.loads(args.check.read_text())
    if args.no_bvh:
        want["bvh"] = {}
    want["recordings"] = want["recordings"][:args.recordings]
    problems: list[str] = []
    _diff(json.loads(json.dumps(got)), want, args.tol, "golden", problems)
    if problems:
        print("\n".join(problems[:40]))
        print(f"DIFFERENT from {args.check} ({len(problems)} differences shown at most 40)")
        return 1
    print(f"identical to {args.check}: {len(got['suite'])} suite items, {len(got['bvh'])} clips, "
          f"{len(got['recordings'])} recordings ({wall:.1f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
