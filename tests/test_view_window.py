"""The real window, on an Xvfb server the test starts itself (skips without Xvfb or open3d)."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from motive.view import ViewUnavailable
from motive.view.xvfb import have_xvfb, virtual_display

try:
    from motive.view._o3d import open3d

    open3d()
except ViewUnavailable as exc:  # pragma: no cover - depends on the machine
    pytest.skip(f"open3d cannot be imported: {exc}", allow_module_level=True)

if not have_xvfb():  # pragma: no cover - depends on the machine
    pytest.skip("Xvfb is not installed (apt-get install -y xvfb xauth): cannot open a real window", allow_module_level=True)


@pytest.fixture(scope="module")
def display():
    with virtual_display() as d:
        yield d


def env_for(display: str) -> dict:
    e = dict(os.environ)
    e["DISPLAY"] = display
    e.pop("WAYLAND_DISPLAY", None)
    return e


def test_view_plays_for_a_second_and_closes(display):
    t0 = time.monotonic()
    p = subprocess.run([sys.executable, "-m", "motive.cli", "view", "salute", "--time-limit", "1", "--json"],
                       capture_output=True, text=True, env=env_for(display), timeout=60)
    elapsed = time.monotonic() - t0
    assert p.returncode == 0, p.stderr
    assert '"reason": "time limit"' in p.stdout
    assert elapsed < 30, f"took {elapsed:.1f} s"
    import json

    info = json.loads(p.stdout)
    # it played (more than the first frame was drawn) for the second asked; how many depends on the machine's
    # load (60 idle; 8 and once 2 on a 2-core machine at a load of 6-8, where software rendering shares the
    # cores with the rest): scripts/bench_view.py measures the frame rate
    assert info["frames"] >= 2 and 0.9 <= info["seconds"] < 3


CMU = Path(__file__).resolve().parents[2] / "shared" / "data" / "bvh-samples" / "cmu_01_01.bvh"


@pytest.mark.skipif(not CMU.is_file(), reason=f"{CMU} is not here")
def test_view_of_a_capture_is_announced_by_its_name(display):
    p = subprocess.run([sys.executable, "-m", "motive.cli", "view", str(CMU), "--time-limit", "1"],
                       capture_output=True, text=True, env=env_for(display), timeout=90)
    assert p.returncode == 0, p.stderr
    assert "motive: playing cmu_01_01 (" in p.stderr
    assert "playing movement" not in p.stderr


def _wait_until_playing(p: subprocess.Popen, seconds: float) -> None:
    """Read ``p``'s stderr until the view says it is playing (its loop runs), at most ``seconds``."""
    deadline = time.monotonic() + seconds
    line = ""
    while "playing" not in line and time.monotonic() < deadline:
        line = p.stderr.readline()


def test_view_exits_cleanly_on_sigterm(display):
    p = subprocess.Popen([sys.executable, "-m", "motive.cli", "view", "flagging_wave"], stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True, env=env_for(display))
    try:
        _wait_until_playing(p, 30)
        time.sleep(0.5)
        p.send_signal(signal.SIGTERM)
        out, err = p.communicate(timeout=20)
    finally:
        if p.poll() is None:
            p.kill()
    assert p.returncode == 143, err
    assert "Traceback" not in err and "sigterm" in out


def test_play_side_by_side_in_step(display):
    """view_side_by_side opens one window with both movements, on one clock, and closes on the time limit."""
    code = (
        "from motive import sample, axis, quat, simple, super_movement, interp\n"
        "from motive.view.window import view_side_by_side\n"
        "a = sample(super_movement({'right_shoulder': [(0, simple(quat(2.6, axis(-1, 0, 0)), interp([1, 0, 0]), 2.0))]}))\n"
        "b = sample(super_movement({'left_elbow': [(0, simple(quat(1.8, axis(-1, 0, 0)), interp([1, 0, 0]), 1.0))]}))\n"
        "r = view_side_by_side([a, b], ['right arm', 'left elbow'], time_limit=1.0, quiet=True)\n"
        "print(f'{r.reason}|{r.frames}')\n"
    )
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env_for(display), timeout=60)
    assert p.returncode == 0, p.stderr
    reason, frames = p.stdout.strip().splitlines()[-1].split("|")
    assert reason == "time limit"
    assert int(frames) >= 5


def test_repl_move_keeps_the_prompt(display):
    """move() opens the window in a child process; the prompt keeps answering and exits cleanly."""
    script = "move(salute)\nimport time; time.sleep(1.5)\nprint('alive', motive.repl._STAGE.alive)\nmove(flagging_wave, loop=True)\nprint('still here')\n"
    t0 = time.monotonic()
    p = subprocess.run([sys.executable, "-m", "motive.cli", "repl"], input=script, capture_output=True, text=True,
                       env=env_for(display), timeout=60)
    assert p.returncode == 0, p.stderr
    assert "alive True" in p.stdout and "still here" in p.stdout
    assert "Traceback" not in p.stderr
    assert time.monotonic() - t0 < 40


def _grab(display: str):
    """The virtual screen as an RGB array, or a skip when this Pillow cannot read an X display."""
    import numpy as np
    from PIL import ImageGrab

    try:
        return np.asarray(ImageGrab.grab(xdisplay=display).convert("RGB"))
    except (OSError, ValueError) as exc:  # pragma: no cover - Pillow without XCB
        pytest.skip(f"Pillow cannot grab the X display: {exc}")


def _caption_pixels_in_window(screen) -> int:
    """Light, warm (caption-coloured) pixels in the lower 30% of the window (the screen's non-black part)."""
    import numpy as np

    lit = np.argwhere(screen.max(axis=-1) > 0)
    (y0, x0), (y1, x1) = lit.min(axis=0), lit.max(axis=0)
    win = screen[y0:y1 + 1, x0:x1 + 1].astype(int)
    low = win[int(0.7 * win.shape[0]):]
    return int(((low.min(axis=-1) > 170) & (low[..., 0] - low[..., 2] >= 8)).sum())


def _counts_while_playing(display: str, argv: list[str], tmp_path: Path, grabs: int) -> list[int]:
    env = env_for(display)
    env.pop("MOTIVE_DB", None)  # no library database: the shipped classes
    p = subprocess.Popen([sys.executable, "-m", "motive.cli", *argv], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                         text=True, env=env)
    counts = []
    try:
        _wait_until_playing(p, 60)
        time.sleep(0.8)
        for _ in range(grabs):
            if p.poll() is not None:
                break
            counts.append(_caption_pixels_in_window(_grab(display)))
            time.sleep(0.3)
        p.communicate(timeout=30)
    finally:
        if p.poll() is None:
            p.kill()
    assert p.returncode == 0
    return counts


def test_view_spans_shows_the_class_in_the_window(display, tmp_path):
    """wave_right_hand_hello is one wave from its start to its end: the window shows its class on the floor, and
    without --spans no such letters."""
    shown = _counts_while_playing(display, ["view", "wave_right_hand_hello", "--spans", "--time-limit", "6",
                                            "--size", "640x480"], tmp_path, 6)
    assert shown and max(shown) > 30, shown
    plain = _counts_while_playing(display, ["view", "wave_right_hand_hello", "--time-limit", "3", "--size", "640x480"],
                                  tmp_path, 3)
    assert plain and max(plain) < 5, plain
