"""Retargeting and fitting the real captures in the shared data folder (skipped when absent)."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest

from motive.kinematics import sample
from motive.mocap import load_capture, read_bvh, retarget_bvh


def shared_data() -> Path:
    env = os.environ.get("MOTIVE_SHARED_DATA")
    return Path(env) if env else Path(__file__).resolve().parents[2] / "shared" / "data"


BANDAI = shared_data() / "bandai-dev"
CMU = shared_data() / "bvh-samples" / "cmu_01_01.bvh"


def _clips(pattern: str, every: int = 1) -> list[Path]:
    return sorted(BANDAI.glob(pattern))[::every]


def _need(paths: list[Path]) -> None:
    if not paths:
        pytest.skip(f"{BANDAI} not present (set MOTIVE_SHARED_DATA)")


def _heights(path: Path):
    r = retarget_bvh(read_bvh(path))
    _, p = r.positions(in_place=True)
    j = r.body.index
    return r, p, j


def test_raise_right_hand_goes_up_with_the_right_arm() -> None:
    clips = _clips("dataset-2_raise-up-right-hand_*.bvh", every=3)
    _need(clips)
    for path in clips:
        r, p, j = _heights(path)
        rw, lw, neck, head = p[:, j("right_wrist")], p[:, j("left_wrist")], p[:, j("neck")], p[:, j("head")]
        top = int(rw[:, 1].argmax())
        assert r.skeleton == "bandai"
        assert rw[top, 1] - rw[0, 1] > 0.4, path.name  # the right wrist rises
        assert lw[:, 1].max() - lw[0, 1] < 0.15, path.name  # the left one stays down
        assert rw[top, 0] < 0, path.name  # the raised wrist is on the right (-x) side
        if "_active_" in path.name:
            assert rw[top, 1] > head[top, 1], path.name  # above the top of the head
        if "_active_" in path.name or "_normal_" in path.name:
            assert rw[top, 1] > 0.5 * (neck[top, 1] + head[top, 1]), path.name  # above the middle of the head
        # frame 0: standing, arms hanging, facing +z
        assert rw[0, 1] < p[0, j("right_shoulder"), 1] - 0.4 and lw[0, 1] < p[0, j("left_shoulder"), 1] - 0.4
        assert rw[0, 0] < 0 < lw[0, 0]
        assert p[0, j("right_toe"), 2] > p[0, j("right_ankle"), 2]
        assert abs(r.facing_deg) < 30


def test_walking_keeps_the_wrists_low() -> None:
    clips = _clips("dataset-2_walk*.bvh", every=4) + _clips("dataset-2_run_*.bvh", every=4)
    _need(clips)
    for path in clips:
        _, p, j = _heights(path)
        for w in ("right_wrist", "left_wrist"):
            assert (p[:, j(w), 1] < p[:, j("neck"), 1]).all(), (path.name, w)
            assert (p[:, j(w), 1] < p[:, j("head"), 1] - 0.2).all(), (path.name, w)


def test_fitted_raise_clip_resampled_within_tolerance() -> None:
    clips = _clips("dataset-2_raise-up-right-hand_normal_*.bvh")[:2]
    _need(clips)
    for path in clips:
        c = load_capture(path, tolerance_deg=5.0)
        assert c.report.ok, str(c.report)
        tr = sample(c.movement, c.body, times=c.trajectory.times, initial=c.initial)
        cols = [c.body.index(x) for x in c.report.joints]
        from motive import rotation as R

        e = np.degrees(R.angle_between(tr.local[:, cols], c.trajectory.local[:, cols]))
        assert np.sqrt((e ** 2).mean(axis=0)).max() <= 5.0
        # re-sampled, the wrist still goes up on the right
        rw = tr.position("right_wrist")
        assert rw[:, 1].max() - rw[0, 1] > 0.4 and rw[rw[:, 1].argmax(), 0] < 0


def test_cmu_sample() -> None:
    if not CMU.exists():
        pytest.skip(f"{CMU} not present")
    c = load_capture(CMU)
    assert c.retargeted.skeleton == "cmu" and c.report.frames == 2752
    assert c.report.ok, str(c.report)
    _, p = c.retargeted.positions(in_place=True)
    # frame 0 of 01_01 is a T-pose: wrists at shoulder height, right wrist on -x
    j = c.body.index
    assert abs(p[0, j("right_wrist"), 1] - p[0, j("right_shoulder"), 1]) < 0.1
    assert p[0, j("right_wrist"), 0] < -0.5 < 0.5 < p[0, j("left_wrist"), 0]
