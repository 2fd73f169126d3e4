"""Issue 22, part B: what a new user met on the command line (messages, learn, render --spans, plurals)."""

from __future__ import annotations

import hashlib
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from motive._text import count_of, plural
from motive.cli import main
from motive.resources import GRAMMAR_DIR

ROOT = Path(__file__).resolve().parent.parent


def _err(capsys) -> str:
    return capsys.readouterr().err


def _one_line(err: str) -> str:
    lines = [x for x in err.splitlines() if x.strip()]
    assert len(lines) == 1, err
    assert "Traceback" not in err
    return lines[0]


# -- 1. messages that name the real problem -------------------------------------------------------
def test_issue22_import_folder_says_it_is_a_folder_and_suggests_batch_import(tmp_path, capsys):
    folder = tmp_path / "clips"
    folder.mkdir()
    assert main(["import", str(folder)]) == 1
    line = _one_line(_err(capsys))
    assert f"{folder}: is a folder, not a capture file" in line
    assert f"motive batch import {folder}" in line
    assert "no such file" not in line


def test_issue22_import_missing_file_still_says_no_such_file(tmp_path, capsys):
    assert main(["import", str(tmp_path / "gone.bvh")]) == 1
    assert f"{tmp_path / 'gone.bvh'}: no such file" in _one_line(_err(capsys))


@pytest.mark.parametrize("argv", (["db", "init"], ["db", "load", "--shipped"], ["db", "info"], ["list"]))
def test_issue22_db_folder_says_it_is_a_folder(tmp_path, capsys, argv):
    """``--db DIR`` said "unable to open database file" (writing commands) or "is not a file" (reading ones)."""
    folder = tmp_path / "libs"
    folder.mkdir()
    assert main([*argv, "--db", str(folder)]) == 1
    line = _one_line(_err(capsys))
    assert f"{folder} is a folder, not a database file" in line
    assert f"--db {folder / 'library.db'}" in line
    assert "unable to open" not in line
    assert list(folder.iterdir()) == []  # nothing created in it


def test_issue22_db_folder_refused_by_the_store_itself(tmp_path):
    from motive.store import Library, NotInitialisedError

    with pytest.raises(NotInitialisedError, match="is a folder, not a database file"):
        Library(str(tmp_path), create=True)


@pytest.mark.parametrize("name", ("labels.csv", "take.bvh", "points.npy"))
def test_issue22_db_load_capture_says_library_files_are_toml(tmp_path, capsys, name):
    f = tmp_path / name
    f.write_text("a,b\n1,2\n")
    db = tmp_path / "lib.db"
    assert main(["db", "load", str(f), "--db", str(db)]) == 1
    line = _one_line(_err(capsys))
    assert f"{f}: is a capture, not a library file (library files are .toml)" in line
    assert f"motive import {f}" in line
    assert "TOML:" not in line and not db.exists()  # refused before the database is opened


def test_issue22_db_load_other_suffix_names_toml(tmp_path, capsys):
    f = tmp_path / "notes.md"
    f.write_text("# hello\n")
    assert main(["db", "load", str(f), "--db", str(tmp_path / "lib.db")]) == 1
    assert "library files are TOML, named *.toml" in _one_line(_err(capsys))


@pytest.mark.parametrize("task", ("classify", "import"))
def test_issue22_batch_on_a_folder_without_clips_is_an_error(tmp_path, capsys, task):
    folder = tmp_path / "empty"
    (folder / "sub").mkdir(parents=True)
    (folder / "sub" / "readme.txt").write_text("not a clip\n")
    out = tmp_path / "out.jsonl"
    assert main(["batch", task, str(folder), "--jsonl", str(out)]) == 1
    line = _one_line(_err(capsys))
    assert f"batch {task}: no clip found under {folder}" in line and "*.bvh" in line
    assert "0 file" not in capsys.readouterr().out
    assert not out.exists()


def test_issue22_batch_no_clip_with_a_missing_store_creates_nothing(tmp_path, capsys):
    (tmp_path / "empty").mkdir()
    db = tmp_path / "new.db"
    assert main(["batch", "import", str(tmp_path / "empty"), "--store", "--db", str(db)]) == 1
    assert "no clip found under" in _one_line(_err(capsys))
    assert not db.exists()


@pytest.mark.parametrize("out", ("out.txt", "out", "out.bvh.gz"))
def test_issue22_export_bvh_refuses_an_output_not_ending_bvh(tmp_path, capsys, out):
    target = tmp_path / out
    assert main(["export-bvh", "salute", "-o", str(target)]) == 1
    line = _one_line(_err(capsys))
    assert f"-o {target}" in line and "ending in .bvh" in line
    assert not target.exists()


def test_issue22_export_bvh_upper_case_suffix_accepted(tmp_path, capsys):
    target = tmp_path / "OUT.BVH"
    assert main(["export-bvh", "salute", "-o", str(target)]) == 0, _err(capsys)
    assert target.read_text().startswith("HIERARCHY")


# -- 2. learn writes to the user's data folder -----------------------------------------------------
def _sha(p: Path) -> str:
    return hashlib.sha256(p.read_bytes()).hexdigest()


@pytest.fixture
def data_home(tmp_path, monkeypatch):
    home = tmp_path / "xdg"
    monkeypatch.setenv("XDG_DATA_HOME", str(home))
    monkeypatch.delenv("MOTIVE_DB", raising=False)
    return home


def test_issue22_learn_dry_run_writes_nothing(data_home, capsys):
    shipped = _sha(GRAMMAR_DIR / "events.pcfg")
    assert main(["learn", "--dry-run"]) == 0, _err(capsys)
    assert "nothing written" in capsys.readouterr().out
    assert not data_home.exists()
    assert _sha(GRAMMAR_DIR / "events.pcfg") == shipped


def test_issue22_learn_writes_to_the_user_data_folder_not_the_package(data_home, capsys):
    from motive.recognition.recogniser import EventGrammar
    from motive.resources import learned_pcfg

    shipped_file = GRAMMAR_DIR / "events.pcfg"
    shipped, mtime = _sha(shipped_file), shipped_file.stat().st_mtime_ns
    assert main(["learn"]) == 0, _err(capsys)
    learned = data_home / "motive" / "events.pcfg"
    assert learned_pcfg() == learned and learned.is_file()
    assert f"wrote {learned}" in capsys.readouterr().out
    assert _sha(shipped_file) == shipped and shipped_file.stat().st_mtime_ns == mtime
    assert "exemplar(s)" not in learned.read_text() and " exemplars with add-one" in learned.read_text()
    # the recogniser's default grammar reads the learned file: change one rule's probability there
    text = learned.read_text().splitlines()
    text = [ln.split("[")[0] + ("[0.9]" if "RAISE_RIGHT_HAND" in ln.split("->")[1] else "[0.1]")
            if ln.startswith("RAISE_HAND ->") else ln for ln in text]
    learned.write_text("\n".join(text) + "\n")
    probs = {str(p.rhs()[0]): p.prob() for p in EventGrammar.load().pcfg.productions() if str(p.lhs()) == "RAISE_HAND"}
    assert probs["RAISE_RIGHT_HAND"] == pytest.approx(0.9)


def test_issue22_without_a_learned_file_the_shipped_probabilities_are_used(data_home):
    from motive.recognition.recogniser import EventGrammar

    ours = {(str(p.lhs()), p.rhs()): p.prob() for p in EventGrammar.load().pcfg.productions()}
    shipped = {(str(p.lhs()), p.rhs()): p.prob()
               for p in EventGrammar.load(pcfg=GRAMMAR_DIR / "events.pcfg").pcfg.productions()}
    assert ours == shipped


def test_issue22_classify_reads_the_learned_file_from_the_user_data_folder(tmp_path):
    """A subprocess, as a user runs it: a learned file that cannot be read is named by classify (so it is read)."""
    learned = tmp_path / "xdg" / "motive" / "events.pcfg"
    learned.parent.mkdir(parents=True)
    learned.write_text("RAISE_HAND -> RAISE_RIGHT_HAND [not a number\n")
    env = {**os.environ, "XDG_DATA_HOME": str(tmp_path / "xdg"), "PYTHONPATH": str(ROOT)}
    env.pop("MOTIVE_DB", None)
    r = subprocess.run([sys.executable, "-m", "motive.cli", "classify", "salute"], env=env, capture_output=True,
                       text=True, timeout=300)
    assert r.returncode == 1, r.stdout
    line = _one_line(r.stderr)
    assert str(learned) in line and "motive learn" in line
    learned.unlink()  # without it, the shipped probabilities: classify works
    r = subprocess.run([sys.executable, "-m", "motive.cli", "classify", "salute", "--json"], env=env,
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    json.loads(r.stdout)


# -- 3. render --spans no longer swallows the movement --------------------------------------------
def test_issue22_render_spans_first_takes_the_movement(tmp_path, capsys):
    pytest.importorskip("open3d")
    out = tmp_path / "x.png"
    assert main(["render", "--spans", "flagging_wave", "-o", str(out), "--size", "64x48", "--json"]) == 0, _err(capsys)
    info = json.loads(capsys.readouterr().out)
    assert info["movement"] == "flagging_wave" and info["spans"] and out.is_file()


def test_issue22_span_classes_option_names_the_classes(tmp_path, capsys):
    pytest.importorskip("open3d")
    out = tmp_path / "x.png"
    assert main(["render", "flagging_wave", "--span-classes", "wave_both_hands", "-o", str(out), "--size", "64x48",
                 "--json"]) == 0, _err(capsys)
    info = json.loads(capsys.readouterr().out)
    assert {s["class"] for s in info["spans"]} == {"wave_both_hands"}


def test_issue22_spans_words_settled_before_anything_runs():
    import argparse

    from motive.cli import CommandError
    from motive.commands._spans import settle_spans

    a = argparse.Namespace(command="render", movement=None, spans=["flagging_wave", "wave_both_hands"], span_classes=None)
    settle_spans(a)
    assert a.movement == "flagging_wave" and a.spans == ["wave_both_hands"]
    a = argparse.Namespace(command="render", movement="salute", spans=["raise_hand"], span_classes="a, b,")
    settle_spans(a)
    assert a.movement == "salute" and a.spans == ["raise_hand", "a", "b"]
    with pytest.raises(CommandError, match="give the movement to show"):
        settle_spans(argparse.Namespace(command="render", movement=None, spans=[], span_classes=None))
    with pytest.raises(CommandError, match="--span-classes needs class names"):
        settle_spans(argparse.Namespace(command="view", movement="salute", spans=None, span_classes=" , "))


# -- 4. plurals -------------------------------------------------------------------------------------
def test_issue22_plural_helper():
    assert [count_of(n, "body") for n in (0, 1, 2)] == ["0 bodies", "1 body", "2 bodies"]
    assert [plural(w, 0) for w in ("pose", "movement", "class", "file", "entry", "day")] == \
        ["poses", "movements", "classes", "files", "entries", "days"]
    assert plural("class", 1) == "class"


def test_issue22_db_init_and_info_say_plurals(tmp_path, capsys):
    db = str(tmp_path / "lib.db")
    assert main(["db", "init", "--db", db]) == 0
    out = capsys.readouterr().out
    assert "0 bodies, 0 poses, 0 movements, 0 classes" in out
    assert main(["db", "info", "--db", db]) == 0
    out = capsys.readouterr().out
    for word in ("bodies: 0", "poses: 0", "movements: 0", "classes: 0"):
        assert word in out
    assert main(["db", "load", str(ROOT / "library" / "body.toml"), "--db", db]) == 0, _err(capsys)
    out = capsys.readouterr().out
    assert ": 1 file: " in out and "file(s)" not in out


def test_finding_quat_of_a_range_says_how_to_write_an_open_rotation():
    """Issue 22: the README says any attribute may be a Range, but quat(Range(1, 2), ...) raised a bare ValueError."""
    from motive import FREE, axis, interp, quat, simple
    from motive.movement import Choice, Range, is_open

    for angle, ax, what in ((Range(1, 2), axis(-1, 0, 0), "the angle"), (Choice([1.0, 2.0]), axis(1, 0, 0), "the angle"),
                            (1.0, FREE, "the axis")):
        with pytest.raises(ValueError) as err:
            quat(angle, ax)
        text = str(err.value)
        assert text.startswith(f"quat: {what}: ") and "open value" in text and "simple((Range(" in text
    with pytest.raises(ValueError, match="open value"):
        axis(Range(0, 1), 0, 0)
    # the form the message gives is accepted and stays open
    assert is_open(simple((Range(1, 2), axis(-1, 0, 0)), interp([1, 0, -1]), FREE))


def test_finding_plurals_in_counts_of_results(capsys):
    """Issue 22's plurals: the result lines count with the plural helper, not 'N thing(s)'."""
    assert main(["list", "--kind", "movement"]) == 0
    out = capsys.readouterr().out
    assert "(s)" not in out and " joints, " in out and " steps" in out
    from motive.resources import LIBRARY_DIR  # noqa: PLC0415

    assert main(["find", "salute", str(LIBRARY_DIR / "reference.toml")]) == 0  # a file of movements: a count each
    out = capsys.readouterr().out
    assert "(s)" not in out and "salute: 1 occurrence\n" in out, out
