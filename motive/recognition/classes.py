"""Movement classes as the classifier sees them, and where they come from.

A :class:`ClassDef` is a class of the movement library (Chapter 4) reduced to
what classification needs: ``criteria`` (:mod:`.criteria`, all must hold),
an optional grammar ``symbol`` (some span of the movement must parse as it)
and the ``rules`` that define it, ``refines`` (more general classes that
must hold too: their criteria are inherited), an ``adverb`` (the manner a
refinement adds, e.g. "slowly"), and the classes it ``suppresses`` and
``explains``, each with its reason. Everything about a class is in its one
table of the library; the event grammar is the rules of the classes
(:func:`motive.recognition.recogniser.grammar_of`).

Classes are data. They load from, in order of preference:

1. a :class:`motive.store.Library` (the database the ``motive db`` commands
   fill), when one is given or the default database exists and has classes;
2. the shipped library text files (``library/*.toml``), read with
   :mod:`motive.notation`.

:data:`ADVERBS` are the speed qualifiers applied to every matching class that
has no explicit refinement with that adverb: "raise_left_hand slowly".
"""

from __future__ import annotations

import math
import numbers
import os
import typing
from dataclasses import dataclass, field, fields
from functools import lru_cache
from pathlib import Path
from typing import Any, Iterable, Mapping, Sequence

from ..body import Body, Pose, default_body
from ..movement import SuperMovement
from .._text import did_you_mean
from .criteria import Criterion, Speed, criterion_from_dict

__all__ = ["ClassDef", "ClassSet", "ADVERBS", "LIBRARY_DIR", "MAX_REFINES_DEPTH", "load_classes", "classes_from_document",
           "check_new_classes"]

#: Longest chain of refinements a class may head, the class itself counted: 64. The shipped
#: library's deepest chain is 3 classes; the classifier follows a chain class by class
#: (depth, inherited criteria), so a chain of thousands (a generated mistake) is refused
#: when the class is loaded, and an old database holding one is refused naming its class.
MAX_REFINES_DEPTH = 64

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
    rules : tuple of str
        Event-grammar productions (nltk CFG notation) the class brings: its
        symbol's and its helpers'. The recogniser's grammar is the rules of
        its classes (:func:`motive.recognition.recogniser.grammar_of`).
    suppresses, explains : tuple of str
        Classes this one wins over when both hold over overlapping times, and
        those whose occurrences inside its own are part of it.
    suppresses_why, explains_why : str
        Their reasons (what in the movement makes it so).
    """

    name: str
    description: str = ""
    criteria: tuple[Criterion, ...] = ()
    symbol: str | None = None
    refines: tuple[str, ...] = ()
    adverb: str | None = None
    exemplars: tuple[str, ...] = ()
    rules: tuple[str, ...] = ()
    suppresses: tuple[str, ...] = ()
    suppresses_why: str = ""
    explains: tuple[str, ...] = ()
    explains_why: str = ""

    def __post_init__(self) -> None:
        if not isinstance(self.name, str):
            raise ValueError(f"a class name must be text, got {self.name!r:.60}")
        for k in ("symbol", "adverb", "suppresses_why", "explains_why"):
            v = getattr(self, k)
            if v is not None and not isinstance(v, str):
                raise ValueError(f"{k} must be text, got {v!r:.60}")
        for k in ("refines", "exemplars", "rules", "suppresses", "explains"):
            v = getattr(self, k)
            if isinstance(v, (str, bytes)) or not isinstance(v, Sequence) or not all(isinstance(x, str) for x in v):
                raise ValueError(f"{k} must be a list of names, got {v!r:.60}")
            object.__setattr__(self, k, tuple(v))
        if isinstance(self.criteria, (str, bytes, Mapping)) or not isinstance(self.criteria, Sequence):
            raise ValueError(f"criteria must be a list of criteria, got {self.criteria!r:.60}")
        try:
            crit = tuple(criterion_from_dict(c) for c in self.criteria)
        except RecursionError:
            raise ValueError("criteria nest too deeply (all/any/not inside one another)") from None
        for c in crit:
            _check_values(c)
        object.__setattr__(self, "criteria", crit)

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> "ClassDef":
        """From plain data (a library class's ``to_dict``; unknown keys ignored)."""
        return cls(
            name=str(data["name"]),
            description=str(data.get("description", "") or ""),
            criteria=data.get("criteria", ()) or (),
            symbol=data.get("symbol") or None,
            refines=data.get("refines", ()) or (),
            adverb=data.get("adverb") or None,
            exemplars=data.get("exemplars", ()) or (),
            rules=data.get("rules", ()) or (),
            suppresses=data.get("suppresses", ()) or (),
            suppresses_why=str(data.get("suppresses_why", "") or ""),
            explains=data.get("explains", ()) or (),
            explains_why=str(data.get("explains_why", "") or ""),
        )

    def to_dict(self) -> dict[str, Any]:
        return {
            "name": self.name, "description": self.description,
            "criteria": [c.to_dict() for c in self.criteria], "symbol": self.symbol,
            "refines": list(self.refines), "adverb": self.adverb, "exemplars": list(self.exemplars),
            "rules": list(self.rules), "suppresses": list(self.suppresses), "suppresses_why": self.suppresses_why,
            "explains": list(self.explains), "explains_why": self.explains_why,
        }

    def joints(self, limb: bool = False) -> set[str]:
        """Joint names the criteria refer to; with ``limb``, those of the limb the class moves (what its
        manner is measured on): a ``returns`` criterion's points say where the body ends up, not which
        limb moves, and are left out."""
        out: set[str] = set()

        def walk(c: Any) -> None:
            if limb and getattr(c, "kind", None) == "returns":
                return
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


@lru_cache(maxsize=None)
def _hints(cls: type) -> dict[str, Any]:
    """The field types of a criterion class, from its own annotations (the one statement of them)."""
    hints = typing.get_type_hints(cls)
    return {f.name: hints[f.name] for f in fields(cls)}


def _is_number(v: Any) -> bool:
    """A finite real number (numpy's scalars too), not a truth value."""
    if isinstance(v, bool) or not isinstance(v, numbers.Real):
        return False
    try:
        return math.isfinite(float(v))
    except OverflowError:  # an int beyond a float
        return False


def _fits(v: Any, hint: Any, pending: list) -> str | None:
    """What ``v`` should be when it is not of type ``hint`` (``None`` when it is); criteria found go to ``pending``."""
    from .criteria import Criterion as _Criterion  # noqa: PLC0415

    origin, args = typing.get_origin(hint), typing.get_args(hint)
    if hint is Any:  # an axis: a name or a vector
        if isinstance(v, str) or (isinstance(v, tuple) and all(_is_number(x) for x in v)):
            return None
        return "an axis name or a vector of finite numbers"
    if origin in (typing.Union, getattr(__import__("types"), "UnionType", typing.Union)):
        if v is None and type(None) in args:
            return None
        wants = [w for w in (_fits(v, a, pending) for a in args if a is not type(None)) if w]
        return None if len(wants) < len([a for a in args if a is not type(None)]) else " or ".join(wants)
    if origin is tuple:
        if not isinstance(v, tuple):
            return "a list"
        if len(args) == 2 and args[1] is Ellipsis:
            items = [(x, args[0]) for x in v]
        elif len(args) != len(v):
            return f"a list of {len(args)}"
        else:
            items = list(zip(v, args))
        for x, a in items:
            w = _fits(x, a, pending)
            if w:
                return f"a list, each {w}"
        return None
    if isinstance(hint, type) and issubclass(hint, _Criterion):
        if isinstance(v, _Criterion):
            pending.append(v)
            return None
        return "a criterion"
    if hint is float:
        return None if _is_number(v) else "a finite number"
    if hint is int:
        return None if _is_number(v) and float(v).is_integer() else "a whole number"
    if hint is bool:
        return None if isinstance(v, bool) else "true or false"
    if hint is str:
        return None if isinstance(v, str) else "text"
    return None


def _check_values(criterion: Any) -> None:
    """Every parameter of ``criterion`` (and the criteria inside it) of the type its class declares, numbers finite.

    What a criterion's own checks leave open (a list where a number goes, an integer
    beyond a float) is refused here, when the class is built, instead of failing
    every later classification. The types are the criterion classes' annotations.
    """
    pending = [criterion]
    while pending:
        c = pending.pop()
        for name, hint in _hints(type(c)).items():
            v = getattr(c, name)
            want = _fits(v, hint, pending)
            if want:
                raise ValueError(f"{c.kind}: {name} must be {want}, got {v!r:.60}")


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
    lines : dict of (str, str) to (str, int)
        For classes read from text files: ``(class, key)`` -> the file and line
        of that key of its table (``key`` ``""``: the table itself), so that a
        problem found later (the grammar its rules make) can be said there.
    """

    classes: dict[str, ClassDef] = field(default_factory=dict)
    exemplars: dict[str, tuple[SuperMovement, Pose | None, Body]] = field(default_factory=dict)
    source: str = ""
    lines: dict[tuple[str, str], tuple[str, int]] = field(default_factory=dict)

    def at(self, name: str, key: str = "") -> str:
        """``"file:line: "`` of class ``name``'s ``key`` (or of its table) when read from a file, else ``""``."""
        file, line = self.lines.get((name, key)) or self.lines.get((name, ""), ("", 0))
        return f"{file}:{line}: " if file and line else (f"{file}: " if file else "")

    def __iter__(self):
        return iter(self.classes.values())

    def __len__(self) -> int:
        return len(self.classes)

    def __getitem__(self, name: str) -> ClassDef:
        try:
            return self.classes[name]
        except KeyError:
            raise KeyError(f"no class {name!r}; known classes: {', '.join(sorted(self.classes))}") from None

    def problems(self) -> list[tuple[str, tuple[str, ...], str]]:
        """``(class, classes involved, message)`` for refinements of unknown classes, cycles, and chains
        longer than :data:`MAX_REFINES_DEPTH`. No recursion: any number of classes, any chain."""
        probs: list[tuple[str, tuple[str, ...], str]] = []
        classes = self.classes
        for c in classes.values():
            for r in c.refines:
                if r not in classes:
                    probs.append((c.name, (c.name,), f"class {c.name!r} refines unknown class {r!r}"
                                                     + did_you_mean(r, sorted(classes))))
        depth: dict[str, int] = {}
        state: dict[str, int] = {}  # 1: on the path being walked, 2: done
        for root in classes:
            if root in state:
                continue
            state[root] = 1
            path = [root]
            stack = [iter(classes[root].refines)]
            while stack:
                nxt = next(stack[-1], None)
                if nxt is None:
                    n = path.pop()
                    stack.pop()
                    state[n] = 2
                    depth[n] = 1 + max((depth.get(r, 0) for r in classes[n].refines if r in classes), default=0)
                    if depth[n] == MAX_REFINES_DEPTH + 1:
                        chain = [n]
                        while len(chain) < 4:
                            below = [r for r in classes[chain[-1]].refines if r in classes]
                            if not below:
                                break
                            chain.append(max(below, key=lambda r: depth.get(r, 0)))
                        probs.append((n, (n,), f"class {n!r} is {MAX_REFINES_DEPTH + 1} classes deep in refinements "
                                               f"({' -> '.join(chain)} -> ...); at most {MAX_REFINES_DEPTH} classes "
                                               "(MAX_REFINES_DEPTH) may refine one another in a line"))
                    continue
                if nxt not in classes or state.get(nxt) == 2:
                    continue
                if state.get(nxt) == 1:
                    cyc = path[path.index(nxt):] + [nxt]
                    probs.append((cyc[0], tuple(cyc[:-1]), f"classes refine each other in a cycle: {' -> '.join(cyc)}"))
                    continue
                state[nxt] = 1
                path.append(nxt)
                stack.append(iter(classes[nxt].refines))
        return probs

    def check(self) -> list[str]:
        """Problems: refinements of unknown classes, cycles, chains deeper than :data:`MAX_REFINES_DEPTH`."""
        return [m for _n, _inv, m in self.problems()]


def _as_super(mv: Any) -> SuperMovement | None:
    if isinstance(mv, SuperMovement) and not mv.is_open:
        return mv
    return None


def classes_from_document(doc: Any, source: str = "") -> ClassSet:
    """A :class:`ClassSet` from a :class:`motive.notation.Document` (the library's text files)."""
    bodies = {b.name: b.body for b in doc.of_kind("body")}
    poses = {p.name: p.pose for p in doc.of_kind("pose")}
    moves = {m.name: m for m in doc.of_kind("movement")}
    joints = known_joints(bodies.values())
    cs = ClassSet(source=source)
    for c in doc.of_kind("class"):
        file, line = doc.sources.get(("class", c.name), (source, 0))
        loc = doc.locators.get(file)
        cs.lines[(c.name, "")] = (file, line)
        for key in ("symbol", "rules", "criteria"):
            cs.lines[(c.name, key)] = (file, (loc.line(("class", c.name, key)) if loc else 0) or line)
        cs.classes[c.name] = _checked_class(c, file, cs.lines[(c.name, "criteria")][1], joints)
        for ex in c.exemplars:
            m = moves.get(ex)
            if m is None or _as_super(m.movement) is None:
                continue
            body = bodies.get(m.body, default_body()) if m.body else default_body()
            cs.exemplars[ex] = (m.movement, poses.get(m.pose) if m.pose else None, body)
    return cs


def _checked_class(c: Any, file: str, line: int = 0, joints: Iterable[str] | None = None) -> ClassDef:
    """A library class for the classifier, its criteria checked now: a ``NotationError`` names the class, file and
    line. ``joints``: the joints its criteria may name (those of the bodies known: a misspelt one is refused
    here, with the closest, rather than when a movement is classified)."""
    from ..notation import NotationError, Problem  # noqa: PLC0415

    try:
        cd = ClassDef.from_dict(c.to_dict())
    except (ValueError, TypeError, KeyError, OverflowError) as exc:
        raise NotationError([Problem(file or "<library>", line, f"class {c.name!r}", "criteria", str(exc)[:300])]) from None
    if joints is not None:
        known = set(joints)
        bad = sorted(j for j in cd.joints() if j not in known)
        if bad:
            raise NotationError([Problem(file or "<library>", line, f"class {c.name!r}", "criteria",
                                         f"no body has a joint {bad[0]!r}{did_you_mean(bad[0], sorted(known))}")])
    return cd


def known_joints(bodies: Iterable[Body] = ()) -> set[str]:
    """The joints a class's criteria may name: the default body's and those of ``bodies``."""
    out = set(default_body().joints)
    for b in bodies:
        out.update(b.joints)
    return out


def check_new_classes(new: Sequence[tuple[Any, str, int]], stored: Mapping[str, Sequence[str]],
                      joints: Iterable[str] | None = None) -> list[Any]:
    """Problems of library classes about to be stored, as :class:`~motive.notation.Problem` s.

    Each class of ``new`` (``(class entry, file, line)``) is built as the classifier
    builds it (:func:`_checked_class`: kinds, parameters, their types), then the
    refinements of all of them together with the ``stored`` ones they join
    (``name -> refines``; a new class replaces a stored one of its name) are
    checked as :meth:`ClassSet.check` does before classifying: unknown classes,
    cycles, chains longer than :data:`MAX_REFINES_DEPTH`; a ``symbol``, and every
    symbol its ``rules`` use, must be defined by these classes' rules or the
    shipped ones, and every event they use emitted by a detector
    (:func:`~motive.recognition.recogniser.grammar_of`, as the recogniser
    requires); with ``joints``, the joints the criteria name must be among them.
    A problem only among stored classes is not the new file's: it is left out.
    """
    from ..notation import NotationError, Problem  # noqa: PLC0415

    probs: list[Any] = []
    cs = ClassSet()
    for name, refines in stored.items():
        try:
            cs.classes[name] = ClassDef(name, refines=tuple(refines))
        except (ValueError, TypeError):
            cs.classes[name] = ClassDef(name)
    where: dict[str, tuple[str, int]] = {}
    for c, file, line in new:
        where[c.name] = (file, line)
        try:
            cs.classes[c.name] = _checked_class(c, file, line, joints)
        except NotationError as exc:
            probs += exc.problems
            refines = [r for r in getattr(c, "refines", ()) or () if isinstance(r, str)]
            cs.classes[c.name] = ClassDef(c.name, refines=tuple(refines))
    # the symbols and rules: every symbol a class names or a rule uses is defined by some class's rules
    # (these, or the shipped classes'), every rule reads (recogniser.grammar_of, which classify builds)
    graded = [cs.classes[c.name] for c, _f, _l in new if cs.classes[c.name].symbol or cs.classes[c.name].rules]
    if graded:
        from .detectors import default_detectors  # noqa: PLC0415
        from .recogniser import GrammarError, grammar_of, unemitted  # noqa: PLC0415 - only when a class names a symbol

        where_of = {c.name: (f, n) for c, f, n in new}
        try:
            g = grammar_of(graded)
        except GrammarError as exc:
            who = exc.class_name if exc.class_name in where_of else new[0][0].name
            file, line = where_of[who]
            probs.append(Problem(file or "<library>", line, f"class {who!r}", exc.key,
                                 str(exc).replace(f"class {who!r}: ", "", 1)[:300]))
        else:  # the events the new classes' rules use: each emitted by a shipped detector
            emitted = default_detectors().terminals
            for who, bad in unemitted(g, emitted).items():
                if who in where_of:
                    file, line = where_of[who]
                    probs.append(Problem(file or "<library>", line, f"class {who!r}", "rules",
                                         f"no detector emits {bad[0]!r}{did_you_mean(bad[0], sorted(emitted))}"))
    # a refinement problem the stored classes alone do not have is the new file's, whichever class it names
    # (a new class under a stored chain of MAX_REFINES_DEPTH makes the stored top of it too deep)
    alone = ClassSet()
    for name, refines in stored.items():
        alone.classes[name] = ClassDef(name, refines=tuple(r for r in refines if isinstance(r, str)))
    before = {message for _n, _i, message in alone.problems()}
    for _name, involved, message in cs.problems():
        if message in before:
            continue
        mine = next((n for n in involved if n in where), None)
        if mine is None and where:  # a stored class made too deep by new ones below it: said at the first new class
            mine = next(iter(where))
            message += f" (with the classes this file defines, e.g. {mine!r})"
        if mine is None:
            continue
        file, line = where[mine]
        probs.append(Problem(file or "<library>", line, f"class {mine!r}", "refines", message))
    return probs


def _from_library(lib: Any) -> ClassSet:
    entries = lib.entries("class")
    try:
        joints: set[str] | None = known_joints(b.body for b in lib.entries("body"))
    except Exception:  # noqa: BLE001 - a body that cannot be read: its classes are not refused for it
        joints = None
    cs = ClassSet(source=str(getattr(lib, "location", lambda: "")() if callable(getattr(lib, "location", None)) else getattr(lib, "location", "")))
    sources = {e.name: e.source for e in lib.list("class")} if entries and hasattr(lib, "list") else {}
    for c in entries:
        cs.classes[c.name] = _checked_class(c, f"{cs.source} (loaded from {sources[c.name]})" if sources.get(c.name) else cs.source,
                                            joints=joints)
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

        with Library(source, readonly=True) as lib:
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
        from .._dburl import default_missing, resolve_url  # noqa: PLC0415 - no SQLAlchemy import for a database that is not there

        if default_missing():
            return None
        url = resolve_url(None)
    except Exception:  # noqa: BLE001
        return None
    try:
        from ..store import Library  # noqa: PLC0415
    except Exception:  # noqa: BLE001 - no store: use the files
        return None
    try:
        with Library(url, readonly=True) as lib:
            cs = _from_library(lib)
    except Exception:  # noqa: BLE001 - an unreadable or uninitialised database: use the files
        return None
    if not cs.classes or not any(c.criteria or c.symbol for c in cs.classes.values()):
        return None
    return cs
