"""``motive import`` and ``motive export-bvh`` on files the test writes."""

from __future__ import annotations

import json
import warnings
from pathlib import Path

import pytest
from test_mocap_synth import BANDAI_NAMES, example_capture

from motive.body import default_body
from motive.cli import main
from motive.mocap import read_bvh, write_bvh


@pytest.fixture()
def clips(tmp_path: Path) -> list[Path]:
    return [write_bvh(example_capture(yaw_deg=yaw, seed=k), tmp_path / f"clip{k}.bvh")
            for k, yaw in enumerate((0.0, 140.0))]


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
    assert main(["db", "init", "--db", db]) == 0  # --store adds to a library; only db init and db load create one
    assert main(["import", "--db", db, "--store", "--name", "take", *map(str, clips), "--summary"]) == 0
    assert "stored 2 movements and their initial poses" in capsys.readouterr().out
    assert main(["import", "--db", db, "--store", "--name", "one", str(clips[0]), "--summary"]) == 0
    assert "stored 1 movement and its initial pose: one" in capsys.readouterr().out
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


def _cmu_like(tmp_path: Path) -> Path:
    """A capture whose names are CMU's: only hip, spine, neck and head match the bandai preset."""
    names = {k: (v if k in ("hip", "spine", "neck", "head") else "cmu_" + v) for k, v in BANDAI_NAMES.items()}
    return write_bvh(example_capture(names, seed=3), tmp_path / "cmu_like.bvh")


def test_import_refuses_a_mapping_that_leaves_out_most_of_the_body(tmp_path: Path, capsys) -> None:
    """Issue 12: ``import cmu_01_01.bvh --skeleton bandai`` mapped hip, spine, neck only and reported 'met'."""
    f = _cmu_like(tmp_path)
    assert main(["import", str(f), "--skeleton", "bandai"]) == 1
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "cmu_like.bvh" in err
    assert "maps only 3 of the 15 joints" in err and "right_shoulder (UpperArm_R)" in err and "left_ankle" in err
    assert "--partial" in err
    assert main(["import", "--json", str(f), "--skeleton", "bandai", "--partial"]) == 0
    data = json.loads(capsys.readouterr().out)["captures"][0]
    assert "right_elbow" in data["unmapped"] and "hip" not in data["unmapped"]
    assert main(["import", str(f), "--skeleton", "bandai", "--partial", "--summary"]) == 0
    assert "partial mapping: 12 joints not mapped" in capsys.readouterr().out
    assert main(["export-bvh", str(f), "--skeleton", "bandai", "-o", str(tmp_path / "x.bvh")]) == 1
    assert "maps only 3" in capsys.readouterr().err


def test_import_frame_count_mismatch_refused_unless_lenient(clips: list[Path], tmp_path: Path, capsys) -> None:
    """Issue 13 item 7: a frame count that disagrees with the data was read with only a Python warning."""
    text = clips[0].read_text()
    frames = read_bvh(clips[0]).n_frames
    short = tmp_path / "short.bvh"
    short.write_text(text.replace(f"Frames: {frames}", f"Frames: {frames + 5}"))
    assert main(["import", str(short)]) == 1
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith(f"motive: {short}:") and "--lenient" in err
    assert "strict=False" not in err and "Warning" not in err
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # nothing through Python's warnings
        assert main(["import", "--summary", str(short), "--lenient"]) == 0
    out, err = capsys.readouterr()
    assert err.count("\n") == 1 and err.startswith(f"motive: warning: {short}:") and f"{frames} complete frames" in err
    assert f"{frames} frames" in out
    assert main(["import", "--json", str(short), "--lenient"]) == 0
    assert "complete frames" in json.loads(capsys.readouterr().out)["captures"][0]["warnings"][0]
    assert main(["export-bvh", str(short), "-o", str(tmp_path / "y.bvh")]) == 1
    assert "--lenient" in capsys.readouterr().err
    assert main(["export-bvh", str(short), "--lenient", "-o", str(tmp_path / "y.bvh")]) == 0
