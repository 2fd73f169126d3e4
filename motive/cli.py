"""The ``motive`` command.

Subcommands live in :mod:`motive.commands`: every module there defines
``register(subparsers)``, which adds its parsers and sets ``func`` on each to a
callable ``func(args) -> int | None``. This module only assembles them, runs
the chosen one and turns errors into a one-line message (a traceback only with
``--debug``).

Every subcommand accepts ``--json`` (machine-readable output on stdout) and
``--debug``, before or after the subcommand's name. Help texts are printed as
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
from typing import Any, Sequence

__all__ = ["main", "build_parser", "CommandError", "emit", "needs_subcommand", "warn"]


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
    """``ArgumentParser`` with plain help; subcommand parsers inherit it through ``add_subparsers``."""

    def __init__(self, *args: Any, **kwargs: Any):
        kwargs.setdefault("formatter_class", _PlainFormatter)
        super().__init__(*args, **kwargs)


def emit(args: argparse.Namespace, data: Any, text: str | None = None) -> None:
    """Print ``data`` as JSON when ``--json`` was given, else ``text`` (or ``data``)."""
    if getattr(args, "json", False):
        json.dump(data, sys.stdout, indent=2, default=_json_default)
        sys.stdout.write("\n")
    else:
        print(text if text is not None else data)


_warned: set[str] = set()  # the warnings this run has printed


def warn(message: str) -> None:
    """Print ``motive: warning: <message>`` on stderr, on one line, once per run.

    The one way a command warns: motive's own Python warnings (a lenient
    BVH read's :class:`~motive.mocap.BVHWarning`) that reach :func:`main` come
    here too, so the same note is not printed twice, nor as a Python warning
    with a file name and line of motive's source.
    """
    line = " ".join(str(message).split())
    if line not in _warned:
        _warned.add(line)
        print(f"motive: warning: {line}", file=sys.stderr)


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


def build_parser() -> argparse.ArgumentParser:
    """The ``motive`` parser with every subcommand of :mod:`motive.commands`."""
    parser = _Parser(
        prog="motive",
        description="Represent, store, classify and view articulated human movement. "
                    "'motive COMMAND --help' describes each command; --json and --debug go before or after it.",
        parents=[common_options(suppress=False)],
    )
    from . import __version__

    parser.add_argument("--version", action="version", version=f"motive {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    from . import commands

    for info in sorted(pkgutil.iter_modules(commands.__path__), key=lambda m: m.name):
        if info.name.startswith("_"):
            continue
        module = importlib.import_module(f"{commands.__name__}.{info.name}")
        module.register(sub, common_options())
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_usage(sys.stderr)
        print("motive: name a command; 'motive --help' lists them", file=sys.stderr)
        return 2
    _warned.clear()
    try:
        with warnings.catch_warnings():
            if not getattr(args, "debug", False):  # numpy's "overflow encountered in ..." would print above the one-line error
                warnings.filterwarnings("ignore", message=r".*encountered in ", category=RuntimeWarning)
                warnings.showwarning = _motive_warnings_as_lines(warnings.showwarning)  # restored when the block ends
            rc = args.func(args)
        return int(rc or 0)
    except KeyboardInterrupt:
        print("motive: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        return 0
    except Exception as exc:  # one line unless --debug
        if getattr(args, "debug", False):
            raise
        code = getattr(exc, "code", 1) if isinstance(exc, CommandError) else 1
        msg = str(exc) or type(exc).__name__
        print(f"motive: {msg.splitlines()[0] if len(msg.splitlines()) == 1 else msg}", file=sys.stderr)
        return code


if __name__ == "__main__":  # pragma: no cover
    # ``python -m motive.cli``: run the motive.cli the commands import, not this second copy of it
    # (else its warn() and CommandError are not the ones the commands use)
    from motive.cli import main as _main

    sys.exit(_main())
