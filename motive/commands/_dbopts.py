"""Shared ``--db`` option and library opening for the library commands.

Which library a command reads is one rule (:data:`motive.cli.LIBRARY_RULE`,
in ``motive --help``): ``--db URL``, else ``$MOTIVE_DB`` (which
:func:`motive.cli.main` gives the command as its ``--db``), else the default
database in the user data folder. A named library must exist; until the
default one does, reading commands read the shipped library files in its
place and say so (:data:`SHIPPED_NOTE`). Only ``db init`` and ``db load``
create a library (``create=True``); ``import --store`` writes to an existing
one (``write=True``). :func:`open_library` opens it as a
:class:`~motive.store.Library` (``list``, ``show``, ``query``, ``export``,
``db info``); :class:`motive.commands._source.Source` reads it by name for
the commands that show and recognise movements, deciding the same way
(:func:`motive.commands._source.open_store`).
"""

from __future__ import annotations

import argparse
from contextlib import contextmanager
from typing import Callable, Iterator

from ..cli import CommandError

__all__ = ["db_options", "open_library", "keep_library", "library_errors", "database_error", "shipped_note", "PROGRESS_THRESHOLD", "DB_HELP",
           "SHIPPED_NOTE"]

#: What a reading command says (on stderr, once) when it reads the shipped files because there is no library yet.
SHIPPED_NOTE = ("no library database yet: reading the shipped library files instead (`motive db load --shipped` "
                "stores them as your library, `motive db init` creates an empty one)")

#: Loads of more entries than this show a progress bar (on a terminal).
PROGRESS_THRESHOLD = 300


#: The help of ``--db URL``, the same in every command.
DB_HELP = ("SQLAlchemy URL or SQLite file of the library, which must exist (default: $MOTIVE_DB, else library.db in "
           "the user data folder, $XDG_DATA_HOME/motive on Linux; until that exists, the shipped library files)")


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


#: The help of ``--db URL`` of the commands that create a library (``db init``, ``db load``).
CREATE_DB_HELP = ("SQLAlchemy URL or SQLite file of the library, created when missing (default: $MOTIVE_DB, else "
                  "library.db in the user data folder, $XDG_DATA_HOME/motive on Linux)")


def db_options(*, creates: bool = False) -> argparse.ArgumentParser:
    """A parent parser adding ``--db URL`` (:data:`DB_HELP`, or :data:`CREATE_DB_HELP` for a command that ``creates``)."""
    p = argparse.ArgumentParser(add_help=False)
    p.add_argument("--db", metavar="URL", default=None, help=CREATE_DB_HELP if creates else DB_HELP)
    return p


def shipped_note() -> None:
    """Say, once per run, that the command reads the shipped library files (:data:`SHIPPED_NOTE`)."""
    from ..cli import note  # noqa: PLC0415

    note(SHIPPED_NOTE)


def _shipped_library() -> "object":
    """The shipped library files loaded into an in-memory library (what commands read without a database)."""
    from ..resources import LIBRARY_DIR
    from ..store import Library

    lib = Library("sqlite://", create=True)
    try:
        lib.load([LIBRARY_DIR])
    except BaseException:
        lib.close()
        raise
    shipped_note()
    return lib


def _opened(args: argparse.Namespace, create: bool, write: bool, shipped: bool) -> "object":
    """The library ``args.db`` names, opened as :func:`open_library` says (its errors as the store raises them)."""
    from ..store import Library, NotInitialisedError

    try:
        return Library(args.db, create=create, readonly=not (create or write))  # a reading command changes nothing
    except NotInitialisedError:
        if not (shipped and args.db is None):
            raise
        return _shipped_library()


@contextmanager
def library_errors(where: Callable[[], str | None]) -> Iterator[None]:
    """Turn the store's errors inside into one-line :class:`CommandError`; ``where()`` names the database."""
    from sqlalchemy.exc import SQLAlchemyError

    from ..notation import NotationError
    from ..store import LibraryError, SchemaError

    try:
        yield
    except NotationError as exc:
        n = len(exc.problems)
        raise CommandError(f"{n} problem{'s' if n != 1 else ''}, nothing loaded:\n" + str(exc)) from exc
    except (LibraryError, SchemaError) as exc:
        raise CommandError(str(exc)) from exc
    except SQLAlchemyError as exc:
        raise CommandError(database_error(where(), exc)) from exc


@contextmanager
def open_library(args: argparse.Namespace, *, create: bool = False, write: bool = False,
                 shipped: bool = False) -> Iterator["object"]:
    """Open the library named by ``--db`` and turn its errors into one-line :class:`CommandError`.

    Read-only unless ``create`` (``db init``, ``db load``: the library is
    created when missing) or ``write`` (``import --store``: an existing
    library is changed; a missing one is refused with the remedy).

    With ``shipped``, reading commands (``list``, ``show``, ``query``,
    ``export``, ``db info``, the prompt's ``library``) without ``--db`` read
    the shipped library files when the default library does not exist yet,
    as ``classify``, ``render`` and ``sample`` do, and say so in one line on
    stderr (:data:`SHIPPED_NOTE`). A library named by ``--db`` (or
    ``$MOTIVE_DB``) must exist.
    """
    lib = None
    with library_errors(lambda: lib.location if lib is not None else args.db):
        try:
            lib = _opened(args, create, write, shipped)
            yield lib
        finally:
            if lib is not None:
                lib.close()


def keep_library(args: argparse.Namespace, *, write: bool = False, shipped: bool = False) -> "object":
    """The library :func:`open_library` opens, for a caller that keeps it open and closes it (the prompt)."""
    with library_errors(lambda: args.db):
        return _opened(args, False, write, shipped)
