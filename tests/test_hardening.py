"""Issue 13: bad values are motive errors naming what is wrong (findings 3-6 and 9).

Each test is named after its finding. The fuzzing is in ``test_notation_fuzz.py``.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import motive
from motive import FREE, Body, BodyError, Limb, MovementError, Range, axis, interp, linear, quat, sample, simple, super_movement
from motive.kinematics import MAX_SAMPLES, SampleLimitError
from motive.movement import MAX_SECONDS, MIN_DURATION, Step
from motive.notation import NotationError, read_text
from motive.notation.reader import MAX_NESTING

BIG = "9" * 309  # an integer beyond the float range


def _one(mv_line: str, head: str = "[movement.m]") -> str:
    return f"# a comment\n{head}\n{mv_line}\n"


def _problem(text: str) -> str:
    with pytest.raises(NotationError) as ei:
        read_text(text, "lib/f.toml")
    assert len(ei.value.problems) >= 1
    return str(ei.value)


def _step(**kw) -> str:
    attrs = {"angle": "1", "axis": '"x"', "interp": '"linear"', "duration": "1"}
    attrs.update(kw)
    return "neck = [{" + ", ".join(f"{k} = {v}" for k, v in attrs.items()) + "}]"


# -- 3: durations, delays and sample counts -------------------------------------------------------


@pytest.mark.parametrize("field", ["duration", "delay"])
def test_duration_or_delay_1e308_refused(field):
    with pytest.raises(MovementError, match=r"at most 1e\+06 s"):
        simple(quat(1.0, axis(1, 0, 0)), linear(), 1e308) if field == "duration" else Step(1e308, simple(quat(1.0, axis(1, 0, 0)), linear(), 1.0))
    msg = _problem(_one(_step(**{field: "1e308"})))
    assert msg == f"lib/f.toml:3: movement 'm': neck[0].{field}: must be at most 1e+06 s (about 11.6 days), got 1e+308"
    with pytest.raises(MovementError, match="at most"):
        simple(quat(1.0, axis(1, 0, 0)), linear(), Range(1.0, 2 * MAX_SECONDS))


def _long(duration: float = MAX_SECONDS, steps: int = 1):
    return super_movement({"right_elbow": [(0, simple(quat(0.1, axis(-1, 0, 0)), linear(), duration))] * steps})


def test_sample_duration_1e9_at_60hz_refused_with_numbers():
    """1e9 s is refused as a duration; a thousand steps of 1e6 s each sample to 6e10 samples: refused before allocating."""
    with pytest.raises(SampleLimitError) as ei:
        sample(_long(steps=1000), rate=60)
    msg = str(ei.value)
    assert "a 1e+09 s movement at 60 Hz: 60,000,000,001 samples" in msg and f"{MAX_SAMPLES:,}" in msg


def test_sample_rate_1e12_refused_with_numbers():
    with pytest.raises(SampleLimitError, match=r"a 2 s movement at 1e\+12 Hz: 2,000,000,000,001 samples"):
        sample(_long(2.0), rate=1e12)
    with pytest.raises(SampleLimitError, match="infinitely many"):
        sample(_long(), rate=1e308)
    with pytest.raises(ValueError, match="rate must be finite and > 0"):
        sample(_long(2.0), rate=math.inf)


def test_sample_max_samples_keyword():
    mv = _long(1.0)
    assert len(sample(mv, rate=60, max_samples=61)) == 61
    with pytest.raises(SampleLimitError, match="61 samples, more than the limit of 60"):
        sample(mv, rate=60, max_samples=60)
    with pytest.raises(SampleLimitError, match="the times given: 100 samples"):
        sample(mv, times=np.linspace(0, 1, 100), max_samples=99)
    assert len(sample(mv, rate=60, max_samples=None)) == 61
    with pytest.raises(ValueError, match="max_samples"):
        sample(mv, rate=60, max_samples=0)


def test_sample_long_movement_in_chunks_matches_pieces():
    """A long movement is sampled chunk by chunk; every sample equals the one taken on its own."""
    mv = super_movement({
        "right_elbow": [(0.5, simple(quat(1.2, axis(-1, 0, 0)), interp([3, 0, -1]), 40.0)), (1.0, simple(quat(-1.0, axis(-1, 0, 0)), linear(), 30.0))],
        "left_shoulder": [(0.0, simple(quat(0.9, axis(0, 0, 1)), linear(), 71.5))],
    })
    whole = sample(mv, rate=300)  # 21,451 samples: several chunks
    assert len(whole) > 3 * 6144
    idx = np.array([0, 1, 6143, 6144, 6145, 12288, 15000, len(whole) - 1])
    few = sample(mv, times=whole.times[idx])
    np.testing.assert_allclose(few.positions, whole.positions[idx], atol=1e-12)
    np.testing.assert_allclose(few.local, whole.local[idx], atol=1e-12)


def test_cli_sample_max_samples(capsys):
    from motive.cli import main

    assert main(["sample", "salute", "--every", "0.5", "--max-samples", "10"]) == 1
    err = capsys.readouterr().err
    assert "15 rows for a 7 s movement" in err and "--max-samples 10" in err and err.count("\n") == 1
    assert main(["sample", "salute", "--every", "0.5", "--max-samples", "15", "--json"]) == 0
    assert len(__import__("json").loads(capsys.readouterr().out)["rows"]) == 15


# -- 4: durations below a millisecond -------------------------------------------------------------


def test_duration_1e_310_refused():
    with pytest.raises(MovementError, match=r"must be >= 0.001 s \(1 ms\), got 1e-310"):
        simple(quat(1.0, axis(1, 0, 0)), linear(), 1e-310)
    assert _problem(_one(_step(duration="1e-310"))) == "lib/f.toml:3: movement 'm': neck[0].duration: must be >= 0.001 s (1 ms), got 1e-310"
    assert "must be >= 0.001 s" in _problem(_one(_step(duration='"0.5ms"')))
    assert simple(quat(1.0, axis(1, 0, 0)), linear(), MIN_DURATION).duration == MIN_DURATION
    with pytest.raises(MovementError, match=r"range \[0.0001, 1\]"):
        simple((1.0, (1.0, 0.0, 0.0)), FREE, Range(1e-4, 1.0))


# -- 5: errors that named nothing ----------------------------------------------------------------


def test_500_nested_brackets_name_file_and_line():
    text = "# comment\n\n[movement.m]\nneck = " + "[" * 500 + "]" * 500 + "\n"
    # issue 23 finding 1: the depth is checked before tomllib reads the text, and names the key as
    # a nesting just over the limit does (test_nesting_just_over_the_limit_names_line)
    assert _problem(text) == f"lib/f.toml:4: movement.m.neck ...: arrays and tables nested more than {MAX_NESTING} deep (a library file needs far fewer)"


def test_nesting_just_over_the_limit_names_line():
    """Deep enough to pass tomllib, too deep for motive: the line and key path, and the value is not echoed."""
    text = '[movement.m]\ndescription = "[[[[ not nesting"\nneck = ' + "[" * 40 + "]" * 40 + "\n"
    msg = _problem(text)
    assert msg.startswith("lib/f.toml:3: movement.m.neck ...: arrays and tables nested more than") and "[[[[[" not in msg


@pytest.mark.parametrize("where,line", [
    ("angle", _step(angle=BIG)), ("duration", _step(duration=BIG)), ("delay", _step(delay=BIG)),
    ("axis", _step(axis=f"[1, {BIG}, 0]")), ("interp", _step(interp=f"[1, {BIG}]")),
])
def test_309_digit_integer_names_file_and_line(where, line):
    msg = _problem(_one(line))
    assert msg.startswith(f"lib/f.toml:3: movement 'm': neck[0].{where}: must be finite, got an integer of about 310 digits")


def test_309_digit_integer_in_quat_offsets_and_limits():
    assert _problem(_one(f"neck = {{quat = [1, 0, 0, {BIG}]}}", "[pose.p]")).startswith("lib/f.toml:3: pose 'p': neck: quat")
    body = '[body.b]\nlimbs = [{{name = "a", joints = ["root", "j"], offsets = [[0, {x}, 0]]}}]\n'
    assert "lib/f.toml:2: body 'b': limbs[0].offsets[0]: an offset [x, y, z] in metres, component 1: must be finite, got an integer" in _problem(body.format(x=BIG))
    lim = body.format(x=1) + f"limits = {{j = {{flexion = [0, {BIG}]}}}}\n"
    assert "lib/f.toml:3: body 'b': limits.j: flexion [lo, hi] in degrees, component 1: must be finite" in _problem(lim)
    cone = _one('neck = [{path = {kind = "cone", half_angle = 0.3, turns = ' + BIG + '}, interp = "linear", duration = 1}]')
    assert _problem(cone).startswith("lib/f.toml:3: movement 'm': neck[0].path: must be finite, got an integer")


# -- 6: motive's messages, not Python's ------------------------------------------------------------


@pytest.mark.parametrize("call,message", [
    (lambda: Range("a", "b"), "Range('a', 'b'): bounds must be numbers, got 'a'"),
    (lambda: Range(True, 2), "bounds must be numbers, got True"),
    (lambda: Range(int(BIG), 2), "bounds must be finite"),
    (lambda: interp("abc"), "interp: expected a sequence of numbers, got 'abc'"),
    (lambda: interp([1, [2, 3]]), "interp: expected a flat sequence of numbers, got [1, [2, 3]]"),
    (lambda: interp([[1, 2], [3, 4]]), "interp: expected a flat sequence of numbers, got shape (2, 2)"),
    (lambda: interp([1, True]), "interp: expected numbers, not booleans"),
    (lambda: quat(1, "x"), "axis: expected numbers, got 'x'"),
    (lambda: quat("a", (1, 0, 0)), "angle: expected numbers, got 'a'"),
    (lambda: axis(1, "y", 0), "expected numbers"),
    (lambda: sample(_long(1.0), times="abc"), "sample: times must be numbers (seconds), got 'abc'"),
    (lambda: sample(_long(1.0), times=[[0, 1], [2]]), "sample: times must be a one-dimensional array of numbers"),
    (lambda: sample(_long(1.0), rate="fast"), "sample: rate must be a number of samples per second, got 'fast'"),
    (lambda: simple((1.0, ("a", 0, 0)), linear(), 1.0), "axis: expected an axis of 3 finite numbers"),
    (lambda: simple((1.0, (True, 0, 0)), linear(), 1.0), "axis: expected an axis of 3 numbers"),
])
def test_python_conversion_messages_replaced(call, message):
    with pytest.raises(ValueError) as ei:
        call()
    assert message in str(ei.value)
    assert "could not convert" not in str(ei.value) and "setting an array element" not in str(ei.value)


def test_axis_of_1e308_normalised_not_nan():
    want = (1 / math.sqrt(3),) * 3
    np.testing.assert_allclose(axis(1e308, 1e308, 1e308), want)
    np.testing.assert_allclose(simple((1.0, (1e308, 1e308, 1e308)), linear(), 1.0).axis, want)
    np.testing.assert_allclose(simple((1.0, [1e308, -1e308, 0]), linear(), 1.0).axis, (2 ** -0.5, -(2 ** -0.5), 0))
    doc = read_text(_one(_step(axis="[1e308, 1e308, 1e308]")))
    np.testing.assert_allclose(doc.movements[0].movement["neck"][0].movement.axis, want)
    with pytest.raises(MovementError, match="must be finite"):
        simple((1.0, (math.inf, 0.0, 0.0)), linear(), 1.0)


def test_name_rule_and_message_agree():
    """Names take letters, digits, _, - and . (the message says so), never a trailing newline."""
    ok = read_text(_one(_step(), '[movement."kick-1.v2"]'))
    assert ok.movements[0].name == "kick-1.v2"
    for bad in ('"x y"', '"1abc"', '"x\\n"', '"é"'):
        msg = _problem(_one(_step(), f"[movement.{bad}]"))
        assert "use letters, digits, _, - and ., starting with a letter" in msg, bad
    with pytest.raises(BodyError, match="letters, digits, _, ., :, - and spaces"):
        motive.Joint("bad\n")


def test_shipped_library_still_loads():
    from pathlib import Path

    from motive.notation import read_paths

    doc = read_paths([Path(__file__).resolve().parents[1] / "library"])
    assert len(doc.entries) >= 40


def test_nesting_error_value_truncated():
    big = "[" + ", ".join(f"[{i}]" for i in range(2000)) + "]"
    for line in (f"description = {big}", f"neck = {{angle = {big}}}", f'neck = "{"x" * 5000}"'):
        msg = _problem(_one(line))
        assert len(msg) < 300 and "1999" not in msg and " ...>" in msg, line


def test_many_problems_capped_per_file():
    big = "[" + ", ".join(str(i) for i in range(2000)) + "]"
    with pytest.raises(NotationError) as ei:
        read_text(_one(f"neck = {big}"), "lib/f.toml")
    probs = ei.value.problems
    assert len(probs) == 101 and probs[-1].message == "1900 more problems in this file not shown"


# -- 9: booleans and huge values in bodies -------------------------------------------------------

BODY = '[body.b]\n{extra}limbs = [{{name = "a", joints = ["root", "j"], offsets = [[{off}]]}}]\n'


@pytest.mark.parametrize("text,message", [
    (BODY.format(extra="", off="0, true, 0"), "lib/f.toml:2: body 'b': limbs[0].offsets[0]: an offset [x, y, z] in metres, component 1: expected a number, got True"),
    (BODY.format(extra="root_position = [0, true, 0]\n", off="0, 1, 0"), "lib/f.toml:2: body 'b': root_position: a position [x, y, z] in metres, component 1: expected a number, got True"),
    (BODY.format(extra="", off="0, 1"), "expected an offset [x, y, z] in metres of 3 numbers, got [0, 1]"),
])
def test_booleans_refused_as_numbers_in_offsets_and_root_position(text, message):
    assert message in _problem(text)


def test_position_1e308_refused():
    msg = _problem(BODY.format(extra="root_position = [0, 1e308, 0]\n", off="0, 1, 0"))
    assert "root_position must be 3 finite numbers of at most 1e+06 m" in msg
    msg = _problem(BODY.format(extra="", off="0, 1e308, 0"))
    assert "at most 1e+06 m" in msg
    with pytest.raises(BodyError, match="at most"):
        Body([Limb.chain(["root", "j"], [(0.0, 1.0, 0.0)])], root_position=(0.0, 1e308, 0.0))
    tr = sample(_long(1.0), rate=10)
    assert np.all(np.isfinite(tr.positions))


# -- 7: numpy RuntimeWarnings above one-line errors ------------------------------------------------

_WARN_AND_FAIL = """
import sys
import numpy as np
import motive.commands.sample as cmd
from motive.cli import CommandError, main

def run(args):
    np.array([1e308]) * 10.0          # overflow encountered in multiply
    np.array([0.0]) / np.array([0.0])  # invalid value encountered in divide
    raise CommandError("the one line")

cmd.run = run
sys.exit(main(["sample", "salute"] + sys.argv[1:]))
"""


def test_numpy_runtime_warnings_not_printed_above_cli_error(tmp_path):
    import subprocess
    import sys

    script = tmp_path / "warn.py"
    script.write_text(_WARN_AND_FAIL)
    p = subprocess.run([sys.executable, "-W", "default", str(script)], capture_output=True, text=True)
    assert p.returncode == 1 and p.stderr == "motive: the one line\n"
    p = subprocess.run([sys.executable, "-W", "default", str(script), "--debug"], capture_output=True, text=True)
    assert "RuntimeWarning: overflow encountered in multiply" in p.stderr and "Traceback" in p.stderr


# -- found by the fuzzer ---------------------------------------------------------------------------


def test_accelerations_near_1e308_do_not_overflow():
    u = np.linspace(0.0, 1.0, 11)
    np.testing.assert_allclose(interp([1e308, 1e308, -1e308])(u), interp([1, 1, -1])(u), atol=1e-15)
    tr = sample(super_movement({"neck": [simple(quat(1.0, axis(1, 0, 0)), interp([1e308, 1e308, -1e308]), 1.0)]}), rate=10)
    assert np.all(np.isfinite(tr.positions))


def test_file_not_utf8_names_line(tmp_path):
    from motive.notation import read_paths

    f = tmp_path / "x.toml"
    f.write_bytes(b"[movement.m]\n# caf\xe9\n")
    with pytest.raises(NotationError, match=r"x.toml:2: not UTF-8 text: byte 0xe9 at offset 18"):
        read_paths([f])
    f.write_bytes(b'[movement.m]\r\ndescription = """a\r\nb"""\r\n' + _step().encode() + b"\r\n")
    assert read_paths([f]).movements[0].description == "a\nb"


def test_cone_turns_bounded_and_angles_not_held_to_time_limits():
    """Found by the fuzzer: a cone of 1.8e308 turns sampled to nan. Turns are at most 1e6; angles keep no time limits."""
    from motive.paths import Cone

    with pytest.raises(MovementError, match=r"path.turns: must be at most 1e\+06 in size"):
        Cone(0.5, (-1.0, 0.0, 0.0), 1.7976931348623157e308)
    cone = _one('right_shoulder = [{path = {kind = "cone", half_angle = "30deg", tilt = "-x", turns = 1.7976931348623157e308}, '
                'interp = "linear", duration = 3}]')
    assert "right_shoulder[0].path: path.turns: must be at most 1e+06 in size" in _problem(cone)
    assert Cone(0.0005, (-1.0, 0.0, 0.0), -2.0).half_angle == 0.0005  # below 1 ms would be refused for a duration
    assert simple((2e6, (1.0, 0.0, 0.0)), linear(), 1.0).angle == 2e6
