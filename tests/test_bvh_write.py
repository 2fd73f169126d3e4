"""BVH writer: exact round trips (hypothesis), precision option, atomic writes."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from motive.mocap import bvh_write
from motive.mocap.bvh_types import MAX_FRAME_TIME, MIN_FRAME_TIME, VALUE_LIMIT
from motive.mocap.bvh import BVH, CHANNEL_NAMES, BVHJoint, format_bvh, parse_bvh, read_bvh, write_bvh

# every BVH number lies within VALUE_LIMIT (1e12); the full range inside it, subnormals included
floats = st.floats(min_value=-VALUE_LIMIT, max_value=VALUE_LIMIT, allow_nan=False, width=64)
# rounding to a few digits may carry the largest values over the limit: keep the precision round trip below it
small_floats = st.floats(min_value=-1e11, max_value=1e11, allow_nan=False)
name_chars = st.characters(codec="utf-8", exclude_characters="{}\r\n\x0b\x0c\x1c\x1d\x1e\x1f\x85\u2028\u2029",
                           exclude_categories=("Zs", "Cc", "Cs"))
names = st.builds(
    lambda a, b, c: a + (" " + b if b else "") + c,
    st.text(name_chars, min_size=1, max_size=8),
    st.text(name_chars | st.just(":"), max_size=5),
    st.sampled_from(["", ":x", "_1"]),
)


@st.composite
def bvhs(draw: st.DrawFn, floats: st.SearchStrategy[float] = floats) -> BVH:
    n = draw(st.integers(1, 7))
    unique = draw(st.lists(names, min_size=n, max_size=n, unique=True))  # joint names are unique (issue 23)
    joints = []
    for i in range(n):
        # depth-first order: the parent is on the path from the last joint up to a root
        if i == 0:
            parent = -1
        else:
            path = [i - 1]
            while joints[path[-1]].parent >= 0:
                path.append(joints[path[-1]].parent)
            parent = draw(st.sampled_from(path + [-1]))
        k = draw(st.integers(0, 6))
        chans = tuple(draw(st.permutations(CHANNEL_NAMES))[:k])
        end = draw(st.none() | st.lists(floats, min_size=3, max_size=3))
        joints.append(BVHJoint(unique[i], parent, draw(st.lists(floats, min_size=3, max_size=3)), chans, end))
    C = sum(len(j.channels) for j in joints)
    F = draw(st.integers(0, 4))
    motion = draw(st.lists(floats, min_size=F * C, max_size=F * C))
    ft = draw(st.floats(min_value=MIN_FRAME_TIME, max_value=MAX_FRAME_TIME))  # the frame times a BVH may have
    return BVH(tuple(joints), ft, np.array(motion, dtype=np.float64).reshape(F, C))


def same_bits(a: BVH, b: BVH) -> bool:
    """Equal values and signs; a zero reads back as +0 (the writer never writes ``-0``)."""
    return a == b and np.array_equal(np.signbit(a.motion) & (a.motion != 0), np.signbit(b.motion) & (b.motion != 0))


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(bvhs())
def test_round_trip_exact(b: BVH) -> None:
    text = format_bvh(b)
    back = parse_bvh(text)
    assert same_bits(back, b)
    assert format_bvh(back) == text


@settings(max_examples=50, deadline=None)
@given(bvhs(small_floats), st.integers(1, 10))
def test_round_trip_to_precision(b: BVH, p: int) -> None:
    back = parse_bvh(format_bvh(b, precision=p))
    assert back.names == b.names and [j.channels for j in back.joints] == [j.channels for j in b.joints]
    np.testing.assert_allclose(back.motion, b.motion, rtol=10.0 ** (1 - p), atol=0)
    assert parse_bvh(format_bvh(back, precision=p)) == back


def test_write_read_file(tmp_path: Path) -> None:
    rng = np.random.default_rng(1)
    j = (
        BVHJoint("mixamorig:Hips", -1, [0.1, 0.2, 1 / 3], ("Xposition", "Yposition", "Zposition", "Zrotation", "Yrotation", "Xrotation")),
        BVHJoint("Left Arm", 0, [1e-300, -0.0, 5e11], ("Xrotation",), [1, 2, 3]),
        BVHJoint("Prop", -1, [0, 0, 0], ()),
    )
    b = BVH(j, 1 / 120, rng.normal(size=(10, 7)) * 100)
    p = write_bvh(b, tmp_path / "out.bvh")
    assert p == tmp_path / "out.bvh"
    back = read_bvh(p)
    assert same_bits(back, b) and back.frame_time == 1 / 120
    assert [f.name for f in tmp_path.iterdir()] == ["out.bvh"]


def test_atomic_write_leaves_old_file(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    b = BVH((BVHJoint("a", -1, [0, 0, 0], ("Xrotation",)),), 0.1, [[1.0]])
    target = tmp_path / "x.bvh"
    target.write_text("old")

    def boom(src: str, dst: str) -> None:
        raise OSError("disk full")

    monkeypatch.setattr(bvh_write.os, "replace", boom)
    with pytest.raises(OSError, match="disk full"):
        write_bvh(b, target)
    assert target.read_text() == "old"
    assert sorted(os.listdir(tmp_path)) == ["x.bvh"]


def test_bad_precision_and_bad_order() -> None:
    b = BVH((BVHJoint("a", -1, [0, 0, 0]),), 0.1)
    with pytest.raises(ValueError):
        format_bvh(b, precision=0)
    # a joint after another root's subtree claiming the first root as parent is not depth first
    bad = BVH((BVHJoint("a", -1, [0, 0, 0]), BVHJoint("b", -1, [0, 0, 0]), BVHJoint("c", 0, [0, 0, 0])), 0.1)
    with pytest.raises(ValueError, match="depth-first"):
        format_bvh(bad)


def test_exported_bvh_has_no_negative_zero(tmp_path: Path) -> None:
    """Issue 12: exported BVH files held ``-0`` values."""
    j = (BVHJoint("a", -1, [-0.0, 0.0, -0.0], ("Xposition", "Zrotation"), [-0.0, 1.0, 0.0]),)
    motion = np.array([[-0.0, -0.0], [-1e-300 * 0.0, 2.5], [-0.0, -0.5]])
    for precision in (None, 3, 9):
        text = format_bvh(BVH(j, 0.1, motion), precision=precision)
        assert not any(tok in ("-0", "-0.0") or tok.startswith("-0.0") and float(tok) == 0 for tok in text.split()), text
        assert parse_bvh(text).motion[2, 1] == -0.5


def test_motion_columns_short_and_exact() -> None:
    """Columns of short decimals are written in the fewest fixed decimals, other columns exactly with repr."""
    j = (BVHJoint("a", -1, [0, 0, 0], ("Xposition", "Yposition", "Zposition")),)
    m = np.array([[9.3722, 0.0, 1 / 3], [-17.0, 0.0, 0.1 + 0.2], [1.5, 0.0, 1e12], [2.0, 0.0, 5e-324]])
    text = format_bvh(BVH(j, 0.1, m))
    rows = text.splitlines()[-4:]
    assert rows[0].split()[:2] == ["9.3722", "0"] and rows[1].split()[0] == "-17.0000"
    assert [r.split()[2] for r in rows] == [repr(1 / 3), repr(0.1 + 0.2), "1000000000000.0", "5e-324"]
    assert parse_bvh(text).motion.tobytes() == m.tobytes()
    m2 = np.array([[9.3722, 0.0, 2.5]])
    assert format_bvh(BVH(j, 0.1, m2)).splitlines()[-1] == "9.3722 0 2.5"


def test_written_file_mode_follows_umask(tmp_path: Path) -> None:
    """Issue 12: exported BVH files were created 0600 whatever the umask; now as any new file, or as the one replaced."""
    b = BVH((BVHJoint("a", -1, [0, 0, 0], ("Xrotation",)),), 0.1, [[1.0]])
    old = os.umask(0o027)
    try:
        p = write_bvh(b, tmp_path / "new.bvh")
        assert p.stat().st_mode & 0o777 == 0o640
        os.umask(0o002)
        assert write_bvh(b, tmp_path / "new2.bvh").stat().st_mode & 0o777 == 0o664
        os.chmod(p, 0o604)
        assert write_bvh(b, p).stat().st_mode & 0o777 == 0o604
    finally:
        os.umask(old)


@st.composite
def fixed_point_motion(draw: st.DrawFn) -> np.ndarray:
    """Columns of decimals with 0 to 6 places (what capture files hold), some constant, some negative."""
    F, C = draw(st.integers(1, 9)), draw(st.integers(1, 8))
    cols = []
    for _ in range(C):
        d = draw(st.integers(0, 6))
        top = draw(st.sampled_from([9, 10**3, 10**6, 10**9 - 1]))
        ints = draw(st.lists(st.integers(-top * 10**d, top * 10**d), min_size=F, max_size=F))
        if draw(st.booleans()):
            ints = [ints[0]] * F
        cols.append(np.array(ints, dtype=np.float64) / 10.0**d)
    return np.stack(cols, axis=1)


@settings(max_examples=200, deadline=None)
@given(fixed_point_motion(), st.sampled_from([1, 7, 1 << 16]))
def test_fixed_point_rows_are_what_percent_writes(m: np.ndarray, block: int) -> None:
    """The vectorised digits equal Python's ``'%.{d}f' % value`` for every value, in blocks of any size."""
    m = m + 0.0
    fmts = [bvh_write._column_formats(m[:, c : c + 1], None)[0] for c in range(m.shape[1])]
    want = "".join(" ".join(f % v for f, v in zip(fmts, row)) + "\n" for row in m.tolist())
    old = bvh_write._BLOCK_VALUES
    bvh_write._BLOCK_VALUES = block
    try:
        assert bvh_write._motion_text(m, None) == want
    finally:
        bvh_write._BLOCK_VALUES = old
