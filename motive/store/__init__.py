"""The movement library's store: SQLAlchemy models, engine setup and the :class:`Library` API.

Default database: an SQLite file ``$XDG_DATA_HOME/motive/library.db``
(``~/.local/share/motive/library.db``); ``$MOTIVE_DB`` or an explicit URL
selects any SQLAlchemy database.
"""

from .engine import default_url, make_engine, resolve_url
from .library import Library, LibraryError, LoadReport, NotInitialisedError, SchemaError, Summary
from .models import SCHEMA_VERSION, UNBOUNDED

__all__ = ["Library", "LibraryError", "LoadReport", "NotInitialisedError", "SchemaError", "Summary",
           "SCHEMA_VERSION", "UNBOUNDED", "default_url", "make_engine", "resolve_url"]
