"""Schema versions and Alembic migrations, on SQLite and PostgreSQL.

The base revision is the first release's layout; migrating an empty database
to the head gives exactly the tables the models declare; ``motive db
upgrade`` brings a library written before Alembic (schema version 1) up to
date with its entries intact; a library of a newer motive is refused, by
opening and by upgrading, and left unchanged.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from sqlalchemy import create_engine

from motive.cli import main
from motive.store import SCHEMA_VERSION, Library, SchemaError
from motive.store.models import Base
from motive.store.schema import HEAD, REVISIONS, _config

from _store_backends import BACKENDS, execute, make_url_for, snapshot

LIBRARY = Path(__file__).resolve().parents[1] / "library"


@pytest.fixture(params=BACKENDS)
def db(request, tmp_path) -> str:
    return make_url_for(request.param, tmp_path, request)


def migrate(url: str, revision: str) -> None:
    """Run the shipped migrations on ``url`` up to ``revision`` (as a fresh install of that version would)."""
    from alembic import command

    eng = create_engine(url)
    try:
        with eng.begin() as conn:
            command.upgrade(_config(conn), revision)
    finally:
        eng.dispose()


def test_revisions_cover_every_version():
    assert sorted(REVISIONS) == list(range(1, SCHEMA_VERSION + 1)) and HEAD == REVISIONS[SCHEMA_VERSION]


def test_migrations_make_the_models_schema(db):
    from alembic.autogenerate import compare_metadata
    from alembic.runtime.migration import MigrationContext

    migrate(db, "head")
    eng = create_engine(db)
    try:
        with eng.connect() as conn:
            diff = compare_metadata(MigrationContext.configure(conn), Base.metadata)
    finally:
        eng.dispose()
    assert diff == []
    assert snapshot(db)["motive_meta"] == [("schema_version", str(SCHEMA_VERSION))]
    with Library(db) as lib:  # a migrated database is a library
        assert lib.schema_version == SCHEMA_VERSION and lib.counts()["movement"] == 0


def make_version_1(url: str) -> dict:
    """A library as the first release wrote it: the base layout, no clips or library_files table, no alembic_version; loaded."""
    with Library(url, create=True) as lib:
        lib.load([LIBRARY])
    execute(url, "DROP TABLE clips", "DROP TABLE library_files", "DROP TABLE alembic_version", "UPDATE motive_meta SET value = '1' WHERE key = 'schema_version'")
    return snapshot(url)


def test_base_revision_is_version_1(db):
    from alembic.autogenerate import compare_metadata
    from alembic.runtime.migration import MigrationContext

    migrate(db, REVISIONS[1])
    eng = create_engine(db)
    try:
        with eng.connect() as conn:
            diff = compare_metadata(MigrationContext.configure(conn), Base.metadata)
    finally:
        eng.dispose()
    # the base layout is today's without the tables of later versions
    assert [d[0] for d in diff] == ["add_table", "add_table"] and sorted(d[1].name for d in diff) == ["clips", "library_files"]
    assert snapshot(db)["motive_meta"] == [("schema_version", "1")]


def test_upgrade_brings_an_old_library_up(db, capsys):
    old = make_version_1(db)
    with pytest.raises(SchemaError, match=r"schema version 1, older .*motive db upgrade --db"):
        Library(db)
    assert snapshot(db) == old
    assert main(["db", "upgrade", "--db", db, "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert (out["from"], out["to"], out["changed"]) == (1, SCHEMA_VERSION, True)
    new = snapshot(db)
    assert new["alembic_version"] == [(HEAD,)] and new["clips"] == [] and new["library_files"] == []
    assert {t: rows for t, rows in new.items() if t in old and t != "motive_meta"} == {t: r for t, r in old.items() if t != "motive_meta"}
    with Library(db) as lib:
        assert lib.schema_version == SCHEMA_VERSION and lib.movement("salute").movement.joints
    assert main(["db", "upgrade", "--db", db]) == 0
    assert "already up to date" in capsys.readouterr().out


def test_newer_library_refused(db, capsys):
    with Library(db, create=True) as lib:
        lib.load([LIBRARY])
    execute(db, "UPDATE alembic_version SET version_num = '0099'", f"UPDATE motive_meta SET value = '{SCHEMA_VERSION + 1}' WHERE key = 'schema_version'")
    before = snapshot(db)
    with pytest.raises(SchemaError, match=r"newer motive .*migration 0099.*upgrade motive"):
        Library(db)
    assert main(["db", "upgrade", "--db", db]) == 1
    assert "newer motive" in capsys.readouterr().err
    assert main(["db", "info", "--db", db]) == 1
    assert "newer motive" in capsys.readouterr().err
    assert snapshot(db) == before
    # an unknown revision alone (same version number) is a newer motive too
    execute(db, f"UPDATE motive_meta SET value = '{SCHEMA_VERSION}' WHERE key = 'schema_version'")
    with pytest.raises(SchemaError, match="newer motive"):
        Library(db)


def test_upgrade_needs_a_library(db, capsys):
    assert main(["db", "upgrade", "--db", db]) == 1
    assert "motive db init" in capsys.readouterr().err
