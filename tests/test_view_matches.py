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
    monkeypatch.delenv("MOTIVE_DB", raising=False)  # no library database: the shipped files
    out = tmp_path / "m.png"
    assert main(["render", "wave_right_hand_hello", "--matches", "-o", str(out), "--json"]) == 0  # from the shipped files
    assert json.loads(capsys.readouterr().out)["movement"] == "wave_right_hand_hello"
    assert main(["render", "no_such_movement", "-o", str(out)]) == 1
    assert "no movement named 'no_such_movement'" in capsys.readouterr().err
    assert main(["db", "init"]) == 0
    assert main(["db", "load", str(Path(__file__).resolve().parents[1] / "library")]) == 0
    capsys.readouterr()
    assert main(["render", "flagging_wave", "--matches", "-o", str(out), "--json"]) == 0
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


def _labels(name: str) -> list[str]:
    import argparse

    from motive.commands._matches import matches_for
    from motive.commands._resolve import resolve_movement

    args = argparse.Namespace(db=None, initial=None)
    return matches_for(resolve_movement(name, args), name, args)[1]


def test_matches_never_show_the_input_beside_itself(tmp_path, monkeypatch):
    monkeypatch.delenv("MOTIVE_DB", raising=False)  # the shipped files
    labels = _labels("wave_right_hand_hello")
    # wave_right_hand's only exemplar is the input: said on its own label, not drawn twice
    assert labels[0] == "wave_right_hand_hello: exemplar of wave_right_hand"
    assert all(not lab.endswith(": wave_right_hand_hello") for lab in labels[1:])
    assert _labels("salute") == ["salute: exemplar of salute"]


def test_matches_pick_the_exemplar_most_like_the_input(tmp_path, monkeypatch):
    monkeypatch.delenv("MOTIVE_DB", raising=False)
    labels = _labels("raise_right_hand_high")
    shown = {lab.split(": ")[0]: lab.split(": ")[1] for lab in labels[1:]}
    # raise_hand's exemplars are the right, left and both-hands raises: with the right one the input itself,
    # the figure raises both hands (the right among them), never the left hand alone
    assert shown["raise_hand"] == "raise_both_hands_high"
    assert shown["raise_right_hand"].startswith("raise_right_hand_")
    assert "raise_right_hand_high" not in shown.values()
    left = _labels("raise_left_hand_high")
    assert dict(lab.split(": ") for lab in left[1:])["raise_hand"] == "raise_both_hands_high"
