"""``motive import`` and ``motive export-bvh`` on files the test writes."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from test_mocap_synth import BANDAI_NAMES, capture_bvh, example_motion

from motive.body import default_body
from motive.cli import main
from motive.mocap import read_bvh, write_bvh


@pytest.fixture()
def clips(tmp_path: Path) -> list[Path]:
    tr, _ = example_motion()
    root = np.tile(default_body().root_position, (len(tr.times), 1))
    out = []
    for k, yaw in enumerate((0.0, 140.0)):
        out.append(write_bvh(capture_bvh(tr.orientations, root, BANDAI_NAMES, yaw_deg=yaw, seed=k), tmp_path / f"clip{k}.bvh"))
    return out


def test_import_json_and_text(clips: list[Path], capsys) -> None:
    assert main(["import", "--json", *map(str, clips), "--tolerance", "3"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert [c["name"] for c in data["captures"]] == ["clip0", "clip1"]
    assert all(c["fit"]["ok"] and c["skeleton"] == "bandai" for c in data["captures"])
    assert main(["import", str(clips[0]), "--skeleton", "bandai"]) == 0
    out = capsys.readouterr().out
    assert "right_shoulder" in out and "tolerance 5 deg RMS: met" in out


def test_import_store_then_export(clips: list[Path], tmp_path: Path, capsys) -> None:
    db = str(tmp_path / "lib.db")
    assert main(["import", "--db", db, "--store", "--name", "take", *map(str, clips), "--summary"]) == 0
    assert "stored 2 movement(s)" in capsys.readouterr().out
    assert main(["show", "--db", db, "take_clip0"]) == 0
    assert "take_clip0.start" in capsys.readouterr().out
    out = tmp_path / "take.bvh"
    assert main(["export-bvh", "--db", db, "take_clip0", "-o", str(out), "--rate", "30"]) == 0
    b = read_bvh(out)
    assert b.names == default_body().joints and b.n_frames >= 50
    out2 = tmp_path / "cap.bvh"
    assert main(["export-bvh", str(clips[1]), "-o", str(out2), "--scale", "100"]) == 0
    assert read_bvh(out2).n_frames == read_bvh(clips[1]).n_frames


def test_errors(tmp_path: Path, capsys) -> None:
    assert main(["import", str(tmp_path / "none.bvh")]) == 1
    assert "no such file" in capsys.readouterr().err
    bad = tmp_path / "bad.bvh"
    bad.write_text("HIERARCHY\nROOT a\n{\n")
    assert main(["import", str(bad)]) == 1
    assert "bad.bvh" in capsys.readouterr().err
    assert main(["import", str(bad), "--tolerance", "0"]) == 1
    assert main(["export-bvh", "no_such_movement", "-o", str(tmp_path / "x.bvh"), "--db", str(tmp_path / "none.db")]) == 1
