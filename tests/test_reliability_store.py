"""Issue 23, findings 5, 6, 7 and part of 11: the store and what ``db load`` accepts.

Each finding is reproduced on both backends (an SQLite file and a fresh
PostgreSQL schema, :mod:`_store_backends`) where it concerns both; what is
about SQLite files only (journal mode, empty files, read-only folders) runs on
SQLite. The property test at the end loads mutations of the shipped library
files: a load adds everything or leaves every row as it was, and classifying
still works.
"""

from __future__ import annotations

import hashlib
import json
import os
import sqlite3
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from _scripts import load_script
from _store_backends import BACKENDS, execute, make_url_for, snapshot
from motive.cli import main
from motive.notation import NotationError
from motive.notation.reader import collect_paths
from motive.notation.entries import MovementClass, MovementEntry
from motive.recognition import Recogniser
from motive.recognition.classes import MAX_REFINES_DEPTH, load_classes
from motive.store import Library, LibraryError
from motive.store.models import ClassRow, LibraryFileRow, MovementRow

LIBRARY = Path(__file__).resolve().parents[1] / "library"
NAME_MAX = MovementRow.__table__.c.name.type.length  # 200: the limits are the columns'
SOURCE_MAX = LibraryFileRow.__table__.c.path.type.length  # 500
JOINTS_MAX = MovementRow.__table__.c.joints_key.type.length  # 1000
STEP = '[{angle = 0.5, axis = "x", duration = 1}]'


@pytest.fixture(params=BACKENDS)
def url(request, tmp_path) -> str:
    """An initialised, empty library on each backend."""
    u = make_url_for(request.param, tmp_path, request)
    Library(u, create=True).close()
    return u


@pytest.fixture
def shipped(url) -> str:
    """The library with the shipped files loaded, on each backend."""
    with Library(url) as lib:
        lib.load([LIBRARY])
    return url


def run(capsys, *argv: str) -> tuple[int, str, str]:
    rc = main(list(argv))
    out, err = capsys.readouterr()
    return rc, out, err


def assert_one_line(err: str) -> None:
    assert err.count("\n") == 1, err
    assert err.startswith("motive: ") and "Traceback" not in err and "sqlalchemy" not in err.lower() and "[SQL:" not in err, err


def write(folder: Path, name: str, text: str) -> Path:
    p = folder / name
    p.parent.mkdir(parents=True, exist_ok=True)
    p.write_text(text)
    return p


def refused_load(capsys, url: str, path: Path, *expect: str) -> str:
    """``db load path`` exits 1 with one line holding each of ``expect``, and every row is as it was."""
    before = snapshot(url)
    rc, _out, err = run(capsys, "db", "load", str(path), "--db", url)
    assert rc == 1, err
    assert err.startswith("motive: 1 problem, nothing loaded:\n") and err.count("\n") == 2, err
    for e in expect:
        assert e in err, err
    assert snapshot(url) == before
    return err


def loads(capsys, url: str, path: Path) -> None:
    rc, _out, err = run(capsys, "db", "load", str(path), "--db", url)
    assert rc == 0, err


# -- finding 5: what loads on SQLite loads on PostgreSQL, and what does not is refused the same on both ---------

def test_finding_05_name_over_200_refused(url, tmp_path, capsys):
    assert NAME_MAX == 200
    ok = write(tmp_path, "ok.toml", f"[movement.{'m' * NAME_MAX}]\nneck = {STEP}\n")
    loads(capsys, url, ok)
    bad = write(tmp_path, "bad.toml", f"[movement.{'n' * (NAME_MAX + 1)}]\nneck = {STEP}\n")
    refused_load(capsys, url, bad, f"{bad}:1: movement 'nnnn", "name: is 201 characters long; the library stores at most 200")


def test_finding_05_nul_in_description_refused(url, tmp_path, capsys):
    bad = write(tmp_path, "bad.toml", f'[movement.m]\ndescription = "a\\u0000b"\nneck = {STEP}\n')
    refused_load(capsys, url, bad, f"{bad}:2: movement 'm': description: contains NUL (U+0000) at character 2")


def test_finding_05_nul_in_json_data_refused(url, tmp_path, capsys):
    """A string only the JSON data holds (a criterion's joints) is checked too, named by its key path."""
    bad = write(tmp_path, "bad.toml", '[class.c]\ndescription = "x"\n'
                                      'criteria = [{kind = "speed", max_peak = 1.0, joints = ["neck\\u0000"]}]\n')
    refused_load(capsys, url, bad, f"{bad}:3: class 'c': criteria[0].joints[0]: contains NUL (U+0000)")


def test_finding_05_source_path_over_500_refused(url, tmp_path, capsys):
    def nested(root: Path, length: int) -> Path:
        """A file whose path below ``root`` is ``length`` characters long."""
        parts, left = [], length - len("/x.toml")
        while left > 0:
            n = min(100, left)
            if left - n == 1:  # no part of 0 characters after a "/"
                n -= 2
            parts.append("d" * n)
            left -= n + 1
        rel = "/".join(parts) + "/x.toml"
        rel = rel[len(rel) - length:] if len(rel) > length else rel
        assert len(rel) == length, (len(rel), length)
        return write(root, rel, f"[movement.m{length}]\nneck = {STEP}\n")

    ok_root, bad_root = tmp_path / "ok", tmp_path / "bad"
    nested(ok_root, SOURCE_MAX)
    loads(capsys, url, ok_root)
    bad = nested(bad_root, SOURCE_MAX + 1)
    refused_load(capsys, url, bad_root, f"{bad}: its path below the folder loaded is 501 characters long; the library stores at most 500")


def _chain_body(tmp_path: Path, lengths: list[int]) -> Path:
    """A body of one chain of joints of these name lengths, and a movement that moves every one of them."""
    joints = [f"j{i:03d}".ljust(n, "x") for i, n in enumerate(lengths)]
    offsets = ", ".join("[0, 0.01, 0]" for _ in joints)
    text = (f'[body.chain]\ndescription = "a long chain"\nlimbs = [{{name = "chain", joints = ["hip", '
            + ", ".join(f'"{j}"' for j in joints) + f"], offsets = [{offsets}]}}]\n\n"
            + '[movement.all_of_them]\nbody = "chain"\n' + "".join(f"{j} = {STEP}\n" for j in joints))
    return write(tmp_path, f"chain{sum(lengths)}.toml", text)


def test_finding_05_joint_list_over_1000_refused(url, tmp_path, capsys):
    # 40 joints, 39 commas: names of 24 characters make 999, one of 25 makes 1000, two make 1001
    loads(capsys, url, _chain_body(tmp_path, [25] + [24] * 39))
    with Library(url) as lib:
        assert len(",".join(lib.movement("all_of_them").movement.joints)) == JOINTS_MAX
    bad = _chain_body(tmp_path, [25, 25] + [24] * 38)
    refused_load(capsys, url, bad, "movement 'all_of_them': joints: is 1001 characters long; the library stores at most 1000")


def test_finding_05_api_add_refused_naming_the_entry(url, tmp_path):
    """The API checks what a load checks, with the entry and key; nothing is changed."""
    with Library(url) as lib:
        lib.load([write(tmp_path, "m.toml", f"[movement.m]\nneck = {STEP}\n")])
        before = snapshot(url)
        m = lib.movement("m")
        with pytest.raises(LibraryError, match=r"movement 'xxx.*\(201 characters\): name: is 201 characters long.*nothing was changed"):
            lib.add(MovementEntry("x" * 201, m.movement))
        with pytest.raises(LibraryError, match=r"movement 'y': description: contains NUL"):
            lib.add(MovementEntry("y", m.movement, "a\x00b"))
        assert snapshot(url) == before


# -- finding 6: a class is checked completely when it is loaded -------------------------------------------------

def _refused_class(capsys, url: str, tmp_path: Path, text: str, *expect: str) -> None:
    bad = write(tmp_path, "bad.toml", text)
    refused_load(capsys, url, bad, *expect)
    rc, out, err = run(capsys, "classify", "salute", "--db", url)
    assert rc == 0 and "salute" in out, err


def test_finding_06_unknown_criterion_kind_refused(shipped, tmp_path, capsys):
    _refused_class(capsys, shipped, tmp_path, '[class.broken]\ndescription = "x"\ncriteria = [{kind = "nope"}]\n',
                   "bad.toml:3: class 'broken': criteria: unknown criterion kind 'nope'")


def test_finding_06_min_duration_10_400_refused(shipped, tmp_path, capsys):
    _refused_class(capsys, shipped, tmp_path, f'[class.big]\ndescription = "x"\ncriteria = [{{kind = "speed", min_duration = {10 ** 400}}}]\n',
                   "class 'big': criteria: speed: min_duration must be a finite number")


def test_finding_06_list_for_a_number_refused(shipped, tmp_path, capsys):
    _refused_class(capsys, shipped, tmp_path, '[class.listy]\ndescription = "x"\ncriteria = [{kind = "speed", min_peak = [1]}]\n',
                   "class 'listy': criteria: speed: min_peak must be a finite number, got [1]")


def test_finding_06_nested_criterion_parameters_checked(shipped, tmp_path, capsys):
    _refused_class(capsys, shipped, tmp_path,
                   '[class.deep]\ndescription = "x"\ncriteria = [{kind = "not", of = {kind = "any", of = [{kind = "speed", max_peak = "fast"}]}}]\n',
                   "class 'deep': criteria: speed: max_peak must be a finite number, got 'fast'")


def test_finding_06_unknown_grammar_symbol_refused(shipped, tmp_path, capsys):
    _refused_class(capsys, shipped, tmp_path, '[class.symbolic]\ndescription = "x"\nsymbol = "NOPE"\n',
                   "class 'symbolic': symbol: no class's rules define the symbol NOPE; give the class rules")


def _chain(n: int, prefix: str = "c") -> str:
    return "".join(f'[class.{prefix}{i}]\ndescription = "link {i}"\ncriteria = [{{kind = "speed", max_peak = 100.0}}]\n'
                   + (f'refines = ["{prefix}{i - 1}"]\n' if i else "") for i in range(n))


def test_finding_06_refinement_chain_of_1500_refused(shipped, tmp_path, capsys):
    _refused_class(capsys, shipped, tmp_path, _chain(1500),
                   f"class 'c{MAX_REFINES_DEPTH}': refines: class 'c{MAX_REFINES_DEPTH}' is {MAX_REFINES_DEPTH + 1} classes deep")


def test_finding_06_refinement_depth_limit(shipped, tmp_path, capsys):
    assert MAX_REFINES_DEPTH == 64
    _refused_class(capsys, shipped, tmp_path, _chain(MAX_REFINES_DEPTH + 1, "over"), "class 'over64': refines:")
    loads(capsys, shipped, write(tmp_path, "ok.toml", _chain(MAX_REFINES_DEPTH, "ok")))
    rc, out, err = run(capsys, "classify", "salute", "--db", shipped)
    assert rc == 0 and "salute" in out, err


def test_finding_06_chain_through_stored_classes_refused(shipped, tmp_path, capsys):
    """A chain made long by classes already stored counts them: the new class is refused."""
    loads(capsys, shipped, write(tmp_path, "base.toml", _chain(MAX_REFINES_DEPTH, "s")))
    _refused_class(capsys, shipped, tmp_path, f'[class.one_more]\ndescription = "x"\nrefines = ["s{MAX_REFINES_DEPTH - 1}"]\n'
                   'criteria = [{kind = "speed", max_peak = 100.0}]\n', "class 'one_more': refines:")


def test_finding_06_chain_lengthened_below_a_stored_chain_refused(shipped, tmp_path, capsys):
    """A stored chain of MAX_REFINES_DEPTH whose bottom class a new file makes refine a new one: the stored top
    would be too deep, so the file is refused (it loaded, and then every classify failed)."""
    loads(capsys, shipped, write(tmp_path, "base.toml", _chain(MAX_REFINES_DEPTH, "s")))
    _refused_class(capsys, shipped, tmp_path, '[class.s0]\ndescription = "x"\nrefines = ["under"]\n'
                   'criteria = [{kind = "speed", max_peak = 100.0}]\n\n[class.under]\ndescription = "y"\n'
                   'criteria = [{kind = "speed", max_peak = 100.0}]\n',
                   f"class 's0': refines: class 's{MAX_REFINES_DEPTH - 1}' is {MAX_REFINES_DEPTH + 1} classes deep")


def test_finding_06_cycle_refused_at_load(shipped, tmp_path, capsys):
    loads(capsys, shipped, write(tmp_path, "base.toml", _chain(2, "k")))
    # k0 replaced to refine k1, which refines the stored k0: a cycle through the library
    _refused_class(capsys, shipped, tmp_path, '[class.k0]\ndescription = "x"\nrefines = ["k1"]\ncriteria = [{kind = "speed", max_peak = 100.0}]\n',
                   "class 'k0': refines: classes refine each other in a cycle: k")


def test_finding_06_api_add_refuses_a_broken_class(shipped):
    before = snapshot(shipped)
    with Library(shipped) as lib:
        with pytest.raises(LibraryError, match="class 'broken': criteria: unknown criterion kind 'nope'.*nothing was changed"):
            lib.add(MovementClass("broken", "x", (), (), (), None, None, ({"kind": "nope"},)))
    assert snapshot(shipped) == before


def _insert_classes(url: str, classes: list[dict]) -> None:
    """Put classes into the table as an older motive (which checked less) may have left them."""
    stmts = []
    for i, d in enumerate(classes):
        data = json.dumps(d).replace("'", "''")
        stmts.append(f"INSERT INTO classes (id, name, description, source, data) VALUES ({900000 + i}, '{d['name']}', '', 'old.toml', '{data}')")
    execute(url, *stmts)


def _old_class(name: str, refines: list[str], criteria: list | None = None) -> dict:
    return {"kind": "class", "name": name, "description": "", "definitions": [], "exemplars": [], "refines": refines,
            "symbol": None, "adverb": None, "criteria": criteria if criteria is not None else [{"kind": "speed", "max_peak": 100.0}]}


def test_finding_06_old_database_chain_named_at_classify(shipped, capsys):
    """An old database holding a chain of 1,500: classify fails with one line naming the class, no RecursionError."""
    _insert_classes(shipped, [_old_class(f"old{i}", [f"old{i - 1}"] if i else []) for i in range(1500)])
    rc, _out, err = run(capsys, "classify", "salute", "--db", shipped)
    assert rc == 1
    assert_one_line(err)
    assert f"class 'old{MAX_REFINES_DEPTH}' is {MAX_REFINES_DEPTH + 1} classes deep" in err and "recursion" not in err


def test_finding_06_old_database_bad_parameter_named_at_classify(shipped, capsys):
    _insert_classes(shipped, [_old_class("old_list", [], [{"kind": "speed", "min_peak": [1]}])])
    rc, _out, err = run(capsys, "classify", "salute", "--db", shipped)
    assert rc == 1
    assert_one_line(err)
    assert "class 'old_list': criteria: speed: min_peak must be a finite number" in err and "unhashable" not in err


# -- finding 7: commands that only read change nothing ----------------------------------------------------------

def _digest(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def test_finding_07_db_info_on_a_foreign_file_keeps_its_journal_mode(tmp_path, capsys):
    db = tmp_path / "foreign.db"
    con = sqlite3.connect(db)
    con.execute("CREATE TABLE t (x)")
    con.commit()
    con.close()
    before = _digest(db)
    for argv in (["db", "info"], ["list"], ["show", "salute"], ["query", "x"], ["export", str(tmp_path / "out")]):
        rc, _out, err = run(capsys, *argv, "--db", str(db))
        assert rc == 1, argv
        assert_one_line(err)
        assert f"{db} is not a motive library" in err
    assert _digest(db) == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["foreign.db"]  # no -wal, no -shm, no out/
    con = sqlite3.connect(db)
    assert con.execute("PRAGMA journal_mode").fetchone()[0] == "delete"
    con.close()


@pytest.mark.parametrize("argv", [["db", "info"], ["list"], ["show", "salute"], ["query", "x"], ["classify", "salute"]])
def test_finding_07_empty_file_stays_empty(tmp_path, capsys, argv):
    db = tmp_path / "empty.db"
    db.touch()
    rc, _out, err = run(capsys, *argv, "--db", str(db))
    assert rc == 1
    assert_one_line(err)
    assert str(db) in err and "empty" in err
    assert db.stat().st_size == 0
    assert sorted(p.name for p in tmp_path.iterdir()) == ["empty.db"]


def test_finding_07_missing_file_is_named_not_created(tmp_path, capsys):
    db = tmp_path / "nowhere.db"
    for argv in (["db", "info"], ["list"], ["export", str(tmp_path / "out")]):
        rc, _out, err = run(capsys, *argv, "--db", str(db))
        assert rc == 1
        assert_one_line(err)
        assert str(db) in err
    assert not db.exists() and not (tmp_path / "out").exists()


def _sqlite_library(tmp_path: Path, journal: str) -> Path:
    db = tmp_path / "lib" / "lib.db"
    with Library(str(db), create=True) as lib:
        lib.load([LIBRARY])
    con = sqlite3.connect(db)
    con.execute(f"PRAGMA journal_mode={journal}")
    con.close()
    return db


@pytest.mark.parametrize("journal", ["delete", "wal"])
def test_finding_07_reading_commands_change_nothing(tmp_path, capsys, journal):
    db = _sqlite_library(tmp_path, journal)
    before = _digest(db)
    for argv in (["db", "info"], ["list"], ["show", "salute"], ["query", "salute"], ["classify", "salute"],
                 ["export", str(tmp_path / "out")]):
        rc, _out, err = run(capsys, *argv, "--db", str(db))
        assert rc == 0, (argv, err)
    assert _digest(db) == before
    assert sorted(p.name for p in db.parent.iterdir()) == ["lib.db"]
    con = sqlite3.connect(db)
    assert con.execute("PRAGMA journal_mode").fetchone()[0] == journal
    con.close()


def test_finding_07_writing_commands_keep_their_behaviour(tmp_path, capsys):
    db = tmp_path / "new.db"
    rc, _out, err = run(capsys, "db", "init", "--db", str(db))
    assert rc == 0, err
    con = sqlite3.connect(db)
    assert con.execute("PRAGMA journal_mode").fetchone()[0] == "wal"
    con.close()


def _as_unprivileged() -> list[str] | None:
    """A command prefix under which this process's user cannot write where its permission bits say no.

    Root writes to read-only folders anyway; in a new user namespace
    (``unshare --user``) it keeps its files but loses that privilege. ``[]``
    when not root; ``None`` when root and no user namespace can be made.
    """
    if not (hasattr(os, "geteuid") and os.geteuid() == 0):
        return []
    import shutil
    import subprocess

    unshare = shutil.which("unshare")
    if unshare is None:
        return None
    probe = subprocess.run([unshare, "--user", "true"], capture_output=True)
    return [unshare, "--user"] if probe.returncode == 0 else None


@pytest.mark.parametrize("journal", ["wal", "delete"])
def test_finding_07_library_in_a_read_only_folder_is_read(tmp_path, journal):
    import subprocess
    import sys

    prefix = _as_unprivileged()
    if prefix is None:
        pytest.skip("running as root with no user namespace (unshare --user): root writes to read-only folders")
    db = _sqlite_library(tmp_path, journal)
    before = sorted(p.name for p in db.parent.iterdir())
    os.chmod(db, 0o444)
    os.chmod(db.parent, 0o555)
    env = {**os.environ, "PYTHONPATH": str(Path(__file__).resolve().parents[1]), "XDG_DATA_HOME": str(tmp_path / "data")}
    try:
        for argv in (["show", "salute"], ["db", "info"], ["classify", "salute"], ["list"]):
            cmd = [*prefix, sys.executable, "-c", "import sys; from motive.cli import main; sys.exit(main(sys.argv[1:]))",
                   *argv, "--db", str(db)]
            r = subprocess.run(cmd, capture_output=True, text=True, env=env, timeout=300)
            assert r.returncode == 0, (argv, r.stderr)
            assert "salute" in r.stdout or argv == ["db", "info"], r.stdout
    finally:
        os.chmod(db.parent, 0o755)
        os.chmod(db, 0o644)
    assert sorted(p.name for p in db.parent.iterdir()) == before


def test_finding_07_read_only_library_refuses_writes(tmp_path):
    db = _sqlite_library(tmp_path, "delete")
    with Library(str(db), readonly=True) as lib:
        assert lib.counts()["movement"] > 0
        with pytest.raises(LibraryError, match="opened read-only"):
            lib.load([LIBRARY])


# -- finding 11 (part): messages from the store -------------------------------------------------------------------

def test_finding_11_batch_import_on_a_corrupt_database_is_one_line(tmp_path, capsys):
    db = tmp_path / "corrupt.db"
    db.write_bytes(b"this is not an SQLite database, not at all" * 100)
    (tmp_path / "clips").mkdir()
    rc, _out, err = run(capsys, "batch", "import", str(tmp_path / "clips"), "--store", "--db", str(db), "--workers", "1")
    assert rc == 1
    assert_one_line(err)
    assert f"database error in {db}: file is not a database" in err and "sqlite:///" not in err


def test_finding_11_database_error_hides_the_password(tmp_path, capsys):
    url = "postgresql+psycopg://someone:s3cret@127.0.0.1:1/nothing"
    (tmp_path / "clips").mkdir()
    for argv in (["batch", "import", str(tmp_path / "clips"), "--store", "--workers", "1"], ["list"], ["db", "info"]):
        rc, _out, err = run(capsys, *argv, "--db", url)
        assert rc == 1
        assert_one_line(err)
        assert "s3cret" not in err and "127.0.0.1:1/nothing" in err and "database error" in err


def _corrupt(url: str, table: str, name: str) -> None:
    execute(url, f"UPDATE {table} SET data = '{{\"kind\": \"oops' WHERE name = '{name}'")


def test_finding_11_corrupt_class_row_is_named_and_the_rest_works(shipped, tmp_path, capsys):
    with Library(shipped) as lib:
        victim = next(c.name for c in lib.list("class") if c.name != "salute")
    _corrupt(shipped, ClassRow.__tablename__, victim)
    rc, _out, err = run(capsys, "show", victim, "--kind", "class", "--db", shipped)
    assert rc == 1
    assert_one_line(err)
    assert f"the classes entry '{victim}' is corrupt" in err
    rc, out, err = run(capsys, "show", "salute", "--db", shipped)
    assert rc == 0 and "salute" in out and err == "", err
    rc, out, err = run(capsys, "classify", "salute", "--db", shipped)
    assert rc == 0 and "salute" in out, err
    assert err.count("\n") == 1 and err.startswith("motive: warning: ") and f"classes entry '{victim}' is corrupt" in err, err
    rc, out, err = run(capsys, "list", "--db", shipped)
    assert rc == 0 and victim in out, err
    rc, _out, err = run(capsys, "export", str(tmp_path / "out"), "--db", shipped)
    assert rc == 1  # export writes every entry: it needs the broken one, and writes nothing
    assert_one_line(err)
    assert f"classes entry '{victim}' is corrupt" in err and not (tmp_path / "out").exists()
    loads(capsys, shipped, LIBRARY)  # loading its file again repairs it
    rc, _out, err = run(capsys, "export", str(tmp_path / "out"), "--db", shipped)
    assert rc == 0, err


def test_finding_11_corrupt_movement_row_is_named_and_the_rest_works(shipped, capsys):
    with Library(shipped) as lib:
        used = {n for c in lib.entries("class") for n in c.exemplars + c.definitions}
        victim = next(m.name for m in lib.list("movement") if m.name not in used and m.name != "salute")
    _corrupt(shipped, MovementRow.__tablename__, victim)
    rc, _out, err = run(capsys, "show", victim, "--db", shipped)
    assert rc == 1
    assert_one_line(err)
    assert f"the movements entry '{victim}' is corrupt" in err
    with Library(shipped) as lib:
        entries = lib.entries("movement")
        assert victim not in {e.name for e in entries} and len(entries) == len(lib.list("movement")) - 1
        assert lib.corrupt == [("movements", victim)]
        with pytest.raises(LibraryError, match=f"movements entry '{victim}' is corrupt"):
            lib.movement(victim)


# -- beyond the fixes: a load adds everything or nothing, and classifying still works -------------------------------

fuzz = load_script("fuzz", "motive_fuzz_script")
SHIPPED_FILES = fuzz.Library.load()


@pytest.fixture(scope="module")
def fuzz_library(tmp_path_factory) -> Library:
    folder = tmp_path_factory.mktemp("fuzzstore")
    lib = Library(f"sqlite:///{folder / 'lib.db'}", create=True)
    lib.load([LIBRARY])
    yield lib
    lib.close()


@settings(max_examples=40, deadline=None, derandomize=True, database=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture, HealthCheck.data_too_large])
@given(st.data())
def test_load_of_a_mutated_file_adds_everything_or_nothing(fuzz_library, tmp_path_factory, data):
    lib = fuzz_library
    name = data.draw(st.sampled_from(sorted(SHIPPED_FILES.files)), label="file")
    mutated, _ops = fuzz.mutate(SHIPPED_FILES.files[name], lambda lo, hi: data.draw(st.integers(lo, hi)), "library")
    case = tmp_path_factory.mktemp("case") / name
    case.write_bytes(mutated)
    before = snapshot(lib.url)
    try:
        report = lib.load([case])
    except (NotationError, LibraryError) as exc:
        assert str(exc)
        assert snapshot(lib.url) == before
    else:  # everything the file holds is stored as the file says
        doc, _problems = collect_paths([case])  # the entries as read (their references are to the library)
        assert len(report.added) + len(report.replaced) + len(report.unchanged) == len(doc.entries)
        for e in doc.entries:
            assert [x.to_dict() for x in lib.find(e.name, [e.kind])] == [e.to_dict()]
    Recogniser(load_classes(lib))  # classify builds its classes so: never a broken class

