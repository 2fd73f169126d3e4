"""Attribute values in library text: parsing and writing them back.

=============  ==========================================  =====================
attribute      text                                         value
=============  ==========================================  =====================
angle          ``0.7854``, ``"45deg"``, ``"-30 deg"``,       radians (float)
               ``"1.2rad"``
duration       ``3.5``, ``"3.5s"``, ``"750ms"``              seconds, > 0
delay          ``1``, ``"250ms"`` (omitted: 0)               seconds, >= 0
axis           ``[-1, 0, 0]``, ``"-x"``, ``"y"``, ``"z"``    unit 3-vector
interp         ``[10, 0, 0, -5, -5]`` (accelerations),       interpolation
               ``"linear"``, ``"ease_in_out"``, ``"ease_in"``,  function
               ``"ease_out"``, or a table with ``kind``
any of them    ``"free"`` (or omitted), ``{range = [lo, hi]}``  open values
               (numbers only), ``{choice = [v1, v2, ...]}``
=============  ==========================================  =====================

Parsers raise ``ValueError`` with a short message (no key path); the reader
adds file, line and key. Writers produce text that parses back to exactly the
same value (floats are written with ``repr``; angles that are a short number of
degrees are written as ``"45deg"``).
"""

from __future__ import annotations

import difflib
import math
import re
from typing import Any, Callable, Mapping

import numpy as np

from .._text import plural
from ..movement import FREE, MAX_CHOICE_MEMBERS, Choice, Free, Range
from ..timing import LINEAR, Ease, InterpFn, interp, interp_from_dict
from .errors import brief

__all__ = [
    "parse_angle",
    "parse_seconds",
    "parse_axis",
    "parse_interp",
    "parse_open",
    "unit_fixed_point",
    "format_angle",
    "format_seconds",
    "format_axis",
    "format_interp",
    "format_open",
    "format_value",
]

_UNIT = re.compile(r"^\s*([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)\s*([A-Za-z]*)\s*$")
_AXES = {"x": (1.0, 0.0, 0.0), "y": (0.0, 1.0, 0.0), "z": (0.0, 0.0, 1.0)}


def _plain_number(v: Any) -> float | int:
    """A finite int or float (not a boolean); ``ValueError`` otherwise, an integer beyond float range included."""
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        raise ValueError(f"expected a number, got {brief(v)}")
    try:
        finite = math.isfinite(v)
    except OverflowError:  # an integer of more than 308 digits
        raise ValueError(f"must be finite, got an integer of about {int(v.bit_length() * 0.30103) + 1} digits "
                         "(beyond the float range, about 1.8e308)") from None
    if not finite:
        raise ValueError(f"must be finite, got {brief(v)}")
    return v


def parse_vector(v: Any, size: int, what: str) -> tuple[float, ...]:
    """``size`` finite numbers (not booleans) as floats, e.g. a body offset ``[x, y, z]``."""
    if not isinstance(v, (list, tuple)) or len(v) != size:
        raise ValueError(f"expected {what} of {size} numbers, got {brief(v)}")
    out = []
    for i, x in enumerate(v):
        try:
            out.append(float(_plain_number(x)))
        except ValueError as exc:
            raise ValueError(f"{what}, component {i}: {exc}") from None
    return tuple(out)


def _with_unit(v: Any, units: dict[str, float], what: str) -> float | int:
    if isinstance(v, str):
        m = _UNIT.match(v)
        if not m or m.group(2).lower() not in units:
            raise ValueError(f"expected {what}, got {brief(v)}")
        x = float(m.group(1))
        factor = units[m.group(2).lower()]
        return x if factor == 1.0 else (math.radians(x) if factor == -1.0 else x * factor)
    return _plain_number(v)


def parse_angle(v: Any) -> float | int:
    """Radians from a number (radians) or a string ``"45deg"`` / ``"0.5rad"``."""
    return _with_unit(v, {"": 1.0, "rad": 1.0, "deg": -1.0}, 'an angle (radians, or a string like "45deg")')


def parse_seconds(v: Any) -> float | int:
    """Seconds from a number or a string ``"2s"`` / ``"250ms"``."""
    return _with_unit(v, {"": 1.0, "s": 1.0, "ms": 0.001}, 'a time in seconds (a number, or a string like "2s" or "250ms")')


def unit_fixed_point(v: Any) -> tuple[float, ...]:
    """``v / |v|`` repeated until normalising no longer changes it.

    The core normalises axes and quaternions on construction; handing it a
    fixed point makes read -> write -> read exact to the last bit.
    """
    a = np.asarray(v, dtype=np.float64)
    m = float(np.max(np.abs(a))) if a.size else 0.0
    if math.isfinite(m) and (m > 1e150 or 0 < m < 1e-150):
        a = a / m  # components near 1e308 would overflow the norm (others are left alone: the result is a fixed point)
    for _ in range(8):
        b = a / np.linalg.norm(a)
        if np.array_equal(a, b):
            break
        a = b
    return tuple(float(x) for x in a)


def parse_axis(v: Any) -> tuple[float, float, float]:
    """A unit axis from ``[x, y, z]`` or ``"x"``, ``"-y"``, ``"+z"``."""
    if isinstance(v, str):
        s = v.strip().lower()
        sign = -1.0 if s.startswith("-") else 1.0
        s = s.lstrip("+-")
        if s not in _AXES:
            raise ValueError(f'expected an axis [x, y, z] or one of "x", "-x", "y", "-y", "z", "-z", got {brief(v)}')
        return tuple(sign * c + 0.0 for c in _AXES[s])  # type: ignore[return-value]  # + 0.0: no -0.0
    if not isinstance(v, (list, tuple)) or len(v) != 3:
        raise ValueError(f"expected an axis of 3 numbers [x, y, z], got {brief(v)}")
    vals = [_plain_number(x) for x in v]
    if math.hypot(*vals) < 1e-12:
        raise ValueError("a rotation axis cannot have zero length")
    return unit_fixed_point(vals)  # type: ignore[return-value]


_NAMED_INTERPS: dict[str, InterpFn] = {
    "linear": LINEAR,
    "ease_in_out": Ease("in_out"),
    "ease_in": Ease("in"),
    "ease_out": Ease("out"),
}


def parse_interp(v: Any) -> InterpFn:
    """An interpolation function from accelerations, a name or a ``{kind = ...}`` table."""
    if isinstance(v, str):
        if v not in _NAMED_INTERPS:
            near = difflib.get_close_matches(v, list(_NAMED_INTERPS), n=1)
            raise ValueError(f"unknown interpolation {brief(v)}; " + (f"did you mean {near[0]!r}? " if near else "")
                             + f"expected {', '.join(_NAMED_INTERPS)}, an array of accelerations or a table with kind")
        return _NAMED_INTERPS[v]
    if isinstance(v, list):
        return interp([_plain_number(x) for x in v])
    if isinstance(v, Mapping) and "kind" in v:
        return interp_from_dict(_interp_table(v))  # strict: unknown keys, strings and booleans for numbers refused
    raise ValueError(f"expected an interpolation (accelerations [..], \"linear\", \"ease_in_out\", ... or a table with kind), got {brief(v)}")


def _interp_table(v: Mapping) -> dict:
    """Let the ``first``/``second`` of a combined function be written in the short forms too."""
    d = dict(v)
    if d.get("kind") != "combined":
        return d
    for k in ("first", "second"):
        if k in d:
            try:
                d[k] = parse_interp(d[k]).to_dict()
            except ValueError as exc:
                raise ValueError(f"{k}: {exc}") from None
    return d


def parse_orientation(v: Any) -> tuple[float, float, float, float]:
    """A unit quaternion from ``{angle = ..., axis = ...}`` or ``{quat = [w, x, y, z]}``."""
    from .. import rotation as R

    if not isinstance(v, Mapping):
        raise ValueError(f"expected {{angle = ..., axis = [x, y, z]}} or {{quat = [w, x, y, z]}}, got {brief(v)}")
    keys = set(v)
    if keys == {"quat"}:
        if not isinstance(v["quat"], list) or len(v["quat"]) != 4:
            raise ValueError(f"quat: expected 4 numbers [w, x, y, z] (scalar first), got {brief(v['quat'])}")
        raw = np.asarray([_plain_number(x) for x in v["quat"]], dtype=np.float64)
        m = float(np.max(np.abs(raw)))
        q = R.normalize(raw / m if m > 1e150 else raw)  # scaled first: components near 1e308 would overflow
    elif keys == {"angle", "axis"}:
        q = R.quat(float(parse_angle(v["angle"])), parse_axis(v["axis"]))
    else:
        raise ValueError(f"expected keys angle and axis, or quat; got {', '.join(sorted(keys)) or 'none'}")
    return tuple(float(x) for x in q)  # type: ignore[return-value]


def parse_path(v: Any):
    """A curved path: ``{kind = "cone", half_angle, tilt, turns, twist}`` or
    ``{kind = "waypoints", orientations = [{angle, axis} | {quat}, ...]}``."""
    from ..paths import Cone, Waypoints

    if not isinstance(v, Mapping) or v.get("kind") not in ("cone", "waypoints"):
        raise ValueError(f'expected a path table with kind = "cone" or "waypoints", got {brief(v)}')
    if v["kind"] == "cone":
        unknown = set(v) - {"kind", "half_angle", "tilt", "turns", "twist"}
        if unknown:
            raise ValueError(f"unknown {plural('key', len(unknown))} {sorted(unknown)} in a cone path; it has half_angle, tilt, turns, twist")
        if "half_angle" not in v:
            raise ValueError("a cone path needs half_angle")
        return Cone(
            parse_open(v["half_angle"], parse_angle, numeric=True),
            parse_open(v.get("tilt", "-x"), parse_axis, numeric=False),
            parse_open(v.get("turns", 1), _plain_number, numeric=True),
            _flag(v.get("twist", False), "twist"),
        )
    unknown = set(v) - {"kind", "orientations"}
    if unknown:
        raise ValueError(f"unknown {plural('key', len(unknown))} {sorted(unknown)} in a waypoints path; it has orientations")
    ors = v.get("orientations")
    if not isinstance(ors, list) or not ors:
        raise ValueError("a waypoints path needs orientations = [{angle = ..., axis = ...}, ...]")
    return Waypoints(tuple(parse_orientation(o) for o in ors))


def _flag(v: Any, what: str) -> bool:
    if not isinstance(v, bool):
        raise ValueError(f"{what}: expected true or false, got {brief(v)}")
    return v


def parse_open(v: Any, leaf: Callable[[Any], Any], *, numeric: bool) -> Any:
    """``"free"``, ``{range = [lo, hi]}``, ``{choice = [...]}`` or a single value parsed by ``leaf``."""
    if isinstance(v, str) and v.strip().lower() == "free":
        return FREE
    if isinstance(v, Mapping) and ("range" in v or "choice" in v):
        if len(v) != 1:
            raise ValueError(f"an open value has one key, range or choice; got {sorted(v)}")
        if "range" in v:
            if not numeric:
                raise ValueError("a range needs numbers; use {choice = [...]} here")
            r = v["range"]
            if not isinstance(r, list) or len(r) != 2:
                raise ValueError(f"range: expected [lo, hi], got {brief(r)}")
            lo, hi = leaf(r[0]), leaf(r[1])
            if lo > hi:
                raise ValueError(f"range: lo must not exceed hi, got [{brief(r[0])}, {brief(r[1])}]")
            return Range(lo, hi)
        c = v["choice"]
        if not isinstance(c, list) or not c:
            raise ValueError(f"choice: expected a non-empty array, got {brief(c)}")
        if len(c) > MAX_CHOICE_MEMBERS:  # before a value is parsed
            raise ValueError(f"choice: at most {MAX_CHOICE_MEMBERS:,} values (motive.movement.MAX_CHOICE_MEMBERS), got {len(c):,}")
        return Choice(tuple(leaf(x) for x in c))
    return leaf(v)


# ---------------------------------------------------------------------------
# writing


def _float(x: float) -> str:
    x = float(x)
    if x == 0.0 and math.copysign(1.0, x) < 0:
        return "-0.0"
    if x.is_integer() and abs(x) < 1e15:
        return str(int(x))
    return repr(x)


def format_angle(x: float) -> str:
    """``"45deg"`` when a short degree value reads back exactly, else radians."""
    d = math.degrees(x)
    for digits in (0, 1, 2, 3):
        s = f"{d:.{digits}f}"
        if math.radians(float(s)) == x:
            if "." in s:
                s = s.rstrip("0").rstrip(".")
            return f'"{s}deg"'
    return _float(x)


def format_seconds(x: float) -> str:
    return _float(x)


def format_axis(a: Any) -> str:
    return "[" + ", ".join(_float(c) for c in a) + "]"


def format_interp(f: InterpFn) -> str:
    for name, g in _NAMED_INTERPS.items():
        if f == g:
            return f'"{name}"'
    if f.kind == "profile":
        return "[" + ", ".join(_float(a) for a in f.accelerations) + "]"  # type: ignore[attr-defined]
    return format_value(f.to_dict())


def format_open(v: Any, leaf: Callable[[Any], str]) -> str:
    if isinstance(v, Free):
        return '"free"'
    if isinstance(v, Range):
        return f"{{range = [{leaf(v.lo)}, {leaf(v.hi)}]}}"
    if isinstance(v, Choice):
        return "{choice = [" + ", ".join(leaf(x) for x in v.values) + "]}"
    return leaf(v)


_BARE = re.compile(r"^[A-Za-z0-9_-]+$")


def format_path(p: Any) -> str:
    """Inline table of a path (the inverse of :func:`parse_path`)."""
    if p.kind == "cone":
        parts = [f'kind = "cone"', f"half_angle = {format_open(p.half_angle, format_angle)}",
                 f"tilt = {format_open(p.tilt, format_axis)}", f"turns = {format_open(p.turns, _float)}"]
        if p.twist:
            parts.append("twist = true")
        return "{" + ", ".join(parts) + "}"
    qs = ", ".join(f"{{quat = [{', '.join(_float(x) for x in q)}]}}" for q in p.orientations)
    return f'{{kind = "waypoints", orientations = [{qs}]}}'


def format_key(k: str) -> str:
    """A bare key when TOML allows one, else a quoted key."""
    return k if _BARE.match(k) else format_string(k)


def format_string(s: str) -> str:
    out = ['"']
    for ch in s:
        if ch == '"':
            out.append('\\"')
        elif ch == "\\":
            out.append("\\\\")
        elif ch == "\n":
            out.append("\\n")
        elif ch == "\t":
            out.append("\\t")
        elif ord(ch) < 0x20 or ord(ch) == 0x7F:
            out.append(f"\\u{ord(ch):04x}")
        else:
            out.append(ch)
    out.append('"')
    return "".join(out)


def format_value(v: Any) -> str:
    """Plain data (str, int, float, bool, list, dict) as one-line TOML."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if not math.isfinite(v):
            raise ValueError(f"cannot write a non-finite number {brief(v)}")
        return repr(v)
    if isinstance(v, str):
        return format_string(v)
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(format_value(x) for x in v) + "]"
    if isinstance(v, Mapping):
        if not v:
            return "{}"
        return "{" + ", ".join(f"{format_key(k)} = {format_value(x)}" for k, x in v.items()) + "}"
    raise ValueError(f"cannot write {type(v).__name__} {brief(v)} as TOML (use strings, numbers, booleans, arrays and tables)")
