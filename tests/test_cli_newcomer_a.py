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


def test_issue22_global_db_for_a_group_names_the_missing_action(capsys, tmp_path):
    # every command that runs takes --db now (repl too: its library follows the rule); a group of commands
    # (db, batch) runs nothing, and what is missing is the action, whose own --db would be taken
    for group in ("batch", "db"):
        rc = main(["--db", str(tmp_path / "x.db"), group])
        assert rc == 2
        err = capsys.readouterr().err
        assert f"motive {group}: name a" in err and "reads no library database" not in err, err
        assert not (tmp_path / "x.db").exists()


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


# 3. a did-you-mean for every name


def test_issue22_classify_misspelt_movement_suggests(capsys):
    rc, _, err = run(capsys, "classify", "salut")
    line = one_error_line(err)
    assert rc == 1 and "no movement named 'salut'; did you mean 'salute'?" in line


def test_issue22_find_misspelt_class_suggests_without_listing_all(capsys):
    rc, _, err = run(capsys, "find", "wave_both_hand", "salute")
    line = one_error_line(err)
    assert rc == 1 and "no class 'wave_both_hand'; did you mean 'wave_both_hands'?" in line
    assert "wave_left_hand" not in line and "motive list --kind class" in line


def test_issue22_find_misspelt_movement_suggests(capsys):
    rc, _, err = run(capsys, "find", "salute", "salut")
    assert rc == 1 and "did you mean 'salute'?" in one_error_line(err)


def test_issue22_sample_misspelt_joint_suggests_without_listing_all(capsys):
    rc, _, err = run(capsys, "sample", "salute", "--joint", "right_wirst")
    line = one_error_line(err)
    assert rc == 1 and "no joint 'right_wirst'; did you mean 'right_wrist'?" in line and "left_toe" not in line


def test_issue22_sample_unknown_joint_with_nothing_close_lists_joints(capsys):
    rc, _, err = run(capsys, "sample", "salute", "--joint", "qqqq")
    line = one_error_line(err)
    assert rc == 1 and "no joint 'qqqq'" in line and "did you mean" not in line and "left_toe" in line


def test_issue22_query_misspelt_joint_is_error_not_empty_answer(capsys, library):
    rc, out, err = run(capsys, "query", "--joint", "right_wirst", "--db", str(library))
    assert rc == 1 and "no movement matches" not in out
    line = one_error_line(err)
    assert "--joint" in line and "'right_wirst'" in line and "did you mean 'right_wrist'?" in line


def test_issue22_query_known_joint_still_answers(capsys, library):
    rc, out, err = run(capsys, "query", "--joint", "right_wrist", "--db", str(library))
    assert rc == 0 and out.strip() and err == ""


def test_issue22_misspelt_pose_suggests(capsys):
    rc, _, err = run(capsys, "classify", "salute", "--initial", "rst")
    assert rc == 1 and "did you mean 'rest'?" in one_error_line(err)


def test_issue22_did_you_mean_helper():
    from motive.cli import did_you_mean

    assert did_you_mean("right_wirst", ["right_wrist", "left_wrist"]) == "; did you mean 'right_wrist'?"
    assert did_you_mean("zzzz", ["right_wrist"]) == ""
    assert did_you_mean("x", []) == ""


# 4. a path-like argument is a file, not a movement name


@pytest.mark.parametrize("command", [["classify"], ["find", "salute"]])
def test_issue22_existing_non_library_file_is_said_so(capsys, tmp_path, command):
    notes = tmp_path / "notes.md"
    notes.write_text("hello\n")
    rc, _, err = run(capsys, *command, str(notes))
    line = one_error_line(err)
    assert rc == 1 and f"{notes}: not a library (.toml) or capture file (.bvh, .csv, .txt, .npy, .npz)" in line
    assert "no movement named" not in line


@pytest.mark.parametrize("name", ["missing.md", "some/dir/missing"])
def test_issue22_missing_file_like_name_is_no_such_file(capsys, tmp_path, monkeypatch, name):
    monkeypatch.chdir(tmp_path)
    rc, _, err = run(capsys, "classify", name)
    line = one_error_line(err)
    assert rc == 1 and f"{name}: no such file" in line and "no movement named" not in line


def test_issue22_folder_is_not_a_movement(capsys, tmp_path):
    rc, _, err = run(capsys, "classify", str(tmp_path))
    line = one_error_line(err)
    assert rc == 1 and f"{tmp_path}: a folder, not a library (.toml)" in line


def test_issue22_text_capture_that_is_not_one_names_file_and_line(capsys, tmp_path):
    notes = tmp_path / "notes.txt"  # .txt is a keypoint capture suffix: read as one, and refused as one
    notes.write_text("hello world\n")
    rc, _, err = run(capsys, "classify", str(notes))
    line = one_error_line(err)
    assert rc == 1 and line.startswith(f"motive: {notes}: line 1:") and "no movement named" not in line
