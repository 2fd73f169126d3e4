"""``motive query``: ask the movement library questions."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from .._text import count_of
from ..cli import CommandError, did_you_mean, emit
from ._dbopts import db_options, open_library
from ._limits import MAX_OPTION_INT, bounded_int
from .list import describe


def register(sub: argparse._SubParsersAction, common: argparse.ArgumentParser) -> None:
    p = sub.add_parser(
        "query", parents=[common, db_options()], help="find movements by text, joint, open/closed; classes; what admits a movement",
        description="Find movements in the library. Conditions combine: 'motive query wave --joint right_elbow --closed'. "
                    "--classes lists classes with their exemplars; --admits lists the stored movements (and classes) that "
                    "admit a closed movement, given by library name or as a TOML file defining one movement. Without --db and before 'motive db init' "
                    "or 'db load', the shipped library's (with a note on stderr).")
    p.add_argument("text", nargs="?", help="text in the name or description")
    p.add_argument("--joint", action="append", metavar="JOINT", help="moves this joint (repeat for several)")
    g = p.add_mutually_exclusive_group()
    g.add_argument("--open", dest="is_open", action="store_const", const=True, help="open movements only")
    g.add_argument("--closed", dest="is_open", action="store_const", const=False, help="closed movements only")
    p.add_argument("--limit", type=bounded_int(1, MAX_OPTION_INT), metavar="N",
                   help=f"at most N results (1 to {MAX_OPTION_INT:,})")
    p.add_argument("--classes", nargs="?", const="", metavar="CLASS", help="list classes (or CLASS) with their exemplars")
    p.add_argument("--admits", metavar="NAME|FILE", help="stored movements and classes that admit this closed movement")
    p.add_argument("--feasible-for", metavar="BODY", help="which stored movements BODY (a stored body, with its joint limits) "
                   "can still perform, and which classes it can still reach")
    p.set_defaults(func=run)


def _movement_arg(lib, spec: str):
    from ..notation import read_file

    path = Path(spec)
    if path.suffix == ".toml" or path.exists():
        if not path.is_file():
            raise CommandError(f"no such file: {spec}")
        doc = read_file(path)
        movs = doc.movements
        if len(movs) != 1:
            raise CommandError(f"{spec}: expected one movement to test, found {len(movs)}")
        return movs[0]
    return lib.movement(spec)


def check_joints(lib: Any, joints: list[str]) -> None:
    """A one-line :class:`CommandError` for the first of ``joints`` that no body (the default one or a stored one) has.

    A misspelt ``--joint`` would otherwise match no movement, which reads as an
    answer ("no movement matches"); the error suggests the closest joint name.
    """
    from ..body import default_body  # noqa: PLC0415

    known = set(default_body().joints)
    for entry in lib.entries("body"):
        known.update(entry.body.joints)
    for joint in joints:
        if joint not in known:
            raise CommandError(f"--joint: no body has a joint {joint!r}{did_you_mean(joint, sorted(known))}")


def run(args: argparse.Namespace) -> int:
    with open_library(args, shipped=True) as lib:
        if args.feasible_for:
            from ..store.feasibility import feasibility

            from ..recognition import Recogniser  # noqa: PLC0415

            body = lib.body(args.feasible_for).body
            clf = Recogniser(lib)
            rep = feasibility(lib, body, classify=lambda m, initial, b: clf.classify(m, initial, b, explain=False).names)
            lines = [f"body {body.name!r}: {count_of(len(rep.feasible), 'movement')} feasible, {len(rep.infeasible)} not"
                     + (f", {len(rep.skipped)} skipped" if rep.skipped else "")]
            for name, vs in rep.infeasible.items():
                lines.append(f"  cannot: {name:<32} {vs[0]}" + (f" (+{len(vs) - 1} more)" if len(vs) > 1 else ""))
            lines.append("classes it can still reach: " + (", ".join(rep.reachable) or "(none)"))
            lines.append("classes out of reach: " + (", ".join(rep.unreachable) or "(none)"))
            emit(args, rep.to_dict(), "\n".join(lines))
            return 0
        if args.admits:
            entry = _movement_arg(lib, args.admits)
            if entry.is_open:
                raise CommandError(f"--admits needs a closed movement; {entry.name!r} is open ({', '.join(entry.movement.open_attributes())})")
            found = lib.admitting(entry.movement)
            classes = lib.classes_admitting(entry.movement)
            data = {"movement": entry.name, "admitted_by": [e.name for e in found], "classes": [c.name for c in classes]}
            lines = [f"{entry.name} is admitted by {count_of(len(found), 'stored movement')}:"] + [f"  {e.name:<34} {e.description}" for e in found]
            lines.append("classes: " + (", ".join(c.name for c in classes) or "(none)"))
            emit(args, data, "\n".join(lines))
            return 0
        if args.classes is not None:
            rows = lib.classes_with_exemplars(args.classes or None)
            if args.classes and not rows:
                lib.movement_class(args.classes)  # raises with suggestions
            data = [{**c.to_dict(), "exemplar_movements": [m.to_dict() for m in ms]} for c, ms in rows]
            lines = []
            for c, ms in rows:
                said = [f"refines {', '.join(c.refines)}"] if c.refines else []
                said += [c.adverb] if c.adverb else []
                extra = f" ({'; '.join(said)})" if said else ""
                lines.append(f"{c.name}{extra}: {c.description}")
                lines.append(f"  defined by: {', '.join(c.definitions) or '-'}")
                lines += [f"  exemplar {m.name:<30} {m.description}" for m in ms]
            emit(args, data, "\n".join(lines) or "(no classes)")
            return 0
        if args.joint:
            check_joints(lib, args.joint)
        rows = lib.query(args.text, joint=args.joint, is_open=args.is_open, limit=args.limit)
    emit(args, [s.to_dict() for s in rows], "\n".join(describe(s) for s in rows) or "(no movement matches)")
    return 0
