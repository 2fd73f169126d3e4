"""Arm and leg poses from directions, as local joint orientations.

Directions are given in *side coordinates* ``(out, up, forward)``: ``out``
is away from the midline on the arm's own side (``-x`` for the right arm,
``+x`` for the left), ``up`` is ``+y`` and ``forward`` is ``+z``. One
description therefore serves both arms; the left arm's orientations are the
right arm's mirrored through the sagittal plane (``(w, x, y, z) -> (w, x,
-y, -z)``), as :func:`motive.operations.mirror` mirrors movements.

The elbow is treated as the hinge it is: the forearm bends about the elbow's
own ``-x`` axis (towards the palm, forward and up from the rest pose, as
DESIGN.md states), and the shoulder takes whatever swing and humeral twist
put the upper arm along its direction with the hinge's plane containing the
forearm. Pronation is a twist of the forearm about its own axis at the elbow
(the radius turning over the ulna), so a wrist flexion bends the hand
towards the palm wherever the palm faces. Angles are radians.
"""

from __future__ import annotations

import math
from typing import Mapping

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .. import rotation as R
from ..body import Body

__all__ = ["ARM_JOINTS", "palm_twist", "arm_to_point", "wrist_position", "midline_out", "direction", "to_body", "arm_pose", "arm_for_height", "arm_lengths", "shoulder_height",
           "mirror_q", "leg_pose", "sides"]

Array = NDArray[np.float64]

ARM_JOINTS = ("shoulder", "elbow", "wrist")
_X = np.array([1.0, 0.0, 0.0])
_Y = np.array([0.0, 1.0, 0.0])
_Z = np.array([0.0, 0.0, 1.0])


def sides(side: str) -> tuple[str, ...]:
    """``("right",)``, ``("left",)`` or both for ``"both"``."""
    if side == "both":
        return ("right", "left")
    if side not in ("right", "left"):
        raise ValueError(f"side must be 'right', 'left' or 'both', got {side!r}")
    return (side,)


def direction(elevation: float, plane: float) -> Array:
    """Unit direction ``(3,)`` in side coordinates from globe angles (radians).

    ``elevation`` 0 hangs down, ``pi/2`` is horizontal, ``pi`` straight up;
    ``plane`` 0 is forward, ``pi/2`` out to the side, ``-pi/2`` across the
    body (the planes of :mod:`motive.limits`).
    """
    s = math.sin(elevation)
    return np.array([s * math.sin(plane), -math.cos(elevation), s * math.cos(plane)])


def to_body(side: str, v: ArrayLike) -> Array:
    """Side coordinates ``(out, up, forward)`` to the body frame ``(x, y, z)``."""
    v = np.asarray(v, dtype=np.float64)
    return np.array([-v[0] if side == "right" else v[0], v[1], v[2]])


def mirror_q(q: Array) -> Array:
    """A local orientation reflected through the sagittal plane."""
    return np.array([q[0], q[1], -q[2], -q[3]])


def _unit(v: Array) -> Array:
    return v / np.linalg.norm(v)


def arm_pose(side: str, upper: ArrayLike, bend: ArrayLike, flex: float, pronation: float = 0.0,
             wrist_flex: float = 0.0, wrist_dev: float = 0.0) -> dict[str, Array]:
    """Local orientations of one arm's shoulder, elbow and wrist.

    Parameters
    ----------
    side : {"right", "left"}
    upper : (3,) array-like
        Direction of the upper arm, side coordinates (need not be unit).
    bend : (3,) array-like
        A direction the forearm bends towards (its part across ``upper`` is
        used); with the forearm itself it gives the forearm's direction.
    flex : float
        Elbow flexion, radians (0 straight, up to 150 degrees).
    pronation : float
        Forearm twist about its axis, radians; positive turns the palm
        towards the midline.
    wrist_flex, wrist_dev : float
        Wrist flexion (towards the palm; negative extends) and deviation
        (positive towards the little finger), radians.

    Returns
    -------
    dict of joint name to quaternion ``(4,)``
    """
    u = _unit(to_body("right", upper))
    b = to_body("right", bend)
    w = b - np.dot(b, u) * u
    if np.linalg.norm(w) < 1e-6:  # bend along the arm: keep the hinge of the shortest swing
        w = R.rotate(R.quat(math.acos(np.clip(-u[1], -1, 1)), np.cross(-_Y, u)) if abs(u[1] + 1) > 1e-9 else R.identity(), _Z) \
            if abs(u[1] - 1) > 1e-9 else _Z.copy()
        w = w - np.dot(w, u) * u
    w = _unit(w)
    ey, ez = -u, w
    ex = np.cross(ey, ez)
    qs = R.canonical(R.from_matrix(np.column_stack([ex, ey, ez])))
    qe = R.qmul(R.quat(flex, -_X), R.quat(pronation, _Y))
    qw = R.qmul(R.quat(wrist_flex, -_X), R.quat(wrist_dev, _Z))
    out = {"shoulder": qs, "elbow": qe, "wrist": qw}
    if side == "left":
        out = {k: mirror_q(q) for k, q in out.items()}
    elif side != "right":
        raise ValueError(f"side must be 'right' or 'left', got {side!r}")
    return {f"{side}_{k}": q for k, q in out.items()}


def arm_lengths(body: Body, side: str = "right") -> tuple[float, float, float]:
    """Upper arm, forearm and hand lengths of ``body``, metres."""
    off = body.offsets
    return tuple(float(np.linalg.norm(off[body.index(f"{side}_{j}")])) for j in ("elbow", "wrist", "hand"))  # type: ignore[return-value]


def shoulder_height(body: Body, side: str = "right") -> float:
    """Height of the shoulder joint at rest, metres."""
    return float(body.rest_positions[body.index(f"{side}_shoulder"), 1])


def arm_for_height(body: Body, side: str, wrist_height: float, elevation: float, plane: float,
                   heading: float = 0.0, pronation: float = 0.0, wrist_flex: float = 0.0,
                   max_flex: float = math.radians(145)) -> tuple[dict[str, Array], Array]:
    """An arm pose whose wrist is ``wrist_height`` metres above (or below) the shoulder.

    The upper arm takes ``elevation`` and ``plane`` (radians, as
    :func:`direction`); the forearm points up or down as far as needed for
    the wrist's height (as near as it can get), leaning horizontally towards
    ``heading`` (a plane angle: 0 forward, ``pi/2`` out). Returns the pose and
    the forearm direction (side coordinates).
    """
    l1, l2, _ = arm_lengths(body, side)
    u = direction(elevation, plane)
    elbow_y = l1 * u[1]
    v = float(np.clip((wrist_height - elbow_y) / l2, -0.98, 0.995))
    hor = np.array([math.sin(heading), 0.0, math.cos(heading)])
    f = math.sqrt(1 - v * v) * hor + v * _Y
    flex = math.acos(float(np.clip(np.dot(u, f), -1, 1)))
    if flex > max_flex:  # too tight a bend: open the elbow, the wrist ends a little off the height
        flex = max_flex
    return arm_pose(side, u, f, flex, pronation, wrist_flex), f


def leg_pose(side: str, hip_flex: float, knee_flex: float, hip_abd: float = 0.0) -> dict[str, Array]:
    """Local orientations of a leg: hip flexion (forward, negative backwards), knee flexion (>= 0, bends back)."""
    qh = R.qmul(R.quat(hip_flex, -_X), R.quat(hip_abd, -_Z))
    qk = R.quat(knee_flex, _X)
    if side == "left":
        qh, qk = mirror_q(qh), mirror_q(qk)
    return {f"{side}_hip": qh, f"{side}_knee": qk}


def rest_of(joints: Mapping[str, object] | tuple[str, ...]) -> dict[str, Array]:
    """The identity for each named joint."""
    return {j: R.identity() for j in joints}


def _elbow_frame_body(side: str, pose: Mapping[str, Array]) -> Array:
    """Body-frame orientation of the forearm (the elbow's frame), trunk upright, right-arm coordinates."""
    qs = pose[f"{side}_shoulder"]
    qe = pose[f"{side}_elbow"]
    if side == "left":
        qs, qe = mirror_q(qs), mirror_q(qe)
    return R.qmul(qs, qe)


def palm_twist(side: str, upper: ArrayLike, bend: ArrayLike, flex: float, palm: ArrayLike) -> float:
    """The pronation (radians) that turns the palm as near as it can to ``palm`` (side coordinates)."""
    g = _elbow_frame_body(side, arm_pose(side, upper, bend, flex))
    f = R.rotate(g, -_Y)
    n0 = R.rotate(g, _Z)
    want = to_body("right", palm)
    want = want - np.dot(want, f) * f
    if np.linalg.norm(want) < 1e-9:
        return 0.0
    want = _unit(want)
    # pronation turns about the elbow's local +y, which is -f in the body frame
    ax = -f
    return float(math.atan2(np.dot(np.cross(n0, want), ax), np.dot(n0, want)))


def arm_to_point(body: Body, side: str, target: ArrayLike, plane: float,
                 max_flex: float = math.radians(145)) -> tuple[Array, Array, float]:
    """Upper arm, forearm directions and elbow flexion that put the wrist at ``target``.

    ``target`` is metres from the shoulder joint in side coordinates; the
    upper arm stays in ``plane`` and its elevation is searched so that the
    forearm's length bridges the elbow and the target (as near as the arm
    reaches), the one nearest the hanging arm when several reach. Returns
    ``(upper, forearm, flex)``.

    Negative elevations carry the elbow behind the body (shoulder extension,
    searched to 45 degrees of the 60 the body allows): a target nearer the
    hanging elbow than the forearm is long (the long-armed body's low clap)
    is reached with the elbow a little back, as people do, rather than with
    the upper arm raised forward and the forearm hanging from it.
    """
    l1, l2, _ = arm_lengths(body, side)
    tgt = np.asarray(target, dtype=np.float64)
    elev = np.radians(np.linspace(-45.0, 170.0, 431))  # 0.5-degree steps, 0 among them
    s = np.sin(elev)
    u = np.stack([s * math.sin(plane), -np.cos(elev), s * math.cos(plane)], axis=-1)
    d = tgt[None] - l1 * u
    dist = np.linalg.norm(d, axis=-1)
    f = d / dist[:, None]
    flex = np.arccos(np.clip(np.sum(u * f, axis=-1), -1, 1))
    cost = np.abs(dist - l2) + 10.0 * np.maximum(flex - max_flex, 0.0)
    good = np.flatnonzero(cost < 0.01)
    # of the elbow positions that reach, the nearest the hanging arm (forward before back on a tie):
    # people keep the elbow down
    k = int(good[np.lexsort((elev[good] < 0, np.abs(elev[good])))[0]]) if good.size else int(np.argmin(cost))
    return u[k], f[k], float(min(flex[k], max_flex))


def wrist_position(body: Body, side: str, upper: ArrayLike, forearm: ArrayLike) -> Array:
    """The wrist's offset from the shoulder (side coordinates, metres) for unit directions."""
    l1, l2, _ = arm_lengths(body, side)
    return l1 * np.asarray(upper) + l2 * np.asarray(forearm)


def midline_out(body: Body, side: str = "right") -> float:
    """How far the shoulder joint is from the midline, metres (positive)."""
    return abs(float(body.rest_positions[body.index(f"{side}_shoulder"), 0]))
