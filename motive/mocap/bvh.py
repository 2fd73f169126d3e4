"""BVH motion capture: read, write, local poses and forward kinematics.

One import for the BVH part of :mod:`motive.mocap`; the work is done in
:mod:`~motive.mocap.bvh_parse`, :mod:`~motive.mocap.bvh_write` and
:mod:`~motive.mocap.bvh_fk`, on the values of :mod:`~motive.mocap.bvh_types`.

Examples
--------
>>> b = read_bvh("walk.bvh", scale=0.01)           # doctest: +SKIP
>>> orient, pos = forward_kinematics(b)              # doctest: +SKIP
>>> write_bvh(b, "copy.bvh")                         # doctest: +SKIP
"""

from __future__ import annotations

from .bvh_fk import end_site_positions, forward_kinematics, local_positions, local_rotations
from .bvh_parse import BVHWarning, decode_bvh, parse_bvh, read_bvh
from .bvh_types import BVH, CHANNEL_NAMES, BVHError, BVHJoint, PositionMode
from .bvh_write import format_bvh, write_bvh

__all__ = [
    "BVH",
    "BVHJoint",
    "BVHError",
    "BVHWarning",
    "CHANNEL_NAMES",
    "PositionMode",
    "read_bvh",
    "parse_bvh",
    "decode_bvh",
    "write_bvh",
    "format_bvh",
    "local_rotations",
    "local_positions",
    "forward_kinematics",
    "end_site_positions",
]
