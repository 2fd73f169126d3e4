"""A captured BVH file as a trajectory on the default body, for recognition (no fitting)."""

from __future__ import annotations

import os
from pathlib import Path

from ..kinematics import Trajectory, forward_kinematics
from ..movement import SuperMovement


def read_trajectory(path: str | os.PathLike[str], skeleton: str | None = None) -> Trajectory:
    """Read ``path`` (BVH), retarget it onto the default body and run forward kinematics.

    The recogniser reads the trajectory itself; fitting simple movements
    (:func:`motive.mocap.load_capture`) is for import and storage only.
    """
    from ..mocap import read_bvh, retarget_bvh  # noqa: PLC0415

    p = Path(path)
    bvh = read_bvh(p, strict=False)
    r = retarget_bvh(bvh, skeleton, None, face_forward=True)
    g, pos = forward_kinematics(r.body, r.local, r.root_positions)
    return Trajectory(r.times, r.body.joints, r.local, g, pos, r.body, SuperMovement(()))
