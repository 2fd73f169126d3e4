"""Issue 22, part C: one rule for which library a command reads, ``--initial FILE.toml``, and a did-you-mean
for the viewing commands' movement names.

The rule (``motive --help``, docs/store.md): ``--db`` if given, else ``$MOTIVE_DB``, else the default
database in the user data folder; until that exists, reading commands read the shipped library files and say
so in one note; only ``db init`` and ``db load`` create a library. The conftest gives every test an empty
``$XDG_DATA_HOME`` and no ``$MOTIVE_DB``: a fresh machine.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from test_mocap_synth import example_capture

from motive.cli import main
from motive.commands._dbopts import SHIPPED_NOTE
from motive.commands._source import INITIAL_HELP
from motive.mocap import write_bvh
from motive.store import default_url

ROOT = Path(__file__).resolve().parent.parent
NOTE = f"motive: note: {SHIPPED_NOTE}"


def run(capsys, *argv: str) -> tuple[int, str, str]:
    rc = main(list(argv))
    out, err = capsys.readouterr()
    return rc, out, err


def one_error_line(err: str) -> str:
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert len(lines) == 1, err
    assert "Traceback" not in err
    return lines[0]


def default_db() -> Path:
    return Path(default_url().split("///", 1)[1])


@pytest.fixture()
def clip(tmp_path: Path) -> Path:
    """A synthetic BVH capture (the example motion on a bandai skeleton)."""
    return write_bvh(example_capture(seed=0), tmp_path / "clip0.bvh")


@pytest.fixture()
def pose_file(tmp_path: Path) -> Path:
    """A library file defining one pose: the shipped t_pose under another name."""
    f = tmp_path / "pose.toml"
    f.write_text('format = 1\n\n[pose.arms_out]\nright_shoulder = {angle = "90deg", axis = "-z"}\n'
                 'left_shoulder = {angle = "90deg", axis = "z"}\n', encoding="utf-8")
    return f


# -- 1. one rule for which library a command reads -------------------------------------------------------------


def test_finding_query_before_init_reads_shipped(capsys):
    """Before ``db init``, ``list`` and ``show`` fell back to the shipped library but ``query`` was an error."""
    rc, out, err = run(capsys, "query", "wave")
    assert rc == 0, err
    assert "flagging_wave" in out
    assert err.splitlines() == [NOTE]
    assert not default_db().exists()  # reading created nothing


@pytest.mark.parametrize("argv", [
    ["list", "--kind", "pose"], ["show", "salute"], ["query", "--classes", "salute"], ["classify", "salute"],
    ["find", "salute", "salute"], ["sample", "salute", "--every", "3"], ["db", "info"],
])
def test_finding_reading_commands_before_init_all_read_shipped_with_one_note(capsys, argv):
    rc, out, err = run(capsys, *argv)
    assert rc == 0, (argv, err)
    assert err.splitlines() == [NOTE], argv
    assert out.strip()
    assert not default_db().exists()


def test_finding_export_before_init_writes_the_shipped_library(capsys, tmp_path):
    rc, out, err = run(capsys, "export", str(tmp_path / "out"))
    assert rc == 0 and err.splitlines() == [NOTE]
    written = sorted(p.name for p in (tmp_path / "out").glob("*.toml"))
    assert written == sorted(p.name for p in (ROOT / "library").glob("*.toml"))


def test_finding_db_info_before_init_says_where_and_what_is_read(capsys):
    rc, out, err = run(capsys, "--json", "db", "info")
    assert rc == 0, err
    data = json.loads(out)
    assert data["db"] is None and data["default"] == str(default_db())
    assert data["counts"]["movement"] > 0 and Path(data["shipped"]).is_dir()
    rc, out, _ = run(capsys, "db", "info")
    assert out.startswith(f"no library database yet at {default_db()}; commands read the shipped library files")


def test_finding_a_reading_command_that_fails_prints_only_its_error(capsys):
    """The note goes with a result: an error stays one line."""
    rc, _, err = run(capsys, "sample", "salut")
    assert rc == 1 and "did you mean 'salute'?" in one_error_line(err)


@pytest.mark.parametrize("argv", [["query", "wave"], ["export", "OUT"], ["sample", "salute"], ["show", "salute"],
                                  ["render", "salute", "-o", "OUT.png"], ["classify", "salute"]])
def test_finding_named_library_must_exist(capsys, tmp_path, argv):
    missing = tmp_path / "missing.db"
    argv = [a.replace("OUT", str(tmp_path / "out")) for a in argv]
    rc, _, err = run(capsys, *argv, "--db", str(missing))
    assert rc == 1, argv
    line = one_error_line(err)
    assert f"no motive library at {missing}" in line and "motive db load --shipped" in line, line
    assert not missing.exists() and not (tmp_path / "out").exists() and not (tmp_path / "out.png").exists()


def test_finding_import_store_fresh_machine_refuses(capsys, clip):
    """``import X.bvh --store`` on a fresh machine silently created a database holding only the capture."""
    rc, out, err = run(capsys, "import", str(clip), "--store")
    assert rc == 1 and out == ""
    line = one_error_line(err)
    assert line.startswith(f"motive: import --store: no motive library at {default_db()}")
    assert "`motive db load --shipped`" in line and "`motive db init`" in line
    assert not default_db().exists()


def test_finding_import_store_into_a_missing_named_db_refuses(capsys, tmp_path, clip):
    db = tmp_path / "new.db"
    rc, _, err = run(capsys, "import", str(clip), "--store", "--db", str(db))
    assert rc == 1 and f"no motive library at {db}" in one_error_line(err)
    assert not db.exists()


def test_finding_batch_store_into_a_missing_db_refuses(capsys, tmp_path, clip):
    db = tmp_path / "new.db"
    rc, _, err = run(capsys, "batch", "import", str(clip), "--store", "--db", str(db), "--workers", "1")
    assert rc == 1 and f"no motive library at {db}" in one_error_line(err)
    assert not db.exists()


def test_finding_only_db_init_and_db_load_create_a_library(capsys, tmp_path):
    for argv in (["db", "init"], ["db", "load", "--shipped"]):
        db = tmp_path / f"{argv[1]}.db"
        assert run(capsys, *argv, "--db", str(db))[0] == 0
        assert db.is_file()


def test_finding_show_and_classify_agree_after_import(capsys, clip):
    """After ``import --store`` into a capture-only library, ``show salute`` failed while ``classify salute`` worked."""
    assert run(capsys, "db", "init")[0] == 0
    rc, out, err = run(capsys, "import", str(clip), "--store", "--summary")
    assert rc == 0, err
    assert "stored 1 movement" in out
    rc, out, err = run(capsys, "list", "--kind", "movement")
    assert rc == 0 and out.split()[1] == "clip0" and "salute" not in out  # the library holds only the capture
    assert err == ""  # a library exists: no note
    for name in ("salute", "flagging_wave", "listing_3_2"):  # known by name in every library
        rc, out, err = run(capsys, "show", name)
        assert rc == 0 and f"[movement.{name}]" in out, err
        rc, out, err = run(capsys, "--json", "sample", name, "--every", "2")
        assert rc == 0 and json.loads(out)["movement"] == name, err
    rc, out, err = run(capsys, "classify", "salute")
    assert rc == 0 and out.startswith("salute: ") and "salute (" in out, err
    rc, out, err = run(capsys, "show", "clip0")
    assert rc == 0 and "clip0.start" in out


def test_finding_examples_known_in_a_named_library(capsys, tmp_path):
    db = tmp_path / "empty.db"
    assert run(capsys, "db", "init", "--db", str(db))[0] == 0
    out_bvh = tmp_path / "salute.bvh"
    rc, out, err = run(capsys, "export-bvh", "salute", "-o", str(out_bvh), "--db", str(db))
    assert rc == 0 and "salute (example)" in out, err
    rc, _, err = run(capsys, "sample", "raise_right_hand_high", "--db", str(db))  # not an example: not there
    assert rc == 1 and "no movement named 'raise_right_hand_high'" in one_error_line(err)


def test_finding_help_states_library_rule(capsys):
    with pytest.raises(SystemExit) as e:
        main(["--help"])
    assert e.value.code == 0
    text = " ".join(capsys.readouterr().out.split())
    assert "a command reads one library, --db URL if given, else $MOTIVE_DB, else library.db in the user data folder" in text
    assert "reading commands read the shipped library files instead" in text
    assert "Only 'motive db init' (an empty library) and 'motive db load'" in text
    assert "salute, flagging_wave and listing_3_2" in text
    docs = " ".join((ROOT / "docs" / "store.md").read_text(encoding="utf-8").split())
    assert "`--db URL` if given, else `$MOTIVE_DB`, else the default database" in docs
    assert "`motive db load --shipped` or `motive db init`" in docs and "`motive import X.bvh --store`" in docs


# -- 2. --initial pose.toml ------------------------------------------------------------------------------------


def test_finding_initial_pose_toml_classify(capsys, pose_file):
    """``classify salute --initial pose.toml`` said "no pose named 'pose.toml'"."""
    rc, by_file, err = run(capsys, "--json", "classify", "salute", "--initial", str(pose_file))
    assert rc == 0, err
    rc, by_name, err = run(capsys, "--json", "classify", "salute", "--initial", "t_pose")
    assert rc == 0, err
    rc, own, err = run(capsys, "--json", "classify", "salute")
    assert json.loads(by_file) == json.loads(by_name) != json.loads(own)


@pytest.mark.parametrize("command", [["sample", "salute", "--every", "1"], ["render", "salute", "-o", "OUT.png", "--at", "1"]])
def test_finding_initial_pose_toml_render_and_sample(capsys, tmp_path, pose_file, command):
    argv = [a.replace("OUT", str(tmp_path / "still")) for a in command]
    rc, by_file, err = run(capsys, "--json", *argv, "--initial", str(pose_file))
    assert rc == 0, err
    rc, by_name, err = run(capsys, "--json", *argv, "--initial", "t_pose")
    assert rc == 0, err
    if command[0] == "sample":  # the same pose, the same positions; not the movement's own
        rows = json.loads(by_file)["rows"]
        assert rows == json.loads(by_name)["rows"]
        rc, own, _ = run(capsys, "--json", *argv)
        assert rows != json.loads(own)["rows"]
    else:
        assert Path(json.loads(by_file)["path"]).is_file()


@pytest.mark.parametrize("command", [["classify", "salute"], ["sample", "salute"], ["render", "salute", "-o", "x.png"],
                                     ["plot", "salute", "-o", "x.png"], ["view", "salute"]])
@pytest.mark.parametrize("case", ["two", "none", "missing", "not_toml", "bad_toml", "folder"])
def test_finding_initial_bad_file_is_one_line_naming_it(capsys, tmp_path, monkeypatch, command, case):
    monkeypatch.chdir(tmp_path)
    files = {
        "two": ("two.toml", 'format = 1\n[pose.a]\nright_elbow = {angle = "1", axis = "-x"}\n'
                            '[pose.b]\nleft_elbow = {angle = "1", axis = "-x"}\n'),
        "none": ("none.toml", "format = 1\n"),
        "missing": ("missing.toml", None),
        "not_toml": ("pose.txt", "rest\n"),
        "bad_toml": ("bad.toml", "x = [\n"),
        "folder": ("poses/", None),
    }
    name, text = files[case]
    if text is not None:
        (tmp_path / name).write_text(text, encoding="utf-8")
    if case == "folder":
        (tmp_path / name).mkdir()
    rc, _, err = run(capsys, *command, "--initial", name)
    assert rc == 1
    line = one_error_line(err)
    assert name.rstrip("/") in line, line
    assert "no pose named" not in line
    expected = {"two": "defines 2 poses (a, b); --initial needs a .toml file defining exactly one",
                "none": "defines 0 poses", "missing": "no such file", "not_toml": "not a library file (.toml)",
                "bad_toml": "not valid TOML", "folder": "a folder, not a .toml file"}[case]
    assert expected in line, line
    assert not (tmp_path / "x.png").exists()


def test_finding_initial_pose_name_and_rest_still_work(capsys):
    rc, out, err = run(capsys, "--json", "sample", "salute", "--initial", "rest", "--every", "3")
    assert rc == 0, err
    rc, own, _ = run(capsys, "--json", "sample", "salute", "--every", "3")
    assert json.loads(out)["rows"] == json.loads(own)["rows"]  # salute's own initial pose is the rest pose
    rc, _, err = run(capsys, "render", "salute", "--initial", "t_pos", "-o", "x.png")
    assert rc == 1 and "--initial t_pos: no pose of that name; did you mean 't_pose'?" in one_error_line(err)


def test_finding_initial_help_is_the_same_everywhere():
    from motive.cli import build_parser

    parser = build_parser()
    sub = next(a for a in parser._actions if a.__class__.__name__ == "_SubParsersAction")
    for command in ("classify", "sample", "render", "view", "plot"):
        p = sub.choices[command]
        initial = [a for a in p._actions if "--initial" in a.option_strings]
        assert initial and INITIAL_HELP in initial[0].help, command
    assert ".toml file defining exactly one pose" in INITIAL_HELP and "rest" in INITIAL_HELP


# -- 3. a did-you-mean for movement names in every command ----------------------------------------------------


@pytest.mark.parametrize("argv,wrong,right", [
    (["sample", "salut"], "salut", "salute"),
    (["render", "flagging_wav", "-o", "x.png"], "flagging_wav", "flagging_wave"),
    (["plot", "listing_32", "-o", "x.png"], "listing_32", "listing_3_2"),
    (["view", "raise_right_hand_hig"], "raise_right_hand_hig", "raise_right_hand_high"),
    (["export-bvh", "salut", "-o", "x.bvh"], "salut", "salute"),
    (["classify", "salut"], "salut", "salute"),
])
def test_finding_did_you_mean_sample_render(capsys, tmp_path, monkeypatch, argv, wrong, right):
    """``sample salut`` and ``render flagging_wav`` listed the examples but not the closest name."""
    monkeypatch.chdir(tmp_path)
    rc, _, err = run(capsys, *argv)
    assert rc == 1
    line = one_error_line(err)
    assert f"no movement named {wrong!r}; did you mean {right!r}?" in line, line
    assert "motive list" in line
    assert list(tmp_path.iterdir()) == []


def test_finding_did_you_mean_in_a_named_library_suggests_its_names_and_the_examples(capsys, tmp_path, clip):
    db = tmp_path / "lib.db"
    assert run(capsys, "db", "init", "--db", str(db))[0] == 0
    assert run(capsys, "import", str(clip), "--store", "--db", str(db))[0] == 0
    for wrong, right in (("clip", "clip0"), ("salut", "salute")):
        rc, _, err = run(capsys, "sample", wrong, "--db", str(db))
        assert rc == 1 and f"did you mean {right!r}?" in one_error_line(err)


@pytest.mark.parametrize("command", [["sample"], ["render", "-o", "x.png"], ["plot", "-o", "x.png"]])
def test_finding_viewing_commands_treat_path_like_arguments_as_files(capsys, tmp_path, monkeypatch, command):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "notes.md").write_text("hello\n")
    (tmp_path / "clips").mkdir()
    for arg, said in (("notes.md", "notes.md: not a library (.toml) or capture file"),
                      ("some/dir/take", "some/dir/take: no such file"),
                      ("missing.md", "missing.md: no such file"),
                      ("clips", "clips: a folder, not a library (.toml)")):
        rc, _, err = run(capsys, command[0], arg, *command[1:])
        line = one_error_line(err)
        assert rc == 1 and said in line and "no movement named" not in line, (arg, line)


def test_finding_matches_in_a_capture_only_library_show_the_shipped_exemplars(capsys, tmp_path, clip):
    """Classes come from the shipped files when the library defines none; their exemplars must come from there too."""
    pytest.importorskip("open3d")
    assert run(capsys, "db", "init")[0] == 0
    assert run(capsys, "import", str(clip), "--store")[0] == 0
    rc, out, err = run(capsys, "--json", "render", "salute", "--matches", "-o", str(tmp_path / "m.png"))
    assert rc == 0, err
    assert json.loads(out)["movement"] == "salute" and (tmp_path / "m.png").is_file()
