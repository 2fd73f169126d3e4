"""Where an entry came from: the library file it was loaded from, as a safe relative path.

An entry's *source* is the path of its library file relative to the folder
it was loaded from (``arm.toml``, ``gestures/wave.toml``). Exporting writes
each entry back to ``DIR / source``, so a source is data that names a file to
write: a database made elsewhere could hold ``../../x.toml`` or ``/etc/x``.
:func:`unsafe_source` says what is wrong with a source (``None`` when it is
a plain relative path that stays below the folder), :func:`target_below`
joins a source to a folder and refuses any result outside it, symlinks
followed.
"""

from __future__ import annotations

import os
from pathlib import Path, PurePosixPath, PureWindowsPath

__all__ = ["MAX_SOURCE_LENGTH", "unsafe_source", "check_source", "target_below"]

#: Longest source accepted, in characters: 500, what the store's ``source``
#: columns hold (``motive/store/models.py`` sizes them with this constant), so
#: a source accepted here is never refused by the store.
MAX_SOURCE_LENGTH = 500


def unsafe_source(source: object) -> str | None:
    """Why ``source`` cannot name a file below an export folder, or ``None`` when it can.

    A safe source is a non-empty relative POSIX path (``/`` between parts)
    whose parts are not empty, ``.`` or ``..``, with no backslash, drive,
    control character or NUL, at most :data:`MAX_SOURCE_LENGTH` characters.
    """
    if not isinstance(source, str):
        return f"must be a string, got {type(source).__name__}"
    if not source:
        return "is empty"
    if len(source) > MAX_SOURCE_LENGTH:
        return f"is longer than {MAX_SOURCE_LENGTH} characters"
    if any(ord(c) < 0x20 or ord(c) == 0x7F for c in source):
        return "contains a control character"
    if "\\" in source or PureWindowsPath(source).drive:
        return "must use / between folders and name no drive"
    if PurePosixPath(source).is_absolute():
        return "is an absolute path; a source is relative to the folder it was loaded from"
    parts = source.split("/")
    if any(p in ("", ".", "..") for p in parts):
        return "must not contain empty, '.' or '..' parts"
    return None


def check_source(source: object) -> str:
    """``source`` itself when it is safe (see :func:`unsafe_source`), else ``ValueError`` naming it."""
    why = unsafe_source(source)
    if why:
        raise ValueError(f"source {source!r} {why}")
    return source  # type: ignore[return-value]


def target_below(folder: str | os.PathLike, source: str) -> Path:
    """``folder / source``, refused (``ValueError``) unless it stays below ``folder``.

    The source must be safe (:func:`unsafe_source`), and the target with
    every existing symlink on its way resolved must lie inside ``folder``
    resolved: a link inside the folder pointing elsewhere does not let a
    write out. The target itself must not be a symlink.
    """
    check_source(source)
    base = Path(folder).resolve()
    target = Path(folder) / source
    if target.is_symlink():
        raise ValueError(f"source {source!r}: {target} is a symbolic link; export does not write through links")
    resolved = target.resolve()
    if resolved != base and base not in resolved.parents:
        raise ValueError(f"source {source!r}: {target} leads to {resolved}, outside {base}")
    return target
