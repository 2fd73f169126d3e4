"""Captured motion: BVH reading, writing and forward kinematics.

See :mod:`motive.mocap.bvh` for conventions (degrees in files, quaternions
``(w, x, y, z)`` in results, lengths in the file's unit unless scaled).
"""

from .bvh import (
    BVH,
    CHANNEL_NAMES,
    BVHError,
    BVHJoint,
    BVHWarning,
    PositionMode,
    end_site_positions,
    format_bvh,
    forward_kinematics,
    local_positions,
    local_rotations,
    parse_bvh,
    read_bvh,
    write_bvh,
)

__all__ = [
    "BVH",
    "BVHJoint",
    "BVHError",
    "BVHWarning",
    "CHANNEL_NAMES",
    "PositionMode",
    "read_bvh",
    "parse_bvh",
    "write_bvh",
    "format_bvh",
    "local_rotations",
    "local_positions",
    "forward_kinematics",
    "end_site_positions",
]
