#!/usr/bin/env python3
"""Classify the generated style suite and report a confusion matrix, precision, recall, accuracy and speed.

The suite (:func:`motive.generate.style_suite`) has every gesture class and
every hard negative of issue 11, varied in amplitude, height, speed, the
joint that waves, jitter and fidgets, on three body proportions; its labels
are the ground truth. A movement's prediction is the top-ranked class
among the suite's labels, else ``none``; a ``rest`` movement is right when
it is predicted ``rest`` or ``none``. Besides the exact accuracy the report
gives the *gesture accuracy*: every label outside the six gestures is folded
into ``other`` (is a gesture told apart from everything else, and which).
The recogniser is called through ``scripts/_recognise.py`` only.

``--sensor kinect`` classifies each movement as a Kinect v1 would have seen
it (:func:`motive.generate.sensor.kinect_like`: per-joint jitter, ``--rate``
Hz, lost frames, wobbling bones), taken through the keypoint reader's path
(:func:`motive.generate.sensor.sensor_trajectory`), and reports the clean
figure next to it; ``--untrimmed`` adds 1-2 s of a calibration pose (T, A or
idle standing, drawn per movement) before and after.

    PYTHONPATH=$PWD .venv/bin/python scripts/evaluate_styles.py [-n 1050] [--seed 0] [--workers N] [--json] [--jsonl FILE]
        [--sensor kinect [--rate 30] [--untrimmed]]
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from collections import Counter
from multiprocessing import get_context
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from _recognise import add_sensor_arguments, api, classify_names, first_is, predicted, sensor_options  # noqa: E402

from motive.generate import GESTURES, LABELS, build_spec, suite_specs  # noqa: E402

COLUMNS = LABELS + ("none",)

#: The simulated sensor (set by ``main`` before the workers fork): ``None`` clean, else
#: ``{"rate": Hz, "untrimmed": bool, "seed": suite seed}``.
_SENSOR: dict | None = None


def sensed(traj, seed: list[int], sensor: dict):
    """``traj`` as the simulated Kinect gives it (settings as :data:`_SENSOR`), read back through the keypoint
    path, seeded by ``seed``: ``(KeypointTrajectory, SensorFrames)``."""
    import numpy as np

    from motive.generate.sensor import CALIBRATION_POSES, KINECT_V1_SIGMA, kinect_like, sensor_trajectory

    rng = np.random.default_rng(seed)
    pad = {}
    if sensor["untrimmed"]:
        pad = {"lead": float(rng.uniform(1.0, 2.0)), "trail": float(rng.uniform(1.0, 2.0)),
               "pose": str(rng.choice(CALIBRATION_POSES))}
    sigma = {j: s * sensor["jitter"] for j, s in KINECT_V1_SIGMA.items()}
    frames = kinect_like(traj, rng, rate=sensor["rate"], sigma=sigma, lost_share=sensor["lost"],
                         bone_wobble=sensor["wobble"], **pad)
    return sensor_trajectory(frames, traj.body), frames


def run_one(spec) -> dict:
    """Build and classify one suite item; never raises (an error is a result)."""
    t0 = time.perf_counter()
    try:
        g = build_spec(spec)
        clean = None
        if _SENSOR is not None:
            clean = predicted(classify_names(g.movement, g.initial, g.body), LABELS)
            kt, _ = sensed(g.trajectory(60.0), [_SENSOR["seed"], 20, spec.index], _SENSOR)
        t1 = time.perf_counter()
        ranked = classify_names(g.movement, g.initial, g.body) if _SENSOR is None else classify_names(kt, None, kt.body)
        t2 = time.perf_counter()
        pred = predicted(ranked, LABELS)
        err = None
    except Exception as exc:  # noqa: BLE001 - reported per item
        t1 = t2 = time.perf_counter()
        ranked, pred, err, g, clean = [], "none", f"{type(exc).__name__}: {exc}", None, None
    label = spec.label
    ok = pred == label or (label == "rest" and pred == "none")
    clean_ok = None if clean is None else (clean == label or (label == "rest" and clean == "none"))
    fold = (lambda x: x if x in GESTURES else "other")
    return {"index": spec.index, "label": label, "predicted": pred, "correct": ok,
            "gesture_correct": fold(label) == fold(pred if pred != "none" else "rest"),
            "first_correct": err is None and first_is(ranked, label),
            "ranked": ranked[:6], "params": (g.params if g is not None else spec.to_dict()), "error": err,
            "clean_predicted": clean, "clean_correct": clean_ok,
            "seconds_build": t1 - t0, "seconds_classify": t2 - t1}


def _share(flags: list[bool]) -> float | None:
    return sum(flags) / len(flags) if flags else None


def report(rows: list[dict], wall: float, workers: int) -> dict:
    m = {t: Counter() for t in LABELS}
    for r in rows:
        m[r["label"]][r["predicted"]] += 1
    per = {}
    for c in LABELS:
        tp = m[c][c] + (m[c]["none"] if c == "rest" else 0)
        pred = sum(m[t][c] for t in LABELS) + (sum(m[t]["none"] for t in LABELS) if c == "rest" else 0)
        act = sum(m[c].values())
        per[c] = {"precision": tp / pred if pred else None, "recall": tp / act if act else None, "support": act}
    by: dict[str, list[bool]] = {}
    for r in rows:
        p = r["params"]
        for key in ("body", "height", "joint"):
            if key in p:
                by.setdefault(f"{key}={p[key]}", []).append(r["correct"])
        sp = p.get("speed")
        if sp is not None:
            by.setdefault("speed " + ("<0.6" if sp < 0.6 else ">1.8" if sp > 1.8 else "0.6-1.8"), []).append(r["correct"])
    cls = sum(r["seconds_classify"] for r in rows)
    return {
        "recogniser": api(), "movements": len(rows),
        "accuracy": sum(r["correct"] for r in rows) / len(rows),
        "sensor": _SENSOR,
        "clean_accuracy": _share([r["clean_correct"] for r in rows if r.get("clean_correct") is not None]),
        "gesture_accuracy": sum(r["gesture_correct"] for r in rows) / len(rows),
        "first_ranked_accuracy": sum(r["first_correct"] for r in rows) / len(rows),
        "first_ranked_misses": dict(Counter(f"{r['label']} -> {(r['ranked'] or ['none'])[0].split(' ')[0]}"
                                            for r in rows if r["correct"] and not r["first_correct"]).most_common()),
        "gesture_recall": _share([r["correct"] for r in rows if r["label"] in GESTURES]),
        "negatives_rejected": _share([r["predicted"] not in GESTURES for r in rows if r["label"] not in GESTURES]),
        "confusion": {t: dict(m[t]) for t in LABELS}, "per_class": per,
        "accuracy_by": {k: sum(v) / len(v) for k, v in sorted(by.items())},
        "errors": [{"index": r["index"], "label": r["label"], "error": r["error"]} for r in rows if r["error"]],
        "wall_seconds": wall, "workers": workers,
        "movements_per_second": len(rows) / wall if wall > 0 else None,
        "classify_movements_per_second": len(rows) / cls if cls > 0 else None,
        "seconds_build": sum(r["seconds_build"] for r in rows), "seconds_classify": cls,
    }


#: Column codes of the confusion matrix (the rows carry the full names).
ABBREVIATIONS = {"raise_right_hand": "rR", "raise_left_hand": "rL", "raise_both_hands": "rB", "wave_right_hand": "wR",
                 "wave_left_hand": "wL", "wave_both_hands": "wB", "guide_right_hand": "gR", "guide_left_hand": "gL",
                 "point_right": "pR", "point_left": "pL", "beckon": "bk", "clap": "cl", "walk_arm_swing": "wk",
                 "run_arm_swing": "rn", "walk_backwards": "wb", "boxing_guard": "bg", "punch": "pu", "slash": "sl",
                 "scratch_head": "sh", "drink": "dr", "rest": "re", "none": "--"}


def print_report(rep: dict) -> None:
    w = 4
    print("confusion matrix (rows: label, columns: predicted, codes as the rows' (code); -- none)")
    print(" " * 23 + "".join(f"{ABBREVIATIONS[c]:>{w}}" for c in COLUMNS))
    for t in LABELS:
        row = rep["confusion"][t]
        print(f"{t:<18} ({ABBREVIATIONS[t]})" + "".join(f"{(row.get(c, 0) or '.'):>{w}}" for c in COLUMNS))
    print()
    print(f"{'class':<18}{'precision':>10}{'recall':>8}{'items':>7}")
    for c, v in rep["per_class"].items():
        p = "-" if v["precision"] is None else f"{v['precision']:.3f}"
        r = "-" if v["recall"] is None else f"{v['recall']:.3f}"
        print(f"{c:<18}{p:>10}{r:>8}{v['support']:>7}")
    print()
    print("accuracy by variation: " + ", ".join(f"{k} {a:.2f}" for k, a in rep["accuracy_by"].items()))
    if rep["errors"]:
        print(f"errors ({len(rep['errors'])}): " + "; ".join(f"#{e['index']} {e['label']}: {e['error']}" for e in rep["errors"][:5]))
    print()
    print(f"recogniser: {rep['recogniser']}")
    if rep["sensor"] is not None:
        sn = rep["sensor"]
        ca = rep["clean_accuracy"]
        print(f"sensor: simulated Kinect v1 at {sn['rate']:g} Hz, jitter x{sn['jitter']:g}, {sn['lost']:.0%} of frames lost, "
              f"bones wobble {sn['wobble']:.0%}" + (", untrimmed (calibration pose before and after)"
              if sn["untrimmed"] else "") + f"; the same movements clean: accuracy {'-' if ca is None else f'{ca:.3f}'}")
    print(f"accuracy: {rep['accuracy']:.3f} ({round(rep['accuracy'] * rep['movements'])}/{rep['movements']}); "
          f"gesture accuracy (hard negatives and rest folded into 'other'): {rep['gesture_accuracy']:.3f}")
    fm = ", ".join(f"{k} {n}" for k, n in list(rep["first_ranked_misses"].items())[:4])
    print(f"first-ranked class (of every class, as `motive classify` lists them) right: {rep['first_ranked_accuracy']:.3f}"
          + (f"; right label but another class first: {fm}" if fm else ""))
    gr, nr = rep["gesture_recall"], rep["negatives_rejected"]
    print(f"gestures recognised: {'-' if gr is None else f'{gr:.3f}'}; hard negatives and rest not taken for a gesture: "
          f"{'-' if nr is None else f'{nr:.3f}'}")
    print(f"speed: {rep['movements_per_second']:.1f} movements/s end to end ({rep['movements']} in {rep['wall_seconds']:.1f} s on "
          f"{rep['workers']} worker(s)); classification alone {rep['classify_movements_per_second']:.1f} movements/s "
          f"of worker time (generation{'' if rep['sensor'] is None else ', the sensor and the clean classification'} "
          f"{rep['seconds_build']:.1f} s)")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description="Classify the generated style suite (issue 11) and report accuracy and speed.")
    ap.add_argument("-n", type=int, default=1050, help="suite size (default 1050: 50 per label)")
    ap.add_argument("--seed", type=int, default=0, help="suite seed (default 0)")
    ap.add_argument("--labels", help="comma-separated labels to keep (default all)")
    ap.add_argument("--workers", type=int, default=os.cpu_count() or 1, help="processes (default: all cores)")
    ap.add_argument("--json", action="store_true", help="print the report as JSON")
    ap.add_argument("--jsonl", type=Path, metavar="FILE", help="write each movement's label, prediction, ranking and parameters, one JSON object per line")
    add_sensor_arguments(ap)
    a = ap.parse_args(argv)
    global _SENSOR
    _SENSOR = sensor_options(a, "evaluate_styles")
    if a.workers < 1:
        raise SystemExit("evaluate_styles: --workers must be >= 1")
    if a.n < len(LABELS):
        raise SystemExit(f"evaluate_styles: -n must be at least {len(LABELS)} (one per label), got {a.n}")
    specs = suite_specs(a.n, a.seed)
    if a.labels:
        keep = a.labels.split(",")
        bad = [k for k in keep if k not in LABELS]
        if bad:
            raise SystemExit(f"evaluate_styles: unknown label(s) {bad}; expected some of {', '.join(LABELS)}")
        specs = [s for s in specs if s.label in keep]
    from motive._progress import progress_bar

    os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
    t0 = time.perf_counter()
    rows: list[dict] = []
    if a.workers == 1:
        for s in progress_bar(specs, desc="movements", unit="mv", leave=True):
            rows.append(run_one(s))
    else:
        ctx = get_context("fork") if sys.platform.startswith("linux") else get_context()
        with ctx.Pool(a.workers) as pool:
            for r in progress_bar(pool.imap_unordered(run_one, specs, chunksize=8), total=len(specs), desc="movements",
                                  unit="mv", leave=True):
                rows.append(r)
    wall = time.perf_counter() - t0
    rows.sort(key=lambda r: (LABELS.index(r["label"]), r["index"]))
    rep = report(rows, wall, a.workers)
    if a.jsonl:
        from motive._files import write_text_atomic

        write_text_atomic(a.jsonl, "".join(json.dumps({k: r[k] for k in ("index", "label", "predicted", "correct", "gesture_correct", "first_correct", "ranked",
                                                                           "params", "error", "clean_predicted")}) + "\n" for r in rows))
    if a.json:
        json.dump(rep, sys.stdout, indent=2)
        print()
    else:
        print_report(rep)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
