"""The store on a PostgreSQL server: the missing driver, concurrency, kills, dropped connections, the admits plan.

Each test uses a fresh schema of the server named by ``$MOTIVE_TEST_POSTGRES``
(default the local one) and skips with the reason when none answers; the
missing-driver test needs no server.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest
from sqlalchemy import text

from motive.cli import main
from motive.store import Library, MissingDriverError

from _store_backends import PostgresSchema, snapshot

LIBRARY = Path(__file__).resolve().parents[1] / "library"
CLI = [sys.executable, "-m", "motive.cli"]


def test_missing_driver_names_the_extra(monkeypatch, capsys):
    monkeypatch.setitem(sys.modules, "psycopg", None)  # import psycopg now raises ImportError
    with pytest.raises(MissingDriverError, match=r"pip install 'motive\[postgres\]'"):
        Library("postgresql+psycopg://postgres@127.0.0.1:5432/test")
    monkeypatch.setenv("MOTIVE_DB", "postgresql://postgres@127.0.0.1:5432/test")  # no driver named: psycopg 3
    assert main(["db", "info"]) == 1
    err = capsys.readouterr().err
    assert "motive[postgres]" in err and len(err.strip().splitlines()) == 1


@pytest.fixture
def pg(request):
    s = PostgresSchema()
    request.addfinalizer(s.drop)
    with Library(s.url, create=True) as lib:
        lib.load([LIBRARY])
    return s


def write_set(folder: Path, k: int, n: int) -> None:
    """``n`` movements ``p{k}_i`` and one class ``set_{k}`` naming them, in one library file."""
    folder.mkdir()
    lines = [f'[movement.p{k}_{i}]\nneck = [{{angle = {0.1 + i * 1e-3}, axis = "x", interp = "linear", duration = 1}}]' for i in range(n)]
    lines.append(f'[class.set_{k}]\nexemplars = [{", ".join(repr(f"p{k}_{i}").replace(chr(39), chr(34)) for i in range(3))}]')
    (folder / "m.toml").write_text("\n".join(lines) + "\n")


READER = textwrap.dedent("""
    import json, sys, time
    from motive.store import Library
    url, n, base_m, base_c, seconds = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), int(sys.argv[4]), float(sys.argv[5])
    seen = set()
    end = time.time() + seconds
    with Library(url) as lib:
        while time.time() < end and 4 not in seen:  # until every load is seen, or the time is up
            c = lib.counts()  # several SELECTs in one transaction: one snapshot
            loads_m, rest_m = divmod(c["movement"] - base_m, n)
            if rest_m or c["class"] - base_c != loads_m:
                print(json.dumps({"torn": c}), flush=True)
                sys.exit(3)
            seen.add(loads_m)
    print(json.dumps({"seen": sorted(seen)}), flush=True)
""")


def test_four_loaders_four_readers(pg, tmp_path):
    n = 150
    for k in range(4):
        write_set(tmp_path / f"set{k}", k, n)
    with Library(pg.url) as lib:
        base = lib.counts()
    reader = tmp_path / "reader.py"
    reader.write_text(READER)
    env = {**os.environ, "MOTIVE_DB": pg.url}
    readers = [subprocess.Popen([sys.executable, str(reader), pg.url, str(n), str(base["movement"]), str(base["class"]), "90"],
                                env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True) for _ in range(2)]
    queries = [subprocess.Popen(CLI + ["query", "--admits", "nod_yes", "--json"], env=env, stdout=subprocess.PIPE,
                                stderr=subprocess.PIPE, text=True) for _ in range(2)]
    loaders = [subprocess.Popen(CLI + ["db", "load", str(tmp_path / f"set{k}")], env=env, stdout=subprocess.PIPE,
                                stderr=subprocess.PIPE, text=True) for k in range(4)]
    procs = readers + queries + loaders
    outs = [p.communicate(timeout=180) for p in procs]  # a deadlock would time out here
    for p, (out, err) in zip(procs, outs):
        assert p.returncode == 0, (out, err)
    for out, _ in outs[:2]:
        assert "torn" not in out
    for out, _ in outs[2:4]:
        assert json.loads(out)["admitted_by"] == ["nod", "nod_yes"]
    with Library(pg.url) as lib:
        c = lib.counts()
        assert c["movement"] == base["movement"] + 4 * n and c["class"] == base["class"] + 4
        assert all(len(lib.query(f"p{k}_")) == n for k in range(4))


HOLDER = textwrap.dedent("""
    import sys, time
    import motive
    from motive.movement import SimpleMovement
    from motive.notation import MovementEntry
    from motive.store import Library

    lib = Library(sys.argv[1])
    with lib._write() as s, s.begin():  # the write lock, then rows, then a stop before commit
        batch = [MovementEntry(f"held_{i}", motive.super_movement({"neck": [SimpleMovement(0.1, (1.0, 0.0, 0.0), motive.linear(), 1.0)]}))
                 for i in range(500)]
        lib._add(s, batch, {}, None)
        s.flush()
        print("MIDWAY", flush=True)
        time.sleep(120)
""")


def test_sigkilled_load_releases_the_library(pg, tmp_path):
    before = snapshot(pg.url)
    holder = tmp_path / "holder.py"
    holder.write_text(HOLDER)
    write_set(tmp_path / "set0", 0, 50)
    env = {**os.environ, "MOTIVE_DB": pg.url}
    h = subprocess.Popen([sys.executable, str(holder), pg.url], stdout=subprocess.PIPE, text=True)
    try:
        assert h.stdout.readline().strip() == "MIDWAY"
        # a second loader queues behind the held write lock; readers still answer, with the old library
        waiting = subprocess.Popen(CLI + ["db", "load", str(tmp_path / "set0"), "--json"], env=env, stdout=subprocess.PIPE,
                                   stderr=subprocess.PIPE, text=True)
        q = subprocess.run(CLI + ["query", "--admits", "nod_yes", "--json"], env=env, capture_output=True, text=True, timeout=60)
        assert q.returncode == 0 and json.loads(q.stdout)["admitted_by"] == ["nod", "nod_yes"]
        time.sleep(0.5)
        assert waiting.poll() is None and snapshot(pg.url) == before
    finally:
        h.send_signal(signal.SIGKILL)
        h.wait()
    out, err = waiting.communicate(timeout=60)  # the server rolled the killed one back and released its lock
    assert waiting.returncode == 0, err
    assert json.loads(out)["added"] == 51
    after = snapshot(pg.url)
    assert not any(r[1].startswith("held_") for r in after["movements"])
    assert len(after["movements"]) == len(before["movements"]) + 50


def _writer_pid(admin, schema: str) -> int | None:
    with admin.connect() as c:
        return c.execute(text("SELECT a.pid FROM pg_locks l JOIN pg_stat_activity a ON a.pid = l.pid "
                              "WHERE l.locktype = 'advisory' AND l.granted AND a.application_name = :s"), {"s": schema}).scalar()


def test_connection_dropped_mid_transaction(pg, tmp_path):
    before = snapshot(pg.url)
    holder = tmp_path / "holder.py"
    holder.write_text(HOLDER)
    h = subprocess.Popen([sys.executable, str(holder), pg.url], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    assert h.stdout.readline().strip() == "MIDWAY"
    env = {**os.environ, "MOTIVE_DB": pg.url}
    write_set(tmp_path / "set0", 0, 20)
    loader = subprocess.Popen(CLI + ["db", "load", str(tmp_path / "set0")], env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        # the loader waits for the lock inside its transaction; drop its connection there
        deadline = time.time() + 30
        pid = None
        while time.time() < deadline and pid is None:
            with pg.admin.connect() as c:
                pid = c.execute(text("SELECT pid FROM pg_stat_activity WHERE application_name = :s AND wait_event_type = 'Lock'"),
                                {"s": pg.schema}).scalar()
            time.sleep(0.1)
        assert pid is not None
        with pg.admin.connect() as c:
            assert c.execute(text("SELECT pg_terminate_backend(:p)"), {"p": pid}).scalar()
        out, err = loader.communicate(timeout=60)
        assert loader.returncode == 1
        assert err.startswith("motive: database error") and "terminat" in err and len(err.strip().splitlines()) == 1
        # and the holder's own connection, with 500 movements written, dropped too
        holder_pid = _writer_pid(pg.admin, pg.schema)
        with pg.admin.connect() as c:
            assert c.execute(text("SELECT pg_terminate_backend(:p)"), {"p": holder_pid}).scalar()
    finally:
        h.kill()
        h.wait()
    time.sleep(0.2)
    assert snapshot(pg.url) == before  # entirely the old library
    r = subprocess.run(CLI + ["db", "load", str(tmp_path / "set0"), "--json"], env=env, capture_output=True, text=True, timeout=60)
    assert r.returncode == 0 and json.loads(r.stdout)["added"] == 21


def test_admits_uses_the_server_index(pg):
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "scripts"))
    try:
        from bench_library import generate
    finally:
        sys.path.pop(0)
    entries = generate(3000, 0)
    probe = [e for e in entries if e.is_open][700].movement.members(1, seed=1)[0].renamed("probe")
    with Library(pg.url) as lib:
        lib.add_all(entries)
        with lib.engine.begin() as c:
            c.exec_driver_sql("ANALYZE")
        plan, uses_index = lib.explain_admits(probe)
        assert uses_index, "\n".join(plan)
        assert any("ix_movements_shape" in x or "ix_steps_bounds" in x for x in plan)
        found = {e.name for e in lib.admitting(probe)}
    want = {e.name for e in entries if e.movement.admits(probe)}
    assert found == want and found


def test_schema_per_url_isolates_libraries(pg):
    other = PostgresSchema()
    try:
        with Library(other.url, create=True) as lib:
            assert lib.counts()["movement"] == 0
        with Library(pg.url) as lib:
            assert lib.counts()["movement"] > 0
    finally:
        other.drop()
