"""classify and find are one decision (issue 21, point 1).

The recogniser spots every class's occurrences once (``Recogniser._settle``);
``find`` reports the ones that stand as spans, and ``classify`` lists the same
classes, ranked, each with its best occurrence. A class whose occurrence is
reported within another class's (a raise inside a wave, a point inside a
point to the right) is listed with ``within`` naming that class, and ``find``
gives that class's span for it.
"""

from __future__ import annotations

import pytest

from motive.generate import GESTURES, recording
from motive.recognition import default_recogniser


@pytest.fixture(scope="module")
def rec():
    return default_recogniser()


def _agree(rec, x, initial=None, body=None, names=None):
    r = rec.classify(x, initial, body, explain=False, classes=names)
    spans = rec.find(x, names, initial=initial, body=body)
    assert r.spans == spans
    own = {m.name for m in r.matches if m.within is None and rec.classes[m.base].symbol and not m.adverb}
    assert own == {s.name for s in spans}
    found = {s.name for s in spans}
    for m in r.matches:
        if m.within is not None:
            assert m.within in found, (m, found)  # the report it is in, not a class within another
            assert m.within in {m2.name for m2 in r.matches}
    return r, spans


def test_classify_and_find_agree_on_every_library_movement(rec, monkeypatch):
    """Every closed super movement of the shipped library, from its own initial pose on its own body."""
    import argparse

    from motive.commands._resolve import resolve_movement
    from motive.notation import read_paths
    from motive.resources import LIBRARY_DIR

    monkeypatch.delenv("MOTIVE_DB", raising=False)
    monkeypatch.setenv("XDG_DATA_HOME", "/nonexistent-motive-test")  # no user library: the shipped files
    names = [e.name for e in read_paths([LIBRARY_DIR]).movements if not e.is_open and not e.is_simple]
    assert len(names) >= 30
    for name in names:
        got = resolve_movement(name, argparse.Namespace(db=None, initial=None))
        _agree(rec, got.movement, got.initial, got.body)


@pytest.mark.parametrize("seed", range(20))
def test_classify_and_find_agree_on_spotting_recordings(rec, seed):
    """Every recording of scripts/evaluate_spans.py (seeds 0-19, two minutes each)."""
    r = recording(seed, 2.0)
    _, spans = _agree(rec, r.movement, r.initial, r.body, names=list(GESTURES))
    assert spans  # the recording holds gestures, and some are found


def test_the_flagging_wave_is_one_wave_of_both_hands(rec):
    """The reference's flagging wave: both hands wave; the one-hand waves and the guard the raised
    arms pass through are reported within it, and find gives its span alone."""
    mv, pose, body = rec.classes.exemplars["flagging_wave"]
    r, spans = _agree(rec, mv, pose, body)
    assert [s.name for s in spans] == ["wave_both_hands"]
    assert r.matches[0].name == "wave_both_hands" and r.matches[0].within is None
    within = {m.name: m.within for m in r.matches}
    assert within["boxing_guard"] == "wave_both_hands"
    assert within["wave_right_hand"] == "wave_both_hands"


def test_a_general_class_is_listed_within_its_refinement(rec):
    """A point with the right arm: point_right is found; point, which it refines, is listed within
    it (every point to the right is a point)."""
    mv, pose, body = rec.classes.exemplars["point_right_ahead"]
    r, spans = _agree(rec, mv, pose, body)
    assert "point_right" in {s.name for s in spans} and "point" not in {s.name for s in spans}
    m = next(m for m in r.matches if m.name == "point")
    assert m.within == "point_right"
    assert m.to_dict(explain=False)["within"] == "point_right"


def test_a_cycle_made_again_and_again_is_one_occurrence(rec):
    """Derivations of a repeated cycle that abut (the limb never came to rest) are one occurrence; a
    gesture made once is never joined to the next. Which symbols repeat comes from the grammar."""
    from motive.recognition.recogniser import _Occurrence

    p = rec.grammar.parser
    assert p.repeats("WAVE_RIGHT_HAND") and p.repeats("WALK_BACKWARDS") and p.repeats("PUNCH")
    assert not p.repeats("DRINK") and not p.repeats("RAISE_RIGHT_HAND") and not p.repeats("NOD")
    # a walk backwards through a simulated Kinect: the noise breaks the steps' pattern into derivations
    # that abut; they are one walk
    import numpy as np

    from motive.generate import build_spec, suite_specs
    from motive.generate.sensor import KINECT_V1_SIGMA, kinect_like, sensor_trajectory

    spec = [s for s in suite_specs() if s.label == "walk_backwards"][2]
    g = build_spec(spec)
    rng = np.random.default_rng([0, 20, spec.index])
    frames = kinect_like(g.trajectory(60.0), rng, rate=30.0, sigma=dict(KINECT_V1_SIGMA), lost_share=0.02,
                         bone_wobble=0.03)
    kt = sensor_trajectory(frames, g.body)
    f, events = rec.events(kt)
    parts = rec._spot("WALK_BACKWARDS", events)
    assert len(parts) == 1 and parts[0].parts >= 3, parts
    assert rec.find(kt, ["walk_backwards"])[0].end - rec.find(kt, ["walk_backwards"])[0].start > 3.0
    assert _Occurrence("x", 0, 1, 1, 1).parts == 1


def test_the_spans_of_a_result_are_what_find_reports(rec):
    mv, pose, body = rec.classes.exemplars["clap_example"]
    r = rec.classify(mv, pose, body, explain=True)
    assert r.spans == rec.find(mv, initial=pose, body=body)
    assert all(m.occurrences >= 1 for m in r.matches if rec.classes[m.base].symbol)


def test_a_winner_does_not_take_the_time_of_a_loser_that_holds_another_gesture(rec):
    """In generated recording 0 an arm circle is read from 60.9 s to 69.4 s, across a both-hands raise,
    a drink and the start of a right-hand wave (66.9-72.4 s). The wave suppresses the circle, but the
    circle's time is more than one movement: the wave keeps its own start, and the drink stands."""
    r = recording(0)
    spans = [s for s in rec.find(r.movement, initial=r.initial, body=r.body) if 58.0 < s.end and s.start < 75.0]
    wave = [s for s in spans if s.name == "wave_right_hand"]
    assert len(wave) == 1 and abs(wave[0].start - 66.86) < 0.3, spans
    assert any(s.name == "drink" for s in spans)


def test_a_clap_is_one_report(rec):
    """The clap exemplar: the both-hands guard its hands pass through is listed within the clap, and
    find gives the clap alone (``[explains]``)."""
    mv, pose, body = rec.classes.exemplars["clap_example"]
    r, spans = _agree(rec, mv, pose, body)
    assert [s.name for s in spans] == ["clap"]
    assert {m.name: m.within for m in r.matches}.get("boxing_guard") == "clap"
