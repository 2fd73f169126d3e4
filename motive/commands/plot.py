"""``motive plot``: joint angles and hand heights over time, with the simple movements marked."""

from __future__ import annotations

import argparse
from pathlib import Path

from ..cli import CommandError, emit
from ._capture import capture_error, capture_kind
from ._resolve import add_movement_arguments, resolve_movement


def register(sub: argparse._SubParsersAction, common: argparse.ArgumentParser) -> None:
    p = sub.add_parser(
        "plot",
        parents=[common],
        help="plot joint angles and wrist/hand heights of a movement over time",
        description="Plot a movement: joint angles from rest, wrist and hand heights, and its simple movements as spans "
                    "(matplotlib, the plot extra). A .bvh or 3D keypoint capture is fitted with simple movements "
                    "first, as motive import does.",
    )
    add_movement_arguments(p, "samples (a defined movement at --rate)",
                           rate="samples per second of a defined movement (default 60); for a 3D keypoint file, "
                                "its frames per second, ignoring the file's times (default: its times at their "
                                "median rate)")
    p.add_argument("-o", "--output", required=True, metavar="FILE", help="image file (.png, .svg or .pdf)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    out = Path(args.output)
    if out.suffix.lower() not in (".png", ".svg", ".pdf"):
        raise CommandError(f"{out}: the output must end in .png, .svg or .pdf")
    if out.parent and not out.parent.exists():
        raise CommandError(f"{out}: directory {out.parent} does not exist")
    from ._capture import rate_of  # noqa: PLC0415

    args.rate = rate_of(args) or 60.0  # one --rate: a movement's sampling, a keypoint file's frames
    from ..view.plot import plot_movement  # noqa: PLC0415

    resolved = resolve_movement(args.movement, args)
    if resolved.source == "bvh" and capture_kind(args.movement) == "keypoints":
        from ..mocap import KeypointError, capture_from_keypoints  # noqa: PLC0415

        try:  # fitted as motive import fits it (read again: resolve_movement kept the trajectory only)
            trajectory = capture_from_keypoints(args.movement, args.skeleton, rate=rate_of(args), name=resolved.name,
                                                report=False, partial=args.partial).trajectory
        except KeypointError as exc:
            raise capture_error(args.movement, exc) from None
    elif resolved.source == "bvh":  # the capture as captured, its fitted simple movements as the schedule
        from ..mocap import capture_from_bvh  # noqa: PLC0415

        try:  # the file as resolve_movement read it (--lenient, --skeleton, --partial)
            trajectory = capture_from_bvh(resolved.bvh, args.skeleton, name=resolved.name, report=False,
                                          partial=args.partial).trajectory
        except (ValueError, KeyError) as exc:
            raise capture_error(args.movement, exc) from None
    else:
        trajectory = resolved.trajectory(args.rate, args.max_samples, "give a lower --rate")
    try:
        path = plot_movement(trajectory, out, title=resolved.name)
    except ImportError as exc:  # matplotlib missing: the message says which extra to install
        raise CommandError(str(exc)) from None
    emit(args, {"path": str(path), "movement": resolved.name}, f"{path}: {resolved.name} plot")
    return 0
