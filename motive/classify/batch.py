"""Batched evaluation: the criteria of every class over many movements at once.

:meth:`Classifier.classify_many <motive.classify.classifier.Classifier.classify_many>`
samples many closed movements, groups those with the same number of sample
times and evaluates each criterion once per group on stacked ``(N, T, ...)``
arrays, instead of once per movement on ``(T, ...)`` arrays: with ~30 samples a
movement, the cost of a numpy call, not its arithmetic, dominates one movement
at a time.

The arithmetic is the same as :mod:`.features` and :mod:`.criteria` (the same
formulas, in the same order, element by element), so the verdicts, scores and
decisive times equal those of :meth:`Classifier.classify`; the tests check it
on random movements. Explanations (the one-line details) are not computed
here: an outcome's detail is built on first use from the one-movement path
(:func:`~motive.classify.features.sample_features`), so a batch without
explanations never formats text.

A :class:`Group` answers the questions a :class:`~motive.classify.features.Features`
answers, for ``N`` movements: joint orientations ``(N, T, 4)`` (or ``(N, 1, 4)``
when no movement of the group turns the joint), positions ``(N, T, 3)``.
Per-group results are cached by the criterion's content (:func:`.criteria._key`),
so the same criterion in several classes is evaluated once.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .. import rotation as R
from ..body import Body
from .criteria import (AllOf, AnyOf, Criterion, JointAngle, Not, Oscillation, OrientationNear, Relation,
                       SegmentDirection, Speed, _along_vec, _key, _reversals)
from .features import Features, _peak_rate, _step_angle, qmul_t, rotate_t, twist_angle

__all__ = ["Group", "schmitt_rows", "RowView"]

Array = NDArray[np.float64]


def schmitt_rows(margin: Array, hysteresis: float) -> NDArray[np.bool_]:
    """:func:`~motive.classify.criteria.schmitt` along the last axis of ``(N, T)`` margins."""
    m = np.asarray(margin, dtype=np.float64)
    on = m >= 0.0
    if hysteresis <= 0.0 or m.size == 0:
        return on
    decisive = on | ~(m >= -hysteresis)
    T = m.shape[-1]
    idx = np.where(decisive, np.arange(T), -1)
    np.maximum.accumulate(idx, axis=-1, out=idx)
    return np.where(idx >= 0, np.take_along_axis(on, np.maximum(idx, 0), axis=-1), False)


class RowView:
    """What a speed criterion reads of one movement (its steps), without sampling it.

    :meth:`angular_speed` equals :meth:`Features.angular_speed` of the
    movement's features: the peak, first start and last end of the steps
    turning by at least 0.05 rad, tabled per joint once and folded (``max`` /
    ``min``, exact in any order) over the joints asked for.
    """

    captured = False
    __slots__ = ("body", "movement", "cache", "_per_joint")

    def __init__(self, body: Body, movement: Any):
        self.body = body
        self.movement = movement
        self.cache: dict[Any, Any] = {}
        self._per_joint: dict[str, tuple[float, float, float]] | None = None

    def angular_speed(self, joints: list[str] | None = None) -> tuple[float, float, float]:
        key = tuple(joints) if joints else None
        out = self.cache.get(key)
        if out is not None:
            return out
        per = self._per_joint
        if per is None:
            per = self._per_joint = {}
            for joint, seq in self.movement.tracks:
                per[joint] = _speed_from_movement_joint(seq)
        peak, lo, hi = 0.0, math.inf, -math.inf
        for joint, (p, a, b) in per.items():
            if joints and joint not in joints:
                continue
            peak, lo, hi = max(peak, p), min(lo, a), max(hi, b)
        out = (0.0, 0.0, 0.0) if hi < lo else (peak, lo, hi)
        self.cache[key] = out
        return out


def _speed_from_movement_joint(seq: Any) -> tuple[float, float, float]:
    """:func:`~motive.classify.features._speed_from_movement` of one joint's steps, before its final check."""
    peak, lo, hi = 0.0, math.inf, -math.inf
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
    return peak, lo, hi


class Group:
    """``N`` closed movements with the same number ``T`` of sample times, on one body.

    Parameters
    ----------
    times : ndarray ``(N, T)``
        Each movement's sample times (:func:`~motive.classify.features.sample_times`).
    body : Body
    movements : list of SuperMovement
        Closed, without curved paths.
    q0 : ndarray ``(N, J, 4)`` or None
        Initial local orientations (``None``: the rest pose for every movement).
    """

    def __init__(self, times: Array, body: Body, movements: list, q0: Array | None):
        self.times = times
        self.body = body
        self.movements = movements
        self.n, self.T = times.shape
        self.height = float(body.height)
        J = len(body)
        if q0 is None:
            self.q0 = np.broadcast_to(R.identity(), (self.n, J, 4))
        else:
            self.q0 = q0
        self._local: dict[int, Array] = {}
        self._global: dict[int, Array] = {}
        self._pos: dict[int, Array] = {}
        self.cache: dict[Any, Any] = {}
        self._weights: Array | None = None
        #: per criterion (by id, the criterion kept alive beside): outcome columns as Python lists
        self.rows: dict[int, tuple] = {}
        self._build_steps()

    def __len__(self) -> int:
        return self.T

    # -- sampling -----------------------------------------------------------------
    def _build_steps(self) -> None:
        """Per joint: the step table of every movement (orientation before and after each step)."""
        body = self.body
        per: dict[int, list] = {}
        fns: dict[Any, int] = {}
        cos, sin = math.cos, math.sin
        q0 = self.q0
        for r, mv in enumerate(self.movements):
            for joint, seq in mv.tracks:
                if not seq:
                    continue
                j = body.index(joint)
                before = tuple(float(x) for x in q0[r, j])
                rows = per.setdefault(j, [])
                clock = 0.0
                k = 0
                for s in seq:
                    m = s.movement
                    start = clock + s.delay
                    clock = start + m.duration
                    n = m.axis
                    n0, n1, n2 = float(n[0]), float(n[1]), float(n[2])
                    ha = m.angle / 2
                    c, sn = cos(ha), sin(ha)
                    after = R.qmul_parts(before, (c, sn * n0, sn * n1, sn * n2))
                    bn = R.qmul_parts(before, (0.0, n0, n1, n2))
                    rows.append((r, k, start, clock, m.duration, 0.5 * m.angle, fns.setdefault(m.interp, len(fns)),
                                 before, bn, after))
                    before = after
                    k += 1
        self._steps = per
        self._fns = tuple(fns)

    def sample_all(self) -> None:
        """Local orientations of every joint some movement of the group turns."""
        for j in self._steps:
            self.local(j)

    def local(self, joint: str | int) -> Array:
        """Orientations relative to the parent, ``(N, T, 4)`` or ``(N, 1, 4)`` when no movement turns the joint."""
        j = joint if isinstance(joint, int) else self.body.index(joint)
        q = self._local.get(j)
        if q is not None:
            return q
        base = self.q0[:, j][:, None, :]
        steps = self._steps.get(j)
        if not steps:
            self._local[j] = base
            return base
        n, T = self.n, self.T
        S = 1 + max(s[1] for s in steps)
        rr = np.fromiter((s[0] for s in steps), dtype=np.int64, count=len(steps))
        kk = np.fromiter((s[1] for s in steps), dtype=np.int64, count=len(steps))
        starts = np.full((n, S), np.inf)
        starts[rr, kk] = [s[2] for s in steps]
        ends = np.zeros((n, S))
        ends[rr, kk] = [s[3] for s in steps]
        durs = np.ones((n, S))
        durs[rr, kk] = [s[4] for s in steps]
        halves = np.zeros((n, S))
        halves[rr, kk] = [s[5] for s in steps]
        fid = np.zeros((n, S), dtype=np.int64)
        fid[rr, kk] = [s[6] for s in steps]
        before = np.zeros((n, S, 4))
        before[rr, kk] = [s[7] for s in steps]
        bn = np.zeros((n, S, 4))
        bn[rr, kk] = [s[8] for s in steps]
        after = np.zeros((n, S, 4))
        after[rr, kk] = [s[9] for s in steps]
        t = self.times
        # the last step started strictly before each sample (-1: none, the initial orientation holds)
        idx = (starts[:, None, :] < t[:, :, None]).sum(axis=-1) - 1
        out = np.empty((n, T, 4))
        out[:] = base
        sr, sk = np.nonzero(idx >= 0)
        ss = idx[sr, sk]
        out[sr, sk] = after[sr, ss]
        tt = t[sr, sk]
        inside = tt < ends[sr, ss]
        if inside.any():
            sr, sk, ss, tt = sr[inside], sk[inside], ss[inside], tt[inside]
            u = (tt - starts[sr, ss]) / durs[sr, ss]
            ids = fid[sr, ss]
            frac = np.empty_like(u)
            for k, fn in enumerate(self._fns):
                w = ids == k
                if w.all():
                    frac = fn(u)
                    break
                if w.any():
                    frac[w] = fn(u[w])
            h = halves[sr, ss] * frac
            out[sr, sk] = np.cos(h)[:, None] * before[sr, ss] + np.sin(h)[:, None] * bn[sr, ss]
        self._local[j] = out
        return out

    # -- forward kinematics ---------------------------------------------------------
    def orientation(self, joint: str | int) -> Array:
        """Body-frame orientations (Eq. 2.5), ``(N, T, 4)`` or ``(N, 1, 4)``."""
        i = joint if isinstance(joint, int) else self.body.index(joint)
        q = self._global.get(i)
        if q is not None:
            return q
        p = int(self.body.parents[i])
        lq = self.local(i)
        q = lq if p < 0 else qmul_t(self.orientation(p), lq)
        self._global[i] = q
        return q

    def position(self, joint: str | int) -> Array:
        """Body-frame positions (Eq. 2.4), metres, ``(N, T, 3)`` or ``(N, 1, 3)`` (or ``(3,)`` for the root)."""
        i = joint if isinstance(joint, int) else self.body.index(joint)
        v = self._pos.get(i)
        if v is not None:
            return v
        p = int(self.body.parents[i])
        if p < 0:
            v = self.body.root_position
        else:
            off = self.body.offsets[i]
            v = self.position(p) + (rotate_t(self.orientation(p), off) if np.any(off) else 0.0)
        self._pos[i] = v
        return v

    def positions_t(self, joint: str | int) -> Array:
        """Positions, always ``(N, T, 3)``."""
        return np.broadcast_to(self.position(joint), (self.n, self.T, 3))

    def direction(self, joint: str, child: str | None = None) -> Array:
        """Unit body-frame direction of the segment from ``joint`` to ``child``, ``(N, T, 3)``."""
        key = ("dir", joint, child)
        d = self.cache.get(key)
        if d is None:
            if child is None:
                kids = self.body.children(joint)
                if not kids:
                    raise ValueError(f"joint {joint!r} has no segment leaving it; name a child joint")
                child = kids[0]
            d = self.positions_t(child) - self.positions_t(joint)
            nn = np.linalg.norm(d, axis=-1, keepdims=True)
            d = d / np.where(nn < 1e-12, 1.0, nn)
            self.cache[key] = d
        return d

    rest_direction = Features.rest_direction

    def frame_orientation(self, joint: str, frame: str) -> Array:
        """``joint``'s orientation in ``"body"`` or ``"parent"`` frame, ``(N, T, 4)``."""
        if frame == "body":
            q = self.orientation(joint)
        elif frame == "parent":
            q = self.local(joint)
        else:
            raise ValueError(f"frame must be 'body' or 'parent', got {frame!r}")
        return np.broadcast_to(q, (self.n, self.T, 4))

    @property
    def weights(self) -> Array:
        """``(N, T)`` the time each sample stands for (as :class:`Features`)."""
        if self._weights is None:
            t = self.times
            if self.T > 1:
                mid = (t[:, 1:] + t[:, :-1]) / 2.0
                edges = np.concatenate([t[:, :1], mid, t[:, -1:]], axis=1)
                self._weights = np.diff(edges, axis=1)
            else:
                self._weights = np.ones((self.n, 1))
        return self._weights

    # -- criteria -------------------------------------------------------------------
    def evaluate(self, c: Criterion) -> tuple[Array, NDArray[np.bool_], Array]:
        """``(margin, state, value)``, each ``(N, T)``: :meth:`Criterion.evaluate` for every movement."""
        key = ("check", _key(c))
        hit = self.cache.get(key)
        if hit is not None:
            return hit
        if c.when is not None and not isinstance(c, (Speed, Oscillation)):
            held, score, _, _ = self.outcome(c)
            shape = (self.n, self.T)
            m = np.where(held, score, -np.abs(score) - 1e-9)
            hit = (np.broadcast_to(m[:, None], shape), np.broadcast_to(held[:, None], shape),
                   np.broadcast_to(score[:, None], shape))
        else:
            hit = self.raw(c)
        self.cache[key] = hit
        return hit

    def raw(self, c: Criterion) -> tuple[Array, NDArray[np.bool_], Array]:
        """Per-sample check ignoring ``when``: :meth:`Criterion._raw_check` for every movement."""
        key = ("raw", _key(c))
        hit = self.cache.get(key)
        if hit is not None:
            return hit
        shape = (self.n, self.T)
        if isinstance(c, AllOf):
            checks = [self.evaluate(p) for p in c.of]
            state = np.logical_and.reduce([k[1] for k in checks])
            count = np.sum([k[1] for k in checks], axis=0).astype(np.float64)
            hit = (np.where(state, 0.0, count - len(checks)), state, count)
        else:
            margin, value = self._margin(c)
            margin = np.broadcast_to(np.asarray(margin, dtype=np.float64), shape)
            value = np.broadcast_to(np.asarray(value, dtype=np.float64), shape)
            hit = (margin, schmitt_rows(margin, c.hysteresis), value)
        self.cache[key] = hit
        return hit

    def _margin(self, c: Criterion) -> tuple[Array, Array]:
        if isinstance(c, JointAngle):
            a = np.asarray(c.axis)
            if c.measure == "twist":
                v = twist_angle(self.frame_orientation(c.joint, c.frame), a)
            else:
                d = self.direction(c.joint)
                if c.frame == "parent":
                    p = self.body.parent(c.joint)
                    if p is not None:
                        po = self.orientation(p)
                        d = R.rotate(R.conjugate(po), d)
                r = self.rest_direction(c.joint)
                dp = d - (d @ a)[..., None] * a
                rp = r - (r @ a) * a
                ok = np.linalg.norm(dp, axis=-1) > math.sin(math.radians(15))
                v = np.arctan2(np.cross(rp, dp) @ a, dp @ rp)
                v = np.where(ok, v, np.nan)
            return np.minimum(v - c.lo, c.hi - v), v
        if isinstance(c, OrientationNear):
            tq = R.exp_map(np.asarray(c.target))
            q = self.frame_orientation(c.joint, c.frame)
            if c.ignore_twist:
                r = self.rest_direction(c.joint)
                d = R.rotate(q, r) if c.frame == "parent" else self.direction(c.joint)
                want = R.rotate(tq, r)
                dist = np.arccos(np.clip(d @ want, -1.0, 1.0))
            else:
                dist = R.angle_between(q, tq)
            return c.tol - dist, dist
        if isinstance(c, SegmentDirection):
            d = self.direction(c.joint, c.child)
            ang = np.arccos(np.clip(d @ np.asarray(c.direction), -1.0, 1.0))
            return c.cone - ang, ang
        if isinstance(c, Relation):
            d = self.positions_t(c.a) - self.positions_t(c.b)
            if c.frame == "root":
                d = R.rotate(R.conjugate(self.orientation(self.body.root)), d)
            if c.along == "distance":
                v = np.linalg.norm(d, axis=-1) / self.height
            else:
                v = (d @ _along_vec(c)) / self.height
            if c.min is not None and c.max is not None:
                m = np.minimum(v - c.min, c.max - v)
            elif c.min is not None:
                m = v - c.min
            else:
                m = c.max - v
            return m, v
        if isinstance(c, AnyOf):
            checks = [self.evaluate(p) for p in c.of]
            m = np.max([np.where(k[1], np.maximum(k[0], 0.0), np.minimum(k[0], -1e-12)) for k in checks], axis=0)
            return m, np.sum([k[1] for k in checks], axis=0).astype(float)
        if isinstance(c, Not):
            k = self.evaluate(c.of)
            return np.where(k[1], -np.maximum(k[0], 1e-12), np.maximum(-k[0], 0.0)), k[2]
        if isinstance(c, Speed):
            margins, durs = np.empty(self.n), np.empty(self.n)
            for r, mv in enumerate(self.movements):
                margins[r], durs[r], _ = c.measure(RowView(self.body, mv))
            return margins[:, None], durs[:, None]
        if isinstance(c, Oscillation):
            n = self.oscillation(c)[0].astype(np.float64)
            return (n - c.min_reversals)[:, None], n[:, None]
        raise TypeError(f"batched classification does not know criterion kind {c.kind!r}")

    def oscillation(self, c: Oscillation) -> tuple[NDArray[np.int64], Array]:
        """``(reversals (N,), largest swing (N,))``: :meth:`Oscillation.count` for every movement."""
        key = ("osc", _key(c))
        hit = self.cache.get(key)
        if hit is not None:
            return hit
        d = self.positions_t(c.joint) - self.positions_t(c.relative_to)
        x = (d @ _along_vec(c)) / self.height
        counts = np.zeros(self.n, dtype=np.int64)
        swings = np.zeros(self.n)
        if c.during is not None:
            gate = np.broadcast_to(self.evaluate(c.during)[1], (self.n, self.T))
            for r in np.nonzero(gate.sum(axis=1) >= 3)[0]:
                counts[r], swings[r] = _reversals(x[r][gate[r]], c.amplitude)
        else:
            for r in range(self.n):
                counts[r], swings[r] = _reversals(x[r], c.amplitude)
        hit = self.cache[key] = (counts, swings)
        return hit

    def outcome(self, c: Criterion, default_when: str = "reach") -> tuple[NDArray[np.bool_], Array, Array, NDArray[np.int64]]:
        """``(held, score, at, decisive sample)``, each ``(N,)``: :meth:`Criterion.outcome` for every movement.

        ``at`` is NaN where the one-movement outcome has none (speed, oscillation).
        """
        key = ("outcome", _key(c), default_when)
        hit = self.cache.get(key)
        if hit is not None:
            return hit
        n = self.n
        if isinstance(c, Speed):
            score = np.empty(n)
            for r, mv in enumerate(self.movements):
                score[r] = c.measure(RowView(self.body, mv))[0]
            hit = (score >= 0, score, np.full(n, np.nan), np.zeros(n, dtype=np.int64))
        elif isinstance(c, Oscillation):
            counts = self.oscillation(c)[0]
            hit = (counts >= c.min_reversals, (counts - c.min_reversals).astype(np.float64), np.full(n, np.nan),
                   np.zeros(n, dtype=np.int64))
        else:
            hit = self._quantify(c, self.raw(c), c.when or default_when)
        self.cache[key] = hit
        return hit

    def _quantify(self, c: Criterion, chk: tuple, when: str) -> tuple:
        margin, st, _ = chk
        t = self.times
        n, T = st.shape
        rows = np.arange(n)
        best = np.argmax(np.nan_to_num(margin, nan=-np.inf), axis=1)
        if when == "end":
            i = np.full(n, T - 1)
            held = st[:, T - 1].copy()
            return held, margin[rows, i], t[rows, i], i
        if when == "always":
            bad = ~st
            anyb = bad.any(axis=1)
            i = np.where(anyb, np.argmax(bad, axis=1), best)
            return ~anyb, margin[rows, i], t[rows, i], i
        if when == "some":
            ok = st.any(axis=1)
            i = np.where(ok, np.argmax(st, axis=1), best)
            return ok, margin[rows, i], t[rows, i], i
        if when == "hold":
            w = self.weights
            held = np.zeros(n, dtype=bool)
            score = np.empty(n)
            i = best.copy()
            for r in range(n):
                s = st[r]
                share = float(np.sum(w[r][s]) / max(np.sum(w[r]), 1e-12)) if T > 1 else float(s[0])
                anys = bool(s.any())
                held[r] = share >= c.fraction - 1e-12 and anys
                score[r] = share
                if anys:
                    i[r] = int(np.argmax(s))
            return held, score, t[rows, i], i
        # reach: the longest run entered after the first sample (first of equals)
        held = np.zeros(n, dtype=bool)
        i = best.copy()
        score = margin[rows, best].astype(np.float64)
        if T < 2:
            return held, score, t[rows, i], i
        entered = st[:, 1:] & ~st[:, :-1]  # run starts a = 1..T-1
        some = entered.any(axis=1)
        if some.any():
            pos = np.where(st, T, np.arange(T))
            nxt = np.minimum.accumulate(pos[:, ::-1], axis=1)[:, ::-1]  # first index >= k outside, or T
            mid = 0.5 * (t[:, :-1] + t[:, 1:])  # mid[k] = between samples k and k + 1
            b = nxt[:, 1:]
            hi = np.where(b == T, np.inf, np.take_along_axis(mid, np.clip(b - 1, 0, T - 2), axis=1))
            length = np.where(entered, hi - mid, -np.inf)
            k = np.argmax(length, axis=1)
            best_len = length[rows, k]
            bb = b[rows, k]
            ok = best_len >= c.seconds - 1e-9
            held = np.where(some, ok, False)
            i = np.where(some, bb - 1, best)
            score = np.where(some, np.where(np.isfinite(best_len), best_len, 1e9), score)
        return held, score, t[rows, i], i


def path_local(movement: Any, body: Body, t: Array, initial: Any) -> Array:
    """Local orientations ``(4, J, T)`` of a movement with curved paths, as :func:`motive.kinematics.sample` computes them.

    (A waypoint path builds its spline once by itself: :class:`motive.paths.Waypoints`.)
    """
    from .. import kinematics as K  # noqa: PLC0415

    q0 = K._initial_local(body, initial)
    J, T = len(body), t.shape[0]
    lq = np.empty((4, J, T))
    lq[:] = q0.T[:, :, None]
    if not T or not any(seq for _, seq in movement.tracks):
        return lq
    tab = K._step_table(movement, body, q0)
    ids = K._step_ids(tab, t)
    runs = K._path_runs(tab, ids)
    for lo, hi in K._chunks(T):
        K._local_chunk(tab, t[lo:hi], ids[:, lo:hi], lq[:, :, lo:hi], runs, lo)
    return lq


def trajectory_group(times: Array, body: Body, movements: list, locals_: list[Array]) -> Group:
    """A :class:`Group` of movements sampled by :func:`path_local`: forward kinematics as :func:`motive.kinematics.sample`."""
    from .. import kinematics as K  # noqa: PLC0415

    n, T = times.shape
    lq = np.concatenate(locals_, axis=2)  # (4, J, n T)
    g, p = K._fk_soa(body, lq, None)
    g[:, 0] = lq[:, 0]
    grp = Group(times, body, [], None)
    grp.movements = movements
    for j in range(len(body)):
        grp._local[j] = lq[:, j].T.reshape(n, T, 4)
        grp._global[j] = g[:, j].T.reshape(n, T, 4)
        grp._pos[j] = p[:, j].T.reshape(n, T, 3)
    return grp
