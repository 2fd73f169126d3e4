"""Local poses and forward kinematics of BVH skeletons, vectorised over frames.

Quaternions are scalar first ``(w, x, y, z)``, Hamilton product (see
:mod:`motive.rotation`). A joint's local rotation is the product of its
rotation channels in the listed order (intrinsic Euler angles, degrees in the
file); its global orientation is ``global[parent] * local`` and its global
position ``pos[parent] + rotate(global[parent], local_position)``, with roots
placed in the world frame. Lengths stay in the BVH's unit.

Everything is computed on component planes: ``w, x, y, z`` each ``(J, F)``
(joints by frames), vectorised over frames and over the joints of one level
of the hierarchy, never a Python loop per frame. :func:`forward_kinematics`
works through the frames in blocks of :data:`FK_CHUNK_JOINT_FRAMES`
joint-frames, so its memory is its result plus a bounded amount; every pose
function refuses more than :data:`MAX_JOINT_FRAMES` joint-frames by default.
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
    "FK_BYTES_PER_JOINT_FRAME",
    "FK_CHUNK_JOINT_FRAMES",
]

Array = NDArray[np.float64]
_AXIS = {"X": 0, "Y": 1, "Z": 2}

#: Bytes of the result per joint-frame: an orientation (4 doubles) and a position (3 doubles).
FK_BYTES_PER_JOINT_FRAME = 56

#: Joint-frames computed at a time (frames are independent: the poses are computed a block of frames at a
#: time, written into the result). The temporaries of one block take at most about 300 bytes a joint-frame
#: (the pointer-doubling rounds of a deep chain), so ``2**18`` is ~80 MB whatever the size of the clip;
#: a block holds at least one frame (with :data:`~motive.mocap.bvh_types.MAX_JOINTS` joints, ~30 MB).
FK_CHUNK_JOINT_FRAMES = 2**18

#: Largest ``frames * joints`` :func:`forward_kinematics` computes by default: 2**23. The memory this takes
#: is the result, ``FK_BYTES_PER_JOINT_FRAME`` (56) bytes a joint-frame (470 MB), the blocks' temporaries
#: (:data:`FK_CHUNK_JOINT_FRAMES`, ~80 MB) and the hierarchy's per-joint arrays (the joints are at most
#: :data:`~motive.mocap.bvh_types.MAX_JOINTS`, ~2 KB each as read: 200 MB): under 1 GB beside the clip's
#: own motion (8 bytes a channel-frame), so the largest accepted clip runs in a 2 GB address space.
#: A 1 MB file can declare a hierarchy and frames whose product is billions.
MAX_JOINT_FRAMES = 2**23


def _check_size(bvh: BVH, limit: int | None) -> None:
    if limit is not None and bvh.n_frames * bvh.n_joints > limit:
        raise BVHError(
            f"poses of {bvh.n_frames} frames x {bvh.n_joints} joints = {bvh.n_frames * bvh.n_joints:,} "
            f"joint-frames exceed the limit of {limit:,} (max_joint_frames=None lifts it)"
        )


def _half_angle_cos_sin(angles_deg: Array, *, overwrite: bool = False) -> tuple[Array, Array]:
    """``cos`` and ``sin`` of half of each angle (degrees), same shape as ``angles_deg``.

    Through the tangent of a quarter of the angle, ``t = tan(h / 2)``:
    ``cos h = 2 / (1 + t^2) - 1``, ``sin h = 2 t / (1 + t^2)``: one
    transcendental call instead of two (and numpy's float64 ``tan`` is the
    faster one: 8 times its ``sin`` where ``tan`` has a SIMD loop, as with
    AVX-512). ``h / 2`` is exactly half of the
    half angle the direct form evaluates (``pi / 720 = (pi / 360) / 2``), and
    both identities stay within a few units in the last place for every
    ``t`` (``tan`` of a finite double is finite, ``t^2`` cannot overflow).
    ``overwrite=True`` lets the sine take the place of ``angles_deg``.
    """
    t = np.multiply(angles_deg, np.pi / 720.0, out=angles_deg if overwrite else None)
    np.tan(t, out=t)
    r = np.multiply(t, t)
    r += 1.0
    np.divide(2.0, r, out=r)  # 2 / (1 + t^2)
    s = np.multiply(t, r, out=t)
    r -= 1.0  # (1 - t^2) / (1 + t^2)
    return r, s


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


def _two_axes(a: int, b: int, c0: Array, s0: Array, c1: Array, s1: Array) -> tuple:
    """``(c0, s0 e_a) * (c1, s1 e_b)`` for two different axes ``a != b``: four products, as
    ``e_a . e_b = 0`` and ``e_a x e_b = +-e_k`` (``+`` for the cyclic pairs xy, yz, zx)."""
    q: list = [c0 * c1, None, None, None]
    q[1 + a] = s0 * c1
    q[1 + b] = c0 * s1
    q[4 - a - b] = s0 * s1 if (b - a) % 3 == 1 else -(s0 * s1)
    return tuple(q)


def _channel_product(q: tuple | None, axes: list[int], c: Array, s: Array) -> tuple:
    """``q * r_0 * r_1 * ...`` with ``r_k = (c[k], s[k] e_{axes[k]})``: a joint's channel
    rotations in their listed order applied to ``q``; ``q=None`` for their product alone."""
    k = 0
    if q is None:
        if len(axes) == 1:
            return (c[0], *(s[0] if i == axes[0] else 0.0 for i in range(3)))
        q, k = _two_axes(axes[0], axes[1], c[0], s[0], c[1], s[1]), 2
    for k in range(k, len(axes)):
        q = _times_axis(q, axes[k], c[k], s[k])
    return q


def _rotation_columns(bvh: BVH) -> list[tuple[str, list[int]]]:
    """Per joint, its rotation axes (``"ZYX"``, ``""``...) and their motion columns, in the listed order."""
    out = []
    for start, j in zip(bvh.channel_starts, bvh.joints):
        rot = [(c[0], start + k) for k, c in enumerate(j.channels) if c.endswith("rotation")]
        out.append(("".join(a for a, _ in rot), [col for _, col in rot]))
    return out


def _by_order(joints: list[int], rot: list[tuple[str, list[int]]]) -> dict[str, list[int]]:
    """``joints`` grouped by rotation order (``"ZYX"``, ``""``...), each group in the given order."""
    out: dict[str, list[int]] = {}
    for ji in joints:
        out.setdefault(rot[ji][0], []).append(ji)
    return out


class _HalfAngles:
    """Half-angle ``cos`` and ``sin`` of the rotation channels of ``joints``, group by group.

    The channels' degrees are gathered once, in rows that follow ``joints``
    and, per joint, its rotation channels in file order; ``cos`` and ``sin``
    are computed when a group asks (:meth:`of`), in temporaries of the
    group's size, which stay in the CPU's caches.
    """

    def __init__(self, bvh: BVH, joints: list[int], rot: list[tuple[str, list[int]]]) -> None:
        self.first = [0] * bvh.n_joints  # row of each joint's first channel
        self.rot = rot
        cols: list[int] = []
        for ji in joints:
            self.first[ji] = len(cols)
            cols += rot[ji][1]
        self.degrees = np.ascontiguousarray(bvh.motion[:, cols].T)  # (R, F)

    def of(self, joints: list[int]) -> tuple[Array, Array]:
        """``cos, sin`` of ``joints`` (one rotation order of ``k`` axes), each ``(k, n, F)``:
        channel ``i`` of ``joints[m]`` at ``[i, m]``."""
        k = len(self.rot[joints[0]][0])
        rows = np.array([self.first[ji] for ji in joints])[None, :] + np.arange(k)[:, None]
        return _half_angle_cos_sin(self.degrees[rows], overwrite=True)


class _Plan:
    """What the pose functions derive from a hierarchy alone, worked out once for all blocks of frames.

    ``rot``: :func:`_rotation_columns`; ``offsets`` ``(J, 3)``; ``parents`` ``(J,)``; ``pos_joint``,
    ``pos_axis``, ``pos_col``: every position channel's joint, axis (0-2) and motion column;
    ``shifted``: per joint, whether a turn of its parent moves it (an offset or a position channel).
    """

    def __init__(self, bvh: BVH) -> None:
        self.rot = _rotation_columns(bvh)
        self.offsets = bvh.offsets
        self.parents = bvh.parents
        pos = [(ji, _AXIS[c[0]], start + k) for ji, (start, j) in enumerate(zip(bvh.channel_starts, bvh.joints))
               for k, c in enumerate(j.channels) if c.endswith("position")]
        self.pos_joint, self.pos_axis, self.pos_col = (np.array([p[i] for p in pos], dtype=np.intp) for i in range(3))
        has_pos = np.zeros(bvh.n_joints, dtype=bool)
        has_pos[self.pos_joint] = True
        self.shifted = (np.any(self.offsets != 0.0, axis=1) | has_pos).tolist()


def _local_rotation_parts(bvh: BVH, plan: _Plan | None = None) -> Array:
    """Local rotations as component planes ``(4, J, F)``: ``w, x, y, z`` each ``(J, F)``.

    Joints are grouped by their rotation-channel order: one vectorised
    product per group, never a loop over frames.
    """
    F, J = bvh.n_frames, bvh.n_joints
    out = np.empty((4, J, F))
    rot = (plan or _Plan(bvh)).rot
    half = _HalfAngles(bvh, list(range(J)), rot)
    for axes, joints in _by_order(list(range(J)), rot).items():
        if not axes:
            out[0, joints] = 1.0
            out[1:, joints] = 0.0
            continue
        q = _channel_product(None, [_AXIS[a] for a in axes], *half.of(joints))
        for i in range(4):
            out[i, joints] = q[i]
    return out


def local_rotations(bvh: BVH, *, max_joint_frames: int | None = MAX_JOINT_FRAMES) -> Array:
    """Local rotation of every joint in every frame.

    Parameters
    ----------
    bvh : BVH
    max_joint_frames : int or None
        As for :func:`forward_kinematics` (default :data:`MAX_JOINT_FRAMES`).

    Returns
    -------
    ndarray, shape ``(F, J, 4)``
        Unit quaternions ``(w, x, y, z)``; identity for joints without
        rotation channels. For channels ``Zrotation Xrotation Yrotation`` with
        angles ``(a, b, c)`` degrees the result is ``qz(a) * qx(b) * qy(c)``.
    """
    _check_size(bvh, max_joint_frames)
    return np.ascontiguousarray(_local_rotation_parts(bvh).transpose(2, 1, 0))


def _translations(bvh: BVH, joints: list[int], plan: _Plan) -> Array:
    """Local translations of ``joints`` as planes ``(3, n, F)``; ``(3, n, 1)`` (their OFFSETs)
    when none of them has a position channel."""
    out = plan.offsets[joints].T[:, :, None]
    if not plan.pos_joint.size:
        return out
    row = np.full(bvh.n_joints, -1, dtype=np.intp)
    row[joints] = np.arange(len(joints))
    r = row[plan.pos_joint]
    sel = r >= 0
    if not sel.any():
        return out
    r, a, col = r[sel], plan.pos_axis[sel], plan.pos_col[sel]
    out = np.repeat(out, bvh.n_frames, axis=2)
    values = bvh.motion[:, col].T  # (m, F); a joint's channels are distinct: no (axis, row) twice
    if bvh.position_mode == "add":
        out[a, r] += values
    else:
        out[a, r] = values
    return out


def _local_position_parts(bvh: BVH, plan: _Plan | None = None) -> Array:
    """Local translations as component planes ``(3, J, F)``."""
    out = np.empty((3, bvh.n_joints, bvh.n_frames))
    out[:] = _translations(bvh, list(range(bvh.n_joints)), plan or _Plan(bvh))
    return out


def local_positions(bvh: BVH, *, max_joint_frames: int | None = MAX_JOINT_FRAMES) -> Array:
    """Local translation of every joint from its parent in every frame.

    Parameters
    ----------
    bvh : BVH
        ``bvh.position_mode`` decides how position channels combine with the
        OFFSET: ``"replace"`` (the channel value is the component) or
        ``"add"`` (offset plus channel). Components without a channel keep the
        OFFSET.
    max_joint_frames : int or None
        As for :func:`forward_kinematics` (default :data:`MAX_JOINT_FRAMES`).

    Returns
    -------
    ndarray, shape ``(F, J, 3)``
        In the BVH's length unit.
    """
    _check_size(bvh, max_joint_frames)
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
    plan = _Plan(bvh)
    parents = plan.parents
    depth = _depths(parents)
    n_levels = int(depth.max(initial=-1)) + 1
    F, J = bvh.n_frames, bvh.n_joints
    orientations, positions = np.empty((F, J, 4)), np.empty((F, J, 3))
    step = max(1, FK_CHUNK_JOINT_FRAMES // max(J, 1))
    for f0 in range(0, F, step):
        block = bvh if step >= F else _Frames(bvh, f0, min(f0 + step, F))
        if n_levels <= _LEVEL_LOOP_MAX:
            gq, gp = _fk_by_levels(block, parents, depth, plan)
        else:
            gq, gp = _fk_by_doubling(block, parents, plan)
        # frames first: (4, J, n) -> (n, J, 4) (numpy copies a transposed view in blocks)
        orientations[f0:f0 + step] = gq.transpose(2, 1, 0)
        positions[f0:f0 + step] = gp.transpose(2, 1, 0)
        del gq, gp
    return orientations, positions


class _Frames:
    """Frames ``f0`` to ``f1`` of a BVH, with what the pose functions read of it (no copy, no checks)."""

    def __init__(self, bvh: BVH, f0: int, f1: int) -> None:
        self.joints, self.position_mode = bvh.joints, bvh.position_mode
        self.channel_starts, self.n_joints = bvh.channel_starts, bvh.n_joints
        self.motion = bvh.motion[f0:f1]
        self.n_frames = f1 - f0


#: Hierarchies up to this many levels are computed level by level; deeper ones
#: (a 1 MB file can nest 40,000 joints) by pointer doubling in log2(depth) rounds.
_LEVEL_LOOP_MAX = 48


def _rows(idx: list[int]) -> list[int] | slice:
    """``idx`` as a slice when it is a run of consecutive joints (indexing then gives a view)."""
    if idx and idx[-1] - idx[0] == len(idx) - 1 and all(b == a + 1 for a, b in zip(idx, idx[1:])):
        return slice(idx[0], idx[-1] + 1)
    return idx


def _planes(v: Array, F: int) -> Array:
    """``v`` ``(3, n, 1)`` or ``(3, n, F)`` as whole planes ``(3, n, F)``: numpy's loops over
    ``(n, F) x (n, 1)`` are slower than the copy."""
    return v if v.shape[2] == F else np.repeat(v, F, axis=2)


def _fk_by_levels(bvh: BVH, parents: NDArray[np.int64], depth: NDArray[np.int64],
                  plan: _Plan | None = None) -> tuple[Array, Array]:
    """Global planes ``(4, J, F)``, ``(3, J, F)``.

    One vectorised step per level of the hierarchy (and rotation order in
    it). A joint's channel rotations are applied to its parent's orientation
    one axis at a time (:func:`_times_axis`): no local quaternion is formed.
    Temporaries are a level's size, not the whole pose's.
    """
    F, J = bvh.n_frames, bvh.n_joints
    gq, gp = np.empty((4, J, F)), np.empty((3, J, F))
    plan = plan or _Plan(bvh)  # (worked out once when the frames come in blocks)
    rot, shifted = plan.rot, plan.shifted
    order = np.argsort(depth, kind="stable")
    half = _HalfAngles(bvh, order.tolist(), rot)
    bounds = np.searchsorted(depth[order], np.arange(int(depth.max(initial=0)) + 2)).tolist()
    # joints a turn of the parent moves (plan.shifted): those with a translation (helper joints often have none)
    for lo, hi in zip(bounds[:-1], bounds[1:]):
        level = order[lo:hi].tolist()  # ascending joint indices
        rows = _rows(level)
        pq: Array | None = None
        if not lo:  # the roots
            gp[:, rows] = _planes(_translations(bvh, level, plan), F)
        else:  # turned and moved by the parents
            ps = parents[level]
            pq = gq[:, ps]
            turn = [m for m, ji in enumerate(level) if shifted[ji]]
            if len(turn) < len(level):  # the others sit where their parent is
                gp[:, rows] = gp[:, ps]
            if turn:
                moved = [level[m] for m in turn]
                v = rotate_parts(tuple(pq[:, turn] if len(turn) < len(level) else pq),
                                 tuple(_planes(_translations(bvh, moved, plan), F)))
                for i, vi in enumerate(v):
                    vi += gp[i, ps[turn]]
                    gp[i, _rows(moved)] = vi
        for axes, joints in _by_order(level, rot).items():
            whole = len(joints) == len(level)  # the level has one rotation order
            jr = rows if whole else joints
            sub = None if pq is None else pq if whole else pq[:, np.searchsorted(level, joints)]
            if not axes:
                gq[:, jr] = np.array([1.0, 0.0, 0.0, 0.0])[:, None, None] if sub is None else sub
                continue
            q = _channel_product(None if sub is None else tuple(sub), [_AXIS[a] for a in axes], *half.of(joints))
            for i in range(4):
                gq[i, jr] = q[i]
    return gq, gp


def _fk_by_doubling(bvh: BVH, parents: NDArray[np.int64], plan: _Plan | None = None) -> tuple[Array, Array]:
    """Global planes by pointer doubling: each round composes every joint with its current ancestor.

    Joint ``i`` holds its transform relative to ancestor ``a[i]`` (first the
    parent: the local transform); a round replaces it by ``T[a[i]] * T[i]``
    and ``a[i]`` by ``a[a[i]]``, so after ``ceil(log2(depth + 1))`` rounds
    every joint is relative to the world.
    """
    plan = plan or _Plan(bvh)
    q = _local_rotation_parts(bvh, plan)
    p = _local_position_parts(bvh, plan)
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
