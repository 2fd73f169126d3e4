"""Writing files so that a crash never leaves one half-written."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

__all__ = ["write_text_atomic"]


def write_text_atomic(path: str | os.PathLike, text: str) -> Path:
    """Write ``text`` (UTF-8, ``\\n`` line ends) to ``path`` through a temporary file in the same folder.

    The data is flushed to disk and then renamed over ``path`` with
    ``os.replace``, so readers see the old file or the whole new one; on any
    error the temporary file is removed and the old file is left as it was.
    The new file gets the mode of the file it replaces, or else the mode
    the umask gives a new file (``0o666 & ~umask``), as ``open(path, "w")``
    would; never the temporary file's ``0o600``.
    """
    p = Path(path)
    fd, tmp = tempfile.mkstemp(prefix=f".{p.name}.", suffix=".tmp", dir=p.parent if str(p.parent) else ".")
    try:
        if hasattr(os, "fchmod"):  # POSIX; elsewhere chmod by name (Windows keeps only read-only)
            os.fchmod(fd, _new_file_mode(p))
        else:  # pragma: no cover
            os.chmod(tmp, _new_file_mode(p))
        with os.fdopen(fd, "w", encoding="utf-8", newline="\n") as fh:
            fh.write(text)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, p)
    except BaseException:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        raise
    return p


def _new_file_mode(p: Path) -> int:
    """Permission bits for a file written at ``p``: those of the file there, or the umask's."""
    try:
        return p.stat().st_mode & 0o7777
    except OSError:
        mask = os.umask(0o022)  # read the umask: it can only be read by setting it
        os.umask(mask)
        return 0o666 & ~mask
