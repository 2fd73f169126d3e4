"""The SQLAlchemy store: add/replace, queries, admits, transactions, schema versions, kill and concurrency.

Every test runs twice: on a real SQLite file in tmp_path and on a fresh
schema of a PostgreSQL server (skipped with the reason when none answers;
see ``_store_backends``).
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

import motive
from motive import examples
from motive.movement import SimpleMovement
from motive.notation import MovementClass, MovementEntry, NotationError, read_paths
from motive.store import Library, LibraryError, NotInitialisedError, SchemaError

from _store_backends import BACKENDS, execute, make_url_for, snapshot

LIBRARY = Path(__file__).resolve().parents[1] / "library"


@pytest.fixture(params=BACKENDS)
def db(request, tmp_path) -> str:
    """The URL of an empty database (SQLite file or PostgreSQL schema)."""
    return make_url_for(request.param, tmp_path, request)


@pytest.fixture
def lib(db):
    with Library(db, create=True) as lib:
        lib.load([LIBRARY])
        yield lib


def is_sqlite(url: str) -> bool:
    return url.startswith("sqlite")


def sqlite_file(url: str) -> Path:
    return Path(url.split("///", 1)[1])


def test_missing_db_not_created(db):
    with pytest.raises(NotInitialisedError, match="motive db init"):
        Library(db)
    if is_sqlite(db):
        assert not sqlite_file(db).exists()
    else:
        assert snapshot(db) == {}


def test_wal_mode(lib, db):
    if not is_sqlite(db):
        pytest.skip("WAL is SQLite's")
    import sqlite3

    con = sqlite3.connect(sqlite_file(db))
    assert con.execute("PRAGMA journal_mode").fetchone()[0] == "wal"
    con.close()


def test_load_counts_and_idempotent(lib, db):
    counts = lib.counts()
    assert counts["movement"] >= 20 and counts["class"] >= 8 and counts["pose"] >= 3 and counts["body"] == 2
    before = snapshot(db)
    report = lib.load([LIBRARY])
    assert not report.changed and len(report.unchanged) == sum(counts.values())
    assert snapshot(db) == before


def test_get_equals_text(lib):
    doc = read_paths([LIBRARY])
    for e in doc.entries:
        assert lib.get(e.name, e.kind) == e
    assert lib.movement("salute").movement.admits(examples.salute())
    with pytest.raises(LibraryError, match="similar: .*salute"):
        lib.get("salut")


def test_replace_by_name(lib):
    new = MovementEntry("salute", examples.listing_3_2(), "replaced")
    r = lib.add(new)
    assert r.replaced == [("movement", "salute")]
    assert lib.movement("salute").description == "replaced"
    assert lib.movement("salute").movement.joints == ("right_shoulder",)


def test_queries(lib):
    names = lambda rows: {r.name for r in rows}  # noqa: E731
    assert "wave_right_hand_hello" in names(lib.query("hello"))
    assert names(lib.query(joint="neck")) == {"nod", "nod_yes"}
    closed = names(lib.query(is_open=False))
    opened = names(lib.query(is_open=True))
    assert "salute" in closed and "salute_any" in opened and not closed & opened
    assert names(lib.query("wave", joint=["right_elbow", "left_elbow"], is_open=False)) == {"wave_both_hands_cheer", "flagging_wave"}
    assert names(lib.query("100%")) == set()  # LIKE wildcards are escaped
    classes = dict((c.name, ms) for c, ms in lib.classes_with_exemplars())
    assert [m.name for m in classes["salute"]] == ["salute"]
    assert lib.classes_of("raise_right_hand_slow") == ["raise_right_hand", "raise_right_hand_slowly"]
    kinds = {s.kind for s in lib.list()}
    assert kinds == {"movement", "class", "pose", "body"}


def test_admitting_matches_scan(lib):
    everything = [e for e in lib.entries("movement")]
    for e in everything:
        if e.is_open:
            continue
        got = {x.name for x in lib.admitting(e.movement)}
        want = {x.name for x in everything if type(x.movement) is type(e.movement) and x.movement.admits(e.movement)}
        assert got == want and e.name in got, e.name
    m = lib.movement("raise_right_hand_slow").movement
    assert {c.name for c in lib.classes_admitting(m)} == {"raise_right_hand", "raise_right_hand_slowly"}  # 120 deg: not the reference's arm-up raise_hand


def test_admits_sign_and_tolerance(lib):
    # -a about -n is the same rotation; the pre-filter must not drop it
    m = motive.super_movement({"right_shoulder": [SimpleMovement(-2.5, (1.0, 0.0, 0.0), motive.linear(), 1.0)]})
    assert "raise_right_hand_forward" in {x.name for x in lib.admitting(m)}
    edge = motive.super_movement({"right_shoulder": [SimpleMovement(3.141592653589793, (-1.0, 0.0, 0.0), motive.linear(), 1.0)]})
    assert "raise_right_hand_forward" in {x.name for x in lib.admitting(edge)}
    with pytest.raises(LibraryError, match="closed"):
        lib.admitting(lib.movement("salute_any").movement)


def test_simple_movements(lib):
    got = {x.name for x in lib.admitting(examples.close_movement_axis((0.0, 1.0, 0.0)))}
    assert got == {"listing_3_4"}


def test_criteria_round_trip(lib, tmp_path):
    # a criterion the classifier builds (the store refuses any other: issue 23, finding 6)
    crit = ({"kind": "angle", "joint": "right_shoulder", "axis": [1, 0, 0], "lo": 0.785, "hi": 3.14159, "seconds": 2},)
    c = MovementClass("raise_hand_criteria", "x", (), ("salute",), ("salute",), None, "RAISE_RIGHT_HAND", crit)
    lib.add(c)
    assert lib.movement_class("raise_hand_criteria").criteria == crit
    out = tmp_path / "exp"
    lib.export(out)
    doc = read_paths([out])
    assert doc.get("class", "raise_hand_criteria").criteria == crit


def test_export_reload_changes_nothing(lib, db, tmp_path):
    before = snapshot(db)
    files = lib.export(tmp_path / "exp")
    assert {p.name for p in files} == {p.name for p in LIBRARY.glob("*.toml")}
    assert not lib.load([tmp_path / "exp"]).changed
    assert snapshot(db) == before


def test_bad_load_changes_nothing(lib, db, tmp_path):
    before = snapshot(db)
    bad = tmp_path / "bad"
    bad.mkdir()
    (bad / "a.toml").write_text('[movement.salute]\nneck = [{angle = 1, duration = 1}]\n')  # would replace
    (bad / "b.toml").write_text('[movement.x]\nneck = [{duration = -6}]\n[class.c]\nexemplars = ["nowhere"]\n')
    with pytest.raises(NotationError) as ei:
        lib.load([bad])
    msgs = str(ei.value)
    assert "b.toml:2: movement 'x': neck[0].duration: must be > 0, got -6" in msgs and "'nowhere'" in msgs
    assert snapshot(db) == before


def test_references_to_store_allowed(lib, tmp_path):
    f = tmp_path / "more.toml"
    f.write_text('[class.greeting]\nexemplars = ["wave_right_hand_hello"]\nrefines = ["wave_right_hand"]\n')
    assert lib.load([f]).added == [("class", "greeting")]
    with pytest.raises(LibraryError, match="used by .*class 'greeting'"):
        lib.delete("wave_right_hand", "class")
    assert lib.delete("greeting", "class") and not lib.delete("greeting", "class")


def test_add_checks_joints_against_the_body(lib, db):
    """The API checks what a file load checks: a movement's joints belong to its body."""
    from motive import super_movement
    from motive.movement import SimpleMovement
    from motive.notation.entries import MovementEntry
    from motive.timing import linear

    step = SimpleMovement(0.5, (1.0, 0.0, 0.0), linear(), 1.0)
    before = snapshot(db)
    with pytest.raises(LibraryError, match=r"movement 'elbowish': the default body .* has no joint 'rigth_elbow'; did you mean 'right_elbow'"):
        lib.add(MovementEntry("elbowish", super_movement({"rigth_elbow": [(0.0, step)]}, name="elbowish")))
    with pytest.raises(LibraryError, match="body 'stiff_right_shoulder' has no joint 'tail'"):
        lib.add(MovementEntry("tailish", super_movement({"tail": [(0.0, step)]}, name="tailish"), body="stiff_right_shoulder"))
    assert snapshot(db) == before
    assert lib.add(MovementEntry("elbowish", super_movement({"right_elbow": [(0.0, step)]}, name="elbowish"))).added


def test_schema_version_mismatch(lib, db):
    lib.close()
    before = snapshot(db)
    execute(db, "UPDATE motive_meta SET value = '99' WHERE key = 'schema_version'")
    changed = snapshot(db)
    with pytest.raises(SchemaError, match="newer motive .*version 99.*upgrade motive"):
        Library(db, create=True)
    assert snapshot(db) == changed != before
    execute(db, "UPDATE motive_meta SET value = '0' WHERE key = 'schema_version'")
    with pytest.raises(SchemaError, match="version 0, which no migration.*export.*motive db init"):
        Library(db)


def test_foreign_database_refused(db):
    execute(db, "CREATE TABLE stuff (x INTEGER)")
    with pytest.raises(SchemaError, match="not a motive library"):
        Library(db, create=True)
    assert snapshot(db) == {"stuff": []}


CHILD = textwrap.dedent("""
    import sys, time
    from motive.movement import SimpleMovement
    from motive.notation import MovementEntry
    from motive.store import Library
    import motive

    def gen():
        for i in range(100000):
            if i == 6000:
                print("MIDWAY", flush=True)
                time.sleep(60)
            yield MovementEntry(f"bulk_{i}", motive.super_movement({"neck": [SimpleMovement(0.1, (1.0, 0.0, 0.0), motive.linear(), 1.0)]}))

    lib = Library(sys.argv[1])
    entries = gen()
    # write in chunks inside one transaction: the generator is consumed as rows go in
    with lib._write() as s, s.begin():
        batch = []
        for e in entries:
            batch.append(e)
            if len(batch) == 1000:
                lib._add(s, batch, {}, None)
                s.flush()
                batch = []
""")


def test_sigkill_midway_leaves_db_as_before(lib, db, tmp_path):
    lib.close()
    before = snapshot(db)
    script = tmp_path / "child.py"
    script.write_text(CHILD)
    proc = subprocess.Popen([sys.executable, str(script), str(db)], stdout=subprocess.PIPE, text=True)
    try:
        line = proc.stdout.readline()
        assert line.strip() == "MIDWAY"
        if is_sqlite(db):
            wal = Path(str(sqlite_file(db)) + "-wal")
            assert wal.exists() and wal.stat().st_size > 0  # rows were written, uncommitted
        else:
            assert snapshot(db) == before  # 6000 rows written, none visible before commit
    finally:
        proc.send_signal(signal.SIGKILL)
        proc.wait()
    assert proc.returncode == -signal.SIGKILL
    assert snapshot(db) == before
    with Library(db) as again:  # the next command works
        assert again.counts()["movement"] == len(before["movements"])
        assert again.add(MovementEntry("after_kill", examples.salute())).added


def test_two_processes_at_once(lib, db, tmp_path):
    lib.close()
    for k in range(2):
        d = tmp_path / f"set{k}"
        d.mkdir()
        lines = [f'[movement.p{k}_{i}]\nneck = [{{angle = {0.1 + i * 1e-3}, axis = "x", interp = "linear", duration = 1}}]' for i in range(800)]
        (d / "m.toml").write_text("\n".join(lines) + "\n")
    env = {**os.environ, "MOTIVE_DB": db}
    cmd = [sys.executable, "-m", "motive.cli"]
    procs = [subprocess.Popen(cmd + ["db", "load", str(tmp_path / f"set{k}")], env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
             for k in range(2)]
    procs += [subprocess.Popen(cmd + ["query", "--admits", "nod_yes", "--json"], env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
              for _ in range(2)]
    outs = [p.communicate(timeout=120) for p in procs]
    for p, (out, err) in zip(procs, outs):
        assert p.returncode == 0, err
    assert json.loads(outs[2][0])["admitted_by"] == ["nod", "nod_yes"]
    with Library(db) as again:
        assert len(again.query("p0_")) == 800 and len(again.query("p1_")) == 800
