"""BVH reader: every case of DESIGN.md's "BVH in the wild" list and issue 5."""

from __future__ import annotations

import os
import warnings
from pathlib import Path

import numpy as np
import pytest

from motive.mocap.bvh import BVHError, BVHWarning, parse_bvh, read_bvh

SIMPLE = """HIERARCHY
ROOT Hips
{
\tOFFSET 1 2 3
\tCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
\tJOINT Spine
\t{
\t\tOFFSET 0 10 0
\t\tCHANNELS 3 Zrotation Yrotation Xrotation
\t\tEnd Site
\t\t{
\t\t\tOFFSET 0 5 0
\t\t}
\t}
}
MOTION
Frames: 2
Frame Time: 0.0333333
0 90 0 10 20 30 1 2 3
1 91 2 11 21 31 4 5 6
"""


def write(tmp_path: Path, text: str, name: str = "t.bvh", newline: str = "\n") -> Path:
    p = tmp_path / name
    p.write_bytes(text.replace("\n", newline).encode("utf-8"))
    return p


def test_simple(tmp_path: Path) -> None:
    b = read_bvh(write(tmp_path, SIMPLE))
    assert b.names == ("Hips", "Spine")
    assert b.parents.tolist() == [-1, 0]
    assert b.joints[0].channels == ("Xposition", "Yposition", "Zposition", "Zrotation", "Xrotation", "Yrotation")
    assert b.joints[1].end_site.tolist() == [0, 5, 0]
    assert b.joints[0].end_site is None
    assert b.frame_time == 0.0333333
    assert b.motion.shape == (2, 9)
    assert b.motion[1].tolist() == [1, 91, 2, 11, 21, 31, 4, 5, 6]
    assert b.channel("Spine", "Xrotation").tolist() == [3, 6]
    with pytest.raises(ValueError):
        b.motion[0, 0] = 5  # read-only


@pytest.mark.parametrize("newline", ["\n", "\r\n", "\r"])
def test_line_endings(tmp_path: Path, newline: str) -> None:
    b = read_bvh(write(tmp_path, SIMPLE, newline=newline))
    assert b == parse_bvh(SIMPLE)


def test_line_numbers_with_lone_cr(tmp_path: Path) -> None:
    bad = SIMPLE.replace("OFFSET 0 10 0", "OFFSET 0 x 0")
    with pytest.raises(BVHError) as e:
        read_bvh(write(tmp_path, bad, newline="\r"))
    assert (e.value.line, e.value.column) == (8, 12)
    assert "t.bvh:8:12" in str(e.value)


@pytest.mark.parametrize("spelling", ["End Site", "END SITE", "end site", "EndSite", "End\tsite"])
def test_end_site_any_case(spelling: str) -> None:
    b = parse_bvh(SIMPLE.replace("End Site", spelling))
    assert b.joints[1].end_site.tolist() == [0, 5, 0]


def test_leaf_without_end_site() -> None:
    text = SIMPLE.replace("\t\tEnd Site\n\t\t{\n\t\t\tOFFSET 0 5 0\n\t\t}\n", "")
    b = parse_bvh(text)
    assert b.joints[1].end_site is None and b.n_joints == 2


def test_brace_on_name_line_and_names_with_colon_and_spaces() -> None:
    text = SIMPLE.replace("ROOT Hips\n{", "ROOT mixamorig:Hips {").replace("JOINT Spine\n\t{", "JOINT Left Upper Arm{")
    b = parse_bvh(text)
    assert b.names == ("mixamorig:Hips", "Left Upper Arm")


def test_keywords_any_case_and_tabs() -> None:
    text = SIMPLE.replace("OFFSET", "offset").replace("CHANNELS", "Channels").replace("JOINT", "Joint")
    text = text.replace("Frames: 2", "Frames:\t2").replace(" ", "\t")
    assert parse_bvh(text) == parse_bvh(SIMPLE)


@pytest.mark.parametrize(
    "chans, row",
    [
        ("0", ""),
        ("1 Yrotation", "7"),
        ("2 Xrotation Zrotation", "7 8"),
        ("3 Xposition Yposition Zposition", "7 8 9"),
        ("3 Zrotation Yrotation Xrotation", "7 8 9"),
        ("4 Xrotation Yposition Zrotation Yrotation", "7 8 9 10"),
        ("6 Zrotation Xrotation Yrotation Xposition Yposition Zposition", "1 2 3 4 5 6"),
    ],
)
def test_channel_counts_on_any_joint(chans: str, row: str) -> None:
    text = SIMPLE.replace("CHANNELS 3 Zrotation Yrotation Xrotation", f"CHANNELS {chans}")
    rows = f"0 90 0 10 20 30 {row}\n0 90 0 10 20 30 {row}\n"
    text = text[: text.index("0 90 0")] + rows
    b = parse_bvh(text)
    n = int(chans.split()[0])
    assert len(b.joints[1].channels) == n
    assert b.motion.shape == (2, 6 + n)
    if n:
        assert b.motion[0, 6:].tolist() == [float(x) for x in row.split()]


def test_missing_channels_line_means_zero() -> None:
    text = SIMPLE.replace("\t\tCHANNELS 3 Zrotation Yrotation Xrotation\n", "")
    text = text[: text.index("0 90 0")] + "0 90 0 10 20 30\n1 1 1 1 1 1\n"
    assert parse_bvh(text).joints[1].channels == ()


def test_several_roots() -> None:
    second = "ROOT Prop\n{\n\tOFFSET 5 5 5\n\tCHANNELS 3 Xposition Yposition Zposition\n}\n"
    text = SIMPLE.replace("MOTION", second + "MOTION")
    text = text.replace("0 90 0 10 20 30 1 2 3\n", "0 90 0 10 20 30 1 2 3 7 8 9\n")
    text = text.replace("1 91 2 11 21 31 4 5 6\n", "1 91 2 11 21 31 4 5 6 7 8 9\n")
    b = parse_bvh(text)
    assert b.names == ("Hips", "Spine", "Prop") and b.parents.tolist() == [-1, 0, -1]
    assert b.channel("Prop", "Zposition").tolist() == [9, 9]


@pytest.mark.parametrize("ft, value", [(".0083333", 0.0083333), ("-.2E1", None), ("3e+00", 3.0), ("1.", 1.0)])
def test_number_forms(ft: str, value: float | None) -> None:
    text = SIMPLE.replace("Frame Time: 0.0333333", f"Frame Time: {ft}")
    if value is None:
        with pytest.raises(BVHError, match="frame time >= 0"):
            parse_bvh(text)
        return
    assert parse_bvh(text).frame_time == value
    b = parse_bvh(SIMPLE.replace("0 90 0 10", "-.2E1 3e+00 .5 +1.5e-1"))
    assert b.motion[0, :4].tolist() == [-2.0, 3.0, 0.5, 0.15]
    assert parse_bvh(SIMPLE.replace("OFFSET 1 2 3", "OFFSET -.2E1 3e+00 .0083333")).joints[0].offset.tolist() == [
        -2.0,
        3.0,
        0.0083333,
    ]


def test_frames_zero_skeleton_only() -> None:
    text = SIMPLE[: SIMPLE.index("Frames:")] + "Frames: 0\nFrame Time: 0.01\n"
    b = parse_bvh(text)
    assert b.motion.shape == (0, 9) and b.n_frames == 0
    assert b.forward_kinematics()[1].shape == (0, 2, 3)


def test_wrapped_rows() -> None:
    text = SIMPLE.replace("0 90 0 10 20 30 1 2 3\n", "0 90 0\n10 20 30\n1 2 3\n").replace(
        "1 91 2 11 21 31 4 5 6\n", "1 91 2 11 21\n 31 4 5 6\n\n"
    )
    assert parse_bvh(text) == parse_bvh(SIMPLE)


def test_fewer_frames_than_declared_strict_and_lenient() -> None:
    text = SIMPLE.replace("Frames: 2", "Frames: 5")
    with pytest.raises(BVHError, match="declares 5 frames") as e:
        parse_bvh(text)
    assert e.value.line is not None
    with pytest.warns(BVHWarning, match="2 complete frames"):
        b = parse_bvh(text, strict=False)
    assert b.n_frames == 2 and b.motion[1, 0] == 1


def test_truncated_last_row_is_reported_not_padded() -> None:
    text = SIMPLE[: SIMPLE.rindex(" 5 6")] + "\n"
    with pytest.raises(BVHError, match="7 values of frame 2"):
        parse_bvh(text)
    with pytest.warns(BVHWarning):
        b = parse_bvh(text, strict=False)
    assert b.n_frames == 1


def test_more_values_than_declared() -> None:
    text = SIMPLE.replace("Frames: 2", "Frames: 1")
    with pytest.raises(BVHError, match="more values") as e:
        parse_bvh(text)
    assert e.value.line == 20
    with pytest.warns(BVHWarning):
        assert parse_bvh(text, strict=False).n_frames == 1


def test_short_and_long_row_do_not_misalign() -> None:
    # same total count, but row 1 lacks a value that row 2 has in excess
    text = SIMPLE.replace("30 1 2 3\n", "30 1 2\n").replace("31 4 5 6\n", "31 3 4 5 6\n")
    with pytest.raises(BVHError, match="middle of a line") as e:
        parse_bvh(text)
    assert (e.value.line, e.value.column) == (20, 3)  # frame 1 took the "1" of line 20


@pytest.mark.parametrize("bad", ["nan", "inf", "-Infinity", "1e999", "1_0", "0x1p3", "1,5", "abc", "1.2.3", "--1", "5e"])
def test_bad_motion_values_name_line_and_column(bad: str) -> None:
    text = SIMPLE.replace("1 91 2 11", f"1 91 {bad} 11")
    with pytest.raises(BVHError) as e:
        parse_bvh(text, source="x.bvh")
    assert (e.value.source, e.value.line, e.value.column) == ("x.bvh", 20, 6)


@pytest.mark.parametrize(
    "old, new, expect",
    [
        ("HIERARCHY", "HIERARCH", "HIERARCHY"),
        ("OFFSET 1 2 3", "OFFSET 1 2", "OFFSET z"),
        ("OFFSET 1 2 3", "OFFSET 1 2 nan", "OFFSET z"),
        ("CHANNELS 3 Zrotation", "CHANNELS 3 Wrotation", "channel name"),
        ("CHANNELS 3 Zrotation Yrotation", "CHANNELS 3 Zrotation Zrotation", "distinct"),
        ("CHANNELS 3 Zrotation", "CHANNELS 7 Zrotation", "0 to 6"),
        ("CHANNELS 3 Zrotation", "CHANNELS x Zrotation", "number of channels"),
        ("JOINT Spine", "JOINT", "joint name"),
        ("Frames: 2", "Frames: two", "number of frames"),
        ("Frames: 2", "Frame: 2", "Frames:"),
        ("Frame Time: 0.0333333", "Frame Time: fast", "frame time"),
        ("\t}\n}\nMOTION", "\t}\nMOTION", "OFFSET, CHANNELS, JOINT"),
        ("MOTION", "ROOT", "joint name"),
        ("End Site", "End Sight", "Site"),
    ],
)
def test_hierarchy_errors(old: str, new: str, expect: str) -> None:
    assert old in SIMPLE
    with pytest.raises(BVHError, match=expect) as e:
        parse_bvh(SIMPLE.replace(old, new, 1), source="h.bvh")
    assert e.value.line is not None and str(e.value).startswith("h.bvh:")


def test_unexpected_end_of_file() -> None:
    with pytest.raises(BVHError, match="end of file"):
        parse_bvh(SIMPLE[: SIMPLE.index("MOTION")])
    with pytest.raises(BVHError, match="end of file"):
        parse_bvh("")


def test_position_mode_and_scale() -> None:
    b = parse_bvh(SIMPLE, position_mode="add", scale=0.01)
    assert b.position_mode == "add"
    np.testing.assert_allclose(b.joints[0].offset, [0.01, 0.02, 0.03])
    np.testing.assert_allclose(b.motion[1, :3], [0.01, 0.91, 0.02])
    assert b.motion[1, 3] == 11  # angles untouched
    with pytest.raises(ValueError):
        parse_bvh(SIMPLE, position_mode="bogus")  # type: ignore[arg-type]


def test_error_is_value_error() -> None:
    assert issubclass(BVHError, ValueError)


def test_lenient_mode_is_quiet_on_good_files() -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        parse_bvh(SIMPLE, strict=False)


def _chain(n: int, name: str = "j") -> str:
    """A BVH text of a chain of ``n`` joints (one rotation channel each below the root), 3 frames."""
    lines = ["HIERARCHY", f"ROOT {name}0", "{", "OFFSET 0 0 0", "CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation"]
    for i in range(1, n):
        lines += [f"JOINT {name}{i}", "{", "OFFSET 0 1 0", "CHANNELS 1 Zrotation"]
    lines += ["}"] * n + ["MOTION", "Frames: 3", "Frame Time: 0.01"]
    rng = np.random.default_rng(n)
    rows = [" ".join(f"{v:.4f}" for v in rng.uniform(-90, 90, 5 + n)) for _ in range(3)]
    return "\n".join(lines + rows) + "\n"


@pytest.mark.parametrize(
    "case",
    ["lf", "crlf", "cr", "long_header", "latin1_name", "wrapped_rows", "blank_lines", "data_on_frame_time_line"],
)
def test_read_bvh_equals_parse_of_the_text(tmp_path: Path, case: str) -> None:
    """read_bvh hands the rows to numpy from the file when it can; the result is parse_bvh's."""
    text, encoding = _chain(4), "utf-8"
    if case == "long_header":  # the header does not fit in the first bytes read
        text = _chain(3000)
    elif case == "latin1_name":
        text, encoding = _chain(4, name="j\u00e9"), "latin-1"
    elif case == "wrapped_rows":
        head, rows = text.split("Frame Time: 0.01\n")
        text = head + "Frame Time: 0.01\n" + "".join(" ".join(r.split()[:3]) + "\n" + " ".join(r.split()[3:]) + "\n"
                                                    for r in rows.splitlines())
    elif case == "blank_lines":
        text = text.replace("\n", "\n\n", 3).replace("Frame Time: 0.01\n", "Frame Time: 0.01\n\n  \n") + "\n\n"
    elif case == "data_on_frame_time_line":
        text = text.replace("Frame Time: 0.01\n", "Frame Time: 0.01 ")
    newline = {"crlf": "\r\n", "cr": "\r"}.get(case, "\n")
    p = tmp_path / "t.bvh"
    p.write_bytes(text.replace("\n", newline).encode(encoding))
    got, want = read_bvh(p), parse_bvh(text)
    assert got == want and got.names == want.names
    assert np.array_equal(np.signbit(got.motion), np.signbit(want.motion))


@pytest.mark.parametrize(
    "change",
    [("0.01\n", "0.01\nnan "), ("Frames: 3", "Frames: 4"), ("Frames: 3", "Frames: 2"), ("OFFSET 0 1 0", "OFFSET 0 1e13 0"),
     ("Frames: 3", f"Frames: {10**15}")],
    ids=["nan", "short", "long", "big_offset", "unbacked_count"],
)
@pytest.mark.parametrize("strict", [True, False])
def test_read_bvh_errors_and_warnings_are_parse_bvhs(tmp_path: Path, change: tuple[str, str], strict: bool) -> None:
    text = _chain(4).replace(*change, 1)
    p = tmp_path / "t.bvh"
    p.write_text(text)
    outcomes = []
    for read in (lambda: read_bvh(p, strict=strict), lambda: parse_bvh(text, source=str(p), strict=strict)):
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            try:
                outcomes.append(("ok", read().motion.shape, [str(w.message) for w in caught]))
            except BVHError as e:
                outcomes.append(("error", str(e), [str(w.message) for w in caught]))
    assert outcomes[0] == outcomes[1]
    assert outcomes[0][0] == "error" or outcomes[0][2], outcomes  # every change is refused or warned about


@pytest.mark.parametrize("newline", ["\n", "\r\n"])
def test_read_bvh_reads_plain_rows_from_the_file(tmp_path: Path, monkeypatch: pytest.MonkeyPatch, newline: str) -> None:
    """One row per frame: the header is parsed and numpy reads the rows from the file, no whole-text parse."""
    from motive.mocap import bvh_parse

    p = write(tmp_path, SIMPLE, newline=newline)
    want = parse_bvh(SIMPLE)

    def whole_text(*args: object, **kwargs: object) -> None:
        raise AssertionError("read whole")

    monkeypatch.setattr(bvh_parse, "parse_bvh", whole_text)
    assert read_bvh(p) == want
    assert read_bvh(p, scale=0.5) == want.scaled(0.5)
    with pytest.raises(AssertionError, match="read whole"):  # wrapped rows: the whole text
        read_bvh(write(tmp_path, SIMPLE.replace("30 1 2 3", "30\n1 2 3")))


@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="named pipes are POSIX")
def test_read_bvh_from_a_pipe(tmp_path: Path) -> None:
    """A file that cannot seek (a named pipe) is read whole."""
    import threading

    fifo = tmp_path / "p.bvh"
    os.mkfifo(fifo)
    writer = threading.Thread(target=lambda: fifo.write_text(SIMPLE), daemon=True)
    writer.start()
    try:
        assert read_bvh(fifo) == parse_bvh(SIMPLE)
    finally:
        writer.join(timeout=10)


@pytest.mark.parametrize("encoding", ["utf-8-sig", "utf-16"])
def test_read_bvh_with_a_byte_order_mark_reads_the_rows_from_the_right_byte(tmp_path: Path, encoding: str) -> None:
    """Decoding drops the BOM: the rows' byte offset must count it, or numpy starts inside the Frame Time."""
    text = _chain(4)
    p = tmp_path / "bom.bvh"
    p.write_bytes(text.encode(encoding))
    got, want = read_bvh(p, encoding=encoding), parse_bvh(text)
    assert got == want
    one = "HIERARCHY\nROOT r\n{\n  OFFSET 0 0 0\n  CHANNELS 1 Xrotation\n  End Site\n  {\n    OFFSET 0 1 0\n  }\n}\n" \
          "MOTION\nFrames: 3\nFrame Time: 0.0083333\n10\n20\n"
    p.write_bytes(one.encode(encoding))
    with pytest.raises(BVHError, match="3 frames"):
        read_bvh(p, encoding=encoding)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", BVHWarning)
        assert read_bvh(p, encoding=encoding, strict=False).motion[:, 0].tolist() == [10.0, 20.0]


def test_read_bvh_parses_a_repeated_hierarchy_once_with_the_same_results(tmp_path: Path,
                                                                          monkeypatch: pytest.MonkeyPatch) -> None:
    """Clips of one skeleton repeat the same hierarchy: read_bvh parses it once and reuses the joints, with
    the same result as parsing each file's text (other motion, other errors); a hierarchy that merely begins
    the same, or has a joint named MOTION, is parsed anew."""
    from motive.mocap import bvh_parse

    monkeypatch.setattr(bvh_parse, "_HIERARCHIES", {})
    other = SIMPLE.replace("0 90 0 10 20 30 1 2 3", "5 5 5 1 2 3 4 5 6")
    texts = (SIMPLE, other, SIMPLE)
    wants = [parse_bvh(text) for text in texts]
    parsed = []
    real = bvh_parse._parse_hierarchy
    monkeypatch.setattr(bvh_parse, "_parse_hierarchy", lambda lx: parsed.append(1) or real(lx))
    for text, want in zip(texts, wants):
        assert read_bvh(write(tmp_path, text)) == want
    assert len(parsed) == 1
    # the same hierarchy with a broken motion header: the error names the file's own line
    with pytest.raises(BVHError, match=r"t.bvh:17:9: found .two.") as err:
        read_bvh(write(tmp_path, SIMPLE.replace("Frames: 2", "Frames: two")))
    with pytest.raises(BVHError) as want:
        parse_bvh(SIMPLE.replace("Frames: 2", "Frames: two"), source=str(tmp_path / "t.bvh"))
    assert str(err.value) == str(want.value)
    moved = SIMPLE.replace("OFFSET 0 5 0", "OFFSET 0 6 0")  # a different hierarchy
    assert read_bvh(write(tmp_path, moved)).joints[1].end_site.tolist() == [0, 6, 0]
    named = SIMPLE.replace("JOINT Spine", "JOINT MOTION")  # the first MOTION word is a joint's name
    for _ in range(2):
        assert read_bvh(write(tmp_path, named)) == parse_bvh(named)
    assert read_bvh(write(tmp_path, named)).names == ("Hips", "MOTION")
