"""Issue 23, findings 1, 2, 8 and 9: the library text format under a fault campaign.

Each test is named after its finding: 1 (keys of many dotted parts exhaust
``tomllib``), 2 (choices and members quadratic or unbounded), 8 (numbers
that turn into NaN later) and 9 (interpolation tables more lenient than the
rest of the format).
"""

from __future__ import annotations

import time
import tomllib
import tracemalloc

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from motive.notation import NotationError, read_text
from motive.notation.reader import MAX_NESTING, _shape_problem, _too_deep


def _problem(text: str) -> str:
    with pytest.raises(NotationError) as ei:
        read_text(text, "lib/f.toml")
    return str(ei.value)


def _cpu(fn) -> tuple[float, int]:
    """CPU seconds and peak traced bytes of ``fn()``."""
    tracemalloc.start()
    t0 = time.process_time()
    try:
        fn()
    finally:
        took = time.process_time() - t0
        peak = tracemalloc.get_traced_memory()[1]
        tracemalloc.stop()
    return took, peak


# -- 1: a key of 20,000 dotted parts ------------------------------------------------------------

_PARTS = ".".join(["x"] * 20_000)


@pytest.mark.parametrize("text,line,key", [
    (f"# a comment\n[movement.m]\n{_PARTS} = 1\n", 3, "movement.m.x ..."),
    (f"# a comment\n[{_PARTS}]\n", 2, "x.x.x ..."),
    (f"# a comment\n[[{_PARTS}]]\n", 2, "x.x.x ..."),
    (f"[movement.m]\nneck = [{{angle = 1, {_PARTS} = 1}}]\n", 2, "movement.m.neck ..."),
    ("[movement.m]\n" + ".".join(['"a.b"'] * 20_000) + " = 1\n", 2, "movement.m.a.b ..."),
])
def test_finding_01_key_of_20000_parts_refused_before_parsing(text, line, key):
    """Dotted keys, headers, arrays-of-tables headers and inline-table keys: refused by a linear scan
    before tomllib (which took 14 s and 2.4 GB on the first), naming the file, line and key."""
    took, peak = _cpu(lambda: _problem(text))
    assert _problem(text) == f"lib/f.toml:{line}: {key}: a key of more than {MAX_NESTING} dotted parts (a library file needs far fewer)"
    assert took < 2.0 and peak < 20_000_000


@pytest.mark.parametrize("shape", [
    lambda n: "[movement.m]\n" + ".".join(["x"] * n) + " = 1\n",
    lambda n: "[" + ".".join(["x"] * n) + "]\n",
    lambda n: "[movement.m]\nneck = " + "[" * n + "]" * n + "\n",
    lambda n: "[movement.m]\nneck = " + "{a = " * n + "1" + "}" * n + "\n",
    lambda n: "[movement.m]\nneck = [" + "1, " * n + "]\n",
    lambda n: '[movement.m]\ndescription = "' + "x." * n + '"\n',
])
def test_finding_01_scan_is_linear(shape):
    """Ten times the text takes the scan about ten times as long (a generous bound of forty: a
    quadratic scan would take a hundred times)."""
    small, big = shape(50_000), shape(500_000)

    def cpu(text: str) -> float:
        t0 = time.process_time()
        assert _shape_problem(text) is None or True
        return time.process_time() - t0

    cpu(small)
    t_small = min(cpu(small) for _ in range(3))
    t_big = min(cpu(big) for _ in range(3))
    assert t_big < 40 * max(t_small, 1e-3)


def test_finding_01_key_parts_limit_just_under_and_over():
    """A key of MAX_NESTING parts is read (and refused only for what it is); one more part is not."""
    under = ".".join(["x"] * MAX_NESTING) + " = 1\n"
    over = ".".join(["x"] * (MAX_NESTING + 1)) + " = 1\n"
    assert _shape_problem(under) is None
    assert "unknown table 'x'" in _problem(under)
    assert _problem(over) == f"lib/f.toml:1: x.x.x ...: a key of more than {MAX_NESTING} dotted parts (a library file needs far fewer)"
    # under a header of two parts a key of MAX_NESTING - 2 parts is as deep as the data may be
    assert _shape_problem("[a.b]\n" + ".".join(["x"] * (MAX_NESTING - 2)) + " = 1\n") is None
    assert "nested more than" in _shape_problem("[a.b]\n" + ".".join(["x"] * (MAX_NESTING - 1)) + " = 1\n")[2]


def test_finding_01_strings_and_comments_hide_dots_and_brackets():
    text = ('[movement.m]\ndescription = """\n' + "x." * 5000 + "\n" + "[" * 100 + '\n"""\n'
            "# " + "x." * 5000 + "[" * 100 + "\n"
            "kind = 'super' # [[[[[[\n"
            'neck = [{angle = "45deg", axis = "x", duration = 1, interp = {kind = "linear"}}]  # {{{{\n')
    assert _shape_problem(text) is None
    assert read_text(text, "lib/f.toml").movements[0].name == "m"


def test_finding_01_shipped_library_passes_the_scan():
    from pathlib import Path

    files = sorted(Path(__file__).resolve().parent.parent.joinpath("library").glob("*.toml"))
    assert files
    for f in files:
        assert _shape_problem(f.read_text()) is None, f


_BARE = st.sampled_from(["a", "b", "k1", '"q.r"', "'s'", "0"])


def _key(max_parts: int):
    return st.lists(_BARE, min_size=1, max_size=max_parts).map(lambda ps: " . ".join(ps) if len(ps) == 2 else ".".join(ps))


def _value():
    scalars = st.sampled_from(["1", "2.5", "true", '"x.y[{"', "'a]'", "1979-05-27", '"""m\n[[\n"""'])
    return st.recursive(scalars, lambda inner: st.one_of(
        st.lists(inner, max_size=3).map(lambda xs: "[" + ", ".join(xs) + ("," if len(xs) == 1 else "") + "]"),
        st.lists(st.tuples(_key(3), inner), max_size=3).map(
            lambda kv: "{" + ", ".join(f"{k} = {v}" for k, v in kv) + "}"),
    ), max_leaves=40)


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
@given(st.lists(st.one_of(
    _key(40).map(lambda k: f"[{k}]"),
    st.tuples(_key(40), _value(), st.sampled_from(["", "  # c [ {", "\n"])).map(lambda t: f"{t[0]} = {t[1]}{t[2]}"),
), min_size=1, max_size=6))
def test_finding_01_scan_agrees_with_the_parsed_depth(lines):
    """On any text tomllib reads, the scan refuses exactly when the parsed data is nested too deep."""
    text = "\n".join(lines) + "\n"
    try:
        data = tomllib.loads(text)
    except (tomllib.TOMLDecodeError, RecursionError):
        return
    assert (_shape_problem(text) is None) == (_too_deep(data) is None), text
