"""What ``--matches`` shows: a movement beside an exemplar of each class it matches."""

from __future__ import annotations

import argparse
from typing import Any

from ..cli import CommandError
from ._resolve import Resolved
from ._source import Source, recogniser

__all__ = ["matches_for", "moved_joints", "peak_time"]


def _classify(resolved: Resolved, path: str, args: argparse.Namespace, src: Source):
    """The recogniser's result for the movement (with the classes ``--db`` gives, see :func:`recogniser`) and its trajectory."""
    rec = recogniser(args, src)
    if resolved.source == "bvh":
        from ._capture import read_trajectory  # noqa: PLC0415

        traj = read_trajectory(path, args, resolved.bvh, recognise=True)
        return rec.classify(traj, explain=False), traj
    result = rec.classify(resolved.movement, resolved.initial, resolved.body, explain=False)
    return result, resolved.trajectory(30.0)


#: A joint counts as moved when its local orientation turns this far (radians, 30 degrees) from its first one.
MOVED_ANGLE = 0.5236


def moved_joints(trajectory: Any) -> frozenset[str]:
    """Joints of ``trajectory`` whose local orientation turns at least :data:`MOVED_ANGLE` from the first frame.

    One measure for defined movements and fitted captures alike (a capture's
    fit has simple movements on every joint, most of them small).
    """
    from ..rotation import angle_between  # noqa: PLC0415

    local = trajectory.local  # (T, J, 4)
    turned = angle_between(local[:1], local).max(axis=0)  # (J,)
    return frozenset(j for j, a in zip(trajectory.body.joints, turned) if a >= MOVED_ANGLE)


def peak_time(trajectory: Any) -> float:
    """The time (seconds) at which the joints of ``trajectory`` are turned furthest from their first pose, in all.

    When that pose is held, the middle of the first time it is held (within
    2% of the largest turn).

    The still ``render --matches`` shows by default: a capture that raises a
    hand and lowers it again is shown with the hand up, not at its end.
    """
    import numpy as np  # noqa: PLC0415

    from ..rotation import angle_between, conjugate, qmul  # noqa: PLC0415

    q = getattr(trajectory, "local", None)
    if q is None:  # a played-back capture keeps body-frame orientations: make them local to each parent
        g = np.asarray(trajectory.orientations)
        parents = np.asarray(trajectory.body.parents)
        q = g.copy()
        has = parents >= 0
        q[:, has] = qmul(conjugate(g[:, parents[has]]), g[:, has])
        q[:, ~has] = q[:1, ~has]  # the root's turning (where the capture faces) is not the gesture
    from ..view.scene import held_peak  # noqa: PLC0415

    turned = angle_between(q[:1], q).sum(axis=1)  # (T,)
    return held_peak(turned, trajectory.times)  # the middle of the first time it is held there


def _exemplars(src: Source) -> tuple[dict[str, tuple[tuple[str, ...], tuple[str, ...]]], Any]:
    """Class name -> (exemplar names, classes it refines), and a function giving (movement, initial pose) by name.

    From where the recogniser's classes come from (:meth:`Source.class_entries`): the library read
    when it defines classes, else the shipped files.
    """
    classes = {c.name: (tuple(c.exemplars), tuple(c.refines)) for c in src.class_entries("class")}
    movements = {e.name: e for e in src.class_entries("movement")}
    poses = {e.name: e.pose for e in src.class_entries("pose")}

    def get(name: str):
        e = movements[name]
        return e.movement, (poses.get(e.pose) if e.pose else None)

    return classes, get


def _pick(base: str, matched: list[str], classes: dict, joints: frozenset[str], get: Any, shown: set[str]) -> str | None:
    """The exemplar to show for class ``base``: not the input, not shown already, most like the input.

    Candidates are the class's own exemplars and those of the matched classes
    that refine it; the one moving the most of the same joints (Jaccard
    index against :func:`moved_joints` of the input) wins, the class's own
    first on a tie.
    """
    own = classes[base][0]
    refining = [x for m in matched if m != base and base in classes.get(m, ((), ()))[1] for x in classes[m][0]]
    candidates = [x for x in dict.fromkeys([*own, *refining]) if x not in shown]
    if not candidates:
        return None

    def score(k_name: tuple[int, str]) -> tuple[float, int]:
        k, name = k_name
        moved = frozenset(get(name)[0].joints)  # an exemplar moves every joint it names
        union = len(moved | joints) or 1
        return (len(moved & joints) / union, -k)

    return max(enumerate(candidates), key=score)[1]


def matches_for(resolved: Resolved, path: str, args: argparse.Namespace, most: int = 3) -> tuple[list[Any], list[str]]:
    """The movement's trajectory and those of exemplars of its best ``most`` classes, with labels.

    Classes are taken in the classifier's ranking; an adverb-qualified match
    ("raise_right_hand slowly") shows the plain class's exemplar once. The
    input itself is never shown as an exemplar beside itself (see :func:`_pick`).
    """
    from ..kinematics import sample  # noqa: PLC0415

    with Source(getattr(args, "db", None)) as src:
        result, traj = _classify(resolved, path, args, src)
        classes, get = _exemplars(src)
    trajs, labels = [resolved.trajectory(60.0)], [f"{resolved.name}"]
    matched = list(dict.fromkeys(n.split(" ")[0] for n in result.names))
    joints = moved_joints(traj)
    shown: set[str] = {resolved.name}
    itself: list[str] = []  # classes whose only exemplar is the input: said on the input's own label
    for base in matched:
        if base not in classes or not classes[base][0]:
            continue
        ex = _pick(base, matched, classes, joints, get, shown)
        if ex is None:
            if resolved.name in classes[base][0]:
                itself.append(base)
            continue
        shown.add(ex)
        movement, initial = get(ex)
        trajs.append(sample(movement, resolved.body if resolved.source != "bvh" else None, rate=60.0, initial=initial))
        labels.append(f"{base}: {ex}")
        if len(trajs) > most:
            break
    if itself:
        labels[0] = f"{resolved.name}: exemplar of {', '.join(itself)}"
    if len(trajs) == 1 and not itself:
        raise CommandError(f"{resolved.name} matches no class with an exemplar; motive classify {path} --near-misses says why")
    return trajs, labels
