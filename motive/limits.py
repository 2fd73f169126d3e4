"""Anatomical joint limits: ranges of motion, and checking poses and trajectories.

A joint's local orientation ``q`` is read in anatomical terms from the
direction ``d = q r`` its segment takes (``r`` the segment's rest direction in
the joint frame) and the turn of ``q`` about the segment, in the "globe"
coordinates used for the shoulder in clinical biomechanics:

* **elevation** ``theta`` -- the angle between ``d`` and ``r`` (0 at rest);
* **plane of elevation** ``phi`` -- which way the segment left its rest
  direction: 0 forward (flexion), +90 degrees outwards (abduction: towards
  ``-x`` on the right side, ``+x`` on the left), 180 backward (extension),
  -90 across the midline (adduction); for unsided joints the body's left is
  "outwards";
* **axial rotation** ``psi`` -- the twist of ``q`` about the segment
  (swing-twist), positive internal (towards the midline: about ``+y`` for a
  right arm hanging along ``-y``).

A joint's limits give the largest elevation in each anatomical direction
(flexion, extension, abduction, adduction); between them the limit is
interpolated linearly in ``phi`` (a "reach cone"; the forward sector reaches
as far as flexion up to 60 degrees across the midline), and axial rotation
has its own range, checked while the elevation is at most 90 degrees (above
that the twist depends on the route taken, Codman's paradox). Reading elevation and its plane instead of two projected angles
keeps an arm raised overhead through flexion from reading as abduction, and
the reach cone has no gimbal lock. For a segment that rests pointing up or
forward the same coordinates are taken in a frame that carries ``-y`` onto
its rest direction.

Limits are given in degrees in the text format and stored in radians.
:func:`default_limits` gives typical adult ranges; their source is named in
:data:`DEFAULT_LIMITS_SOURCE`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Mapping

import numpy as np
from numpy.typing import NDArray

from . import rotation as R
from .body import ANATOMICAL_AXES, DEFAULT_LIMITS_SOURCE, Body, JointLimits, default_limits

__all__ = [
    "ANATOMICAL_AXES",
    "JointLimits",
    "Violation",
    "anatomical_angles",
    "check_pose",
    "check_trajectory",
    "default_limits",
    "DEFAULT_LIMITS_SOURCE",
]

Array = NDArray[np.float64]

_NAMES = {("flexion", 1): "flexion", ("flexion", -1): "extension", ("abduction", 1): "abduction",
          ("abduction", -1): "adduction", ("rotation", 1): "internal rotation", ("rotation", -1): "external rotation"}


@dataclass(frozen=True)
class Violation:
    """A joint past its range at ``time`` (s): ``movement`` (``"extension"``, ...)
    reached ``value`` radians where ``limit`` radians is the most, ``amount`` too far."""

    joint: str
    movement: str
    time: float
    value: float
    limit: float
    amount: float

    @property
    def axis(self) -> str:
        """The anatomical axis: ``flexion``, ``abduction`` or ``rotation``."""
        return {"flexion": "flexion", "extension": "flexion", "abduction": "abduction", "adduction": "abduction"}.get(self.movement, "rotation")

    def __str__(self) -> str:
        return (f"{self.joint}: {self.movement} {math.degrees(self.value):.1f} deg at t={self.time:.3f} s, "
                f"{math.degrees(self.amount):.1f} deg past the limit of {math.degrees(self.limit):.1f} deg")

    def to_dict(self) -> dict:
        return {"joint": self.joint, "movement": self.movement, "axis": self.axis, "time": self.time,
                "value_deg": math.degrees(self.value), "limit_deg": math.degrees(self.limit), "amount_deg": math.degrees(self.amount)}


def _frame_for(rest: Array) -> Array:
    """Rotation ``(4,)`` that carries ``-y`` onto the rest direction (the shortest way; up keeps forward)."""
    down = np.array([0.0, -1.0, 0.0])
    c = float(np.dot(down, rest))
    if c > 1 - 1e-12:
        return R.identity()
    if c < -1 + 1e-12:  # pointing up: half a turn about z keeps "forward" forward
        return R.quat(math.pi, np.array([0.0, 0.0, 1.0]))
    return R.quat(math.acos(max(-1.0, min(1.0, c))), np.cross(down, rest))


def anatomical_angles(body: Body, joint: str, local: Array) -> Array:
    """Plane of elevation, elevation and axial rotation ``(..., 3)`` radians of local orientations ``(..., 4)``."""
    from .kinematics import segment_direction

    frame = _frame_for(segment_direction(body, joint))
    q = R.qmul(R.qmul(R.conjugate(frame), local), frame)  # in the frame whose -y is the rest direction
    d = R.rotate(q, np.array([0.0, -1.0, 0.0]))
    side = -1.0 if joint.startswith("right_") else 1.0
    elevation = np.arccos(np.clip(-d[..., 1], -1.0, 1.0))
    plane = np.arctan2(side * d[..., 0], d[..., 2])
    # twist about the rest direction -y (swing-twist); about +y is internal on the right
    twist = 2.0 * np.arctan2(q[..., 2], q[..., 0])
    twist = (twist + math.pi) % (2 * math.pi) - math.pi
    return np.stack([plane, elevation, -side * twist], axis=-1)


def _direction_name(plane: Array, backward: bool) -> Array:
    """Anatomical name of the nearest direction of each plane of elevation."""
    k = np.round(np.asarray(plane) / (math.pi / 2)).astype(int) % 4  # 0 fwd, 1 out, 2 back, 3 across
    names = np.array(["flexion", "abduction", "extension", "adduction"] if not backward else ["extension", "abduction", "flexion", "adduction"])
    return names[k]


_ROTATION_ELEVATION = math.radians(90.0)
_BOUNDARY_PLANES = np.linspace(-math.pi, math.pi, 181)
_NEAR_POLE = math.radians(160.0)


def _globe(plane: Array, elevation: Array) -> Array:
    """Unit directions ``(..., 3)`` (canonical frame, ``x`` outwards) of globe coordinates."""
    s = np.sin(elevation)
    return np.stack([s * np.sin(plane), -np.cos(elevation), s * np.cos(plane)], axis=-1)


def _outside_reach(lim: JointLimits, plane: Array, elev: Array) -> tuple[Array, Array, Array, Array]:
    """How far each sample's segment direction lies outside the reach cone (radians, <= 0 inside).

    Inside or out, and by how much, is measured in the sample's own plane of
    elevation. Near straight up (elevation above 160 degrees) the plane of
    elevation says little -- a segment a few degrees past vertical is in the
    plane "behind" -- so there the amount is the angle to the nearest point
    of the cone's boundary when that is smaller, and the movement named is
    the one towards that point (flexion, abduction, extension or adduction);
    ``value`` is the elevation it amounts to and ``limit`` the boundary's.
    """
    reach = lim.reach(plane)
    past = elev - reach
    value, limit = elev.copy(), reach.copy()
    names = _direction_name(plane, lim.backward)
    out = np.flatnonzero((past > 0) & (elev > _NEAR_POLE))
    if out.size:
        b_reach = lim.reach(_BOUNDARY_PLANES)
        boundary = _globe(_BOUNDARY_PLANES, b_reach)  # (P, 3)
        d = _globe(plane[out], elev[out])  # (n, 3)
        ang = np.arccos(np.clip(d @ boundary.T, -1.0, 1.0))  # (n, P)
        # the pole is reached from many planes: among equally near boundary
        # points prefer the plane opposite the sample's (the way it came over)
        opposite = np.abs(np.angle(np.exp(1j * (_BOUNDARY_PLANES[None, :] - plane[out, None] - math.pi))))
        k = np.argmin(np.round(ang, 9) + 1e-12 * opposite, axis=1)
        nearest = ang[np.arange(out.size), k]
        closer = nearest < past[out]
        out, k, nearest = out[closer], k[closer], nearest[closer]
        past[out] = nearest
        limit[out] = b_reach[k]
        value[out] = limit[out] + nearest
        names[out] = _direction_name(_BOUNDARY_PLANES[k], lim.backward)
    return past, value, limit, names


def check_trajectory(trajectory, limits: Mapping[str, JointLimits] | None = None, *, tolerance: float = 1e-4) -> list[Violation]:
    """Every excursion past a limit: one :class:`Violation` per joint, kind and excursion.

    The reported time and amount are where the joint went furthest past the
    limit during that excursion; excursions of at most ``tolerance`` radians
    (0.006 degrees by default) are rounding, not violations. ``limits`` defaults to
    ``trajectory.body.limits`` when the body has them, else
    :func:`default_limits` for the joints it has.
    """
    body = trajectory.body
    limits = _limits_for(body, limits)
    out: list[Violation] = []
    times = np.asarray(trajectory.times)
    for joint, lim in limits.items():
        if joint not in body:
            continue
        ang = anatomical_angles(body, joint, trajectory.local_orientation(joint))
        plane, elev, rot = ang[..., 0], ang[..., 1], ang[..., 2]
        past, value, limit, names = _outside_reach(lim, plane, elev)
        checks = [(past, value, limit, names)]
        if lim.rotation is not None:
            # axial rotation is checked up to 90 degrees of elevation only:
            # above it the twist depends on the route taken (Codman's paradox)
            lo, hi = lim.rotation
            low = elev <= _ROTATION_ELEVATION
            checks.append((np.where(low, rot - hi, -1.0), rot, np.full_like(rot, hi), np.full(rot.shape, "internal rotation")))
            checks.append((np.where(low, lo - rot, -1.0), -rot, np.full_like(rot, -lo), np.full(rot.shape, "external rotation")))
        for past, value, limit, names in checks:
            over = past > tolerance
            if not over.any():
                continue
            # split into excursions (runs of samples past the limit)
            edges = np.flatnonzero(np.diff(np.concatenate([[0], over.astype(np.int8), [0]])))
            for start, stop in zip(edges[::2], edges[1::2]):
                k = start + int(np.argmax(past[start:stop]))
                out.append(Violation(joint, str(names[k]), float(times[k]), float(value[k]), float(limit[k]), float(past[k])))
    out.sort(key=lambda v: (v.time, v.joint, v.movement))
    return out


def check_pose(body: Body, pose, limits: Mapping[str, JointLimits] | None = None) -> list[Violation]:
    """Violations of a :class:`~motive.body.Pose` (time reported as 0)."""
    from .kinematics import Trajectory, forward_kinematics
    from .movement import SuperMovement

    local = pose.local_array(body)[None]
    g, p = forward_kinematics(body, local)
    tr = Trajectory(np.zeros(1), body.joints, local, g, p, body, SuperMovement(()))
    return check_trajectory(tr, limits)


def _limits_for(body: Body, limits: Mapping[str, JointLimits] | None) -> Mapping[str, JointLimits]:
    if limits is not None:
        return limits
    own = getattr(body, "limits", None)
    if own:
        return own
    return {j: l for j, l in default_limits().items() if j in body}


