"""Sampling a movement on a body: forward kinematics (Sec. 2.3).

For a joint with steps ``(delay_k, m_k)`` the step ``k`` starts at
``s_k = sum_{i<k} (delay_i + d_i) + delay_k`` and lasts ``d_k``. With the
joint's start orientation ``q0`` (from the initial pose) and
``Q_k = q0 * r_1 * ... * r_k`` the orientation after step ``k``, the local
orientation at time ``t`` during step ``k`` is

    ``Q_{k-1} * exp(f_k((t - s_k) / d_k) * angle_k * axis_k / 2)``

which is the slerp of Eq. 2.2 between ``Q_{k-1}`` and ``Q_k`` for angles below
pi and keeps larger angles (a full turn is a movement, not the identity).
Rotations compose in the joint's own frame (post-multiplication, Eq. 2.3).

Global orientations follow Eq. 2.5, ``O_i = O_parent * q_i``, and positions
Eq. 2.4 with the segment leaving along its rest offset:
``p_i = p_parent + rotate(O_parent, offset_i)``.

Time: a movement's clock starts at 0; before 0 the initial pose holds and
after the end the final pose holds (no error at the ends).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import rotation as R
from .body import Body, BodyError, Pose, default_body
from .movement import MovementError, SimpleMovement, SuperMovement

__all__ = ["Trajectory", "sample", "local_orientations", "forward_kinematics", "end_pose", "schedule", "StepTiming"]

Array = NDArray[np.float64]

DEFAULT_RATE = 60.0


@dataclass(frozen=True)
class StepTiming:
    """When a closed step runs: ``start`` and ``end`` seconds, on ``joint``, index ``index``."""

    joint: str
    index: int
    start: float
    end: float
    movement: SimpleMovement


def schedule(movement: SuperMovement) -> list[StepTiming]:
    """Start and end time of every step of a closed super movement."""
    movement._require_closed("schedule")
    out = []
    for joint, seq in movement.tracks:
        t = 0.0
        for i, s in enumerate(seq):
            start = t + s.delay
            end = start + s.movement.duration
            out.append(StepTiming(joint, i, start, end, s.movement))
            t = end
    return out


@dataclass(frozen=True, eq=False)
class Trajectory:
    """What a movement does to a body, sampled at ``times``.

    Attributes
    ----------
    times : ndarray, shape ``(T,)``
        Seconds.
    joints : tuple of str, length ``J``
        The body's joints, in ``body.joints`` order.
    local : ndarray, shape ``(T, J, 4)``
        Orientation of each joint relative to its parent.
    orientations : ndarray, shape ``(T, J, 4)``
        Orientation of each joint in the body frame (Eq. 2.5).
    positions : ndarray, shape ``(T, J, 3)``
        Joint positions in the body frame, metres (Eq. 2.4).
    body : Body
    movement : SuperMovement
    """

    times: Array
    joints: tuple[str, ...]
    local: Array
    orientations: Array
    positions: Array
    body: Body
    movement: SuperMovement

    def _j(self, joint: str) -> int:
        return self.body.index(joint)

    def position(self, joint: str) -> Array:
        """Positions of one joint, ``(T, 3)`` metres."""
        return self.positions[:, self._j(joint)]

    def orientation(self, joint: str) -> Array:
        """Body-frame orientations of one joint, ``(T, 4)``."""
        return self.orientations[:, self._j(joint)]

    def local_orientation(self, joint: str) -> Array:
        """Orientations of one joint relative to its parent, ``(T, 4)``."""
        return self.local[:, self._j(joint)]

    def direction(self, joint: str, child: str | None = None) -> Array:
        """Unit direction from ``joint`` to ``child`` (default: its first child), ``(T, 3)``."""
        if child is None:
            kids = self.body.children(joint)
            if not kids:
                raise BodyError(f"joint {joint!r} has no segment leaving it")
            child = kids[0]
        d = self.position(child) - self.position(joint)
        n = np.linalg.norm(d, axis=-1, keepdims=True)
        return d / np.where(n < 1e-12, 1.0, n)

    @property
    def end(self) -> float:
        return float(self.times[-1]) if len(self.times) else 0.0

    def __len__(self) -> int:
        return len(self.times)

    def final_pose(self) -> Pose:
        """Local orientations at the last sample as a :class:`Pose`."""
        return Pose({j: tuple(self.local[-1, i]) for i, j in enumerate(self.joints)})


def _as_super(movement: SuperMovement | SimpleMovement, joint: str | None) -> SuperMovement:
    if isinstance(movement, SimpleMovement):
        if joint is None:
            raise MovementError("sample: a simple movement needs joint=... to say which joint it moves")
        return SuperMovement(((joint, ((_step0(movement)),)),))
    if not isinstance(movement, SuperMovement):
        raise MovementError(f"sample: expected a SuperMovement or SimpleMovement, got {type(movement).__name__}")
    return movement


def _step0(m: SimpleMovement):
    from .movement import Step

    return Step(0.0, m)


def _initial_local(body: Body, initial: Pose | ArrayLike | None) -> Array:
    if initial is None:
        return R.identity((len(body),))
    if isinstance(initial, Pose):
        return initial.local_array(body)
    q = R.check_quaternion(initial, name="initial")
    if q.shape != (len(body), 4):
        raise BodyError(f"initial: expected a Pose or ({len(body)}, 4) local orientations, got shape {q.shape}")
    return q


def local_orientations(movement: SuperMovement, body: Body, times: ArrayLike, initial: Pose | ArrayLike | None = None) -> Array:
    """Local joint orientations ``(T, J, 4)`` at ``times`` ``(T,)``.

    Vectorised over times: the only loops run over joints and steps.
    """
    movement._require_closed("sampling")
    body.check_joints(movement.joints)
    t = np.asarray(times, dtype=np.float64).ravel()
    if not np.all(np.isfinite(t)):
        raise ValueError("sample: times must be finite")
    q0 = _initial_local(body, initial)
    T = t.shape[0]
    out = np.broadcast_to(q0, (T, len(body), 4)).copy()
    if T == 0:
        return out
    order = np.argsort(t, kind="stable")
    ts = t[order]
    for joint, seq in movement.tracks:
        if not seq:
            continue
        j = body.index(joint)
        n = len(seq)
        durations = np.array([s.movement.duration for s in seq])
        delays = np.array([s.delay for s in seq])
        starts = np.cumsum(delays + durations) - durations
        rotq = R.exp_map(np.stack([s.movement.rotvec for s in seq]))
        # orientation after each step: Q_0 = q0, Q_k = Q_{k-1} r_k
        before = np.empty((n, 4))
        acc = q0[j]
        for k in range(n):
            before[k] = acc
            acc = R.qmul(acc, rotq[k])
        res = np.empty((T, 4))
        # each sample belongs to the last step started at or before it; samples
        # before the first start hold q0, samples in a delay or after the end
        # hold Q_k (the interpolation function is 1 past its step)
        seg = np.searchsorted(starts, ts, side="right") - 1
        first = np.searchsorted(seg, 0, side="left")
        res[:first] = q0[j]
        for k in range(n):
            lo = np.searchsorted(seg, k, side="left")
            hi = np.searchsorted(seg, k, side="right")
            if hi <= lo:
                continue
            u = (ts[lo:hi] - starts[k]) / durations[k]
            m = seq[k].movement
            frac = m.interp(u)
            delta = R.exp_map((frac * m.angle)[:, None] * np.asarray(m.axis))
            res[lo:hi] = R.qmul(before[k], delta)
        out[order, j] = res
    return out


def forward_kinematics(body: Body, local: Array, root_position: ArrayLike | None = None) -> tuple[Array, Array]:
    """Body-frame orientations and positions from local orientations.

    Parameters
    ----------
    body : Body
    local : ndarray, shape ``(T, J, 4)``
    root_position : (3,) or (T, 3), optional
        Base position in metres; default the body's rest ``root_position``.

    Returns
    -------
    orientations : ndarray, shape ``(T, J, 4)``
    positions : ndarray, shape ``(T, J, 3)``
    """
    T, J = local.shape[:2]
    if J != len(body):
        raise BodyError(f"forward_kinematics: local orientations for {J} joints, body has {len(body)}")
    glob = np.empty_like(local)
    pos = np.empty((T, J, 3))
    glob[:, 0] = local[:, 0]
    pos[:, 0] = body.root_position if root_position is None else root_position
    parents = body.parents
    offsets = body.offsets
    for i in range(1, J):
        p = parents[i]
        glob[:, i] = R.qmul(glob[:, p], local[:, i])
        pos[:, i] = pos[:, p] + R.rotate(glob[:, p], offsets[i])
    return glob, pos


def sample(
    movement: SuperMovement | SimpleMovement,
    body: Body | None = None,
    times: ArrayLike | None = None,
    rate: float | None = None,
    initial: Pose | ArrayLike | None = None,
    *,
    joint: str | None = None,
) -> Trajectory:
    """Apply a closed movement to a body and sample it (Sec. 2.3).

    Parameters
    ----------
    movement : SuperMovement or SimpleMovement
        A closed movement (a simple movement needs ``joint=``).
    body : Body, optional
        Default :func:`motive.body.default_body`.
    times : array, shape ``(T,)``, optional
        Seconds; any order, values before 0 or after the end hold the
        first/last pose. Default: ``[0, end]`` at ``rate``.
    rate : float, optional
        Samples per second when ``times`` is not given (default 60 Hz); the
        end time is always included.
    initial : Pose or ndarray ``(J, 4)``, optional
        Initial local orientations; default the rest pose.

    Returns
    -------
    Trajectory
    """
    body = default_body() if body is None else body
    sm = _as_super(movement, joint)
    if times is None:
        hz = DEFAULT_RATE if rate is None else float(rate)
        if not np.isfinite(hz) or hz <= 0:
            raise ValueError(f"sample: rate must be > 0, got {rate!r}")
        end = sm.end
        n = int(np.floor(end * hz + 1e-9)) + 1
        t = np.arange(n) / hz
        if t[-1] < end - 1e-12:
            t = np.append(t, end)
    else:
        if rate is not None:
            raise ValueError("sample: give times or rate, not both")
        t = np.asarray(times, dtype=np.float64).ravel()
    local = local_orientations(sm, body, t, initial)
    glob, pos = forward_kinematics(body, local)
    return Trajectory(t, body.joints, local, glob, pos, body, sm)


def end_pose(movement: SuperMovement | SimpleMovement, body: Body | None = None, initial: Pose | ArrayLike | None = None, *, joint: str | None = None) -> Array:
    """Local orientations ``(J, 4)`` after the movement, from the rotations alone.

    ``q0_j * r_1 * ... * r_n`` on every joint, without any interpolation: the
    pose the sampled trajectory must reach at its end.
    """
    body = default_body() if body is None else body
    sm = _as_super(movement, joint)
    sm._require_closed("end_pose")
    body.check_joints(sm.joints)
    q = _initial_local(body, initial).copy()
    for j, seq in sm.tracks:
        i = body.index(j)
        for s in seq:
            q[i] = R.qmul(q[i], R.exp_map(s.movement.rotvec))
    return q
