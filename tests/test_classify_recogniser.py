"""The two-level recogniser: detectors, the error-tolerant parser, spotting, the public API and the CLI."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from nltk.grammar import Nonterminal
from nltk.parse import ViterbiParser

from motive._lazy import Lazy
from motive import Trajectory, default_body, quat, sample, simple, super_movement
from motive.recognition import Recogniser, Span, default_event_grammar, load_detectors
from motive.recognition.classes import LIBRARY_DIR
from motive.recognition.detectors import swing_events
from motive.recognition.features import Features
from motive.recognition.parser import EventParser
from motive.recognition.recogniser import open_members
from motive.rotation import axis
from motive.timing import ease

R_OUT = (0, 0, -1)
FWD = (-1, 0, 0)


@pytest.fixture(scope="module")
def rec() -> Recogniser:
    return Recogniser(LIBRARY_DIR)


def wave(amplitude_deg: float = 40.0, swings: int = 4, swing_s: float = 0.4, side: str = "right",
         upper: float = 85.0, forearm: float = 90.0, joint: str = "elbow"):
    """A wave made of simple movements: arm out, forearm up, then swings at ``joint``."""
    s = 1 if side == "right" else -1
    out = (0, 0, -s)
    steps = [(0, simple(quat(math.radians(forearm), axis(*out)), ease(), 0.8))] if joint != "elbow" else []
    swing_axis = out if joint == "elbow" else ((0, 0, -s) if joint == "wrist" else out)
    tracks = {f"{side}_shoulder": [(0, simple(quat(math.radians(upper), axis(*out)), ease(), 0.8))]}
    elbow = [(0, simple(quat(math.radians(forearm), axis(*out)), ease(), 0.8))]
    sw = []
    for k in range(swings):
        a = amplitude_deg if k else amplitude_deg / 2
        sign = 1 if k % 2 == 0 else -1
        sw.append((0, simple(quat(math.radians(a), axis(*[sign * c for c in swing_axis])), ease(), swing_s)))
    if joint == "elbow":
        tracks[f"{side}_elbow"] = elbow + sw
    else:
        tracks[f"{side}_elbow"] = elbow
        tracks[f"{side}_{joint}"] = [(0.8, sw[0][1])] + sw[1:]
    return super_movement(tracks)


def rest(seconds: float):
    return super_movement({"right_shoulder": [(seconds, simple(quat(0.0, axis(1, 0, 0)), ease(), 0.1))]})


# -- the parser ---------------------------------------------------------------------


def _generate(g, symbol: str, rng: np.random.Generator, depth: int = 0) -> list[str]:
    prods = g.productions(lhs=Nonterminal(symbol))
    if depth > 6:
        prods = sorted(prods, key=lambda p: sum(isinstance(x, Nonterminal) for x in p.rhs()))[:1]
    p = prods[int(rng.integers(len(prods)))]
    out: list[str] = []
    for x in p.rhs():
        out += _generate(g, str(x), rng, depth + 1) if isinstance(x, Nonterminal) else [x]
    return out


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 10_000))
def test_parser_agrees_with_nltk_viterbi(seed):
    """Without errors, the best derivation's probability equals nltk's ViterbiParser's."""
    g = default_event_grammar().pcfg
    rng = np.random.default_rng(seed)
    symbols = sorted({str(p.lhs()) for p in g.productions()})
    symbol = symbols[int(rng.integers(len(symbols)))]
    tokens = _generate(g, symbol, rng)
    if len(tokens) > 12:
        tokens = tokens[:12]
    ours = EventParser(g, p_insert=0, p_delete=0).best(symbol, tokens)
    from nltk.grammar import PCFG

    sub = PCFG(Nonterminal(symbol), g.productions())
    trees = list(ViterbiParser(sub).parse(tokens))
    if not trees:
        assert ours is None
    else:
        assert ours is not None and math.isclose(ours.probability, trees[0].prob(), rel_tol=1e-9)


def test_fidgets_and_missing_events_cost_probability():
    g = default_event_grammar().pcfg
    p = EventParser(g)
    clean = ["right_hand_raised+", "right_hand_raised", "right_hand_swing", "right_hand_swing"]
    d0 = p.best("WAVE_RIGHT_HAND", clean)
    assert d0 is not None and d0.evidence == pytest.approx(1.0)
    fidget = clean[:3] + ["right_hand_raised-"] + clean[3:]
    d1 = p.best("WAVE_RIGHT_HAND", fidget)
    assert d1 is not None and d1.evidence == pytest.approx(0.75) and d1.probability < d0.probability
    assert d1.errors()[0] == [3] and "INSERTED" in str(d1.tree(fidget))
    missing = clean[:3]
    d2 = p.best("WAVE_RIGHT_HAND", missing)
    assert d2 is not None and d2.errors()[1] == ["right_hand_swing"] and d2.evidence == pytest.approx(0.25)
    weak = p.best("WAVE_RIGHT_HAND", clean, [1, 1, 1, 0.6])
    assert weak.evidence == pytest.approx(0.6)
    # the first event of a rule is never assumed
    assert p.best("WAVE_RIGHT_HAND", clean[1:]) is None


# -- detectors ------------------------------------------------------------------------


def test_detectors_are_defined_once_and_expand_by_side(tmp_path: Path):
    ds = load_detectors()
    assert {"right_hand_up", "left_hand_up", "right_hand_swing", "left_hand_swing"} <= set(ds.detectors)
    assert ds["right_hand_swing"].rival == "right_hand_curl" and ds["left_hand_curl"].rival == "left_hand_swing"
    # every grammar terminal is emitted by a detector
    assert default_event_grammar().terminals <= ds.terminals
    bad = tmp_path / "d.toml"
    bad.write_text('[detector.x]\nkind = "state"\nwhen = {kind = "relation", a = "right_wrist", b = "neck"}\n')
    with pytest.raises(ValueError, match=r"d.toml: detector.x: when: relation: give min, max"):
        load_detectors(bad)
    bad.write_text('[detector.y]\nkind = "swing"\nsegment = ["a"]\n')
    with pytest.raises(ValueError, match="detector.y: segment"):
        load_detectors(bad)
    bad.write_text('[detector.v]\nkind = "swing"\nsegment = ["a", "b"]\nrival = "nothing"\n')
    with pytest.raises(ValueError, match="detector v: rival 'nothing' names no other angle swing detector"):
        load_detectors(bad)
    bad.write_text('[detector.z]\nwhen = {ref = "nothing"}\n')
    with pytest.raises(ValueError, match="ref 'nothing' names no state detector"):
        load_detectors(bad)
    # a held pose needs joints to come to rest: a not clause's do not count (what is absent is not held)
    bad.write_text('[detector.w]\nstill = 0.2\nwhen = {kind = "not", of = {kind = "relation", a = "right_wrist", '
                   'b = "neck", along = "y", min = 0.1}}\n')
    with pytest.raises(ValueError, match="detector.w: still needs a pose whose joints come to rest"):
        load_detectors(bad)


def _swings(rec: Recogniser, mv) -> list:
    f, events = rec.events(rec.trajectory(mv))
    return [e for e in events if e.token == "right_hand_swing"]


def test_quiet_waves_count_relative_to_their_own_range(rec):
    big = _swings(rec, wave(45))
    small = _swings(rec, wave(12))
    assert len(big) >= 2 and len(small) >= 2
    assert max(e.amount for e in small) < 0.4 * max(e.amount for e in big)
    assert "wave_right_hand" in rec.classify(wave(12)).names


def test_jitter_makes_no_swing(rec):
    """A raised hand held still with 1.5 degree noise on every joint gives no swing and no wave."""
    body = default_body()
    held = super_movement({"right_shoulder": [(0, simple(quat(math.radians(160), axis(*FWD)), ease(), 1.0))]})
    tr = sample(held, body, times=np.linspace(0, 4, 241))
    rng = np.random.default_rng(1)
    from motive import rotation as R
    from motive.kinematics import forward_kinematics

    noise = R.from_rotvec(rng.normal(0, math.radians(1.5), tr.local.shape[:2] + (3,)))
    local = R.qmul(tr.local, noise)
    g, p = forward_kinematics(body, local, np.broadcast_to(body.root_position, (len(tr.times), 3)))
    noisy = Trajectory(tr.times, tr.joints, local, g, p, body, tr.movement)
    names = rec.classify(noisy).names
    assert "raise_right_hand" in names and not any(n.startswith("wave") for n in names), names


def _sway_and_curl(sideways_deg: float, curl_deg: float):
    """The hand held up ahead of the chest swings sideways at the elbow by ``sideways_deg`` while it curls
    up and back at the wrist by ``curl_deg``, in step (six swings of 0.35 s)."""
    def swings(ax, deg):
        return [(0, simple(quat(math.radians(deg if k else deg / 2), axis(*[(1 if k % 2 == 0 else -1) * c for c in ax])),
                           ease(), 0.35)) for k in range(6)]

    curl = swings(FWD, curl_deg)
    return super_movement({
        "right_shoulder": [(0, simple(quat(math.radians(45), axis(*FWD)), ease(), 0.8))],
        "right_elbow": [(0, simple(quat(math.radians(60), axis(*FWD)), ease(), 0.8))] + swings((0, 0, -1), sideways_deg),
        "right_wrist": [(0.8, curl[0][1])] + curl[1:],
    })


@pytest.mark.parametrize("sideways, curl, expected, kept", [(40, 20, "wave_right_hand", "right_hand_swing"),
                                                            (15, 50, "beckon", "right_hand_curl")])
def test_the_larger_of_sideways_swing_and_curl_decides(rec, sideways, curl, expected, kept):
    """A hand that swings sideways and curls at once waves when the sideways swing is larger and beckons
    when the curl is: only the larger movement's swings are events."""
    mv = _sway_and_curl(sideways, curl)
    f, events = rec.events(rec.trajectory(mv))
    moved = {e.token for e in events if e.token in ("right_hand_swing", "right_hand_curl")}
    assert moved == {kept}, moved
    assert rec.classify(mv).names[0] == expected


def test_wave_at_the_wrist_and_at_chest_height(rec):
    """Hand flapping at the wrist, the forearm still, the hand below the shoulder."""
    flap = super_movement({
        "right_shoulder": [(0, simple(quat(math.radians(30), axis(*R_OUT)), ease(), 0.8))],
        "right_elbow": [(0, simple(quat(math.radians(110), axis(*FWD)), ease(), 0.8))],
        "right_wrist": [(0.8, simple(quat(math.radians(30), axis(0, 0, -1)), ease(), 0.25))]
        + [(0, simple(quat(math.radians(60), axis(0, 0, s)), ease(), 0.3)) for s in (1, -1, 1, -1)],
    })
    tr = sample(flap, default_body(), rate=60)
    w = tr.position("right_wrist")[-1] - tr.position("right_shoulder")[-1]
    assert w[1] < 0  # the hand below the shoulder
    names = rec.classify(flap).names
    # a wave: the most specific class (the hand held up in front of the chest is also a raise)
    assert names[0].split(" ")[0] == "wave_right_hand", names


# -- same events from a movement and its trajectory ------------------------------------


def test_movement_and_its_trajectory_give_the_same_classes(rec):
    """Sampled at 60 Hz instead of the recogniser's own 40 Hz: nearly always the same classes in the same order."""
    cs = rec.classes
    differ, top = [], []
    for name, (mv, pose, body) in cs.exemplars.items():
        a = rec.classify(mv, pose, body, explain=False).names
        traj = sample(mv, body, rate=60.0, initial=pose)
        b = rec.classify(traj, explain=False).names
        if set(a) != set(b):
            differ.append(name)
        if a[:1] != b[:1]:
            top.append(name)
    assert len(differ) <= len(cs.exemplars) // 10 and len(top) <= len(cs.exemplars) // 20, (differ, top)


# -- definitions and classification agree ------------------------------------------------


#: Definitions whose ranges admit members the class's own description excludes,
#: with the members the recogniser does not (yet) place in the class: a wave
#: whose swings carry the forearm out of the raised position on some members
#: (for both hands, member 15: the arms leave the raised state between swings, so
#: the wave's derivation skips that exit, and classify, like find, reads two gestures).
KNOWN_DISAGREEMENTS = {("wave_right_hand", "wave_right_hand"): {16}, ("wave_left_hand", "wave_left_hand"): {16},
                       ("wave_both_hands", "wave_both_hands"): {15}}


def test_every_class_holds_for_its_exemplars_corners_and_members(rec):
    from motive.notation import read_paths

    doc = read_paths([LIBRARY_DIR])
    movements = {e.name: e for e in doc.movements}
    misses = {}
    for c in doc.classes:
        for ex in c.exemplars:
            mv, pose, body = rec.classes.exemplars[ex]
            assert c.name in rec.classify(mv, pose, body, explain=False).names, (c.name, ex)
        for d in c.definitions:
            bad = {i for i, m in enumerate(open_members(movements[d].movement, 24, 0))
                   if c.name not in rec.classify(m, explain=False).names}
            if bad:
                misses[(c.name, d)] = bad
    assert all(misses.get(k, set()) <= v for k, v in KNOWN_DISAGREEMENTS.items())
    assert {k: v for k, v in misses.items() if k not in KNOWN_DISAGREEMENTS} == {}


def test_query_admits_agrees_with_classify(rec, tmp_path):
    from motive.notation import read_paths
    from motive.store import Library

    doc = read_paths([LIBRARY_DIR])
    with Library(f"sqlite:///{tmp_path / 'lib.db'}", create=True) as lib:
        lib.load([LIBRARY_DIR])
        for e in doc.movements:
            if e.movement.is_open or not hasattr(e.movement, "tracks"):
                continue
            admitted = {c.name for c in lib.classes_admitting(e.movement)}
            names = {n.split(" ")[0] for n in rec.classify(e.movement, explain=False).names}
            assert admitted <= names, (e.name, admitted - names)


# -- spotting ---------------------------------------------------------------------------


def test_find_reports_each_gesture_with_its_times(rec):
    """A rest, a raise and lowering (1-4 s), a rest, a wave and lowering (5.5-9 s)."""
    def step(delay, deg, ax, dur):
        return (delay, simple(quat(math.radians(deg), axis(*ax)), ease(), dur))

    rec_mv = super_movement({
        "right_shoulder": [step(1.0, 170, FWD, 1.0), step(1.0, 170, (1, 0, 0), 1.0), step(1.5, 85, R_OUT, 0.8),
                           step(1.9, 85, (0, 0, 1), 0.8)],
        "right_elbow": [step(5.5, 90, R_OUT, 0.8), step(0, 20, (0, 0, 1), 0.4), step(0, 40, R_OUT, 0.4),
                        step(0, 40, (0, 0, 1), 0.4), step(0, 40, R_OUT, 0.4), step(0.3, 90, (0, 0, 1), 0.8)],
    })
    spans = rec.find(rec_mv, ["raise_right_hand", "wave_right_hand"])
    assert [s.name for s in spans] == ["raise_right_hand", "wave_right_hand"], spans
    r, w = spans
    assert abs(r.start - 1.0) < 0.3 and abs(r.end - 4.0) < 0.3
    assert w.start > r.end and abs(w.start - 5.5) < 0.3 and abs(w.end - 9.0) < 0.3
    assert all(0 < s.probability <= 1 for s in spans)
    assert repr(r).startswith("Span('raise_right_hand', ") and len(repr(r)) < 60


# -- the public API and the CLI ------------------------------------------------------------


def test_public_api_prints_readably():
    from motive import classify, examples, find

    r = classify(examples.salute())
    assert r.names[0].startswith("salute") and len(repr(r)) < 200 and "lambda" not in repr(r)
    m = r.matches[-1]
    assert m.name == "salute" and 0 < m.probability <= 1 and m.held
    assert "lambda" not in repr(m) and len(repr(m)) < 80
    spans = find(examples.salute())
    assert [s.name for s in spans] == ["salute"] and isinstance(spans[0], Span)


def test_cli_find_and_spans_jsonl(capsys):
    from motive.cli import main

    assert main(["find", "wave_both_hands", "flagging_wave", "--jsonl", "--classes", str(LIBRARY_DIR)]) == 0
    lines = [json.loads(x) for x in capsys.readouterr().out.splitlines()]
    assert lines and set(lines[0]) == {"class", "start", "end", "probability"} and lines[0]["class"] == "wave_both_hands"
    assert main(["classify", "flagging_wave", "--spans", "--jsonl", "--classes", str(LIBRARY_DIR)]) == 0
    spans = [json.loads(x) for x in capsys.readouterr().out.splitlines()]
    assert {"input", "class", "start", "end", "probability"} <= set(spans[0])
    assert main(["find", "no_such_class", "flagging_wave"]) == 1
    assert "no class 'no_such_class'" in capsys.readouterr().err


def test_cli_explain_shows_events_tree_and_probability(capsys):
    from motive.cli import main

    assert main(["classify", "wave_right_hand_hello", "--explain", "--classes", str(LIBRARY_DIR)]) == 0
    out = capsys.readouterr().out
    assert "events (" in out and "right_hand_swing" in out and "(WAVE_RIGHT_HAND" in out and "p = " in out
    assert main(["classify", "raise_right_hand_high", "--json", "--explain", "--classes", str(LIBRARY_DIR)]) == 0
    data = json.loads(capsys.readouterr().out)
    assert {"class", "held", "probability", "start", "end"} <= set(data["matches"][0]) and data["tokens"]


def test_cli_near_misses_say_what_is_missing(capsys):
    from motive.cli import main

    mv = Path(__file__).parent / "_tmp_forward.toml"
    try:
        mv.write_text('format = 1\n[movement.forward]\nright_shoulder = [{angle = "90deg", axis = "-x", interp = "ease_in_out", duration = 1}]\n')
        assert main(["classify", str(mv), "--near-misses", "--classes", str(LIBRARY_DIR)]) == 0
    finally:
        mv.unlink()
    out = capsys.readouterr().out
    assert "near miss raise_right_hand" in out and "right_hand_up never entered" in out


def test_cli_learn(tmp_path: Path, capsys, monkeypatch):
    from motive.cli import main

    out = tmp_path / "events.pcfg"
    assert main(["learn", "--classes", str(LIBRARY_DIR), "--out", str(out), "--dry-run"]) == 0
    assert not out.exists() and "dry run" in capsys.readouterr().out
    assert main(["learn", "--classes", str(LIBRARY_DIR), "--out", str(out), "--json"]) == 0
    rep = json.loads(capsys.readouterr().out)
    assert rep["written"] and rep["parsed"] == rep["exemplars"] > 0 and out.is_file()
    from motive.recognition import EventGrammar

    back = EventGrammar(default_event_grammar().cfg_text, out.read_text())  # reads back, every rule learned
    assert {r.key() for r in back.rules} == {r.key() for r in default_event_grammar().rules}
    assert "the classes' rules" in out.read_text().splitlines()[0]
    # no exemplars: refuse to rewrite
    empty = tmp_path / "empty.toml"
    empty.write_text('format = 1\n[class.lonely]\ndescription = "no exemplars"\nsymbol = "NOD"\n')
    before = out.read_text()
    assert main(["learn", "--classes", str(empty), "--out", str(out)]) == 1
    assert "no exemplar parsed" in capsys.readouterr().out and out.read_text() == before
    # an exemplar that does not parse is named
    odd = tmp_path / "odd.toml"
    odd.write_text('format = 1\n[movement.still]\nneck = [{angle = "1deg", axis = "x", interp = "linear", duration = 1}]\n'
                   '[movement.nod_yes]\nneck = [{angle = "20deg", axis = "x", interp = "linear", duration = 0.5}, {angle = "20deg", axis = "-x", interp = "linear", duration = 0.5}]\n'
                   '[class.nod]\nsymbol = "NOD"\nexemplars = ["still", "nod_yes"]\n')
    assert main(["learn", "--classes", str(odd), "--out", str(out)]) == 0
    assert "not parsed: nod exemplar still" in capsys.readouterr().out
    # $MOTIVE_DB is honoured: a database without classes gives no exemplars
    monkeypatch.setenv("MOTIVE_DB", f"sqlite:///{tmp_path / 'none.db'}")
    assert main(["db", "init"]) == 0  # it must exist: a missing $MOTIVE_DB is an error, as a missing --db is
    capsys.readouterr()
    assert main(["learn", "--dry-run", "--json"]) in (0, 1)
    assert json.loads(capsys.readouterr().out)["classes"]


# -- speed: nltk and explanations only when needed -------------------------------------


def test_finding_classify_imports_no_nltk(tmp_path):
    """`motive classify` reads the event grammar without nltk (whose import pulls in scipy.stats and the
    rest of nltk); an explanation's parse tree (nltk.Tree) imports it when asked for."""
    import subprocess
    import sys

    code = ("import sys; from motive.cli import main; main(sys.argv[1:]); "
            "print('nltk' in sys.modules, file=sys.stderr)")
    env = {"PYTHONPATH": str(Path(__file__).resolve().parent.parent), "XDG_DATA_HOME": str(tmp_path),
           "HOME": str(tmp_path), "PATH": "/usr/bin:/bin"}
    plain = subprocess.run([sys.executable, "-c", code, "classify", "salute"], env=env, capture_output=True, text=True)
    assert plain.returncode == 0 and plain.stdout.startswith("salute:"), plain.stderr
    assert plain.stderr.strip().splitlines()[-1] == "False"
    explained = subprocess.run([sys.executable, "-c", code, "classify", "salute", "--explain"], env=env,
                               capture_output=True, text=True)
    assert explained.returncode == 0 and "parses as" in explained.stdout
    assert explained.stderr.strip().splitlines()[-1] == "True"


def test_finding_read_rules_agrees_with_nltk():
    """The grammar reader gives nltk's productions for the shipped grammar and nltk's error for bad text."""
    from nltk.grammar import CFG, PCFG

    from motive.recognition.parser import read_rules
    from motive.recognition.recogniser import EVENTS_PCFG

    for text, prob in ((default_event_grammar().cfg_text, False), (EVENTS_PCFG.read_text(encoding="utf-8"), True)):
        theirs = [(str(p.lhs()), tuple(str(x) if isinstance(x, Nonterminal) else ("'", x) for x in p.rhs()),
                   p.prob() if prob else None) for p in (PCFG if prob else CFG).fromstring(text).productions()]
        assert [(r.lhs, r.rhs, r.prob) for r in read_rules(text, prob)] == theirs
    text = "A -> B 'x' | 'y'\nB -> 'z' [0.5]\n"
    with pytest.raises(ValueError) as ours:
        read_rules(text)
    with pytest.raises(ValueError) as nltks:
        CFG.fromstring(text)
    assert str(ours.value) == str(nltks.value)
    assert [(r.lhs, r.rhs) for r in read_rules("A -> B 'x' | 'y'\nB -> 'z'")] == \
        [("A", ("B", ("'", "x"))), ("A", (("'", "y"),)), ("B", (("'", "z"),))]


def test_finding_explanations_are_built_when_read():
    """classify(explain=True) leaves the explanation text to be built on first read, and what is read then is
    what the eager path (near misses, which decide on it) gives."""
    from motive.examples import flagging_wave

    rec = Recogniser(LIBRARY_DIR)
    lazy = rec.classify(flagging_wave(), explain=True)
    assert any(not Lazy.is_built(m, "missing") for m in lazy.matches)  # nothing formatted yet
    eager = Recogniser(LIBRARY_DIR).classify(flagging_wave(), explain=True, near_misses=True)
    got, want = lazy.to_dict(), eager.to_dict()
    want.pop("near_misses", None)
    assert got == want
    assert [m.lines() for m in lazy.matches] == [m.lines() for m in eager.matches]


def test_finding_misspelt_class_in_the_rival_tables_is_refused():
    """Issue 21: a class name misspelt in [suppresses] or [explains] loaded silently (its rule then did nothing).
    Those are now the class's own ``suppresses`` and ``explains``; a misspelt name is refused with the closest."""
    from dataclasses import replace as _replace  # noqa: PLC0415

    from motive.recognition import Recogniser  # noqa: PLC0415
    from motive.recognition.classes import ClassSet, load_classes  # noqa: PLC0415

    shipped = load_classes(LIBRARY_DIR)
    for key in ("suppresses", "explains"):
        cs = ClassSet(dict(shipped.classes), dict(shipped.exemplars), "mine")
        cs.classes["wave_right_hand"] = _replace(cs.classes["wave_right_hand"], **{key: ("raise_rigth_hand",)})
        with pytest.raises(ValueError) as err:
            Recogniser(cs)
        assert str(err.value) == (f"class 'wave_right_hand': {key}: 'raise_rigth_hand' is no class; "
                                  "did you mean 'raise_right_hand'?")
    # the shipped tables name shipped classes only, so a part of the classes builds with them
    from motive.recognition.classes import load_classes  # noqa: PLC0415

    part = [c for c in load_classes().classes.values() if c.name in ("raise_right_hand", "wave_right_hand")]
    assert Recogniser([_replace(c) for c in part]).classes.classes.keys() == {"raise_right_hand", "wave_right_hand"}
