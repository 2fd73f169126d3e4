"""BVH forward kinematics against an independent scipy computation (1e-9)."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from motive.mocap.bvh import BVH, BVHJoint, end_site_positions, forward_kinematics, local_positions, local_rotations

ROT = ("Xrotation", "Yrotation", "Zrotation")
POS = ("Xposition", "Yposition", "Zposition")


def random_bvh(rng: np.random.Generator, n_joints: int = 12, n_frames: int = 40, mode: str = "replace") -> BVH:
    joints = []
    for i in range(n_joints):
        parent = -1 if i == 0 or rng.random() < 0.1 else int(rng.integers(0, i))
        n_rot = int(rng.integers(0, 4))
        chans = list(rng.permutation(ROT)[:n_rot])
        if i == 0 or rng.random() < 0.3:
            chans += list(rng.permutation(POS)[: int(rng.integers(1, 4))])
        chans = [str(c) for c in rng.permutation(chans)]
        end = rng.normal(size=3) if rng.random() < 0.3 else None
        joints.append(BVHJoint(f"j{i}", parent, rng.normal(size=3) * 10, tuple(chans), end))
    # depth-first order is not needed for FK; parents precede children
    C = sum(len(j.channels) for j in joints)
    motion = rng.uniform(-180, 180, size=(n_frames, C))
    return BVH(tuple(joints), 1 / 30, motion, mode)  # type: ignore[arg-type]


def scipy_fk(b: BVH) -> tuple[np.ndarray, np.ndarray]:
    """Independent FK: per joint, scipy Euler (uppercase = intrinsic) and matrices."""
    F = b.n_frames
    Rg: list[np.ndarray] = []
    Pg: list[np.ndarray] = []
    for ji, (start, j) in enumerate(zip(b.channel_starts, b.joints)):
        rot = [(c[0], start + k) for k, c in enumerate(j.channels) if c.endswith("rotation")]
        if rot:
            seq = "".join(a for a, _ in rot)
            ang = b.motion[:, [k for _, k in rot]]
            R = Rotation.from_euler(seq.upper(), ang, degrees=True).as_matrix()
        else:
            R = np.broadcast_to(np.eye(3), (F, 3, 3))
        t = np.tile(j.offset, (F, 1))
        for k, c in enumerate(j.channels):
            if c.endswith("position"):
                a = "XYZ".index(c[0])
                t[:, a] = b.motion[:, start + k] + (j.offset[a] if b.position_mode == "add" else 0.0)
        if j.parent < 0:
            Rg.append(R)
            Pg.append(t)
        else:
            Rp, Pp = Rg[j.parent], Pg[j.parent]
            Rg.append(Rp @ R)
            Pg.append(Pp + np.einsum("fij,fj->fi", Rp, t))
    return np.stack(Rg, 1), np.stack(Pg, 1)


@pytest.mark.parametrize("seed", range(6))
@pytest.mark.parametrize("mode", ["replace", "add"])
def test_fk_matches_scipy(seed: int, mode: str) -> None:
    b = random_bvh(np.random.default_rng(seed), mode=mode)
    q, p = forward_kinematics(b)
    R_ref, P_ref = scipy_fk(b)
    R = Rotation.from_quat(q.reshape(-1, 4), scalar_first=True).as_matrix().reshape(R_ref.shape)
    np.testing.assert_allclose(R, R_ref, atol=1e-9)
    np.testing.assert_allclose(p, P_ref, atol=1e-9 * max(1.0, np.abs(P_ref).max()))
    np.testing.assert_allclose(np.linalg.norm(q, axis=-1), 1.0, atol=1e-12)


def test_local_rotation_is_intrinsic_in_listed_order() -> None:
    j = BVHJoint("a", -1, np.zeros(3), ("Zrotation", "Xrotation", "Yrotation"))
    b = BVH((j,), 0.1, np.array([[30.0, 40.0, 50.0]]))
    q = local_rotations(b)[0, 0]
    ref = Rotation.from_euler("ZXY", [30, 40, 50], degrees=True).as_quat(scalar_first=True)
    assert np.allclose(q, ref) or np.allclose(q, -ref)
    assert local_rotations(b).shape == (1, 1, 4)


def test_position_modes() -> None:
    j0 = BVHJoint("root", -1, np.array([1.0, 2.0, 3.0]), ("Yposition",))
    b = BVH((j0,), 0.1, np.array([[10.0]]))
    assert local_positions(b)[0, 0].tolist() == [1.0, 10.0, 3.0]
    b_add = BVH((j0,), 0.1, np.array([[10.0]]), "add")
    assert local_positions(b_add)[0, 0].tolist() == [1.0, 12.0, 3.0]


def test_end_sites_and_shapes() -> None:
    root = BVHJoint("root", -1, np.zeros(3), ("Zrotation",))
    arm = BVHJoint("arm", 0, np.array([1.0, 0, 0]), (), np.array([1.0, 0, 0]))
    b = BVH((root, arm), 0.1, np.array([[0.0], [90.0]]))
    q, p = forward_kinematics(b)
    assert q.shape == (2, 2, 4) and p.shape == (2, 2, 3)
    np.testing.assert_allclose(p[1, 1], [0, 1, 0], atol=1e-12)
    idx, sites = end_site_positions(b, q, p)
    assert idx.tolist() == [1]
    np.testing.assert_allclose(sites[:, 0], [[2, 0, 0], [0, 2, 0]], atol=1e-12)
    assert b.forward_kinematics()[1].shape == (2, 2, 3)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_pointer_doubling_equals_the_level_loop(seed: int) -> None:
    """Deep hierarchies take the doubling path; on any hierarchy both give the same poses."""
    from motive.mocap import bvh_fk

    rng = np.random.default_rng(seed)
    b = random_bvh(rng, n_joints=80, n_frames=7)
    depth = bvh_fk._depths(b.parents)
    q1, p1 = bvh_fk._fk_by_levels(b, b.parents, depth)
    q2, p2 = bvh_fk._fk_by_doubling(b, b.parents)
    np.testing.assert_allclose(p2, p1, atol=1e-9)
    np.testing.assert_allclose(np.abs(np.einsum("cjf,cjf->jf", q1, q2)), 1.0, atol=1e-12)
    # a chain deeper than the level loop's limit goes through forward_kinematics by doubling
    n = bvh_fk._LEVEL_LOOP_MAX + 30
    chain = BVH(tuple(BVHJoint(f"c{i}", i - 1, [0, 1, 0], ("Zrotation",)) for i in range(n)), 0.1, np.full((2, n), 1.0))
    _, p = forward_kinematics(chain)
    # joint k's frame is turned by k + 1 degrees about z; joint i sits at its parent plus the
    # parent-turned offset (0, 1, 0); the root at its offset
    ang = np.radians(np.arange(1, n))
    expected = np.array([0.0, 1.0]) + np.cumsum(np.stack([-np.sin(ang), np.cos(ang)], -1), axis=0)
    np.testing.assert_allclose(p[0, 1:, :2], expected, atol=1e-9)


def test_axis_product_matches_the_hamilton_product() -> None:
    from motive import rotation as R
    from motive.mocap.bvh_fk import _times_axis

    rng = np.random.default_rng(4)
    q = R.normalize(rng.normal(size=(50, 4)))
    h = rng.uniform(-3, 3, size=50)
    for axis in range(3):
        e = np.zeros((50, 4))
        e[:, 0] = np.cos(h)
        e[:, 1 + axis] = np.sin(h)
        got = np.stack(_times_axis(tuple(q.T), axis, np.cos(h), np.sin(h)), -1)
        np.testing.assert_allclose(got, R.qmul(q, e), atol=1e-15)


def test_half_angle_cos_sin_through_tan() -> None:
    """cos and sin of half angles from one tan, against numpy's cos and sin (any angle, poles included)."""
    from motive.mocap.bvh_fk import _half_angle_cos_sin

    rng = np.random.default_rng(5)
    special = np.array([0.0, -0.0, 90, 180, -180, 270, 360, -360, 540, 720, 1080, 1e-300, 5e-324, 1e6, -1e12, 1e12])
    deg = np.concatenate([special, rng.uniform(-720, 720, 2000), rng.uniform(-1e12, 1e12, 200)])
    c, s = _half_angle_cos_sin(deg.copy())
    h = deg * (np.pi / 360.0)
    np.testing.assert_allclose(c, np.cos(h), rtol=0, atol=4e-16)
    np.testing.assert_allclose(s, np.sin(h), rtol=0, atol=4e-16)
    np.testing.assert_allclose(c * c + s * s, 1.0, rtol=0, atol=1e-15)
    again = deg.copy()
    c2, s2 = _half_angle_cos_sin(again, overwrite=True)
    assert s2 is again and np.array_equal(c2, c) and np.array_equal(s2, s)


def test_two_axis_product_matches_the_hamilton_product() -> None:
    from motive import rotation as R
    from motive.mocap.bvh_fk import _two_axes

    rng = np.random.default_rng(6)
    h0, h1 = rng.uniform(-3, 3, size=(2, 50))
    for a in range(3):
        for b in range(3):
            if a == b:
                continue
            e0, e1 = np.zeros((50, 4)), np.zeros((50, 4))
            e0[:, 0], e0[:, 1 + a] = np.cos(h0), np.sin(h0)
            e1[:, 0], e1[:, 1 + b] = np.cos(h1), np.sin(h1)
            got = np.stack(_two_axes(a, b, np.cos(h0), np.sin(h0), np.cos(h1), np.sin(h1)), -1)
            np.testing.assert_allclose(got, R.qmul(e0, e1), atol=1e-15)


@pytest.mark.parametrize("seed", range(4))
def test_fk_with_zero_offsets_matches_scipy(seed: int) -> None:
    """Joints with a zero OFFSET and no position channel sit at their parent (helper joints)."""
    rng = np.random.default_rng(100 + seed)
    b = random_bvh(rng, n_joints=16)
    joints = tuple(
        BVHJoint(j.name, j.parent, np.zeros(3) if rng.random() < 0.5 else j.offset, j.channels, j.end_site)
        for j in b.joints
    )
    b = BVH(joints, b.frame_time, b.motion, b.position_mode)
    assert any(not j.offset.any() and not any(c.endswith("position") for c in j.channels) for j in b.joints[1:])
    q, p = forward_kinematics(b)
    R_ref, P_ref = scipy_fk(b)
    R = Rotation.from_quat(q.reshape(-1, 4), scalar_first=True).as_matrix().reshape(R_ref.shape)
    np.testing.assert_allclose(R, R_ref, atol=1e-9)
    np.testing.assert_allclose(p, P_ref, atol=1e-9 * max(1.0, np.abs(P_ref).max()))
