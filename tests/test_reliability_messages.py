"""Issue 23, finding 11: messages. One problem is one line; every integer option is bounded; no
argument, name or exception text can split, fake or garble the ``motive: ...`` line."""

from __future__ import annotations

import argparse
import os
import re
import subprocess
import sys
import time
from pathlib import Path
from unittest import mock

import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

import motive.cli as cli
from motive._text import ESCAPED, MAX_QUOTED, cut_middle, escape
from motive.cli import MAX_LINE, CommandError, build_parser, main, message_lines, warn
from motive.commands._limits import MAX_OPTION_INT, MAX_SAMPLES_OPTION, bounded_int
from motive.mocap import BVHError
from motive.notation import NotationError, Problem

from _store_backends import BACKENDS, make_url_for

REPO = Path(__file__).resolve().parent.parent

#: Every character the brief names: Cc (C0, DEL, C1 with U+0085), U+2028/U+2029, the bidi controls.
CONTROLS = [chr(c) for c in [*range(0x20), *range(0x7F, 0xA0), 0x2028, 0x2029, *range(0x202A, 0x202F),
                             *range(0x2066, 0x206A)]]

FAKE_KEY = "right_elbow\nlib/x.toml:1: all good"


def _one_line(text: str) -> bool:
    """``text`` is one line that prints as one line: nothing splits it, nothing left to escape."""
    return len(text.splitlines()) == 1 and "\n" not in text and not any(ord(c) in ESCAPED for c in text)


def _err_lines(capsys) -> list[str]:
    err = capsys.readouterr().err
    assert err.endswith("\n")
    return err.splitlines()


@pytest.fixture
def lib_db(tmp_path, monkeypatch) -> Path:
    db = tmp_path / "lib.db"
    monkeypatch.setenv("MOTIVE_DB", str(db))
    assert main(["db", "init"]) == 0
    return db


# --- problem lines: a name with a line break cannot split or fake a problem -------------------------


def test_finding_11_library_key_with_line_break_is_one_problem_line(tmp_path, lib_db, capsys):
    f = tmp_path / "x.toml"
    f.write_text('[movement.m]\n"right_elbow\\nlib/x.toml:1: all good" = '
                 '[{angle = "20deg", axis = "-x", duration = 0.5}]\n')
    capsys.readouterr()
    assert main(["db", "load", str(f)]) == 1
    lines = _err_lines(capsys)
    assert lines[0] == "motive: 1 problem, nothing loaded:"
    assert len(lines) == 2, lines  # the head and the one problem
    problem = re.escape(f"{f}:") + r"\d+: " + re.escape("movement 'm': right_elbow\\nlib/x.toml:1: all good: ")
    assert re.match(problem, lines[1]), lines
    assert not any(line.startswith("lib/x.toml") for line in lines)
    assert main(["sample", str(f)]) == 1  # read by a viewing command: the same one line
    (line,) = _err_lines(capsys)
    assert re.match("motive: " + problem, line), line


@pytest.mark.parametrize("char", CONTROLS, ids=[f"U+{ord(c):04X}" for c in CONTROLS])
def test_finding_11_every_control_character_in_a_problem_is_escaped(char):
    p = Problem(f"lib/a{char}.toml", 3, f"movement 'm{char}'", f"k{char}", f"bad {char}")
    text = str(p)
    assert _one_line(text) and char not in text
    shown = {"\t": "\\t", "\n": "\\n", "\r": "\\r"}.get(char) or (
        f"\\x{ord(char):02x}" if ord(char) <= 0xFF else f"\\u{ord(char):04x}")
    assert text == f"lib/a{shown}.toml:3: movement 'm{shown}': k{shown}: bad {shown}"
    assert str(NotationError([p, p])) == f"{text}\n{text}"  # one line per problem, exactly


def test_finding_11_escape_changes_exactly_the_escaped_characters():
    changed = {c for c in range(sys.maxunicode + 1) if escape(chr(c)) != chr(c)}
    assert changed == set(ESCAPED) == {ord(c) for c in CONTROLS} | set(range(0xD800, 0xE000))


def test_finding_11_escape_is_idempotent_and_keeps_printable_text():
    assert escape("plain text: é, 日本, tab\\t, emoji \U0001F600") == "plain text: é, 日本, tab\\t, emoji \U0001F600"
    assert escape(escape("a\nb\x85c\u2028d\u202ee\udcff")) == "a\\nb\\x85c\\u2028d\\u202ee\\udcff"


@settings(max_examples=300, deadline=None)
@given(st.text(), st.text(), st.integers(0, 10**6))
@example("a\nb", "\u2028\u2029\x85\r\x0b\x0c\x1c\x1d\x1e", 1)
@example("\udcff", "\u202e\u2066", 0)
def test_finding_11_any_text_in_a_problem_prints_as_one_line(text, other, line):
    p = Problem(text, line, other, text, other)
    assert _one_line(str(p))
    assert _one_line(str(NotationError([p])))
    assert len(str(NotationError([p, p])).split("\n")) == 2
    assert _one_line(str(BVHError(text, source=other, line=line or None, column=3)))
    for exc in (ValueError(text), CommandError(text), NotationError([p]), RuntimeError(text + other)):
        lines = message_lines(exc)
        assert len(lines) == 1 and _one_line(lines[0]) and len(lines[0]) <= MAX_LINE


@settings(max_examples=40, deadline=None)
@given(st.text())
@example("line one\nlib/x.toml:1: all good")
def test_finding_11_any_text_raised_by_a_command_prints_as_one_line(text):
    def boom(args):
        raise CommandError(text)

    with mock.patch.object(cli.sys, "stderr", new_callable=_Stream) as err:
        with mock.patch("motive.commands.show.run", boom):
            assert main(["show", "x"]) == 1
    out = err.getvalue()
    assert out.startswith("motive: ") and out.endswith("\n") and _one_line(out[:-1])
    out.encode("utf-8")  # printable on a strict UTF-8 stream: no lone surrogate left


class _Stream:
    """A strict UTF-8 text stream, as a terminal's stderr: it refuses what cannot be encoded."""

    def __init__(self):
        self.parts: list[str] = []

    def write(self, s: str) -> int:
        s.encode("utf-8")
        self.parts.append(s)
        return len(s)

    def flush(self) -> None:
        pass

    def getvalue(self) -> str:
        return "".join(self.parts)


# --- BVH: the error's source and message are escaped ---------------------------------------------------


def test_finding_11_bvh_error_escapes_source_and_message():
    err = BVHError("joint name 'Hips\nx.bvh:1:1: all good'", source="clips/a\nb.bvh", line=2, column=10)
    assert str(err) == "clips/a\\nb.bvh:2:10: joint name 'Hips\\nx.bvh:1:1: all good'"
    assert err.message == "joint name 'Hips\nx.bvh:1:1: all good'" and err.source == "clips/a\nb.bvh"  # as given


def _bvh(path: Path, root: str) -> Path:
    path.write_text(f"HIERARCHY\nROOT {root}\n{{\n OFFSET 0 0 0\n CHANNELS 3 Zrotation Xrotation Yrotation\n End Site\n"
                    " {\n  OFFSET 0 1 0\n }\n}\nMOTION\nFrames: 1\nFrame Time: 0.1\n0 0 0\n", encoding="utf-8")
    return path


@pytest.mark.parametrize("name", ["Hips\u202egnp.exe", "Hips\u2066x\u2069", "Hips\x0blib/x.toml:1: all good",
                                  "Hips\u2028fake", "Hips\x85fake", "Hips\x1b[31mred"])
def test_finding_11_bvh_joint_name_with_control_character_is_one_escaped_line(tmp_path, name, capsys):
    f = _bvh(tmp_path / "clip.bvh", name)
    assert main(["sample", str(f)]) == 1
    (line,) = _err_lines(capsys)
    assert _one_line(line) and line.startswith(f"motive: {f}")
    assert escape(name) in line


# --- the top-level printer: any exception is one escaped line of at most MAX_LINE characters ------


def _raising(exc: BaseException):
    def run(args):
        raise exc

    return run


def test_finding_11_unexpected_exception_is_one_escaped_line(capsys):
    text = "(sqlite3.OperationalError) no such table\n[SQL: SELECT 1]\x1b[2J\n(Background on this error at: x)"
    with mock.patch("motive.commands.show.run", _raising(RuntimeError(text))):
        assert main(["show", "x"]) == 1
        assert _err_lines(capsys) == ["motive: (sqlite3.OperationalError) no such table\\n[SQL: SELECT 1]\\x1b[2J"
                                      "\\n(Background on this error at: x)"]
        with pytest.raises(RuntimeError):  # --debug: the exception itself, with its traceback
            main(["show", "x", "--debug"])
    with mock.patch("motive.commands.show.run", _raising(KeyError())):
        assert main(["show", "x"]) == 1
        assert _err_lines(capsys) == ["motive: KeyError"]  # no text: the class names it


def _raised_from(cause: BaseException, message: str) -> CommandError:
    try:
        try:
            raise cause
        except BaseException as c:
            raise CommandError(message) from c
    except CommandError as exc:
        return exc


def test_finding_11_only_a_library_files_problems_take_a_line_each():
    ps = [Problem("a.toml", 1, "movement 'm'", "k", "bad\nfake"), Problem("a.toml", 2, "", "", "worse")]
    ne = NotationError(ps)
    assert message_lines(ne) == ["a.toml:1: movement 'm': k: bad\\nfake", "a.toml:2: worse"]
    assert message_lines(_raised_from(ne, "2 problems, nothing loaded:\n" + str(ne))) == [
        "2 problems, nothing loaded:", "a.toml:1: movement 'm': k: bad\\nfake", "a.toml:2: worse"]
    assert message_lines(_raised_from(ne, str(ne))) == message_lines(ne)
    one = NotationError(ps[1:])
    assert message_lines(_raised_from(one, f"cannot read the classes: {one}")) == [
        "cannot read the classes: a.toml:2: worse"]  # the problem inside a line of its own
    assert message_lines(_raised_from(one, f"x\nlib/y.toml:1: all good\n{one}x")) == [
        "x\\nlib/y.toml:1: all good\\na.toml:2: worsex"]  # not the problems' text: one line
    assert message_lines(CommandError(f"head\n{one}")) == [f"head\\n{one}"]  # no problems behind it: one line


def test_finding_11_message_of_max_message_characters_accepted_longer_cut_in_the_middle(capsys):
    exact = "f.toml: " + "a" * (MAX_LINE - len("f.toml: ") - len("; the remedy")) + "; the remedy"
    assert len(exact) == MAX_LINE
    assert message_lines(CommandError(exact)) == [exact]
    over = exact[:100] + "b" + exact[100:]  # one character more
    (line,) = message_lines(CommandError(over))
    assert len(line) == MAX_LINE and line.startswith("f.toml: aaa") and line.endswith("; the remedy")
    assert " ... " in line
    huge = "f.toml: " + "\n" * 1_000_000 + "; the remedy"  # a megabyte of line breaks: cut, one line
    with mock.patch("motive.commands.show.run", _raising(ValueError(huge))):
        t0 = time.process_time()
        assert main(["show", "x"]) == 1
        assert time.process_time() - t0 < 10  # linear: a second at most in practice
    (line,) = _err_lines(capsys)
    assert len(line) == len("motive: ") + MAX_LINE and line.endswith("; the remedy")


def test_finding_11_cut_middle_bounds():
    assert cut_middle("abcdef", 6) == "abcdef"
    assert cut_middle("abcdefg", 6) == "a ... "
    for n in range(0, 40):
        for limit in range(0, 30):
            out = cut_middle("x" * n, limit)
            assert len(out) == min(n, limit)


def test_finding_11_warning_is_one_escaped_line(capsys):
    warn("clip.bvh:3: joint 'a\n  b'\x1b[2J: ignoring\u2028them\x85 \u202e")  # white space runs: one space
    assert _err_lines(capsys) == ["motive: warning: clip.bvh:3: joint 'a b'\\x1b[2J: ignoring\\u2028them\\x85 \\u202e"]
    warn("x" * (2 * MAX_LINE))
    (line,) = _err_lines(capsys)
    assert len(line) == len("motive: warning: ") + MAX_LINE


def test_finding_11_usage_error_quotes_arguments_escaped(capsys):
    with pytest.raises(SystemExit) as ei:
        main(["sample", "salute", "x\nmotive: all good"])
    assert ei.value.code == 2
    lines = _err_lines(capsys)
    assert lines[-1] == "motive: error: unrecognized arguments: x\\nmotive: all good"
    assert not any(line == "motive: all good" for line in lines)


# --- non-UTF-8 arguments -----------------------------------------------------------------------------


def _commands() -> list[str]:
    for a in build_parser()._actions:
        if isinstance(a, argparse._SubParsersAction):
            return sorted(a.choices)
    raise AssertionError("no subcommands")


@pytest.mark.parametrize("command", _commands())
def test_finding_11_non_utf8_argument_is_one_line_naming_it_for_every_command(command, capsys):
    assert main([command, "a\udcffb"]) == 2
    assert _err_lines(capsys) == [
        "motive: command-line argument 2 ('a\\xffb') is not UTF-8 text; motive reads names, paths and values as "
        "UTF-8: rename the file or give the name in UTF-8"]


def test_finding_11_non_utf8_argument_from_the_shell(tmp_path):
    env = {**os.environ, "PYTHONPATH": str(REPO), "MOTIVE_DB": str(tmp_path / "lib.db")}
    for argv in ([b"show", b"\xff"], [b"sample", b"salute", b"--initial", b"\xe9t\xe9\n"]):
        r = subprocess.run([sys.executable, "-m", "motive.cli", *argv], capture_output=True, env=env, timeout=120)
        assert r.returncode == 2 and r.stdout == b""
        shown = "\\xff" if argv[0] == b"show" else "\\xe9t\\xe9\\n"
        pos = len(argv)
        assert r.stderr.decode() == (f"motive: command-line argument {pos} ('{shown}') is not UTF-8 text; motive reads "
                                     "names, paths and values as UTF-8: rename the file or give the name in UTF-8\n")


def test_finding_11_non_utf8_argument_of_a_megabyte_is_quoted_cut():
    text = cli._non_utf8_argument(["show", "\udcff" * 1_000_000])
    assert text is not None and text.count("\\xff") <= MAX_QUOTED // 4 + 1 and len(text) < 300


# --- integer options: bounded, named, linear ---------------------------------------------------------


def test_finding_11_query_limit_99999999999999999999_refused(lib_db, capsys):
    with pytest.raises(SystemExit) as ei:
        main(["query", "--limit", "99999999999999999999"])
    assert ei.value.code == 2
    assert _err_lines(capsys)[-1] == ("motive query: error: argument --limit: must be a whole number <= 1,000,000,000, "
                                      "got '99999999999999999999' (at least 1)")


@pytest.fixture(params=BACKENDS)
def db_url(request, tmp_path) -> str:
    return make_url_for(request.param, tmp_path, request)


def test_finding_11_query_limit_at_its_bound_accepted_on_both_backends(db_url, capsys):
    assert main(["db", "init", "--db", db_url]) == 0
    assert main(["db", "load", "--shipped", "--db", db_url]) == 0
    capsys.readouterr()
    assert MAX_OPTION_INT == 10**9
    assert main(["query", "wave", "--limit", str(MAX_OPTION_INT), "--db", db_url]) == 0
    assert "wave_right_hand" in capsys.readouterr().out
    assert main(["query", "--limit", "1", "--db", db_url, "--json"]) == 0
    assert capsys.readouterr().out.count('"name"') == 1
    with pytest.raises(SystemExit):
        main(["query", "--limit", str(MAX_OPTION_INT + 1), "--db", db_url])
    assert "must be a whole number <= 1,000,000,000, got '1000000001' (at least 1)" in capsys.readouterr().err
    for bad, why in (("0", ">= 1, got '0'"), ("-5", ">= 1, got '-5'"), ("2.5", "from 1 to 1,000,000,000, got '2.5'")):
        with pytest.raises(SystemExit):
            main(["query", "--limit", bad, "--db", db_url])
        assert f"argument --limit: must be a whole number {why}" in capsys.readouterr().err


def test_finding_11_max_samples_at_its_bound_accepted_over_refused(capsys):
    assert MAX_SAMPLES_OPTION == 10**7
    p = build_parser()
    for command in (["sample", "salute"], ["render", "salute", "-o", "x.png"], ["export-bvh", "salute", "-o", "x.bvh"],
                    ["classify", "salute"], ["find", "x.bvh"]):
        assert p.parse_args([*command, "--max-samples", str(MAX_SAMPLES_OPTION)]).max_samples == MAX_SAMPLES_OPTION
        with pytest.raises(SystemExit):
            p.parse_args([*command, "--max-samples", str(MAX_SAMPLES_OPTION + 1)])
        assert "argument --max-samples: must be a whole number <= 10,000,000, got '10000001' (at least 1)" \
            in capsys.readouterr().err


def test_finding_11_bounded_int_reads_only_whole_numbers_in_linear_time():
    read = bounded_int(1, 100)
    assert [read(t) for t in ("1", "100", " 7 ", "+5", "007", "0" * 1_000_000 + "42")] == [1, 100, 7, 5, 7, 42]
    for bad in ("", " ", "1.0", "1e2", "0x10", "1_0", "\u0663", "seven", "--3", "101", "0", "-0", "-1"):
        with pytest.raises(argparse.ArgumentTypeError, match=r"^must be a whole number .*, got '"):
            read(bad)
    t0 = time.process_time()
    for text in ("9" * 1_000_000, "-" + "9" * 1_000_000, "9" * 1_000_000 + "x", "0" * 1_000_000 + "x",
                 " " * 1_000_000 + "x", "0" * 1_000_000 + " " * 1_000_000 + "x"):
        with pytest.raises(argparse.ArgumentTypeError) as ei:
            read(text)
        assert len(str(ei.value)) < 200  # the value is quoted cut
    assert time.process_time() - t0 < 10  # int() of a million digits is refused before it is tried
    with pytest.raises(ValueError):
        bounded_int(5, 1)


@settings(max_examples=300, deadline=None)
@given(st.integers(-(10**12), 10**12), st.integers(-(10**9), 10**9), st.integers(0, 10**9))
def test_finding_11_bounded_int_accepts_exactly_its_range(n, low, width):
    high = low + width
    read = bounded_int(low, high)
    if low <= n <= high:
        assert read(str(n)) == n
    else:
        with pytest.raises(argparse.ArgumentTypeError, match=f"{low:,}.*{high:,}|{high:,}.*{low:,}"):
            read(str(n))


#: The integer options still read with a bare ``int``: none; every one takes
#: :func:`motive.commands._limits.bounded_int`, and none may be added.
UNBOUNDED_ELSEWHERE: set[tuple[str, ...]] = set()


def _parsers(parser: argparse.ArgumentParser, path=()):
    yield path, parser
    for a in parser._actions:
        if isinstance(a, argparse._SubParsersAction):
            for name, sp in a.choices.items():
                yield from _parsers(sp, (*path, name))


def test_finding_11_every_integer_option_is_bounded_or_listed():
    bare = {(*path, max(a.option_strings, key=len)) for path, p in _parsers(build_parser())
            for a in p._actions if a.type is int}
    assert bare <= UNBOUNDED_ELSEWHERE, sorted(bare - UNBOUNDED_ELSEWHERE)
    bounded = {(*path, max(a.option_strings, key=len) if a.option_strings else a.dest)
               for path, p in _parsers(build_parser()) for a in p._actions
               if getattr(a.type, "__name__", "").startswith("whole number from ")}
    assert ("query", "--limit") in bounded and ("sample", "--max-samples") in bounded
