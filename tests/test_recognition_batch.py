"""One implementation for one movement and many: batched detection and classification equal one at a time.

``classify_many`` evaluates the detectors' per-sample states of all its
movements at once (their samples end to end); these tests check that the
events, matches and probabilities are those of each movement classified
alone, and that the array helpers the batch relies on (hysteresis restarted
per movement, run bounds, relations evaluated together) equal their one-row
forms.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from motive.generate import style_suite
from motive.recognition import Recogniser
from motive.recognition.classes import LIBRARY_DIR
from motive.recognition.criteria import Relation, relation_checks, run_bounds, schmitt, schmitt_rows
from motive.recognition.detectors import detect, detect_many
from motive.recognition.features import Features


@pytest.fixture(scope="module")
def rec() -> Recogniser:
    return Recogniser(LIBRARY_DIR)


@pytest.fixture(scope="module")
def suite_slice() -> list:
    # every 25th of the style suite: all kinds of label, three bodies, various lengths
    return [g for k, g in enumerate(style_suite(1050)) if k % 25 == 0]


margins = st.lists(st.floats(-1.0, 1.0, allow_nan=False), min_size=1, max_size=60)


@given(margins, st.floats(0.0, 0.5), st.lists(st.integers(1, 20), min_size=1, max_size=5))
@settings(max_examples=200, deadline=None)
def test_schmitt_restarts_per_movement(m, h, sizes):
    parts = [np.asarray((m * 30)[sum(sizes[:k]):sum(sizes[:k + 1])]) for k in range(len(sizes))]
    parts = [p for p in parts if p.size]
    whole = np.concatenate(parts)
    starts = np.cumsum([0] + [p.size for p in parts[:-1]])
    want = np.concatenate([schmitt(p, h) for p in parts])
    assert np.array_equal(schmitt(whole, h, starts), want)
    rows = np.stack([whole, -whole])
    got = schmitt_rows(rows, np.array([h, 0.0]), starts)
    assert np.array_equal(got[0], want)
    assert np.array_equal(got[1], np.concatenate([schmitt(-p, 0.0) for p in parts]))


@given(st.lists(st.booleans(), max_size=50))
@settings(max_examples=200, deadline=None)
def test_run_bounds(state):
    s = np.asarray(state, dtype=bool)
    d = np.diff(np.concatenate([[0], s.astype(np.int8), [0]]))
    a, b = run_bounds(s)
    assert a.tolist() == np.nonzero(d == 1)[0].tolist()
    assert b.tolist() == np.nonzero(d == -1)[0].tolist()


def test_relations_together_equal_one_at_a_time(rec, suite_slice):
    g = suite_slice[3]
    traj = rec.trajectory(g.movement, g.initial, g.body)
    rels = [Relation("right_wrist", "right_shoulder", "y", min=-0.1, hysteresis=0.02),
            Relation("right_wrist", "right_shoulder", "-x", max=0.13, hysteresis=0.02),
            Relation("left_hand", "neck", "distance", min=0.05, max=0.3),
            Relation("right_wrist", "neck", (0.3, 0.2, 0.9), min=0.0, hysteresis=0.01)]
    f = Features.from_trajectory(traj)
    relation_checks(rels, f)
    for r in rels:
        alone = r._raw_check(Features.from_trajectory(traj))
        got = r.evaluate(f)
        assert np.allclose(got.margin, alone.margin, rtol=0, atol=1e-12)
        assert np.array_equal(got.state, alone.state)


def _events(by: dict) -> list:
    return sorted((e for v in by.values() for e in v), key=lambda e: e.order)


@pytest.mark.parametrize("batch_samples", [None, 400])
def test_events_of_a_batch_equal_events_alone(rec, suite_slice, batch_samples, monkeypatch):
    if batch_samples is not None:  # batches cut into several concatenations
        import motive.recognition.detectors as dets

        monkeypatch.setattr(dets, "BATCH_SAMPLES", batch_samples)
    trajs = [rec.trajectory(g.movement, g.initial, g.body) for g in suite_slice]
    batch = detect_many([Features.from_trajectory(t) for t in trajs], rec.detectors)
    for t, by in zip(trajs, batch):
        alone = detect(Features.from_trajectory(t), rec.detectors)
        assert _events(by) == _events(alone)
    assert sum(len(_events(b)) for b in batch) > len(batch)  # the movements do have events


def test_features_concatenate(rec, suite_slice):
    same = [g for g in suite_slice if g.body is suite_slice[0].body][:3]
    fs = [Features.from_trajectory(rec.trajectory(g.movement, g.initial, g.body)) for g in same]
    whole = Features.concatenate(fs)
    assert len(whole) == sum(len(f) for f in fs)
    assert [x.tolist() for x in whole.split(whole.positions_t("right_wrist"))] == \
        [f.positions_t("right_wrist").tolist() for f in fs]
    assert Features.concatenate(fs[:1]) is fs[0]
    other = next(g for g in suite_slice if g.body is not same[0].body)
    with pytest.raises(ValueError, match="one body"):
        Features.concatenate([fs[0], Features.from_trajectory(rec.trajectory(other.movement, other.initial,
                                                                             other.body))])


def _answer(r) -> list:
    return [(m.name, m.probability, m.evidence, m.start, m.end) for m in r.matches]


def test_classify_many_equals_one_at_a_time(rec, suite_slice):
    # movements on several bodies and sample counts in one batch, each from its own initial pose
    by_body: dict = {}
    for g in suite_slice:
        by_body.setdefault(g.body.name, []).append(g)
    checked = 0
    for gs in by_body.values():
        many = rec.classify_many([g.movement for g in gs], [g.initial for g in gs], gs[0].body)
        for g, r in zip(gs, many):
            one = rec.classify(g.movement, g.initial, g.body, explain=False)
            assert r.names == one.names
            for a, b in zip(_answer(r), _answer(one)):
                assert a[0] == b[0] and a[1:] == pytest.approx(b[1:], rel=1e-9, abs=1e-12)
            assert [e.to_dict() for e in r.events] == [e.to_dict() for e in one.events]
            checked += bool(one.matches)
    assert checked >= len(suite_slice) // 2


def test_classify_many_of_trajectories(rec):
    """Captured-like trajectories (no movement) take the captured path in a batch too."""
    from motive import Trajectory

    trajs = []
    for mv, pose, body in list(rec.classes.exemplars.values())[:6]:
        t = rec.trajectory(mv, pose, body)
        trajs.append(Trajectory(t.times, t.joints, t.local, t.orientations, t.positions, body, None))
    assert len(trajs) >= 2
    many = rec.classify_many(trajs)
    assert [r.names for r in many] == [rec.classify(t, explain=False).names for t in trajs]


def test_sample_many_equals_sample(rec, suite_slice):
    from motive.kinematics import sample, sample_many

    gs = [g for g in suite_slice if g.body is suite_slice[0].body][:6]
    times = [rec._times_of(g.movement) for g in gs]
    many = sample_many([g.movement for g in gs], gs[0].body, times, [g.initial for g in gs])
    for g, t, got in zip(gs, times, many):
        want = sample(g.movement, g.body, times=t, initial=g.initial)
        for a in ("times", "local", "orientations", "positions"):
            assert np.array_equal(getattr(got, a), getattr(want, a)), a
        assert got.movement is g.movement
    with pytest.raises(ValueError, match="as many"):
        sample_many([gs[0].movement], gs[0].body, [])


@given(st.lists(st.tuples(st.integers(2, 12), st.booleans()), min_size=1, max_size=5), st.integers(0, 2**32 - 1))
@settings(max_examples=150, deadline=None)
def test_gradient_parts_equals_numpy_per_part(parts, seed):
    from motive.recognition.detectors import gradient_parts

    rng = np.random.default_rng(seed)
    ts, ys = [], []
    for n, even in parts:
        ts.append(np.arange(n) / 40.0 if even else np.cumsum(rng.uniform(0.01, 0.05, n)))
        ys.append(rng.normal(size=(n, 3)))
    starts = np.cumsum([0] + [len(t) for t in ts[:-1]])
    got = gradient_parts(np.concatenate(ys), np.concatenate(ts), starts)
    want = np.concatenate([np.gradient(y, t, axis=0) for y, t in zip(ys, ts)])
    assert np.array_equal(got, want)


def test_state_plan_equals_each_condition_alone(rec, suite_slice):
    from motive.recognition.criteria import StatePlan
    from motive.recognition.detectors import per_sample

    dets = [d for d in rec.detectors if d.kind == "state" and per_sample(d.when)]
    assert len(dets) >= 10
    plan = StatePlan([d.when for d in dets])

    def size(c) -> int:
        of = getattr(c, "of", ())
        return 1 + sum(size(x) for x in (of if isinstance(of, tuple) else (of,)))

    assert len(plan.nodes) < sum(size(d.when) for d in dets)  # shared parts (refs) are one node
    for g in suite_slice[::4]:
        traj = rec.trajectory(g.movement, g.initial, g.body)
        got = plan.states(Features.from_trajectory(traj))
        for d, st in zip(dets, got):
            assert np.array_equal(st, d.when.evaluate(Features.from_trajectory(traj)).state), d.name


_GRAMMAR_TERMINALS = sorted(Recogniser(LIBRARY_DIR).grammar.terminals)


@given(st.sampled_from(["WAVE_BOTH_HANDS", "WAVE_RIGHT_HAND", "RAISE_HAND", "CIRCLE_RIGHT_ARM", "BECKON", "NOD"]),
       st.lists(st.integers(0, 9), min_size=1, max_size=14), st.integers(0, 2**32 - 1),
       st.sampled_from([0.0, 0.125, 0.5]))
@settings(max_examples=120, deadline=None)
def test_chart_of_one_symbol_equals_the_full_chart(symbol, picks, seed, least):
    """The parse of one symbol prunes rules and predictions; its derivations (trees, ties) are the full chart's."""
    from motive.recognition import default_event_grammar

    parser = default_event_grammar().parser
    alpha = sorted(parser.terminals_of(symbol))
    rng = np.random.default_rng(seed)
    # mostly the symbol's own terminals, some others (fidgets)
    tokens = [alpha[k % len(alpha)] if k < 7 else _GRAMMAR_TERMINALS[int(rng.integers(len(_GRAMMAR_TERMINALS)))]
              for k in picks]
    conf = [float(x) for x in rng.choice([1.0, 1.0, 0.8, 0.6], size=len(tokens))]
    full = parser.chart(tokens, conf, None, least)
    want = {span: {symbol: c[symbol]} for span, c in full.items() if symbol in c}
    assert parser.chart(tokens, conf, {symbol}, least) == want


def test_one_recogniser_cache(rec):
    from motive.recognition import classify, default_recogniser
    from motive.recognition.recogniser import recogniser_for

    assert recogniser_for(None) is default_recogniser()
    assert recogniser_for(rec) is rec
    a = recogniser_for(LIBRARY_DIR)
    assert recogniser_for(str(LIBRARY_DIR)) is a and a is not rec
    from motive import examples

    assert classify(examples.salute(), classes=LIBRARY_DIR).names == rec.classify(examples.salute()).names


def test_the_cache_sees_an_edited_class_file(tmp_path):
    """A notebook that edits its class file gets a recogniser of the new classes, not the first one."""
    import os
    import shutil

    from motive.recognition.recogniser import recogniser_for

    lib = tmp_path / "library"
    shutil.copytree(LIBRARY_DIR, lib)
    a = recogniser_for(lib)
    assert recogniser_for(lib) is a and "bow" in a.classes.classes
    f = lib / "classes.toml"
    text = f.read_text()
    start = text.index("[class.bow]")  # a class no other names (suppresses, explains, refines)
    end = text.index("\n[class.", start + 1)  # (with its criteria tables)
    f.write_text(text[:start] + text[end + 1:])
    st = f.stat()
    os.utime(f, ns=(st.st_atime_ns, st.st_mtime_ns + 1_000_000_000))
    b = recogniser_for(lib)
    assert b is not a and "bow" not in b.classes.classes
