"""A keyframe timeline that writes symbolic movements.

Generators describe a gesture as target orientations reached at given times
("the upper arm is out and the forearm up by 0.6 s, then the forearm swings
out and in"). :class:`Timeline` turns each target into the simple movement
that carries the joint from where it is to the target (``q = conj(q_now)
q_target``, the short way, about an axis in the joint's own frame) and keeps
the delays between a joint's movements, so that the result is an ordinary
closed :class:`~motive.movement.SuperMovement`. Several gestures written on
one timeline one after the other make a long recording.

Jitter: with ``jitter`` set (radians), every target is perturbed by a
rotation of a uniformly drawn angle in ``[0, jitter]`` about a random axis,
and :meth:`Timeline.hold` fills a held pose with small moves of that size
(the tremor of a held arm).
"""

from __future__ import annotations

import math
from typing import Iterable, Mapping

import numpy as np
from numpy.typing import NDArray

from .. import rotation as R
from ..body import Body, Pose
from ..movement import SimpleMovement, Step, SuperMovement
from ..kinematics import segment_direction
from ..timing import Ease

__all__ = ["Timeline", "EASE"]

Array = NDArray[np.float64]

#: The pace of every generated simple movement: slow at both ends (a sinusoid's half period, near enough).
EASE = Ease("in_out")
_IN, _OUT = Ease("in"), Ease("out")
#: Moves larger than this (radians) go through a midpoint: see :meth:`Timeline.move`.
SPLIT_ANGLE = math.radians(50.0)
_MIN_ANGLE = 1e-6
_MIN_DURATION = 1e-3


class Timeline:
    """Per-joint sequences of simple movements built from timed targets.

    Parameters
    ----------
    body : Body
        Joints are checked against it.
    initial : Pose, optional
        Where every joint starts (default the rest pose).
    rng : numpy.random.Generator, optional
        Draws the jitter (needed when ``jitter > 0``).
    jitter : float
        Largest random perturbation of a target, radians.
    """

    def __init__(self, body: Body, initial: Pose | None = None, rng: np.random.Generator | None = None,
                 jitter: float = 0.0):
        if jitter > 0 and rng is None:
            raise ValueError("Timeline: jitter needs an rng")
        self.body = body
        self.initial = initial or Pose.rest()
        self.rng = rng
        self.jitter = float(jitter)
        self._now: dict[str, Array] = {j: np.asarray(self.initial[j], dtype=np.float64) for j in body.joints}
        self._free: dict[str, float] = {}
        self._steps: dict[str, list[Step]] = {}
        self._order: list[str] = []
        self._pending: dict[str, float] = {}
        self.end = 0.0

    # -- state ----------------------------------------------------------------
    def orientation(self, joint: str) -> Array:
        """The joint's local orientation after its last movement so far, ``(4,)``."""
        return self._now[joint].copy()

    def free_at(self, joint: str) -> float:
        """When the joint's last movement so far ends, seconds (0 if none)."""
        return self._free.get(joint, 0.0)

    def joints_moved(self) -> tuple[str, ...]:
        return tuple(self._order)

    # -- writing --------------------------------------------------------------
    def _perturb(self, q: Array, jitter: float | None) -> Array:
        j = self.jitter if jitter is None else jitter
        if j <= 0:
            return q
        rng = self.rng
        ax = rng.normal(size=3)
        ax /= np.linalg.norm(ax)
        return R.qmul(q, R.quat(rng.uniform(0.0, j), ax))

    def move(self, joint: str, start: float, target: Array, duration: float, *, jitter: float | None = None) -> float:
        """Carry ``joint`` to the local orientation ``target`` over ``[start, start + duration]``.

        ``start`` may not be earlier than the end of the joint's previous
        movement (a joint does one thing at a time). Returns the end time.
        A target the joint already has writes nothing.

        A move larger than :data:`SPLIT_ANGLE` is written as two simple
        movements through the midpoint of its swing (of the joint's segment)
        and its twist (about the segment) taken separately, paced ``ease
        in`` then ``ease out`` so the speed is continuous: the segment then
        travels near the great circle to its target, as a limb does, instead
        of the detour a slerp of a large swing-and-twist takes.
        """
        self.body.index(joint)
        free = self.free_at(joint)
        if start < free - 1e-9:
            raise ValueError(f"Timeline: {joint} is still moving until {free:.3f} s; cannot start at {start:.3f} s")
        duration = max(float(duration), _MIN_DURATION)
        target = self._perturb(np.asarray(target, dtype=np.float64), jitter)
        rel = R.canonical(R.qmul(R.conjugate(self._now[joint]), target))
        angle, ax = R.as_angle_axis(rel)
        end = start + duration
        if float(angle) < _MIN_ANGLE:
            return end
        if float(angle) <= SPLIT_ANGLE:
            self._append(joint, start - free, float(angle), ax, EASE, duration)
        else:
            mid = self._midpoint(joint, rel)
            a1, ax1 = R.as_angle_axis(R.canonical(mid))
            a2, ax2 = R.as_angle_axis(R.canonical(R.qmul(R.conjugate(mid), rel)))
            self._append(joint, start - free, float(a1), ax1, _IN, duration / 2)
            self._append(joint, 0.0, float(a2), ax2, _OUT, duration / 2)
        self._free[joint] = end
        self.end = max(self.end, end)
        return end

    def _append(self, joint: str, delay: float, angle: float, ax: Array, pace, duration: float) -> None:
        if angle < _MIN_ANGLE:  # nothing to turn: the time passes as a delay of the next step
            self._pending[joint] = self._pending.get(joint, 0.0) + max(0.0, delay) + duration
            return
        delay = max(0.0, delay) + self._pending.pop(joint, 0.0)
        step = Step(delay, SimpleMovement(angle, tuple(float(a) for a in ax), pace, duration))
        if joint not in self._steps:
            self._steps[joint] = []
            self._order.append(joint)
        self._steps[joint].append(step)
        self._now[joint] = R.normalize(R.qmul(self._now[joint], R.quat(angle, ax)))

    def _midpoint(self, joint: str, rel: Array) -> Array:
        """Half of the swing of ``joint``'s segment times half of the twist about it (``rel = swing twist``)."""
        r = segment_direction(self.body, joint)
        v = rel[1:]
        proj = np.dot(v, r) * r
        twist = np.concatenate([[rel[0]], proj])
        n = np.linalg.norm(twist)
        twist = R.identity() if n < 1e-12 else twist / n
        swing = R.qmul(rel, R.conjugate(twist))
        sa, sx = R.as_angle_axis(R.canonical(swing))
        ta, tx = R.as_angle_axis(R.canonical(twist))
        return R.qmul(R.quat(float(sa) / 2, sx), R.quat(float(ta) / 2, tx))

    def pose(self, start: float, targets: Mapping[str, Array], duration: float, *, jitter: float | None = None) -> float:
        """Move every joint in ``targets`` at once; returns the end time."""
        end = start + max(float(duration), _MIN_DURATION)
        for j, q in targets.items():
            self.move(j, start, q, duration, jitter=jitter)
        return end

    def hold(self, joints: Iterable[str], start: float, duration: float, *, period: float = 0.45) -> float:
        """Keep ``joints`` where they are for ``duration`` s; with jitter, as small moves about the pose.

        Returns ``start + duration``.
        """
        end = start + duration
        if self.jitter <= 0 or duration < 2 * period:
            return end
        for j in joints:
            anchor = self._now[j].copy()
            t = max(start, self.free_at(j))
            n = int((end - t) // period)
            for k in range(n):
                d = period if k < n - 1 else end - t
                self.move(j, t, anchor, d)
                t += d
        return end

    def movement(self, name: str = "") -> SuperMovement:
        """The closed super movement written so far."""
        return SuperMovement(tuple((j, tuple(self._steps[j])) for j in self._order), name)
