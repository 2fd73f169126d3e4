"""Three body proportions built from the default body's parts.

The style suite runs every gesture on each of them, so that a recogniser
written in body-size units meets short, long-armed and ordinary people:

* ``default`` -- :func:`motive.body.default_body` (about 1.75 m);
* ``stocky`` -- about 1.56 m: shorter legs and arms, a broader chest;
* ``tall`` -- about 1.97 m: long legs and long arms, narrower shoulders
  for the height.

Each is the default body's limbs with every segment's length scaled by a
factor per part (torso, head, clavicle, upper arm, forearm, hand, legs); the
rest directions and the joint limits are the default body's, and the base
stands so that the soles are at ``y = 0``.
"""

from __future__ import annotations

from typing import Mapping

from .._text import plural
from ..body import Body, Limb, Segment, default_body

__all__ = ["BODY_NAMES", "PROPORTIONS", "body_named", "bodies", "proportioned"]

#: Length factors per part, by body name (1.0: as the default body).
PROPORTIONS: dict[str, dict[str, float]] = {
    "default": {},
    "stocky": {"torso": 0.92, "head": 0.95, "clavicle": 1.15, "upper_arm": 0.86, "forearm": 0.84, "hand": 0.9,
               "leg": 0.86},
    "tall": {"torso": 1.08, "head": 1.04, "clavicle": 1.02, "upper_arm": 1.2, "forearm": 1.2, "hand": 1.12,
             "leg": 1.15},
}

BODY_NAMES: tuple[str, ...] = tuple(PROPORTIONS)


def _part(seg: Segment) -> str:
    """Which part a segment of the default body belongs to (by its light joint)."""
    light = seg.light.split("_", 1)[-1]
    if seg.light in ("spine", "neck"):
        return "torso"
    if seg.light == "head":
        return "head"
    return {"shoulder": "clavicle", "elbow": "upper_arm", "wrist": "forearm", "hand": "hand"}.get(light, "leg")


def proportioned(factors: Mapping[str, float], name: str) -> Body:
    """The default body with each part's segments scaled by ``factors[part]``.

    Parameters
    ----------
    factors : mapping of part name to factor
        Parts: ``torso``, ``head``, ``clavicle``, ``upper_arm``, ``forearm``,
        ``hand``, ``leg`` (hip offsets, thighs, shanks, feet); missing parts
        keep their length.
    name : str
        The new body's name.
    """
    unknown = set(factors) - {"torso", "head", "clavicle", "upper_arm", "forearm", "hand", "leg"}
    if unknown:
        raise ValueError(f"proportioned: unknown {plural('part', len(unknown))} {sorted(unknown)}")
    base = default_body()
    limbs = [Limb(tuple(Segment(s.heavy, s.light, s.length * float(factors.get(_part(s), 1.0)), s.direction)
                        for s in limb.segments), limb.name) for limb in base.limbs]
    trial = Body(limbs, (0.0, 0.0, 0.0), name, base.limits)
    lowest = float(trial.rest_positions[:, 1].min())
    return Body(limbs, (0.0, -lowest, 0.0), name, base.limits)


_CACHE: dict[str, Body] = {}


def body_named(name: str) -> Body:
    """One of :data:`BODY_NAMES` (built once)."""
    if name not in PROPORTIONS:
        raise KeyError(f"unknown body {name!r}; expected one of {', '.join(BODY_NAMES)}")
    if name not in _CACHE:
        _CACHE[name] = default_body() if name == "default" else proportioned(PROPORTIONS[name], name)
    return _CACHE[name]


def bodies() -> dict[str, Body]:
    """All three bodies by name."""
    return {n: body_named(n) for n in BODY_NAMES}
