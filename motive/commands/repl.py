"""``motive repl``: a Python prompt with motive's vocabulary and a live window (``move(movement)``)."""

from __future__ import annotations

import argparse

from ._dbopts import db_options


def register(sub: argparse._SubParsersAction, common: argparse.ArgumentParser) -> None:
    p = sub.add_parser(
        "repl",
        parents=[common, db_options()],
        help="interactive prompt: define movements and move(...) them on the body",
        description=(
            "A Python prompt with quat, axis, interp, simple, super_movement, sample, the reference movements and "
            "the library in scope. move(movement) plays it in a window beside the prompt; without a display, "
            "move(movement, to='out.gif') renders it to a file. library is the one library every command reads "
            "(motive --help): --db, $MOTIVE_DB, the default database, or until it exists the shipped files."
        ),
    )
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from ..repl import main  # noqa: PLC0415

    return main(db=args.db)
