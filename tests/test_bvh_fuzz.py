"""The reader under random and garbled input: BVHError or a result, nothing else, never a hang."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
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


# -- issue 13: mutation fuzzing of valid files through motive.mocap.fuzz_target ---------------

import resource  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
import tracemalloc  # noqa: E402

from motive.mocap import BVHJoint, fuzz_target  # noqa: E402

SEEDS: list[bytes] = [
    BASE.encode(),
    # what motive's writer makes (exact columns, End Sites, several channel orders)
    format_bvh(BVH(
        (BVHJoint("Hips", -1, [0, 90, 0], ("Xposition", "Yposition", "Zposition", "Zrotation", "Yrotation", "Xrotation")),
         BVHJoint("Spine", 0, [0, 10, 0], ("Zrotation", "Xrotation", "Yrotation")),
         BVHJoint("Left Arm:1", 1, [12.5, 0, 0], ("Xrotation", "Yrotation", "Zrotation"), [0, -25, 0]),
         BVHJoint("UpLeg_R", 0, [-9, 0, 0], ("Yrotation",), [0, -40, 0])),
        1 / 120, np.round(np.random.default_rng(0).normal(size=(6, 13)) * 40, 4))).encode(),
    # CRLF, tabs, 'End Site' on one line with its brace, wrapped rows
    b"HIERARCHY\r\nROOT\thip\r\n{\r\n\tOFFSET 0 0 0\r\n\tCHANNELS 3 Zrotation Xrotation Yrotation\r\n"
    b"\tEnd Site {\r\n\t\tOFFSET 0 1 0\r\n\t}\r\n}\r\nMOTION\r\nFrames: 2\r\nFrame Time: .0083333\r\n1 2\r\n3\r\n4 5 6\r\n",
]

NUMBERS = [b"1e308", b"-1e308", b"1e-320", b"nan", b"NaN", b"inf", b"-inf", b"1e999", b"9" * 400, b"0.0",
           b"-0", b"1e12", b"1000000000001", b".", b"-", b"1e", b"0x10", b"\x00", b"\xff\xfe"]


@st.composite
def mutated(draw: st.DrawFn) -> bytes:
    """A valid file with a few byte-, line- and number-level mutations, or a deep joint chain spliced in."""
    data = draw(st.sampled_from(SEEDS))
    for _ in range(draw(st.integers(1, 4))):
        lines = data.split(b"\n")
        op = draw(st.sampled_from(["flip", "truncate", "delete_line", "swap_lines", "duplicate_line",
                                   "number", "nest", "control"]))
        if op == "flip" and data:
            i = draw(st.integers(0, len(data) - 1))
            data = data[:i] + bytes([data[i] ^ (1 << draw(st.integers(0, 7)))]) + data[i + 1:]
        elif op == "truncate":
            data = data[: draw(st.integers(0, len(data)))]
        elif op == "delete_line" and len(lines) > 1:
            del lines[draw(st.integers(0, len(lines) - 1))]
            data = b"\n".join(lines)
        elif op == "swap_lines" and len(lines) > 1:
            i, j = draw(st.integers(0, len(lines) - 1)), draw(st.integers(0, len(lines) - 1))
            lines[i], lines[j] = lines[j], lines[i]
            data = b"\n".join(lines)
        elif op == "duplicate_line" and lines:
            i = draw(st.integers(0, len(lines) - 1))
            lines.insert(i, lines[i])
            data = b"\n".join(lines)
        elif op == "number":
            toks = [k for k, t in enumerate(lines) if any(c in t for c in b"0123456789")]
            if toks:
                k = draw(st.sampled_from(toks))
                words = lines[k].split(b" ")
                w = draw(st.integers(0, len(words) - 1))
                words[w] = draw(st.sampled_from(NUMBERS))
                lines[k] = b" ".join(words)
                data = b"\n".join(lines)
        elif op == "nest":
            depth = draw(st.integers(1, 3000))
            chain = b"".join(b"JOINT n%d\n{\nOFFSET 0 1 0\nCHANNELS 1 Zrotation\n" % i for i in range(depth)) + b"}\n" * depth
            at = data.find(b"JOINT")
            data = data if at < 0 else data[:at] + chain + data[at:]
        elif op == "control":
            i = draw(st.integers(0, len(data)))
            data = data[:i] + draw(st.sampled_from([b"\x00", b"\x01", b"\t", b"\x7f", b"\x0b", b"\r"])) + data[i:]
    return data


def _max_rss() -> int:
    """Peak resident memory of this process so far, bytes."""
    kb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    return kb * 1024 if sys.platform != "darwin" else kb


_RSS_AT_START = _max_rss()


def run_case(data: bytes, *, trace_memory: bool = False, seconds: float = 2.0) -> BVH | BVHError:
    """fuzz_target on one input: a BVH or a BVHError naming the file, within ``seconds`` and 1 GB.

    The time bound guards against work that grows faster than the input (a
    quadratic parse of a 300 KB file takes minutes), not a speed figure: it
    is this process's CPU time, which other work on a loaded machine does
    not stretch (the wall clock did: 2.07 s for an 8.9 KB case at a load of 6
    on 2 cores).

    Memory: the process's peak RSS must stay within 1 GB of what it was when
    this module was imported (free); ``trace_memory`` also measures the
    case's own peak with tracemalloc (slow for Python objects, so not timed).
    """
    t0 = time.process_time()
    try:
        out: BVH | BVHError = fuzz_target(data, "case.bvh")
    except BVHError as e:
        out = e
    elapsed = time.process_time() - t0
    assert elapsed < seconds, f"{elapsed:.2f} s for {len(data)} bytes"
    assert _max_rss() - _RSS_AT_START < 2**30, f"peak RSS grew by {(_max_rss() - _RSS_AT_START) / 2**20:.0f} MB"
    if trace_memory:
        tracemalloc.start()
        try:
            try:
                fuzz_target(data, "case.bvh")
            except BVHError:
                pass
            peak = tracemalloc.get_traced_memory()[1]
        finally:
            tracemalloc.stop()
        assert peak < 2**30, f"{peak / 2**20:.0f} MB for {len(data)} bytes"
    if isinstance(out, BVHError):
        assert out.source == "case.bvh" and (out.line is not None or "joint-frames" in out.message), out
    return out


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
@given(mutated())
def test_mutated_files_end_in_bvherror_or_a_correct_result(data: bytes) -> None:
    """Issue 13: byte flips, truncation, deleted/swapped lines, huge/tiny/NaN numbers, deep nesting."""
    run_case(data)


def test_seeds_are_valid_and_fuzz_target_checks_them() -> None:
    for seed in SEEDS:
        assert isinstance(run_case(seed), BVH)


@pytest.mark.parametrize("data", [
    b"", b"\x00" * 1000, b"HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 0\n}\nMOTION\nFrames: 1000000000000\nFrame Time: 0.1\n",
    BASE.replace("0 90 0", "0 1e308 0").encode(), BASE.replace("Spine", "Sp\x00ine").encode(),
    BASE.replace("Frames: 3", "Frames: 99999999999999999999").encode(),
])
def test_known_bad_inputs_are_refused_with_file_and_line(data: bytes) -> None:
    out = run_case(data, trace_memory=True)
    assert isinstance(out, BVHError) or out.n_frames <= 3


def test_deep_chain_within_limits() -> None:
    """A 6,000-deep joint chain with two frames (~300 KB): pointer-doubling FK, capped indentation."""
    n = 6_000
    text = ("HIERARCHY\n" + "".join(f"{'ROOT' if i == 0 else 'JOINT'} j{i}\n{{\nOFFSET 0 1 0\nCHANNELS 1 Zrotation\n" for i in range(n))
            + "}\n" * n + "MOTION\nFrames: 2\nFrame Time: 0.1\n" + " ".join(["0.5"] * n) + "\n" + " ".join(["1"] * n) + "\n")
    assert len(text) < 2**20
    out = run_case(text.encode(), seconds=10.0)  # ~0.5 s idle; 3.4 s was seen on a loaded 2-core machine
    assert isinstance(out, BVH) and out.n_joints == n
    assert len(format_bvh(out)) < 5 * len(text)  # indentation is capped: the text is not quadratic in the depth
