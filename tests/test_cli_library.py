"""The library commands of `motive`: exit codes, one-line errors, --json, --help."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from motive.cli import main
from motive.store import SCHEMA_VERSION

LIBRARY = Path(__file__).resolve().parents[1] / "library"


@pytest.fixture
def db(tmp_path, monkeypatch):
    p = tmp_path / "lib.db"
    monkeypatch.setenv("MOTIVE_DB", str(p))
    return p


def run(capsys, *argv):
    rc = main(list(argv))
    out, err = capsys.readouterr()
    return rc, out, err


def test_init_load_list_show_query_export(db, capsys, tmp_path):
    assert run(capsys, "db", "init")[0] == 0 and db.exists()
    rc, out, _ = run(capsys, "db", "load", str(LIBRARY), "--json")
    assert rc == 0 and json.loads(out)["added"] >= 40
    rc, out, _ = run(capsys, "db", "load", str(LIBRARY), "--json")
    assert json.loads(out)["added"] == 0 and json.loads(out)["replaced"] == 0
    rc, out, _ = run(capsys, "list", "--kind", "class", "--json")
    assert rc == 0 and {"salute", "point", "wave_both_hands"} <= {r["name"] for r in json.loads(out)}
    rc, out, _ = run(capsys, "show", "salute")
    assert rc == 0 and "[movement.salute]" in out and "[class.salute]" in out
    rc, out, _ = run(capsys, "show", "salute", "--kind", "class", "--json")
    assert [e["kind"] for e in json.loads(out)] == ["class"]
    rc, out, _ = run(capsys, "query", "--admits", "raise_both_hands_high", "--json")
    data = json.loads(out)
    assert data["admitted_by"] == ["raise_both_hands_forward", "raise_both_hands_high", "raise_both_hands_up"] and data["classes"] == ["raise_both_hands", "raise_hand"]
    rc, out, _ = run(capsys, "query", "--joint", "neck", "--closed")
    assert rc == 0 and "nod_yes" in out and "nod " not in out
    rc, out, _ = run(capsys, "query", "--classes", "wave_both_hands")
    assert "exemplar flagging_wave" in out
    probe = tmp_path / "probe.toml"
    probe.write_text('[movement.mine]\nleft_shoulder = [{angle = "130deg", axis = "z", interp = "linear", duration = 2}]\n')
    rc, out, _ = run(capsys, "query", "--admits", str(probe), "--json")
    assert json.loads(out)["classes"] == ["raise_left_hand"]
    rc, out, _ = run(capsys, "export", str(tmp_path / "out"))
    assert rc == 0 and (tmp_path / "out" / "wave.toml").exists()
    rc, out, _ = run(capsys, "db", "info", "--json")
    assert json.loads(out)["schema_version"] == SCHEMA_VERSION


def test_errors_are_one_line(db, capsys, tmp_path):
    rc, out, err = run(capsys, "list", "--db", str(db))  # a library that is named must exist
    assert rc != 0 and err.count("\n") == 1 and "motive db init" in err
    run(capsys, "db", "load", str(LIBRARY))
    rc, out, err = run(capsys, "show", "nothing_here")
    assert rc != 0 and err.startswith("motive: no entry named 'nothing_here'") and err.count("\n") == 1
    rc, out, err = run(capsys, "query", "--admits", "salute_any")
    assert rc != 0 and "closed" in err and err.count("\n") == 1
    rc, out, err = run(capsys, "db", "load", str(tmp_path / "missing"))
    assert rc != 0 and "no such file" in err


def test_list_and_show_read_the_shipped_library_before_there_is_a_database(capsys):
    """As classify, render and sample do: without --db (nor $MOTIVE_DB) and before db init, the shipped files, said in one line."""
    from motive.commands._dbopts import SHIPPED_NOTE
    from motive.notation import read_paths
    from motive.resources import LIBRARY_DIR

    shipped = read_paths([LIBRARY_DIR])
    rc, out, err = run(capsys, "list", "--kind", "class", "--json")
    assert rc == 0 and err == f"motive: note: {SHIPPED_NOTE}\n"
    assert [r["name"] for r in json.loads(out)] == sorted(c.name for c in shipped.classes)
    rc, out, err = run(capsys, "show", "wave_right_hand_hello")
    assert rc == 0 and "[movement.wave_right_hand_hello]" in out and "# exemplar of class(es): wave_right_hand" in out
    assert err.count("\n") == 1
    rc, out, err = run(capsys, "show", "nothing_here")
    assert rc == 1 and err.splitlines()[-1].startswith("motive: no entry named 'nothing_here'")
    assert not (Path(os.environ["XDG_DATA_HOME"]) / "motive" / "library.db").exists()  # nothing was created


def test_bad_file_lists_every_problem(db, capsys, tmp_path):
    bad = tmp_path / "arm.toml"
    bad.write_text('[movement.salute]\nright_elbow = [{angle = 1.8, duration = -6}]\nright_shoulder = [{angle = "9dog"}]\n')
    rc, out, err = run(capsys, "db", "load", str(bad))
    assert rc != 0
    assert f"{bad}:2: movement 'salute': right_elbow[0].duration: must be > 0, got -6" in err
    assert f"{bad}:3: movement 'salute': right_shoulder[0].angle" in err
    assert "Traceback" not in err


def test_help_on_each():
    for argv in (["db", "init"], ["db", "load"], ["list"], ["show"], ["query"], ["export"]):
        p = subprocess.run([sys.executable, "-m", "motive.cli", *argv, "--help"], capture_output=True, text=True)
        assert p.returncode == 0 and "--db" in p.stdout and "--json" in p.stdout, argv


def test_debug_shows_traceback(db):
    p = subprocess.run([sys.executable, "-m", "motive.cli", "list", "--debug", "--db", str(db)], capture_output=True, text=True)
    assert p.returncode != 0 and "Traceback" in p.stderr
