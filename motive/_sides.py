"""Sided data written once: ``{side}`` and its kin, expanded for the right and the left.

A detector of ``grammars/detectors.toml`` and a class of ``library/*.toml``
marked ``sided = true`` stand for two: every string in them (names, joint
names, axes, grammar rules) is written with these placeholders, and
:func:`expand` gives the right-hand and the left-hand copy. This module is
the one place the placeholders are defined; the detectors' loader and the
library reader both call it.

========== ========= ========= =========================================
placeholder right      left      use
========== ========= ========= =========================================
``{side}``  right      left      joint and class names (``{side}_wrist``)
``{other}`` left       right     the other side's joints
``{out}``   -x         x         the body's x axis pointing away from that side
``{in}``    x          -x        the body's x axis pointing to the midline
``{SIDE}``  RIGHT      LEFT      grammar symbols (``WAVE_{SIDE}_HAND``)
``{S}``     R          L         short helper symbols (``{S}_SWINGS``)
========== ========= ========= =========================================
"""

from __future__ import annotations

from typing import Any, Iterator, Mapping

__all__ = ["SIDES", "expand", "substitute"]

#: Side -> placeholder -> its text on that side.
SIDES: dict[str, dict[str, str]] = {
    "right": {"side": "right", "other": "left", "out": "-x", "in": "x", "SIDE": "RIGHT", "S": "R"},
    "left": {"side": "left", "other": "right", "out": "x", "in": "-x", "SIDE": "LEFT", "S": "L"},
}


def substitute(v: Any, sub: Mapping[str, str]) -> Any:
    """``v`` (text, or lists and tables of it, nested) with every ``{KEY}`` of ``sub`` replaced; other values as
    they are. Tables come back as new dicts (their keys replaced too), lists as new lists."""
    if isinstance(v, str):
        for k, x in sub.items():
            v = v.replace("{" + k + "}", x)
        return v
    if isinstance(v, list):
        return [substitute(x, sub) for x in v]
    if isinstance(v, Mapping):
        return {substitute(k, sub): substitute(x, sub) for k, x in v.items()}
    return v


def expand(name: str, table: Mapping[str, Any]) -> Iterator[tuple[str, str, dict[str, Any]]]:
    """``(side, name, table)`` for the right and then the left copy of a sided ``table`` named ``name``.

    The ``sided`` key itself is dropped. A ``name`` with ``{side}`` in it is
    substituted (``wave_{side}_hand`` -> ``wave_right_hand``); one without is
    prefixed (``hand_up`` -> ``right_hand_up``), as the detectors are named.
    """
    body = {k: v for k, v in table.items() if k != "sided"}
    for side, sub in SIDES.items():
        full = substitute(name, sub) if "{" in name else f"{side}_{name}"
        yield side, full, substitute(body, sub)
