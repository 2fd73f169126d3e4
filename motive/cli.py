"""The ``motive`` command.

Subcommands live in :mod:`motive.commands`: every module there defines
``register(subparsers)``, which adds its parsers and sets ``func`` on each to a
callable ``func(args) -> int | None``. This module only assembles them, runs
the chosen one and turns errors into a one-line message (a traceback only with
``--debug``).

Every subcommand accepts ``--json`` (machine-readable output on stdout) and
``--debug``.
"""

from __future__ import annotations

import argparse
import importlib
import json
import pkgutil
import sys
import warnings
from typing import Any, Sequence

__all__ = ["main", "build_parser", "CommandError", "emit"]


class CommandError(Exception):
    """A user-facing failure: printed as ``motive: <message>`` with exit status ``code``."""

    def __init__(self, message: str, code: int = 1):
        super().__init__(message)
        self.code = code


def common_options() -> argparse.ArgumentParser:
    """Options every subcommand takes (``--json``, ``--debug``)."""
    p = argparse.ArgumentParser(add_help=False)
    p.add_argument("--json", action="store_true", help="print machine-readable JSON on stdout")
    p.add_argument("--debug", action="store_true", help="show a traceback on error")
    return p


def emit(args: argparse.Namespace, data: Any, text: str | None = None) -> None:
    """Print ``data`` as JSON when ``--json`` was given, else ``text`` (or ``data``)."""
    if getattr(args, "json", False):
        json.dump(data, sys.stdout, indent=2, default=_json_default)
        sys.stdout.write("\n")
    else:
        print(text if text is not None else data)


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
    parser = argparse.ArgumentParser(
        prog="motive",
        description="Represent, store, classify and view articulated human movement.",
        parents=[common_options()],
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
        parser.print_help()
        return 0 if args.command is None else 2
    try:
        with warnings.catch_warnings():
            if not getattr(args, "debug", False):  # numpy's "overflow encountered in ..." would print above the one-line error
                warnings.filterwarnings("ignore", message=r".*encountered in ", category=RuntimeWarning)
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
    sys.exit(main())
