"""The joint-by-joint retargeting core as it was before it was batched over joints (a test reference only).

:func:`reference_local` repeats what :func:`motive.mocap.retarget.retarget_bvh`
computed until 2026-12: the reference frame walked joint by joint in body
order, one quaternion at a time, each Wahba problem and bend cue solved on
its own. The library's batched version must give the same local orientations
``(T, J, 4)`` and root positions ``(T, 3)`` (to rounding).
"""

from __future__ import annotations

import numpy as np

from motive import rotation as R
from motive.body import Body, default_body
from motive.mocap.bvh_fk import forward_kinematics as bvh_fk
from motive.mocap.bvh_types import BVH
from motive.mocap.presets import resolve_mapping
from motive.mocap.retarget import _CUE_MIN_BEND, _FLEX_AXES, _cross, _unit, swing, wahba


def _frame(d, a, u, f):
    def dot(x, y):
        return np.einsum("...i,...i->...", x, y)[..., None]

    a = _unit(a - dot(a, d) * d)
    n = _unit(_cross(u, f))
    n = _unit(n - dot(n, u) * u)
    rest = np.stack([d, a, _cross(d, a)], axis=-1)
    obs = np.stack([u, n, _cross(u, n)], axis=-1)
    return R.from_matrix(obs @ np.swapaxes(rest, -1, -2))


def _bend_cues(body, found, P, t0, rest_dirs, eps):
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
    return dict(zip(keys, _frame(np.array(ds), np.array(axes), np.array(us), np.array(fs))))


def _size_ratio(body, found, P0):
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


def reference_local(bvh: BVH, skeleton=None, body: Body | None = None, *, face_forward: bool = True,
                    reference_frame: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """Local orientations ``(T, J, 4)`` and root positions ``(T, 3)`` the joint-by-joint way."""
    body = default_body() if body is None else body
    mapping = resolve_mapping(bvh, skeleton)
    found = {k: v for k, v in mapping.resolve(bvh).items() if k in body}
    F, t0 = bvh.n_frames, int(reference_frame)
    G, P = bvh_fk(bvh)
    W = R.identity() if mapping.up == "y" else R.quat(-np.pi / 2, np.array([1.0, 0.0, 0.0]))
    P = R.rotate(W, P)
    if face_forward:
        lateral = None
        for left, right in (("left_hip", "right_hip"), ("left_shoulder", "right_shoulder")):
            if left in found and right in found:
                lateral = P[t0, found[left]] - P[t0, found[right]]
                break
        if lateral is not None:
            ahead = np.cross(lateral, [0.0, 1.0, 0.0])
            if np.hypot(ahead[0], ahead[2]) > 1e-9:
                turn = R.quat(-float(np.arctan2(ahead[0], ahead[2])), np.array([0.0, 1.0, 0.0]))
                W = R.qmul(turn, W)
                P = R.rotate(turn, P)
    G = R.qmul(W, G)
    J = len(body)
    rest_dirs = _unit(body.offsets)
    O = np.empty((F, J, 4))
    cparents = bvh.parents
    eps = 1e-9 * max(1.0, float(np.abs(P[t0]).max()))
    cues = _bend_cues(body, found, P, t0, rest_dirs, eps)
    O0 = np.empty((J, 4))
    rigid, follow, aim = [], [], []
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
        if ref is None:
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
        Oj = R.qmul(G[:, list(drivers)], np.stack(As))
        V = _unit(P[:, list(cks)] - P[:, list(cjs)])
        O[:, list(idx)] = R.qmul(swing(R.rotate(Oj, np.stack(ds)), V), Oj)
    for ji in rigid:
        p = int(body.parents[ji])
        O[:, ji] = R.IDENTITY if p < 0 else O[:, p]
    O /= np.linalg.norm(O, axis=-1, keepdims=True)
    local = np.empty_like(O)
    local[:, 0] = O[:, 0]
    local[:, 1:] = R.qmul(R.conjugate(O[:, body.parents[1:]]), O[:, 1:])
    size = _size_ratio(body, found, P[t0])
    root = body.root_position + size * (P[:, found[body.root]] - P[t0, found[body.root]])
    return local, root
