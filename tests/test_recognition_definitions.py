"""The physical definitions behind the gait, clap, punch and guide detectors (grammars/detectors.toml).

Each test generates movements (motive.generate, seeded) that differ in the
one respect a definition is about, and checks that the detector tells them
apart: the direction of a stride, arms swinging in opposition rather than
together or alone, hands that meet, a fist thrust out to a straight arm, a
hand directed to the side rather than ahead.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from motive.generate import generate
from motive.generate.gestures import GESTURES as GESTURE_LABELS
from motive.recognition import Recogniser
from motive.recognition.classes import LIBRARY_DIR
from motive.recognition.criteria import _vec
from motive.recognition.features import Features


@pytest.fixture(scope="module")
def rec() -> Recogniser:
    return Recogniser(LIBRARY_DIR)


def _events(rec: Recogniser, g) -> list:
    tr = rec.trajectory(g.movement, g.initial, g.body)
    return rec.events(tr)[1]


def _names(rec: Recogniser, g) -> list[str]:
    return [n.split(" ")[0] for n in rec.classify(g.movement, g.initial, g.body, explain=False).names]


def _count(events, token: str) -> int:
    return sum(e.token == token for e in events)


@pytest.mark.parametrize("seed", [0, 1, 2])
@pytest.mark.parametrize("body", ["default", "stocky", "tall"])
def test_a_stride_is_told_by_where_the_lifted_knee_goes(rec, seed, body):
    """Walking on the spot backwards carries each lifted knee back; forwards, forwards."""
    back = _events(rec, generate("walk_backwards", np.random.default_rng(seed), body=body, speed=1.0))
    fwd = _events(rec, generate("walk_arm_swing", np.random.default_rng(seed), body=body, speed=1.0))
    steps_back = sum(_count(back, f"{s}_step_back") for s in ("right", "left"))
    assert steps_back >= 4, [str(e) for e in back if "step" in e.token]
    assert sum(_count(fwd, f"{s}_step_back") for s in ("right", "left")) == 0


@pytest.mark.parametrize("seed", [0, 1])
def test_arms_swing_in_opposition_when_walking_and_running_only(rec, seed):
    """Walking and running arms swing one forward as the other goes back; a clap's arms move together and a
    one-hand wave's other arm hangs still, so neither gives an opposed swing."""
    rng = lambda: np.random.default_rng(seed)  # noqa: E731
    run = _events(rec, generate("run_arm_swing", rng(), speed=1.0, amplitude=1.0))
    walk = _events(rec, generate("walk_arm_swing", rng(), speed=1.0, amplitude=1.0))
    assert _count(run, "arms_pump") >= 3 and _count(walk, "arms_pendulum") >= 3
    for label, extra in (("clap", {}), ("wave_right_hand", {"joint": "elbow", "height": "chest"})):
        ev = _events(rec, generate(label, rng(), speed=1.0, **extra))
        assert _count(ev, "arms_pump") + _count(ev, "arms_pendulum") <= 1, (label, [str(e) for e in ev if "arms_" in e.token])


def test_clapping_hands_meet_without_passing_through_each_other(rec):
    """The generator's clap stops the hands palm to palm, and the detector sees them meet at every clap."""
    g = generate("clap", np.random.default_rng(3), speed=1.0, amplitude=1.0, cycles=4)
    tr = rec.trajectory(g.movement, g.initial, g.body)
    f = Features.from_trajectory(tr, None, captured=True)
    right_x = f.positions_t("right_hand")[:, 0] / f.height
    left_x = f.positions_t("left_hand")[:, 0] / f.height
    # the right hand stays on the right (-x), the left on the left, to within a centimetre or so
    assert right_x.max() < 0.008 and left_x.min() > -0.008
    ev = rec.events(tr)[1]
    assert _count(ev, "hands_meet+") >= 3
    guard = _events(rec, generate("boxing_guard", np.random.default_rng(3)))
    assert _count(guard, "hands_meet+") == 0


def test_a_small_clap_whose_hands_stay_within_meeting_distance_is_a_clap(rec):
    """The smallest polite claps part the fingertips by only a few centimetres, never beyond the distance at
    which the hands meet: the hands meet once and then open and close, again and again, and that is a clap
    (not a both-hands wave or a boxing guard). Fists held in guard, bobbing, and standing at rest are not."""
    first = [_names(rec, generate("clap", np.random.default_rng(seed), amplitude=amp, speed=1.0))
             for seed in range(6) for amp in (0.3, 0.35)]
    assert sum(bool(n) and n[0] == "clap" for n in first) >= 10, first
    for label in ("boxing_guard", "rest"):
        for seed in range(3):
            got = _names(rec, generate(label, np.random.default_rng(seed), speed=1.0))
            assert "clap" not in got, (label, seed, got)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_a_jab_straightens_the_arm_and_a_wave_does_not(rec, seed):
    """A punch is a fist thrust out to a straight arm; an elbow wave at shoulder height swings the forearm
    side to side without straightening it."""
    punch = _names(rec, generate("punch", np.random.default_rng(seed), speed=1.0, cycles=2))
    assert punch and punch[0] == "punch", punch
    wave = _names(rec, generate("wave_right_hand", np.random.default_rng(seed), joint="elbow", height="shoulder",
                                amplitude=1.4, speed=0.8))
    assert "punch" not in wave and "wave_right_hand" in wave, wave


@pytest.mark.parametrize("seed", range(4))
def test_a_jab_landing_palm_down_straightens_the_arm(rec, seed):
    """A jab turns the fist palm down as the arm straightens: the elbow's bend is where the forearm points,
    which that roll does not change, so every jab reaches a straight arm, slow or fast, at chest or shoulder
    height, and the punch is what the movement is (not the two fists raised as a both-hands wave, nor a
    guard). An elbow wave's forearm swings bent and never straightens as it swings (the arm may pass straight
    on its way up and down), so it is no punch."""
    for speed, height in ((0.5, "shoulder"), (1.0, "chest"), (2.5, "shoulder")):
        g = generate("punch", np.random.default_rng(seed), speed=speed, height=height, cycles=2)
        ev = _events(rec, g)
        assert sum(_count(ev, f"{s}_arm_straight+") for s in ("right", "left")) >= 2, (speed, height)
        got = _names(rec, g)
        assert got and got[0] == "punch", (speed, height, got)
    wave = generate("wave_right_hand", np.random.default_rng(seed), joint="elbow", height="shoulder", speed=1.0)
    ev = [e for e in _events(rec, wave) if e.token == "right_arm_straight+"]
    swings = [e for e in _events(rec, wave) if e.token == "right_hand_swing"]
    assert swings and not [e for e in ev if swings[0].start < e.start < swings[-1].end], [str(e) for e in ev]
    assert "punch" not in _names(rec, wave)


@pytest.mark.parametrize("speed", [0.6, 1.0, 1.8])
def test_a_slash_struck_again_and_again_is_one_slash(rec, speed):
    """Each stroke of a slash is wound up anew, the hand high and out, and the hand tilts as it goes up: the
    slash's occurrence covers every stroke that goes across the body, so a second wind-up is not a raise or
    a wave of its own. A first wind-up that never comes across the body (the hand lowered again before
    the next stroke) is at most a raise of its own, and nothing else (classify says what find says)."""
    for seed in range(8):
        g = generate("slash", np.random.default_rng(seed), speed=speed, cycles=2)
        r = rec.classify(g.movement, g.initial, g.body, explain=False)
        assert r.names and r.names[0].split(" ")[0] == "slash", (seed, r.names)
        side = g.params["side"]
        ups = [e for e in r.events if e.token == f"{side}_hand_up+"]
        across = [e for e in r.events if e.token == f"{side}_hand_across+"]
        m = next(m for m in r.matches if m.name == "slash")
        assert len(ups) >= 2 and m.end >= across[-1].end - 1e-9, (seed, m)
        if m.start <= ups[0].end:  # from the first wind-up to the last stroke across the body
            continue
        # the first wind-up came back down without a stroke across: a raise, before the slash
        assert not [e for e in across if e.start < m.start], (seed, m)
        assert {s.name for s in r.spans} <= {"slash", f"raise_{side}_hand"}, (seed, r.spans)
        assert not {n for n in r.names if n.startswith(("wave", "point", "guide"))}, (seed, r.names)


def test_a_hand_at_the_side_of_the_head_is_not_at_the_mouth(rec):
    """Scratching the head puts the hand on its top or side, beside the head, at the temple or over the ear;
    drinking holds it in front of the face, below the eyes. Neither is the other (on the style suite's
    scratches and drinks), and the arm's way down from the head, which passes through a raise's pose, is
    the scratch's return, not a raise."""
    from motive.generate import build_spec, suite_specs

    wrong = []
    for spec in suite_specs(n=80, labels=("scratch_head", "drink")):
        g = build_spec(spec)
        got = _names(rec, g)
        other = {"scratch_head": "drink", "drink": "scratch_head"}[spec.label]
        if not (got and got[0] == spec.label and other not in got
                and not {"raise_right_hand", "raise_left_hand", "raise_hand"} & set(got)):
            wrong.append((spec.label, spec.index, got))
    assert not wrong, wrong


def test_diagonal_axes_are_unit_and_halfway():
    for name, want in (("x-z", (1, 0, -1)), ("-x-z", (-1, 0, -1)), ("x+z", (1, 0, 1)), ("-x+z", (-1, 0, 1))):
        v = np.asarray(_vec(name, "test"))
        assert np.allclose(v, np.asarray(want) / math.sqrt(2.0))
    with pytest.raises(ValueError, match="diagonal"):
        _vec("x-y-z", "test")


@pytest.mark.parametrize("seed", [0, 1, 2, 3])
def test_guiding_is_directed_to_the_side_and_pointing_ahead(rec, seed):
    for side in ("right", "left"):
        guide = _names(rec, generate(f"guide_{side}_hand", np.random.default_rng(seed), height="chest"))
        assert guide and guide[0] == f"guide_{side}_hand", guide
        point = _names(rec, generate(f"point_{side}", np.random.default_rng(seed), height="chest"))
        assert point and point[0] in (f"point_{side}", "point") and f"guide_{side}_hand" not in point, point


def test_quadrature_is_a_turn_of_the_other_component_in_the_middle_half():
    from motive.recognition.detectors import _in_quadrature

    tp = np.array([0, 8, 16, 24])
    # a loop: the other component turns half-way through each swing; a line: it turns with this one
    assert _in_quadrature(tp, np.array([4, 12, 20])).tolist() == [True, True, True]
    assert _in_quadrature(tp, np.array([0, 8, 16, 24])).tolist() == [False, False, False]
    assert _in_quadrature(tp, np.array([1, 15])).tolist() == [False, False, False]
    assert _in_quadrature(tp, np.zeros(0, dtype=np.int64)).tolist() == [False, False, False]
    assert _in_quadrature(tp, np.array([2, 14, 18])).tolist() == [True, True, True]


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_arm_circles_of_any_width_go_round_and_pendulum_swings_do_not(rec, seed):
    """An arm circle's sideways and forward components turn a quarter of a turn apart, for narrow and wide
    cones alike (15-60 degrees, the library's arm_circles_any); the arm swing of walking and running and a
    slash move both components together, so they are no circle however large."""
    from motive.notation import read_paths

    circles = read_paths([LIBRARY_DIR]).get("movement", "arm_circles_any").movement.members(8, seed=seed)
    for m in circles:
        assert "circle_right_arm" in [n.split(" ")[0] for n in rec.classify(m, explain=False).names], m
    from motive.generate import build_spec, suite_specs

    # the style suite's own variation (amplitude, speed, jitter, fidgets, bodies) of each
    for spec in suite_specs(n=24, seed=seed, labels=("run_arm_swing", "walk_arm_swing", "slash", "scratch_head")):
        g = build_spec(spec)
        assert "circle_right_arm" not in _names(rec, g), g.params


@pytest.mark.parametrize("seed", [0, 1])
def test_a_bow_carries_the_head_down_without_a_nod(rec, seed):
    """A nod is the head tipping on the trunk: a bow tips the head with the trunk and is no nod, and a nod
    (the library's 10-35 degrees, any pace) is one."""
    from motive.notation import read_paths

    doc = read_paths([LIBRARY_DIR])
    for m in doc.get("movement", "bow").movement.members(6, seed=seed):
        names = [n.split(" ")[0] for n in rec.classify(m, explain=False).names]
        assert "bow" in names and "nod" not in names, (m, names)
    for m in doc.get("movement", "nod").movement.members(6, seed=seed):
        assert "nod" in [n.split(" ")[0] for n in rec.classify(m, explain=False).names], m


def test_relative_to_is_the_difference_without_opposition():
    from motive.recognition.detectors import _detector, load_detectors

    with pytest.raises(ValueError, match="not both"):
        _detector("x", {"kind": "swing", "segment": ["neck", "head"], "minus": ["spine", "neck"],
                        "relative_to": ["spine", "neck"]}, {}, "test")
    d = _detector("x", {"kind": "swing", "segment": ["neck", "head"], "relative_to": ["spine", "neck"]}, {}, "test")
    assert d.minus == ("spine", "neck") and not d.opposed
    shipped = load_detectors()
    assert shipped["arms_pendulum"].opposed and shipped["head_dip"].minus == ("spine", "neck")


def _turned(initial, body, angle: float):
    """``initial`` with the whole body turned ``angle`` radians about the vertical (at the root)."""
    from motive import rotation as R
    from motive.body import Pose
    from motive.generate import body_named

    b = body_named(body) if isinstance(body, str) else body
    root = b.joints[int(np.nonzero(np.asarray(b.parents) < 0)[0][0])]
    q = dict(initial.orientations) if initial is not None else {}
    q[root] = tuple(R.qmul(R.quat(angle, [0.0, 1.0, 0.0]), np.asarray(q.get(root, (1.0, 0.0, 0.0, 0.0)))))
    return Pose(q, "turned")


@pytest.mark.parametrize("label,kw", [("wave_right_hand", {"joint": "wrist"}), ("wave_left_hand", {"joint": "elbow"}),
                                      ("guide_right_hand", {}), ("point_left", {}), ("beckon", {}),
                                      ("raise_right_hand", {}), ("walk_backwards", {}), ("walk_arm_swing", {})])
def test_a_body_that_faces_another_way_makes_the_same_gesture(rec, label, kw):
    """The body frame turns with the way the body faces: a performer turned round (in a long recording, a
    capture whose first frame faced elsewhere) waves side to side, guides to their own side and steps back."""
    g = generate(label, np.random.default_rng(3), speed=1.0, amplitude=1.0, **kw)
    ahead = _names(rec, g)
    assert label in ahead
    for angle in (math.pi / 2, math.pi, -2.0):
        init = _turned(g.initial, g.body, angle)
        got = [n.split(" ")[0] for n in rec.classify(g.movement, init, g.body, explain=False).names]
        assert got == ahead, (label, angle)


def test_a_recording_made_facing_another_way_spots_the_same_gestures():
    """Spotting reads the same body frame: a whole recording turned half round finds the same spans."""
    from motive import find
    from motive.generate import recording

    r = recording(4, minutes=1.0, gestures=6)
    ahead = [(s.name, round(s.start, 3), round(s.end, 3)) for s in find(r.movement, body=r.body, initial=r.initial)]
    assert ahead
    turned = _turned(r.initial, r.body, math.pi)
    got = [(s.name, round(s.start, 3), round(s.end, 3)) for s in find(r.movement, body=r.body, initial=turned)]
    assert got == ahead


def test_a_manner_ranks_its_class_up_but_not_over_a_class_that_outranks_it(rec):
    """``raise_right_hand_slowly`` (a speed, no events of its own) comes before the raise it refines, but only
    half a step: a class that already outranks the raise by a step stays before it; a refinement with
    events of its own (both hands over one) gets a whole step, also through the explains rule."""
    from types import SimpleNamespace

    from motive.recognition.recogniser import Match, _rank_explainers

    slow = rec.classify(_library_movement("raise_right_hand_slow"), explain=False).names
    assert slow[0].split(" ")[0] == "raise_right_hand_slowly" and "raise_right_hand" in slow
    classes = {"raise": SimpleNamespace(symbol="RAISE", refines=()),
               "raise_slowly": SimpleNamespace(symbol=None, refines=("raise",)),
               "both": SimpleNamespace(symbol="BOTH", refines=("raise",)),
               "beckon": SimpleNamespace(symbol="BECKON", refines=()),
               "inner": SimpleNamespace(symbol="INNER", refines=())}
    memo = {n: Match(n, True, start=0.0, end=1.0) for n in classes}
    memo["raise"].specificity, memo["beckon"].specificity, memo["inner"].specificity = 3, 4, 4
    # the raise explains another class: it rises to 5, and its refinements with it
    _rank_explainers(memo, {"raise": ("inner",)}, classes, ["raise", "beckon", "inner", "raise_slowly", "both"])
    assert memo["raise"].specificity == 5
    assert memo["raise_slowly"].specificity == 5.5 and memo["both"].specificity == 6
    memo2 = {n: Match(n, True, start=0.0, end=1.0) for n in classes}
    memo2["raise"].specificity, memo2["beckon"].specificity = 3, 4
    _rank_explainers(memo2, {}, classes, ["raise", "beckon", "inner", "raise_slowly", "both"])
    order = [m.name for m in sorted(memo2.values(), key=Match.rank_key)]
    assert order.index("beckon") < order.index("raise_slowly") < order.index("raise")


@pytest.mark.parametrize("seed", range(4))
def test_the_speed_of_a_wave_is_the_waves_not_the_raises_it_explains(rec, seed):
    """A wave is a raise and then swings: the arm's speed over the movement is the waving's (brisk, and long
    when the swings go on), so the raise it explains takes no speed of its own (``raise_right_hand_slowly``,
    ``raise_right_hand quickly``); the wave keeps its own, and ``--near-misses`` says why the raise's went.
    A raise alone, or one explained by a class without swings of its own (the reference's ``raise_hand`` by
    ``raise_right_hand``), keeps its speed."""
    taken = 0
    for speed in (0.4, 1.0, 2.5):
        g = generate("wave_right_hand", np.random.default_rng(seed), speed=speed, joint="elbow")
        r = rec.classify(g.movement, g.initial, g.body, explain=False, near_misses=True)
        names = list(r.names)
        if "wave_right_hand" not in names:
            continue
        assert "raise_right_hand" in names, names
        manners = [n for n in names if n.startswith("raise_right_hand") and n != "raise_right_hand"]
        assert not manners, (speed, names)
        for m in r.near_misses:
            if m.name == "raise_right_hand_slowly" and all(o.held for o in m.outcomes):  # its speed held
                assert m.reasons() == ["its speed is that of wave_right_hand, which explains raise_right_hand"]
                assert "    - its speed is that of wave_right_hand, which explains raise_right_hand" in m.lines()
                taken += 1
    assert taken, "no slow wave had a raise_right_hand_slowly to take"
    slow = rec.classify(_library_movement("raise_right_hand_slow"), explain=False).names
    assert "raise_right_hand_slowly" in slow, slow
    from motive import scale_time

    high_slow = rec.classify(scale_time(_library_movement("raise_right_hand_high"), 4.0), explain=False).names
    assert "raise_hand slowly" in high_slow and "raise_right_hand_slowly" in high_slow, high_slow


def _library_movement(name: str):
    from motive.notation import read_paths

    return read_paths([LIBRARY_DIR]).get("movement", name).movement


def test_a_rhythm_of_small_swings_counts_and_uneven_ones_do_not():
    """Three or more swings that keep one pace and one size are a rhythm (each counts in full); a run whose
    sizes or paces differ by more than RHYTHM_SPREAD, or that has fewer swings, is not."""
    from motive.recognition.detectors import RHYTHM_SPREAD, _rhythmic

    amp = np.array([5.0, 4.5, 5.2, 4.8])
    dur = np.array([0.42, 0.43, 0.42, 0.44])
    cand = np.full(4, 0.6)
    assert _rhythmic(amp, dur, cand, 3).all()
    assert not _rhythmic(amp[:2], dur[:2], cand[:2], 3).any()          # two swings: no rhythm
    uneven = np.array([5.0, 5.0 * RHYTHM_SPREAD * 1.1, 5.0, 5.0 * RHYTHM_SPREAD * 1.1])
    assert not _rhythmic(uneven, dur, cand, 3).any()                   # sizes differ
    jerky = np.array([0.2, 0.45, 0.2, 0.45])
    assert not _rhythmic(amp, jerky, cand, 3).any()                    # paces differ
    assert not _rhythmic(amp, dur, np.array([0.6, 0.6, 0.0, 0.6]), 3).any()  # one of them no swing at all
    assert _rhythmic(amp, dur, cand, 0).sum() == 0                     # rhythm off


@pytest.mark.parametrize("seed", range(6))
def test_a_tired_wave_is_a_wave_and_a_held_raise_is_not(rec, seed):
    """A tired wave sways the forearm and hand 5-10 degrees, steadily: a wave (its swings a rhythm, and
    each compared with the hand's bob against that movement's own floor). A raise held still with a
    tremor, and standing at rest, make no wave."""
    for side in ("right", "left"):
        g = generate(f"wave_{side}_hand", np.random.default_rng(seed), joint="tired", height="shoulder", speed=1.0)
        got = _names(rec, g)
        assert got and got[0] == f"wave_{side}_hand", (g.params["swings"], got)
    for label in ("raise_right_hand", "rest"):
        got = _names(rec, generate(label, np.random.default_rng(seed), speed=0.4))
        assert not any(n.startswith("wave") for n in got), (label, got)


def test_a_hand_raised_out_to_the_side_with_the_forearm_up_is_a_raise(rec):
    """At shoulder height a hand carried out to the side with the forearm level is guiding; out to the side
    with the forearm pointing up (the wrist well above the elbow) it is raised. Generated raises held out
    to the side with the forearm up are raises, and guides at chest and shoulder height stay guides."""
    from motive.generate import build_spec, suite_specs

    seen, raised = 0, 0
    for spec in suite_specs(n=150, labels=("raise_right_hand",)):
        if spec.fixed.get("height") != "shoulder":
            continue
        g = build_spec(spec)
        tr = rec.trajectory(g.movement, g.initial, g.body)
        f = Features.from_trajectory(tr, None, captured=True)
        k = int(np.searchsorted(f.times, 0.5 * sum(g.params["hold_window"])))
        w, s, e = (f.positions_t(f"right_{j}")[k] / f.height for j in ("wrist", "shoulder", "elbow"))
        if -(w - s)[0] > (w - s)[2] and (w - e)[1] > 0.08 and abs((w - s)[1]) < 0.04:
            seen += 1
            got = _names(rec, g)
            raised += bool(got and got[0].startswith("raise_right_hand"))
    # (a few such raises are also out of hand_up_front's reach: the wrist less than 0.14 h ahead)
    assert seen >= 5 and raised >= 0.8 * seen, (seen, raised)
    for seed in range(4):
        for height in ("chest", "shoulder"):
            got = _names(rec, generate("guide_right_hand", np.random.default_rng(seed), height=height))
            assert got and got[0] == "guide_right_hand", (seed, height, got)


@pytest.mark.parametrize("seed", range(3))
def test_a_point_or_a_guide_is_held_and_an_arm_passing_through_is_not(rec, seed):
    """Pointing and guiding hold the arm still in the pose (at any pace, however briefly a quick point is
    held); a hand raised overhead, or brought to the head, passes through those poses on the way up and
    down, even slowly, without coming to rest in them."""
    for speed in (0.35, 1.0, 2.8):
        for label, det in (("point_right", "right_arm_ahead"), ("guide_right_hand", "right_hand_out_at_chest")):
            ev = _events(rec, generate(label, np.random.default_rng(seed), speed=speed, height="chest"))
            assert _count(ev, det) >= 1, (label, speed, [str(e) for e in ev if det in e.token])
    for label, extra in (("raise_right_hand", {"height": "overhead"}), ("scratch_head", {"side": "right"})):
        ev = _events(rec, generate(label, np.random.default_rng(seed), speed=0.4, **extra))
        for det in ("right_arm_ahead", "right_hand_out_at_chest"):
            held = [e for e in ev if e.token == det and e.end < ev[-1].end - 0.1]
            assert not held, (label, [str(e) for e in held])


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_a_beckoning_hand_held_up_is_not_also_a_raise(rec, seed):
    """Beckoning holds the hand up in front while it curls: that hold is the beckon's, as a guide's or a
    drink's is theirs, so where the beckon holds, no raise of either hand is reported over it."""
    for height in ("chest", "shoulder", "overhead"):
        names = _names(rec, generate("beckon", np.random.default_rng(seed), height=height, speed=1.0))
        if "beckon" in names:
            assert not {"raise_right_hand", "raise_left_hand", "raise_hand"} & set(names), (height, names)


def test_a_key_of_one_kind_of_detector_is_refused_on_another():
    from motive.recognition.detectors import _detector

    with pytest.raises(ValueError, match="still is for state detectors, not travel"):
        _detector("x", {"kind": "travel", "joint": "hip", "min_speed": 0.1, "still": 0.2}, {}, "f")
    with pytest.raises(ValueError, match="quadrature, rhythm are for swing detectors, not state"):
        _detector("x", {"when": {"kind": "angle", "joint": "neck", "axis": "x", "lo": 0.1, "hi": 1.0},
                        "quadrature": "y", "rhythm": 3}, {}, "f")


@pytest.mark.parametrize("body", ["default", "stocky", "tall"])
def test_a_straight_arm_is_a_point_up_to_25_degrees_above_level_and_a_raise_from_30(rec, body):
    """The library's border between pointing (library/gestures.toml: the shoulder 60-110 degrees, the elbow
    bent up to 10: the hand at most 25 degrees above level) and raising (library/raise.toml: a straight arm
    from 120 degrees, 30 above), measured as an angle so that it is the same for every arm length: an arm
    held still aimed high at something is a point on every body, one a little higher is a raise."""
    from motive import linear, quat, simple, super_movement
    from motive.generate import body_named

    b = body_named(body)

    def held(shoulder_deg: float, elbow_deg: float, side_deg: float = 0.0) -> list[str]:
        axis = (-math.cos(math.radians(side_deg)), 0.0, -math.sin(math.radians(side_deg)))
        m = super_movement({
            "right_shoulder": [simple(quat(math.radians(shoulder_deg), axis), linear(), 0.8),
                               simple(quat(0.0, (1.0, 0.0, 0.0)), linear(), 1.5)],
            "right_elbow": [simple(quat(math.radians(elbow_deg), (-1.0, 0.0, 0.0)), linear(), 0.8)]})
        return [n.split(" ")[0] for n in rec.classify(m, None, b, explain=False).names]

    for shoulder, elbow in ((60, 0), (90, 5), (105, 0), (110, 10)):
        got = held(shoulder, elbow)
        assert got and got[0] == "point_right", (body, shoulder, elbow, got)
        assert "raise_right_hand" not in got, (body, shoulder, elbow, got)
    for shoulder in (120, 135):
        got = held(shoulder, 0)
        assert got and got[0] == "raise_right_hand", (body, shoulder, got)
        assert "point_right" not in got, (body, shoulder, got)


@pytest.mark.parametrize("label, seed", [("slash", 26), ("scratch_head", 30)])
def test_a_hard_negative_takes_a_gesture_it_runs_into_without_a_rest(rec, label, seed):
    """A small slash wound up twice (seed 26) holds its arm out ahead after the first stroke: a point,
    begun before the slash ended and going on after it; a head scratched four times (seed 30) raises the
    hand as it leaves the head: a raise, begun before the scratch ended. Each is staggered with the hard
    negative (the arm went on from one into the other without coming to rest), so it is the hard
    negative's movement, not a gesture of its own, though the hard negative covers less than half of it."""
    g = generate(label, np.random.default_rng(seed))
    names = _names(rec, g)
    assert names[0] == label, names
    assert not {"raise_right_hand", "raise_left_hand", "point_right", "point_left"} & set(names), names


def test_a_raise_whose_hand_tilts_on_the_way_up_and_down_is_not_a_wave(rec):
    """As the arm rises into a raise the hand turns from hanging to up, and it may tilt sideways on the way
    in and again on the way out: two "swings" around a hold. Made while the hand turns up or down by more
    (each against its own floor), they are the arm carrying the hand, not a wave: no generated raise at
    shoulder height or overhead, at a slow or moderate pace (where the tilts are largest), is a wave, and
    without the contest outside the hand's beckoning position the same raises do make swings."""
    import dataclasses

    from motive.generate import build_spec, suite_specs
    from motive.recognition.detectors import DetectorSet, detect

    specs = [s for s in suite_specs(n=150, labels=("raise_right_hand", "raise_left_hand", "raise_both_hands"))
             if s.fixed.get("height") in ("shoulder", "overhead") and s.fixed["speed"] < 1.0]
    assert len(specs) >= 40
    plain = DetectorSet({d.name: dataclasses.replace(d, rival_everywhere=False) for d in rec.detectors})
    tilted = 0
    for spec in specs:
        g = build_spec(spec)
        got = _names(rec, g)
        assert not (got and got[0].startswith("wave")), (spec.label, spec.index, got)
        f = Features.from_trajectory(rec.trajectory(g.movement, g.initial, g.body), None, captured=True)
        ev = detect(f, plain, {"right_hand_swing", "left_hand_swing"})
        tilted += max(len(ev["right_hand_swing"]), len(ev["left_hand_swing"])) >= 2
    assert tilted >= 3, tilted   # the contest is what tells them apart


def test_rival_everywhere_needs_a_rival():
    from motive.recognition.detectors import _detector

    with pytest.raises(ValueError, match="rival_everywhere"):
        _detector("x", {"kind": "swing", "segment": ["right_wrist", "right_hand"], "rival_everywhere": True}, {}, "f")
    with pytest.raises(ValueError, match="rival_everywhere is for swing detectors"):
        _detector("x", {"when": {"kind": "angle", "joint": "neck", "axis": "x", "lo": 0.1, "hi": 1.0},
                        "rival_everywhere": True}, {}, "f")


def test_a_two_handed_raise_with_one_hand_lower_is_both_hands_raised(rec):
    """In a quick two-handed raise one hand may pass above the shoulder while the other stops up in front of
    the chest: both hands are raised, though no one state holds both. One hand raised while the other hangs
    is not."""
    from motive.generate import build_spec, suite_specs
    from motive.recognition.detectors import state_of

    mixed = 0
    for spec in suite_specs(n=150, labels=("raise_right_hand", "raise_left_hand", "raise_both_hands")):
        if spec.label != "raise_both_hands" or spec.fixed.get("height") != "shoulder":
            continue
        g = build_spec(spec)
        f = Features.from_trajectory(rec.trajectory(g.movement, g.initial, g.body), None, captured=True)
        k = int(np.searchsorted(f.times, 0.5 * sum(g.params["hold_window"])))
        up = {s: bool(state_of(rec.detectors[f"{s}_hand_up"], f)[k]) for s in ("right", "left")}
        front = {s: bool(state_of(rec.detectors[f"{s}_hand_up_front"], f)[k]) for s in ("right", "left")}
        if up["right"] != up["left"] and all(up[s] or front[s] for s in up):
            mixed += 1
            got = _names(rec, g)
            assert got and got[0] == "raise_both_hands", (spec.index, got)
    assert mixed >= 1
    for seed in range(3):
        for label in ("raise_right_hand", "raise_left_hand"):
            for height in ("shoulder", "overhead"):
                g = generate(label, np.random.default_rng(seed), height=height)
                assert _count(_events(rec, g), "both_hands_up") == 0, (label, height, seed)


def test_an_arm_held_out_level_at_shoulder_height_is_raised_enough_to_wave(rec):
    """A straight arm held out about level at shoulder height may droop a little at the wrist (below the
    elbow): it is raised enough to wave, so a both-hands wave one of whose arms sweeps held out level is a
    both-hands wave. An arm held still in that pose (a point, a guide) makes no wave."""
    from motive.generate import build_spec, suite_specs
    from motive.recognition.detectors import state_of

    level = 0
    for spec in suite_specs(n=300, labels=GESTURE_LABELS)[250:300]:
        g = build_spec(spec)
        f = Features.from_trajectory(rec.trajectory(g.movement, g.initial, g.body), None, captured=True)
        k = int(np.searchsorted(f.times, 0.5 * sum(g.params["swing_window"])))
        for side in ("right", "left"):
            w, s, e = (f.positions_t(f"{side}_{j}")[k] / f.height for j in ("wrist", "shoulder", "elbow"))
            if -0.05 < (w - s)[1] < 0.0 and -0.03 < (w - e)[1] < 0.0:
                level += 1
                assert state_of(rec.detectors[f"{side}_hand_raised"], f)[k], (spec.index, side)
                got = _names(rec, g)
                assert got and got[0] == "wave_both_hands", (spec.index, side, got)
    assert level >= 2, level
    for seed in range(4):
        for label in ("point_right", "guide_right_hand"):
            got = _names(rec, generate(label, np.random.default_rng(seed), height="shoulder"))
            assert not any(n.startswith("wave") for n in got), (label, seed, got)
