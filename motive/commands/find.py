"""``motive find``: every occurrence of some classes in a long recording.

motive find CLASS... FILE [--jsonl | --json]

FILE is a captured .bvh file (read and retargeted onto the default body) or
a movement of the library. Each class's grammar symbol is parsed over every
stretch of the recording's event stream; every occurrence that holds is
reported with its start and end (seconds) and probability, in time order.
An occurrence inside a more specific class's (a raise inside a wave) is
reported as that class only when it is asked for. --jsonl prints one object
per occurrence: class, start, end, probability.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from ..cli import CommandError, emit
from ._capture import add_capture_arguments
from ._limits import add_max_samples, limit_error


def register(sub: argparse._SubParsersAction, common: argparse.ArgumentParser) -> None:
    p = sub.add_parser("find", parents=[common], help="find every occurrence of classes in a recording, with times",
                       description=__doc__.split("\n\n")[1] if __doc__ else None)
    p.add_argument("args", nargs="+", metavar="CLASS... FILE", help="one or more class names, then the recording")
    p.add_argument("--jsonl", action="store_true", help="one JSON object per occurrence: class, start, end, probability")
    p.add_argument("--db", metavar="URL", default=None,
                   help="library database (default: $MOTIVE_DB or the default database, else the shipped files)")
    p.add_argument("--classes", metavar="PATH", action="append", help="library files or folders to read classes from instead")
    add_capture_arguments(p, "for a .bvh recording: ")
    add_max_samples(p, "samples of a movement (the recogniser samples movements at 40 Hz)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from ..recognition import Recogniser  # noqa: PLC0415
    from .classify import _Source  # noqa: PLC0415

    if len(args.args) < 2:
        raise CommandError("find: give one or more class names and then a file (motive find CLASS... FILE)")
    *names, target = args.args
    src = _Source(args.db)
    try:
        if args.classes:
            classes = [Path(p) for p in args.classes]
        elif src.lib is not None and any(c.criteria or c.symbol for c in src.lib.entries("class")):
            classes = src.lib
        else:
            from ..recognition.classes import LIBRARY_DIR  # noqa: PLC0415

            classes = LIBRARY_DIR
        rec = Recogniser(classes, max_samples=args.max_samples)
        unknown = [n for n in names if n not in rec.classes.classes]
        if unknown:
            raise CommandError(f"find: no class {', '.join(map(repr, unknown))}; known: "
                               f"{', '.join(sorted(rec.classes.classes))}")
        path = Path(target)
        if path.suffix.lower() == ".bvh":
            from ._capture import read_trajectory  # noqa: PLC0415

            if not path.is_file():
                raise CommandError(f"{path}: no such file")
            spans = rec.find(read_trajectory(path, args), names)
        else:
            found = src.movement(target)
            if found is None:
                raise CommandError(f"find: {target!r} is neither a .bvh file nor a library movement")
            mv, pose, body = found
            if mv.is_open:
                raise CommandError(f"find: {target!r} is an open movement; close it (motive sample) first")
            from ..kinematics import SampleLimitError  # noqa: PLC0415

            try:
                spans = rec.find(mv, names, initial=pose, body=body)
            except SampleLimitError as exc:
                raise limit_error(f"{target}: {exc.what}", exc) from None
    finally:
        if src.lib is not None:
            src.lib.close()
    if args.jsonl:
        for s in spans:
            sys.stdout.write(json.dumps(s.to_dict()) + "\n")
        return 0
    text = "\n".join(str(s) for s in spans) if spans else f"{target}: no occurrence of {', '.join(names)}"
    emit(args, [s.to_dict() for s in spans], text)
    return 0
