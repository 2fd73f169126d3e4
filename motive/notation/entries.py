"""Named library entries: what one table of a library file holds.

A library file defines four kinds of entry, each known by a name unique
within its kind:

* :class:`BodyEntry`: a :class:`motive.body.Body`;
* :class:`PoseEntry`: a :class:`motive.body.Pose` (an initial body state);
* :class:`MovementEntry`: a :class:`motive.movement.SimpleMovement` or
  :class:`motive.movement.SuperMovement`, closed or open, optionally with the
  body it was written for and the pose it starts from;
* :class:`MovementClass`: a class of movements (Chapter 4 of the reference):
  open movements that define it, closed exemplars, more general classes it
  refines, and room for the classifier (``criteria``, ``symbol``, ``adverb``).

All entries are immutable values that compare equal when their contents do.
"""

from __future__ import annotations

import json
import math
import re
from dataclasses import dataclass, field
from typing import Any, Iterator, Mapping, Union

from ..body import Body, Pose
from ..movement import SimpleMovement, SuperMovement
from .errors import brief

__all__ = [
    "KINDS",
    "NAME_RE",
    "NAME_RULE",
    "BodyEntry",
    "PoseEntry",
    "MovementEntry",
    "MovementClass",
    "Entry",
    "Document",
    "check_name",
    "check_criteria",
    "KeyValueError",
]


class KeyValueError(ValueError):
    """A value of an entry that its other keys make wrong; ``key`` is the key at fault (where a file's
    reader says the problem)."""

    def __init__(self, key: str, message: str):
        super().__init__(f"{key}: {message}")
        self.key, self.message = key, message

#: Entry kinds, in the order a file lists them.
KINDS = ("body", "pose", "movement", "class")

#: What an entry name looks like: a letter, then letters, digits, ``_``, ``-`` or ``.``.
NAME_RE = re.compile(r"^[A-Za-z][A-Za-z0-9_.\-]*\Z")

#: :data:`NAME_RE` in words, for messages.
NAME_RULE = "letters, digits, _, - and ., starting with a letter"


def check_name(name: object, kind: str) -> str:
    """Return ``name`` if it is a valid entry name, else raise ``ValueError``."""
    if not isinstance(name, str) or not NAME_RE.match(name):
        raise ValueError(f"{kind} name {brief(name)}: use {NAME_RULE}")
    return name


def _check_plain(value: Any, path: str) -> Any:
    """Validate plain TOML/JSON data (no null, no dates); return it with lists and dicts copied."""
    if isinstance(value, bool) or isinstance(value, (int, str)):
        return value
    if isinstance(value, float):
        if not math.isfinite(value):
            raise ValueError(f"{path}: numbers must be finite, got {brief(value)}")
        return value
    if isinstance(value, Mapping):
        out = {}
        for k, v in value.items():
            if not isinstance(k, str):
                raise ValueError(f"{path}: keys must be strings, got {brief(k)}")
            out[k] = _check_plain(v, f"{path}.{k}")
        return out
    if isinstance(value, (list, tuple)):
        return [_check_plain(v, f"{path}[{i}]") for i, v in enumerate(value)]
    raise ValueError(f"{path}: expected a string, number, boolean, array or table, got {type(value).__name__} {brief(value)}")


def check_criteria(criteria: Any) -> tuple[dict, ...]:
    """Validate a class's ``criteria``: a list of tables of plain data.

    The contents are the classifier's business (issue 4); here they are only
    checked to be tables whose values TOML and JSON can both carry.
    """
    if criteria is None:
        return ()
    if not isinstance(criteria, (list, tuple)):
        raise ValueError(f"criteria: expected an array of tables, got {type(criteria).__name__}")
    out = []
    for i, c in enumerate(criteria):
        if not isinstance(c, Mapping):
            raise ValueError(f"criteria[{i}]: expected a table, got {type(c).__name__} {brief(c)}")
        out.append(_check_plain(c, f"criteria[{i}]"))
    return tuple(out)


def _names(value: Any, what: str) -> tuple[str, ...]:
    if isinstance(value, str):
        value = [value]
    if not isinstance(value, (list, tuple)):
        raise ValueError(f"{what}: expected an array of names, got {brief(value)}")
    out = []
    for v in value:
        if not isinstance(v, str) or not NAME_RE.match(v):
            raise ValueError(f"{what}: {brief(v)} is not a name ({NAME_RULE})")
        out.append(v)
    return tuple(out)


@dataclass(frozen=True)
class BodyEntry:
    """A named body.

    Parameters
    ----------
    name : str
    body : Body
    description : str
    """

    name: str
    body: Body
    description: str = ""
    kind = "body"

    def __post_init__(self) -> None:
        check_name(self.name, "body")
        if not isinstance(self.body, Body):
            raise ValueError(f"body {brief(self.name)}: expected a Body, got {brief(self.body)}")

    def to_dict(self) -> dict[str, Any]:
        """Plain data (JSON): name, description and :meth:`Body.to_dict`."""
        return {"kind": "body", "name": self.name, "description": self.description, "body": self.body.to_dict()}

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> "BodyEntry":
        return cls(data["name"], Body.from_dict(data["body"]), data.get("description", ""))


@dataclass(frozen=True)
class PoseEntry:
    """A named pose (initial body state): local joint orientations.

    Parameters
    ----------
    name : str
    pose : Pose
        Its ``name`` is set to the entry name.
    description : str
    body : str or None
        Name of the body the pose is written for (default: any body with these joints).
    """

    name: str
    pose: Pose
    description: str = ""
    body: str | None = None
    kind = "pose"

    def __post_init__(self) -> None:
        check_name(self.name, "pose")
        if not isinstance(self.pose, Pose):
            raise ValueError(f"pose {brief(self.name)}: expected a Pose, got {brief(self.pose)}")
        if self.pose.name != self.name:
            object.__setattr__(self, "pose", Pose(self.pose.orientations, self.name))
        if self.body is not None:
            check_name(self.body, "body")

    def to_dict(self) -> dict[str, Any]:
        return {"kind": "pose", "name": self.name, "description": self.description, "body": self.body, "pose": self.pose.to_dict()}

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> "PoseEntry":
        return cls(data["name"], Pose.from_dict(data["pose"]), data.get("description", ""), data.get("body"))


Movement = Union[SimpleMovement, SuperMovement]


@dataclass(frozen=True)
class MovementEntry:
    """A named movement, simple or super, closed or open.

    Parameters
    ----------
    name : str
    movement : SimpleMovement or SuperMovement
        A super movement's ``name`` is set to the entry name.
    description : str
    pose : str or None
        Name of the pose the movement starts from (default: rest).
    body : str or None
        Name of the body it is written for (default: any body with these joints).
    """

    name: str
    movement: Movement
    description: str = ""
    pose: str | None = None
    body: str | None = None
    kind = "movement"

    def __post_init__(self) -> None:
        check_name(self.name, "movement")
        if isinstance(self.movement, SuperMovement):
            if self.movement.name != self.name:
                object.__setattr__(self, "movement", self.movement.renamed(self.name))
        elif not isinstance(self.movement, SimpleMovement):
            raise ValueError(f"movement {brief(self.name)}: expected a SimpleMovement or SuperMovement, got {brief(self.movement)}")
        for k in ("pose", "body"):
            if getattr(self, k) is not None:
                check_name(getattr(self, k), k)

    @property
    def is_simple(self) -> bool:
        return isinstance(self.movement, SimpleMovement)

    @property
    def is_open(self) -> bool:
        return self.movement.is_open

    def to_dict(self) -> dict[str, Any]:
        return {
            "kind": "movement",
            "name": self.name,
            "description": self.description,
            "pose": self.pose,
            "body": self.body,
            "simple": self.is_simple,
            "movement": self.movement.to_dict(),
        }

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> "MovementEntry":
        m = data["movement"]
        movement = SimpleMovement.from_dict(m) if data.get("simple") else SuperMovement.from_dict(m)
        return cls(data["name"], movement, data.get("description", ""), data.get("pose"), data.get("body"))


@dataclass(frozen=True, eq=True)
class MovementClass:
    """A class of movements (Chapter 4): a general definition and its exemplars.

    Everything about a class is in its one table: what it is (definitions,
    exemplars, refines, adverb) and how the classifier tells it (symbol,
    rules, criteria, the classes it suppresses and explains).

    Parameters
    ----------
    name : str
        ``snake_case``, e.g. ``raise_right_hand``.
    description : str
    definitions : tuple of str
        Names of (usually open) movements; a movement belongs to the class's
        definition when one of them admits it.
    exemplars : tuple of str
        Names of closed movements that are members of the class.
    refines : tuple of str
        Names of more general classes (``raise_right_hand_slowly`` refines
        ``raise_right_hand``).
    adverb : str or None
        The manner this class adds to the one it refines (``"slowly"``).
    symbol : str or None
        The event-grammar nonterminal that stands for the class.
    criteria : tuple of dict
        Classification criteria, plain data kept unchanged (read by the classifier).
    rules : tuple of str
        Event-grammar productions in nltk's CFG notation (``"A -> 'e+' 'e' | B"``):
        those of the class's symbol and of the helper symbols only it uses
        (read by the classifier, which checks them).
    suppresses : tuple of str
        Classes this one wins over when both hold over overlapping times (a
        hard negative over the gesture its events resemble).
    suppresses_why : str
        The physical reason, required when ``suppresses`` names any class.
    explains : tuple of str
        Classes whose occurrences inside this one's are part of it (a wave
        begins with a raise), reported as this one.
    explains_why : str
        The reason, required when ``explains`` names any class.
    """

    name: str
    description: str = ""
    definitions: tuple[str, ...] = ()
    exemplars: tuple[str, ...] = ()
    refines: tuple[str, ...] = ()
    adverb: str | None = None
    symbol: str | None = None
    criteria: tuple[dict, ...] = ()
    rules: tuple[str, ...] = ()
    suppresses: tuple[str, ...] = ()
    suppresses_why: str = ""
    explains: tuple[str, ...] = ()
    explains_why: str = ""
    kind = "class"

    def __post_init__(self) -> None:
        check_name(self.name, "class")
        for k in ("definitions", "exemplars", "refines", "suppresses", "explains"):
            object.__setattr__(self, k, _names(getattr(self, k), k))
        for k in ("adverb", "symbol", "description", "suppresses_why", "explains_why"):
            v = getattr(self, k)
            if v is not None and not isinstance(v, str):
                raise ValueError(f"{k}: expected a string, got {brief(v)}")
        rules = (self.rules,) if isinstance(self.rules, str) else self.rules
        if not isinstance(rules, (list, tuple)) or not all(isinstance(r, str) for r in rules):
            raise ValueError(f"rules: expected an array of grammar rules (text), got {brief(self.rules)}")
        object.__setattr__(self, "rules", tuple(rules))
        for k in ("suppresses", "explains"):
            if getattr(self, k) and not getattr(self, k + "_why").strip():
                raise KeyValueError(k, f"give the reason in {k}_why (what in the movement makes this class win)")
            if getattr(self, k + "_why").strip() and not getattr(self, k):
                raise KeyValueError(f"{k}_why", f"a reason for no {k}; give {k} = [...] (the classes it is the "
                                    f"reason for) or leave {k}_why out")
        object.__setattr__(self, "criteria", check_criteria(self.criteria))

    def __hash__(self) -> int:
        return hash((self.name, self.description, self.definitions, self.exemplars, self.refines, self.adverb, self.symbol,
                     json.dumps(self.criteria, sort_keys=True), self.rules, self.suppresses, self.explains))

    def to_dict(self) -> dict[str, Any]:
        return {
            "kind": "class",
            "name": self.name,
            "description": self.description,
            "definitions": list(self.definitions),
            "exemplars": list(self.exemplars),
            "refines": list(self.refines),
            "adverb": self.adverb,
            "symbol": self.symbol,
            "criteria": [dict(c) for c in self.criteria],
            "rules": list(self.rules),
            "suppresses": list(self.suppresses),
            "suppresses_why": self.suppresses_why,
            "explains": list(self.explains),
            "explains_why": self.explains_why,
        }

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> "MovementClass":
        return cls(
            data["name"],
            data.get("description", ""),
            tuple(data.get("definitions", ())),
            tuple(data.get("exemplars", ())),
            tuple(data.get("refines", ())),
            data.get("adverb"),
            data.get("symbol"),
            tuple(data.get("criteria", ())),
            tuple(data.get("rules", ())),
            tuple(data.get("suppresses", ())),
            data.get("suppresses_why", "") or "",
            tuple(data.get("explains", ())),
            data.get("explains_why", "") or "",
        )


Entry = Union[BodyEntry, PoseEntry, MovementEntry, MovementClass]

_FROM = {"body": BodyEntry, "pose": PoseEntry, "movement": MovementEntry, "class": MovementClass}


def entry_from_dict(data: Mapping[str, Any]) -> Entry:
    """Rebuild any entry from its ``to_dict()`` (the ``kind`` key says which)."""
    return _FROM[data["kind"]].from_dict(data)


@dataclass
class Document:
    """The entries of one library file (or of several), in the order given.

    Attributes
    ----------
    entries : list
        Entries of any kind; names are unique within a kind.
    sources : dict
        ``(kind, name) -> (file, line)`` where each entry was defined (for messages).
    locators : dict
        ``file -> Locator`` to find the line of any key (for messages).
    """

    entries: list[Entry] = field(default_factory=list)
    sources: dict[tuple[str, str], tuple[str, int]] = field(default_factory=dict)
    locators: dict[str, Any] = field(default_factory=dict, compare=False, repr=False)

    def of_kind(self, kind: str) -> list[Entry]:
        return [e for e in self.entries if e.kind == kind]

    @property
    def movements(self) -> list[MovementEntry]:
        return self.of_kind("movement")  # type: ignore[return-value]

    @property
    def classes(self) -> list[MovementClass]:
        return self.of_kind("class")  # type: ignore[return-value]

    @property
    def poses(self) -> list[PoseEntry]:
        return self.of_kind("pose")  # type: ignore[return-value]

    @property
    def bodies(self) -> list[BodyEntry]:
        return self.of_kind("body")  # type: ignore[return-value]

    def get(self, kind: str, name: str) -> Entry:
        for e in self.entries:
            if e.kind == kind and e.name == name:
                return e
        raise KeyError(f"no {kind} named {brief(name)}")

    def __iter__(self) -> Iterator[Entry]:
        return iter(self.entries)

    def __len__(self) -> int:
        return len(self.entries)

    def extend(self, other: "Document") -> None:
        self.entries.extend(other.entries)
        self.sources.update(other.sources)
        self.locators.update(other.locators)
