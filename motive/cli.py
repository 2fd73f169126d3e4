"""The ``motive`` command.

Subcommands live in :mod:`motive.commands`: every module there defines
``register(subparsers)``, which adds its parsers and sets ``func`` on each to a
callable ``func(args) -> int | None``. This module only assembles them, runs
the chosen one and turns errors into a one-line message (a traceback only with
``--debug``).

What the command prints about an error is one ``motive: ...`` line
(:func:`message_lines`): its text with every control character escaped
(:func:`motive._text.escape`) and at most :data:`MAX_LINE` characters long;
only a library file's problems take one line each. A command-line argument
that is not UTF-8 text is refused, by position, before any command runs.

Every subcommand accepts ``--json`` (machine-readable output on stdout) and
``--debug``, before or after the subcommand's name; so does every command that
reads a library with ``--db URL`` (:data:`GLOBAL_DB_DEST`). A command with
``--db`` that is not given one takes ``$MOTIVE_DB`` as if it were given
(:func:`_apply_db_defaults`): a database it names must exist, as one ``--db``
names must, and errors about it say it came from ``$MOTIVE_DB``. Help texts are printed as
plain text (reStructuredText markup in descriptions is removed).
"""

from __future__ import annotations

import argparse
import importlib
import json
import pkgutil
import re
import sys
import warnings
from typing import Any, NoReturn, Sequence

from ._text import MAX_QUOTED, cut_middle, did_you_mean, escape

__all__ = ["main", "build_parser", "CommandError", "emit", "needs_subcommand", "warn", "note", "message_lines",
           "MAX_LINE", "did_you_mean", "LIBRARY_RULE", "print_notes"]

#: Longest line the command prints about an error or warning, in characters
#: (after escaping): 2,000. motive's own messages stay well below it (a body's
#: whole joint list and a few hundred characters of path and remedy); text past
#: it comes from a value the input supplied (a megabyte-long name or a database
#: driver's statement dump) and is cut in the middle, keeping the start, which
#: names the file, and the end, which gives the remedy.
MAX_LINE = 2000


#: Where the top-level parser keeps a ``--db`` given before the command's name
#: (``motive --db X list``); :func:`main` moves it to the command's own ``db``.
GLOBAL_DB_DEST = "global_db"

#: Where :func:`main` notes that a command's ``db`` came from ``$MOTIVE_DB``.
DB_ORIGIN_DEST = "db_origin"


class CommandError(Exception):
    """A user-facing failure: printed as ``motive: <message>`` with exit status ``code``."""

    def __init__(self, message: str, code: int = 1):
        super().__init__(message)
        self.code = code


def common_options(*, suppress: bool = True) -> argparse.ArgumentParser:
    """Options every command takes (``--json``, ``--debug``), before or after the subcommand.

    The subcommands' copies default to *absent* (``argparse.SUPPRESS``), so
    ``motive --json db info`` keeps the value the top-level parser set
    instead of a subcommand resetting it to ``False``.
    """
    default = argparse.SUPPRESS if suppress else False
    p = argparse.ArgumentParser(add_help=False)
    p.add_argument("--json", action="store_true", default=default, help="print machine-readable JSON on stdout")
    p.add_argument("--debug", action="store_true", default=default, help="show a traceback on error")
    return p


_ROLE = re.compile(r":(?:[a-z]+:)?[a-z]+:`~?([^`<]+?)(?:\s*<[^>]*>)?`")
_LITERAL = re.compile(r"``([^`]+)``")
_TICKED = re.compile(r"(?<![`\w])`([^`]+)`(?![`\w])")


def plain(text: str) -> str:
    """Help text without reStructuredText markup: ``:func:`x``` and ````x```` become ``x``, ```x``` becomes ``'x'``."""
    return _TICKED.sub(r"'\1'", _LITERAL.sub(r"\1", _ROLE.sub(r"\1", text)))


class _PlainFormatter(argparse.HelpFormatter):
    """Formats descriptions and option help as plain text (docstrings may be reST)."""

    def _format_text(self, text: str) -> str:
        return super()._format_text(plain(text))

    def _expand_help(self, action: argparse.Action) -> str:
        return plain(super()._expand_help(action))


class _Parser(argparse.ArgumentParser):
    """``ArgumentParser`` with plain help; subcommand parsers inherit it through ``add_subparsers``.

    Its usage errors quote the arguments escaped, on one line (``unrecognized
    arguments: x\\nfake line``).
    """

    def __init__(self, *args: Any, **kwargs: Any):
        kwargs.setdefault("formatter_class", _PlainFormatter)
        super().__init__(*args, **kwargs)

    def error(self, message: str) -> NoReturn:
        """Usage and ``PROG: error: MESSAGE`` on stderr, the message one escaped line; exit status 2."""
        self.print_usage(sys.stderr)
        self.exit(2, f"{self.prog}: error: {cut_middle(escape(message), MAX_LINE)}\n")


def emit(args: argparse.Namespace, data: Any, text: str | None = None) -> None:
    """Print ``data`` as JSON when ``--json`` was given, else ``text`` (or ``data``); the run's notes first, on stderr."""
    print_notes()
    if getattr(args, "json", False):
        json.dump(data, sys.stdout, indent=2, default=_json_default)
        sys.stdout.write("\n")
    else:
        print(text if text is not None else data)


_warned: set[str] = set()  # the warnings this run has printed
_SPACES = re.compile(r"[ \t\n\r\v\f]+")


def warn(message: str) -> None:
    """Print ``motive: warning: <message>`` on stderr, on one line, once per run.

    Runs of ASCII white space (a message's own line breaks and indents)
    become one space, every other control character is escaped
    (:func:`motive._text.escape`), and the line is cut to :data:`MAX_LINE`
    characters.

    The one way a command warns: motive's own Python warnings (a lenient
    BVH read's :class:`~motive.mocap.BVHWarning`) that reach :func:`main` come
    here too, so the same note is not printed twice, nor as a Python warning
    with a file name and line of motive's source.
    """
    line = cut_middle(escape(_SPACES.sub(" ", str(message)).strip(" ")), MAX_LINE)
    if line not in _warned:
        _warned.add(line)
        print(f"motive: warning: {line}", file=sys.stderr)


_notes: list[str] = []  # notes waiting for the command's result (:func:`note`)


def note(message: str) -> None:
    """Say ``motive: note: <message>`` on stderr, on one line, once per run, with the command's result.

    What a command says about how it works that is not a warning: which
    library it reads (:data:`motive.commands._dbopts.SHIPPED_NOTE`). It is
    printed when the command gives its result (:func:`emit`, or when it
    returns), not when it fails: an error stays the one line
    :func:`main` prints.
    """
    line = cut_middle(escape(_SPACES.sub(" ", str(message)).strip(" ")), MAX_LINE)
    if line not in _notes:
        _notes.append(line)


def print_notes() -> None:
    """Print the notes :func:`note` has kept, once."""
    for line in _notes:
        if "note: " + line not in _warned:
            _warned.add("note: " + line)
            print(f"motive: note: {line}", file=sys.stderr)


def _motive_warnings_as_lines(previous: Any) -> Any:
    """A ``warnings.showwarning`` that prints motive's own warnings with :func:`warn` and passes others to ``previous``."""

    def show(message: Any, category: type[Warning], filename: str, lineno: int, file: Any = None,
             line: str | None = None) -> None:
        if category.__module__.split(".")[0] == "motive":
            warn(str(message))
        else:
            previous(message, category, filename, lineno, file, line)

    return show


def needs_subcommand(parser: argparse.ArgumentParser, noun: str) -> Any:
    """The ``func`` of a command that only groups others (``motive db``): usage on stderr, exit status 2.

    ``noun`` names what is missing (``"an action"``), as ``motive`` alone says
    ``name a command``.
    """

    def run(args: argparse.Namespace) -> int:
        parser.print_usage(sys.stderr)
        print(f"{parser.prog}: name {noun}; '{parser.prog} --help' lists them", file=sys.stderr)
        return 2

    run.groups_commands = True  # type: ignore[attr-defined]  # (motive --db X db: the missing action is the error)
    return run


def _json_default(o: Any) -> Any:
    try:
        import numpy as np

        if isinstance(o, np.ndarray):
            return o.tolist()
        if isinstance(o, np.generic):
            return o.item()
    except ImportError:  # pragma: no cover
        pass
    if hasattr(o, "to_dict"):
        return o.to_dict()
    raise TypeError(f"cannot encode {type(o).__name__} as JSON")


#: Which library a command reads, as ``motive --help`` states it (docs/store.md says the same at more length).
LIBRARY_RULE = ("Which library: a command reads one library, --db URL if given, else $MOTIVE_DB, else library.db in "
                "the user data folder ($XDG_DATA_HOME/motive on Linux). A library named by --db or $MOTIVE_DB must "
                "exist. Until the default one does, reading commands read the shipped library files instead and say "
                "so in a note on stderr. Only 'motive db init' (an empty library) and 'motive db load' (e.g. "
                "--shipped) create a library; 'import --store' and 'batch ... --store' add to an existing one. The "
                "reference examples salute, flagging_wave and listing_3_2 are known by name in every library.")


def build_parser() -> argparse.ArgumentParser:
    """The ``motive`` parser with every subcommand of :mod:`motive.commands`."""
    parser = _Parser(
        prog="motive",
        description="Represent, store, classify and view articulated human movement. "
                    "'motive COMMAND --help' describes each command; --json, --debug and --db go before or after it.",
        epilog=LIBRARY_RULE,
        parents=[common_options(suppress=False)],
    )
    from . import __version__

    parser.add_argument("--version", action="version", version=f"motive {__version__}")
    parser.add_argument("--db", metavar="URL", dest=GLOBAL_DB_DEST, default=None,
                        help="library database, for the commands that read one (the same as after the command's name)")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    from . import commands

    for info in sorted(pkgutil.iter_modules(commands.__path__), key=lambda m: m.name):
        if info.name.startswith("_"):
            continue
        module = importlib.import_module(f"{commands.__name__}.{info.name}")
        module.register(sub, common_options())
    return parser


def _text_of(exc: BaseException) -> str:
    try:
        return str(exc) or type(exc).__name__
    except Exception:  # an exception whose __str__ fails: its class names it
        return type(exc).__name__


def _problem_lines(exc: BaseException, text: str) -> list[str] | None:
    """The lines of a library file's problems ``exc`` carries, or ``None``.

    A :class:`~motive.notation.NotationError` (anything with a ``problems``
    list) is one line per problem; so is a :class:`CommandError` raised from
    one whose text is the problems' text, or ends with a line break and the
    problems' text (``"2 problems, nothing loaded:\\n" + str(error)``), after
    its own first line.
    """
    for found in (exc, exc.__cause__, exc.__context__):
        problems = getattr(found, "problems", None)
        if found is None or not isinstance(problems, list) or not problems:
            continue
        joined = _text_of(found)
        if found is exc or text == joined:
            head = ""
        elif text.endswith("\n" + joined):
            head = text[: len(text) - len(joined) - 1]
        else:  # the problems' text inside a line of its own ("cannot read the classes: ..."): one line
            continue
        return ([head] if head else []) + [_text_of(p) for p in problems]
    return None


def message_lines(exc: BaseException) -> list[str]:
    """What the command prints about ``exc``: escaped lines of at most :data:`MAX_LINE` characters.

    One line for every exception, with its text's control characters
    (line breaks included) written as escapes (:func:`motive._text.escape`);
    only a library file's problems (:func:`_problem_lines`) take one line
    each. A text longer than :data:`MAX_LINE` is cut in the middle.
    """
    text = _text_of(exc)
    lines = _problem_lines(exc, text) or [text]
    return [cut_middle(escape(line), MAX_LINE) for line in lines]


_NOT_UTF8 = re.compile("[\ud800-\udfff]")  # what Python makes of bytes that are not UTF-8 in sys.argv


def _non_utf8_argument(argv: Sequence[str]) -> str | None:
    """The one-line refusal of the first argument that is not UTF-8 text (a lone surrogate in it), or ``None``."""
    for i, arg in enumerate(argv, 1):
        if isinstance(arg, str) and _NOT_UTF8.search(arg):
            try:  # the bytes as given: \xff, not the surrogate \udcff standing for it
                shown = arg.encode("utf-8", "surrogateescape").decode("utf-8", "backslashreplace")
            except UnicodeEncodeError:  # a surrogate no byte stands for (given from Python)
                shown = arg
            quoted = cut_middle(escape(shown), MAX_QUOTED)
            return (f"command-line argument {i} ('{quoted}') is not UTF-8 text; motive reads names, paths and values "
                    "as UTF-8: rename the file or give the name in UTF-8")
    return None


def _apply_db_defaults(parser: argparse.ArgumentParser, args: argparse.Namespace) -> None:
    """Give the command a ``--db`` from before its name, else ``$MOTIVE_DB``; a usage error for one it does not take.

    A ``--db`` after the command's name wins over one before it. A command
    that reads a library and is given neither takes ``$MOTIVE_DB`` (when set)
    as its ``--db``, so a missing database it names is an error, never a
    silent fall-back to the shipped library; :data:`DB_ORIGIN_DEST` records it.
    """
    import os  # noqa: PLC0415

    given = getattr(args, GLOBAL_DB_DEST, None)
    if hasattr(args, GLOBAL_DB_DEST):
        delattr(args, GLOBAL_DB_DEST)
    takes_db = hasattr(args, "db")
    if given is not None:
        if not takes_db:
            if getattr(getattr(args, "func", None), "groups_commands", False):
                return  # (motive --db X db: naming no action is the error, which the command prints)
            parser.error(f"--db: 'motive {getattr(args, 'command', None) or ''}' reads no library database")
        if args.db is None:
            args.db = given
    env = os.environ.get("MOTIVE_DB")
    if takes_db and args.db is None and env:
        args.db = env
        setattr(args, DB_ORIGIN_DEST, "$MOTIVE_DB")


def _from_env_db(args: argparse.Namespace | None, line: str) -> str:
    """``line`` with ``$MOTIVE_DB: `` in front when it is about the database ``$MOTIVE_DB`` gave the command."""
    if args is None or getattr(args, DB_ORIGIN_DEST, None) is None or "$MOTIVE_DB" in line:
        return line
    db = str(getattr(args, "db", "") or "")
    forms = {db, db.split("://", 1)[-1].lstrip("/")} - {""}
    if any(f in line for f in forms):
        return f"$MOTIVE_DB: {line}"
    return line


def main(argv: Sequence[str] | None = None) -> int:
    """Run the ``motive`` command on ``argv`` (default ``sys.argv[1:]``); the exit status.

    Every error is printed as one ``motive: ...`` line on stderr
    (:func:`message_lines`), with status 1 (a :class:`CommandError`'s ``code``)
    or 2 for a usage error; ``--debug`` raises it instead, with its traceback.
    """
    argv = list(sys.argv[1:] if argv is None else argv)
    refused = _non_utf8_argument(argv)
    if refused:
        print(f"motive: {refused}", file=sys.stderr)
        return 2
    args: argparse.Namespace | None = None
    _warned.clear()
    _notes.clear()
    try:
        parser = build_parser()
        args = parser.parse_args(argv)  # a usage error exits with status 2 (SystemExit passes)
        if not getattr(args, "func", None):
            parser.print_usage(sys.stderr)
            print("motive: name a command; 'motive --help' lists them", file=sys.stderr)
            return 2
        _apply_db_defaults(parser, args)
        with warnings.catch_warnings():
            if not getattr(args, "debug", False):  # numpy's "overflow encountered in ..." would print above the one-line error
                warnings.filterwarnings("ignore", message=r".*encountered in ", category=RuntimeWarning)
                warnings.showwarning = _motive_warnings_as_lines(warnings.showwarning)  # restored when the block ends
            rc = args.func(args)
        print_notes()  # a command that printed its result without emit()
        return int(rc or 0)
    except KeyboardInterrupt:
        print("motive: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        return 0
    except Exception as exc:  # one line unless --debug
        if getattr(args, "debug", False) if args is not None else "--debug" in argv:
            raise
        code = getattr(exc, "code", 1) if isinstance(exc, CommandError) else 1
        lines = message_lines(exc)
        lines[0] = _from_env_db(args, lines[0])
        print("motive: " + "\n".join(lines), file=sys.stderr)
        return code


if __name__ == "__main__":  # pragma: no cover
    # ``python -m motive.cli``: run the motive.cli the commands import, not this second copy of it
    # (else its warn() and CommandError are not the ones the commands use)
    from motive.cli import main as _main

    sys.exit(_main())
