"""Plots of joint angles and hand heights (matplotlib Agg; no open3d needed)."""

from __future__ import annotations

import os
import subprocess
import sys

import numpy as np
import pytest

pytest.importorskip("matplotlib", reason="plots need matplotlib (the view extra)")

from motive import sample  # noqa: E402
from motive.examples import salute  # noqa: E402
from motive.view.plot import height_joints, plot_movement  # noqa: E402


def test_plot_writes_a_picture(tmp_path):
    from PIL import Image

    path = plot_movement(sample(salute(), rate=30), tmp_path / "salute.png", size=(6, 5), dpi=60)
    img = np.asarray(Image.open(path).convert("RGB"))
    assert img.shape == (300, 360, 3)
    assert (img.sum(-1) < 600).mean() > 0.02  # lines and text drawn on the white figure


def test_height_joints_default_body():
    from motive import default_body

    assert set(height_joints(default_body())) == {"right_wrist", "right_hand", "left_wrist", "left_hand"}


def test_cli_plot(tmp_path):
    out = tmp_path / "flag.png"
    p = subprocess.run([sys.executable, "-m", "motive.cli", "plot", "flagging_wave", "-o", str(out)],
                       capture_output=True, text=True, timeout=120, env=dict(os.environ))
    assert p.returncode == 0, p.stderr
    assert out.stat().st_size > 10_000
    p = subprocess.run([sys.executable, "-m", "motive.cli", "plot", "salute", "-o", str(tmp_path / "x.txt")],
                       capture_output=True, text=True, timeout=120)
    assert p.returncode == 1 and p.stderr.startswith("motive:")
