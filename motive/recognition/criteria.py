"""Classification criteria: what must hold of a movement applied to a body.

A criterion is a small immutable value that converts to and from plain data
(:meth:`Criterion.to_dict`, :func:`criterion_from_dict`); the movement
library stores a class's criteria as a JSON array of such tables.

Evaluation has two layers.

1. **Per sample.** :meth:`Criterion.evaluate` returns, for every sample time
   of a :class:`~motive.recognition.features.Features`, a *margin* (how far
   inside the criterion the sample is, in the criterion's unit: radians or
   body heights; positive or zero inside) and a boolean *state*. The state
   has hysteresis: once inside, a sample stays inside until the margin drops
   below ``-hysteresis``, so a value hovering on the boundary does not
   flicker in and out.
2. **Over time.** A criterion's ``when`` turns the states into one verdict:

   ``"end"``      the last sample (the final pose) is inside;
   ``"always"``   every sample is inside;
   ``"some"``     some sample is inside;
   ``"hold"``     inside for at least ``fraction`` of the movement's time;
   ``"reach"``    (the default) the movement *moves the body into* the
                  criterion: a run of inside samples that begins after the
                  first sample and lasts at least ``seconds`` or continues to
                  the end (the final pose is held after a movement ends, so a
                  run that reaches the end lasts indefinitely). This is the
                  reference's "movements are only members of this class when
                  they move the limb into a state meeting the class criteria".

   :class:`AllOf` combines its parts *per sample* (all inside at the same
   time) before its own ``when`` applies; a part with its own ``when`` is
   reduced to a constant first.

Kinds (``kind`` in the plain data):

``angle``      :class:`JointAngle` -- a joint's rotation about an axis within ``[lo, hi]``
``near``       :class:`OrientationNear` -- a joint's orientation within ``tol`` of a target
``direction``  :class:`SegmentDirection` -- a segment inside a cone around a direction
``relation``   :class:`Relation` -- a body-size normalised offset between two joints
``speed``      :class:`Speed` -- duration / peak angular speed (the adverbs "slowly", "quickly")
``returns``    :class:`Returns` -- a body-size normalised offset that ends where it began
``all``, ``any``, ``not`` -- combinations.

Units: radians, seconds; distances as fractions of the body's height.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields
from functools import lru_cache
from typing import Any, ClassVar, Mapping, Sequence

import numpy as np
from numpy.typing import NDArray

from .._lazy import Lazy
from .._text import plural
from .. import rotation as R
from .features import Features, twist_angle

__all__ = [
    "Criterion", "Check", "Outcome", "JointAngle", "OrientationNear", "SegmentDirection", "Relation",
    "Speed", "AllOf", "AnyOf", "Not", "criterion_from_dict", "WHENS", "schmitt", "schmitt_rows",
    "relation_checks", "run_bounds", "StatePlan",
]

Array = NDArray[np.float64]
WHENS = ("end", "always", "some", "hold", "reach")
_AXES = {"x": (1.0, 0.0, 0.0), "y": (0.0, 1.0, 0.0), "z": (0.0, 0.0, 1.0),
         "-x": (-1.0, 0.0, 0.0), "-y": (0.0, -1.0, 0.0), "-z": (0.0, 0.0, -1.0)}
#: The horizontal diagonals ("x-z": the unit vector halfway between x and -z), so that sided
#: definitions can say "further out than ahead" as ``"{out}-z"``.
_AXES.update({f"{a}{b}": tuple(float(v) for v in (np.asarray(_AXES[a]) + np.asarray(_AXES[b.lstrip("+")])) / math.sqrt(2.0))
              for a in ("x", "-x") for b in ("+z", "-z")})


def _vec(v: Any, what: str) -> tuple[float, float, float]:
    if isinstance(v, str):
        if v not in _AXES:
            raise ValueError(f"{what}: unknown axis {v!r}; use x, y, z, -x, -y, -z, a diagonal such as x-z, or [x, y, z]")
        return _AXES[v]
    a = np.asarray(v, dtype=np.float64).ravel()
    if a.shape != (3,) or not np.all(np.isfinite(a)) or np.linalg.norm(a) < 1e-12:
        raise ValueError(f"{what}: expected a non-zero [x, y, z], got {v!r}")
    a = a / np.linalg.norm(a)
    return (float(a[0]), float(a[1]), float(a[2]))


def schmitt(margin: Array, hysteresis: float, starts: NDArray[np.int64] | None = None) -> NDArray[np.bool_]:
    """States with hysteresis: enter at ``margin >= 0``, leave at ``margin < -hysteresis``.

    Vectorised: each sample takes the state of the last decisive sample
    (entering or leaving) at or before it; samples between the thresholds
    before any decisive one start outside. NaN margins are outside.
    ``starts`` (ascending sample indices, the first 0): where each of several
    movements laid end to end begins; each starts outside afresh, as it would alone.
    """
    m = np.asarray(margin, dtype=np.float64)
    on = m >= 0.0
    if hysteresis <= 0.0 or m.size == 0:
        return on
    decisive = on | ~(m >= -hysteresis)
    idx = np.where(decisive, np.arange(m.size), -1)
    np.maximum.accumulate(idx, out=idx)
    if starts is not None and len(starts) > 1:
        first = np.zeros(m.size, dtype=np.int64)
        first[starts[1:]] = np.diff(starts)
        np.cumsum(first, out=first)  # the start of each sample's movement
        return on[np.maximum(idx, 0)] & (idx >= first)
    return np.where(idx >= 0, on[np.maximum(idx, 0)], False)


def _key(c: Any) -> str:
    """A stable key of a criterion's content: equal criteria in different classes share their results."""
    k = c.__dict__.get("_ckey")
    if k is None:
        import json  # noqa: PLC0415

        k = json.dumps(c.to_dict(), sort_keys=True)
        object.__setattr__(c, "_ckey", k)
    return k


@dataclass(frozen=True)
class Check:
    """Per-sample result of a criterion: ``margin`` and ``state``, each ``(T,)``; ``unit`` of the margin."""

    margin: Array
    state: NDArray[np.bool_]
    value: Array
    unit: str = ""


@dataclass
class Outcome:
    """The verdict of a criterion over a movement, with what it is based on.

    Attributes
    ----------
    held : bool
    criterion : Criterion
    detail : str
        One line: the measured value against the requirement.
    score : float
        How well it held: the margin (criterion units) at the decisive sample,
        or for time quantifiers the time (s) or fraction inside.
    at : float or None
        The decisive sample time (seconds).
    parts : list of Outcome
        For combinations, the parts at the decisive sample.
    """

    held: bool
    criterion: "Criterion"
    detail: Any = Lazy(empty=str)  # the line, or a function that formats it (on first read)
    score: float = 0.0
    at: float | None = None
    parts: Any = Lazy(empty=list)  # the parts, or a function that evaluates them (on first read)

    def __post_init__(self) -> None:
        # a plain bool (comparisons of numpy scalars give numpy bools, which json cannot write)
        self.held = bool(self.held)

    def to_dict(self) -> dict[str, Any]:
        d: dict[str, Any] = {"held": self.held, "criterion": self.criterion.label(), "detail": self.detail,
                             "score": round(float(self.score), 4)}
        if self.at is not None:
            d["at"] = round(float(self.at), 4)
        if self.parts:
            d["parts"] = [p.to_dict() for p in self.parts]
        return d

    def lines(self, indent: str = "") -> list[str]:
        """Readable lines (``+`` held, ``-`` failed)."""
        out = [f"{indent}{'+' if self.held else '-'} {self.detail}"]
        for p in self.parts:
            out.extend(p.lines(indent + "    "))
        return out


_NONE = np.zeros(0, dtype=np.int64)


def run_bounds(state: NDArray[np.bool_]) -> tuple[NDArray[np.int64], NDArray[np.int64]]:
    """Half-open index runs ``[a, b)`` where ``state`` is true, as two arrays (starts, ends)."""
    s = np.asarray(state, dtype=bool)
    if s.size == 0 or not s.any():
        return _NONE, _NONE
    ch = np.flatnonzero(s[1:] != s[:-1]) + 1
    up = s[ch]
    starts, ends = ch[up], ch[~up]
    if s[0]:
        starts = np.concatenate([[0], starts])
    if s[-1]:
        ends = np.concatenate([ends, [s.size]])
    return starts.astype(np.int64, copy=False), ends.astype(np.int64, copy=False)


def _runs(state: NDArray[np.bool_]) -> list[tuple[int, int]]:
    """``[(i, j), ...]`` half-open index runs where ``state`` is true."""
    a, b = run_bounds(state)
    return list(zip(a.tolist(), b.tolist()))


class Criterion:
    """Base class. Subclasses are frozen dataclasses with ``when``, ``seconds``,
    ``fraction`` and ``hysteresis`` fields and implement :meth:`_evaluate`."""

    kind: ClassVar[str] = ""
    when: str | None
    seconds: float
    fraction: float
    hysteresis: float

    # -- plain data ---------------------------------------------------------------
    def to_dict(self) -> dict[str, Any]:
        """Plain data (JSON/TOML-able) that :func:`criterion_from_dict` reads back; defaults are left out."""
        out: dict[str, Any] = {"kind": self.kind}
        for f in fields(self):  # type: ignore[arg-type]
            v = getattr(self, f.name)
            if v == f.default or (v is None and f.default is None):
                continue
            if isinstance(v, Criterion):
                v = v.to_dict()
            elif isinstance(v, tuple) and v and isinstance(v[0], Criterion):
                v = [c.to_dict() for c in v]
            elif isinstance(v, tuple):
                v = list(v)
            out[f.name] = v
        return out

    def label(self) -> str:
        """A short description of the requirement."""
        return self.kind

    def _check_common(self) -> None:
        if self.when is not None and self.when not in WHENS:
            raise ValueError(f"{self.kind}: when must be one of {', '.join(WHENS)}, got {self.when!r}")
        for n in ("seconds", "fraction", "hysteresis"):
            v = getattr(self, n)
            if not isinstance(v, (int, float)) or not math.isfinite(v) or v < 0:
                raise ValueError(f"{self.kind}: {n} must be a number >= 0, got {v!r}")
        if self.fraction > 1:
            raise ValueError(f"{self.kind}: fraction must be in [0, 1], got {self.fraction!r}")

    # -- evaluation -----------------------------------------------------------------
    def _evaluate(self, f: Features) -> tuple[Array, Array, str]:  # pragma: no cover - abstract
        """``(margin (T,), value (T,), unit)``."""
        raise NotImplementedError

    def evaluate(self, f: Features) -> Check:
        """Per-sample margins and states (with hysteresis); a criterion with its own ``when`` is constant."""
        key = ("check", _key(self))
        c = f.cache.get(key)
        if c is not None:
            return c
        if self.when is not None and not isinstance(self, Speed):
            o = self.outcome(f)
            T = len(f)
            c = Check(np.full(T, o.score if o.held else -abs(o.score) - 1e-9), np.full(T, o.held),
                      np.full(T, o.score))
        else:
            c = self._raw_check(f)
        f.cache[key] = c
        return c

    def describe_at(self, f: Features, i: int) -> str:
        """The value at sample ``i`` against the requirement, one line."""
        c = self._raw_check(f)
        return f"{self.label()}: {_fmt(c.value[i], c.unit)}"

    def outcome(self, f: Features, default_when: str = "reach") -> Outcome:
        """The verdict over the whole movement under ``when`` (or ``default_when``)."""
        key = ("outcome", _key(self), default_when)
        o = f.cache.get(key)
        if o is not None:
            return o
        when = self.when or default_when
        chk = self._raw_check(f)
        o = self._quantify(f, chk, when)
        f.cache[key] = o
        return o

    def _raw_check(self, f: Features) -> Check:
        """Per-sample check ignoring ``when`` (cached)."""
        key = ("raw", _key(self))
        c = f.cache.get(key)
        if c is None:
            margin, value, unit = self._evaluate(f)
            T = len(f)
            if np.ndim(margin) != 1 or len(margin) != T:
                margin = np.broadcast_to(np.asarray(margin, dtype=np.float64), (T,))
            if np.ndim(value) != 1 or len(value) != T:
                value = np.broadcast_to(np.asarray(value, dtype=np.float64), (T,))
            c = f.cache[key] = Check(margin, schmitt(margin, self.hysteresis, getattr(f, "starts", None)), value, unit)
        return c

    def _quantify(self, f: Features, chk: Check, when: str) -> Outcome:
        st, t = chk.state, f.times
        T = st.size
        if T == 0:
            return Outcome(False, self, lambda: f"{self.label()}: no samples")
        best = int(np.argmax(np.nan_to_num(chk.margin, nan=-np.inf)))
        if when == "end":
            i = T - 1
            return Outcome(bool(st[i]), self, lambda: f"{self.describe_at(f, i)} at the end", float(chk.margin[i]), float(t[i]))
        if when == "always":
            bad = np.nonzero(~st)[0]
            i = int(bad[0]) if bad.size else best
            ok = bad.size == 0
            return Outcome(ok, self, lambda: f"{self.describe_at(f, i)} {'throughout' if ok else f'at {t[i]:.2f} s (needed throughout)'}",
                           float(chk.margin[i]), float(t[i]))
        if when == "some":
            ok = bool(st.any())
            i = int(np.argmax(st)) if ok else best
            return Outcome(ok, self, lambda: f"{self.describe_at(f, i)} at {t[i]:.2f} s{'' if ok else ' (best; needed at some time)'}",
                           float(chk.margin[i]), float(t[i]))
        if when == "hold":
            share = float(np.sum(f.weights[st]) / max(np.sum(f.weights), 1e-12)) if T > 1 else float(st[0])
            ok = share >= self.fraction - 1e-12 and bool(st.any())
            i = int(np.argmax(st)) if st.any() else best
            return Outcome(ok, self, lambda: f"{self.describe_at(f, i)}; inside {share:.0%} of the time (need {self.fraction:.0%})",
                           share, float(t[i]))
        # reach: a run entered after the first sample, long enough or lasting to the end
        runs = _runs(st)
        best_run, best_len = None, -1.0
        for a, b in runs:
            if a == 0:
                continue
            lo = 0.5 * (t[a - 1] + t[a])
            hi = math.inf if b == T else 0.5 * (t[b - 1] + t[b])
            length = hi - lo
            if length > best_len:
                best_run, best_len = (a, b), length
        if best_run is None:
            started = bool(runs and runs[0][0] == 0)
            why = "already inside at the start and never re-entered" if started else "never inside"
            return Outcome(False, self, lambda: f"{self.describe_at(f, best)} at {t[best]:.2f} s (best); {why}",
                           float(chk.margin[best]), float(t[best]))
        a, b = best_run
        ok = best_len >= self.seconds - 1e-9
        i = b - 1
        span = "to the end" if math.isinf(best_len) else f"for {best_len:.2f} s"
        need = "" if ok else f" (need {self.seconds:.2f} s)"
        return Outcome(ok, self, lambda: f"{self.describe_at(f, i)}; reached at {t[a]:.2f} s and held {span}{need}",
                       best_len if math.isfinite(best_len) else 1e9, float(t[i]))


def _along_vec(c: Any) -> Array:
    v = c.__dict__.get("_along")
    if v is None:
        v = np.asarray(_vec(c.along, "along"))
        object.__setattr__(c, "_along", v)
    return v


def _fmt(v: float, unit: str) -> str:
    if not np.isfinite(v):
        return "undefined"
    if unit == "rad":
        return f"{v:.3f} rad ({math.degrees(v):.0f} deg)"
    if unit == "h":
        return f"{v:+.3f} h"
    if unit:
        return f"{v:.3g} {unit}"
    return f"{v:.3g}"


def _common_kw(d: Mapping[str, Any]) -> dict[str, Any]:
    return {k: d[k] for k in ("when", "seconds", "fraction", "hysteresis") if k in d}


# ---------------------------------------------------------------------------
# joint orientation


@dataclass(frozen=True)
class JointAngle(Criterion):
    """A joint's orientation *about an axis* within ``[lo, hi]`` radians.

    ``measure="twist"`` (default): the angle of the twist component of the
    joint's orientation about ``axis`` (swing-twist decomposition, see
    :func:`~motive.recognition.features.twist_angle`), signed by the right-hand
    rule about ``axis``, in ``(-pi, pi]``. With ``axis = -x`` on a shoulder this
    is its flexion: 0 hanging, pi/2 ahead, pi straight up.

    ``measure="swing"``: the angle by which the segment leaving the joint has
    turned about ``axis`` from its rest direction, measured in the plane
    perpendicular to ``axis`` (both directions projected onto that plane);
    undefined (the criterion fails) when the segment lies within 15 degrees
    of the axis.

    ``frame``: ``"parent"`` (default, the joint's local orientation) or
    ``"body"`` (its orientation in the body frame).
    """

    joint: str
    axis: tuple[float, float, float]
    lo: float
    hi: float
    frame: str = "parent"
    measure: str = "twist"
    when: str | None = None
    seconds: float = 0.0
    fraction: float = 0.0
    hysteresis: float = 0.0
    kind: ClassVar[str] = "angle"

    def __post_init__(self) -> None:
        object.__setattr__(self, "axis", _vec(self.axis, "angle.axis"))
        if not (math.isfinite(self.lo) and math.isfinite(self.hi)) or self.lo > self.hi:
            raise ValueError(f"angle: need finite lo <= hi, got [{self.lo!r}, {self.hi!r}]")
        if self.frame not in ("parent", "body"):
            raise ValueError(f"angle: frame must be 'parent' or 'body', got {self.frame!r}")
        if self.measure not in ("twist", "swing"):
            raise ValueError(f"angle: measure must be 'twist' or 'swing', got {self.measure!r}")
        self._check_common()

    def label(self) -> str:
        return (f"{self.joint} {self.measure} about {_axis_text(self.axis)} ({self.frame} frame) in "
                f"[{self.lo:.3f}, {self.hi:.3f}] rad")

    def _evaluate(self, f: Features) -> tuple[Array, Array, str]:
        if self.measure == "twist":
            v = twist_angle(f.frame_orientation(self.joint, self.frame), self.axis)
        else:
            a = np.asarray(self.axis)
            d = f.direction(self.joint)
            if self.frame == "parent":
                p = f.body.parent(self.joint)
                if p is not None:
                    po = f.orientation(p)
                    d = R.rotate(R.conjugate(po), d)
            r = f.rest_direction(self.joint)
            dp = d - (d @ a)[:, None] * a
            rp = r - (r @ a) * a
            ok = np.linalg.norm(dp, axis=-1) > math.sin(math.radians(15))
            v = np.arctan2(np.cross(rp, dp) @ a, dp @ rp)
            v = np.where(ok, v, np.nan)
        return np.minimum(v - self.lo, self.hi - v), v, "rad"


def _axis_text(a: Sequence[float]) -> str:
    """An axis's name (``"x"``, ``"-z"``, ``"x-z"``) when it is one of :data:`_AXES`, else its rounded components."""
    return _axis_name(tuple(float(x) for x in a))


@lru_cache(maxsize=None)  # a criterion's axes are few, and its labels are built for every explanation
def _axis_name(key: tuple[float, ...]) -> str:
    return next((k for k, v in _AXES.items() if np.allclose(key, v)), "(" + ", ".join(f"{x:.2f}" for x in key) + ")")


@dataclass(frozen=True)
class OrientationNear(Criterion):
    """A joint's orientation about x, y and z within ``tol`` radians of ``target``.

    ``target`` is a rotation vector ``(rx, ry, rz)`` (radians about the
    frame's x, y, z axes; for a single non-zero component, the rotation by that
    angle about that axis -- the reference's "within a small threshold of
    pi, 0 and 0" is ``target = [pi, 0, 0]``). The distance is the geodesic
    angle between the two orientations (:func:`motive.rotation.angle_between`),
    or with ``ignore_twist`` the angle between the directions into which they
    turn the segment leaving the joint (its roll about itself ignored).
    ``frame`` is ``"body"`` (default) or ``"parent"``.
    """

    joint: str
    target: tuple[float, float, float]
    tol: float
    frame: str = "body"
    ignore_twist: bool = False
    when: str | None = None
    seconds: float = 0.0
    fraction: float = 0.0
    hysteresis: float = 0.0
    kind: ClassVar[str] = "near"

    def __post_init__(self) -> None:
        t = np.asarray(self.target, dtype=np.float64).ravel()
        if t.shape != (3,) or not np.all(np.isfinite(t)):
            raise ValueError(f"near: target must be [rx, ry, rz] radians, got {self.target!r}")
        object.__setattr__(self, "target", tuple(float(x) for x in t))
        if not math.isfinite(self.tol) or self.tol <= 0:
            raise ValueError(f"near: tol must be > 0, got {self.tol!r}")
        if self.frame not in ("parent", "body"):
            raise ValueError(f"near: frame must be 'parent' or 'body', got {self.frame!r}")
        self._check_common()

    def label(self) -> str:
        return (f"{self.joint} orientation ({self.frame} frame) within {self.tol:.3f} rad of "
                f"[{', '.join(f'{x:.3f}' for x in self.target)}]{' ignoring twist' if self.ignore_twist else ''}")

    def _evaluate(self, f: Features) -> tuple[Array, Array, str]:
        tq = R.exp_map(np.asarray(self.target))
        q = f.frame_orientation(self.joint, self.frame)
        if self.ignore_twist:
            r = f.rest_direction(self.joint)
            if self.frame == "parent":
                d = R.rotate(q, r)
            else:
                d = f.direction(self.joint)
            want = R.rotate(tq, r)
            dist = np.arccos(np.clip(d @ want, -1.0, 1.0))
        else:
            dist = R.angle_between(q, tq)
        return self.tol - dist, dist, "rad"


@dataclass(frozen=True)
class SegmentDirection(Criterion):
    """The segment from ``joint`` to ``child`` (default its first child) points
    within ``cone`` radians of ``direction`` (a body-frame vector or axis name)."""

    joint: str
    direction: tuple[float, float, float]
    cone: float
    child: str | None = None
    when: str | None = None
    seconds: float = 0.0
    fraction: float = 0.0
    hysteresis: float = 0.0
    kind: ClassVar[str] = "direction"

    def __post_init__(self) -> None:
        object.__setattr__(self, "direction", _vec(self.direction, "direction.direction"))
        if not math.isfinite(self.cone) or not 0 < self.cone <= math.pi:
            raise ValueError(f"direction: cone must be in (0, pi], got {self.cone!r}")
        self._check_common()

    def label(self) -> str:
        seg = f"{self.joint}->{self.child}" if self.child else self.joint
        return f"segment {seg} within {math.degrees(self.cone):.0f} deg of {_axis_text(self.direction)}"

    def _evaluate(self, f: Features) -> tuple[Array, Array, str]:
        d = f.direction(self.joint, self.child)
        ang = np.arccos(np.clip(d @ np.asarray(self.direction), -1.0, 1.0))
        return self.cone - ang, ang, "rad"


def _named(along: Any, what: str) -> Any:
    """``along`` as the name of the axis it is (``"y"``), else as its unit vector; ``what`` names it in errors."""
    v = _vec(along, what)
    named = [k for k, x in _AXES.items() if x == v]
    return named[0] if named else v


@dataclass(frozen=True)
class Relation(Criterion):
    """An offset between two body points, normalised by the body's height.

    ``value = (position(a) - position(b)) . along / height`` (``along`` a
    body-frame axis name or vector), or with ``along="distance"`` the distance
    ``|a - b| / height``. Inside when ``min <= value <= max`` (either may be
    omitted). "The right wrist above the head" is ``a = right_wrist``,
    ``b = head``, ``along = y``, ``min = 0``; "hands apart" is
    ``along = distance``, ``min = 0.3``.
    With ``frame = "root"`` the offset is first expressed in the base joint's
    frame (which turns with the whole body, e.g. a captured walker's heading).
    """

    a: str
    b: str
    along: Any = "y"
    min: float | None = None
    max: float | None = None
    frame: str = "body"
    when: str | None = None
    seconds: float = 0.0
    fraction: float = 0.0
    hysteresis: float = 0.0
    kind: ClassVar[str] = "relation"

    def __post_init__(self) -> None:
        if self.along != "distance":
            object.__setattr__(self, "along", _named(self.along, "relation.along"))
        if self.min is None and self.max is None:
            raise ValueError("relation: give min, max or both (fractions of the body height)")
        if self.frame not in ("body", "root"):
            raise ValueError(f"relation: frame must be 'body' or 'root', got {self.frame!r}")
        self._check_common()

    def label(self) -> str:
        what = "distance" if self.along == "distance" else f"offset along {_axis_text(_vec(self.along, 'along'))}"
        bounds = " and ".join(x for x in (f">= {self.min:g}" if self.min is not None else "",
                                           f"<= {self.max:g}" if self.max is not None else "") if x)
        return f"{self.a} - {self.b} {what} {bounds} h"

    def _evaluate(self, f: Features) -> tuple[Array, Array, str]:
        d = f.positions_t(self.a) - f.positions_t(self.b)
        if self.frame == "root":
            d = R.rotate(R.conjugate(f.orientation(f.body.root)), d)
        if self.along == "distance":
            v = np.linalg.norm(d, axis=-1) / f.height
        else:
            v = (d @ _along_vec(self)) / f.height
        if self.min is not None and self.max is not None:
            m = np.minimum(v - self.min, self.max - v)
        elif self.min is not None:
            m = v - self.min
        else:
            m = self.max - v
        return m, v, "h"


class _RelationPlan:
    """What :func:`relation_checks` needs of a list of distinct body-frame relations, worked out once."""

    def __init__(self, rels: list["Relation"]):
        self.keys = [_key(r) for r in rels]
        #: ``(a, b) -> [(row, along vector or None for the distance)]``: each offset is taken once
        self.pairs: dict[tuple[str, str], list[tuple[int, Array | None]]] = {}
        for k, r in enumerate(rels):
            self.pairs.setdefault((r.a, r.b), []).append((k, None if r.along == "distance" else _along_vec(r)))
        self.lo = np.array([-np.inf if r.min is None else r.min for r in rels])[:, None]
        self.hi = np.array([np.inf if r.max is None else r.max for r in rels])[:, None]
        self.hyst = np.array([r.hysteresis for r in rels], dtype=np.float64)


_PLANS: dict[tuple, _RelationPlan] = {}


def relation_checks(relations: Sequence["Relation"], f: Features) -> None:
    """The per-sample checks of many relations at once, into ``f``'s cache (what :meth:`Criterion.evaluate`
    of each then finds): the same margins, values and states as one at a time, in a few array operations
    over ``(relations, samples)`` instead of a few per relation. Relations in the root frame, and those
    already in the cache, are left alone."""
    ids = tuple(id(r) for r in relations)
    plan = _PLANS.get(ids)
    if plan is None:
        todo: dict[str, Relation] = {}
        for r in relations:
            if r.frame == "body":
                todo.setdefault(_key(r), r)
        if len(_PLANS) > 256:
            _PLANS.clear()
        plan = _PLANS[ids] = _RelationPlan(list(todo.values()))
        plan.refs = list(relations)  # type: ignore[attr-defined]  # keeps the ids valid
    if len(plan.keys) < 2 or all(("raw", k) in f.cache for k in plan.keys):
        return
    _relation_rows(plan, f)


def _relation_rows(plan: _RelationPlan, f: Features, M: Array | None = None, S: NDArray[np.bool_] | None = None,
                   out: NDArray[np.intp] | None = None) -> tuple[Array, NDArray[np.bool_]]:
    """Margins and states ``(relations, T)`` of ``plan``'s relations on ``f`` (those ``f``'s cache already
    holds taken from it), the checks put into the cache.

    With ``M``, ``S`` and ``out`` (one row index each relation), the margins and states go into those rows
    of ``M`` and ``S`` (:class:`StatePlan`'s own matrices, so that they are not held twice) and ``M``, ``S``
    are returned. The margins and hysteresis are worked out :data:`_PIECE` elements (relations times
    samples) at a time, so that a long recording's temporaries are a few rows, not a few ``(relations, T)``
    matrices; each row is its own, so the result is the same however the rows are grouped.
    """
    cache = f.cache
    have = [cache.get(("raw", k)) for k in plan.keys]
    n, T = len(plan.keys), len(f)
    V = np.empty((n, T))
    if M is None or S is None or out is None:
        M, S, out = np.empty((n, T)), np.empty((n, T), dtype=bool), np.arange(n, dtype=np.intp)
    for (a, b), rows in plan.pairs.items():
        d = f.positions_t(a) - f.positions_t(b)                               # (T, 3), as Relation._evaluate
        for k, along in rows:
            V[k] = (np.linalg.norm(d, axis=-1) if along is None else d @ along) / f.height
    starts = getattr(f, "starts", None)
    per = max(1, _PIECE // max(T, 1))
    for i in range(0, n, per):
        v = V[i:i + per]
        m = np.minimum(v - plan.lo[i:i + per], plan.hi[i:i + per] - v)   # exactly v - min or max - v when a bound is absent
        M[out[i:i + per]] = m
        S[out[i:i + per]] = schmitt_rows(m, plan.hyst[i:i + per], starts)
    for k, key in enumerate(plan.keys):
        c, r = have[k], out[k]
        if c is None:
            cache[("raw", key)] = Check(M[r], S[r], V[k], "h")
        else:  # what the cache holds is what the criterion answers
            M[r], S[r] = c.margin, c.state
    return M, S


#: Leaves :class:`StatePlan` evaluates by their own formula and puts through one :func:`schmitt_rows`.
_PLAIN_LEAVES: tuple[type, ...] = (JointAngle, OrientationNear, SegmentDirection, Relation)


class StatePlan:
    """Per-sample states of many criteria trees at once, their shared parts evaluated once.

    The trees (no ``when``, no speed in them: see
    :func:`motive.recognition.detectors.per_sample`) are flattened into
    distinct nodes in post-order; :meth:`states` fills a ``(nodes, samples)``
    matrix of states and one of margins: the relations together
    (:func:`_relation_rows`), the other leaves each by its own
    :meth:`Criterion._evaluate` and their hysteresis together (:func:`schmitt_rows`),
    then the ``all``, ``any`` and ``not`` nodes level by level (the nodes of a
    kind with as many parts whose parts are all known, as one array operation over their rows) by the same
    formulas as :meth:`AllOf._raw_check`, :meth:`AnyOf._evaluate` and
    :meth:`Not._evaluate` (with :func:`schmitt_rows` where those apply hysteresis).
    """

    def __init__(self, roots: Sequence[Criterion]):
        self.nodes: list[tuple[str, Criterion, tuple[int, ...]]] = []
        self._row: dict[str, int] = {}
        self.roots = [self._add(c) for c in roots]
        self.relations = [c for kind, c, _ in self.nodes if kind == "relation"]
        self._rel_rows = np.array([r for r, (kind, _, _) in enumerate(self.nodes) if kind == "relation"], dtype=np.intp)
        self._rel_plan = _RelationPlan(self.relations)  # distinct keys already, all in the body frame
        leaves = [(r, c) for r, (kind, c, _) in enumerate(self.nodes) if kind == "leaf"]
        self._plain = [(r, c, _key(c)) for r, c in leaves if type(c) in _PLAIN_LEAVES and c.when is None]
        self._plain_rows = np.array([r for r, _, _ in self._plain], dtype=np.intp)
        self._plain_hyst = np.array([c.hysteresis for _, c, _ in self._plain], dtype=np.float64)
        self._other = [(r, c) for r, c in leaves if not (type(c) in _PLAIN_LEAVES and c.when is None)]
        # the combinations level by level (a node's level: one more than its deepest part's), the nodes
        # of a level grouped by kind and number of parts
        level = [0] * len(self.nodes)
        groups: dict[tuple[int, str, int], list[int]] = {}
        for r, (kind, c, kids) in enumerate(self.nodes):
            if kids:
                level[r] = 1 + max(level[k] for k in kids)
                groups.setdefault((level[r], kind, len(kids)), []).append(r)
        self._steps = []
        for (_, kind, k), rows in sorted(groups.items()):
            flat = np.array([x for r in rows for x in self.nodes[r][2]], dtype=np.intp)
            hyst = np.array([self.nodes[r][1].hysteresis for r in rows], dtype=np.float64)
            self._steps.append((kind, np.array(rows, dtype=np.intp), flat, k, hyst))

    def _add(self, c: Criterion) -> int:
        k = _key(c)
        row = self._row.get(k)
        if row is not None:
            return row
        if isinstance(c, AllOf):
            kind, kids = "all", tuple(self._add(x) for x in c.of)
        elif isinstance(c, AnyOf):
            kind, kids = "any", tuple(self._add(x) for x in c.of)
        elif isinstance(c, Not):
            kind, kids = "not", (self._add(c.of),)
        else:
            # a relation with ``when`` is a leaf that evaluates itself (its state is not the per-sample check)
            kind, kids = ("relation" if isinstance(c, Relation) and c.frame == "body" and c.when is None else "leaf"), ()
        row = self._row[k] = len(self.nodes)
        self.nodes.append((kind, c, kids))
        return row

    def states(self, f: Features) -> list[NDArray[np.bool_]]:
        """The state ``(T,)`` of each root, in order."""
        starts = getattr(f, "starts", None)
        T = len(f)
        S = np.empty((len(self.nodes), T), dtype=bool)
        M = np.empty((len(self.nodes), T))
        if self.relations:
            _relation_rows(self._rel_plan, f, M, S, self._rel_rows)   # into M's and S's rows
        if self._plain:
            cache = f.cache
            have = [cache.get(("raw", k)) for _, _, k in self._plain]
            vals = []
            for (r, c, _), chk in zip(self._plain, have):
                if chk is None:
                    margin, value, unit = c._evaluate(f)   # as Criterion._raw_check
                    if np.ndim(margin) != 1 or len(margin) != T:
                        margin = np.broadcast_to(np.asarray(margin, dtype=np.float64), (T,))
                    if np.ndim(value) != 1 or len(value) != T:
                        value = np.broadcast_to(np.asarray(value, dtype=np.float64), (T,))
                    vals.append((value, unit))
                    M[r] = margin
                else:
                    vals.append(None)
                    M[r] = chk.margin
            per = max(1, _PIECE // max(T, 1))
            for i in range(0, len(self._plain), per):
                rows = self._plain_rows[i:i + per]
                S[rows] = schmitt_rows(M[rows], self._plain_hyst[i:i + per], starts)
            for (r, c, key), chk, v in zip(self._plain, have, vals):
                if chk is None:
                    cache[("raw", key)] = Check(M[r], S[r], v[0], v[1])
                else:
                    S[r] = chk.state
        for r, c in self._other:
            chk = c.evaluate(f)
            S[r] = chk.state
            M[r] = chk.margin
        per = max(1, _PIECE // max(T, 1))
        for kind, rows, flat, k, hyst in self._steps:
            for i in range(0, rows.size, per):
                _combine(kind, rows[i:i + per], flat[i * k:(i + per) * k], k, hyst[i:i + per], S, M, starts)
        return [S[r] for r in self.roots]


#: Most elements (rows times samples) :class:`StatePlan` works on at once: bounds its temporaries
#: (a long recording's rows one or a few at a time, a short movement's all together).
_PIECE = 1 << 17


def _combine(kind: str, rows: NDArray[np.intp], flat: NDArray[np.intp], k: int, hyst: Array,
             S: NDArray[np.bool_], M: Array, starts: NDArray[np.int64] | None) -> None:
    """The ``all``, ``any`` or ``not`` nodes ``rows`` of :class:`StatePlan`, ``k`` parts each, from their
    parts' rows ``flat`` (each node's ``k`` in turn), into ``S`` and ``M``."""
    n, T = rows.size, S.shape[1]
    if kind == "all":
        G = S[flat].reshape(n, k, T)
        st = np.logical_and.reduce(G, axis=1)
        S[rows] = st
        M[rows] = np.where(st, 0.0, np.sum(G, axis=1).astype(np.float64) - k)
    elif kind == "any":
        W = np.where(S[flat], np.maximum(M[flat], 0.0), np.minimum(M[flat], -1e-12)).reshape(n, k, T)
        m = np.max(W, axis=1)
        M[rows] = m
        S[rows] = schmitt_rows(m, hyst, starts)
    else:  # not
        m = np.where(S[flat], -np.maximum(M[flat], 1e-12), np.maximum(-M[flat], 0.0))
        M[rows] = m
        S[rows] = schmitt_rows(m, hyst, starts)


def schmitt_rows(margin: Array, hysteresis: Array, starts: NDArray[np.int64] | None = None) -> NDArray[np.bool_]:
    """:func:`schmitt` of each row of ``margin`` ``(R, T)`` with its own ``hysteresis`` ``(R,)``."""
    m = np.asarray(margin, dtype=np.float64)
    on = m >= 0.0
    if m.size == 0:
        return on
    h = np.asarray(hysteresis, dtype=np.float64)[:, None]
    decisive = on | ~(m >= -h)
    R_, T = m.shape
    idx = np.where(decisive, np.arange(T), -1)
    np.maximum.accumulate(idx, axis=1, out=idx)
    if starts is not None and len(starts) > 1:
        first = np.zeros(T, dtype=np.int64)
        first[starts[1:]] = np.diff(starts)
        np.cumsum(first, out=first)
        ok = idx >= first
    else:
        ok = idx >= 0
    # each sample's state is its row's at the last decisive sample (an index before the row's start,
    # where there is none yet, is masked by ok)
    st = on.ravel()[idx + (np.arange(R_) * T)[:, None]] & ok
    return np.where(h > 0.0, st, on)


@dataclass(frozen=True)
class Speed(Criterion):
    """Speed qualifier over the whole movement (not per sample).

    ``duration`` is the active span: from the start of the first to the end of
    the last step of the ``joints`` (all joints when empty) that turns by at
    least 0.05 rad -- or, for captured motion, the span where the angular speed
    exceeds 10% of its peak. ``peak`` is the largest angular speed (rad/s) of
    any of those joints. Bounds left at ``None`` are not checked. With
    ``mode="any"`` one satisfied group (duration bounds, or peak bounds) is
    enough; with ``"all"`` (default) every given bound must hold.
    """

    min_duration: float | None = None
    max_duration: float | None = None
    min_peak: float | None = None
    max_peak: float | None = None
    joints: tuple[str, ...] = ()
    mode: str = "all"
    when: str | None = None
    seconds: float = 0.0
    fraction: float = 0.0
    hysteresis: float = 0.0
    kind: ClassVar[str] = "speed"

    def __post_init__(self) -> None:
        object.__setattr__(self, "joints", tuple(self.joints))
        if all(getattr(self, k) is None for k in ("min_duration", "max_duration", "min_peak", "max_peak")):
            raise ValueError("speed: give at least one of min_duration, max_duration, min_peak, max_peak")
        if self.mode not in ("all", "any"):
            raise ValueError(f"speed: mode must be 'all' or 'any', got {self.mode!r}")
        self._check_common()

    def label(self) -> str:
        parts = []
        if self.min_duration is not None:
            parts.append(f"duration >= {self.min_duration:g} s")
        if self.max_duration is not None:
            parts.append(f"duration <= {self.max_duration:g} s")
        if self.min_peak is not None:
            parts.append(f"peak speed >= {self.min_peak:g} rad/s")
        if self.max_peak is not None:
            parts.append(f"peak speed <= {self.max_peak:g} rad/s")
        return (" or " if self.mode == "any" else " and ").join(parts)

    def measure(self, f: Features) -> tuple[float, float, float]:
        """``(margin, duration s, peak rad/s)``."""
        peak, lo, hi = f.angular_speed(list(self.joints) or None)
        dur = hi - lo
        dm, pm = [], []
        if self.min_duration is not None:
            dm.append(dur - self.min_duration)
        if self.max_duration is not None:
            dm.append(self.max_duration - dur)
        if self.min_peak is not None:
            pm.append(peak - self.min_peak)
        if self.max_peak is not None:
            pm.append(self.max_peak - peak)
        groups = [min(g) for g in (dm, pm) if g]
        if dur <= 0 and peak <= 0:  # nothing moves: neither slow nor quick
            return -1.0, dur, peak
        margin = max(groups) if self.mode == "any" else min(groups)
        return margin, dur, peak

    def _evaluate(self, f: Features) -> tuple[Array, Array, str]:
        margin, dur, _ = self.measure(f)
        return np.full(len(f), margin), np.full(len(f), dur), "s"

    def describe_at(self, f: Features, i: int) -> str:
        _, dur, peak = self.measure(f)
        return f"{self.label()}: active {dur:.2f} s, peak {peak:.2f} rad/s"

    def outcome(self, f: Features, default_when: str = "reach") -> Outcome:
        margin, _, _ = self.measure(f)
        return Outcome(margin >= 0, self, lambda: self.describe_at(f, 0), margin)


@dataclass(frozen=True)
class Returns(Criterion):
    """An offset between two body points that ends where it began, over the whole stretch (not per sample).

    The offset is :class:`Relation`'s, ``(position(a) - position(b)) . along / height``
    (body heights); its median over the last ``settle`` seconds must lie within
    ``tol`` of its median over the first ``settle`` seconds. "The hips end as
    high above the ankles as they began" is ``a = hip``, ``b = right_ankle``,
    ``along = y``, ``tol = 0.05``: a gesture made standing returns the body to
    where it was, while sitting down or standing up moves the hips for good.
    """

    a: str
    b: str
    along: Any = "y"
    tol: float = 0.05
    settle: float = 0.2
    when: str | None = None
    seconds: float = 0.0
    fraction: float = 0.0
    hysteresis: float = 0.0
    kind: ClassVar[str] = "returns"

    def __post_init__(self) -> None:
        object.__setattr__(self, "along", _named(self.along, "returns.along"))
        for n in ("tol", "settle"):
            x = getattr(self, n)
            if not isinstance(x, (int, float)) or isinstance(x, bool) or not math.isfinite(x) or x <= 0:
                raise ValueError(f"returns: {n} must be a number > 0, got {x!r}")
        self._check_common()

    def label(self) -> str:
        return (f"{self.a} - {self.b} offset along {_axis_text(_vec(self.along, 'along'))} ends within "
                f"{self.tol:g} h of where it began")

    def measure(self, f: Features) -> tuple[float, float]:
        """``(margin, change)``: ``tol - |change|`` and the change, body heights, from the start to the end."""
        key = ("returns", _key(self))
        got = f.cache.get(key)
        if got is None:
            v = ((f.positions_t(self.a) - f.positions_t(self.b)) @ _along_vec(self)) / f.height
            t = f.times
            first = v[t <= t[0] + self.settle] if len(t) else v
            last = v[t >= t[-1] - self.settle] if len(t) else v
            # medians: a frame the tracker got wrong does not move them
            change = float(np.median(last) - np.median(first)) if len(v) else 0.0
            got = f.cache[key] = (self.tol - abs(change), change)
        return got

    def _evaluate(self, f: Features) -> tuple[Array, Array, str]:
        margin, change = self.measure(f)
        return np.full(len(f), margin), np.full(len(f), change), "h"

    def describe_at(self, f: Features, i: int) -> str:
        return f"{self.label()}: changed by {self.measure(f)[1]:+.3f} h"

    def outcome(self, f: Features, default_when: str = "reach") -> Outcome:
        margin, _ = self.measure(f)
        return Outcome(margin >= 0, self, lambda: self.describe_at(f, 0), margin)


# ---------------------------------------------------------------------------
# combinations


@dataclass(frozen=True)
class _Combination(Criterion):
    """Parts combined sample by sample (:class:`AllOf`, :class:`AnyOf`), then ``when`` over time."""

    of: tuple[Criterion, ...]
    when: str | None = None
    seconds: float = 0.0
    fraction: float = 0.0
    hysteresis: float = 0.0

    def __post_init__(self) -> None:
        parts = tuple(criterion_from_dict(c) if isinstance(c, Mapping) else c for c in self.of)
        if not parts or not all(isinstance(c, Criterion) for c in parts):
            raise ValueError(f"{self.kind}: 'of' must be a non-empty list of criteria")
        object.__setattr__(self, "of", parts)
        self._check_common()

    def label(self) -> str:
        return f"{self.kind} of: " + "; ".join(c.label() for c in self.of)


@dataclass(frozen=True)
class AllOf(_Combination):
    """All parts inside at the same sample (per sample), then ``when`` over time."""

    kind: ClassVar[str] = "all"

    def _raw_check(self, f: Features) -> Check:
        key = ("raw", _key(self))
        hit = f.cache.get(key)
        if hit is not None:
            return hit
        checks = [c.evaluate(f) for c in self.of]
        state = np.logical_and.reduce([c.state for c in checks])
        count = np.sum([c.state for c in checks], axis=0).astype(np.float64)
        margin = np.where(state, 0.0, count - len(checks))
        c = f.cache[key] = Check(margin, state, count, "")
        return c

    def _evaluate(self, f: Features) -> tuple[Array, Array, str]:
        c = self._raw_check(f)
        return c.margin, c.value, ""

    def evaluate(self, f: Features) -> Check:
        if self.when is not None:
            return super().evaluate(f)
        return self._raw_check(f)

    def _quantify(self, f: Features, chk: Check, when: str) -> Outcome:
        o = super()._quantify(f, chk, when)
        i = int(np.argmin(np.abs(f.times - o.at))) if o.at is not None else len(f) - 1
        if not o.held:
            # the sample where most parts hold, for the explanation
            i = int(np.argmax(chk.value + 1e-6 * np.arange(len(f))))
        o.parts = lambda: [Outcome(bool(c.evaluate(f).state[i]), c, lambda c=c: c.describe_at(f, i),
                                   float(c.evaluate(f).margin[i]), float(f.times[i])) for c in self.of]
        return o

    def describe_at(self, f: Features, i: int) -> str:
        c = self._raw_check(f)
        return f"all parts: {int(c.value[i])}/{len(self.of)} inside"


@dataclass(frozen=True)
class AnyOf(_Combination):
    """At least one part inside (per sample), then ``when`` over time."""

    kind: ClassVar[str] = "any"

    def _evaluate(self, f: Features) -> tuple[Array, Array, str]:
        checks = [c.evaluate(f) for c in self.of]
        m = np.max([np.where(c.state, np.maximum(c.margin, 0.0), np.minimum(c.margin, -1e-12)) for c in checks], axis=0)
        return m, np.sum([c.state for c in checks], axis=0).astype(float), ""


@dataclass(frozen=True)
class Not(Criterion):
    """The part is not inside (per sample), then ``when`` over time."""

    of: Criterion
    when: str | None = None
    seconds: float = 0.0
    fraction: float = 0.0
    hysteresis: float = 0.0
    kind: ClassVar[str] = "not"

    def __post_init__(self) -> None:
        c = criterion_from_dict(self.of) if isinstance(self.of, Mapping) else self.of
        if not isinstance(c, Criterion):
            raise ValueError("not: 'of' must be a criterion")
        object.__setattr__(self, "of", c)
        self._check_common()

    def label(self) -> str:
        return f"not ({self.of.label()})"

    def _evaluate(self, f: Features) -> tuple[Array, Array, str]:
        c = self.of.evaluate(f)
        return np.where(c.state, -np.maximum(c.margin, 1e-12), np.maximum(-c.margin, 0.0)), c.value, c.unit


_KINDS: dict[str, type] = {c.kind: c for c in (JointAngle, OrientationNear, SegmentDirection, Relation, Returns,
                                                Speed, AllOf, AnyOf, Not)}


def criterion_from_dict(data: Mapping[str, Any]) -> Criterion:
    """Rebuild a criterion from :meth:`Criterion.to_dict` output (plain data).

    Raises ``ValueError`` naming the kind and the offending key.
    """
    if isinstance(data, Criterion):
        return data
    if not isinstance(data, Mapping):
        raise ValueError(f"a criterion must be a table, got {data!r}")
    kind = data.get("kind")
    cls = _KINDS.get(kind)  # type: ignore[arg-type]
    if cls is None:
        raise ValueError(f"unknown criterion kind {kind!r}; expected one of {', '.join(_KINDS)}")
    names = {f.name for f in fields(cls)}
    extra = sorted(set(data) - names - {"kind"})
    if extra:
        raise ValueError(f"{kind}: unknown {plural('key', len(extra))} {', '.join(extra)}; it takes {', '.join(sorted(names))}")
    kw = {k: v for k, v in data.items() if k != "kind"}
    if kind in ("all", "any"):
        kw["of"] = tuple(criterion_from_dict(c) for c in kw.get("of", ()))
    elif kind == "not":
        kw["of"] = criterion_from_dict(kw["of"])
    for k in ("axis", "direction", "target"):
        if k in kw and isinstance(kw[k], list):
            kw[k] = tuple(kw[k])
    if "joints" in kw:
        kw["joints"] = tuple(kw["joints"])
    try:
        return cls(**kw)
    except TypeError as exc:
        raise ValueError(f"{kind}: {exc}") from None
