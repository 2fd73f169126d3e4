"""The command line's limits: ``--max-samples`` and the bounds of every integer option.

``--max-samples`` is the commands' sample and frame limit, refused in one line
with the numbers. The limit itself is :data:`motive.kinematics.MAX_SAMPLES`
and the comparison :func:`motive.kinematics.check_sample_count`; this module
words the refusal in the command line's terms.

Every integer option is read by :func:`bounded_int` with its stated bounds, so
``--limit 99999999999999999999`` is a usage error naming the option, its
bounds and the value, not an overflow deep in a database driver or numpy.
"""

from __future__ import annotations

import argparse
import math
import re
from typing import Any, Callable

from .._text import MAX_QUOTED, cut_middle
from ..cli import CommandError

__all__ = ["add_max_samples", "bounded_int", "check_count", "limit_error", "MAX_OPTION_INT", "MAX_SAMPLES_OPTION"]

#: Largest value an integer option takes unless it states a smaller bound:
#: 10^9. It is far above any count, size or limit a command can use (a library
#: of 100,001 movements, a quarter of a million samples) and far below where
#: SQL's and numpy's 64-bit integers overflow, so a larger number is a typo.
MAX_OPTION_INT = 10**9

#: Largest ``--max-samples N``: 10^7, 40 times the default
#: (:data:`motive.kinematics.MAX_SAMPLES`, 250,000): 46 hours at 60 Hz and
#: about 18 GB of samples on the default body, as much as a large workstation
#: holds. The option exists to raise the default, not to lift every bound.
MAX_SAMPLES_OPTION = 10**7

# possessive: a failed match (a run of zeros then a letter) is refused without backtracking, in linear time
_WHOLE = re.compile(r"\s*+([+-]?)([0-9]++)\s*+", re.ASCII)


def bounded_int(low: int, high: int = MAX_OPTION_INT) -> Callable[[str], int]:
    """An argparse ``type`` reading a whole number from ``low`` to ``high``, refusing others in one line.

    Only ASCII digits with an optional sign are read, and a number of more
    digits than ``high`` has is refused without being converted, so any
    argument costs time linear in its length. argparse names the option; the
    message gives the bounds and the value (cut to 80 characters):
    ``argument --limit: must be a whole number <= 1,000,000,000, got '99999999999999999999' (at least 1)``.

    Parameters
    ----------
    low, high : int
        The smallest and largest value accepted (``low <= high``).
    """
    if low > high:
        raise ValueError(f"bounded_int: low {low} is above high {high}")
    digits = len(str(max(abs(low), abs(high))))

    def read(text: str) -> int:
        shown = repr(cut_middle(str(text), MAX_QUOTED))
        m = _WHOLE.fullmatch(str(text))
        if m is None:
            raise argparse.ArgumentTypeError(f"must be a whole number from {low:,} to {high:,}, got {shown}")
        sign, number = m.groups()
        number = number.lstrip("0") or "0"
        n = None if len(number) > digits else int(sign + number)
        if n is not None and n < low or n is None and sign == "-":
            raise argparse.ArgumentTypeError(f"must be a whole number >= {low:,}, got {shown} (at most {high:,})")
        if n is None or n > high:
            raise argparse.ArgumentTypeError(f"must be a whole number <= {high:,}, got {shown} (at least {low:,})")
        return n

    read.__name__ = f"whole number from {low} to {high}"
    return read


def add_max_samples(p: argparse.ArgumentParser, what: str = "samples") -> None:
    """The ``--max-samples N`` option (default :data:`motive.kinematics.MAX_SAMPLES`), ``what`` saying what it counts."""
    from ..kinematics import MAX_SAMPLES  # noqa: PLC0415

    p.add_argument("--max-samples", type=bounded_int(1, MAX_SAMPLES_OPTION), default=MAX_SAMPLES, metavar="N",
                   help=f"refuse to take more than N {what}; default {MAX_SAMPLES:,}, at most {MAX_SAMPLES_OPTION:,}")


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
