"""Batched classification (Classifier.classify_many) gives the same results as one movement at a time."""

from __future__ import annotations

import math

import numpy as np
import pytest

from motive import Pose, simple, super_movement, quat
from motive.classify import Classifier
from motive.classify.batch import schmitt_rows
from motive.classify.classes import LIBRARY_DIR
from motive.classify.criteria import schmitt
from motive.notation import read_paths
from motive.rotation import axis
from motive.timing import ease


@pytest.fixture(scope="module")
def clf() -> Classifier:
    return Classifier(LIBRARY_DIR)


def _random_movements(count: int, seed: int) -> list:
    """Seeded members of the library's movement definitions, from the rest pose or a library pose."""
    doc = read_paths([LIBRARY_DIR])
    pool = [e.movement for e in doc.movements if hasattr(e.movement, "tracks")]
    poses = [None] + [p.pose for p in doc.poses]
    rng = np.random.default_rng(seed)
    out = []
    for k in range(count):
        mv = pool[int(rng.integers(len(pool)))]
        m = mv.members(1, int(rng.integers(1 << 30)))[0] if mv.is_open else mv
        out.append((m, poses[int(rng.integers(len(poses)))]))
    return out


def _plain(x):
    """``x`` with NaN as a string (NaN != NaN) and numpy scalars as Python ones, for comparisons."""
    if isinstance(x, dict):
        return {k: _plain(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_plain(v) for v in x]
    if isinstance(x, np.generic):
        x = x.item()
    if isinstance(x, float) and math.isnan(x):
        return "nan"
    return x


def _numbers(r) -> list:
    return _plain([m.to_dict(explain=True) for m in r.matches])


def test_batch_equals_single_on_random_movements(clf):
    work = _random_movements(300, seed=7)
    batch = clf.classify_many([m for m, _ in work], [p for _, p in work], explain=True)
    assert len(batch) == len(work)
    for (m, p), b in zip(work, batch):
        s = clf.classify(m, p, explain=True)
        assert b.names == s.names
        assert _numbers(b) == _numbers(s)
        assert b.terminals == s.terminals and [t.text for t in b.tokens] == [t.text for t in s.tokens]


def test_batch_equals_single_without_explanations(clf):
    work = _random_movements(300, seed=11)
    batch = clf.classify_many([m for m, _ in work], [p for _, p in work], explain=False, batch=37)
    for (m, p), b in zip(work, batch):
        s = clf.classify(m, p, explain=False)
        assert [(x.name, [(o.held, o.score, o.at) for o in x.outcomes]) for x in b.matches] == \
            [(x.name, [(o.held, o.score, o.at) for o in x.outcomes]) for x in s.matches]


def test_batch_near_misses_and_one_initial(clf):
    pose = Pose({"right_shoulder": (0.4, axis(-1, 0, 0))})
    mvs = [super_movement({"right_shoulder": [(0, simple(quat(a, axis(-1, 0, 0)), ease(), d))]})
           for a, d in ((math.pi / 2, 1.5), (3.0, 1.5), (2.8, 5.0), (2.8, 0.4))]
    batch = clf.classify_many(mvs, pose, explain=True, near_misses=True)
    for m, b in zip(mvs, batch):
        s = clf.classify(m, pose, explain=True, near_misses=True)
        assert _plain(b.to_dict()) == _plain(s.to_dict())


def test_batch_classifies_every_exemplar(clf):
    work, names = [], []
    for c in clf.classes:
        for ex in c.exemplars:
            m, pose, body = clf.classes.exemplars[ex]
            if body is None or body is clf.body:
                work.append((m, pose))
                names.append(c.name)
    assert work
    for name, r in zip(names, clf.classify_many([m for m, _ in work], [p for _, p in work])):
        assert name in r.names, name


def test_schmitt_rows_matches_schmitt():
    rng = np.random.default_rng(3)
    m = rng.normal(0, 0.05, size=(50, 31))
    m[3, 5] = np.nan
    for h in (0.0, 0.02, 0.1):
        rows = schmitt_rows(m, h)
        assert all(np.array_equal(rows[i], schmitt(m[i], h)) for i in range(len(m)))


def test_recogniser_finds_what_the_chart_parser_finds():
    import random

    from nltk.grammar import Nonterminal

    from motive.classify.grammar import default_grammar

    g = default_grammar()
    assert g._recogniser is not None
    terms = sorted(g._sub_terms)
    rnd = random.Random(5)
    seqs = [tuple(rnd.choice(terms) for _ in range(rnd.randint(1, 12))) for _ in range(150)]
    # a raise then many swings: the long sequences the classifier meets
    up = ("right_shoulder.flexion",)
    swing = tuple(t for t in terms if "right_elbow" in t)[:2]
    seqs += [up + swing * k for k in range(1, 9)]
    for seq in seqs:
        chart = g._sub_parser.chart_parse(list(seq))
        want = {(str(e.lhs()), e.span()) for e in chart.select(is_complete=True) if isinstance(e.lhs(), Nonterminal)}
        got = {(s, sp) for s, spans in g._recogniser(seq).items() for sp in spans}
        assert got == want, seq


def test_open_verdicts_equal_member_by_member(clf):
    from motive.classify.classifier import open_members
    from motive.movement import Range

    mv = super_movement({"right_shoulder": [(0, simple((Range(0.5, 3.0), axis(-1, 0, 0)), ease(), Range(0.4, 5.0)))]})
    verdicts = {v.name: (v.verdict, v.members_in) for v in clf.classify_open(mv, members=20, seed=3)}
    mems = open_members(mv, 20, 3)
    names = [set(clf.classify(m, explain=False).names) for m in mems]
    for name, (verdict, k) in verdicts.items():
        assert k == sum(name in n for n in names), name


def test_batch_equals_single_for_every_criterion_kind():
    """Classes over every kind and quantifier (not only the library's): verdicts, scores and details agree."""
    from motive.classify.classes import ClassDef
    from motive.classify.criteria import (AllOf, AnyOf, JointAngle, Not, Oscillation, Relation, SegmentDirection,
                                          Speed)

    from test_classify_criteria import EXAMPLES

    extra = [
        AllOf((Speed(max_peak=2.0), Relation("right_wrist", "neck", min=-0.2)), when="always"),
        Oscillation("right_wrist", "right_shoulder", "x", 2, 0.03),
        Not(JointAngle("spine", "x", -0.05, 0.05), when="some"),
        AnyOf((SegmentDirection("left_elbow", "y", 0.8, when="end"), Relation("left_hand", "head", "y", min=0.0)),
              when="hold", fraction=0.2),
        JointAngle("right_elbow", "-x", 0.5, 2.5, measure="swing", hysteresis=0.05),
        JointAngle("right_shoulder", "-x", 0.2, 1.4, frame="body", when="always"),
    ]
    classes = [ClassDef.from_dict({"name": f"c{k}_{c.kind}", "criteria": [c.to_dict()]})
               for k, c in enumerate(list(EXAMPLES) + extra)]
    clf = Classifier(classes)
    work = _random_movements(120, seed=23)
    batch = clf.classify_many([m for m, _ in work], [p for _, p in work], explain=True, near_misses=True, batch=50)
    seen = set()
    for (m, p), b in zip(work, batch):
        s = clf.classify(m, p, explain=True, near_misses=True)
        assert _plain(b.to_dict()) == _plain(s.to_dict())
        seen.update(b.names)
    assert len(seen) >= 5  # the movements do fall into several of these classes


def test_explanations_are_plain_json(clf):
    import json

    for m, p in _random_movements(40, seed=2):
        for r in (clf.classify(m, p, explain=True), clf.classify_many([m], [p], explain=True)[0]):
            json.dumps(r.to_dict(True))
