"""Shared ``--db`` option and library opening for the library commands."""

from __future__ import annotations

import argparse
from contextlib import contextmanager
from typing import Iterator

from ..cli import CommandError

__all__ = ["db_options", "open_library", "database_error", "PROGRESS_THRESHOLD", "DB_HELP", "SHIPPED_NOTE"]

#: What ``list`` and ``show`` say (on stderr) when they read the shipped files because there is no library yet.
SHIPPED_NOTE = "no library database yet: showing the shipped library (`motive db load --shipped` stores it)"

#: Loads of more entries than this show a progress bar (on a terminal).
PROGRESS_THRESHOLD = 300


#: The help of ``--db URL``, the same in every command.
DB_HELP = ("SQLAlchemy URL or SQLite file of the library (default: $MOTIVE_DB, else library.db in the user data folder, "
           "$XDG_DATA_HOME/motive on Linux)")


def database_error(where: str | None, exc: BaseException) -> str:
    """One line for a database error at ``where`` (a URL, a file or ``None``: the default library).

    It names the database (the SQLite file, or the URL with its password hidden)
    and gives the driver's first line, never SQLAlchemy's dump of the statement.
    """
    from ..store.engine import describe_url, resolve_url  # noqa: PLC0415

    location = describe_url(resolve_url(where))
    orig = getattr(exc, "orig", None)
    text = (str(orig) if orig is not None else str(exc)).strip().splitlines()
    return f"database error in {location}: {text[0] if text else exc.__class__.__name__}"


def db_options() -> argparse.ArgumentParser:
    """A parent parser adding ``--db URL``."""
    p = argparse.ArgumentParser(add_help=False)
    p.add_argument("--db", metavar="URL", default=None, help=DB_HELP)
    return p


def _shipped_library() -> "object":
    """The shipped library files loaded into an in-memory library (what commands read without a database)."""
    import sys

    from ..resources import LIBRARY_DIR
    from ..store import Library

    lib = Library("sqlite://", create=True)
    try:
        lib.load([LIBRARY_DIR])
    except BaseException:
        lib.close()
        raise
    print(f"motive: note: {SHIPPED_NOTE}", file=sys.stderr)
    return lib


@contextmanager
def open_library(args: argparse.Namespace, *, create: bool = False, shipped: bool = False) -> Iterator["object"]:
    """Open the library named by ``--db`` and turn its errors into one-line :class:`CommandError`.

    With ``shipped``, reading commands (``list``, ``show``) without ``--db``
    read the shipped library files when the default library does not exist
    yet, as ``classify``, ``render`` and ``sample`` do, and say so in one
    line on stderr (:data:`SHIPPED_NOTE`). A library named by ``--db`` must exist.
    """
    from sqlalchemy.exc import SQLAlchemyError

    from ..notation import NotationError
    from ..store import Library, LibraryError, NotInitialisedError, SchemaError

    lib = None
    try:
        try:
            lib = Library(args.db, create=create, readonly=not create)  # a reading command changes nothing
        except NotInitialisedError:
            if not (shipped and args.db is None):
                raise
            lib = _shipped_library()
        yield lib
    except NotationError as exc:
        n = len(exc.problems)
        raise CommandError(f"{n} problem{'s' if n != 1 else ''}, nothing loaded:\n" + str(exc)) from exc
    except (LibraryError, SchemaError) as exc:
        raise CommandError(str(exc)) from exc
    except SQLAlchemyError as exc:
        raise CommandError(database_error(lib.location if lib is not None else args.db, exc)) from exc
    finally:
        if lib is not None:
            lib.close()
