"""Retargeting captured skeletons onto a motive :class:`~motive.body.Body`.

The capture's own axes and rest pose mean nothing to motive: a Bandai file
lays every limb along its joint's local X at rest, a CMU file stands in a
T-pose, a Mixamo one in a T- or A-pose. What the capture does say, in every
frame, is *where its joints are*. Retargeting therefore works from the
capture's forward kinematics in three steps, all vectorised over frames:

1. **World frame.** The capture's up axis (``y`` or ``z``, from the mapping)
   becomes motive's ``+y``. With ``face_forward`` (default) the capture is
   turned about ``+y`` so that at the reference frame its pelvis faces ``+z``
   (``left_hip - right_hip`` is the body's ``+x``, ahead is ``x cross y``).
   Lengths: only directions and the root's displacement are used; the root's
   displacement is scaled by the size ratio of the motive body to the
   capture, so centimetres, inches or metres all land on the body in metres.
2. **Segment directions.** Each mapped motive joint ``j`` with a mapped child
   ``k`` must point its segment along the capture's ``P[k] - P[j]`` (motive
   rest directions: :attr:`Body.offsets`). A joint with two or more mapped
   children (``hip``: spine and both legs; ``neck``: head and both
   shoulders) takes, per frame, the rotation that best carries its rest
   offsets onto the captured directions (Wahba's problem, SVD). A joint with
   one mapped child takes the capture's own orientation (the capture joint
   that carries that segment) times a constant alignment ``A_j``, then the
   shortest swing that makes the direction exact; so twist about a straight
   limb comes from the capture, transported through the alignment.
3. **Rest alignment.** ``A_j`` is fixed at the reference frame (default frame
   0, where captures start standing) so that there the motive joint's local
   rotation is the *anatomical* one: the shortest swing from its rest
   direction in the parent's frame, except for shoulders and hips (leg),
   whose twist is set by the plane of the bent elbow or knee when it is bent
   by more than 15 degrees (the elbow flexes about ``-x``, the knee about
   ``+x``, motive's conventions). Joints with no mapped child (a wrist when
   the capture has no fingers) keep the capture's rotation relative to frame
   0's: their local orientation at the reference frame is the identity.

So the retargeted local orientations mean what motive's mean: identity is
"standing, arms hanging, facing +z", ``quat(a, axis(-1, 0, 0))`` on a
shoulder raises the arm forward, whatever the capture's conventions. Leaf
joints of the body (``head``, ``*_hand``, ``*_toe``) move nothing and keep the
identity. Unmapped joints are carried rigidly (identity local orientation).

A mapping must cover the body: on every limb of the body, every joint but the
limb's tip (the joints that turn its segments) must have a capture joint, or
:func:`retarget_bvh` refuses it with :class:`IncompleteMappingError`, naming
the joints and limbs left out (``partial=True`` accepts it, carrying those
joints rigidly, and :attr:`Retargeted.unmapped` lists them).
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from functools import lru_cache
from typing import Mapping

import numpy as np
from numpy.typing import NDArray

from .. import rotation as R
from ..body import Body, default_body
from .bvh_fk import forward_kinematics as bvh_fk
from .bvh_types import BVH
from .presets import PRESETS, SkeletonMapping, resolve_mapping

__all__ = ["Retargeted", "IncompleteMappingError", "required_joints", "retarget_bvh", "retarget_positions", "swing",
           "wahba"]

Array = NDArray[np.float64]

#: Flexion axis (joint frame at rest) of the joint *below* a shoulder or leg's hip.
_FLEX_AXES = {"elbow": np.array([-1.0, 0.0, 0.0]), "knee": np.array([1.0, 0.0, 0.0])}
_CUE_MIN_BEND = np.radians(15.0)


@dataclass(frozen=True, eq=False)
class Retargeted:
    """A capture carried onto a motive body.

    Attributes
    ----------
    body : Body
    times : ndarray, shape ``(T,)``
        Seconds from the first frame.
    local : ndarray, shape ``(T, J, 4)``
        Local orientations of ``body.joints`` (motive conventions).
    root_positions : ndarray, shape ``(T, 3)``
        Base joint position on the body, metres (starts at ``body.root_position``).
    mapping : dict of str to str
        Motive joint -> capture joint name, as used.
    skeleton : str
        Name of the mapping (preset) used.
    fitted_joints : tuple of str
        Mapped joints that move a segment (the ones worth fitting).
    capture_positions : ndarray, shape ``(T, Jc, 3)``
        The capture's joint positions in motive's world frame, metres.
    capture_names : tuple of str
    facing_deg : float
        The capture's heading at the reference frame, degrees about ``+y``
        from ``+z``; the turn applied to face ``+z`` is its negative (none
        without ``face_forward``).
    unmapped : tuple of str
        Joints of :func:`required_joints` the mapping left out (only with
        ``partial=True``; empty otherwise). They are carried rigidly.
    unknown_twist : tuple of str
        Joints whose turn about their own segment the capture does not give
        (body order). Empty for a BVH, whose joints carry orientations. For
        joint positions (:func:`retarget_positions`): a joint whose segment
        ends a chain (a wrist aimed at a hand point with no finger points, an
        ankle at a toe point) has a known direction but an unknown twist, so
        the palm's and the sole's facing are unknown; a joint with no mapped
        child point at all (a wrist without a hand point) has an unknown
        orientation and is carried rigidly by its parent. Their values in
        ``local`` are the shortest swing from the reference frame (or the
        parent's orientation), a placeholder, not a measurement.
    dropped_frames : int
        Frames of the file left out because the skeleton was lost in them
        (joint positions only; 0 for a BVH).
    """

    body: Body
    times: Array
    local: Array
    root_positions: Array
    mapping: dict[str, str]
    skeleton: str
    fitted_joints: tuple[str, ...]
    capture_positions: Array
    capture_names: tuple[str, ...]
    facing_deg: float
    unmapped: tuple[str, ...] = ()
    unknown_twist: tuple[str, ...] = ()
    dropped_frames: int = 0

    @property
    def frame_time(self) -> float:
        """Seconds per frame."""
        return float(self.times[1] - self.times[0]) if len(self.times) > 1 else 0.0

    def positions(self, *, in_place: bool = False) -> tuple[Array, Array]:
        """Body-frame orientations ``(T, J, 4)`` and positions ``(T, J, 3)`` on the body.

        ``in_place=True`` keeps the base at ``body.root_position`` (as a sampled
        movement does); otherwise the base follows the capture's root.
        """
        from ..kinematics import forward_kinematics

        return forward_kinematics(self.body, self.local, None if in_place else self.root_positions)


def _unit(v: Array) -> Array:
    n = np.sqrt(np.einsum("...i,...i->...", v, v))[..., None]
    return v / np.where(n < 1e-12, 1.0, n)


def _cross(a: Array, b: Array) -> Array:
    """``a x b`` over the last axis, broadcasting (written out: np.cross costs more on small arrays)."""
    out = np.empty(np.broadcast_shapes(a.shape, b.shape))
    out[..., 0] = a[..., 1] * b[..., 2] - a[..., 2] * b[..., 1]
    out[..., 1] = a[..., 2] * b[..., 0] - a[..., 0] * b[..., 2]
    out[..., 2] = a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]
    return out


def swing(a: Array, b: Array) -> Array:
    """Shortest rotation carrying unit vectors ``a`` onto ``b``, ``(..., 4)``.

    Opposite vectors turn half a turn about an axis perpendicular to ``a``.
    """
    a, b = np.broadcast_arrays(np.asarray(a, dtype=np.float64), np.asarray(b, dtype=np.float64))
    c = np.einsum("...i,...i->...", a, b)
    q = np.empty(a.shape[:-1] + (4,))
    q[..., 0] = 1.0 + c
    q[..., 1:] = _cross(a, b)
    opposite = 1.0 + c < 1e-9
    if np.any(opposite):
        perp = _cross(a, np.array([1.0, 0.0, 0.0]))
        weak = np.linalg.norm(perp, axis=-1, keepdims=True) < 1e-6
        perp = np.where(weak, _cross(a, np.array([0.0, 1.0, 0.0])), perp)
        q = np.where(opposite[..., None], np.concatenate([np.zeros_like(c)[..., None], _unit(perp)], -1), q)
    return q / np.sqrt(np.einsum("...i,...i->...", q, q))[..., None]


def wahba(rest: Array, observed: Array) -> Array:
    """Rotations that best carry ``rest`` vectors onto ``observed`` ones (least squares).

    Parameters
    ----------
    rest : ndarray, shape ``(K, 3)``
    observed : ndarray, shape ``(T, K, 3)``

    Returns
    -------
    ndarray, shape ``(T, 4)``
        Unit quaternions ``q`` minimising ``sum_k |observed_k - rotate(q, rest_k)|^2``.
    """
    return R.from_matrix(_wahba_matrix(np.einsum("tki,kj->tij", observed, rest)))


def _wahba_matrix(B: Array) -> Array:
    """Rotation matrices solving Wahba's problem from its attitude profile matrices ``B`` ``(..., 3, 3)``."""
    U, _, Vt = np.linalg.svd(B)
    d = np.sign(np.linalg.det(U @ Vt))
    d[d == 0] = 1.0
    U[..., :, 2] *= d[..., None]
    return U @ Vt


def _frame_matrix(d: Array, a: Array, u: Array, f: Array) -> Array:
    """Rotation matrices carrying the rest pairs (``d``, axis ``a``) onto (``u``, ``u x f``); ``(..., 3)`` -> ``(..., 3, 3)``."""

    def dot(x: Array, y: Array) -> Array:
        return np.einsum("...i,...i->...", x, y)[..., None]

    a = _unit(a - dot(a, d) * d)
    n = _unit(_cross(u, f))
    n = _unit(n - dot(n, u) * u)
    rest = np.stack([d, a, _cross(d, a)], axis=-1)
    obs = np.stack([u, n, _cross(u, n)], axis=-1)
    return obs @ np.swapaxes(rest, -1, -2)


class IncompleteMappingError(ValueError):
    """A skeleton mapping leaves joints of the body's limbs without a capture joint.

    Attributes
    ----------
    missing : tuple of str
        The body joints left out, in body order.
    limbs : tuple of str
        Names of the limbs they belong to.
    """

    def __init__(self, message: str, missing: tuple[str, ...], limbs: tuple[str, ...]) -> None:
        super().__init__(message)
        self.missing = missing
        self.limbs = limbs


def required_joints(body: Body) -> tuple[str, ...]:
    """Joints a mapping must cover: on every limb, each joint but its tip (body order).

    These are the joints that turn a segment; without them a limb cannot
    follow the capture. Tips (``head``, ``*_hand``, ``*_toe`` on the default
    body) move nothing and may stay unmapped.
    """
    need = {j for limb in body.limbs for j in limb.joints[:-1]}
    return tuple(j for j in body.joints if j in need)


def _check_coverage(bvh: BVH, mapping: SkeletonMapping, found: Mapping[str, int], body: Body,
                    partial: bool) -> tuple[str, ...]:
    missing = tuple(j for j in required_joints(body) if j not in found)
    if not missing or partial:
        return missing
    limbs = tuple(limb.name or limb.root for limb in body.limbs if any(j in missing for j in limb.joints[:-1]))
    req = len(required_joints(body))
    wanted = ", ".join(f"{j} ({mapping.joints[j][0]})" if j in mapping.joints else j for j in missing)
    hint = ""
    others = {name: len(m.resolve(bvh)) for name, m in PRESETS.items() if name != mapping.name}
    best = max(others, key=lambda k: others[k]) if others else None
    if best is not None and others[best] > len(found):
        hint = f"; the capture's joint names fit the {best!r} preset better (--skeleton {best})"
    raise IncompleteMappingError(
        f"skeleton {mapping.name!r} maps only {req - len(missing)} of the {req} joints the body's limbs need: "
        f"no capture joint for {wanted} (limbs {', '.join(limbs)}){hint}; "
        "give the capture's skeleton or a mapping, or accept a partial mapping (partial=True, --partial) "
        "that carries those joints rigidly",
        missing,
        limbs,
    )


def _turn_y(angle: float) -> Array:
    return R.quat(angle, np.array([0.0, 1.0, 0.0]))


def retarget_bvh(
    bvh: BVH,
    skeleton: "str | os.PathLike[str] | Mapping | SkeletonMapping | None" = None,
    body: Body | None = None,
    *,
    face_forward: bool = True,
    reference_frame: int = 0,
    partial: bool = False,
) -> Retargeted:
    """Carry a BVH capture onto a motive body (see the module docs for the method).

    Parameters
    ----------
    bvh : BVH
        Any length unit, any rest pose.
    skeleton : str, path, mapping or SkeletonMapping, optional
        A preset (``"bandai"``, ``"cmu"``, ``"mixamo"``), a ``.toml``/``.json``
        mapping file, a dict ``{motive joint: capture joint}``, or ``None`` to
        detect the preset from the joint names.
    body : Body, optional
        Default :func:`motive.body.default_body`.
    face_forward : bool
        Turn the capture about the vertical so that it faces ``+z`` at the
        reference frame (default). Otherwise only the up axis is converted.
    reference_frame : int
        Frame whose pose fixes the rest alignment and the facing (default 0).
    partial : bool
        Accept a mapping that leaves joints of :func:`required_joints` out
        (they are carried rigidly and listed in :attr:`Retargeted.unmapped`).

    Returns
    -------
    Retargeted

    Raises
    ------
    IncompleteMappingError
        The mapping leaves required joints out and ``partial`` is False.
    ValueError
        No frames, or the mapping does not reach the body's base joint.
    """
    body = default_body() if body is None else body
    mapping = resolve_mapping(bvh, skeleton)
    found = {k: v for k, v in mapping.resolve(bvh).items() if k in body}
    if body.root not in found:
        want = mapping.joints.get(body.root, ("?",))
        raise ValueError(
            f"skeleton {mapping.name!r}: the capture has no joint {want[0]!r} for the body's base {body.root!r} "
            f"(capture joints: {', '.join(bvh.names[:8])}{', ...' if bvh.n_joints > 8 else ''})"
        )
    unmapped = _check_coverage(bvh, mapping, found, body, partial)
    F = bvh.n_frames
    if F == 0:
        raise ValueError("the capture has no frames to retarget")
    t0 = int(reference_frame)
    if not 0 <= t0 < F:
        raise ValueError(f"reference_frame {reference_frame} outside the capture's {F} frames")
    G, P = bvh_fk(bvh)
    return _retarget(G, P, bvh.parents, bvh.names, mapping, found, unmapped, body, np.arange(F) * bvh.frame_time,
                     face_forward=face_forward, t0=t0)


def _retarget(G: Array | None, P: Array, cparents: NDArray[np.intp], names: tuple[str, ...], mapping: SkeletonMapping,
              found: Mapping[str, int], unmapped: tuple[str, ...], body: Body, times: Array, *, face_forward: bool,
              t0: int, median_lengths: bool = False) -> Retargeted:
    """The retargeting itself (module docs), from the capture's global orientations ``G`` ``(F, Jc, 4)`` and
    positions ``P`` ``(F, Jc, 3)`` in its own axes and units.

    ``G=None``: positions only (:func:`retarget_positions`): capture orientations are taken as the identity, so
    an aiming joint's twist is its reference frame's carried by the shortest swing, a joint with no mapped child
    is carried rigidly, and both are listed in :attr:`Retargeted.unknown_twist`. ``median_lengths``: the capture's
    segment lengths (body size) are the median over frames rather than the reference frame's.
    """
    F = P.shape[0]
    positions_only = G is None
    if G is None:
        G = np.zeros(P.shape[:2] + (4,))
        G[..., 0] = 1.0
    W = R.identity() if mapping.up == "y" else R.quat(-np.pi / 2, np.array([1.0, 0.0, 0.0]))
    P = R.rotate(W, P)
    facing = 0.0
    if face_forward:
        lateral = None
        for left, right in (("left_hip", "right_hip"), ("left_shoulder", "right_shoulder")):
            if left in found and right in found:
                lateral = P[t0, found[left]] - P[t0, found[right]]
                break
        if lateral is not None:
            ahead = np.cross(lateral, [0.0, 1.0, 0.0])
            if np.hypot(ahead[0], ahead[2]) > 1e-9:
                facing = float(np.arctan2(ahead[0], ahead[2]))
                turn = _turn_y(-facing)
                W = R.qmul(turn, W)
                P = R.rotate(turn, P)
    G = R.qmul(W, G)

    J = len(body)
    rest_dirs = _unit(body.offsets)
    parents = np.asarray(body.parents, dtype=np.intp)
    eps = 1e-9 * max(1.0, float(np.abs(P[t0]).max()))
    cap = np.array([found.get(j, -1) for j in body.joints], dtype=np.intp)  # capture joint per body joint
    # capture length at the reference frame of every body segment whose ends are both mapped (else 0)
    both = (parents >= 0) & (cap >= 0) & (cap[np.maximum(parents, 0)] >= 0)
    seg = np.zeros(J)
    if median_lengths:  # a depth camera's bone lengths wobble frame to frame: the recording's median skeleton
        seg[both] = np.median(np.linalg.norm(P[:, cap[both]] - P[:, cap[parents[both]]], axis=-1), axis=0)
    else:
        seg[both] = np.linalg.norm(P[t0, cap[both]] - P[t0, cap[parents[both]]], axis=-1)
    has_rest = np.linalg.norm(body.offsets, axis=-1) > 0
    kids_of: list[list[int]] = [[] for _ in range(J)]
    for k in range(1, J):
        kids_of[parents[k]].append(k)
    cue_keys, cue_m = _bend_cues(body, cap, kids_of, P, t0, rest_dirs, eps)

    # What each joint does, from the reference frame's segment lengths alone (no orientations yet).
    RIGID, WAHBA, FOLLOW, AIM = range(4)
    kind = np.full(J, RIGID)
    child = np.full(J, -1, dtype=np.intp)  # the one mapped child an aiming joint points at
    fitted: list[str] = []
    solve: list[tuple[int, list[int]]] = []  # (joint, mapped children) for Wahba's problem
    for ji, j in enumerate(body.joints):
        if cap[ji] < 0 or not kids_of[ji]:
            continue
        kids = [k for k in kids_of[ji] if cap[k] >= 0 and has_rest[k] and seg[k] > eps]
        fitted.append(j)
        if len(kids) >= 2 and _spans_plane(rest_dirs[kids]):
            kind[ji] = WAHBA
            solve.append((ji, kids))
        elif kids:
            kind[ji], child[ji] = AIM, kids[0]
        elif positions_only:  # no orientation to follow: carried by its parent, its orientation unknown
            kind[ji] = RIGID
            fitted.pop()
        else:
            kind[ji] = FOLLOW
    O = np.empty((F, J, 4))
    # Wahba's problems in one batch of SVDs; their rotations and the bend cues' in one conversion
    B = np.stack([np.einsum("tki,kj->tij", _unit(P[:, cap[kids]] - P[:, cap[ji], None]), rest_dirs[kids])
                  for ji, kids in solve]) if solve else np.empty((0, F, 3, 3))
    q = R.from_matrix(np.concatenate([cue_m, _wahba_matrix(B).reshape(-1, 3, 3)]))
    cues = dict(zip(cue_keys, q[:len(cue_keys)]))
    if solve:
        O[:, [ji for ji, _ in solve]] = np.swapaxes(q[len(cue_keys):].reshape(len(solve), F, 4), 0, 1)
    aim = np.flatnonzero(kind == AIM)
    ck = cap[child[aim]]
    driver = np.where(cparents[ck] >= 0, cparents[ck], cap[aim])  # capture joint carrying the segment
    follow = np.flatnonzero(kind == FOLLOW)

    # Reference frame, level by level of the tree (a joint takes its parent's orientation there):
    # the alignments A of the following and aiming joints, all joints of a level at once.
    depth = np.zeros(J, dtype=np.intp)
    for k in range(1, J):
        depth[k] = depth[parents[k]] + 1
    O0 = np.empty((J, 4))
    A_all = np.empty((J, 4))
    G0, P0 = G[t0], P[t0]
    for level in range(int(depth.max()) + 1):
        at = depth == level
        Op0 = R.identity((J,)) if level == 0 else O0[np.maximum(parents, 0)]  # rows of this level are read
        r = np.flatnonzero(at & (kind == RIGID))
        O0[r] = Op0[r]
        w = np.flatnonzero(at & (kind == WAHBA))
        O0[w] = O[t0, w]
        f = np.flatnonzero(at & (kind == FOLLOW))
        if len(f):
            C0 = G0[cap[f]]
            A_all[f] = R.qmul(R.conjugate(C0), Op0[f])
            O0[f] = R.qmul(C0, A_all[f])
        sel = at[aim]
        if np.any(sel):
            a, d = aim[sel], rest_dirs[child[aim[sel]]]
            u0 = _unit(P0[ck[sel]] - P0[cap[a]])
            ref = R.qmul(Op0[a], swing(d, R.rotate(R.conjugate(Op0[a]), u0)))  # shortest swing in the parent's frame
            for n, ji in enumerate(a):
                cue = cues.get(int(child[ji]))
                if cue is not None:
                    ref[n] = cue
            G0d = G0[driver[sel]]
            A_all[a] = R.qmul(R.conjugate(G0d), ref)
            Oj0 = R.qmul(G0d, A_all[a])
            O0[a] = R.qmul(swing(R.rotate(Oj0, d), u0), Oj0)
    if len(follow):
        O[:, follow] = R.qmul(G[:, cap[follow]], A_all[follow])
    if len(aim):
        # the capture joint's own orientation carried through the alignment, then the shortest
        # swing that points the segment exactly along the captured direction
        Oj = R.qmul(G[:, driver], A_all[aim])  # (F, n, 4)
        V = _unit(P[:, ck] - P[:, cap[aim]])
        O[:, aim] = R.qmul(swing(R.rotate(Oj, rest_dirs[child[aim]]), V), Oj)
    # rigid joints: the orientation of the nearest ancestor that is not rigid (identity above the base)
    rigid = np.flatnonzero(kind == RIGID)
    if len(rigid):
        src = np.arange(J)
        for ji in rigid:  # body order: a parent's source is known before its children's
            src[ji] = -1 if parents[ji] < 0 else src[parents[ji]]
        moved = rigid[src[rigid] >= 0]
        O[:, rigid] = R.IDENTITY
        O[:, moved] = O[:, src[moved]]
    O /= np.linalg.norm(O, axis=-1, keepdims=True)
    local = np.empty_like(O)
    local[:, 0] = O[:, 0]
    local[:, 1:] = R.qmul(R.conjugate(O[:, body.parents[1:]]), O[:, 1:])

    keep = seg > 0
    size = float(np.linalg.norm(body.offsets[keep], axis=-1).sum() / seg[keep].sum()) if np.any(keep) else 1.0
    root = body.root_position + size * (P[:, found[body.root]] - P[t0, found[body.root]])
    unknown: tuple[str, ...] = ()
    if positions_only:
        mapped_kids = [[k for k in kids_of[ji] if cap[k] >= 0] for ji in range(J)]
        ends = {ji for ji in aim if not any(cap[g] >= 0 for g in kids_of[child[ji]])}
        lost = {ji for ji in range(J) if cap[ji] >= 0 and kids_of[ji] and not mapped_kids[ji]}
        unknown = tuple(body.joints[ji] for ji in sorted(ends | lost))
    return Retargeted(
        body=body,
        times=np.asarray(times, dtype=np.float64),
        local=local,
        root_positions=root,
        mapping={k: names[v] for k, v in found.items()},
        skeleton=mapping.name,
        fitted_joints=tuple(fitted),
        capture_positions=P * mapping.scale,
        capture_names=tuple(names),
        facing_deg=float(np.degrees(facing)),
        unmapped=unmapped,
        unknown_twist=unknown,
    )


class _Names:
    """What a mapping reads of a capture: its joint names (a BVH's ``names``)."""

    def __init__(self, names: tuple[str, ...]) -> None:
        self.names = tuple(names)
        self.n_joints = len(self.names)


def retarget_positions(
    positions: Array,
    names: "tuple[str, ...] | list[str]",
    times: Array,
    mapping: SkeletonMapping,
    body: Body | None = None,
    *,
    face_forward: bool = True,
    reference_frame: int = 0,
    partial: bool = False,
    dropped_frames: int = 0,
) -> Retargeted:
    """Carry captured joint *positions* (3D keypoints) onto a motive body, as :func:`retarget_bvh` does a BVH.

    The same method (module docs) with the capture's orientations unknown: a
    joint's direction comes from its mapped child points; body size from the
    recording's median skeleton (bone lengths wobble frame to frame on a depth
    camera); twist that positions cannot give is listed in
    :attr:`Retargeted.unknown_twist`.

    Parameters
    ----------
    positions : ndarray, shape ``(F, Jc, 3)``
        Finite positions in the capture's units (``mapping.scale`` metres each)
        and axes (``mapping.up`` up, right-handed).
    names : sequence of str, length ``Jc``
        The capture's joint names, which ``mapping`` maps.
    times : ndarray, shape ``(F,)``
        Seconds, regular, from 0.
    mapping : SkeletonMapping
    body : Body, optional
        Default :func:`motive.body.default_body`.
    face_forward, reference_frame, partial
        As :func:`retarget_bvh`.
    dropped_frames : int
        Recorded in the result (:attr:`Retargeted.dropped_frames`).

    Returns
    -------
    Retargeted

    Raises
    ------
    IncompleteMappingError, ValueError
        As :func:`retarget_bvh`.
    """
    body = default_body() if body is None else body
    P = np.asarray(positions, dtype=np.float64)
    named = _Names(tuple(names))
    if P.ndim != 3 or P.shape[2] != 3 or P.shape[1] != named.n_joints:
        raise ValueError(f"joint positions must have shape (frames, {named.n_joints}, 3), got {P.shape}")
    F = P.shape[0]
    if F == 0:
        raise ValueError("the capture has no frames to retarget")
    found = {k: v for k, v in mapping._resolve(named.names).items() if k in body}
    if body.root not in found:
        want = mapping.joints.get(body.root, ("?",))
        raise ValueError(f"skeleton {mapping.name!r}: the capture has no joint {want[0]!r} for the body's base "
                         f"{body.root!r}")
    unmapped = _check_coverage(named, mapping, found, body, partial)  # type: ignore[arg-type]
    t0 = int(reference_frame)
    if not 0 <= t0 < F:
        raise ValueError(f"reference_frame {reference_frame} outside the capture's {F} frames")
    r = _retarget(None, P, np.full(named.n_joints, -1, dtype=np.intp), named.names, mapping, found, unmapped, body,
                  np.asarray(times, dtype=np.float64), face_forward=face_forward, t0=t0, median_lengths=True)
    from dataclasses import replace  # noqa: PLC0415

    return replace(r, dropped_frames=int(dropped_frames))


def _bend_cues(body: Body, cap: NDArray[np.intp], kids_of: list[list[int]], P: Array, t0: int,
               rest_dirs: Array, eps: float) -> tuple[list[int], Array]:
    """Reference-frame orientations of shoulders and leg hips set by the bent elbow or knee below them.

    For each mapped elbow or knee ``k`` (child of ``j``) bent by more than
    15 degrees at the reference frame, the body-frame orientation of ``j``
    that points ``j``'s segment along the captured ``u = P[k] - P[j]`` and
    puts ``k``'s flexion axis on ``u x f`` (``f`` the captured direction below
    ``k``). ``cap`` ``(J,)``: capture joint of each body joint (-1 unmapped);
    ``kids_of``: body children of each joint; ``P`` ``(T, Jc, 3)``. Returns
    the indices of those ``k`` and the orientations as rotation matrices
    ``(n, 3, 3)`` (converted by the caller in one batch).
    """
    keys, ends, axes = [], [], []
    for ki, k in enumerate(body.joints):
        flex = next((a for suffix, a in _FLEX_AXES.items() if k.endswith(suffix)), None)
        p = int(body.parents[ki])
        if flex is None or cap[ki] < 0 or p < 0 or cap[p] < 0:
            continue
        grand = [g for g in kids_of[ki] if cap[g] >= 0]
        if grand:
            keys.append(ki)
            ends.append((cap[p], cap[ki], cap[grand[0]]))
            axes.append(flex)
    if not keys:
        return [], np.empty((0, 3, 3))
    e = np.array(ends)
    u = P[t0, e[:, 1]] - P[t0, e[:, 0]]
    f = P[t0, e[:, 2]] - P[t0, e[:, 1]]
    nu, nf = np.linalg.norm(u, axis=-1), np.linalg.norm(f, axis=-1)
    ok = (nu > eps) & (nf > eps)
    u, f = u[ok] / nu[ok, None], f[ok] / nf[ok, None]
    bent = np.arccos(np.clip(np.einsum("ki,ki->k", u, f), -1.0, 1.0)) > _CUE_MIN_BEND
    idx = np.flatnonzero(ok)[bent]
    m = _frame_matrix(rest_dirs[[keys[i] for i in idx]], np.array(axes)[idx], u[bent], f[bent])
    return [keys[i] for i in idx], m


@lru_cache(maxsize=256)
def _spans_plane_cached(rest: bytes) -> bool:
    return bool(np.linalg.matrix_rank(np.frombuffer(rest).reshape(-1, 3), tol=1e-6) >= 2)


def _spans_plane(rest: Array) -> bool:
    """Whether the rest directions ``(K, 3)`` span at least a plane (Wahba's problem has one answer)."""
    return _spans_plane_cached(np.ascontiguousarray(rest, dtype=np.float64).tobytes())
