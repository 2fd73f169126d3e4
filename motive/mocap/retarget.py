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
from typing import Mapping

import numpy as np
from numpy.typing import NDArray

from .. import rotation as R
from ..body import Body, default_body
from .bvh_fk import forward_kinematics as bvh_fk
from .bvh_types import BVH
from .presets import PRESETS, SkeletonMapping, resolve_mapping

__all__ = ["Retargeted", "IncompleteMappingError", "required_joints", "retarget_bvh", "swing", "wahba"]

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
    B = np.einsum("tki,kj->tij", observed, rest)
    U, _, Vt = np.linalg.svd(B)
    d = np.sign(np.linalg.det(U @ Vt))
    d[d == 0] = 1.0
    U[..., :, 2] *= d[..., None]
    return R.from_matrix(U @ Vt)


def _frame(d: Array, a: Array, u: Array, f: Array) -> Array:
    """Rotations carrying the rest pairs (``d``, axis ``a``) onto (``u``, ``u x f``); all ``(..., 3)`` -> ``(..., 4)``."""

    def dot(x: Array, y: Array) -> Array:
        return np.einsum("...i,...i->...", x, y)[..., None]

    a = _unit(a - dot(a, d) * d)
    n = _unit(_cross(u, f))
    n = _unit(n - dot(n, u) * u)
    rest = np.stack([d, a, _cross(d, a)], axis=-1)
    obs = np.stack([u, n, _cross(u, n)], axis=-1)
    return R.from_matrix(obs @ np.swapaxes(rest, -1, -2))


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
    O = np.empty((F, J, 4))
    cparents = bvh.parents
    fitted: list[str] = []
    eps = 1e-9 * max(1.0, float(np.abs(P[t0]).max()))
    # Joint by joint, only the reference frame: all a joint takes from its parent is the
    # parent's orientation there (O0[p]). The frames are then done in a few batched steps.
    cues = _bend_cues(body, found, P, t0, rest_dirs, eps)
    O0 = np.empty((J, 4))
    rigid: list[int] = []  # carried by the parent
    follow: list[tuple[int, int, Array]] = []  # (joint, capture joint, alignment): no mapped child
    aim: list[tuple[int, int, int, int, Array, Array]] = []  # (joint, capture joint, its child, driver, alignment, rest direction)
    for ji, j in enumerate(body.joints):
        p = int(body.parents[ji])
        Op0 = R.IDENTITY if p < 0 else O0[p]
        kids_all = body.children(j)
        if j not in found or not kids_all:
            O0[ji] = Op0
            rigid.append(ji)
            continue
        cj = found[j]
        kids = [k for k in kids_all if k in found and np.linalg.norm(body.offsets[body.index(k)]) > 0
                and np.linalg.norm(P[t0, found[k]] - P[t0, cj]) > eps]
        fitted.append(j)
        if len(kids) >= 2:
            rest = np.stack([rest_dirs[body.index(k)] for k in kids])
            if np.linalg.matrix_rank(rest, tol=1e-6) >= 2:
                O[:, ji] = wahba(rest, _unit(P[:, [found[k] for k in kids]] - P[:, cj, None]))
                O0[ji] = O[t0, ji]
                continue
            kids = kids[:1]
        if not kids:
            C0 = G[t0, cj]
            A = R.qmul(R.conjugate(C0), Op0)
            follow.append((ji, cj, A))
            O0[ji] = R.qmul(C0, A)
            continue
        k = kids[0]
        d = rest_dirs[body.index(k)]
        ck = found[k]
        driver = int(cparents[ck]) if cparents[ck] >= 0 else cj
        u0 = _unit(P[t0, ck] - P[t0, cj])
        ref = cues.get(k)
        if ref is None:  # the shortest swing from the rest direction in the parent's frame
            ref = R.qmul(Op0, swing(d, R.rotate(R.conjugate(Op0), u0)))
        A = R.qmul(R.conjugate(G[t0, driver]), ref)
        aim.append((ji, cj, ck, driver, A, d))
        Oj0 = R.qmul(G[t0, driver], A)
        O0[ji] = R.qmul(swing(R.rotate(Oj0, d), u0), Oj0)
    if follow:
        idx, cjs, As = zip(*follow)
        O[:, list(idx)] = R.qmul(G[:, list(cjs)], np.stack(As))
    if aim:
        idx, cjs, cks, drivers, As, ds = zip(*aim)
        # the capture joint's own orientation carried through the alignment, then the shortest
        # swing that points the segment exactly along the captured direction
        Oj = R.qmul(G[:, list(drivers)], np.stack(As))  # (F, n, 4)
        V = _unit(P[:, list(cks)] - P[:, list(cjs)])
        O[:, list(idx)] = R.qmul(swing(R.rotate(Oj, np.stack(ds)), V), Oj)
    for ji in rigid:  # body order: a parent is done before its children
        p = int(body.parents[ji])
        O[:, ji] = R.IDENTITY if p < 0 else O[:, p]
    O /= np.linalg.norm(O, axis=-1, keepdims=True)
    local = np.empty_like(O)
    local[:, 0] = O[:, 0]
    local[:, 1:] = R.qmul(R.conjugate(O[:, body.parents[1:]]), O[:, 1:])

    size = _size_ratio(body, found, P[t0])
    root = body.root_position + size * (P[:, found[body.root]] - P[t0, found[body.root]])
    times = np.arange(F) * bvh.frame_time
    return Retargeted(
        body=body,
        times=times,
        local=local,
        root_positions=root,
        mapping={k: bvh.names[v] for k, v in found.items()},
        skeleton=mapping.name,
        fitted_joints=tuple(fitted),
        capture_positions=P * mapping.scale,
        capture_names=bvh.names,
        facing_deg=float(np.degrees(facing)),
        unmapped=unmapped,
    )


def _bend_cues(body: Body, found: Mapping[str, int], P: Array, t0: int, rest_dirs: Array,
               eps: float) -> dict[str, Array]:
    """Reference-frame orientations of shoulders and leg hips set by the bent elbow or knee below them.

    For each mapped elbow or knee ``k`` (child of ``j``) bent by more than
    15 degrees at the reference frame, the body-frame orientation of ``j``
    that points ``j``'s segment along the captured ``u = P[k] - P[j]`` and
    puts ``k``'s flexion axis on ``u x f`` (``f`` the captured direction below
    ``k``). One batched conversion for all of them. Keyed by ``k``.
    """
    keys, ds, axes, us, fs = [], [], [], [], []
    for ki, k in enumerate(body.joints):
        flex = next((a for suffix, a in _FLEX_AXES.items() if k.endswith(suffix)), None)
        p = int(body.parents[ki])
        if flex is None or k not in found or p < 0 or body.joints[p] not in found:
            continue
        grand = [g for g in body.children(k) if g in found]
        if not grand:
            continue
        u = P[t0, found[k]] - P[t0, found[body.joints[p]]]
        f = P[t0, found[grand[0]]] - P[t0, found[k]]
        nu, nf = float(np.linalg.norm(u)), float(np.linalg.norm(f))
        if nu <= eps or nf <= eps:
            continue
        u, f = u / nu, f / nf
        if np.arccos(np.clip(np.dot(u, f), -1.0, 1.0)) > _CUE_MIN_BEND:
            keys.append(k)
            ds.append(rest_dirs[ki])
            axes.append(flex)
            us.append(u)
            fs.append(f)
    if not keys:
        return {}
    q = _frame(np.array(ds), np.array(axes), np.array(us), np.array(fs))
    return dict(zip(keys, q))


def _size_ratio(body: Body, found: dict[str, int], P0: Array) -> float:
    """Body length over capture length, summed over mapped segments (capture units -> metres)."""
    num = den = 0.0
    for ji, j in enumerate(body.joints):
        p = int(body.parents[ji])
        if p < 0 or j not in found or body.joints[p] not in found:
            continue
        cap = float(np.linalg.norm(P0[found[j]] - P0[found[body.joints[p]]]))
        if cap > 0:
            num += float(np.linalg.norm(body.offsets[ji]))
            den += cap
    return num / den if den > 0 else 1.0
