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
from dataclasses import dataclass, field
from typing import Iterable, Mapping

import numpy as np
from numpy.typing import NDArray

from . import rotation as R
from .body import Body, BodyError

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

ANATOMICAL_AXES = ("flexion", "abduction", "rotation")
_NAMES = {("flexion", 1): "flexion", ("flexion", -1): "extension", ("abduction", 1): "abduction",
          ("abduction", -1): "adduction", ("rotation", 1): "internal rotation", ("rotation", -1): "external rotation"}


@dataclass(frozen=True)
class JointLimits:
    """Range of motion of one joint, radians, as ``(lowest, highest)`` per anatomical axis.

    ``flexion=(-extension, flexion)``, ``abduction=(-adduction, abduction)``,
    ``rotation=(-external, internal)``; ``None`` leaves an axis unlimited
    (for ``flexion`` and ``abduction``: elevation up to 180 degrees in those
    directions). ``backward=True`` names a joint whose flexion bends the
    segment backwards (the knee): its ``flexion`` range then reads backwards.
    """

    flexion: tuple[float, float] | None = None
    abduction: tuple[float, float] | None = None
    rotation: tuple[float, float] | None = None
    backward: bool = False

    def __post_init__(self) -> None:
        for k in ANATOMICAL_AXES:
            v = getattr(self, k)
            if v is None:
                continue
            lo, hi = (float(x) for x in v)
            if not (math.isfinite(lo) and math.isfinite(hi)) or lo > hi:
                raise ValueError(f"joint limits: {k} range must be finite with low <= high, got {v!r}")
            if k != "rotation" and (lo > 0 or hi < 0 or hi > math.pi or lo < -math.pi):
                raise ValueError(f"joint limits: {k} range must contain 0 and lie within +-180 degrees, got {v!r}")
            object.__setattr__(self, k, (lo, hi))

    @classmethod
    def degrees(cls, backward: bool = False, **ranges: tuple[float, float] | None) -> "JointLimits":
        """Limits from degree ranges: ``JointLimits.degrees(flexion=(-60, 180))``."""
        return cls(**{k: None if v is None else (math.radians(v[0]), math.radians(v[1])) for k, v in ranges.items()}, backward=backward)

    def reach(self, plane: Array) -> Array:
        """Largest elevation (radians) allowed in each plane of elevation ``phi`` (radians)."""
        full = math.pi
        flex = self.flexion or (-full, full)
        abd = self.abduction or (-full, full)
        forward, backward = (flex[1], -flex[0]) if not self.backward else (-flex[0], flex[1])
        # the forward sector up to 60 degrees across the midline reaches as far
        # as flexion does (an arm raised forward and across still goes
        # overhead); adduction proper (through the trunk's plane) is short
        knots = np.radians([-180.0, -90.0, -60.0, 0.0, 90.0, 180.0])
        values = [backward, -abd[0], forward, forward, abd[1], backward]
        return np.interp(np.asarray(plane), knots, values)

    def to_dict(self) -> dict:
        """Degrees, for the text format."""
        out: dict = {k: [math.degrees(v[0]), math.degrees(v[1])] for k in ANATOMICAL_AXES if (v := getattr(self, k)) is not None}
        if self.backward:
            out["backward"] = True
        return out

    @classmethod
    def from_dict(cls, data: Mapping) -> "JointLimits":
        unknown = set(data) - set(ANATOMICAL_AXES) - {"backward"}
        if unknown:
            raise ValueError(f"joint limits: unknown axis {sorted(unknown)}; expected {', '.join(ANATOMICAL_AXES)}")
        return cls.degrees(bool(data.get("backward", False)), **{k: tuple(v) for k, v in data.items() if k != "backward"})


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


def check_trajectory(trajectory, limits: Mapping[str, JointLimits] | None = None, *, tolerance: float = 1e-6) -> list[Violation]:
    """Every excursion past a limit: one :class:`Violation` per joint, kind and excursion.

    The reported time and amount are where the joint went furthest past the
    limit during that excursion. ``limits`` defaults to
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
        reach = lim.reach(plane)
        checks = [(elev - reach, elev, reach, _direction_name(plane, lim.backward))]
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


DEFAULT_LIMITS_SOURCE = (
    "American Academy of Orthopaedic Surgeons, Joint Motion: Method of Measuring and Recording (1965), "
    "average adult active ranges as tabulated in Norkin & White, Measurement of Joint Motion, 5th ed. (2016); "
    "shoulder internal rotation with the arm at the side from Kapandji, The Physiology of the Joints, vol. 1 (2007)"
)


def default_limits() -> dict[str, JointLimits]:
    """Typical adult active ranges of motion (degrees in the comments), from :data:`DEFAULT_LIMITS_SOURCE`.

    shoulder: flexion 180, extension 60, abduction 180, adduction 45
    (across the body), external rotation 90, internal rotation 95 (the AAOS
    table lists 70, measured with the arm abducted; with the arm at the side,
    hand across the trunk, Kapandji gives 95);
    elbow: flexion 150, hyperextension 10; wrist:
    flexion 80, extension 70, radial/ulnar deviation 20/30; hip: flexion 120,
    extension 30, abduction 45, adduction 30, internal/external rotation 45;
    knee: flexion 135 (backwards), no hyperextension; neck: flexion 45,
    extension 45, lateral 45, rotation 80. Hinge joints (elbow, knee) carry
    no sideways limit: their range is given in their plane of flexion.
    """
    out: dict[str, JointLimits] = {}
    for side in ("right", "left"):
        out[f"{side}_shoulder"] = JointLimits.degrees(flexion=(-60, 180), abduction=(-45, 180), rotation=(-90, 95))
        out[f"{side}_elbow"] = JointLimits.degrees(flexion=(-10, 150))
        out[f"{side}_wrist"] = JointLimits.degrees(flexion=(-70, 80), abduction=(-20, 30))
        out[f"{side}_hip"] = JointLimits.degrees(flexion=(-30, 120), abduction=(-30, 45), rotation=(-45, 45))
        out[f"{side}_knee"] = JointLimits.degrees(flexion=(-135, 0), backward=True)
    out["neck"] = JointLimits.degrees(flexion=(-45, 45), abduction=(-45, 45), rotation=(-80, 80))
    return out
