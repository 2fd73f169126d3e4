"""The view draws a joint's path (a trace), e.g. of an arm circle (needs open3d; skips without it)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from motive import linear, sample, simple, super_movement
from motive.paths import Cone
from motive.view import ViewUnavailable

try:
    from motive.view._o3d import open3d

    open3d()
except ViewUnavailable as exc:  # pragma: no cover - depends on the machine
    pytest.skip(f"open3d cannot be imported: {exc}", allow_module_level=True)

from motive.view.offscreen import BACKGROUND, Renderer
from motive.view.scene import Clip, Scene

BG = np.round(np.asarray(BACKGROUND) * 255).astype(int)


def test_trace_of_an_arm_circle_is_drawn():
    circle = super_movement({"right_shoulder": [(0, simple(path=Cone(math.radians(40), (-1, 0, 0), 1), interp=linear(), duration=2))]})
    clip = Clip.from_trajectory(sample(circle, rate=30), "circle")
    with Renderer(Scene([clip]), 240, 320) as r:
        plain = r.render(0.0)
    with Renderer(Scene([clip], traces=["right_wrist"]), 240, 320) as r:
        traced = r.render(0.0)
    changed = np.any(np.abs(plain.astype(int) - traced.astype(int)) > 30, axis=-1)
    # the body is the same at t = 0: only the ring of the wrist's path differs
    assert changed.sum() > 150
    ys, xs = np.nonzero(changed)
    assert np.ptp(xs) > 30 and np.ptp(ys) > 5  # a wide ring, not a dot
    with pytest.raises(ValueError, match="no such joint"):
        Scene([clip], traces=["tail"])
