"""``--matches``: a movement beside exemplars of the classes it matches (needs open3d; skips without it)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from motive.cli import main
from motive.view import ViewUnavailable

try:
    from motive.view._o3d import open3d

    open3d()
except ViewUnavailable as exc:  # pragma: no cover - depends on the machine
    pytest.skip(f"open3d cannot be imported: {exc}", allow_module_level=True)


def test_render_matches_side_by_side(tmp_path, capsys, monkeypatch):
    monkeypatch.setenv("MOTIVE_DB", str(tmp_path / "none.db"))  # no library database: the shipped files
    out = tmp_path / "m.png"
    assert main(["render", "wave_right_hand_hello", "--matches", "-o", str(out), "--json"]) == 0  # from the shipped files
    assert json.loads(capsys.readouterr().out)["movement"] == "wave_right_hand_hello"
    assert main(["render", "no_such_movement", "-o", str(out)]) == 1
    assert "no movement named 'no_such_movement'" in capsys.readouterr().err
    assert main(["db", "init"]) == 0
    assert main(["db", "load", str(Path(__file__).resolve().parents[1] / "library")]) == 0
    capsys.readouterr()
    assert main(["render", "wave_right_hand_hello", "--matches", "-o", str(out), "--json"]) == 0
    info = json.loads(capsys.readouterr().out)
    assert out.is_file() and info["frames"] == 1
    from PIL import Image

    img = np.asarray(Image.open(out).convert("RGB")).astype(int)
    h, w, _ = img.shape
    assert w > h  # several bodies across
    red = (img[..., 0] > 150) & (img[..., 1] < 110) & (img[..., 2] < 110)  # right sides are red
    cols = np.flatnonzero(red.any(axis=0))
    # red pixels in at least three separate bands: the movement and two exemplars
    bands = 1 + int(np.sum(np.diff(cols) > w // 12))
    assert bands >= 3, bands
