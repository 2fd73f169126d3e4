"""``motive plot``: joint angles and hand heights over time, with the simple movements marked."""

from __future__ import annotations

import argparse
from pathlib import Path

from ..cli import CommandError, emit
from ._resolve import resolve_movement


def register(sub: argparse._SubParsersAction, common: argparse.ArgumentParser) -> None:
    p = sub.add_parser(
        "plot",
        parents=[common],
        help="plot joint angles and wrist/hand heights of a movement over time",
        description="Plot a movement: joint angles from rest, wrist and hand heights, and its simple movements as spans (matplotlib).",
    )
    p.add_argument("movement", metavar="NAME", help="a movement name (salute, flagging_wave, listing_3_2, a library movement)")
    p.add_argument("-o", "--output", required=True, metavar="OUT", help="image file (.png, .svg or .pdf)")
    p.add_argument("--rate", type=float, default=60.0, help="samples per second (default 60)")
    p.add_argument("--db", default=None, help="movement library (default $MOTIVE_DB or the default library)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    out = Path(args.output)
    if out.suffix.lower() not in (".png", ".svg", ".pdf"):
        raise CommandError(f"{out}: the output must end in .png, .svg or .pdf")
    if out.parent and not out.parent.exists():
        raise CommandError(f"{out}: directory {out.parent} does not exist")
    if not args.rate > 0:
        raise CommandError(f"--rate must be > 0, got {args.rate}")
    resolved = resolve_movement(args.movement, args)
    if resolved.movement is None:
        raise CommandError(f"{args.movement}: captured motion has no simple movements to plot; plot a movement by name")
    try:
        from ..view.plot import plot_movement  # noqa: PLC0415
    except ImportError as exc:  # pragma: no cover
        raise CommandError(f"plotting needs matplotlib: pip install -e '.[view]' ({exc})") from None
    path = plot_movement(resolved.trajectory(args.rate), out)
    emit(args, {"path": str(path), "movement": resolved.name}, f"{path}: {resolved.name} plot")
    return 0
