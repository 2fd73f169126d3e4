"""Posterior probabilities of classes over the same events, comparable across classes (issue 21, point 2).

Each class the recogniser reports comes with its best derivation's score
(:attr:`~.parser.Derivation.score`: its events' confidences and the parser's
error costs times the geometric mean of its rule probabilities, learned from
the exemplars by ``motive learn``) and the number of events that derivation
explains (``specificity``). Scores alone do not compare across classes: a
raise's two clean events score 1.0, as a long wave does, and a nod with two
events outranks a raise read through noise. The posterior sets each class
against the others listed over the same time and against chance:

    L(c) = ln score(c) + n(c) * ln(1 / P_DELETE)
    p(c) = exp(L(c)) / (1 + sum of exp(L(k)) over the classes k over c's time, c among them)

``L(c)`` is the log likelihood ratio of "the movement is c" against "these
events happened by chance": the derivation's own probability, and for each
of the ``n(c)`` events it explains the factor by which an explained event is
likelier than one no class accounts for. That factor is the parser's own:
an event a derivation expects but the stream lacks costs ``P_DELETE`` (0.25),
so an event present and explained counts ``1 / P_DELETE`` (4) for the class
that explains it, against a class that leaves it unexplained. The ``1`` is
chance itself (``L = 0``). Nothing here is fitted.

Two classes are over the same time when they share at least half of the
shorter one's span; a class without a span (criteria alone) is over all of
them. Classes that all share their time are alternatives (a raise, or the
wave that begins with it; a wave, or the quick wave it is), so their
posteriors sum to less than 1; classes at different times are each set
against their own rivals. (Sharing time is not transitive: a long reading
may share with two short ones that do not share with each other.)

The recogniser then adds to a class the posteriors of its manners (a slow
salute is a salute) and of the classes reported within it
(``Recogniser._ranked``).

Measured with ``scripts/calibration.py`` (README), against the raw scores:
the Brier score falls on the generated style suite (0.0185 -> 0.0018), on
bandai-dev (0.0644 -> 0.0213) and on msr-action3d (0.0913 -> 0.0628), and
rises on the suite through the simulated Kinect (0.0464 -> 0.0520), whose
jitter's swings are sure events that each add to a reading's odds.
"""

from __future__ import annotations

import math
from typing import Hashable, Iterable, Sequence

import numpy as np
from numpy.typing import NDArray

from .parser import P_DELETE

__all__ = ["PER_EVENT", "posteriors", "pooled"]

#: Log likelihood ratio an explained event adds to a class: ln(1 / P_DELETE) = ln 4.
PER_EVENT = -math.log(P_DELETE)

#: Least score taken (a score of 0 is a derivation that does not hold: it gets no mass).
_FLOOR = 1e-300


def posteriors(scores: Sequence[float], explained: Sequence[float], starts: Sequence[float | None],
               ends: Sequence[float | None]) -> NDArray[np.float64]:
    """The posterior of each of ``n`` listed classes (see the module docstring).

    Parameters
    ----------
    scores : sequence of float, (n,)
        Each class's derivation score, in [0, 1].
    explained : sequence of float, (n,)
        The events each one explains (its specificity).
    starts, ends : sequence of float or None, (n,)
        Each one's span in seconds; None for a class without one (over all the others).

    Returns
    -------
    ndarray, (n,)
        Probabilities in [0, 1); those that all share their time sum to less than 1.
    """
    n = len(scores)
    if n == 0:
        return np.zeros(0)
    s = np.maximum(np.asarray(scores, dtype=float), _FLOOR)
    logit = np.log(s) + PER_EVENT * np.asarray(explained, dtype=float)
    a = np.array([-np.inf if x is None else float(x) for x in starts])
    b = np.array([np.inf if x is None else float(x) for x in ends])
    shared = np.minimum(b[:, None], b[None, :]) - np.maximum(a[:, None], a[None, :])
    shorter = np.minimum(b - a, (b - a)[:, None])
    together = shared >= 0.5 * np.maximum(shorter, 0.0)  # (n, n): k over c's time (inf >= inf holds)
    top = logit.max()
    w = np.exp(logit - top)
    return w / (np.exp(-top) + (together * w[None, :]).sum(axis=1))


def pooled(post: Sequence[float], heads: Sequence[Iterable[Hashable]]) -> dict[Hashable, float]:
    """Each reading's posterior added to each of its ``heads`` (itself, the class it is a manner of, the
    class it is reported within): a class's probability with its manners' and those within it. Sums, not
    capped at 1 (the callers cap what they report and order by the sums)."""
    out: dict[Hashable, float] = {}
    for p, hs in zip(post, heads):
        for h in set(hs):
            out[h] = out.get(h, 0.0) + float(p)
    return out
