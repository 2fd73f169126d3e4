"""Movements: construction, validation, open attributes, close/admits, operations."""

import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from motive import (
    FREE, Choice, MovementError, Range, SimpleMovement, append, axis, combine, combine_duration, combine_rotation,
    cycle, ease, interp, linear, merge, mirror, qmul, quat, repeat, scale_time, simple, super_movement,
)
from motive.examples import close_movement_axis, flagging_wave, listing_3_1, listing_3_2, listing_3_4, salute


def test_simple_keeps_angle_and_axis():
    m = simple(quat(1.8, axis(-1, 0, 0)), interp([1, 0, 0]), 2)
    assert m.angle == pytest.approx(1.8) and m.axis == pytest.approx((-1, 0, 0))
    full = simple((2 * math.pi, axis(0, 0, 1)), linear(), 1)
    assert full.angle == pytest.approx(2 * math.pi) and not full.is_open


@pytest.mark.parametrize(
    "kwargs, words",
    [
        (dict(duration=-6), "duration: must be > 0, got -6"),
        (dict(duration=0), "duration: must be > 0"),
        (dict(duration=math.inf), "duration: must be finite"),
        (dict(angle=math.nan), "angle: must be finite"),
        (dict(axis=(0, 0, 0)), "zero length"),
        (dict(interp=lambda u: u), "interpolation function"),
    ],
)
def test_invalid_attributes_rejected_at_construction(kwargs, words):
    base = dict(angle=1.0, axis=(1, 0, 0), interp=linear(), duration=1.0)
    base.update(kwargs)
    with pytest.raises(MovementError, match=words):
        SimpleMovement(**base)


def test_negative_delay_names_the_step():
    with pytest.raises(MovementError, match=r"right_elbow\[1\]: delay: must be >= 0"):
        super_movement({"right_elbow": [(0, listing_3_1()), (-1, listing_3_1())]})


def test_listing_3_4_close_by_axis():
    open_m = listing_3_4()
    assert open_m.is_open and open_m.open_attributes() == ["axis"]
    closed = close_movement_axis(axis(0, 1, 0))
    assert not closed.is_open and closed.axis == (0.0, 1.0, 0.0)
    assert open_m.admits(closed)
    assert not open_m.admits(simple(quat(0.6, axis(0, 1, 0)), interp([100, 0, 100, 0]), 3))


def test_close_refuses_values_outside_range():
    m = SimpleMovement(Range(0.5, 1.5), (-1, 0, 0), FREE, Range(1, 3))
    with pytest.raises(MovementError, match="outside"):
        m.close(angle=2.0)
    c = m.close(angle=1.0, interp=linear(), duration=2)
    assert not c.is_open and m.admits(c)
    with pytest.raises(MovementError, match="unknown attribute"):
        m.close(speed=1)
    narrower = m.close(duration=Range(1.5, 2))
    assert narrower.duration == Range(1.5, 2)
    with pytest.raises(MovementError):
        m.close(duration=Range(0.5, 2))


def test_admits_reads_negated_angle_axis():
    m = SimpleMovement(Range(0.5, 1.0), (1, 0, 0), FREE, FREE)
    assert m.admits(SimpleMovement(-0.7, (-1, 0, 0), linear(), 1.0))
    assert not m.admits(SimpleMovement(0.7, (-1, 0, 0), linear(), 1.0))


def test_super_close_by_path_and_admits():
    m = super_movement({"right_shoulder": [(Range(0, 1), SimpleMovement(Range(0.5, 3), (-1, 0, 0), FREE, FREE))]})
    assert m.open_attributes() == [
        "right_shoulder[0].delay", "right_shoulder[0].angle", "right_shoulder[0].interp", "right_shoulder[0].duration"]
    c = m.close({"right_shoulder[0].delay": 0.5, "right_shoulder[0].angle": 2.0,
                 "right_shoulder[0].interp": ease(), "right_shoulder[0].duration": 1.0})
    assert not c.is_open and m.admits(c)
    with pytest.raises(MovementError, match=r"close right_shoulder\[0\].angle"):
        m.close({"right_shoulder[0].angle": 4.0})
    with pytest.raises(MovementError, match="no step"):
        m.close({"left_shoulder[0].angle": 1.0})
    other_joint = super_movement({"left_shoulder": [(0.5, c["right_shoulder"][0].movement)]})
    assert not m.admits(other_joint)


open_numbers = st.one_of(
    st.floats(0.1, 3), st.tuples(st.floats(0.1, 3), st.floats(0.1, 3)).map(lambda t: Range(min(t), max(t))),
    st.lists(st.floats(0.1, 3), min_size=1, max_size=3).map(lambda v: Choice(tuple(v))), st.just(FREE))


@given(open_numbers, open_numbers, st.integers(0, 2**31))
@settings(max_examples=60, deadline=None)
def test_members_are_admitted_and_closed(angle, duration, seed):
    m = super_movement({"right_elbow": [(FREE, SimpleMovement(angle, FREE, FREE, duration))]})
    for member in m.members(3, seed=seed):
        assert not member.is_open
        assert m.admits(member)
    assert m.members(2, seed=seed) == m.members(2, seed=seed)


def test_values_are_immutable_and_round_trip():
    for mv in (salute(), flagging_wave(), listing_3_2()):
        assert type(mv).from_dict(mv.to_dict()) == mv
        assert hash(mv) == hash(type(mv).from_dict(mv.to_dict()))
    with pytest.raises(AttributeError):
        salute().name = "x"


def test_cycle_is_take_n_of_cycle():
    assert cycle(["a", "b"], 5) == ["a", "b", "a", "b", "a"]
    wave = flagging_wave()
    assert len(wave["right_shoulder"]) == 7 and len(wave["right_elbow"]) == 3


def test_end_time():
    assert salute().end == pytest.approx(7.0)
    assert listing_3_2().end == pytest.approx(6.5)


# -- operations ---------------------------------------------------------------

def test_combine_rotation_order_matters():
    q1, q2 = quat(0.5, axis(1, 0, 0)), quat(0.7, axis(0, 1, 0))
    np.testing.assert_allclose(combine_rotation(q1, q2), qmul(q2, q1))
    assert not np.allclose(combine_rotation(q1, q2), combine_rotation(q2, q1))
    a = simple(q1, linear(), 1)
    b = simple(q2, ease(), 3)
    np.testing.assert_allclose(combine_rotation(a, b).rotation, qmul(q2, q1), atol=1e-12)
    c = combine(a, b, 0.25)
    assert c.duration == pytest.approx(combine_duration(1, 3, 0.25)) == pytest.approx(2.5)


def test_append_and_merge():
    s = append(salute(), listing_3_1(), "right_wrist", 0.5)
    assert s["right_wrist"][0].delay == 0.5 and s["right_elbow"] == salute()["right_elbow"]
    s2 = append(s, listing_3_1(), "right_wrist")
    assert len(s2["right_wrist"]) == 2 and len(s["right_wrist"]) == 1
    m = merge(salute(), listing_3_2())
    assert len(m["right_shoulder"]) == 3
    with pytest.raises(MovementError, match="both movements move"):
        merge(salute(), listing_3_2(), on_shared="error")


def test_scale_time_and_repeat():
    slow = scale_time(salute(), 2.0)
    assert slow.end == pytest.approx(14.0)
    rep = repeat(salute(), 3, pause=1.0)
    assert rep.end == pytest.approx(3 * 7 + 2)
    # every joint's repetition starts together: the elbow waits for the shoulder
    elbow = rep["right_elbow"]
    assert elbow[1].delay == pytest.approx(1.0 + 1.0)


def test_mirror_swaps_sides():
    w = flagging_wave()
    mw = mirror(w)
    assert set(mw.joints) == set(w.joints)
    r = mw["left_shoulder"][1].movement
    np.testing.assert_allclose(r.axis, (0, 0, -1))
    assert mirror(mirror(salute())) == salute()


def test_repeat_checks_its_count_and_keeps_empty_tracks():
    m = super_movement({"right_elbow": [], "right_shoulder": salute()["right_shoulder"]})
    assert repeat(m, 2)["right_elbow"] == () and len(repeat(m, 2)["right_shoulder"]) == 2
    for bad in (0, 2.5, True):
        with pytest.raises(MovementError, match="count must be a whole number"):
            repeat(m, bad)
