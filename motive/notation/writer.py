"""Writing entries back to library text, deterministically.

The same entries always give the same bytes: kinds in the order body, pose,
movement, class; entries in the order given (:func:`dumps`) or by name
(:func:`write_library`); keys in a fixed order; floats with ``repr`` so that
reading the text back gives exactly the same values.

Writing into a library file that already exists updates it with tomlkit
(:func:`merge_text`): its comments, layout and entry order are kept, entries
whose values are unchanged are left exactly as written (``"45deg"`` stays
``"45deg"``), changed entries are rewritten in place, new ones are added at
the end of their kind and entries no longer wanted are removed.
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

__all__ = ["dumps", "merge_text", "write_file", "write_library"]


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
    if e.rules:
        out.append("rules = [")
        out += [f"  {format_string(r)}," for r in e.rules]
        out.append("]")
    for k in ("suppresses", "explains"):
        if getattr(e, k):
            out.append(f"{k} = {format_value(list(getattr(e, k)))}")
            out.append(f"{k}_why = {format_string(getattr(e, k + '_why'))}")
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


def _same(a: Entry, b: Entry) -> bool:
    return a.to_dict() == b.to_dict()


def _blocks(lines: list[str], headers: list[tuple[int, tuple[str, str]]]) -> tuple[list[str], list[tuple[tuple[str, str], list[str], list[str]]]]:
    """The file's preamble and, per entry in file order, (key, comment lines above its header, its table's lines).

    ``headers`` are (0-based header line, (kind, name)); an entry's table runs
    to the comments directly above the next entry's header.
    """
    starts = []
    for line, key in sorted(headers):
        top = line
        while top > 0 and lines[top - 1].lstrip().startswith("#"):
            top -= 1
        starts.append((top, line, key))
    preamble = lines[: starts[0][0]] if starts else list(lines)
    out = []
    for k, (top, line, key) in enumerate(starts):
        stop = starts[k + 1][0] if k + 1 < len(starts) else len(lines)
        out.append((key, lines[top:line], lines[line:stop]))
    return preamble, out


def _updated_table(table: str, e: Entry) -> str:
    """``table`` (one entry's TOML) with the values of ``e``, edited with tomlkit.

    A key whose old text means the same as the new value (``"20deg"`` for
    0.349..., ``"-x"`` for ``[-1, 0, 0]``) keeps its text and comments; only
    the keys whose meaning changed are rewritten.
    """
    import tomlkit  # noqa: PLC0415

    from .reader import read_text  # noqa: PLC0415

    fresh = dumps([e])
    old = tomlkit.parse(table)
    ot, nt = old[e.kind][e.name], tomlkit.parse(fresh)[e.kind][e.name]
    keep = set()
    for k in nt:
        if k in ot:
            trial = tomlkit.parse(fresh)
            trial[e.kind][e.name][k] = tomlkit.parse(table)[e.kind][e.name][k]
            back = read_text(tomlkit.dumps(trial), check_refs=False).entries
            if len(back) == 1 and _same(back[0], e):
                keep.add(k)
    for k in [k for k in ot if k not in nt]:
        del ot[k]
    for k, v in nt.items():
        if k not in keep:
            ot[k] = v
    return tomlkit.dumps(old)


def merge_text(text: str, entries: Iterable[Entry], file: str = "<text>") -> str | None:
    """``text`` (library TOML) changed to define exactly ``entries``, with its comments and order kept.

    Every entry's table, with the comment lines directly above its header,
    is one block: an unchanged entry keeps its block byte for byte; a changed
    one keeps its comments and the text of its unchanged keys (updated with
    tomlkit); a removed one goes with its comments; a new one is added after
    the last entry of its kind. The result is read back and compared with
    ``entries``.

    Parameters
    ----------
    text : str
        An existing library file.
    entries : iterable of Entry
        What the result must define.
    file : str
        Name used if ``text`` has to be read for messages.

    Returns
    -------
    str or None
        The updated text; ``None`` when ``text`` is not a library file this
        version reads, or cannot be updated in place (then write it afresh
        with :func:`dumps`).
    """
    from tomlkit.exceptions import TOMLKitError  # noqa: PLC0415

    from .errors import NotationError  # noqa: PLC0415
    from .reader import read_text  # noqa: PLC0415

    entries = list(entries)
    mine = {(e.kind, e.name): e for e in entries}
    try:
        doc = read_text(text, file, check_refs=False)
        old = {(e.kind, e.name): e for e in doc.entries}
        lines = text.splitlines(keepends=True)
        if lines and not lines[-1].endswith("\n"):
            lines[-1] += "\n"
        # one table may define several entries (a sided class: its right and left copies share the header)
        at_line: dict[int, list[tuple[str, str]]] = {}
        for key in old:
            at_line.setdefault(doc.sources[key][1] - 1, []).append(key)
        preamble, blocks = _blocks(lines, [(line, keys[0]) for line, keys in at_line.items()])
        together = {keys[0]: keys for keys in at_line.values()}
        pieces: list[list[str]] = [preamble]
        kinds_last: dict[str, int] = {}
        for key, comments, table in blocks:
            keys = together[key]
            if len(keys) > 1:  # kept as written while every copy is unchanged; else written out one by one
                if all(k in mine and _same(old[k], mine[k]) for k in keys):
                    pieces.append(comments + table)
                elif any(k in mine for k in keys):
                    fresh = dumps([mine[k] for k in keys if k in mine]).split("\n", 1)[1].lstrip("\n")
                    pieces.append(comments + fresh.splitlines(keepends=True) + ["\n"])
                else:
                    continue
                kinds_last[key[0]] = len(pieces) - 1
                continue
            if key not in mine:
                continue  # removed, with the comments about it
            if not _same(old[key], mine[key]):
                table = _updated_table("".join(table), mine[key]).splitlines(keepends=True)
                if table and table[-1].strip():
                    table.append("\n")
            pieces.append(comments + table)
            kinds_last[key[0]] = len(pieces) - 1
        for e in entries:
            if (e.kind, e.name) in old:
                continue
            block = dumps([e]).split("\n", 1)[1].lstrip("\n").splitlines(keepends=True) + ["\n"]
            at = kinds_last.get(e.kind, len(pieces) - 1)
            if pieces[at] and pieces[at][-1].strip():
                pieces[at].append("\n")
            pieces.insert(at + 1, block)
            kinds_last = {k: (i + 1 if i > at else i) for k, i in kinds_last.items()}
            kinds_last[e.kind] = at + 1
        out = "".join(line for piece in pieces for line in piece).rstrip("\n") + "\n"
        back = read_text(out, file, check_refs=False).entries
    except (NotationError, TOMLKitError, KeyError, TypeError, ValueError, IndexError):
        return None
    if sorted(mine) != sorted((e.kind, e.name) for e in back) or not all(_same(e, mine[(e.kind, e.name)]) for e in back):
        return None  # never write a file that does not say what was asked
    return out


def write_file(path: str | os.PathLike, entries: Iterable[Entry], header: str | None = None, base: str | None = None) -> Path:
    """Write ``entries`` to one file and return its path.

    An existing library file is updated with :func:`merge_text`, keeping its
    comments and order; a new file starts from ``base`` (the text the file
    had when it was loaded) the same way, or gets :func:`dumps` (with
    ``header``) when there is no base or it cannot say what is asked.
    """
    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    entries = list(entries)
    text = None
    if p.is_file():
        try:
            text = merge_text(p.read_text(encoding="utf-8"), entries, str(p))
        except (OSError, UnicodeDecodeError):
            text = None
    elif base is not None:
        text = merge_text(base, entries, str(p))
    return write_text_atomic(p, text if text is not None else dumps(entries, header))


def write_library(folder: str | os.PathLike, files: Mapping[str, Iterable[Entry]],
                  bases: Mapping[str, str] | None = None) -> list[Path]:
    """Write several files into ``folder``: ``{"arm.toml": entries, ...}``, entries sorted by name.

    Files already in ``folder`` are updated in place (:func:`write_file`):
    their comments and entry order survive, new entries follow, sorted. A
    file not there yet starts from ``bases[rel]`` when given (its text as
    loaded), the same way.
    """
    out = []
    bases = bases or {}
    for rel in sorted(files):
        ents = sorted(files[rel], key=lambda e: (KINDS.index(e.kind), e.name))
        out.append(write_file(Path(folder) / rel, ents, header="motive movement library (exported); see library/README.md for the format",
                              base=bases.get(rel)))
    return out
