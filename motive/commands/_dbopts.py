"""Shared ``--db`` option and library opening for the library commands."""

from __future__ import annotations

import argparse
from contextlib import contextmanager
from typing import Iterator

from ..cli import CommandError

__all__ = ["db_options", "open_library", "PROGRESS_THRESHOLD", "DB_HELP"]

#: Loads of more entries than this show a progress bar (on a terminal).
PROGRESS_THRESHOLD = 300


#: The help of ``--db URL``, the same in every command.
DB_HELP = ("SQLAlchemy URL or SQLite file of the library (default: $MOTIVE_DB, else library.db in the user data folder, "
           "$XDG_DATA_HOME/motive on Linux)")


def db_options() -> argparse.ArgumentParser:
    """A parent parser adding ``--db URL``."""
    p = argparse.ArgumentParser(add_help=False)
    p.add_argument("--db", metavar="URL", default=None, help=DB_HELP)
    return p


@contextmanager
def open_library(args: argparse.Namespace, *, create: bool = False) -> Iterator["object"]:
    """Open the library named by ``--db`` and turn its errors into one-line :class:`CommandError`."""
    from sqlalchemy.exc import SQLAlchemyError

    from ..notation import NotationError
    from ..store import Library, LibraryError, SchemaError

    lib = None
    try:
        lib = Library(args.db, create=create)
        yield lib
    except NotationError as exc:
        n = len(exc.problems)
        raise CommandError(f"{n} problem{'s' if n != 1 else ''}, nothing loaded:\n" + str(exc)) from exc
    except (LibraryError, SchemaError) as exc:
        raise CommandError(str(exc)) from exc
    except SQLAlchemyError as exc:
        orig = getattr(exc, "orig", None)
        raise CommandError(f"database error: {orig or exc.__class__.__name__}".splitlines()[0]) from exc
    finally:
        if lib is not None:
            lib.close()
