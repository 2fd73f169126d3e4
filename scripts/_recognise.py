"""The one place the generated-suite scripts call the recogniser.

Written against the recogniser of issue 11: ``from motive import classify,
find`` with ``classify(movement_or_trajectory, initial=None, body=None) ->
Result`` (``Result.names``: ranked class names) and ``find(trajectory_or_movement,
body=None, initial=None, names=None) -> list[Span]`` (``.name``, ``.start``,
``.end``, ``.probability``). Until it lands, :func:`classify_names` falls back
to today's :func:`motive.classify.classify` and :func:`find_spans` returns
``None`` (spotting is not available): nothing here imitates a recogniser.
"""

from __future__ import annotations

import types
from typing import Any, Callable

__all__ = ["api", "has_find", "classify_names", "find_spans", "predicted"]


def _new(name: str) -> Callable | None:
    """``motive.<name>`` when it is the recogniser's function (not today's ``motive.classify`` package),
    else ``motive.recognition.<name>`` (where the recogniser lives) when that exists."""
    import importlib

    import motive

    f = getattr(motive, name, None)
    if callable(f) and not isinstance(f, types.ModuleType):
        return f
    try:
        mod = importlib.import_module("motive.recognition")
    except ImportError:
        return None
    f = getattr(mod, name, None)
    return f if callable(f) and not isinstance(f, types.ModuleType) else None


def api() -> str:
    """Which recogniser the scripts use: ``"motive.classify/find"`` or today's ``"motive.classify.classify"``."""
    return "motive.classify/find" if _new("classify") else "motive.classify.classify (issue 11's recogniser not present)"


def has_find() -> bool:
    """Whether the recogniser offers ``find`` (spotting)."""
    return _new("find") is not None


def classify_names(movement: Any, initial: Any = None, body: Any = None) -> list[str]:
    """Ranked class names for one movement on ``body`` from ``initial``."""
    f = _new("classify")
    if f is not None:
        return list(f(movement, initial=initial, body=body).names)
    from motive.classify import default_classifier

    return list(default_classifier().classify(movement, initial, body, explain=False).names)


def find_spans(movement: Any, initial: Any = None, body: Any = None, names: Any = None) -> list[dict] | None:
    """Every span the recogniser finds, as ``{"name", "start", "end", "probability"}``; ``None`` without ``find``."""
    f = _new("find")
    if f is None:
        return None
    return [{"name": s.name, "start": float(s.start), "end": float(s.end),
             "probability": float(getattr(s, "probability", 1.0))}
            for s in f(movement, body=body, initial=initial, names=names)]


def predicted(ranked: list[str], labels: tuple[str, ...]) -> str:
    """The top-ranked name that is one of ``labels`` (adverbs after a space are dropped), else ``"none"``."""
    for n in ranked:
        base = n.split(" ")[0]
        if base in labels:
            return base
    return "none"
