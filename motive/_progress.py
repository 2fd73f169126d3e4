"""One way to show long work: a tqdm bar on stderr, by default only when stderr is a terminal."""

from __future__ import annotations

import sys
from typing import Any, Iterable

__all__ = ["progress_bar"]


def progress_bar(iterable: Iterable[Any] | None = None, *, total: float | None = None, desc: str = "",
                 unit: str = "it", progress: bool | None = None, leave: bool = False) -> Any:
    """A ``tqdm`` bar on ``sys.stderr`` (looked up at the call, so a redirected stderr is honoured).

    Parameters
    ----------
    iterable : iterable, optional
        Wrapped and counted as it is consumed; ``None`` for a bar updated by hand.
    total : float, optional
        Number of steps (default ``len(iterable)`` when it has one).
    desc, unit : str
        Text before the bar, and what a step is (``"frame"``, ``"movement"``).
    progress : bool or None
        ``True`` always shows the bar, ``False`` never, ``None`` (the
        default) only when stderr is a terminal, so pipes, logs and tests
        stay clean (tqdm's ``disable=None``).
    leave : bool
        Keep the finished bar on screen (default: clear it, the command's
        own output line follows).
    """
    from tqdm import tqdm  # noqa: PLC0415

    tqdm.monitor_interval = 0  # no monitor thread: callers may fork worker processes
    return tqdm(iterable, total=total, desc=desc, unit=unit, file=sys.stderr, leave=leave,
                disable=None if progress is None else not progress)
