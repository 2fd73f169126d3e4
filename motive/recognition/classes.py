"""Movement classes as the classifier sees them, and where they come from.

A :class:`ClassDef` is a class of the movement library (Chapter 4) reduced to
what classification needs: ``criteria`` (:mod:`.criteria`, all must hold),
an optional grammar ``symbol`` (some span of the movement must parse as it),
``refines`` (more general classes that must hold too: their criteria are
inherited) and an ``adverb`` (the manner a refinement adds, e.g. "slowly").

Classes are data. They load from, in order of preference:

1. a :class:`motive.store.Library` (the database the ``motive db`` commands
   fill), when one is given or the default database exists and has classes;
2. the shipped library text files (``library/*.toml``), read with
   :mod:`motive.notation`.

:data:`ADVERBS` are the speed qualifiers applied to every matching class that
has no explicit refinement with that adverb: "raise_left_hand slowly".
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping

from ..body import Body, Pose, default_body
from ..movement import SuperMovement
from .criteria import Criterion, Speed, criterion_from_dict

__all__ = ["ClassDef", "ClassSet", "ADVERBS", "LIBRARY_DIR", "load_classes", "classes_from_document"]

#: The shipped library (located by :mod:`motive.resources`: the checkout's or the wheel's).
from ..resources import LIBRARY_DIR  # noqa: E402

#: Speed qualifiers (adverbs), measured on the joints of the class's limbs.
#: "slowly": no joint turns faster than 1 rad/s (a raise of 120 degrees in
#: 4 s peaks near 0.8 rad/s, one in 1.5 s near 3 rad/s); "quickly": some
#: joint turns at 4.5 rad/s or more, or the whole movement takes at most
#: 0.6 s. The peak speed, not the duration, decides "slowly": a wave of many
#: brisk swings lasts long without being slow.
ADVERBS: dict[str, Criterion] = {
    "slowly": Speed(max_peak=1.0),
    "quickly": Speed(max_duration=0.6, min_peak=4.5, mode="any"),
}


@dataclass(frozen=True)
class ClassDef:
    """A movement class for classification.

    Parameters
    ----------
    name : str
    description : str
    criteria : tuple of Criterion
        All must hold (each under its own ``when``; ``"reach"`` by default).
    symbol : str or None
        A nonterminal of the movement grammar that some span must parse as.
    refines : tuple of str
        More general classes; this class holds only if they hold.
    adverb : str or None
        The manner this class adds to what it refines.
    exemplars : tuple of str
        Names of closed movements that are members.
    """

    name: str
    description: str = ""
    criteria: tuple[Criterion, ...] = ()
    symbol: str | None = None
    refines: tuple[str, ...] = ()
    adverb: str | None = None
    exemplars: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        object.__setattr__(self, "criteria", tuple(criterion_from_dict(c) for c in self.criteria))
        object.__setattr__(self, "refines", tuple(self.refines))
        object.__setattr__(self, "exemplars", tuple(self.exemplars))

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> "ClassDef":
        """From plain data (a library class's ``to_dict``; unknown keys ignored)."""
        return cls(
            name=str(data["name"]),
            description=str(data.get("description", "") or ""),
            criteria=tuple(criterion_from_dict(c) for c in data.get("criteria", ()) or ()),
            symbol=data.get("symbol") or None,
            refines=tuple(data.get("refines", ()) or ()),
            adverb=data.get("adverb") or None,
            exemplars=tuple(data.get("exemplars", ()) or ()),
        )

    def to_dict(self) -> dict[str, Any]:
        return {
            "name": self.name, "description": self.description,
            "criteria": [c.to_dict() for c in self.criteria], "symbol": self.symbol,
            "refines": list(self.refines), "adverb": self.adverb, "exemplars": list(self.exemplars),
        }

    def joints(self) -> set[str]:
        """Joint names the criteria refer to."""
        out: set[str] = set()

        def walk(c: Any) -> None:
            for k in ("joint", "a", "b", "relative_to"):
                v = getattr(c, k, None)
                if isinstance(v, str):
                    out.add(v)
            for k in ("of", "during"):
                v = getattr(c, k, None)
                if isinstance(v, Criterion):
                    walk(v)
                elif isinstance(v, tuple):
                    for x in v:
                        walk(x)
            out.update(getattr(c, "joints", ()) or ())

        for c in self.criteria:
            walk(c)
        return out


@dataclass
class ClassSet:
    """Classes by name, plus the exemplar movements they name (when known).

    Attributes
    ----------
    classes : dict of str to ClassDef
    exemplars : dict of str to (SuperMovement, Pose or None, Body)
        Closed exemplar movements with their initial pose and body.
    source : str
        Where they came from (a path or a database URL).
    """

    classes: dict[str, ClassDef] = field(default_factory=dict)
    exemplars: dict[str, tuple[SuperMovement, Pose | None, Body]] = field(default_factory=dict)
    source: str = ""

    def __iter__(self):
        return iter(self.classes.values())

    def __len__(self) -> int:
        return len(self.classes)

    def __getitem__(self, name: str) -> ClassDef:
        try:
            return self.classes[name]
        except KeyError:
            raise KeyError(f"no class {name!r}; known classes: {', '.join(sorted(self.classes))}") from None

    def check(self) -> list[str]:
        """Problems: refinements of unknown classes, cycles."""
        probs = []
        for c in self.classes.values():
            for r in c.refines:
                if r not in self.classes:
                    probs.append(f"class {c.name!r} refines unknown class {r!r}")
        seen: dict[str, int] = {}

        def visit(n: str, stack: tuple[str, ...]) -> None:
            if n in stack:
                probs.append(f"classes refine each other in a cycle: {' -> '.join(stack + (n,))}")
                return
            if seen.get(n):
                return
            seen[n] = 1
            for r in self.classes[n].refines if n in self.classes else ():
                visit(r, stack + (n,))

        for n in self.classes:
            visit(n, ())
        return probs


def _as_super(mv: Any) -> SuperMovement | None:
    if isinstance(mv, SuperMovement) and not mv.is_open:
        return mv
    return None


def classes_from_document(doc: Any, source: str = "") -> ClassSet:
    """A :class:`ClassSet` from a :class:`motive.notation.Document` (the library's text files)."""
    bodies = {b.name: b.body for b in doc.of_kind("body")}
    poses = {p.name: p.pose for p in doc.of_kind("pose")}
    moves = {m.name: m for m in doc.of_kind("movement")}
    cs = ClassSet(source=source)
    for c in doc.of_kind("class"):
        file, line = doc.sources.get(("class", c.name), (source, 0))
        loc = doc.locators.get(file)
        cs.classes[c.name] = _checked_class(c, file, (loc.line(("class", c.name, "criteria")) if loc else 0) or line)
        for ex in c.exemplars:
            m = moves.get(ex)
            if m is None or _as_super(m.movement) is None:
                continue
            body = bodies.get(m.body, default_body()) if m.body else default_body()
            cs.exemplars[ex] = (m.movement, poses.get(m.pose) if m.pose else None, body)
    return cs


def _checked_class(c: Any, file: str, line: int = 0) -> ClassDef:
    """A library class for the classifier, its criteria checked now: a ``NotationError`` names the class, file and line."""
    try:
        return ClassDef.from_dict(c.to_dict())
    except (ValueError, TypeError, KeyError, OverflowError) as exc:
        from ..notation import NotationError, Problem  # noqa: PLC0415

        raise NotationError([Problem(file or "<library>", line, f"class {c.name!r}", "criteria", str(exc)[:300])]) from None


def _from_library(lib: Any) -> ClassSet:
    entries = lib.entries("class")
    cs = ClassSet(source=str(getattr(lib, "location", lambda: "")() if callable(getattr(lib, "location", None)) else getattr(lib, "location", "")))
    sources = {e.name: e.source for e in lib.list("class")} if entries and hasattr(lib, "list") else {}
    for c in entries:
        cs.classes[c.name] = _checked_class(c, f"{cs.source} (loaded from {sources[c.name]})" if sources.get(c.name) else cs.source)
        for ex in c.exemplars:
            try:
                m = lib.movement(ex)
            except Exception:  # noqa: BLE001 - a missing exemplar is not the classifier's concern
                continue
            if _as_super(m.movement) is None:
                continue
            try:
                body = lib.body(m.body).body if m.body else default_body()
                pose = lib.pose(m.pose).pose if m.pose else None
            except Exception:  # noqa: BLE001
                body, pose = default_body(), None
            cs.exemplars[ex] = (m.movement, pose, body)
    return cs


def load_classes(source: Any = None) -> ClassSet:
    """Load classes.

    Parameters
    ----------
    source : None, str, path, sequence of paths, Library, ClassSet or iterable of ClassDef/dict
        ``None``: the default library database when it exists and holds
        classes with criteria, else the shipped ``library/`` files. A path
        or paths: library text files or folders. A database URL
        (``sqlite:///...``) or a :class:`motive.store.Library`: that store.
    """
    if isinstance(source, ClassSet):
        return source
    if source is None:
        cs = _default_store()
        if cs is not None:
            return cs
        source = LIBRARY_DIR
    if hasattr(source, "entries") and hasattr(source, "movement_class"):
        return _from_library(source)
    if isinstance(source, str) and "://" in source:
        from ..store import Library  # noqa: PLC0415 - the store only in a loader

        with Library(source) as lib:
            return _from_library(lib)
    if isinstance(source, (str, os.PathLike)):
        source = [source]
    items = list(source)
    if items and all(isinstance(x, (ClassDef, Mapping)) for x in items):
        cs = ClassSet(source="python")
        for x in items:
            c = x if isinstance(x, ClassDef) else ClassDef.from_dict(x)
            cs.classes[c.name] = c
        return cs
    from ..notation import read_paths  # noqa: PLC0415

    doc = read_paths([Path(p) for p in items])
    return classes_from_document(doc, ", ".join(str(p) for p in items))


def _default_store() -> ClassSet | None:
    """Classes of the default library database, or ``None`` when there is none (or it has no criteria)."""
    try:
        from .._dburl import resolve_url  # noqa: PLC0415 - no SQLAlchemy import for a database that is not there

        url = resolve_url(None)
    except Exception:  # noqa: BLE001
        return None
    if url.startswith("sqlite:///") and not Path(url[len("sqlite:///"):]).exists():
        return None
    try:
        from ..store import Library  # noqa: PLC0415
    except Exception:  # noqa: BLE001 - no store: use the files
        return None
    try:
        with Library(url) as lib:
            cs = _from_library(lib)
    except Exception:  # noqa: BLE001 - an unreadable or uninitialised database: use the files
        return None
    if not cs.classes or not any(c.criteria or c.symbol for c in cs.classes.values()):
        return None
    return cs
