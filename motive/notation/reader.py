"""Reading library files (TOML) into entries, reporting every problem.

See ``library/README.md`` for the format. In short, a file holds tables
``[body.NAME]``, ``[pose.NAME]``, ``[movement.NAME]`` and ``[class.NAME]``;
a movement's keys other than ``description``, ``kind``, ``pose`` and
``body`` are joints, each an array of steps
``{delay, angle, axis, interp, duration}``.

Nothing is evaluated: the text is data (``tomllib``), every value is checked
and converted by :mod:`motive.notation.values` and the core constructors.
"""

from __future__ import annotations

import os
import re
import sys
import tomllib
from pathlib import Path
from typing import Any, Callable, Iterable, Mapping, Sequence

from .. import rotation as R
from ..body import Body, BodyError, Joint, JointLimits, Limb, Pose, default_body
from ..movement import FREE, MovementError, SimpleMovement, Step, super_movement
from .entries import (KINDS, NAME_RE, NAME_RULE, BodyEntry, Document, KeyValueError, MovementClass, MovementEntry,
                      PoseEntry, check_criteria)
from .._sides import expand
from .._text import did_you_mean
from .errors import NotationError, Problem, brief
from .locate import Key, Locator
from .values import parse_angle, parse_axis, parse_interp, parse_open, parse_path, parse_seconds, parse_vector, unit_fixed_point

__all__ = ["read_text", "read_file", "read_paths", "collect_paths", "library_files", "check_references", "FORMAT_VERSION"]

#: The version of the text format this module reads and writes (``format = 1``).
FORMAT_VERSION = 1

#: How deeply arrays and tables may nest in a library file (the deepest the
#: format needs, a combined interpolation inside a step, is about 8), and so
#: how many dotted parts a key or table header may have. Checked on the text
#: before ``tomllib`` reads it (:func:`_shape_problem`): ``tomllib`` is
#: quadratic in the parts of one key.
MAX_NESTING = 32

#: Longest message of one problem, in characters.
MAX_MESSAGE = 400

#: Largest library file read, in bytes (64 MiB). Reading is linear in the
#: file, about 2 s per MB: a 10-minute capture fitted by ``motive import``
#: and written by ``motive export`` is about 14 MB (24 s at 120 Hz is 580 KB),
#: the shipped library's largest file 120 KB. A larger file is refused before
#: any of it is read; split it (a library is any number of files).
MAX_FILE_BYTES = 64 << 20

#: Most problems reported for one file (the rest are counted).
MAX_PROBLEMS = 100

MOVEMENT_META = ("description", "kind", "pose", "body")
STEP_KEYS = ("delay", "angle", "axis", "interp", "duration", "path")
SIMPLE_KEYS = ("angle", "axis", "interp", "duration", "path")
POSE_META = ("description", "body")
CLASS_KEYS = ("description", "definitions", "exemplars", "refines", "adverb", "symbol", "criteria", "rules", "suppresses",
              "suppresses_why", "explains", "explains_why", "sided")
BODY_KEYS = ("description", "root_position", "limbs", "limits")


class _Ctx:
    """Collects problems for one file, knowing how to find their lines."""

    def __init__(self, file: str, locator: Locator):
        self.file = file
        self.loc = locator
        self.problems: list[Problem] = []
        self.hidden = 0  # problems past MAX_PROBLEMS, counted only

    def finish(self) -> list[Problem]:
        """The problems, the count of those not shown last."""
        if self.hidden:
            return self.problems + [Problem(self.file, 0, "", "", f"{self.hidden} more problems in this file not shown")]
        return self.problems

    def add(self, path: Sequence[Key], message: str, where: str | None = None, key: str | None = None) -> None:
        path = tuple(path)
        if len(self.problems) >= MAX_PROBLEMS:
            self.hidden += 1
            return
        if len(message) > MAX_MESSAGE:  # a backstop: values in messages are already cut by brief()
            message = message[: MAX_MESSAGE - 6] + " [...]"
        if where is None:
            where = f"{path[0]} {brief(path[1])}" if len(path) >= 2 else ""
        if key is None:
            key = _key_text(path[2:])
        self.problems.append(Problem(self.file, self.loc.line(path), where, key, message))


def _key_text(parts: Sequence[Key]) -> str:
    out = ""
    for p in parts:
        out += f"[{p}]" if isinstance(p, int) else (f".{p}" if out else str(p))
    return out


def _strip_attr(msg: str, attr: str) -> str:
    for pre in (f"simple: {attr}: ", f"{attr}: "):
        if msg.startswith(pre):
            return msg[len(pre):]
    return msg


_LEAVES: dict[str, tuple[Callable[[Any], Any], bool]] = {
    "angle": (parse_angle, True),
    "duration": (parse_seconds, True),
    "delay": (parse_seconds, True),
    "axis": (parse_axis, False),
    "interp": (parse_interp, False),
    "path": (parse_path, False),
}


def _attr(ctx: _Ctx, path: tuple[Key, ...], attr: str, raw: Any) -> tuple[bool, Any]:
    """Parse and check one attribute; returns (ok, value)."""
    leaf, numeric = _LEAVES[attr]
    try:
        v = leaf(raw) if attr == "path" else parse_open(raw, leaf, numeric=numeric)
        if attr == "delay":
            Step(v, SimpleMovement())
        else:
            SimpleMovement(**{attr: v})
        return True, v
    except (ValueError, TypeError, OverflowError) as exc:
        ctx.add(path + (attr,), _strip_attr(str(exc), attr))
        return False, None


def _simple(ctx: _Ctx, path: tuple[Key, ...], table: Mapping[str, Any], allowed: Sequence[str], extra: Sequence[str] = ()) -> tuple[bool, Any, SimpleMovement | None]:
    """Parse a step table (or a simple movement's own table). Returns (ok, delay, movement)."""
    ok = True
    vals: dict[str, Any] = {}
    for k, raw in table.items():
        if k in extra:
            continue
        if k not in allowed:
            ctx.add(path + (k,), f"unknown key {brief(k)}; a step has {', '.join(allowed)}")
            ok = False
            continue
        good, v = _attr(ctx, path, k, raw)
        ok &= good
        vals[k] = v
    if not ok:
        return False, None, None
    delay = vals.pop("delay", 0.0)
    try:
        if "path" in vals:
            return True, delay, SimpleMovement(**{k: vals.get(k, None if k in ("angle", "axis", "path") else FREE) for k in SIMPLE_KEYS})
        return True, delay, SimpleMovement(**{k: vals.get(k, FREE) for k in SIMPLE_KEYS if k != "path"})
    except MovementError as exc:
        ctx.add(path, str(exc))
        return False, None, None


def _text(ctx: _Ctx, path: tuple[Key, ...], v: Any, *, name: bool = False) -> str | None:
    if not isinstance(v, str):
        ctx.add(path, f"expected a string, got {brief(v)}")
        return None
    if name and not NAME_RE.match(v):
        ctx.add(path, f"{brief(v)} is not a name ({NAME_RULE})")
        return None
    return v


def _movement(ctx: _Ctx, name: str, t: Mapping[str, Any]) -> MovementEntry | None:
    base: tuple[Key, ...] = ("movement", name)
    ok = True
    meta: dict[str, Any] = {}
    for k in MOVEMENT_META:
        if k in t:
            v = _text(ctx, base + (k,), t[k], name=k in ("pose", "body"))
            ok &= v is not None
            meta[k] = v
    kind = meta.get("kind")
    if kind not in (None, "simple", "super"):
        ctx.add(base + ("kind",), f'expected "simple" or "super", got {brief(kind)}')
        return None
    is_simple = kind == "simple" or (kind is None and any(k in t for k in SIMPLE_KEYS))
    if is_simple:
        good, delay, sm = _simple(ctx, base, t, SIMPLE_KEYS, MOVEMENT_META)
        movement: Any = sm
        ok &= good
    else:
        tracks = []
        for joint, seq in t.items():
            if joint in MOVEMENT_META:
                continue
            jpath = base + (joint,)
            if isinstance(seq, Mapping):
                seq = [seq]
            if not isinstance(seq, list):
                ctx.add(jpath, f"expected an array of steps {{delay, angle, axis, interp, duration}} for joint {brief(joint)}, got {brief(seq)}"
                        + (f" (a movement's own keys are {', '.join(MOVEMENT_META)})" if not isinstance(seq, (list, Mapping)) else ""))
                ok = False
                continue
            try:
                Joint(joint)  # joint names follow the body's rule
            except BodyError as exc:
                ctx.add(jpath, str(exc))
                ok = False
                continue
            steps = []
            for i, st in enumerate(seq):
                if not isinstance(st, Mapping):
                    ctx.add(jpath + (i,), f"expected a step table {{delay, angle, axis, interp, duration}}, got {brief(st)}")
                    ok = False
                    continue
                good, delay, sm = _simple(ctx, jpath + (i,), st, STEP_KEYS)
                ok &= good
                if good:
                    steps.append(Step(delay, sm))
            tracks.append((joint, steps))
        movement = None
        if ok:
            try:
                movement = super_movement(tracks, name=name)
            except MovementError as exc:
                ctx.add(base, str(exc))
                ok = False
    if not ok or movement is None:
        return None
    return MovementEntry(name, movement, meta.get("description") or "", meta.get("pose"), meta.get("body"))


def _orientation(ctx: _Ctx, path: tuple[Key, ...], v: Any) -> tuple[float, ...] | None:
    try:
        if isinstance(v, list):
            v = {"quat": v}
        if not isinstance(v, Mapping):
            raise ValueError(f"expected {{angle = ..., axis = [x, y, z]}} or {{quat = [w, x, y, z]}}, got {brief(v)}")
        keys = set(v)
        if keys == {"quat"}:
            q = v["quat"]
            q = R.check_quaternion(parse_vector(q, 4, "quat [w, x, y, z] (scalar first)"), name="quat")
        elif keys == {"angle", "axis"}:
            q = R.quat(float(parse_angle(v["angle"])), parse_axis(v["axis"]))
        else:
            raise ValueError(f"expected keys angle and axis, or quat; got {', '.join(sorted(keys)) or 'none'}")
        return unit_fixed_point(q)
    except (ValueError, OverflowError) as exc:
        ctx.add(path, str(exc))
        return None


def _pose(ctx: _Ctx, name: str, t: Mapping[str, Any]) -> PoseEntry | None:
    base: tuple[Key, ...] = ("pose", name)
    ok = True
    meta: dict[str, Any] = {}
    orient = {}
    for k, v in t.items():
        if k in POSE_META:
            meta[k] = _text(ctx, base + (k,), v, name=k == "body")
            ok &= meta[k] is not None
            continue
        q = _orientation(ctx, base + (k,), v)
        ok &= q is not None
        orient[k] = q
    if not ok:
        return None
    try:
        return PoseEntry(name, Pose(orient, name), meta.get("description") or "", meta.get("body"))
    except (BodyError, ValueError) as exc:
        ctx.add(base, str(exc))
        return None


def _body(ctx: _Ctx, name: str, t: Mapping[str, Any]) -> BodyEntry | None:
    base: tuple[Key, ...] = ("body", name)
    ok = True
    for k in t:
        if k not in BODY_KEYS:
            ctx.add(base + (k,), f"unknown key {brief(k)}; a body has {', '.join(BODY_KEYS)}")
            ok = False
    desc = _text(ctx, base + ("description",), t.get("description", ""))
    ok &= desc is not None
    limbs = []
    raw_limbs = t.get("limbs")
    if not isinstance(raw_limbs, list) or not raw_limbs:
        ctx.add(base + ("limbs",), "expected an array of limbs {name, joints = [...], offsets = [[x, y, z], ...]}")
        return None
    for i, lt in enumerate(raw_limbs):
        p = base + ("limbs", i)
        try:
            if not isinstance(lt, Mapping) or set(lt) - {"name", "joints", "offsets"}:
                raise ValueError(f"expected a limb {{name, joints = [...], offsets = [[x, y, z], ...]}}, got {brief(lt)}")
            joints, offsets, lname = lt.get("joints", []), lt.get("offsets", []), lt.get("name", "")
            if not isinstance(joints, list) or not all(isinstance(j, str) for j in joints):
                raise ValueError(f"joints: expected an array of joint names, got {brief(joints)}")
            if not isinstance(offsets, list):
                raise ValueError(f"offsets: expected an array of [x, y, z] in metres, got {brief(offsets)}")
            if not isinstance(lname, str):
                raise ValueError(f"name: expected a string, got {brief(lname)}")
            vectors = []
            for k, o in enumerate(offsets):
                try:
                    vectors.append(parse_vector(o, 3, "an offset [x, y, z] in metres"))
                except ValueError as exc:
                    ctx.add(p + ("offsets", k), str(exc))
                    ok = False
            if len(vectors) == len(offsets):
                limbs.append(Limb.chain(joints, vectors, lname))
        except (ValueError, TypeError, OverflowError) as exc:
            ctx.add(p, str(exc))
            ok = False
    rp = t.get("root_position", [0.0, 0.0, 0.0])
    try:
        rp = parse_vector(rp, 3, "a position [x, y, z] in metres")
    except ValueError as exc:
        ctx.add(base + ("root_position",), str(exc))
        ok = False
    limits = {}
    raw_limits = t.get("limits", {})
    if not isinstance(raw_limits, Mapping):
        ctx.add(base + ("limits",), "expected a table of joints, each {flexion = [lo, hi], abduction = [lo, hi], rotation = [lo, hi]} in degrees")
        ok = False
    else:
        for j, lt in raw_limits.items():
            try:
                if not isinstance(lt, Mapping):
                    raise ValueError(f"expected {{flexion = [lo, hi], abduction = [lo, hi], rotation = [lo, hi]}} in degrees, got {brief(lt)}")
                lt = {k: (x if k == "backward" or x is None else parse_vector(x, 2, f"{k} [lo, hi] in degrees")) for k, x in lt.items()}
                if not isinstance(lt.get("backward", False), bool):
                    raise ValueError(f"backward: expected true or false, got {brief(lt['backward'])}")
                limits[j] = JointLimits.from_dict(lt)
            except (ValueError, TypeError, OverflowError) as exc:
                ctx.add(base + ("limits", j), str(exc))
                ok = False
    if not ok:
        return None
    try:
        return BodyEntry(name, Body(limbs, rp, name, limits), desc or "")
    except (ValueError, TypeError, OverflowError) as exc:
        ctx.add(base, str(exc))
        return None


def _class(ctx: _Ctx, name: str, t: Mapping[str, Any], written: str | None = None) -> MovementClass | None:
    """The class ``name`` of table ``t``; ``written``: the name as the file writes it (a sided class's
    ``wave_{side}_hand``), which problems are reported under."""
    base: tuple[Key, ...] = ("class", written or name)
    ok = True
    vals: dict[str, Any] = {}
    for k, v in t.items():
        p = base + (k,)
        if k not in CLASS_KEYS:  # (sided is taken off by _sided_class)
            ctx.add(p, f"unknown key {brief(k)}; a class has {', '.join(CLASS_KEYS)}" + did_you_mean(str(k), CLASS_KEYS))
            ok = False
        elif k in ("definitions", "exemplars", "refines", "suppresses", "explains", "rules"):
            names = k != "rules"  # a list of names, or of grammar rules (text)
            if isinstance(v, str):
                v = [v]
            if not isinstance(v, list):
                what = "names" if names else "grammar rules (\"SYMBOL -> 'event' ...\")"
                ctx.add(p, f"expected an array of {what}, got {brief(v)}")
                ok = False
                continue
            for i, x in enumerate(v):
                ok &= _text(ctx, p + (i,), x, name=names) is not None
            vals[k] = tuple(v)
        elif k == "criteria":
            try:
                vals[k] = check_criteria(v)
            except ValueError as exc:
                ctx.add(p, str(exc).removeprefix("criteria: "))
                ok = False
        else:
            vals[k] = _text(ctx, p, v)
            ok &= vals[k] is not None
    if not ok:
        return None
    try:
        return MovementClass(name, **vals)
    except KeyValueError as exc:  # said at the key at fault, where the file has it
        if exc.key in t:
            ctx.add(base + (exc.key,), exc.message)
        else:
            ctx.add(base, str(exc))
        return None
    except ValueError as exc:
        ctx.add(base, str(exc))
        return None


_PARSERS = {"body": _body, "pose": _pose, "movement": _movement, "class": _class}


def _parse(ctx: _Ctx, data: Mapping[str, Any], doc: Document) -> None:
    for top, v in data.items():
        if top == "format":
            if v != FORMAT_VERSION:
                ctx.add((top,), f"this motive reads format {FORMAT_VERSION}, the file says {brief(v)}", where="", key="format")
            continue
        if top not in _PARSERS:
            ctx.add((top,), f"unknown table {brief(top)}; a library file has body, pose, movement and class tables (and format = {FORMAT_VERSION})", where="", key=top)
            continue
        if not isinstance(v, Mapping):
            ctx.add((top,), f"expected tables [{top}.NAME], got {brief(v)}", where="", key=top)
            continue
        for name, t in v.items():
            if top == "class" and isinstance(t, Mapping) and "sided" in t:
                _sided_class(ctx, name, t, doc)
                continue
            if not NAME_RE.match(name):
                hint = "; a class written once for both sides with {side} says sided = true" \
                    if top == "class" and "{side}" in name else ""
                ctx.add((top, name), f"{top} name {brief(name)}: use {NAME_RULE}{hint}", key="")
                continue
            if not isinstance(t, Mapping):
                ctx.add((top, name), f"expected a table [{top}.{name}], got {brief(t)}", key="")
                continue
            _enter(ctx, doc, top, name, t)


def _enter(ctx: _Ctx, doc: Document, top: str, name: str, t: Mapping[str, Any], written: str | None = None) -> None:
    """Read the table ``t`` as the entry ``name`` of kind ``top`` into ``doc`` (its source recorded; an entry
    with problems left out). ``written``: the name as the file writes it, when it differs (a sided class)."""
    try:
        entry = _class(ctx, name, t, written) if written is not None else _PARSERS[top](ctx, name, t)
    except (ValueError, TypeError, OverflowError, ArithmeticError, LookupError, RecursionError) as exc:
        # a safety net: every check above names its key; this names at least the entry
        ctx.add((top, written or name), f"cannot read it: {brief(str(exc), 200)}", key="")
        entry = None
    doc.sources[(top, name)] = (ctx.file, ctx.loc.line((top, written or name)))
    if entry is not None:
        doc.entries.append(entry)


def _sided_class(ctx: _Ctx, name: str, t: Mapping[str, Any], doc: Document) -> None:
    """A class written once for both sides (``sided = true``, :mod:`motive._sides`): its right and left
    copies, each entered as a class of its own (problems are reported under the name as written)."""
    if t["sided"] is not True:
        ctx.add(("class", name, "sided"), f"expected true (or leave it out), got {brief(t['sided'])}")
        return
    if "{side}" not in name:
        ctx.add(("class", name), "a sided class's name says where the side goes, with {side} (wave_{side}_hand)",
                key="")
        return
    for _side, full, body in expand(name, t):
        if not NAME_RE.match(full):
            ctx.add(("class", name), f"class name {brief(full)}: use {NAME_RULE}", key="")
            return
        _enter(ctx, doc, "class", full, body, written=name)


def _too_deep(data: Any, limit: int = MAX_NESTING) -> tuple[Key, ...] | None:
    """Key path of the first value nested more than ``limit`` arrays and tables deep, or ``None``."""
    stack: list[tuple[Any, tuple[Key, ...]]] = [(data, ())]
    while stack:
        v, path = stack.pop()
        if len(path) > limit:
            return path
        if isinstance(v, Mapping):
            stack.extend((x, path + (k,)) for k, x in v.items())
        elif isinstance(v, list):
            stack.extend((x, path + (i,)) for i, x in enumerate(v))
    return None


def _nesting_line(text: str, limit: int = MAX_NESTING) -> int:
    """Line where ``[`` and ``{`` first open more than ``limit`` deep (strings and comments skipped), 0 if never."""
    depth, line, i, n = 0, 1, 0, len(text)
    while i < n:
        c = text[i]
        if c == "\n":
            line += 1
        elif c == "#":
            j = text.find("\n", i)
            i = n if j < 0 else j
            continue
        elif c in "\"'":
            q = text[i] * 3 if text.startswith(c * 3, i) else c
            j = i + len(q)
            while j < n and not text.startswith(q, j):
                j += 2 if (c == '"' and text[j] == "\\") else 1
            line += text.count("\n", i, j)
            i = j + len(q)
            continue
        elif c in "[{":
            depth += 1
            if depth > limit:
                return line
        elif c in "]}":
            depth -= 1
        i += 1
    return 0


# ---------------------------------------------------------------------------
# the shape of the text, checked before tomllib reads it

#: Blanks and comments, without and with line breaks.
_S_BLANKS = re.compile(r"(?:[ \t\r]++|#[^\n]*+)*+")
_S_BLANKS_NL = re.compile(r"(?:[ \t\r\n]++|#[^\n]*+)*+")
#: One key part (bare, basic or literal string) and the blanks around it.
_S_KEY_PART = re.compile(r"""[ \t]*+(?:([A-Za-z0-9_-]++)|"((?:[^"\\\n]++|\\.)*+)"|'([^'\n]*+)')[ \t]*+""")
#: A scalar value (number, boolean, date) up to what ends it.
_S_SCALAR = re.compile(r"[^,\[\]{}\n#\"']*+")
#: Scalar elements of an array, each with its comma, and the line breaks and comments between them:
#: a long array of numbers is passed over in one match.
_S_ARRAY_RUN = re.compile(r"(?:[^,\[\]{}\n#\"']*+,|[ \t\r\n]++|#[^\n]*+)*+")
#: The rest of a string after its opening quote(s), closing quote(s) included. (The possessive
#: quantifiers, ``*+`` and ``++``, never give back what they matched: no match backtracks.)
_S_STRINGS = {
    '"""': re.compile(r'(?:[^"\\]++|\\.|"(?!""))*+"""', re.DOTALL),
    "'''": re.compile(r"(?:[^']++|'(?!''))*+'''"),
    '"': re.compile(r'(?:[^"\\\n]++|\\.)*+"'),
    "'": re.compile(r"[^'\n]*+'"),
}
#: A run of digits longer than Python converts to an integer (``sys.get_int_max_str_digits()``).
_LONG_INTEGER = re.compile(r"(?<![0-9_])[0-9](?:_?[0-9]){%d,}" % max(sys.get_int_max_str_digits(), 1))
_DEEP = "arrays and tables nested more than {limit} deep (a library file needs far fewer)"
_LONG_KEY = "a key of more than {limit} dotted parts (a library file needs far fewer)"


def _s_key(text: str, at: int, limit: int) -> tuple[list[str] | None, int]:
    """The parts of the (dotted) key at ``at``, at most ``limit + 1`` read, and the position after them;
    ``None`` when no key starts there."""
    parts: list[str] = []
    while True:
        m = _S_KEY_PART.match(text, at)
        if m is None:
            return None, at
        parts.append(next(g for g in m.groups() if g is not None))
        at = m.end()
        if len(parts) > limit or not text.startswith(".", at):
            return parts, at
        at += 1


def _s_line_after(text: str, at: int) -> int:
    j = text.find("\n", at)
    return len(text) if j < 0 else j + 1


def _shape_problem(text: str, limit: int = MAX_NESTING) -> tuple[int, str, str] | None:
    """``(line, key, message)`` of the first key of more than ``limit`` dotted parts or the first value
    nested more than ``limit`` deep, or ``None``.

    Depth is counted as :func:`_too_deep` counts it in the parsed data: each
    part of a table header (and an array of tables' element), each part of
    a key, each array and inline table. ``tomllib`` takes time and memory
    quadratic in the parts of one key (a key, header or inline-table key of
    20,000 parts, 40 KB of text, took 14 s and 2.4 GB; a header of 20,000
    parts 0.3 s, ten times 5,000's), so this runs before it: one pass over
    the text in time and memory proportional to it (each step one match of
    a regular expression that does not backtrack far; a key is read no
    further than ``limit + 1`` parts; no recursion). Strings and comments
    hide brackets and dots as in TOML. On text that is not TOML it goes on
    at the next line and leaves the error to ``tomllib``.
    """
    n = len(text)
    i = 0
    head: list[str] = []
    head_depth = 0

    def refuse(at: int, path: list[str], many: bool) -> tuple[int, str, str]:
        return (text.count("\n", 0, min(at, n)) + 1, _key_text(path[:3]) + " ...",
                (_LONG_KEY if many else _DEEP).format(limit=limit))

    while True:
        i = _S_BLANKS_NL.match(text, i).end()
        if i >= n:
            return None
        if text[i] == "[":  # a header [a.b] or [[a.b]]
            aot = text.startswith("[[", i)
            parts, j = _s_key(text, i + 1 + aot, limit)
            if parts is not None:
                if len(parts) + aot > limit:
                    return refuse(i, parts, len(parts) > limit)
                head, head_depth = parts, len(parts) + aot
            i = _s_line_after(text, i if parts is None else j)
            continue
        parts, j = _s_key(text, i, limit)
        if parts is None:
            i = _s_line_after(text, i)
            continue
        path = head + parts
        if head_depth + len(parts) > limit:
            return refuse(i, path, len(parts) > limit)
        j = _S_BLANKS.match(text, j).end()
        if not text.startswith("=", j):
            i = _s_line_after(text, j)
            continue
        i, problem = _s_value(text, j + 1, head_depth + len(parts), path, limit)
        if problem:
            return refuse(i, path, problem == "many")
        i = _s_line_after(text, i) if i < n and text[i] != "\n" else i


def _s_value(text: str, i: int, depth: int, path: list[str], limit: int) -> tuple[int, str]:
    """Pass over the value at ``i`` (at ``depth``); returns the position after it and ``""``, ``"deep"``
    or ``"many"`` (a key of too many parts inside an inline table)."""
    n = len(text)
    stack: list[tuple[str, int]] = []  # open arrays and inline tables with their depths
    VALUE, AFTER, KEY = 0, 1, 2
    state, vdepth = VALUE, depth
    while True:
        if state == VALUE:  # a value at vdepth
            top = stack[-1][0] if stack else ""
            start = i
            i = (_S_ARRAY_RUN if top == "[" else _S_BLANKS).match(text, i).end()
            c = text[i] if i < n else ""
            if vdepth > limit and not (c == "]" and top == "["):  # (an empty array holds nothing that deep)
                return start, "deep"
            if c == "[":
                stack.append((c, vdepth))
                i += 1
                vdepth += 1
                continue
            if c == "{":
                stack.append((c, vdepth))
                i += 1
                state = KEY
                continue
            if c and c in "\"'":
                q = c * 3 if text.startswith(c * 3, i) else c
                m = _S_STRINGS[q].match(text, i + len(q))
                if m is None:
                    return i, ""
                i = m.end()
                while len(q) == 3 and i < n and text[i] == c:  # up to two more quotes end a multi-line string
                    i += 1
            elif c != "]" or top != "[":  # (an empty array or a trailing comma: the bracket closes it below)
                i = _S_SCALAR.match(text, i).end()
            state = AFTER
        elif state == AFTER:  # a separator or a closing bracket
            if not stack:
                return i, ""
            top, cdepth = stack[-1]
            i = (_S_BLANKS_NL if top == "[" else _S_BLANKS).match(text, i).end()
            c = text[i] if i < n else ""
            if c == ",":
                i += 1
                state, vdepth = (VALUE, cdepth + 1) if top == "[" else (KEY, vdepth)
            elif c == ("]" if top == "[" else "}"):
                stack.pop()
                i += 1
            else:
                return i, ""
        else:  # a key in an inline table, or its end
            cdepth = stack[-1][1]
            i = _S_BLANKS.match(text, i).end()
            if text.startswith("}", i):
                state = AFTER
                continue
            parts, j = _s_key(text, i, limit)
            if parts is None:
                return i, ""
            path.extend(parts[: max(0, 3 - len(path))])
            if cdepth + len(parts) > limit:
                return i, "many" if len(parts) > limit else "deep"
            j = _S_BLANKS.match(text, j).end()
            if not text.startswith("=", j):
                return j, ""
            i, vdepth, state = j + 1, cdepth + len(parts), VALUE


def _too_large(size: int, *, more: bool = False) -> str | None:
    """The problem of a library file of ``size`` bytes (``more``: at least that many), or ``None`` within
    :data:`MAX_FILE_BYTES`."""
    if size <= MAX_FILE_BYTES:
        return None
    return (f"a library file of {'more than ' + format(MAX_FILE_BYTES, ',') if more else format(size, ',')} bytes: "
            f"at most {MAX_FILE_BYTES:,} (MAX_FILE_BYTES, {MAX_FILE_BYTES >> 20} MiB) are read; split it into several files")


def _text_bytes(text: str) -> int:
    """The UTF-8 size of ``text`` in bytes, encoding it only when its length leaves the limit in doubt."""
    return len(text) if len(text) > MAX_FILE_BYTES or 4 * len(text) <= MAX_FILE_BYTES else len(text.encode("utf-8", "surrogatepass"))


def _read(text: str, file: str) -> tuple[Document, list[Problem], Locator]:
    doc = Document()
    large = _too_large(_text_bytes(text))
    if large is not None:
        return doc, [Problem(file, 0, "", "", large)], Locator("")
    deep = _DEEP.format(limit=MAX_NESTING)
    shape = _shape_problem(text)
    if shape is not None:
        return doc, [Problem(file, shape[0], "", shape[1], shape[2])], Locator("")
    try:
        data = tomllib.loads(text)
    except RecursionError:
        return doc, [Problem(file, _nesting_line(text), "", "", deep)], Locator("")
    except tomllib.TOMLDecodeError as exc:
        msg = str(exc)
        line = 0
        if "(at line " in msg:
            try:
                line = int(msg.split("(at line ", 1)[1].split(",", 1)[0])
            except ValueError:
                pass
            msg = msg.split(" (at line ", 1)[0]
        return doc, [Problem(file, line, "", "", f"not valid TOML: {msg}")], Locator("")
    except ValueError:  # Python's own limit on converting a decimal integer (4300 digits by default)
        m = _LONG_INTEGER.search(text)
        line = text.count("\n", 0, m.start()) + 1 if m else 0
        return doc, [Problem(file, line, "", "", f"an integer of more than {sys.get_int_max_str_digits()} digits "
                                                 "(numbers must be finite, at most about 1.8e308)")], Locator("")
    loc = Locator(text)
    path = _too_deep(data)
    if path is not None:
        return doc, [Problem(file, loc.line(path) or _nesting_line(text), "", _key_text(path[:3]) + " ...", deep)], loc
    ctx = _Ctx(file, loc)
    _parse(ctx, data, doc)
    doc.locators[file] = loc
    return doc, ctx.finish(), loc


def read_text(text: str, file: str = "<text>", *, check_refs: bool = True) -> Document:
    """Entries defined in library text.

    Parameters
    ----------
    text : str
        TOML text.
    file : str
        Name used in messages.
    check_refs : bool
        Also check that names referred to (poses, bodies, exemplars, ...) are
        defined in the same text.

    Raises
    ------
    NotationError
        Listing every problem with file, line and key.
    """
    doc, problems = _read_many([(text, file)])
    if check_refs:
        problems += check_references(doc)
    if problems:
        raise NotationError(problems)
    return doc


def _read_many(items: Iterable[tuple[str, str]]) -> tuple[Document, list[Problem]]:
    doc = Document()
    problems: list[Problem] = []
    for text, file in items:
        sub, probs, loc = _read(text, file)
        problems += probs
        doc.locators[file] = loc
        for key, where in sub.sources.items():
            if key in doc.sources:
                f0, l0 = doc.sources[key]
                problems.append(Problem(where[0], where[1], f"{key[0]} {brief(key[1])}", "", f"defined twice (first at {f0}:{l0})"))
        for e in sub.entries:
            key = (e.kind, e.name)
            if key not in doc.sources:
                doc.entries.append(e)
        for key, where in sub.sources.items():
            doc.sources.setdefault(key, where)
    return doc, problems


def read_file(path: str | os.PathLike, *, check_refs: bool = True) -> Document:
    """Entries of one library file (see :func:`read_text`)."""
    return read_paths([path], check_refs=check_refs)


def library_files(paths: Iterable[str | os.PathLike]) -> list[Path]:
    """The ``.toml`` files named by ``paths``: files as given, folders searched recursively, sorted."""
    out: list[Path] = []
    for p in paths:
        p = Path(p)
        if p.is_dir():
            out.extend(sorted(q for q in p.rglob("*.toml") if q.is_file()))
        else:
            out.append(p)
    return out


def collect_paths(paths: Iterable[str | os.PathLike]) -> tuple[Document, list[Problem]]:
    """Entries of every library file under ``paths`` and the problems found, without raising.

    References are not checked (see :func:`check_references`).
    """
    items = []
    problems: list[Problem] = []
    paths = list(paths)
    files = library_files(paths)
    if not files:
        problems.append(Problem(", ".join(str(p) for p in paths) or "(no path)", 0, "", "", "no .toml library files found"))
    for f in files:
        try:
            with f.open("rb") as fh:  # at most one byte past the limit: a pipe or a growing file has no size to trust
                raw = fh.read(MAX_FILE_BYTES + 1)
            large = _too_large(len(raw), more=len(raw) > MAX_FILE_BYTES)
            if large is not None:
                problems.append(Problem(str(f), 0, "", "", large))
                continue
            items.append((raw.decode("utf-8").replace("\r\n", "\n").replace("\r", "\n"), str(f)))  # newlines as read_text gives them
        except FileNotFoundError:
            problems.append(Problem(str(f), 0, "", "", "no such file"))
        except UnicodeDecodeError as exc:
            line = raw.count(b"\n", 0, exc.start) + 1
            problems.append(Problem(str(f), line, "", "", f"not UTF-8 text: byte {raw[exc.start]:#04x} at offset {exc.start}"))
        except OSError as exc:
            problems.append(Problem(str(f), 0, "", "", f"cannot read: {exc}"))
    doc, probs = _read_many(items)
    return doc, problems + probs


def read_paths(paths: Iterable[str | os.PathLike], *, check_refs: bool = True, known: Mapping[str, Iterable[str]] | None = None) -> Document:
    """Entries of every library file under ``paths`` (files or folders, searched for ``*.toml``).

    Names must be unique within a kind across all the files. ``known`` adds
    names defined elsewhere (e.g. already in the store) that references may
    use: ``{"movement": [...], "pose": [...], ...}``.

    Raises
    ------
    NotationError
        Every problem in every file (missing and unreadable files included).
    """
    doc, problems = collect_paths(paths)
    if check_refs:
        problems += check_references(doc, known)
    if problems:
        raise NotationError(problems)
    return doc


def check_references(doc: Document, known: Mapping[str, Iterable[str]] | None = None,
                     bodies: Mapping[str, Body] | None = None) -> list[Problem]:
    """Problems with names the entries refer to but nobody defines.

    Checks a movement's ``pose`` and ``body``, a pose's ``body``, a class's
    ``definitions`` and ``exemplars`` (movements) and ``refines`` (classes),
    and that the joints of a movement or pose belong to its body: the body it
    names (defined here or given in ``bodies``, e.g. already stored), or the
    default body (:func:`motive.body.default_body`) when it names none.
    """
    names: dict[str, set[str]] = {k: set() for k in KINDS}
    for e in doc.entries:
        names[e.kind].add(e.name)
    for kind, name in doc.sources:  # entries defined but refused count as defined
        names.setdefault(kind, set()).add(name)
    for k, v in (known or {}).items():
        names.setdefault(k, set()).update(v)
    bodies = {**(bodies or {}), **{e.name: e.body for e in doc.bodies}}
    locs: dict[str, Locator] = doc.locators
    problems: list[Problem] = []

    def add(e: Any, path: tuple[Key, ...], msg: str) -> None:
        file, line = doc.sources.get((e.kind, e.name), ("<value>", 0))
        loc = locs.get(file)
        full = (e.kind, e.name) + path
        problems.append(Problem(file, (loc.line(full) if loc else 0) or line, f"{e.kind} {brief(e.name)}", _key_text(path), msg))

    def ref(e: Any, path: tuple[Key, ...], kind: str, name: str | None) -> None:
        if name is not None and name not in names[kind]:
            add(e, path, f"no {kind} named {brief(name)} is defined" + did_you_mean(name, sorted(names[kind])))

    def joints(e: Any, names: Iterable[str]) -> None:
        body = bodies.get(e.body) if e.body else default_body()
        if body is None:  # a body named but not known: reported as a reference
            return
        label = f"body {brief(e.body)}" if e.body else 'the default body (name another with body = "...")'
        for j in names:
            if j not in body:
                add(e, (j,), f"{label} has no joint {brief(j)}" + did_you_mean(j, body.joints))

    for e in doc.entries:
        if isinstance(e, MovementEntry):
            ref(e, ("pose",), "pose", e.pose)
            ref(e, ("body",), "body", e.body)
            if not e.is_simple:
                joints(e, e.movement.joints)
        elif isinstance(e, PoseEntry):
            ref(e, ("body",), "body", e.body)
            joints(e, e.pose.orientations)
        elif isinstance(e, MovementClass):
            for k, kind in (("definitions", "movement"), ("exemplars", "movement"), ("refines", "class"),
                            ("suppresses", "class"), ("explains", "class")):
                for i, n in enumerate(getattr(e, k)):
                    ref(e, (k, i), kind, n)
    return problems
