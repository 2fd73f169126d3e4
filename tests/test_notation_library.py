"""The shipped library/: every exemplar belongs to its class and does what its name says."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from motive import default_body, sample
from motive.notation import read_paths

LIBRARY = Path(__file__).resolve().parents[1] / "library"
DOC = read_paths([LIBRARY])
BODY = default_body()


def end(name: str, joint: str) -> np.ndarray:
    return sample(DOC.get("movement", name).movement, BODY).position(joint)[-1]


def track(name: str, joint: str) -> np.ndarray:
    return sample(DOC.get("movement", name).movement, BODY).position(joint)


@pytest.mark.parametrize("cls", DOC.classes, ids=lambda c: c.name)
def test_exemplars_closed_and_admitted(cls):
    assert cls.exemplars
    for x in cls.exemplars:
        m = DOC.get("movement", x).movement
        assert not m.is_open, x
        assert any(DOC.get("movement", d).movement.admits(m) for d in cls.definitions), (cls.name, x)


@pytest.mark.parametrize("name,side", [("raise_right_hand_high", "right"), ("raise_right_hand_slow", "right"),
                                       ("raise_right_hand_side", "right"), ("raise_left_hand_high", "left"),
                                       ("raise_left_hand_side", "left"), ("raise_both_hands_high", "right"),
                                       ("raise_both_hands_high", "left"), ("raise_both_hands_side", "right"),
                                       ("raise_both_hands_side", "left")])
def test_raise_ends_above_shoulder(name, side):
    assert end(name, f"{side}_wrist")[1] > end(name, f"{side}_shoulder")[1] + 0.2


def test_sideways_goes_out_to_the_correct_side():
    assert end("raise_right_hand_side", "right_wrist")[0] < -0.4  # right is -x
    assert end("raise_left_hand_side", "left_wrist")[0] > 0.4


@pytest.mark.parametrize("name,sides", [("wave_right_hand_hello", ["right"]), ("wave_left_hand_hello", ["left"]),
                                        ("wave_both_hands_cheer", ["right", "left"]), ("flagging_wave", ["right", "left"])])
def test_wave_hand_up_and_swinging(name, sides):
    for side in sides:
        w, e = track(name, f"{side}_wrist"), track(name, f"{side}_elbow")
        late = slice(len(w) // 2, None)
        assert np.all(w[late, 1] > e[late, 1]), side  # wrist above the elbow while waving
        assert np.ptp(w[late, 0]) > 0.1, side  # swinging in x


def test_gestures():
    p = end("point_right_ahead", "right_wrist")
    assert p[2] > 0.5 and abs(p[1] - end("point_right_ahead", "right_shoulder")[1]) < 0.1  # ahead at shoulder height
    h = end("hand_on_heart_pledge", "right_hand")
    assert 0.0 < h[0] < 0.2 and 1.2 < h[1] < 1.4 and h[2] > 0.05  # left chest
    assert end("reach_for_shelf", "right_wrist")[2] > 0.5
    for name in ("nod_yes", "bow_polite"):
        head = track(name, "head")
        assert head[:, 2].max() > 0.05 and np.allclose(head[-1], head[0], atol=1e-6)
    s = end("salute", "right_wrist")
    assert s[0] > 0.0 and s[1] > 1.2  # across the chest


def test_poses_use_body_joints():
    for p in DOC.poses:
        p.pose.local_array(BODY)
