"""Where the commands take movements, poses and classes from: one choice, made here.

``classify``, ``find``, the viewing commands (``sample``, ``render``,
``view``, ``plot``, ``export-bvh``, through
:func:`motive.commands._resolve.resolve_movement`) and ``--matches`` /
``--spans`` read

* movements, poses and bodies from the library database (``--db URL`` or
  ``$MOTIVE_DB``, or the default database when it exists), else from the
  shipped library files, with a note (:class:`Source`); the reference
  examples (:data:`EXAMPLES`) by name in any library;
* ``--initial`` (``classify`` and the viewing commands; ``find`` has none)
  as a pose name, ``rest`` or a ``.toml`` file defining one pose
  (:meth:`Source.initial_pose`);
* classes from ``--classes PATH...`` when given, else from that database when
  it holds class definitions, else from the shipped files
  (:func:`class_source`), and build their :class:`~motive.recognition.Recogniser`
  from them (:func:`recogniser`).

A database that is named (``--db``) and cannot be opened, or the default one
that exists but cannot be read, is a one-line :class:`CommandError`; only a
default database that does not exist yet falls back to the shipped files.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any, Callable

from .._text import count_of
from ..cli import CommandError, did_you_mean

__all__ = ["Source", "open_store", "shipped_document", "class_source", "recogniser", "entry_parts", "read_toml",
           "looks_like_file", "not_a_movement", "INPUT_FILES", "EXAMPLES", "MOVEMENT_REMEDY", "INITIAL_HELP"]

#: Reference movements known by name in every library (a library that lacks one has it from the shipped files).
EXAMPLES: tuple[str, ...] = ("salute", "flagging_wave", "listing_3_2")

#: What a movement argument may be as a file, for the messages of :func:`not_a_movement`.
INPUT_FILES = "a library (.toml) or capture file (.bvh, .csv, .txt, .npy, .npz)"

#: The help of ``--initial POSE``, the same in every command that takes it.
INITIAL_HELP = ("start from this pose instead of the movement's own: a library pose, rest, or a .toml file "
                "defining exactly one pose")

#: The remedy every command gives for a movement name that names nothing.
MOVEMENT_REMEDY = "motive list lists the library's movements; or give a .toml, a .bvh or a 3D keypoint file"


def looks_like_file(text: str) -> bool:
    """Whether a command-line name is meant as a file: it exists, or has a suffix (``notes.md``) or a slash."""
    path = Path(text)
    return "/" in text or "\\" in text or bool(path.suffix) or path.exists()


def not_a_movement(text: str, names: Any, remedy: str = "") -> CommandError:
    """The one-line error for a movement argument ``text`` that names no movement.

    A path-like ``text`` (:func:`looks_like_file`) is said to be a file that is
    not a library or capture file (or a folder, or no such file) instead of a
    missing movement; any other is ``no movement named ...`` with the closest
    of ``names`` suggested (:func:`motive.cli.did_you_mean`) and ``remedy``.
    """
    path = Path(text)
    if looks_like_file(text):
        if path.is_dir():
            return CommandError(f"{text}: a folder, not {INPUT_FILES}")
        if path.exists():
            return CommandError(f"{text}: not {INPUT_FILES}")
        return CommandError(f"{text}: no such file")
    return CommandError(f"no movement named {text!r}{did_you_mean(text, list(names))}" + (f" ({remedy})" if remedy else ""))


def open_store(db: str | None) -> Any | None:
    """The library database ``db`` names, or the default one; ``None`` when ``db`` is not given and there is none yet.

    Raises
    ------
    CommandError
        One line, when the database ``db`` names cannot be opened (also when it
        does not exist), or when the default one exists but cannot be read (a
        newer schema, a missing driver, a database error).
    """
    if db is None:
        from .._dburl import default_missing  # noqa: PLC0415

        if default_missing():  # no library yet: the shipped files, without importing the store
            return None
    from sqlalchemy.exc import SQLAlchemyError  # noqa: PLC0415

    from ..store import Library, LibraryError, NotInitialisedError, SchemaError  # noqa: PLC0415
    from ..store.engine import MissingDriverError  # noqa: PLC0415

    try:
        return Library(db, readonly=True)  # the commands that read a library through a Source change nothing
    except NotInitialisedError as exc:
        if db is None:  # no library yet: the shipped files
            return None
        raise CommandError(str(exc).splitlines()[0]) from None
    except (LibraryError, SchemaError, MissingDriverError) as exc:
        raise CommandError(f"cannot open the library{' ' + db if db else ''}: {str(exc).splitlines()[0]}") from None
    except SQLAlchemyError as exc:
        orig = getattr(exc, "orig", None) or exc.__class__.__name__
        raise CommandError(f"cannot open the library{' ' + db if db else ''}: database error: "
                           f"{str(orig).splitlines()[0]}") from None


def read_toml(path: Path) -> Any:
    """The entries of one library file named on the command line (references not checked), or one
    :class:`CommandError` line naming the file, line and key at fault."""
    from ..notation import NotationError, read_paths  # noqa: PLC0415

    if not path.is_file():
        raise CommandError(f"{path}: no such file")
    try:
        return read_paths([path], check_refs=False)
    except NotationError as exc:
        raise CommandError(str(exc)) from None


def entry_parts(entry: Any, find: Callable[[str, str], Any], doc: Any = None) -> tuple[Any, Any]:
    """``(body, initial pose)`` a movement entry names: from ``doc`` (the file it is in) first, then ``find(kind, name)``.

    An entry without a body is on the default body; without a pose it starts
    at rest (``None``). A name found nowhere is a :class:`CommandError`.
    """
    from ..body import default_body  # noqa: PLC0415

    def get(kind: str, name: str) -> Any:
        if doc is not None:
            try:
                return doc.get(kind, name)
            except KeyError:
                pass
        found = find(kind, name)
        if found is None:
            raise CommandError(f"movement {entry.name!r} names {kind} {name!r}, which is not defined")
        return found

    body = get("body", entry.body).body if entry.body else default_body()
    pose = get("pose", entry.pose).pose if entry.pose else None
    return body, pose


def shipped_document() -> Any:
    """The shipped library files (:data:`motive.resources.LIBRARY_DIR`) as one :class:`~motive.notation.Document`."""
    from ..notation import read_paths  # noqa: PLC0415
    from ..resources import LIBRARY_DIR  # noqa: PLC0415

    return read_paths([LIBRARY_DIR])


class Source:
    """Movements, poses and bodies by name, from the one library the command reads.

    The rule every command follows (:data:`motive.cli.LIBRARY_RULE`): the
    database ``db`` names (``--db`` or ``$MOTIVE_DB``; it must exist), else
    the default database when it exists, else the shipped library files,
    with one note on stderr (:data:`motive.commands._dbopts.SHIPPED_NOTE`).
    The reference examples (:data:`EXAMPLES`) are known by name in any
    library: one that lacks them has them from the shipped files.

    The library is opened on first use (:attr:`lib`, :attr:`doc`), so a
    command given only files reads none. ``lib`` is the open
    :class:`~motive.store.Library` (``None`` without a database), ``doc`` the
    shipped files' :class:`~motive.notation.Document` when there is no
    database. Close with :meth:`close` (or use as a context manager).
    """

    def __init__(self, db: str | None):
        self.db = db
        self._opened = False
        self._lib: Any = None
        self._doc: Any = None
        self._shipped: Any = None  # the shipped files, for the examples a database lacks
        self._defines: bool | None = None  # whether the database defines classes (asked once)

    def _open(self) -> None:
        if self._opened:
            return
        self._opened = True
        self._lib = open_store(self.db)
        if self._lib is None:
            from ._dbopts import shipped_note  # noqa: PLC0415

            self._doc = self._shipped = shipped_document()
            shipped_note()

    @property
    def lib(self) -> Any:
        """The library database read (``None``: the shipped files are read instead, :attr:`doc`)."""
        self._open()
        return self._lib

    @property
    def doc(self) -> Any:
        """The shipped library files when there is no database, else ``None``."""
        self._open()
        return self._doc

    @property
    def shipped(self) -> Any:
        """The shipped library files' :class:`~motive.notation.Document`, read once (:attr:`doc` without a database)."""
        if self._shipped is None:
            self._shipped = shipped_document()
        return self._shipped

    def close(self) -> None:
        if self._lib is not None:
            self._lib.close()

    def __enter__(self) -> "Source":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def find(self, kind: str, name: str) -> tuple[Any, str] | None:
        """``(entry, origin)`` of the entry of ``kind`` called ``name``, or ``None``.

        ``origin`` is ``"library"`` (the library read) or ``"example"`` (a
        reference example the library lacks, from the shipped files).
        """
        if self.lib is not None:
            found = self.lib.find(name, [kind])
            if found:
                return found[0], "library"
            if kind != "movement" or name not in EXAMPLES:
                return None
            return self.shipped.get("movement", name), "example"
        try:
            return self.doc.get(kind, name), "library"
        except KeyError:
            return None

    def _entry(self, kind: str, name: str) -> Any | None:
        found = self.find(kind, name)
        return found[0] if found is not None else None

    def entries(self, kind: str) -> list[Any]:
        """Every entry of ``kind`` (``"movement"``, ``"class"``, ``"pose"``, ``"body"``) of the library read."""
        if self.lib is not None:
            return self.lib.entries(kind)
        return [e for e in self.doc.entries if e.kind == kind]

    def names(self, kind: str) -> list[str]:
        """The names of every entry of ``kind`` (for a did-you-mean); movements include :data:`EXAMPLES`."""
        names = [e.name for e in self.entries(kind)]
        return list(dict.fromkeys(names + list(EXAMPLES))) if kind == "movement" else names

    def movement(self, name: str) -> tuple[Any, Any, Any] | None:
        """``(movement, initial pose, body)`` of the movement called ``name``, or ``None``."""
        e = self._entry("movement", name)
        if e is None:
            return None
        body, pose = self.parts(e)
        return e.movement, pose, body

    def parts(self, entry: Any, doc: Any = None) -> tuple[Any, Any]:
        """``(body, initial pose)`` a movement entry names: from ``doc`` (the file it is in) first, then here."""
        return entry_parts(entry, self._entry, doc)

    def initial_pose(self, spec: str) -> Any:
        """The pose ``--initial SPEC`` means, the same for every command that takes it.

        ``spec`` is ``"rest"`` (``None``: every joint at identity), a pose of
        the library read, or a ``.toml`` file defining exactly one pose (a
        ``.toml`` suffix, a slash, or an existing file mean a file). Anything
        else is a one-line :class:`CommandError` naming ``spec``: a pose name
        with the closest names suggested, a file that does not exist, is not
        a library file, does not parse, or defines no pose or several.
        """
        path = Path(spec)
        if path.suffix.lower() == ".toml" or "/" in spec or "\\" in spec or path.exists():
            if path.is_dir():
                raise CommandError(f"--initial {spec}: a folder, not a .toml file defining one pose")
            if not path.is_file():
                raise CommandError(f"--initial {spec}: no such file")
            if path.suffix.lower() != ".toml":
                raise CommandError(f"--initial {spec}: not a library file (.toml) defining one pose")
            poses = read_toml(path).poses
            if len(poses) != 1:
                names = f" ({', '.join(p.name for p in poses)})" if poses else ""
                raise CommandError(f"--initial {spec}: defines {count_of(len(poses), 'pose')}{names}; --initial needs "
                                   "a .toml file defining exactly one")
            return poses[0].pose
        e = self._entry("pose", spec)
        if e is not None:
            return e.pose
        if spec == "rest":
            return None
        raise CommandError(f"--initial {spec}: no pose of that name{did_you_mean(spec, self.names('pose') + ['rest'])} "
                           "(motive list --kind pose lists them; 'rest' is the rest pose; or give a .toml file "
                           "defining one pose)")

    def defines_classes(self) -> bool:
        """Whether the library database read defines classes (criteria or a grammar symbol); without one, the
        classes (and their exemplars) come from the shipped files (:func:`class_source`)."""
        if self._defines is None:
            self._defines = self.lib is not None and any(c.criteria or c.symbol for c in self.lib.entries("class"))
        return self._defines

    def class_entries(self, kind: str) -> list[Any]:
        """Every entry of ``kind`` where the classes and their exemplars come from (:func:`class_source`): the
        library read when it defines classes or is the shipped files, else the shipped files."""
        if self.lib is None or self.defines_classes():
            return self.entries(kind)
        return [e for e in self.shipped.entries if e.kind == kind]

    def body(self, name: str) -> Any:
        """The body called ``name``."""
        e = self._entry("body", name)
        if e is None:
            raise CommandError(f"no body named {name!r}{did_you_mean(name, self.names('body'))}")
        return e.body


def class_source(paths: list[str] | None, src: Source) -> Any:
    """What to read classes from: ``paths`` (``--classes``), else ``src``'s database when it defines classes,
    else the shipped files (the classes of the document ``src`` has already read, when it has: the library
    is read once per command)."""
    if paths:
        return [Path(p) for p in paths]
    if src.defines_classes():
        return src.lib
    from ..recognition.classes import classes_from_document  # noqa: PLC0415
    from ..resources import LIBRARY_DIR  # noqa: PLC0415

    return classes_from_document(src.shipped, str(LIBRARY_DIR))


def recogniser(args: argparse.Namespace, src: Source) -> Any:
    """The :class:`~motive.recognition.Recogniser` of the classes :func:`class_source` picks for ``args``.

    ``args.classes`` (paths) and ``args.max_samples`` are used when present.
    A class source that does not load (a bad file) is a one-line :class:`CommandError`.
    """
    from ..kinematics import MAX_SAMPLES  # noqa: PLC0415
    from ..notation import NotationError  # noqa: PLC0415
    from ..recognition import Recogniser  # noqa: PLC0415

    try:
        classes = class_source(getattr(args, "classes", None), src)
        return Recogniser(classes, max_samples=getattr(args, "max_samples", MAX_SAMPLES))
    except (NotationError, ValueError, OSError) as exc:
        raise CommandError(f"cannot read the classes: {str(exc).splitlines()[0]}") from None
