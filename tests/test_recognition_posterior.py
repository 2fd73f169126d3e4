"""Issue 21, point 2: a class's probability is a posterior, comparable across classes (motive.recognition.posterior)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from motive import examples
from motive.generate import LABELS, build_spec, suite_specs
from motive.recognition import Recogniser
from motive.recognition.parser import P_DELETE
from motive.recognition.posterior import PER_EVENT, posteriors
from motive.resources import LIBRARY_DIR


@pytest.fixture(scope="module")
def rec() -> Recogniser:
    return Recogniser(LIBRARY_DIR)


_reading = st.tuples(st.floats(1e-6, 1.0), st.integers(0, 12),
                     st.one_of(st.none(), st.tuples(st.floats(0, 20), st.floats(0, 10))))


def _spans(items):
    starts = [None if s is None else s[0] for _, _, s in items]
    ends = [None if s is None else s[0] + s[1] for _, _, s in items]
    return starts, ends


def _over(a0, a1, b0, b1) -> bool:
    a0, b0 = (-math.inf if x is None else x for x in (a0, b0))
    a1, b1 = (math.inf if x is None else x for x in (a1, b1))
    return min(a1, b1) - max(a0, b0) >= 0.5 * max(0.0, min(a1 - a0, b1 - b0))


@settings(max_examples=200, deadline=None)
@given(st.lists(_reading, min_size=0, max_size=8))
def test_posteriors_are_shares_against_the_rivals_over_the_same_time_and_chance(items):
    """(Sharing time is not transitive: a long reading may share with two short ones that do not share
    with each other, so only readings that share with one another are held to sum below 1.)"""
    starts, ends = _spans(items)
    p = posteriors([s for s, _, _ in items], [n for _, n, _ in items], starts, ends)
    assert p.shape == (len(items),) and np.all((p >= 0) & (p <= 1))
    over = [[_over(starts[i], ends[i], starts[j], ends[j]) for j in range(len(items))] for i in range(len(items))]
    for i in range(len(items)):
        assert over[i][i]
        # readings that all share their time are alternatives: together less than 1
        for j in range(len(items)):
            if over[i][j] and over[j][i] and i != j:
                assert p[i] + p[j] < 1 + 1e-9
        # alone it would have exactly its odds against chance; rivals only take from it
        odds = items[i][0] * math.exp(PER_EVENT * items[i][1])
        assert p[i] <= odds / (1 + odds) + 1e-9


@settings(max_examples=100, deadline=None)
@given(st.lists(_reading, min_size=1, max_size=6), st.integers(0, 5), st.floats(1.01, 4.0))
def test_more_score_or_more_explained_events_never_lower_a_posterior(items, k, factor):
    i = k % len(items)
    starts, ends = _spans(items)
    base = posteriors([s for s, _, _ in items], [n for _, n, _ in items], starts, ends)[i]
    better = [(min(1.0, s * factor), n, sp) if j == i else (s, n, sp) for j, (s, n, sp) in enumerate(items)]
    more = [(s, n + 1, sp) if j == i else (s, n, sp) for j, (s, n, sp) in enumerate(items)]
    for changed in (better, more):
        assert posteriors([s for s, _, _ in changed], [n for _, n, _ in changed], starts, ends)[i] >= base - 1e-12


def test_the_per_event_factor_is_the_parsers_missing_event_cost_read_the_other_way():
    assert PER_EVENT == pytest.approx(math.log(1 / P_DELETE)) == pytest.approx(math.log(4))
    # a clean two-event raise against chance: 16 to 1
    assert posteriors([1.0], [2], [0.0], [2.0])[0] == pytest.approx(16 / 17)
    # the same two at different times do not compete; over the same time they share
    apart = posteriors([1.0, 1.0], [2, 2], [0.0, 5.0], [2.0, 7.0])
    together = posteriors([1.0, 1.0], [2, 2], [0.0, 0.5], [2.0, 2.5])
    assert apart == pytest.approx([16 / 17] * 2) and together == pytest.approx([16 / 33] * 2)
    assert posteriors([], [], [], []).shape == (0,)


def test_a_class_holds_its_manners_and_what_is_reported_within_it(rec):
    r = rec.classify(examples.salute(), explain=False)
    p = {m.name: m.probability for m in r.matches}
    assert [m.name for m in r.matches] == ["salute slowly", "salute"]  # the manner just before its class
    assert p["salute"] > p["salute slowly"] > 0.5 and p["salute"] <= 1.0
    wave = rec.classify(examples.flagging_wave(), explain=False)
    first = wave.matches[0]
    assert first.name == "wave_both_hands" and first.within is None
    assert all(m.within == "wave_both_hands" and m.probability < first.probability for m in wave.matches[1:])
    # the probability the list reports is the posterior; the derivation's own score is kept beside it
    assert all(0.0 < m.score <= 1.0 for m in wave.matches) and "score" in wave.to_dict()["matches"][0]
    # find's span of the wave, with what is reported within it, says what classify says of the wave
    (span,) = rec.find(examples.flagging_wave())
    assert span.name == "wave_both_hands" and span.probability == pytest.approx(first.probability, abs=0.01)


def test_the_list_runs_by_probability_of_the_classes_reported_on_their_own(rec):
    """Over the suite slice, the classes reported on their own come in falling probability, each followed by
    what is reported within it (after its manners), and every probability is in [0, 1]."""
    for spec in suite_specs(210, 0)[::10]:
        g = build_spec(spec)
        r = rec.classify(g.movement, g.initial, g.body, explain=False)
        own = [m for m in r.matches if m.within is None and not m.adverb]
        assert [m.probability for m in own] == sorted((m.probability for m in own), reverse=True), spec
        assert all(0.0 <= m.probability <= 1.0 for m in r.matches)
        names = [m.name for m in r.matches]
        for m in r.matches:
            if m.within is not None:
                assert names.index(m.within) < names.index(m.name), (spec, names)


def test_the_posterior_is_better_calibrated_than_the_score_on_the_suite(rec):
    """The Brier score of the probabilities against the suite's labels is below that of the raw scores
    (on the whole suite 0.0018 against 0.0185: README), on a slice of 105 movements."""
    cands = [x for x in LABELS if x != "rest"]
    post, raw, truth = [], [], []
    for spec in suite_specs(1050, 0)[::10]:
        g = build_spec(spec)
        r = rec.classify(g.movement, g.initial, g.body, explain=False)
        bp, bs = dict.fromkeys(cands, 0.0), dict.fromkeys(cands, 0.0)
        for m in r.matches:
            b = m.name.split(" ")[0]
            if b in bp:
                bp[b], bs[b] = max(bp[b], m.probability), max(bs[b], m.score)
        post += [bp[c] for c in cands]
        raw += [bs[c] for c in cands]
        truth += [float(c == spec.label) for c in cands]
    y = np.array(truth)
    brier_post, brier_raw = np.mean((np.array(post) - y) ** 2), np.mean((np.array(raw) - y) ** 2)
    assert brier_post < 0.5 * brier_raw and brier_post < np.mean(y)
