#!/usr/bin/env python3
"""Evaluate motive's classes on labelled captured clips.

Reads ``DIR/labels.csv`` (columns ``file, label``; more columns are kept for
the report, e.g. ``style``), and for every clip: reads the BVH, retargets it
onto the default body, runs forward kinematics and classifies the trajectory
itself (detectors, events, parse; no fitting of simple movements) with the
classes of the shipped library. Each worker reads :data:`BATCH` clips and
classifies them together (``Recogniser.classify_many``: the results of one
at a time, the detectors' per-sample work done on all of them at once).
The prediction is the top-ranked of the six gesture classes
(``raise_right_hand``, ``raise_left_hand``, ``raise_both_hands``,
``wave_right_hand``, ``wave_left_hand``, ``wave_both_hands``), or ``none``
when none of them matched. Nothing is trained on the labels: the classes are
the library's general definitions.

Prints a confusion matrix, per-class precision and recall, the overall
accuracy, accuracy by style, the misclassified clips, and clips per second
(wall clock, reading + retargeting + forward kinematics + classifying, on all
cores; the one-time setup before the first clip, imports and building the
recogniser, is reported apart and in a second figure with it).

    .venv/bin/python scripts/evaluate.py ../shared/data/bandai-dev [--jsonl out.jsonl] [--workers N] [--json]
"""

from __future__ import annotations

import argparse
import csv
import json
import os
import sys
import time
from collections import Counter, defaultdict
from multiprocessing import get_context
from pathlib import Path

GESTURES = ("raise_right_hand", "raise_left_hand", "raise_both_hands", "wave_right_hand", "wave_left_hand", "wave_both_hands")
LABELS = GESTURES + ("none",)
#: Clips a worker reads and classifies together.
BATCH = 16

_CLASSIFIER = None


def _init_worker() -> None:
    global _CLASSIFIER
    os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
    from motive.recognition import default_recogniser

    _CLASSIFIER = default_recogniser()


def _row(path: str, ranked: list[str], frames: int | None, read: float, classify: float, error: str | None) -> dict:
    top = next((n.split(" ")[0] for n in ranked if n.split(" ")[0] in GESTURES), "none")
    return {"file": Path(path).name, "predicted": top, "ranked": ranked, "frames": frames,
            "seconds_read": read, "seconds_classify": classify, "error": error}


def classify_clips(paths: list[str]) -> list[dict]:
    """Read clips and classify them from their trajectories, together (``classify_many``: the same results as
    one at a time, the detectors' per-sample work done on all at once); never raises (errors are per clip)."""
    from motive.mocap import load_trajectory

    out: dict[int, dict] = {}
    trajs, read, ks = [], [], []
    for k, path in enumerate(paths):
        t0 = time.perf_counter()
        try:
            trajs.append(load_trajectory(path))  # lenient, as the clips come; no fitting
            read.append(time.perf_counter() - t0)
            ks.append(k)
        except Exception as exc:  # a broken clip is a result, not a crash of the whole run
            out[k] = _row(path, [], None, time.perf_counter() - t0, 0.0, f"{type(exc).__name__}: {exc}")
    t0 = time.perf_counter()
    try:
        results = _CLASSIFIER.classify_many(trajs, explain=False)
    except Exception:  # noqa: BLE001 - find the clip at fault: one at a time
        results = None
    share = (time.perf_counter() - t0) / max(1, len(trajs))
    for j, (k, traj) in enumerate(zip(ks, trajs)):
        if results is not None:
            out[k] = _row(paths[k], results[j].names, len(traj.times), read[j], share, None)
            continue
        t1 = time.perf_counter()
        try:
            names = _CLASSIFIER.classify(traj, explain=False).names
            out[k] = _row(paths[k], names, len(traj.times), read[j], time.perf_counter() - t1, None)
        except Exception as exc:  # noqa: BLE001
            out[k] = _row(paths[k], [], len(traj.times), read[j], time.perf_counter() - t1, f"{type(exc).__name__}: {exc}")
    return [out[k] for k in range(len(paths))]


def classify_clip(path: str) -> dict:
    """Read and classify one clip from its trajectory; never raises (errors are reported per clip)."""
    return classify_clips([path])[0]


def read_labels(folder: Path) -> list[dict]:
    path = folder / "labels.csv"
    if not path.is_file():
        raise SystemExit(f"evaluate: {path} does not exist (a CSV with columns file, label)")
    rows = []
    with path.open(newline="") as fh:
        reader = csv.DictReader(fh)
        missing = {"file", "label"} - set(reader.fieldnames or [])
        if missing:
            raise SystemExit(f"evaluate: {path}:1: missing column(s) {', '.join(sorted(missing))}; found {reader.fieldnames}")
        for line, row in enumerate(reader, start=2):
            if row["label"] not in LABELS:
                raise SystemExit(f"evaluate: {path}:{line}: unknown label {row['label']!r}; expected one of {', '.join(LABELS)}")
            clip = folder / row["file"]
            if not clip.is_file():
                raise SystemExit(f"evaluate: {path}:{line}: no such clip {clip}")
            rows.append({**row, "path": str(clip)})
    if not rows:
        raise SystemExit(f"evaluate: {path} lists no clips")
    return rows


def confusion(rows: list[dict]) -> dict[str, Counter]:
    m: dict[str, Counter] = {t: Counter() for t in LABELS}
    for r in rows:
        m[r["label"]][r["predicted"]] += 1
    return m


def report(rows: list[dict], wall: float, workers: int, setup: float = 0.0) -> dict:
    """The figures; ``wall`` seconds in all, of which ``setup`` (imports, building the recogniser) came first."""
    m = confusion(rows)
    correct = sum(r["label"] == r["predicted"] for r in rows)
    per_class = {}
    for c in LABELS:
        tp = m[c][c]
        predicted = sum(m[t][c] for t in LABELS)
        actual = sum(m[c].values())
        per_class[c] = {"precision": tp / predicted if predicted else None, "recall": tp / actual if actual else None,
                        "support": actual}
    styles: dict[str, list[bool]] = defaultdict(list)
    for r in rows:
        styles[r.get("style") or "-"].append(r["label"] == r["predicted"])
    # every class reported beside the label's own (hard negatives included): what a user of `motive classify` sees
    groups: dict[str, list[dict]] = defaultdict(list)
    for r in rows:
        groups[r.get("content") or r["label"]].append(r)
    also: dict[str, dict] = {}
    for g, members in sorted(groups.items()):
        seen = Counter(c for r in members for c in {n.split(" ")[0] for n in r["ranked"]} - {r["label"]})
        top = Counter(r["ranked"][0].split(" ")[0] if r["ranked"] else "none" for r in members)
        also[g] = {"clips": len(members), "label": members[0]["label"],
                   "top_ranked": dict(top.most_common()),
                   "also_reported": {c: n / len(members) for c, n in seen.most_common()}}
    return {
        "clips": len(rows),
        "accuracy": correct / len(rows),
        "confusion": {t: dict(m[t]) for t in LABELS},
        "per_class": per_class,
        "accuracy_by_style": {s: sum(v) / len(v) for s, v in sorted(styles.items())},
        "other_classes": also,
        "misclassified": [{k: r.get(k) for k in ("file", "label", "predicted", "style", "ranked", "error")}
                          for r in rows if r["label"] != r["predicted"]],
        "errors": sum(r["error"] is not None for r in rows),
        "wall_seconds": wall,
        "setup_seconds": setup,
        # the clips' own work (read, retarget, forward kinematics, events, parse) on all workers
        "clips_per_second": len(rows) / (wall - setup) if wall > setup else None,
        "clips_per_second_with_setup": len(rows) / wall if wall > 0 else None,
        "workers": workers,
        "seconds_read": sum(r["seconds_read"] for r in rows),
        "seconds_classify": sum(r["seconds_classify"] for r in rows),
    }


def print_report(rep: dict) -> None:
    short = {c: c.replace("_hands", "s").replace("_hand", "").replace("raise_", "raise ").replace("wave_", "wave ") for c in LABELS}
    w = max(len(s) for s in short.values()) + 1
    print("confusion matrix (rows: label, columns: predicted)")
    print(" " * w + "".join(f"{short[c]:>{w}}" for c in LABELS))
    for t in LABELS:
        print(f"{short[t]:<{w}}" + "".join(f"{rep['confusion'][t].get(c, 0):>{w}}" for c in LABELS))
    print()
    print(f"{'class':<18}{'precision':>10}{'recall':>8}{'clips':>7}")
    for c, v in rep["per_class"].items():
        p = "-" if v["precision"] is None else f"{v['precision']:.3f}"
        r = "-" if v["recall"] is None else f"{v['recall']:.3f}"
        print(f"{c:<18}{p:>10}{r:>8}{v['support']:>7}")
    print()
    print("what classify ranks first, and the other classes it reports (share of clips), by content:")
    for g, v in rep["other_classes"].items():
        top = ", ".join(f"{c} {n}" for c, n in list(v["top_ranked"].items())[:3])
        others = ", ".join(f"{c} {f:.0%}" for c, f in list(v["also_reported"].items())[:5]) or "-"
        print(f"  {g:<22}{v['clips']:>4}  first: {top};  also: {others}")
    print()
    print("accuracy by style: " + ", ".join(f"{s} {a:.3f}" for s, a in rep["accuracy_by_style"].items()))
    if rep["misclassified"]:
        print(f"misclassified ({len(rep['misclassified'])}):")
        for r in rep["misclassified"]:
            extra = f"  [{r['error']}]" if r["error"] else f"  ranked: {', '.join(r['ranked'][:4]) or '(nothing)'}"
            print(f"  {r['file']:<48} {r['label']:>17} -> {r['predicted']:<17}{extra}")
    print()
    print(f"accuracy: {rep['accuracy']:.3f} ({round(rep['accuracy'] * rep['clips'])}/{rep['clips']})")
    print(f"speed: {rep['clips_per_second']:.1f} clips/s ({rep['clips']} clips in {rep['wall_seconds'] - rep['setup_seconds']:.2f} s "
          f"on {rep['workers']} worker(s), after {rep['setup_seconds']:.2f} s of setup: "
          f"{rep['clips_per_second_with_setup']:.1f} clips/s with it; "
          f"read+kinematics {rep['seconds_read']:.1f} s, classify {rep['seconds_classify']:.1f} s of worker time)")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description="Classify labelled BVH clips and report accuracy and speed.")
    ap.add_argument("folder", type=Path, help="folder with labels.csv and the clips")
    ap.add_argument("--jsonl", type=Path, metavar="FILE", help="write each clip's ranked matches, one JSON object per line")
    ap.add_argument("--workers", type=int, default=os.cpu_count() or 1, help="processes (default: all cores)")
    ap.add_argument("--limit", type=int, help="only the first N clips")
    ap.add_argument("--json", action="store_true", help="print the report as JSON")
    a = ap.parse_args(argv)
    if a.workers < 1:
        raise SystemExit("evaluate: --workers must be >= 1")
    rows = read_labels(a.folder)[: a.limit]
    from tqdm import tqdm

    by_file = {}
    t0 = time.perf_counter()
    fork = sys.platform.startswith("linux")
    ctx = get_context("fork") if fork else get_context()
    if fork:
        # build the classifier (and import everything) once; the forked workers inherit it
        _init_worker()
    setup = time.perf_counter() - t0
    with ctx.Pool(a.workers, initializer=None if fork else _init_worker) as pool:
        paths = [r["path"] for r in rows]
        batches = [paths[k:k + BATCH] for k in range(0, len(paths), BATCH)]
        with tqdm(total=len(rows), desc="clips", unit="clip", disable=None, file=sys.stderr) as bar:
            for got in pool.imap_unordered(classify_clips, batches):
                for res in got:
                    by_file[res["file"]] = res
                bar.update(len(got))
    wall = time.perf_counter() - t0
    for r in rows:
        r.update(by_file[Path(r["path"]).name])
    rep = report(rows, wall, a.workers, setup)
    if a.jsonl:
        from motive._files import write_text_atomic

        write_text_atomic(a.jsonl, "".join(
            json.dumps({k: r.get(k) for k in ("file", "label", "style", "predicted", "ranked", "frames", "error")}) + "\n"
            for r in rows))
    if a.json:
        json.dump(rep, sys.stdout, indent=2)
        print()
    else:
        print_report(rep)
        if a.jsonl:
            print(f"per-clip matches: {a.jsonl}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
