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

from ..rotation import qmul_parts, rotate, rotate_parts
from .bvh_types import BVH, BVHError

__all__ = [
    "local_rotations",
    "local_positions",
    "forward_kinematics",
    "end_site_positions",
    "MAX_JOINT_FRAMES",
]

Array = NDArray[np.float64]
_AXIS = {"X": 0, "Y": 1, "Z": 2}

#: Largest ``frames * joints`` the pose functions compute by default (about
#: 60 bytes of result and 200 bytes of peak memory each: 2**23 is ~1.7 GB).
#: A 1 MB file can declare a hierarchy and frames whose product is billions.
MAX_JOINT_FRAMES = 2**23


def _check_size(bvh: BVH, limit: int | None) -> None:
    if limit is not None and bvh.n_frames * bvh.n_joints > limit:
        raise BVHError(
            f"poses of {bvh.n_frames} frames x {bvh.n_joints} joints = {bvh.n_frames * bvh.n_joints:,} "
            f"joint-frames exceed the limit of {limit:,} (max_joint_frames=None lifts it)"
        )


def _half_angle_cos_sin(bvh: BVH, cols: NDArray[np.int64]) -> tuple[Array, Array, NDArray[np.int64]]:
    """``cos`` and ``sin`` of half the angle of the channels ``cols``, and each channel's row in them.

    Returns ``cos, sin`` of shape ``(R, F)`` and ``row`` of length ``C``: channel
    ``c``'s values are ``cos[row[c]]``. Channels constant over the frames
    (common: unused fingers, fixed channels) are evaluated once and
    broadcast; the others are computed straight into their rows.
    """
    m = bvh.motion
    F = bvh.n_frames
    row = np.full(bvh.n_channels, -1, dtype=np.int64)
    const = (m[:, cols] == m[:1, cols]).all(axis=0) if F else np.ones(len(cols), dtype=bool)
    var_cols, const_cols = cols[~const], cols[const]
    V = len(var_cols)
    row[var_cols] = np.arange(V)
    row[const_cols] = V + np.arange(len(const_cols))
    cos, sin = np.empty((len(cols), F)), np.empty((len(cols), F))
    if F:
        h = m[:, var_cols].T * (np.pi / 360.0)
        np.cos(h, out=cos[:V])
        np.sin(h, out=sin[:V])
        h0 = m[0, const_cols] * (np.pi / 360.0)
        cos[V:] = np.cos(h0)[:, None]
        sin[V:] = np.sin(h0)[:, None]
    return cos, sin, row


def _times_axis(q: tuple, axis: int, c: Array, s: Array) -> tuple:
    """``q * (c, s e_axis)``: the Hamilton product (:func:`~motive.rotation.qmul_parts`) with a
    rotation about one coordinate axis, its zero components dropped (12 array operations, not 28).
    """
    w, x, y, z = q
    if axis == 0:
        return (w * c - x * s, w * s + x * c, y * c + z * s, z * c - y * s)
    if axis == 1:
        return (w * c - y * s, x * c - z * s, w * s + y * c, z * c + x * s)
    return (w * c - z * s, x * c + y * s, y * c - x * s, w * s + z * c)


def _local_rotation_parts(bvh: BVH) -> Array:
    """Local rotations as component planes ``(4, J, F)``: ``w, x, y, z`` each ``(J, F)``.

    Joints are grouped by their rotation-channel order (``"ZYX"``, ``"ZXY"``,
    ``""``...): one vectorised product per group and channel, never a loop
    over frames.
    """
    F, J = bvh.n_frames, bvh.n_joints
    out = np.zeros((4, J, F))
    groups: dict[str, tuple[list[int], list[list[int]]]] = {}
    for ji, (start, j) in enumerate(zip(bvh.channel_starts, bvh.joints)):
        rot = [(c[0], start + ci) for ci, c in enumerate(j.channels) if c.endswith("rotation")]
        order = "".join(a for a, _ in rot)
        idx, cols = groups.setdefault(order, ([], []))
        idx.append(ji)
        cols.append([col for _, col in rot])
    if "" in groups:
        out[0, groups.pop("")[0]] = 1.0
    if not groups:
        return out
    rot_cols = np.array(sorted(c for _, cols in groups.values() for cc in cols for c in cc), dtype=np.int64)
    cos, sin, row = _half_angle_cos_sin(bvh, rot_cols)
    for order, (idx, cols) in groups.items():
        ridx = row[np.array(cols).T]  # (len(order), n)
        a = _AXIS[order[0]]
        c, s = cos[ridx[0]], sin[ridx[0]]
        q: tuple = (c, *(s if i == a else 0.0 for i in range(3)))
        for k in range(1, len(order)):
            q = _times_axis(q, _AXIS[order[k]], cos[ridx[k]], sin[ridx[k]])
        for i in range(4):
            out[i, idx] = q[i]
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
    return np.ascontiguousarray(_local_rotation_parts(bvh).transpose(2, 1, 0))


def _local_position_parts(bvh: BVH) -> Array:
    """Local translations as component planes ``(3, J, F)``."""
    F, J = bvh.n_frames, bvh.n_joints
    out = np.empty((3, J, F))
    out[:] = bvh.offsets.T[:, :, None]
    add = bvh.position_mode == "add"
    for ji, (start, j) in enumerate(zip(bvh.channel_starts, bvh.joints)):
        for ci, c in enumerate(j.channels):
            if c.endswith("position"):
                a = _AXIS[c[0]]
                if add:
                    out[a, ji] += bvh.motion[:, start + ci]
                else:
                    out[a, ji] = bvh.motion[:, start + ci]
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
    return np.ascontiguousarray(_local_position_parts(bvh).transpose(2, 1, 0))


def _depths(parents: NDArray[np.int64]) -> NDArray[np.int64]:
    """Depth of every joint (0 for roots); parents precede their children."""
    depth = np.zeros(len(parents), dtype=np.int64)
    for i, p in enumerate(parents.tolist()):
        depth[i] = 0 if p < 0 else depth[p] + 1
    return depth


def forward_kinematics(bvh: BVH, *, max_joint_frames: int | None = MAX_JOINT_FRAMES) -> tuple[Array, Array]:
    """Global orientations and positions of all joints over all frames.

    Joints of equal depth are computed together, on component planes
    ``(J, F)``, so the Python loop runs once per level of the hierarchy,
    never per frame.

    Parameters
    ----------
    bvh : BVH
    max_joint_frames : int or None
        Refuse (:class:`~motive.mocap.bvh_types.BVHError`, with the numbers)
        a BVH with more ``frames * joints`` than this; default
        :data:`MAX_JOINT_FRAMES`. ``None`` for no limit.

    Returns
    -------
    orientations : ndarray, shape ``(F, J, 4)``
        World orientation of each joint's frame, unit quaternions ``(w, x, y, z)``.
    positions : ndarray, shape ``(F, J, 3)``
        World position of each joint, the BVH's length unit.
    """
    _check_size(bvh, max_joint_frames)
    parents = bvh.parents
    depth = _depths(parents)
    n_levels = int(depth.max(initial=-1)) + 1
    if n_levels <= _LEVEL_LOOP_MAX:
        gq, gp = _fk_by_levels(bvh, parents, depth)
    else:
        gq, gp = _fk_by_doubling(bvh, parents)
    # frames first: (4, J, F) -> (F, J, 4), one component at a time (no second full copy)
    F, J = bvh.n_frames, bvh.n_joints
    orient, pos = np.empty((F, J, 4)), np.empty((F, J, 3))
    for i in range(4):
        orient[:, :, i] = gq[i].T
    for i in range(3):
        pos[:, :, i] = gp[i].T
    return orient, pos


#: Hierarchies up to this many levels are computed level by level; deeper ones
#: (a 1 MB file can nest 40,000 joints) by pointer doubling in log2(depth) rounds.
_LEVEL_LOOP_MAX = 48


def _fk_by_levels(bvh: BVH, parents: NDArray[np.int64], depth: NDArray[np.int64]) -> tuple[Array, Array]:
    """Global planes ``(4, J, F)``, ``(3, J, F)``: one vectorised step per level of the hierarchy."""
    # joints sorted by depth: every level is a contiguous block, its parents are in earlier blocks
    order = np.argsort(depth, kind="stable")
    rank = np.empty_like(order)
    rank[order] = np.arange(len(order))
    lq = _local_rotation_parts(bvh)
    lp = _local_position_parts(bvh)
    gq = np.empty_like(lq)
    gp = np.empty_like(lp)
    bounds = np.searchsorted(depth[order], np.arange(int(depth.max(initial=0)) + 2))
    for lo, hi in zip(bounds[:-1], bounds[1:]):
        idx = order[lo:hi]
        par = parents[idx]
        if par[0] < 0:  # the roots' level
            gq[:, idx] = lq[:, idx]
            gp[:, idx] = lp[:, idx]
            continue
        pq = tuple(gq[:, par])
        q = qmul_parts(pq, tuple(lq[:, idx]))
        v = rotate_parts(pq, tuple(lp[:, idx]))
        for i in range(4):
            gq[i, idx] = q[i]
        for i in range(3):
            gp[i, idx] = gp[i, par] + v[i]
    return gq, gp


def _fk_by_doubling(bvh: BVH, parents: NDArray[np.int64]) -> tuple[Array, Array]:
    """Global planes by pointer doubling: each round composes every joint with its current ancestor.

    Joint ``i`` holds its transform relative to ancestor ``a[i]`` (first the
    parent: the local transform); a round replaces it by ``T[a[i]] * T[i]``
    and ``a[i]`` by ``a[a[i]]``, so after ``ceil(log2(depth + 1))`` rounds
    every joint is relative to the world.
    """
    q = _local_rotation_parts(bvh)
    p = _local_position_parts(bvh)
    anc = parents.copy()
    while True:
        live = np.flatnonzero(anc >= 0)
        if live.size == 0:
            return q, p
        a = anc[live]
        aq = tuple(q[:, a])
        nq = qmul_parts(aq, tuple(q[:, live]))
        nv = rotate_parts(aq, tuple(p[:, live]))
        pa = p[:, a]
        for i in range(4):
            q[i, live] = nq[i]
        for i in range(3):
            p[i, live] = pa[i] + nv[i]
        anc[live] = anc[a]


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
