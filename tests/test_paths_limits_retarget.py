"""Curved paths, anatomical joint limits and retargeting (beyond the reference)."""

import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from motive import (
    Body, FREE, MovementError, Pose, Range, SimpleMovement, axis, default_body, end_pose, interp, linear, quat, sample,
    simple, super_movement,
)
from motive import rotation as R
from motive.examples import flagging_wave, salute
from motive.limits import JointLimits, anatomical_angles, check_pose, check_trajectory, default_limits
from motive.paths import Cone, Waypoints, path_from_dict
from motive.retarget import retarget


def _shoulder(m):
    return super_movement({"right_shoulder": [(0, m)]})


def test_full_arm_circle_returns_but_sweeps_a_circle():
    circle = _shoulder(simple((2 * math.pi, axis(1, 0, 0)), linear(), 4))
    tr = sample(circle, rate=100)
    np.testing.assert_allclose(tr.positions[0], tr.positions[-1], atol=1e-12)
    w = tr.position("right_wrist") - tr.position("right_shoulder")
    radius = np.linalg.norm(w, axis=1)
    np.testing.assert_allclose(radius, 0.56, atol=1e-9)  # upper arm + forearm
    assert np.ptp(w[:, 1]) == pytest.approx(1.12, abs=1e-3) and np.ptp(w[:, 2]) == pytest.approx(1.12, abs=1e-3)
    np.testing.assert_allclose(w[:, 0], 0, atol=1e-12)  # in the sagittal plane


def test_fig_4_1_two_paths_same_ends_different_middle():
    target = quat(math.pi / 2, axis(-1, 0, 0))  # arm forward
    direct = _shoulder(simple(target, linear(), 2))
    via_side = _shoulder(simple(path=Waypoints((tuple(quat(math.pi / 2, axis(0, 0, -1))), tuple(target))), interp=linear(), duration=2))
    a, b = sample(direct, rate=50), sample(via_side, rate=50)
    assert R.angle_between(a.local_orientation("right_shoulder")[-1], b.local_orientation("right_shoulder")[-1]) < 1e-9
    mid = len(a.times) // 2
    gap = np.linalg.norm(a.position("right_wrist")[mid] - b.position("right_wrist")[mid])
    assert gap > 0.2
    assert direct != via_side and hash(direct) != hash(via_side)
    assert type(via_side).from_dict(via_side.to_dict()) == via_side


def test_waypoint_path_is_smooth():
    wp = Waypoints((tuple(quat(1.0, axis(0, 0, -1))), tuple(quat(1.5, axis(-1, 0, 0))), tuple(quat(0.5, axis(0, 1, 0)))))
    s = np.linspace(0, 1, 2001)
    q = wp.rotations(s)
    np.testing.assert_allclose(q[0], [1, 0, 0, 0])
    # angular speed between samples changes continuously (no jumps at the knots)
    speed = R.angle_between(q[:-1], q[1:])
    assert np.max(np.abs(np.diff(speed))) < 0.05 * np.max(speed)


@given(st.floats(0.1, 1.4), st.floats(0.5, 3), st.booleans())
@settings(max_examples=25, deadline=None)
def test_cone_keeps_its_half_angle(half, turns, twist):
    cone = Cone(half, (-1, 0, 0), turns, twist)
    m = _shoulder(simple(path=cone, interp=interp([10, 0, 0, -5, -5]), duration=3))
    tr = sample(m, rate=40)
    d = tr.direction("right_shoulder")
    c = cone.cone_axis([0, -1, 0])
    np.testing.assert_allclose(np.arccos(np.clip(d @ c, -1, 1)), half, atol=1e-9)


def test_cone_without_twist_returns_after_whole_turns():
    m = _shoulder(simple(path=Cone(0.6, (-1, 0, 0), 2), interp=linear(), duration=2))
    tr = sample(m, times=[0.0, 2.0])
    assert R.angle_between(tr.local[0, 4], tr.local[1, 4]) < 1e-9
    np.testing.assert_allclose(end_pose(m), tr.local[-1], atol=1e-12)


def test_open_cone_close_admits_members():
    m = SimpleMovement(path=Cone(Range(0.2, 0.8), FREE, 1.0), interp=linear(), duration=2)
    assert m.is_open and set(m.open_attributes()) == {"path.half_angle", "path.tilt"}
    c = m.close(half_angle=0.5, tilt=(-1, 0, 0))
    assert not c.is_open and m.admits(c)
    with pytest.raises(MovementError, match="outside"):
        m.close(half_angle=1.0)
    sm = super_movement({"right_shoulder": [(0, m)]})
    assert all(sm.admits(x) for x in sm.members(5, seed=3))
    closed = sm.close({"right_shoulder[0].path.half_angle": 0.3, "right_shoulder[0].path.tilt": (0, 0, 1)})
    assert not closed.is_open
    assert path_from_dict(c.path.to_dict()) == c.path
    # a fixed-axis movement with the same ends is a different value
    assert not m.admits(simple(quat(0.0, axis(1, 0, 0)), linear(), 2))


def test_path_and_rotation_are_exclusive():
    with pytest.raises(MovementError, match="rotation or a path"):
        simple(quat(1, axis(1, 0, 0)), linear(), 1, path=Cone(0.3))
    with pytest.raises(MovementError, match="below pi"):
        Cone(4.0)


# -- limits ----------------------------------------------------------------------

def test_elbow_hyperextension_caught_at_the_right_time_and_amount():
    # flex to 90 deg in 1 s, then extend 110 deg over 2 s: 20 deg past straight
    m = super_movement({"right_elbow": [(0, simple(quat(math.pi / 2, axis(-1, 0, 0)), linear(), 1)),
                                         (0, simple(quat(math.radians(110), axis(1, 0, 0)), linear(), 2))]})
    tr = sample(m, rate=200)
    v = check_trajectory(tr)
    assert len(v) == 1
    (x,) = v
    assert x.joint == "right_elbow" and x.axis == "flexion" and x.movement == "extension"
    assert x.amount == pytest.approx(math.radians(10), abs=1e-6)  # limit is 10 deg of hyperextension
    assert x.value == pytest.approx(math.radians(20), abs=1e-6)
    assert x.time == pytest.approx(3.0)
    assert "extension 20.0 deg" in str(x)
    # it first crossed the limit at 1 + 2 * 100/110 s
    ang = anatomical_angles(tr.body, "right_elbow", tr.local_orientation("right_elbow"))
    backward = np.abs(ang[:, 0]) > math.radians(170)
    first = tr.times[np.argmax(backward & (ang[:, 1] > math.radians(10) + 1e-6))]
    assert first == pytest.approx(1 + 2 * 100 / 110, abs=0.01)


def test_knee_flexes_backwards_and_does_not_hyperextend():
    b = default_body()
    for ang in (30, 90, 130):  # the shank bends back (about +x): a normal knee, seated at 90
        assert check_pose(b, Pose({"right_knee": quat(math.radians(ang), axis(1, 0, 0)),
                                   "left_knee": quat(math.radians(ang), axis(1, 0, 0))})) == []
    (v,) = check_pose(b, Pose({"right_knee": quat(math.radians(150), axis(1, 0, 0))}))
    assert v.movement == "flexion" and v.amount == pytest.approx(math.radians(15))
    (v,) = check_pose(b, Pose({"left_knee": quat(math.radians(10), axis(-1, 0, 0))}))  # bent forward
    assert v.movement == "extension" and v.amount == pytest.approx(math.radians(10))


def test_reference_movements_respect_default_limits():
    assert check_trajectory(sample(salute(), rate=30)) == []
    assert check_trajectory(sample(flagging_wave(), rate=30)) == []


def test_anatomical_angles_of_known_poses():
    b = default_body()
    # (plane of elevation, elevation, axial rotation) in degrees
    cases = {
        "forward": (quat(math.pi / 2, axis(-1, 0, 0)), (0, 90, 0)),
        "overhead through flexion": (quat(math.radians(170), axis(-1, 0, 0)), (0, 170, 0)),
        "sideways": (quat(math.pi / 2, axis(0, 0, -1)), (90, 90, 0)),
        "backward": (quat(math.radians(30), axis(1, 0, 0)), (180, 30, 0)),
        "internal": (quat(0.5, axis(0, 1, 0)), (None, 0, math.degrees(0.5))),
    }
    for name, (q, want) in cases.items():
        got = np.degrees(anatomical_angles(b, "right_shoulder", q))
        for g, w in zip(got, want):
            if w is not None:
                assert abs(abs(g) - w) < 1e-7 if w == 180 else abs(g - w) < 1e-7, (name, got)
    # mirrored on the left
    got = np.degrees(anatomical_angles(b, "left_shoulder", quat(math.pi / 2, axis(0, 0, 1))))
    np.testing.assert_allclose(got, (90, 90, 0), atol=1e-9)


def test_tighter_limits_and_pose_check():
    stiff = {"right_shoulder": JointLimits.degrees(flexion=(-60, 90))}
    raise_high = super_movement({"right_shoulder": [(0, simple(quat(math.radians(150), axis(-1, 0, 0)), linear(), 2))]})
    v = check_trajectory(sample(raise_high, rate=50), stiff)
    assert v and v[0].amount == pytest.approx(math.radians(60)) and v[0].movement == "flexion"
    pose = Pose({"right_shoulder": quat(math.radians(150), axis(-1, 0, 0))})
    assert check_pose(default_body(), pose, stiff)[0].joint == "right_shoulder"
    assert JointLimits.from_dict(stiff["right_shoulder"].to_dict()) == stiff["right_shoulder"]
    with pytest.raises(ValueError, match="unknown axis"):
        JointLimits.from_dict({"twist": [0, 1]})
    assert set(default_limits()) >= {"right_shoulder", "left_elbow", "neck"}


# -- retargeting --------------------------------------------------------------------

def test_retarget_to_smaller_body_keeps_angles_and_scales_positions():
    small = default_body().scaled(1.5 / 1.75)
    m, init = retarget(salute(), default_body(), small)
    assert m == salute() and init == Pose({})
    a, b = sample(salute(), rate=20), sample(m, small, rate=20)
    np.testing.assert_allclose(a.local, b.local, atol=1e-12)
    np.testing.assert_allclose(b.positions, a.positions * (1.5 / 1.75), atol=1e-12)


def _t_pose_body() -> Body:
    """Other names, arms resting straight out sideways (a T-pose skeleton)."""
    names = ["pelvis", "chest", "r_arm", "r_fore", "r_hand", "l_arm", "l_fore", "l_hand"]
    parents = [-1, 0, 1, 2, 3, 1, 5, 6]
    offs = [(0, 0, 0), (0, 0.5, 0), (-0.18, 0, 0), (-0.3, 0, 0), (-0.26, 0, 0), (0.18, 0, 0), (0.3, 0, 0), (0.26, 0, 0)]
    return Body.from_parents(names, parents, np.array(offs, float), root_position=(0, 1.0, 0), name="tpose")


MAP = {"neck": "chest", "right_shoulder": "r_arm", "right_elbow": "r_fore", "right_wrist": "r_hand",
       "left_shoulder": "l_arm", "left_elbow": "l_fore", "left_wrist": "l_hand", "hip": "pelvis"}


def test_retarget_to_other_names_and_rest_pose_points_segments_alike():
    t = _t_pose_body()
    m, init = retarget(flagging_wave(), default_body(), t, MAP)
    a = sample(flagging_wave(), rate=10)
    b = sample(m, t, rate=10, initial=init)
    for s_j, s_c, t_j, t_c in [("right_shoulder", "right_elbow", "r_arm", "r_fore"), ("right_elbow", "right_wrist", "r_fore", "r_hand"),
                               ("left_elbow", "left_wrist", "l_fore", "l_hand")]:
        da = a.position(s_c) - a.position(s_j)
        db = b.position(t_c) - b.position(t_j)
        da /= np.linalg.norm(da, axis=1, keepdims=True)
        db /= np.linalg.norm(db, axis=1, keepdims=True)
        np.testing.assert_allclose(da, db, atol=1e-9, err_msg=s_j)


def test_retarget_refuses_what_cannot_be_carried():
    with pytest.raises(MovementError, match="right_elbow.*no counterpart"):
        retarget(salute(), default_body(), _t_pose_body(), {"right_shoulder": "r_arm"})


# -- classification of paths and of retargeted movements ---------------------------

def _library():
    from pathlib import Path

    from motive.recognition import Classifier, load_classes
    from motive.notation import read_paths

    lib = Path(__file__).resolve().parents[1] / "library"
    return read_paths([lib]), Classifier(load_classes(lib))


def test_classifier_tells_the_fig_4_1_paths_and_a_circle_apart():
    doc, clf = _library()
    names = lambda n: clf.classify(doc.get("movement", n).movement).names  # noqa: E731
    assert "reach_forward_through_the_side" in names("arm_forward_via_side")
    assert "reach_forward_through_the_side" not in names("arm_forward_direct")
    assert names("arm_circle")[0] == "circle_right_arm"
    for other in ("wave_right_hand_hello", "flagging_wave", "raise_right_hand_side", "arm_forward_direct"):
        assert "circle_right_arm" not in names(other), other


def test_retargeted_to_a_smaller_body_keeps_its_class():
    doc, clf = _library()
    small = default_body().scaled(1.5 / 1.75, name="small")
    for n in ("raise_right_hand_high", "wave_left_hand_hello", "salute", "raise_both_hands_side", "point_right_ahead"):
        m = doc.get("movement", n).movement
        moved, init = retarget(m, default_body(), small)
        assert clf.classify(moved, init, small).names == clf.classify(m).names, n


def test_just_past_vertical_counts_a_few_degrees_not_the_way_round():
    # 185 degrees of flexion: the arm 5 degrees past straight up, so "behind"
    m = super_movement({"right_shoulder": [(0, simple(quat(math.radians(185), axis(-1, 0, 0)), linear(), 1))]})
    v = check_trajectory(sample(m, rate=100))
    assert len(v) == 1 and v[0].amount == pytest.approx(math.radians(5), abs=1e-3) and v[0].movement == "flexion"


def test_classify_excludes_what_the_body_cannot_do(capsys):
    import json as _json
    from pathlib import Path

    from motive.cli import main

    lib = Path(__file__).resolve().parents[1] / "library"
    assert main(["db", "init"]) == 0 and main(["db", "load", str(lib)]) == 0
    capsys.readouterr()
    assert main(["classify", "raise_right_hand_high", "raise_left_hand_high", "--feasible", "--body", "stiff_right_shoulder", "--json"]) == 0
    right, left = _json.loads(capsys.readouterr().out)
    assert right["feasible"] is False and right["matches"] == [] and right["violations"][0]["joint"] == "right_shoulder"
    assert "raise_left_hand" in [m["class"] for m in left["matches"]]
    assert main(["classify", "raise_right_hand_high", "--initial", "arms_forward", "--feasible"]) == 0
    assert "cannot be performed by body 'default': right_shoulder: extension" in capsys.readouterr().out


def test_operations_on_movements_with_paths():
    from motive import combine_rotation, mirror, scale_time

    cone = simple(path=Cone(0.5, (-1, 0, 0.3), 2), interp=linear(), duration=2)
    wp = simple(path=Waypoints((tuple(quat(1.0, axis(0, 0, -1))),)), interp=linear(), duration=1)
    assert scale_time(cone, 2).path == cone.path and scale_time(cone, 2).duration == 4
    m = super_movement({"right_shoulder": [(0, cone), (0, wp)]})
    mm = mirror(m)
    assert mm.joints == ("left_shoulder",)
    # the mirrored movement on the left is the reflection of the right one
    a, b = sample(m, rate=10), sample(mm, rate=10)
    pa, pb = a.position("right_wrist"), b.position("left_wrist")
    np.testing.assert_allclose(pb, pa * [-1, 1, 1], atol=1e-9)
    with pytest.raises(MovementError, match="cone path has no single rotation"):
        combine_rotation(cone, simple(quat(1.0, axis(1, 0, 0)), linear(), 1))
