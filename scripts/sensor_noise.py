#!/usr/bin/env python3
"""How much the points of each keypoint dataset jitter, against the simulated Kinect sensor.

Each recording's jitter is read off its own stillest half-seconds
(``motive.mocap.noise.measurement_noise``: what a quadratic in time leaves
over half a second, the lowest fifth of the windows), for an arm's
points (hand, wrist, elbow, shoulder; against the hip centre, so that the
body's own sway over half a second is not counted), and for the hand against
the wrist and the wrist against the elbow (what tilts the segment between
them, which the swing detectors read), each the quieter of the two sides
(the arm that does not act holds still). The table gives each figure's
median over a dataset's recordings, millimetres, and the last column the
tilt of the hand segment that the jitter makes, degrees per frame.

The keypoint datasets are those of ``scripts/datasets`` with a keypoint
reader (MSR Action3D, UTKinect); the simulated sensor is
``motive.generate.sensor.kinect_like`` (``--jitter`` times
``KINECT_V1_SIGMA``, at ``--rate`` Hz) over ``-n`` movements of the style
suite, read back through the same keypoint path. A clip that moves all the
time has no still window: its figure is an upper bound (MSR's clips are all
action, 1.5-5 s; UTKinect's recordings stand between actions).

    PYTHONPATH=$PWD .venv/bin/python scripts/sensor_noise.py --data ../shared/data
    PYTHONPATH=$PWD .venv/bin/python scripts/sensor_noise.py --jitter 0.25 --json
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import warnings
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
sys.path.insert(0, str(Path(__file__).resolve().parent))

import numpy as np  # noqa: E402

#: The points measured (kinect-v1 names), each against the hip centre, and the pairs measured one against
#: the other (the first point minus the second).
POINTS = ("HandRight", "WristRight", "ElbowRight", "ShoulderRight")
PAIRS = (("HandRight", "WristRight"), ("WristRight", "ElbowRight"))
COLUMNS = ("hand", "wrist", "elbow", "shoulder", "hand-wrist", "wrist-elbow")


def figures(positions: np.ndarray, names: tuple[str, ...], rate: float) -> list[float] | None:
    """The six jitter figures of one recording (metres) and the hand segment's tilt (degrees per frame),
    or ``None`` when it lacks a point or is shorter than a window. Each figure is the quieter of the
    right and the left side's: the sensor jitters alike on both, and the arm that does not act has the
    still windows (most of MSR's actions are one-handed)."""
    from motive.mocap.noise import measurement_noise

    idx = {n: i for i, n in enumerate(names)}
    sides = [(lambda n: n), (lambda n: n.replace("Right", "Left"))]
    need = {"HipCenter"} | {side(p) for side in sides for p in (*POINTS, *(x for ab in PAIRS for x in ab))}
    if any(n not in idx for n in need) or len(positions) < 10:
        return None
    base = positions[:, [idx["HipCenter"]]]
    per_side = []
    for side in sides:
        vs = [positions[:, [idx[side(p)]]] - base for p in POINTS]
        vs += [positions[:, [idx[side(a)]]] - positions[:, [idx[side(b)]]] for a, b in PAIRS]
        per_side.append([float(measurement_noise(v, rate)[0]) for v in vs])
    out = np.min(np.array(per_side), axis=0).tolist()
    hands, wrists = ([idx[side(n)] for side in sides] for n in ("HandRight", "WristRight"))
    hand = positions[:, hands] - positions[:, wrists]
    length = float(np.median(np.linalg.norm(hand, axis=-1)))
    out.append(math.degrees(out[4] / length) if length > 0 else float("nan"))
    return out


def datasets(root: Path, every: int) -> dict[str, list[list[float]]]:
    """Figures of every keypoint dataset description's recordings (every ``every``-th file)."""
    from evaluate import read_items, shipped_descriptions

    from motive.mocap import read_keypoint_positions
    from motive.mocap.keypoints import KeypointWarning

    out: dict[str, list[list[float]]] = {}
    for desc in shipped_descriptions():
        if not desc.reader or not (root / desc.folder).is_dir():  # (a BVH dataset: optical capture)
            continue
        paths = sorted({it["path"] for it in read_items(desc, root)})[::every]
        rows = []
        for p in paths:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", KeypointWarning)
                try:
                    kp = read_keypoint_positions(p, **desc.reader)
                except ValueError:  # a file with no skeleton in it (MSR's a13_s09_e02): nothing to measure
                    continue
            f = figures(kp.positions, kp.names, kp.rate)
            if f is not None:
                rows.append(f)
        out[f"{desc.name} ({len(rows)} files)"] = rows
    return out


def simulated(n: int, jitter: float, rate: float, seed: int) -> list[list[float]]:
    """Figures of ``n`` style-suite movements through the simulated Kinect (jitter ``jitter`` times
    ``KINECT_V1_SIGMA``, no lost frames: the grid stays regular)."""
    from motive.generate.sensor import KINECT_V1_SIGMA, kinect_like
    from motive.generate.suite import build_spec, suite_specs
    from motive.mocap.keypoints import keypoints_from_array

    specs = suite_specs()
    rows = []
    for k, spec in enumerate(specs[:: max(1, len(specs) // n)][:n]):
        tr = build_spec(spec).trajectory(120)
        fr = kinect_like(tr, np.random.default_rng([seed, k]), rate=rate,
                         sigma={j: s * jitter for j, s in KINECT_V1_SIGMA.items()}, lost_share=0.0)
        kp = keypoints_from_array(fr.positions, fr.names, fr.times, "kinect-v1", source="<kinect-like sensor>")
        f = figures(kp.positions, kp.names, kp.rate)
        if f is not None:
            rows.append(f)
    return rows


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--data", type=Path, default=Path(__file__).resolve().parent.parent.parent / "shared" / "data",
                    help="the folder holding the datasets (default ../shared/data beside the repository)")
    ap.add_argument("--every", type=int, default=3, help="measure every N-th file of a dataset (default 3)")
    ap.add_argument("-n", type=int, default=60, help="style-suite movements through the simulated sensor (default 60)")
    ap.add_argument("--jitter", type=float, default=1.0, help="the simulated sensor's jitter, times KINECT_V1_SIGMA")
    ap.add_argument("--rate", type=float, default=30.0, help="the simulated sensor's frames per second (default 30)")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--json", action="store_true", help="print the medians (metres, degrees) as JSON")
    args = ap.parse_args(argv)
    if args.every < 1 or args.n < 1 or not args.jitter >= 0 or not args.rate > 0:
        ap.error("--every and -n must be at least 1, --jitter at least 0 and --rate positive")
    rows = datasets(args.data, args.every) if args.data.is_dir() else {}
    rows[f"simulated Kinect x{args.jitter:g} at {args.rate:g} Hz ({args.n} movements)"] = \
        simulated(args.n, args.jitter, args.rate, args.seed)
    med = {k: (np.median(np.array(v), axis=0).tolist() if v else None) for k, v in rows.items()}
    if args.json:
        print(json.dumps({k: (dict(zip((*COLUMNS, "hand tilt deg"), v)) if v else None) for k, v in med.items()},
                         indent=2))
        return 0
    if not args.data.is_dir():
        print(f"(no datasets: {args.data} does not exist; give --data ROOT)")
    print("jitter from each recording's stillest half-seconds, mm (the median over recordings); the points "
          "against the hip centre")
    print(f"{'':46s}" + "".join(f"{c:>12s}" for c in COLUMNS) + f"{'hand tilt':>11s}")
    for k, v in med.items():
        if v is None:
            print(f"{k:46s}   (no recording long enough)")
            continue
        print(f"{k:46s}" + "".join(f"{1000 * x:12.1f}" for x in v[:6]) + f"{v[6]:9.1f} deg")
    return 0


if __name__ == "__main__":
    sys.exit(main())
