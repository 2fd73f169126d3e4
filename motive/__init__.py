"""motive: a symbolic representation of articulated human movement.

The public vocabulary follows the reference's environment::

    from motive import quat, axis, interp, simple, super_movement, sample
    salute = super_movement({
        "right_elbow": [(0, simple(quat(1.8, axis(-1, 0, 0)), interp([1000, 0, 10000, 0, 0, -4000]), 6))],
        "right_shoulder": [(3, simple(quat(1.7, axis(-0.5, 1, 0)), interp([50000, -1000, -50000]), 4))],
    })
    trajectory = sample(salute)          # default body, 60 Hz
    trajectory.position("right_wrist")   # (T, 3) metres

Conventions (radians, seconds, metres; quaternions scalar first; +y up, +x the
body's left, +z ahead) are stated in :mod:`motive.rotation` and
:mod:`motive.body`.
"""

from .body import Body, BodyError, Joint, Limb, Pose, Segment, default_body
from .kinematics import Trajectory, end_pose, forward_kinematics, sample, schedule
from .movement import (
    FREE,
    Choice,
    Free,
    MovementError,
    Range,
    SimpleMovement,
    Step,
    SuperMovement,
    cycle,
    is_open,
    simple,
    super_movement,
)
from .operations import (
    append,
    combine,
    combine_duration,
    combine_rotation,
    merge,
    mirror,
    repeat,
    scale_time,
)
from .rotation import angle_between, axis, qmul, quat, slerp
from .timing import Ease, InterpFn, Linear, Profile, Table, combine_interp, ease, interp, linear

__version__ = "0.1.0"


def __getattr__(name: str):
    """``motive.classify`` and ``motive.find`` (:mod:`motive.recognition`), imported on first use."""
    if name in ("classify", "find"):
        from . import recognition  # noqa: PLC0415

        return getattr(recognition.api, name)
    raise AttributeError(f"module 'motive' has no attribute {name!r}")


__all__ = [
    "Body", "BodyError", "Joint", "Limb", "Pose", "Segment", "default_body",
    "Trajectory", "end_pose", "forward_kinematics", "sample", "schedule",
    "FREE", "Choice", "Free", "MovementError", "Range", "SimpleMovement", "Step", "SuperMovement",
    "cycle", "is_open", "simple", "super_movement",
    "append", "combine", "combine_duration", "combine_rotation", "merge", "mirror", "repeat", "scale_time",
    "angle_between", "axis", "qmul", "quat", "slerp",
    "Ease", "InterpFn", "Linear", "Profile", "Table", "combine_interp", "ease", "interp", "linear",
    "classify", "find",
]
