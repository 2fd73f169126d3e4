"""The generated style suite: a deterministic sample over every label and its variation.

:func:`suite_specs` lays out ``n`` items, as evenly over the labels of
:data:`~.gestures.LABELS` as ``n`` allows, and within a label over a grid:
the body cycles through the three proportions, the height through chest /
shoulder / overhead (where the label has heights), the waving joint through
elbow / wrist / shoulder / tired, and speed and amplitude through strata of
their ranges (speed log-spaced, so 0.3x and 3x are both reached); the rest
(jitter, fidgets, swing counts, the finer draws inside a builder) comes from
a seed per item. :func:`style_suite` builds them. An item is rebuilt from
its :class:`Spec` alone, so workers can build their own share.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Iterator

import numpy as np

from .._progress import progress_bar
from .bodies import BODY_NAMES
from .gestures import _HEIGHTS, _SPEED, LABELS, WAVE_JOINTS, Generated, _family, generate

__all__ = ["Spec", "suite_specs", "style_suite", "build_spec"]


@dataclass(frozen=True)
class Spec:
    """One suite item: the label, its seed and the grid values fixed for it."""

    label: str
    index: int
    seed: tuple[int, ...]
    fixed: dict = field(default_factory=dict)

    def to_dict(self) -> dict:
        return {"label": self.label, "index": self.index, "seed": list(self.seed), **self.fixed}


def _stratum(k: int, m: int, lo: float, hi: float, log: bool = False) -> float:
    u = (k + 0.5) / m
    if log:
        return float(math.exp(math.log(lo) + u * (math.log(hi) - math.log(lo))))
    return float(lo + u * (hi - lo))


def suite_specs(n: int = 1050, seed: int = 0, labels: tuple[str, ...] = LABELS) -> list[Spec]:
    """``n`` item specifications (at least one per label), in label order, deterministic in ``seed``."""
    if n < len(labels):
        raise ValueError(f"style suite: n must be at least the number of labels ({len(labels)}), got {n}")
    per = [n // len(labels) + (1 if i < n % len(labels) else 0) for i in range(len(labels))]
    out: list[Spec] = []
    for li, (label, m) in enumerate(zip(labels, per)):
        rng = np.random.default_rng([seed, li])
        speed_order, amp_order = rng.permutation(m), rng.permutation(m)
        heights = _HEIGHTS.get(_family(label))
        lo, hi = _SPEED.get(label, (0.3, 3.0))
        for i in range(m):
            fixed: dict = {"body": BODY_NAMES[i % len(BODY_NAMES)],
                           "speed": round(_stratum(int(speed_order[i]), m, lo, hi, log=True), 6),
                           "amplitude": round(_stratum(int(amp_order[i]), m, 0.3, 1.5), 6)}
            if heights:
                fixed["height"] = heights[(i // len(BODY_NAMES)) % len(heights)]
            if _family(label) == "wave":
                fixed["joint"] = WAVE_JOINTS[(i // (len(BODY_NAMES) * 3)) % len(WAVE_JOINTS)]
            out.append(Spec(label, i, (seed, li, i), fixed))
    return out


def build_spec(spec: Spec) -> Generated:
    """The movement of one :class:`Spec`."""
    g = generate(spec.label, np.random.default_rng(list(spec.seed)), **spec.fixed)
    g.params["index"] = spec.index
    return g


def style_suite(n: int = 1050, seed: int = 0, labels: tuple[str, ...] = LABELS, *,
                progress: bool | None = None) -> Iterator[Generated]:
    """The style suite's movements, built one at a time (see :func:`suite_specs`).

    Building all 1,050 takes tens of seconds, so a bar of movements built
    shows on stderr: ``progress=None`` (the default) shows it only when
    stderr is a terminal, ``True`` always, ``False`` never.
    """
    bar = progress_bar(suite_specs(n, seed, labels), desc="style suite", unit="movement", progress=progress)
    try:
        for spec in bar:
            yield build_spec(spec)
    finally:
        bar.close()  # also when the caller stops early
