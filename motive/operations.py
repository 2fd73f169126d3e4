"""Operations on movements (Sec. 2.2.4): pure functions returning new movements.

Any function that returns a movement is an operation; these are the ones
motive ships. None of them changes its arguments.

Curved paths (:mod:`motive.paths`): :func:`scale_time`, :func:`append`,
:func:`merge` and :func:`repeat` keep a step's path as it is; :func:`mirror`
reflects it (a cone's tilt axis and every waypoint are mirrored like an
axis); :func:`combine_rotation` and :func:`combine` need fixed-axis
rotations and refuse a path, since two routes do not multiply into one.
"""

from __future__ import annotations

import math
from dataclasses import replace
from typing import Any

import numpy as np

from . import rotation as R
from .body import mirror_name
from .movement import Choice, Free, MovementError, Range, SimpleMovement, Step, SuperMovement
from .paths import Cone, Waypoints
from .timing import combine_interp

__all__ = [
    "combine_rotation",
    "combine_interp",
    "combine_duration",
    "combine",
    "append",
    "merge",
    "scale_time",
    "mirror",
    "repeat",
]


def combine_rotation(first: Any, second: Any) -> Any:
    """Combined rotation ``q2 * q1`` (Definition 2.6); the order matters.

    With quaternions ``(..., 4)`` returns the product. With two closed simple
    movements returns a new simple movement whose rotation is the product and
    whose interpolation and duration are those of ``first``.
    """
    if isinstance(first, SimpleMovement) and isinstance(second, SimpleMovement):
        for m in (first, second):
            if m.path is not None:
                raise MovementError(f"combine_rotation: a movement with a {m.path.kind} path has no single rotation to combine")
        q = R.qmul(second.rotation, first.rotation)
        angle, ax = R.as_angle_axis(q)
        return SimpleMovement(float(angle), tuple(ax), first.interp, first.duration)
    return R.qmul(second, first)


def combine_duration(d1: float, d2: float, alpha: float = 0.5) -> float:
    """Weighted duration ``alpha d1 + (1 - alpha) d2`` (Definition 2.8), seconds."""
    if not 0.0 <= alpha <= 1.0:
        raise MovementError(f"combine_duration: alpha must be in [0, 1], got {alpha!r}")
    return alpha * float(d1) + (1.0 - alpha) * float(d2)


def combine(first: SimpleMovement, second: SimpleMovement, alpha: float = 0.5) -> SimpleMovement:
    """A simple movement combining two: rotation ``q2 q1``, blended interpolation and duration."""
    rot = combine_rotation(first, second)
    return SimpleMovement(
        rot.angle,
        rot.axis,
        combine_interp(first.interp, second.interp, alpha),
        combine_duration(first.duration, second.duration, alpha),
    )


def append(movement: SuperMovement, simple: SimpleMovement, joint: str, delay: Any = 0.0) -> SuperMovement:
    """Append ``simple`` after ``delay`` to ``joint``'s sequence (Definition 2.9).

    A joint without a sequence gets a new one.
    """
    tracks = [(j, seq) for j, seq in movement.tracks]
    step = Step(delay, simple)
    for i, (j, seq) in enumerate(tracks):
        if j == joint:
            tracks[i] = (j, seq + (step,))
            break
    else:
        tracks.append((joint, (step,)))
    return SuperMovement(tuple(tracks), movement.name)


def merge(a: SuperMovement, b: SuperMovement, *, on_shared: str = "sequence") -> SuperMovement:
    """A super movement with the simple movements of both.

    Joints in only one argument keep their sequence. On a joint both move,
    ``on_shared="sequence"`` (default) runs ``b``'s steps after ``a``'s;
    ``"error"`` refuses.
    """
    if on_shared not in ("sequence", "error"):
        raise MovementError(f"merge: on_shared must be 'sequence' or 'error', got {on_shared!r}")
    tracks = dict(a.tracks)
    for j, seq in b.tracks:
        if j in tracks:
            if on_shared == "error":
                raise MovementError(f"merge: both movements move joint {j!r}")
            tracks[j] = tracks[j] + seq
        else:
            tracks[j] = seq
    name = a.name if a.name == b.name else (f"{a.name}+{b.name}" if a.name and b.name else a.name or b.name)
    return SuperMovement(tuple(tracks.items()), name)


def _scale(v: Any, k: float) -> Any:
    if isinstance(v, Free):
        return v
    if isinstance(v, Range):
        a, b = v.lo * k, v.hi * k
        return Range(min(a, b), max(a, b))
    if isinstance(v, Choice):
        return Choice(tuple(_scale(x, k) for x in v.values))
    return float(v) * k


def scale_time(movement: SuperMovement | SimpleMovement, factor: float) -> Any:
    """Every duration and delay times ``factor``: ``2`` is twice as slow, ``0.5`` twice as fast."""
    if not math.isfinite(factor) or factor <= 0:
        raise MovementError(f"scale_time: factor must be > 0, got {factor!r}")
    if isinstance(movement, SimpleMovement):
        return replace(movement, duration=_scale(movement.duration, factor))
    return SuperMovement(
        tuple(
            (j, tuple(Step(_scale(s.delay, factor), scale_time(s.movement, factor)) for s in seq))
            for j, seq in movement.tracks
        ),
        movement.name,
    )


def _mirror_axis(ax: Any) -> Any:
    if isinstance(ax, Free):
        return ax
    if isinstance(ax, Choice):
        return Choice(tuple(_mirror_axis(x) for x in ax.values))
    x, y, z = ax
    return (x, -y, -z)


def mirror(movement: SuperMovement | SimpleMovement) -> Any:
    """Left and right swapped: joints renamed ``left_`` <-> ``right_`` and every
    rotation reflected through the sagittal plane (``x -> -x``), so an axis
    ``(x, y, z)`` becomes ``(x, -y, -z)`` with the same angle.
    """
    if isinstance(movement, SimpleMovement):
        if movement.path is None:
            return replace(movement, axis=_mirror_axis(movement.axis))
        if isinstance(movement.path, Cone):
            # the cone's axis is a direction (mirrored as a vector), so the
            # reflected sweep goes round it the other way: the turns change sign
            return replace(movement, path=replace(movement.path, tilt=_mirror_axis(movement.path.tilt),
                                                  turns=_scale(movement.path.turns, -1.0)))
        return replace(movement, path=Waypoints(tuple((w, x, -y, -z) for w, x, y, z in movement.path.orientations)))
    return SuperMovement(
        tuple((mirror_name(j), tuple(Step(s.delay, mirror(s.movement)) for s in seq)) for j, seq in movement.tracks),
        movement.name,
    )


def repeat(movement: SuperMovement, count: int, pause: float = 0.0) -> SuperMovement:
    """The whole movement ``count`` times, each repetition starting ``pause``
    seconds after the previous one ends on every joint (closed movements)."""
    if isinstance(count, bool) or not isinstance(count, (int, np.integer)) or count < 1:
        raise MovementError(f"repeat: count must be a whole number >= 1, got {count!r}")
    if not math.isfinite(pause) or pause < 0:
        raise MovementError(f"repeat: pause must be >= 0, got {pause!r}")
    end = movement.end
    tracks = []
    for j, seq in movement.tracks:
        if not seq:  # a joint named without steps stays without steps
            tracks.append((j, seq))
            continue
        joint_end = sum(s.delay + s.movement.duration for s in seq)
        out = list(seq)
        for _ in range(count - 1):
            first = seq[0]
            out.append(Step(first.delay + (end - joint_end) + pause, first.movement))
            out.extend(seq[1:])
        tracks.append((j, tuple(out)))
    return SuperMovement(tuple(tracks), movement.name)
