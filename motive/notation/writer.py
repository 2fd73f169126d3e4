"""Writing entries back to library text, deterministically.

The same entries always give the same bytes: kinds in the order body, pose,
movement, class; entries in the order given (:func:`dumps`) or by name
(:func:`write_library`); keys in a fixed order; floats with ``repr`` so that
reading the text back gives exactly the same values.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any, Iterable, Mapping

from .._files import write_text_atomic
from ..movement import Free, SimpleMovement
from .entries import KINDS, BodyEntry, Entry, MovementClass, MovementEntry, PoseEntry
from .reader import FORMAT_VERSION
from .values import format_angle, format_axis, format_interp, format_key, format_open, format_path, format_seconds, format_string, format_value

__all__ = ["dumps", "write_file", "write_library"]


def _step_items(delay: Any, m: SimpleMovement, with_delay: bool) -> list[tuple[str, str]]:
    items: list[tuple[str, str]] = []
    if with_delay and not (isinstance(delay, float) and delay == 0.0):
        items.append(("delay", format_open(delay, format_seconds)))
    if m.path is not None:
        items.append(("path", format_path(m.path)))
    for k, fmt in (("angle", format_angle), ("axis", format_axis), ("interp", format_interp), ("duration", format_seconds)):
        v = getattr(m, k)
        if v is not None and not isinstance(v, Free):
            items.append((k, format_open(v, fmt)))
    return items


def _header(kind: str, name: str) -> str:
    return f"[{kind}.{format_key(name)}]"


def _movement(e: MovementEntry) -> list[str]:
    out = [_header("movement", e.name)]
    if e.description:
        out.append(f"description = {format_string(e.description)}")
    for k in ("pose", "body"):
        if getattr(e, k) is not None:
            out.append(f"{k} = {format_string(getattr(e, k))}")
    if e.is_simple:
        out.append('kind = "simple"')
        out += [f"{k} = {v}" for k, v in _step_items(0.0, e.movement, False)]  # type: ignore[arg-type]
        return out
    for joint, steps in e.movement.tracks:  # type: ignore[union-attr]
        out.append(f"{format_key(joint)} = [")
        for s in steps:
            inner = ", ".join(f"{k} = {v}" for k, v in _step_items(s.delay, s.movement, True))
            out.append(f"  {{{inner}}}," if inner else "  {},")
        out.append("]")
    return out


def _pose(e: PoseEntry) -> list[str]:
    out = [_header("pose", e.name)]
    if e.description:
        out.append(f"description = {format_string(e.description)}")
    if e.body is not None:
        out.append(f"body = {format_string(e.body)}")
    for j, q in e.pose.orientations.items():
        out.append(f"{format_key(j)} = {{quat = {format_value([float(x) for x in q])}}}")
    return out


def _body(e: BodyEntry) -> list[str]:
    b = e.body
    out = [_header("body", e.name)]
    if e.description:
        out.append(f"description = {format_string(e.description)}")
    out.append(f"root_position = {format_axis(b.root_position)}")
    out.append("limbs = [")
    for limb in b.limbs:
        seg = {(s.heavy, s.light): s for s in limb.segments}
        joints = list(limb.joints)
        offsets = [format_axis(seg[(a, c)].offset) for a, c in zip(joints[:-1], joints[1:])]
        out.append(f"  {{name = {format_string(limb.name)}, joints = {format_value(joints)}, offsets = [{', '.join(offsets)}]}},")
    out.append("]")
    if b.limits:
        out.append("")
        out.append(f"[body.{format_key(e.name)}.limits]  # degrees")
        for j, lim in b.limits.items():
            parts = [f"{k} = {format_value(v)}" for k, v in lim.to_dict().items()]
            out.append(f"{format_key(j)} = {{{', '.join(parts)}}}")
    return out


def _class(e: MovementClass) -> list[str]:
    out = [_header("class", e.name)]
    if e.description:
        out.append(f"description = {format_string(e.description)}")
    for k in ("definitions", "exemplars", "refines"):
        if getattr(e, k):
            out.append(f"{k} = {format_value(list(getattr(e, k)))}")
    for k in ("adverb", "symbol"):
        if getattr(e, k) is not None:
            out.append(f"{k} = {format_string(getattr(e, k))}")
    if e.criteria:
        out.append("criteria = [")
        out += [f"  {format_value(c)}," for c in e.criteria]
        out.append("]")
    return out


_WRITERS = {"body": _body, "pose": _pose, "movement": _movement, "class": _class}


def dumps(entries: Iterable[Entry], header: str | None = None) -> str:
    """Library text for ``entries`` (kinds grouped in the order body, pose, movement, class).

    ``header`` is written as ``#`` comment lines at the top.
    """
    entries = list(entries)
    lines: list[str] = []
    if header:
        lines += [f"# {h}".rstrip() for h in header.splitlines()]
    lines.append(f"format = {FORMAT_VERSION}")
    for kind in KINDS:
        for e in entries:
            if e.kind == kind:
                lines.append("")
                lines += _WRITERS[kind](e)
    return "\n".join(lines) + "\n"


def write_file(path: str | os.PathLike, entries: Iterable[Entry], header: str | None = None) -> Path:
    """Write ``entries`` to one file (created or replaced) and return its path."""
    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    return write_text_atomic(p, dumps(entries, header))


def write_library(folder: str | os.PathLike, files: Mapping[str, Iterable[Entry]]) -> list[Path]:
    """Write several files into ``folder``: ``{"arm.toml": entries, ...}``, entries sorted by name."""
    out = []
    for rel in sorted(files):
        ents = sorted(files[rel], key=lambda e: (KINDS.index(e.kind), e.name))
        out.append(write_file(Path(folder) / rel, ents, header="motive movement library (exported); see library/README.md for the format"))
    return out
