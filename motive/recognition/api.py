"""The public functions: :func:`classify` and :func:`find` (``from motive import classify, find``)."""

from __future__ import annotations

from typing import Any, Iterable

from ..body import Body, Pose
from .recogniser import OpenVerdict, Result, Span, recogniser_for

__all__ = ["classify", "find", "classify_trajectory", "classify_open"]


_recogniser = recogniser_for


def classify(movement_or_trajectory: Any, initial: Pose | None = None, body: Body | None = None, classes: Any = None,
             *, explain: bool = True, near_misses: bool = False) -> Result:
    """Every class a movement belongs to, ranked by specificity and probability.

    Parameters
    ----------
    movement_or_trajectory : SuperMovement or Trajectory
        A closed movement (applied to ``body`` from ``initial``, sampled at
        40 Hz) or a sampled or captured :class:`motive.Trajectory`.
    initial : Pose, optional
        The initial pose of a movement (default the rest pose).
    body : Body, optional
        Default the default body.
    classes : Recogniser, ClassSet or a class source, optional
        Default the library (the database when there is one, else the shipped files).
    explain : bool
        Parse trees and criteria in the matches.
    near_misses : bool
        Also report classes that narrowly failed, and why.

    Returns
    -------
    Result
        ``.matches`` (each with ``.name``, ``.probability``, ``.held``,
        ``.start``, ``.end``), ``.names``, ``.events``.

    Examples
    --------
    >>> from motive import classify, examples
    >>> classify(examples.salute()).names[:1]
    ['salute']
    """
    return _recogniser(classes).classify(movement_or_trajectory, initial, body, explain=explain,
                                         near_misses=near_misses)


def find(trajectory_or_movement: Any, classes: Any = None, *, body: Body | None = None, initial: Pose | None = None,
         names: Iterable[str] | None = None) -> list[Span]:
    """Every occurrence of the classes (or of ``names``) in a recording, in time order.

    Returns
    -------
    list of Span
        ``Span(name, start, end, probability)``, seconds.
    """
    return _recogniser(classes).find(trajectory_or_movement, names, initial=initial, body=body)


def classify_trajectory(traj: Any, classes: Any = None, *, explain: bool = True, near_misses: bool = False) -> Result:
    """:func:`classify` of a sampled or captured trajectory (the same as ``classify(traj, classes=classes)``)."""
    return _recogniser(classes).classify(traj, explain=explain, near_misses=near_misses)


def classify_open(movement: Any, initial: Pose | None = None, body: Body | None = None, classes: Any = None, *,
                  members: int = 24, seed: int = 0) -> list[OpenVerdict]:
    """Always / sometimes / never per class for an open movement; see :meth:`Recogniser.classify_open`."""
    return _recogniser(classes).classify_open(movement, initial, body, members=members, seed=seed)
