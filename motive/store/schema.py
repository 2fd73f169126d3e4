"""Which schema a library database has, creating it, and bringing an older one up to date (Alembic).

Two records say what layout a database has: ``motive_meta.schema_version``
(the number this code checks, :data:`~motive.store.models.SCHEMA_VERSION`)
and Alembic's ``alembic_version`` (the migration that made it, one revision
per schema version, :data:`REVISIONS`). Libraries written before Alembic
came in have only the first; :func:`upgrade` stamps them with the revision of
their version and then migrates.

A database is never changed by opening it: an older library is refused with
the command that upgrades it, a newer one (a version or revision this code
does not know) with the advice to upgrade motive.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

from sqlalchemy import Connection, inspect, insert, select, text

from .._dburl import CREATE_HINT
from .engine import make_engine, writer
from .models import SCHEMA_VERSION, Base, MetaRow

__all__ = ["SchemaError", "SchemaState", "REVISIONS", "HEAD", "read_state", "check_state", "create", "upgrade"]

#: Alembic revision that makes each schema version.
REVISIONS = {1: "0001", 2: "0002", 3: "0003"}
#: The revision of this code's schema version.
HEAD = REVISIONS[SCHEMA_VERSION]
_MIGRATIONS = Path(__file__).resolve().parent / "migrations"


class SchemaError(RuntimeError):
    """The database has another schema version (or is not a motive library)."""


@dataclass(frozen=True)
class SchemaState:
    """What a database holds: its tables, ``motive_meta.schema_version`` (raw text) and Alembic revision."""

    tables: frozenset[str]
    version: str | None
    revision: str | None

    @property
    def empty(self) -> bool:
        return not self.tables

    @property
    def is_library(self) -> bool:
        return MetaRow.__tablename__ in self.tables


def read_state(conn: Connection) -> SchemaState:
    """The :class:`SchemaState` of the database behind ``conn`` (reads only)."""
    tables = frozenset(inspect(conn).get_table_names())
    version = revision = None
    if MetaRow.__tablename__ in tables:
        version = conn.execute(select(MetaRow.value).where(MetaRow.key == "schema_version")).scalar()
    if "alembic_version" in tables:
        revision = conn.execute(text("SELECT version_num FROM alembic_version")).scalar()
    return SchemaState(tables, version, revision)


def _newer(location: str, what: str) -> SchemaError:
    return SchemaError(f"{location} was written by a newer motive ({what}); this motive reads library schema version "
                       f"{SCHEMA_VERSION} and left it unchanged: upgrade motive (pip install -U motive) to read it")


def check_state(state: SchemaState, location: str) -> int:
    """The schema version of a library this code can read as it is, else :class:`SchemaError` saying what to do."""
    if not state.is_library:
        raise SchemaError(f"{location} is not a motive library (it has tables {', '.join(sorted(state.tables))} but no "
                          "motive_meta); use another --db")
    try:
        version = int(state.version)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise SchemaError(f"{location}: motive_meta has no valid schema_version ({state.version!r}); it is not a library "
                          "this motive can read") from None
    known = set(REVISIONS.values())
    if version > SCHEMA_VERSION or (state.revision is not None and state.revision not in known):
        raise _newer(location, f"library schema version {version}, migration {state.revision or 'unknown'}")
    if version not in REVISIONS:
        raise SchemaError(f"{location} has library schema version {version}, which no migration of this motive knows; it was "
                          "left unchanged. Export it with the motive version that wrote it (`motive export DIR`), then "
                          "`motive db init` and `motive db load DIR` into a new database")
    if version < SCHEMA_VERSION:
        raise SchemaError(f"{location} has library schema version {version}, older than this motive's {SCHEMA_VERSION}; "
                          f"it was left unchanged. Bring it up to date with `motive db upgrade --db {location}` "
                          "(every user of a shared library then needs this motive or newer)")
    return version


def _config(conn: Connection):
    from alembic.config import Config  # noqa: PLC0415 - Alembic only when creating or migrating

    cfg = Config()
    cfg.set_main_option("script_location", str(_MIGRATIONS))
    cfg.attributes["connection"] = conn
    return cfg


@lru_cache(maxsize=1)
def _scripts():
    from alembic.script import ScriptDirectory  # noqa: PLC0415

    return ScriptDirectory(str(_MIGRATIONS))


def create(conn: Connection) -> None:
    """Create this code's tables in an empty database and stamp them with :data:`HEAD`, inside ``conn``'s transaction."""
    from alembic.runtime.migration import MigrationContext  # noqa: PLC0415

    Base.metadata.create_all(conn, checkfirst=True)
    conn.execute(insert(MetaRow), [{"key": "schema_version", "value": str(SCHEMA_VERSION)}])
    MigrationContext.configure(conn).stamp(_scripts(), HEAD)


def upgrade(url: str, location: str | None = None) -> tuple[int, int]:
    """Migrate the library at ``url`` to this code's schema version in one transaction; ``(before, after)``.

    Raises
    ------
    SchemaError
        Not a motive library, no library there yet, or a newer one.
    """
    from alembic import command  # noqa: PLC0415

    location = location or url
    engine = make_engine(url)
    try:
        with writer(engine).begin() as conn:  # the write lock: one upgrader at a time, loads wait
            state = read_state(conn)
            if state.empty:
                raise SchemaError(f"no motive library at {location}; {CREATE_HINT}")
            try:
                check_state(state, location)
                return SCHEMA_VERSION, SCHEMA_VERSION  # already current
            except SchemaError:
                if not state.is_library or state.version is None or not str(state.version).isdigit() \
                        or int(state.version) > SCHEMA_VERSION or (state.revision and state.revision not in REVISIONS.values()):
                    raise
            before = int(state.version)  # type: ignore[arg-type]
            if before not in REVISIONS:
                raise SchemaError(f"{location} has library schema version {before}, which no migration of this motive knows")
            cfg = _config(conn)
            if state.revision is None:  # written before Alembic came in
                command.stamp(cfg, REVISIONS[before])
            command.upgrade(cfg, HEAD)
            after = int(read_state(conn).version)  # type: ignore[arg-type]
        return before, after
    finally:
        engine.dispose()
