"""Alembic migrations of the library schema, shipped with the package.

``env.py`` runs only on a connection handed over by :mod:`motive.store.schema`
(``config.attributes["connection"]``), inside that caller's transaction;
``versions/`` holds one revision per :data:`motive.store.models.SCHEMA_VERSION`:
``0001`` is the layout of schema version 1 (the first release), ``0002`` adds
the ``clips`` table of batch work. Every revision also sets
``motive_meta.schema_version``.
"""
