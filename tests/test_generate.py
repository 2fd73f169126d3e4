"""motive.generate: the generators yield closed, plausible movements whose variation is what it says."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from motive import default_body, rotation as R
from motive.generate import BODY_NAMES, GESTURES, HEIGHT_BANDS, LABELS, bodies, body_named, generate
from motive.generate.arms import arm_pose, direction, to_body
from motive.kinematics import forward_kinematics
from motive.body import Pose
from motive.limits import check_trajectory

#: 3 degrees past a reach limit is the generators' jitter, not a pose they mean.
_SLACK = math.radians(3.0)
#: Axial rotation is read near the 90-degree elevation where it checks it: a
#: shoulder on its way to an overhead pose passes that band with part of the
#: twist it will need (2 of the style suite's 1,050 movements go 4.5 and 12
#: degrees past the 90 degrees of external rotation on the way).
_TWIST_SLACK = math.radians(15.0)


def _violations(tr):
    return [v for v in check_trajectory(tr) if v.amount > (_TWIST_SLACK if v.axis == "rotation" else _SLACK)]


def _spread_deg(d: np.ndarray) -> float:
    """Largest angle between any two unit directions of ``d`` ``(T, 3)``, degrees."""
    d = d / np.linalg.norm(d, axis=1, keepdims=True)
    return math.degrees(math.acos(float(np.clip((d @ d.T).min(), -1, 1))))


def _window(tr, w):
    return (tr.times >= w[0]) & (tr.times <= w[1])


# -- bodies -------------------------------------------------------------------


def test_three_bodies_share_the_parts_and_differ_in_proportion():
    bs = bodies()
    assert list(bs) == list(BODY_NAMES) and bs["default"] == default_body()
    heights = {n: b.height for n, b in bs.items()}
    assert heights["stocky"] < heights["default"] < heights["tall"]
    arm = {n: np.linalg.norm(b.offsets[b.index("right_wrist")]) / b.height for n, b in bs.items()}
    assert arm["tall"] > arm["default"] > arm["stocky"]  # long-armed for their height, short-armed
    for b in bs.values():
        assert b.joints == default_body().joints and b.limits == default_body().limits
        assert abs(b.rest_positions[:, 1].min()) < 1e-9  # soles on the floor


# -- the arm from directions ------------------------------------------------------


@given(st.floats(0.2, 2.8), st.floats(-1.2, 1.6), st.floats(0.05, 2.5), st.sampled_from(["right", "left"]))
@settings(max_examples=60, deadline=None)
def test_arm_pose_puts_the_arm_along_its_directions(elev, plane, flex, side):
    body = default_body()
    u = direction(elev, plane)
    bend = direction(min(elev + 1.0, 3.0), plane + 0.4)
    pose = arm_pose(side, u, bend, flex)
    _, pos = forward_kinematics(body, Pose(pose).local_array(body)[None])
    sh, el, wr = (pos[0, body.index(f"{side}_{j}")] for j in ("shoulder", "elbow", "wrist"))
    ua = (el - sh) / np.linalg.norm(el - sh)
    assert np.allclose(ua, to_body(side, u), atol=1e-9)
    fa = (wr - el) / np.linalg.norm(wr - el)
    assert math.isclose(math.acos(np.clip(np.dot(ua, fa), -1, 1)), flex, abs_tol=1e-7)
    # the elbow only bends about its own -x: the hinge of DESIGN.md
    angle, ax = R.as_angle_axis(R.canonical(pose[f"{side}_elbow"]))
    assert math.isclose(float(angle), flex, abs_tol=1e-9) and np.allclose(ax, [-1, 0, 0], atol=1e-9)


# -- every builder -----------------------------------------------------------------


@given(st.sampled_from(LABELS), st.integers(0, 2**32 - 1), st.sampled_from(BODY_NAMES))
@settings(max_examples=45, deadline=None, suppress_health_check=[HealthCheck.too_slow])
def test_every_builder_yields_a_closed_plausible_movement_on_every_body(label, seed, body):
    g = generate(label, np.random.default_rng(seed), body=body)
    assert g.label == label and g.body is body_named(body) and g.params["body"] == body
    assert not g.movement.is_open and g.movement.step_count > 0
    assert math.isclose(g.movement.end, g.params["duration"], abs_tol=1e-3)
    tr = g.trajectory(30)
    assert np.all(np.isfinite(tr.positions))
    assert not _violations(tr), [str(v) for v in _violations(tr)]
    # from the rest pose back to (within the jitter of) the rest pose
    end = tr.local[-1]
    assert np.degrees(R.angle_between(end, R.identity((len(g.body),)))).max() < 3 * g.params["jitter_deg"] + 1
    # something moved, and the movement is not teleporting: the hands stay below 12 body heights per second
    hands = [g.body.index(j) for j in ("right_wrist", "left_wrist")]
    speed = np.linalg.norm(np.diff(tr.positions[:, hands], axis=0), axis=-1) / np.diff(tr.times)[:, None]
    assert speed.max() < 12 * g.body.height * g.params["speed"] + 1e-9


def test_a_long_armed_low_clap_keeps_the_elbows_down():
    # the tall body's forearm is longer than the distance from its hanging elbow to this seed's low
    # clap: the arm reaches with the elbow a little back, not by raising the upper arm forward with the
    # forearm hanging (whose passage to the meeting pose swung the shoulders through their axial range)
    g = generate("clap", np.random.default_rng(31), body="tall")
    assert not _violations(g.trajectory(30)), [str(v) for v in _violations(g.trajectory(30))]


def test_generation_is_deterministic_in_the_seed():
    a = generate("wave_both_hands", np.random.default_rng(5))
    b = generate("wave_both_hands", np.random.default_rng(5))
    c = generate("wave_both_hands", np.random.default_rng(6))
    assert a.movement == b.movement and a.params == b.params and a.movement != c.movement


def test_fixed_parameters_are_kept_and_bad_ones_named():
    g = generate("raise_left_hand", np.random.default_rng(0), body="stocky", height="overhead", speed=2.0)
    assert (g.params["height"], g.params["speed"], g.body.name) == ("overhead", 2.0, "stocky")
    with pytest.raises(KeyError, match="unknown label 'wave'"):
        generate("wave", np.random.default_rng(0))
    with pytest.raises(ValueError, match="height must be one of"):
        generate("raise_right_hand", np.random.default_rng(0), height="knee")
    with pytest.raises(KeyError, match="unknown parameter"):
        generate("clap", np.random.default_rng(0), colour="red")


# -- variation as stated ----------------------------------------------------------


@pytest.mark.parametrize("height", list(HEIGHT_BANDS))
@pytest.mark.parametrize("label,side", [("raise_right_hand", "right"), ("raise_left_hand", "left")])
def test_raised_hands_are_held_in_their_height_band(label, side, height):
    for seed, body in zip(range(3), BODY_NAMES):
        g = generate(label, np.random.default_rng(seed), body=body, height=height)
        tr = g.trajectory(60)
        m = _window(tr, g.params["hold_window"])
        rel = (tr.position(f"{side}_wrist")[m, 1] - tr.position(f"{side}_shoulder")[m, 1]) / g.body.height
        lo, hi = HEIGHT_BANDS[height]
        assert lo - 0.01 <= rel.min() and rel.max() <= hi + 0.01, (body, rel.min(), rel.max())


@pytest.mark.parametrize("joint,height", [("elbow", "chest"), ("elbow", "shoulder"), ("elbow", "overhead"),
                                          ("wrist", "chest"), ("shoulder", "shoulder"), ("shoulder", "overhead"),
                                          ("tired", "shoulder")])
def test_waves_swing_as_much_as_they_say_at_their_height(joint, height):
    seg = {"forearm": ("elbow", "wrist"), "hand": ("wrist", "hand"), "upper_arm": ("shoulder", "elbow")}
    for seed, body in zip(range(3), BODY_NAMES):
        g = generate("wave_right_hand", np.random.default_rng(seed), body=body, joint=joint, height=height)
        tr = g.trajectory(120)
        m = _window(tr, g.params["swing_window"])
        sw = g.params["swings"][0]
        a, b = seg[sw["segment"]]
        d = tr.position(f"right_{b}")[m] - tr.position(f"right_{a}")[m]
        if joint == "wrist":  # the flap is measured in the forearm's frame
            d = R.rotate(R.conjugate(tr.orientation("right_elbow")[m]), d)
        measured = _spread_deg(d)
        assert abs(measured - sw["swing_deg"]) <= 2.5 * g.params["jitter_deg"] + 1.0, (body, measured, sw)
        rel = (tr.position("right_wrist")[m, 1] - tr.position("right_shoulder")[m, 1]) / g.body.height
        lo, hi = HEIGHT_BANDS[height]
        assert lo - 0.03 <= np.median(rel) <= hi + 0.03, (body, float(np.median(rel)))
        if joint == "wrist":  # 50-75 degrees at the wrist, the forearm nearly still, the hand below the shoulder
            assert 50 <= sw["swing_deg"] <= 75
            fore = tr.position("right_wrist")[m] - tr.position("right_elbow")[m]
            assert _spread_deg(fore) < 6 + 2.5 * g.params["jitter_deg"]
            assert rel.max() < 0
        if joint == "tired":
            assert 5 <= sw["swing_deg"] <= 10


def test_amplitude_scales_the_swing_and_speed_the_duration():
    lo = generate("wave_left_hand", np.random.default_rng(3), joint="elbow", amplitude=0.3, speed=1.0)
    hi = generate("wave_left_hand", np.random.default_rng(3), joint="elbow", amplitude=1.5, speed=1.0)
    assert math.isclose(hi.params["swings"][0]["swing_deg"] / lo.params["swings"][0]["swing_deg"], 5.0, rel_tol=1e-9)
    slow = generate("punch", np.random.default_rng(3), speed=0.3)
    fast = generate("punch", np.random.default_rng(3), speed=3.0)
    assert math.isclose(slow.movement.end / fast.movement.end, 10.0, rel_tol=1e-6)


def test_both_hands_waves_can_differ_in_size():
    g = generate("wave_both_hands", np.random.default_rng(1), joint="elbow", joint2="elbow", second=0.2)
    sw = {s["side"]: s["swing_deg"] for s in g.params["swings"]}
    small = g.params["small_side"]
    big = "left" if small == "right" else "right"
    assert math.isclose(sw[small] / sw[big], 0.2, rel_tol=1e-9)
    tr = g.trajectory(120)
    m = _window(tr, g.params["swing_window"])
    spread = {s: _spread_deg(tr.position(f"{s}_wrist")[m] - tr.position(f"{s}_elbow")[m]) for s in ("right", "left")}
    assert spread[small] < 0.5 * spread[big]


def test_walking_backwards_is_walking_forwards_reversed():
    fwd = generate("walk_arm_swing", np.random.default_rng(2), speed=1.0).trajectory(60)
    back = generate("walk_backwards", np.random.default_rng(2), speed=1.0).trajectory(60)
    i = fwd.body.index("right_knee")
    # the knee flexes through the same angles, in the opposite order within each step
    kf = np.degrees(R.angle_between(fwd.local[:, i], R.identity((len(fwd.times),))))
    kb = np.degrees(R.angle_between(back.local[:, i], R.identity((len(back.times),))))
    assert abs(kf.max() - kb.max()) < 5 and kf.max() > 20
    assert not np.allclose(kf[: len(kb)], kb[: len(kf)], atol=3)


def test_gestures_are_a_subset_of_the_labels():
    assert set(GESTURES) < set(LABELS) and len(LABELS) == len(set(LABELS)) == 21


# -- what each label looks like -----------------------------------------------------


def _wrist_travel(tr, side):
    w = tr.position(f"{side}_wrist")
    return float(np.linalg.norm(w - w[0], axis=1).max())


@pytest.mark.parametrize("label", ["raise_right_hand", "raise_left_hand", "wave_right_hand", "wave_left_hand",
                                   "guide_right_hand", "guide_left_hand", "point_right", "point_left"])
def test_one_handed_labels_move_the_hand_they_name(label):
    side = "left" if "left" in label else "right"
    other = "right" if side == "left" else "left"
    for seed in range(4):
        tr = generate(label, np.random.default_rng(seed)).trajectory(30)
        assert _wrist_travel(tr, side) > 0.15 * tr.body.height
        assert _wrist_travel(tr, other) < 0.5 * _wrist_travel(tr, side)


def test_a_guide_holds_the_hand_out_to_the_side_about_chest_height():
    for seed, body in zip(range(6), BODY_NAMES * 2):
        g = generate("guide_right_hand", np.random.default_rng(seed), body=body)
        tr = g.trajectory(30)
        k = len(tr.times) // 2  # held
        rel = tr.position("right_wrist")[k] - tr.position("right_shoulder")[k]
        h = g.body.height
        assert rel[0] < -0.12 * h  # out beyond the shoulder, on the right (-x)
        assert -0.22 * h < rel[1] < 0.1 * h  # between the waist and a little above the shoulder


def test_a_point_is_a_nearly_straight_arm_held_out_in_front():
    for seed in range(6):
        g = generate("point_left", np.random.default_rng(seed))
        tr = g.trajectory(30)
        k = len(tr.times) // 2
        up = tr.position("left_elbow")[k] - tr.position("left_shoulder")[k]
        fore = tr.position("left_wrist")[k] - tr.position("left_elbow")[k]
        bend = math.degrees(math.acos(np.dot(up, fore) / np.linalg.norm(up) / np.linalg.norm(fore)))
        assert bend < 30 + 2 * g.params["jitter_deg"]
        d = tr.position("left_wrist")[k] - tr.position("left_shoulder")[k]
        assert d[2] > 0.2 * g.body.height * 0.5 and d[1] > -0.2 * g.body.height  # forward, not hanging


@pytest.mark.parametrize("label", ["clap", "boxing_guard", "punch", "run_arm_swing", "walk_arm_swing"])
def test_two_armed_labels_move_both_arms(label):
    for seed in range(3):
        tr = generate(label, np.random.default_rng(seed)).trajectory(30)
        r, l = _wrist_travel(tr, "right"), _wrist_travel(tr, "left")
        assert min(r, l) > 0.04 * tr.body.height, (r, l)


def test_hands_go_to_the_head_to_scratch_and_to_the_mouth_to_drink():
    for seed in range(4):
        for label, low, high in (("scratch_head", 0.08, 0.22), ("drink", -0.06, 0.1)):
            g = generate(label, np.random.default_rng(seed))
            tr = g.trajectory(30)
            side = g.params["side"]
            k = len(tr.times) // 2
            rel = (tr.position(f"{side}_wrist")[k, 1] - tr.position(f"{side}_shoulder")[k, 1]) / g.body.height
            assert low < rel < high, (label, rel)
            assert abs(tr.position(f"{side}_wrist")[k, 0]) < 0.12 * g.body.height  # near the midline
