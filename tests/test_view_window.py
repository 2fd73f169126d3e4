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
    assert info["frames"] >= 10 and 0.9 <= info["seconds"] < 3


CMU = Path(__file__).resolve().parents[2] / "shared" / "data" / "bvh-samples" / "cmu_01_01.bvh"


@pytest.mark.skipif(not CMU.is_file(), reason=f"{CMU} is not here")
def test_view_of_a_capture_is_announced_by_its_name(display):
    p = subprocess.run([sys.executable, "-m", "motive.cli", "view", str(CMU), "--time-limit", "1"],
                       capture_output=True, text=True, env=env_for(display), timeout=90)
    assert p.returncode == 0, p.stderr
    assert "motive: playing cmu_01_01 (" in p.stderr
    assert "playing movement" not in p.stderr


def test_view_exits_cleanly_on_sigterm(display):
    p = subprocess.Popen([sys.executable, "-m", "motive.cli", "view", "flagging_wave"], stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True, env=env_for(display))
    try:
        deadline = time.monotonic() + 30
        line = ""
        while "playing" not in line and time.monotonic() < deadline:  # wait until the loop runs
            line = p.stderr.readline()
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
