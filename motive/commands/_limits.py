"""``--max-samples``: the commands' sample and frame limit, refused in one line with the numbers.

The limit itself is :data:`motive.kinematics.MAX_SAMPLES` and the comparison
:func:`motive.kinematics.check_sample_count`; this module words the refusal in
the command line's terms.
"""

from __future__ import annotations

import argparse
import math
from typing import Any

from ..cli import CommandError

__all__ = ["add_max_samples", "check_count", "limit_error"]


def add_max_samples(p: argparse.ArgumentParser, what: str = "samples") -> None:
    """The ``--max-samples N`` option (default :data:`motive.kinematics.MAX_SAMPLES`), ``what`` saying what it counts."""
    from ..kinematics import MAX_SAMPLES  # noqa: PLC0415

    p.add_argument("--max-samples", type=_positive_int, default=MAX_SAMPLES, metavar="N",
                   help=f"refuse to take more than N {what}; default {MAX_SAMPLES:,}")


def _positive_int(text: str) -> int:
    try:
        n = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a whole number >= 1, got {text!r}") from None
    if n < 1:
        raise argparse.ArgumentTypeError(f"must be a whole number >= 1, got {text!r}")
    return n


def limit_error(what: str, exc: Any, unit: str = "samples", remedy: str = "") -> CommandError:
    """The one-line error for a :class:`~motive.kinematics.SampleLimitError` ``exc``, in the options' words."""
    shown = ("infinitely many" if not math.isfinite(exc.count) else f"{exc.count:,.0f}" if exc.count < 1e15
             else f"{exc.count:.3g}")
    ways = f"{remedy} or raise --max-samples" if remedy else "raise --max-samples"
    return CommandError(f"{what} gives {shown} {unit}, more than --max-samples {exc.limit:,}; {ways}")


def check_count(count: float, args: argparse.Namespace, what: str, unit: str = "samples", remedy: str = "") -> None:
    """Refuse ``count`` (``unit``) above ``--max-samples``, before anything is allocated.

    The comparison is :func:`motive.kinematics.check_sample_count` (``inf`` and
    ``nan`` are refused); the message is one line, ``"{what} gives {count}
    {unit}, more than --max-samples N; {remedy} or raise --max-samples"``.
    """
    from ..kinematics import SampleLimitError, check_sample_count  # noqa: PLC0415

    try:
        check_sample_count(count, args.max_samples, what)
    except SampleLimitError as exc:
        raise limit_error(what, exc, unit, remedy) from None
