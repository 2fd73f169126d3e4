"""The lexer and the movement grammar (Fig. 4.2), learning, robustness."""

from __future__ import annotations

import math
from pathlib import Path

import nltk
import pytest
from hypothesis import given, settings, strategies as st

from motive import quat, simple, super_movement
from motive.recognition.grammar import GRAMMAR_DIR, MovementGrammar, default_grammar, learn, write_pcfg
from motive.recognition.lexer import anatomical_name, lex
from motive.examples import flagging_wave, salute
from motive.rotation import axis
from motive.timing import ease

G = default_grammar()


def tokens(m):
    return G.terminals(lex(m))[0]


def one(joint, ax, angle=1.2, duration=1.0, delay=0.0):
    return (delay, simple(quat(angle, axis(*ax)), ease(), duration))


@pytest.mark.parametrize("joint, ax, name", [
    ("right_shoulder", (-1, 0, 0), "flexion"), ("right_shoulder", (1, 0, 0), "extension"),
    ("right_shoulder", (0, 0, -1), "abduction"), ("left_shoulder", (0, 0, 1), "abduction"),
    ("left_shoulder", (0, 0, -1), "adduction"), ("right_shoulder", (0, 1, 0), "internal_rotation"),
    ("left_shoulder", (0, 1, 0), "external_rotation"), ("right_knee", (1, 0, 0), "flexion"),
    ("spine", (1, 0, 0), "flexion"), ("neck", (0, 1, 0), "rotation_left"), ("spine", (0, 0, -1), "lateral_flexion_left"),
    ("right_elbow", (-1, 0.3, 0.2), "flexion"), ("tail", (0, 1, 0), "rotation_+y"),
])
def test_anatomical_names(joint, ax, name):
    assert anatomical_name(joint, ax) == name


def test_fig_4_2_raise_hand():
    """Shoulder movement alone, elbow movement alone, and both together are raise hand."""
    for terms in (["right_shoulder.flexion"], ["right_elbow.flexion"],
                  ["{", "right_elbow.flexion", "right_shoulder.flexion", "}"],
                  ["right_shoulder.flexion", "right_elbow.flexion"], ["left_shoulder.abduction"]):
        a = G.analyse(terms)
        assert a.widest("RAISE_HAND") == (0, len(terms)), terms
        tree, p, _ = G.best_tree("RAISE_HAND", terms)
        assert tree.label() == "RAISE_HAND" and p > 0
    # simultaneity is one canonical group whatever order the tracks were written in
    a = super_movement({"right_shoulder": [one("right_shoulder", (-1, 0, 0))], "right_elbow": [one("right_elbow", (-1, 0, 0))]})
    b = super_movement({"right_elbow": [one("right_elbow", (-1, 0, 0))], "right_shoulder": [one("right_shoulder", (-1, 0, 0))]})
    assert [t.text for t in lex(a)] == [t.text for t in lex(b)] == ["right_elbow.flexion+right_shoulder.flexion"]
    assert G.analyse(tokens(a)).has("RAISE_HAND")
    assert not G.analyse(["right_shoulder.extension"]).has("RAISE_HAND")


def test_wave_grammar():
    hello = super_movement({
        "right_shoulder": [one("right_shoulder", (0, 0, -1), 1.5)],
        "right_elbow": [one("right_elbow", (0, 0, -1), 1.5), *[one("right_elbow", (0, 0, s), 0.6, 0.4) for s in (1, -1, 1)]],
    })
    t = tokens(hello)
    assert G.analyse(t).widest("WAVE_RIGHT") == (0, len(t))
    lowered = t + ("right_shoulder.adduction",)
    assert G.analyse(lowered).widest("WAVE_RIGHT") == (0, len(lowered))
    assert G.analyse(tokens(flagging_wave())).has("WAVE_BOTH")
    # one swing is not a wave
    assert not G.analyse(t[:5]).has("WAVE_RIGHT")
    assert G.analyse(tokens(salute())).has("HAND_TO_CHEST")


def test_unknown_tokens_are_noise():
    m = super_movement({"right_knee": [one("right_knee", (1, 0, 0))], "right_shoulder": [one("right_shoulder", (-1, 0, 0), delay=2)]})
    terms, unknown = G.terminals(lex(m))
    assert terms == ("noise", "rest", "right_shoulder.flexion") and unknown == ["right_knee.flexion"]
    assert all(G.knows(x) for x in terms)
    assert G.analyse(terms).has("RAISE_HAND")


def test_learn_writes_a_pcfg(tmp_path: Path):
    samples = [(tokens(flagging_wave()), "WAVE_BOTH"), (("right_shoulder.flexion",), "RAISE_HAND")]
    new, report = learn(G, samples)
    assert report["exemplars"] == 2
    out = write_pcfg(new, tmp_path / "m.pcfg", header="# test")
    pcfg = nltk.PCFG.fromstring(out.read_text())
    assert len(pcfg.productions()) == len(G.cfg.productions())
    again = MovementGrammar((GRAMMAR_DIR / "movement.cfg").read_text(), out.read_text())
    assert again.probabilistic and again.analyse(("right_elbow.flexion",)).has("RAISE_HAND")
    assert not list(tmp_path.glob("*.tmp"))


def test_shipped_pcfg_matches_rules():
    pcfg = nltk.PCFG.fromstring((GRAMMAR_DIR / "movement.pcfg").read_text())
    cfg = nltk.CFG.fromstring((GRAMMAR_DIR / "movement.cfg").read_text())
    assert {(p.lhs(), p.rhs()) for p in pcfg.productions()} == {(p.lhs(), p.rhs()) for p in cfg.productions()}


_axes = st.tuples(*[st.floats(-1, 1, allow_nan=False)] * 3).filter(lambda v: sum(x * x for x in v) > 1e-3)
_joint = st.sampled_from(["right_shoulder", "left_shoulder", "right_elbow", "left_elbow", "neck", "spine", "right_knee",
                          "left_wrist", "hip"])
_step = st.tuples(st.floats(0, 1.5), st.floats(-2 * math.pi, 2 * math.pi, allow_nan=False), _axes, st.floats(0.05, 3))


@settings(max_examples=60, deadline=None)
@given(st.dictionaries(_joint, st.lists(_step, min_size=1, max_size=4), min_size=1, max_size=4))
def test_lexer_and_parser_never_crash(tracks):
    m = super_movement({j: [(d, simple((a, ax), ease(), dur)) for d, a, ax, dur in steps] for j, steps in tracks.items()})
    toks = lex(m)
    terms, _ = G.terminals(toks)
    assert all(G.knows(t) for t in terms)
    a = G.analyse(terms)
    assert isinstance(a.spans, dict)
    for t in toks:
        assert t.text == "+".join(t.parts) or t.text == "rest"
        assert list(t.parts) == sorted(t.parts)
