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

import re
from bisect import bisect_left
from typing import Sequence, Union

__all__ = ["Locator"]

Key = Union[str, int]


#: Runs the scanner skips in one step: blanks and comments (with or without line breaks), a bare key,
#: the rest of a scalar value.
_BLANKS = re.compile(r"(?:[ \t\r]+|#[^\n]*)*")
_BLANKS_NL = re.compile(r"(?:[ \t\r\n]+|#[^\n]*)*")
_BARE_KEY = re.compile(r"[\w-]+")
_SCALAR = re.compile(r"[^,\]}\n#]*")
#: The body of a basic string up to its closing quote(s): escapes taken as the character they escape.
_BASIC = re.compile(r'(?:[^"\\]|\\.)*', re.DOTALL)
_BASIC_ML = re.compile(r'(?:[^"\\]|\\.|"(?!""))*', re.DOTALL)
_ESCAPE = re.compile(r"\\(.?)", re.DOTALL)


class Locator:
    """Index of key paths to 1-based line numbers in one TOML text."""

    def __init__(self, text: str):
        self.text = text
        self.lines: dict[tuple[Key, ...], int] = {}
        self._i = 0
        self._newlines = [m.start() for m in re.finditer("\n", text)]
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

    def _record(self, path: tuple[Key, ...]) -> None:
        if path not in self.lines:  # the line of the cursor: 1 + the line breaks before it
            self.lines[path] = bisect_left(self._newlines, self._i) + 1

    def _skip_ws(self, newlines: bool) -> None:
        self._i = (_BLANKS_NL if newlines else _BLANKS).match(self.text, self._i).end()

    def _string(self) -> str:
        """Consume a string at the cursor and return its (roughly unescaped) content."""
        text, i = self.text, self._i
        q = text[i]
        triple = text.startswith(q * 3, i)
        i += 3 if triple else 1
        if q == "'":  # a literal string: no escapes
            end = text.find(q * 3 if triple else q, i)
            body_end = len(text) if end < 0 else end
            out = text[i:body_end]
            i = len(text) if end < 0 else end + (3 if triple else 1)
        else:
            body_end = (_BASIC_ML if triple else _BASIC).match(text, i).end()
            out = _ESCAPE.sub(lambda m: m.group(1), text[i:body_end])
            i = body_end + (3 if triple else 1)
        if triple:  # up to two extra quotes may close a multi-line string
            while i < len(text) and text[i] == q:
                i += 1
        self._i = min(i, len(text))
        return out

    def _key(self) -> list[str]:
        """Consume a (dotted) key and return its parts."""
        parts: list[str] = []
        while True:
            self._skip_ws(False)
            c = self._peek()
            if c in "\"'" and c:
                parts.append(self._string())
            else:
                m = _BARE_KEY.match(self.text, self._i)
                if m is None:
                    raise ValueError("expected a key")
                parts.append(m.group())
                self._i = m.end()
            self._skip_ws(False)
            if self._peek() == ".":
                self._i += 1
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
                self._i += 2 if array else 1
                head = self._resolve(tuple(self._key()))
                self._skip_ws(False)
                self._i += 2 if array else 1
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
            self._i += 1  # '='
            self._value(path)

    def _resolve(self, head: tuple[Key, ...]) -> tuple[Key, ...]:
        """A header's key path with the element index after each array of tables it passes through:
        ``[a.b.c]`` after ``[[a.b]]`` is in the last ``a.b`` element, ``("a", "b", n, "c")``."""
        out: tuple[Key, ...] = ()
        for k, part in enumerate(head):
            out += (part,)
            if k < len(head) - 1 and out in self._arrays:
                out += (self._arrays[out] - 1,)
        return out

    def _value(self, path: tuple[Key, ...]) -> None:
        self._skip_ws(False)
        c = self._peek()
        if c and c in "\"'":
            self._string()
        elif c == "[":
            self._i += 1
            idx = 0
            while True:
                self._skip_ws(True)
                if self._i >= len(self.text):
                    raise IndexError("unclosed array")
                if self._peek() == "]":
                    self._i += 1
                    return
                if self._peek() == ",":
                    self._i += 1
                    continue
                self._record(path + (idx,))
                self._value(path + (idx,))
                idx += 1
        elif c == "{":
            self._i += 1
            while True:
                self._skip_ws(False)
                if self._i >= len(self.text):
                    raise IndexError("unclosed inline table")
                if self._peek() == "}":
                    self._i += 1
                    return
                if self._peek() == ",":
                    self._i += 1
                    continue
                sub = path + tuple(self._key())
                self._record(sub)
                self._skip_ws(False)
                self._i += 1  # '='
                self._value(sub)
        else:
            self._i = _SCALAR.match(self.text, self._i).end()
