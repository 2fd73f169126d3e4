"""Database URLs: the default SQLite file and how a given URL is read.

Apart from :mod:`motive.store.engine` (which re-exports both) so that finding
out whether a library database exists (the recogniser's default classes)
needs no SQLAlchemy import.
"""

from __future__ import annotations

import os
from pathlib import Path

__all__ = ["default_url", "resolve_url", "default_missing", "CREATE_HINT"]

#: How to make a library database where none is, ending every "no motive library at ..." message.
CREATE_HINT = "create it with the shipped library (`motive db load --shipped`) or empty (`motive db init`)"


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

    A bare path (no ``://``) is taken as an SQLite file. ``postgresql://``
    without a driver means psycopg 3 (``postgresql+psycopg://``), the driver
    of the ``motive[postgres]`` extra.
    """
    url = url or os.environ.get("MOTIVE_DB") or default_url()
    if "://" not in url:
        url = f"sqlite:///{Path(url).expanduser()}"
    elif url.startswith(("postgresql://", "postgres://")):
        url = "postgresql+psycopg://" + url.split("://", 1)[1]
    return url


def default_missing() -> bool:
    """Whether the library ``resolve_url(None)`` names is an SQLite file that does not exist yet.

    What a command without ``--db`` asks before it reads the shipped files
    instead: answered without importing SQLAlchemy (about 0.3 s of a
    command's start-up). A file that exists may still hold no library; the
    store says so when it is opened.
    """
    url = resolve_url(None)
    return url.startswith("sqlite:///") and not Path(url[len("sqlite:///"):]).exists()
