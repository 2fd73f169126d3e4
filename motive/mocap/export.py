"""Writing movements sampled on a body as BVH.

The hierarchy is the body's: one BVH joint per body joint, named as in the
body, OFFSETs the body's rest offsets (metres times ``scale``), the base as
ROOT with ``Xposition Yposition Zposition Zrotation Xrotation Yrotation`` and
every other joint with ``Zrotation Xrotation Yrotation`` (intrinsic, so the
local rotation is ``qz * qx * qy``, what :func:`~motive.mocap.bvh_fk.local_rotations`
reads back). Leaf joints (``head``, ``*_hand``, ``*_toe``) carry a zero End
Site so that players that expect one find it. Frames are the samples of
:func:`motive.kinematics.sample` at ``rate`` Hz, or any
:class:`~motive.kinematics.Trajectory`.

Because motive's bodies are at rest with identity orientations (arms
hanging, facing ``+z``, ``+y`` up), the file's rest pose is that stance and
other tools show it upright.
"""

from __future__ import annotations

import math
import warnings

import os
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .. import rotation as R
from ..body import Body, Pose, default_body
from ..kinematics import MAX_SAMPLES, check_sample_count
from ..movement import SuperMovement
from .bvh_types import BVH, MAX_FRAME_TIME, MIN_FRAME_TIME, BVHJoint
from .bvh_write import write_bvh

__all__ = ["trajectory_to_bvh", "movement_to_bvh", "export_bvh", "euler_zxy"]

Array = NDArray[np.float64]

_ROT = ("Zrotation", "Xrotation", "Yrotation")
_POS = ("Xposition", "Yposition", "Zposition")


def euler_zxy(q: ArrayLike) -> Array:
    """Intrinsic Z-X-Y angles in degrees ``(..., 3)`` of unit quaternions ``(..., 4)``.

    ``qz(a) * qx(b) * qy(c) == q`` for the returned ``(a, b, c)``.
    """
    q = np.asarray(q, dtype=np.float64)
    shape = q.shape[:-1]
    flat = q.reshape(-1, 4)
    if flat.shape[0] == 0:
        return np.zeros(shape + (3,))
    with warnings.catch_warnings():
        # at gimbal lock scipy sets the third angle to zero and says so; the
        # angles still give the same rotation, which is all a BVH needs
        warnings.simplefilter("ignore", UserWarning)
        return R.to_scipy(flat).as_euler("ZXY", degrees=True).reshape(shape + (3,))


def trajectory_to_bvh(body: Body, local: ArrayLike, frame_time: float, root_positions: ArrayLike | None = None,
                      *, scale: float = 1.0) -> BVH:
    """A BVH of ``body`` moving through local orientations ``local``.

    Parameters
    ----------
    body : Body
    local : array, shape ``(T, J, 4)``
        Local orientations in ``body.joints`` order.
    frame_time : float
        Seconds per frame.
    root_positions : array, shape ``(T, 3)``, optional
        Base positions, metres; default the body's ``root_position`` throughout.
    scale : float
        File units per metre (``100`` writes centimetres).

    Returns
    -------
    BVH
    """
    local = np.asarray(local, dtype=np.float64)
    T, J = local.shape[0], len(body)
    if local.shape != (T, J, 4):
        raise ValueError(f"expected local orientations of shape (T, {J}, 4), got {local.shape}")
    root = np.broadcast_to(body.root_position if root_positions is None else np.asarray(root_positions, dtype=np.float64),
                           (T, 3))
    # the writer wants depth-first order with contiguous subtrees
    order: list[int] = []
    stack = [0]
    kids = [[int(k) for k in np.flatnonzero(body.parents == i)] for i in range(J)]
    while stack:
        i = stack.pop()
        order.append(i)
        stack.extend(reversed(kids[i]))
    pos_in_file = {i: n for n, i in enumerate(order)}
    joints = []
    for i in order:
        p = int(body.parents[i])
        name = body.joints[i]
        if p < 0:
            joints.append(BVHJoint(name, -1, body.root_position * scale, _POS + _ROT))
        else:
            joints.append(BVHJoint(name, pos_in_file[p], body.offsets[i] * scale, _ROT,
                                   np.zeros(3) if not kids[i] else None))
    angles = euler_zxy(local[:, order])  # (T, J, 3)
    motion = np.concatenate([root * scale, angles.reshape(T, -1)], axis=1)
    return BVH(tuple(joints), float(frame_time), motion)


def movement_to_bvh(movement: SuperMovement, body: Body | None = None, initial: Pose | None = None, *,
                    rate: float = 30.0, scale: float = 1.0, max_samples: int | None = MAX_SAMPLES) -> BVH:
    """Sample ``movement`` on ``body`` at ``rate`` Hz and return it as a BVH (see :func:`trajectory_to_bvh`).

    More than ``max_samples`` frames (default :data:`motive.kinematics.MAX_SAMPLES`,
    ``None`` for no limit) raises :class:`~motive.kinematics.SampleLimitError`
    before anything is allocated.
    """
    from ..kinematics import sample

    body = default_body() if body is None else body
    if not rate > 0:
        raise ValueError(f"rate must be > 0, got {rate!r}")
    span = movement.end * rate  # a Python float: overflows to inf, never raises
    count = math.ceil(span - 1e-9) + 1.0 if math.isfinite(span) else math.inf  # the last frame at or after the end
    check_sample_count(count, max_samples, f"a {movement.end:g} s movement at {rate:g} Hz")
    if not 1.0 / MAX_FRAME_TIME <= rate <= 1.0 / MIN_FRAME_TIME:  # a BVH's frame time is bounded (bvh_types)
        raise ValueError(f"rate must be from {1.0 / MAX_FRAME_TIME:g} to {1.0 / MIN_FRAME_TIME:g} Hz, got {rate!r}")
    tr = sample(movement, body, times=np.arange(int(count)) / rate, initial=initial, max_samples=max_samples)
    return trajectory_to_bvh(body, tr.local, 1.0 / rate, scale=scale)


def export_bvh(movement: SuperMovement, path: str | os.PathLike[str], body: Body | None = None,
               initial: Pose | None = None, *, rate: float = 30.0, scale: float = 1.0,
               precision: int | None = 9, max_samples: int | None = MAX_SAMPLES) -> Path:
    """Write ``movement`` sampled on ``body`` to a BVH file; returns the path.

    ``precision`` significant digits (default 9; ``None`` for exact round trip);
    ``max_samples`` as in :func:`movement_to_bvh`.
    """
    bvh = movement_to_bvh(movement, body, initial, rate=rate, scale=scale, max_samples=max_samples)
    return write_bvh(bvh, path, precision=precision)
