"""The generated style suite through the recogniser: an accuracy floor (issue 11's acceptance, on a slice).

The floor is the issue's 0.97. Today's classifier (before issue 11's
recogniser, ``from motive import classify``) has no classes for the hard
negatives and misses most generated waves (0.17 on the whole suite), so the
test is expected to fail until the recogniser lands; it is an expected
failure only while ``motive.classify`` is still today's classifier package.
"""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


from _scripts import load_script as _load  # noqa: E402


sys.path.insert(0, str(ROOT / "scripts"))
recognise = _load("_recognise")
evaluate_styles = _load("evaluate_styles")

from motive.generate import GESTURES, LABELS, suite_specs  # noqa: E402



def test_predictions_take_the_top_ranked_label_of_the_suite():
    assert recognise.predicted(["salute", "wave_right_hand slowly", "raise_right_hand"], LABELS) == "wave_right_hand"
    assert recognise.predicted(["salute", "nod"], LABELS) == "none"


def test_the_first_ranked_class_counts_when_it_is_the_label_or_refines_it():
    assert recognise.first_is(["raise_right_hand_slowly", "raise_right_hand"], "raise_right_hand")
    assert recognise.first_is(["raise_both_hands"], "raise_left_hand")
    assert recognise.first_is(["raise_right_hand quickly", "nod"], "raise_right_hand")
    assert not recognise.first_is(["nod", "raise_right_hand"], "raise_right_hand")
    assert not recognise.first_is(["raise_right_hand"], "raise_right_hand_slowly")
    assert recognise.first_is([], "rest") and not recognise.first_is([], "clap")


def test_the_report_counts_what_it_is_given():
    rows = [{"label": "raise_right_hand", "predicted": "raise_right_hand", "correct": True, "gesture_correct": True,
             "first_correct": False, "ranked": ["nod", "raise_right_hand"],
             "params": {"body": "default", "speed": 1.0}, "error": None, "seconds_build": 0.1, "seconds_classify": 0.1,
             "index": 0},
            {"label": "rest", "predicted": "none", "correct": True, "gesture_correct": True,
             "first_correct": True, "ranked": [],
             "params": {"body": "tall", "speed": 0.4}, "error": None, "seconds_build": 0.1, "seconds_classify": 0.1,
             "index": 1},
            {"label": "guide_left_hand", "predicted": "raise_left_hand", "correct": False, "gesture_correct": False,
             "first_correct": False, "ranked": ["raise_left_hand"],
             "params": {"body": "tall", "speed": 2.0}, "error": None, "seconds_build": 0.1, "seconds_classify": 0.1,
             "index": 2}]
    rep = evaluate_styles.report(rows, 1.0, 1)
    assert rep["accuracy"] == pytest.approx(2 / 3) and rep["gesture_accuracy"] == pytest.approx(2 / 3)
    assert rep["confusion"]["guide_left_hand"] == {"raise_left_hand": 1}
    assert rep["per_class"]["raise_left_hand"]["precision"] == 0.0
    assert rep["per_class"]["rest"]["recall"] == 1.0
    assert rep["accuracy_by"]["body=tall"] == 0.5
    # the first-ranked figure is over every class; a wrong prediction is not counted again as a first-ranked miss
    assert rep["first_ranked_accuracy"] == pytest.approx(1 / 3)
    assert rep["first_ranked_misses"] == {"raise_right_hand -> nod": 1}


@pytest.fixture(scope="module")
def slice_rows():
    """Three of every label (63 movements), from seeds other than the scripts'."""
    specs = [s for seed in (11, 12, 13) for s in suite_specs(len(LABELS), seed=seed)]
    rows = [evaluate_styles.run_one(s) for s in specs]
    assert not [r["error"] for r in rows if r["error"]]
    return rows


@pytest.fixture(scope="module")
def suite_sample():
    """Every fifth movement of the scored suite itself (``suite_specs(1050, 0)``, 210 movements): its mix of
    variations, which a slice of one movement per label and seed does not have (those draw milder ones)."""
    rows = [evaluate_styles.run_one(s) for s in suite_specs(1050, 0)[::5]]
    assert not [r["error"] for r in rows if r["error"]]
    return rows


def _accuracy(rows) -> tuple[float, list]:
    return sum(r["correct"] for r in rows) / len(rows), [(r["label"], r["predicted"]) for r in rows if not r["correct"]]


def test_a_slice_of_the_style_suite_does_not_regress(slice_rows):
    """What the recogniser reaches today (1.000 on this slice, 0.987 on the whole suite): a floor against regressions."""
    acc, wrong = _accuracy(slice_rows)
    assert acc >= 0.95, wrong


def test_a_sample_of_the_style_suite_is_recognised_at_the_floor(suite_sample):
    """Issue 11's floor, 0.97, on every fifth movement of the scored suite (0.990 measured; 0.987 on the
    whole suite, ``scripts/evaluate_styles.py``), and on the gestures among them alone (0.983: 59 of 60)."""
    acc, wrong = _accuracy(suite_sample)
    assert acc >= 0.97, wrong
    gestures = [r for r in suite_sample if r["label"] in GESTURES]
    assert sum(r["correct"] for r in gestures) >= 0.97 * len(gestures), wrong
