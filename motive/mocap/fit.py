"""Fitting captured rotation tracks with simple movements.

Each joint's track of local orientations ``q(t)`` (frames ``0..T-1``) is cut
into segments ``[a, b]`` at *knots*. On a segment the model is a fixed-axis
rotation from the segment's start,

    ``q(t) = q(a) * exp(p(t) * angle * n / 2)``,

with ``angle`` and ``n`` those of ``q(a)^-1 q(b)`` and a monotone progress
``p`` from 0 to 1: the projection of ``q(a)^-1 q(t)`` on the axis, made
monotone (the mean of its running maximum and its backward running minimum,
both clipped to ``[0, 1]``). Knots are placed top-down: every segment whose
worst frame deviates from the model by more than ``tolerance_deg`` is split
at that frame, for all segments of all joints at once (numpy over frames, one
Python iteration per level of splitting). A segment is not split into pieces
shorter than ``min_duration``, nor a joint beyond ``max_steps`` segments.

Each segment becomes one :class:`~motive.movement.SimpleMovement` whose
rotation carries the orientation reached so far onto ``q(b)`` (so errors never
accumulate along a track) and whose interpolation function is a
:class:`~motive.timing.Table` through the progress at up to ``knots`` points
(:data:`~motive.timing.LINEAR` when the progress is within 1% of linear).
Frames at the start of a segment that stay within ``rest_deg`` of the start
(and at its end within ``rest_deg`` of the end) are rests: they become the
step's delay (and hold time before the next step). Segments that rotate less
than ``rest_deg`` are rests altogether.

The error reported (:class:`FitReport`) is measured, not estimated: the
fitted movement is sampled by :func:`motive.kinematics.sample` at the
capture's frame times and compared frame by frame with the track (geodesic
angle, degrees; RMS and maximum per joint).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from .. import rotation as R
from ..body import Body, Pose
from ..movement import MIN_DURATION, SimpleMovement, Step, SuperMovement
from ..timing import LINEAR, Ease, Table

__all__ = ["FitReport", "Fit", "fit_tracks", "fit_error"]

Array = NDArray[np.float64]

_LOOSE = 3.0  # first split threshold, times the tolerance
_TARGET = 0.7  # aim the model's RMS per joint at this fraction of the tolerance (the tables add a little)
_FLOOR = 0.1  # never split for less than this fraction of the tolerance
_PROFILE = 0.25  # a preset interpolation may deviate by this fraction of the tolerance (angle), else a table


@dataclass(frozen=True)
class FitReport:
    """How closely a fitted movement reproduces a capture.

    Attributes
    ----------
    joints : tuple of str
        The fitted joints.
    rms_deg, max_deg : tuple of float
        Per joint, the RMS and the largest angle (degrees) between the
        re-sampled movement and the captured local orientation over all frames.
    steps : tuple of int
        Simple movements per joint.
    tolerance_deg : float
        The RMS the fit aimed at, per joint.
    frames : int
    frame_time : float
        Seconds.
    """

    joints: tuple[str, ...]
    rms_deg: tuple[float, ...]
    max_deg: tuple[float, ...]
    steps: tuple[int, ...]
    tolerance_deg: float
    frames: int
    frame_time: float

    @property
    def worst_rms_deg(self) -> float:
        """The largest per-joint RMS error, degrees."""
        return max(self.rms_deg, default=0.0)

    @property
    def ok(self) -> bool:
        """Every joint's RMS error is within the tolerance."""
        return self.worst_rms_deg <= self.tolerance_deg + 1e-9

    @property
    def step_count(self) -> int:
        return int(sum(self.steps))

    def to_dict(self) -> dict:
        """Plain data (JSON)."""
        return {
            "frames": self.frames,
            "frame_time": self.frame_time,
            "tolerance_deg": self.tolerance_deg,
            "ok": self.ok,
            "worst_rms_deg": self.worst_rms_deg,
            "steps": self.step_count,
            "joints": {j: {"rms_deg": r, "max_deg": m, "steps": s}
                       for j, r, m, s in zip(self.joints, self.rms_deg, self.max_deg, self.steps)},
        }

    def __str__(self) -> str:
        lines = [f"{'joint':<16} {'steps':>5} {'rms deg':>8} {'max deg':>8}"]
        lines += [f"{j:<16} {s:>5d} {r:>8.2f} {m:>8.2f}" for j, r, m, s in zip(self.joints, self.rms_deg, self.max_deg, self.steps)]
        lines.append(f"{'all':<16} {self.step_count:>5d} {self.worst_rms_deg:>8.2f} {max(self.max_deg, default=0.0):>8.2f}"
                     f"  (tolerance {self.tolerance_deg:g} deg RMS: {'met' if self.ok else 'NOT met'})")
        return "\n".join(lines)


@dataclass(frozen=True, eq=False)
class Fit:
    """A fitted capture: movement, initial pose and report."""

    movement: SuperMovement
    initial: Pose
    report: FitReport


def _continuous(q: Array) -> Array:
    """Flip signs along axis 1 so consecutive quaternions lie in one hemisphere. ``q``: ``(C, T, 4)``."""
    if q.shape[1] < 2:
        return q
    dots = np.einsum("cti,cti->ct", q[:, 1:], q[:, :-1])
    flips = np.cumprod(np.where(dots < 0, -1.0, 1.0), axis=1)
    out = q.copy()
    out[:, 1:] *= flips[..., None]
    return out


def _segments(knots: NDArray[np.bool_]) -> tuple[NDArray[np.int64], NDArray[np.int64], NDArray[np.int64]]:
    """Segment starts, ends and each frame's segment id, from a flat knot mask.

    Every track's first and last frames are knots; a track's last frame
    starts an empty segment (end == start) that carries no error.
    """
    starts = np.flatnonzero(knots)
    ends = np.empty_like(starts)
    ends[:-1] = starts[1:]
    ends[-1] = starts[-1]
    sid = np.cumsum(knots) - 1
    return starts, ends, sid


def _ranges(starts: NDArray[np.int64], lengths: NDArray[np.int64]) -> tuple[NDArray[np.int64], NDArray[np.int64], NDArray[np.int64]]:
    """Concatenated ``starts[k] + arange(lengths[k])``, the segment of each entry and its offset in it."""
    total = int(lengths.sum())
    seg = np.repeat(np.arange(lengths.shape[0]), lengths)
    first = np.cumsum(lengths) - lengths
    off = np.arange(total) - np.repeat(first, lengths)
    return np.repeat(starts, lengths) + off, seg, off


def _relative(Q: Array, frm: NDArray[np.int64], to: NDArray[np.int64]) -> tuple[Array, Array]:
    """Angle ``(S,)`` in ``[0, 2 pi)`` and axis ``(3, S)`` of ``Q[frm]^-1 Q[to]`` (component arrays)."""
    qa = Q[:, frm]
    rel = R.qmul_parts((qa[0], -qa[1], -qa[2], -qa[3]), tuple(Q[:, to]))
    vn = np.sqrt(rel[1] ** 2 + rel[2] ** 2 + rel[3] ** 2)
    ang = 2.0 * np.arctan2(vn, rel[0])
    small = vn < 1e-15
    ax = np.stack(rel[1:]) / np.where(small, 1.0, vn)
    ax[0, small] = 1.0
    return ang, ax


def _model(Q: Array, starts: NDArray[np.int64], ends: NDArray[np.int64]) -> tuple[NDArray[np.int64], Array, Array]:
    """Monotone progress and model error (radians) on the frames of some segments.

    ``Q`` holds the flat tracks as components ``(4, N)``; segment ``k`` covers
    frames ``starts[k] .. ends[k] - 1`` (an empty segment its start frame).
    Returns the frames ``(M,)``, progress ``(M,)`` and error ``(M,)``.
    """
    ang, ax = _relative(Q, starts, ends)
    lengths = np.maximum(ends - starts, 1)
    frames, sid, _ = _ranges(starts, lengths)
    qa = Q[:, starts]
    cw, cx, cy, cz = (np.take(c, sid) for c in (qa[0], -qa[1], -qa[2], -qa[3]))
    nx, ny, nz = (np.take(c, sid) for c in ax)
    a = np.take(ang, sid)
    w, x, y, z = (np.take(c, frames) for c in Q)
    rw = cw * w - cx * x - cy * y - cz * z
    rx = cw * x + cx * w + cy * z - cz * y
    ry = cw * y - cx * z + cy * w + cz * x
    rz = cw * z + cx * y - cy * x + cz * w
    along = rx * nx + ry * ny + rz * nz
    phi = 2.0 * np.arctan2(along, rw)
    moving = a > 1e-9
    p = np.where(moving, phi / np.where(moving, a, 1.0), 0.0)
    np.clip(p, 0.0, 1.0, out=p)
    off = 2.0 * sid
    p += off
    fwd = np.maximum.accumulate(p)
    bwd = np.minimum.accumulate(p[::-1])[::-1]
    pm = 0.5 * (fwd + bwd) - off
    # error: the angle between exp(h n) and r = q_a^-1 q
    h = 0.5 * pm * a
    dot = np.cos(h) * rw + np.sin(h) * along
    err = 2.0 * np.arccos(np.minimum(np.abs(dot), 1.0))
    return frames, pm, err


_EASES = (
    (LINEAR, lambda u: u),
    (Ease("in_out"), lambda u: u * u * (3.0 - 2.0 * u)),
    (Ease("in"), lambda u: u * u),
    (Ease("out"), lambda u: u * (2.0 - u)),
)


def fit_tracks(
    local: Array,
    joints: tuple[str, ...] | list[str],
    frame_time: float,
    body: Body,
    *,
    tolerance_deg: float = 5.0,
    max_steps: int | None = None,
    min_duration: float = 0.0,
    rest_deg: float | None = None,
    knots: int = 8,
    name: str = "",
    report: bool = True,
) -> Fit:
    """Fit captured local orientations with a super movement and an initial pose.

    Parameters
    ----------
    local : ndarray, shape ``(T, J, 4)``
        Local orientations of ``body.joints`` over ``T`` frames.
    joints : sequence of str
        The joints to fit (others keep their frame-0 orientation).
    frame_time : float
        Seconds per frame (``> 0``).
    body : Body
    tolerance_deg : float
        Largest deviation (degrees) of any frame from its segment's model
        before the segment is split; the RMS error per joint stays below it.
        Larger values give fewer, longer simple movements.
    max_steps : int, optional
        At most this many segments per joint (the tolerance may then be missed,
        which the report shows).
    min_duration : float
        Shortest segment, seconds (default: one frame).
    rest_deg : float, optional
        Rotations and lead-in/lead-out motions below this angle are rests
        (delays). Default ``min(0.5, tolerance_deg / 10)``.
    knots : int
        Points of each fitted interpolation table (at most; >= 2).
    name : str
        Name of the movement.
    report : bool
        Measure the error by re-sampling (default). ``False`` skips it (the
        report then holds NaN errors).

    Returns
    -------
    Fit
    """
    local = np.asarray(local, dtype=np.float64)
    T, J = local.shape[0], local.shape[1]
    if local.shape[2:] != (4,) or J != len(body):
        raise ValueError(f"fit: expected local orientations of shape (T, {len(body)}, 4), got {local.shape}")
    if T < 1:
        raise ValueError("fit: needs at least one frame")
    if not frame_time > 0:
        raise ValueError(f"fit: frame_time must be > 0, got {frame_time!r}")
    if not tolerance_deg > 0:
        raise ValueError(f"fit: tolerance_deg must be > 0, got {tolerance_deg!r}")
    if max_steps is not None and max_steps < 1:
        raise ValueError(f"fit: max_steps must be >= 1, got {max_steps!r}")
    if knots < 2:
        raise ValueError(f"fit: knots must be >= 2, got {knots!r}")
    cols = [body.index(j) for j in joints]
    tol = np.radians(tolerance_deg)
    rest = np.radians(min(0.5, tolerance_deg / 10.0) if rest_deg is None else rest_deg)
    min_frames = max(1, int(np.ceil(min_duration / frame_time - 1e-9)))
    cap = T if max_steps is None else int(max_steps)

    initial = Pose({j: tuple(local[0, body.index(j)]) for j in body.joints if not np.allclose(local[0, body.index(j)], (1, 0, 0, 0))})
    tracks: list[tuple[str, tuple[Step, ...]]] = []
    C = len(cols)
    if C and T >= 2:
        Qc = _continuous(np.ascontiguousarray(local[:, cols].transpose(1, 0, 2)))
        Q = np.ascontiguousarray(Qc.reshape(C * T, 4).T)  # (4, N) components, tracks one after another
        starts, ends, pm = _segment(Q, C, T, tol, min_frames, cap, max_steps is not None)
        tracks = _build_tracks(Q, T, cols, body, starts, ends, pm, frame_time, rest, _PROFILE * tol, knots)
    movement = SuperMovement(tuple(tracks), name)
    fit_report = fit_error(movement, body, local, joints, frame_time, initial, tolerance_deg) if report else FitReport(
        tuple(joints), tuple(float("nan") for _ in joints), tuple(float("nan") for _ in joints),
        tuple(len(movement[j]) if j in movement.joints else 0 for j in joints), float(tolerance_deg), T, float(frame_time))
    return Fit(movement, initial, fit_report)


def _segment(Q: Array, C: int, T: int, tol: float, min_frames: int, cap: int, capped: bool
             ) -> tuple[NDArray[np.int64], NDArray[np.int64], Array]:
    """Place the knots (see the module docs); returns segment starts, ends and the progress per frame.

    Only segments created by the last round of splits are re-evaluated, so
    the work per round shrinks as segments settle.
    """
    N = C * T
    knots = np.zeros(N, dtype=bool)
    knots[::T] = True
    knots[T - 1::T] = True
    last = np.zeros(N, dtype=bool)
    last[T - 1::T] = True
    frame_joint = np.repeat(np.arange(C), T)
    pm = np.zeros(N)
    err = np.zeros(N)
    starts, ends, sid = _segments(knots)
    frames, p, e = _model(Q, starts, ends)
    pm[frames], err[frames] = p, e
    # split threshold per joint: start loose, tighten for joints whose RMS misses the target
    thr = np.full(C, _LOOSE * tol)
    floor = _FLOOR * tol
    while True:
        seg_max = np.maximum.reduceat(err, starts)
        joint_of = starts // T
        count = np.bincount(joint_of, minlength=C) - 1  # segments per joint
        split = (seg_max > thr[joint_of]) & ((ends - starts) >= 2 * min_frames) & (count[joint_of] < cap) & ~last[starts]
        if not split.any():
            rms = np.sqrt(np.bincount(frame_joint, weights=err * err, minlength=C) / T)
            tighten = (rms > _TARGET * tol) & (thr > floor) & (count < cap)
            if not tighten.any():
                return starts, ends, pm
            thr[tighten] = np.maximum(thr[tighten] * 0.6, floor)
            continue
        hit = split[sid] & (err >= seg_max[sid])
        found = np.flatnonzero(hit)
        first = found[np.unique(sid[found], return_index=True)[1]]
        seg = sid[first]
        pos = np.clip(first, starts[seg] + min_frames, ends[seg] - min_frames)
        old = starts[seg]
        if capped:  # at most cap - count new knots per joint this round, worst segments first
            order = np.argsort(-seg_max[seg], kind="stable")
            pos, old = pos[order], old[order]
            jj = pos // T
            rank = np.empty_like(jj)
            for c in np.unique(jj):
                m = jj == c
                rank[m] = np.arange(int(m.sum()))
            keep = rank < (cap - count[jj])
            pos, old = pos[keep], old[keep]
        knots[pos] = True
        starts, ends, sid = _segments(knots)
        fresh = np.zeros(N, dtype=bool)
        fresh[pos] = True
        fresh[old] = True
        new = np.flatnonzero(fresh[starts])
        frames, p, e = _model(Q, starts[new], ends[new])
        pm[frames], err[frames] = p, e


def _table(f: Array, knots: int, tol: float = np.inf) -> Table:
    """A table through the progress ``f`` sampled on uniform frames (``f[0] = 0``, ``f[-1] = 1``).

    Knots: half evenly spaced in time, half where the progress crosses even
    levels (both frames around each crossing), so jumps and holds are kept.
    The number of knots doubles until the straight lines between knots are
    within ``tol`` of ``f`` at every frame (a cheap stand-in for the
    monotone cubic, which stays as close on monotone data), all frames at most.
    """
    n = f.shape[0] - 1
    g = np.maximum.accumulate(np.clip(f, 0.0, 1.0))
    frames = np.arange(n + 1)
    while True:
        idx = _knot_frames(g, knots, n)
        if idx.size >= n + 1 or not np.isfinite(tol) or np.max(np.abs(np.interp(frames, idx, g[idx]) - g)) <= tol:
            break
        knots *= 2
    fk = g[idx].copy()
    fk[0], fk[-1] = 0.0, 1.0
    return Table(tuple((idx / n).tolist()), tuple(fk.tolist()))


def _knot_frames(f: Array, knots: int, n: int) -> NDArray[np.int64]:
    if n + 1 <= knots:
        return np.arange(n + 1)
    half = max(2, (knots + 1) // 2)
    levels = np.arange(1, knots - half + 1) / (knots - half + 1)
    cross = np.searchsorted(f, levels, side="left")
    mask = np.zeros(n + 1, dtype=bool)
    mask[(np.arange(half) * n) // (half - 1)] = True
    mask[np.minimum(cross, n)] = True
    mask[np.maximum(cross - 1, 0)] = True
    return np.flatnonzero(mask)


def _build_tracks(Q: Array, T: int, cols: list[int], body: Body, starts: Array, ends: Array, pm: Array,
                  dt: float, rest: float, profile_tol: float, knots: int) -> list[tuple[str, tuple[Step, ...]]]:
    """Simple movements from the final segments.

    Everything per frame or per segment is computed with numpy; the loop over
    emitted segments only builds the movement values.
    """
    ang, _ = _relative(Q, starts, ends)
    emit = (ends > starts) & (starts % T != T - 1) & (ang >= rest)  # not the empty segment at a track's end
    # orientation reached before each segment: the end of the last emitted segment on the same track
    track = starts // T
    track_start = track * T
    prev = np.maximum.accumulate(np.concatenate([[-1], np.where(emit, ends, -1)[:-1]]))
    reached = np.where(prev >= track_start, prev, track_start)
    theta, axis = _relative(Q, reached, ends)
    emit &= theta > 1e-12
    E = np.flatnonzero(emit)
    if E.size == 0:
        return []
    a, b = starts[E], ends[E]
    n = b - a
    frames, lid, off = _ranges(a, n + 1)  # frames a..b of each emitted segment
    prog = pm[frames]
    seg_first = np.cumsum(n + 1) - (n + 1)
    prog[seg_first + n] = 1.0
    angf = np.take(ang[E], lid)
    moved = prog * angf
    # lead-in and lead-out rests: frames within `rest` of the start / of the end
    i0 = np.bincount(lid, weights=moved <= rest, minlength=E.size).astype(np.int64) - 1
    i1 = np.bincount(lid, weights=(angf - moved) > rest, minlength=E.size).astype(np.int64)
    i0 = np.clip(i0, 0, n - 1)
    i1 = np.maximum(np.minimum(i1, n), i0 + 1)
    p0 = prog[seg_first + i0]
    p1 = prog[seg_first + i1]
    span = (i1 - i0).astype(np.float64)
    u = np.clip((off - np.take(i0, lid)) / np.take(span, lid), 0.0, 1.0)
    f = np.clip((prog - np.take(p0, lid)) / np.take(np.maximum(p1 - p0, 1e-12), lid), 0.0, 1.0)
    inside = (off >= np.take(i0, lid)) & (off <= np.take(i1, lid))
    # the simplest preset within profile_tol (an angle bound: deviation times the rotation), else a table
    best = np.full(E.size, -1)
    best_err = np.full(E.size, np.inf)
    for k, (_, g) in enumerate(_EASES):
        dev = np.maximum.reduceat(np.where(inside, np.abs(g(u) - f), 0.0), seg_first) * theta[E]
        better = (dev <= profile_tol) & (dev < best_err - 1e-12)
        best[better], best_err[better] = k, dev[better]
    begin = a + i0  # frame where each movement starts
    finish = a + i1  # and ends
    tr = track[E]
    before = np.concatenate([[-1], finish[:-1]])
    same = np.concatenate([[False], tr[1:] == tr[:-1]])
    delay = (begin - np.where(same, before, tr * T)) * dt
    # a simple movement lasts at least MIN_DURATION (1 ms): above 1 kHz a step of one or two frames is shorter,
    # and is lengthened to it (each such step then ends less than 1 ms late; at 1 kHz and below nothing changes)
    duration = np.maximum(span * dt, MIN_DURATION)
    per_track: dict[int, list[Step]] = {}
    th, axs = theta[E].tolist(), axis[:, E].T.tolist()
    for k in range(E.size):
        if best[k] >= 0:
            fn = _EASES[best[k]][0]
        else:
            fn = _table(f[seg_first[k] + int(i0[k]): seg_first[k] + int(i1[k]) + 1], knots, profile_tol / th[k])
        step = Step(float(delay[k]), SimpleMovement(th[k], tuple(axs[k]), fn, float(duration[k])))
        per_track.setdefault(int(tr[k]), []).append(step)
    return [(body.joints[cols[c]], tuple(per_track[c])) for c in sorted(per_track)]


def fit_error(movement: SuperMovement, body: Body, local: Array, joints: tuple[str, ...] | list[str], frame_time: float,
              initial: Pose | None = None, tolerance_deg: float = 5.0) -> FitReport:
    """Re-sample ``movement`` at the frame times and compare with ``local`` ``(T, J, 4)``.

    Returns
    -------
    FitReport
        RMS and maximum angle (degrees) per joint in ``joints``.
    """
    from ..kinematics import local_orientations

    T = local.shape[0]
    times = np.arange(T) * frame_time
    cols = [body.index(j) for j in joints]
    q0 = local[0] if initial is None else initial.local_array(body)
    # one sampling of the whole movement: the sampler evaluates every fitted
    # table at once from their cubic pieces
    got = local_orientations(movement, body, times, q0)[:, cols]
    e = np.degrees(R.angle_between(got, local[:, cols])) if cols else np.zeros((T, 0))
    rms = np.sqrt(np.mean(e * e, axis=0)) if T else np.zeros(len(cols))
    mx = e.max(axis=0) if T else np.zeros(len(cols))
    steps = tuple(len(movement[j]) if j in movement.joints else 0 for j in joints)
    return FitReport(tuple(joints), tuple(float(x) for x in rms), tuple(float(x) for x in mx), steps,
                     float(tolerance_deg), int(T), float(frame_time))
