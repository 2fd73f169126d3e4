"""Issue 20, point 3: a recording that starts and ends in a calibration pose (both arms out sideways, T or A)
is not a gesture; a one-handed guide still is."""

from __future__ import annotations

import numpy as np
import pytest

from motive import classify
from motive.generate import build_spec, suite_specs
from motive.generate.sensor import kinect_like, sensor_trajectory

GUIDES = {"guide_right_hand", "guide_left_hand"}


def _first(label: str, skip: int = 0):
    return build_spec([s for s in suite_specs(210, 0) if s.label == label][skip])


def _untrimmed(g, pose: str):
    """``g`` through the sensor with no noise, 1.5 s of ``pose`` before and 1 s after."""
    tr = g.trajectory(60.0)
    quiet = {j: 0.0 for j in g.body.joints}
    f = kinect_like(tr, np.random.default_rng(0), sigma=quiet, bone_wobble=0.0, lost_share=0.0, rate=30.0,
                    lead=1.5, trail=1.0, pose=pose)
    return sensor_trajectory(f, g.body)


def _classes(traj) -> set[str]:
    return {n.split(" ")[0] for n in classify(traj, explain=False).names}


@pytest.mark.parametrize("pose", ["t", "a"])
@pytest.mark.parametrize("label", ["raise_right_hand", "point_left", "rest"])
def test_a_calibration_pose_at_the_ends_is_no_guide(label: str, pose: str) -> None:
    got = _classes(_untrimmed(_first(label), pose))
    assert not got & GUIDES, got


@pytest.mark.parametrize("label", ["guide_right_hand", "guide_left_hand"])
def test_a_one_handed_guide_in_an_untrimmed_recording_is_still_found(label: str) -> None:
    g = _first(label)
    assert label in _classes(g.trajectory(60.0))
    assert label in _classes(_untrimmed(g, "t"))


# -- a bow bends forward: a trunk that leans to the side more than it dips is balancing, not bowing ----------

def _spine(axis: tuple[float, float, float], deg: float):
    """The spine turned ``deg`` about ``axis`` (the body's frame: x to the left, z ahead) and back."""
    from motive.notation import read_text

    a = list(axis)
    b = [-v for v in axis]
    doc = read_text(f'''
[movement.m]
spine = [
  {{angle = "{deg}deg", axis = {a}, interp = "ease_in_out", duration = 0.8}},
  {{delay = 0.4, angle = "{deg}deg", axis = {b}, interp = "ease_in_out", duration = 0.8}},
]
''')
    return doc.movements[0].movement


def _has_bow(m) -> bool:
    return "bow" in {n.split(" ")[0] for n in classify(m, explain=False).names}


@pytest.mark.parametrize("deg", [25, 40])
def test_a_forward_dip_is_a_bow_and_a_side_lean_is_not(deg: float) -> None:
    assert _has_bow(_spine((1.0, 0.0, 0.0), deg))
    # leaning to the side with the trunk also tipping forward by about half as much (a side kick, a golf swing)
    assert not _has_bow(_spine((0.5, 0.0, 0.87), deg))
    # a bow with a little sideways lean in it is still a bow
    assert _has_bow(_spine((0.95, 0.0, 0.32), deg))
