"""``motive db``: create the library database, load library files into it, show its state, upgrade its schema."""

from __future__ import annotations

import argparse

from .._dburl import CREATE_HINT
from .._text import count_of, plural
from ..cli import CommandError, emit, needs_subcommand
from ._dbopts import PROGRESS_THRESHOLD, db_options, open_library


def register(sub: argparse._SubParsersAction, common: argparse.ArgumentParser) -> None:
    p = sub.add_parser("db", parents=[common], help="create and load the movement library database",
                       description="Create the movement library database and load library files (TOML) into it.")
    dsub = p.add_subparsers(dest="db_command", metavar="ACTION")
    dbo, create = db_options(), db_options(creates=True)
    pi = dsub.add_parser("init", parents=[common, create], help="create the database (no change if it exists)",
                         description="Create the library tables; an existing library of this schema version is left as it is.")
    pi.set_defaults(func=run_init)
    pl = dsub.add_parser("load", parents=[common, create], help="load library files or folders (one transaction)",
                         description="Load library files (folders are searched for *.toml) in one transaction: entries are "
                                     "added or replaced by name, unchanged ones left alone; if any file has a problem every "
                                     "problem is listed and nothing changes.")
    pl.add_argument("paths", nargs="*", metavar="PATH", help="library file or folder")
    pl.add_argument("--shipped", action="store_true",
                    help="also load the library that comes with motive (its movements, poses, bodies and classes)")
    pl.set_defaults(func=run_load)
    pf = dsub.add_parser("info", parents=[common, dbo], help="where the database is, its schema version and entry counts",
                         description="Say where the library database is, its schema version and how many movements, "
                                     "classes, poses and bodies it holds.")
    pf.set_defaults(func=run_info)
    pu = dsub.add_parser("upgrade", parents=[common, dbo], help="bring a library of an older motive up to this schema version",
                         description="Migrate the library's tables (Alembic revisions shipped with motive) to this motive's "
                                     "schema version, in one transaction: on any error nothing changes. A library of a newer "
                                     "motive is refused. Every user of a shared library then needs this motive or newer.")
    pu.set_defaults(func=run_upgrade)
    p.set_defaults(func=needs_subcommand(p, "an action"))


def run_init(args: argparse.Namespace) -> int:
    with open_library(args, create=True) as lib:
        counts = lib.counts()
        emit(args, {"db": lib.location, "schema_version": lib.schema_version, "counts": counts},
             f"library ready at {lib.location} (schema version {lib.schema_version}; "
             + ", ".join(count_of(n, k) for k, n in counts.items()) + ")")
    return 0


def run_load(args: argparse.Namespace) -> int:
    from pathlib import Path

    if args.shipped:
        from ..resources import LIBRARY_DIR  # noqa: PLC0415

        args.paths = [*args.paths, str(LIBRARY_DIR)]
    if not args.paths:
        raise CommandError("name library files or folders to load, or --shipped for the library that comes with motive")
    missing = [p for p in args.paths if not Path(p).exists()]
    if missing:
        raise CommandError(f"no such file or folder: {', '.join(missing)}")
    for p in args.paths:
        _check_library_file(Path(p))
    bar = {"bar": None}

    def on_count(n: int) -> None:
        if n > PROGRESS_THRESHOLD:
            from .._progress import progress_bar

            bar["bar"] = progress_bar(total=n, unit="entry", desc="loading", leave=True)

    def on_progress(n: int) -> None:
        if bar["bar"] is not None:
            bar["bar"].update(n)

    try:
        with open_library(args, create=True) as lib:
            report = lib.load(args.paths, on_progress=on_progress, on_count=on_count)
            location = lib.location
    finally:
        if bar["bar"] is not None:
            bar["bar"].close()
    emit(args, {"db": location, **report.to_dict()}, f"loaded into {location}: {report}")
    return 0


def _check_library_file(path: "Path") -> None:
    """Refuse a named file that is not a library file (``.toml``) before reading it, saying what it is.

    A capture (``.bvh``, or a 3D keypoint file: ``.csv``, ``.txt``, ``.npy``, ``.npz``) becomes a movement
    with ``motive import``; anything else is named with the suffix library files have. Folders are searched
    for ``*.toml`` and pass.
    """
    if path.is_dir() or path.suffix.lower() == ".toml":
        return
    from ._capture import capture_kind  # noqa: PLC0415

    if path.suffix.lower() == ".bvh" or capture_kind(path) is not None:
        raise CommandError(f"{path}: is a capture, not a library file (library files are .toml); to turn it into "
                           f"a stored movement, run `motive import {path} --store`")
    raise CommandError(f"{path}: not a library file: library files are TOML, named *.toml")


def run_info(args: argparse.Namespace) -> int:
    """Where the library is and what it holds; before the default library exists, the shipped files that are read
    in its place (with the note every reading command gives)."""
    with open_library(args, shipped=True) as lib:
        counts = lib.counts()
        lines = "\n".join(f"{plural(k):>10}: {n}" for k, n in counts.items())
        if lib.url == "sqlite://":  # no library yet: the shipped files, read into memory
            from ..resources import LIBRARY_DIR  # noqa: PLC0415
            from ..store import resolve_url  # noqa: PLC0415
            from ..store.engine import describe_url  # noqa: PLC0415

            where = describe_url(resolve_url(args.db))
            emit(args, {"db": None, "default": where, "shipped": str(LIBRARY_DIR), "counts": counts},
                 f"no library database yet at {where}; commands read the shipped library files ({LIBRARY_DIR}):\n"
                 + lines)
            return 0
        emit(args, {"db": lib.location, "schema_version": lib.schema_version, "counts": counts},
             f"{lib.location}\nschema version {lib.schema_version}\n" + lines)
    return 0


def run_upgrade(args: argparse.Namespace) -> int:
    from sqlalchemy.exc import SQLAlchemyError

    from ..store import NotInitialisedError, SchemaError, resolve_url
    from ..store.engine import MissingDriverError
    from ..store.schema import upgrade

    url = resolve_url(args.db)
    location = url
    if url.startswith("sqlite:///"):
        from pathlib import Path

        f = Path(url.split("///", 1)[1])
        location = str(f)
        if not f.exists():
            raise CommandError(f"no motive library at {f}; {CREATE_HINT}")
    else:
        from sqlalchemy.engine import make_url

        location = make_url(url).render_as_string(hide_password=True)
    try:
        before, after = upgrade(url, location)
    except (SchemaError, NotInitialisedError, MissingDriverError) as exc:
        raise CommandError(str(exc)) from exc
    except SQLAlchemyError as exc:
        orig = getattr(exc, "orig", None)
        raise CommandError(f"database error, nothing changed: {orig or exc.__class__.__name__}".splitlines()[0]) from exc
    text = (f"{location}: schema version {after}, already up to date" if before == after
            else f"{location}: upgraded from schema version {before} to {after}")
    emit(args, {"db": location, "from": before, "to": after, "changed": before != after}, text)
    return 0
