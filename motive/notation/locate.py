"""Line numbers for TOML key paths.

``tomllib`` gives values but no positions. :class:`Locator` scans the text
once, following table headers (``[a.b]``, ``[[a.b]]``), keys (bare, quoted,
dotted) and the elements of arrays and inline tables, and records the line
where each key path first appears, e.g.
``("movement", "salute", "right_elbow", 0, "duration") -> 42``. It relies on
the text being valid TOML (``tomllib`` has already parsed it), so it only
needs to skip strings and comments correctly.
"""

from __future__ import annotations

from typing import Sequence, Union

__all__ = ["Locator"]

Key = Union[str, int]


class Locator:
    """Index of key paths to 1-based line numbers in one TOML text."""

    def __init__(self, text: str):
        self.text = text
        self.lines: dict[tuple[Key, ...], int] = {}
        self._i = 0
        self._line = 1
        self._arrays: dict[tuple[Key, ...], int] = {}
        try:
            self._scan()
        except (IndexError, ValueError, RecursionError):  # never let the locator hide the real problem
            pass

    # -- lookup -----------------------------------------------------------------
    def line(self, path: Sequence[Key]) -> int:
        """Line of the longest recorded prefix of ``path`` (0 if none)."""
        p = tuple(path)
        while p:
            if p in self.lines:
                return self.lines[p]
            p = p[:-1]
        return 0

    # -- scanning ---------------------------------------------------------------
    def _peek(self, k: int = 0) -> str:
        j = self._i + k
        return self.text[j] if j < len(self.text) else ""

    def _advance(self, n: int = 1) -> None:
        for _ in range(n):
            if self._i < len(self.text) and self.text[self._i] == "\n":
                self._line += 1
            self._i += 1

    def _record(self, path: tuple[Key, ...]) -> None:
        self.lines.setdefault(path, self._line)

    def _skip_ws(self, newlines: bool) -> None:
        while self._i < len(self.text):
            c = self._peek()
            if c in " \t\r" or (newlines and c == "\n"):
                self._advance()
            elif c == "#":
                while self._i < len(self.text) and self._peek() != "\n":
                    self._advance()
            else:
                return

    def _string(self) -> str:
        """Consume a string at the cursor and return its (roughly unescaped) content."""
        q = self._peek()
        triple = self.text.startswith(q * 3, self._i)
        if triple:
            self._advance(3)
            end = q * 3
        else:
            self._advance()
            end = q
        out = []
        while self._i < len(self.text):
            if q == '"' and self._peek() == "\\":
                out.append(self._peek(1))
                self._advance(2)
                continue
            if self.text.startswith(end, self._i):
                self._advance(len(end))
                if triple:  # up to two extra quotes may close a multi-line string
                    while self._peek() == q:
                        self._advance()
                return "".join(out)
            out.append(self._peek())
            self._advance()
        return "".join(out)

    def _key(self) -> list[str]:
        """Consume a (dotted) key and return its parts."""
        parts: list[str] = []
        while True:
            self._skip_ws(False)
            c = self._peek()
            if c in "\"'":
                parts.append(self._string())
            else:
                start = self._i
                while self._peek() and (self._peek().isalnum() or self._peek() in "_-"):
                    self._advance()
                if self._i == start:
                    raise ValueError("expected a key")
                parts.append(self.text[start:self._i])
            self._skip_ws(False)
            if self._peek() == ".":
                self._advance()
                continue
            return parts

    def _scan(self) -> None:
        current: tuple[Key, ...] = ()
        while self._i < len(self.text):
            self._skip_ws(True)
            c = self._peek()
            if not c:
                return
            if c == "[":
                array = self._peek(1) == "["
                self._advance(2 if array else 1)
                head = tuple(self._key())
                self._skip_ws(False)
                self._advance(2 if array else 1)
                if array:
                    n = self._arrays.get(head, 0)
                    self._arrays[head] = n + 1
                    self._record(head)
                    current = head + (n,)
                else:
                    current = head
                self._record(current)
                continue
            path = current + tuple(self._key())
            self._record(path)
            self._skip_ws(False)
            self._advance()  # '='
            self._value(path)

    def _value(self, path: tuple[Key, ...]) -> None:
        self._skip_ws(False)
        c = self._peek()
        if c in "\"'":
            self._string()
        elif c == "[":
            self._advance()
            idx = 0
            while True:
                self._skip_ws(True)
                if self._peek() == "]":
                    self._advance()
                    return
                if self._peek() == ",":
                    self._advance()
                    continue
                self._record(path + (idx,))
                self._value(path + (idx,))
                idx += 1
        elif c == "{":
            self._advance()
            while True:
                self._skip_ws(False)
                if self._peek() == "}":
                    self._advance()
                    return
                if self._peek() == ",":
                    self._advance()
                    continue
                sub = path + tuple(self._key())
                self._record(sub)
                self._skip_ws(False)
                self._advance()  # '='
                self._value(sub)
        else:
            while self._peek() and self._peek() not in ",]}\n#":
                self._advance()
