"""One call from a BVH file to motive values: :func:`load_capture`.

``load_capture`` reads the file (a BVH, or a 3D keypoint file:
:mod:`motive.mocap.keypoints`, told apart by
:func:`~motive.mocap.keypoints.keypoint_kind`), retargets it onto a body
(:func:`~motive.mocap.retarget.retarget_bvh`), fits the tracks with simple
movements (:func:`~motive.mocap.fit.fit_tracks`) and returns everything a
viewer or a classifier needs as a :class:`Capture`.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path
from typing import Iterator, Mapping

from ..body import Body, Pose
from ..kinematics import Trajectory, forward_kinematics
from ..movement import SuperMovement
from .bvh_parse import read_bvh
from .bvh_types import BVH
from .fit import FitReport, fit_tracks
from .keypoints import keypoint_kind, read_keypoints
from .presets import SkeletonMapping
from .retarget import Retargeted, retarget_bvh

__all__ = ["Capture", "load_capture", "capture_from_bvh", "capture_from_keypoints", "load_trajectory",
           "trajectory_from_bvh"]


@dataclass(frozen=True, eq=False)
class Capture:
    """A captured movement carried onto a motive body and fitted.

    Attributes
    ----------
    body : Body
    movement : SuperMovement
        The fitted movement (in place: motive movements do not translate the base).
    initial : Pose
        The first frame's local orientations; the movement starts from it.
    report : FitReport
        Per-joint error of the fitted movement against the retargeted capture.
    trajectory : Trajectory
        The retargeted capture itself on the body, at the capture's frames,
        with the base following the capture's root (metres).
    retargeted : Retargeted
        Details of the retargeting (mapping used, facing, capture positions).
    name : str
        The file's stem.

    Notes
    -----
    ``body, trajectory = capture`` unpacks the two values a player needs.
    """

    body: Body
    movement: SuperMovement
    initial: Pose
    report: FitReport
    trajectory: Trajectory
    retargeted: Retargeted
    name: str = ""

    def __iter__(self) -> Iterator:
        return iter((self.body, self.trajectory))

    def to_dict(self) -> dict:
        """Summary as plain data: name, skeleton, mapping, frames and the fit report."""
        r = self.retargeted
        d = {"name": self.name, "skeleton": r.skeleton, "frames": len(r.times), "frame_time": r.frame_time,
             "duration": float(r.times[-1]) if len(r.times) else 0.0, "facing_deg": r.facing_deg,
             "mapping": r.mapping, "unmapped": list(r.unmapped), "fit": self.report.to_dict()}
        if r.unknown_twist or r.dropped_frames:  # joint positions: what they could not say, and the frames lost
            d["unknown_twist"] = list(r.unknown_twist)
            d["dropped_frames"] = r.dropped_frames
        return d


def capture_from_bvh(bvh: BVH, skeleton: "str | os.PathLike[str] | Mapping | SkeletonMapping | None" = None,
                     body: Body | None = None, tolerance_deg: float = 5.0, *, name: str = "",
                     face_forward: bool = True, max_steps: int | None = None, min_duration: float = 0.0,
                     report: bool = True, partial: bool = False) -> Capture:
    """:func:`load_capture` for a BVH already read."""
    r = retarget_bvh(bvh, skeleton, body, face_forward=face_forward, partial=partial)
    fit = fit_tracks(r.local, r.fitted_joints, bvh.frame_time, r.body,  # (a BVH's frame time is >= MIN_FRAME_TIME) tolerance_deg=tolerance_deg, max_steps=max_steps,
                     min_duration=min_duration, name=name, report=report)
    return Capture(r.body, fit.movement, fit.initial, fit.report, _trajectory(r, fit.movement), r, name)


def _trajectory(r: Retargeted, movement: SuperMovement) -> Trajectory:
    """The retargeted capture's forward kinematics as a trajectory (base following the capture's root)."""
    g, p = forward_kinematics(r.body, r.local, r.root_positions)
    return Trajectory(r.times, r.body.joints, r.local, g, p, r.body, movement)


def trajectory_from_bvh(bvh: BVH, skeleton: "str | os.PathLike[str] | Mapping | SkeletonMapping | None" = None,
                        body: Body | None = None, *, face_forward: bool = True, partial: bool = False) -> Trajectory:
    """A BVH already read, retargeted onto ``body`` (default body), as a trajectory without fitting.

    What the recogniser reads: ``times (T,)`` seconds, local and body-frame
    orientations ``(T, J, 4)``, positions ``(T, J, 3)`` metres; its movement
    is empty (no simple movements are fitted). See
    :func:`~motive.mocap.retarget.retarget_bvh` for the options.
    """
    r = retarget_bvh(bvh, skeleton, body, face_forward=face_forward, partial=partial)
    return _trajectory(r, SuperMovement(()))


def load_trajectory(path: str | os.PathLike[str], skeleton: "str | os.PathLike[str] | Mapping | SkeletonMapping | None" = None,
                    body: Body | None = None, *, strict: bool = False, rate: float | None = None,
                    **options) -> Trajectory:
    """Read a BVH or 3D keypoint file and retarget it onto ``body`` as a trajectory, without fitting.

    ``strict`` as in :func:`load_capture` (BVH only); ``rate`` (keypoint files
    only: :func:`~motive.mocap.keypoints.read_keypoints`); ``options``:
    ``face_forward``, ``partial`` (:func:`trajectory_from_bvh`).
    """
    if keypoint_kind(path) == "keypoints":
        return read_keypoints(path, skeleton, rate, body, **options)
    return trajectory_from_bvh(read_bvh(Path(path), strict=strict), skeleton, body, **options)


def capture_from_keypoints(path: str | os.PathLike[str],
                           skeleton: "str | os.PathLike[str] | Mapping | SkeletonMapping | None" = None,
                           body: Body | None = None, tolerance_deg: float = 5.0, *, rate: float | None = None,
                           name: str = "", face_forward: bool = True, max_steps: int | None = None,
                           min_duration: float = 0.0, report: bool = True, partial: bool = False) -> Capture:
    """:func:`load_capture` for a 3D keypoint file (:func:`~motive.mocap.keypoints.read_keypoints`).

    The fitted movement cannot know what the points do not give: the joints of
    :attr:`~motive.mocap.retarget.Retargeted.unknown_twist` keep their placeholder twist.
    """
    t = read_keypoints(path, skeleton, rate, body, face_forward=face_forward, partial=partial)
    r = t.retargeted
    assert r is not None
    ft = r.frame_time if r.frame_time > 0 else 1.0 / 30.0
    fit = fit_tracks(r.local, r.fitted_joints, ft, r.body, tolerance_deg=tolerance_deg, max_steps=max_steps,
                     min_duration=min_duration, name=name, report=report)
    return Capture(r.body, fit.movement, fit.initial, fit.report, _trajectory(r, fit.movement), r, name)


def load_capture(path: str | os.PathLike[str], skeleton: "str | os.PathLike[str] | Mapping | SkeletonMapping | None" = None,
                 body: Body | None = None, tolerance_deg: float = 5.0, *, strict: bool = False, **options) -> Capture:
    """Read a BVH file, retarget it onto ``body`` and fit it with simple movements.

    Parameters
    ----------
    path : str or PathLike
        A ``.bvh`` file, or a 3D keypoint file (``.csv``, ``.txt``, ``.npy``,
        ``.npz``: :func:`~motive.mocap.keypoints.read_keypoints`, which takes
        ``rate=`` among the options).
    skeleton : str, path, mapping or SkeletonMapping, optional
        Preset name (``bandai``, ``cmu``, ``mixamo``), mapping file or dict;
        default: detected from the joint names.
    body : Body, optional
        Default :func:`motive.body.default_body`.
    tolerance_deg : float
        RMS error per joint the fit aims at (degrees).
    strict : bool
        Refuse (:class:`~motive.mocap.BVHError`) a file whose frame count
        disagrees with its data. Default ``False``: read it leniently, taking
        the frames it holds with a :class:`~motive.mocap.BVHWarning` (the
        ``motive`` command prints those as one ``motive: warning:`` line each;
        its commands read strictly unless ``--lenient``).
    **options
        ``face_forward``, ``partial``, ``max_steps``, ``min_duration``, ``report``
        (``False`` skips measuring the fit's error by re-sampling, when only
        the movement is wanted; see :func:`~motive.mocap.retarget.retarget_bvh`
        and :func:`~motive.mocap.fit.fit_tracks`).

    Returns
    -------
    Capture
    """
    p = Path(path)
    if keypoint_kind(p) == "keypoints":
        return capture_from_keypoints(p, skeleton, body, tolerance_deg, name=p.stem, **options)
    options.pop("rate", None)
    bvh = read_bvh(p, strict=strict)
    return capture_from_bvh(bvh, skeleton, body, tolerance_deg, name=p.stem, **options)
