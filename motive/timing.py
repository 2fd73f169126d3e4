"""Interpolation functions as values.

An interpolation function (``InterpFn``, Sec. 2.2.2 of the reference) maps the
normalised time ``u = t / duration`` of a simple movement to the fraction of its
rotation done: monotone non-decreasing on ``[0, 1]`` with ``f(0) = 0`` and
``f(1) = 1``. Outside ``[0, 1]`` the argument is clipped, so ``f`` holds 0
before and 1 after.

Every function here is an immutable, hashable value: two functions built from
the same data compare equal, print readably and convert to and from plain data
(:meth:`InterpFn.to_dict` / :func:`interp_from_dict`), which is how the movement
library stores them. Evaluation is vectorised: ``f(u)`` takes any array.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property
from typing import Any, ClassVar, Mapping, Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ._text import brief, did_you_mean

__all__ = [
    "Pieces",
    "pchip",
    "InterpFn",
    "Linear",
    "Profile",
    "Ease",
    "Table",
    "Combined",
    "interp",
    "linear",
    "ease",
    "combine_interp",
    "interp_from_dict",
    "LINEAR",
    "MIN_TABLE_SPACING",
    "INTERP_KEYS",
]

Array = NDArray[np.float64]

#: Smallest gap between two knots ``u`` of a :class:`Table` (1e-9). A fitted
#: table has a knot per frame at most (``1 / n`` for ``n`` frames: a billion
#: frames is over eleven days at 1 kHz); closer knots only come from
#: mistakes, and a gap like 1e-320 makes the slopes of the monotone cubic
#: (``1 / gap``) and its coefficients (``1 / gap**3``) overflow, so that
#: sampling gives NaN.
MIN_TABLE_SPACING = 1e-9


class Pieces:
    """A piecewise cubic on breakpoints ``x`` ``(n + 1,)`` with coefficients ``c`` ``(4, n)``.

    On ``[x[k], x[k+1]]`` the value is ``c[0,k] d^3 + c[1,k] d^2 + c[2,k] d + c[3,k]``
    with ``d = u - x[k]`` (scipy's ``PPoly`` layout). Evaluation is vectorised.
    """

    __slots__ = ("x", "c")

    def __init__(self, x: Array, c: Array):
        self.x = np.asarray(x, dtype=np.float64)
        self.c = np.asarray(c, dtype=np.float64)

    def __call__(self, u: Array, nu: int = 0) -> Array:
        k = np.clip(np.searchsorted(self.x, u, side="right") - 1, 0, self.c.shape[1] - 1)
        d = u - self.x[k]
        c3, c2, c1, c0 = self.c[0, k], self.c[1, k], self.c[2, k], self.c[3, k]
        if nu == 1:
            return (3.0 * c3 * d + 2.0 * c2) * d + c1
        return ((c3 * d + c2) * d + c1) * d + c0


def pchip(x: ArrayLike, y: ArrayLike) -> Pieces:
    """Monotone piecewise cubic Hermite interpolant (PCHIP) through ``(x, y)``.

    The algorithm of scipy's ``PchipInterpolator`` (Fritsch and Butland's
    weighted harmonic mean of the secants inside, the shape-preserving
    three-point formula at the ends), written out over the knots so that
    building one costs microseconds: motive builds one per fitted profile,
    and a captured clip has hundreds. The loop runs over knots, never over
    samples. ``x`` must increase strictly.
    """
    xs = [float(v) for v in np.asarray(x, dtype=np.float64).ravel()]
    ys = [float(v) for v in np.asarray(y, dtype=np.float64).ravel()]
    n = len(xs) - 1
    h = [xs[k + 1] - xs[k] for k in range(n)]
    m = [(ys[k + 1] - ys[k]) / h[k] for k in range(n)]
    if n == 1:
        d = [m[0], m[0]]
    else:
        d = [0.0] * (n + 1)
        for k in range(1, n):
            m0, m1 = m[k - 1], m[k]
            if m0 == 0.0 or m1 == 0.0 or (m0 > 0.0) != (m1 > 0.0):
                continue
            w1 = 2.0 * h[k] + h[k - 1]
            w2 = h[k] + 2.0 * h[k - 1]
            d[k] = (w1 + w2) / (w1 / m0 + w2 / m1)
        d[0] = _pchip_end(h[0], h[1], m[0], m[1])
        d[n] = _pchip_end(h[n - 1], h[n - 2], m[n - 1], m[n - 2])
    c = np.empty((4, n))
    for k in range(n):
        t = (d[k] + d[k + 1] - 2.0 * m[k]) / h[k]
        c[0, k] = t / h[k]
        c[1, k] = (m[k] - d[k]) / h[k] - t
        c[2, k] = d[k]
        c[3, k] = ys[k]
    return Pieces(np.asarray(xs), c)


def _sign(v: float) -> int:
    return (v > 0.0) - (v < 0.0)


def _pchip_end(h0: float, h1: float, m0: float, m1: float) -> float:
    d = ((2.0 * h0 + h1) * m0 - h0 * m1) / (h0 + h1)
    if _sign(d) != _sign(m0):
        return 0.0
    if _sign(m0) != _sign(m1) and abs(d) > 3.0 * abs(m0):
        return 3.0 * m0
    return d


class InterpFn:
    """Base class of interpolation functions ``[0, 1] -> [0, 1]``.

    Subclasses are frozen dataclasses implementing :meth:`_eval` and
    :meth:`_deriv` on ``u`` already clipped to ``[0, 1]``.
    """

    kind: ClassVar[str] = ""

    def __call__(self, u: ArrayLike) -> Array:
        """Fraction done at normalised times ``u`` (any shape); clipped to ``[0, 1]``."""
        uu = np.clip(np.asarray(u, dtype=np.float64), 0.0, 1.0)
        out = np.clip(self._eval(uu), 0.0, 1.0)
        # exact at the ends whatever the rounding inside the spline
        return np.where(uu >= 1.0, 1.0, np.where(uu <= 0.0, 0.0, out))

    def derivative(self, u: ArrayLike) -> Array:
        """``df/du`` at ``u`` (any shape); 0 outside ``[0, 1]``."""
        raw = np.asarray(u, dtype=np.float64)
        uu = np.clip(raw, 0.0, 1.0)
        d = self._deriv(uu)
        return np.where((raw < 0.0) | (raw > 1.0), 0.0, d)

    def peak_rate(self) -> float:
        """Largest ``df/du`` on ``[0, 1]`` (1 for a linear function), from 513 samples."""
        return float(np.max(self.derivative(np.linspace(0.0, 1.0, 513))))

    def pieces(self) -> Pieces | None:
        """The function as cubic pieces on ``[0, 1]``, or ``None`` when it is not piecewise cubic.

        The sampler evaluates many functions at once from these.
        """
        return None

    def to_dict(self) -> dict[str, Any]:  # pragma: no cover - abstract
        raise NotImplementedError

    def _eval(self, u: Array) -> Array:  # pragma: no cover - abstract
        raise NotImplementedError

    def _deriv(self, u: Array) -> Array:  # pragma: no cover - abstract
        raise NotImplementedError


@dataclass(frozen=True)
class Linear(InterpFn):
    """Constant speed: ``f(u) = u``."""

    kind: ClassVar[str] = "linear"

    def _eval(self, u: Array) -> Array:
        return u

    def _deriv(self, u: Array) -> Array:
        return np.ones_like(u)

    def pieces(self) -> Pieces:
        return Pieces(np.array([0.0, 1.0]), np.array([[0.0], [0.0], [1.0], [0.0]]))

    def to_dict(self) -> dict[str, Any]:
        return {"kind": "linear"}

    def __repr__(self) -> str:
        return "linear()"


LINEAR = Linear()

_EASES = {
    "in": (lambda u: u * u, lambda u: 2.0 * u),
    "out": (lambda u: 1.0 - (1.0 - u) ** 2, lambda u: 2.0 * (1.0 - u)),
    "in_out": (lambda u: u * u * (3.0 - 2.0 * u), lambda u: 6.0 * u * (1.0 - u)),
}

_EASE_PIECES = {"in": (0, 1, 0, 0), "out": (0, -1, 2, 0), "in_out": (-2, 3, 0, 0)}


@dataclass(frozen=True)
class Ease(InterpFn):
    """Easing presets: ``"in"`` (``u^2``, starts slowly), ``"out"`` (ends slowly),
    ``"in_out"`` (smoothstep ``3u^2 - 2u^3``, slow at both ends)."""

    shape: str = "in_out"
    kind: ClassVar[str] = "ease"

    def __post_init__(self) -> None:
        if self.shape not in _EASES:
            raise ValueError(f"ease: unknown shape {self.shape!r}; expected one of {sorted(_EASES)}")

    def _eval(self, u: Array) -> Array:
        return _EASES[self.shape][0](u)

    def _deriv(self, u: Array) -> Array:
        return _EASES[self.shape][1](u)

    def pieces(self) -> Pieces:
        return Pieces(np.array([0.0, 1.0]), np.array(_EASE_PIECES[self.shape], dtype=np.float64).reshape(4, 1))

    def to_dict(self) -> dict[str, Any]:
        return {"kind": "ease", "shape": self.shape}

    def __repr__(self) -> str:
        return f"ease({self.shape!r})"


def _finite_tuple(values: Sequence[float] | ArrayLike, what: str) -> tuple[float, ...]:
    if isinstance(values, tuple) and all(type(v) is float for v in values):
        out = values  # the common case (values rebuilt from stored data): no numpy round trip
    else:
        out = tuple(float(x) for x in _numbers(values, what))
    if not all(math.isfinite(v) for v in out):
        raise ValueError(f"{what}: every value must be finite, got {list(out)}")
    return out


@dataclass(frozen=True)
class Profile(InterpFn):
    """Interpolation function built from notional accelerations (Sec. 3.1).

    The accelerations ``a_1..a_n`` are integrated to velocities
    ``v_k = max(0, v_{k-1} + a_k)`` (a simple movement never reverses, so a
    velocity that would turn negative is held at zero) and the velocities to
    distances ``d_0 = 0, d_k = d_{k-1} + v_k``. The distances are normalised by
    ``d_n`` and placed at ``u = k / n``; a shape-preserving cubic (PCHIP) through
    them is monotone, never overshoots, and is exactly 0 at 0 and 1 at 1.

    Only relative sizes matter: ``Profile((10, 0, -5))`` equals in shape
    ``Profile((20, 0, -10))`` but they are distinct values (the stored data
    differs).

    Raises
    ------
    ValueError
        When the profile is empty, has a non-finite value, or never moves.
    """

    accelerations: tuple[float, ...]
    kind: ClassVar[str] = "profile"

    def __post_init__(self) -> None:
        acc = _finite_tuple(self.accelerations, "interp")
        object.__setattr__(self, "accelerations", acc)
        if len(acc) == 0:
            raise ValueError("interp: needs at least one acceleration value")
        if self.distances[-1] <= 0.0:
            raise ValueError(
                f"interp({list(acc)}): the profile never moves (velocity stays at zero)"
            )

    @cached_property
    def distances(self) -> Array:
        """Unnormalised distances ``d_0..d_n``, shape ``(n + 1,)``.

        Only relative sizes matter: accelerations beyond 1e100 are divided by
        the largest ``|a_k|`` first, so values near 1e308 do not overflow the sums.
        """
        acc = np.asarray(self.accelerations)
        top = float(np.max(np.abs(acc))) if acc.size else 0.0
        if top > 1e100:
            acc = acc / top
        v = np.empty_like(acc)
        speed = 0.0
        for k, a in enumerate(acc):  # n is the length of the profile, not of the samples
            speed = max(0.0, speed + a)
            v[k] = speed
        return np.concatenate([[0.0], np.cumsum(v)])

    @cached_property
    def _spline(self) -> Pieces:
        d = self.distances
        d = d / d[-1]
        d[-1] = 1.0
        u = np.linspace(0.0, 1.0, len(d))
        return pchip(u, d)

    def _eval(self, u: Array) -> Array:
        return self._spline(u)

    def _deriv(self, u: Array) -> Array:
        return self._spline(u, 1)

    def pieces(self) -> Pieces:
        return self._spline

    def to_dict(self) -> dict[str, Any]:
        return {"kind": "profile", "accelerations": list(self.accelerations)}

    def __repr__(self) -> str:
        return f"interp({list(self.accelerations)})"


@dataclass(frozen=True)
class Table(InterpFn):
    """Monotone PCHIP through given points ``(u_k, f_k)``.

    Used for fitted profiles (captured motion). ``u`` must start at 0, end at
    1 and increase strictly; ``f`` must start at 0, end at 1 and never decrease.
    """

    u: tuple[float, ...]
    f: tuple[float, ...]
    kind: ClassVar[str] = "table"

    def __post_init__(self) -> None:
        u = _finite_tuple(self.u, "table.u")
        f = _finite_tuple(self.f, "table.f")
        object.__setattr__(self, "u", u)
        object.__setattr__(self, "f", f)
        if len(u) != len(f) or len(u) < 2:
            raise ValueError(f"table: u and f need the same length >= 2, got {len(u)} and {len(f)}")
        if u[0] != 0.0 or u[-1] != 1.0 or any(b <= a for a, b in zip(u, u[1:])):
            raise ValueError("table: u must increase strictly from 0 to 1")
        close = next((k for k in range(len(u) - 1) if u[k + 1] - u[k] < MIN_TABLE_SPACING), None)
        if close is not None:
            raise ValueError(f"table: knots of u must be at least {MIN_TABLE_SPACING:g} apart (motive.timing.MIN_TABLE_SPACING), "
                             f"got u[{close}] = {u[close]!r} and u[{close + 1}] = {u[close + 1]!r}")
        if f[0] != 0.0 or f[-1] != 1.0 or any(b < a for a, b in zip(f, f[1:])):
            raise ValueError("table: f must rise monotonically from 0 to 1")

    @cached_property
    def _spline(self) -> Pieces:
        return pchip(self.u, self.f)

    def pieces(self) -> Pieces:
        return self._spline

    def _eval(self, u: Array) -> Array:
        return self._spline(u)

    def _deriv(self, u: Array) -> Array:
        return self._spline(u, 1)

    def to_dict(self) -> dict[str, Any]:
        return {"kind": "table", "u": list(self.u), "f": list(self.f)}

    def __repr__(self) -> str:
        return f"Table(u={list(self.u)}, f={list(self.f)})"


@dataclass(frozen=True)
class Combined(InterpFn):
    """Weighted blend ``alpha f1(u) + (1 - alpha) f2(u)`` (Def. 2.7, Listing 3.3).

    Definition 2.7 maps a time ``t`` of the first movement's domain
    ``[0, d1]`` into the second's by the ratio of the durations; in normalised
    time both domains are ``[0, 1]`` and that mapping is the identity, so both
    functions receive the same ``u`` and the blend keeps ``f(0) = 0`` and
    ``f(1) = 1``. ``alpha`` must lie in ``[0, 1]`` so the blend stays monotone.
    """

    first: InterpFn
    second: InterpFn
    alpha: float = 0.5
    kind: ClassVar[str] = "combined"

    def __post_init__(self) -> None:
        a = float(self.alpha)
        if not (0.0 <= a <= 1.0) or not math.isfinite(a):
            raise ValueError(f"combine_interp: alpha must be in [0, 1], got {self.alpha!r}")
        object.__setattr__(self, "alpha", a)
        for f in (self.first, self.second):
            if not isinstance(f, InterpFn):
                raise TypeError(f"combine_interp: expected interpolation functions, got {f!r}")

    def _eval(self, u: Array) -> Array:
        return self.alpha * self.first(u) + (1.0 - self.alpha) * self.second(u)

    def _deriv(self, u: Array) -> Array:
        return self.alpha * self.first.derivative(u) + (1.0 - self.alpha) * self.second.derivative(u)

    def to_dict(self) -> dict[str, Any]:
        return {
            "kind": "combined",
            "first": self.first.to_dict(),
            "second": self.second.to_dict(),
            "alpha": self.alpha,
        }

    def __repr__(self) -> str:
        return f"combine_interp({self.first!r}, {self.second!r}, {self.alpha!r})"


def _numbers(values: Any, what: str) -> Array:
    """``values`` as a flat float64 array; ``ValueError`` in motive's words for text, ragged or boolean input."""
    shown = brief(values, 60) if not isinstance(values, np.ndarray) else f"an array of shape {values.shape}"
    if isinstance(values, (str, bytes, Mapping)) or np.isscalar(values):
        raise ValueError(f"{what}: expected a sequence of numbers, got {shown}")
    if isinstance(values, (list, tuple)) and any(isinstance(v, (bool, np.bool_)) for v in values):
        raise ValueError(f"{what}: expected numbers, not booleans, got {shown}")
    if isinstance(values, (list, tuple)):
        text = next((i for i, v in enumerate(values) if isinstance(v, (str, bytes, np.str_, np.bytes_))), None)
        if text is not None:  # numpy would convert "1" to 1.0
            raise ValueError(f"{what}[{text}]: expected a number, got {brief(values[text], 60)}")
    if isinstance(values, np.ndarray) and values.dtype.kind not in "iuf":
        raise ValueError(f"{what}: expected an array of numbers, got one of dtype {values.dtype}")
    try:
        arr = np.asarray(values, dtype=np.float64)
    except OverflowError:
        raise ValueError(f"{what}: every value must be finite, got a number beyond the float range") from None
    except (TypeError, ValueError):
        raise ValueError(f"{what}: expected a flat sequence of numbers, got {shown}") from None
    if arr.ndim != 1:
        raise ValueError(f"{what}: expected a flat sequence of numbers, got shape {arr.shape}")
    return arr


def interp(accelerations: Sequence[float] | ArrayLike) -> Profile:
    """Interpolation function from notional accelerations, as in the reference.

    Raises ``ValueError`` when ``accelerations`` is not a flat sequence of
    finite numbers, or never moves.

    >>> f = interp([10, 0, 0, -5, -5])
    >>> float(f(0.0)), float(f(1.0))
    (0.0, 1.0)
    """
    return Profile(tuple(_numbers(accelerations, "interp").tolist()))


def linear() -> Linear:
    """The constant-speed function ``f(u) = u``."""
    return LINEAR


def ease(shape: str = "in_out") -> Ease:
    """An easing preset: ``"in"``, ``"out"`` or ``"in_out"``."""
    return Ease(shape)


def combine_interp(f1: InterpFn, f2: InterpFn, alpha: float = 0.5) -> Combined:
    """Combine two interpolation functions with weight ``alpha`` (Def. 2.7)."""
    return Combined(f1, f2, alpha)


#: The keys of each kind of interpolation table (``kind`` besides), and those it needs.
INTERP_KEYS: dict[str, tuple[str, ...]] = {
    "linear": (), "profile": ("accelerations",), "ease": ("shape",), "table": ("u", "f"), "combined": ("first", "second", "alpha"),
}
_INTERP_NEEDS = {"profile": ("accelerations",), "table": ("u", "f"), "combined": ("first", "second")}


def _real(v: Any, what: str) -> float:
    """A finite number (not a boolean, not a string) as a float; ``ValueError`` naming ``what`` otherwise."""
    if isinstance(v, (bool, np.bool_)) or not isinstance(v, (int, float, np.integer, np.floating)):
        raise ValueError(f"{what}: expected a number, got {brief(v, 60)}")
    try:
        x = float(v)
    except OverflowError:
        raise ValueError(f"{what}: must be finite, got a number beyond the float range") from None
    if not math.isfinite(x):
        raise ValueError(f"{what}: must be finite, got {brief(v, 60)}")
    return x


def _real_list(v: Any, what: str) -> tuple[float, ...]:
    """A list of finite numbers, each checked by :func:`_real` under ``what[i]``."""
    if isinstance(v, np.ndarray):
        v = v.tolist() if v.dtype.kind in "iuf" else v
    if not isinstance(v, (list, tuple)):
        raise ValueError(f"{what}: expected an array of numbers, got {brief(v, 60)}")
    return tuple(_real(x, f"{what}[{i}]") for i, x in enumerate(v))


def interp_from_dict(data: Mapping[str, Any]) -> InterpFn:
    """Rebuild an interpolation function from :meth:`InterpFn.to_dict` output.

    As strict as the rest of the library format: ``kind`` one of
    :data:`INTERP_KEYS`, no other keys than the kind's (a did-you-mean names
    the nearest), numbers that are numbers (booleans and strings refused by
    key, ``alpha: expected a number, got true``). Raises ``ValueError``
    naming the unknown kind, the unknown or missing key, or the bad value.
    """
    if not isinstance(data, Mapping):
        raise ValueError(f"an interpolation function must be a table, got {brief(data, 60)}")
    kind = data.get("kind")
    if not isinstance(kind, str) or kind not in INTERP_KEYS:
        raise ValueError(f"unknown interpolation kind {brief(kind, 60)}; expected linear, profile, ease, table or combined"
                         + did_you_mean(kind, list(INTERP_KEYS)))
    allowed = ("kind",) + INTERP_KEYS[kind]
    for k in data:
        if k not in allowed:
            raise ValueError(f"unknown key {brief(k, 60)} in {'an' if kind[0] in 'aeiou' else 'a'} {kind} interpolation{did_you_mean(k, allowed)} "
                             f"(it has {', '.join(allowed)})")
    for k in _INTERP_NEEDS.get(kind, ()):
        if k not in data:
            raise ValueError(f"interpolation function of kind {kind!r} lacks the key {k!r}")
    if kind == "linear":
        return LINEAR
    if kind == "profile":
        return interp(_real_list(data["accelerations"], "accelerations"))
    if kind == "ease":
        shape = data.get("shape", "in_out")
        if not isinstance(shape, str):
            raise ValueError(f"shape: expected one of {', '.join(repr(k) for k in sorted(_EASES))}, got {brief(shape, 60)}")
        return Ease(shape)
    if kind == "table":
        return Table(_real_list(data["u"], "u"), _real_list(data["f"], "f"))
    parts = []
    for k in ("first", "second"):
        try:
            parts.append(interp_from_dict(data[k]))
        except ValueError as exc:
            raise ValueError(f"{k}: {exc}") from None
    return Combined(parts[0], parts[1], _real(data.get("alpha", 0.5), "alpha"))
