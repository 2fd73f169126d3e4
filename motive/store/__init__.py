"""The movement library's store: SQLAlchemy models, engine setup and the :class:`Library` API.

Default database: an SQLite file ``library.db`` in motive's user data folder,
:func:`platformdirs.user_data_dir` (on Linux ``$XDG_DATA_HOME/motive``, by
default ``~/.local/share/motive``; see :func:`.default_url` for macOS and
Windows); ``$MOTIVE_DB`` or an explicit URL selects any SQLAlchemy database (PostgreSQL: ``postgresql+psycopg://...``
with ``pip install 'motive[postgres]'``). :mod:`.schema` versions the layout
(Alembic revisions in ``migrations/``).
"""

from .engine import MissingDriverError, default_url, make_engine, resolve_url
from .library import Library, LibraryError, LoadReport, NotInitialisedError, SchemaError, Summary
from .models import SCHEMA_VERSION, UNBOUNDED

__all__ = ["Library", "LibraryError", "LoadReport", "NotInitialisedError", "SchemaError", "Summary",
           "SCHEMA_VERSION", "UNBOUNDED", "MissingDriverError", "default_url", "make_engine", "resolve_url"]
