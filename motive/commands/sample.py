"""``motive sample``: where a joint goes over time, as a table."""

from __future__ import annotations

import argparse

import numpy as np

from ..cli import CommandError, emit
from ..kinematics import MAX_SAMPLES, sample
from ._resolve import add_movement_arguments, resolve_movement


def register(sub: argparse._SubParsersAction, common: argparse.ArgumentParser) -> None:
    p = sub.add_parser(
        "sample",
        parents=[common],
        help="sample a movement and print a joint's position over time",
        description="Sample a movement (salute, flagging_wave, listing_3_2, a library movement, a .toml or a .bvh file) "
                    "on its body and print where a joint goes, in metres (+x the body's left, +y up, +z ahead).",
    )
    add_movement_arguments(p)
    p.add_argument("--joint", default="right_wrist", metavar="JOINT", help="joint to report (default right_wrist)")
    p.add_argument("--every", type=float, default=1.0, metavar="SECONDS", help="time between rows (default 1 s)")
    p.add_argument("--max-samples", type=int, default=MAX_SAMPLES, metavar="N",
                   help=f"refuse to take more than N samples (rows); default {MAX_SAMPLES:,}")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    if not (args.every > 0 and np.isfinite(args.every)):
        raise CommandError(f"--every must be a finite number of seconds > 0, got {args.every}")
    if args.max_samples < 1:
        raise CommandError(f"--max-samples must be >= 1, got {args.max_samples}")
    resolved = resolve_movement(args.movement, args)
    span = resolved.movement.end if resolved.movement is not None else None
    if span is not None and span / args.every + 1 > args.max_samples:
        raise CommandError(f"--every {args.every:g} s gives {span / args.every + 1:,.0f} rows for a {span:g} s movement, "
                           f"more than --max-samples {args.max_samples:,}; give a larger --every or raise --max-samples")
    body = resolved.body
    if args.joint not in body:
        raise CommandError(f"body {body.name!r} has no joint {args.joint!r}; its joints are {', '.join(body.joints)}")
    if resolved.movement is not None:  # sampled at the rows' times only
        times = np.append(np.arange(0.0, span, args.every), span) if span > 0 else np.zeros(1)
        traj = sample(resolved.movement, body, times=times, initial=resolved.initial, max_samples=args.max_samples)
        k = np.arange(len(times))
    else:  # captured motion: the recorded frames
        traj = resolved.trajectory(120.0)
        times = np.append(np.arange(traj.times[0], traj.times[-1], args.every), traj.times[-1])
        k = np.clip(np.searchsorted(traj.times, times), 0, len(traj.times) - 1)
    pos = traj.positions[k, body.index(args.joint)]
    rows = [{"t": float(traj.times[i]), "x": float(p[0]), "y": float(p[1]), "z": float(p[2])} for i, p in zip(k, pos)]
    lines = [f"{resolved.name}: {args.joint} position (metres; +x body's left, +y up, +z ahead)",
             f"{'t (s)':>7} {'x':>7} {'y':>7} {'z':>7}"]
    lines += [f"{r['t']:7.2f} {r['x']:7.3f} {r['y']:7.3f} {r['z']:7.3f}" for r in rows]
    emit(args, {"movement": resolved.name, "joint": args.joint, "rows": rows}, "\n".join(lines))
    return 0
