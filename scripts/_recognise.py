"""The one place the generated-suite scripts call the recogniser.

``from motive import classify, find``: ``classify(movement_or_trajectory,
initial=None, body=None) -> Result`` (``Result.names``: ranked class names)
and ``find(trajectory_or_movement, body=None, initial=None, names=None) ->
list[Span]`` (``.name``, ``.start``, ``.end``, ``.probability``, seconds).
"""

from __future__ import annotations

from typing import Any

__all__ = ["api", "classify_names", "find_spans", "predicted"]


def api() -> str:
    """Which recogniser the scripts use (recorded in their reports)."""
    return "motive.classify/find"


def classify_names(movement: Any, initial: Any = None, body: Any = None) -> list[str]:
    """Ranked class names for one movement on ``body`` from ``initial``."""
    from motive import classify

    return list(classify(movement, initial=initial, body=body, explain=False).names)


def find_spans(movement: Any, initial: Any = None, body: Any = None, names: Any = None) -> list[dict]:
    """Every span the recogniser finds, as ``{"name", "start", "end", "probability"}`` (seconds)."""
    from motive import find

    return [{"name": s.name, "start": float(s.start), "end": float(s.end), "probability": float(s.probability)}
            for s in find(movement, body=body, initial=initial, names=names)]


def predicted(ranked: list[str], labels: tuple[str, ...]) -> str:
    """The top-ranked name that is one of ``labels`` (adverbs after a space are dropped), else ``"none"``."""
    for n in ranked:
        base = n.split(" ")[0]
        if base in labels:
            return base
    return "none"
