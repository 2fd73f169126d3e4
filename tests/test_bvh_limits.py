"""Issue 13, items 2 and 9: frame counts backed by data, bounded numbers, clean joint names."""

from __future__ import annotations

import time
import tracemalloc
import warnings

import numpy as np
import pytest

from motive.mocap import BVH, BVHError, BVHJoint, BVHWarning, format_bvh, forward_kinematics, parse_bvh
from motive.mocap.bvh_fk import MAX_JOINT_FRAMES
from motive.mocap.bvh_types import VALUE_LIMIT

ZERO_CHANNELS = "HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 0\n}\nMOTION\nFrames: {n}\nFrame Time: 0.1\n{rows}"
ONE_CHANNEL = "HIERARCHY\nROOT a\n{{\nOFFSET 0 0 0\nCHANNELS 1 Xposition\n}}\nMOTION\nFrames: {n}\nFrame Time: 0.1\n{rows}"


@pytest.mark.parametrize("n", [10**12, 200_000_000])
def test_zero_channel_frame_count_must_be_backed_by_rows(n: int) -> None:
    """A 90-byte file declaring 10**12 frames of no channels: refused strictly, 0 frames leniently, no allocation."""
    text = ZERO_CHANNELS.replace("{n}", str(n)).replace("{rows}", "")
    assert len(text) < 100
    with pytest.raises(BVHError, match=rf"'Frames: {n}'.*no channels.*0 \(empty\) frame rows") as e:
        parse_bvh(text, source="z.bvh")
    assert (e.value.source, e.value.line, e.value.column) == ("z.bvh", 8, 9)
    t0 = time.perf_counter()
    with pytest.warns(BVHWarning, match="reading 0 frames"):
        b = parse_bvh(text, strict=False)
    g, p = forward_kinematics(b)
    assert b.n_frames == 0 and g.shape == (0, 1, 4) and p.shape == (0, 1, 3)
    assert time.perf_counter() - t0 < 1.0


def test_zero_channel_rows_that_are_there_count() -> None:
    text = ZERO_CHANNELS.replace("{n}", "5").replace("{rows}", "\n\n\n")
    with pytest.warns(BVHWarning, match="holds 3"):
        assert parse_bvh(text, strict=False).n_frames == 3
    assert parse_bvh(ZERO_CHANNELS.replace("{n}", "3").replace("{rows}", "\n\n\n")).n_frames == 3
    b = BVH((BVHJoint("a", -1, [0, 0, 0]),), 0.1, np.zeros((4, 0)))
    assert parse_bvh(format_bvh(b)) == b  # the writer's empty rows read back


def test_lenient_read_allocates_only_frames_present() -> None:
    text = ONE_CHANNEL.format(n=10**15, rows="1\n2\n3\n")
    with pytest.raises(BVHError, match="declares"):
        parse_bvh(text)
    tracemalloc.start()
    try:
        with pytest.warns(BVHWarning, match="reading the 3 complete frames"):
            b = parse_bvh(text, strict=False)
        forward_kinematics(b)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert b.n_frames == 3 and peak < 1_000_000


def test_forward_kinematics_refuses_too_many_joint_frames() -> None:
    joints = tuple(BVHJoint(f"j{i}", i - 1, [0, 1, 0]) for i in range(9))
    b = BVH(joints, 0.1, np.zeros((1000, 0)))
    with pytest.raises(BVHError, match=r"1000 frames x 9 joints = 9,000 joint-frames exceed the limit of 8,999"):
        forward_kinematics(b, max_joint_frames=8999)
    assert forward_kinematics(b, max_joint_frames=9000)[1].shape == (1000, 9, 3)
    assert MAX_JOINT_FRAMES >= 2**23


@pytest.mark.parametrize("char", ["\x00", "\x01", "\t", "\x7f", "\x85", "\u2028"])
def test_nul_and_control_characters_in_joint_names_are_refused(char: str) -> None:
    text = f"HIERARCHY\nROOT Hips\n{{\nOFFSET 0 0 0\nJOINT Left{char}Arm\n{{\nOFFSET 0 1 0\n}}\n}}\nMOTION\nFrames: 0\nFrame Time: 0.1\n"
    with pytest.raises(BVHError, match="control character|not allowed") as e:
        parse_bvh(text, source="n.bvh")
    assert e.value.source == "n.bvh" and e.value.line == 5 and e.value.column == 11
    with pytest.raises(BVHError, match="not allowed"):
        BVHJoint(f"a{char}b", -1, [0, 0, 0])


@pytest.mark.parametrize("value", ["1e308", "-1e13", "inf", "nan", "1e999"])
@pytest.mark.parametrize("wrapped", [False, True])
def test_huge_or_nonfinite_positions_are_refused_with_line_and_column(value: str, wrapped: bool) -> None:
    """A position of 1e308 used to give infinite positions; now a BVHError at its line and column."""
    head = ("HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 3 Xposition Yposition Zposition\n}\n"
            "MOTION\nFrames: 2\nFrame Time: 0.1\n")
    rows = f"1 2 3\n4 {value} 6\n" if not wrapped else f"1 2\n3\n4 {value} 6\n"
    with pytest.raises(BVHError, match="not finite|out of range|expected a number") as e:
        parse_bvh(head + rows, source="p.bvh", strict=False)
    assert (e.value.line, e.value.column) == ((11, 3) if not wrapped else (12, 3))
    with pytest.raises(BVHError, match="not finite|out of range|expected an OFFSET") as e:
        parse_bvh(head.replace("OFFSET 0 0 0", f"OFFSET 0 {value} 0"), source="p.bvh")
    assert (e.value.line, e.value.column) == (4, 10)
    with pytest.raises(BVHError, match="finite|within"):
        BVHJoint("a", -1, [0, float(value) if value != "1e999" else np.inf, 0])


def test_values_at_the_limit_stay_finite_down_a_deep_chain() -> None:
    n = 2000
    joints = tuple(BVHJoint(f"j{i}", i - 1, [VALUE_LIMIT, -VALUE_LIMIT, VALUE_LIMIT], ("Xposition", "Zrotation"))
                   for i in range(n))
    m = np.tile([VALUE_LIMIT, VALUE_LIMIT], (2, n))
    g, p = forward_kinematics(BVH(joints, 0.1, m))
    assert np.isfinite(p).all() and np.isfinite(g).all()
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        parse_bvh(format_bvh(BVH(joints, 0.1, m)))
