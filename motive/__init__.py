"""motive: a symbolic representation of articulated human movement.

A *simple movement* is one joint rotation (a rotation, an interpolation
function, a duration); a *super movement* sequences simple movements on
several joints over time, as words make a phrase. Movements may be *open*
(an attribute left free or given as a range or a set) and then stand for
every closed movement they admit::

    from motive import quat, axis, interp, simple, super_movement, sample
    salute = super_movement({
        "right_elbow": [(0, simple(quat(1.8, axis(-1, 0, 0)), interp([1000, 0, 10000, 0, 0, -4000]), 6))],
        "right_shoulder": [(3, simple(quat(1.7, axis(-0.5, 1, 0)), interp([50000, -1000, -50000]), 4))],
    })
    trajectory = sample(salute)          # the default body, 60 Hz, from the rest pose
    trajectory.position("right_wrist")   # (T, 3) metres

The vocabulary, all importable from ``motive``:

rotations (``motive.rotation``)
    quat(angle, axis), axis(x, y, z), qmul, slerp, angle_between
timing (``motive.timing``)
    interp(accelerations), ease(shape), linear(), combine_interp,
    InterpFn, Profile, Ease, Linear, Table
bodies (``motive.body``)
    default_body(), Body, Limb, Segment, Joint, Pose, BodyError
movements (``motive.movement``)
    simple, super_movement, cycle, is_open, SimpleMovement, SuperMovement,
    Step, Range, Choice, Free, FREE, MovementError
operations (``motive.operations``)
    combine_rotation, combine_interp, combine_duration, combine, append,
    merge, scale_time, mirror, repeat
sampling (``motive.kinematics``)
    sample(movement, body=None, times=None, rate=None, initial=None) -> Trajectory,
    end_pose, schedule, forward_kinematics, Trajectory

Further on, each with its own help:

* ``motive.store.Library`` -- the movement library in a database
  (``library["salute"]``, ``"salute" in library``, ``for entry in library``);
* ``classify(movement_or_trajectory, initial=None, body=None)`` -> ranked
  classes, and ``find(trajectory)`` -> the gestures in a long recording, with
  start and end times (``motive.recognition``: detectors, timed events and a
  probabilistic grammar);
* ``motive.mocap`` -- BVH capture in (retargeted and fitted) and out;
* ``motive.view`` -- windows, offscreen images and plots (the ``view`` and
  ``plot`` extras);
* ``motive.paths``, ``motive.limits``, ``motive.retarget``, ``motive.examples``
  (the reference's listings), ``motive.resources`` (the shipped library and
  grammars);
* the ``motive`` command (``motive --help``) and ``motive repl``.

Conventions: radians, seconds, metres; quaternions are float64 ``(..., 4)``
arrays, scalar first ``(w, x, y, z)``; the body frame is right-handed with
``+y`` up, ``+x`` the body's left and ``+z`` ahead (stated in full in
``motive.rotation`` and ``motive.body``).

``help(motive)`` shows this guide only: the names above are documented where
they are defined (``help(motive.sample)``, ``help(motive.Body)``).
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


#: Names imported on first use (the recogniser and nltk take as long to import as the rest of motive):
#: ``from motive import classify, find`` works; ``from motive import *`` leaves them out.
LAZY = ("classify", "find")


def __getattr__(name: str):
    """``motive.classify`` and ``motive.find`` (:mod:`motive.recognition`), imported on first use."""
    if name in LAZY:
        from . import recognition  # noqa: PLC0415

        return getattr(recognition.api, name)
    raise AttributeError(f"module 'motive' has no attribute {name!r}")


# No ``__all__``: with one, pydoc's help(motive) prints every class and
# function above in full (1,600 lines) instead of this guide. ``VOCABULARY``
# lists the public names (what ``motive repl`` puts in scope).
VOCABULARY = (
    "Body", "BodyError", "Joint", "Limb", "Pose", "Segment", "default_body",
    "Trajectory", "end_pose", "forward_kinematics", "sample", "schedule",
    "FREE", "Choice", "Free", "MovementError", "Range", "SimpleMovement", "Step", "SuperMovement",
    "cycle", "is_open", "simple", "super_movement",
    "append", "combine", "combine_duration", "combine_rotation", "merge", "mirror", "repeat", "scale_time",
    "angle_between", "axis", "qmul", "quat", "slerp",
    "Ease", "InterpFn", "Linear", "Profile", "Table", "combine_interp", "ease", "interp", "linear",
    "classify", "find",
)
