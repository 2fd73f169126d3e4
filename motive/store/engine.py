"""Database URLs and engines: the default SQLite file, WAL, busy timeout, eager write locks; PostgreSQL.

Writers never run at the same time on one library: on SQLite a writing
transaction starts with ``BEGIN IMMEDIATE``; on PostgreSQL it starts by
taking a transaction-scoped advisory lock (:data:`WRITE_LOCK_KEY` and the schema), which the
server releases at commit, rollback, or when the connection dies (a killed
process, a terminated backend). Readers on PostgreSQL run at ``REPEATABLE
READ``, so every read sees one snapshot: the library entirely before or
entirely after a concurrent load. Writers run at ``READ COMMITTED``, so
after waiting for the lock they see what the previous writer committed.
"""

from __future__ import annotations

import os
from pathlib import Path

from sqlalchemy import Engine, create_engine, event
from sqlalchemy.engine import make_url

from .._dburl import default_url, resolve_url

__all__ = ["default_url", "resolve_url", "describe_url", "make_engine", "BUSY_TIMEOUT_MS", "WRITE_LOCK_KEY", "MissingDriverError", "is_postgres"]

#: How long (ms) an SQLite connection waits for another process's lock.
BUSY_TIMEOUT_MS = 30_000

#: First key of the PostgreSQL advisory lock (``pg_advisory_xact_lock(key, hashtext(current_schema()))``)
#: that serialises the writers of one library (one schema of one database).
WRITE_LOCK_KEY = 0x6D6F7469  # "moti"

#: Extra to install for each database driver SQLAlchemy may ask for.
_EXTRAS = {"psycopg": "postgres", "psycopg2": "postgres"}


class MissingDriverError(ImportError):
    """The database driver of a URL is not installed; the message names the extra that brings it."""


def is_postgres(engine_or_url: Engine | str) -> bool:
    """Whether an engine or URL is a PostgreSQL database."""
    u = engine_or_url.url if isinstance(engine_or_url, Engine) else make_url(engine_or_url)
    return u.get_backend_name() == "postgresql"


def _is_wal(path: Path) -> bool:
    """Whether the SQLite file at ``path`` is in WAL mode (its header's read and write versions are 2)."""
    try:
        with path.open("rb") as f:
            head = f.read(20)
    except OSError:
        return False
    return len(head) == 20 and head[:16] == b"SQLite format 3\x00" and head[18] == 2 and head[19] == 2


def describe_url(url: str) -> str:
    """Where ``url`` points, for messages: the SQLite file, else the URL with any password hidden."""
    try:
        u = make_url(url)
    except Exception:  # noqa: BLE001 - an unparsable URL: say only its scheme
        return url.split("://", 1)[0] + "://..."
    if u.get_backend_name() == "sqlite" and u.database and u.database != ":memory:":
        return str(Path(u.database).expanduser())
    return u.render_as_string(hide_password=True)


def make_engine(url: str, *, readonly: bool = False) -> Engine:
    """An engine for ``url``.

    With ``readonly`` an SQLite file is opened as an SQLite URI that never creates
    it, and the journal mode is left as it is: ``file:...?mode=ro``, so that a
    foreign file is refused unchanged and a library in a folder the user cannot
    write is still read; a library already in WAL mode that the user may write
    is opened ``mode=rw`` (nothing is written through it: :class:`~motive.store.Library`
    refuses writes) so that closing the last reader checkpoints and removes the
    ``-wal`` and ``-shm`` files, as before. PostgreSQL connections are the same
    either way (the server decides who may write).

    SQLite files: WAL, busy timeout, foreign keys, real transactions.
    pysqlite's own transaction handling is switched off (the SQLAlchemy
    recipe) so that SQLAlchemy's ``BEGIN`` starts every transaction; an
    engine derived with ``execution_options(motive_write=True)`` starts with
    ``BEGIN IMMEDIATE`` and so takes the write lock before reading, which is
    what lets two writers queue behind the busy timeout instead of failing.

    PostgreSQL: reads at ``REPEATABLE READ``; a ``motive_write`` transaction
    runs at ``READ COMMITTED`` and first waits for the advisory write lock.

    Raises
    ------
    MissingDriverError
        The URL's driver is not installed (``pip install 'motive[postgres]'``).
    """
    u = make_url(url)
    backend = u.get_backend_name()
    is_sqlite = backend == "sqlite"
    is_file = is_sqlite and bool(u.database) and u.database != ":memory:"
    readonly = readonly and is_file
    if is_file and not readonly:
        Path(u.database).expanduser().parent.mkdir(parents=True, exist_ok=True)
    kwargs: dict = {}
    if readonly:
        import sqlite3  # noqa: PLC0415
        from urllib.parse import quote  # noqa: PLC0415

        path = Path(u.database).expanduser().resolve()
        # read-only (mode=ro), except a WAL library we may write: its reader opens it read-write (mode=rw never
        # creates a file) without writing, so that closing it checkpoints and removes the -wal and -shm files
        # as every reader of it did before, instead of leaving them beside it
        wal = _is_wal(path)
        mode = "rw" if wal and os.access(path, os.W_OK) and os.access(path.parent, os.W_OK) else "ro"
        # a WAL library in a folder nobody may write, closed cleanly (no -shm file): SQLite cannot make the
        # shared-memory file a WAL reader needs, and no writer can make the -wal file it would write through,
        # so the file cannot change while it is read: it is opened as immutable (no locks, no -shm)
        # (a -wal file left with frames in it holds committed changes that immutable would ignore: not frozen)
        log = path.with_name(path.name + "-wal")
        frozen = (wal and mode == "ro" and not os.access(path.parent, os.W_OK)
                  and not path.with_name(path.name + "-shm").exists() and (not log.exists() or log.stat().st_size == 0))
        uri = f"file:{quote(str(path))}?mode={mode}" + ("&immutable=1" if frozen else "")

        def _connect_ro() -> sqlite3.Connection:
            return sqlite3.connect(uri, uri=True, timeout=BUSY_TIMEOUT_MS / 1000, check_same_thread=False)

        kwargs["creator"] = _connect_ro
    elif is_sqlite:
        kwargs["connect_args"] = {"timeout": BUSY_TIMEOUT_MS / 1000}
    elif backend == "postgresql":
        kwargs["isolation_level"] = "REPEATABLE READ"
        kwargs["pool_pre_ping"] = True
    try:
        engine = create_engine(url, **kwargs)
    except ImportError as exc:
        driver = (exc.name or str(exc)).split(".")[0]
        extra = _EXTRAS.get(driver) or _EXTRAS.get(u.get_driver_name())
        hint = f"install it with: pip install 'motive[{extra}]'" if extra else "install that driver"
        raise MissingDriverError(f"the {backend} driver {u.get_driver_name()!r} of {u.render_as_string(hide_password=True)} "
                                 f"is not installed ({exc}); {hint}") from exc
    if is_sqlite:

        @event.listens_for(engine, "connect")
        def _on_connect(dbapi_conn, _record) -> None:  # pragma: no cover - exercised through every test
            dbapi_conn.isolation_level = None
            cur = dbapi_conn.cursor()
            if not readonly:  # a reader changes nothing, not even the journal mode
                cur.execute("PRAGMA journal_mode=WAL")
            cur.execute(f"PRAGMA busy_timeout={int(BUSY_TIMEOUT_MS)}")
            cur.execute("PRAGMA foreign_keys=ON")
            if not readonly:
                cur.execute("PRAGMA synchronous=NORMAL")
            cur.close()

        @event.listens_for(engine, "begin")
        def _on_begin(conn) -> None:
            immediate = conn.get_execution_options().get("motive_write", False)
            conn.exec_driver_sql("BEGIN IMMEDIATE" if immediate else "BEGIN")

    elif backend == "postgresql":

        @event.listens_for(engine, "begin")
        def _on_begin_pg(conn) -> None:
            if conn.get_execution_options().get("motive_write", False):
                conn.exec_driver_sql(f"SELECT pg_advisory_xact_lock({WRITE_LOCK_KEY}, hashtext(current_schema()))")

    return engine


def writer(engine: Engine) -> Engine:
    """The engine whose transactions take the write lock first (see the module docstring)."""
    opts: dict = {"motive_write": True}
    if is_postgres(engine):
        opts["isolation_level"] = "READ COMMITTED"
    return engine.execution_options(**opts)
