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
from dataclasses import dataclass, field
from functools import cached_property
from typing import Any, ClassVar, Mapping, Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.interpolate import PchipInterpolator

__all__ = [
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
]

Array = NDArray[np.float64]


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

    def uniform_pieces(self) -> Array | None:
        """Cubic pieces on a uniform grid, or ``None`` when the function has none.

        Returns ``c`` of shape ``(4, n)``: on ``[k/n, (k+1)/n]`` the function is
        ``c[0,k] x^3 + c[1,k] x^2 + c[2,k] x + c[3,k]`` with ``x = u - k/n``
        (scipy's ``PPoly`` layout). The sampler evaluates many functions at
        once from these tables.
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

    def uniform_pieces(self) -> Array:
        return np.array([[0.0], [0.0], [1.0], [0.0]])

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

    def uniform_pieces(self) -> Array:
        return np.array(_EASE_PIECES[self.shape], dtype=np.float64).reshape(4, 1)

    def to_dict(self) -> dict[str, Any]:
        return {"kind": "ease", "shape": self.shape}

    def __repr__(self) -> str:
        return f"ease({self.shape!r})"


def _finite_tuple(values: Sequence[float] | ArrayLike, what: str) -> tuple[float, ...]:
    arr = np.asarray(values, dtype=np.float64).ravel()
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{what}: every value must be finite, got {arr.tolist()}")
    return tuple(float(x) for x in arr)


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
        """Unnormalised distances ``d_0..d_n``, shape ``(n + 1,)``."""
        acc = np.asarray(self.accelerations)
        v = np.empty_like(acc)
        speed = 0.0
        for k, a in enumerate(acc):  # n is the length of the profile, not of the samples
            speed = max(0.0, speed + a)
            v[k] = speed
        return np.concatenate([[0.0], np.cumsum(v)])

    @cached_property
    def _spline(self) -> PchipInterpolator:
        d = self.distances
        d = d / d[-1]
        d[-1] = 1.0
        u = np.linspace(0.0, 1.0, len(d))
        return PchipInterpolator(u, d, extrapolate=False)

    def _eval(self, u: Array) -> Array:
        return self._spline(u)

    def _deriv(self, u: Array) -> Array:
        return self._spline(u, 1)

    def uniform_pieces(self) -> Array:
        return np.asarray(self._spline.c)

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
        uu, ff = np.asarray(u), np.asarray(f)
        if uu[0] != 0.0 or uu[-1] != 1.0 or np.any(np.diff(uu) <= 0):
            raise ValueError("table: u must increase strictly from 0 to 1")
        if ff[0] != 0.0 or ff[-1] != 1.0 or np.any(np.diff(ff) < 0):
            raise ValueError("table: f must rise monotonically from 0 to 1")

    @cached_property
    def _spline(self) -> PchipInterpolator:
        return PchipInterpolator(np.asarray(self.u), np.asarray(self.f), extrapolate=False)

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


def interp(accelerations: Sequence[float] | ArrayLike) -> Profile:
    """Interpolation function from notional accelerations, as in the reference.

    >>> f = interp([10, 0, 0, -5, -5])
    >>> float(f(0.0)), float(f(1.0))
    (0.0, 1.0)
    """
    return Profile(tuple(np.asarray(accelerations, dtype=np.float64).ravel().tolist()))


def linear() -> Linear:
    """The constant-speed function ``f(u) = u``."""
    return LINEAR


def ease(shape: str = "in_out") -> Ease:
    """An easing preset: ``"in"``, ``"out"`` or ``"in_out"``."""
    return Ease(shape)


def combine_interp(f1: InterpFn, f2: InterpFn, alpha: float = 0.5) -> Combined:
    """Combine two interpolation functions with weight ``alpha`` (Def. 2.7)."""
    return Combined(f1, f2, alpha)


def interp_from_dict(data: Mapping[str, Any]) -> InterpFn:
    """Rebuild an interpolation function from :meth:`InterpFn.to_dict` output.

    Raises ``ValueError`` naming the unknown kind or the missing key.
    """
    if not isinstance(data, Mapping):
        raise ValueError(f"an interpolation function must be a table, got {data!r}")
    kind = data.get("kind")
    try:
        if kind == "linear":
            return LINEAR
        if kind == "profile":
            return interp(data["accelerations"])
        if kind == "ease":
            return Ease(str(data.get("shape", "in_out")))
        if kind == "table":
            return Table(tuple(data["u"]), tuple(data["f"]))
        if kind == "combined":
            return Combined(
                interp_from_dict(data["first"]),
                interp_from_dict(data["second"]),
                float(data.get("alpha", 0.5)),
            )
    except KeyError as exc:
        raise ValueError(f"interpolation function of kind {kind!r} lacks the key {exc.args[0]!r}") from None
    raise ValueError(
        f"unknown interpolation kind {kind!r}; expected linear, profile, ease, table or combined"
    )
