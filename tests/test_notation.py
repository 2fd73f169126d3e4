"""The library text format: reading, errors with file:line, writing, round trips."""

from __future__ import annotations

import math

import pytest

import motive
from motive import examples
from motive.movement import FREE, Choice, Range, SimpleMovement, SuperMovement
from motive.notation import (MovementClass, MovementEntry, NotationError, PoseEntry, dumps, read_paths, read_text)
from motive.timing import LINEAR, Ease

LIBRARY = __import__("pathlib").Path(__file__).resolve().parents[1] / "library"


def close_dicts(a, b, tol=1e-6):
    """Plain data equal up to float tolerance."""
    if isinstance(a, dict):
        return isinstance(b, dict) and a.keys() == b.keys() and all(close_dicts(a[k], b[k], tol) for k in a)
    if isinstance(a, (list, tuple)):
        return isinstance(b, (list, tuple)) and len(a) == len(b) and all(close_dicts(x, y, tol) for x, y in zip(a, b))
    if isinstance(a, float) or isinstance(b, float):
        return math.isclose(float(a), float(b), abs_tol=tol)
    return a == b


def test_values_and_units():
    doc = read_text('''
[movement.m]
right_elbow = [
  {angle = "45deg", axis = "-x", interp = "linear", duration = "250ms"},
  {delay = "1.5s", angle = {range = ["10deg", 1.0]}, axis = {choice = [[0, 0, 1], "y"]}, interp = {choice = ["ease_in_out", [1, 0, -1]]}},
  {delay = "free", angle = "free"},
]
''')
    m = doc.movements[0].movement
    s0, s1, s2 = m["right_elbow"]
    assert s0.movement.angle == pytest.approx(math.pi / 4) and s0.movement.axis == (-1.0, 0.0, 0.0)
    assert s0.movement.interp == LINEAR and s0.movement.duration == 0.25 and s0.delay == 0.0
    assert s1.delay == 1.5 and s1.movement.angle == Range(math.radians(10), 1.0)
    assert s1.movement.axis == Choice(((0.0, 0.0, 1.0), (0.0, 1.0, 0.0)))
    assert s1.movement.interp == Choice((Ease("in_out"), motive.interp([1, 0, -1])))
    assert s1.movement.duration is FREE and s2.delay is FREE and s2.movement.angle is FREE


def test_error_names_file_line_entry_key():
    text = "format = 1\n\n[movement.salute]\nright_elbow = [\n  {angle = 1.8, axis = [-1, 0, 0], duration = 6},\n]\nright_shoulder = [\n  {delay = 3, angle = 1.7, duration = -6},\n]\n"
    with pytest.raises(NotationError) as ei:
        read_text(text, "library/arm.toml")
    assert str(ei.value) == "library/arm.toml:8: movement 'salute': right_shoulder[0].duration: must be > 0, got -6"


def test_every_problem_reported():
    text = '''
[movement.a]
neck = [{angle = "45dog"}, {axis = [0, 0, 0], interp = "fast"}]
[movement.b]
kind = "simple"
duration = 0
[[movement.c.spine]]
angle = 1
[[movement.c.spine]]
delay = -1
[pose.p]
neck = {quat = [2, 0, 0, 0]}
[class.k]
exemplars = ["a", "missing"]
[class.k2]
colour = "red"
[oops]
x = 1
'''
    with pytest.raises(NotationError) as ei:
        read_text(text, "f.toml")
    lines = str(ei.value).splitlines()
    got = {(p.line, p.where, p.key) for p in ei.value.problems}
    assert (3, "movement 'a'", "neck[0].angle") in got
    assert (3, "movement 'a'", "neck[1].axis") in got and (3, "movement 'a'", "neck[1].interp") in got
    assert (6, "movement 'b'", "duration") in got
    assert (10, "movement 'c'", "spine[1].delay") in got
    assert (12, "pose 'p'", "neck") in got
    assert (16, "class 'k2'", "colour") in got
    assert any(p.key == "exemplars[1]" and "missing" in p.message and p.line == 14 for p in ei.value.problems)
    assert any(p.key == "oops" and p.line == 17 for p in ei.value.problems)
    assert not any("'a'" in l and "exemplars[0]" in l for l in lines)  # a bad entry still counts as defined
    assert len(lines) == len(ei.value.problems) >= 9


def test_bad_toml_and_duplicates(tmp_path):
    (tmp_path / "a.toml").write_text("[movement.x]\nneck = [{angle = 1}]\n")
    (tmp_path / "b.toml").write_text("[movement.x]\nneck = [{angle = 2}]\n")
    (tmp_path / "c.toml").write_text("[movement.y\n")
    with pytest.raises(NotationError) as ei:
        read_paths([tmp_path])
    msgs = [str(p) for p in ei.value.problems]
    assert any("b.toml:1: movement 'x'" in m and "defined twice" in m for m in msgs)
    assert any("c.toml:1" in m and "not valid TOML" in m for m in msgs)


def test_library_reads_and_has_enough():
    doc = read_paths([LIBRARY])
    assert len(doc.movements) >= 20 and len(doc.classes) >= 8 and len(doc.poses) >= 3
    names = {c.name for c in doc.classes}
    assert {"raise_right_hand", "raise_left_hand", "raise_both_hands", "wave_right_hand", "wave_left_hand",
            "wave_both_hands", "salute", "point"} <= names


def test_library_equals_examples():
    doc = read_paths([LIBRARY])
    get = lambda n: doc.get("movement", n).movement  # noqa: E731
    for name, value in [("listing_3_1", examples.listing_3_1()), ("listing_3_2", examples.listing_3_2()),
                        ("listing_3_4", examples.listing_3_4()), ("salute", examples.salute()), ("flagging_wave", examples.flagging_wave())]:
        stored = get(name)
        assert type(stored) is type(value)
        a, b = stored.to_dict(), value.to_dict()
        if isinstance(stored, SuperMovement):
            a.pop("name"), b.pop("name")
        assert close_dicts(a, b, 1e-9), name


def test_body_in_library_is_default():
    doc = read_paths([LIBRARY])
    assert doc.get("body", "default").body == motive.default_body()


def test_round_trip_exact():
    doc = read_paths([LIBRARY])
    text = dumps(doc.entries)
    again = read_text(text)
    key = lambda e: (e.kind, e.name)  # noqa: E731
    assert sorted(again.entries, key=key) == sorted(doc.entries, key=key)
    assert dumps(again.entries) == text  # deterministic
    # and through plain data (what the store keeps)
    from motive.notation import entry_from_dict

    assert [entry_from_dict(e.to_dict()) for e in doc.entries] == doc.entries


def test_round_trip_odd_values():
    m = motive.super_movement({"right_elbow": [(Range(0, 2), SimpleMovement(Choice((0.1, 0.3)), (0.3, -0.2, 0.9), Ease("out"), Range(0.5, 4))),
                                               (0.25, SimpleMovement(-1e-7, (-0.0, 1.0, 0.0), motive.combine_interp(LINEAR, Ease("in"), 0.3), 1e-3))],
                                "odd joint": [SimpleMovement(math.radians(33.3), FREE, motive.timing.Table((0, 0.5, 1), (0, 0.2, 1)), 2.0)]})
    entries = [MovementEntry("odd.one", m, 'quotes " and \\ and\nnewline'),
               MovementEntry("simple_free", SimpleMovement()),
               PoseEntry("p", motive.Pose({"neck": (0.3, (1.0, 2.0, 3.0))})),
               MovementClass("k", "d", ("odd.one",), ("odd.one",), (), "slowly", "RAISE",
                             ({"joint": "right_shoulder", "angle": [0.78, 3.14], "deep": {"x": [1, 2.0, True, "s"]}},))]
    text = dumps(entries)
    back = read_text(text, check_refs=False)  # "odd joint" is on no body: only the values are under test
    key = lambda e: (e.kind, e.name)  # noqa: E731
    got, want = sorted(back.entries, key=key), sorted(entries, key=key)
    assert [e.to_dict() for e in got] == [e.to_dict() for e in want] or close_dicts([e.to_dict() for e in got], [e.to_dict() for e in want], 1e-15)
    # values built in Python are normalised by the core, which may move the last bit once;
    # from text on, read -> write -> read is exact
    text2 = dumps(back.entries)
    back2 = read_text(text2, check_refs=False)
    assert back2.entries == back.entries and dumps(back2.entries) == text2
    assert back.classes[0].criteria[0]["deep"]["x"] == [1, 2.0, True, "s"]
    assert isinstance(back.classes[0].criteria[0]["deep"]["x"][1], float)


def test_criteria_must_be_tables():
    with pytest.raises(NotationError, match="criteria"):
        read_text("[class.k]\ncriteria = [1, 2]\n")
    with pytest.raises(ValueError):
        MovementClass("k", criteria=[{"a": None}])
