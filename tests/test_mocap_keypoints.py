"""3D keypoint files as captures (issue 20, point 1; issue 23's time-stamp check): formats, presets, time, errors."""

from __future__ import annotations

import os
import re
import warnings
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from motive import axis, linear, quat, simple, super_movement
from motive import rotation as R
from motive.body import default_body
from motive.kinematics import sample
from motive.mocap import (
    KEYPOINT_PRESETS,
    KeypointError,
    KeypointTrajectory,
    KeypointWarning,
    load_capture,
    load_trajectory,
    read_keypoint_positions,
    read_keypoints,
    retarget_bvh,
)
from motive.mocap.keypoints import MAX_POINT_FRAMES, MIN_FRAME_TIME, MSR_ORDER
from motive.resources import LIBRARY_DIR

ROOT = Path(__file__).resolve().parents[1]
DATA = Path(os.environ.get("MOTIVE_SHARED_DATA") or ROOT.parent / "shared" / "data")
BODY = default_body()
K1 = KEYPOINT_PRESETS["kinect-v1"]

#: kinect-v1 point -> motive joint (the preset's own mapping, inverted)
K1_JOINT = {v[0]: k for k, v in K1.mapping.joints.items()}


def _raise(angle: float = 2.8) -> np.ndarray:
    """The default body raising its right arm forward and up, sampled at 30 Hz: ``(times, positions (T, J, 3))``."""
    mv = super_movement({"right_shoulder": [simple(quat(angle, axis(-1, 0, 0)), linear(), 1.5)]})
    times = np.arange(0.0, 3.0, 1 / 30)
    return times, sample(mv, BODY, times).positions


TIMES, TRUTH = _raise()


def camera(p: np.ndarray, tilt_deg: float = 15.0) -> np.ndarray:
    """Body-frame positions as a Kinect sees them: the subject facing the camera (``-z``), 2.5 m away, the
    camera looking down by ``tilt_deg`` (right-handed, ``y`` up, ``z`` away from the camera)."""
    c = p.copy()
    c[..., 0] *= -1.0
    c[..., 2] *= -1.0
    c = R.rotate(R.quat(np.radians(tilt_deg), np.array([1.0, 0.0, 0.0])), c)
    return c + np.array([0.1, -0.3, 2.5])


def kinect_points(p: np.ndarray = TRUTH) -> np.ndarray:
    """``(T, 20, 3)`` in kinect-v1 order, camera space."""
    c = camera(p)
    return c[:, [BODY.index(K1_JOINT[n]) for n in K1.names]]


def write_csv(path: Path, pts: np.ndarray, times: np.ndarray | None = TIMES, time_name: str = "Timestamp",
              scale: float = 1000.0, names: tuple[str, ...] = K1.names) -> Path:
    head = ([time_name] if times is not None else []) + [f"{n}{a}" for n in names for a in "XYZ"]
    lines = [",".join(head)]
    for i in range(len(pts)):
        cells = ([f"{times[i] * scale:.6f}"] if times is not None else []) + [f"{x:.6f}" for x in pts[i].ravel()]
        lines.append(",".join(cells))
    path.write_text("\n".join(lines) + "\n")
    return path


def set_cell(path: Path, line: int, column: int, cell: str) -> Path:
    """Replace one cell of a CSV file (``line`` 0 is the header) and write it back."""
    lines = path.read_text().splitlines()
    cells = lines[line].split(",")
    cells[column] = cell
    lines[line] = ",".join(cells)
    path.write_text("\n".join(lines) + "\n")
    return path


def _err(traj, truth: np.ndarray = TRUTH) -> float:
    """Largest distance of a joint from the truth (both with the base at the same place at frame 0)."""
    a = traj.positions - traj.positions[:1, :1]
    b = truth[: len(a)] - truth[:1, :1]
    return float(np.abs(a - b).max())


@pytest.fixture(scope="module")
def rec():
    from motive.recognition import Recogniser

    return Recogniser(LIBRARY_DIR)


# -------------------------------------------------------------------------- formats

def test_kinect_v1_csv_raise_classifies_back_as_the_raise(tmp_path, rec) -> None:
    f = write_csv(tmp_path / "raise.csv", kinect_points())
    traj = read_keypoints(f, "kinect-v1")
    assert isinstance(traj, KeypointTrajectory)
    assert len(traj.times) == len(TIMES) and np.allclose(np.diff(traj.times), 1 / 30, atol=1e-6)
    assert _err(traj) < 0.01  # the camera's tilt and facing undone
    assert str(rec.classify(traj)).split(",")[0].strip() == "raise_right_hand"


def test_csv_detects_the_skeleton_and_reads_seconds_or_milliseconds(tmp_path) -> None:
    ms = read_keypoints(write_csv(tmp_path / "ms.csv", kinect_points(), time_name="time_ms"))
    s = read_keypoints(write_csv(tmp_path / "s.csv", kinect_points(), time_name="time", scale=1.0))
    bare = read_keypoints(write_csv(tmp_path / "none.csv", kinect_points(), times=None))  # 30 Hz by default
    for t in (ms, s, bare):
        assert t.retargeted.skeleton == "kinect-v1"
        assert np.allclose(t.times, TIMES, atol=1e-6)
        assert _err(t) < 0.01


def test_csv_column_spellings_and_extra_columns(tmp_path) -> None:
    pts = kinect_points()
    names = [f"{n.lower()}_{a}" for n in K1.names for a in "xyz"]
    lines = [";".join(["frame", "t", *names, "quality"])]
    for i in range(len(pts)):
        lines.append(";".join([str(i), f"{TIMES[i]:.6f}", *(f"{x:.6f}" for x in pts[i].ravel()), "1"]))
    f = tmp_path / "semi.csv"
    f.write_text("\n".join(lines))
    assert _err(read_keypoints(f)) < 0.01


@pytest.mark.parametrize("layout", ["rows", "time-rows"])
def test_whitespace_tables_with_a_declared_layout(tmp_path, layout) -> None:
    pts = kinect_points()
    rows = [(f"{TIMES[i]:.6f} " if layout == "time-rows" else "") + " ".join(f"{x:.6f}" for x in pts[i].ravel())
            for i in range(len(pts))]
    f = tmp_path / "t.txt"
    f.write_text(f"# layout: {layout}\n" + "\n".join(rows))
    t = read_keypoints(f, "kinect-v1")
    assert _err(t) < 0.01 and np.allclose(t.times, TIMES, atol=1e-6)


def test_msr_action3d_layout_joint_order_and_rate(tmp_path) -> None:
    pts = kinect_points()
    order = [K1.names.index(n) for n in MSR_ORDER]
    lines = [" ".join(f"{x:.6f}" for x in pts[i, j]) + " 1.000000" for i in range(len(pts)) for j in order]
    f = tmp_path / "a01_s01_e01_skeleton3D.txt"
    f.write_text("\n".join(lines))
    t = read_keypoints(f)
    assert np.allclose(np.diff(t.times), 1 / 15)  # the layout's 15 Hz
    # at 15 Hz the same frames span twice the time: compare positions frame by frame
    a = t.positions - t.positions[:1, :1]
    assert np.abs(a - (TRUTH - TRUTH[:1, :1])).max() < 0.01


def test_utkinect_layout_frame_numbers_and_repeats(tmp_path) -> None:
    pts = kinect_points()
    frames = 2 * np.arange(len(pts)) + 100  # video frames at 30 Hz, every other one
    lines = [f"{frames[i]} " + " ".join(f"{x:.6f}" for x in pts[i].ravel()) for i in range(len(pts))]
    lines.insert(11, lines[10])  # a repeated frame number: the same video frame
    f = tmp_path / "joints_s01_e01.txt"
    f.write_text("\n".join(lines))
    with pytest.warns(KeypointWarning, match="1 repeating"):
        t = read_keypoints(f)
    assert t.dropped_frames == 1
    assert np.allclose(np.diff(t.times), 2 / 30)
    a = t.positions - t.positions[:1, :1]
    assert np.abs(a - (TRUTH - TRUTH[:1, :1])).max() < 0.01


def test_npy_and_npz_arrays(tmp_path) -> None:
    pts = kinect_points()
    np.save(tmp_path / "a.npy", pts)
    np.savez(tmp_path / "b.npz", positions=pts, times=TIMES, joints=np.array(K1.names))
    np.savez(tmp_path / "c.npz", pts)
    for name in ("a.npy", "b.npz", "c.npz"):
        t = read_keypoints(tmp_path / name)
        assert t.retargeted.skeleton == "kinect-v1" and _err(t) < 0.01, name


def test_load_trajectory_and_load_capture_take_keypoint_files(tmp_path) -> None:
    f = write_csv(tmp_path / "raise.csv", kinect_points())
    t = load_trajectory(f, "kinect-v1")
    assert isinstance(t, KeypointTrajectory) and _err(t) < 0.01
    c = load_capture(f, report=False)
    assert c.retargeted.skeleton == "kinect-v1"
    assert c.report.frames == len(TIMES)
    assert c.to_dict()["unknown_twist"] == list(c.retargeted.unknown_twist)


# -------------------------------------------------------------------------- presets


def _synthetic(preset: str) -> np.ndarray:
    """Points of ``preset`` from the default body's sampled positions (camera space)."""
    p = KEYPOINT_PRESETS[preset]
    c = camera(TRUTH)
    j = {k: c[:, BODY.index(k)] for k in BODY.joints}
    side = camera(np.tile(np.array([1.0, 0.0, 0.0]), (len(TRUTH), 1))) - camera(np.zeros((len(TRUTH), 3)))
    out = {}
    inv = {v[0]: k for k, v in p.mapping.joints.items()}
    for n in p.names:
        if n in inv:
            out[n] = j[inv[n]]
    for n in p.names:  # points the mapping reaches only through derived points, or not at all
        if n in out:
            continue
        ln = n.lower()
        s = 1.0 if ln.startswith(("left", "l")) and not ln.startswith("lower") else -1.0
        if "hip" in ln:
            out[n] = j[("left" if s > 0 else "right") + "_hip"]
        elif "shoulder" in ln:
            out[n] = j[("left" if s > 0 else "right") + "_shoulder"]
        elif "ear" in ln or "eye" in ln or "mouth" in ln:
            out[n] = j["head"] + s * 0.07 * side
        elif "pinky" in ln or "index" in ln and "foot" not in ln or "thumb" in ln or "tip" in ln:
            hand = ("left" if s > 0 else "right") + "_hand"
            out[n] = j[hand] + (0.02 if "index" in ln else -0.02) * side
        elif "heel" in ln:
            out[n] = j[("left" if s > 0 else "right") + "_ankle"]
        else:  # nose, neck (kinect-v2's, above the shoulders' centre)
            out[n] = j["head"]
    assert set(out) == set(p.names), set(p.names) - set(out)
    return np.stack([out[n] for n in p.names], axis=1)


@pytest.mark.parametrize("preset", list(KEYPOINT_PRESETS))
def test_each_preset_reads_a_raise_back(tmp_path, rec, preset) -> None:
    pts = _synthetic(preset)
    f = write_csv(tmp_path / f"{preset}.csv", pts, names=KEYPOINT_PRESETS[preset].names)
    t = read_keypoints(f, preset)
    j = BODY.index
    rw, head = t.positions[:, j("right_wrist")], t.positions[:, j("head")]
    assert rw[-1, 1] > head[-1, 1]  # the right hand ends above the head
    assert rw[-1, 2] > t.positions[-1, j("right_shoulder"), 2] - 0.05  # in front, not behind
    assert t.positions[-1, j("left_wrist"), 1] < t.positions[-1, j("left_shoulder"), 1] - 0.3  # the left stays down
    assert "raise_right_hand" in str(rec.classify(t)), preset
    np.save(tmp_path / f"{preset}.npy", pts)
    if len([p for p in KEYPOINT_PRESETS.values() if len(p.names) == len(KEYPOINT_PRESETS[preset].names)]) == 1:
        assert read_keypoints(tmp_path / f"{preset}.npy").retargeted.skeleton == preset
    else:  # 17 points: coco-17 or h36m-17, the file cannot say
        with pytest.raises(KeypointError, match="give --skeleton"):
            read_keypoints(tmp_path / f"{preset}.npy")
        assert _err(read_keypoints(tmp_path / f"{preset}.npy", preset)) < 0.5


def test_unknown_twist_is_marked_not_invented(tmp_path) -> None:
    k = read_keypoints(write_csv(tmp_path / "k.csv", kinect_points()))
    assert set(k.unknown_twist) == {"right_wrist", "left_wrist", "right_ankle", "left_ankle"}
    assert k.retargeted.unknown_twist == k.unknown_twist
    coco = read_keypoints(write_csv(tmp_path / "c.csv", _synthetic("coco-17"), names=KEYPOINT_PRESETS["coco-17"].names),
                          "coco-17")
    assert {"right_wrist", "left_wrist", "right_ankle", "left_ankle"} <= set(coco.unknown_twist)
    # a wrist with no hand point is carried by its forearm: identity local orientation, a placeholder
    assert np.allclose(np.abs(coco.local[:, BODY.index("right_wrist"), 0]), 1.0)


def test_bvh_retargeting_has_no_unknown_twist() -> None:
    from test_mocap_synth import example_capture

    r = retarget_bvh(example_capture())
    assert r.unknown_twist == () and r.dropped_frames == 0


def test_user_mapping_file_with_point_order(tmp_path) -> None:
    pts = kinect_points()
    names = [f"p{i}" for i in range(20)]
    m = tmp_path / "m.toml"
    lines = ['name = "mine"', f"points = {names!r}".replace("'", '"'), "[joints]"]
    lines += [f'{K1_JOINT[n]} = "p{i}"' for i, n in enumerate(K1.names)]
    m.write_text("\n".join(lines))
    np.save(tmp_path / "a.npy", pts)
    t = read_keypoints(tmp_path / "a.npy", m)
    assert t.retargeted.skeleton == "mine" and _err(t) < 0.01
    with pytest.raises(KeypointError, match="no such mapping file"):
        read_keypoints(tmp_path / "a.npy", tmp_path / "missing.toml")


# -------------------------------------------------------------------------- time


def test_irregular_times_are_resampled_at_the_median_rate(tmp_path) -> None:
    rng = np.random.default_rng(3)
    t = TIMES + rng.uniform(-0.008, 0.008, len(TIMES))
    t[0] = 0.0
    t = np.sort(t)
    # the points at the irregular times: the truth sampled there
    mv = super_movement({"right_shoulder": [simple(quat(2.8, axis(-1, 0, 0)), linear(), 1.5)]})
    truth_t = sample(mv, BODY, t).positions
    f = write_csv(tmp_path / "irr.csv", kinect_points(truth_t), times=t, time_name="time", scale=1.0)
    kp = read_keypoint_positions(f)
    assert kp.rate == pytest.approx(1.0 / np.median(np.diff(t)), rel=1e-4)
    assert np.allclose(np.diff(kp.times), 1.0 / kp.rate)
    traj = read_keypoints(f)
    regular = sample(mv, BODY, traj.times).positions
    assert _err(traj, regular) < 0.02


def test_lost_frames_are_dropped_and_counted(tmp_path) -> None:
    pts = kinect_points()
    pts[10] = 0.0  # the tracker lost the skeleton: all zeros
    pts[20:23] = np.nan  # or NaN
    pts[40, 3] = np.nan  # one point lost: the frame cannot be used either
    f = write_csv(tmp_path / "lost.csv", pts)
    f.write_text(f.read_text().replace("nan", ""))  # an empty cell is a lost point too
    with pytest.warns(KeypointWarning, match=r"dropped 5 of 90 frames: 5 where the skeleton was lost"):
        t = read_keypoints(f)
    assert t.dropped_frames == 5 and t.retargeted.dropped_frames == 5
    assert len(t.times) == len(TIMES)  # the gaps interpolated on the regular grid
    assert _err(t) < 0.03


def test_finding_03_keypoint_times_not_increasing_refused_with_row_and_remedy(tmp_path) -> None:
    t = TIMES.copy()
    t[30] = t[29]
    f = write_csv(tmp_path / "same.csv", kinect_points(), times=t)
    with pytest.raises(KeypointError, match=r"same\.csv: line 32: time .* does not increase.*--rate HZ"):
        read_keypoints(f)
    t[30] = t[28]
    with pytest.raises(KeypointError, match="line 32"):
        read_keypoints(write_csv(tmp_path / "back.csv", kinect_points(), times=t))
    assert len(read_keypoints(f, rate=30).times) == len(TIMES)  # --rate ignores the file's times


def test_finding_03_keypoint_min_frame_time_1e_4_accepted_below_refused(tmp_path) -> None:
    assert MIN_FRAME_TIME == 1e-4
    pts = kinect_points()[:20]
    ok = write_csv(tmp_path / "ok.csv", pts, times=np.arange(20) * MIN_FRAME_TIME, time_name="time", scale=1.0)
    assert len(read_keypoint_positions(ok).times) == 20
    bad_t = np.arange(20) * MIN_FRAME_TIME
    bad_t[5:] -= 0.2 * MIN_FRAME_TIME
    bad = write_csv(tmp_path / "bad.csv", pts, times=bad_t, time_name="time", scale=1.0)
    with pytest.raises(KeypointError, match=r"bad\.csv: line 7: .*below the minimum of 0\.0001 s.*--rate HZ"):
        read_keypoint_positions(bad)
    with pytest.raises(KeypointError, match="above 10000 Hz"):
        read_keypoint_positions(ok, rate=1.2 / MIN_FRAME_TIME)
    assert len(read_keypoint_positions(ok, rate=1.0 / MIN_FRAME_TIME).times) == 20


# -------------------------------------------------------------------------- limits


def test_max_joint_frames_at_the_limit_accepted_over_refused(tmp_path) -> None:
    assert MAX_POINT_FRAMES == 2_000_000
    frames = MAX_POINT_FRAMES // 20
    pts = np.tile(kinect_points()[:1], (frames, 1, 1))
    np.save(tmp_path / "at.npy", pts)
    kp = read_keypoint_positions(tmp_path / "at.npy", rate=30)
    assert kp.positions.shape == (frames, 22 - 2, 3)
    del pts, kp
    # over: refused from the header, before the data are read (the file holds none)
    head = tmp_path / "over.npy"
    with open(head, "wb") as fh:
        np.lib.format.write_array_header_1_0(fh, {"descr": "<f8", "fortran_order": False, "shape": (frames + 1, 20, 3)})
    with pytest.raises(KeypointError, match="MAX_POINT_FRAMES"):
        read_keypoint_positions(head)


def test_resampled_grid_over_the_limit_refused(tmp_path) -> None:
    pts = kinect_points()[:4]
    f = write_csv(tmp_path / "far.csv", pts, times=np.array([0.0, 1e-3, 2e-3, 1e5]), time_name="time", scale=1.0)
    with pytest.raises(KeypointError, match="MAX_POINT_FRAMES"):
        read_keypoint_positions(f)


# -------------------------------------------------------------------------- errors


@pytest.mark.parametrize("text, match", [
    ("", "empty file"),
    ("Timestamp,HipCenterX,HipCenterY,HipCenterZ\n", "no frames after the header"),
    ("a,b,c\n1,2,3\n", "no point columns"),
])
def test_empty_and_headerless_csv(tmp_path, text, match) -> None:
    f = tmp_path / "e.csv"
    f.write_text(text)
    with pytest.raises(KeypointError, match=match):
        read_keypoints(f)


def test_missing_joint_column_named_with_did_you_mean(tmp_path) -> None:
    names = tuple("ShoulderLft" if n == "ShoulderLeft" else n for n in K1.names)
    f = write_csv(tmp_path / "typo.csv", kinect_points(), names=names)
    with pytest.raises(KeypointError, match=r"typo\.csv: line 1: no columns point 'ShoulderLeft' \(ShoulderLeftX.*"
                                            r"left_shoulder.*did you mean 'ShoulderLft'\?"):
        read_keypoints(f, "kinect-v1")


def test_non_numeric_cell_names_line_and_column(tmp_path) -> None:
    f = set_cell(write_csv(tmp_path / "x.csv", kinect_points()), 5, 7, "oops")
    with pytest.raises(KeypointError, match=r"x\.csv: line 6, column 'ShoulderCenterX': not a number: 'oops'"):
        read_keypoints(f)
    set_cell(f, 5, 7, "inf")
    with pytest.raises(KeypointError, match=r"line 6, column 'ShoulderCenterX': inf is not a finite number"):
        read_keypoints(f)


def test_row_with_the_wrong_number_of_cells(tmp_path) -> None:
    f = write_csv(tmp_path / "w.csv", kinect_points())
    lines = f.read_text().splitlines()
    lines[3] += ",1"
    f.write_text("\n".join(lines))
    with pytest.raises(KeypointError, match=r"line 4: 62 cells, the header names 61"):
        read_keypoints(f)


def test_nan_only_recording_refused(tmp_path) -> None:
    np.save(tmp_path / "n.npy", np.full((10, 20, 3), np.nan))
    with pytest.raises(KeypointError, match="all 10 frames are lost"):
        read_keypoints(tmp_path / "n.npy")


@pytest.mark.parametrize("arr, match", [
    (np.zeros((10, 20, 2)), r"shape \(10, 20, 2\).*\(frames, points, 3\)"),
    (np.zeros((10, 60)), "shape"),
    (np.zeros((0, 20, 3)), "no frames"),
    (np.array([[["a", "b", "c"]] * 20] * 3), "numbers are needed"),
])
def test_wrong_shapes_and_dtypes(tmp_path, arr, match) -> None:
    np.save(tmp_path / "s.npy", arr)
    with pytest.raises(KeypointError, match=match):
        read_keypoints(tmp_path / "s.npy")


def test_object_arrays_are_never_unpickled(tmp_path) -> None:
    obj = np.empty((2, 20, 3), dtype=object)
    obj[...] = 1.0
    np.save(tmp_path / "o.npy", obj, allow_pickle=True)
    with pytest.raises(KeypointError, match="dtype object"):
        read_keypoints(tmp_path / "o.npy")
    np.savez(tmp_path / "o.npz", positions=obj)
    with pytest.raises(KeypointError, match="o.npz"):
        read_keypoints(tmp_path / "o.npz")


def test_unknown_skeleton_and_layout(tmp_path) -> None:
    f = write_csv(tmp_path / "k.csv", kinect_points())
    with pytest.raises(KeypointError, match="did you mean 'kinect-v1'"):
        read_keypoints(f, "kinectv1")
    g = tmp_path / "t.txt"
    g.write_text("# layout: columns\n1 2 3\n")
    with pytest.raises(KeypointError, match=r"t\.txt: line 1: unknown layout 'columns'"):
        read_keypoints(g)
    g.write_text("1 2 3 4 5\n")
    with pytest.raises(KeypointError, match="declare it"):
        read_keypoints(g)


def test_not_utf8_text_and_bad_archive(tmp_path) -> None:
    f = tmp_path / "b.csv"
    f.write_bytes(b"Timestamp,HipCenterX,HipCenterY,HipCenterZ\n\xff\xfe\n")
    with pytest.raises(KeypointError, match="line 2: not UTF-8"):
        read_keypoints(f)
    z = tmp_path / "z.npz"
    z.write_bytes(b"PK\x03\x04 not really")
    with pytest.raises(KeypointError, match="z.npz"):
        read_keypoints(z)


# -------------------------------------------------------------------------- fuzz


def _small_csv() -> str:
    pts = kinect_points()[::6]
    head = ["Timestamp"] + [f"{n}{a}" for n in K1.names for a in "XYZ"]
    rows = [",".join([f"{TIMES[::6][i] * 1000:.1f}", *(f"{x:.4f}" for x in pts[i].ravel())]) for i in range(len(pts))]
    return "\n".join([",".join(head), *rows]) + "\n"


SMALL = _small_csv()


@st.composite
def _mutated(draw) -> bytes:
    data = bytearray(SMALL.encode())
    lines = SMALL.splitlines(keepends=True)
    kind = draw(st.sampled_from(["flip", "truncate", "delete", "duplicate", "swap", "cell", "number"]))
    if kind == "flip":
        for _ in range(draw(st.integers(1, 8))):
            i = draw(st.integers(0, len(data) - 1))
            data[i] = draw(st.integers(0, 255))
        return bytes(data)
    if kind == "truncate":
        return bytes(data[: draw(st.integers(0, len(data)))])
    i = draw(st.integers(0, len(lines) - 1))
    if kind == "delete":
        del lines[i]
    elif kind == "duplicate":
        lines.insert(i, lines[i])
    elif kind == "swap":
        j = draw(st.integers(0, len(lines) - 1))
        lines[i], lines[j] = lines[j], lines[i]
    else:
        cells = lines[i].rstrip("\n").split(",")
        c = draw(st.integers(0, len(cells) - 1))
        cells[c] = draw(st.sampled_from(["", "nan", "inf", "-1e308", "1e400", "x", "0", "1e6", "1e7", "\"", "1,2"])
                        if kind == "cell" else st.floats(allow_nan=True, allow_infinity=True).map(repr))
        lines[i] = ",".join(cells) + "\n"
    return "".join(lines).encode()


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(_mutated())
def test_fuzz_mutated_csv_ends_in_a_motive_error_or_a_correct_result(tmp_path, data) -> None:
    f = tmp_path / "fuzz.csv"
    f.write_bytes(data)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no numpy warning may escape
        warnings.simplefilter("ignore", KeypointWarning)
        try:
            t = read_keypoints(f)
        except KeypointError as exc:
            msg = str(exc)
            assert msg.startswith(str(f)) and "\n" not in msg
            return
    assert isinstance(t, KeypointTrajectory)
    assert np.all(np.isfinite(t.positions)) and np.all(np.isfinite(t.local))
    assert len(t.times) >= 1 and np.all(np.diff(t.times) > 0)


# -------------------------------------------------------------------------- the shared data


def _real(pattern: str, n: int) -> list[Path]:
    folder = DATA / pattern.split("/")[0]
    if not folder.is_dir():
        pytest.skip(f"{folder} not present")
    return sorted(folder.glob(pattern.split("/")[1]))[:n]


def test_real_msr_action3d_and_utkinect_clips_read_and_classify(rec) -> None:
    clips = _real("msr-action3d/a0[1-5]_s01_e01_skeleton3D.txt", 5) + _real("utkinect/joints_s0[12]_e01.txt", 2)
    assert clips
    for f in clips:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", KeypointWarning)
            t = read_keypoints(f)
        assert t.retargeted.skeleton == "kinect-v1"
        assert abs(abs(t.retargeted.facing_deg) - 180) < 60, f  # the subject faces the camera
        j = BODY.index
        assert np.median(t.positions[:, j("head"), 1] - t.positions[:, j("hip"), 1]) > 0.5, f  # upright
        rec.classify(t)


def test_real_msr_all_zero_clip_refused_in_one_line() -> None:
    f = DATA / "msr-action3d" / "a13_s09_e02_skeleton3D.txt"
    if not f.is_file():
        pytest.skip(f"{f} not present")
    with pytest.raises(KeypointError, match=r"a13_s09_e02_skeleton3D\.txt: no frame holds a skeleton"):
        read_keypoints(f)


def test_reading_is_not_quadratic_in_the_frames(tmp_path) -> None:
    """CPU time of reading 4x the frames stays far below 16x (a generous bound: linear would be 4x)."""
    import time

    pts = kinect_points()
    cost = []
    for reps in (10, 40):
        p = np.tile(pts, (reps, 1, 1))
        f = write_csv(tmp_path / f"big{reps}.csv", p, times=np.arange(len(p)) / 30)
        t = time.process_time()
        kp = read_keypoint_positions(f)
        cost.append(time.process_time() - t)
        assert len(kp.times) == len(p)
    assert cost[1] < 12 * cost[0] + 0.5, cost


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(st.sampled_from(["rows", "time-rows", "msr-action3d", "utkinect", None]),
       st.lists(st.tuples(st.integers(0, 40), st.sampled_from(["", "x", "nan", "1e9", "0", "-", "1 2"])), max_size=4),
       st.integers(0, 200))
def test_fuzz_whitespace_tables_end_in_a_motive_error_or_a_result(tmp_path, layout, edits, cut) -> None:
    pts = kinect_points()[::10]
    rng = np.arange(len(pts))
    if layout == "msr-action3d":
        order = [K1.names.index(n) for n in MSR_ORDER]
        rows = [" ".join(f"{x:.4f}" for x in pts[i, j]) + " 1" for i in rng for j in order]
    elif layout == "utkinect":
        rows = [f"{2 * i} " + " ".join(f"{x:.4f}" for x in pts[i].ravel()) for i in rng]
    else:
        rows = [(f"{i / 3:.4f} " if layout == "time-rows" else "") + " ".join(f"{x:.4f}" for x in pts[i].ravel())
                for i in rng]
    for line, text in edits:
        if rows:
            cells = rows[line % len(rows)].split()
            cells[line % len(cells)] = text
            rows[line % len(rows)] = " ".join(cells)
    rows = rows[: max(0, len(rows) - cut)] if cut < len(rows) else rows
    f = tmp_path / "fuzz.txt"
    f.write_text((f"# layout: {layout}\n" if layout else "") + "\n".join(rows))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        warnings.simplefilter("ignore", KeypointWarning)
        try:
            t = read_keypoints(f, "kinect-v1")
        except KeypointError as exc:
            assert str(exc).startswith(str(f)) and "\n" not in str(exc)
            return
    assert np.all(np.isfinite(t.positions)) and np.all(np.diff(t.times) > 0)


@pytest.mark.parametrize("name, want", [("salute", "salute"), ("flagging_wave", "wave_both_hands")])
def test_reference_examples_as_kinect_points_classify_as_sampled(tmp_path, rec, name, want) -> None:
    from motive import examples

    tr = sample(getattr(examples, name)(), BODY, rate=30)
    pts = camera(tr.positions)[:, [BODY.index(K1_JOINT[n]) for n in K1.names]]
    t = read_keypoints(write_csv(tmp_path / f"{name}.csv", pts, times=tr.times))
    assert str(rec.classify(tr)).split(",")[0].split()[0] == want
    assert str(rec.classify(t)).split(",")[0].split()[0] == want


# -------------------------------------------------------------------------- review of the keypoint reader (issue 23)

from motive.mocap.bvh_types import MAX_FRAME_TIME, check_frame_time  # noqa: E402
from motive.mocap.keypoints import (  # noqa: E402
    MAX_CELLS,
    MAX_FILE_BYTES,
    MAX_LINE_BYTES,
    MAX_NAME_LENGTH,
    MAX_POINTS,
    _axis,
    _time_key,
)
from motive.movement import MAX_SECONDS  # noqa: E402


def _cpu(fn) -> float:
    import time  # noqa: PLC0415

    t0 = time.process_time()
    fn()
    return time.process_time() - t0


def _header(extra: list[str], names: tuple[str, ...] = K1.names) -> str:
    return ",".join(["time"] + [f"{n}{a}" for n in names for a in "XYZ"] + extra)


def _csv_with_extra(path: Path, extra: list[str], frames: int = 10) -> Path:
    pts = kinect_points()[:frames]
    lines = [_header(extra)] + [",".join([f"{i / 30:.6f}"] + [f"{x:.4f}" for x in pts[i].ravel()] + ["0"] * len(extra))
                                for i in range(frames)]
    path.write_text("\n".join(lines) + "\n")
    return path


def test_review_01_header_matching_is_linear_in_a_name(tmp_path) -> None:
    # the column-name matchers are string methods, linear: a million inner spaces or separators in no time
    n = 1_000_000
    assert _cpu(lambda: _axis("x" + " " * n + "y")) < 1.0
    assert _cpu(lambda: _axis("a" + "_-." * n + "x")) < 1.0
    assert _cpu(lambda: _time_key("t" + " " * n + "s")) < 1.0
    assert _cpu(lambda: _time_key("t" + " " * n + "ms")) < 1.0
    # and mean what the patterns meant
    assert _axis("HipCenterX") == ("HipCenter", "x") and _axis("hip_center.y") == ("hip_center", "y")
    assert _axis("Hip Center [Z]") == ("Hip Center", "z") and _axis("Hip") is None and _axis("x") == ("", "x")
    for name in ("time (ms)", "timestamp[msec]", "t - ms", "time_ms", "timems", "Time Milliseconds".lower()):
        key, ms = _time_key(name)
        assert ms and key in ("time", "timestamp", "t"), name
    assert _time_key("time") == ("time", False) and _time_key("time_s") == ("time_s", False)
    # the reviewer's header cell ("x" + 800 spaces + "y") is refused at once by the name limit
    f = tmp_path / "wide.csv"
    f.write_text("x" + " " * 800 + "y,HipCenterX,HipCenterY,HipCenterZ\n1,0,0,0\n")
    with pytest.raises(KeypointError, match=r"wide\.csv: line 1, column 1: a column name of 802 characters.*"
                                            "MAX_NAME_LENGTH"):
        read_keypoint_positions(f)


def test_review_01_max_name_length_200_accepted_201_refused(tmp_path) -> None:
    assert MAX_NAME_LENGTH == 200
    ok = _csv_with_extra(tmp_path / "ok.csv", ["c" * 200])
    assert read_keypoint_positions(ok).positions.shape[1] >= 20
    bad = _csv_with_extra(tmp_path / "bad.csv", ["c" * 201])
    with pytest.raises(KeypointError, match=r"bad\.csv: line 1, column 62: a column name of 201 characters"):
        read_keypoint_positions(bad)


def _npz(path: Path, compressed: bool = True, **arrays) -> Path:
    (np.savez_compressed if compressed else np.savez)(path, **arrays)
    return path


def _patch_zip(data: bytearray, local: tuple[int, bytes] | None, central: tuple[int, bytes] | None) -> bytearray:
    for sig, edit in ((b"PK\x03\x04", local), (b"PK\x01\x02", central)):
        if edit is None:
            continue
        i = data.find(sig)
        while i >= 0:
            data[i + edit[0]: i + edit[0] + len(edit[1])] = edit[1]
            i = data.find(sig, i + 4)
    return data


def test_review_02_npz_zip_errors_are_one_keypoint_error(tmp_path) -> None:
    import zipfile  # noqa: PLC0415

    good = _npz(tmp_path / "good.npz", positions=kinect_points()[:10])
    raw = bytearray(good.read_bytes())
    with zipfile.ZipFile(good) as zf:
        info = zf.infolist()[0]
    start = info.header_offset + 30 + len(info.filename) + len(info.extra)
    corrupt = bytearray(raw)
    for k in range(40):
        corrupt[start + 5 + k] ^= 0x5A
    cases = {"deflate.npz": corrupt,
             "method.npz": _patch_zip(bytearray(raw), (8, (98).to_bytes(2, "little")), (10, (98).to_bytes(2, "little"))),
             "encrypted.npz": _patch_zip(bytearray(raw), None, (8, bytes([raw[raw.find(b"PK\x01\x02") + 8] | 1])))}
    for name, data in cases.items():
        f = tmp_path / name
        f.write_bytes(bytes(data))
        with pytest.raises(KeypointError, match=rf"{name.replace('.', '[.]')}: .*(not a readable \.npz|cannot read)"):
            read_keypoint_positions(f, "kinect-v1")


def _member(shape: tuple[int, ...], descr: str, payload: bytes = b"") -> bytes:
    import io  # noqa: PLC0415

    buf = io.BytesIO()
    np.lib.format.write_array_header_1_0(buf, {"descr": descr, "fortran_order": False, "shape": shape})
    return buf.getvalue() + payload


def test_review_02_npz_joints_names_of_200_accepted_201_refused_before_reading(tmp_path) -> None:
    import tracemalloc  # noqa: PLC0415
    import zipfile  # noqa: PLC0415

    pts = kinect_points()[:10]
    names = [n + "_" * (200 - len(n)) for n in K1.names]
    ok = _npz(tmp_path / "ok.npz", positions=pts, joints=np.array(names, dtype="<U200"), times=TIMES[:10])
    kp = read_keypoint_positions(ok, "kinect-v1")
    assert kp.names[:20] == tuple(names)
    bad = _npz(tmp_path / "bad.npz", positions=pts, joints=np.array(names, dtype="<U201"))
    with pytest.raises(KeypointError, match=r"bad\.npz: 'joints' of dtype <U201.*MAX_NAME_LENGTH"):
        read_keypoint_positions(bad, "kinect-v1")
    # the reviewer's 400-byte archive whose names would take 37 GiB: refused from the header, in little memory
    import io  # noqa: PLC0415

    pos = io.BytesIO()
    np.save(pos, pts)
    huge = tmp_path / "huge.npz"
    with zipfile.ZipFile(huge, "w") as z:
        z.writestr("positions.npy", pos.getvalue())
        z.writestr("joints.npy", _member((20,), "<U500000000", b"x" * 100))
    tracemalloc.start()
    try:
        with pytest.raises(KeypointError, match=r"huge\.npz: 'joints' of dtype <U500000000"):
            read_keypoint_positions(huge, "kinect-v1")
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert peak < 64 << 20
    # times of a float kind beyond 16 bytes a number, or of a wrong shape: refused from the header
    wrong = tmp_path / "times.npz"
    with zipfile.ZipFile(wrong, "w") as z:
        z.writestr("positions.npy", pos.getvalue())
        z.writestr("times.npy", _member((10,), "<U500000000"))
    with pytest.raises(KeypointError, match=r"times\.npz: 'times' of shape \(10,\) and dtype <U500000000"):
        read_keypoint_positions(wrong, "kinect-v1")


def test_review_03_csv_error_in_the_header_is_one_keypoint_error(tmp_path) -> None:
    f = tmp_path / "field.csv"
    f.write_text('"' + "a" * 140_000 + '",HipCenterX,HipCenterY,HipCenterZ\n1,0,0,0\n')
    with pytest.raises(KeypointError, match=r"field\.csv: line 1: not a CSV header: field larger than field limit"):
        read_keypoint_positions(f)


def test_review_05_rate_frame_time_checked_as_bvh(tmp_path) -> None:
    f = write_csv(tmp_path / "r.csv", kinect_points()[:2], times=np.array([0.0, 0.1]), time_name="time", scale=1.0)
    for rate in (1e-300, 1e-12, 1.0 / (MAX_FRAME_TIME * (1 + 1e-9))):
        with pytest.raises(KeypointError, match=r"r\.csv: --rate .* Hz is below 1e-06 Hz: a frame time .* above the "
                                                r"maximum of 1e\+06 s"):
            read_keypoint_positions(f, rate=rate)
    # a frame time of exactly MAX_FRAME_TIME: two frames last MAX_SECONDS, accepted
    kp = read_keypoint_positions(f, rate=1.0 / MAX_FRAME_TIME)
    assert kp.times[-1] == MAX_FRAME_TIME and check_frame_time(float(kp.times[1] - kp.times[0])) is None


def test_review_05_duration_max_seconds_accepted_over_refused(tmp_path) -> None:
    assert MAX_SECONDS == 1e6
    pts = kinect_points()[:3]
    ok = write_csv(tmp_path / "ok.csv", pts, times=np.array([0.0, 5e5, 1e6]), time_name="time", scale=1.0)
    assert read_keypoint_positions(ok).times[-1] == MAX_SECONDS
    bad = write_csv(tmp_path / "bad.csv", pts, times=np.array([0.0, 5e5, 1e6 + 1]), time_name="time", scale=1.0)
    with pytest.raises(KeypointError, match=r"bad\.csv: the recording lasts 1e\+06 s, more than 1e\+06 s .*MAX_SECONDS"):
        read_keypoint_positions(bad)
    # at a given rate: 3 frames 1e6 s apart last 2e6 s, refused naming --rate, before the grid is sized
    with pytest.raises(KeypointError, match=r"ok\.csv: the recording lasts 2e\+06 s at --rate 1e-06 Hz.*check --rate"):
        read_keypoint_positions(ok, rate=1e-6)
    # a step above MAX_FRAME_TIME in the file's times
    far = write_csv(tmp_path / "far.csv", pts[:2], times=np.array([0.0, 1e6 + 1]), time_name="time", scale=1.0)
    with pytest.raises(KeypointError, match=r"far\.csv: line 3: .*above the maximum of 1e\+06 s.*--rate HZ"):
        read_keypoint_positions(far)


def test_review_06_large_absolute_time_stamps_accepted(tmp_path) -> None:
    pts = kinect_points()
    for start, name, scale in ((1_001.0, "Timestamp", 1000.0), (1.7e9, "time", 1.0), (-5e7, "time", 1.0)):
        f = write_csv(tmp_path / "abs.csv", pts, TIMES + start, time_name=name, scale=scale)
        kp = read_keypoint_positions(f, "kinect-v1")
        assert len(kp.times) == len(TIMES) and abs(kp.rate - 30.0) < 1e-3, (start, kp.rate)
    # non-finite times are still refused, naming the line and column
    f = write_csv(tmp_path / "inf.csv", pts[:3], np.array([0.0, 1.0, 2.0]), time_name="time", scale=1.0)
    f.write_text(f.read_text().replace("\n2.000000,", "\n1e400,"))
    with pytest.raises(KeypointError, match=r"inf\.csv: line 4, column 'time': time 1e400 is not a finite number"):
        read_keypoint_positions(f, "kinect-v1")
    # a coordinate is still bounded by MAX_COORDINATE
    set_cell(f, 2, 1, "1e7")
    with pytest.raises(KeypointError, match=r"inf\.csv: line 3, column 'HipCenterX': 1e7 is not a finite number within"):
        read_keypoint_positions(f, "kinect-v1")


def test_review_06_npz_epoch_times_accepted(tmp_path) -> None:
    f = _npz(tmp_path / "epoch.npz", positions=kinect_points(), times=TIMES + 1.7e9)
    kp = read_keypoint_positions(f, "kinect-v1")
    assert abs(kp.rate - 30.0) < 1e-3


def test_review_07_min_frame_time_one_comparison_with_bvh(tmp_path) -> None:
    pts = kinect_points()[:20]
    T = np.arange(20) * 1e-4 * (1 - 5e-10)  # round-off below the minimum: snapped to it
    f = tmp_path / "near.csv"
    head = _header([])
    f.write_text("\n".join([head] + [",".join([repr(float(T[i]))] + [f"{x:.6f}" for x in pts[i].ravel()])
                                     for i in range(20)]) + "\n")
    kp = read_keypoint_positions(f)
    assert kp.times[1] - kp.times[0] == MIN_FRAME_TIME and check_frame_time(float(kp.times[1] - kp.times[0])) is None
    traj = read_keypoints(f)
    assert check_frame_time(traj.retargeted.frame_time) is None
    T2 = np.arange(20) * 1e-4 * (1 - 2e-9)  # beyond round-off: refused
    f.write_text("\n".join([head] + [",".join([repr(float(T2[i]))] + [f"{x:.6f}" for x in pts[i].ravel()])
                                     for i in range(20)]) + "\n")
    with pytest.raises(KeypointError, match=r"near\.csv: line 3: .*below the minimum of 0\.0001 s"):
        read_keypoint_positions(f)


def test_review_09_file_size_limit_checked_before_reading(tmp_path) -> None:
    assert MAX_FILE_BYTES == 256 << 20
    ok = write_csv(tmp_path / "ok.csv", kinect_points()[:10])
    size = ok.stat().st_size
    with open(ok, "r+b") as fh:  # sparse: NUL bytes after the text, to exactly the limit
        fh.truncate(MAX_FILE_BYTES)
    with pytest.raises(KeypointError, match=r"ok\.csv: line 12: longer than"):  # read: past the size check
        read_keypoint_positions(ok)
    with open(ok, "r+b") as fh:
        fh.truncate(MAX_FILE_BYTES + 1)
    with pytest.raises(KeypointError, match=r"ok\.csv: 268,435,457 bytes, more than 268,435,456 \(MAX_FILE_BYTES"):
        read_keypoint_positions(ok)
    assert size < MAX_FILE_BYTES


def test_review_09_line_length_limit_accepted_over_refused(tmp_path) -> None:
    import tracemalloc  # noqa: PLC0415

    assert MAX_LINE_BYTES == 1 << 20
    row = " ".join(f"{x:.4f}" for x in kinect_points()[0].ravel())
    pad = MAX_LINE_BYTES - len(row) - 1  # the newline
    f = tmp_path / "long.txt"
    f.write_text("# layout: rows\n" + row + " " * pad + "\n" + row + "\n")
    assert len(read_keypoint_positions(f, "kinect-v1", rate=30).times) == 2
    f.write_text("# layout: rows\n" + row + " " * (pad + 1) + "\n" + row + "\n")
    with pytest.raises(KeypointError, match=r"long\.txt: line 2: longer than 1,048,576 bytes \(MAX_LINE_BYTES\)"):
        read_keypoint_positions(f, "kinect-v1", rate=30)
    # a 64 MiB line is refused in memory of about one line's limit, not the line's size
    big = tmp_path / "big.csv"
    big.write_bytes(b"1," * (32 << 20) + b"\n")
    tracemalloc.start()
    try:
        with pytest.raises(KeypointError, match=r"big\.csv: line 1: longer than"):
            read_keypoint_positions(big)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert peak < 16 * MAX_LINE_BYTES


def test_review_09_max_cells_4001_accepted_4002_refused(tmp_path) -> None:
    assert MAX_CELLS == 4001 == 4 * MAX_POINTS + 1
    ok = _csv_with_extra(tmp_path / "ok.csv", [f"c{i}" for i in range(MAX_CELLS - 61)], frames=3)
    assert read_keypoint_positions(ok).positions.shape[0] >= 2
    bad = _csv_with_extra(tmp_path / "bad.csv", [f"c{i}" for i in range(MAX_CELLS - 60)], frames=3)
    with pytest.raises(KeypointError, match=r"bad\.csv: line 1: 4,002 header cells, more than 4,001 \(MAX_CELLS"):
        read_keypoint_positions(bad)
    t = tmp_path / "wide.txt"
    t.write_text("# layout: rows\n" + " ".join(["1"] * 4002) + "\n")
    with pytest.raises(KeypointError, match=r"wide\.txt: line 2: 4,002 numbers, more than 4,001 \(MAX_CELLS"):
        read_keypoint_positions(t)


def test_review_09_max_points_1000_accepted_1001_refused(tmp_path) -> None:
    assert MAX_POINTS == 1000
    extra = [f"P{i}{a}" for i in range(MAX_POINTS - 20) for a in "XYZ"]
    ok = _csv_with_extra(tmp_path / "ok.csv", extra, frames=3)
    assert read_keypoint_positions(ok, "kinect-v1").positions.shape[1] >= MAX_POINTS
    bad = _csv_with_extra(tmp_path / "bad.csv", extra + ["QX", "QY", "QZ"], frames=3)
    with pytest.raises(KeypointError, match=r"bad\.csv: line 1: 1,001 points a frame, more than 1,000 \(MAX_POINTS"):
        read_keypoint_positions(bad, "kinect-v1")
    t = tmp_path / "t.txt"
    t.write_text("# layout: rows\n" + " ".join(["1"] * 3003) + "\n")
    with pytest.raises(KeypointError, match=r"t\.txt: line 2: 1,001 points a frame, more than 1,000 \(MAX_POINTS"):
        read_keypoint_positions(t)


def test_review_09_rows_layout_counts_every_point(tmp_path) -> None:
    # 1,000 points a line: 2,000 lines are MAX_POINT_FRAMES exactly (read; refused later for the skeleton),
    # 2,001 are over (the old count, (width - 1) // 3 = 999 points a line, let them through)
    line = " ".join(["1"] * 3000)
    f = tmp_path / "rows.txt"
    f.write_text("# layout: rows\n" + "\n".join([line] * (MAX_POINT_FRAMES // 1000)) + "\n")
    with pytest.raises(KeypointError) as at:
        read_keypoint_positions(f)
    assert "MAX_POINT_FRAMES" not in str(at.value) and "1000 points" in str(at.value)
    f.write_text("# layout: rows\n" + "\n".join([line] * (MAX_POINT_FRAMES // 1000 + 1)) + "\n")
    with pytest.raises(KeypointError, match=r"rows\.txt: more than 2,000,000 frames x points \(MAX_POINT_FRAMES"):
        read_keypoint_positions(f)


@pytest.mark.parametrize("cell", ["\u0661", "\u0967\u0968", "1_0", "\uff11", "1\u00a02"])
def test_review_12_csv_numbers_are_ascii_as_in_bvh(tmp_path, cell) -> None:
    f = set_cell(write_csv(tmp_path / "u.csv", kinect_points()[:10]), 4, 3, cell)
    with pytest.raises(KeypointError, match=r"u\.csv: line 5, column 'HipCenterZ': not a number: "
                                            + re.escape(repr(cell))):
        read_keypoint_positions(f)


@pytest.mark.parametrize("sep", ["\u00a0", "\u0085", "\u2028", "\u3000"])
def test_review_12_tables_split_on_ascii_whitespace_only(tmp_path, sep) -> None:
    rows = [" ".join(f"{x:.4f}" for x in p.ravel()) for p in kinect_points()[:5]]
    f = tmp_path / "s.txt"
    f.write_text("# layout: rows\n" + "\n".join(rows) + "\n", encoding="utf-8")
    assert read_keypoint_positions(f, "kinect-v1").positions.shape[0] >= 1
    cells = rows[2].split(" ")
    rows[2] = " ".join(cells[:5]) + " " + cells[5] + sep + cells[6] + " " + " ".join(cells[7:])
    f.write_text("# layout: rows\n" + "\n".join(rows) + "\n", encoding="utf-8")
    with pytest.raises(KeypointError, match=r"s\.txt: line 4: 59 numbers, line 2 has 60"):
        read_keypoint_positions(f, "kinect-v1")


def test_review_12_table_digits_and_utkinect_detection_are_ascii(tmp_path) -> None:
    rows = [" ".join(f"{x:.4f}" for x in p.ravel()) for p in kinect_points()[:5]]
    f = tmp_path / "d.txt"
    f.write_text("# layout: rows\n" + "\n".join(rows[:3] + [rows[3].replace("0", "\u0660", 1)] + rows[4:]) + "\n")
    with pytest.raises(KeypointError, match=r"d\.txt: line 5, column \d+: not a number"):
        read_keypoint_positions(f, "kinect-v1")
    # 61 cells whose first is an Arabic-Indic integer: not told to be utkinect
    f.write_text("\u0661 " + rows[0] + "\n")
    with pytest.raises(KeypointError, match=r"d\.txt: line 1: cannot tell the table's layout"):
        read_keypoint_positions(f)


def test_review_12_ascii_check_is_fast_on_2m_points(tmp_path) -> None:
    row = ",".join(["0.5"] + [f"{x:.4f}" for x in kinect_points()[0].ravel()])
    f = tmp_path / "big.csv"
    frames = MAX_POINT_FRAMES // 20
    f.write_text(_header([]) + "\n" + "\n".join(row.replace("0.5", f"{i / 30:.5f}", 1) for i in range(frames)) + "\n")
    assert _cpu(lambda: read_keypoint_positions(f, rate=30)) < 60.0


def test_review_14_seconds_names_are_never_read_as_milliseconds(tmp_path) -> None:
    pts = kinect_points()[:10]
    slow = np.arange(10) * 1.0  # 1 Hz
    for name in ("time", "t", "seconds", "time_s", "sec", "Time"):
        f = write_csv(tmp_path / "s.csv", pts, slow, time_name=name, scale=1.0)
        kp = read_keypoint_positions(f, "kinect-v1")
        assert kp.rate == 1.0 and kp.times[-1] == 9.0, name
    for name in ("Timestamp", "ts"):  # ambiguous: a step of a second or more is milliseconds
        f = write_csv(tmp_path / "a.csv", pts, slow * 0.0333, time_name=name, scale=1000.0)
        assert abs(read_keypoint_positions(f, "kinect-v1").rate - 1 / 0.0333) < 1e-6, name
    for name in ("time_ms", "Timestamp (ms)", "t[msec]"):  # the name says ms: whatever the steps
        f = write_csv(tmp_path / "m.csv", pts, slow * 1e-3 * 100, time_name=name, scale=1000.0)
        assert abs(read_keypoint_positions(f, "kinect-v1").rate - 10.0) < 1e-9, name


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(cell=st.text(alphabet=st.sampled_from(list("0123456789+-.eE_ n") + ["\u0661", "\u0967", "\u00a0", "\uff10"]),
                    min_size=1, max_size=8))
def test_review_12_a_cell_is_read_only_when_it_is_an_ascii_number(tmp_path, cell) -> None:
    import math  # noqa: PLC0415

    f = set_cell(write_csv(tmp_path / "h.csv", kinect_points()[:4]), 2, 1, cell)
    ascii_number = re.fullmatch(r" *[+-]?(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][+-]?[0-9]+)? *", cell) is not None
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", KeypointWarning)  # an empty cell: the frame is lost and dropped
            kp = read_keypoint_positions(f, "kinect-v1", rate=30)
    except KeypointError as exc:
        assert str(exc).count("\n") == 0 and "h.csv: line 3" in str(exc)
        if ascii_number:
            assert abs(float(cell)) > 1e6 or math.isinf(float(cell)), str(exc)
        return
    assert ascii_number or cell.strip(" ") == "", cell
    assert kp.positions.shape[0] >= 1


def test_finding_points_in_memory_take_the_file_path(tmp_path) -> None:
    """keypoints_from_array (the simulated sensor's way in) reads as the same points in an .npz do."""
    from motive.mocap import keypoints_from_array

    pts = kinect_points()
    pts[5:8] = np.nan  # a lost run
    f = _npz(tmp_path / "same.npz", positions=pts, times=TIMES, joints=np.array(K1.names))
    with pytest.warns(KeypointWarning, match="dropped 3 of"):
        a = read_keypoint_positions(f, "kinect-v1")
    with pytest.warns(KeypointWarning, match=r"<sim>: dropped 3 of"):
        b = keypoints_from_array(pts, K1.names, TIMES, "kinect-v1", source="<sim>")
    np.testing.assert_array_equal(a.positions, b.positions)
    np.testing.assert_array_equal(a.times, b.times)
    assert (a.names, a.rate, a.dropped_frames) == (b.names, b.rate, b.dropped_frames)
    with pytest.raises(KeypointError, match=r"^<sim>: positions must have shape \(T, J, 3\)"):
        keypoints_from_array(pts[..., :2], K1.names, source="<sim>")
    with pytest.raises(KeypointError, match=r"^<sim>: 19 names for 20 points"):
        keypoints_from_array(pts, K1.names[:19], source="<sim>")
