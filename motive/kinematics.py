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

import math
import os
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from typing import Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import rotation as R
from .body import Body, BodyError, Pose, default_body
from .movement import MovementError, SimpleMovement, Step, SuperMovement

__all__ = ["MAX_SAMPLES", "SampleLimitError", "Trajectory", "sample", "sample_many", "local_orientations", "forward_kinematics", "end_pose", "schedule", "StepTiming", "segment_direction"]

Array = NDArray[np.float64]

DEFAULT_RATE = 60.0

#: The most samples :func:`sample` takes unless told otherwise (``max_samples=``,
#: ``--max-samples`` on the commands that sample): 250,000 samples, about 69
#: minutes at 60 Hz, which on the default body of 20 joints needs about 450 MB
#: and a second or two. A request for more is refused with its numbers before
#: anything is allocated.
MAX_SAMPLES = 250_000


class SampleLimitError(MovementError):
    """A request for more samples than the limit (:data:`MAX_SAMPLES` or ``max_samples=``).

    Attributes
    ----------
    count : float
        The samples asked for (``inf`` when unbounded).
    limit : int
        The limit it exceeds.
    what : str
        The request, as the message words it (``"a 7 s movement at 60 Hz"``).
    """

    def __init__(self, message: str, count: float = math.nan, limit: int = 0, what: str = ""):
        super().__init__(message)
        self.count, self.limit, self.what = count, limit, what


def check_sample_count(count: float, max_samples: int | None, what: str) -> None:
    """Refuse (:class:`SampleLimitError`) a request for ``count`` samples above ``max_samples``.

    ``what`` describes the request in the message (``"a 1e+09 s movement at
    60 Hz"``). ``max_samples=None`` means no limit.
    """
    if max_samples is None:
        return
    if not (count <= max_samples):  # also refuses inf and nan
        shown = f"{count:,.0f}" if math.isfinite(count) else "infinitely many"
        raise SampleLimitError(f"sample: {what}: {shown} samples, more than the limit of {max_samples:,} "
                               "(max_samples=, or --max-samples on the command line); sample at a lower rate, "
                               "a shorter span, or raise the limit", count, max_samples, what)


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
        """The latest sample time, seconds (times may be given in any order)."""
        return float(np.max(self.times)) if len(self.times) else 0.0

    def __len__(self) -> int:
        return len(self.times)

    def final_pose(self) -> Pose:
        """Local orientations at the last sample as a :class:`Pose`."""
        return Pose({j: tuple(self.local[-1, i]) for i, j in enumerate(self.joints)})


def _as_super(movement: SuperMovement | SimpleMovement, joint: str | None) -> SuperMovement:
    if isinstance(movement, SimpleMovement):
        if joint is None:
            raise MovementError("sample: a simple movement needs joint=... to say which joint it moves")
        return SuperMovement(((joint, (Step(0.0, movement),)),))
    if not isinstance(movement, SuperMovement):
        raise MovementError(f"sample: expected a SuperMovement or SimpleMovement, got {type(movement).__name__}")
    return movement


def _initial_local(body: Body, initial: Pose | ArrayLike | None) -> Array:
    if initial is None:
        return R.identity((len(body),))
    if isinstance(initial, Pose):
        return initial.local_array(body)
    q = R.check_quaternion(initial, name="initial")
    if q.shape != (len(body), 4):
        raise BodyError(f"initial: expected a Pose or ({len(body)}, 4) local orientations, got shape {q.shape}")
    return q


_BEFORE_ALL = -1e300  # start time of the virtual step that holds the initial pose


@dataclass(frozen=True, eq=False)
class _StepTable:
    """Every step of a closed movement on a body, cut into cubic pieces of time (see :func:`_local_soa`).

    Row ``k`` is a stretch of time from ``starts[k]`` on one joint during which
    the local orientation is ``B * [cos h, sin h n] = cos h * B + sin h * P``
    with ``h = f * half_angles[k]`` and ``f`` the cubic ``coef[:, k]`` in
    ``x = (t - starts[k]) * inv_durations[k]``: one row per piece of a step's
    interpolation function, one that holds the orientation after each step
    (``f = 1``, no rotation left), and a first one per joint that holds the
    initial orientation.
    """

    columns: NDArray[np.int64]  # (C,) body index of each moving joint
    joint_starts: tuple  # C arrays: start times of the joint's rows, the initial hold first
    bases: NDArray[np.int64]  # (C,) first row of each joint
    starts: Array  # (S,) seconds
    inv_durations: Array  # (S,) 1 / duration of the row's step
    coef: Array  # (4, S) cubic of the interpolation function on the row (scipy PPoly order)
    half_angles: Array  # (S,) half the step's angle (radians)
    before: Array  # (4, S) B: the orientation before the step
    before_axis: Array  # (4, S) P = B * [0, n]
    path_steps: tuple = ()  # (row, column, path, interp, segment direction) of every step with a curved path
    fn_steps: tuple = ()  # (row, column, interp, half angle, axis) of steps whose function has no cubic pieces

    @property
    def column_slice(self) -> slice | None:
        """The moving joints as a slice when they are consecutive (cheaper to write than a fancy index)."""
        c = self.columns
        if len(c) and np.all(np.diff(c) == 1):
            return slice(int(c[0]), int(c[-1]) + 1)
        return None


_ZERO4 = (0.0, 0.0, 0.0, 0.0)
_ONE = (0.0, 0.0, 0.0, 1.0)  # the cubic f = 1


def _step_table(movement: SuperMovement, body: Body, q0: Array) -> _StepTable:
    """Build the table of pieces: a Python pass over the steps, then numpy expands them into rows."""
    cos, sin = math.cos, math.sin
    fn_index: dict[int, int] = {}  # id(function) -> index into fn_pieces (-1: no cubic pieces)
    fn_pieces: list = []
    # one entry per step, plus a leading pseudo-step per joint that holds q0
    st_start, st_end, st_inv, st_half, st_fn = [], [], [], [], []
    st_b, st_p, st_after = [], [], []
    columns, step_of_joint = [], []
    path_steps, fn_steps = [], []  # filled with step indices, turned into rows below

    for joint, seq in movement.tracks:
        if not seq:
            continue
        j = body.index(joint)
        column = len(columns)
        columns.append(j)
        step_of_joint.append(len(st_start))
        acc = tuple(float(x) for x in q0[j])
        st_start.append(_BEFORE_ALL); st_end.append(_BEFORE_ALL); st_inv.append(1.0); st_half.append(0.0)
        st_fn.append(-2); st_b.append(acc); st_p.append(_ZERO4); st_after.append(acc)
        clock = 0.0
        for s in seq:
            m = s.movement
            start = clock + s.delay
            clock = start + m.duration
            st_start.append(start); st_end.append(clock); st_inv.append(1.0 / m.duration); st_b.append(acc)
            if m.path is not None:
                r = segment_direction(body, joint)
                path_steps.append((len(st_start) - 1, column, m.path, m.interp, r))
                st_half.append(0.0); st_fn.append(-1); st_p.append(_ZERO4)
                acc = R.qmul_parts(acc, tuple(float(x) for x in m.path.end_rotation(r)))
            else:
                f = m.interp
                k = fn_index.get(id(f))
                if k is None:
                    pc = f.pieces()
                    k = fn_index[id(f)] = -1 if pc is None else len(fn_pieces)
                    if pc is not None:
                        fn_pieces.append(pc)
                n = m.axis
                half = 0.5 * m.angle
                if k < 0:
                    fn_steps.append((len(st_start) - 1, column, f, half, n))
                    st_half.append(0.0); st_p.append(_ZERO4)
                else:
                    st_half.append(half); st_p.append(R.qmul_parts(acc, (0.0, n[0], n[1], n[2])))
                st_fn.append(k)
                sh = sin(half)
                acc = R.qmul_parts(acc, (cos(half), sh * n[0], sh * n[1], sh * n[2]))
            st_after.append(acc)

    fn_arr = np.asarray(st_fn, dtype=np.int64)
    if fn_pieces:
        counts_fn = np.array([p.c.shape[1] for p in fn_pieces], dtype=np.int64)
        first_fn = np.concatenate([[0], np.cumsum(counts_fn)[:-1]])
        x_all = np.concatenate([p.x[:-1] for p in fn_pieces])
        c_all = np.concatenate([p.c for p in fn_pieces], axis=1)
    else:
        counts_fn = first_fn = np.zeros(0, dtype=np.int64)
        x_all, c_all = np.zeros(0), np.zeros((4, 0))
    # rows of a step: its pieces (one for a path or a function without pieces), then a hold;
    # the leading pseudo-step of a joint is a hold only
    n_pieces = np.where(fn_arr >= 0, counts_fn[np.maximum(fn_arr, 0)] if len(counts_fn) else 0, 1)
    n_pieces[fn_arr == -2] = 0
    counts = n_pieces + 1
    step = np.repeat(np.arange(len(fn_arr)), counts)
    within = np.arange(len(step)) - np.repeat(np.cumsum(counts) - counts, counts)
    hold = within == n_pieces[step]
    cubic = ~hold & (fn_arr[step] >= 0)
    gp = np.where(cubic, first_fn[np.maximum(fn_arr[step], 0)] + within if len(first_fn) else 0, 0)
    x0 = np.where(cubic, x_all[gp] if len(x_all) else 0.0, 0.0)
    start_s, end_s, inv_s = np.asarray(st_start), np.asarray(st_end), np.asarray(st_inv)
    starts = np.where(hold, end_s[step], start_s[step] + x0 / inv_s[step])
    inv_d = np.where(hold, 1.0, inv_s[step])
    coef = np.zeros((4, len(step)))
    coef[3, hold] = 1.0
    if len(x_all):
        coef[:, cubic] = c_all[:, gp[cubic]]
    halves = np.where(hold, 0.0, np.asarray(st_half)[step])
    b_s, p_s, after_s = np.asarray(st_b).T, np.asarray(st_p).T, np.asarray(st_after).T
    before = np.where(hold, after_s[:, step], b_s[:, step])
    before_axis = np.where(hold, 0.0, p_s[:, step])
    # each step's first row, for the steps handled on their own
    first_row = np.cumsum(counts) - counts
    path_steps = [(int(first_row[i]), c, path, fn, r) for i, c, path, fn, r in path_steps]
    fn_steps = [(int(first_row[i]), c, fn, h, ax) for i, c, fn, h, ax in fn_steps]
    bases = first_row[np.asarray(step_of_joint, dtype=np.int64)] if step_of_joint else np.zeros(0, dtype=np.int64)
    ends = list(bases[1:]) + [len(step)]
    joint_starts = tuple(starts[a:b] for a, b in zip(bases, ends))
    return _StepTable(
        np.asarray(columns, dtype=np.int64), joint_starts, np.asarray(bases, dtype=np.int64),
        starts, inv_d, np.ascontiguousarray(coef), halves, np.ascontiguousarray(before), np.ascontiguousarray(before_axis),
        tuple(path_steps), tuple(fn_steps),
    )


def segment_direction(body: Body, joint: str) -> Array:
    """Unit rest direction ``(3,)`` of the segment leaving ``joint`` (its first child with length).

    This is the direction a cone path circles. ``BodyError`` when the joint
    has no segment leaving it.
    """
    i = body.index(joint)
    for k in np.nonzero(body.parents == i)[0]:
        off = body.offsets[k]
        n = float(np.linalg.norm(off))
        if n > 1e-12:
            return off / n
    raise BodyError(f"joint {joint!r} has no segment leaving it, so a path on it has nothing to move")


_CHUNK = 6144  # samples evaluated together: keeps the temporaries in cache


def _step_ids(tab: _StepTable, t: Array) -> NDArray[np.int64]:
    """``(C, T)`` table row of the step each sample falls in, per moving joint."""
    C, T = len(tab.columns), t.shape[0]
    ids = np.empty((C, T), dtype=np.int64)
    ascending = T < 2 or bool(np.all(t[1:] >= t[:-1]))
    for c in range(C):
        js = tab.joint_starts[c]
        if ascending:
            # the steps cut the sorted times into runs: repeat each step id over its run
            cuts = np.searchsorted(t, js[1:], side="left")
            counts = np.diff(np.concatenate([[0], cuts, [T]]))
            ids[c] = np.repeat(np.arange(tab.bases[c], tab.bases[c] + len(js)), counts)
        else:
            ids[c] = np.searchsorted(js, t, side="right")
            ids[c] += tab.bases[c] - 1
    return ids


def _path_runs(tab: _StepTable, ids: NDArray[np.int64]) -> list[tuple[int, int, int]] | None:
    """``(path index, first, end)`` sample runs of the path steps, when every row of ``ids`` ascends.

    With ascending times a step's samples are consecutive, so each path step
    costs two binary searches instead of a scan of every sample.
    """
    if not tab.path_steps:
        return []
    if ids.shape[1] > 1 and not bool(np.all(ids[:, 1:] >= ids[:, :-1])):
        return None
    out = []
    for k, (row, column, *_rest) in enumerate(tab.path_steps):
        a, b = np.searchsorted(ids[column], [row, row + 1])
        if b > a:
            out.append((k, int(a), int(b)))
    return out


def _local_chunk(tab: _StepTable, t: Array, idc: NDArray[np.int64], out: Array,
                 runs: list[tuple[int, int, int]] | None = None, offset: int = 0) -> None:
    """Fill ``out`` ``(4, J, n)`` (already holding q0) for the moving joints.

    ``runs`` (from :func:`_path_runs`, in samples of the whole movement, this
    chunk starting at ``offset``) locate the path steps' samples; without
    them each path step scans the chunk.
    """
    x = t - np.take(tab.starts, idc)
    x *= np.take(tab.inv_durations, idc)
    c = tab.coef
    half = np.take(c[0], idc)
    half *= x
    half += np.take(c[1], idc)
    half *= x
    half += np.take(c[2], idc)
    half *= x
    half += np.take(c[3], idc)
    half *= np.take(tab.half_angles, idc)
    ch, sh = np.cos(half), np.sin(half)
    cols = tab.column_slice if tab.column_slice is not None else tab.columns
    for k in range(4):
        b = np.take(tab.before[k], idc)
        b *= ch
        p = np.take(tab.before_axis[k], idc)
        p *= sh
        b += p
        out[k, cols] = b
    n = idc.shape[1]
    # steps whose function is not piecewise cubic: evaluated step by step (never sample by sample)
    for row, column, fn, h, ax in tab.fn_steps:
        hit = np.flatnonzero(idc[column] == row)
        if hit.size:
            hh = fn((t[hit] - tab.starts[row]) * tab.inv_durations[row]) * h
            delta = np.concatenate([np.cos(hh)[:, None], np.sin(hh)[:, None] * np.asarray(ax)], axis=1)
            out[:, tab.columns[column], hit] = R.qmul(tab.before[:, row], delta).T
    # curved paths: a loop over the path steps
    if runs is None:
        todo = [(k, np.flatnonzero(idc[tab.path_steps[k][1]] == tab.path_steps[k][0])) for k in range(len(tab.path_steps))]
    else:
        todo = [(k, np.arange(max(a - offset, 0), min(b - offset, n))) for k, a, b in runs if a < offset + n and b > offset]
    for k, hit in todo:
        row, column, path, fn, r = tab.path_steps[k]
        if hit.size == 0:
            continue
        progress = fn((t[hit] - tab.starts[row]) * tab.inv_durations[row])
        q = R.qmul(tab.before[:, row], path.rotations(progress, r))
        out[:, tab.columns[column], hit] = q.T


def _chunks(T: int) -> list[tuple[int, int]]:
    return [(lo, min(T, lo + _CHUNK)) for lo in range(0, T, _CHUNK)]


def _run_chunks(work, spans: list[tuple[int, int]]) -> None:
    """Run ``work(lo, hi)`` over the spans; on two threads when there are many.

    numpy releases the GIL in its loops, so the chunks of one long movement
    run in parallel on a multi-core machine; the chunks write disjoint slices.
    """
    if len(spans) >= 8 and _THREADS > 1:
        with ThreadPoolExecutor(_THREADS) as pool:
            list(pool.map(lambda span: work(*span), spans))
    else:
        for lo, hi in spans:
            work(lo, hi)


_THREADS = min(2, os.cpu_count() or 1)


def _local_soa(movement: SuperMovement, body: Body, t: Array, q0: Array, tab: _StepTable | None = None) -> Array:
    """Local orientations as components ``(4, J, T)`` (contiguous per joint).

    All steps of all joints go into one table of rows (:class:`_StepTable`):
    a row per cubic piece of each step's interpolation function, a row that
    holds the orientation after each step, and a first row per joint that
    holds the initial orientation. Each sample finds its row (``searchsorted``,
    or runs of sorted times); during step ``k`` (start ``s``, duration ``d``,
    angle ``a``, axis ``n``, orientation before it ``B``)

        ``q(t) = B * [cos h, sin h n] = cos h * B + sin h * (B * [0, n])``

    with ``h = f((t - s) / d) a / 2`` and ``f`` the row's cubic, so a sample
    costs a few gathers, a Horner step and a blend. Steps with curved paths,
    or whose function is not piecewise cubic, are evaluated step by step. No
    loop runs over samples.
    """
    J, T = len(body), t.shape[0]
    out = np.empty((4, J, T))
    out[:] = q0.T[:, :, None]
    if T == 0 or not any(seq for _, seq in movement.tracks):
        return out
    tab = _step_table(movement, body, q0) if tab is None else tab
    _run_chunks(lambda lo, hi: _chunk_local(tab, t[lo:hi], out[:, :, lo:hi]), _chunks(T))
    return out


def _chunk_local(tab: _StepTable, t: Array, out: Array) -> None:
    """:func:`_local_chunk` on one chunk, its row ids found for that chunk only (memory bounded by the chunk)."""
    ids = _step_ids(tab, t)
    _local_chunk(tab, t, ids, out, _path_runs(tab, ids), 0)


def _times(times: ArrayLike) -> Array:
    """Sample times as a float64 ``(T,)`` array; ``ValueError`` in motive's words for anything else."""
    if isinstance(times, (str, bytes)):
        raise ValueError(f"sample: times must be numbers (seconds), got {times[:40]!r}")
    try:
        t = np.asarray(times, dtype=np.float64)
    except (TypeError, ValueError, OverflowError):
        shown = repr(times)
        raise ValueError(f"sample: times must be a one-dimensional array of numbers (seconds), got {shown[:60]}"
                         + ("..." if len(shown) > 60 else "")) from None
    if t.ndim > 1:
        raise ValueError(f"sample: times must be one-dimensional (T,), got shape {t.shape}")
    return t.ravel()


def _prepare(movement: SuperMovement, body: Body, times: ArrayLike, initial) -> tuple[Array, Array]:
    movement._require_closed("sampling")
    body.check_joints(movement.joints)
    t = _times(times)
    if not np.all(np.isfinite(t)):
        raise ValueError("sample: times must be finite")
    return t, _initial_local(body, initial)


def local_orientations(movement: SuperMovement, body: Body, times: ArrayLike, initial: Pose | ArrayLike | None = None) -> Array:
    """Local joint orientations ``(T, J, 4)`` at ``times`` ``(T,)`` (any order).

    Vectorised over times, joints and steps (see :func:`_local_soa`).
    """
    t, q0 = _prepare(movement, body, times, initial)
    return _local_soa(movement, body, t, q0).transpose(2, 1, 0)


def _fk_soa(body: Body, lq: Array, root_position: ArrayLike | None) -> tuple[Array, Array]:
    """Forward kinematics on component arrays: ``lq`` ``(4, J, T)`` -> ``(4, J, T)``, ``(3, J, T)``.

    Runs over chunks of samples so each joint's temporaries stay in cache.
    """
    _, J, T = lq.shape
    g = np.empty_like(lq)
    p = np.empty((3, J, T))
    g[:, 0] = lq[:, 0]
    rp = body.root_position if root_position is None else np.asarray(root_position, dtype=np.float64)
    p[:, 0] = rp.T if rp.ndim == 2 else rp[:, None]
    for lo in range(0, T, _CHUNK):
        hi = min(T, lo + _CHUNK)
        _fk_chunk(body, lq[:, :, lo:hi], g[:, :, lo:hi], p[:, :, lo:hi])
    return g, p


def _sample_soa(movement: SuperMovement, body: Body, t: Array, q0: Array) -> tuple[Array, Array, Array]:
    """Local orientations, orientations and positions ``(4|3, J, T)``, chunk by chunk."""
    J, T = len(body), t.shape[0]
    lq = np.empty((4, J, T))
    lq[:] = q0.T[:, :, None]
    g = np.empty_like(lq)
    p = np.empty((3, J, T))
    moving = any(seq for _, seq in movement.tracks)
    tab = _step_table(movement, body, q0) if moving and T else None
    g[:, 0] = lq[:, 0]
    p[:, 0] = body.root_position[:, None]

    def work(lo: int, hi: int) -> None:
        if tab is not None:
            _chunk_local(tab, t[lo:hi], lq[:, :, lo:hi])
            g[:, 0, lo:hi] = lq[:, 0, lo:hi]
        _fk_chunk(body, lq[:, :, lo:hi], g[:, :, lo:hi], p[:, :, lo:hi])

    _run_chunks(work, _chunks(T))
    return lq, g, p


def _fk_chunk(body: Body, lq: Array, g: Array, p: Array) -> None:
    _, J, T = lq.shape
    parents = body.parents
    offsets = [tuple(float(x) for x in o) for o in body.offsets]
    # preallocated temporaries: large fresh arrays per operation cost more
    # than the arithmetic (page faults), so every product writes into these
    t1, t2, t3, tx, ty, tz = (np.empty(T) for _ in range(6))
    mul, add, sub = np.multiply, np.add, np.subtract
    for i in range(1, J):
        k = parents[i]
        aw, ax, ay, az = g[0, k], g[1, k], g[2, k], g[3, k]
        bw, bx, by, bz = lq[0, i], lq[1, i], lq[2, i], lq[3, i]
        for dst, terms in (
            (g[0, i], ((aw, bw, 1), (ax, bx, -1), (ay, by, -1), (az, bz, -1))),
            (g[1, i], ((aw, bx, 1), (ax, bw, 1), (ay, bz, 1), (az, by, -1))),
            (g[2, i], ((aw, by, 1), (ax, bz, -1), (ay, bw, 1), (az, bx, 1))),
            (g[3, i], ((aw, bz, 1), (ax, by, 1), (ay, bx, -1), (az, bw, 1))),
        ):
            (a0, b0, _), *rest = terms
            mul(a0, b0, out=dst)
            for a1, b1, sign in rest:
                mul(a1, b1, out=t1)
                (add if sign > 0 else sub)(dst, t1, out=dst)
        vx, vy, vz = offsets[i]
        if vx == 0.0 and vy == 0.0 and vz == 0.0:
            p[:, i] = p[:, k]
            continue
        # v' = v + w t + u x t with t = 2 u x v (u = vector part of the parent)
        mul(ay, 2.0 * vz, out=tx); mul(az, 2.0 * vy, out=t1); sub(tx, t1, out=tx)
        mul(az, 2.0 * vx, out=ty); mul(ax, 2.0 * vz, out=t1); sub(ty, t1, out=ty)
        mul(ax, 2.0 * vy, out=tz); mul(ay, 2.0 * vx, out=t1); sub(tz, t1, out=tz)
        for dst, pk, v, tt, (c1, d1), (c2, d2) in (
            (p[0, i], p[0, k], vx, tx, (ay, tz), (az, ty)),
            (p[1, i], p[1, k], vy, ty, (az, tx), (ax, tz)),
            (p[2, i], p[2, k], vz, tz, (ax, ty), (ay, tx)),
        ):
            mul(aw, tt, out=t2)
            mul(c1, d1, out=t3)
            add(t2, t3, out=t2)
            mul(c2, d2, out=t3)
            sub(t2, t3, out=t2)
            add(pk, v, out=dst)
            add(dst, t2, out=dst)


def forward_kinematics(body: Body, local: Array, root_position: ArrayLike | None = None) -> tuple[Array, Array]:
    """Body-frame orientations and positions from local orientations (Eq. 2.4, 2.5).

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
    local = np.asarray(local, dtype=np.float64)
    if local.ndim != 3 or local.shape[1:] != (len(body), 4):
        raise BodyError(f"forward_kinematics: expected local orientations of shape (T, {len(body)}, 4), got {local.shape}")
    g, p = _fk_soa(body, np.ascontiguousarray(local.transpose(2, 1, 0)), root_position)
    return g.transpose(2, 1, 0), p.transpose(2, 1, 0)


def sample(
    movement: SuperMovement | SimpleMovement,
    body: Body | None = None,
    times: ArrayLike | None = None,
    rate: float | None = None,
    initial: Pose | ArrayLike | None = None,
    *,
    joint: str | None = None,
    max_samples: int | None = MAX_SAMPLES,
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
    max_samples : int or None
        Refuse (:class:`SampleLimitError`, a ``MovementError``) to take more
        samples than this; default :data:`MAX_SAMPLES`, ``None`` for no limit.
        The check comes before any allocation.

    Returns
    -------
    Trajectory
    """
    body = default_body() if body is None else body
    sm = _as_super(movement, joint)
    if max_samples is not None and (isinstance(max_samples, bool) or not isinstance(max_samples, (int, np.integer)) or max_samples < 1):
        raise ValueError(f"sample: max_samples must be a whole number >= 1 or None, got {max_samples!r}")
    if times is None:
        try:
            hz = DEFAULT_RATE if rate is None else float(rate)  # type: ignore[arg-type]
        except (TypeError, ValueError, OverflowError):
            raise ValueError(f"sample: rate must be a number of samples per second, got {rate!r}") from None
        if not np.isfinite(hz) or hz <= 0:
            raise ValueError(f"sample: rate must be finite and > 0, got {rate!r}")
        sm._require_closed("sampling")
        end = sm.end
        span = end * hz  # a Python float: overflows to inf, never raises
        count = math.floor(span + 1e-9) + 1.0 if math.isfinite(span) else math.inf
        check_sample_count(count, max_samples, f"a {end:g} s movement at {hz:g} Hz")
        n = int(count)
        t = np.arange(n) / hz
        if t[-1] < end - 1e-12:
            t = np.append(t, end)
    else:
        if rate is not None:
            raise ValueError("sample: give times or rate, not both")
        t = _times(times)
        check_sample_count(len(t), max_samples, "the times given")
    t, q0 = _prepare(sm, body, t, initial)
    lq, g, p = _sample_soa(sm, body, t, q0)
    # (T, J, 4) and (T, J, 3) views of the component arrays; no copy
    return Trajectory(t, body.joints, lq.transpose(2, 1, 0), g.transpose(2, 1, 0), p.transpose(2, 1, 0), body, sm)


def sample_many(movements: Sequence[SuperMovement], body: Body, times: Sequence[ArrayLike],
                initials: Sequence[Pose | ArrayLike | None] | None = None, *,
                max_samples: int | None = MAX_SAMPLES) -> list[Trajectory]:
    """:func:`sample` of several closed movements on one body, each at its own ``times``: the same
    trajectories, the forward kinematics of all their samples done at once (laid end to end).

    Parameters
    ----------
    movements : sequence of SuperMovement
        Closed.
    body : Body
    times : sequence of arrays ``(T_k,)``
        Seconds, per movement.
    initials : sequence of Pose or ``(J, 4)`` or None, optional
        Per movement (default the rest pose for all).
    max_samples : int or None
        As :func:`sample`, per movement.
    """
    mvs = list(movements)
    if len(times) != len(mvs) or (initials is not None and len(initials) != len(mvs)):
        raise ValueError(f"sample_many: {len(mvs)} movements need as many times and initial poses")
    parts, ts = [], []
    for k, mv in enumerate(mvs):
        t = _times(times[k])
        check_sample_count(len(t), max_samples, f"the times given for movement {k}")
        t, q0 = _prepare(mv, body, t, None if initials is None else initials[k])
        parts.append(_local_soa(mv, body, t, q0))
        ts.append(t)
    if not parts:
        return []
    lq = parts[0] if len(parts) == 1 else np.concatenate(parts, axis=2)
    g, p = _fk_soa(body, lq, None)
    out = []
    lo = 0
    for mv, t in zip(mvs, ts):
        hi = lo + t.shape[0]
        out.append(Trajectory(t, body.joints, lq[:, :, lo:hi].transpose(2, 1, 0), g[:, :, lo:hi].transpose(2, 1, 0),
                              p[:, :, lo:hi].transpose(2, 1, 0), body, mv))
        lo = hi
    return out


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
            m = s.movement
            rot = m.end_rotation(segment_direction(body, j)) if m.path is not None else R.exp_map(m.rotvec)
            q[i] = R.qmul(q[i], rot)
    return q
