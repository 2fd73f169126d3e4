"""Issue 13, finding 1: `motive export DIR` writes only below DIR, whatever the database holds."""

from __future__ import annotations

import sqlite3
from pathlib import Path

import pytest

from motive.cli import main
from motive.notation import read_text
from motive.notation.sources import target_below, unsafe_source
from motive.store import Library, LibraryError

ENTRY = read_text('[movement.nod]\nneck = [{angle = "20deg", axis = "-x", interp = "linear", duration = 0.5}]\n').movements[0]


@pytest.fixture
def lib_db(tmp_path) -> Path:
    db = tmp_path / "lib.db"
    with Library(f"sqlite:///{db}", create=True) as lib:
        lib.add(ENTRY, source="arm.toml")
    return db


def _poison(db: Path, source: str) -> None:
    con = sqlite3.connect(db)
    with con:
        con.execute("UPDATE movements SET source = ?", (source,))
    con.close()


def _files(folder: Path) -> set[str]:
    return {str(p.relative_to(folder)) for p in folder.rglob("*")} if folder.exists() else set()


@pytest.mark.parametrize("source", ["../../ESCAPED.toml", "../x.toml", "sub/../../x.toml", "/tmp/motive-escaped.toml", "a\\..\\..\\x.toml", "c:x.toml"])
def test_export_writes_outside_dir(tmp_path, lib_db, capsys, source):
    """A stored source of `..`, an absolute path or a drive is refused; nothing is written anywhere."""
    _poison(lib_db, source)
    work = tmp_path / "a" / "b"
    work.mkdir(parents=True)
    before = _files(tmp_path)
    rc = main(["export", str(work / "out"), "--db", str(lib_db)])
    err = capsys.readouterr().err
    assert rc == 1 and "export refused, nothing was written" in err and "movement 'nod'" in err and err.count("\n") == 1
    assert _files(tmp_path) == before
    assert not Path("/tmp/motive-escaped.toml").exists()


def test_export_writes_outside_dir_through_symlink(tmp_path, lib_db, capsys):
    """A symlink inside DIR that points outside does not let export write there."""
    out, outside = tmp_path / "out", tmp_path / "outside"
    out.mkdir()
    outside.mkdir()
    (out / "sub").symlink_to(outside, target_is_directory=True)
    _poison(lib_db, "sub/x.toml")
    rc = main(["export", str(out), "--db", str(lib_db)])
    assert rc == 1 and "outside" in capsys.readouterr().err
    assert list(outside.iterdir()) == []


def test_export_does_not_replace_symlinked_file(tmp_path, lib_db, capsys):
    out = tmp_path / "out"
    out.mkdir()
    victim = tmp_path / "victim.txt"
    victim.write_text("keep me")
    (out / "arm.toml").symlink_to(victim)
    assert main(["export", str(out), "--db", str(lib_db)]) == 1
    assert "symbolic link" in capsys.readouterr().err and victim.read_text() == "keep me"


def test_export_writes_safe_sources_below_dir(tmp_path, lib_db):
    _poison(lib_db, "gestures/arm.toml")
    with Library(f"sqlite:///{lib_db}") as lib:
        paths = lib.export(tmp_path / "out")
    assert paths == [tmp_path / "out" / "gestures" / "arm.toml"] and paths[0].read_text().count("[movement.nod]") == 1


@pytest.mark.parametrize("source", ["../x.toml", "/etc/x.toml", "a//b.toml", "./a.toml", "a/./b.toml", "x\x00.toml", "a\\b.toml", "x" * 2000])
def test_library_add_refuses_unsafe_source(tmp_path, source):
    """`Library.add(..., source=...)` refuses a source export could not write below its folder; nothing changes."""
    db = tmp_path / "lib.db"
    with Library(f"sqlite:///{db}", create=True) as lib:
        with pytest.raises(LibraryError, match="nothing was changed"):
            lib.add(ENTRY, source=source)
        assert lib.entries() == []
    assert unsafe_source(source)


def test_safe_sources_accepted(tmp_path):
    for s in ("arm.toml", "gestures/wave.toml", "a b/c-d.toml", "\u00fcn\u00ef.toml"):
        assert unsafe_source(s) is None
        assert target_below(tmp_path, s) == tmp_path / s
