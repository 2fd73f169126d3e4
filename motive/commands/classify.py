"""``motive classify``: name the classes of movements, with explanations.

motive classify NAME|FILE... [--initial POSE] [--spans] [--explain] [--near-misses] [--json | --jsonl]

Each input is a movement of the library (--db, else $MOTIVE_DB, else the
default database; until that exists, the shipped library files; the
reference examples salute, flagging_wave and listing_3_2 in any), a library text file (.toml: every movement in it, from
the initial pose and on the body its entry names) or a captured .bvh file
(read, retargeted onto the default body and classified from its
trajectory; --initial, --body and --feasible are for defined movements and
are refused with one). Open movements are reported as always / sometimes /
never per class. --spans lists every occurrence of every class with its
start and end (seconds) instead of the classes of the whole input. --jsonl
prints one JSON object per input (per span with --spans) as soon as it is
found, so many inputs run in one process.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any, Iterator

from .._text import count_of
from ..cli import CommandError, emit
from ._capture import add_capture_arguments, capture_kind
from ._limits import add_max_samples, bounded_int, limit_error
from ._dbopts import DB_HELP
from ._source import INITIAL_HELP, MOVEMENT_REMEDY, Source, not_a_movement, read_toml, recogniser


def register(sub: argparse._SubParsersAction, common: argparse.ArgumentParser) -> None:
    p = sub.add_parser("classify", parents=[common], help="classify movements (library names, .toml or .bvh files)",
                       description=__doc__.split("\n\n")[1] if __doc__ else None)
    p.add_argument("inputs", nargs="+", metavar="NAME|FILE")
    p.add_argument("--initial", metavar="POSE", help=INITIAL_HELP + " (for defined movements)")
    p.add_argument("--explain", action="store_true",
                   help="show the event stream with times, parse trees, probabilities and criteria margins")
    p.add_argument("--spans", action="store_true", help="every occurrence of every class, with start and end times")
    p.add_argument("--near-misses", action="store_true", help="also show classes that narrowly failed, and why")
    p.add_argument("--jsonl", action="store_true", help="one JSON object per input, one per line")
    p.add_argument("--db", metavar="URL", default=None, help=DB_HELP)
    p.add_argument("--classes", metavar="PATH", action="append", help="library files or folders to read classes from instead")
    p.add_argument("--body", metavar="BODY", help="a library body to apply the movements to (its joint limits count with --feasible)")
    p.add_argument("--feasible", action="store_true",
                   help="exclude movements the body cannot perform: one that leaves a joint's range of motion gets no class, "
                        "and the violations are reported")
    from ..movement import MAX_MEMBERS  # noqa: PLC0415

    p.add_argument("--members", type=bounded_int(0, MAX_MEMBERS), default=24, metavar="N",
                   help=f"random members per open movement, 0 to {MAX_MEMBERS:,} (motive.movement.MAX_MEMBERS; default 24)")
    p.add_argument("--seed", type=bounded_int(0), default=0, help="seed for the members of open movements")
    add_capture_arguments(p)
    add_max_samples(p, "samples of a movement (the recogniser samples movements at 40 Hz)")
    p.set_defaults(func=run)


#: The options that apply to defined movements only; a captured .bvh input refuses them (see :func:`refuse_for_capture`).
MOVEMENT_ONLY = (("initial", "--initial"), ("body", "--body"), ("feasible", "--feasible"))


def refuse_for_capture(path: Path | str, args: argparse.Namespace) -> None:
    """A one-line :class:`CommandError` when ``args`` gives an option of :data:`MOVEMENT_ONLY` for a .bvh ``path``.

    Captured motion is recognised from its own frames, on the body it was
    retargeted to: it has no initial pose to replace, no body to move to
    and no movement to check against joint limits.
    """
    given = [flag for attr, flag in MOVEMENT_ONLY if getattr(args, attr, None)]
    if given:
        raise CommandError(f"{path}: captured motion is classified from its own frames; {', '.join(given)} "
                           f"{'is' if len(given) == 1 else 'are'} for defined movements (library names and .toml files)")


def toml_movements(path: Path, src: Source) -> Iterator[tuple[str, Any, Any, Any]]:
    """``(name, movement, initial pose, body)`` of every super movement a library file defines.

    The pose and body an entry names come from the file, else from the
    library (:meth:`Source.parts`); simple movements are parts, skipped.
    """
    doc = read_toml(path)
    for e in doc.movements:
        if not e.is_simple:
            body, pose = src.parts(e, doc)
            yield e.name, e.movement, pose, body


def _inputs(args: argparse.Namespace, src: Source) -> Iterator[tuple[str, str, Any]]:
    """``(name, kind, payload)``: kind ``movement`` (movement, pose, body) or ``capture``.

    ``--initial`` replaces every movement's own initial pose; a .bvh input
    with ``--initial``, ``--body`` or ``--feasible`` is refused (:func:`refuse_for_capture`).
    """
    from ..movement import SimpleMovement  # noqa: PLC0415

    initial = src.initial_pose(args.initial) if args.initial else None
    for text in args.inputs:
        path = Path(text)
        if capture_kind(path):  # a .bvh or a 3D keypoint file
            refuse_for_capture(path, args)
            yield text, "capture", path
            continue
        if path.suffix.lower() == ".toml":
            for name, mv, pose, body in toml_movements(path, src):
                yield name, "movement", (mv, initial if args.initial else pose, body)
            continue
        found = src.movement(text)  # the reference examples are known in every library
        if found is None:
            raise not_a_movement(text, src.names("movement"), MOVEMENT_REMEDY)
        mv, pose, body = found
        if isinstance(mv, SimpleMovement):
            raise CommandError(f"{text!r} is a simple movement (no joint): classify a super movement that applies it")
        yield text, "movement", (mv, initial if args.initial else pose, body)


def _classify_one(clf: Any, name: str, kind: str, payload: Any, args: argparse.Namespace) -> dict:
    explain = args.explain or args.near_misses
    if kind == "capture":
        from ._capture import read_trajectory  # noqa: PLC0415

        if not payload.exists():
            raise CommandError(f"{payload}: no such file")
        traj = read_trajectory(payload, args, recognise=True)
        source: dict = {"source": "bvh"}
        if capture_kind(payload) == "keypoints":  # what the points could not say, and the frames lost
            source = {"source": "keypoints", "dropped_frames": traj.dropped_frames,
                      "unknown_twist": list(traj.unknown_twist)}
        if args.spans:
            return {"input": name, **source, "spans": [s.to_dict() for s in clf.find(traj)]}
        r = clf.classify(traj, explain=explain, near_misses=args.near_misses)
        return {"input": name, **source, **_result_dict(r, explain), "_result": r}
    mv, pose, body = payload
    if getattr(args, "body_override", None) is not None:
        body = args.body_override
    if args.feasible and not mv.is_open:
        from ..kinematics import sample  # noqa: PLC0415
        from ..limits import check_trajectory  # noqa: PLC0415

        violations = check_trajectory(sample(mv, body, rate=30.0, initial=pose), body.limits)
        if violations:
            return {"input": name, "feasible": False, "body": body.name, "violations": [v.to_dict() for v in violations],
                    "matches": [], "_violations": violations}
    if mv.is_open:
        verdicts = clf.classify_open(mv, pose, body, members=args.members, seed=args.seed)
        return {"input": name, "open": True, "classes": [v.to_dict() for v in verdicts if v.verdict != "never"]}
    if args.spans:
        return {"input": name, "spans": [s.to_dict() for s in clf.find(mv, initial=pose, body=body)]}
    r = clf.classify(mv, pose, body, explain=explain, near_misses=args.near_misses)
    return {"input": name, **_result_dict(r, explain), "_result": r}


def _result_dict(r: Any, explain: bool) -> dict:
    d = r.to_dict(explain)
    if explain:
        d["tokens"] = [e.token for e in r.events]
    return d


def _match_text(m: dict) -> str:
    """``class (p)``, with the class it is reported within (``find`` gives that class's span for it)."""
    within = f", within {m['within']}" if m.get("within") else ""
    return f"{m['class']} ({m['probability']:.2f}{within})"


def _text(obj: dict, args: argparse.Namespace) -> str:
    r = obj.get("_result")
    if obj.get("open"):
        parts = [f"{c['class']} ({c['verdict']}, {c['members_in']}/{c['members']} members)" for c in obj["classes"]]
        return f"{obj['input']} (open): " + (", ".join(parts) or "no class")
    if obj.get("feasible") is False:
        vs = obj["_violations"]
        more = f" (+{len(vs) - 1} more)" if len(vs) > 1 else ""
        return f"{obj['input']}: cannot be performed by body {obj['body']!r}: {vs[0]}{more}"
    if "spans" in obj:
        head = f"{obj['input']}: " + (f"{count_of(len(obj['spans']), 'occurrence')}" if obj["spans"] else "no class found")
        return "\n".join([head] + [f"  {s['start']:8.2f} - {s['end']:8.2f} s  {s['class']}  (p = {s['probability']:.2f})"
                                    for s in obj["spans"]])
    names = [m["class"] for m in obj["matches"]]
    lines = [f"{obj['input']}: " + (", ".join(_match_text(m) for m in obj["matches"])
                                    if names else "no class")]
    if r is not None and (args.explain or args.near_misses):
        if r.events and args.explain:
            lines.append(f"  events ({len(r.events)}):")
            lines.extend("    " + str(e) for e in r.events[:200])
            if len(r.events) > 200:
                lines.append(f"    ... {len(r.events) - 200} more (--json lists them all)")
        for m in r.matches if args.explain else []:
            lines.append(f"  {m.name}")
            lines.extend(m.lines())
        for m in r.near_misses:
            lines.append(f"  near miss {m.name}: " + "; ".join(m.reasons()))
    elif args.explain or args.near_misses:
        for m in obj["matches"]:
            lines.append(f"  {m['class']}")
            lines.extend("    " + ("+ " if c["held"] else "- ") + c["detail"] for c in m.get("criteria", []))
        for m in obj.get("near_misses", []):
            lines.append(f"  near miss {m['class']}: " + "; ".join(m.get("reasons", [])))
    return "\n".join(lines)


def run(args: argparse.Namespace) -> int:
    from ..kinematics import SampleLimitError  # noqa: PLC0415

    src = Source(args.db)
    try:
        args.body_override = src.body(args.body) if args.body else None
        clf = recogniser(args, src)
        results = []
        for name, kind, payload in _inputs(args, src):
            try:
                obj = _classify_one(clf, name, kind, payload, args)
            except SampleLimitError as exc:
                raise limit_error(f"{name}: {exc.what}", exc) from None
            if args.jsonl:
                obj.pop("_result", None)
                obj.pop("_violations", None)
                if "spans" in obj:
                    for sp in obj["spans"]:
                        sys.stdout.write(json.dumps({"input": obj["input"], **sp}) + "\n")
                else:
                    sys.stdout.write(json.dumps(obj) + "\n")
                sys.stdout.flush()
            else:
                results.append(obj)
    finally:
        src.close()
    if args.jsonl:
        return 0
    data = [{k: v for k, v in o.items() if not k.startswith("_")} for o in results]
    emit(args, data if len(data) != 1 else data[0], "\n".join(_text(o, args) for o in results))
    return 0
