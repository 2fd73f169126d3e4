"""Movements: simple movements, super movements, and open attributes (Sec. 2.2).

A :class:`SimpleMovement` is one joint rotation: an ``angle`` (radians) about
an ``axis`` (unit vector in the joint's own frame), an interpolation function
and a ``duration`` (seconds). Angle and axis are kept separately, so a
movement of more than half a turn (or a full turn) is what it says and not
the short way round.

A :class:`SuperMovement` maps joints to sequences of :class:`Step`
``(delay, simple movement)``: on one joint each movement waits ``delay``
seconds after the previous one on that joint ends; joints run at the same
time (Definition 2.5).

Open movements
--------------
Any attribute (angle, axis, interpolation, duration) and any delay may be

* a single value (closed),
* a :class:`Range` ``[lo, hi]`` (numbers only),
* a :class:`Choice` of finitely many values, or
* :data:`FREE`, left undefined.

A movement is *open* when any attribute is not a single value. It stands for
the set of closed movements it admits (:meth:`admits`), can be closed by
binding values (:meth:`close`), and yields seeded random members
(:meth:`members`). Attributes are addressed by paths such as
``"right_elbow[0].duration"`` or ``"right_shoulder[1].delay"``.

All values are immutable and hashable; every operation returns a new value.
"""

from __future__ import annotations

import math
import struct
from dataclasses import dataclass, replace
from functools import cached_property
from typing import Any, ClassVar, Iterable, Iterator, Mapping, Sequence, Union

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import rotation as R
from ._text import brief, plural
from .timing import LINEAR, Ease, InterpFn, interp_from_dict

__all__ = [
    "MovementError",
    "Free",
    "FREE",
    "Range",
    "Choice",
    "SimpleMovement",
    "Step",
    "SuperMovement",
    "simple",
    "super_movement",
    "cycle",
    "is_open",
    "check_member_count",
    "MAX_CHOICE_MEMBERS",
    "MAX_MEMBERS",
    "MAX_ANGLE",
]

Array = NDArray[np.float64]
_TOL = 1e-9

#: Shortest duration of a simple movement, seconds (1 ms): shorter ones are
#: refused, as they only come from mistakes and lose all precision in ``t / d``.
MIN_DURATION = 1e-3

#: Most turns a cone path may make (more would overflow its angles).
MAX_TURNS = 1e6

#: Largest angle of a simple movement in size, radians (a million turns,
#: ``2 pi MAX_TURNS``, about 6.3e6): a larger one only comes from a mistake,
#: and ranges of angles near 1e308 overflow when a member is drawn
#: (``hi - lo`` is infinite).
MAX_ANGLE = 2.0 * math.pi * MAX_TURNS

#: Longest duration or delay, seconds (a million seconds, about 11.6 days):
#: larger ones are refused so that every time a movement reaches is finite.
MAX_SECONDS = 1e6


class MovementError(ValueError):
    """A movement attribute is invalid; the message names the attribute path and value."""


# ---------------------------------------------------------------------------
# Open attribute values


class Free:
    """An attribute left undefined: any value is admitted. Use the singleton :data:`FREE`."""

    _instance: "Free | None" = None
    __motive_open__ = True  # motive.rotation.OPEN_MARK: refused by quat() and axis() with the pair form

    def __new__(cls) -> "Free":
        if cls._instance is None:
            cls._instance = super().__new__(cls)
        return cls._instance

    def __repr__(self) -> str:
        return "FREE"

    def __reduce__(self):  # keep the singleton under copy
        return (Free, ())


FREE = Free()


@dataclass(frozen=True)
class Range:
    """A closed interval ``[lo, hi]`` of numbers (radians or seconds)."""

    lo: float
    hi: float
    __motive_open__: ClassVar[bool] = True  # motive.rotation.OPEN_MARK

    def __post_init__(self) -> None:
        for b in (self.lo, self.hi):
            if isinstance(b, (bool, np.bool_)) or not isinstance(b, (int, float, np.integer, np.floating)):
                raise MovementError(f"Range({brief(self.lo, 30)}, {brief(self.hi, 30)}): bounds must be numbers, got {brief(b, 30)}")
        try:
            lo, hi = float(self.lo), float(self.hi)
        except OverflowError:
            raise MovementError(f"Range: bounds must be finite, got an integer of about {max(_digits(self.lo), _digits(self.hi))} digits") from None
        if not (math.isfinite(lo) and math.isfinite(hi)):
            raise MovementError(f"Range({self.lo!r}, {self.hi!r}): bounds must be finite")
        if lo > hi:
            raise MovementError(f"Range({self.lo!r}, {self.hi!r}): lo must not exceed hi")
        object.__setattr__(self, "lo", lo)
        object.__setattr__(self, "hi", hi)

    def __contains__(self, x: object) -> bool:
        try:
            v = float(x)  # type: ignore[arg-type]
        except (TypeError, ValueError):
            return False
        tol = _TOL * max(1.0, abs(self.lo), abs(self.hi))
        return self.lo - tol <= v <= self.hi + tol


#: Most values one :class:`Choice` may list (1,000). A choice lists
#: alternatives by hand (the shipped library's largest has 3); the checks
#: that compare one choice with another (narrowing one by another in
#: :meth:`SuperMovement.close`) take time proportional to the product of
#: their sizes, at most a million comparisons at this size.
MAX_CHOICE_MEMBERS = 1000

#: Most members :meth:`SuperMovement.members` (and
#: :meth:`SimpleMovement.members`) draws in one call (10,000): each is a
#: whole movement held in memory, and the recogniser classifies every one of
#: an open movement's members (about 40 a second: 10,000 take some four
#: minutes; its default is 24).
MAX_MEMBERS = 10_000


def _same_key(v: Any) -> Any:
    """A hashable key with ``_same_key(a) == _same_key(b)`` exactly when ``a == b`` for a Choice's values.

    Numbers equal as numbers share a key (``1`` and ``1.0``, ``0.0`` and
    ``-0.0``), containers are keyed by their items (lists apart from tuples,
    as ``==`` keeps them), interpolation functions and paths by their plain
    data. Numbers are keyed by their bytes, whose hash Python randomises per
    process, so that no crafted set of values makes the dictionary slow. A
    NaN, equal to nothing, and values of other unhashable types are keyed by
    identity.
    """
    if isinstance(v, (bool, int, float, np.integer, np.floating)):
        try:
            f = float(v)
        except OverflowError:
            return ("int", int(v).to_bytes((int(v).bit_length() + 8) // 8, "little", signed=True))
        if f != f:
            return ("id", id(v))
        if f == v:
            return ("num", struct.pack("<d", f + 0.0))
        return ("int", int(v).to_bytes((int(v).bit_length() + 8) // 8, "little", signed=True))
    if isinstance(v, str):
        return ("str", v)
    if isinstance(v, (tuple, list)):
        return ("tuple" if isinstance(v, tuple) else "list", tuple(_same_key(x) for x in v))
    if isinstance(v, np.ndarray):
        return ("array", v.shape, tuple(_same_key(x) for x in v.ravel().tolist()))
    if isinstance(v, Mapping):
        return ("map", tuple(sorted(((_same_key(k), _same_key(x)) for k, x in v.items()), key=repr)))
    if isinstance(v, (InterpFn, Range, Choice, Free)) or hasattr(v, "to_dict"):
        data = v.to_dict() if hasattr(v, "to_dict") else (("range", v.lo, v.hi) if isinstance(v, Range)
                                                             else ("choice", v.values) if isinstance(v, Choice) else "free")
        return (type(v).__name__, _same_key(data))
    try:
        hash(v)
    except TypeError:
        return ("id", id(v))
    return ("value", v)


@dataclass(frozen=True)
class Choice:
    """A finite set of admitted values (kept in the given order, duplicates removed).

    At most :data:`MAX_CHOICE_MEMBERS` values; duplicates (``==``) are found
    in one pass (:func:`_same_key`).
    """

    values: tuple
    __motive_open__: ClassVar[bool] = True  # motive.rotation.OPEN_MARK

    def __post_init__(self) -> None:
        vals = self.values if isinstance(self.values, tuple) else tuple(self.values)
        if not vals:
            raise MovementError("Choice(): needs at least one value")
        if len(vals) > MAX_CHOICE_MEMBERS:
            raise MovementError(f"Choice: at most {MAX_CHOICE_MEMBERS:,} values (motive.movement.MAX_CHOICE_MEMBERS), "
                                f"got {len(vals):,}")
        uniq: dict = {}
        for v in vals:
            uniq.setdefault(_same_key(v), v)
        object.__setattr__(self, "values", tuple(uniq.values()))


Number = Union[float, Range, Choice, Free]


def _is_open_value(v: object) -> bool:
    return isinstance(v, (Range, Choice, Free))


# ---------------------------------------------------------------------------
# attribute normalisation


def _number(value: object, path: str, *, positive: bool = False, minimum: float = 0.0, signed: bool = False,
            seconds: bool = False, limit: float = math.inf) -> Number:
    """Validate a numeric attribute: a finite number, Range, Choice of numbers or FREE.

    ``positive``: ``> 0``; ``signed``: any sign, else ``>= minimum``;
    ``seconds`` (durations and delays): at most :data:`MAX_SECONDS`, and a
    positive one (a duration) at least :data:`MIN_DURATION`; ``limit``: at
    most this in size.
    """
    if isinstance(value, Free):
        return value
    if seconds:
        limit = min(limit, MAX_SECONDS)
        if positive:
            minimum = max(minimum, MIN_DURATION)
    if isinstance(value, Range):
        shown = f"range [{value.lo:g}, {value.hi:g}]"
        for b in (value.lo, value.hi):
            _bounds_of(b, path, positive, minimum, signed, seconds, limit, shown)
        return value
    if isinstance(value, Choice):
        return Choice(tuple(_number(v, path, positive=positive, minimum=minimum, signed=signed, seconds=seconds, limit=limit)
                            for v in value.values))
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise MovementError(f"{path}: expected a number, Range, Choice or FREE, got {brief(value)}")
    try:
        v = float(value)
    except OverflowError:
        raise MovementError(f"{path}: must be finite, got an integer of about {_digits(value)} digits") from None
    if not math.isfinite(v):
        raise MovementError(f"{path}: must be finite, got {value!r}")
    _bounds_of(v, path, positive, minimum, signed, seconds, limit, repr(value))
    return v


def _bounds_of(v: float, path: str, positive: bool, minimum: float, signed: bool, seconds: bool, limit: float, shown: str) -> None:
    unit = " s" if seconds else (" rad" if limit == MAX_ANGLE else "")
    if not signed:
        if positive and v <= 0:
            raise MovementError(f"{path}: must be > 0, got {shown}")
        if v < minimum:
            note = " (1 ms)" if seconds and minimum == MIN_DURATION else ""
            raise MovementError(f"{path}: must be >= {minimum:g}{unit}{note}, got {shown}")
    if abs(v) > limit:
        note = " (about 11.6 days)" if seconds and limit == MAX_SECONDS else (" (a million turns, motive.movement.MAX_ANGLE)" if limit == MAX_ANGLE else "")
        raise MovementError(f"{path}: must be at most {limit:g}{unit}" + (" in size" if signed else "") + f"{note}, got {shown}")


def _digits(value: object) -> int:
    """Decimal digits of a (large) integer, without converting it to text."""
    return int(int(value).bit_length() * 0.30103) + 1  # type: ignore[call-overload]




def _axis(value: object, path: str):
    if isinstance(value, Free):
        return value
    if isinstance(value, tuple) and len(value) == 3 and all(type(x) is float for x in value):
        # the common case (an axis already normalised, or rebuilt from data): plain floats
        x, y, z = value
        if not (math.isfinite(x) and math.isfinite(y) and math.isfinite(z)):
            raise MovementError(f"{path}: must be finite, got {value!r}")
        n = math.sqrt(x * x + y * y + z * z)
        if n < 1e-12:
            raise MovementError(f"{path}: a rotation axis cannot have zero length")
        if math.isfinite(n):
            return value if n == 1.0 else (x / n, y / n, z / n)
        return tuple(float(c) for c in R._unit_rows(np.asarray(value)))  # components near 1e308
    if isinstance(value, Choice):
        return Choice(tuple(_axis(v, path) for v in value.values))
    if isinstance(value, (str, bytes)) or (isinstance(value, (list, tuple)) and any(isinstance(x, (bool, np.bool_)) for x in value)):
        raise MovementError(f"{path}: expected an axis of 3 numbers (x, y, z), Choice or FREE, got {brief(value)}")
    try:
        arr = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError, OverflowError):
        raise MovementError(f"{path}: expected an axis of 3 finite numbers (x, y, z), Choice or FREE, got {brief(value)}") from None
    if arr.shape != (3,):
        raise MovementError(f"{path}: expected an axis of 3 numbers, got {brief(value)}")
    if not np.all(np.isfinite(arr)):
        raise MovementError(f"{path}: must be finite, got {brief(value)}")
    with np.errstate(over="ignore"):  # a norm beyond the float range is not zero
        short = float(np.linalg.norm(arr)) < 1e-12
    if short:
        raise MovementError(f"{path}: a rotation axis cannot have zero length")
    return tuple(float(x) for x in R._unit_rows(arr))


def _interp(value: object, path: str):
    if isinstance(value, (Free, InterpFn)):
        return value
    if isinstance(value, Choice):
        return Choice(tuple(_interp(v, path) for v in value.values))
    raise MovementError(f"{path}: expected an interpolation function, Choice or FREE, got {value!r}")


def _split_rotation(rotation: object, path: str) -> tuple[Any, Any]:
    """(angle, axis) from a quaternion, an (angle, axis) pair or FREE."""
    if isinstance(rotation, Free):
        return FREE, FREE
    if isinstance(rotation, tuple) and len(rotation) == 2:
        return rotation
    if isinstance(rotation, Choice):
        raise MovementError(f"{path}: give a Choice for the angle or the axis, not for the whole rotation")
    q = R.check_quaternion(rotation, name=f"{path}.rotation")
    if q.shape != (4,):
        raise MovementError(f"{path}: expected one quaternion (4,), got shape {q.shape}")
    angle, ax = R.as_angle_axis(q)
    return float(angle), tuple(float(x) for x in ax)


# ---------------------------------------------------------------------------
# simple movements


@dataclass(frozen=True)
class SimpleMovement:
    """One joint rotation (Definition 2.4).

    Parameters
    ----------
    angle : float, Range, Choice or FREE
        Radians; any sign and size (``2 pi`` is a full turn).
    axis : (x, y, z), Choice or FREE
        Unit vector in the joint's own frame (normalised here).
    interp : InterpFn, Choice or FREE
        Pace along the rotation.
    duration : float, Range, Choice or FREE
        Seconds, ``> 0``.
    path : Path, optional
        A curved route instead of the fixed-axis rotation (:mod:`motive.paths`:
        a cone, or waypoints). With a path, ``angle`` and ``axis`` do not
        apply and are ``None``.
    """

    angle: Any = FREE
    axis: Any = FREE
    interp: Any = FREE
    duration: Any = FREE
    path: Any = None

    def __post_init__(self) -> None:
        if self.path is not None:
            from .paths import Path

            if not isinstance(self.path, Path):
                raise MovementError(f"path: expected a Cone or Waypoints path, got {self.path!r}")
            for k in ("angle", "axis"):
                v = getattr(self, k)
                if v is not None and not isinstance(v, Free):
                    raise MovementError(f"{k}: a movement with a {self.path.kind} path has no {k} (got {_show(v)})")
                object.__setattr__(self, k, None)
        else:
            object.__setattr__(self, "angle", _number(self.angle, "angle", signed=True, limit=MAX_ANGLE))
            object.__setattr__(self, "axis", _axis(self.axis, "axis"))
        object.__setattr__(self, "interp", _interp(self.interp, "interp"))
        object.__setattr__(self, "duration", _number(self.duration, "duration", positive=True, seconds=True))

    # -- state ----------------------------------------------------------------
    @cached_property
    def is_open(self) -> bool:
        return bool(self.open_attributes())

    def open_attributes(self) -> list[str]:
        """Names of the attributes that are not single values (``path.<name>`` for a path's)."""
        out = [k for k in ("angle", "axis", "interp", "duration") if _is_open_value(getattr(self, k))]
        if self.path is not None:
            out.extend(self.path.open_attributes())
        return out

    @property
    def rotation(self) -> Array:
        """The rotation quaternion ``(4,)``; ``MovementError`` while angle or axis is open.

        For a path, the rotation the whole path amounts to when it does not
        depend on the body (waypoints); a cone's depends on the segment, see
        :meth:`end_rotation`.
        """
        if self.path is not None:
            if self.path.kind == "cone":
                raise MovementError("a cone's end rotation depends on the segment it moves; use end_rotation(segment)")
            return self.path.end_rotation(None)
        if _is_open_value(self.angle) or _is_open_value(self.axis):
            raise MovementError(f"the rotation of an open movement is not one quaternion (angle {_show(self.angle)}, axis {_show(self.axis)})")
        return R.quat(self.angle, self.axis)

    def end_rotation(self, segment: ArrayLike = (0.0, -1.0, 0.0)) -> Array:
        """The rotation ``(4,)`` done by the whole movement, for a segment direction (joint frame).

        Keeps full turns: a fixed-axis rotation by ``2 pi`` gives ``-1``.
        """
        if self.path is not None:
            return self.path.end_rotation(segment)
        return R.exp_map(self.rotvec)

    @property
    def rotvec(self) -> Array:
        """``angle * axis`` ``(3,)``, keeping angles beyond pi (fixed-axis movements)."""
        if self.path is not None:
            raise MovementError(f"a movement with a {self.path.kind} path has no single rotation vector")
        self.rotation  # validates closedness of angle and axis
        return self.angle * np.asarray(self.axis)

    def _require_closed(self, what: str) -> None:
        if self.is_open:
            raise MovementError(f"{what} needs a closed movement; open attributes: {', '.join(self.open_attributes())}")

    # -- closing and membership ----------------------------------------------
    def close(self, **values: Any) -> "SimpleMovement":
        """Bind attributes (``angle=``, ``axis=``, ``interp=``, ``duration=``, ``path=``).

        A bound value must be admitted by the open attribute it replaces;
        otherwise ``MovementError`` names the attribute, value and range. An
        attribute already closed may only be bound to its own value. A path's
        attributes are bound by name too: ``close(half_angle=0.4)``.
        """
        path_keys = {"half_angle", "tilt", "turns"}
        unknown = set(values) - {"angle", "axis", "interp", "duration", "path"} - path_keys
        if unknown:
            raise MovementError(f"close: unknown {plural('attribute', len(unknown))} {sorted(unknown)}; expected angle, axis, interp, duration, path")
        new: dict[str, Any] = {}
        path_values = {k: values.pop(k) for k in list(values) if k in path_keys}
        if path_values:
            if self.path is None or self.path.kind != "cone":
                raise MovementError(f"close: {', '.join(sorted(path_values))} belong to a cone path, and this movement has none")
            pnew = {}
            for k, v in path_values.items():
                checked = _axis(v, f"path.{k}") if k == "tilt" else _number(v, f"path.{k}", positive=True, limit=MAX_TURNS if k == "turns" else math.inf)
                kind = "axis" if k == "tilt" else k
                if _is_open_value(checked):
                    pnew[k] = _narrow(getattr(self.path, k), checked, kind)
                elif not _attr_admits(getattr(self.path, k), checked, kind):
                    raise MovementError(f"close: path.{k}={_show(checked)} is outside {_show(getattr(self.path, k))}")
                else:
                    pnew[k] = checked
            new["path"] = replace(self.path, **pnew)
        for k, v in values.items():
            if k == "path":
                if not _path_admits(self.path, v):
                    raise MovementError(f"close: path {v!r} is not admitted by {self.path!r}")
                new[k] = v
                continue
            checked = {"angle": lambda x: _number(x, "angle", signed=True, limit=MAX_ANGLE), "axis": lambda x: _axis(x, "axis"),
                       "interp": lambda x: _interp(x, "interp"), "duration": lambda x: _number(x, "duration", positive=True, seconds=True)}[k](v)
            if _is_open_value(checked):
                new[k] = _narrow(getattr(self, k), checked, k)
                continue
            if not _attr_admits(getattr(self, k), checked, k):
                raise MovementError(f"close: {k}={_show(checked)} is outside {_show(getattr(self, k))}")
            new[k] = checked
        return replace(self, **new)

    def admits(self, other: "SimpleMovement") -> bool:
        """Whether the closed movement ``other`` is one of the movements this one stands for.

        A rotation by ``a`` about ``n`` is also read as ``-a`` about ``-n``.
        Numbers compare with a relative tolerance of 1e-9. Paths must be of
        the same kind with every attribute admitted.
        """
        if not isinstance(other, SimpleMovement):
            return False
        if other.is_open:
            raise MovementError(f"admits: expected a closed movement, got open attributes {other.open_attributes()}")
        ok_interp = _attr_admits(self.interp, other.interp, "interp")
        ok_dur = _attr_admits(self.duration, other.duration, "duration")
        if not (ok_interp and ok_dur):
            return False
        if self.path is not None or other.path is not None:
            return _path_admits(self.path, other.path)
        for a, n in ((other.angle, other.axis), (-other.angle, tuple(-x for x in other.axis))):
            if _attr_admits(self.angle, a, "angle") and _attr_admits(self.axis, n, "axis"):
                return True
        return False

    def sample_member(self, rng: np.random.Generator) -> "SimpleMovement":
        """One closed member drawn with ``rng`` (see :meth:`SuperMovement.members`)."""
        if self.path is not None:
            path = self.path
            if path.kind == "cone" and path.is_open:
                path = replace(path, half_angle=_draw(path.half_angle, rng, "half_angle"),
                               tilt=_draw(path.tilt, rng, "axis"), turns=_draw(path.turns, rng, "turns"))
            return SimpleMovement(None, None, _draw(self.interp, rng, "interp"), _draw(self.duration, rng, "duration"), path)
        return SimpleMovement(
            _draw(self.angle, rng, "angle"),
            _draw(self.axis, rng, "axis"),
            _draw(self.interp, rng, "interp"),
            _draw(self.duration, rng, "duration"),
        )

    def members(self, count: int, seed: int = 0) -> list["SimpleMovement"]:
        """``count`` closed members (0 to :data:`MAX_MEMBERS`), reproducible from ``seed``."""
        count = check_member_count(count)
        rng = np.random.default_rng(seed)
        return [self.sample_member(rng) for _ in range(count)]

    # -- plain data -----------------------------------------------------------
    def to_dict(self) -> dict[str, Any]:
        if self.path is not None:
            return {"path": self.path.to_dict(), "interp": _interp_to_data(self.interp), "duration": _num_to_data(self.duration)}
        return {
            "angle": _num_to_data(self.angle),
            "axis": _axis_to_data(self.axis),
            "interp": _interp_to_data(self.interp),
            "duration": _num_to_data(self.duration),
        }

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> "SimpleMovement":
        if data.get("path") is not None:
            from .paths import path_from_dict

            return cls(None, None, _interp_from_data(data.get("interp", "free")), _num_from_data(data.get("duration", "free")),
                       path_from_dict(data["path"]))
        return cls(
            _num_from_data(data.get("angle", "free")),
            _axis_from_data(data.get("axis", "free")),
            _interp_from_data(data.get("interp", "free")),
            _num_from_data(data.get("duration", "free")),
        )

    def __repr__(self) -> str:
        if self.path is not None:
            return f"simple(path={self.path!r}, interp={_show(self.interp)}, duration={_show(self.duration)})"
        return f"simple(angle={_show(self.angle)}, axis={_show(self.axis)}, interp={_show(self.interp)}, duration={_show(self.duration)})"


def _path_admits(open_p: Any, p: Any) -> bool:
    if open_p is None or p is None:
        return open_p is None and p is None
    if open_p.kind != p.kind:
        return False
    if open_p.kind == "cone":
        return (
            open_p.twist == p.twist
            and _attr_admits(open_p.half_angle, p.half_angle, "half_angle")
            and _attr_admits(open_p.tilt, p.tilt, "axis")
            and _attr_admits(open_p.turns, p.turns, "turns")
        )
    a, b = np.asarray(open_p.orientations), np.asarray(p.orientations)
    return a.shape == b.shape and bool(np.all(R.angle_between(a, b) < 1e-9))


def simple(rotation: Any = FREE, interp: Any = FREE, duration: Any = FREE, *, path: Any = None) -> SimpleMovement:
    """A simple movement, as the reference writes it: ``simple(quat(a, axis), interp, duration)``.

    ``rotation`` is a quaternion ``(4,)`` (its angle is read back in
    ``[0, 2 pi)``), an ``(angle, axis)`` pair whose parts may be open
    (``(Range(0.5, 1.0), axis(-1, 0, 0))``, ``(0.5, FREE)``), or :data:`FREE`.
    Use the pair form for a full turn or more, which a quaternion cannot tell
    from rest. ``path=`` gives a curved route instead (:mod:`motive.paths`),
    with no rotation.
    """
    if path is not None:
        if not isinstance(rotation, Free):
            raise MovementError("simple: give a rotation or a path, not both")
        try:
            return SimpleMovement(None, None, interp, duration, path)
        except MovementError as exc:
            raise MovementError(f"simple: {exc}") from None
    angle, ax = _split_rotation(rotation, "simple")
    try:
        return SimpleMovement(angle, ax, interp, duration)
    except MovementError as exc:
        raise MovementError(f"simple: {exc}") from None


# ---------------------------------------------------------------------------
# super movements


@dataclass(frozen=True)
class Step:
    """``(delay, movement)``: wait ``delay`` seconds after the previous movement on the joint ends."""

    delay: Any
    movement: SimpleMovement

    def __post_init__(self) -> None:
        object.__setattr__(self, "delay", _number(self.delay, "delay", minimum=0.0, seconds=True))
        if not isinstance(self.movement, SimpleMovement):
            raise MovementError(f"a step needs a SimpleMovement, got {self.movement!r}")

    @property
    def is_open(self) -> bool:
        return _is_open_value(self.delay) or self.movement.is_open


def _steps(joint: str, seq: object) -> tuple[Step, ...]:
    if isinstance(seq, (SimpleMovement, Step)):
        seq = [seq]
    if not isinstance(seq, Iterable) or isinstance(seq, (str, bytes)):
        raise MovementError(f"{joint}: expected a list of (delay, simple movement) pairs, got {seq!r}")
    out = []
    for i, item in enumerate(seq):
        path = f"{joint}[{i}]"
        try:
            if isinstance(item, Step):
                out.append(item)
            elif isinstance(item, SimpleMovement):
                out.append(Step(0.0, item))
            elif isinstance(item, (tuple, list)) and len(item) == 2:
                out.append(Step(item[0], item[1]))
            else:
                raise MovementError(f"expected a (delay, simple movement) pair, got {item!r}")
        except MovementError as exc:
            raise MovementError(f"{path}: {exc}") from None
    return tuple(out)


@dataclass(frozen=True)
class SuperMovement:
    """Simple movement sequences on several joints (Definition 2.5).

    Build with :func:`super_movement`. ``tracks`` is a tuple of
    ``(joint, steps)`` in the order given; a joint appears once.
    """

    tracks: tuple[tuple[str, tuple[Step, ...]], ...]
    name: str = ""

    def __post_init__(self) -> None:
        tracks = tuple((str(j), tuple(s)) for j, s in self.tracks)
        names = [j for j, _ in tracks]
        dup = sorted({j for j in names if names.count(j) > 1})
        if dup:
            raise MovementError(f"super movement: {plural('joint', len(dup))} {dup} {'appears' if len(dup) == 1 else 'appear'} twice; give each joint one sequence")
        object.__setattr__(self, "tracks", tracks)

    # -- access ---------------------------------------------------------------
    @property
    def joints(self) -> tuple[str, ...]:
        return tuple(j for j, _ in self.tracks)

    def __getitem__(self, joint: str) -> tuple[Step, ...]:
        for j, s in self.tracks:
            if j == joint:
                return s
        raise KeyError(f"the movement has no track for joint {joint!r}; it moves {', '.join(self.joints) or 'no joint'}")

    def __iter__(self) -> Iterator[tuple[str, tuple[Step, ...]]]:
        return iter(self.tracks)

    def __len__(self) -> int:
        return len(self.tracks)

    def steps(self) -> Iterator[tuple[str, int, Step]]:
        """Every ``(joint, index, step)``."""
        for j, seq in self.tracks:
            for i, s in enumerate(seq):
                yield j, i, s

    @property
    def step_count(self) -> int:
        return sum(len(s) for _, s in self.tracks)

    @cached_property
    def is_open(self) -> bool:
        return any(s.is_open for _, _, s in self.steps())

    def open_attributes(self) -> list[str]:
        """Paths of the open attributes, e.g. ``["right_shoulder[0].angle"]``."""
        out = []
        for j, i, s in self.steps():
            if _is_open_value(s.delay):
                out.append(f"{j}[{i}].delay")
            out.extend(f"{j}[{i}].{a}" for a in s.movement.open_attributes())
        return out

    def _require_closed(self, what: str) -> None:
        if self.is_open:
            raise MovementError(f"{what} needs a closed movement; open attributes: {', '.join(self.open_attributes())}")

    @property
    def end(self) -> float:
        """Time (s) at which the last movement ends (closed movements only)."""
        self._require_closed("end")
        return max((sum(s.delay + s.movement.duration for s in seq) for _, seq in self.tracks), default=0.0)

    def end_bounds(self) -> tuple[float, float]:
        """Smallest and largest end time over the admitted members (``inf`` if unbounded)."""
        lo_all, hi_all = 0.0, 0.0
        for _, seq in self.tracks:
            lo = sum(_bounds(s.delay, 0.0)[0] + _bounds(s.movement.duration, 0.0)[0] for s in seq)
            hi = sum(_bounds(s.delay, math.inf)[1] + _bounds(s.movement.duration, math.inf)[1] for s in seq)
            lo_all, hi_all = max(lo_all, lo), max(hi_all, hi)
        return lo_all, hi_all

    # -- closing and membership ----------------------------------------------
    def close(self, bindings: Mapping[str, Any] | None = None, **by_path: Any) -> "SuperMovement":
        """Bind attributes by path: ``m.close({"right_elbow[0].duration": 2.0})``.

        Paths are ``joint[index].attribute`` with attribute one of ``angle``,
        ``axis``, ``interp``, ``duration``, ``delay``. Values outside the
        open attribute are refused (``MovementError``). Attributes not bound
        stay as they are; check :attr:`is_open` for the result.
        """
        binds = dict(bindings or {})
        binds.update(by_path)
        tracks = {j: list(seq) for j, seq in self.tracks}
        for path, value in binds.items():
            joint, idx, attr = _parse_path(path)
            if joint not in tracks or not (0 <= idx < len(tracks[joint])):
                raise MovementError(f"close: no step {joint}[{idx}] in this movement")
            step = tracks[joint][idx]
            try:
                if attr == "delay":
                    v = _number(value, "delay", minimum=0.0, seconds=True)
                    if _is_open_value(v):
                        v = _narrow(step.delay, v, "delay")
                    elif not _attr_admits(step.delay, v, "delay"):
                        raise MovementError(f"delay={_show(v)} is outside {_show(step.delay)}")
                    tracks[joint][idx] = Step(v, step.movement)
                else:
                    tracks[joint][idx] = Step(step.delay, step.movement.close(**{attr: value}))
            except MovementError as exc:
                raise MovementError(f"close {path}: {str(exc).removeprefix('close: ')}") from None
        return SuperMovement(tuple((j, tuple(s)) for j, s in tracks.items()), self.name)

    def admits(self, other: "SuperMovement") -> bool:
        """Whether the closed ``other`` is a member: same joints, same step counts, each step admitted."""
        if not isinstance(other, SuperMovement):
            return False
        other._require_closed("admits")
        if set(self.joints) != set(other.joints):
            return False
        for j, seq in self.tracks:
            oseq = other[j]
            if len(seq) != len(oseq):
                return False
            for s, o in zip(seq, oseq):
                if not _attr_admits(s.delay, o.delay, "delay") or not s.movement.admits(o.movement):
                    return False
        return True

    def sample_member(self, rng: np.random.Generator) -> "SuperMovement":
        return SuperMovement(
            tuple((j, tuple(Step(_draw(s.delay, rng, "delay"), s.movement.sample_member(rng)) for s in seq)) for j, seq in self.tracks),
            self.name,
        )

    def members(self, count: int, seed: int = 0) -> list["SuperMovement"]:
        """``count`` closed members drawn reproducibly from ``seed``.

        Ranges are drawn uniformly, choices with equal weight. Free
        attributes draw from documented defaults: angle uniform in
        ``[0, pi]``, axis uniform on the sphere, interpolation one of linear
        and the three easing presets, duration uniform in ``[0.5, 4]`` s,
        delay uniform in ``[0, 1]`` s. ``count`` is 0 to :data:`MAX_MEMBERS`
        (else ``MovementError``, before any is drawn).
        """
        count = check_member_count(count)
        rng = np.random.default_rng(seed)
        return [self.sample_member(rng) for _ in range(count)]

    # -- plain data -----------------------------------------------------------
    def to_dict(self) -> dict[str, Any]:
        return {
            "name": self.name,
            "tracks": {j: [{"delay": _num_to_data(s.delay), **s.movement.to_dict()} for s in seq] for j, seq in self.tracks},
        }

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> "SuperMovement":
        tracks = []
        for j, seq in data.get("tracks", {}).items():
            tracks.append((j, tuple(Step(_num_from_data(s.get("delay", 0.0)), SimpleMovement.from_dict(s)) for s in seq)))
        return cls(tuple(tracks), data.get("name", ""))

    def renamed(self, name: str) -> "SuperMovement":
        return replace(self, name=name)

    def __repr__(self) -> str:
        inner = ", ".join(f"{j}: [{', '.join(f'({_show(s.delay)}, {s.movement!r})' for s in seq)}]" for j, seq in self.tracks)
        label = f"{self.name!r}, " if self.name else ""
        return f"super_movement({label}{{{inner}}})"


def super_movement(tracks: Mapping[str, Any] | Iterable[tuple[str, Any]], name: str = "") -> SuperMovement:
    """Build a :class:`SuperMovement` from ``{joint: [(delay, simple), ...]}``.

    A bare simple movement in a sequence means delay 0. Joint names are
    checked against a body when the movement is applied.
    """
    items = tracks.items() if isinstance(tracks, Mapping) else tracks
    return SuperMovement(tuple((str(j), _steps(str(j), seq)) for j, seq in items), name)


def cycle(steps: Sequence[Any], count: int) -> list[Any]:
    """The first ``count`` items of ``steps`` repeated: the reference's ``(take count (cycle steps))``."""
    if count < 0:
        raise MovementError(f"cycle: count must be >= 0, got {count}")
    if not steps:
        raise MovementError("cycle: needs at least one step")
    return [steps[i % len(steps)] for i in range(count)]


def check_member_count(count: Any, what: str = "members") -> int:
    """``count`` as an int when it is a whole number from 0 to :data:`MAX_MEMBERS`; ``MovementError`` naming ``what`` otherwise."""
    if isinstance(count, (bool, np.bool_)) or not isinstance(count, (int, np.integer)):
        raise MovementError(f"{what}: expected a whole number from 0 to {MAX_MEMBERS:,}, got {brief(count)}")
    if not 0 <= count <= MAX_MEMBERS:
        raise MovementError(f"{what}: must be from 0 to {MAX_MEMBERS:,} (motive.movement.MAX_MEMBERS), got {int(count):,}")
    return int(count)


def is_open(movement: SimpleMovement | SuperMovement) -> bool:
    """Whether any attribute of the movement is not a single value."""
    return movement.is_open


# ---------------------------------------------------------------------------
# helpers for attribute values


def _parse_path(path: str) -> tuple[str, int, str]:
    try:
        joint, rest = path.split("[", 1)
        idx_text, attr = rest.split("].", 1)
        idx = int(idx_text)
    except ValueError:
        raise MovementError(f"bad attribute path {path!r}; expected joint[index].attribute, e.g. right_elbow[0].duration") from None
    attr = attr.removeprefix("path.") if attr.startswith("path.") else attr
    if attr not in ("angle", "axis", "interp", "duration", "delay", "path", "half_angle", "tilt", "turns"):
        raise MovementError(f"bad attribute path {path!r}: unknown attribute {attr!r}")
    return joint, idx, attr


def _attr_admits(open_v: Any, v: Any, kind: str) -> bool:
    if isinstance(open_v, Free):
        return True
    if isinstance(open_v, Choice):
        return any(_attr_admits(c, v, kind) for c in open_v.values)
    if isinstance(v, (Range, Choice, Free)):
        return False
    if isinstance(open_v, Range):
        return v in open_v
    if kind == "axis":
        return bool(np.allclose(open_v, v, atol=1e-9, rtol=0))
    if kind == "interp":
        return open_v == v
    return math.isclose(float(open_v), float(v), rel_tol=_TOL, abs_tol=_TOL)


def _narrow(current: Any, new: Any, kind: str) -> Any:
    """Replace an open attribute by a narrower open one, refusing values it does not admit."""
    if isinstance(current, Free):
        return new
    if isinstance(new, Range) and isinstance(current, Range):
        if new.lo in current and new.hi in current:
            return new
    elif isinstance(new, Choice):
        if all(_attr_admits(current, v, kind) for v in new.values):
            return new
    raise MovementError(f"close: {kind}={_show(new)} is not within {_show(current)}")


def _bounds(v: Any, free_hi: float) -> tuple[float, float]:
    if isinstance(v, Free):
        return 0.0, free_hi
    if isinstance(v, Range):
        return v.lo, v.hi
    if isinstance(v, Choice):
        vals = [_bounds(x, free_hi) for x in v.values]
        return min(a for a, _ in vals), max(b for _, b in vals)
    return float(v), float(v)


_FREE_INTERPS = (LINEAR, Ease("in_out"), Ease("in"), Ease("out"))


def _draw(v: Any, rng: np.random.Generator, kind: str) -> Any:
    if isinstance(v, Choice):
        return _draw(v.values[int(rng.integers(len(v.values)))], rng, kind)
    if isinstance(v, Range):
        return float(rng.uniform(v.lo, v.hi))
    if isinstance(v, Free):
        if kind == "angle":
            return float(rng.uniform(0.0, math.pi))
        if kind == "axis":
            x = rng.normal(size=3)
            return tuple(x / np.linalg.norm(x))
        if kind == "interp":
            return _FREE_INTERPS[int(rng.integers(len(_FREE_INTERPS)))]
        if kind == "duration":
            return float(rng.uniform(0.5, 4.0))
        if kind == "half_angle":
            return float(rng.uniform(0.1, 1.2))
        if kind == "turns":
            return float(rng.integers(1, 4))
        return float(rng.uniform(0.0, 1.0))
    return v


def _show(v: Any) -> str:
    if isinstance(v, Free):
        return "FREE"
    if isinstance(v, Range):
        return f"Range({v.lo:g}, {v.hi:g})"
    if isinstance(v, Choice):
        return "Choice(" + ", ".join(_show(x) for x in v.values) + ")"
    if isinstance(v, tuple):
        return "(" + ", ".join(f"{x:.6g}" for x in v) + ")"
    if isinstance(v, float):
        return f"{v:.6g}"
    return repr(v)


# plain-data encoding: a number, [x, y, z], an interp dict, "free",
# {"range": [lo, hi]} or {"choice": [...]}


def _open_to_data(v: Any, leaf) -> Any:
    if isinstance(v, Free):
        return "free"
    if isinstance(v, Range):
        return {"range": [v.lo, v.hi]}
    if isinstance(v, Choice):
        return {"choice": [leaf(x) for x in v.values]}
    return leaf(v)


def _open_from_data(d: Any, leaf) -> Any:
    if d == "free" or d is None:
        return FREE
    if isinstance(d, Mapping) and "range" in d:
        lo, hi = d["range"]
        return Range(lo, hi)
    if isinstance(d, Mapping) and "choice" in d:
        return Choice(tuple(leaf(x) for x in d["choice"]))
    return leaf(d)


def _num_to_data(v: Any) -> Any:
    return _open_to_data(v, float)


def _num_from_data(d: Any) -> Any:
    return _open_from_data(d, float)


def _axis_to_data(v: Any) -> Any:
    return _open_to_data(v, list)


def _axis_from_data(d: Any) -> Any:
    return _open_from_data(d, tuple)


def _interp_to_data(v: Any) -> Any:
    return _open_to_data(v, lambda f: f.to_dict())


def _interp_from_data(d: Any) -> Any:
    if isinstance(d, Mapping) and "kind" in d:
        return interp_from_dict(d)
    return _open_from_data(d, interp_from_dict)
