"""Issue 23, findings 3, 4, 10 and 12: frame times, one-line motion, ambiguous BVH, memory bounds.

Each test is named after the finding it reproduces (the fault campaign's mutated BVH files).
"""

from __future__ import annotations

import os
import subprocess
import sys
import tracemalloc
import warnings
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from motive.mocap import BVH, BVHError, BVHJoint, BVHWarning, parse_bvh, read_bvh
from motive.mocap.bvh_parse import MAX_INTEGER_DIGITS
from motive.mocap.bvh_types import MAX_FRAME_TIME, MIN_FRAME_TIME

ROOT = Path(__file__).resolve().parents[1]
CMU = Path("/work/shared/data/bvh-samples/cmu_01_01.bvh")

#: A small clip on the CMU skeleton (detected by its names), 40 frames of a raised right arm.
_JOINTS = [("Hips", None), ("LHipJoint", "Hips"), ("LeftUpLeg", "LHipJoint"), ("LeftLeg", "LeftUpLeg"),
           ("LeftFoot", "LeftLeg"), ("RHipJoint", "Hips"), ("RightUpLeg", "RHipJoint"), ("RightLeg", "RightUpLeg"),
           ("RightFoot", "RightLeg"), ("LowerBack", "Hips"), ("Spine", "LowerBack"), ("Spine1", "Spine"),
           ("Neck", "Spine1"), ("Neck1", "Neck"), ("Head", "Neck1"), ("LeftShoulder", "Spine1"), ("LeftArm", "LeftShoulder"),
           ("LeftForeArm", "LeftArm"), ("LeftHand", "LeftForeArm"), ("RightShoulder", "Spine1"),
           ("RightArm", "RightShoulder"), ("RightForeArm", "RightArm"), ("RightHand", "RightForeArm")]


def cmu_clip(frame_time: str = "0.0333333", frames: int = 40, one_line: bool = False) -> str:
    """The text of a small BVH clip on CMU joint names (the first 40 frames of cmu_01_01 when it is there)."""
    text = CMU.read_text()
    head, rest = text.split("Frame Time:", 1)
    rows = rest.split("\n", 1)[1].splitlines()[:frames]
    head = head.replace(head[head.index("Frames:"):], f"Frames: {frames}\n")
    return head + f"Frame Time: {frame_time}\n" + (" ".join(rows) + "\n" if one_line else "\n".join(rows) + "\n")


def small(frame_time: str = "0.1", frames: str = "2", names: tuple[str, str] = ("Hips", "Chest"),
          rows: str = "0 0 0 1\n0 0 0 2\n") -> str:
    return (f"HIERARCHY\nROOT {names[0]}\n{{\n  OFFSET 0 0 0\n  CHANNELS 3 Xposition Yposition Zposition\n"
            f"  JOINT {names[1]}\n  {{\n    OFFSET 0 1 0\n    CHANNELS 1 Zrotation\n  }}\n}}\n"
            f"MOTION\nFrames: {frames}\nFrame Time: {frame_time}\n{rows}")


def motive(*args: str, cwd: Path | None = None) -> subprocess.CompletedProcess:
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    return subprocess.run([sys.executable, "-m", "motive.cli", *args], capture_output=True, text=True, env=env,
                          cwd=cwd, timeout=300)


def both_ways(text: str, tmp_path: Path, **kw) -> list[BVHError]:
    """The errors of parse_bvh and read_bvh, strict and lenient (each must raise)."""
    f = tmp_path / "x.bvh"
    f.write_text(text)
    errs = []
    for strict in (True, False):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", BVHWarning)
            with pytest.raises(BVHError) as e1:
                parse_bvh(text, source=str(f), strict=strict, **kw)
            with pytest.raises(BVHError) as e2:
                read_bvh(f, strict=strict, **kw)
        assert str(e1.value) == str(e2.value)
        errs += [e1.value, e2.value]
    return errs


# -- finding 3: a frame time of zero or almost zero ---------------------------------------------------------


@pytest.mark.parametrize("ft", ["0", "1e-12", "1e-9", "5e-324", "1e-300", "0.00009999"])
def test_finding_03_frame_time_below_minimum_refused_strict_and_lenient(ft: str, tmp_path: Path) -> None:
    for e in both_ways(small(ft), tmp_path):
        assert e.line == 14 and e.column == 13
        assert "below the minimum of 0.0001 s" in e.message and "set 'Frame Time:'" in e.message


def test_finding_03_frame_time_limits_just_inside_accepted(tmp_path: Path) -> None:
    assert parse_bvh(small(repr(MIN_FRAME_TIME))).frame_time == MIN_FRAME_TIME == 1e-4
    assert parse_bvh(small(repr(MAX_FRAME_TIME))).frame_time == MAX_FRAME_TIME == 1e6
    from motive.movement import MAX_SECONDS

    assert MAX_FRAME_TIME == MAX_SECONDS
    f = tmp_path / "x.bvh"
    f.write_text(small("0.0001"))
    assert read_bvh(f).frame_time == 1e-4


@pytest.mark.parametrize("ft", ["1000000.1", "1e7", "1e12"])
def test_finding_03_frame_time_above_maximum_refused(ft: str, tmp_path: Path) -> None:
    for e in both_ways(small(ft), tmp_path):
        assert e.line == 14 and "above the maximum of 1e+06 s" in e.message


def test_finding_03_negative_frame_time_refused_with_line() -> None:
    with pytest.raises(BVHError, match="frame time >= 0") as e:
        parse_bvh(small("-0.1"))
    assert e.value.line == 14


def test_finding_03_bvh_value_refuses_frame_time_out_of_bounds() -> None:
    j = (BVHJoint("a", -1, [0, 0, 0]),)
    for ft in (0.0, 1e-9, 5e-324, 1.1e6, float("nan")):
        with pytest.raises(BVHError, match="frame time"):
            BVH(j, ft)
    assert BVH(j, 1e-4).frame_time == 1e-4


@pytest.mark.parametrize("command, ft", [(["classify"], "1e-12"), (["import", "--summary"], "0"),
                                         (["find", "bow"], "5e-324"), (["sample"], "1e-300"),
                                         (["export-bvh", "-o", "out.bvh"], "0"), (["classify", "--lenient"], "1e-9")])
def test_finding_03_every_command_refuses_tiny_frame_time_with_file_and_line(command: list[str], ft: str,
                                                                              tmp_path: Path) -> None:
    f = tmp_path / "clip.bvh"
    f.write_text(small(ft))
    p = motive(*command, str(f), cwd=tmp_path)
    assert p.returncode != 0
    assert p.stderr.startswith(f"motive: {f}:14:13: frame time ") and "below the minimum" in p.stderr
    assert len(p.stderr.splitlines()) == 1 and "Traceback" not in p.stderr
    assert not (tmp_path / "out.bvh").exists()


@pytest.mark.skipif(not CMU.exists(), reason="needs the CMU sample")
def test_finding_03_real_clip_frame_time_1e_9_refused_by_classify(tmp_path: Path) -> None:
    """The campaign's MemoryError: a real clip at 1e-9 s a frame asked features.py for a 10**9-sample window."""
    f = tmp_path / "clip.bvh"
    text = cmu_clip("1e-9", 100)
    f.write_text(text)
    line = text[:text.index("Frame Time:")].count("\n") + 1
    p = motive("classify", str(f))
    assert p.returncode == 1 and p.stderr.startswith(f"motive: {f}:{line}:13: frame time 1e-09 s is below the minimum")
    assert len(p.stderr.splitlines()) == 1


@pytest.mark.skipif(not CMU.exists(), reason="needs the CMU sample")
def test_finding_03_classify_at_the_minimum_frame_time_is_bounded(tmp_path: Path) -> None:
    """A real clip at 10 kHz (the minimum) classifies and imports without an error or a memory blow-up."""
    f = tmp_path / "fast.bvh"
    f.write_text(cmu_clip("0.0001", 300))
    p = motive("classify", str(f))
    assert p.returncode == 0, p.stderr
    p = motive("import", "--summary", str(f))
    assert p.returncode == 0 and "300 frames" in p.stdout, p.stderr


def test_finding_03_facing_window_bounded_for_any_dt() -> None:
    """features.py's heading window: safe for any spacing, and the same as scipy's filter where both apply."""
    from scipy.ndimage import uniform_filter1d

    from motive.recognition.features import _WIDEST, _whole_window_mean, _window

    assert _window(1.0, 5e-324) == _WIDEST and _window(1.0, 1e-300) == _WIDEST and _window(1.0, 1e-12) == 10**12
    assert _window(1.0, 0.0) == 1 and _window(1.0, float("nan")) == 1 and _window(1.0, 1 / 30) == 30
    rng = np.random.default_rng(3)
    for T in (3, 8, 21):
        y = rng.normal(size=T)
        for w in range(2 * T + 2, 2 * T + 30):
            np.testing.assert_allclose(_whole_window_mean(y, w), uniform_filter1d(y, w, mode="nearest"), atol=1e-12)
        assert np.all(np.isfinite(_whole_window_mean(y, _WIDEST)))


def test_finding_03_facing_ahead_with_tiny_spacing_does_not_allocate_the_window() -> None:
    from motive.body import default_body
    from motive.recognition.features import facing_ahead

    body = default_body()
    T, J = 50, len(body)
    yaw = np.linspace(0.0, 2.0, T)
    root = np.stack([np.cos(yaw / 2), np.zeros(T), np.sin(yaw / 2), np.zeros(T)], axis=1)
    q = np.tile(np.array([1.0, 0, 0, 0]), (T, J, 1))
    q[:, body.index(body.root)] = root
    pos = np.zeros((T, J, 3))
    tracemalloc.start()
    try:
        out = facing_ahead(body, q, q, pos, np.arange(T) * 1e-300)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert peak < 10_000_000 and np.all(np.isfinite(out[3]))


# -- finding 10: ambiguous BVH -----------------------------------------------------------------------------


def test_finding_10_duplicate_joint_names_refused_with_both_lines(tmp_path: Path) -> None:
    for e in both_ways(small(names=("Hips", "Hips")), tmp_path):
        assert e.line == 6 and "line 2" in e.message and "'Hips' is used twice" in e.message


def test_finding_10_duplicate_roots_refused() -> None:
    text = small().replace("MOTION", "ROOT Chest\n{\n OFFSET 0 0 0\n}\nMOTION")
    with pytest.raises(BVHError, match="'Chest' is used twice: here and on line 6") as e:
        parse_bvh(text)
    assert e.value.line == 12


def test_finding_10_bvh_value_refuses_duplicate_names() -> None:
    with pytest.raises(BVHError, match="the same name as joint 0"):
        BVH((BVHJoint("a", -1, [0, 0, 0]), BVHJoint("a", 0, [0, 1, 0])), 0.1)


@pytest.mark.parametrize("char", ["\x85", "\u2028", "\u2029", "\x1c", "\x1f"])
def test_finding_10_unicode_line_break_after_name_refused_not_stripped(char: str, tmp_path: Path) -> None:
    """``Hips\\x85`` was read as ``Hips``; the character is now part of the name, which refuses it."""
    text = small(names=("Hips", "Hips" + char))
    for e in both_ways(text, tmp_path):
        assert e.line == 6 and "control character" in e.message
    with pytest.raises(BVHError, match="control character"):
        parse_bvh(small(names=("Hips", "Left" + char + "Arm")))


@pytest.mark.parametrize("char", ["\xa0", "\u3000", "\u2003"])
def test_finding_10_unicode_space_at_the_end_of_a_name_refused(char: str, tmp_path: Path) -> None:
    for e in both_ways(small(names=("Hips", "Hips" + char)), tmp_path):
        assert e.line == 6 and f"ends with the space character U+{ord(char):04X}" in e.message
    with pytest.raises(BVHError, match="starts with the space character"):
        parse_bvh(small(names=("Hips", char + "Chest")))


def test_finding_10_unicode_space_inside_a_name_kept_exactly() -> None:
    b = parse_bvh(small(names=("Hips", "Left\xa0Arm")))
    assert b.names == ("Hips", "Left\xa0Arm")


def test_finding_10_unicode_space_is_not_a_token_separator() -> None:
    """``OFFSET\\xa00 1 0``: the lexer splits on ASCII whitespace only, so this is one odd token, not OFFSET."""
    with pytest.raises(BVHError) as e:
        parse_bvh(small().replace("OFFSET 0 1 0", "OFFSET\xa00 1 0"))
    assert e.value.line == 8


@pytest.mark.parametrize("word", ["MOT\u0131ON", "JO\u0131NT", "CHANNEL\u017f"])
def test_finding_10_keywords_are_ascii_only(word: str) -> None:
    """``'moti\u0131on'.upper() == 'MOTION'`` (dotless i): no keyword is matched through Unicode case mapping."""
    kw = {"MOT\u0131ON": "MOTION", "JO\u0131NT": "JOINT", "CHANNEL\u017f": "CHANNELS"}[word]
    with pytest.raises(BVHError):
        parse_bvh(small().replace(kw, word, 1))


@pytest.mark.parametrize("where", ["Frames", "CHANNELS"])
def test_finding_10_integer_field_with_4301_digits_refused_by_length(where: str, tmp_path: Path) -> None:
    digits = "1" * 4301
    text = small(frames=digits) if where == "Frames" else small().replace("CHANNELS 1", f"CHANNELS {digits}")
    for e in both_ways(text, tmp_path):
        assert e.line == (13 if where == "Frames" else 9)
        assert f"4,301 digits; at most {MAX_INTEGER_DIGITS}" in e.message


def test_finding_10_integer_digits_limit() -> None:
    assert MAX_INTEGER_DIGITS == 24
    # 24 digits: read, and compared with the data (strictly refused, leniently the frames that are there)
    with pytest.raises(BVHError, match="declares"):
        parse_bvh(small(frames="9" * 24))
    with pytest.warns(BVHWarning):
        assert parse_bvh(small(frames="9" * 24), strict=False).n_frames == 2
    assert parse_bvh(small(frames="0" * 23 + "2")).n_frames == 2
    with pytest.raises(BVHError, match="25 digits; at most 24"):
        parse_bvh(small(frames="0" * 24 + "2"))
    assert parse_bvh(small().replace("CHANNELS 1", "CHANNELS " + "0" * 23 + "1")).n_channels == 4
    with pytest.raises(BVHError, match="25 digits"):
        parse_bvh(small().replace("CHANNELS 1", "CHANNELS " + "0" * 24 + "1"))


# -- finding 4: a BVH whose motion is on one line -------------------------------------------------------------


def wide(frames: int = 3000, one_line: bool = True) -> tuple[str, np.ndarray]:
    """A 20-joint chain of 3 rotation channels each (60 values a frame), ``frames`` rows, on one line or one a row."""
    n = 20
    head = ("HIERARCHY\n" + "".join(f"{'ROOT' if i == 0 else 'JOINT'} j{i}\n{{\nOFFSET 0 1 0\n"
                                    "CHANNELS 3 Zrotation Xrotation Yrotation\n" for i in range(n))
            + "}\n" * n + f"MOTION\nFrames: {frames}\nFrame Time: 0.0333333\n")
    rng = np.random.default_rng(4)
    m = np.round(rng.uniform(-90, 90, size=(frames, 3 * n)), 1)
    rows = [" ".join(f"{v:g}" for v in r) for r in m]
    return head + (" ".join(rows) + "\n" if one_line else "\n".join(rows) + "\n"), m


def test_finding_04_motion_on_one_line_refused_strictly_before_allocating(tmp_path: Path) -> None:
    text, _ = wide()
    f = tmp_path / "one.bvh"
    f.write_text(text)
    assert len(text) < 1_000_000  # the campaign's 469 KB file (3,000 frames) asked numpy for 4.23 GiB
    tracemalloc.start()
    try:
        with pytest.raises(BVHError, match="frame 2 starts in the middle of a line") as e:
            read_bvh(f)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert e.value.source == str(f) and e.value.line == text[:text.index("Frame Time")].count("\n") + 2
    assert e.value.column is not None
    assert peak < 30 * len(text)
    with pytest.raises(BVHError, match="frame 2 starts in the middle of a line"):
        parse_bvh(text)


def test_finding_04_motion_on_one_line_read_leniently_in_proportional_memory(tmp_path: Path) -> None:
    text, m = wide()
    f = tmp_path / "one.bvh"
    f.write_text(text)
    tracemalloc.start()
    try:
        with pytest.warns(BVHWarning, match="frame 2 starts in the middle of a line"):
            b = read_bvh(f, strict=False)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    np.testing.assert_array_equal(b.motion, m)
    assert peak < 30 * len(text)
    rows, _ = wide(one_line=False)
    assert parse_bvh(rows) == b


def test_finding_04_first_row_long_then_right_rows_not_sized_from_the_first(tmp_path: Path) -> None:
    """A first line of 2 frames, then rows of one: the fast path never sizes a buffer from the first line."""
    text, m = wide(200, one_line=False)
    lines = text.split("\n")
    k = lines.index("Frame Time: 0.0333333") + 1
    lines[k:k + 2] = [lines[k] + " " + lines[k + 1]]
    bad = "\n".join(lines)
    f = tmp_path / "x.bvh"
    f.write_text(bad)
    with pytest.raises(BVHError, match="frame 2 starts in the middle of a line"):
        read_bvh(f)
    with pytest.warns(BVHWarning):
        np.testing.assert_array_equal(read_bvh(f, strict=False).motion, m)


@pytest.mark.parametrize("sep", ["\x1c", "\x1f", "\x85", "\xa0"])
def test_finding_04_fast_path_takes_no_separator_the_token_reader_refuses(sep: str, tmp_path: Path) -> None:
    """numpy's reader splits values on U+0085, U+00A0 and \\x1c-\\x1f; read_bvh took such rows that parse_bvh refused."""
    text = small(rows=f"0 0 0 1\n0 0{sep}0 2\n")
    f = tmp_path / "x.bvh"
    f.write_bytes(text.encode("latin-1"))
    with pytest.raises(BVHError) as e1:
        read_bvh(f)
    with pytest.raises(BVHError) as e2:
        parse_bvh(text, source=str(f))
    assert e1.value.line == e2.value.line == 16


def test_finding_04_frames_count_never_sizes_an_allocation() -> None:
    """``Frames:`` just under MAX_INTEGER_DIGITS with a few rows: refused or read, in little memory."""
    text = small(frames="9" * MAX_INTEGER_DIGITS)
    tracemalloc.start()
    try:
        with pytest.raises(BVHError, match="declares"):
            parse_bvh(text)
        with pytest.warns(BVHWarning):
            parse_bvh(text, strict=False)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert peak < 1_000_000


# -- finding 12: memory limits that do not limit ----------------------------------------------------------


def test_finding_12_max_joints_just_under_accepted_and_just_over_refused() -> None:
    from motive.mocap.bvh_types import MAX_JOINTS

    assert MAX_JOINTS == 100_000

    def star(n: int) -> str:
        return ("HIERARCHY\nROOT j0\n{\nOFFSET 0 0 0\n" + "".join(f"JOINT j{i}\n{{\nOFFSET 0 0 0\n}}\n" for i in range(1, n))
                + "}\nMOTION\nFrames: 0\nFrame Time: 0.1\n")

    assert parse_bvh(star(MAX_JOINTS)).n_joints == MAX_JOINTS
    with pytest.raises(BVHError, match="at most 100,000 joints") as e:
        parse_bvh(star(MAX_JOINTS + 1), source="big.bvh")
    assert e.value.source == "big.bvh" and e.value.line == 4 * MAX_JOINTS + 1
    joints = tuple(BVHJoint(f"j{i}", -1, [0, 0, 0]) for i in range(MAX_JOINTS + 1))
    with pytest.raises(BVHError, match="at most 100,000"):
        BVH(joints, 0.1)


@pytest.mark.parametrize("depth", [3, 60])  # the level loop and pointer doubling
def test_finding_12_fk_temporaries_bounded_by_blocks_not_by_the_clip(depth: int) -> None:
    """The pose of 2**21 joint-frames takes its result (56 bytes a joint-frame) and bounded blocks, not 4-5x that."""
    from motive.mocap.bvh_fk import FK_BYTES_PER_JOINT_FRAME, FK_CHUNK_JOINT_FRAMES, forward_kinematics

    J = 120
    F = 2**21 // J
    # a few chains of `depth` joints, all three rotation channels and positions on the roots
    joints = tuple(BVHJoint(f"j{i}", -1 if i % depth == 0 else i - 1, [0, 1, 0],
                            ("Xposition", "Yposition", "Zposition", "Zrotation", "Xrotation", "Yrotation")
                            if i % depth == 0 else ("Zrotation", "Xrotation", "Yrotation")) for i in range(J))
    C = sum(len(j.channels) for j in joints)
    b = BVH(joints, 0.01, np.random.default_rng(5).uniform(-90, 90, size=(F, C)))
    tracemalloc.start()
    try:
        g, p = forward_kinematics(b)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    result = FK_BYTES_PER_JOINT_FRAME * J * F
    assert g.shape == (F, J, 4) and p.shape == (F, J, 3)
    assert peak < result + 400 * FK_CHUNK_JOINT_FRAMES  # (before: about 5x the result)
    # the blocks give the very same numbers as one pass over all frames
    small_b = BVH(joints, 0.01, b.motion[:3000])
    g1, p1 = forward_kinematics(small_b)
    import motive.mocap.bvh_fk as fk

    old = fk.FK_CHUNK_JOINT_FRAMES
    fk.FK_CHUNK_JOINT_FRAMES = 7 * J  # blocks of 7 frames
    try:
        g2, p2 = forward_kinematics(small_b)
    finally:
        fk.FK_CHUNK_JOINT_FRAMES = old
    np.testing.assert_array_equal(g1, g2)
    np.testing.assert_array_equal(p1, p2)
    np.testing.assert_array_equal(g1, g[:3000])


_LARGEST = """
import numpy as np
from motive.mocap import BVH, BVHJoint, forward_kinematics
from motive.mocap.bvh_fk import MAX_JOINT_FRAMES
J = {J}
F = MAX_JOINT_FRAMES // J
ch = ("Xposition", "Yposition", "Zposition", "Zrotation", "Xrotation", "Yrotation")
joints = tuple(BVHJoint(f"j{{i}}", {parent}, [0, 1, 0], ch) for i in range(J))
b = BVH(joints, 0.01, np.ones((F, 6 * J)))
g, p = forward_kinematics(b)
print(g.shape, bool(np.isfinite(p).all()))
"""


@pytest.mark.skipif(sys.platform != "linux", reason="prlimit")
def test_finding_12_largest_accepted_pose_runs_in_2_gb() -> None:
    """MAX_JOINT_FRAMES joint-frames of 6 channels each (400 MB of motion) under a 2 GB address-space limit."""
    code = _LARGEST.format(J=31, parent="-1 if i == 0 else i - 1")
    p = subprocess.run(["prlimit", "--as=2147483648", sys.executable, "-c", code], capture_output=True, text=True,
                       env=dict(os.environ, PYTHONPATH=str(ROOT)), timeout=600)
    assert p.returncode == 0, p.stderr[-2000:]
    assert "(270600, 31, 4) True" in p.stdout


def test_finding_03_export_rate_limits_follow_the_frame_time_limits() -> None:
    """``export-bvh --rate`` / ``movement_to_bvh(rate=)``: from 1/MAX_FRAME_TIME to 1/MIN_FRAME_TIME Hz."""
    from motive import axis, interp, quat, simple, super_movement
    from motive.mocap import movement_to_bvh

    m = super_movement({"neck": [simple(quat(0.5, axis(1, 0, 0)), interp([0, 1]), 0.01)]})
    assert movement_to_bvh(m, rate=1.0 / MIN_FRAME_TIME).frame_time == pytest.approx(MIN_FRAME_TIME)
    assert movement_to_bvh(m, rate=1.0 / MAX_FRAME_TIME).frame_time == pytest.approx(MAX_FRAME_TIME)
    for rate in (1.0 / MIN_FRAME_TIME * 1.001, 1.0 / MAX_FRAME_TIME * 0.999):
        with pytest.raises(ValueError, match="rate must be from 1e-06 to 10000 Hz"):
            movement_to_bvh(m, rate=rate)


def test_finding_03_export_bvh_command_refuses_rate_beyond_limits(tmp_path: Path) -> None:
    p = motive("export-bvh", "salute", "--rate", "20000", "-o", str(tmp_path / "s.bvh"))
    assert p.returncode != 0 and p.stderr == ("motive: --rate must be from 1e-06 to 10000 Hz (a BVH's frame time "
                                              "is from 0.0001 to 1e+06 s), got 20000\n")
    assert not (tmp_path / "s.bvh").exists()


def test_finding_03_facing_window_cap() -> None:
    from motive.recognition.features import _WIDEST, _window

    assert _window(float(2**52), 1.0) == 2**52  # just under the cap: as computed
    assert _window(float(2**53 + 2**12), 1.0) == _WIDEST == 2**53  # just over: held at it


@pytest.mark.parametrize("where", ["OFFSET", "Frames", "Frame Time"])
def test_finding_10_non_ascii_digits_are_not_numbers(where: str) -> None:
    """``float('\\u0661')`` is 1.0 and ``int('\\u0662')`` is 2: numbers in a BVH are ASCII digits only."""
    text = {"OFFSET": small().replace("OFFSET 0 1 0", "OFFSET 0 \u0661 0"),
            "Frames": small(frames="\u0662"), "Frame Time": small("0.\u0661")}[where]
    with pytest.raises(BVHError, match="found") as e:
        parse_bvh(text)
    assert e.value.line == {"OFFSET": 8, "Frames": 13, "Frame Time": 14}[where]


def test_finding_12_local_poses_bounded_like_forward_kinematics() -> None:
    from motive.mocap import local_positions, local_rotations
    from motive.mocap.bvh_fk import MAX_JOINT_FRAMES

    joints = (BVHJoint("a", -1, [0, 0, 0], ("Zrotation",)), BVHJoint("b", 0, [0, 1, 0]))
    over = BVH(joints, 0.1, np.zeros((MAX_JOINT_FRAMES // 2 + 1, 1)))
    for f in (local_rotations, local_positions):
        with pytest.raises(BVHError, match="joint-frames exceed the limit"):
            f(over)
        assert f(over, max_joint_frames=None).shape[:2] == (MAX_JOINT_FRAMES // 2 + 1, 2)
    under = BVH(joints, 0.1, np.zeros((MAX_JOINT_FRAMES // 2, 1)))
    assert local_rotations(under).shape == (MAX_JOINT_FRAMES // 2, 2, 4)


@settings(max_examples=200, deadline=None)
@given(st.floats(min_value=0.0, max_value=1e12, allow_subnormal=True))
def test_finding_03_any_frame_time_read_within_bounds_or_refused_at_its_line(ft: float) -> None:
    text = small(repr(ft))
    if MIN_FRAME_TIME <= ft <= MAX_FRAME_TIME:
        assert parse_bvh(text).frame_time == ft
    else:
        with pytest.raises(BVHError, match="frame time") as e:
            parse_bvh(text, strict=False)
        assert (e.value.line, e.value.column) == (14, 13)
