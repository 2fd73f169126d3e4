"""Curved joint paths: what a simple movement does between its start and end.

Without a path a simple movement turns its joint about one fixed axis by its
angle (any size, so more than half a turn and full circles are what they
say). The reference could express nothing else (its Chapter 4: every movement
is a rotation about a fixed axis taken along the shortest path, so conical
movements and different routes between the same two orientations, its
Fig. 4.1, were out of reach). A path adds the other routes:

* :class:`Cone` -- the segment leaving the joint sweeps around a cone of a
  given half-angle, any number of turns, with or without rolling about its
  own axis (an arm circling, a wrist circling);
* :class:`Waypoints` -- a route through intermediate orientations,
  interpolated with a C2 rotation spline (continuous angular velocity and
  acceleration; scipy's ``RotationSpline``).

A path is a curve ``C(s)`` of rotations in the joint's own frame with
``C(0) = identity``; the movement's interpolation function sets the pace:
the local orientation at normalised time ``u`` is ``q_before * C(f(u))``.

Paths are immutable values with plain-data forms (``to_dict`` /
:func:`path_from_dict`) and may carry open attributes (a cone with a
half-angle :class:`~motive.movement.Range`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property
from typing import Any, Mapping

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import rotation as R

__all__ = ["Path", "Cone", "Waypoints", "path_from_dict"]

Array = NDArray[np.float64]


class Path:
    """Base of curved paths. Subclasses implement :meth:`rotations` and :meth:`to_dict`."""

    kind = ""

    def rotations(self, s: ArrayLike, segment: ArrayLike) -> Array:  # pragma: no cover - abstract
        """``C(s)`` ``(..., 4)`` for progress ``s`` in ``[0, 1]`` ``(...)``.

        ``segment`` is the unit rest direction ``(3,)`` of the segment leaving
        the joint, in the joint's frame (a cone circles it).
        """
        raise NotImplementedError

    def end_rotation(self, segment: ArrayLike) -> Array:
        """``C(1)``, the rotation the whole path amounts to, ``(4,)``."""
        return self.rotations(np.array([1.0]), segment)[0]

    @property
    def is_open(self) -> bool:
        return bool(self.open_attributes())

    def open_attributes(self) -> list[str]:
        return []

    def to_dict(self) -> dict[str, Any]:  # pragma: no cover - abstract
        raise NotImplementedError


def _unit(v: ArrayLike, what: str) -> Array:
    a = np.asarray(v, dtype=np.float64)
    if a.shape != (3,) or not np.all(np.isfinite(a)):
        raise ValueError(f"{what}: expected a finite 3-vector, got {v!r}")
    n = float(np.linalg.norm(a))
    if n < 1e-12:
        raise ValueError(f"{what}: cannot have zero length")
    return a / n


@dataclass(frozen=True)
class Cone(Path):
    """The segment sweeps around a cone (circumduction).

    Parameters
    ----------
    half_angle : float, Range, Choice or FREE
        Radians, in ``(0, pi)``: the angle between the cone's axis and the
        segment throughout the movement.
    tilt : (x, y, z), Choice or FREE
        Joint-frame axis about which the segment's start direction is tilted
        by ``half_angle`` to give the cone's axis; only its part
        perpendicular to the segment counts. The segment starts on the cone,
        so the movement begins without a jump: with ``tilt = (-1, 0, 0)`` a
        hanging arm circles around an axis tilted forward from it.
    turns : float, Range, Choice or FREE
        Number of revolutions (fractions allowed), not 0; positive turns go
        round the cone's axis the right-handed way, negative ones the other
        way (a mirrored cone turns the other way).
    twist : bool
        ``False`` (default): the segment does not roll about its own axis, so
        after whole turns the joint is back at its start orientation. ``True``:
        the joint turns rigidly about the cone's axis (the segment rolls once
        per turn).

    ``C(s) = R_c(phi) R_r(-phi)`` without twist and ``R_c(phi)`` with it,
    where ``phi = 2 pi turns s``, ``r`` is the segment direction and ``c`` the
    cone's axis.
    """

    half_angle: Any
    tilt: Any = (-1.0, 0.0, 0.0)
    turns: Any = 1.0
    twist: bool = False
    kind = "cone"

    def __post_init__(self) -> None:
        from .movement import MAX_TURNS, MovementError, _axis, _number

        ha = _number(self.half_angle, "path.half_angle", positive=True)
        if _bounds_of(ha)[1] >= math.pi:
            raise MovementError(f"path.half_angle: must be below pi, got {self.half_angle!r}")
        object.__setattr__(self, "half_angle", ha)
        object.__setattr__(self, "tilt", _axis(self.tilt, "path.tilt"))
        turns = _number(self.turns, "path.turns", signed=True, limit=MAX_TURNS)
        if isinstance(turns, float) and turns == 0.0:
            raise MovementError("path.turns: must not be 0 (negative turns go the other way round)")
        object.__setattr__(self, "turns", turns)
        object.__setattr__(self, "twist", bool(self.twist))

    def open_attributes(self) -> list[str]:
        from .movement import _is_open_value

        return [f"path.{k}" for k in ("half_angle", "tilt", "turns") if _is_open_value(getattr(self, k))]

    def cone_axis(self, segment: ArrayLike) -> Array:
        """The cone's axis ``(3,)`` in the joint frame, for a segment direction."""
        if self.is_open:
            raise ValueError(f"an open cone has no single axis (open: {', '.join(self.open_attributes())})")
        r = _unit(segment, "segment direction")
        t = np.asarray(self.tilt)
        t = t - np.dot(t, r) * r
        n = math.sqrt(float(np.dot(t, t)))
        if n < 1e-9:
            raise ValueError(f"cone: the tilt axis {self.tilt} is parallel to the segment {tuple(np.round(r, 6))}; choose one across it")
        t = t / n
        # tilt r by half_angle about t (Rodrigues; t is perpendicular to r)
        return math.cos(self.half_angle) * r + math.sin(self.half_angle) * np.array(
            [t[1] * r[2] - t[2] * r[1], t[2] * r[0] - t[0] * r[2], t[0] * r[1] - t[1] * r[0]])

    def rotations(self, s: ArrayLike, segment: ArrayLike) -> Array:
        s = np.asarray(s, dtype=np.float64)
        r = _unit(segment, "segment direction")
        c = self.cone_axis(r)
        half = (math.pi * self.turns) * s  # phi / 2
        ch, sh = np.cos(half), np.sin(half)
        out = np.empty(s.shape + (4,))
        if self.twist:
            out[..., 0] = ch
            out[..., 1:] = sh[..., None] * c
            return out
        # [ch, sh c] * [ch, -sh r] = [ch^2 + sh^2 c.r, ch sh (c - r) - sh^2 (c x r)]
        cr = float(np.dot(c, r))
        cxr = np.array([c[1] * r[2] - c[2] * r[1], c[2] * r[0] - c[0] * r[2], c[0] * r[1] - c[1] * r[0]])
        out[..., 0] = ch * ch + sh * sh * cr
        out[..., 1:] = (ch * sh)[..., None] * (c - r) - (sh * sh)[..., None] * cxr
        return out

    def to_dict(self) -> dict[str, Any]:
        from .movement import _axis_to_data, _num_to_data

        return {"kind": "cone", "half_angle": _num_to_data(self.half_angle), "tilt": _axis_to_data(self.tilt),
                "turns": _num_to_data(self.turns), "twist": self.twist}


def _bounds_of(v: Any) -> tuple[float, float]:
    from .movement import _bounds

    return _bounds(v, 0.0)


@dataclass(frozen=True)
class Waypoints(Path):
    """A route through intermediate orientations, ending at the last one.

    Parameters
    ----------
    orientations : tuple of quaternions ``(4,)``
        Rotations relative to the joint's orientation at the start of the
        movement, in order; the last is where the movement ends. At least one.

    The curve passes through the identity and every waypoint, with knots
    spaced by geodesic distance (so the pace is even along the route), and is
    interpolated by scipy's ``RotationSpline``: continuous angular velocity
    and acceleration. Consecutive waypoints are taken the short way (each is
    replaced by ``-q`` where that is nearer the previous one).
    """

    orientations: tuple
    kind = "waypoints"

    def __post_init__(self) -> None:
        from .movement import MovementError

        qs = []
        for i, q in enumerate(self.orientations):
            try:
                qq = R.check_quaternion(q, name=f"path.orientations[{i}]")
            except ValueError as exc:
                raise MovementError(str(exc)) from None
            if qq.shape != (4,):
                raise MovementError(f"path.orientations[{i}]: expected one quaternion (4,), got shape {qq.shape}")
            qs.append(tuple(float(x) for x in qq))
        if not qs:
            raise MovementError("path.orientations: needs at least one orientation")
        object.__setattr__(self, "orientations", tuple(qs))

    @cached_property
    def _curve(self) -> tuple[Array, Array, Any]:
        """Knots ``(K,)``, the hemisphere-continuous quaternions ``(K, 4)``, and the spline (built once)."""
        from scipy.spatial.transform import Rotation, RotationSpline

        qs = [np.array([1.0, 0.0, 0.0, 0.0])]
        for q in self.orientations:
            q = np.asarray(q)
            qs.append(q if np.dot(q, qs[-1]) >= 0 else -q)
        qs_arr = np.stack(qs)
        step = R.angle_between(qs_arr[:-1], qs_arr[1:])
        step = np.maximum(step, 1e-9)
        knots = np.concatenate([[0.0], np.cumsum(step)])
        knots = knots / knots[-1]
        spline = None if len(knots) == 2 else RotationSpline(knots, Rotation.from_quat(qs_arr, scalar_first=True))
        return knots, qs_arr, spline

    def _knots(self) -> tuple[Array, Array]:
        knots, qs, _ = self._curve
        return knots, qs

    def rotations(self, s: ArrayLike, segment: ArrayLike | None = None) -> Array:
        s = np.clip(np.asarray(s, dtype=np.float64), 0.0, 1.0)
        knots, qs, spline = self._curve
        if spline is None:
            return R.slerp(qs[0], qs[1], s)
        out = spline(s.ravel()).as_quat(scalar_first=True).reshape(s.shape + (4,))
        # exact at the ends
        out = np.where((s == 0.0)[..., None], qs[0], out)
        out = np.where((s == 1.0)[..., None], qs[-1], out)
        return out

    def end_rotation(self, segment: ArrayLike | None = None) -> Array:
        return self._knots()[1][-1]

    def to_dict(self) -> dict[str, Any]:
        return {"kind": "waypoints", "orientations": [list(q) for q in self.orientations]}


def path_from_dict(data: Mapping[str, Any] | None) -> Path | None:
    """Rebuild a path from :meth:`Path.to_dict`; ``None`` stays ``None``."""
    if data is None:
        return None
    from .movement import MovementError, _axis_from_data, _num_from_data

    kind = data.get("kind") if isinstance(data, Mapping) else None
    try:
        if kind == "cone":
            return Cone(_num_from_data(data["half_angle"]), _axis_from_data(data.get("tilt", [-1.0, 0.0, 0.0])),
                        _num_from_data(data.get("turns", 1.0)), bool(data.get("twist", False)))
        if kind == "waypoints":
            return Waypoints(tuple(tuple(q) for q in data["orientations"]))
    except KeyError as exc:
        raise MovementError(f"path of kind {kind!r} lacks the key {exc.args[0]!r}") from None
    raise MovementError(f"unknown path kind {kind!r}; expected cone or waypoints")
