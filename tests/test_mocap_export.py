"""Movements sampled on a body written as BVH: motive's reader and an independent scipy reading agree."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation
from test_mocap_synth import example_motion

from motive.body import default_body
from motive.mocap import export_bvh, forward_kinematics, movement_to_bvh, read_bvh, retarget_bvh, trajectory_to_bvh


def _scipy_fk(path: Path) -> tuple[list[str], np.ndarray]:
    """Positions from the file by a separate tiny BVH reading (text split, scipy Euler angles)."""
    lines = path.read_text().splitlines()
    names, parents, offsets, stack, nchan = [], [], [], [], []
    in_end = False
    i = 0
    while not lines[i].startswith("MOTION"):
        tok = lines[i].split()
        if tok and tok[0] in ("ROOT", "JOINT"):
            names.append(tok[1])
            parents.append(stack[-1] if stack else -1)
            stack.append(len(names) - 1)
        elif tok and tok[0] == "End":
            in_end = True
        elif tok and tok[0] == "OFFSET" and not in_end:
            offsets.append([float(x) for x in tok[1:]])
        elif tok and tok[0] == "CHANNELS":
            nchan.append(int(tok[1]))
        elif tok and tok[0] == "}":
            if in_end:
                in_end = False
            else:
                stack.pop()
        i += 1
    motion = np.array([[float(x) for x in ln.split()] for ln in lines[i + 3:]])
    off = np.array(offsets)
    T, J = motion.shape[0], len(names)
    pos = np.zeros((T, J, 3))
    rot = [None] * J
    c = 0
    for j in range(J):
        if parents[j] < 0:
            pos[:, j] = motion[:, c:c + 3]
            rot[j] = Rotation.from_euler("ZXY", motion[:, c + 3:c + 6], degrees=True)
        else:
            p = parents[j]
            pos[:, j] = pos[:, p] + rot[p].apply(off[j])
            rot[j] = rot[p] * Rotation.from_euler("ZXY", motion[:, c:c + 3], degrees=True)
        c += nchan[j]
    return names, pos


def test_sampled_movement_round_trips_through_bvh(tmp_path: Path) -> None:
    tr, m = example_motion()
    body = default_body()
    path = export_bvh(m, tmp_path / "m.bvh", body, rate=30.0, scale=100.0)
    b = read_bvh(path)
    assert b.names == body.joints and b.frame_time == pytest.approx(1 / 30)
    assert b.n_frames == len(tr.times)
    _, p = forward_kinematics(b)
    np.testing.assert_allclose(p / 100.0, tr.positions, atol=1e-6)  # 9 significant digits in the file
    names, p2 = _scipy_fk(path)
    assert names == list(body.joints)
    np.testing.assert_allclose(p2 / 100.0, tr.positions, atol=1e-6)
    # the exported file reads back as a capture of the same motion
    r = retarget_bvh(b, {j: j for j in body.joints})
    np.testing.assert_allclose(r.positions(in_place=True)[1], tr.positions, atol=1e-5)


def test_trajectory_with_root_motion_exact(tmp_path: Path) -> None:
    tr, _ = example_motion()
    body = default_body()
    root = body.root_position + np.linspace(0, 1, len(tr.times))[:, None] * np.array([0.2, 0.0, 1.0])
    b = trajectory_to_bvh(body, tr.local, 1 / 30, root)
    _, p = forward_kinematics(read_bvh(Path(__import__("motive.mocap", fromlist=["write_bvh"]).write_bvh(b, tmp_path / "r.bvh"))))
    np.testing.assert_allclose(p, tr.positions + (root - body.root_position)[:, None], atol=1e-9)


def test_other_readers_agree(tmp_path: Path) -> None:
    bvhio = pytest.importorskip("bvhio")
    tr, m = example_motion()
    path = export_bvh(m, tmp_path / "m.bvh", rate=30.0, scale=100.0)
    root = bvhio.readAsHierarchy(str(path))
    joints = {j.Name: j for j, _, _ in root.layout()}
    for f in (0, 20, len(tr.times) - 1):
        root.loadPose(f)
        got = np.array(joints["right_wrist"].PositionWorld) / 100.0
        np.testing.assert_allclose(got, tr.position("right_wrist")[f], atol=1e-4)


def test_bad_rate() -> None:
    _, m = example_motion()
    with pytest.raises(ValueError):
        movement_to_bvh(m, rate=0)
