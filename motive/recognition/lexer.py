"""The lexer: a movement becomes a sequence of terminals for the grammar.

Each simple movement becomes a token ``"<joint>.<anatomical movement>"``,
named from its rotation axis in the joint's own frame (the frame the
movement's axis is given in), so any axis is named:

* the axis's largest component decides the plane of movement (ties go to x,
  then z, then y);
* x -- **flexion / extension**: on shoulders, elbows, wrists, hands, hips and
  ankles a rotation about ``-x`` moves the distal segment forward (flexion);
  on knees about ``+x`` (the shank goes back); on the spine, neck and head about
  ``+x`` (the column bends forward);
* z -- **abduction / adduction** on sided joints: about ``-z`` the right limb
  moves out to the right (abduction), about ``+z`` the left one; on the
  column, **lateral_flexion_left** (``-z``) / **lateral_flexion_right**;
* y -- **internal / external rotation** on sided joints: about ``+y`` the right
  limb turns inward (internal), about ``-y`` the left one; on the column,
  **rotation_left** (``+y``) / **rotation_right**.

Joints the naming does not know (another body's names) get
``"<joint>.rotation_<+|-><axis>"``.

Timing: steps are ordered by start time. Steps on *different* joints that
start together (within ``together`` seconds, or a quarter of the shorter
step) form one **group** token: its parts sorted, joined by ``+``
(``"right_elbow.flexion+right_shoulder.flexion"``), so simultaneity is one
canonical symbol whatever order the tracks were written in. A pause of at
least ``rest`` seconds in which no joint moves is a ``"rest"`` token. Steps
turning by less than ``min_angle`` radians are ignored (captured motion fits
many tiny corrections).

The grammar reads a group as its sorted parts between ``"{"`` and ``"}"``
(Fig. 4.2 writes the simultaneous case as ``{shoulder movement, elbow
movement}``); see :meth:`Token.terminals`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Iterable

import numpy as np

from ..movement import SuperMovement

__all__ = ["Token", "lex", "anatomical_name", "token_texts"]

_FORWARD_NEG_X = ("shoulder", "elbow", "wrist", "hand", "hip", "ankle", "toe")
_FORWARD_POS_X = ("knee",)
_COLUMN = ("spine", "neck", "head", "hip_root", "chest", "pelvis")


def _kind(joint: str) -> tuple[str, str]:
    """``(side, base)``: side ``"right"``, ``"left"`` or ``""``."""
    for side in ("right", "left"):
        if joint.startswith(side + "_"):
            return side, joint[len(side) + 1:]
    return "", joint


_NAMES: dict[tuple, str] = {}


def anatomical_name(joint: str, axis: Iterable[float], angle: float = 1.0) -> str:
    """The anatomical movement of rotating ``joint`` by ``angle`` about ``axis`` (its own frame).

    >>> anatomical_name("right_shoulder", (-1, 0, 0))
    'flexion'
    >>> anatomical_name("left_shoulder", (0, 0, 1))
    'abduction'
    """
    ax = tuple(axis)
    key = (joint, ax, angle < 0)
    name = _NAMES.get(key)
    if name is None:
        name = _anatomical_name(joint, ax, angle)
        if len(_NAMES) < 65536:
            _NAMES[key] = name
    return name


def _anatomical_name(joint: str, axis: tuple, angle: float) -> str:
    a = np.asarray(axis, dtype=np.float64)
    if angle < 0:
        a = -a
    ax = np.abs(a)
    k = 0 if ax[0] >= max(ax[1], ax[2]) - 1e-9 else (2 if ax[2] >= ax[1] - 1e-9 else 1)
    s = 1.0 if a[k] >= 0 else -1.0
    side, base = _kind(joint)
    column = (not side) and (base in _COLUMN or base == "hip")
    if k == 0:
        if base in _FORWARD_POS_X or column:
            return "flexion" if s > 0 else "extension"
        if side or base in _FORWARD_NEG_X:
            return "flexion" if s < 0 else "extension"
    elif k == 2:
        if side == "right":
            return "abduction" if s < 0 else "adduction"
        if side == "left":
            return "abduction" if s > 0 else "adduction"
        if column:
            return "lateral_flexion_left" if s < 0 else "lateral_flexion_right"
    else:
        if side == "right":
            return "internal_rotation" if s > 0 else "external_rotation"
        if side == "left":
            return "internal_rotation" if s < 0 else "external_rotation"
        if column:
            return "rotation_left" if s > 0 else "rotation_right"
    return f"rotation_{'+' if s > 0 else '-'}{'xyz'[k]}"


@dataclass(frozen=True)
class Token:
    """One lexical unit of a movement.

    Attributes
    ----------
    text : str
        ``"right_shoulder.flexion"``, a group ``"a+b"`` (parts sorted) or ``"rest"``.
    parts : tuple of str
        The single tokens (one for a simple movement, none for a rest).
    start, end : float
        Seconds.
    """

    text: str
    parts: tuple[str, ...]
    start: float
    end: float

    @property
    def is_group(self) -> bool:
        return len(self.parts) > 1

    def terminals(self) -> tuple[str, ...]:
        """What the grammar reads: a part, ``"{" part part ... "}"`` for a group, or ``"rest"``."""
        if not self.parts:
            return (self.text,)
        if len(self.parts) == 1:
            return self.parts
        return ("{",) + self.parts + ("}",)

    def to_dict(self) -> dict:
        return {"token": self.text, "start": round(self.start, 4), "end": round(self.end, 4)}


def lex(movement: SuperMovement, *, min_angle: float = 0.1, together: float = 0.15, rest: float = 0.5) -> list[Token]:
    """Tokens of a closed movement (see the module docstring).

    Parameters
    ----------
    movement : SuperMovement
        Closed.
    min_angle : float
        Steps turning less than this (radians) are left out.
    together : float
        Steps on different joints starting within this many seconds (or within a
        quarter of the shorter step) are simultaneous.
    rest : float
        A pause of at least this many seconds with no joint moving is a ``rest`` token.
    """
    events: list[tuple[float, float, str, str]] = []
    for joint, seq in movement.tracks:
        clock = 0.0
        for s in seq:
            m = s.movement
            start = clock + float(s.delay)
            clock = start + float(m.duration)
            angle, ax = _angle_axis(m)
            if abs(angle) < min_angle:
                continue
            events.append((start, clock, joint, f"{joint}.{anatomical_name(joint, ax, angle)}"))
    events.sort(key=lambda e: (e[0], e[2]))
    out: list[Token] = []
    used = [False] * len(events)
    busy_until = -math.inf
    for i, (s0, e0, j0, t0) in enumerate(events):
        if used[i]:
            continue
        used[i] = True
        group = [(j0, t0, s0, e0)]
        joints = {j0}
        for k in range(i + 1, len(events)):
            s1, e1, j1, t1 = events[k]
            tol = max(together, 0.25 * min(e0 - s0, e1 - s1))
            if s1 - s0 > tol:
                break
            if used[k] or j1 in joints:
                continue
            used[k] = True
            joints.add(j1)
            group.append((j1, t1, s1, e1))
        start = min(g[2] for g in group)
        end = max(g[3] for g in group)
        if out and start - busy_until >= rest:
            out.append(Token("rest", (), busy_until, start))
        busy_until = max(busy_until, end)
        parts = tuple(sorted(g[1] for g in group))
        out.append(Token("+".join(parts), parts, start, end))
    return out


def _angle_axis(m) -> tuple[float, tuple[float, float, float]]:
    """Angle and axis of a simple movement; for a curved path, of the rotation the whole path does."""
    if getattr(m, "path", None) is None:
        return float(m.angle), tuple(m.axis)
    from ..rotation import as_angle_axis, canonical  # noqa: PLC0415

    angle, ax = as_angle_axis(canonical(m.end_rotation()))
    return float(angle), tuple(float(x) for x in ax)


def token_texts(tokens: Iterable[Token]) -> tuple[str, ...]:
    """The ``text`` of each token."""
    return tuple(t.text for t in tokens)
