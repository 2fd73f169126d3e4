"""3D keypoint files on the command line: ``classify``, ``find``, ``import``, ``plot``, ``batch`` with
``--skeleton PRESET|MAPPING`` and ``--rate HZ``; every bad file is one ``motive:`` line."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from test_mocap_keypoints import TIMES, kinect_points, write_csv

from motive.cli import main


@pytest.fixture()
def raise_csv(tmp_path: Path) -> Path:
    """A right-hand raise in the Kinect SDK's column naming (``Timestamp`` in ms, ``HipCenterX``...)."""
    return write_csv(tmp_path / "raise.csv", kinect_points())


def _one_error_line(capsys) -> str:
    err = capsys.readouterr().err
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert len(lines) == 1 and lines[0].startswith("motive: "), err
    assert "Traceback" not in err
    return lines[0]


def test_classify_kinect_sdk_csv_with_skeleton_kinect_v1(raise_csv, capsys) -> None:
    assert raise_csv.read_text().startswith("Timestamp,HipCenterX,HipCenterY,HipCenterZ,SpineX")
    assert main(["classify", str(raise_csv), "--skeleton", "kinect-v1"]) == 0
    out = capsys.readouterr().out
    assert out.split(":", 1)[1].strip().startswith("raise_right_hand"), out


def test_classify_json_says_keypoints_dropped_frames_and_unknown_twist(tmp_path, capsys) -> None:
    pts = kinect_points()
    pts[5] = 0.0
    f = write_csv(tmp_path / "lost.csv", pts)
    assert main(["classify", str(f), "--json"]) == 0
    cap = capsys.readouterr()
    data = json.loads(cap.out)
    assert data["source"] == "keypoints" and data["dropped_frames"] == 1
    assert set(data["unknown_twist"]) == {"right_wrist", "left_wrist", "right_ankle", "left_ankle"}
    assert data["matches"][0]["class"] == "raise_right_hand"
    warns = [ln for ln in cap.err.splitlines() if ln.strip() and not ln.startswith("motive: note: ")]
    assert warns == [f"motive: warning: {f}: dropped 1 of {len(TIMES)} frames: 1 where the skeleton was lost "
                     "(every point zero or NaN)"]
    assert cap.err.count("motive: note: ") == 1  # the classes come from the shipped files: no library yet


def test_non_increasing_times_one_line_with_the_remedy_then_rate_reads_it(tmp_path, capsys) -> None:
    t = TIMES.copy()
    t[40] = t[38]
    f = write_csv(tmp_path / "back.csv", kinect_points(), times=t)
    assert main(["classify", str(f)]) == 1
    line = _one_error_line(capsys)
    assert f"{f}: line 42: time" in line and "does not increase" in line and "--rate HZ" in line
    assert main(["classify", str(f), "--rate", "30"]) == 0
    assert "raise_right_hand" in capsys.readouterr().out


@pytest.mark.parametrize("rate, match", [("abc", "--rate: not a number: 'abc'"), ("-3", "positive"),
                                         ("0", "positive"), ("inf", "positive"), ("20000", "above 10000 Hz")])
def test_bad_rate_is_one_line(raise_csv, capsys, rate, match) -> None:
    assert main(["classify", str(raise_csv), "--rate", rate]) == 1
    assert match in _one_error_line(capsys)


@pytest.mark.parametrize("text, match", [
    ("", "empty file"),
    ("Timestamp,HipCenterX,HipCenterY\n0,1,2\n", "no point columns"),
    ("Timestamp,HipCenterX,HipCenterY,HipCenterZ\n0,1,x,2\n", "line 2, column 'HipCenterY': not a number: 'x'"),
])
def test_bad_csv_is_one_line_naming_the_file(tmp_path, capsys, text, match) -> None:
    f = tmp_path / "bad.csv"
    f.write_text(text)
    assert main(["classify", str(f)]) == 1
    line = _one_error_line(capsys)
    assert line.startswith(f"motive: {f}: ") and match in line


def test_missing_joint_column_names_it_with_did_you_mean(tmp_path, capsys) -> None:
    from test_mocap_keypoints import K1

    names = tuple("ElbowRigth" if n == "ElbowRight" else n for n in K1.names)
    f = write_csv(tmp_path / "typo.csv", kinect_points(), names=names)
    assert main(["classify", str(f), "--skeleton", "kinect-v1"]) == 1
    line = _one_error_line(capsys)
    assert "no columns point 'ElbowRight' (ElbowRightX" in line and "did you mean 'ElbowRigth'?" in line


def test_find_spans_in_a_keypoint_file(raise_csv, capsys) -> None:
    assert main(["find", "raise_right_hand", str(raise_csv), "--skeleton", "kinect-v1"]) == 0
    assert "raise_right_hand" in capsys.readouterr().out


def test_import_fits_a_keypoint_file(raise_csv, capsys) -> None:
    assert main(["import", str(raise_csv), "--skeleton", "kinect-v1", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)["captures"][0]
    assert d["skeleton"] == "kinect-v1" and d["frames"] == len(TIMES) and d["fit"]["ok"]
    assert "right_wrist" in d["unknown_twist"] and d["dropped_frames"] == 0


def test_plot_a_keypoint_file(raise_csv, tmp_path, capsys) -> None:
    pytest.importorskip("matplotlib")
    out = tmp_path / "p.png"
    assert main(["plot", str(raise_csv), "-o", str(out)]) == 0
    assert out.stat().st_size > 0


def test_batch_classify_keypoint_files(raise_csv, tmp_path, capsys) -> None:
    bad = tmp_path / "empty.csv"
    bad.write_text("")
    out = tmp_path / "r.jsonl"
    main(["batch", "classify", str(raise_csv), str(bad), "--jsonl", str(out), "--workers", "1", "--rate", "30"])
    rows = {Path(r["file"]).name: r for r in map(json.loads, out.read_text().splitlines())}
    assert rows["raise.csv"]["ok"], rows["raise.csv"]
    assert "raise_right_hand" in json.dumps(rows["raise.csv"]["result"])
    assert not rows["empty.csv"]["ok"] and rows["empty.csv"]["error"].endswith("empty.csv: empty file")


def test_npy_with_user_mapping_on_the_command_line(tmp_path, capsys) -> None:
    from test_mocap_keypoints import K1, K1_JOINT

    np.save(tmp_path / "a.npy", kinect_points())
    m = tmp_path / "m.json"
    m.write_text(json.dumps({"name": "mine", "points": list(K1.names), "joints": {K1_JOINT[n]: n for n in K1.names}}))
    assert main(["classify", str(tmp_path / "a.npy"), "--skeleton", str(m)]) == 0
    assert "raise_right_hand" in capsys.readouterr().out


def test_view_and_render_resolve_a_keypoint_file(raise_csv) -> None:
    """What ``view`` and ``render`` play (their window and renderer need open3d, absent here): the file read once,
    in place, with the trajectory kept for ``--matches`` / ``--spans``."""
    import argparse

    from motive.commands._capture import read_trajectory
    from motive.commands._resolve import resolve_movement

    args = argparse.Namespace(skeleton="kinect-v1", rate_hz=None, partial=False, lenient=False, initial=None)
    r = resolve_movement(str(raise_csv), args)
    assert r.source == "bvh" and r.movement is None
    t = r.trajectory(30.0)
    assert t.positions.shape == (len(TIMES), 20, 3)
    assert np.allclose(t.positions[:, 0], t.positions[0, 0])  # played in place
    assert read_trajectory(raise_csv, args, r.bvh) is r.bvh  # not read again


def test_export_bvh_of_a_keypoint_file_classifies_the_same(raise_csv, tmp_path, capsys) -> None:
    out = tmp_path / "o.bvh"
    assert main(["export-bvh", str(raise_csv), "-o", str(out)]) == 0
    assert "3D keypoints, skeleton kinect-v1" in capsys.readouterr().out
    assert main(["classify", str(out)]) == 0
    assert capsys.readouterr().out.split(":", 1)[1].strip().startswith("raise_right_hand")


def test_capture_kind_one_place_by_suffix_and_content(tmp_path, raise_csv, capsys) -> None:
    from test_mocap_synth import example_capture

    from motive.commands._capture import capture_kind
    from motive.mocap import write_bvh

    bvh_txt = write_bvh(example_capture(), tmp_path / "clip.txt")
    assert capture_kind(bvh_txt) == "bvh"  # a .txt that holds a BVH is read as one
    assert capture_kind(raise_csv) == "keypoints" and capture_kind(tmp_path / "x.npz") == "keypoints"
    assert capture_kind(tmp_path / "x.toml") is None
    assert main(["classify", str(bvh_txt)]) == 0
    assert capsys.readouterr().out.startswith(f"{bvh_txt}: ")


def test_render_a_keypoint_file_with_its_matches(raise_csv, tmp_path, capsys) -> None:
    try:
        import open3d  # noqa: F401
    except Exception:  # noqa: BLE001 - missing, or a system library it needs is missing
        pytest.skip("open3d does not import here")
    out = tmp_path / "m.png"
    assert main(["render", str(raise_csv), "--matches", "-o", str(out), "--size", "160x120"]) == 0
    assert out.stat().st_size > 0 and "raise still" in capsys.readouterr().out


@pytest.mark.parametrize("command", ["import", "classify"])
@pytest.mark.parametrize("rate", ["1e-300", "1e-12"])
def test_review_05_tiny_rate_is_one_line_naming_the_file_and_rate(raise_csv, capsys, command, rate) -> None:
    assert main([command, str(raise_csv), "--skeleton", "kinect-v1", "--rate", rate]) == 1
    line = _one_error_line(capsys)
    assert f"{raise_csv}: --rate {float(rate):g} Hz is below 1e-06 Hz" in line and "above the maximum" in line


def test_review_06_epoch_seconds_import(tmp_path, capsys) -> None:
    f = write_csv(tmp_path / "epoch.csv", kinect_points(), TIMES + 1.7e9, time_name="time", scale=1.0)
    assert main(["import", str(f), "--skeleton", "kinect-v1", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)["captures"][0]
    assert d["frames"] == len(TIMES) and d["fit"]["ok"]


def test_review_07_export_bvh_of_a_file_at_the_minimum_frame_time(tmp_path, capsys) -> None:
    pts = kinect_points()[:40]
    t = np.arange(40) * 1e-4 * (1 - 5e-10)
    f = write_csv(tmp_path / "fast.csv", pts, t, time_name="time", scale=1.0)
    f.write_text("\n".join([f.read_text().splitlines()[0]] + [",".join([repr(float(t[i]))] + ln.split(",")[1:])
                                                                 for i, ln in enumerate(f.read_text().splitlines()[1:])]) + "\n")
    out = tmp_path / "fast.bvh"
    assert main(["export-bvh", str(f), "-o", str(out), "--skeleton", "kinect-v1"]) == 0, capsys.readouterr().err
    assert "Frame Time: 0.0001" in out.read_text()


def test_batch_pattern_finds_keypoint_files_in_a_folder(tmp_path, capsys) -> None:
    """Issue 20: a folder search found only *.bvh; --pattern takes a dataset's keypoint files and leaves its README."""
    data = tmp_path / "data"
    (data / "s01").mkdir(parents=True)
    write_csv(data / "s01" / "a01_skeleton.CSV", kinect_points())
    (data / "README.csv").write_text("not, a, capture\n")
    out = tmp_path / "r.jsonl"
    assert main(["batch", "classify", str(data), "--pattern", "*_skeleton.csv", "--jsonl", str(out), "--workers", "1",
                 "--rate", "30"]) == 0
    rows = [json.loads(r) for r in out.read_text().splitlines()]
    assert [Path(r["file"]).name for r in rows] == ["a01_skeleton.CSV"] and rows[0]["ok"]
    assert "raise_right_hand" in rows[0]["result"]["classes"]
    # the default still searches for BVH files, and says how to take keypoints
    assert main(["batch", "classify", str(data), "--jsonl", str(out)]) == 1
    line = _one_error_line(capsys)
    assert "searched every folder below for *.bvh files" in line and "--pattern" in line
    assert main(["batch", "classify", str(data), "--pattern", "*.xyz", "--jsonl", str(out)]) == 1
    assert "for *.xyz files" in _one_error_line(capsys)
    assert main(["batch", "classify", str(data), "--pattern", "s01/*.csv", "--jsonl", str(out)]) == 1
    assert "without a folder" in _one_error_line(capsys)
