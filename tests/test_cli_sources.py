"""Where the recognising commands take classes and movements from (``commands/_source.py``), and their inputs.

classify, find and ``--matches`` choose classes one way (``--classes``, else
the ``--db`` library's, else the shipped ones); a library that is named or
exists but cannot be read is an error, never a silent fallback; a .toml
entry's pose and body count; captured motion refuses the options of defined
movements.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import pytest

from motive.cli import main

LIBRARY = Path(__file__).resolve().parents[1] / "library"


@pytest.fixture
def no_db(tmp_path, monkeypatch):
    """No library database: the shipped files."""
    monkeypatch.delenv("MOTIVE_DB", raising=False)


@pytest.fixture
def without_salute(tmp_path, no_db):
    """A library database of the shipped files without the class ``salute``."""
    from motive.store import Library

    db = tmp_path / "lib.db"
    with Library(str(db), create=True) as lib:
        lib.load([LIBRARY])
        assert lib.delete("salute", "class", force=True)
    return str(db)


def run(capsys, *argv):
    rc = main(list(argv))
    out, err = capsys.readouterr()
    return rc, out, err


def run_json(capsys, *argv):
    rc, out, err = run(capsys, *argv, "--json")
    assert rc == 0, err
    return json.loads(out)


def test_classify_find_and_matches_take_the_classes_of_the_db(without_salute, capsys):
    db = without_salute
    shipped = {m["class"] for m in run_json(capsys, "classify", "salute")["matches"]}
    assert "salute" in shipped
    assert "salute" not in {m["class"] for m in run_json(capsys, "classify", "salute", "--db", db)["matches"]}
    rc, _, err = run(capsys, "find", "salute", "salute", "--db", db)
    assert rc == 1 and "no class 'salute'" in err
    assert run_json(capsys, "find", "salute", "salute")  # the shipped classes have it
    # --classes beats the database
    assert "salute" in {m["class"] for m in run_json(capsys, "classify", "salute", "--db", db, "--classes", str(LIBRARY))["matches"]}

    from motive.commands._matches import matches_for
    from motive.commands._resolve import resolve_movement

    def labels(**kw):
        args = argparse.Namespace(initial=None, **kw)
        return matches_for(resolve_movement("salute", args), "salute", args)[1]

    assert labels(db=None) == ["salute: exemplar of salute"]
    with_db = labels(db=db)
    assert with_db[0] == "salute" and len(with_db) > 1  # the db's classes: salute is no class there
    assert not any(lab.startswith("salute:") for lab in with_db[1:])


def test_a_library_that_is_named_or_broken_is_an_error_not_a_fallback(tmp_path, capsys, monkeypatch, no_db):
    missing = str(tmp_path / "missing.db")
    for argv in (["render", "salute", "--matches", "-o", str(tmp_path / "m.png"), "--db", missing],
                 ["classify", "salute", "--db", missing],
                 ["find", "salute", "salute", "--db", missing]):
        rc, _, err = run(capsys, *argv)
        assert rc == 1 and err.count("\n") == 1 and "no motive library at" in err, (argv, err)
    assert not (tmp_path / "m.png").exists()
    garbage = tmp_path / "garbage.db"
    garbage.write_text("not a database\n")
    monkeypatch.setenv("MOTIVE_DB", str(garbage))  # the default library exists but cannot be read
    for argv in (["classify", "raise_right_hand_high"], ["find", "salute", "salute"],
                 ["render", "raise_right_hand_high", "-o", str(tmp_path / "r.png")]):
        rc, _, err = run(capsys, *argv)
        assert rc == 1 and err.count("\n") == 1 and "file is not a database" in err, (argv, err)


PROBE = '''
[movement.probe]
description = "the right arm lifted 80 degrees forward from where it starts"
pose = "arms_forward"
right_shoulder = [{angle = "80deg", axis = "-x", interp = "ease_in_out", duration = 1.5}]

[movement.stiff]
description = "the right hand straight up, on a body whose shoulder stops at 90 degrees"
body = "stiff_right_shoulder"
right_shoulder = [{angle = "170deg", axis = "-x", interp = "ease_in_out", duration = 1.5}]

[pose.arms_forward]
description = "the file's own pose beats the library's of that name"
right_shoulder = {angle = "90deg", axis = "-x"}
'''


def test_classify_toml_honours_each_entrys_pose_and_body(tmp_path, capsys, no_db):
    import motive
    from motive.notation import read_paths

    f = tmp_path / "probe.toml"
    f.write_text(PROBE)
    doc = read_paths([f], check_refs=False)
    probe, pose = doc.get("movement", "probe").movement, doc.get("pose", "arms_forward").pose
    got = {o["input"]: o for o in run_json(capsys, "classify", str(f))}
    expect = [m.name for m in motive.classify(probe, initial=pose).matches]
    assert [m["class"] for m in got["probe"]["matches"]] == expect
    from_rest = [m["class"] for m in run_json(capsys, "classify", str(f), "--initial", "rest")[0]["matches"]]
    assert from_rest == [m.name for m in motive.classify(probe).matches] != expect  # the pose matters, and counts
    stiff = {o["input"]: o for o in run_json(capsys, "classify", str(f), "--feasible")}["stiff"]
    assert stiff["feasible"] is False and stiff["body"] == "stiff_right_shoulder"  # from the library
    assert stiff["violations"][0]["joint"] == "right_shoulder"
    f.write_text(PROBE.replace('pose = "arms_forward"', 'pose = "no_such_pose"'))
    rc, _, err = run(capsys, "classify", str(f))
    assert rc == 1 and "movement 'probe' names pose 'no_such_pose', which is not defined" in err and err.count("\n") == 1


@pytest.fixture(scope="module")
def capture(tmp_path_factory):
    from motive import examples
    from motive.mocap.export import export_bvh

    return export_bvh(examples.salute(), tmp_path_factory.mktemp("bvh") / "salute.bvh")


@pytest.mark.parametrize("option", [["--initial", "t_pose"], ["--body", "default"], ["--feasible"]])
def test_classify_refuses_defined_movement_options_for_a_capture(capture, option, capsys, no_db):
    rc, out, err = run(capsys, "classify", str(capture), *option)
    assert rc == 1 and out == "" and err.count("\n") == 1
    assert f"{capture}: captured motion is classified from its own frames; {option[0]} is for defined movements" in err
    assert run(capsys, "classify", str(capture))[0] == 0  # without them it is classified


def test_find_takes_a_toml_file_as_classify_does(capsys, no_db):
    ref = LIBRARY / "reference.toml"
    got = run_json(capsys, "find", "salute", str(ref))
    by_input = {o["input"]: o["spans"] for o in got}
    assert "salute_any" not in by_input  # open: skipped, with a warning
    assert by_input["salute"] == run_json(capsys, "find", "salute", "salute")  # the same movement by name
    assert by_input["salute"] and all(s["class"] == "salute" for s in by_input["salute"])
    rc, out, err = run(capsys, "find", "salute", str(ref), "--jsonl")
    lines = [json.loads(x) for x in out.splitlines()]
    assert rc == 0 and lines and all(x["input"] == "salute" for x in lines)
    assert "skipped 1 open movement (an open movement stands for many)" in err and "salute_any" in err
    rc, _, err = run(capsys, "find", "salute", str(LIBRARY / "poses.toml"))
    assert rc == 1 and "defines no closed super movement" in err
