"""motive.notation.locate: the line of every key path of a TOML text (what error messages point at)."""

from __future__ import annotations

import tomllib

import tomlkit
from hypothesis import given, settings
from hypothesis import strategies as st

from motive.notation.locate import Locator
from motive.resources import LIBRARY_DIR

_KEYS = st.one_of(st.from_regex(r"[A-Za-z_][A-Za-z0-9_-]{0,8}", fullmatch=True),
                  st.text(alphabet=st.characters(exclude_categories=("Cs", "Cc")), min_size=1, max_size=6))
_SCALARS = st.one_of(st.integers(-10**6, 10**6), st.floats(allow_nan=False, allow_infinity=False), st.booleans(),
                     st.text(alphabet=st.characters(exclude_categories=("Cs",)), max_size=12))
_VALUES = st.recursive(_SCALARS, lambda inner: st.one_of(st.lists(inner, max_size=4),
                                                         st.dictionaries(_KEYS, inner, max_size=3)), max_leaves=12)
_DOCS = st.dictionaries(_KEYS, st.dictionaries(_KEYS, _VALUES, max_size=4), min_size=1, max_size=4)


def _paths(value, prefix=()):
    """Every key path of a parsed document (tables and inline tables; array elements by index)."""
    if isinstance(value, dict):
        for k, v in value.items():
            yield prefix + (k,)
            yield from _paths(v, prefix + (k,))
    elif isinstance(value, list):
        for i, v in enumerate(value):
            yield prefix + (i,)
            yield from _paths(v, prefix + (i,))


def _check(text: str) -> None:
    doc = tomllib.loads(text)
    loc = Locator(text)
    lines = text.split("\n")  # (not splitlines: a string may hold \x85 or \u2028, which are no TOML line break)
    for path in _paths(doc):
        n = loc.lines.get(path)
        if n is None:  # a table only implied by a header below it ([a.b] makes a): its own line is that one's
            assert any(p[:len(path)] == path for p in loc.lines), (path, text)
            continue
        if isinstance(path[-1], str):  # the key is written on its line (bare, or quoted with escapes)
            line = lines[n - 1]
            key = path[-1]
            assert key in line or tomlkit.key(key).as_string() in line or "\\" in line, (path, n, line)


@settings(max_examples=60, deadline=None)
@given(_DOCS)
def test_every_key_path_of_a_document_gets_the_line_it_is_written_on(data):
    _check(tomlkit.dumps(data))


def test_the_shipped_library_files_have_every_key_located():
    for f in sorted(LIBRARY_DIR.glob("*.toml")):
        _check(f.read_text())


def test_lines_count_the_line_breaks_before_the_key_and_first_appearances_win():
    text = ('# c\n[a]\nx = 1  # "y = 2"\ns = """\n[b]\nz = 3\n"""\n\n[[t]]\nk = [1,\n  {m = 2}]\n[[t]]\nk = 4\n'
            "'q.r' = 'lit\\'\n")
    loc = Locator(text)
    assert loc.lines[("a",)] == 2 and loc.lines[("a", "x")] == 3 and loc.lines[("a", "s")] == 4
    assert ("b",) not in loc.lines and ("a", "z") not in loc.lines  # inside a string
    assert loc.lines[("t",)] == 9 and loc.lines[("t", 0, "k", 1, "m")] == 11 and loc.lines[("t", 1, "k")] == 13
    assert loc.lines[("t", 1, "q.r")] == 14
    assert loc.line(("t", 0, "k", 1, "m", "deeper")) == 11 and loc.line(("nowhere",)) == 0
