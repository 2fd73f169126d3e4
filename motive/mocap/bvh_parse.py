"""BVH reader: a small recursive-descent parser for HIERARCHY, numpy for MOTION.

The MOTION section is parsed as one token stream (so frame rows may wrap over
several lines) with one numpy conversion, never a Python loop per frame. The
hierarchy parser is iterative (an explicit stack, no recursion) and consumes a
token at every step, so it ends on any input.

What is accepted: keywords in any letter case (``End Site``, ``END SITE``,
``EndSite``); 0 to 6 distinct channels on any joint in any order; several
ROOTs; joint names running to the end of the line (``:`` and spaces kept), with
``{`` optionally on the name's line; LF, CRLF or lone CR line ends, tabs;
numbers such as ``.0083333``, ``-.2E1``, ``3e+00``; ``Frames: 0``; leaf joints
without an End Site. Tokens are separated by ASCII whitespace only, and
keywords are matched in ASCII letters only. Rejected with a :class:`BVHError`
naming file, line and column, strictly and leniently alike: anything else,
including ``nan``/``inf``, numbers beyond
:data:`~motive.mocap.bvh_types.VALUE_LIMIT` (``1e12``) in magnitude, control
characters (NUL, tabs, U+0085, U+2028...) in joint names, a name that starts or
ends with a Unicode space (U+00A0...), two joints of the same name (the error
names both lines), more than :data:`~motive.mocap.bvh_types.MAX_JOINTS`
(100,000) joints, an integer of more than :data:`MAX_INTEGER_DIGITS` (24) digits,
a frame time outside :data:`~motive.mocap.bvh_types.MIN_FRAME_TIME` (``1e-4`` s)
to :data:`~motive.mocap.bvh_types.MAX_FRAME_TIME` (``1e6`` s), and a frame count
the file's data does not back (with no channels, a frame is an empty row and
must be there). Nothing is allocated from a number in the file alone: arrays
are sized by the data that is there.
"""

from __future__ import annotations

import io
import math
import os
import re
import threading
import warnings
from collections.abc import Iterator
from typing import BinaryIO
from pathlib import Path

import numpy as np

from .bvh_types import (BVH, CHANNEL_NAMES, MAX_JOINTS, VALUE_LIMIT, BVHError, BVHJoint, PositionMode, _within_limit,
                         check_frame_time, check_name)

__all__ = ["read_bvh", "parse_bvh", "decode_bvh", "BVHWarning", "MAX_INTEGER_DIGITS"]

#: Most digits of an integer field (``Frames:``, ``CHANNELS``), checked on the text before it is converted
#: (Python's own conversion refuses 4,301 digits with a message naming no file, and takes time quadratic
#: in the digits): 24, as no file can back 10**24 frames (a yottabyte), so every count a file could hold is
#: read and then compared with what the file holds (a count is never used to size anything by itself).
MAX_INTEGER_DIGITS = 24


class BVHWarning(UserWarning):
    """A BVH file was read leniently (``strict=False``) and something was off."""


# ASCII digits only: float() and int() take "\u0661" (ARABIC-INDIC DIGIT ONE) as 1
_NUMBER = re.compile(r"[+-]?(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][+-]?[0-9]+)?\Z")
_INT = re.compile(r"[0-9]+\Z")
#: A token: a run of anything but ASCII whitespace. Unicode spaces and line breaks (U+0085, U+00A0, U+2028...)
#: are part of a token, never a separator, so a name is kept or refused as written, never silently cut.
_TOKEN = re.compile(r"[^ \t\n\r\v\f]+")
_ASCII_SPACE = " \t\n\r\v\f"
_CHANNELS = {c.lower(): c for c in CHANNEL_NAMES}

# bytes allowed in the MOTION section
_ALLOWED = np.zeros(256, dtype=bool)
_ALLOWED[np.frombuffer(b"0123456789+-.eE \t\n\v\f", dtype=np.uint8)] = True
_SPACE = np.zeros(256, dtype=bool)
_SPACE[np.frombuffer(b" \t\n\v\f", dtype=np.uint8)] = True


class _Tok:
    """A header token; its 1-based line and column are worked out only when asked for (errors)."""

    __slots__ = ("text", "start", "end", "_src")

    def __init__(self, text: str, start: int, end: int, src: str) -> None:
        self.text, self.start, self.end, self._src = text, start, end, src

    @property
    def line(self) -> int:
        return self._src.count("\n", 0, self.start) + 1

    @property
    def col(self) -> int:
        return self.start - (self._src.rfind("\n", 0, self.start) + 1) + 1


class _Lexer:
    """Whitespace tokens of the header with 1-based line and column."""

    def __init__(self, text: str, source: str, start: int = 0) -> None:
        """Tokens of ``text`` from offset ``start`` on (lines and columns still count from its beginning)."""
        self.text = text
        self.source = source
        self._it: Iterator[re.Match[str]] = _TOKEN.finditer(text, start)
        self._peeked: _Tok | None = None
        #: The end offset of the last token :meth:`next` returned (None before the first).
        self.position: int | None = None

    @property
    def eof_line(self) -> int:
        return self.text.count("\n") + 1

    def _advance(self) -> _Tok | None:
        m = next(self._it, None)
        if m is None:
            return None
        return _Tok(m.group(), m.start(), m.end(), self.text)

    def peek(self) -> _Tok | None:
        if self._peeked is None:
            self._peeked = self._advance()
        return self._peeked

    def next(self, expected: str) -> _Tok:
        t = self._peeked
        if t is None:
            t = self._advance()
            if t is None:
                raise BVHError(f"unexpected end of file; expected {expected}", source=self.source, line=self.eof_line)
        else:
            self._peeked = None
        self.position = t.end
        return t

    def error(self, tok: _Tok, expected: str) -> BVHError:
        return BVHError(f"found {tok.text[:40]!r}; expected {expected}", source=self.source, line=tok.line, column=tok.col)

    def keyword(self, *words: str) -> _Tok:
        t = self.next(" or ".join(words))
        if not t.text.isascii() or t.text.lower() not in {w.lower() for w in words}:
            raise self.error(t, " or ".join(repr(w) for w in words))
        return t

    def number(self, what: str) -> float:
        t = self.next(what)
        if not _NUMBER.match(t.text):
            raise self.error(t, what)
        v = float(t.text)
        if not math.isfinite(v):
            raise BVHError(f"{what} {t.text!r} is not finite", source=self.source, line=t.line, column=t.col)
        if abs(v) > VALUE_LIMIT:
            raise BVHError(f"{what} {t.text[:40]!r} is out of range (magnitude at most {VALUE_LIMIT:g})",
                           source=self.source, line=t.line, column=t.col)
        return v

    def integer(self, what: str) -> tuple[int, _Tok]:
        t = self.next(what)
        if not _INT.match(t.text):
            raise self.error(t, what)
        if len(t.text) > MAX_INTEGER_DIGITS:
            raise BVHError(f"{what}: {t.text[:20]}... has {len(t.text):,} digits; at most {MAX_INTEGER_DIGITS} "
                           "are read", source=self.source, line=t.line, column=t.col)
        return int(t.text), t

    def name(self, kw: _Tok) -> tuple[str, bool]:
        """The rest of ``kw``'s line as a name; True if it ended with ``{``."""
        toks: list[_Tok] = []
        end = kw.end
        while (t := self.peek()) is not None and self.text.find("\n", end, t.start) < 0:  # same line
            toks.append(self.next("a name"))
            end = t.end
        brace = False
        if toks and toks[-1].text == "{":
            toks.pop()
            brace = True
        name = self.text[toks[0].start : toks[-1].end] if toks else ""
        if name.endswith("{") and not brace:
            name, brace = name[:-1].rstrip(), True
        if not name or any(c in name for c in "{}"):  # (a name never starts or ends with ASCII whitespace)
            raise BVHError(
                f"expected a joint name after {kw.text!r} on the same line, found {name!r}",
                source=self.source,
                line=kw.line,
                column=kw.col + len(kw.text) + 1,
            )
        bad = check_name(name)
        if bad is not None:
            raise BVHError(
                f"joint name {name[:40]!r}: control character {name[bad]!r} is not allowed in a name",
                source=self.source,
                line=kw.line,
                column=toks[0].col + bad,
            )
        for k in (0, len(name) - 1):
            if name[k].isspace():  # a Unicode space (NBSP, U+3000...): kept, it would make a second 'Hips'
                raise BVHError(
                    f"joint name {name[:40]!r} {'starts' if k == 0 else 'ends'} with the space character "
                    f"U+{ord(name[k]):04X}; names are compared exactly: remove it",
                    source=self.source,
                    line=kw.line,
                    column=toks[0].col + k,
                )
        return name, brace


def _up(text: str) -> str:
    """``text`` in upper case if it is ASCII; else as it is (``'motıon'.upper()`` is ``'MOTION'``: no keyword)."""
    return text.upper() if text.isascii() else text


class _Node:
    __slots__ = ("name", "parent", "offset", "channels", "end_site", "index", "kw")

    def __init__(self, name: str, parent: int, kw: _Tok) -> None:
        self.name, self.parent, self.kw = name, parent, kw
        self.offset: tuple[float, float, float] | None = None
        self.channels: tuple[str, ...] | None = None
        self.end_site: tuple[float, float, float] | None = None


def _offset(lx: _Lexer) -> tuple[float, float, float]:
    return (lx.number("an OFFSET x value"), lx.number("an OFFSET y value"), lx.number("an OFFSET z value"))


def _is_end_site(lx: _Lexer, t: _Tok) -> bool:
    low = t.text.lower() if t.text.isascii() else t.text
    if low == "endsite":
        return True
    if low == "end":
        s = lx.next("'Site' after 'End'")
        if not s.text.isascii() or s.text.lower() != "site":
            raise lx.error(s, "'Site' after 'End'")
        return True
    return False


def _parse_hierarchy(lx: _Lexer) -> list[_Node]:
    first = lx.next("'HIERARCHY'")
    if _up(first.text.lstrip("\ufeff")) != "HIERARCHY":
        raise lx.error(first, "'HIERARCHY' at the start of the file")
    nodes: list[_Node] = []
    first_of: dict[str, _Node] = {}

    def unique(node: _Node) -> None:
        if len(nodes) >= MAX_JOINTS:
            raise BVHError(f"joint {len(nodes) + 1:,}: a hierarchy has at most {MAX_JOINTS:,} joints (MAX_JOINTS; "
                           "real skeletons have a few hundred)", source=lx.source, line=node.kw.line, column=node.kw.col)
        other = first_of.setdefault(node.name, node)
        if other is not node:
            raise BVHError(f"joint name {node.name[:40]!r} is used twice: here and on line {other.kw.line}; "
                           "joint names must be unique (rename one)", source=lx.source, line=node.kw.line,
                           column=node.kw.col)

    while True:
        t = lx.next("'ROOT' or 'MOTION'")
        up = _up(t.text)
        if up == "MOTION":
            if not nodes:
                raise lx.error(t, "'ROOT' (a hierarchy needs at least one joint)")
            return nodes
        if up != "ROOT":
            raise lx.error(t, "'ROOT' or 'MOTION'")
        name, brace = lx.name(t)
        if not brace:
            lx.keyword("{")
        stack: list[_Node] = [_Node(name, -1, t)]
        unique(stack[0])
        nodes.append(stack[0])
        stack[0].index = len(nodes) - 1
        while stack:
            node = stack[-1]
            t = lx.next("OFFSET, CHANNELS, JOINT, End Site or '}'")
            up = _up(t.text)
            if up == "OFFSET":
                if node.offset is not None:
                    raise lx.error(t, "one OFFSET per joint")
                node.offset = _offset(lx)
            elif up == "CHANNELS":
                if node.channels is not None:
                    raise lx.error(t, "one CHANNELS line per joint")
                n, nt = lx.integer("the number of channels (0 to 6)")
                if n > 6:
                    raise lx.error(nt, "a number of channels from 0 to 6")
                chans = []
                for _ in range(n):
                    c = lx.next(f"{n} channel names")
                    canon = _CHANNELS.get(c.text.lower())
                    if canon is None:
                        raise lx.error(c, f"a channel name ({', '.join(CHANNEL_NAMES)}); CHANNELS says {n}")
                    if canon in chans:
                        raise lx.error(c, f"distinct channels (repeated {canon})")
                    chans.append(canon)
                node.channels = tuple(chans)
            elif up == "JOINT":
                if node.offset is None:
                    raise lx.error(t, f"OFFSET of joint {node.name!r} before its children")
                name, brace = lx.name(t)
                if not brace:
                    lx.keyword("{")
                child = _Node(name, node.index, t)
                unique(child)
                nodes.append(child)
                child.index = len(nodes) - 1
                stack.append(child)
            elif _is_end_site(lx, t):
                if node.end_site is not None:
                    raise lx.error(t, f"one End Site in joint {node.name!r}")
                lx.keyword("{")
                lx.keyword("OFFSET")
                node.end_site = _offset(lx)
                lx.keyword("}")
            elif t.text == "}":
                if node.offset is None:
                    raise lx.error(t, f"OFFSET in joint {node.name!r}")
                stack.pop()
            else:
                raise lx.error(t, f"OFFSET, CHANNELS, JOINT, End Site or '}}' in joint {node.name!r}")


def _motion_header(lx: _Lexer) -> tuple[int, _Tok, float, int]:
    """Parse ``Frames: N`` and ``Frame Time: T``; return N, its token, T, end offset."""
    t = lx.next("'Frames:'")
    low = t.text.lower() if t.text.isascii() else t.text
    if low == "frames":
        lx.keyword(":")
    elif low != "frames:":
        raise lx.error(t, "'Frames:'")
    n, nt = lx.integer("the number of frames (an integer >= 0)")
    lx.keyword("Frame")
    t = lx.next("'Time:'")
    low = t.text.lower() if t.text.isascii() else t.text
    if low == "time":
        lx.keyword(":")
    elif low != "time:":
        raise lx.error(t, "'Time:' after 'Frame'")
    ft_tok = lx.peek()
    ft = lx.number("the frame time in seconds")
    why = check_frame_time(ft)  # strict or lenient: a clock that collapses or overflows is no reading
    if why is not None:
        raise BVHError(why, source=lx.source, line=ft_tok.line, column=ft_tok.col)  # type: ignore[union-attr]
    return n, nt, ft, ft_tok.end  # type: ignore[union-attr]


def _locate(text: str, pos: int) -> tuple[int, int]:
    line = text.count("\n", 0, pos) + 1
    col = pos - (text.rfind("\n", 0, pos) + 1) + 1
    return line, col


#: The bytes numpy's reader may see in the fast path: those of :data:`_ALLOWED` and CR (of CRLF; a lone CR
#: is an error to numpy). Its own idea of a separator is wider (U+0085, U+00A0, \x1c-\x1f split values for
#: it): any other byte sends the rows to the token reader, which refuses it with line and column.
_FAST_BYTES = bytes(np.flatnonzero(_ALLOWED).tolist()) + b"\r"
#: The first run of bytes that is not ASCII whitespace (a value of the first row).
_FIRST_VALUES = re.compile(rb"[^ \t\n\r\v\f]+")


def _first_row_fits(data: bytes, n_ch: int) -> bool:
    """Whether the first line holding values holds exactly ``n_ch`` of them (at most ``n_ch + 1`` are looked at).

    numpy's reader sizes its buffer as that line's column count times ``max_rows``: 3,000 frames on one
    line of a 469 KB file asked it for 4 GiB. Only lines of ``n_ch`` values may reach it.
    """
    m = _FIRST_VALUES.search(data)
    if m is None:
        return False
    end = data.find(b"\n", m.start())
    end = len(data) if end < 0 else end
    count = 0
    for _ in _FIRST_VALUES.finditer(data, m.start(), end):
        count += 1
        if count > n_ch:
            return False
    return count == n_ch


def _fast_motion(body: bytes, n_frames: int, n_ch: int, *, check: bool = True) -> np.ndarray | None:
    """One row of ``n_ch`` finite numbers per line, ``n_frames`` rows: numpy's C reader.

    ``body`` is the file's bytes after the Frame Time value. Returns None for
    anything else; the token-stream reader then parses the data (wrapped
    rows) or reports exactly where and what is wrong. ``check=False`` leaves the
    finite-and-in-range test to the caller (:class:`BVH` makes it). Nothing is
    allocated from a number in the file: numpy's buffer, ``n_frames + 1`` rows
    of ``n_ch`` values, is at most four times the bytes that back it.
    """
    # a row takes at least 2 * n_ch characters (a digit and a space or line break per value), so
    # the file cannot back more frames than that; numpy allocates max_rows rows up front
    if n_frames == 0 or n_ch == 0 or n_frames * 2 * n_ch > len(body) + 1:
        return None
    if body.translate(None, _FAST_BYTES) or not _first_row_fits(body, n_ch):
        return None
    try:
        # bytes: numpy's reader splits the lines itself, in C
        data = io.BytesIO(body)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            # one row more than declared: a longer file shows, and no array grows while reading
            values = np.loadtxt(data, dtype=np.float64, comments=None, ndmin=2, max_rows=n_frames + 1)
    except ValueError:  # UnicodeEncodeError is one
        return None
    if values.shape != (n_frames, n_ch) or check and not _within_limit(values):  # also False for nan
        return None
    values.setflags(write=False)  # BVH keeps it as it is, without a copy
    return values


def _parse_motion(
    text: str, start: int, n_frames: int, n_ch: int, frames_tok: _Tok, source: str, strict: bool
) -> np.ndarray:
    body = text[start:]
    try:
        raw = body.encode("ascii")
    except UnicodeEncodeError as e:
        line, col = _locate(text, start + e.start)
        raise BVHError("non-ASCII character in MOTION data; expected numbers", source=source, line=line, column=col) from None
    fast = _fast_motion(raw, n_frames, n_ch)
    if fast is not None:
        return fast
    b = np.frombuffer(raw, dtype=np.uint8)
    bad = np.flatnonzero(~_ALLOWED[b])
    if bad.size:
        k = int(bad[0])
        if _SPACE[b[k]] or b[k] == 13:  # pragma: no cover - spaces are allowed
            k += 1
        tstart = max(body.rfind(c, 0, k) for c in " \t\n\v\f") + 1
        line, col = _locate(text, start + tstart)
        tok = _TOKEN.match(text, start + tstart)
        found = tok.group()[:40] if tok else body[k]
        raise BVHError(f"found {found!r} in MOTION data; expected a number", source=source, line=line, column=col)
    del bad
    space = _SPACE[b]
    if b.size:
        first = ~space
        first[1:] &= space[:-1]
        starts = np.flatnonzero(first)
        del first
    else:
        starts = np.zeros(0, np.int64)
    del space
    n_tok = int(starts.size)

    def token(k: int) -> str:
        m = _TOKEN.match(body, int(starts[k]))
        return m.group() if m else ""  # pragma: no cover - a start is a token's first character

    # the values, converted a chunk of tokens at a time: a list of every token as a Python string costs
    # some 60 bytes a value (1.6 GB for a 50 MB file); a chunk's list is a few MB
    values = np.empty(n_tok)
    for k0 in range(0, n_tok, _CHUNK_TOKENS):
        k1 = min(k0 + _CHUNK_TOKENS, n_tok)
        piece = body[int(starts[k0]): int(starts[k1]) if k1 < n_tok else len(body)].split()
        try:
            values[k0:k1] = np.array(piece, dtype=np.float64)
        except ValueError:
            for k, tk in enumerate(piece, k0):
                if not _NUMBER.match(tk):
                    line, col = _locate(text, start + int(starts[k]))
                    raise BVHError(f"found {tk[:40]!r} in MOTION data; expected a number", source=source, line=line,
                                   column=col) from None
            raise  # pragma: no cover
    bad = ~(np.abs(values) <= VALUE_LIMIT)
    if bad.any():
        k = int(np.flatnonzero(bad)[0])
        line, col = _locate(text, start + int(starts[k]))
        why = "is not finite" if not np.isfinite(values[k]) else f"is out of range (magnitude at most {VALUE_LIMIT:g})"
        raise BVHError(f"value {token(k)[:40]!r} {why}", source=source, line=line, column=col)
    del bad

    def where(k: int) -> tuple[int, int]:
        return _locate(text, start + int(starts[k])) if k < n_tok else (text.count("\n") + 1, None)  # type: ignore[return-value]

    expected = n_frames * n_ch
    frames = n_frames
    if n_ch == 0 and n_tok == 0:
        # no channels: a frame is an empty row, and the rows must be there
        # (the count is otherwise unbacked: 'Frames: 10**12' would cost FK terabytes)
        # lines after the Frame Time line; a last line without a line break counts too
        rows = max(body.count("\n") - 1 + (1 if body and not body.endswith("\n") else 0), 0)
        rows = min(rows, n_frames)
        if rows < n_frames:
            msg = (f"'Frames: {n_frames}' declares {n_frames} frames but the hierarchy has no channels and "
                   f"the file holds {rows} (empty) frame rows")
            if strict:
                raise BVHError(msg + " (strict=False reads the rows that are there)", source=source,
                               line=frames_tok.line, column=frames_tok.col)
            warnings.warn(f"{source}:{frames_tok.line}: {msg}; reading {rows} frames", BVHWarning, stacklevel=4)
        return np.zeros((rows, 0))
    if n_tok != expected:
        if n_ch == 0:
            line, col = where(0)
            raise BVHError("values in MOTION but the hierarchy has no channels", source=source, line=line, column=col)
        full, part = divmod(n_tok, n_ch)
        if n_tok < expected:
            msg = (
                f"'Frames: {n_frames}' declares {n_frames} frames of {n_ch} values but the file holds "
                f"{full} complete frames" + (f" and {part} values of frame {full + 1}" if part else "")
            )
            if strict:
                line, col = where(n_tok - 1 if n_tok else 0)
                raise BVHError(msg + " (strict=False reads the complete frames with a warning)", source=source, line=line, column=col)
            warnings.warn(f"{source}: {msg}; reading the {full} complete frames", BVHWarning, stacklevel=4)
            frames = full
        else:
            line, col = where(expected)
            msg = f"'Frames: {n_frames}' declares {n_frames} frames of {n_ch} values; found {n_tok - expected} more values after them"
            if strict:
                raise BVHError(msg, source=source, line=line, column=col)
            warnings.warn(f"{source}:{line}: {msg}; ignoring them", BVHWarning, stacklevel=4)
    values = values[: frames * n_ch]
    if frames > 1 and n_ch > 0:
        # every frame must start on a new line: a short row cannot shift the rest unnoticed
        # (line breaks counted by searching their offsets: a running count per byte would be 8 bytes a byte)
        breaks = np.flatnonzero(b == 10)
        row_starts = starts[n_ch : frames * n_ch : n_ch]
        prev_ends = starts[n_ch - 1 : frames * n_ch - 1 : n_ch]
        same_line = np.searchsorted(breaks, row_starts) == np.searchsorted(breaks, prev_ends)
        if np.any(same_line):
            k = int(np.flatnonzero(same_line)[0])
            line, col = _locate(text, start + int(row_starts[k]))
            msg = f"frame {k + 2} starts in the middle of a line (rows of {n_ch} values expected; a row is short or long)"
            if strict:
                raise BVHError(msg, source=source, line=line, column=col)
            warnings.warn(f"{source}:{line}:{col}: {msg}; read as one stream of values", BVHWarning, stacklevel=4)
    return values.reshape(frames, n_ch)


#: Tokens of MOTION data converted to numbers at a time by the token reader (a list of that many strings
#: is a few MB).
_CHUNK_TOKENS = 1 << 16


def parse_bvh(
    text: str,
    *,
    source: str = "<string>",
    strict: bool = True,
    position_mode: PositionMode = "replace",
    scale: float = 1.0,
) -> BVH:
    """Parse BVH text.

    Parameters
    ----------
    text : str
        The whole file. LF, CRLF and lone CR line ends are accepted.
    source : str
        Name used in error messages.
    strict : bool
        If True (default), a file holding fewer or more values than ``Frames:``
        declares, or rows that do not start on their own line, is an error.
        If False, a :class:`BVHWarning` is issued and the complete frames that
        exist are returned (never padded, never shifted).
    position_mode : {"replace", "add"}
        Position channels replace the OFFSET (default, Blender's reading) or
        are added to it. Stored on the result; the raw values are kept as read.
    scale : float
        Multiply offsets, End Sites and position channels (e.g. ``0.01`` for
        centimetres to metres). BVH declares no unit; the default keeps the
        file's.

    Returns
    -------
    BVH

    Raises
    ------
    BVHError
        On malformed input, naming line, column and what was expected (see the
        module docs): among others, duplicate joint names (with the line of the
        first), and a frame time outside ``1e-4`` to ``1e6`` s, whatever ``strict``.
    """
    if not isinstance(text, str):
        raise TypeError(f"parse_bvh expects str, got {type(text).__name__}")
    if position_mode not in ("replace", "add"):
        raise ValueError(f"position_mode {position_mode!r}: expected 'replace' or 'add'")
    if "\r" in text:
        text = text.replace("\r\n", "\n").replace("\r", "\n")
    lx = _Lexer(text, source)
    nodes = _parse_hierarchy(lx)
    n_frames, frames_tok, frame_time, end = _motion_header(lx)
    joints = _joints(nodes)
    n_ch = sum(len(j.channels) for j in joints)
    motion = _parse_motion(text, end, n_frames, n_ch, frames_tok, source, strict)
    return _bvh(joints, frame_time, motion, position_mode, scale)


def _joints(nodes: list[_Node]) -> tuple[BVHJoint, ...]:
    return tuple(BVHJoint(n.name, n.parent, n.offset, n.channels or (), n.end_site) for n in nodes)  # type: ignore[arg-type]


def _bvh(joints: tuple[BVHJoint, ...], frame_time: float, motion: np.ndarray, position_mode: PositionMode,
         scale: float) -> BVH:
    bvh = BVH(joints, frame_time, motion, position_mode)
    return bvh.scaled(scale) if scale != 1.0 else bvh


def read_bvh(
    path: str | os.PathLike[str],
    *,
    strict: bool = True,
    position_mode: PositionMode = "replace",
    scale: float = 1.0,
    encoding: str = "utf-8",
) -> BVH:
    """Read a BVH file; see :func:`parse_bvh` for the parameters.

    Bytes that are not valid ``encoding`` fall back to Latin-1 (names only;
    numbers are ASCII). Lengths are in the file's unit times ``scale``.

    Joint names must be unique and the frame time from ``1e-4`` to ``1e6`` s, as
    for :func:`parse_bvh` (strict or not). The header is read first and the rows
    of numbers are handed to numpy's reader; a file that is not one row of ``C``
    finite numbers per frame, ``F`` rows (or whose header is not in the first
    64 KiB) is then read whole and parsed as :func:`parse_bvh` does, with
    the same result and the same errors.
    """
    p = Path(path)
    if position_mode not in ("replace", "add"):
        raise ValueError(f"position_mode {position_mode!r}: expected 'replace' or 'add'")
    with open(p, "rb") as fh:
        if not fh.seekable():  # a pipe: read it whole
            data = fh.read()
        else:
            bvh = _read_rows(fh, str(p), encoding, position_mode, scale)
            if bvh is not None:
                return bvh
            fh.seek(0)
            data = fh.read()
    return parse_bvh(decode_bvh(data, encoding), source=str(p), strict=strict,
                     position_mode=position_mode, scale=scale)


#: Bytes :func:`read_bvh` reads first, for the header.
_HEAD_BYTES = 1 << 16


def _read_rows(fh: BinaryIO, source: str, encoding: str, position_mode: PositionMode, scale: float) -> BVH | None:
    """The BVH of an open file if its header lies in its first bytes and :func:`_fast_motion`
    takes its rows, read from the file as they are; None for anything else (errors included)."""
    head = fh.read(_HEAD_BYTES)
    try:
        text = head.decode(encoding)
    except UnicodeDecodeError:  # Latin-1 names, or a character cut at the end of the bytes read
        return None
    if "\r" in text and text.count("\r") != text.count("\r\n"):  # lone CRs: line numbers change
        return None
    motion = _MOTION_WORD.search(text)
    motion_end = motion.end() if motion is not None else None
    joints, lx = _cached_hierarchy(text, source, motion_end)
    try:
        if joints is None:
            lx = _Lexer(text, source)  # a CR before LF is a space to it, as to numpy's reader
            joints = _joints(_parse_hierarchy(lx))
            _remember_hierarchy(text, lx, joints, motion_end)
        n_frames, _, frame_time, end = _motion_header(lx)
    except BVHError:
        return None
    if end >= len(text) or text[end] not in _ASCII_SPACE:  # the frame time may go on after the bytes read
        return None
    # the byte offset of the rows (a byte-order mark that decoding dropped counts: encode puts it back)
    start = len(text[:end].encode(encoding))
    n_ch = sum(len(j.channels) for j in joints)
    if n_frames == 0 or n_ch == 0 or n_frames * 2 * n_ch > os.fstat(fh.fileno()).st_size - start + 1:
        return None  # (what _fast_motion would say, before the rows are read)
    fh.seek(start)
    motion = _fast_motion(fh.read(), n_frames, n_ch, check=False)
    if motion is None:
        return None
    try:
        return _bvh(joints, frame_time, motion, position_mode, scale)  # refuses nan, inf and values > 1e12
    except BVHError:  # read whole: the token reader names the line and column
        return None


#: Hierarchies already parsed by :func:`_read_rows`: the header's text up to and including its MOTION
#: keyword -> the joints (immutable: frozen offsets). A corpus of clips of one skeleton repeats the same
#: hierarchy in every file; parsing it token by token was a sixth of reading a short clip.
_HIERARCHIES: dict[str, tuple[BVHJoint, ...]] = {}
_HIERARCHIES_KEPT = 16
_HIERARCHIES_LOCK = threading.Lock()
#: The first MOTION word (a joint may be named so: then the text up to it was never a key, see below).
_MOTION_WORD = re.compile(r"(?<![^ \t\n\r\v\f])MOTION(?![^ \t\n\r\v\f])", re.IGNORECASE | re.ASCII)


def _cached_hierarchy(text: str, source: str,
                      motion_end: int | None) -> tuple[tuple[BVHJoint, ...] | None, _Lexer | None]:
    """The joints of ``text``'s hierarchy if that exact hierarchy was parsed before, and a lexer placed
    after its MOTION keyword; ``(None, None)`` otherwise. ``motion_end``: where ``text``'s first MOTION
    word (:data:`_MOTION_WORD`) ends, ``None`` without one. A key is a text that the parser read to its
    end and whose last token was the MOTION keyword; the same text parses the same way in any file, so a
    hit is exactly what parsing would give."""
    if motion_end is None:
        return None, None
    joints = _HIERARCHIES.get(text[:motion_end])
    if joints is None:
        return None, None
    return joints, _Lexer(text, source, motion_end)


def _remember_hierarchy(text: str, lx: _Lexer, joints: tuple[BVHJoint, ...], motion_end: int | None) -> None:
    """Keep the joints just parsed under the text up to the MOTION keyword the lexer stopped after
    (``motion_end`` as for :func:`_cached_hierarchy`)."""
    key_end = lx.position
    if key_end is None or motion_end != key_end:  # a joint named MOTION: never looked up, not kept
        return
    with _HIERARCHIES_LOCK:  # readers on several threads (motive batch, Dask) share it
        while len(_HIERARCHIES) >= _HIERARCHIES_KEPT:
            _HIERARCHIES.pop(next(iter(_HIERARCHIES)))
        _HIERARCHIES[text[:key_end]] = joints


def decode_bvh(data: bytes, encoding: str = "utf-8") -> str:
    """The text of a BVH file's bytes as :func:`read_bvh` reads them: ``encoding``, else Latin-1."""
    try:
        return data.decode(encoding)
    except UnicodeDecodeError:
        return data.decode("latin-1")
