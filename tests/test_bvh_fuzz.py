"""The reader under random and garbled input: BVHError or a result, nothing else, never a hang."""

from __future__ import annotations

import warnings

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from motive.mocap.bvh import BVH, BVHError, format_bvh, parse_bvh

BASE = """HIERARCHY
ROOT Hips
{
  OFFSET 1 2 3
  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
  JOINT Spine {
    OFFSET 0 10 0
    CHANNELS 2 Zrotation Xrotation
    End Site
    {
      OFFSET 0 5 0
    }
  }
  JOINT Leg
  {
    OFFSET 0 -10 0
    CHANNELS 1 Yrotation
  }
}
ROOT Prop
{
  OFFSET 0 0 0
}
MOTION
Frames: 3
Frame Time: .0333333
0 90 0 10 20 30 1 2 3
1 91 2 11 21 31 4 5 6
-.2E1 3e+00 2 11 21 31 4 5
6
"""

PIECES = ["{", "}", "OFFSET", "CHANNELS", "JOINT", "ROOT", "End Site", "MOTION", "Frames:", "Frame Time:",
          "\n", "\r", "\t", " ", "0", "-1.5", "nan", "1e999", "Xrotation", "6", "3", "#", "\x00", "é", ":"]


@st.composite
def garbled(draw: st.DrawFn) -> str:
    text = BASE
    for _ in range(draw(st.integers(1, 6))):
        op = draw(st.sampled_from(["insert", "delete", "replace", "truncate", "duplicate"]))
        i = draw(st.integers(0, len(text)))
        if op == "insert":
            text = text[:i] + draw(st.sampled_from(PIECES) | st.text(max_size=3)) + text[i:]
        elif op == "delete":
            text = text[:i] + text[i + draw(st.integers(1, 20)) :]
        elif op == "replace":
            text = text[:i] + draw(st.sampled_from(PIECES)) + text[i + 1 :]
        elif op == "truncate":
            text = text[:i]
        else:
            j = draw(st.integers(i, min(len(text), i + 60)))
            text = text[:j] + text[i:j] + text[j:]
    return text


def check(text: str, strict: bool) -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            b = parse_bvh(text, strict=strict)
        except BVHError:
            return
    assert isinstance(b, BVH)
    assert np.isfinite(b.motion).all()
    assert b.motion.shape[1] == sum(len(j.channels) for j in b.joints)
    assert parse_bvh(format_bvh(b)) == b


@settings(max_examples=400, deadline=2000, suppress_health_check=[HealthCheck.too_slow])
@given(garbled(), st.booleans())
def test_garbled_input(text: str, strict: bool) -> None:
    check(text, strict)


@settings(max_examples=200, deadline=2000)
@given(st.text(max_size=300), st.booleans())
def test_random_text(text: str, strict: bool) -> None:
    check(text, strict)
    check("HIERARCHY\nROOT a\n{\n" + text, strict)
    check(BASE[: BASE.index("0 90")] + text, strict)


def test_base_is_valid() -> None:
    b = parse_bvh(BASE)
    assert b.names == ("Hips", "Spine", "Leg", "Prop") and b.n_frames == 3


def test_deep_nesting_does_not_recurse() -> None:
    n = 5000
    text = "HIERARCHY\n" + "".join(f"{'ROOT' if i == 0 else 'JOINT'} j{i}\n{{\nOFFSET 0 1 0\n" for i in range(n))
    text += "}\n" * n + "MOTION\nFrames: 0\nFrame Time: 0.1\n"
    b = parse_bvh(text)
    assert b.n_joints == n and b.parents[-1] == n - 2
    assert parse_bvh(format_bvh(b)) == b


def test_huge_declared_frame_count_is_cheap() -> None:
    text = BASE.replace("Frames: 3", "Frames: 99999999999999999999")
    try:
        parse_bvh(text)
    except BVHError as e:
        assert "declares" in str(e)
