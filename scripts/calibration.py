#!/usr/bin/env python3
"""How well the recogniser's probabilities are calibrated (issue 21, point 2): reliability and Brier score.

For every input and every candidate class, the probability ``classify``
gives the class (the best of its listings, a manner's "quickly" or
"slowly" folded into its class; 0 when it is not listed) is set against
whether the class is the input's label. The Brier score is the mean of
``(p - y)**2`` over those pairs (0 is perfect; always answering 0 scores the
share of true pairs); the reliability table bins the probabilities into
tenths and gives each bin's mean probability, the share of its pairs that
are true, and how many pairs it holds; the expected calibration error (ECE)
is the pair-weighted mean gap between the two. A calibrated recogniser puts
its bins on the diagonal: of the classes it gives 0.7, seven in ten are
right.

Sources: the generated style suite (``--suite N`` movements, 0 for none;
its 20 non-rest labels are the candidates, ``rest`` has none), the same
suite through the simulated Kinect v1 (``--sensor kinect``), folders of
captured clips with a ``labels.csv`` (``DIR...``: the six raise and wave
gestures are the candidates, ``none`` has none) and the clip datasets of
``scripts/datasets`` (``--dataset NAME``, repeatable, under ``--data ROOT``
as for ``scripts/evaluate.py``: a label's true classes and the candidates
are its description's; a recording dataset such as utkinect, labelled by
segments, is refused).

    .venv/bin/python scripts/calibration.py --workers 2 DATA/bandai-dev --dataset msr-action3d --plot calibration.png
    .venv/bin/python scripts/calibration.py --suite 210 --sensor kinect --json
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

from _recognise import add_sensor_arguments, sensor_options  # noqa: E402
from evaluate import DATA, find_description, folder_description, read_clip, read_items  # noqa: E402

from motive.generate import LABELS  # noqa: E402

#: Bins of the reliability table: tenths of probability.
BINS = 10

#: The simulated sensor for the suite (set by ``main`` before the workers fork), as in evaluate_styles.
_SENSOR: dict | None = None


def probabilities(result, candidates: tuple[str, ...]) -> list[float]:
    """The probability ``result`` gives each of ``candidates``: the best of its listings (``"NAME"`` and
    ``"NAME quickly"`` alike), 0 when it is not listed."""
    best = dict.fromkeys(candidates, 0.0)
    for m in result.matches:
        base = m.name.split(" ")[0]
        if base in best:
            best[base] = max(best[base], float(m.probability))
    return [best[c] for c in candidates]


def _suite_item(spec) -> dict:
    """Classify one suite movement (clean, or through the sensor): its label and candidates' probabilities."""
    from motive import classify
    from motive.generate import build_spec

    try:
        g = build_spec(spec)
        if _SENSOR is None:
            r = classify(g.movement, initial=g.initial, body=g.body, explain=False)
        else:
            from evaluate_styles import sensed

            kt, _ = sensed(g.trajectory(60.0), [_SENSOR["seed"], 20, spec.index], _SENSOR)
            r = classify(kt, body=kt.body, explain=False)
        return {"truth": (spec.label,), "p": probabilities(r, SUITE_CANDIDATES), "error": None}
    except Exception as exc:  # noqa: BLE001 - reported per item
        return {"truth": (spec.label,), "p": None, "error": f"{type(exc).__name__}: {exc}"}


def _clip_item(job: tuple[str, tuple[str, ...], tuple[str, ...], dict]) -> dict:
    """Classify one captured clip (``path``, its true classes, the candidates, the dataset's reader): its
    truth and the candidates' probabilities."""
    from motive import classify

    path, truth, candidates, reader = job
    try:
        r = classify(read_clip(path, reader), explain=False)
        return {"truth": truth, "p": probabilities(r, candidates), "error": None}
    except Exception as exc:  # noqa: BLE001 - reported per item
        return {"truth": truth, "p": None, "error": f"{path}: {type(exc).__name__}: {exc}"}


#: The suite's candidates: every label but rest (a rest is no class).
SUITE_CANDIDATES: tuple[str, ...] = tuple(x for x in LABELS if x != "rest")


def calibration(rows: list[dict], candidates: tuple[str, ...]) -> dict:
    """Brier score, ECE and the reliability table of ``rows`` (``truth``: the input's true classes;
    ``p``: a probability per candidate, None for an input that failed).

    Returns ``{"inputs", "pairs", "errors", "brier", "brier_never", "ece", "bins": [{"lo", "hi", "n",
    "mean_p", "observed"}]}`` (``brier_never``: the score of giving every class 0)."""
    import numpy as np

    ok = [r for r in rows if r["p"] is not None]
    p = np.array([r["p"] for r in ok], dtype=float).reshape(-1, len(candidates))
    y = np.array([[c in r["truth"] for c in candidates] for r in ok], dtype=float).reshape(-1, len(candidates))
    p, y = p.ravel(), y.ravel()
    k = np.minimum((p * BINS).astype(int), BINS - 1)
    bins = []
    ece = 0.0
    for b in range(BINS):
        sel = k == b
        n = int(sel.sum())
        mp = float(p[sel].mean()) if n else None
        ob = float(y[sel].mean()) if n else None
        if n:
            ece += n * abs(mp - ob)
        bins.append({"lo": b / BINS, "hi": (b + 1) / BINS, "n": n, "mean_p": mp, "observed": ob})
    return {"inputs": len(ok), "pairs": int(p.size), "errors": len(rows) - len(ok),
            "brier": float(np.mean((p - y) ** 2)) if p.size else None,
            "brier_never": float(np.mean(y)) if p.size else None,
            "ece": ece / p.size if p.size else None, "bins": bins}


def _run(func, jobs: list, workers: int, desc: str) -> list[dict]:
    from motive._progress import progress_bar

    if workers == 1:
        return [func(j) for j in progress_bar(jobs, desc=desc, unit="item", leave=False)]
    ctx = get_context("fork") if sys.platform.startswith("linux") else get_context()
    with ctx.Pool(workers) as pool:
        return list(progress_bar(pool.imap(func, jobs, chunksize=8), total=len(jobs), desc=desc, unit="item",
                                 leave=False))


def plot(reports: dict[str, dict], path: Path) -> Path:
    """A reliability diagram of every source (observed share against mean probability, per bin; the
    diagonal is calibration) beside each bin's pair count, written to ``path`` (PNG, SVG or PDF by its
    extension) through a temporary file in the same folder."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (ax, hx) = plt.subplots(1, 2, figsize=(10, 4.4), gridspec_kw={"width_ratios": [1.2, 1]})
    ax.plot([0, 1], [0, 1], color="0.6", linestyle="--", linewidth=1, label="calibrated")
    width = 1.0 / BINS / (len(reports) + 1)
    for k, (name, rep) in enumerate(reports.items()):
        pts = [(b["mean_p"], b["observed"]) for b in rep["bins"] if b["n"]]
        ax.plot([x for x, _ in pts], [o for _, o in pts], marker="o",
                label=f"{name} (Brier {rep['brier']:.3f}, ECE {rep['ece']:.3f})")
        full = [b for b in rep["bins"] if b["n"]]  # an empty bin has no bar
        hx.bar([b["lo"] + (k + 1) * width for b in full], [b["n"] for b in full], width=width, label=name)
    ax.set(xlim=(0, 1), ylim=(0, 1), xlabel="probability classify gives a class (bin mean)",
           ylabel="share of those that are the label", title="reliability")
    ax.legend(fontsize=7, loc="upper left")
    hx.set(yscale="log", xlim=(0, 1), xlabel="probability (bin centre)", ylabel="(input, class) pairs",
           title="pairs per bin")
    hx.legend(fontsize=7)
    fig.tight_layout()
    tmp = path.with_name(f".{path.name}.tmp{path.suffix}")
    try:
        fig.savefig(tmp, dpi=110)
        os.replace(tmp, path)
    finally:
        plt.close(fig)
        if tmp.exists():
            tmp.unlink()
    return path


def print_report(reports: dict[str, dict]) -> None:
    for name, rep in reports.items():
        print(f"{name}: {rep['inputs']} inputs x {rep['pairs'] // max(1, rep['inputs'])} candidates = {rep['pairs']} "
              f"pairs ({rep['errors']} errors); Brier {rep['brier']:.4f} (every class 0: {rep['brier_never']:.4f}); "
              f"ECE {rep['ece']:.4f}")
        print("  probability   pairs   mean p   observed")
        for b in rep["bins"]:
            if b["n"]:
                print(f"  {b['lo']:.1f}-{b['hi']:.1f}   {b['n']:7d}   {b['mean_p']:.3f}    {b['observed']:.3f}")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--suite", type=int, default=1050, metavar="N",
                    help="generated style suite movements (default 1050; 0 for none)")
    ap.add_argument("--seed", type=int, default=0, help="suite seed (default 0)")
    ap.add_argument("folders", nargs="*", type=Path, metavar="DIR", help="folders of captured clips with labels.csv")
    ap.add_argument("--dataset", action="append", default=[], metavar="NAME",
                    help="a clip dataset of scripts/datasets (or a description .toml), repeatable")
    ap.add_argument("--data", type=Path, default=DATA, metavar="ROOT",
                    help="the folder holding the datasets' folders (default $MOTIVE_SHARED_DATA, else ../shared/data)")
    ap.add_argument("--workers", type=int, default=os.cpu_count() or 1, help="processes (default: all cores)")
    ap.add_argument("--plot", type=Path, metavar="FILE", help="write the reliability diagram (.png, .svg, .pdf)")
    ap.add_argument("--json", action="store_true", help="print the reports as JSON")
    add_sensor_arguments(ap)
    a = ap.parse_args(argv)
    global _SENSOR
    _SENSOR = sensor_options(a, "calibration")
    if a.workers < 1:
        raise SystemExit("calibration: --workers must be >= 1")
    if a.suite < 0:
        raise SystemExit(f"calibration: --suite must be >= 0, got {a.suite}")
    if a.suite == 0 and not a.folders and not a.dataset:
        raise SystemExit("calibration: nothing to measure (--suite 0, no DIR and no --dataset)")
    if a.plot is not None and not a.plot.parent.is_dir():
        raise SystemExit(f"calibration: --plot: no folder {a.plot.parent}")
    # every description, label and clip checked before any work (evaluate's readers)
    jobs: dict[str, tuple[tuple[str, ...], list]] = {}
    for desc in [folder_description(d) for d in a.folders] + [find_description(n) for n in a.dataset]:
        if desc.labels_from not in ("csv", "regex"):
            raise SystemExit(f"calibration: {desc.name} is labelled by segments of recordings; calibration reads "
                             f"datasets of one labelled clip each")
        items = read_items(desc, a.data)
        jobs[desc.name] = (desc.candidates, [(it["path"], tuple(c for c in desc.classes[it["label"]] if c != "none"),
                                              desc.candidates, desc.reader) for it in items])
    os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
    t0 = time.perf_counter()
    reports: dict[str, dict] = {}
    if a.suite:
        from motive.generate import suite_specs

        name = "style suite" + (" (simulated Kinect v1)" if _SENSOR is not None else "")
        reports[name] = calibration(_run(_suite_item, suite_specs(a.suite, a.seed), a.workers, name), SUITE_CANDIDATES)
    for name, (candidates, clips) in jobs.items():
        reports[name] = calibration(_run(_clip_item, clips, a.workers, name), candidates)
    wall = time.perf_counter() - t0
    if a.plot is not None:
        plot(reports, a.plot)
    if a.json:
        json.dump({"reports": reports, "wall_seconds": wall}, sys.stdout, indent=2)
        print()
    else:
        print_report(reports)
        print(f"({wall:.1f} s on {a.workers} worker(s){'; plot: ' + str(a.plot) if a.plot else ''})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
