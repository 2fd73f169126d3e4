"""scripts/evaluate_spans.py: matching found spans to true ones, the report, and spotting through the adapter."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "scripts"))


from _scripts import load_script as _load  # noqa: E402

from motive.notation import read_paths  # noqa: E402
from motive.recognition import Recogniser  # noqa: E402
from motive.recognition.classes import LIBRARY_DIR  # noqa: E402
from motive.recognition.recogniser import _Occurrence  # noqa: E402


evaluate_spans = _load("evaluate_spans")


def _t(label, a, b):
    return {"label": label, "start": a, "end": b, "kind": "gesture"}


def _f(name, a, b, p=0.9):
    return {"name": name, "start": a, "end": b, "probability": p}


def test_a_found_span_matches_a_true_one_of_its_class_within_the_tolerance():
    true = [_t("wave_right_hand", 10.0, 14.0), _t("raise_left_hand", 20.0, 23.0)]
    found = [_f("wave_right_hand", 10.25, 13.8), _f("raise_left_hand", 20.0, 23.35), _f("raise_right_hand", 20.0, 23.0)]
    pairs = evaluate_spans.match(true, found, 0.3)
    assert [(t["label"], f["name"]) for t, f in pairs] == [("wave_right_hand", "wave_right_hand")]


def test_each_true_span_is_matched_once_by_the_most_probable_finding():
    true = [_t("wave_both_hands", 5.0, 9.0)]
    found = [_f("wave_both_hands", 5.1, 9.1, 0.4), _f("wave_both_hands", 5.2, 8.8, 0.8)]
    pairs = evaluate_spans.match(true, found, 0.3)
    assert len(pairs) == 1 and pairs[0][1]["probability"] == 0.8


def test_the_report_gives_precision_recall_and_errors_per_class():
    rows = [{"seed": 0, "true": [_t("wave_right_hand", 10.0, 14.0), _t("raise_left_hand", 20.0, 23.0)],
             "found": [_f("wave_right_hand", 10.2, 14.1), _f("raise_right_hand", 30.0, 31.0)],
             "seconds_find": 0.5, "duration": 120.0, "error": None}]
    rep = evaluate_spans.report(rows, 0.3, 1.0, 1)
    assert rep["precision"] == 0.5 and rep["recall"] == 0.5
    assert rep["start_error_s"]["mean"] == pytest.approx(0.2) and rep["end_error_s"]["max"] == pytest.approx(0.1)
    assert rep["per_class"]["raise_left_hand"]["recall"] == 0.0
    assert rep["per_class"]["raise_right_hand"]["precision"] == 0.0


@pytest.fixture(scope="module")
def spotted():
    rows = [evaluate_spans.run_one(i) for i in (0, 1)]
    assert [r["error"] for r in rows] == [None, None]
    return rows, evaluate_spans.report(rows, 0.3, 1.0, 1)


def test_spotting_does_not_regress(spotted):
    """What spotting reaches today on recordings 0 and 1 (precision 0.93, recall 0.93: 28 of 30, and 2 false
    spans): a floor against regressions that runs first and fast."""
    rows, rep = spotted
    assert rep["precision"] >= 0.82 and rep["recall"] >= 0.85, [r["found"] for r in rows]


@pytest.fixture(scope="module")
def spotted_all():
    """The 20 recordings of issue 11's acceptance (``scripts/evaluate_spans.py``'s default), spotted here."""
    rows = [evaluate_spans.run_one(i) for i in range(20)]
    assert not [r["error"] for r in rows if r["error"]]
    return rows, evaluate_spans.report(rows, 0.3, 1.0, 1)


def test_gestures_are_spotted_in_recordings_at_the_issues_floor(spotted_all):
    """Issue 11: precision and recall at least 0.95 over the 20 generated recordings (0.966 and 0.960
    measured), starts and ends within 0.3 s."""
    rows, rep = spotted_all
    assert rep["precision"] >= 0.95 and rep["recall"] >= 0.95, (rep["precision"], rep["recall"])


# -- how find decides between overlapping occurrences ----------------------------------------------


@pytest.fixture(scope="module")
def rec() -> Recogniser:
    return Recogniser(LIBRARY_DIR)


def _movement(name):
    doc = read_paths([ROOT / "library"])
    return next(e.movement for e in doc.movements if e.name == name)


def test_find_keeps_the_mutual_rival_classify_keeps(rec):
    """A raise that ends with the arm straight ahead is a raise to classify (its hand stays up after the
    arm's point state has begun); find used to drop both the raise and the point there."""
    mv = _movement("raise_right_hand_high")
    assert rec.classify(mv, explain=False).names[0].split(" ")[0] == "raise_right_hand"
    for names in (["raise_right_hand"], ["raise_right_hand", "point_right"], None):
        spans = [s for s in rec.find(mv, names) if s.name in ("raise_right_hand", "point_right", "point")]
        assert [s.name for s in spans] == ["raise_right_hand"], (names, spans)


def test_a_refinement_not_asked_for_leaves_the_general_class(rec):
    """Both hands raised are each hand raised (classify holds all three): asked for one hand's raise
    alone, find reports it; asked for both, the both-hands raise is the one report."""
    mv = _movement("raise_both_hands_high")
    held = set(rec.classify(mv, explain=False).names)
    assert {"raise_both_hands", "raise_right_hand"} <= held
    assert [s.name for s in rec.find(mv, ["raise_right_hand"])] == ["raise_right_hand"]
    assert [s.name for s in rec.find(mv, ["raise_right_hand", "raise_both_hands"])] == ["raise_both_hands"]


def test_the_classes_that_decide_are_closed_under_suppression_and_refinement(rec):
    inv = rec._involved(["raise_both_hands"])
    assert {"raise_right_hand", "raise_left_hand"} <= inv  # what it refines
    assert {"clap", "boxing_guard", "punch"} <= inv  # what suppresses it
    assert {"point_right", "guide_right_hand"} <= inv  # what suppresses what it refines
    assert {"guide_right_hand", "reach_forward"} <= rec._involved(["point_right"])  # and in turn
    assert "wave_right_hand" not in inv  # explainers take part only when asked for


def _o(name, a, b, core=None, p=0.5):
    return _Occurrence(name, a, b, b if core is None else core, p)


def test_of_two_mutual_rivals_the_one_whose_state_lasts_later_stays(rec):
    raise_, point = _o("raise_right_hand", 1.0, 4.0, core=3.5), _o("point_right", 1.2, 3.9, core=3.8)
    both = ["raise_right_hand", "point_right"]
    assert [s.name for s in rec._resolve([raise_, point], both, both)] == ["point_right"]
    raise_ = _o("raise_right_hand", 1.0, 4.0, core=3.9)
    assert [s.name for s in rec._resolve([raise_, point], both, both)] == ["raise_right_hand"]
    assert [s.name for s in rec._resolve([raise_, point], ["raise_right_hand"], both)] == ["raise_right_hand"]
    # a point over less than half of the raise's time does not suppress it
    short = _o("point_right", 3.3, 4.0, core=4.0)
    assert [s.name for s in rec._resolve([raise_, short], both, both)] == ["raise_right_hand", "point_right"]


def test_a_hard_negative_staggered_with_a_gesture_is_one_movement_with_it(rec):
    """A slash wound up twice whose first stroke stops short of the body (recording 14): the first
    wind-up reads as a raise whose return to rest the second wind-up begins before it ends. The two are
    staggered (one begun while the other went on, going on after it ended), so they are one movement,
    the slash's; a raise that comes to rest before the slash begins, or only touches it, stays, and so
    does a gesture that holds a short hard negative inside its time (a wave's hand that goes to the head
    at its end)."""
    names = ["raise_right_hand", "slash"]
    raise_ = _o("raise_right_hand", 23.88, 25.08)
    for slash, kept in ((_o("slash", 24.90, 27.19), []), (_o("slash", 25.08, 27.19), ["raise_right_hand"]),
                        (_o("slash", 26.0, 28.0), ["raise_right_hand"])):
        assert [s.name for s in rec._resolve([raise_, slash], ["raise_right_hand"], names)] == kept, slash
        assert [s.name for s in rec._resolve([raise_, slash], names, names)] == kept + ["slash"], slash
    wave, scratch = _o("wave_right_hand", 0.0, 14.9, core=14.9), _o("scratch_head", 11.2, 14.9)
    names = ["wave_right_hand", "scratch_head"]
    assert [s.name for s in rec._resolve([wave, scratch], names, names)] == ["wave_right_hand", "scratch_head"]
    inside = _o("scratch_head", 11.2, 13.0)
    assert [s.name for s in rec._resolve([wave, inside], names, names)] == ["wave_right_hand", "scratch_head"]


def test_a_suppressed_occurrence_suppresses_nothing_but_its_winner_takes_its_time(rec):
    """A punch that wins over a boxing guard: the guard held the raise, the punch suppresses raises."""
    guard, punch = _o("boxing_guard", 10.0, 11.5), _o("punch", 10.5, 11.3)
    raise_ = _o("raise_right_hand", 10.0, 11.9)
    names = ["raise_right_hand", "boxing_guard", "punch"]
    assert [s.name for s in rec._resolve([guard, punch, raise_], ["raise_right_hand"], names)] == []
    # a guide that a head scratch wins over no longer suppresses the point it held (a scratch suppresses
    # no point)
    guide, scratch, point = _o("guide_right_hand", 0.0, 3.0), _o("scratch_head", 0.5, 2.5), _o("point_right", 0.2, 2.8)
    names = ["guide_right_hand", "scratch_head", "point_right"]
    assert [s.name for s in rec._resolve([guide, point], ["point_right"], names)] == []
    assert [s.name for s in rec._resolve([guide, scratch, point], ["point_right"], names)] == ["point_right"]


def test_a_general_occurrence_goes_with_its_suppressed_refinement(rec):
    """A clap holds both hands up in front: not a both-hands raise (clap suppresses it), nor a one-hand one."""
    clap = _o("clap", 3.3, 7.3)
    both = _o("raise_both_hands", 3.33, 7.45, core=6.84)
    right, left = _o("raise_right_hand", 3.33, 7.45, core=6.84), _o("raise_left_hand", 3.33, 7.45, core=6.84)
    names = ["clap", "raise_both_hands", "raise_right_hand", "raise_left_hand"]
    gestures = ["raise_both_hands", "raise_right_hand", "raise_left_hand"]
    assert rec._resolve([clap, both, right, left], gestures, names) == []
    # without the clap: the both-hands raise is the one report, or each hand when it is not asked for
    assert [s.name for s in rec._resolve([both, right, left], gestures, names)] == ["raise_both_hands"]
    assert sorted(s.name for s in rec._resolve([both, right, left], gestures[1:], names)) == ["raise_left_hand", "raise_right_hand"]


def test_a_refinement_holds_only_over_what_it_refines(rec):
    names = ["raise_both_hands", "raise_right_hand", "raise_left_hand"]
    both, right = _o("raise_both_hands", 3.0, 6.0), _o("raise_right_hand", 3.1, 6.0)
    assert [s.name for s in rec._resolve([both, right], ["raise_both_hands"], names)] == []  # no left-hand raise


_RIVALS = ["raise_right_hand", "raise_left_hand", "raise_both_hands", "point_right", "guide_right_hand",
           "boxing_guard", "punch", "clap", "scratch_head"]


def _occurrence_lists():
    one = st.tuples(st.sampled_from(_RIVALS), st.integers(0, 20), st.integers(1, 8), st.integers(0, 8),
                    st.integers(1, 9))

    def build(xs):
        out = []
        for n, a, d, c, p in xs:  # one class's occurrences do not overlap, as _spot chooses them
            o = _o(n, a * 0.5, (a + d) * 0.5, core=(a + d * c / 8) * 0.5, p=p / 10)
            if not any(q.name == n and min(q.end, o.end) > max(q.start, o.start) for q in out):
                out.append(o)
        return out

    return st.lists(one, max_size=10).map(build)


@settings(max_examples=150, deadline=None)
@given(_occurrence_lists(), st.randoms(use_true_random=False), st.lists(st.sampled_from(_RIVALS), min_size=1, max_size=4))
def test_the_decision_does_not_depend_on_the_order_of_the_occurrences(rec, occ, rnd, asked):
    shuffled = list(occ)
    rnd.shuffle(shuffled)
    got = rec._resolve(occ, asked, _RIVALS)
    assert got == rec._resolve(shuffled, asked, _RIVALS)
    assert all(s.name in asked for s in got) and len(got) <= len(occ)
    assert got == sorted(got, key=lambda s: (s.start, s.end, s.name))


def _events(*items):
    from motive.recognition.detectors import Event

    return sorted((Event(t, a, b, 1.0, t.rstrip("+-")) for t, a, b in items), key=lambda e: e.order)


def test_the_other_sides_simultaneous_events_are_no_fidget(rec):
    """Both fists come up together, then the left one jabs: the punch is the whole of it, from the fists
    coming up, not the jab alone (the right fist's events, interleaved with the left's, are not fidgets)."""
    ev = _events(("right_fist_up_front+", 0.0, 0.44), ("left_fist_up_front+", 0.0, 0.44),
                 ("left_fist_up_front", 0.44, 2.34), ("right_fist_up_front", 0.44, 2.36),
                 ("left_arm_thrust", 0.98, 1.25), ("left_arm_straight+", 0.98, 1.21), ("left_arm_thrust", 1.25, 1.68))
    got = rec._spot("PUNCH", ev)
    assert len(got) == 1 and got[0].start == 0.0, got
    # the other fist coming up otherwise (later, and held briefly) is still a fidget: the clean jab wins
    ev = _events(("left_fist_up_front+", 0.0, 0.44), ("right_fist_up_front+", 0.2, 0.44),
                 ("left_fist_up_front", 0.44, 2.34), ("right_fist_up_front", 0.44, 0.9),
                 ("left_arm_thrust", 0.98, 1.25), ("left_arm_straight+", 0.98, 1.21), ("left_arm_thrust", 1.25, 1.68))
    got = rec._spot("PUNCH", ev)
    assert len(got) == 1 and got[0].start == 0.98, got
