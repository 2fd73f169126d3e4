"""``motive export``: write the library back to text files."""

from __future__ import annotations

import argparse

from ..cli import emit
from ._dbopts import db_options, open_library


def register(sub: argparse._SubParsersAction, common: argparse.ArgumentParser) -> None:
    p = sub.add_parser("export", parents=[common, db_options()], help="write the library back to TOML files in DIR",
                       description="Write every library entry to TOML files in DIR, one file per file it was loaded from; "
                                   "`motive db load DIR` reads them back unchanged. Without --db and before 'motive db init' or "
                                   "'db load', the shipped library's (with a note on stderr).")
    p.add_argument("dir", metavar="DIR")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    with open_library(args, shipped=True) as lib:
        paths = lib.export(args.dir)
    emit(args, {"files": [str(p) for p in paths]}, "\n".join(f"wrote {p}" for p in paths) or "(the library is empty)")
    return 0
