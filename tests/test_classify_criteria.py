"""Criteria: plain-data round trips, measures and time quantifiers."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from motive import Pose, default_body, quat, sample, simple, super_movement
from motive.recognition.classes import LIBRARY_DIR, load_classes
from motive.recognition.criteria import (AllOf, AnyOf, JointAngle, Not, OrientationNear, Relation, Returns,
                                      SegmentDirection, Speed, criterion_from_dict, schmitt)
from motive.recognition.features import Features, sample_times, twist_angle
from motive.rotation import axis
from motive.timing import ease

EXAMPLES = [
    JointAngle("right_shoulder", "-x", math.pi / 4, math.pi),
    JointAngle("left_shoulder", (0, 0, 1), 0.5, 2.0, frame="body", measure="swing", when="end"),
    OrientationNear("right_elbow", (math.pi, 0, 0), 0.35),
    OrientationNear("right_elbow", (0, 0, 1.0), 0.2, frame="parent", ignore_twist=True, when="some"),
    SegmentDirection("right_elbow", "y", 0.6, hysteresis=0.05),
    Relation("right_wrist", "head", "y", min=0.0, hysteresis=0.02, when="hold", fraction=0.3),
    Relation("right_hand", "left_hand", "distance", min=0.3, frame="root"),
    Speed(max_peak=1.0, joints=("right_shoulder",)),
    Speed(max_duration=0.6, min_peak=4.5, mode="any"),
    Returns("hip", "right_ankle", "y", tol=0.05),
    Returns("hip", "left_ankle", (0, 1, 0), tol=0.08, settle=0.3),
    AllOf((Relation("right_wrist", "right_shoulder", min=0.04), SegmentDirection("right_elbow", "y", 0.6)),
          when="reach", seconds=0.3),
    AnyOf((JointAngle("neck", "x", 0.1, 1.0), Not(Relation("left_wrist", "neck", max=0.0)))),
]


@pytest.mark.parametrize("c", EXAMPLES, ids=lambda c: c.kind)
def test_round_trip(c):
    d = json.loads(json.dumps(c.to_dict()))
    assert criterion_from_dict(d) == c
    assert criterion_from_dict(d).to_dict() == d


def test_library_criteria_round_trip():
    for cl in load_classes(LIBRARY_DIR):
        for c in cl.criteria:
            assert criterion_from_dict(json.loads(json.dumps(c.to_dict()))) == c


@pytest.mark.parametrize("bad", [
    {"kind": "nope"}, {"kind": "angle", "joint": "x", "axis": "q", "lo": 0, "hi": 1},
    {"kind": "angle", "joint": "x", "axis": "x", "lo": 2, "hi": 1}, {"kind": "relation", "a": "a", "b": "b"},
    {"kind": "relation", "a": "a", "b": "b", "min": 0, "when": "sometimes"}, {"kind": "speed"},
    {"kind": "relation", "a": "a", "b": "b", "min": 0, "colour": "red"}, "relation",
    {"kind": "returns", "a": "hip"}, {"kind": "returns", "a": "hip", "b": "right_ankle", "tol": 0},
    {"kind": "returns", "a": "hip", "b": "right_ankle", "settle": -1},
    {"kind": "returns", "a": "a", "b": "b", "along": "q"},
])
def test_bad_criteria_name_the_problem(bad):
    with pytest.raises(ValueError):
        criterion_from_dict(bad)


def test_twist_angle():
    assert twist_angle(quat(1.2, axis(-1, 0, 0)), (-1, 0, 0)) == pytest.approx(1.2)
    assert twist_angle(quat(1.2, axis(-1, 0, 0)), (1, 0, 0)) == pytest.approx(-1.2)
    assert twist_angle(quat(1.2, axis(0, 0, 1)), (1, 0, 0)) == pytest.approx(0.0)
    assert abs(twist_angle(quat(math.pi, axis(-1, 0, 0)), (-1, 0, 0))) == pytest.approx(math.pi)


def test_schmitt_hysteresis():
    m = np.array([-1, 0.1, -0.05, -0.05, 0.2, -0.2, -0.05, 0.0])
    assert schmitt(m, 0.0).tolist() == [False, True, False, False, True, False, False, True]
    assert schmitt(m, 0.1).tolist() == [False, True, True, True, True, False, False, True]
    assert schmitt(np.array([np.nan, 0.0]), 0.1).tolist() == [False, True]


def _raise(angle=2.8, duration=1.5):
    return super_movement({"right_shoulder": [(0, simple(quat(angle, axis(-1, 0, 0)), ease(), duration))]})


def sample_features(movement, body, initial=None, samples=24):
    """The features the recogniser reads of a closed movement: sampled at ``sample_times`` by motive.sample."""
    return Features.from_trajectory(sample(movement, body, times=sample_times(movement, samples), initial=initial),
                                    movement, captured=False)


def test_quantifiers():
    f = sample_features(_raise(), default_body())
    up = Relation("right_wrist", "right_shoulder", min=0.04)
    assert up.outcome(f).held                       # reach (default): entered and held to the end
    assert up.outcome(f, "end").held and up.outcome(f, "some").held
    assert not up.outcome(f, "always").held
    assert not Relation("right_wrist", "right_shoulder", min=0.04, when="hold", fraction=0.9).outcome(f).held
    down = super_movement({"right_shoulder": [(0, simple(quat(2.8, axis(1, 0, 0)), ease(), 1.5))]})
    start_up = Pose({"right_shoulder": (2.8, axis(-1, 0, 0))})
    g = sample_features(down, default_body(), start_up)
    o = up.outcome(g)
    assert not o.held and "start" in o.detail       # already up at the start is not reaching it


def test_speed():
    slow = sample_features(_raise(duration=5.0), default_body())
    quick = sample_features(_raise(duration=0.4), default_body())
    assert Speed(max_peak=1.0).outcome(slow).held and not Speed(max_peak=1.0).outcome(quick).held
    assert Speed(max_duration=0.6, min_peak=4.5, mode="any").outcome(quick).held


def test_a_body_turned_at_the_root_is_sampled_in_the_frame_that_turns_with_it():
    """Features of a turned body are in the frame that turns with it: the hand raised in front stays in
    front (+z) of the body however the root faces."""
    b = default_body()
    ahead = sample_features(_raise(1.5), b)
    turned = sample_features(_raise(1.5), b, Pose({"hip": (math.pi / 2, axis(0, 1, 0))}))
    np.testing.assert_allclose(turned.yaw, math.pi / 2)
    for j in ("right_wrist", "left_wrist", "head"):
        np.testing.assert_allclose(turned.positions_t(j), ahead.positions_t(j), atol=1e-9)


def test_a_state_plan_evaluates_a_relation_with_its_own_when_as_that_criterion_does():
    from motive.recognition.criteria import StatePlan

    f = sample_features(_raise(), default_body(), samples=60)
    plain = Relation("right_wrist", "right_shoulder", min=0.04)
    timed = Relation("right_wrist", "right_shoulder", min=0.04, when="some")
    got = StatePlan([plain, timed]).states(f)
    np.testing.assert_array_equal(got[0], plain.evaluate(f).state)
    np.testing.assert_array_equal(got[1], timed.evaluate(f).state)
    assert not np.array_equal(got[0], got[1])  # the timed one is constant over the samples


def test_a_bow_returns_the_hips_where_they_were_and_sitting_down_does_not():
    """``returns``: the hips' height above the ankles at the end against the start (medians over 0.2 s).
    The shipped bow holds it; the same bow with the hips lowered 0.1 body heights for good over its
    second half (sitting down as the trunk straightens) does not, nor does the reverse (standing up);
    a single mistracked frame at the end does not move the median."""
    from motive.kinematics import Trajectory
    from motive.recognition.classes import LIBRARY_DIR as LIB
    from motive.notation import read_paths

    doc = read_paths([LIB])
    bow = next(e.movement for e in doc.movements if e.name == "bow_polite")
    tr = sample(bow, rate=60)
    c = Returns("hip", "right_ankle", "y", tol=0.05)
    assert c.outcome(Features.from_trajectory(tr)).held
    hip = tr.body.index("hip")
    h = tr.body.height
    late = np.clip((tr.times - tr.times[-1] / 2) / (tr.times[-1] / 4), 0.0, 1.0)  # 0 -> 1 over the 3rd quarter
    for sign in (-1.0, 1.0):
        pos = tr.positions.copy()
        pos[:, hip, 1] += sign * 0.1 * h * late
        moved = Trajectory(tr.times, tr.joints, tr.local, tr.orientations, pos, tr.body, tr.movement)
        o = c.outcome(Features.from_trajectory(moved))
        assert not o.held and o.score == pytest.approx(0.05 - 0.1, abs=1e-6)
        assert f"changed by {sign * 0.1:+.3f} h" in o.detail
    pos = tr.positions.copy()
    pos[-1, hip, 1] -= 0.3 * h  # one frame the tracker got wrong
    glitch = Trajectory(tr.times, tr.joints, tr.local, tr.orientations, pos, tr.body, tr.movement)
    assert c.outcome(Features.from_trajectory(glitch)).held
