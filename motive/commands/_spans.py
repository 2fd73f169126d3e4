"""What ``--spans`` shows: the classes found in a recording, on screen while each occurs.

``motive render FILE --spans [CLASS...]`` and ``motive view FILE --spans
[CLASS...]`` spot the classes in the movement as ``motive find`` does
(:meth:`motive.recognition.Recogniser.find`, with the classes ``--db`` gives,
see :mod:`._source`) and write the class of the span covering the current
time on the floor in front of the body (:class:`motive.view.scene.Scene`'s
captions); nothing between spans.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from ..cli import CommandError
from ._resolve import Resolved
from ._source import Source, recogniser

__all__ = ["add_spans_argument", "settle_spans", "spans_for", "captions_of"]


def add_spans_argument(p: argparse.ArgumentParser, shown: str) -> None:
    """``--spans [CLASS...]`` and ``--span-classes NAME,...``: spot the classes (all, or those named) and show
    each span's class ``shown``. The command calls :func:`settle_spans` first."""
    p.add_argument("--spans", nargs="*", default=None, metavar="CLASS",
                   help=f"find every occurrence of the classes (all, or those named, as motive find does) and {shown} "
                        "the class of the one covering the current time; the movement goes before --spans or, "
                        "when it is not there, is --spans's first word (render --spans flagging_wave -o x.png)")
    p.add_argument("--span-classes", default=None, metavar="NAME,...",
                   help="only these classes (comma separated) for --spans; implies --spans")


def settle_spans(args: argparse.Namespace) -> None:
    """Put ``--spans``'s words where they belong, before anything else is done.

    ``--spans`` takes any words after it as class names, so ``render --spans
    flagging_wave -o x.png`` left the movement out: when no movement came
    before ``--spans``, its first word is the movement and the rest are
    classes. ``--span-classes NAME,...`` adds classes (and turns ``--spans``
    on). No movement at all is one line naming ``NAME|FILE``.
    """
    if getattr(args, "span_classes", None) is not None:
        names = [n.strip() for n in args.span_classes.split(",") if n.strip()]
        if not names:
            raise CommandError("--span-classes needs class names, comma separated (e.g. --span-classes wave_both_hands)")
        args.spans = [*(args.spans or []), *names]
    if args.movement is None:
        if not args.spans:
            raise CommandError(f"{args.command}: give the movement to show (NAME|FILE), e.g. motive {args.command} "
                               "flagging_wave" + (" -o out.png" if args.command == "render" else ""))
        args.movement = args.spans.pop(0)


def spans_for(resolved: Resolved, path: str, args: argparse.Namespace) -> list[Any]:
    """The spans (:class:`~motive.recognition.Span`) of ``args.spans``'s classes (every class when none is named) in the movement.

    A capture is read as a trajectory (the file already read is not read
    again); a defined movement is spotted from its initial pose on its body.
    Errors (an unknown class, too many samples) are one-line :class:`CommandError` s.
    """
    from ..kinematics import SampleLimitError  # noqa: PLC0415
    from .find import check_names  # noqa: PLC0415

    names = list(args.spans or [])
    with Source(getattr(args, "db", None)) as src:
        rec = recogniser(args, src)
        files = [n for n in names if Path(n).suffix.lower() in (".bvh", ".toml")]
        if files:
            raise CommandError(f"--spans {files[0]}: --spans takes class names; give the movement before it "
                               f"(motive {args.command} {files[0]} --spans ...)")
        check_names(rec, names, "--spans")
        try:
            if resolved.source == "bvh":
                from ._capture import read_trajectory  # noqa: PLC0415

                return rec.find(read_trajectory(path, args, resolved.bvh, recognise=True), names or None)
            return rec.find(resolved.movement, names or None, initial=resolved.initial, body=resolved.body)
        except SampleLimitError as exc:
            from ._limits import limit_error  # noqa: PLC0415

            raise limit_error(f"{resolved.name}: {exc.what} (the recogniser samples movements at {rec.rate:g} Hz)", exc) from None


def captions_of(spans: list[Any]) -> list[tuple[float, float, str]]:
    """``(start, end, class)`` of each span: the captions a :class:`~motive.view.scene.Scene` shows."""
    return [(float(s.start), float(s.end), s.name) for s in spans]
