"""What a movement does to a body, as the classifier looks at it.

A :class:`Features` object answers the questions criteria ask -- where is a
joint, how is it oriented (in the body frame or relative to its parent),
which way does a segment point -- at a set of sample times, and remembers
every answer, so that many criteria on the same movement share the work.

It is built from a sampled :class:`motive.kinematics.Trajectory`
(:meth:`Features.from_trajectory`): a closed movement sampled by
:func:`motive.kinematics.sample` at :func:`sample_times` (by default 24 evenly
spaced times plus every step's start and end, so the turning points of a
movement are always seen), or captured motion.

Conventions: seconds, metres, quaternions ``(w, x, y, z)``; body frame ``+y``
up, ``+x`` the body's left, ``+z`` ahead. Distances that criteria compare are
divided by :attr:`Features.height` (the body's rest height), so the same
criterion holds for a child and an adult.
"""

from __future__ import annotations

import math
from typing import Any, Callable

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .. import rotation as R
from ..body import Body
from ..kinematics import Trajectory
from ..movement import SuperMovement

__all__ = ["Features", "sample_times", "twist_angle", "qmul_t", "rotate_t"]

Array = NDArray[np.float64]

#: Evenly spaced samples per movement of :func:`sample_times` (plus the step boundaries).
DEFAULT_SAMPLES = 24


#: Hamilton product and vector rotation, broadcasting over leading axes: the
#: core's (:mod:`motive.rotation`), under the names this module has used.
qmul_t = R.qmul
rotate_t = R.rotate


#: Unit axes of :func:`twist_angle` by the tuple they were given as.
_UNIT: dict[tuple, Array] = {}


def twist_angle(q: ArrayLike, axis: ArrayLike) -> Array:
    """Signed angle in ``(-pi, pi]`` of the twist of ``q`` about the unit ``axis`` (radians).

    Swing-twist decomposition ``q = swing * twist`` with ``twist`` a rotation
    about ``axis``: ``twist = normalise(w, (v . a) a)``, so the angle is
    ``2 atan2(v . a, w)`` on the ``w >= 0`` representative. A pure rotation by
    ``theta`` about ``axis`` gives ``theta`` (for ``|theta| <= pi``), about
    ``-axis`` gives ``-theta``; a rotation about a perpendicular axis gives 0.

    Parameters
    ----------
    q : array, shape ``(..., 4)``
    axis : array, shape ``(3,)``
    """
    q = np.asarray(q, dtype=np.float64)
    a = _UNIT.get(axis) if isinstance(axis, tuple) else None
    if a is None:
        a = np.asarray(axis, dtype=np.float64)
        a = a / np.linalg.norm(a)
        if isinstance(axis, tuple) and len(_UNIT) < 256:
            _UNIT[axis] = a
    s = q[..., 1:] @ a
    w = q[..., 0]
    sign = np.where(w < 0.0, -1.0, 1.0)
    return 2.0 * np.arctan2(s * sign, w * sign)


def sample_times(movement: SuperMovement, samples: int = DEFAULT_SAMPLES) -> Array:
    """Sample times ``(T,)`` seconds: ``samples`` evenly over ``[0, end]`` and every step's start and end.

    A closed movement only; an empty or instantaneous movement gives ``[0]``.
    """
    end = movement.end
    pts = [np.linspace(0.0, end, max(2, samples))] if end > 0 else [np.zeros(1)]
    bounds: list[float] = []
    for _, seq in movement.tracks:
        clock = 0.0
        for s in seq:
            start = clock + s.delay
            clock = start + s.movement.duration
            bounds.append(start)
            bounds.append(clock)
    if bounds:
        pts.append(np.asarray(bounds))
    t = np.unique(np.concatenate(pts))
    # merge samples closer than a microsecond (round-off of the boundaries)
    if t.size > 1:
        keep = np.concatenate([[True], np.diff(t) > 1e-6])
        t = t[keep]
    return t


#: Seconds over which the root's heading is averaged into the way the body faces: longer than a step or a
#: gesture, so the hips' swing with each step and their twist in a slash or a punch stay part of the movement
#: while a real turn (a walk round a corner, turning round in a long recording) turns the frame.
FACING_SECONDS = 1.0


def facing_ahead(body: Body, local: Array, orientations: Array, positions: Array,
                 times: Array | None = None) -> tuple[Array, Array, Array, Array]:
    """A trajectory's arrays in the body frame that turns with the way the body faces.

    ``local``, ``orientations`` ``(T, J, 4)`` and ``positions`` ``(T, J, 3)`` as a
    :class:`~motive.kinematics.Trajectory` holds them; the root's heading at each
    sample (its forward axis projected on the floor, radians about ``+y``; held where it
    points straight up or down), averaged over :data:`FACING_SECONDS` around the sample
    (with ``times``), is taken out of every orientation and of every position about the
    root's, which keeps its travel. Returns the three arrays and
    the heading ``(T,)``; the arrays themselves when the heading is 0 throughout
    (a defined movement without a turn of its root), so nothing changes for them.
    A person who turns round is still raising a hand in front of them, stepping
    forwards, holding a hand out to their own side.
    """
    root = body.index(body.root)
    fwd = R.rotate(orientations[:, root], np.array([0.0, 0.0, 1.0]))
    flat = np.hypot(fwd[:, 0], fwd[:, 2]) > 1e-6
    yaw = np.where(flat, np.arctan2(fwd[:, 0], np.where(flat, fwd[:, 2], 1.0)), 0.0)
    if not np.any(yaw):
        return local, orientations, positions, yaw
    if not flat.all():  # no heading there: the last one before (the first one after, at the start)
        k = np.maximum.accumulate(np.where(flat, np.arange(yaw.size), -1))
        yaw = yaw[np.where(k >= 0, k, int(np.argmax(flat)))]  # (some heading exists: yaw is not all 0)
    yaw = np.unwrap(yaw)
    if times is not None and yaw.size > 2:
        from scipy.ndimage import uniform_filter1d  # noqa: PLC0415

        dt = float(np.median(np.diff(times)))
        width = _window(FACING_SECONDS, dt)
        if width > 2 * yaw.size + 1:  # every window holds all the samples: O(T), whatever the width
            yaw = _whole_window_mean(yaw, width)
        elif width > 1:
            yaw = uniform_filter1d(yaw, width, mode="nearest")
    back = _turn_undone(yaw)
    glo = R.qmul(back[:, None, :], orientations)
    loc = np.array(local, copy=True)
    loc[:, root] = glo[:, root]
    base = positions[:, root:root + 1]
    pos = base + R.rotate(back[:, None, :], positions - base)
    return loc, glo, pos, yaw


#: Most joint-samples (samples times moving joints) :meth:`Features._joint_speeds` works on at once:
#: 2**16, a few MB of quaternions and temporaries however long the recording (all of a 270,000-frame
#: capture's ~20 moving joints at once are 170 MB of quaternions and several times that in temporaries),
#: yet an ordinary clip (under ~27 s at 120 Hz) is one piece.
SPEED_PIECE = 2**16

#: Widths beyond this are held at it (``2**53``, the largest range of integers a float holds exactly): the
#: window is then far longer than any series, and ``FACING_SECONDS / dt`` may be infinite for a tiny ``dt``.
_WIDEST = 2**53


def _window(seconds: float, dt: float) -> int:
    """Samples in ``seconds`` at spacing ``dt`` (at least 1, at most :data:`_WIDEST`), for any ``dt``."""
    if not dt > 0:  # 0, negative or nan
        return 1
    ratio = seconds / dt  # a Python float: inf for a subnormal dt, never an error
    return max(1, int(round(min(ratio, float(_WIDEST)))))


def _whole_window_mean(y: Array, width: int) -> Array:
    """``uniform_filter1d(y, width, mode="nearest")`` for ``width > 2 * len(y) + 1``, in O(len(y)) memory.

    Each window (``i - width // 2`` to ``i - width // 2 + width - 1``) then holds every sample once,
    ``width // 2 - i`` copies of the first and the rest copies of the last; scipy would pad the series
    with ``width`` values.
    """
    T = y.size
    i = np.arange(T, dtype=np.float64)
    left = float(width // 2) - i  # copies of y[0]
    right = float(width - T) - left  # copies of y[-1]
    return (float(np.sum(y)) + left * y[0] + right * y[-1]) / float(width)


def _turn_undone(yaw: Array) -> Array:
    """Quaternions ``(T, 4)`` that undo a turn of ``yaw`` radians ``(T,)`` about ``+y``."""
    back = np.zeros((yaw.size, 4))
    back[:, 0], back[:, 2] = np.cos(-0.5 * yaw), np.sin(-0.5 * yaw)
    return back


def ahead(v: Array, yaw: Array) -> Array:
    """World-aligned vectors ``v`` ``(T, 3)`` in the frame of a body whose heading is ``yaw`` ``(T,)``
    (:attr:`Features.yaw`): ``+z`` ahead of the body however it has turned; ``v`` itself when ``yaw`` is 0."""
    return R.rotate(_turn_undone(yaw), v) if np.any(yaw) else v


class Features:
    """Joint orientations and positions of one movement on one body at sample times.

    Build with :meth:`from_trajectory` (of :func:`motive.kinematics.sample`'s trajectory or a capture's):
    the one forward kinematics is the sampler's. All accessors return arrays over the sample times and
    cache them.

    Attributes
    ----------
    times : ndarray, shape ``(T,)``
        Seconds, ascending.
    body : Body
    movement : SuperMovement or None
        The (closed) movement, when known; speed criteria use it.
    height : float
        The body's rest height in metres (:attr:`motive.body.Body.height`).
    weights : ndarray, shape ``(T,)``
        The time each sample stands for (seconds, summing to the duration).
    yaw : ndarray, shape ``(T,)``
        The root's heading about ``+y`` (radians) that :meth:`from_trajectory` took out: the body frame
        turns with the way the body faces (``+z`` straight ahead however it has turned), and the root's
        own position keeps its travel; detectors of travel turn velocities by it.
    """

    def __init__(self, times: Array, body: Body, movement: SuperMovement | None,
                 local_fn: Callable[[int], Array], *, global_fn: Callable[[int], Array],
                 position_fn: Callable[[int], Array], captured: bool = False):
        self.times = np.asarray(times, dtype=np.float64)
        self.body = body
        self.movement = movement
        self.height = float(body.height)
        self.captured = captured
        self._local_fn = local_fn
        self._global_fn = global_fn
        self._position_fn = position_fn
        self._local: dict[int, Array] = {}
        self._global: dict[int, Array] = {}
        self._pos: dict[int, Array] = {}
        self.cache: dict[Any, Any] = {}
        #: Where each movement begins, for :meth:`concatenate`-d features (``None``: one movement).
        self.starts: NDArray[np.int64] | None = None
        t = self.times
        if t.size > 1:
            mid = (t[1:] + t[:-1]) / 2.0
            edges = np.concatenate([[t[0]], mid, [t[-1]]])
            self.weights = np.diff(edges)
        else:
            self.weights = np.ones(1)
        self.duration = float(t[-1] - t[0]) if t.size else 0.0
        self.yaw = np.zeros(t.size)

    def __len__(self) -> int:
        return int(self.times.size)

    # -- trajectories -----------------------------------------------------------
    @classmethod
    def from_trajectory(cls, traj: Trajectory, movement: SuperMovement | None = None, *, captured: bool = True) -> "Features":
        """Features of an already sampled trajectory (every sample is used).

        ``movement`` defaults to ``traj.movement``; pass the fitted movement of
        a capture so that speed criteria can use it.
        """
        body = traj.body
        mv = traj.movement if movement is None else movement
        loc, glo, pos = traj.local, traj.orientations, traj.positions
        yaw = None
        if glo.shape[0]:
            loc, glo, pos, yaw = facing_ahead(body, loc, glo, pos, traj.times)
        out = cls(traj.times, body, mv, lambda i: loc[:, i], global_fn=lambda i: glo[:, i],
                  position_fn=lambda i: pos[:, i], captured=captured)
        if yaw is not None:
            out.yaw = yaw
        return out

    @classmethod
    def concatenate(cls, parts: "list[Features]") -> "Features":
        """Several movements' features on one body as one, their samples end to end, for per-sample work.

        Every joint's arrays are the parts' arrays concatenated (a constant
        part repeated over its samples), computed when first asked for.
        :attr:`starts` holds where each part begins, so that what carries
        state from sample to sample (hysteresis) starts afresh in each part;
        anything over time (runs, speeds, ``when``) belongs to the parts.
        One part is returned as it is (a single movement is a batch of one).
        """
        if len(parts) == 1:
            return parts[0]
        if not parts:
            raise ValueError("Features.concatenate: no parts")
        body = parts[0].body
        if any(f.body is not body for f in parts):
            raise ValueError("Features.concatenate: the parts must share one body")
        sizes = [len(f) for f in parts]

        def cat(get: Callable[[Features], Array], width: int) -> Array:
            return np.concatenate([np.broadcast_to(a, (n, width)) if (a := get(f)).ndim == 1 else a
                                   for f, n in zip(parts, sizes)])

        out = cls(np.concatenate([f.times for f in parts]), body, None,
                  lambda i: cat(lambda f: f.local(i), 4), global_fn=lambda i: cat(lambda f: f.orientation(i), 4),
                  position_fn=lambda i: cat(lambda f: f.position(i), 3), captured=parts[0].captured)
        out.starts = np.cumsum([0] + sizes[:-1]).astype(np.int64)
        out.yaw = np.concatenate([f.yaw for f in parts])
        return out

    def split(self, x: Array) -> list[Array]:
        """Per-sample values of a :meth:`concatenate`-d features cut back into the parts' (views)."""
        if self.starts is None:
            return [x]
        return np.split(x, self.starts[1:])

    # -- accessors ----------------------------------------------------------------
    def index(self, joint: str) -> int:
        return self.body.index(joint)

    def local(self, joint: str | int) -> Array:
        """Orientation relative to the parent, ``(T, 4)`` or ``(4,)`` when constant."""
        i = joint if isinstance(joint, int) else self.body.index(joint)
        q = self._local.get(i)
        if q is None:
            q = self._local[i] = self._local_fn(i)
        return q

    def orientation(self, joint: str | int) -> Array:
        """Body-frame orientation (Eq. 2.5), ``(T, 4)`` or ``(4,)`` when constant."""
        i = joint if isinstance(joint, int) else self.body.index(joint)
        q = self._global.get(i)
        if q is not None:
            return q
        q = self._global[i] = self._global_fn(i)
        return q

    def position(self, joint: str | int) -> Array:
        """Body-frame position (Eq. 2.4), metres, ``(T, 3)`` or ``(3,)`` when constant."""
        i = joint if isinstance(joint, int) else self.body.index(joint)
        v = self._pos.get(i)
        if v is not None:
            return v
        v = self._pos[i] = self._position_fn(i)
        return v

    def positions_t(self, joint: str | int) -> Array:
        """Like :meth:`position` but always ``(T, 3)``."""
        v = self.position(joint)
        return np.broadcast_to(v, (len(self), 3)) if v.ndim == 1 else v

    def direction(self, joint: str, child: str | None = None) -> Array:
        """Unit body-frame direction of the segment from ``joint`` to ``child`` (default its first child), ``(T, 3)``."""
        key = ("dir", joint, child)
        d = self.cache.get(key)
        if d is None:
            if child is None:
                kids = self.body.children(joint)
                if not kids:
                    raise ValueError(f"joint {joint!r} has no segment leaving it; name a child joint")
                child = kids[0]
            d = self.positions_t(child) - self.positions_t(joint)
            n = np.linalg.norm(d, axis=-1, keepdims=True)
            d = d / np.where(n < 1e-12, 1.0, n)
            self.cache[key] = d
        return d

    def rest_direction(self, joint: str, child: str | None = None) -> Array:
        """Unit rest direction of the segment leaving ``joint`` (body frame = parent frame at rest), ``(3,)``."""
        if child is None:
            kids = self.body.children(joint)
            if not kids:
                raise ValueError(f"joint {joint!r} has no segment leaving it; name a child joint")
            child = kids[0]
        off = self.body.rest_positions[self.body.index(child)] - self.body.rest_positions[self.body.index(joint)]
        n = np.linalg.norm(off)
        return off / (n if n > 1e-12 else 1.0)

    def frame_orientation(self, joint: str, frame: str) -> Array:
        """``joint``'s orientation in ``frame``: ``"body"`` or ``"parent"``, always ``(T, 4)``."""
        if frame == "body":
            q = self.orientation(joint)
        elif frame == "parent":
            q = self.local(joint)
        else:
            raise ValueError(f"frame must be 'body' or 'parent', got {frame!r}")
        return np.broadcast_to(q, (len(self), 4)) if q.ndim == 1 else q

    def angular_speed(self, joints: list[str] | None = None) -> tuple[float, float, float]:
        """``(peak angular speed rad/s, active start s, active end s)`` of the moving joints.

        From the movement's steps when it is known (for captured motion, the
        fitted movement, smoother than the frames): ``angle * max f' /
        duration`` per step, the active span from the first start to the last
        end of a step turning by at least 0.05 rad. Otherwise from finite
        differences of the local orientations over the samples, the active
        span where the speed exceeds 10% of its peak.
        """
        key = ("speed", tuple(joints) if joints else None)
        out = self.cache.get(key)
        if out is not None:
            return out
        if self.movement is not None and (not self.captured or self.movement.step_count):
            out = _speed_from_movement(self.movement, joints)
        else:
            out = self._speed_from_samples(joints)
        self.cache[key] = out
        return out

    def _joint_speeds(self, dt: Array) -> tuple[dict[Any, int], Array]:
        """Angular speed (rad/s) of every moving joint's local orientation between samples, ``(T - 1, n)``,
        one column per joint (the dict gives the column); all joints at once, shared by every set of joints."""
        out = self.cache.get("joint speeds")
        if out is None:
            names = [j for j in self.body.joints if self.local(j).ndim != 1]
            if names:
                # a piece of samples at a time (each speed is of two neighbouring samples alone, so the
                # same as all at once): a long recording's temporaries stay bounded
                S = np.empty((dt.size, len(names)))
                step = max(1, SPEED_PIECE // len(names))
                for i in range(0, dt.size, step):
                    Q = np.stack([self.local(j)[i:i + step + 1] for j in names], axis=1)
                    S[i:i + step] = R.angle_between(Q[1:], Q[:-1]) / dt[i:i + step, None]
            else:
                S = np.zeros((dt.size, 0))
            col: dict[Any, int] = {j: k for k, j in enumerate(names)}
            col.update({self.body.index(j): k for k, j in enumerate(names)})  # by index too, as local() takes both
            out = self.cache["joint speeds"] = (col, S)
        return out

    def _speed_from_samples(self, joints: list[str] | None) -> tuple[float, float, float]:
        t = self.times
        if t.size < 2:
            return 0.0, 0.0, 0.0
        names = joints or [j for j in self.body.joints if self.body.parent(j) is not None]
        dt = np.diff(t)
        dt = np.where(dt <= 0, 1e-9, dt)
        speed = np.zeros(t.size - 1)
        col, S = self._joint_speeds(dt)
        for j in names:
            k = col.get(j)
            if k is None:
                self.local(j)  # a joint the body lacks raises as local() does; a still one adds nothing
                continue
            speed = np.maximum(speed, S[:, k])
        peak = float(speed.max()) if speed.size else 0.0
        if peak <= 1e-9:
            return 0.0, 0.0, 0.0
        active = np.nonzero(speed >= 0.1 * peak)[0]
        return peak, float(t[active[0]]), float(t[active[-1] + 1])


_PEAK_RATE: dict[Any, float] = {}


def _peak_rate(f: Any) -> float:
    try:
        v = _PEAK_RATE.get(f)
    except TypeError:  # an unhashable interpolation function
        return float(f.peak_rate())
    if v is None:
        v = _PEAK_RATE[f] = float(f.peak_rate())
    return v


def _step_angle(m: Any) -> float:
    if getattr(m, "path", None) is None:
        return float(m.angle)
    return float(R.as_angle_axis(R.canonical(m.end_rotation()))[0])


def _speed_from_movement(movement: SuperMovement, joints: list[str] | None) -> tuple[float, float, float]:
    peak, lo, hi = 0.0, math.inf, -math.inf
    for joint, seq in movement.tracks:
        if joints and joint not in joints:
            continue
        clock = 0.0
        for s in seq:
            m = s.movement
            start = clock + s.delay
            clock = start + m.duration
            angle = _step_angle(m)
            if abs(angle) < 0.05:
                continue
            lo, hi = min(lo, start), max(hi, clock)
            peak = max(peak, abs(angle) * _peak_rate(m.interp) / m.duration)
    if hi < lo:
        return 0.0, 0.0, 0.0
    return peak, lo, hi
