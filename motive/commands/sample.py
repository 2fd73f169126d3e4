"""``motive sample``: where a joint goes over time, as a table."""

from __future__ import annotations

import argparse

import numpy as np

from ..cli import CommandError, did_you_mean, emit
from ..kinematics import sample
from ._limits import check_count
from ._resolve import add_movement_arguments, resolve_movement


def register(sub: argparse._SubParsersAction, common: argparse.ArgumentParser) -> None:
    p = sub.add_parser(
        "sample",
        parents=[common],
        help="sample a movement and print a joint's position over time",
        description="Sample a movement (salute, flagging_wave, listing_3_2, a library movement, a .toml or a .bvh file) "
                    "on its body and print where a joint goes, in metres (+x the body's left, +y up, +z ahead).",
    )
    add_movement_arguments(p, "samples (rows)")
    p.add_argument("--joint", default="right_wrist", metavar="JOINT", help="joint to report (default right_wrist)")
    p.add_argument("--every", type=float, default=1.0, metavar="SECONDS", help="time between rows (default 1 s)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    if not (args.every > 0 and np.isfinite(args.every)):
        raise CommandError(f"--every must be a finite number of seconds > 0, got {args.every}")
    resolved = resolve_movement(args.movement, args)
    traj = resolved.trajectory() if resolved.movement is None else None  # a capture: the recorded frames
    span = resolved.movement.end if traj is None else float(traj.times[-1] - traj.times[0])
    check_count(span / args.every + 1, args, f"--every {args.every:g} s",
                f"rows for a {span:g} s {'movement' if traj is None else 'capture'}", "give a larger --every")
    body = resolved.body
    if args.joint not in body:
        hint = did_you_mean(args.joint, body.joints)
        raise CommandError(f"body {body.name!r} has no joint {args.joint!r}"
                           + (hint or f"; its joints are {', '.join(body.joints)}"))
    if traj is None:  # sampled at the rows' times only
        times = np.append(np.arange(0.0, span, args.every), span) if span > 0 else np.zeros(1)
        traj = sample(resolved.movement, body, times=times, initial=resolved.initial, max_samples=args.max_samples)
        k = np.arange(len(times))
    else:  # captured motion: the recorded frame nearest each row's time
        tt = traj.times
        times = np.append(np.arange(tt[0], tt[-1], args.every), tt[-1])
        k = np.clip(np.searchsorted(tt, times), 1, max(len(tt) - 1, 1))
        if len(tt) > 1:
            k -= times - tt[k - 1] <= tt[k] - times
        else:
            k[:] = 0
        k = k[np.r_[True, np.diff(k) > 0]]  # a row per frame when --every is shorter than a frame
    pos = traj.positions[k, body.index(args.joint)]
    rows = [{"t": float(traj.times[i]), "x": float(p[0]), "y": float(p[1]), "z": float(p[2])} for i, p in zip(k, pos)]
    lines = [f"{resolved.name}: {args.joint} position (metres; +x body's left, +y up, +z ahead)",
             f"{'t (s)':>7} {'x':>7} {'y':>7} {'z':>7}"]
    lines += [f"{r['t']:7.2f} {r['x']:7.3f} {r['y']:7.3f} {r['z']:7.3f}" for r in rows]
    emit(args, {"movement": resolved.name, "joint": args.joint, "rows": rows}, "\n".join(lines))
    return 0
