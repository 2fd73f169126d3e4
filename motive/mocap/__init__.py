"""Captured motion: BVH reading, writing and forward kinematics; 3D keypoint files
(:func:`read_keypoints`, :mod:`~motive.mocap.keypoints`); retargeting
captures onto motive bodies, fitting them with simple movements, and writing
sampled movements as BVH; how much a recording's points jitter
(:func:`measurement_noise`, :mod:`~motive.mocap.noise`).

See :mod:`motive.mocap.bvh` for the file conventions (degrees in files,
quaternions ``(w, x, y, z)`` in results, lengths in the file's unit unless
scaled), :mod:`~motive.mocap.retarget` for the rest-pose alignment,
:mod:`~motive.mocap.fit` for the fitting and :func:`load_capture` for all of
it in one call.
"""

from .bvh import (
    BVH,
    CHANNEL_NAMES,
    BVHError,
    BVHJoint,
    BVHWarning,
    PositionMode,
    end_site_positions,
    decode_bvh,
    format_bvh,
    forward_kinematics,
    local_positions,
    local_rotations,
    parse_bvh,
    read_bvh,
    write_bvh,
)
from .capture import (
    Capture,
    capture_from_bvh,
    capture_from_keypoints,
    load_capture,
    load_trajectory,
    trajectory_from_bvh,
)
from .export import euler_zxy, export_bvh, movement_to_bvh, trajectory_to_bvh
from .fuzz import fuzz_target
from .keypoints import (
    KeypointError,
    KeypointTrajectory,
    KeypointWarning,
    Keypoints,
    keypoint_kind,
    keypoints_from_array,
    read_keypoint_positions,
    read_keypoints,
    trajectory_from_keypoints,
)
from .fit import Fit, FitReport, fit_error, fit_tracks
from .noise import measurement_noise
from .presets import (
    KEYPOINT_PRESETS,
    PRESETS,
    KeypointPreset,
    SkeletonMapping,
    detect_skeleton,
    load_mapping,
    mapping_from_dict,
    preset,
    resolve_mapping,
)
from .retarget import IncompleteMappingError, Retargeted, required_joints, retarget_bvh, retarget_positions

__all__ = [
    "BVH",
    "BVHJoint",
    "BVHError",
    "BVHWarning",
    "CHANNEL_NAMES",
    "PositionMode",
    "read_bvh",
    "measurement_noise",
    "parse_bvh",
    "write_bvh",
    "format_bvh",
    "local_rotations",
    "local_positions",
    "forward_kinematics",
    "end_site_positions",
    "Capture",
    "load_capture",
    "capture_from_bvh",
    "load_trajectory",
    "trajectory_from_bvh",
    "Retargeted",
    "retarget_bvh",
    "IncompleteMappingError",
    "required_joints",
    "SkeletonMapping",
    "PRESETS",
    "preset",
    "detect_skeleton",
    "load_mapping",
    "mapping_from_dict",
    "resolve_mapping",
    "Fit",
    "FitReport",
    "fit_tracks",
    "fit_error",
    "trajectory_to_bvh",
    "movement_to_bvh",
    "export_bvh",
    "euler_zxy",
    "fuzz_target",
    "decode_bvh",
    "retarget_positions",
    "capture_from_keypoints",
    "read_keypoints",
    "read_keypoint_positions",
    "keypoints_from_array",
    "trajectory_from_keypoints",
    "keypoint_kind",
    "Keypoints",
    "KeypointTrajectory",
    "KeypointError",
    "KeypointWarning",
    "KeypointPreset",
    "KEYPOINT_PRESETS",
]
