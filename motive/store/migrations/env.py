"""Alembic environment: migrate the connection :mod:`motive.store.schema` passes in (no URL, no ini file)."""

from alembic import context

from motive.store.models import Base

connection = context.config.attributes.get("connection")
if connection is None:  # pragma: no cover - only motive.store.schema runs migrations
    raise RuntimeError("motive's migrations run through `motive db upgrade` (motive.store.schema.upgrade), not the alembic CLI")
context.configure(connection=connection, target_metadata=Base.metadata, render_as_batch=True)
with context.begin_transaction():
    context.run_migrations()
