"""The movement library as a Python API over the database.

>>> from motive.store import Library
>>> with Library("sqlite:////tmp/lib.db", create=True) as lib:      # doctest: +SKIP
...     lib.load(["library/"])
...     lib.admitting(motive.examples.salute())                     # stored movements that admit it

Every public method that changes the database runs in one transaction: it
either happens entirely or not at all. On SQLite a writing transaction
starts with ``BEGIN IMMEDIATE`` (see :mod:`motive.store.engine`), so two
processes writing at once queue behind the busy timeout.
"""

from __future__ import annotations

import json
import os
import sys
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Iterable, Iterator, Mapping, Sequence

from sqlalchemy import Select, and_, delete, exists, func, insert, or_, select
from sqlalchemy.engine import make_url
from sqlalchemy.orm import Session

from .._dburl import CREATE_HINT
from ..movement import Choice, Free, Range, SimpleMovement, SuperMovement
from ..notation.entries import KINDS, BodyEntry, Document, Entry, MovementClass, MovementEntry, PoseEntry, entry_from_dict
from ..notation.errors import NotationError, Problem
from ..notation.reader import check_references, collect_paths, library_files
from ..notation.sources import target_below, unsafe_source
from ..notation.writer import write_library
from .engine import make_engine, resolve_url, writer
from .models import BAD_TEXT, UNBOUNDED, column_problems, text_problems
from .models import BodyRow, ClassRow, ClipRow, ExemplarRow, LibraryFileRow, MovementRow, PoseRow, StepRow
from .schema import SchemaError, check_state, read_state
from .schema import create as create_schema

__all__ = ["Library", "LibraryError", "SchemaError", "NotInitialisedError", "Summary", "LoadReport"]

_ROW = {"body": BodyRow, "pose": PoseRow, "movement": MovementRow, "class": ClassRow}
_CHUNK = 500  # names per IN (...) list
_INSERT_CHUNK = 20_000
_TOL = 1e-9  # the core's relative tolerance; the SQL pre-filter widens bounds by more


class LibraryError(ValueError):
    """A request the library refuses (unknown name, duplicate, reference to nothing)."""


class NotInitialisedError(LibraryError):
    """There is no library at the URL yet."""


@dataclass(frozen=True)
class Summary:
    """One line about an entry, for listings.

    ``is_open``, ``joints`` and ``steps`` describe movements (``None`` / empty otherwise);
    ``source`` is the library file the entry was loaded from.
    """

    kind: str
    name: str
    description: str = ""
    is_open: bool | None = None
    simple: bool | None = None
    joints: tuple[str, ...] = ()
    steps: int | None = None
    source: str = ""

    def to_dict(self) -> dict[str, Any]:
        return {"kind": self.kind, "name": self.name, "description": self.description, "is_open": self.is_open,
                "simple": self.simple, "joints": list(self.joints), "steps": self.steps, "source": self.source}


@dataclass
class LoadReport:
    """What a load did: ``(kind, name)`` lists of added, replaced and unchanged entries."""

    added: list[tuple[str, str]] = field(default_factory=list)
    replaced: list[tuple[str, str]] = field(default_factory=list)
    unchanged: list[tuple[str, str]] = field(default_factory=list)
    files: int = 0

    @property
    def changed(self) -> bool:
        return bool(self.added or self.replaced)

    def to_dict(self) -> dict[str, Any]:
        return {"files": self.files, "added": len(self.added), "replaced": len(self.replaced), "unchanged": len(self.unchanged),
                "added_names": [f"{k}:{n}" for k, n in self.added], "replaced_names": [f"{k}:{n}" for k, n in self.replaced]}

    def __str__(self) -> str:
        from .._text import count_of  # noqa: PLC0415

        return (f"{count_of(self.files, 'file')}: {len(self.added)} added, {len(self.replaced)} replaced, "
                f"{len(self.unchanged)} unchanged")


def _chunks(seq: Sequence[Any], n: int) -> Iterator[Sequence[Any]]:
    for i in range(0, len(seq), n):
        yield seq[i:i + n]


def _bounds(v: Any, free: tuple[float, float]) -> tuple[float, float]:
    if isinstance(v, Free):
        return free
    if isinstance(v, Range):
        return v.lo, v.hi
    if isinstance(v, Choice):
        bs = [_bounds(x, free) for x in v.values]
        return min(b[0] for b in bs), max(b[1] for b in bs)
    return float(v), float(v)


_ANGLE_FREE = (-UNBOUNDED, UNBOUNDED)
_TIME_FREE = (0.0, UNBOUNDED)


def _step_row(mid: int, joint: str, idx: int, delay: Any, m: SimpleMovement) -> dict[str, Any]:
    # a step with a curved path has no angle: its row admits any angle, and
    # the exact check compares the paths
    a = _ANGLE_FREE if m.path is not None else _bounds(m.angle, _ANGLE_FREE)
    d = _bounds(m.duration, _TIME_FREE)
    e = _bounds(delay, _TIME_FREE)
    ax = m.axis if isinstance(m.axis, tuple) else (None, None, None)
    return {"movement_id": mid, "joint": joint, "idx": idx, "angle_lo": a[0], "angle_hi": a[1], "duration_lo": d[0], "duration_hi": d[1],
            "delay_lo": e[0], "delay_hi": e[1], "axis_x": ax[0], "axis_y": ax[1], "axis_z": ax[2]}


def _dumps(entry: Entry) -> str:
    return json.dumps(entry.to_dict(), separators=(",", ":"), ensure_ascii=False)


def _rows(entry: Entry, rid: int, data: str, source: str) -> tuple[dict[str, Any], list[dict[str, Any]], list[dict[str, Any]]]:
    """(main row, step rows, exemplar rows) for one entry."""
    base = {"id": rid, "name": entry.name, "description": entry.description, "source": source, "data": data}
    if isinstance(entry, MovementEntry):
        m = entry.movement
        if isinstance(m, SimpleMovement):
            steps = [_step_row(rid, "", 0, 0.0, m)]
            joints: tuple[str, ...] = ()
        else:
            steps = [_step_row(rid, j, i, s.delay, s.movement) for j, i, s in m.steps()]
            joints = m.joints
        base.update(simple=entry.is_simple, is_open=m.is_open, pose=entry.pose, body=entry.body, joints_key=",".join(sorted(joints)),
                    joint_count=len(joints), step_count=len(steps))
        return base, steps, []
    if isinstance(entry, MovementClass):
        base.update(symbol=entry.symbol, adverb=entry.adverb)
        return base, [], [{"class_id": rid, "movement": n, "position": i} for i, n in enumerate(entry.exemplars)]
    if isinstance(entry, PoseEntry):
        base.update(body=entry.body)
    return base, [], []


#: Column of a row -> key of the entry it comes from (for messages).
_ENTRY_KEY = {"joints_key": "joints", "joint": "joints", "movement": "exemplars"}


def _shown(name: str) -> str:
    """``name`` quoted for a message, cut to 80 characters."""
    return repr(name) if len(name) <= 80 else repr(name[:80]) + f"... ({len(name)} characters)"


def _entry_problems(entry: Entry, data: str, source: str) -> list[tuple[str, str]]:
    """``(key, message)`` for each value of ``entry`` its rows cannot hold, the same on every backend.

    The lengths are the columns' (:func:`~motive.store.models.column_problems`); every
    string of the entry's data, at any depth, is checked for characters no database
    text takes (:data:`~motive.store.models.BAD_TEXT`).
    """
    main, steps, exemplars = _rows(entry, 0, data, source)
    out: list[tuple[str, str]] = []
    for table, rows in ((_ROW[entry.kind].__table__, [main]), (StepRow.__table__, steps), (ExemplarRow.__table__, exemplars)):
        for r in rows:
            for col, msg in column_problems(table, {k: v for k, v in r.items() if k != "data"}):
                if col != "source" and "characters long" not in msg:
                    continue  # a bad character: the walk over the data below names its key
                pair = (_ENTRY_KEY.get(col, col), msg)
                if pair not in out:
                    out.append(pair)
    out += [p for p in text_problems(entry.to_dict()) if p not in out]
    return out


def _storable(text: str) -> str:
    """A message or path with each character no database text takes written as its escape (``\\x00``)."""
    return BAD_TEXT.sub(lambda m: repr(m.group())[1:-1], text)


def _key_path(key: str) -> tuple[str | int, ...]:
    """``"criteria[0].joint"`` -> ``("criteria", 0, "joint")`` (a locator's path)."""
    out: list[str | int] = []
    for part in key.split("."):
        name, *idx = part.split("[")
        if name:
            out.append(name)
        out += [int(i.rstrip("]")) for i in idx if i.rstrip("]").isdigit()]
    return tuple(out)


def _like(text: str) -> str:
    return "%" + text.replace("\\", "\\\\").replace("%", "\\%").replace("_", "\\_") + "%"


def _references(entry: Entry) -> list[tuple[str, str]]:
    if isinstance(entry, MovementEntry):
        return [(k, getattr(entry, k)) for k in ("pose", "body") if getattr(entry, k)]
    if isinstance(entry, PoseEntry):
        return [("body", entry.body)] if entry.body else []
    if isinstance(entry, MovementClass):
        return [("movement", n) for n in entry.definitions + entry.exemplars] + \
            [("class", n) for n in entry.refines + entry.suppresses + entry.explains]
    return []


class Library:
    """A movement library in a database.

    Parameters
    ----------
    url : str, optional
        Any SQLAlchemy URL, or a file path (SQLite). Default ``$MOTIVE_DB``,
        else ``library.db`` in the user data folder,
        :func:`platformdirs.user_data_dir` (on Linux ``$XDG_DATA_HOME/motive``,
        by default ``~/.local/share/motive``; see :func:`~motive.store.default_url`).
    create : bool
        Create the tables when the database is empty (``motive db init``).
        Without it, a missing library raises :class:`NotInitialisedError`.
    readonly : bool
        Only read (what the reading commands do): an SQLite file is opened
        read-only, so nothing about it changes (not its journal mode) and one in
        a read-only folder is read; a missing or empty file is a
        :class:`NotInitialisedError` naming it, never created. Writing methods
        raise :class:`LibraryError`.

    Raises
    ------
    SchemaError
        The database was written with another schema version (or is not a
        motive library); it is never changed silently.
    """

    def __init__(self, url: str | None = None, *, create: bool = False, readonly: bool = False):
        if create and readonly:
            raise ValueError("a library opened read-only cannot be created")
        self.url = resolve_url(url)
        self.readonly = readonly
        #: ``(table, name)`` of the stored rows found corrupt so far (each warned about once).
        self.corrupt: list[tuple[str, str]] = []
        u = make_url(self.url)
        self._sqlite_file = None
        if u.get_backend_name() == "sqlite" and u.database and u.database != ":memory:":
            self._sqlite_file = Path(u.database).expanduser()
            if not create and not self._sqlite_file.exists():
                raise NotInitialisedError(f"no motive library at {self._sqlite_file}; {CREATE_HINT}")
            if self._sqlite_file.is_dir():
                raise NotInitialisedError(f"{self._sqlite_file} is a folder, not a database file; give a library database "
                                          f"file with --db (e.g. --db {self._sqlite_file / 'library.db'})")
            if readonly and self._sqlite_file.exists() and not self._sqlite_file.is_file():
                raise NotInitialisedError(f"{self._sqlite_file} is not a file; give the library database file with --db")
            if readonly and self._sqlite_file.stat().st_size == 0:
                raise NotInitialisedError(f"{self._sqlite_file} is empty, not a motive library; {CREATE_HINT}")
        self.engine = make_engine(self.url, readonly=readonly)
        self._writer = writer(self.engine)
        try:
            self._check_schema(create)
        except BaseException:
            self.engine.dispose()
            raise

    # -- lifetime -----------------------------------------------------------
    def close(self) -> None:
        """Release the database connections."""
        self.engine.dispose()

    def __enter__(self) -> "Library":
        return self

    def __exit__(self, *exc: Any) -> None:
        self.close()

    def __repr__(self) -> str:
        return f"Library({self.url!r})"

    def _read(self) -> Session:
        return Session(self.engine)

    def _write(self) -> Session:
        if self.readonly:
            raise LibraryError(f"{self.location} was opened read-only; open it without readonly to change it")
        return Session(self._writer)

    def _decode(self, kind: str, name: str, data: Any, *, strict: bool) -> Entry | None:
        """The stored entry ``kind`` ``name`` from its JSON ``data``.

        A corrupt row (not JSON, or not an entry) is a :class:`LibraryError` naming
        its table and entry when ``strict`` (the command needs that entry); else it
        is skipped (``None``) with one warning line on stderr per row
        (:attr:`corrupt` lists them), so that the rest of the library still works.
        """
        try:
            return entry_from_dict(json.loads(data))
        except (ValueError, TypeError, KeyError, AttributeError, IndexError, OverflowError, RecursionError) as exc:
            if isinstance(exc, json.JSONDecodeError) or not isinstance(data, str):
                reason = "its data is not JSON"
            elif isinstance(exc, KeyError):
                reason = f"its data has no {exc.args[0]!r}" if exc.args else "its data lacks a key"
            else:
                text = str(exc).splitlines()
                reason = f"its data is not a {kind}" + (f": {text[0][:200]}" if text else "")
            table = _ROW[kind].__tablename__
            msg = (f"{self.location}: the {table} entry {_shown(name)} is corrupt ({reason}); "
                   f"load its library file again (motive db load) to replace it")
            if strict:
                raise LibraryError(msg) from None
            if (table, name) not in self.corrupt:
                self.corrupt.append((table, name))
                print(f"motive: warning: {msg}; skipped", file=sys.stderr)
            return None

    def _decoded(self, kind: str, rows: Iterable[tuple[str, Any]], *, strict: bool = False) -> list[Entry]:
        """:meth:`_decode` of ``(name, data)`` rows, the corrupt ones left out (or raised when ``strict``)."""
        return [e for e in (self._decode(kind, n, d, strict=strict) for n, d in rows) if e is not None]

    # -- schema ---------------------------------------------------------------
    @property
    def location(self) -> str:
        """The SQLite file, or the URL with any password hidden."""
        return str(self._sqlite_file) if self._sqlite_file else make_url(self.url).render_as_string(hide_password=True)

    def _check_schema(self, create: bool) -> None:
        with self.engine.connect() as conn:
            state = read_state(conn)
        if state.empty:
            if not create:
                raise NotInitialisedError(f"no motive library at {self.location}; {CREATE_HINT}")
            with self._writer.begin() as conn:  # one transaction under the write lock; a second creator waits and finds the tables
                state = read_state(conn)
                if state.empty:
                    create_schema(conn)
            with self.engine.connect() as conn:
                state = read_state(conn)
        self.schema_version = check_state(state, self.location)

    # -- writing --------------------------------------------------------------
    def add(self, entry: Entry, source: str = "") -> LoadReport:
        """Add one entry, replacing an entry of the same kind and name."""
        return self.add_all([entry], sources={(entry.kind, entry.name): source})

    def add_all(self, entries: Iterable[Entry], *, sources: Mapping[tuple[str, str], str] | None = None,
                on_progress: Callable[[int], None] | None = None) -> LoadReport:
        """Add or replace entries by ``(kind, name)``, all in one transaction.

        An entry equal to the stored one is left alone (loading twice changes
        nothing). Names referred to (exemplars, poses, ...) must be among the
        entries or already stored, else :class:`LibraryError` and nothing changes.

        Parameters
        ----------
        entries : iterable of entries
        sources : mapping, optional
            ``(kind, name) -> library file`` to remember (used by :meth:`export`).
        on_progress : callable, optional
            Called with the number of entries just written, as writing goes.
        """
        entries = list(entries)
        with self._write() as s, s.begin():
            missing = self._missing_references(s, entries)
            if missing:
                raise LibraryError("; ".join(f"{e.kind} {e.name!r} refers to {k} {n!r}, which is not defined" for e, k, n in missing))
            said = [f"{p.where}: {p.message}" for p in self._joint_problems(s, entries)]
            classes = [e for e in entries if isinstance(e, MovementClass)]
            if classes:
                said += [": ".join(x for x in (p.where, p.key, p.message) if x) for p in self._class_problems(s, [(c, "", 0) for c in classes], [e.body for e in entries if e.kind == "body"])]
            if said:
                raise LibraryError("; ".join(said) + "; nothing was changed")
            return self._add(s, entries, sources or {}, on_progress)

    def _joint_problems(self, s: Session, entries: Sequence[Entry]) -> list:
        """Joints of movements and poses that their body (given, stored or the default) does not have."""
        known: dict[str, set[str]] = {}
        for e in entries:
            for k, n in _references(e):
                known.setdefault(k, set()).add(n)
        given = {e.name for e in entries if e.kind == "body"}
        wanted = sorted(known.get("body", set()) - given)
        stored = {e.name: e.body for e in self._decoded("body", s.execute(select(BodyRow.name, BodyRow.data).where(BodyRow.name.in_(wanted))),
                                                          strict=True)} if wanted else {}
        return check_references(Document(entries=list(entries)), known, stored)

    def load(self, paths: Iterable[str | os.PathLike], *, on_progress: Callable[[int], None] | None = None,
             on_count: Callable[[int], None] | None = None) -> LoadReport:
        """Read library files (files or folders) and add their entries in one transaction.

        Raises
        ------
        NotationError
            Every problem in every file, references to names neither in the
            files nor in the library included; the database is not changed.
        """
        paths = list(paths)
        doc, problems = collect_paths(paths)
        rel: dict[str, str] = {}
        for p in paths:
            p = Path(p)
            for f in library_files([p]):
                rel[str(f)] = f.relative_to(p).as_posix() if p.is_dir() else f.name
        if on_count:
            on_count(len(doc.entries))
        for f, r in rel.items():
            for _col, msg in column_problems(LibraryFileRow.__table__, {"path": r}):
                problems.append(Problem(f, 0, "", "", f"its path below the folder loaded {msg}; load it from a folder nearer to it"))
        dumped: dict[tuple[str, str], str] = {}
        faulty: set[tuple[str, str]] = set()  # entries the tables cannot hold: said once, not checked further
        for e in doc.entries:  # what the tables cannot hold, the same on every backend, before any insert
            key = (e.kind, e.name)
            dumped[key] = data = _dumps(e)
            f, line = doc.sources.get(key, ("<library>", 0))
            loc = doc.locators.get(f)
            for k, msg in _entry_problems(e, data, ""):  # its source is its file's path, checked above
                at = (loc.line((e.kind, e.name, *_key_path(k))) if loc else 0) or line
                problems.append(Problem(f, at, f"{e.kind} {_shown(e.name)}", k, msg))
                faulty.add(key)
        with self._write() as s, s.begin():
            wanted: dict[str, set[str]] = {}
            for e in doc.entries:
                for k, n in _references(e):
                    wanted.setdefault(k, set()).add(n)
            known = {k: self._existing(s, k, sorted(ns)) for k, ns in wanted.items()}
            if "class" in wanted:  # every stored class (they are few), so that a misspelt one gets the closest name
                known["class"] |= set(s.execute(select(ClassRow.name)).scalars())
            given = {e.name for e in doc.entries if e.kind == "body"}  # a corrupt stored body the files replace need not be read
            stored = {e.name: e.body for e in self._decoded(  # the joints of stored bodies the files name
                "body", s.execute(select(BodyRow.name, BodyRow.data).where(BodyRow.name.in_(sorted(known.get("body", set()) - given)))), strict=True)}
            problems += check_references(doc, known, stored)
            classes = [e for e in doc.entries if isinstance(e, MovementClass) and ("class", e.name) not in faulty]
            if classes:
                where = []
                for c in classes:
                    f, line = doc.sources.get(("class", c.name), ("<library>", 0))
                    loc = doc.locators.get(f)
                    where.append((c, f, (loc.line(("class", c.name, "criteria")) if loc else 0) or line))
                problems += self._class_problems(s, where, [e.body for e in doc.entries if e.kind == "body"])
            if problems:
                raise NotationError(problems)
            sources = {key: rel.get(f, Path(f).name) for key, (f, _line) in doc.sources.items()}
            report = self._add(s, doc.entries, sources, on_progress, dumped, checked=True)
            self._keep_texts(s, {rel[f]: doc.locators[f].text for f in rel if f in doc.locators})
        report.files = len(rel)
        return report

    def _class_problems(self, s: Session, new: Sequence[tuple[MovementClass, str, int]],
                        bodies: Sequence[Any] = ()) -> list[Problem]:
        """Problems of classes about to be stored, checked as the classifier will build them, with the stored classes
        they join; the joints their criteria name must be those of a body (the default, one stored, or one of
        ``bodies``, the :class:`~motive.body.Body` values stored with them).

        One code path with classification: :func:`motive.recognition.classes.check_new_classes`.
        """
        from ..recognition.classes import check_new_classes, known_joints  # noqa: PLC0415 - the classifier only when classes load

        try:
            have = [e.body for e in self._decoded("body", s.execute(select(BodyRow.name, BodyRow.data)))]
            joints: set[str] | None = known_joints([*have, *bodies])
        except Exception:  # noqa: BLE001 - a stored body that cannot be read: reading it says so, a load need not
            joints = None

        names = {c.name for c, _f, _l in new}
        stored: dict[str, list[str]] = {}
        for name, data in s.execute(select(ClassRow.name, ClassRow.data)):
            if name in names:
                continue
            try:
                refines = json.loads(data).get("refines") or []
            except (ValueError, AttributeError):
                refines = []  # a corrupt row: reading it says so, a load need not
            stored[name] = [r for r in refines if isinstance(r, str)] if isinstance(refines, list) else []
        return check_new_classes(new, stored, joints)

    @staticmethod
    def _keep_texts(s: Session, texts: Mapping[str, str]) -> None:
        """Store (or replace) the text of each loaded file, by the source path its entries name; an unchanged one is left."""
        old: dict[str, str] = {}
        for chunk in _chunks(sorted(texts), _CHUNK):
            old.update({path: text for path, text in s.execute(select(LibraryFileRow.path, LibraryFileRow.text).where(LibraryFileRow.path.in_(chunk)))})
        paths = [p for p in sorted(texts) if old.get(p) != texts[p]]
        for chunk in _chunks([p for p in paths if p in old], _CHUNK):
            s.execute(delete(LibraryFileRow).where(LibraryFileRow.path.in_(chunk)))
        if paths:
            s.execute(insert(LibraryFileRow), [{"path": p, "text": texts[p]} for p in paths])

    def file_text(self, source: str) -> str | None:
        """The text of the library file ``source`` (``arm.toml``) as last loaded, or ``None``."""
        with self._read() as s:
            return s.execute(select(LibraryFileRow.text).where(LibraryFileRow.path == source)).scalar()

    def _existing(self, s: Session, kind: str, names: Sequence[str]) -> set[str]:
        row = _ROW[kind]
        out: set[str] = set()
        for chunk in _chunks(list(names), _CHUNK):
            out.update(s.execute(select(row.name).where(row.name.in_(chunk))).scalars())
        return out

    def _missing_references(self, s: Session, entries: Sequence[Entry]) -> list[tuple[Entry, str, str]]:
        batch = {(e.kind, e.name) for e in entries}
        wanted: dict[str, set[str]] = {}
        for e in entries:
            for k, n in _references(e):
                if (k, n) not in batch:
                    wanted.setdefault(k, set()).add(n)
        known = {k: self._existing(s, k, sorted(ns)) for k, ns in wanted.items()}
        return [(e, k, n) for e in entries for k, n in _references(e) if (k, n) not in batch and n not in known.get(k, set())]

    def _add(self, s: Session, entries: Sequence[Entry], sources: Mapping[tuple[str, str], str],
             on_progress: Callable[[int], None] | None, dumped: Mapping[tuple[str, str], str] | None = None,
             checked: bool = False) -> LoadReport:
        """Add or replace ``entries`` inside the transaction of ``s``; ``dumped``: their JSON, made before the write lock.

        Unless ``checked`` (:meth:`load` checked them, naming file and line), a value
        the tables cannot hold (:func:`_entry_problems`) is a :class:`LibraryError`.
        """
        report = LoadReport()
        seen: set[tuple[str, str]] = set()
        for e in entries:
            key = (e.kind, e.name)
            if key in seen:
                raise LibraryError(f"{e.kind} {e.name!r} is given twice")
            seen.add(key)
        for kind in KINDS:
            batch = [e for e in entries if e.kind == kind]
            if not batch:
                continue
            row = _ROW[kind]
            names = [e.name for e in batch]
            if len(batch) > 4 * _CHUNK:
                existing = {n: (i, d, src) for n, i, d, src in s.execute(select(row.name, row.id, row.data, row.source))}
            else:
                existing = {}
                for chunk in _chunks(names, _CHUNK):
                    existing.update({n: (i, d, src) for n, i, d, src in s.execute(select(row.name, row.id, row.data, row.source).where(row.name.in_(chunk)))})
            new: list[tuple[Entry, str, str]] = []
            old_ids: list[int] = []
            for e in batch:
                data = dumped[(kind, e.name)] if dumped and (kind, e.name) in dumped else _dumps(e)
                src = sources.get((kind, e.name), "")
                if src and unsafe_source(src):  # export writes DIR/source: it must stay below DIR
                    raise LibraryError(f"{kind} {_shown(e.name)}: source {_shown(src)} {unsafe_source(src)}; nothing was changed")
                if not checked:
                    bad = _entry_problems(e, data, src)
                    if bad:
                        raise LibraryError(f"{kind} {_shown(e.name)}: {bad[0][0]}: {bad[0][1]}; nothing was changed")
                if e.name in existing:
                    oid, odata, osrc = existing[e.name]
                    if odata == data and (osrc == src or not src):
                        report.unchanged.append((kind, e.name))
                        if on_progress:
                            on_progress(1)
                        continue
                    old_ids.append(oid)
                    report.replaced.append((kind, e.name))
                else:
                    report.added.append((kind, e.name))
                new.append((e, data, src))
            for chunk in _chunks(old_ids, _CHUNK):
                if kind == "movement":
                    s.execute(delete(StepRow).where(StepRow.movement_id.in_(chunk)))
                if kind == "class":
                    s.execute(delete(ExemplarRow).where(ExemplarRow.class_id.in_(chunk)))
                s.execute(delete(row).where(row.id.in_(chunk)))
            next_id = (s.execute(select(func.max(row.id))).scalar() or 0) + 1
            for chunk in _chunks(new, _INSERT_CHUNK):
                mains, steps, exemplars = [], [], []
                for e, data, src in chunk:
                    m, st, ex = _rows(e, next_id, data, src)
                    next_id += 1
                    mains.append(m)
                    steps += st
                    exemplars += ex
                conn = s.connection()  # Core executemany: the bulk path, inside the session's transaction
                conn.execute(insert(row.__table__), mains)
                if steps:
                    conn.execute(insert(StepRow.__table__), steps)
                if exemplars:
                    conn.execute(insert(ExemplarRow.__table__), exemplars)
                if on_progress:
                    on_progress(len(chunk))
        return report

    def record_clip(self, task: str, sha256: str, path: str, *, ok: bool, result: Any = None, error: str | None = None,
                    seconds: float = 0.0, entries: Sequence[Entry] = (), source: str = "") -> LoadReport:
        """Record one clip's batch result (and add its ``entries`` when ``ok``) in one transaction.

        The clip is keyed by ``(sha256, task)``: a later record replaces an
        earlier one (a retried failure). Entries are added or replaced by
        name, as :meth:`add_all` does, with ``source`` remembered for
        :meth:`export`; a reference to an unknown name raises
        :class:`LibraryError` and nothing is written.
        """
        entries = list(entries) if ok else []
        dumped = {(e.kind, e.name): _dumps(e) for e in entries}  # the slow part, before taking the write lock
        with self._write() as s, s.begin():
            report = LoadReport()
            if entries:
                missing = self._missing_references(s, entries)
                if missing:
                    raise LibraryError("; ".join(f"{e.kind} {e.name!r} refers to {k} {n!r}, which is not defined" for e, k, n in missing))
                report = self._add(s, entries, {(e.kind, e.name): source for e in entries}, None, dumped)
            s.execute(delete(ClipRow).where(ClipRow.sha256 == sha256, ClipRow.task == task))
            s.execute(insert(ClipRow), [{"sha256": sha256, "task": task, "path": _storable(str(path)), "ok": bool(ok),
                                         "result": None if result is None else json.dumps(result, separators=(",", ":")),
                                         "error": None if error is None else _storable(error), "seconds": float(seconds)}])
            return report

    def clips_done(self, task: str) -> set[str]:
        """Content hashes of the clips recorded as done (``ok``) for ``task``."""
        with self._read() as s:
            return set(s.execute(select(ClipRow.sha256).where(ClipRow.task == task, ClipRow.ok.is_(True))).scalars())

    def clips(self, task: str | None = None) -> list[dict[str, Any]]:
        """Every recorded clip (of ``task``): ``sha256, task, path, ok, result, error, seconds``, by path."""
        stmt = select(ClipRow).order_by(ClipRow.path, ClipRow.task)
        if task is not None:
            stmt = stmt.where(ClipRow.task == task)
        with self._read() as s:
            return [{"sha256": r.sha256, "task": r.task, "path": r.path, "ok": r.ok, "result": None if r.result is None else json.loads(r.result),
                     "error": r.error, "seconds": r.seconds} for r in s.execute(stmt).scalars()]

    def delete(self, name: str, kind: str = "movement", *, force: bool = False) -> bool:
        """Delete an entry; ``False`` if there was none.

        A movement that a class names (as definition or exemplar), a class
        another refines, suppresses or explains, or a pose or body a movement names is kept unless
        ``force=True``; :class:`LibraryError` says who refers to it.
        """
        row = _ROW[_kind(kind)]
        with self._write() as s, s.begin():
            rid = s.execute(select(row.id).where(row.name == name)).scalar()
            if rid is None:
                return False
            if not force:
                users = self._users(s, kind, name)
                if users:
                    raise LibraryError(f"{kind} {name!r} is used by {', '.join(users)}; delete those first or force")
            if kind == "movement":
                s.execute(delete(StepRow).where(StepRow.movement_id == rid))
            if kind == "class":
                s.execute(delete(ExemplarRow).where(ExemplarRow.class_id == rid))
            s.execute(delete(row).where(row.id == rid))
            return True

    def _users(self, s: Session, kind: str, name: str) -> list[str]:
        users = []
        for c in self._decoded("class", s.execute(select(ClassRow.name, ClassRow.data))):
            if (kind, name) in _references(c):  # a definition or exemplar; a class it refines, suppresses, explains
                users.append(f"class {c.name!r}")
        if kind in ("pose", "body"):
            col = MovementRow.pose if kind == "pose" else MovementRow.body
            users += [f"movement {n!r}" for n in s.execute(select(MovementRow.name).where(col == name).limit(5)).scalars()]
            if kind == "body":
                users += [f"pose {n!r}" for n in s.execute(select(PoseRow.name).where(PoseRow.body == name).limit(5)).scalars()]
        return users

    # -- reading --------------------------------------------------------------
    def get(self, name: str, kind: str | None = None) -> Entry:
        """The entry called ``name`` (of ``kind``; without it: movement, class, pose, body in that order).

        Raises ``LibraryError`` naming the close matches when there is none.
        """
        found = self.find(name, [kind] if kind else ["movement", "class", "pose", "body"])
        if not found:
            similar = self.search_names(name, limit=5)
            hint = f"; similar: {', '.join(similar)}" if similar else ""
            raise LibraryError(f"no {kind or 'entry'} named {name!r} in the library{hint}")
        return found[0]

    def find(self, name: str, kinds: Iterable[str] = KINDS) -> list[Entry]:
        """Every entry called ``name``, one per kind."""
        out = []
        with self._read() as s:
            for k in kinds:
                data = s.execute(select(_ROW[_kind(k)].data).where(_ROW[k].name == name)).scalar()
                if data is not None:
                    out.append(self._decode(k, name, data, strict=True))  # type: ignore[arg-type]
        return out

    def __getitem__(self, key: str | tuple[str, str]) -> Entry:
        """``library["salute"]`` (movement, class, pose, body in that order) or ``library["salute", "class"]``.

        Raises ``KeyError`` naming the close matches when there is no such entry.
        """
        name, kind = key if isinstance(key, tuple) else (key, None)
        try:
            return self.get(name, kind)
        except LibraryError as exc:
            raise KeyError(str(exc)) from None

    def __contains__(self, name: object) -> bool:
        """``"salute" in library``: an entry of any kind has this name."""
        return isinstance(name, str) and bool(self.find(name))

    def __iter__(self) -> Iterator[Entry]:
        """Every entry, by kind then name (as :meth:`entries`)."""
        return iter(self.entries())

    def movement(self, name: str) -> MovementEntry:
        return self.get(name, "movement")  # type: ignore[return-value]

    def movement_class(self, name: str) -> MovementClass:
        return self.get(name, "class")  # type: ignore[return-value]

    def pose(self, name: str) -> PoseEntry:
        return self.get(name, "pose")  # type: ignore[return-value]

    def body(self, name: str) -> BodyEntry:
        return self.get(name, "body")  # type: ignore[return-value]

    def entries(self, kind: str | None = None) -> list[Entry]:
        """Every stored entry (of ``kind``), by kind then name."""
        out: list[Entry] = []
        with self._read() as s:
            for k in [_kind(kind)] if kind else KINDS:
                row = _ROW[k]
                out += self._decoded(k, s.execute(select(row.name, row.data).order_by(row.name)))
        return out

    def list(self, kind: str | None = None) -> list[Summary]:
        """A :class:`Summary` of every entry (of ``kind``), by kind then name."""
        out: list[Summary] = []
        with self._read() as s:
            for k in [_kind(kind)] if kind else KINDS:
                if k == "movement":
                    out += self._movement_summaries(s, select(MovementRow).order_by(MovementRow.name))
                else:
                    row = _ROW[k]
                    out += [Summary(k, n, d, source=src) for n, d, src in s.execute(select(row.name, row.description, row.source).order_by(row.name))]
        return out

    def _movement_summaries(self, s: Session, stmt: Select) -> list[Summary]:
        return [Summary("movement", r.name, r.description, r.is_open, r.simple, tuple(j for j in r.joints_key.split(",") if j), r.step_count, r.source)
                for r in s.execute(stmt).scalars()]

    def counts(self) -> dict[str, int]:
        """Number of stored entries of each kind."""
        with self._read() as s:
            return {k: int(s.execute(select(func.count()).select_from(_ROW[k])).scalar() or 0) for k in KINDS}

    def search_names(self, text: str, limit: int = 20) -> list[str]:
        """Names of entries (any kind) containing ``text``."""
        out: list[str] = []
        with self._read() as s:
            for k in KINDS:
                row = _ROW[k]
                out += s.execute(select(row.name).where(row.name.like(_like(text), escape="\\")).order_by(row.name).limit(limit)).scalars()
        return sorted(set(out))[:limit]

    def query(self, text: str | None = None, *, joint: str | Sequence[str] | None = None, is_open: bool | None = None,
              simple: bool | None = None, limit: int | None = None) -> list[Summary]:
        """Movements matching every condition given, by name.

        Parameters
        ----------
        text : str, optional
            Found in the name or the description (case-insensitive on SQLite).
        joint : str or list of str, optional
            Moves this joint (every one of these joints).
        is_open : bool, optional
            Open (``True``) or closed (``False``) movements only.
        simple : bool, optional
            Simple (``True``) or super (``False``) movements only.
        limit : int, optional
        """
        stmt = select(MovementRow)
        if text:
            pat = _like(text)
            stmt = stmt.where(or_(MovementRow.name.like(pat, escape="\\"), MovementRow.description.like(pat, escape="\\")))
        for j in [joint] if isinstance(joint, str) else list(joint or []):
            stmt = stmt.where(exists().where(StepRow.movement_id == MovementRow.id, StepRow.joint == j))
        if is_open is not None:
            stmt = stmt.where(MovementRow.is_open == is_open)
        if simple is not None:
            stmt = stmt.where(MovementRow.simple == simple)
        stmt = stmt.order_by(MovementRow.name)
        if limit:
            stmt = stmt.limit(limit)
        with self._read() as s:
            return self._movement_summaries(s, stmt)

    def classes_with_exemplars(self, name: str | None = None) -> list[tuple[MovementClass, list[MovementEntry]]]:
        """Classes (or the class ``name``) with their exemplar movements, by class name."""
        stmt = select(ClassRow.name, ClassRow.data).order_by(ClassRow.name)
        if name is not None:
            stmt = stmt.where(ClassRow.name == name)
        with self._read() as s:
            classes: list[MovementClass] = self._decoded("class", s.execute(stmt), strict=name is not None)  # type: ignore[assignment]
            wanted = sorted({n for c in classes for n in c.exemplars})
            movs: dict[str, MovementEntry] = {}
            for chunk in _chunks(wanted, _CHUNK):
                for m in self._decoded("movement", s.execute(select(MovementRow.name, MovementRow.data).where(MovementRow.name.in_(chunk)))):
                    movs[m.name] = m  # type: ignore[assignment]
        return [(c, [movs[n] for n in c.exemplars if n in movs]) for c in classes]

    def classes_of(self, movement: str) -> list[str]:
        """Names of the classes that list ``movement`` as an exemplar."""
        stmt = (select(ClassRow.name).join(ExemplarRow, ExemplarRow.class_id == ClassRow.id)
                .where(ExemplarRow.movement == movement).order_by(ClassRow.name).distinct())
        with self._read() as s:
            return list(s.execute(stmt).scalars())

    # -- admits ---------------------------------------------------------------
    def admits_statement(self, movement: SimpleMovement | SuperMovement) -> Select:
        """The SQL pre-filter of :meth:`admitting`: ids of stored movements whose bounds could admit ``movement``.

        Same kind (simple/super), same joints and step count, and for every
        step of ``movement`` a stored step on the same joint and index whose
        angle range holds the angle (or its negative: ``-a`` about ``-n`` is
        the same rotation) and whose duration and delay ranges hold the
        step's. Axis and interpolation are left to the exact check. Bounds are widened by a tolerance
        larger than the core's, so nothing admitted is filtered out. Values
        go in as bound parameters.
        """
        if movement.is_open:
            raise LibraryError(f"admits: give a closed movement; open attributes: {', '.join(movement.open_attributes())}")
        if isinstance(movement, SimpleMovement):
            steps = [("", 0, 0.0, movement)]
            joints_key, simple = "", True
        else:
            steps = [(j, i, s.delay, s.movement) for j, i, s in movement.steps()]
            joints_key, simple = ",".join(sorted(movement.joints)), False
        S = StepRow
        conds = []
        for joint, idx, delay, m in steps:
            a = 0.0 if m.path is not None else float(m.angle)
            d, e = float(m.duration), float(delay)
            ta, td, te = (10 * _TOL * max(1.0, abs(x)) for x in (a, d, e))
            angle_ok = (and_(S.angle_lo <= -UNBOUNDED, S.angle_hi >= UNBOUNDED) if m.path is not None else
                        or_(and_(S.angle_lo <= a + ta, S.angle_hi >= a - ta), and_(S.angle_lo <= -a + ta, S.angle_hi >= -a - ta)))
            conds.append(and_(S.joint == joint, S.idx == idx, S.duration_lo <= d + td, S.duration_hi >= d - td,
                              S.delay_lo <= e + te, S.delay_hi >= e - te, angle_ok))
        shape = select(MovementRow.id).where(MovementRow.simple == simple, MovementRow.joints_key == joints_key,
                                             MovementRow.step_count == len(steps))
        return (select(S.movement_id)
                .where(S.movement_id.in_(shape.scalar_subquery()), or_(*conds))
                .group_by(S.movement_id)
                .having(func.count() == len(steps)))

    def explain_admits(self, movement: SimpleMovement | SuperMovement) -> tuple[list[str], bool]:
        """The database's plan of the admits pre-filter for ``movement``, and whether it reads an index.

        SQLite: ``EXPLAIN QUERY PLAN``; PostgreSQL: ``EXPLAIN``. The values go
        in as bound parameters, as :meth:`admitting` sends them.
        """
        stmt = self.admits_statement(movement)
        compiled = stmt.compile(dialect=self.engine.dialect)
        params = compiled.params
        if self.engine.dialect.name == "sqlite":
            with self.engine.connect() as conn:
                rows = conn.exec_driver_sql("EXPLAIN QUERY PLAN " + str(compiled), tuple(compiled.positiontup and [params[k] for k in compiled.positiontup] or ())).all()
            lines = [str(r[-1]) for r in rows]
            return lines, any("USING INDEX" in x or "USING COVERING INDEX" in x for x in lines)
        with self.engine.connect() as conn:
            rows = conn.exec_driver_sql("EXPLAIN " + str(compiled), params).all()
        lines = [str(r[0]) for r in rows]
        return lines, any(" using ix_" in x.lower() or "index only scan" in x.lower() or "bitmap index scan on ix_" in x.lower() for x in lines)

    def admitting(self, movement: SimpleMovement | SuperMovement) -> list[MovementEntry]:
        """Stored movements that admit the closed ``movement``, by name.

        An SQL pre-filter on the indexed bounds (:meth:`admits_statement`),
        then the exact check of the core (``stored.admits(movement)``). A
        simple movement is matched against stored simple movements, a super
        movement against stored super movements.
        """
        stmt = self.admits_statement(movement)
        with self._read() as s:
            ids = list(s.execute(stmt).scalars())
            out = []
            for chunk in _chunks(ids, _CHUNK):
                for e in self._decoded("movement", s.execute(select(MovementRow.name, MovementRow.data).where(MovementRow.id.in_(chunk)))):
                    if e.movement.admits(movement):  # type: ignore[attr-defined]
                        out.append(e)
        return sorted(out, key=lambda e: e.name)

    def classes_admitting(self, movement: SimpleMovement | SuperMovement) -> list[MovementClass]:
        """Classes one of whose definitions admits the closed ``movement``."""
        names = {e.name for e in self.admitting(movement)}
        return [c for c in self.entries("class") if names & set(c.definitions)]  # type: ignore[attr-defined]

    # -- export ---------------------------------------------------------------
    def export(self, folder: str | os.PathLike) -> list[Path]:
        """Write every entry back to library files in ``folder``, one per source file.

        Entries keep the file they were loaded from (``arm.toml``); entries
        added through the API go to ``bodies.toml``, ``poses.toml``,
        ``movements.toml`` or ``classes.toml``. Files are written in a
        deterministic order and format, and loading them back gives equal
        entries. A file already in ``folder`` is updated in place; a file
        that is not there yet starts from its text as last loaded (stored in
        the database), so comments and entry order survive ``db load`` then
        ``export`` into an empty folder. Nothing is written outside
        ``folder``: a stored source that would land elsewhere (``..``, an
        absolute path, a symbolic link out) is a :class:`LibraryError` before
        any file is written.
        """
        fallback = {"body": "bodies.toml", "pose": "poses.toml", "movement": "movements.toml", "class": "classes.toml"}
        files: dict[str, list[Entry]] = {}
        with self._read() as s:
            for k in KINDS:
                row = _ROW[k]
                for n, d, src in s.execute(select(row.name, row.data, row.source).order_by(row.name)):
                    # every entry goes to a file: a corrupt one stops the export, naming it, before anything is written
                    files.setdefault(src or fallback[k], []).append(self._decode(k, n, d, strict=True))  # type: ignore[arg-type]
            texts = {}
            for chunk in _chunks(sorted(files), _CHUNK):
                texts.update({path: text for path, text in s.execute(select(LibraryFileRow.path, LibraryFileRow.text).where(LibraryFileRow.path.in_(chunk)))})
        bad = []  # whatever the database holds, nothing is written outside folder
        for rel, ents in files.items():
            try:
                target_below(folder, rel)
            except ValueError as exc:
                bad.append(f"{ents[0].kind} {ents[0].name!r}" + (f" and {len(ents) - 1} more" if len(ents) > 1 else "") + f": {exc}")
        if bad:
            raise LibraryError("export refused, nothing was written: " + "; ".join(bad))
        return write_library(folder, files, texts)


def _kind(kind: str | None) -> str:
    if kind not in _ROW:
        raise LibraryError(f"unknown kind {kind!r}; expected one of {', '.join(KINDS)}")
    return kind  # type: ignore[return-value]
