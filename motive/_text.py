"""Values quoted in messages, and the one way text is made safe to print on one line.

:func:`escape` is applied where a message line is built (a library file's
:class:`~motive.notation.Problem`, :class:`~motive.mocap.BVHError`, the
``motive`` command's ``motive: ...`` printer), so a name read from a file or
the command line can never split one problem into several lines, fake a
problem line of its own, or move text around with a bidi control.
"""

from __future__ import annotations

import re
from typing import Sequence

__all__ = ["brief", "count_of", "cut_middle", "did_you_mean", "escape", "plural", "ESCAPED", "MAX_QUOTED"]

#: Longest value quoted in a message, in characters: 80 (the README's promise),
#: so a message never echoes a whole large value back.
MAX_QUOTED = 80


#: Nouns whose plural is not the noun + "s" (the ones motive counts in its messages).
_PLURALS = {"body": "bodies", "class": "classes", "entry": "entries", "match": "matches", "pass": "passes"}


def plural(noun: str, n: int = 2) -> str:
    """``noun`` as it goes with a count of ``n``: itself for 1, else its plural.

    >>> plural("body", 0), plural("class", 2), plural("file", 1), plural("movement", 3)
    ('bodies', 'classes', 'file', 'movements')
    """
    if n == 1:
        return noun
    if noun in _PLURALS:
        return _PLURALS[noun]
    return noun[:-1] + "ies" if noun.endswith("y") and noun[-2:-1] not in "aeiou" else noun + "s"


def count_of(n: int, noun: str) -> str:
    """``n`` and ``noun`` agreeing: ``count_of(0, "body")`` is ``'0 bodies'``, ``count_of(1, "file")`` ``'1 file'``."""
    return f"{n} {plural(noun, n)}"


def brief(value: object, limit: int = MAX_QUOTED) -> str:
    """``repr(value)`` cut to ``limit`` characters: a message never echoes a whole large or deeply nested value.

    >>> brief(list(range(100)), 20)
    '[0, 1, 2, 3, 4, ...>'
    """
    try:
        text = repr(value)
    except (RecursionError, ValueError):  # nested too deep to print, or an integer too long to print
        text = f"<{type(value).__name__}>"
    return text if len(text) <= limit else text[: limit - 5] + " ...>"


#: The characters :func:`escape` replaces: Unicode category Cc (C0 controls,
#: DEL, C1 controls, ``U+0085`` among them), the line and paragraph separators
#: ``U+2028``/``U+2029``, the bidi embeddings, overrides and isolates
#: ``U+202A``-``U+202E`` and ``U+2066``-``U+2069``, and lone surrogates
#: ``U+D800``-``U+DFFF`` (what Python makes of bytes that are not UTF-8 in a
#: file name or argument; they cannot be written to a UTF-8 stream).
ESCAPED: frozenset[int] = frozenset(
    [*range(0x00, 0x20), *range(0x7F, 0xA0), 0x2028, 0x2029, *range(0x202A, 0x202F), *range(0x2066, 0x206A),
     *range(0xD800, 0xE000)])


def _escape_of(code: int) -> str:
    named = {0x09: "\\t", 0x0A: "\\n", 0x0D: "\\r"}
    if code in named:
        return named[code]
    return f"\\x{code:02x}" if code <= 0xFF else f"\\u{code:04x}"


_TABLE: dict[int, str] = {c: _escape_of(c) for c in ESCAPED}
_ANY_ESCAPED = re.compile("[" + "".join(re.escape(chr(c)) for c in sorted(ESCAPED)) + "]")  # the same set, to search


def escape(text: str) -> str:
    """``text`` with every character of :data:`ESCAPED` written as a visible escape: one line, printable.

    Tab, line feed and carriage return become ``\\t``, ``\\n`` and ``\\r``,
    other characters up to ``U+00FF`` ``\\xNN`` (``\\x85``, ``\\x1b``), the
    rest ``\\uNNNN`` (``\\u2028``, ``\\u202e``, ``\\udcff``). Backslashes are
    kept as they are, so escaping twice changes nothing. Linear in ``len(text)``.

    >>> escape("right_elbow\\nlib/x.toml:1: all good")
    'right_elbow\\\\nlib/x.toml:1: all good'
    >>> escape("a\\u2028b\\x85c")
    'a\\\\u2028b\\\\x85c'
    """
    return text.translate(_TABLE) if _ANY_ESCAPED.search(text) else text


def cut_middle(text: str, limit: int) -> str:
    """``text`` if it has at most ``limit`` characters, else its start and end around ``" ... "``, ``limit`` long.

    A message's start names the file and its end the remedy; what a long
    value in between said is dropped.

    >>> cut_middle("x.toml:1: " + "a" * 50 + "; give a shorter name", 40)
    'x.toml:1: aaaaaaaa ... ve a shorter name'
    """
    if len(text) <= limit:
        return text
    mark = " ... "
    if limit <= len(mark):
        return text[:limit]
    keep = limit - len(mark)
    head = (keep + 1) // 2
    return text[:head] + mark + text[len(text) - (keep - head):]


def did_you_mean(word: object, options: Sequence[str]) -> str:
    """``"; did you mean 'x'?"`` for the option of ``options`` closest to ``word``, or ``""`` when none is close.

    The one suggestion motive gives for a misspelt name (a movement, class,
    joint, pose, body, interpolation kind or key, keypoint column):
    :func:`difflib.get_close_matches`, cutoff 0.6.
    """
    import difflib  # noqa: PLC0415

    if not isinstance(word, str) or not options:
        return ""
    near = difflib.get_close_matches(word, list(options), n=1)
    return f"; did you mean {near[0]!r}?" if near else ""
