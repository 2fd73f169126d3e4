"""``motive list``: the entries of the movement library."""

from __future__ import annotations

import argparse

from .._text import count_of
from ..cli import emit
from ._dbopts import db_options, open_library

KINDS = ("movement", "class", "pose", "body")


def register(sub: argparse._SubParsersAction, common: argparse.ArgumentParser) -> None:
    p = sub.add_parser("list", parents=[common, db_options()], help="list the library's movements, classes, poses and bodies",
                       description="List the entries of the movement library, by kind then name. Without --db and before 'motive db init' or 'db load', the shipped library's entries (with a note on stderr).")
    p.add_argument("--kind", choices=KINDS, help="only entries of this kind")
    p.set_defaults(func=run)


def describe(s) -> str:
    """One line for a summary."""
    if s.kind == "movement":
        state = "open" if s.is_open else "closed"
        what = "simple" if s.simple else f"{count_of(len(s.joints), 'joint')}, {count_of(s.steps, 'step')}"
        return f"{s.kind:<8} {s.name:<34} {state:<6} {what:<24} {s.description}"
    return f"{s.kind:<8} {s.name:<34} {s.description}"


def run(args: argparse.Namespace) -> int:
    with open_library(args, shipped=True) as lib:
        rows = lib.list(args.kind)
    text = "\n".join(describe(s) for s in rows) if rows else "(the library is empty; load the shipped library with `motive db load --shipped`)"
    emit(args, [s.to_dict() for s in rows], text)
    return 0
