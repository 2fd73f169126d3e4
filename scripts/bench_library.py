"""Benchmark the movement library store: bulk load and the admits query.

Generates N movements (default 100,000; a mix of open and closed, on one to
three arm/head joints with one to three steps each), loads them into a fresh
SQLite file in one transaction, then times ``Library.admitting`` for a closed
movement against a full scan in Python (``stored.admits(m)`` over every
movement) and prints the SQLite query plan of the pre-filter. Then the same
on a PostgreSQL server when one answers (``--postgres URL``, default the
local one; a fresh schema, dropped afterwards): load rate, ``EXPLAIN`` of
the pre-filter (which must read the server's indexes) and the query time.

Targets: load >= 5,000 movements/s; admits >= 20x faster than the scan.

Usage::

    .venv/bin/python scripts/bench_library.py [--count 100000] [--db PATH] [--seed 0] [--postgres URL | --no-postgres]
"""

from __future__ import annotations

import argparse
import json
import statistics
import tempfile
import time
from pathlib import Path

import numpy as np
from sqlalchemy import text
from sqlalchemy.dialects import sqlite

from motive.movement import FREE, Range, SimpleMovement, Step, SuperMovement
from motive.notation import MovementEntry
from motive.store import Library
from motive.timing import LINEAR, Ease, interp

JOINTS = ["right_shoulder", "right_elbow", "right_wrist", "left_shoulder", "left_elbow", "left_wrist", "neck", "spine", "right_hip", "left_hip"]
AXES = [(-1.0, 0.0, 0.0), (1.0, 0.0, 0.0), (0.0, 0.0, -1.0), (0.0, 0.0, 1.0), (0.0, 1.0, 0.0), (0.0, -1.0, 0.0)]
INTERPS = [LINEAR, Ease("in_out"), Ease("in"), interp([10, 0, 0, -5, -5])]


def generate(count: int, seed: int) -> list[MovementEntry]:
    """``count`` movement entries, about half of them open."""
    rng = np.random.default_rng(seed)
    out = []
    for k in range(count):
        is_open = rng.random() < 0.5
        joints = rng.choice(len(JOINTS), size=int(rng.integers(1, 4)), replace=False)
        tracks = []
        for j in joints:
            steps = []
            for _ in range(int(rng.integers(1, 4))):
                a = float(rng.uniform(0.1, 3.0))
                ax = AXES[int(rng.integers(len(AXES)))]
                d = float(rng.uniform(0.3, 5.0))
                if is_open:
                    w = float(rng.uniform(0.1, 1.0))
                    sm = SimpleMovement(Range(max(0.0, a - w), a + w), ax, FREE if rng.random() < 0.7 else INTERPS[0],
                                        FREE if rng.random() < 0.5 else Range(d / 2, d * 2))
                    delay = FREE if rng.random() < 0.5 else 0.0
                else:
                    sm = SimpleMovement(a, ax, INTERPS[int(rng.integers(len(INTERPS)))], d)
                    delay = 0.0 if rng.random() < 0.7 else float(rng.uniform(0, 1))
                steps.append(Step(delay, sm))
            tracks.append((JOINTS[j], tuple(steps)))
        name = f"gen_{'open' if is_open else 'closed'}_{k:06d}"
        out.append(MovementEntry(name, SuperMovement(tuple(tracks), name)))
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--count", type=int, default=100_000)
    ap.add_argument("--db", help="SQLite file to create (default: a temporary one)")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--repeat", type=int, default=20, help="admits queries to time")
    ap.add_argument("--postgres", default="postgresql+psycopg://postgres@127.0.0.1:5432/test",
                    help="PostgreSQL server for the second half (default the local one)")
    ap.add_argument("--no-postgres", action="store_true", help="SQLite only")
    args = ap.parse_args()

    tmp = tempfile.TemporaryDirectory()
    path = Path(args.db) if args.db else Path(tmp.name) / "bench.db"
    if path.exists():
        raise SystemExit(f"{path} exists; give a new file")

    t0 = time.perf_counter()
    entries = generate(args.count, args.seed)
    # the probe: a closed member of some open movement, stored too
    opens = [e for e in entries if e.is_open]
    probe = opens[len(opens) // 2].movement.members(1, seed=1)[0].renamed("probe")
    entries.append(MovementEntry("probe", probe, "the closed movement the admits query looks for"))
    t_gen = time.perf_counter() - t0
    n_open = sum(e.is_open for e in entries)
    n_steps = sum(e.movement.step_count for e in entries)
    print(f"generated {len(entries):,} movements ({n_open:,} open, {len(entries) - n_open:,} closed, {n_steps:,} steps) in {t_gen:.1f} s")

    lib = Library(f"sqlite:///{path}", create=True)
    t0 = time.perf_counter()
    report = lib.add_all(entries)
    t_load = time.perf_counter() - t0
    rate = len(entries) / t_load
    print(f"load: {len(report.added):,} movements in {t_load:.2f} s = {rate:,.0f} movements/s "
          f"(one transaction; target >= 5,000/s: {'OK' if rate >= 5000 else 'MISSED'})")

    # the admits query
    stmt = lib.admits_statement(probe)
    compiled = stmt.compile(dialect=sqlite.dialect(paramstyle="named"))
    with lib.engine.connect() as conn:
        plan = conn.execute(text("EXPLAIN QUERY PLAN " + str(compiled)), compiled.params).all()
    print("query plan of the admits pre-filter (EXPLAIN QUERY PLAN):")
    for row in plan:
        print(f"  {row[-1]}")
    uses_index = any("USING INDEX" in r[-1] or "USING COVERING INDEX" in r[-1] for r in plan)
    print(f"  index used: {'yes' if uses_index else 'NO'}")

    with lib.engine.connect() as conn:
        n_candidates = len(conn.execute(stmt).all())
    times = []
    for _ in range(args.repeat):
        t0 = time.perf_counter()
        found = lib.admitting(probe)
        times.append(time.perf_counter() - t0)
    t_query = statistics.median(times)
    print(f"admits query: {len(found)} stored movement(s) admit the probe ({n_candidates} SQL candidates); "
          f"median {t_query * 1e3:.2f} ms over {args.repeat} runs")

    # full scans in Python, same run
    t0 = time.perf_counter()
    scan = [e for e in entries if isinstance(e.movement, SuperMovement) and e.movement.admits(probe)]
    t_scan_mem = time.perf_counter() - t0
    t0 = time.perf_counter()
    with lib.engine.connect() as conn:
        scan_db = []
        for (d,) in conn.execute(text("SELECT data FROM movements")):
            e = MovementEntry.from_dict(json.loads(d))
            if not e.is_simple and e.movement.admits(probe):
                scan_db.append(e)
    t_scan_db = time.perf_counter() - t0
    assert sorted(e.name for e in scan) == sorted(e.name for e in found) == sorted(e.name for e in scan_db), "scan and query disagree"
    print(f"full scan in Python over the values in memory: {t_scan_mem * 1e3:.1f} ms -> query is {t_scan_mem / t_query:,.0f}x faster "
          f"(target >= 20x: {'OK' if t_scan_mem / t_query >= 20 else 'MISSED'})")
    print(f"full scan in Python reading every stored row:  {t_scan_db * 1e3:.1f} ms -> query is {t_scan_db / t_query:,.0f}x faster")
    print(f"database file: {path.stat().st_size / 1e6:.1f} MB")
    lib.close()
    tmp.cleanup()
    if not args.no_postgres:
        postgres(args.postgres, entries, probe, sorted(e.name for e in found), args.repeat, t_scan_mem)


def postgres(admin: str, entries: list[MovementEntry], probe: SuperMovement, want: list[str], repeat: int, t_scan: float) -> None:
    """The load and the admits query on a fresh schema of a PostgreSQL server, with the server's plan."""
    import uuid
    from urllib.parse import quote

    from sqlalchemy import create_engine

    schema = f"motive_bench_{uuid.uuid4().hex[:8]}"
    try:
        eng = create_engine(admin, connect_args={"connect_timeout": 3})
        with eng.begin() as c:
            c.execute(text(f'CREATE SCHEMA "{schema}"'))
    except Exception as exc:  # noqa: BLE001 - no server is a reason to skip this half
        print(f"\nPostgreSQL: no server at {admin} ({str(exc).splitlines()[0]}); skipped")
        return
    try:
        url = f"{admin}{'&' if '?' in admin else '?'}options={quote(f'-csearch_path={schema}')}"
        print(f"\nPostgreSQL ({admin}, schema {schema}):")
        with Library(url, create=True) as lib:
            t0 = time.perf_counter()
            lib.add_all(entries)
            t_load = time.perf_counter() - t0
            print(f"load: {len(entries):,} movements in {t_load:.2f} s = {len(entries) / t_load:,.0f} movements/s (one transaction)")
            with lib.engine.begin() as c:
                c.exec_driver_sql("ANALYZE")
            plan, uses_index = lib.explain_admits(probe)
            print("query plan of the admits pre-filter (EXPLAIN; long filters cut):")
            for line in plan:
                print(f"  {line[:150]}{'...' if len(line) > 150 else ''}")
            print(f"  index used: {'yes' if uses_index else 'NO'}")
            times = []
            for _ in range(repeat):
                t0 = time.perf_counter()
                found = lib.admitting(probe)
                times.append(time.perf_counter() - t0)
            t_query = statistics.median(times)
            assert sorted(e.name for e in found) == want, "PostgreSQL and SQLite disagree"
            print(f"admits query: {len(found)} found, median {t_query * 1e3:.2f} ms over {repeat} runs; "
                  f"{t_scan / t_query:,.0f}x the in-memory scan")
    finally:
        with eng.begin() as c:
            c.execute(text(f'DROP SCHEMA "{schema}" CASCADE'))
        eng.dispose()


if __name__ == "__main__":
    main()
