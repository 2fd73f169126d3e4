"""scripts/evaluate_spans.py: matching found spans to true ones, the report, and spotting through the adapter."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "scripts"))


from _scripts import load_script as _load  # noqa: E402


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
    """What spotting reaches today on recordings 0 and 1 (precision 0.87, recall 0.90): a floor against regressions."""
    rows, rep = spotted
    assert rep["precision"] >= 0.82 and rep["recall"] >= 0.85, [r["found"] for r in rows]


@pytest.mark.xfail(strict=True, reason="issue 11's spotting floor (precision and recall 0.95) is not reached yet; "
                                       "scripts/evaluate_spans.py measures it; when this passes, drop the mark")
def test_gestures_are_spotted_in_a_recording(spotted):
    rows, rep = spotted
    assert rep["precision"] >= 0.95 and rep["recall"] >= 0.95, [r["found"] for r in rows]
