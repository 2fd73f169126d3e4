"""``motive sample``: where the joints of a reference movement go over time."""

from __future__ import annotations

import argparse

import numpy as np

from ..cli import CommandError, emit


def register(sub: argparse._SubParsersAction, common: argparse.ArgumentParser) -> None:
    p = sub.add_parser(
        "sample",
        parents=[common],
        help="sample a built-in reference movement and print joint positions",
        description="Sample one of the reference's movements (salute, flagging_wave, listing_3_2) on the default body.",
    )
    p.add_argument("movement", choices=sorted(_MOVEMENTS), help="which reference movement")
    p.add_argument("--joint", default="right_wrist", help="joint to report (default right_wrist)")
    p.add_argument("--every", type=float, default=1.0, metavar="SECONDS", help="time between rows (default 1 s)")
    p.set_defaults(func=run)


def _movements():
    from .. import examples

    return {"salute": examples.salute, "flagging_wave": examples.flagging_wave, "listing_3_2": examples.listing_3_2}


_MOVEMENTS = ("salute", "flagging_wave", "listing_3_2")


def run(args: argparse.Namespace) -> int:
    from ..body import default_body
    from ..kinematics import sample

    if not args.every > 0:
        raise CommandError(f"--every must be > 0, got {args.every}")
    movement = _movements()[args.movement]()
    body = default_body()
    if args.joint not in body:
        raise CommandError(f"the default body has no joint {args.joint!r}; its joints are {', '.join(body.joints)}")
    end = movement.end
    times = np.append(np.arange(0.0, end, args.every), end)
    tr = sample(movement, body, times=times)
    pos = tr.position(args.joint)
    rows = [{"t": float(t), "x": float(p[0]), "y": float(p[1]), "z": float(p[2])} for t, p in zip(times, pos)]
    lines = [f"{movement.name}: {args.joint} position (metres; +x body's left, +y up, +z ahead)",
             f"{'t (s)':>7} {'x':>7} {'y':>7} {'z':>7}"]
    lines += [f"{r['t']:7.2f} {r['x']:7.3f} {r['y']:7.3f} {r['z']:7.3f}" for r in rows]
    emit(args, {"movement": movement.name, "joint": args.joint, "rows": rows}, "\n".join(lines))
    return 0
