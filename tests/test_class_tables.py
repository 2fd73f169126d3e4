"""Issue 21, point 4: one table per class owns everything about it (symbol and rules, refines, adverb,
criteria, what it suppresses and explains with the reasons, definitions and exemplars); sided tables are
expanded once, by the one expander the detectors use; every name a class refers to is checked when it is
loaded, with the closest name suggested; and library/README.md's worked example adds a class from a
folder of one's own using only its steps."""

from __future__ import annotations

import re
import shlex
import textwrap
from dataclasses import replace
from pathlib import Path

import pytest

from motive.notation import NotationError, dumps, read_paths, read_text
from motive.notation.entries import MovementClass
from motive.recognition import Recogniser
from motive.recognition.classes import ClassDef, ClassSet, load_classes
from motive.recognition.detectors import load_detectors
from motive.recognition.parser import read_rules
from motive.recognition.recogniser import EVENTS_PCFG, default_event_grammar, grammar_of
from motive.resources import GRAMMAR_DIR, LIBRARY_DIR

README = Path(__file__).resolve().parents[1] / "library" / "README.md"


def _section(text: str, title: str) -> str:
    start = text.index(title)
    nxt = text.find("\n### ", start + len(title))
    return text[start: nxt if nxt >= 0 else len(text)]


def _run(argv: list[str], capsys) -> tuple[int, str]:
    from motive.cli import main

    rc = main(argv)
    out = capsys.readouterr()
    return rc, out.out + out.err


def _expect(out: str, expected: str) -> None:
    """The parts of ``expected`` (split at "...") appear in ``out`` in that order."""
    at = 0
    for part in (p.strip() for p in expected.split("...")):
        if not part:
            continue
        k = out.find(part, at)
        assert k >= 0, f"{part!r} not in {out!r}"
        at = k + len(part)


def test_adding_a_class_with_only_the_readme_steps(tmp_path, monkeypatch, capsys):
    """The worked example of library/README.md, run as written from an empty folder of one's own: the file
    it shows, then its commands, each printing what its comment says."""
    section = _section(README.read_text(encoding="utf-8"), "### Adding a class")
    toml = [textwrap.dedent(b) for b in re.findall(r"```toml\n(.*?)```", section, re.S)]
    assert len(toml) == 1 and "[class.nod_emphatically]" in toml[0]
    (tmp_path / "nodding.toml").write_text(toml[0], encoding="utf-8")
    (sh,) = re.findall(r"```sh\n(.*?)```", section, re.S)
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("XDG_DATA_HOME", str(tmp_path / "data"))
    monkeypatch.setenv("HOME", str(tmp_path))
    monkeypatch.delenv("MOTIVE_DB", raising=False)
    steps = [(line.split("#", 1) + [""])[:2] for line in sh.strip().splitlines()]
    assert [s[0].split()[:2] for s in steps][:4] == [["motive", "db"]] * 3 + [["motive", "learn"]]
    # step 2's misspelling, refused as the README says, and nothing loaded
    said = re.search(r"`(explains\[0\]: no class named 'nodd' is defined; did you mean 'nod'\?)`",
                     section.replace("\n   ", " ").replace("\n", " "))
    assert said, "the README shows the refusal of a misspelt name"
    for cmd, expected in steps:
        argv = shlex.split(cmd)
        assert argv[0] == "motive"
        if argv[1:3] == ["db", "load"] and argv[3] == "nodding.toml":
            bad = tmp_path / "nodd.toml"
            bad.write_text(toml[0].replace('explains = ["nod"]', 'explains = ["nodd"]'), encoding="utf-8")
            rc, out = _run(["db", "load", str(bad)], capsys)
            assert rc != 0 and said.group(1) in out and "nothing loaded" in out
        rc, out = _run(argv[1:], capsys)
        assert rc == 0, (cmd, out)
        _expect(out, expected.strip())
    assert (tmp_path / "data" / "motive" / "events.pcfg").is_file()  # learned into the data folder, not the package
    # the class and its rules came from the database: its table is what the store gave back
    from motive.store import Library

    with Library(str(tmp_path / "data" / "motive" / "library.db")) as lib:
        cs = load_classes(lib)
        assert cs["nod_emphatically"].rules and cs["nod_emphatically"].explains == ("nod",)
        from motive.store import LibraryError

        with pytest.raises(LibraryError, match="nod_emphatically"):  # it explains nod: nod is kept
            lib.delete("nod", "class")


def test_a_sided_class_is_two_classes_read_by_the_detectors_expander(tmp_path):
    text = textwrap.dedent('''
        format = 1
        [class."greet_{side}_hand"]
        sided = true
        description = "A greeting with the {side} hand; the {other} one down."
        exemplars = ["wave_{side}_hand_hello"]
        refines = ["wave_{side}_hand"]
        symbol = "GREET_{SIDE}"
        rules = ["GREET_{SIDE} -> {S}_RAISED {S}_SWINGS"]
        suppresses = ["raise_{side}_hand"]
        suppresses_why = "a greeting's hand is raised before it waves"
    ''')
    doc = read_text(text, "greet.toml", check_refs=False)
    got = {c.name: c for c in doc.of_kind("class")}
    assert list(got) == ["greet_right_hand", "greet_left_hand"]
    left = got["greet_left_hand"]
    assert left.description == "A greeting with the left hand; the right one down."
    assert left.symbol == "GREET_LEFT" and left.rules == ("GREET_LEFT -> L_RAISED L_SWINGS",)
    assert left.refines == ("wave_left_hand",) and left.suppresses == ("raise_left_hand",)
    # the detectors' sided tables go through the same expander: right_NAME and left_NAME
    dets = load_detectors()
    assert "right_hand_up" in dets.detectors and "left_hand_up" in dets.detectors
    # and the classes hold: a right-hand wave is a right-hand greeting, with the rules the class brought
    path = tmp_path / "greet.toml"
    path.write_text(text, encoding="utf-8")
    rec = Recogniser(load_classes([LIBRARY_DIR, path]))
    assert rec.grammar.owners["GREET_RIGHT"] == "greet_right_hand"
    names = rec.classify(read_paths([LIBRARY_DIR]).get("movement", "wave_right_hand_hello").movement).names
    assert "greet_right_hand" in names and "greet_left_hand" not in names


@pytest.mark.parametrize("table, line, message", [
    ('[class."x_{side}"]\nsided = "yes"\n', 3, "sided: expected true"),
    ('[class.x]\nsided = true\n', 2, "says where the side goes, with {side}"),
    ('[class."x_{side}"]\nsided = true\nsymbl = "X"\n', 4, "unknown key 'symbl'"),
    ('[class.x]\nsymbol = "NOD"\nsuppresses = ["nod"]\n', 4, "suppresses: give the reason in suppresses_why"),
    ('[class.x]\nsymbol = "NOD"\nexplains = ["nod"]\nexplains_why = ""\n', 4, "give the reason in explains_why"),
    ('[class.x]\nsymbol = "NOD"\nsuppresses_why = "why"\n', 4, "suppresses_why: a reason for no suppresses"),
    ('[class.x]\nsymbol = "NOD"\n\nexplains_why = "why"\n', 5, "explains_why: a reason for no explains"),
    ('[class.x]\nrules = "NOD"\nrules_why = 1\n', 4, "unknown key 'rules_why'; a class has"),
    ('[class.x]\nrules = [1]\n', 3, "rules[0]: expected a string"),
    ('[class."x_{side}"]\ndescription = "d"\n', 2, "says sided = true"),
])
def test_a_bad_class_table_names_its_file_line_and_key(table, line, message):
    with pytest.raises(NotationError) as err:
        read_text("format = 1\n" + table, "mine.toml", check_refs=False)
    text = str(err.value)
    assert f"mine.toml:{line}:" in text and message in text, text
    if "{side}" in table:
        assert "class 'x_{side}'" in text  # under the name as written


def test_every_name_a_class_refers_to_is_checked_with_the_closest_suggested(tmp_path):
    shipped = load_classes(LIBRARY_DIR)

    def rec_with(**changes) -> None:
        cs = ClassSet(dict(shipped.classes), dict(shipped.exemplars), "mine")
        cs.classes["nod"] = replace(cs.classes["nod"], **changes)
        Recogniser(cs)

    with pytest.raises(ValueError, match=r"class 'nod': no class's rules define the symbol NODD; did you mean 'NOD'\?"):
        rec_with(symbol="NODD", rules=())
    with pytest.raises(ValueError, match=r"the rules of class 'nod': no detector .* emits 'head_dipp'; did you mean 'head_dip'\?"):
        rec_with(rules=("NOD -> 'head_dipp' 'head_dip'",))
    with pytest.raises(ValueError, match=r"classes 'nod' and 'bow' both give rules for BOW; a symbol's rules belong to one class"):
        rec_with(rules=("NOD -> 'head_dip' 'head_dip'", "BOW -> 'head_dip'"))
    with pytest.raises(ValueError, match=r"class 'nod': rules\[0\]"):
        rec_with(rules=("NOD -> -> 'head_dip'",))
    with pytest.raises(ValueError, match=r"class 'nod': suppresses: 'bwo' is no class; did you mean 'bow'\?"):
        rec_with(suppresses=("bwo",), suppresses_why="a reason")
    # and in a library file, with its line (the reader's reference check)
    bad = tmp_path / "mine.toml"
    bad.write_text('format = 1\n[class.x]\nsymbol = "NOD"\nexplains = ["nodd"]\nexplains_why = "why"\n', encoding="utf-8")
    with pytest.raises(NotationError) as err:
        load_classes([LIBRARY_DIR, bad])
    assert "mine.toml:4" in str(err.value) and "did you mean 'nod'?" in str(err.value)


def test_the_shipped_grammar_is_the_rules_of_the_shipped_classes():
    """Every symbol's rules are one shipped class's, every class symbol is defined, and the shipped rule
    probabilities are of exactly those rules (none stale, none missing)."""
    g = default_event_grammar()
    shipped = load_classes(LIBRARY_DIR)
    assert set(g.owners.values()) <= set(shipped.classes)
    assert {c.symbol for c in shipped if c.symbol} <= g.symbols
    for c in shipped:  # a class's own rules are those of its owned symbols, and a suppression has its reason
        assert {r.lhs for r in read_rules("\n".join(c.rules))} <= {s for s, o in g.owners.items() if o == c.name} if c.rules else True
        assert not c.suppresses or c.suppresses_why
        assert not c.explains or c.explains_why
    learned = {r.key() for r in read_rules(EVENTS_PCFG.read_text(encoding="utf-8"), probabilistic=True)}
    assert learned == {r.key() for r in g.rules}
    assert not (GRAMMAR_DIR / "events.cfg").exists()  # no second copy of the rules
    # a part of the shipped classes builds: the symbols its rules use come from the classes that give them
    part = [c for c in shipped if c.name in ("raise_hand", "wave_both_hands")]
    small = grammar_of(part)
    assert {"RAISE_HAND", "RAISE_RIGHT_HAND", "WAVE_BOTH_HANDS", "R_SWINGS"} <= small.symbols
    assert small.owners["RAISE_RIGHT_HAND"] == "raise_right_hand" and small.owners["R_SWINGS"] == "wave_right_hand"
    # classes of criteria alone parse nothing and need no rules
    assert grammar_of([ClassDef("still", criteria=[{"kind": "speed", "max_peak": 0.1}])]).rules == []


def test_old_detector_tables_are_refused_with_where_they_went(tmp_path):
    text = (GRAMMAR_DIR / "detectors.toml").read_text(encoding="utf-8")
    p = tmp_path / "detectors.toml"
    p.write_text(text + '\n[suppresses]\npunch = ["clap"]\n', encoding="utf-8")
    with pytest.raises(ValueError, match=r"\[suppresses\] is no longer read here: each class says what it suppresses"):
        load_detectors(p)
    p.write_text(text + '\n[explain]\npunch = ["clap"]\n', encoding="utf-8")
    with pytest.raises(ValueError, match="unknown table 'explain'"):
        load_detectors(p)


def test_a_class_table_round_trips_through_the_writer():
    c = MovementClass("nod_emphatically", "Nodding again and again.", exemplars=("nod_yes",), symbol="NODS",
                      rules=("NODS -> 'head_dip' 'head_dip' | 'head_dip' NODS", "X -> \"it's\""),
                      suppresses=("bow",), suppresses_why="the trunk stays: \"not\" a bow",
                      explains=("nod",), explains_why="its nods are one")
    back = read_text(dumps([c]), "w.toml", check_refs=False).get("class", "nod_emphatically")
    assert back == c and back.to_dict() == c.to_dict()
    assert MovementClass.from_dict(c.to_dict()) == c


def test_export_keeps_a_sided_table_while_both_copies_are_unchanged():
    """A library file's sided table stands for two entries: updating the file in place keeps it as written
    (comments and all, once) while both are unchanged, and writes the two out when one of them changed."""
    from motive.notation.writer import merge_text

    text = textwrap.dedent('''
        format = 1
        # one for each hand
        [class."greet_{side}_hand"]
        sided = true
        description = "A greeting with the {side} hand."
        symbol = "GREET_{SIDE}"

        [class.other]
        description = "Another."
    ''').lstrip()
    entries = read_text(text, "g.toml", check_refs=False).entries
    assert merge_text(text, entries) == text
    changed = [replace(e, description="Waving hello.") if e.name == "greet_left_hand" else e for e in entries]
    out = merge_text(text, changed)
    assert out is not None and out.count("# one for each hand") == 1 and "sided" not in out
    back = {e.name: e for e in read_text(out, "g.toml", check_refs=False).entries}
    assert back["greet_left_hand"].description == "Waving hello."
    assert back["greet_right_hand"].description == "A greeting with the right hand." and "other" in back
    gone = [e for e in entries if e.name != "greet_right_hand"]
    back = {e.name for e in read_text(merge_text(text, gone), "g.toml", check_refs=False).entries}
    assert back == {"greet_left_hand", "other"}


def test_a_misspelt_joint_or_event_is_refused_when_the_class_loads(tmp_path, monkeypatch, capsys):
    """A criterion's joint and a rule's event are names a class refers to too: refused with the closest when
    the class file is read (--classes) and when it is loaded into a library (db load), not when a movement
    is classified."""
    joint = tmp_path / "joint.toml"
    joint.write_text('format = 1\n[class.x]\nsymbol = "NOD"\n[[class.x.criteria]]\nkind = "direction"\n'
                     'joint = "right_sholder"\ndirection = "z"\ncone = 0.35\n', encoding="utf-8")
    event = tmp_path / "event.toml"
    event.write_text('format = 1\n[class.y]\nsymbol = "NODZ"\nrules = ["NODZ -> \'head_dipp\' \'head_dip\'"]\n',
                     encoding="utf-8")
    symbol = tmp_path / "symbol.toml"
    symbol.write_text('format = 1\n[class.z]\nsymbol = "NODZ"\n', encoding="utf-8")
    with pytest.raises(NotationError) as err:
        load_classes([LIBRARY_DIR, joint])
    assert "joint.toml:4: class 'x': criteria: no body has a joint 'right_sholder'; did you mean 'right_shoulder'?" \
        in str(err.value)
    monkeypatch.setenv("XDG_DATA_HOME", str(tmp_path / "data"))
    monkeypatch.setenv("HOME", str(tmp_path))
    monkeypatch.delenv("MOTIVE_DB", raising=False)
    # --classes: the grammar's problems are said at the line of the class's key, as the reader's are
    rc, out = _run(["classify", "nod_yes", "--classes", str(LIBRARY_DIR), "--classes", str(event)], capsys)
    assert rc != 0 and "event.toml:4: class 'y': rules: no detector of" in out and "emits 'head_dipp'; did you mean" \
        in out, out
    rc, out = _run(["classify", "nod_yes", "--classes", str(LIBRARY_DIR), "--classes", str(symbol)], capsys)
    assert rc != 0 and "symbol.toml:3: class 'z': no class's rules define the symbol NODZ; did you mean" in out, out
    assert _run(["db", "init"], capsys)[0] == 0 and _run(["db", "load", "--shipped"], capsys)[0] == 0
    rc, out = _run(["db", "load", str(joint)], capsys)
    assert rc != 0 and "no body has a joint 'right_sholder'; did you mean 'right_shoulder'?" in out
    rc, out = _run(["db", "load", str(event)], capsys)
    assert rc != 0 and "event.toml:2: class 'y': rules: no detector emits 'head_dipp'; did you mean 'head_dip'?" in out
    # a joint of a body the library holds is a joint: the same class naming it loads
    body = tmp_path / "body.toml"
    body.write_text(textwrap.dedent('''
        format = 1
        [body.tailed]
        root_position = [0, 1, 0]
        limbs = [
          {name = "torso", joints = ["hip", "spine", "neck"], offsets = [[0, 0.24, 0], [0, 0.28, 0]]},
          {name = "tail", joints = ["hip", "tail_base"], offsets = [[0, 0, -0.3]]},
        ]
    ''').lstrip(), encoding="utf-8")
    tail = tmp_path / "tail.toml"
    tail.write_text(joint.read_text(encoding="utf-8").replace("right_sholder", "tail_base"), encoding="utf-8")
    rc, out = _run(["db", "load", str(body), str(tail)], capsys)
    assert rc == 0, out
