"""Sampling and forward kinematics, including the reference's salute and flagging wave."""

import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st
from scipy.spatial.transform import Rotation

from motive import (
    Body, BodyError, MovementError, Pose, SimpleMovement, axis, default_body, end_pose, interp, linear, quat, sample,
    simple, super_movement,
)
from motive import rotation as R
from motive.examples import flagging_wave, listing_3_1, listing_3_2, salute


def test_elbow_flexion_bends_forearm_forward_and_up():
    m = super_movement({"right_elbow": [(0, simple(quat(1.8, axis(-1, 0, 0)), interp([1, 0, 0]), 1))]})
    tr = sample(m, times=[1.0])
    fore = tr.position("right_wrist")[0] - tr.position("right_elbow")[0]
    assert fore[2] > 0.2 and fore[1] > 0  # forward and a little up


def test_salute_ends_with_hand_across_chest():
    tr = sample(salute(), rate=30)
    wrist, elbow = tr.position("right_wrist")[-1], tr.position("right_elbow")[-1]
    shoulder, neck = tr.position("right_shoulder")[-1], tr.position("neck")[-1]
    assert abs(wrist[0]) < abs(shoulder[0])  # crossed towards the midline
    assert wrist[0] > shoulder[0] + 0.15
    assert wrist[2] > 0.03  # in front of the body
    assert wrist[1] > elbow[1]  # above the elbow
    assert wrist[1] < neck[1]  # at chest/face height, not above the head
    # the elbow moves first, the shoulder starts at 3 s
    tr2 = sample(salute(), times=[2.9, 3.0])
    np.testing.assert_allclose(tr2.local_orientation("right_shoulder"), R.identity((2,)), atol=1e-12)


def test_flagging_wave_holds_hands_above_head_and_swings_five_times():
    tr = sample(flagging_wave(), rate=120)
    head = tr.position("head")[:, 1]
    t = tr.times
    late = t >= 4.5
    for side in ("right", "left"):
        y = tr.position(f"{side}_wrist")[:, 1]
        assert np.all(y[late] > head[late]), side
        assert np.any(y[t < 2] < head[t < 2])
    # side to side: the right wrist's x reverses direction at each swing
    x = tr.position("right_wrist")[:, 0]
    swing = (t > 4.85) & (t <= 8.6)
    dx = np.sign(np.diff(x[swing]))
    dx = dx[dx != 0]
    reversals = int(np.sum(dx[1:] != dx[:-1]))
    assert reversals == 4  # five swings, four turns between them
    assert np.ptp(x[swing]) > 0.2


def test_hold_before_start_and_after_end():
    m = salute()
    tr = sample(m, times=[-1.0, 0.0, m.end, m.end + 5])
    np.testing.assert_allclose(tr.positions[0], tr.positions[1])
    np.testing.assert_allclose(tr.positions[2], tr.positions[3])


def test_times_any_order():
    m = flagging_wave()
    t = np.array([5.0, 1.0, 3.0, 0.0])
    a = sample(m, times=t)
    b = sample(m, times=np.sort(t))
    np.testing.assert_allclose(a.positions[np.argsort(t)], b.positions)


def test_rate_includes_end():
    tr = sample(listing_3_2(), rate=10)
    assert tr.times[0] == 0 and tr.times[-1] == pytest.approx(6.5)
    assert tr.orientations.shape == (len(tr.times), 20, 4) and tr.positions.shape == (len(tr.times), 20, 3)


def test_unknown_joint_and_open_movement_rejected():
    with pytest.raises(BodyError, match="'tail'"):
        sample(super_movement({"tail": [(0, listing_3_1())]}))
    with pytest.raises(MovementError, match="open attributes"):
        sample(super_movement({"right_elbow": [(0, SimpleMovement(1.0, (1, 0, 0), linear(), None or 1.0)),
                                               (0, SimpleMovement(1.0))]}))
    with pytest.raises(MovementError, match="joint="):
        sample(listing_3_1())


def test_full_turn_is_a_movement():
    m = super_movement({"right_shoulder": [(0, simple((2 * math.pi, axis(1, 0, 0)), linear(), 4))]})
    tr = sample(m, times=[0, 1, 2, 3, 4])
    y = tr.position("right_wrist")[:, 1]
    assert y[2] > tr.position("right_shoulder")[2, 1]  # overhead halfway
    np.testing.assert_allclose(tr.positions[0], tr.positions[-1], atol=1e-9)


def test_initial_pose_is_respected():
    start = Pose({"right_shoulder": quat(math.pi / 2, axis(-1, 0, 0))})
    m = super_movement({"right_elbow": [(0, listing_3_1())]})
    tr = sample(m, initial=start, times=[0.0])
    arm = tr.position("right_elbow")[0] - tr.position("right_shoulder")[0]
    np.testing.assert_allclose(arm / np.linalg.norm(arm), [0, 0, 1], atol=1e-12)  # arm held forward


def test_matches_independent_scipy_computation():
    """Positions from scipy Rotation objects built joint by joint."""
    body = default_body()
    m = flagging_wave()
    times = np.array([0.0, 1.3, 4.0, 6.1, 9.0])
    tr = sample(m, body, times=times)
    for k, t in enumerate(times):
        glob = {}
        pos = {}
        for i, j in enumerate(body.joints):
            local = Rotation.from_quat(tr.local[k, i], scalar_first=True)
            p = body.parents[i]
            if p < 0:
                glob[j], pos[j] = local, body.root_position
            else:
                pj = body.joints[p]
                glob[j] = glob[pj] * local
                pos[j] = pos[pj] + glob[pj].apply(np.array(body.offsets[i]))
            np.testing.assert_allclose(tr.positions[k, i], pos[j], atol=1e-12)


step_strategy = st.tuples(
    st.floats(0, 2), st.floats(-7, 7), st.sampled_from([(1, 0, 0), (0, 1, 0), (0, 0, 1), (-0.5, 1, 0.3)]),
    st.sampled_from([interp([1, 0, 0]), interp([10, 0, 0, -5, -5]), linear(), interp([50000, -1000, -50000])]),
    st.floats(0.05, 3),
)


@given(st.dictionaries(st.sampled_from(["right_shoulder", "right_elbow", "left_shoulder", "neck"]),
                       st.lists(step_strategy, min_size=1, max_size=4), min_size=1))
@settings(max_examples=50, deadline=None)
def test_end_of_sampling_equals_pose_from_rotations(tracks):
    m = super_movement({j: [(d, SimpleMovement(a, ax, f, dur)) for d, a, ax, f, dur in seq] for j, seq in tracks.items()})
    tr = sample(m, times=[m.end])
    expected = end_pose(m)
    assert np.all(R.angle_between(tr.local[0], expected) < 1e-9)


def test_custom_body_with_y_aligned_segments():
    """The reference's own body: segments along +y from their heavy joint."""
    from motive import Limb, Segment

    b = Body([Limb((Segment("base", "a", 1.0), Segment("a", "b", 0.5)))], name="stick")
    m = super_movement({"a": [(0, simple(quat(math.pi / 2, axis(0, 0, 1)), linear(), 1))]})
    tr = sample(m, b, times=[1.0])
    np.testing.assert_allclose(tr.position("b")[0], [-0.5, 1.0, 0], atol=1e-12)


fn_strategy = st.sampled_from([
    interp([1, 0, 0]), interp([10, 0, 0, -5, -5]), interp([50000, -1000, -50000]), linear(),
    __import__("motive").ease("in"), __import__("motive").ease("in_out"),
    __import__("motive").Table((0.0, 0.1, 0.7, 1.0), (0.0, 0.5, 0.6, 1.0)),
    __import__("motive").combine_interp(interp([5, 5, 5, 0, -15]), linear(), 0.3),
])


@given(st.lists(st.tuples(st.floats(0, 1), st.floats(-3, 3), fn_strategy, st.floats(0.1, 2)), min_size=1, max_size=6),
       st.lists(st.floats(-1, 12), min_size=1, max_size=40))
@settings(max_examples=60, deadline=None)
def test_sampled_orientation_follows_each_interpolation_function(steps, times):
    """Whatever mix of functions, a sample is q_before * exp(f(u) angle axis / 2) of its step."""
    ax = (0.0, 0.6, 0.8)
    m = super_movement({"right_elbow": [(d, SimpleMovement(a, ax, f, dur)) for d, a, f, dur in steps]})
    tr = sample(m, times=times)
    got = tr.local_orientation("right_elbow")
    for t, q in zip(times, got):
        acc, clock = R.identity(), 0.0
        for d, a, f, dur in steps:
            start = clock + d
            if t < start:
                break
            u = min(1.0, (t - start) / dur)
            want = R.qmul(acc, R.exp_map(float(f(u)) * a * np.asarray(ax)))
            acc = R.qmul(acc, R.exp_map(a * np.asarray(ax)))
            clock = start + dur
            if u < 1.0:
                acc = want
                break
        assert R.angle_between(q, acc) < 1e-9


def test_times_must_be_one_dimensional_and_end_is_the_latest():
    with pytest.raises(ValueError, match=r"one-dimensional \(T,\), got shape \(2, 2\)"):
        sample(salute(), times=[[0, 1], [2, 3]])
    assert sample(salute(), times=[9.0, 0.0, 1e-12]).end == 9.0
