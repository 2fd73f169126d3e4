"""Local poses and forward kinematics of BVH skeletons, vectorised over frames.

Quaternions are scalar first ``(w, x, y, z)``, Hamilton product (see
:mod:`motive.rotation`). A joint's local rotation is the product of its
rotation channels in the listed order (intrinsic Euler angles, degrees in the
file); its global orientation is ``global[parent] * local`` and its global
position ``pos[parent] + rotate(global[parent], local_position)``, with roots
placed in the world frame. Lengths stay in the BVH's unit.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from ..rotation import identity, qmul, rotate
from .bvh_types import BVH

__all__ = ["local_rotations", "local_positions", "forward_kinematics", "end_site_positions"]

Array = NDArray[np.float64]
_AXIS = {"X": 0, "Y": 1, "Z": 2}


def _local_rotations_jf(bvh: BVH) -> Array:
    """Local rotations in joint-major layout ``(J, F, 4)``."""
    F, J = bvh.n_frames, bvh.n_joints
    # up to three rotation "slots" per joint, in listed order; column C is a zero angle
    C = bvh.n_channels
    cols = np.full((3, J), C, dtype=np.int64)
    axes = np.zeros((3, J, 3))
    for ji, (start, j) in enumerate(zip(bvh.channel_starts, bvh.joints)):
        k = 0
        for ci, c in enumerate(j.channels):
            if c.endswith("rotation"):
                cols[k, ji] = start + ci
                axes[k, ji, _AXIS[c[0]]] = 1.0
                k += 1
    half = np.zeros((C + 1, F))
    half[:C] = bvh.motion.T
    half *= np.pi / 360.0  # degrees -> half-angle radians
    cos, sin = np.cos(half), np.sin(half)
    out: Array | None = None
    for k in range(3):
        if (cols[k] == C).all():
            break
        q = np.empty((J, F, 4))
        q[..., 0] = cos[cols[k]]
        q[..., 1:] = sin[cols[k]][..., None] * axes[k][:, None, :]
        out = q if out is None else qmul(out, q)
    if out is None:
        out = identity((J, F))
    return out


def local_rotations(bvh: BVH) -> Array:
    """Local rotation of every joint in every frame.

    Parameters
    ----------
    bvh : BVH

    Returns
    -------
    ndarray, shape ``(F, J, 4)``
        Unit quaternions ``(w, x, y, z)``; identity for joints without
        rotation channels. For channels ``Zrotation Xrotation Yrotation`` with
        angles ``(a, b, c)`` degrees the result is ``qz(a) * qx(b) * qy(c)``.
    """
    return np.ascontiguousarray(_local_rotations_jf(bvh).transpose(1, 0, 2))


def _local_positions_jf(bvh: BVH) -> Array:
    F, J = bvh.n_frames, bvh.n_joints
    out = np.empty((J, F, 3))
    out[:] = bvh.offsets[:, None, :]
    add = bvh.position_mode == "add"
    for ji, (start, j) in enumerate(zip(bvh.channel_starts, bvh.joints)):
        for ci, c in enumerate(j.channels):
            if c.endswith("position"):
                a = _AXIS[c[0]]
                if add:
                    out[ji, :, a] += bvh.motion[:, start + ci]
                else:
                    out[ji, :, a] = bvh.motion[:, start + ci]
    return out


def local_positions(bvh: BVH) -> Array:
    """Local translation of every joint from its parent in every frame.

    Parameters
    ----------
    bvh : BVH
        ``bvh.position_mode`` decides how position channels combine with the
        OFFSET: ``"replace"`` (the channel value is the component) or
        ``"add"`` (offset plus channel). Components without a channel keep the
        OFFSET.

    Returns
    -------
    ndarray, shape ``(F, J, 3)``
        In the BVH's length unit.
    """
    return np.ascontiguousarray(_local_positions_jf(bvh).transpose(1, 0, 2))


def _levels(parents: NDArray[np.int64]) -> list[NDArray[np.int64]]:
    depth = np.zeros(len(parents), dtype=np.int64)
    for i, p in enumerate(parents):
        depth[i] = 0 if p < 0 else depth[p] + 1
    return [np.flatnonzero(depth == d) for d in range(int(depth.max()) + 1)] if len(parents) else []


def forward_kinematics(bvh: BVH) -> tuple[Array, Array]:
    """Global orientations and positions of all joints over all frames.

    Joints of equal depth are computed together, so the Python loop runs once
    per level of the hierarchy, never per frame.

    Parameters
    ----------
    bvh : BVH

    Returns
    -------
    orientations : ndarray, shape ``(F, J, 4)``
        World orientation of each joint's frame, unit quaternions ``(w, x, y, z)``.
    positions : ndarray, shape ``(F, J, 3)``
        World position of each joint, the BVH's length unit.
    """
    lq = _local_rotations_jf(bvh)  # (J, F, 4): gathers by joint are contiguous
    lp = _local_positions_jf(bvh)
    parents = bvh.parents
    gq = np.empty_like(lq)
    gp = np.empty_like(lp)
    for level in _levels(parents):
        par = parents[level]
        if (par < 0).all():
            gq[level] = lq[level]
            gp[level] = lp[level]
            continue
        pq = gq[par]
        gq[level] = qmul(pq, lq[level])
        gp[level] = gp[par] + rotate(pq, lp[level])
    return (
        np.ascontiguousarray(gq.transpose(1, 0, 2)),
        np.ascontiguousarray(gp.transpose(1, 0, 2)),
    )


def end_site_positions(bvh: BVH, orientations: Array, positions: Array) -> tuple[NDArray[np.int64], Array]:
    """World positions of End Sites from a forward-kinematics result.

    Parameters
    ----------
    bvh : BVH
    orientations : ndarray, shape ``(F, J, 4)``
    positions : ndarray, shape ``(F, J, 3)``

    Returns
    -------
    joints : ndarray of int, shape ``(E,)``
        Index of the joint carrying each End Site.
    sites : ndarray, shape ``(F, E, 3)``
    """
    idx = np.array([i for i, j in enumerate(bvh.joints) if j.end_site is not None], dtype=np.int64)
    if idx.size == 0:
        return idx, np.zeros((positions.shape[0], 0, 3))
    off = np.stack([bvh.joints[i].end_site for i in idx])  # type: ignore[misc]
    return idx, positions[:, idx] + rotate(orientations[:, idx], off)
