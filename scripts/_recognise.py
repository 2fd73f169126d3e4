"""The one place the generated-suite scripts call the recogniser.

``from motive import classify, find``: ``classify(movement_or_trajectory,
initial=None, body=None) -> Result`` (``Result.names``: ranked class names)
and ``find(trajectory_or_movement, body=None, initial=None, names=None) ->
list[Span]`` (``.name``, ``.start``, ``.end``, ``.probability``, seconds).
"""

from __future__ import annotations

from typing import Any

__all__ = ["api", "classify_names", "find_spans", "first_is", "predicted"]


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


def _general() -> dict[str, frozenset[str]]:
    """Class name -> itself and every class it refines, directly or not (the default classes)."""
    from motive.recognition import default_recogniser

    classes = default_recogniser().classes.classes
    out: dict[str, frozenset[str]] = {}

    def up(n: str, seen: frozenset[str] = frozenset()) -> frozenset[str]:
        if n not in out:
            c = classes.get(n)
            more = [up(r, seen | {n}) for r in (c.refines if c is not None else ()) if r not in seen]
            out[n] = frozenset({n}).union(*more)
        return out[n]

    for n in classes:
        up(n)
    return out


_GENERAL: dict[str, frozenset[str]] | None = None


def first_is(ranked: list[str], label: str) -> bool:
    """Whether the first-ranked class of ``ranked`` (any class, not only the labels; adverbs dropped) is
    ``label`` or refines it (``raise_right_hand_high`` for ``raise_right_hand``); ``rest``: nothing ranked.

    What a user reading ``motive classify`` sees first, where :func:`predicted` skips classes outside the labels.
    """
    global _GENERAL
    if not ranked:
        return label in ("rest", "none")
    if _GENERAL is None:
        _GENERAL = _general()
    first = ranked[0].split(" ")[0]
    return label in _GENERAL.get(first, frozenset({first}))
