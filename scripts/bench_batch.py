#!/usr/bin/env python3
"""Benchmark ``motive batch``: clips per second on 1 and 2 local workers and a Dask local cluster, in one run.

On the development clips (default ``../shared/data/bandai-dev`` beside the
repository), runs ``batch classify`` (read + retarget + fit + classify each
clip) three times into fresh JSONL files: 1 local worker (the baseline), 2
local workers, and a ``distributed.LocalCluster`` of 2 worker processes
(startup excluded, as a standing cluster's would be). Then ``batch import
--store`` on 1 worker into a fresh SQLite file (and a PostgreSQL schema when
a server answers) for the time per clip and the database bytes per clip.
Prints ratios against the 1-worker run and the arithmetic for a corpus of
``--corpus`` clips (default 100,000).

Target: 2 local workers >= 1.8x one (on an idle machine with 2 free cores).

    .venv/bin/python scripts/bench_batch.py [DIR] [--limit N] [--corpus 100000] [--no-dask] [--postgres URL]
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
import uuid
from pathlib import Path
from urllib.parse import quote

REPO = Path(__file__).resolve().parents[1]
DEFAULT_DIR = REPO.parent / "shared" / "data" / "bandai-dev"


def cpu_seconds() -> tuple[float, float] | None:
    """(busy CPU seconds of the whole machine, CPU seconds of this process and its reaped children); Linux only."""
    try:
        with open("/proc/stat") as fh:
            v = [int(x) for x in fh.readline().split()[1:9]]
    except OSError:
        return None
    import resource

    tck = os.sysconf("SC_CLK_TCK")
    me, kids = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
    return (sum(v) - v[3] - v[4]) / tck, me.ru_utime + me.ru_stime + kids.ru_utime + kids.ru_stime


def timed(label: str, fn) -> tuple[float, object]:
    """Run ``fn`` (a batch), print clips/s, and how many cores other processes took meanwhile (the load)."""
    c0 = cpu_seconds()
    t0 = time.perf_counter()
    rep = fn()
    dt = time.perf_counter() - t0
    c1 = cpu_seconds()
    load = ""
    if c0 and c1:
        others = max(0.0, (c1[0] - c0[0]) - (c1[1] - c0[1])) / dt
        load = f"; other processes used {others:.1f} of {os.cpu_count()} cores"
    print(f"  {label:<34} {rep.processed:>4} clips in {dt:6.1f} s = {rep.processed / dt:6.2f} clips/s  "
          f"({rep.ok} ok, {len(rep.failed)} failed{load})")
    return dt, rep


def pg_bytes(admin: str, schema: str) -> int:
    from sqlalchemy import create_engine, text

    eng = create_engine(admin)
    try:
        with eng.connect() as c:
            return int(c.execute(text("SELECT COALESCE(SUM(pg_total_relation_size(quote_ident(schemaname) || '.' || quote_ident(tablename))), 0) "
                                      "FROM pg_tables WHERE schemaname = :s"), {"s": schema}).scalar())
    finally:
        eng.dispose()


def write_lock_ms(clips, url: str) -> float:
    """Median ms one clip's store transaction takes once its JSON is made (the part serialised by the write lock)."""
    import statistics

    from motive.batch import Job, _import
    from motive.mocap import load_capture
    from motive.store import Library
    from motive.store.library import _dumps

    held = []
    with Library(url, create=True) as lib:
        for i, f in enumerate(clips):
            _, entries = _import(Job("import", str(f), f"h{i}", {}), load_capture(f, report=True))
            t0 = time.perf_counter()
            dumps = [_dumps(e) for e in entries]
            t1 = time.perf_counter()
            lib.record_clip("import", f"h{i}", str(f), ok=True, entries=entries)
            held.append(time.perf_counter() - t1 - (t1 - t0))  # record_clip makes the JSON again before the lock
        del dumps
    return statistics.median(held) * 1e3


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("folder", nargs="?", type=Path, default=DEFAULT_DIR)
    ap.add_argument("--limit", type=int, default=None, help="only the first N clips (sorted by path)")
    ap.add_argument("--corpus", type=int, default=100_000, help="clips of the corpus to plan for (default 100,000)")
    ap.add_argument("--no-dask", action="store_true", help="skip the Dask local cluster")
    ap.add_argument("--postgres", default=os.environ.get("MOTIVE_TEST_POSTGRES", "postgresql+psycopg://postgres@127.0.0.1:5432/test"),
                    help="server for the PostgreSQL size measurement (skipped when none answers)")
    a = ap.parse_args()
    if not a.folder.is_dir():
        raise SystemExit(f"bench_batch: {a.folder}: no such folder (the development clips)")
    from motive.batch import find_clips, run_batch

    clips = find_clips([a.folder])[: a.limit]
    mb = sum(f.stat().st_size for f in clips) / 1e6
    print(f"{len(clips)} clips ({mb:.1f} MB of BVH) from {a.folder}; {os.cpu_count()} cores; load average {os.getloadavg()[0]:.1f}")
    opts = {"classes": str(REPO / "library")}
    tmp = tempfile.TemporaryDirectory()
    d = Path(tmp.name)
    from motive.batch import _preload

    _preload("classify", opts["classes"])  # imports and the classifier, before any timing (the forked workers inherit them)
    print("batch classify:")
    t1, r1 = timed("1 local worker (baseline)", lambda: run_batch("classify", clips, jsonl=d / "w1.jsonl", workers=1, options=opts, progress=False))
    t2, r2 = timed("2 local workers", lambda: run_batch("classify", clips, jsonl=d / "w2.jsonl", workers=2, options=opts, progress=False))
    print(f"  2 workers / 1 worker: {t1 / t2:.2f}x (target >= 1.8x: {'OK' if t1 / t2 >= 1.8 else 'MISSED'}; "
          "it needs 2 idle cores: see what other processes used)")
    if not a.no_dask:
        try:
            import distributed
        except ImportError:
            print("  Dask: not installed (pip install 'motive[dask]'); skipped")
        else:
            t0 = time.perf_counter()
            with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None,
                                          silence_logs=50) as cluster:
                run_batch("classify", clips[:4], jsonl=d / "warm.jsonl", scheduler=cluster.scheduler_address, options=opts, progress=False)
                start = time.perf_counter() - t0  # a standing cluster has imported motive and built the classifier
                td, rd = timed("Dask LocalCluster, 2 processes", lambda: run_batch(
                    "classify", clips, jsonl=d / "dask.jsonl", scheduler=cluster.scheduler_address, options=opts, progress=False))
            print(f"  Dask / 1 worker: {t1 / td:.2f}x (cluster start and a 4-clip warm-up {start:.1f} s, not counted)")
    print("batch import (1 local worker; the worker writes each clip's entries in one transaction):")
    tj, rj = timed("JSONL only (no store)", lambda: run_batch("import", clips, jsonl=d / "imp.jsonl", workers=1, progress=False))
    ti, ri = timed("--store SQLite", lambda: run_batch("import", clips, store=f"sqlite:///{d / 'lib.db'}", workers=1, progress=False))
    per_import_tx = max(ti - tj, 0.0) / max(ri.processed, 1)
    print(f"  storing, per clip: {per_import_tx * 1e3:.1f} ms (the difference)")
    lock_ms = write_lock_ms(clips[:10], f"sqlite:///{d / 'lock.db'}")
    print(f"  write lock held per clip (SQLite): {lock_ms:.1f} ms -> at most {1e3 / lock_ms:.0f} clips/s into one library, whatever the workers")
    sqlite_bytes = (d / "lib.db").stat().st_size + sum(p.stat().st_size for p in d.glob("lib.db-*"))
    print(f"  SQLite file: {sqlite_bytes / 1e6:.1f} MB = {sqlite_bytes / max(ri.ok, 1) / 1e3:.0f} kB per clip")
    pg_per_clip = None
    try:
        from sqlalchemy import create_engine, text

        eng = create_engine(a.postgres, connect_args={"connect_timeout": 3})
        schema = f"motive_bench_{uuid.uuid4().hex[:8]}"
        with eng.begin() as c:
            c.execute(text(f'CREATE SCHEMA "{schema}"'))
    except Exception as exc:  # noqa: BLE001
        print(f"  PostgreSQL: no server at {a.postgres} ({str(exc).splitlines()[0]}); skipped")
    else:
        try:
            url = f"{a.postgres}{'&' if '?' in a.postgres else '?'}options={quote(f'-csearch_path={schema}')}"
            tp, rp = timed("--store PostgreSQL", lambda: run_batch("import", clips, store=url, workers=1, progress=False))
            print(f"  storing, per clip: {max(tp - tj, 0.0) / max(rp.processed, 1) * 1e3:.1f} ms (the difference)")
            size = pg_bytes(a.postgres, schema)
            pg_per_clip = size / max(rp.ok, 1)
            print(f"  PostgreSQL schema: {size / 1e6:.1f} MB = {pg_per_clip / 1e3:.0f} kB per clip (tables and indexes)")
        finally:
            with eng.begin() as c:
                c.execute(text(f'DROP SCHEMA "{schema}" CASCADE'))
            eng.dispose()
    n = a.corpus
    per_clip = t1 / max(r1.processed, 1)
    per_import = tj / max(rj.processed, 1)
    print(f"\non paper, {n:,} clips like these (measured above, this machine, this load):")
    print(f"  classify: {per_clip * 1e3:.0f} ms per clip per worker -> {n * per_clip / 3600:.1f} worker-hours; "
          f"an hour's run needs {n * per_clip / 3600 / 0.9:.0f} workers at 90% efficiency")
    print(f"  import: {per_import * 1e3:.0f} ms per clip per worker (+ {per_import_tx * 1e3:.0f} ms to store) -> {n * per_import / 3600:.1f} worker-hours; "
          f"database {n * sqlite_bytes / max(ri.ok, 1) / 1e9:.1f} GB on SQLite"
          + (f", {n * pg_per_clip / 1e9:.1f} GB on PostgreSQL" if pg_per_clip else ""))
    print(f"  an hour's run: {n / 3600:.0f} results/s for the client to hash and write; the write lock held "
          f"{n / 3600 * lock_ms / 1e3:.2f} s per second ({lock_ms:.1f} ms a clip, SQLite); "
          f"BVH input {n * mb / max(len(clips), 1) / 1e3:.1f} GB for the workers to read")
    tmp.cleanup()
    return 0


if __name__ == "__main__":
    sys.exit(main())
