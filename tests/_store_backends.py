"""The two databases the store tests run on: an SQLite file, and a fresh schema on a PostgreSQL server.

``$MOTIVE_TEST_POSTGRES`` names the server (default the local one,
``postgresql+psycopg://postgres@127.0.0.1:5432/test``); when none answers, or
psycopg is missing, the PostgreSQL half skips with the reason. Each test gets
its own schema (``CREATE SCHEMA``), selected by the URL itself
(``options=-csearch_path=...``), so child processes given the URL see the
same library; the schema is dropped afterwards. With
``$MOTIVE_REQUIRE_POSTGRES`` set (``.ci/run`` sets it when the server
answers) an unreachable server fails the tests instead of skipping them.
"""

from __future__ import annotations

import os
import uuid
from urllib.parse import quote

import pytest
from sqlalchemy import create_engine, inspect, text

DEFAULT_POSTGRES = "postgresql+psycopg://postgres@127.0.0.1:5432/test"
BACKENDS = ["sqlite", "postgresql"]
_unreachable: dict[str, str] = {}


def postgres_admin_url() -> str:
    return os.environ.get("MOTIVE_TEST_POSTGRES") or DEFAULT_POSTGRES


def _skip(reason: str):
    if os.environ.get("MOTIVE_REQUIRE_POSTGRES"):
        pytest.fail(f"{reason} (and $MOTIVE_REQUIRE_POSTGRES is set)")
    pytest.skip(reason)


def _admin_engine():
    url = postgres_admin_url()
    if url in _unreachable:
        _skip(_unreachable[url])
    try:
        import psycopg  # noqa: F401
    except ImportError:
        _unreachable[url] = "psycopg is not installed (pip install 'motive[postgres]')"
        _skip(_unreachable[url])
    eng = create_engine(url, connect_args={"connect_timeout": 3})
    try:
        with eng.connect() as c:
            c.execute(text("SELECT 1"))
    except Exception as exc:  # noqa: BLE001 - any failure to reach the server is a reason to skip
        eng.dispose()
        _unreachable[url] = f"no PostgreSQL server answers at {url} ($MOTIVE_TEST_POSTGRES): {str(exc).splitlines()[0]}"
        _skip(_unreachable[url])
    return eng


def schema_url(admin_url: str, schema: str) -> str:
    sep = "&" if "?" in admin_url else "?"
    return f"{admin_url}{sep}options={quote(f'-csearch_path={schema}')}&application_name={schema}"


class PostgresSchema:
    """A fresh schema on the test server; ``url`` selects it."""

    def __init__(self):
        self.admin = _admin_engine()
        self.schema = f"motive_test_{uuid.uuid4().hex[:12]}"
        with self.admin.begin() as c:
            c.execute(text(f'CREATE SCHEMA "{self.schema}"'))
        self.url = schema_url(postgres_admin_url(), self.schema)

    def drop(self) -> None:
        with self.admin.begin() as c:
            c.execute(text("SELECT pg_terminate_backend(pid) FROM pg_stat_activity WHERE pid <> pg_backend_pid() "
                           "AND application_name = :a"), {"a": self.schema})
            c.execute(text(f'DROP SCHEMA IF EXISTS "{self.schema}" CASCADE'))
        self.admin.dispose()


def make_url_for(backend: str, tmp_path, request) -> str:
    """A URL of an empty database on ``backend``, cleaned up when the test ends."""
    if backend == "sqlite":
        return f"sqlite:///{tmp_path / 'lib.db'}"
    pg = PostgresSchema()
    request.addfinalizer(pg.drop)
    return pg.url


def snapshot(url: str) -> dict:
    """Every row of every table (to compare a database before and after)."""
    eng = create_engine(url)
    try:
        with eng.connect() as c:
            tables = sorted(inspect(c).get_table_names())
            return {t: sorted(c.execute(text(f'SELECT * FROM "{t}"')).fetchall(), key=repr) for t in tables}
    finally:
        eng.dispose()


def execute(url: str, *statements: str) -> None:
    """Run SQL statements in one transaction (test set-up only)."""
    eng = create_engine(url)
    try:
        with eng.begin() as c:
            for s in statements:
                c.execute(text(s))
    finally:
        eng.dispose()
