"""Issue 13, finding 5: a class with broken criteria is refused when loaded, naming class, file and line."""

from __future__ import annotations

import json
import shutil
import sqlite3
from pathlib import Path

import pytest

from motive.recognition.classes import load_classes
from motive.cli import main
from motive.notation import NotationError
from motive.store import Library

LIBRARY = Path(__file__).resolve().parents[1] / "library"
BROKEN = '\n[class.broken_one]\ndescription = "bad"\ncriteria = [{kind = "nope"}]\n'


@pytest.fixture
def folder(tmp_path) -> Path:
    out = tmp_path / "lib"
    shutil.copytree(LIBRARY, out)
    with (out / "classes.toml").open("a") as f:
        f.write(BROKEN)
    return out


def test_broken_class_named_with_file_and_line_from_files(folder):
    line = (folder / "classes.toml").read_text().splitlines().index('criteria = [{kind = "nope"}]') + 1
    with pytest.raises(NotationError) as ei:
        load_classes(folder)
    assert str(ei.value).startswith(f"{folder / 'classes.toml'}:{line}: class 'broken_one': criteria: unknown criterion kind 'nope'")


def test_broken_class_named_from_the_store(folder, tmp_path, capsys):
    db = tmp_path / "lib.db"
    with Library(f"sqlite:///{db}", create=True) as lib:
        lib.load([LIBRARY])  # a load refuses the broken class now (issue 23, finding 6): an older motive's database holds it
    con = sqlite3.connect(db)
    data = json.loads(con.execute("SELECT data FROM classes ORDER BY name LIMIT 1").fetchone()[0])
    data.update(name="broken_one", description="bad", criteria=[{"kind": "nope"}], refines=[], symbol=None, adverb=None, exemplars=[])
    con.execute("INSERT INTO classes (id, name, description, source, data) VALUES (100000, 'broken_one', 'bad', 'classes.toml', ?)",
                (json.dumps(data),))
    con.commit()
    con.close()
    with Library(f"sqlite:///{db}") as lib:
        with pytest.raises(NotationError, match=r"\(loaded from classes.toml\): class 'broken_one': criteria: unknown criterion kind 'nope'"):
            load_classes(lib)
    assert main(["classify", "salute", "--db", str(db)]) == 1
    err = capsys.readouterr().err
    assert "class 'broken_one': criteria: unknown criterion kind 'nope'" in err and err.count("\n") == 1
