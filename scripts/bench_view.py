#!/usr/bin/env python
"""Frames per second of motive's viewer: offscreen rendering and the window's update loop.

Usage::

    .venv/bin/python scripts/bench_view.py [--frames 300] [--size 640x480]

Offscreen: the hidden legacy Visualizer (EGL/Mesa without a display), one
``Renderer.render`` per frame (pose update, upload, draw, read back RGB).
Window: the same per-frame work as ``motive view`` (pose update,
``update_geometry``, ``poll_events``, ``update_renderer``) with no frame cap;
it runs on ``$DISPLAY`` or, when none is set and Xvfb is installed, on an
Xvfb server started for the purpose.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import time

import numpy as np


def bench_offscreen(frames: int, size: tuple[int, int]) -> float:
    from motive import sample
    from motive.examples import flagging_wave
    from motive.view.offscreen import Renderer
    from motive.view.scene import Clip, Scene

    clip = Clip.from_trajectory(sample(flagging_wave(), rate=60))
    times = np.linspace(clip.start, clip.end, frames)
    with Renderer(Scene([clip]), *size) as r:
        r.render(0.0)
        t0 = time.perf_counter()
        for t in times:
            r.render(float(t))
        return frames / (time.perf_counter() - t0)


def bench_window(frames: int, size: tuple[int, int]) -> float:
    """Run in a child with DISPLAY set: the window's loop, uncapped, for ``frames`` frames."""
    code = f"""
import time
from motive import sample
from motive.examples import flagging_wave
from motive.view.window import play
r = play(sample(flagging_wave(), rate=60), size={size!r}, max_fps=None, quiet=True, time_limit=8.0)
print(r.frames / r.seconds)
"""
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    if p.returncode != 0:
        raise RuntimeError(p.stderr.strip().splitlines()[-1] if p.stderr.strip() else f"exit {p.returncode}")
    return float(p.stdout.strip().splitlines()[-1])


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--frames", type=int, default=300, help="offscreen frames to render (default 300)")
    ap.add_argument("--size", default="640x480", help="image/window size WxH (default 640x480)")
    args = ap.parse_args()
    w, h = (int(x) for x in args.size.lower().split("x"))
    print(f"motive view benchmark: default body, flagging wave, {w}x{h}, {os.cpu_count()} CPUs")
    fps = bench_offscreen(args.frames, (w, h))
    print(f"offscreen render (hidden legacy Visualizer, RGB read back): {fps:7.1f} frames/s")
    from motive.view.window import display_problem
    from motive.view.xvfb import have_xvfb, virtual_display

    if display_problem() is None:
        where = os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")
        fps = bench_window(args.frames, (w, h))
        print(f"window update loop on {where}: {fps:7.1f} frames/s")
    elif have_xvfb():
        with virtual_display() as d:
            os.environ["DISPLAY"] = d
            try:
                fps = bench_window(args.frames, (w, h))
            finally:
                os.environ.pop("DISPLAY", None)
        print(f"window update loop on Xvfb {d}: {fps:7.1f} frames/s")
    else:
        print("window update loop: skipped (no display and no Xvfb)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
