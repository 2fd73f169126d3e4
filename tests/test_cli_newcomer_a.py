"""Issue 22, part A: a new user's command-line findings about names and global options."""

from __future__ import annotations

import pytest

from motive.cli import main


def run(capsys, *argv: str) -> tuple[int, str, str]:
    rc = main(list(argv))
    out, err = capsys.readouterr()
    return rc, out, err


def one_error_line(err: str) -> str:
    lines = [ln for ln in err.splitlines() if not ln.startswith(("usage:", " "))]
    assert len(lines) == 1, err
    return lines[0]


@pytest.fixture()
def library(tmp_path, capsys):
    db = tmp_path / "lib.db"
    assert main(["db", "load", "--shipped", "--db", str(db)]) == 0
    capsys.readouterr()
    return db


# 1. --db before the command's name


def test_issue22_global_db_before_command_list(capsys, library):
    rc, out, err = run(capsys, "--db", str(library), "list")
    assert rc == 0, err
    assert "salute" in out and "no library database yet" not in err
    assert run(capsys, "list", "--db", str(library)) == (rc, out, err)


def test_issue22_global_db_before_command_missing_is_error_like_after(capsys, tmp_path):
    missing = str(tmp_path / "missing.db")
    for argv in (["--db", missing, "list"], ["list", "--db", missing], ["--db", missing, "classify", "salute"],
                 ["--json", "--db", missing, "db", "info"], ["--db", missing, "query", "wave"]):
        rc, _, err = run(capsys, *argv)
        assert rc == 1, (argv, err)
        line = one_error_line(err)
        assert "no motive library at" in line and missing in line, (argv, line)
        assert "invalid choice" not in err


def test_issue22_global_db_after_wins_over_before(capsys, tmp_path, library):
    rc, out, err = run(capsys, "--db", str(tmp_path / "missing.db"), "list", "--db", str(library))
    assert rc == 0 and "salute" in out, err


def test_issue22_global_db_for_command_without_db_is_usage_error(capsys, tmp_path):
    with pytest.raises(SystemExit) as e:
        main(["--db", str(tmp_path / "x.db"), "repl"])
    assert e.value.code == 2
    assert "reads no library database" in one_error_line(capsys.readouterr().err)


# 2. $MOTIVE_DB naming a missing database


def test_issue22_motive_db_missing_is_error_naming_file_and_origin(capsys, tmp_path, monkeypatch):
    missing = str(tmp_path / "missing.db")
    monkeypatch.setenv("MOTIVE_DB", missing)
    for argv in (["list"], ["show", "salute"], ["classify", "salute"], ["find", "salute", "salute"],
                 ["sample", "raise_right_hand_high"], ["query", "wave"]):
        rc, out, err = run(capsys, *argv)
        assert rc == 1, (argv, err)
        line = one_error_line(err)
        assert "$MOTIVE_DB" in line and missing in line and "no motive library at" in line, (argv, line)
        assert "shipped library" not in line.split(";")[0]


def test_issue22_motive_db_existing_is_used(capsys, monkeypatch, library):
    monkeypatch.setenv("MOTIVE_DB", str(library))
    rc, out, err = run(capsys, "list")
    assert rc == 0 and "salute" in out and "no library database yet" not in err


def test_issue22_no_motive_db_still_falls_back_to_shipped(capsys):
    rc, out, err = run(capsys, "list")
    assert rc == 0 and "salute" in out and "no library database yet" in err


def test_issue22_db_option_wins_over_motive_db(capsys, tmp_path, monkeypatch, library):
    monkeypatch.setenv("MOTIVE_DB", str(tmp_path / "missing.db"))
    rc, out, err = run(capsys, "list", "--db", str(library))
    assert rc == 0 and "salute" in out, err
