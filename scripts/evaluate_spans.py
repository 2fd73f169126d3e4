#!/usr/bin/env python3
"""Spot gestures in generated recordings and report precision, recall and start/end errors.

Each recording (:func:`motive.generate.recording`, seeds ``0 ..``) is
``--minutes`` long with 10-20 gestures between rests, everyday movement and a
few hard negatives. The recogniser's ``find`` is asked for the six gesture
classes; a found span matches a true one of the same class when its start
and its end are both within ``--tolerance`` seconds (0.3) of the true
span's, each true span matched at most once (found spans taken by
probability). Precision is matched / found, recall matched / true, per class
and overall; start and end errors are over the matched spans; *near misses*
are true spans overlapped by a found span of their class that misses the
tolerance, with the signed offsets (found minus true) of the nearest. The
recogniser is called through ``scripts/_recognise.py`` only.

``--sensor kinect`` spots in each recording as a Kinect v1 would have seen it
(``evaluate_styles.sensed``: :mod:`motive.generate.sensor` and the keypoint
reader's path) and reports the clean figure next to it; ``--untrimmed`` adds
1-2 s of a calibration pose before and after (the true spans shift with it).

    PYTHONPATH=$PWD .venv/bin/python scripts/evaluate_spans.py [--recordings 20] [--minutes 2] [--workers N] [--json] [--jsonl FILE]
        [--sensor kinect [--rate 30] [--untrimmed]]
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from multiprocessing import get_context
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from _recognise import add_sensor_arguments, api, find_spans, sensor_options  # noqa: E402
from evaluate_styles import sensed  # noqa: E402

from motive.generate import GESTURES, recording  # noqa: E402

_MINUTES = 2.0
#: The simulated sensor (set by ``main`` before the workers fork), as ``evaluate_styles._SENSOR``.
_SENSOR: dict | None = None


def match(true: list[dict], found: list[dict], tolerance: float) -> list[tuple[dict, dict]]:
    """Pairs ``(true, found)``: same class, start and end within ``tolerance`` s; greedy by probability, then nearness."""
    pairs = []
    used: set[int] = set()
    for f in sorted(found, key=lambda s: -s["probability"]):
        best, err = None, None
        for i, t in enumerate(true):
            if i in used or t["label"] != f["name"]:
                continue
            ds, de = abs(f["start"] - t["start"]), abs(f["end"] - t["end"])
            if ds <= tolerance and de <= tolerance and (err is None or ds + de < err):
                best, err = i, ds + de
        if best is not None:
            used.add(best)
            pairs.append((true[best], f))
    return pairs


def run_one(seed: int) -> dict:
    t0 = time.perf_counter()
    try:
        rec = recording(seed, _MINUTES)
        true = [s.to_dict() for s in rec.spans]
        clean = duration = None
        if _SENSOR is not None:
            clean = find_spans(rec.movement, rec.initial, rec.body, names=list(GESTURES))
            kt, frames = sensed(rec.trajectory(60.0), [seed, 20, 1], _SENSOR)
            for t in true:  # the calibration pose before the recording moves its spans later
                t["start"] += frames.lead
                t["end"] += frames.lead
            duration = float(frames.times[-1])
        t1 = time.perf_counter()
        if _SENSOR is None:
            found = find_spans(rec.movement, rec.initial, rec.body, names=list(GESTURES))
        else:
            found = find_spans(kt, None, kt.body, names=list(GESTURES))
        t2 = time.perf_counter()
        return {"seed": seed, "body": rec.body.name, "true": true, "found": found, "clean_found": clean,
                "clean_true": [s.to_dict() for s in rec.spans], "seconds_build": t1 - t0, "seconds_find": t2 - t1,
                "duration": duration or rec.duration, "error": None}
    except Exception as exc:  # noqa: BLE001 - reported per recording
        return {"seed": seed, "true": [], "found": [], "seconds_build": 0.0, "seconds_find": 0.0, "duration": 0.0,
                "error": f"{type(exc).__name__}: {exc}"}


def _stats(xs: list[float]) -> dict:
    if not xs:
        return {"mean": None, "median": None, "max": None}
    s = sorted(xs)
    return {"mean": sum(s) / len(s), "median": s[len(s) // 2], "max": s[-1]}


def report(rows: list[dict], tolerance: float, wall: float, workers: int) -> dict:
    rep = _report(rows, tolerance, wall, workers)
    rep["sensor"] = _SENSOR
    rep["clean"] = None
    if _SENSOR is not None:
        ok = [r for r in rows if r.get("clean_found") is not None]
        c = _report([{**r, "true": r["clean_true"], "found": r["clean_found"]} for r in ok], tolerance, wall, workers)
        rep["clean"] = {k: c[k] for k in ("precision", "recall", "true", "found", "matched")}
    return rep


def _report(rows: list[dict], tolerance: float, wall: float, workers: int) -> dict:
    per: dict[str, dict] = {c: {"true": 0, "found": 0, "matched": 0, "start": [], "end": []} for c in GESTURES}
    near_start: list[float] = []
    near_end: list[float] = []
    for r in rows:
        for t in r["true"]:
            per[t["label"]]["true"] += 1
        found = [f for f in (r["found"] or []) if f["name"] in per]
        for f in found:
            per[f["name"]]["found"] += 1
        r["matched"] = []
        for t, f in match(r["true"], found, tolerance):
            p = per[t["label"]]
            p["matched"] += 1
            p["start"].append(abs(f["start"] - t["start"]))
            p["end"].append(abs(f["end"] - t["end"]))
            r["matched"].append({"label": t["label"], "true": [t["start"], t["end"]], "found": [f["start"], f["end"]]})
        # near misses: an unmatched true span overlapped by a found span of its class
        hit = {(t["label"], t["start"]) for t, _ in match(r["true"], found, tolerance)}
        for t in r["true"]:
            if (t["label"], t["start"]) in hit:
                continue
            over = [f for f in found if f["name"] == t["label"] and f["start"] < t["end"] and f["end"] > t["start"]]
            if over:
                f = min(over, key=lambda f: abs(f["start"] - t["start"]) + abs(f["end"] - t["end"]))
                near_start.append(f["start"] - t["start"])
                near_end.append(f["end"] - t["end"])
    tot = {k: sum(p[k] for p in per.values()) for k in ("true", "found", "matched")}
    starts = [x for p in per.values() for x in p["start"]]
    ends = [x for p in per.values() for x in p["end"]]
    find_s = sum(r["seconds_find"] for r in rows)
    return {
        "recogniser": api(), "recordings": len(rows), "tolerance_s": tolerance,
        "minutes": sum(r["duration"] for r in rows) / 60.0,
        "precision": tot["matched"] / tot["found"] if tot["found"] else None,
        "recall": tot["matched"] / tot["true"] if tot["true"] else None,
        **{k: v for k, v in tot.items()},
        "start_error_s": _stats(starts), "end_error_s": _stats(ends),
        "near_misses": {"count": len(near_start), "start_offset_s": _stats(near_start), "end_offset_s": _stats(near_end)},
        "per_class": {c: {"precision": p["matched"] / p["found"] if p["found"] else None,
                          "recall": p["matched"] / p["true"] if p["true"] else None,
                          "true": p["true"], "found": p["found"], "matched": p["matched"],
                          "start_error_s": _stats(p["start"]), "end_error_s": _stats(p["end"])} for c, p in per.items()},
        "errors": [{"seed": r["seed"], "error": r["error"]} for r in rows if r["error"]],
        "wall_seconds": wall, "workers": workers, "seconds_find": find_s,
        "recorded_seconds_per_find_second": (sum(r["duration"] for r in rows) / find_s) if find_s > 0 else None,
    }


def _f(x: float | None, fmt: str = ".3f") -> str:
    return "-" if x is None else format(x, fmt)


def print_report(rep: dict) -> None:
    print(f"{'class':<18}{'precision':>10}{'recall':>8}{'true':>6}{'found':>7}{'start err':>11}{'end err':>9}")
    for c, p in rep["per_class"].items():
        print(f"{c:<18}{_f(p['precision']):>10}{_f(p['recall']):>8}{p['true']:>6}{p['found']:>7}"
              f"{_f(p['start_error_s']['mean'], '.3f'):>11}{_f(p['end_error_s']['mean'], '.3f'):>9}")
    if rep["errors"]:
        print("errors: " + "; ".join(f"seed {e['seed']}: {e['error']}" for e in rep["errors"][:5]))
    print()
    print(f"recogniser: {rep['recogniser']}")
    if rep["sensor"] is not None:
        sn, c = rep["sensor"], rep["clean"]
        print(f"sensor: simulated Kinect v1 at {sn['rate']:g} Hz, jitter x{sn['jitter']:g}, {sn['lost']:.0%} of frames lost, "
              f"bones wobble {sn['wobble']:.0%}" + (", untrimmed (calibration pose before and after)"
              if sn["untrimmed"] else "") + f"; the same recordings clean: precision {_f(c['precision'])}, recall "
              f"{_f(c['recall'])} ({c['matched']} matched of {c['true']} true, {c['found']} found)")
    print(f"precision {_f(rep['precision'])}, recall {_f(rep['recall'])} ({rep['matched']} matched of {rep['true']} true, "
          f"{rep['found']} found; start and end within {rep['tolerance_s']} s)")
    print(f"start error mean {_f(rep['start_error_s']['mean'])} s (max {_f(rep['start_error_s']['max'])}), end error mean "
          f"{_f(rep['end_error_s']['mean'])} s (max {_f(rep['end_error_s']['max'])})")
    nm = rep["near_misses"]
    if nm["count"]:
        print(f"near misses: {nm['count']} more true spans overlap a found span of their class outside the tolerance "
              f"(found minus true: start median {_f(nm['start_offset_s']['median'], '+.2f')} s, end median "
              f"{_f(nm['end_offset_s']['median'], '+.2f')} s)")
    sp = rep["recorded_seconds_per_find_second"]
    print(f"speed: {rep['minutes']:.1f} recorded minutes in {rep['seconds_find']:.1f} s of find "
          f"({_f(sp, '.0f')} recorded s per s), wall {rep['wall_seconds']:.1f} s on {rep['workers']} worker(s)")


def main(argv: list[str] | None = None) -> int:
    global _MINUTES, _SENSOR
    ap = argparse.ArgumentParser(description="Spot gestures in generated recordings (issue 11) and report precision, recall and span errors.")
    ap.add_argument("--recordings", type=int, default=20, help="how many recordings, seeds 0.. (default 20)")
    ap.add_argument("--minutes", type=float, default=2.0, help="length of each recording (default 2)")
    ap.add_argument("--tolerance", type=float, default=0.3, help="start and end tolerance, seconds (default 0.3)")
    ap.add_argument("--workers", type=int, default=os.cpu_count() or 1, help="processes (default: all cores)")
    ap.add_argument("--json", action="store_true", help="print the report as JSON")
    ap.add_argument("--jsonl", type=Path, metavar="FILE", help="write each recording's true, found and matched spans, one JSON object per line")
    add_sensor_arguments(ap)
    a = ap.parse_args(argv)
    _SENSOR = sensor_options(a, "evaluate_spans")
    if a.workers < 1 or a.recordings < 1 or not a.minutes > 0 or not a.tolerance > 0:
        raise SystemExit("evaluate_spans: --workers and --recordings must be >= 1, --minutes and --tolerance > 0")
    _MINUTES = a.minutes
    from motive._progress import progress_bar

    t0 = time.perf_counter()
    seeds = list(range(a.recordings))
    if a.workers == 1:
        rows = [run_one(s) for s in progress_bar(seeds, desc="recordings", unit="rec", leave=True)]
    else:
        ctx = get_context("fork") if sys.platform.startswith("linux") else get_context()
        with ctx.Pool(a.workers) as pool:
            rows = list(progress_bar(pool.imap(run_one, seeds), total=len(seeds), desc="recordings", unit="rec",
                                     leave=True))
    wall = time.perf_counter() - t0
    rep = report(rows, a.tolerance, wall, a.workers)
    if a.jsonl:
        from motive._files import write_text_atomic

        write_text_atomic(a.jsonl, "".join(json.dumps({k: r.get(k) for k in ("seed", "body", "true", "found", "matched", "error")})
                                           + "\n" for r in rows))
    if a.json:
        json.dump(rep, sys.stdout, indent=2)
        print()
    else:
        print_report(rep)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
