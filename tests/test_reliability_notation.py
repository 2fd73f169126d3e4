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


def test_finding_01_integer_beyond_pythons_digit_limit_names_file_and_line():
    """Measuring other shapes found one more: tomllib let Python's ValueError for a decimal integer of
    more than 4300 digits through (a 5 KB file, a raw Python message naming no file)."""
    import sys

    digits = sys.get_int_max_str_digits()
    text = "[movement.m]\ndescription = \"x\"\nneck = [{angle = " + "1" * (digits + 1) + "}]\n"
    assert _problem(text) == (f"lib/f.toml:3: an integer of more than {digits} digits "
                              "(numbers must be finite, at most about 1.8e308)")
    # at the limit, the number is read and refused as beyond the float range, by key
    assert "neck[0].angle: must be finite, got an integer of about" in _problem(text.replace("1" * (digits + 1), "1" * digits))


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


def test_finding_01_an_empty_array_at_the_limit_is_not_too_deep():
    """Found by the test above: an empty array whose key path is at the limit holds nothing deeper, and the
    parsed data is not too deep; the scan counted the array's bracket as a value one deeper."""
    text = "[" + ".".join(["a"] * 24) + "]\n" + ".".join(["a"] * 8) + " = []\n"
    assert _too_deep(tomllib.loads(text)) is None and _shape_problem(text) is None
    deeper = text.replace("= []", "= [1]")
    assert _too_deep(tomllib.loads(deeper)) is not None and _shape_problem(deeper) is not None


# -- 2: choices and members ---------------------------------------------------------------------

from motive import FREE, Range, axis, linear, quat, simple, super_movement  # noqa: E402
from motive.cli import main  # noqa: E402
from motive.movement import MAX_CHOICE_MEMBERS, MAX_MEMBERS, Choice, MovementError, SimpleMovement  # noqa: E402
from motive.recognition import classify_open  # noqa: E402


def _choice_text(values) -> str:
    return ("[movement.m]\nneck = [{angle = {choice = [" + ", ".join(values) + ']}, axis = "x", duration = 1}]\n')


def test_finding_02_choice_of_max_members_accepted_one_more_refused():
    ok = read_text(_choice_text(repr(i * 1e-3) for i in range(MAX_CHOICE_MEMBERS)), "lib/f.toml")
    assert len(ok.movements[0].movement["neck"][0].movement.angle.values) == MAX_CHOICE_MEMBERS
    assert _problem(_choice_text(str(i) for i in range(MAX_CHOICE_MEMBERS + 1))) == (
        f"lib/f.toml:2: movement 'm': neck[0].angle: choice: at most {MAX_CHOICE_MEMBERS:,} values "
        f"(motive.movement.MAX_CHOICE_MEMBERS), got {MAX_CHOICE_MEMBERS + 1:,}")
    assert len(Choice(tuple(range(MAX_CHOICE_MEMBERS))).values) == MAX_CHOICE_MEMBERS
    with pytest.raises(MovementError, match=r"Choice: at most 1,000 values .* got 1,001"):
        Choice(tuple(range(MAX_CHOICE_MEMBERS + 1)))


def test_finding_02_choice_of_100000_values_refused_in_linear_time():
    """10,000 values took 6 s and 1,000,000 did not finish in 120 s; now refused by count, before a value
    is checked (the time is tomllib's and the line locator's, both linear)."""
    took, _ = _cpu(lambda: _problem(_choice_text(str(i) for i in range(100_000))))
    assert "choice: at most 1,000 values" in _problem(_choice_text(str(i) for i in range(100_000)))
    assert took < 15.0


def test_finding_02_choice_dedup_is_linear_even_on_colliding_hashes():
    """Integers that are multiples of 2**61 - 1 all have Python hash 0; the keys are bytes with a
    randomised hash, so de-duplicating a full choice of them stays fast."""
    vals = tuple(k * (2**61 - 1) for k in range(1, MAX_CHOICE_MEMBERS + 1))
    took, _ = _cpu(lambda: [Choice(vals) for _ in range(20)])
    assert Choice(vals).values == vals
    assert took < 5.0


def _naive(values):
    out = []
    for v in values:
        if v not in out:
            out.append(v)
    return out


_ITEMS = st.one_of(st.integers(-3, 3), st.sampled_from([0.0, -0.0, 1.0, 2.5, True, False, 2**53, 2.0**53, 2**53 + 1]),
                   st.tuples(st.integers(0, 2), st.floats(0, 2, allow_nan=False)),
                   st.lists(st.integers(0, 2), max_size=2), st.sampled_from(["x", "y"]))


@given(st.lists(_ITEMS, min_size=1, max_size=30))
def test_finding_02_choice_dedup_matches_equality_and_keeps_order(values):
    """The same values, in the same order, of the same types, as the old linear search by ``==`` kept."""
    got = list(Choice(tuple(values)).values)
    want = _naive(values)
    assert got == want and [type(x) for x in got] == [type(x) for x in want]


def test_finding_02_choice_of_interpolations_and_axes_dedup():
    from motive.timing import Table, interp

    c = Choice((interp([1, 0]), interp([1.0, 0.0]), linear(), Table((0, 1), (0, 1)), Table((0.0, 1.0), (0.0, 1.0))))
    assert c.values == (interp([1, 0]), linear(), Table((0, 1), (0, 1)))
    assert SimpleMovement(axis=Choice(((1, 0, 0), (1.0, 0.0, 0.0), (0, 1, 0)))).axis.values == ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0))


def test_finding_02_members_limit_just_under_and_over():
    m = simple((Range(0.1, 1.0), axis(1, 0, 0)), linear(), 1.0)
    assert len(m.members(MAX_MEMBERS)) == MAX_MEMBERS
    assert m.members(0) == []
    for bad, shown in ((MAX_MEMBERS + 1, "10,001"), (-1, "-1"), (1_000_000, "1,000,000")):
        with pytest.raises(MovementError, match=rf"members: must be from 0 to 10,000 \(motive.movement.MAX_MEMBERS\), got {shown}"):
            m.members(bad)
    with pytest.raises(MovementError, match="expected a whole number"):
        m.members(True)
    sup = super_movement({"neck": [m]})
    with pytest.raises(MovementError, match="got 10,001"):
        sup.members(MAX_MEMBERS + 1)
    with pytest.raises(MovementError, match=r"classify_open: members: must be from 0 to 10,000 .*got -1"):
        classify_open(sup, members=-1)
    t0 = time.process_time()
    with pytest.raises(MovementError, match="got 1,000,000"):
        classify_open(sup, members=1_000_000)
    assert time.process_time() - t0 < 1.0


_OPEN = '[movement.m]\nkind = "super"\nright_elbow = [{angle = {range = ["30deg", "60deg"]}, axis = "-x", interp = "linear", duration = 1}]\n'


@pytest.mark.parametrize("value", ["-1", "1000000", "10001"])
def test_finding_02_classify_members_out_of_bounds_refused_in_one_line(value, tmp_path, capsys):
    f = tmp_path / "open.toml"
    f.write_text(_OPEN)
    with pytest.raises(SystemExit) as ei:
        main(["classify", str(f), "--members", value])
    assert ei.value.code == 2
    out, err = capsys.readouterr()
    assert out == ""
    assert err.splitlines()[-1].startswith("motive classify: error: argument --members: must be a whole number ")
    assert "10,000" in err and repr(value) in err


def test_finding_02_classify_members_in_bounds_accepted(tmp_path, capsys):
    f = tmp_path / "open.toml"
    f.write_text(_OPEN)
    assert main(["classify", str(f), "--members", "0", "--json"]) == 0
    assert '"open": true' in capsys.readouterr().out


# -- 8: numbers that become NaN -----------------------------------------------------------------

import math  # noqa: E402

import numpy as np  # noqa: E402

from motive import sample  # noqa: E402
from motive.movement import MAX_ANGLE, MAX_TURNS  # noqa: E402
from motive.timing import MIN_TABLE_SPACING, Table, interp_from_dict  # noqa: E402


def _step_text(**kw) -> str:
    attrs = {"angle": "1", "axis": '"-x"', "interp": '"linear"', "duration": "1"}
    attrs.update(kw)
    attrs = {k: v for k, v in attrs.items() if v is not None}
    return "[movement.m]\nkind = \"super\"\nright_shoulder = [{" + ", ".join(f"{k} = {v}" for k, v in attrs.items()) + "}]\n"


def test_finding_08_table_knots_1e_320_apart_refused_at_load():
    text = _step_text(interp='{kind = "table", u = [0, 1e-320, 1], f = [0, 0.5, 1]}')
    assert _problem(text) == ("lib/f.toml:3: movement 'm': right_shoulder[0].interp: table: knots of u must be at least "
                              "1e-09 apart (motive.timing.MIN_TABLE_SPACING), got u[0] = 0.0 and u[1] = 1e-320")
    with pytest.raises(ValueError, match="MIN_TABLE_SPACING"):
        interp_from_dict({"kind": "table", "u": [0.0, 0.5, 0.5 + MIN_TABLE_SPACING / 2, 1.0], "f": [0, 0.2, 0.4, 1]})


def test_finding_08_table_knots_at_the_minimum_spacing_sample_finite():
    t = Table((0.0, MIN_TABLE_SPACING, 1.0), (0.0, 0.5, 1.0))
    u = np.linspace(0.0, 1.0, 1001)
    assert np.all(np.isfinite(t(u))) and np.all(np.isfinite(t.derivative(u)))
    doc = read_text(_step_text(interp=f'{{kind = "table", u = [0, {MIN_TABLE_SPACING!r}, 1], f = [0, 0.5, 1]}}'), "lib/f.toml")
    tr = sample(doc.movements[0].movement, rate=40)
    assert np.all(np.isfinite(tr.orientations)) and np.all(np.isfinite(tr.positions))


def test_finding_08_angle_range_1e308_refused_at_load():
    assert _problem(_step_text(angle="{range = [-1e308, 1e308]}")) == (
        "lib/f.toml:3: movement 'm': right_shoulder[0].angle: must be at most 6.28319e+06 rad in size "
        "(a million turns, motive.movement.MAX_ANGLE), got range [-1e+308, 1e+308]")
    assert "MAX_ANGLE" in _problem(_step_text(angle="1e308"))


def test_finding_08_angle_limit_just_under_and_over():
    assert MAX_ANGLE == 2 * math.pi * MAX_TURNS
    ok = read_text(_step_text(angle=f"{{range = [{-MAX_ANGLE!r}, {MAX_ANGLE!r}]}}"), "lib/f.toml").movements[0].movement
    members = ok.members(5, seed=1)  # drawing from the widest range overflows nothing
    assert all(math.isfinite(m["right_shoulder"][0].movement.angle) for m in members)
    over = MAX_ANGLE * (1 + 1e-12)
    assert "MAX_ANGLE" in _problem(_step_text(angle=repr(over)))
    with pytest.raises(MovementError, match="MAX_ANGLE"):
        simple((Range(0.0, over), (1.0, 0.0, 0.0)), linear(), 1.0)
    with pytest.raises(MovementError, match="MAX_ANGLE"):
        simple((FREE, (1.0, 0.0, 0.0)), linear(), 1.0).close(angle=-over)


@pytest.mark.parametrize("kw", [
    dict(interp='{kind = "table", u = [0, 0.5, 1], f = [0, 1e-320, 1]}'),
    dict(interp="[1e-320, 0, 0]"),
    dict(interp="[1e-320, 1e99, -1e99, 1e-300]"),
    dict(interp="[1e308, -1e308, 1e308]"),
    dict(interp='{kind = "combined", first = "linear", second = [1, 0], alpha = 1e-320}'),
    dict(angle=None, axis=None, path='{kind = "cone", half_angle = 0.5, turns = 1e-320}'),
    dict(angle=None, axis=None, path='{kind = "cone", half_angle = 1e-320}'),
    dict(angle=None, axis=None, path=f'{{kind = "cone", half_angle = 0.5, turns = {MAX_TURNS!r}}}'),
    dict(axis="[1e-320, 1e308, 0]"),
    dict(duration="0.001", delay="1000"),
])
def test_finding_08_other_extreme_numbers_load_and_sample_finite(kw):
    """Subnormal and huge values the limits let through: sampling stays finite (no NaN later)."""
    mv = read_text(_step_text(**kw), "lib/f.toml").movements[0].movement
    tr = sample(mv, rate=40)
    assert np.all(np.isfinite(tr.orientations)) and np.all(np.isfinite(tr.positions))


@pytest.mark.parametrize("kw", [
    dict(angle="{range = [0, 6e6]}"),
    dict(duration="{range = [0.001, 1000000]}"),
    dict(delay="{range = [0, 1000000]}"),
    dict(angle=None, axis=None, path='{kind = "cone", half_angle = {range = [1e-320, 3.14159]}, turns = {range = [-1e6, 1e6]}}'),
])
def test_finding_08_widest_open_ranges_draw_finite_members(kw):
    mv = read_text(_step_text(**kw), "lib/f.toml").movements[0].movement
    for m in mv.members(20, seed=3):
        d = m.to_dict()["tracks"]["right_shoulder"][0]
        assert all(math.isfinite(x) for x in (d["delay"], d["duration"]))


# -- 9: interpolation tables as strict as the rest of the format --------------------------------

_COMB = '{kind = "combined", first = "linear", second = [1, 0], '


@pytest.mark.parametrize("value,message", [
    (_COMB + "alpha = true}", "alpha: expected a number, got True"),
    (_COMB + 'alpha = "0.25"}', "alpha: expected a number, got '0.25'"),
    (_COMB + "alpha = [0.5]}", "alpha: expected a number, got [0.5]"),
    ('{kind = "table", u = ["0", "1"], f = [0, 1]}', "u[0]: expected a number, got '0'"),
    ('{kind = "table", u = [0, 1], f = [0, true]}', "f[1]: expected a number, got True"),
    ('{kind = "table", u = 1, f = [0, 1]}', "u: expected an array of numbers, got 1"),
    ('{kind = "profile", accelerations = ["1", "2"]}', "accelerations[0]: expected a number, got '1'"),
    ('["1", 2]', "expected a number, got '1'"),
    ('{kind = "linear", evil = "x"}', "unknown key 'evil' in a linear interpolation (it has kind)"),
    (_COMB + "alpah = 0.5}", "unknown key 'alpah' in a combined interpolation; did you mean 'alpha'? (it has kind, first, second, alpha)"),
    ('{kind = "ease", shape = "in", shpe = "out"}', "unknown key 'shpe' in an ease interpolation; did you mean 'shape'? (it has kind, shape)"),
    ('{kind = "ease", shape = 5}', "shape: expected one of 'in', 'in_out', 'out', got 5"),
    ('{kind = "lineer"}', "unknown interpolation kind 'lineer'; expected linear, profile, ease, table or combined; did you mean 'linear'?"),
    ('{kind = "combined", first = {kind = "table", u = [0, "1"], f = [0, 1]}, second = "linear"}', "first: u[1]: expected a number, got '1'"),
    ('{kind = "combined", first = "linaer", second = "linear"}', "first: unknown interpolation 'linaer'; did you mean 'linear'?"),
    ('{kind = "combined", first = "linear", second = {kind = "linear", x = 1}}', "second: unknown key 'x' in a linear interpolation"),
    ('{kind = "table", f = [0, 1]}', "interpolation function of kind 'table' lacks the key 'u'"),
])
def test_finding_09_interpolation_tables_strict(value, message):
    msg = _problem(_step_text(interp=value))
    assert msg.startswith(f"lib/f.toml:3: movement 'm': right_shoulder[0].interp: {message}"), msg
    assert "\n" not in msg and "float()" not in msg


def test_finding_09_interp_from_dict_strict_for_stored_data_too():
    with pytest.raises(ValueError, match=r"^alpha: expected a number, got \[0.5\]$"):
        interp_from_dict({"kind": "combined", "first": {"kind": "linear"}, "second": {"kind": "linear"}, "alpha": [0.5]})
    with pytest.raises(ValueError, match=r"^u\[0\]: expected a number, got '0'$"):
        interp_from_dict({"kind": "table", "u": ["0", 1], "f": [0, 1]})
    with pytest.raises(ValueError, match="unknown key 'evil'"):
        interp_from_dict({"kind": "linear", "evil": "x"})
    with pytest.raises(ValueError, match=r"interp\[1\]: expected a number, got '2'"):
        from motive import interp

        interp([1, "2"])
    with pytest.raises(ValueError, match="dtype"):
        Table(np.array(["0", "1"]), (0.0, 1.0))


def test_finding_09_well_formed_tables_still_load_and_round_trip():
    from motive.notation.writer import dumps

    for value in ('{kind = "linear"}', '{kind = "ease", shape = "in"}', '{kind = "ease"}',
                  '{kind = "profile", accelerations = [10, 0, -5]}', '{kind = "table", u = [0, 0.5, 1], f = [0, 0.2, 1]}',
                  _COMB + "alpha = 0.25}", '{kind = "combined", first = {kind = "linear"}, second = "ease_in"}'):
        doc = read_text(_step_text(interp=value), "lib/f.toml")
        again = read_text(dumps(doc.entries), "lib/f.toml")
        assert again.movements[0].movement == doc.movements[0].movement


# -- the campaign's inputs through the command line: one motive line each -----------------------


@pytest.mark.parametrize("text,expected", [
    (f"[movement.m]\n{_PARTS} = 1\n", ":2: movement.m.x ...: a key of more than 32 dotted parts"),
    (_choice_text(str(i) for i in range(20_000)), ":2: movement 'm': neck[0].angle: choice: at most 1,000 values"),
    (_step_text(interp='{kind = "table", u = [0, 1e-320, 1], f = [0, 0.5, 1]}'), ":3: movement 'm': right_shoulder[0].interp: table: knots of u"),
    (_step_text(angle="{range = [-1e308, 1e308]}"), ":3: movement 'm': right_shoulder[0].angle: must be at most"),
    (_step_text(interp='{kind = "linear", evil = "x"}'), ":3: movement 'm': right_shoulder[0].interp: unknown key 'evil'"),
])
def test_findings_01_02_08_09_classify_prints_one_line_naming_the_file(text, expected, tmp_path, capsys):
    f = tmp_path / "lib.toml"
    f.write_text(text)
    assert main(["classify", str(f)]) == 1
    out, err = capsys.readouterr()
    assert out == "" and err.count("\n") == 1
    assert err.startswith(f"motive: {f}{expected}"), err
