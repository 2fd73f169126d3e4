"""Which stored movements a body can still perform, and which classes it can reach.

A closed movement is feasible on a body when sampling it from its pose stays
within every joint limit of the body (:mod:`motive.limits`). An open
definition is feasible when at least one of a seeded sample of its members
is. With ``classify`` given (a function ``(movement, initial, body) -> class
names``, e.g. a classifier's), a class is reachable when some feasible stored
movement, or feasible member of an open one, is classified in it; without,
when one of its own exemplars or definitions is feasible.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from ..body import Body, Pose
from ..kinematics import sample
from ..limits import Violation, check_trajectory
from ..movement import SimpleMovement, SuperMovement

__all__ = ["Feasibility", "feasibility"]


@dataclass
class Feasibility:
    """The answer for one body: feasible and infeasible movements (with their first violations), reachable classes."""

    body: str
    feasible: list[str] = field(default_factory=list)
    infeasible: dict[str, list[Violation]] = field(default_factory=dict)
    skipped: dict[str, str] = field(default_factory=dict)
    reachable: list[str] = field(default_factory=list)
    unreachable: list[str] = field(default_factory=list)

    def to_dict(self) -> dict:
        return {
            "body": self.body,
            "feasible": self.feasible,
            "infeasible": {k: [v.to_dict() for v in vs] for k, vs in self.infeasible.items()},
            "skipped": self.skipped,
            "reachable_classes": self.reachable,
            "unreachable_classes": self.unreachable,
        }


def _violations(movement: SuperMovement, body: Body, initial: Pose | None, rate: float) -> list[Violation]:
    return check_trajectory(sample(movement, body, rate=rate, initial=initial), body.limits)


def feasibility(library, body: Body, *, members: int = 8, seed: int = 0, rate: float = 30.0, classify=None) -> Feasibility:
    """Check every stored movement on ``body`` (with its limits) and derive the reachable classes.

    Parameters
    ----------
    library : motive.store.Library
    body : Body
        Its ``limits`` are the ranges checked; a body without limits can do everything.
    members : int
        Members drawn (seeded) from each open definition.
    rate : float
        Samples per second of each trajectory (Hz).
    classify : callable, optional
        ``(movement, initial, body) -> iterable of class names``; when given,
        a class is reachable only through a feasible movement it classifies
        into that class (adverbs are stripped: "raise_right_hand slowly"
        reaches ``raise_right_hand``).
    """
    out = Feasibility(body.name)
    poses = {e.name: e.pose for e in library.entries("pose")}
    ok: set[str] = set()
    reached: dict[str, set[str]] = {}  # movement name -> classes its feasible members fall in
    for e in library.entries("movement"):
        m = e.movement
        if isinstance(m, SimpleMovement):
            out.skipped[e.name] = "a simple movement names no joint"
            continue
        missing = [j for j in m.joints if j not in body]
        if missing:
            out.skipped[e.name] = f"body {body.name!r} lacks {', '.join(missing)}"
            continue
        initial = poses.get(e.pose) if e.pose else None
        candidates = m.members(members, seed=seed) if m.is_open else [m]
        first: list[Violation] | None = None
        any_ok = False
        for c in candidates:
            v = _violations(c, body, initial, rate)
            if v:
                first = first or v
                continue
            any_ok = True
            if classify is None:
                break
            reached.setdefault(e.name, set()).update(n.split(" ")[0] for n in classify(c, initial, body))
        if any_ok:
            ok.add(e.name)
            out.feasible.append(e.name)
        else:
            out.infeasible[e.name] = first
    for c in library.entries("class"):
        names = list(c.exemplars) + list(c.definitions)
        if classify is None:
            hit = any(n in ok for n in names)
        else:
            hit = any(c.name in got for got in reached.values())
        (out.reachable if hit else out.unreachable).append(c.name)
    return out
