"""Carrying a movement from one body to another.

Bodies with the same joints and rest directions differ only in proportions:
a movement's rotations carry over unchanged and positions scale with the
segments. Bodies with other joint names or rest orientations need a
``mapping`` (source joint -> target joint) and a rest-pose alignment: for each
mapped joint ``j`` the rotation ``A_j`` that carries the target's rest segment
direction onto the source's (the shortest arc, body frame). A source local
orientation ``q`` then becomes ``A_p^-1 q A_j`` on the target (``p`` the
target joint's parent), so every mapped segment points the same way on both
bodies at every time. For a step that means: the same angle and pace, with
its axis expressed in the target joint's frame (``A_j^-1 n``), and an initial
pose that holds the alignment.
"""

from __future__ import annotations

from dataclasses import replace
from typing import Mapping

import numpy as np

from . import rotation as R
from ._text import plural
from .body import Body, Pose
from .kinematics import segment_direction
from .movement import Choice, Free, MovementError, SimpleMovement, Step, SuperMovement
from .paths import Cone, Waypoints

__all__ = ["retarget", "rest_alignment"]


def _arc(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Shortest rotation ``(4,)`` carrying unit vector ``a`` onto ``b``."""
    c = float(np.clip(np.dot(a, b), -1.0, 1.0))
    if c > 1 - 1e-12:
        return R.identity()
    ax = np.cross(a, b)
    if np.linalg.norm(ax) < 1e-12:  # opposite: any perpendicular axis
        ax = np.cross(a, [1.0, 0.0, 0.0])
        if np.linalg.norm(ax) < 1e-6:
            ax = np.cross(a, [0.0, 0.0, 1.0])
    return R.quat(np.arccos(c), ax)


def rest_alignment(source: Body, target: Body, mapping: Mapping[str, str]) -> dict[str, np.ndarray]:
    """``A_j`` per target joint: carries its rest segment direction onto the mapped source joint's."""
    out = {}
    for s, t in mapping.items():
        try:
            ds, dt = segment_direction(source, s), segment_direction(target, t)
        except Exception:
            out[t] = R.identity()
            continue
        out[t] = _arc(dt, ds)
    return out


def _turn_axis(ax, a_inv: np.ndarray):
    if ax is None or isinstance(ax, Free):
        return ax
    if isinstance(ax, Choice):
        return Choice(tuple(_turn_axis(v, a_inv) for v in ax.values))
    return tuple(float(x) for x in R.rotate(a_inv, np.asarray(ax)))


def _carry(m: SimpleMovement, a: np.ndarray) -> SimpleMovement:
    a_inv = R.conjugate(a)
    if m.path is None:
        return replace(m, axis=_turn_axis(m.axis, a_inv))
    if isinstance(m.path, Cone):
        return replace(m, path=replace(m.path, tilt=_turn_axis(m.path.tilt, a_inv)))
    if isinstance(m.path, Waypoints):
        qs = tuple(tuple(R.qmul(R.qmul(a_inv, q), a)) for q in m.path.orientations)
        return replace(m, path=Waypoints(qs))
    raise MovementError(f"retarget: cannot carry a {m.path.kind} path")  # pragma: no cover


def retarget(
    movement: SuperMovement,
    source: Body,
    target: Body,
    mapping: Mapping[str, str] | None = None,
    initial: Pose | None = None,
) -> tuple[SuperMovement, Pose]:
    """Carry ``movement`` (and its initial pose) from ``source`` to ``target``.

    Parameters
    ----------
    movement : SuperMovement
        Open or closed; open attributes stay open (axes are turned).
    source, target : Body
    mapping : dict, optional
        Source joint name -> target joint name. Default: every source joint
        the target also has, under its own name.
    initial : Pose, optional
        The initial pose on the source (default rest).

    Returns
    -------
    (SuperMovement, Pose)
        The movement on the target and the initial pose that goes with it
        (the rest pose when the rest directions agree).

    Raises
    ------
    MovementError
        Naming every moved joint that has no counterpart on the target.
    """
    if mapping is None:
        mapping = {j: j for j in source.joints if j in target}
    mapping = dict(mapping)
    missing = [j for j in movement.joints if j not in mapping]
    absent = [f"{j} -> {mapping[j]}" for j in movement.joints if j in mapping and mapping[j] not in target]
    if missing or absent:
        parts = []
        if missing:
            parts.append(f"{plural('joint', len(missing))} {', '.join(missing)} {'has' if len(missing) == 1 else 'have'} no counterpart on body {target.name!r}")
        if absent:
            parts.append(f"mapped {plural('joint', len(absent))} {', '.join(absent)} {'is' if len(absent) == 1 else 'are'} not on body {target.name!r}")
        raise MovementError("retarget: " + "; ".join(parts) + "; give a mapping for them")
    source.check_joints(list(mapping), what="retarget mapping")
    align = rest_alignment(source, target, mapping)
    back = {t: s for s, t in mapping.items()}

    def parent_alignment(t: str) -> np.ndarray:
        p = target.parent(t)
        return align.get(p, R.identity()) if p is not None else R.identity()

    tracks = []
    for j, seq in movement.tracks:
        t = mapping[j]
        a = align.get(t, R.identity())
        tracks.append((t, tuple(Step(s.delay, _carry(s.movement, a)) for s in seq)))
    out = SuperMovement(tuple(tracks), movement.name)

    init = {}
    for t in target.joints:
        s = back.get(t)
        q = initial[s] if (initial is not None and s is not None) else R.identity()
        qt = R.qmul(R.qmul(R.conjugate(parent_alignment(t)), q), align.get(t, R.identity())) if s is not None else R.identity()
        if R.angle_between(qt, R.identity()) > 1e-12:
            init[t] = qt
    return out, Pose(init, initial.name if initial is not None else "")
