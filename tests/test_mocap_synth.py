"""Synthetic captures for the mocap tests: a motive movement written as a BVH with foreign conventions.

A movement sampled on the default body gives body-frame orientations ``O_j(t)``.
The capture gives every joint its own frame ``G_j = W O_j B_j``: ``B_j`` turns
the joint's local X onto its segment (so the rest offsets lie along local X,
as in the Bandai files) with a random twist, ``W`` is the capture's world
(turned about the vertical, optionally Z up), and lengths are in centimetres.
Local rotations are written as ZXY Euler angles computed with scipy, not with
motive, so retargeting must undo all of it.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from motive.body import default_body
from motive.mocap.bvh import BVH, BVHJoint

BANDAI_NAMES = {
    "hip": "Hips", "spine": "Spine", "neck": "Neck", "head": "Head",
    "right_shoulder": "UpperArm_R", "right_elbow": "LowerArm_R", "right_wrist": "Hand_R", "right_hand": "Fingers_R",
    "left_shoulder": "UpperArm_L", "left_elbow": "LowerArm_L", "left_wrist": "Hand_L", "left_hand": "Fingers_L",
    "right_hip": "UpperLeg_R", "right_knee": "LowerLeg_R", "right_ankle": "Foot_R", "right_toe": "Toes_R",
    "left_hip": "UpperLeg_L", "left_knee": "LowerLeg_L", "left_ankle": "Foot_L", "left_toe": "Toes_L",
}

MIXAMO_NAMES = {
    "hip": "mixamorig:Hips", "spine": "mixamorig:Spine1", "neck": "mixamorig:Neck", "head": "mixamorig:HeadTop_End",
    **{f"{s}_{j}": f"mixamorig:{S}{m}" for s, S in (("right", "Right"), ("left", "Left"))
       for j, m in (("shoulder", "Arm"), ("elbow", "ForeArm"), ("wrist", "Hand"), ("hand", "HandMiddle1"),
                    ("hip", "UpLeg"), ("knee", "Leg"), ("ankle", "Foot"), ("toe", "ToeBase"))},
}


def _sq(q: np.ndarray) -> Rotation:
    return Rotation.from_quat(np.array(q, dtype=np.float64).reshape(-1, 4), scalar_first=True)


def capture_bvh(orientations: np.ndarray, root: np.ndarray, names: dict[str, str], frame_time: float = 1 / 30,
                *, yaw_deg: float = 0.0, z_up: bool = False, unit: float = 100.0, seed: int = 0,
                along_x: bool = True) -> BVH:
    """A BVH whose FK equals the default body's motion ``orientations`` ``(T, J, 4)``, root ``(T, 3)`` metres."""
    body = default_body()
    T, J = orientations.shape[:2]
    rng = np.random.default_rng(seed)
    W = Rotation.from_euler("y", yaw_deg, degrees=True)
    if z_up:
        W = Rotation.from_euler("x", 90, degrees=True) * W  # +y (motive up) becomes +z
    B = []
    for j in range(J):
        kids = [k for k in range(J) if body.parents[k] == j]
        d = body.offsets[kids[0]] if kids else np.array([0.0, 1.0, 0.0])
        d = d / np.linalg.norm(d)
        twist = Rotation.from_rotvec(rng.uniform(-np.pi, np.pi) * np.array([1.0, 0.0, 0.0]))
        if along_x:
            swing, _ = Rotation.align_vectors([d], [[1.0, 0.0, 0.0]])
            B.append(swing * twist)
        else:
            B.append(Rotation.from_rotvec(rng.normal(size=3)))
    G = [W * _sq(orientations[:, j]) * B[j] for j in range(J)]
    joints = []
    cols = []
    for j in range(J):
        p = int(body.parents[j])
        name = names.get(body.joints[j], f"Extra_{body.joints[j]}")
        if p < 0:
            off = W.apply(np.array(body.root_position)) * unit
            joints.append(BVHJoint(name, -1, off, ("Xposition", "Yposition", "Zposition", "Zrotation", "Xrotation", "Yrotation")))
            local = G[j]
            cols.append(W.apply(np.array(root)) * unit)
        else:
            off = B[p].inv().apply(np.array(body.offsets[j])) * unit
            leaf = not any(body.parents[k] == j for k in range(J))
            joints.append(BVHJoint(name, p, off, ("Zrotation", "Xrotation", "Yrotation"), np.zeros(3) if leaf else None))
            local = G[p].inv() * G[j]
        cols.append(local.as_euler("ZXY", degrees=True))
    return BVH(tuple(joints), frame_time, np.concatenate(cols, axis=1))


def example_capture(names: dict[str, str] | None = None, **kw) -> BVH:
    """:func:`example_motion` standing in place (the default body's root position every frame) as a BVH capture
    on the ``names`` skeleton (default :data:`BANDAI_NAMES`); ``kw`` as :func:`capture_bvh` takes them."""
    tr, _ = example_motion()
    root = np.tile(default_body().root_position, (len(tr.times), 1))
    return capture_bvh(tr.orientations, root, BANDAI_NAMES if names is None else names, **kw)


# -- the helper's own check -------------------------------------------------

def example_motion(initial=None):
    """A movement touching arms, legs, spine and the hip turn, sampled at 30 Hz on the default body."""
    from motive import rotation as R
    from motive.kinematics import sample
    from motive.movement import SimpleMovement, super_movement
    from motive.timing import Ease

    ez = Ease("in_out")
    m = super_movement({
        "right_shoulder": [(0.2, SimpleMovement(2.6, (-1, 0, 0), ez, 1.0)), (0.2, SimpleMovement(0.6, (0, 1, 0), ez, 0.5))],
        "right_elbow": [(0.5, SimpleMovement(1.2, (-1, 0, 0), ez, 0.6))],
        "left_shoulder": [(0.0, SimpleMovement(0.8, (0, 0, 1), ez, 0.8))],
        "spine": [(0.3, SimpleMovement(0.3, (1, 0, 0), ez, 0.7))],
        "hip": [(0.1, SimpleMovement(0.5, (0, 1, 0), ez, 1.2))],
        "left_hip": [(0.4, SimpleMovement(0.9, (-1, 0, 0), ez, 0.6))],
        "left_knee": [(0.5, SimpleMovement(1.0, (1, 0, 0), ez, 0.5))],
        "right_wrist": [(0.6, SimpleMovement(0.5, (0, 1, 0), ez, 0.4))],
    })
    _ = R
    return sample(m, rate=30.0, initial=initial), m


def test_synthetic_capture_reproduces_the_motion() -> None:
    from motive.mocap.bvh import forward_kinematics

    tr, _ = example_motion()
    root = np.tile(default_body().root_position, (len(tr.times), 1))
    b = capture_bvh(tr.orientations, root, BANDAI_NAMES, yaw_deg=70, unit=100.0)
    _, p = forward_kinematics(b)
    W = Rotation.from_euler("y", 70, degrees=True)
    np.testing.assert_allclose(p / 100.0, W.apply(tr.positions.reshape(-1, 3)).reshape(p.shape), atol=1e-9)
    # limbs along local X in the rest offsets (as in the Bandai files)
    for j in b.joints[1:]:
        if np.linalg.norm(j.offset) > 0 and b.joints[j.parent].name not in ("Hips", "Neck"):
            assert abs(j.offset[0]) == pytest.approx(np.linalg.norm(j.offset))
