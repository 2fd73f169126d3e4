"""Problems found while reading library files, each with file, line and key."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Iterable

from .._text import brief, escape

__all__ = ["Problem", "NotationError", "brief"]


@dataclass(frozen=True)
class Problem:
    """One thing wrong in a library file.

    Attributes
    ----------
    file : str
        The file as given (``library/arm.toml``), or ``"<text>"``.
    line : int
        1-based line number, 0 when unknown.
    where : str
        The entry, e.g. ``"movement 'salute'"`` (empty for the file as a whole).
    key : str
        The key path inside the entry, e.g. ``"right_elbow[0].duration"``.
    message : str
        What is wrong, e.g. ``"must be > 0, got -6"``.
    """

    file: str
    line: int
    where: str
    key: str
    message: str

    def __str__(self) -> str:
        """``file:line: where: key: message`` on one line, its control characters escaped (:func:`motive._text.escape`).

        A key, name or file name holding a line break shows it as ``\\n``, so
        it can neither split the problem nor fake a problem line of its own.
        """
        loc = f"{self.file}:{self.line}" if self.line else self.file
        parts = [loc] + [p for p in (self.where, self.key) if p] + [self.message]
        return escape(": ".join(parts))


class NotationError(ValueError):
    """Library text could not be read; :attr:`problems` lists every problem found.

    ``str(error)`` has one line per problem (each problem is one line:
    :meth:`Problem.__str__` escapes the control characters in it).
    """

    def __init__(self, problems: Iterable[Problem]):
        self.problems: list[Problem] = list(problems)
        super().__init__("\n".join(str(p) for p in self.problems) or "invalid library text")

