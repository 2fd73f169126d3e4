"""Database URLs and engines: the default SQLite file, WAL, busy timeout, eager write locks."""

from __future__ import annotations

import os
from pathlib import Path

from sqlalchemy import Engine, create_engine, event
from sqlalchemy.engine import make_url

__all__ = ["default_url", "resolve_url", "make_engine", "BUSY_TIMEOUT_MS"]

#: How long (ms) an SQLite connection waits for another process's lock.
BUSY_TIMEOUT_MS = 30_000


def default_url() -> str:
    """``sqlite:///`` + ``library.db`` in the user's data folder for motive.

    The folder is :func:`platformdirs.user_data_dir`: on Linux
    ``$XDG_DATA_HOME/motive`` (default ``~/.local/share/motive``), on macOS
    ``~/Library/Application Support/motive``, on Windows
    ``%LOCALAPPDATA%\\motive``.
    """
    from platformdirs import user_data_dir  # noqa: PLC0415

    return f"sqlite:///{Path(user_data_dir('motive', appauthor=False)) / 'library.db'}"


def resolve_url(url: str | None = None) -> str:
    """The URL to use: ``url``, else ``$MOTIVE_DB``, else :func:`default_url`.

    A bare path (no ``://``) is taken as an SQLite file.
    """
    url = url or os.environ.get("MOTIVE_DB") or default_url()
    if "://" not in url:
        url = f"sqlite:///{Path(url).expanduser()}"
    return url


def make_engine(url: str) -> Engine:
    """An engine for ``url``; for SQLite files: WAL, busy timeout, foreign keys, real transactions.

    pysqlite's own transaction handling is switched off (the SQLAlchemy
    recipe) so that SQLAlchemy's ``BEGIN`` starts every transaction; an
    engine derived with ``execution_options(motive_write=True)`` starts with
    ``BEGIN IMMEDIATE`` and so takes the write lock before reading, which is
    what lets two writers queue behind the busy timeout instead of failing.
    """
    u = make_url(url)
    is_sqlite = u.get_backend_name() == "sqlite"
    if is_sqlite and u.database and u.database != ":memory:":
        Path(u.database).expanduser().parent.mkdir(parents=True, exist_ok=True)
    kwargs = {"connect_args": {"timeout": BUSY_TIMEOUT_MS / 1000}} if is_sqlite else {}
    engine = create_engine(url, **kwargs)
    if is_sqlite:

        @event.listens_for(engine, "connect")
        def _on_connect(dbapi_conn, _record) -> None:  # pragma: no cover - exercised through every test
            dbapi_conn.isolation_level = None
            cur = dbapi_conn.cursor()
            cur.execute("PRAGMA journal_mode=WAL")
            cur.execute(f"PRAGMA busy_timeout={int(BUSY_TIMEOUT_MS)}")
            cur.execute("PRAGMA foreign_keys=ON")
            cur.execute("PRAGMA synchronous=NORMAL")
            cur.close()

        @event.listens_for(engine, "begin")
        def _on_begin(conn) -> None:
            immediate = conn.get_execution_options().get("motive_write", False)
            conn.exec_driver_sql("BEGIN IMMEDIATE" if immediate else "BEGIN")

    return engine
