"""``motive find``: every occurrence of some classes in a long recording.

motive find CLASS... FILE [--jsonl | --json]

FILE is a captured .bvh file (read and retargeted onto the default body), a
library text file (.toml: every super movement in it, each from the initial
pose and on the body its entry names) or a movement of the library. Each class's grammar symbol is parsed over every
stretch of the recording's event stream; every occurrence that holds is
reported with its start and end (seconds) and probability, in time order.
An occurrence inside a more specific class's (a raise inside a wave) is
reported as that class only when it is asked for. --jsonl prints one object
per occurrence: class, start, end, probability (and input, the movement's
name, when a .toml file defines several).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from typing import Any

from .._text import count_of
from ..cli import CommandError, did_you_mean, emit, warn

from ._capture import add_capture_arguments, capture_kind
from ._limits import add_max_samples, limit_error
from ._dbopts import DB_HELP
from ._source import MOVEMENT_REMEDY, Source, not_a_movement, recogniser


def register(sub: argparse._SubParsersAction, common: argparse.ArgumentParser) -> None:
    p = sub.add_parser("find", parents=[common], help="find every occurrence of classes in a recording, with times",
                       description=__doc__.split("\n\n")[1] if __doc__ else None)
    p.add_argument("args", nargs="+", metavar="CLASS... FILE",
                   help="one or more class names, then the recording: a .bvh file, a .toml library file or a movement name")
    p.add_argument("--jsonl", action="store_true", help="one JSON object per occurrence: class, start, end, probability")
    p.add_argument("--db", metavar="URL", default=None, help=DB_HELP)
    p.add_argument("--classes", metavar="PATH", action="append", help="library files or folders to read classes from instead")
    add_capture_arguments(p, "for a .bvh recording: ")
    add_max_samples(p, "samples of a movement (the recogniser samples movements at 40 Hz)")
    p.set_defaults(func=run)


def spans_of(rec: Any, names: list[str] | None, target: str, args: argparse.Namespace, src: Source) -> list[tuple[str, list]]:
    """``(input name, spans)`` for ``target``: a .bvh recording, a library file (every super movement in it) or a movement.

    What ``find`` reports and ``render`` / ``view --spans`` draw. ``names``
    are the classes to find (``None``: every class). Errors are one-line
    :class:`CommandError` s.
    """
    from ..kinematics import SampleLimitError  # noqa: PLC0415
    from .classify import toml_movements  # noqa: PLC0415

    path = Path(target)
    if capture_kind(path):  # a .bvh or a 3D keypoint file
        from ._capture import read_trajectory  # noqa: PLC0415

        if not path.is_file():
            raise CommandError(f"{path}: no such file")
        return [(target, rec.find(read_trajectory(path, args, recognise=True), names))]
    if path.suffix.lower() == ".toml":
        inputs = list(toml_movements(path, src))
        closed = [i for i in inputs if not i[1].is_open]
        if not closed:
            raise CommandError(f"{path}: defines no closed super movement to search"
                               f"{' (open: ' + ', '.join(i[0] for i in inputs) + ')' if inputs else ''}")
        if len(closed) < len(inputs):
            skipped = [i[0] for i in inputs if i[1].is_open]
            warn(f"{path}: skipped {count_of(len(skipped), 'open movement')} (an open movement stands for many): {', '.join(skipped)}")
        inputs = closed
    else:
        found = src.movement(target)
        if found is None:
            raise not_a_movement(target, src.names("movement"), MOVEMENT_REMEDY)
        inputs = [(target, *found)]
    out = []
    for name, mv, pose, body in inputs:
        if mv.is_open:
            raise CommandError(f"find: {name!r} is an open movement; close it (motive sample) first")
        try:
            out.append((name, rec.find(mv, names, initial=pose, body=body)))
        except SampleLimitError as exc:
            raise limit_error(f"{name}: {exc.what}", exc) from None
    return out


def check_names(rec: Any, names: list[str], what: str = "find") -> None:
    """A one-line :class:`CommandError` naming the known classes when a name in ``names`` is not one of ``rec``'s."""
    unknown = [n for n in names if n not in rec.classes.classes]
    if unknown:
        known = sorted(rec.classes.classes)
        raise CommandError(f"{what}: no class {', '.join(map(repr, unknown))}{did_you_mean(unknown[0], known)} "
                           f"('motive list --kind class' lists the {len(known)} classes)")


def run(args: argparse.Namespace) -> int:
    if len(args.args) < 2:
        raise CommandError("find: give one or more class names and then a file (motive find CLASS... FILE)")
    *names, target = args.args
    with Source(args.db) as src:
        rec = recogniser(args, src)
        check_names(rec, names)
        found = spans_of(rec, names, target, args, src)
    several = Path(target).suffix.lower() == ".toml"  # a file of movements: each span says which
    if args.jsonl:
        for name, spans in found:
            for s in spans:
                sys.stdout.write(json.dumps({"input": name, **s.to_dict()} if several else s.to_dict()) + "\n")
        return 0
    if several:
        data: Any = [{"input": name, "spans": [s.to_dict() for s in spans]} for name, spans in found]
        text = "\n".join(f"{name}: " + (f"{count_of(len(spans), 'occurrence')}" if spans else f"no occurrence of {', '.join(names)}")
                         + "".join(f"\n  {s}" for s in spans) for name, spans in found)
    else:
        spans = found[0][1]
        data = [s.to_dict() for s in spans]
        text = "\n".join(str(s) for s in spans) if spans else f"{target}: no occurrence of {', '.join(names)}"
    emit(args, data, text)
    return 0
