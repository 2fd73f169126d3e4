"""Classification of raise-hand and other movements, from several initial poses."""

from __future__ import annotations

import json
import math

import pytest

from motive import Pose, default_body, quat, sample, simple, super_movement
from motive.recognition import Classifier, classify_open
from motive.recognition.classes import LIBRARY_DIR, ClassDef, load_classes
from motive.movement import Range
from motive.rotation import axis
from motive.timing import ease

FWD = (-1, 0, 0)       # shoulder / elbow flexion
R_OUT = (0, 0, -1)     # right arm abduction
L_OUT = (0, 0, 1)


@pytest.fixture(scope="module")
def clf() -> Classifier:
    return Classifier(LIBRARY_DIR)


def mv(tracks: dict, duration: float = 1.5):
    return super_movement({j: [(0, simple(quat(a, axis(*ax)), ease(), duration)) for a, ax in steps]
                           for j, steps in tracks.items()})


ARMS_FORWARD = Pose({"right_shoulder": (math.pi / 2, axis(*FWD)), "left_shoulder": (math.pi / 2, axis(*FWD))})
SLIGHTLY_UP = Pose({"right_shoulder": (0.4, axis(*FWD)), "spine": (0.1, axis(1, 0, 0))})
SEATED = Pose({"right_hip": (math.pi / 2, axis(-1, 0, 0)), "right_knee": (math.pi / 2, axis(1, 0, 0)),
               "right_shoulder": (0.35, axis(*FWD)), "right_elbow": (1.0, axis(*FWD))})


@pytest.mark.parametrize("movement, initial", [
    (mv({"right_shoulder": [(3.0, FWD)]}), None),                                   # shoulder only, from rest
    (mv({"right_shoulder": [(math.pi / 2, FWD)], "right_elbow": [(math.pi / 2, FWD)]}), None),  # both together
    (mv({"right_elbow": [(math.pi / 2, FWD)]}), ARMS_FORWARD),                       # elbow only, arm already forward
    (mv({"right_shoulder": [(2.6, FWD)]}), SLIGHTLY_UP),                             # shoulder only, from another pose
    (mv({"left_shoulder": [(3.0, FWD)]}), None),                                     # the other hand
])
def test_reference_raise_hand(clf, movement, initial):
    r = clf.classify(movement, initial)
    assert "raise_hand" in r.names, r.names
    m = next(m for m in r.matches if m.name == "raise_hand")
    assert m.symbol["found"] and m.symbol["tree"]


@pytest.mark.parametrize("movement, initial, side", [
    (mv({"right_shoulder": [(2.4, R_OUT)]}), None, "right"),                        # sideways, straight arm
    (mv({"right_shoulder": [(0.9, FWD)], "right_elbow": [(1.9, FWD)]}), None, "right"),  # mostly the elbow
    (mv({"right_elbow": [(math.pi / 2, FWD)]}), ARMS_FORWARD, "right"),
    (mv({"right_shoulder": [(2.5, FWD)]}), SEATED, "right"),                         # seated, elbow bent
    (mv({"left_shoulder": [(2.4, L_OUT)]}), None, "left"),
])
def test_sided_raise(clf, movement, initial, side):
    names = clf.classify(movement, initial).names
    assert f"raise_{side}_hand" in names
    other = "left" if side == "right" else "right"
    assert f"raise_{other}_hand" not in names and "raise_both_hands" not in names


@pytest.mark.parametrize("movement, initial", [
    (mv({"right_shoulder": [(math.pi / 2, (1, 0, 0))]}), ARMS_FORWARD),             # lowering the arm
    (mv({"right_shoulder": [(0.6, FWD)]}), None),                                    # hand stays below the shoulder
    (mv({"right_elbow": [(2.4, FWD)]}), None),                                      # elbow only from rest: below the shoulder
    (mv({"right_shoulder": [(math.pi / 2, FWD)]}), None),                           # pointing ahead is not a raise
    (mv({"spine": [(0.5, (1, 0, 0))]}), None),                                      # a bow
])
def test_not_raise(clf, movement, initial):
    names = clf.classify(movement, initial).names
    assert not any(n.startswith("raise") for n in names), names


def test_adverbs(clf):
    base = {"right_shoulder": [(2.8, FWD)]}
    slow = clf.classify(mv(base, 5.0)).names
    quick = clf.classify(mv(base, 0.5)).names
    normal = clf.classify(mv(base, 1.5)).names
    assert "raise_right_hand_slowly" in slow and slow.index("raise_right_hand_slowly") < slow.index("raise_right_hand")
    assert "raise_right_hand quickly" in quick and quick.index("raise_right_hand quickly") < quick.index("raise_right_hand")
    assert "raise_left_hand slowly" in clf.classify(mv({"left_shoulder": [(2.8, FWD)]}, 5.0)).names
    assert not any(" " in n or n.endswith("slowly") for n in normal), normal


def test_ranking_both_before_one_wave_before_raise(clf):
    both = clf.classify(mv({"right_shoulder": [(2.9, FWD)], "left_shoulder": [(2.9, FWD)]})).names
    assert both.index("raise_both_hands") < both.index("raise_right_hand")
    cs = clf.classes
    wave = clf.classify(*cs.exemplars["wave_right_hand_hello"][:2]).names
    assert wave[0] == "wave_right_hand" and "raise_right_hand" in wave


def test_every_exemplar_is_classified_as_its_class(clf):
    cs = clf.classes
    assert cs.exemplars
    for c in cs:
        for ex in c.exemplars:
            m, pose, body = cs.exemplars[ex]
            assert c.name in clf.classify(m, pose, body, explain=False).names, (c.name, ex)


def test_explanations_and_near_misses(clf):
    r = clf.classify(mv({"right_shoulder": [(math.pi / 2, FWD)]}), near_misses=True)
    data = json.loads(json.dumps(r.to_dict()))
    assert "matches" in data
    miss = {m.name: m for m in r.near_misses}
    assert "raise_right_hand" in miss and miss["raise_right_hand"].reasons()
    ok = clf.classify(mv({"right_shoulder": [(3.0, FWD)]}))
    m = next(m for m in ok.matches if m.name == "raise_right_hand")
    assert all(o.held for o in m.outcomes) and m.lines()


def test_classify_trajectory_matches_classify(clf):
    m = mv({"right_shoulder": [(2.9, R_OUT)], "right_elbow": [(0.3, FWD)]})
    traj = sample(m, default_body(), rate=30)
    assert clf.classify_trajectory(traj).names[:1] == clf.classify(m).names[:1]


def test_open_movement_always_sometimes_never(clf):
    always = super_movement({"right_shoulder": [(0, simple((Range(2.6, 3.0), axis(*FWD)), ease(), Range(1, 2)))]})
    some = super_movement({"right_shoulder": [(0, simple((Range(0.3, 3.0), axis(*FWD)), ease(), 1.0))]})
    v = {x.name: x.verdict for x in classify_open(always, classes=clf, members=8)}
    assert v["raise_right_hand"] == "always" and v["raise_left_hand"] == "never"
    v = {x.name: x.verdict for x in classify_open(some, classes=clf, members=8)}
    assert v["raise_right_hand"] == "sometimes"


def test_classes_from_python_data():
    c = ClassDef.from_dict({"name": "right_up", "criteria": [
        {"kind": "relation", "a": "right_wrist", "b": "head", "along": "y", "min": 0.0}]})
    clf = Classifier([c])
    assert clf.classify(mv({"right_shoulder": [(3.0, FWD)]})).names == ["right_up"]
    assert ClassDef.from_dict(c.to_dict()) == c


def test_every_library_class_is_a_grammar_symbol():
    from motive.recognition import default_event_grammar

    cs = load_classes(LIBRARY_DIR)
    g = default_event_grammar()
    for c in cs:
        # a class is its own symbol, or an adverb's refinement of classes that are
        assert (c.symbol in g.symbols) or (c.adverb and c.refines), c.name
    assert cs["raise_hand"].symbol == "RAISE_HAND" and cs["raise_hand"].criteria


def test_cli_classify_jsonl(capsys):
    from motive.cli import main

    assert main(["classify", "raise_right_hand_high", "wave_left_hand_hello", "--jsonl", "--classes", str(LIBRARY_DIR)]) == 0
    lines = [json.loads(x) for x in capsys.readouterr().out.splitlines()]
    assert [ln["matches"][0]["class"] for ln in lines] == ["raise_hand", "wave_left_hand"] or \
        lines[1]["matches"][0]["class"] == "wave_left_hand"
    assert main(["classify", "raise_right_hand_high", "--explain", "--near-misses", "--classes", str(LIBRARY_DIR)]) == 0
    assert "RAISE_HAND" in capsys.readouterr().out


def test_finding_a_manner_is_decided_once(clf):
    """Issue 21: 38 of 195 captured raises listed both ``raise_right_hand quickly`` and ``raise_right_hand_slowly``.

    A brisk raise (peak speed over 4.5 rad/s: "quickly") that goes on moving a little for over 2 s (the
    library's ``raise_right_hand_slowly``: the arm moving for 2 s or more) gets the library's manner only.
    """
    brisk_then_drift = super_movement({"right_shoulder": [(0, simple(quat(2.7, axis(*FWD)), ease(), 0.5)),
                                                          (0, simple(quat(0.1, axis(*FWD)), ease(), 1.8))]})
    names = clf.classify(brisk_then_drift).names
    assert "raise_right_hand_slowly" in names and "raise_right_hand quickly" not in names, names
    brisk = clf.classify(mv({"right_shoulder": [(2.8, FWD)]}, 0.5)).names  # no library manner: the automatic one
    assert "raise_right_hand quickly" in brisk and "raise_right_hand_slowly" not in brisk, brisk
    for movement in (brisk_then_drift, mv({"right_shoulder": [(2.8, FWD)]}, 5.0), mv({"left_shoulder": [(2.8, FWD)]}, 0.5)):
        bases = [n.split(" ")[0].removesuffix("_slowly") for n in clf.classify(movement).names
                 if n.endswith((" quickly", " slowly", "_slowly"))]
        assert len(bases) == len(set(bases)), bases  # at most one manner of each class
