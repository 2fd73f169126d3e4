"""The batched retargeting (joints of a tree level at once, one batch of SVDs) equals the joint-by-joint one."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest
from _retarget_reference import reference_local
from test_mocap_synth import BANDAI_NAMES, MIXAMO_NAMES, capture_bvh, example_motion

from motive.body import Pose, default_body
from motive.mocap import read_bvh, retarget_bvh

SHARED = Path(os.environ.get("MOTIVE_SHARED_DATA", Path(__file__).resolve().parents[2] / "shared" / "data"))
BANDAI = sorted((SHARED / "bandai-dev").glob("*.bvh"))
SAMPLES = sorted((SHARED / "bvh-samples").glob("*.bvh"))


def _same(bvh, **kw) -> None:
    r = retarget_bvh(bvh, **kw)
    local, root = reference_local(bvh, **kw)
    assert r.local.shape == local.shape
    np.testing.assert_allclose(r.local, local, rtol=0, atol=1e-12)
    np.testing.assert_allclose(r.root_positions, root, rtol=0, atol=1e-12)


@pytest.mark.skipif(not BANDAI, reason="no Bandai clips in the shared data folder")
@pytest.mark.parametrize("k", [0, 1, 57, 148, 294])
def test_bandai_clips_as_joint_by_joint(k: int) -> None:
    _same(read_bvh(BANDAI[min(k, len(BANDAI) - 1)], strict=False))


@pytest.mark.skipif(not SAMPLES, reason="no BVH samples in the shared data folder")
def test_cmu_sample_as_joint_by_joint() -> None:
    b = read_bvh(SAMPLES[0], strict=False)
    _same(b)
    _same(b, face_forward=False, reference_frame=min(40, b.n_frames - 1))


@pytest.mark.parametrize("names", [BANDAI_NAMES, MIXAMO_NAMES])
@pytest.mark.parametrize("yaw,seed", [(0.0, 0), (-120.0, 1), (35.0, 2)])
def test_synthetic_captures_as_joint_by_joint(names, yaw: float, seed: int) -> None:
    """Random twists, turned captures, and a bent start (elbow and knee cues), on two skeletons."""
    start = Pose({"right_shoulder": (0.7, np.array([-1.0, 0, 0])), "right_elbow": (1.0, np.array([-1.0, 0, 0])),
                  "left_knee": (0.9, np.array([1.0, 0, 0]))}) if seed == 2 else None
    tr, _ = example_motion(initial=start)
    root = np.tile(default_body().root_position, (len(tr.times), 1))
    root[:, 2] += np.linspace(0.0, 0.5, len(tr.times))
    b = capture_bvh(tr.orientations, root, names, yaw_deg=yaw, seed=seed)
    _same(b)
    _same(b, face_forward=False, reference_frame=3)
