"""A simulated depth camera: clean generated joint positions as a Kinect v1 skeleton tracker would report them.

:func:`kinect_like` takes a clean sampled trajectory (or a ``(T, J, 3)``
positions array) and gives :class:`SensorFrames`: the joints as Kinect v1
points (``kinect-v1`` names), at the sensor's frame rate, with

* per-joint jitter (Gaussian, independent per frame and coordinate; more on
  the hands, wrists and feet than on the trunk: :data:`KINECT_V1_SIGMA`),
  carried down the skeleton as a tracker's is: a joint's error is its
  parent's plus a part of its own, so that neighbouring points jitter
  together (:func:`chained_jitter`);
* bone lengths that wobble from frame to frame (each bone's length scaled by
  ``1 + bone_wobble * N(0, 1)`` before the jitter);
* lost frames (a share of the frames, in short runs, NaN: the tracker lost the
  skeleton), never the first or the last;
* optionally an untrimmed start and end: ``lead`` / ``trail`` seconds held in a
  calibration pose (``"t"``: arms straight out to the sides; ``"a"``: arms out
  and 45 degrees down; ``"idle"``: standing in the movement's first / last
  frame), joined to the movement by ``settle`` seconds of arms moving between
  the two.

:func:`sensor_trajectory` then takes the frames through the path real
keypoint files take (:func:`motive.mocap.keypoints_from_array`: lost frames
dropped, resampling, levelling; :func:`motive.mocap.trajectory_from_keypoints`:
retargeting from positions) and returns what ``read_keypoints`` returns.

Everything is vectorised over frames and seeded by the ``rng`` given.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from typing import TYPE_CHECKING, Mapping

import numpy as np
from numpy.typing import NDArray

from ..body import Body, default_body

if TYPE_CHECKING:  # the mocap reader is imported only when frames are retargeted
    from ..kinematics import Trajectory
    from ..mocap.keypoints import KeypointTrajectory

__all__ = ["KINECT_V1_SIGMA", "CALIBRATION_POSES", "SensorFrames", "kinect_like", "sensor_trajectory", "chained_jitter",
           "calibration_positions"]

Array = NDArray[np.float64]

#: Jitter per motive joint, metres (standard deviation of each coordinate, frame to frame, in all: the part
#: it shares with its parent and its own, :func:`chained_jitter`), as Kinect v1 skeleton tracking gives a
#: person standing 2-3 m from the camera. The depth image's own random error is
#: a few millimetres at 2 m and grows with the square of the distance; a tracked joint's jitter is larger,
#: and depends on how many depth pixels vote for it and how often it is occluded or at the silhouette edge.
KINECT_V1_SIGMA: dict[str, float] = {
    # trunk: the centre of a large, always visible depth region, averaged over many pixels
    "hip": 0.010, "spine": 0.010, "neck": 0.010,
    # head: large and well segmented, but at the top of the silhouette, against the background
    "head": 0.012,
    # shoulders and hips: at the silhouette edge, the arms and legs pass in front of them
    "left_shoulder": 0.015, "right_shoulder": 0.015, "left_hip": 0.015, "right_hip": 0.015,
    # elbows and knees: small joints, inferred from the limb's pixels, occluded by the limb itself when it points at the camera
    "left_elbow": 0.020, "right_elbow": 0.020, "left_knee": 0.020, "right_knee": 0.020,
    # wrists and ankles: thin segments, few pixels, the hand or foot merges with the forearm or floor
    "left_wrist": 0.025, "right_wrist": 0.025, "left_ankle": 0.025, "right_ankle": 0.025,
    # hands and feet: the smallest, fastest parts, a handful of pixels and no shape to lock onto
    "left_hand": 0.030, "right_hand": 0.030, "left_toe": 0.030, "right_toe": 0.030,
}

#: Jitter of a joint :data:`KINECT_V1_SIGMA` does not name, metres.
_DEFAULT_SIGMA = 0.015

#: Calibration poses of an untrimmed start or end (:func:`calibration_positions`).
CALIBRATION_POSES = ("t", "a", "idle")


@dataclass(frozen=True, eq=False)
class SensorFrames:
    """What the simulated sensor gave.

    Attributes
    ----------
    names : tuple of str, length ``J``
        Point names (``kinect-v1``), one per body joint the preset maps.
    joints : tuple of str, length ``J``
        The motive joint each point measures.
    positions : ndarray, shape ``(T, J, 3)``
        Metres, the body frame's axes (``+y`` up); NaN in lost frames.
    times : ndarray, shape ``(T,)``
        Seconds from 0, ``1 / rate`` apart.
    rate : float
        Frames per second.
    lost : ndarray of bool, shape ``(T,)``
        The frames whose skeleton was lost.
    lead, trail : float
        Seconds added before and after the movement (calibration pose and settling).
    """

    names: tuple[str, ...]
    joints: tuple[str, ...]
    positions: Array
    times: Array
    rate: float
    lost: NDArray[np.bool_]
    lead: float = 0.0
    trail: float = 0.0


def _bones(pos: Array, parents: NDArray[np.int64]) -> Array:
    """Bone vectors ``(..., J, 3)``, each joint minus its parent (the base: its own position)."""
    out = pos.copy()
    child = np.flatnonzero(parents >= 0)
    out[..., child, :] = pos[..., child, :] - pos[..., parents[child], :]
    return out


def _joints(bones: Array, parents: NDArray[np.int64]) -> Array:
    """Positions from bone vectors (the inverse of :func:`_bones`; parents in topological order)."""
    out = bones.copy()
    for j in range(1, len(parents)):  # over joints (about 20), vectorised over frames
        if parents[j] >= 0:
            out[..., j, :] += out[..., parents[j], :]
    return out


def chained_jitter(sigma: Array, parents: NDArray[np.int64], shape: tuple[int, ...],
                   rng: np.random.Generator) -> Array:
    """Jitter ``(*shape, J, 3)`` whose standard deviation per coordinate is ``sigma`` ``(J,)`` at each
    joint, carried down the skeleton (``parents``, in topological order): each joint's error is its
    parent's plus its own part, of standard deviation ``sqrt(sigma_j^2 - sigma_parent^2)`` (none where a
    joint is given less than its parent, which then jitters as much as its parent).

    A skeleton tracker fits bones to the depth image: a point's error is mostly the error of the limb it
    is on, and neighbouring points move together. Measured on real Kinect v1 skeletons
    (``scripts/sensor_noise.py``), the hand jitters against its wrist by 1.5-7 mm (UTKinect, MSR Action3D),
    against the 39 mm that independent jitter of 3 and 2.5 cm would give; chained, 17 mm.
    """
    own = np.sqrt(np.maximum(sigma ** 2 - np.where(parents >= 0, sigma[np.maximum(parents, 0)], 0.0) ** 2, 0.0))
    return _joints(rng.standard_normal((*shape, len(parents), 3)) * own[:, None], parents)


def calibration_positions(frame: Array, body: Body, pose: str = "t") -> Array:
    """One frame's positions with both arms in a calibration pose, ``(J, 3)`` metres.

    ``"t"``: each arm straight out to its side, horizontal; ``"a"``: out to the
    side and 45 degrees down; ``"idle"``: the frame unchanged. The side is the
    line between the shoulders, up the line from the hip to the neck; arm
    bone lengths are kept.
    """
    if pose not in CALIBRATION_POSES:
        raise ValueError(f"calibration pose {pose!r} is not one of {', '.join(CALIBRATION_POSES)}")
    frame = np.asarray(frame, dtype=np.float64)
    if pose == "idle":
        return frame.copy()
    ix = {j: i for i, j in enumerate(body.joints)}
    need = ("hip", "neck", "left_shoulder", "right_shoulder")
    if any(n not in ix for n in need):
        raise ValueError(f"body {body.name!r} lacks one of {', '.join(need)}: no calibration pose; use pose='idle'")
    side = frame[ix["right_shoulder"]] - frame[ix["left_shoulder"]]
    up = frame[ix["neck"]] - frame[ix["hip"]]
    up = up / np.linalg.norm(up)
    side = side - up * (side @ up)
    side = side / np.linalg.norm(side)
    drop = 0.0 if pose == "t" else np.pi / 4
    parents = body.parents
    bones = _bones(frame, parents)
    for s, sign in (("right", 1.0), ("left", -1.0)):
        d = sign * side * np.cos(drop) - up * np.sin(drop)
        for j in (f"{s}_elbow", f"{s}_wrist", f"{s}_hand"):
            if j in ix:
                bones[ix[j]] = d * np.linalg.norm(bones[ix[j]])
    return _joints(bones, parents)


def _blend(a: Array, b: Array, w: Array, parents: NDArray[np.int64]) -> Array:
    """Frames between poses ``a`` and ``b`` ``(J, 3)`` at weights ``w`` ``(K,)``: each bone turns, keeping its length."""
    ba, bb = _bones(a, parents), _bones(b, parents)
    mix = ba[None] * (1.0 - w[:, None, None]) + bb[None] * w[:, None, None]
    la, lb = np.linalg.norm(ba, axis=-1), np.linalg.norm(bb, axis=-1)
    length = la[None] * (1.0 - w[:, None]) + lb[None] * w[:, None]
    n = np.linalg.norm(mix, axis=-1)
    ok = n > 1e-9
    scaled = np.where(ok[..., None], mix / np.where(ok, n, 1.0)[..., None] * length[..., None], mix)
    root = np.flatnonzero(parents < 0)
    scaled[:, root] = mix[:, root]  # the base joint moves straight
    return _joints(scaled, parents)


def _lost_mask(n: int, share: float, runs: tuple[int, int], rng: np.random.Generator) -> NDArray[np.bool_]:
    """``(n,)`` mask of ``round(share * n)`` lost frames in separate runs of ``runs[0]..runs[1]`` frames,
    never the first or the last frame (the recording's span is kept)."""
    lost = np.zeros(n, dtype=bool)
    k = int(round(share * n))
    if k == 0 or n < 3:
        return lost
    lo, hi = runs
    lengths = rng.integers(lo, hi + 1, size=k // lo + 1)
    lengths = lengths[: int(np.searchsorted(np.cumsum(lengths), k)) + 1]
    lengths[-1] -= int(lengths.sum()) - k  # the last run is cut to make exactly k
    lengths = lengths[lengths > 0]
    free = n - k
    m = len(lengths)
    if m > free - 1:
        raise ValueError(f"lost_share {share:g} leaves too few kept frames ({free}) to separate {m} runs")
    slots = np.sort(rng.choice(np.arange(1, free), size=m, replace=False))  # kept frames before each run
    starts = slots + np.concatenate([[0], np.cumsum(lengths)[:-1]])
    idx = np.repeat(starts, lengths) + (np.arange(k) - np.repeat(np.cumsum(lengths) - lengths, lengths))
    lost[idx] = True
    return lost


def kinect_like(source: "Trajectory | Array", rng: np.random.Generator, *, times: Array | None = None,
                body: Body | None = None, rate: float = 30.0, sigma: Mapping[str, float] | None = None,
                lost_share: float = 0.02, lost_run: tuple[int, int] = (1, 4), bone_wobble: float = 0.03,
                lead: float = 0.0, trail: float = 0.0, pose: str = "t", settle: float = 0.6) -> SensorFrames:
    """Clean joint positions as a Kinect v1 skeleton tracker would give them (module docs).

    Parameters
    ----------
    source : Trajectory or ndarray, shape ``(T, J, 3)``
        Clean positions, metres, ``body``'s joints in its order; a trajectory
        gives its own ``times`` and ``body``.
    rng : numpy.random.Generator
        Every random draw; the same seed gives the same frames.
    times : ndarray, shape ``(T,)``, optional
        Seconds of an array ``source`` (required for one).
    body : Body, optional
        The body of an array ``source`` (default :func:`motive.body.default_body`).
    rate : float
        Sensor frames per second (Kinect v1: 30, 15 when the USB bus or the host falls behind).
    sigma : mapping of str to float, optional
        Jitter per motive joint, metres per coordinate; joints it leaves out
        take :data:`KINECT_V1_SIGMA` (default: all of it).
    lost_share : float
        Share of the sensor's frames lost, in ``[0, 0.5)``.
    lost_run : (int, int)
        Shortest and longest run of lost frames.
    bone_wobble : float
        Standard deviation of each bone's length, relative, frame to frame (0.03: 3 %).
    lead, trail : float
        Seconds held in the calibration ``pose`` before and after the movement
        (plus ``settle`` seconds each to move between the pose and the movement).
    pose : str
        ``"t"``, ``"a"`` or ``"idle"`` (:func:`calibration_positions`).
    settle : float
        Seconds to move between the calibration pose and the movement (only with ``lead`` / ``trail``).

    Returns
    -------
    SensorFrames
    """
    if hasattr(source, "positions"):
        pos0, t0, body = np.asarray(source.positions, float), np.asarray(source.times, float), source.body
    else:
        if times is None:
            raise ValueError("kinect_like: an array source needs times= (seconds, one a frame)")
        pos0, t0 = np.asarray(source, float), np.asarray(times, float)
        body = default_body() if body is None else body
    if pos0.ndim != 3 or pos0.shape[1:] != (len(body.joints), 3) or t0.shape != pos0.shape[:1]:
        raise ValueError(f"kinect_like: positions {pos0.shape} and times {t0.shape} do not fit body "
                         f"{body.name!r} ({len(body.joints)} joints)")
    if not (rate > 0 and 0 <= lost_share < 0.5 and 1 <= lost_run[0] <= lost_run[1] and bone_wobble >= 0
            and lead >= 0 and trail >= 0 and settle >= 0):
        raise ValueError("kinect_like: rate > 0, 0 <= lost_share < 0.5, 1 <= lost_run[0] <= lost_run[1], "
                         "bone_wobble, lead, trail and settle >= 0")
    from ..mocap.presets import KINECT_V1  # noqa: PLC0415

    parents = body.parents
    dt0 = float(np.median(np.diff(t0))) if len(t0) > 1 else 1.0 / rate
    parts, t_parts = [pos0], [t0 - t0[0]]
    lead_s = trail_s = 0.0
    n_set = int(round(settle / dt0))
    ease = (np.arange(n_set) + 1.0) / (n_set + 1.0)
    ease = ease * ease * (3.0 - 2.0 * ease)  # smoothstep: the arms start and stop at rest, in and out of the pose
    if lead > 0:
        cal = calibration_positions(pos0[0], body, pose)
        n_hold = int(round(lead / dt0))
        pre = np.concatenate([np.repeat(cal[None], n_hold, axis=0), _blend(cal, pos0[0], ease, parents)])
        lead_s = len(pre) * dt0
        parts.insert(0, pre)
        t_parts = [np.arange(len(pre)) * dt0, t_parts[0] + lead_s]
    if trail > 0:
        cal = calibration_positions(pos0[-1], body, pose)
        n_hold = int(round(trail / dt0))
        post = np.concatenate([_blend(pos0[-1], cal, ease, parents), np.repeat(cal[None], n_hold, axis=0)])
        trail_s = len(post) * dt0
        parts.append(post)
        t_parts.append(t_parts[-1][-1] + (np.arange(len(post)) + 1.0) * dt0)
    pos, t = np.concatenate(parts), np.concatenate(t_parts)
    # resample onto the sensor's grid (linear between the clean frames)
    grid = np.arange(int(np.floor(t[-1] * rate + 1e-6)) + 1) / rate
    i = np.clip(np.searchsorted(t, grid, side="right") - 1, 0, max(len(t) - 2, 0))
    if len(t) > 1:
        w = np.clip((grid - t[i]) / (t[i + 1] - t[i]), 0.0, 1.0)[:, None, None]
        pos = pos[i] * (1.0 - w) + pos[i + 1] * w
    else:
        pos = np.repeat(pos[:1], len(grid), axis=0)
    n = len(grid)
    # bone lengths wobble, then every joint jitters
    if bone_wobble > 0:
        bones = _bones(pos, parents)
        scale = np.maximum(1.0 + bone_wobble * rng.standard_normal((n, len(parents))), 0.5)
        scale[:, parents < 0] = 1.0
        pos = _joints(bones * scale[..., None], parents)
    sig = {**KINECT_V1_SIGMA, **(dict(sigma) if sigma is not None else {})}
    s = np.array([sig.get(j, _DEFAULT_SIGMA) for j in body.joints])
    pos = pos + chained_jitter(s, parents, (n,), rng)
    lost = _lost_mask(n, lost_share, lost_run, rng)
    pos[lost] = np.nan
    keep = [i for i, j in enumerate(body.joints) if j in KINECT_V1.mapping.joints]
    joints = tuple(body.joints[i] for i in keep)
    names = tuple(KINECT_V1.mapping.joints[j][0] for j in joints)
    return SensorFrames(names, joints, pos[:, keep], grid, float(rate), lost, lead_s, trail_s)


def sensor_trajectory(frames: SensorFrames, body: Body | None = None) -> "KeypointTrajectory":
    """``frames`` through the keypoint reader's path onto ``body`` (default body): lost frames dropped,
    resampled, levelled, retargeted from positions; :attr:`~motive.mocap.KeypointTrajectory.dropped_frames`
    counts the lost ones (the reader's warning about them is not raised)."""
    from ..mocap.keypoints import KeypointWarning, keypoints_from_array, trajectory_from_keypoints  # noqa: PLC0415

    body = default_body() if body is None else body
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", KeypointWarning)
        kp = keypoints_from_array(frames.positions, frames.names, frames.times, "kinect-v1", body=body,
                                  source="<kinect-like sensor>")
    return trajectory_from_keypoints(kp, body, path="<kinect-like sensor>")
