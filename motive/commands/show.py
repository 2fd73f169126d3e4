"""``motive show``: one library entry, as library text (or JSON)."""

from __future__ import annotations

import argparse

from ..cli import emit
from ._dbopts import db_options, open_library
from ._source import EXAMPLES, shipped_document


def register(sub: argparse._SubParsersAction, common: argparse.ArgumentParser) -> None:
    p = sub.add_parser("show", parents=[common, db_options()], help="show a library entry by name",
                       description="Show the entries called NAME (a movement and a class may share a name) as library text. "
                       "Without --db and before 'motive db init' or 'db load', the shipped library's (with a note on stderr); "
                       "the reference examples (salute, flagging_wave, listing_3_2) in any library.")
    p.add_argument("name", metavar="NAME")
    p.add_argument("--kind", choices=("movement", "class", "pose", "body"), help="only the entry of this kind")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from ..notation import dumps
    from ..store import LibraryError

    with open_library(args, shipped=True) as lib:
        found = lib.find(args.name, [args.kind] if args.kind else ("movement", "class", "pose", "body"))
        if not found and args.name in EXAMPLES and args.kind in (None, "movement"):  # known in every library
            found = [shipped_document().get("movement", args.name)]
        if not found:
            lib.get(args.name, args.kind)  # raises with suggestions
            raise LibraryError(f"no entry named {args.name!r}")
        extra = []
        for e in found:
            if e.kind == "movement":
                classes = lib.classes_of(e.name)
                if classes:
                    extra.append(f"# exemplar of class(es): {', '.join(classes)}")
    text = dumps(found).removeprefix("format = 1\n").lstrip("\n")
    emit(args, [e.to_dict() for e in found], "\n".join(extra + [text.rstrip()]))
    return 0
