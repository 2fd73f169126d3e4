"""ORM models of the movement library (SQLAlchemy 2.0 typed declarative).

Tables
------
``motive_meta``        key/value; ``schema_version`` says which layout a file has.
``bodies``, ``poses``  one row per named entry, the full definition as JSON text.
``movements``          one row per movement: kind, open or closed, the joints it
                       moves (``joints_key``: sorted, comma separated), counts, JSON.
``movement_steps``     one row per step ``(joint, index)`` with the bounds of its
                       open attributes in indexed numeric columns: angle (radians),
                       duration and delay (seconds), and the axis when fixed.
                       A free bound is stored as +-:data:`UNBOUNDED`.
``classes``            movement classes; criteria and the rest as JSON text.
``class_exemplars``    one row per (class, exemplar movement name, position).
``clips``              batch work done on captured clips (schema version 2): one row per
                       (content hash, task), with the file, ok/failed, the result as JSON
                       or the error; what makes ``motive batch`` resumable.
``library_files``      the text of every library file loaded (schema version 3), by the
                       path entries name as their ``source``; what lets ``motive export``
                       into an empty folder keep the files' comments and entry order.

The layout is versioned twice over: ``motive_meta.schema_version`` (what this
code checks) and Alembic's ``alembic_version`` (which migration made it; see
:mod:`motive.store.schema`).

Definitions are plain JSON (the entries' ``to_dict()``), never pickles.
"""

from __future__ import annotations

import re
from typing import Any, Iterator, Mapping, Optional

from sqlalchemy import Boolean, Float, ForeignKey, Index, Integer, String, Text, UniqueConstraint
from sqlalchemy.orm import DeclarativeBase, Mapped, mapped_column, relationship

from ..notation.sources import MAX_SOURCE_LENGTH

__all__ = ["SCHEMA_VERSION", "UNBOUNDED", "BAD_TEXT", "column_problems", "text_problems", "Base", "MetaRow", "BodyRow", "PoseRow", "MovementRow", "StepRow", "ClassRow", "ExemplarRow", "ClipRow", "LibraryFileRow"]

#: The table layout this code reads and writes. Bump it with any change, and add
#: the Alembic revision that makes it (``motive/store/migrations/versions``).
SCHEMA_VERSION = 3

#: Stands for an unbounded end of a range (a free attribute) in bound columns.
UNBOUNDED = 1.0e300


class Base(DeclarativeBase):
    """Declarative base of the library tables."""


class MetaRow(Base):
    __tablename__ = "motive_meta"

    key: Mapped[str] = mapped_column(String(64), primary_key=True)
    value: Mapped[str] = mapped_column(Text)


class BodyRow(Base):
    __tablename__ = "bodies"

    id: Mapped[int] = mapped_column(Integer, primary_key=True)
    name: Mapped[str] = mapped_column(String(200), unique=True)
    description: Mapped[str] = mapped_column(Text, default="")
    source: Mapped[str] = mapped_column(String(MAX_SOURCE_LENGTH), default="")
    data: Mapped[str] = mapped_column(Text)


class PoseRow(Base):
    __tablename__ = "poses"

    id: Mapped[int] = mapped_column(Integer, primary_key=True)
    name: Mapped[str] = mapped_column(String(200), unique=True)
    description: Mapped[str] = mapped_column(Text, default="")
    body: Mapped[Optional[str]] = mapped_column(String(200))
    source: Mapped[str] = mapped_column(String(MAX_SOURCE_LENGTH), default="")
    data: Mapped[str] = mapped_column(Text)


class MovementRow(Base):
    __tablename__ = "movements"

    id: Mapped[int] = mapped_column(Integer, primary_key=True)
    name: Mapped[str] = mapped_column(String(200), unique=True)
    simple: Mapped[bool] = mapped_column(Boolean)
    is_open: Mapped[bool] = mapped_column(Boolean, index=True)
    description: Mapped[str] = mapped_column(Text, default="")
    pose: Mapped[Optional[str]] = mapped_column(String(200))
    body: Mapped[Optional[str]] = mapped_column(String(200))
    joints_key: Mapped[str] = mapped_column(String(1000))
    joint_count: Mapped[int] = mapped_column(Integer)
    step_count: Mapped[int] = mapped_column(Integer)
    source: Mapped[str] = mapped_column(String(MAX_SOURCE_LENGTH), default="")
    data: Mapped[str] = mapped_column(Text)

    steps: Mapped[list["StepRow"]] = relationship(back_populates="movement", cascade="all, delete-orphan", passive_deletes=True)

    __table_args__ = (Index("ix_movements_shape", "simple", "joints_key", "step_count"),)


class StepRow(Base):
    __tablename__ = "movement_steps"

    id: Mapped[int] = mapped_column(Integer, primary_key=True)
    movement_id: Mapped[int] = mapped_column(ForeignKey("movements.id", ondelete="CASCADE"))
    joint: Mapped[str] = mapped_column(String(200))
    idx: Mapped[int] = mapped_column(Integer)
    angle_lo: Mapped[float] = mapped_column(Float)
    angle_hi: Mapped[float] = mapped_column(Float)
    duration_lo: Mapped[float] = mapped_column(Float)
    duration_hi: Mapped[float] = mapped_column(Float)
    delay_lo: Mapped[float] = mapped_column(Float)
    delay_hi: Mapped[float] = mapped_column(Float)
    axis_x: Mapped[Optional[float]] = mapped_column(Float)
    axis_y: Mapped[Optional[float]] = mapped_column(Float)
    axis_z: Mapped[Optional[float]] = mapped_column(Float)

    movement: Mapped[MovementRow] = relationship(back_populates="steps")

    __table_args__ = (
        # every bound in the index: the admits pre-filter reads candidate steps from it alone
        Index("ix_steps_bounds", "movement_id", "joint", "idx", "angle_lo", "angle_hi", "duration_lo", "duration_hi", "delay_lo", "delay_hi"),
    )


class ClassRow(Base):
    __tablename__ = "classes"

    id: Mapped[int] = mapped_column(Integer, primary_key=True)
    name: Mapped[str] = mapped_column(String(200), unique=True)
    description: Mapped[str] = mapped_column(Text, default="")
    symbol: Mapped[Optional[str]] = mapped_column(String(200))
    adverb: Mapped[Optional[str]] = mapped_column(String(200))
    source: Mapped[str] = mapped_column(String(MAX_SOURCE_LENGTH), default="")
    data: Mapped[str] = mapped_column(Text)

    exemplars: Mapped[list["ExemplarRow"]] = relationship(back_populates="movement_class", cascade="all, delete-orphan", passive_deletes=True)


class ExemplarRow(Base):
    __tablename__ = "class_exemplars"

    id: Mapped[int] = mapped_column(Integer, primary_key=True)
    class_id: Mapped[int] = mapped_column(ForeignKey("classes.id", ondelete="CASCADE"), index=True)
    movement: Mapped[str] = mapped_column(String(200), index=True)
    position: Mapped[int] = mapped_column(Integer)

    movement_class: Mapped[ClassRow] = relationship(back_populates="exemplars")


class ClipRow(Base):
    """One piece of batch work on one captured clip (``motive batch``), keyed by content and task."""

    __tablename__ = "clips"

    id: Mapped[int] = mapped_column(Integer, primary_key=True)
    sha256: Mapped[str] = mapped_column(String(64))
    task: Mapped[str] = mapped_column(String(32))
    path: Mapped[str] = mapped_column(Text)
    ok: Mapped[bool] = mapped_column(Boolean)
    result: Mapped[Optional[str]] = mapped_column(Text)
    error: Mapped[Optional[str]] = mapped_column(Text)
    seconds: Mapped[float] = mapped_column(Float, default=0.0)

    __table_args__ = (UniqueConstraint("sha256", "task", name="uq_clips_sha256_task"),)


class LibraryFileRow(Base):
    """The text of one loaded library file, keyed by the ``source`` its entries name (``arm.toml``)."""

    __tablename__ = "library_files"

    id: Mapped[int] = mapped_column(Integer, primary_key=True)
    path: Mapped[str] = mapped_column(String(MAX_SOURCE_LENGTH), unique=True)
    text: Mapped[str] = mapped_column(Text)


#: Characters no text column takes, on either backend: NUL (U+0000; PostgreSQL's text and
#: varchar refuse it) and lone surrogates (U+D800..U+DFFF; no UTF-8 encoding, so neither
#: driver can send them). Every string of an entry is checked against it before the insert.
BAD_TEXT = re.compile("[\x00\ud800-\udfff]")


def _describe_bad(text: str) -> str:
    m = BAD_TEXT.search(text)
    assert m is not None
    c = m.group()
    what = "NUL (U+0000)" if c == "\x00" else f"a lone surrogate (U+{ord(c):04X})"
    return f"contains {what} at character {m.start() + 1}, which the library database cannot store"


def column_problems(table: Any, row: Mapping[str, Any]) -> Iterator[tuple[str, str]]:
    """``(column, message)`` for each value of ``row`` that ``table``'s columns cannot hold on every backend.

    The lengths are the columns' own (``String(200)``: ``Column.type.length``), so the
    schema above is the one place they are stated; SQLite does not enforce them and
    PostgreSQL does, so they are checked here for both. A string with a :data:`BAD_TEXT`
    character is refused too.
    """
    for key, value in row.items():
        if not isinstance(value, str):
            continue
        col = table.c.get(key)
        length = getattr(col.type, "length", None) if col is not None else None
        if length is not None and len(value) > length:
            yield key, f"is {len(value)} characters long; the library stores at most {length}"
        elif BAD_TEXT.search(value):
            yield key, _describe_bad(value)


def text_problems(data: Any, path: str = "") -> Iterator[tuple[str, str]]:
    """``(key path, message)`` for each string (key or value) in plain data holding a :data:`BAD_TEXT` character.

    Walks dicts and lists without recursion (the data of an entry can nest deeply).
    """
    stack: list[tuple[str, Any]] = [(path, data)]
    while stack:
        where, v = stack.pop()
        if isinstance(v, str):
            if BAD_TEXT.search(v):
                yield where, _describe_bad(v)
        elif isinstance(v, Mapping):
            for k, x in reversed(list(v.items())):
                sub = f"{where}.{k}" if where else str(k)
                if isinstance(k, str) and BAD_TEXT.search(k):
                    yield sub, "the key " + _describe_bad(k)
                stack.append((sub, x))
        elif isinstance(v, (list, tuple)):
            for i in range(len(v) - 1, -1, -1):
                stack.append((f"{where}[{i}]", v[i]))
