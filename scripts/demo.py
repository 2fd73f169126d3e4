#!/usr/bin/env python3
"""The main job, end to end, on the embedded SQLite default.

1. Sample the reference's salute and flagging wave and print where the right
   hand goes.
2. Initialise the movement library (an SQLite file in the user's data
   directory, or ``$MOTIVE_DB``), load ``library/`` and query it.
3. Classify library movements from two initial poses (rest, arms forward),
   ranked, one of them with its explanation.
4. Render the salute to an image without a display.

Each later stage runs the ``motive`` command as a user would (in-process).

Run with ``make demo`` (or ``.venv/bin/python scripts/demo.py``).
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

from motive.cli import main as motive_cli

from motive import default_body, sample
from motive.examples import flagging_wave, salute


def heading(text: str) -> None:
    print(f"\n== {text} " + "=" * max(0, 70 - len(text)))


def hand_table(movement, times) -> None:
    body = default_body()
    tr = sample(movement, body, times=times)
    head = tr.position("head")[:, 1]
    print(f"{movement.name}: {movement.step_count} simple movements on {', '.join(movement.joints)}; ends at {movement.end:g} s")
    print("right wrist position in metres (+x the body's left, +y up, +z ahead); head top at y = %.2f" % head[0])
    print(f"{'t (s)':>7} {'x':>7} {'y':>7} {'z':>7}   where")
    for t, p, h, e in zip(tr.times, tr.position("right_wrist"), head, tr.position("right_elbow")):
        where = []
        if p[1] > h:
            where.append("above the head")
        elif p[1] > e[1]:
            where.append("above the elbow")
        if p[2] > 0.05:
            where.append("in front")
        if p[0] > -0.05:
            where.append("across the midline")
        print(f"{t:7.2f} {p[0]:7.3f} {p[1]:7.3f} {p[2]:7.3f}   {', '.join(where)}")


ROOT = Path(__file__).resolve().parents[1]


def run(*argv: str) -> None:
    print(f"$ motive {' '.join(argv)}")
    rc = motive_cli(list(argv))
    if rc != 0:
        raise SystemExit(f"demo: 'motive {' '.join(argv)}' failed with exit status {rc}")


def main() -> int:
    heading("1. Sampling the reference's movements on the default body")
    hand_table(salute(), np.arange(0.0, 7.01, 1.0))
    print()
    hand_table(flagging_wave(), np.arange(0.0, 8.61, 0.6))

    heading("2. The movement library")
    print("$ motive db init")
    if motive_cli(["db", "init"]) != 0:  # a library left by an older motive: bring it up to date, as its message says
        run("db", "upgrade")
    run("db", "load", "--shipped")
    run("list", "--kind", "class")
    run("query", "--admits", "raise_right_hand_high")

    heading("3. Classifying, from two initial poses")
    names = ["raise_right_hand_high", "wave_left_hand_hello", "salute", "flagging_wave", "point_right_ahead"]
    run("classify", *names)
    run("classify", *names, "--initial", "arms_forward")
    run("classify", "wave_left_hand_hello", "--explain")

    heading("4. Rendering without a display")
    out = ROOT / "out" / "salute.png"
    out.parent.mkdir(exist_ok=True)
    try:
        import motive.view  # noqa: F401  (checks that open3d can be imported)
    except Exception as exc:  # the viewer is optional; say why it is skipped
        print(f"skipped: {exc}")
        return 0
    run("render", "salute", "-o", str(out), "--at", "7")
    print(f"the salute at its end: {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
