"""What ``--matches`` shows: a movement beside an exemplar of each class it matches."""

from __future__ import annotations

import argparse
from typing import Any

from ..cli import CommandError
from ._resolve import Resolved

__all__ = ["matches_for"]


def _classify(resolved: Resolved, path: str, args: argparse.Namespace):
    from ..recognition import default_recogniser  # noqa: PLC0415

    rec = default_recogniser()
    if resolved.source == "bvh":
        from ._trajectory import read_trajectory  # noqa: PLC0415

        return rec.classify(read_trajectory(path, getattr(args, "skeleton", None)), explain=False)
    return rec.classify(resolved.movement, resolved.initial, resolved.body, explain=False)


def _exemplars(args: argparse.Namespace) -> tuple[dict[str, tuple[str, ...]], Any]:
    """Class name -> exemplar names, and a function giving (movement, initial pose) by name."""
    from ..recognition.classes import LIBRARY_DIR  # noqa: PLC0415
    from ..notation import read_paths  # noqa: PLC0415

    try:
        from ..store import Library  # noqa: PLC0415

        lib = Library(getattr(args, "db", None))
    except Exception:  # no library database: the shipped text files
        lib = None
    if lib is not None:
        with lib:
            classes = {c.name: tuple(c.exemplars) for c in lib.entries("class")}
            movements = {e.name: e for e in lib.entries("movement")}
            poses = {e.name: e.pose for e in lib.entries("pose")}
    else:
        doc = read_paths([LIBRARY_DIR])
        classes = {c.name: tuple(c.exemplars) for c in doc.classes}
        movements = {e.name: e for e in doc.movements}
        poses = {e.name: e.pose for e in doc.poses}

    def get(name: str):
        e = movements[name]
        return e.movement, (poses.get(e.pose) if e.pose else None)

    return classes, get


def matches_for(resolved: Resolved, path: str, args: argparse.Namespace, most: int = 3) -> tuple[list[Any], list[str]]:
    """The movement's trajectory and those of exemplars of its best ``most`` classes, with labels.

    Classes are taken in the classifier's ranking; an adverb-qualified match
    ("raise_right_hand slowly") shows the plain class's exemplar once.
    """
    from ..kinematics import sample  # noqa: PLC0415

    result = _classify(resolved, path, args)
    classes, get = _exemplars(args)
    trajs, labels = [resolved.trajectory(60.0)], [f"{resolved.name}"]
    seen: set[str] = set()
    for name in result.names:
        base = name.split(" ")[0]
        if base in seen or base not in classes or not classes[base]:
            continue
        seen.add(base)
        ex = next((x for x in classes[base] if x != resolved.name), classes[base][0])
        movement, initial = get(ex)
        trajs.append(sample(movement, resolved.body if resolved.source != "bvh" else None, rate=60.0, initial=initial))
        labels.append(f"{name}: {ex}")
        if len(trajs) > most:
            break
    if len(trajs) == 1:
        raise CommandError(f"{resolved.name} matches no class with an exemplar; motive classify {path} --near-misses says why")
    return trajs, labels
