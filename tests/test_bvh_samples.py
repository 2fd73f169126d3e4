"""Real BVH files from the shared data folder (skipped when absent; never copied here)."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest

from motive.mocap.bvh import format_bvh, forward_kinematics, parse_bvh, read_bvh, write_bvh


def shared_data() -> Path:
    env = os.environ.get("MOTIVE_SHARED_DATA")
    return Path(env) if env else Path(__file__).resolve().parents[2] / "shared" / "data"


CMU = shared_data() / "bvh-samples" / "cmu_01_01.bvh"
BANDAI = sorted((shared_data() / "bandai-dev").glob("*.bvh"))


@pytest.fixture(scope="module")
def cmu():
    if not CMU.exists():
        pytest.skip(f"{CMU} not present (set MOTIVE_SHARED_DATA)")
    return read_bvh(CMU)


def test_cmu_shape(cmu) -> None:
    assert cmu.n_frames == 2752 and cmu.n_joints == 31
    assert cmu.frame_time == 0.0083333
    assert cmu.joints[0].channels[:3] == ("Xposition", "Yposition", "Zposition")
    assert sum(j.end_site is not None for j in cmu.joints) == 7
    # root position replaces OFFSET: frame 0 root is at the first three values
    q, p = forward_kinematics(cmu)
    np.testing.assert_allclose(p[0, 0], cmu.motion[0, :3])
    assert np.isfinite(p).all() and q.shape == (2752, 31, 4)
    # +y is up in CMU: the head is above the hips on average
    assert p[:, cmu.index("Head"), 1].mean() > p[:, 0, 1].mean()


def test_cmu_round_trip(cmu, tmp_path: Path) -> None:
    back = read_bvh(write_bvh(cmu, tmp_path / "c.bvh"))
    assert back == cmu


def test_cmu_wrapped_equals_original(cmu) -> None:
    text = format_bvh(cmu)
    head, rows = text.split("Frame Time: 0.0083333\n")
    wrapped = "\n".join(" ".join(r.split()[:40]) + "\n" + " ".join(r.split()[40:]) for r in rows.splitlines())
    assert parse_bvh(head + "Frame Time: 0.0083333\n" + wrapped) == cmu


@pytest.mark.parametrize("path", BANDAI[:12] or [pytest.param(None, marks=pytest.mark.skip("bandai-dev absent"))],
                         ids=lambda p: p.name if p else "absent")
def test_bandai(path: Path, tmp_path: Path) -> None:
    b = read_bvh(path)
    assert b.n_joints == 22 and all(len(j.channels) == 6 for j in b.joints)
    q, p = forward_kinematics(b)
    assert np.isfinite(p).all()
    assert read_bvh(write_bvh(b, tmp_path / path.name)) == b
    # every joint carries position channels equal to its OFFSET: replace and add differ by it
    p_add = forward_kinematics(read_bvh(path, position_mode="add"))[1]
    assert not np.allclose(p, p_add)


def test_cmu_reads_and_poses_as_independent_readers_do(cmu) -> None:
    """The motion is numpy's own reading of the data rows, bit for bit; the joint positions are
    pybvh's (an independent forward kinematics) to 1e-9 of the capture's size."""
    text = CMU.read_text()
    rows = text[text.index("Frame Time:"):].split("\n", 1)[1]
    assert np.array_equal(cmu.motion, np.loadtxt(rows.splitlines(), ndmin=2))
    pybvh = pytest.importorskip("pybvh")
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        other = pybvh.read_bvh_file(CMU, world_up="+y")
    assert [n.name for n in other.nodes if not n.is_end_site()] == list(cmu.names)
    _, p = forward_kinematics(cmu)
    np.testing.assert_allclose(p, other.joint_positions(), rtol=0, atol=1e-9 * np.abs(p).max())
