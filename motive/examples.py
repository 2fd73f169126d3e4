"""The reference's listings (Sec. 3.1 and 3.2) as motive values.

These are the executable specification the tests use; the library folder
carries the same movements as text.
"""

from __future__ import annotations

from .movement import FREE, SimpleMovement, SuperMovement, cycle, simple, super_movement
from .rotation import axis, quat
from .timing import interp

__all__ = ["listing_3_1", "listing_3_2", "listing_3_4", "close_movement_axis", "salute", "flagging_wave"]


def listing_3_1() -> SimpleMovement:
    """A simple movement: 45 degrees about -x with a smooth start and stop, 3.5 s."""
    return simple(quat(0.7854, axis(-1, 0, 0)), interp([10, 0, 0, -5, -5]), 3.5)


def listing_3_2() -> SuperMovement:
    """Two simple movements on the right shoulder, the second after a 1 s pause."""
    return super_movement(
        {
            "right_shoulder": [
                (0.0, simple(quat(0.7854, axis(-1, 0, 0)), interp([10, 0, 0, -5, -5]), 3.5)),
                (1.0, simple(quat(0.7854, axis(-1, 0, 0)), interp([5, 5, 5, 0, -15]), 2.0)),
            ]
        },
        name="listing_3_2",
    )


def listing_3_4() -> SimpleMovement:
    """The open movement of Listing 3.4: angle 0.5, axis left free."""
    return simple((0.5, FREE), interp([100, 0, 100, 0]), 3)


def close_movement_axis(ax) -> SimpleMovement:
    """Listing 3.4: close the open movement with the given axis."""
    return listing_3_4().close(axis=ax)


def salute() -> SuperMovement:
    """Listing 3.5: the elbow brings the forearm up, then the shoulder brings it to the chest."""
    return super_movement(
        {
            "right_elbow": [(0, simple(quat(1.8, axis(-1, 0, 0)), interp([1000, 0, 10000, 0, 0, -4000]), 6))],
            "right_shoulder": [(3, simple(quat(1.7, axis(-0.5, 1, 0)), interp([50000, -1000, -50000]), 4))],
        },
        name="salute",
    )


def flagging_wave() -> SuperMovement:
    """Listing 3.6: both arms raised above the head, then waved side to side five times."""
    lin = interp([1, 0, 0])
    return super_movement(
        {
            "right_elbow": [
                (0, simple(quat(2.35, axis(-1, 0.25, 0)), lin, 2.5)),
                (0, simple(quat(2, axis(1, -0.25, 0)), lin, 2)),
                (0, simple(quat(0.3, axis(-1, 0, 0)), lin, 0.75)),
            ],
            "right_shoulder": [
                (1.5, simple(quat(2.45, axis(-1, 0.2, 0)), lin, 3)),
                (0, simple(quat(0.45, axis(0, 0, 1)), lin, 0.35)),
                *cycle([(0, simple(quat(0.9, axis(0, 0, -1)), lin, 0.75)), (0, simple(quat(0.9, axis(0, 0, 1)), lin, 0.75))], 5),
            ],
            "left_elbow": [
                (0, simple(quat(2.35, axis(-1, -0.25, 0)), lin, 2.5)),
                (0, simple(quat(2, axis(1, 0.25, 0)), lin, 2)),
                (0, simple(quat(0.3, axis(-1, 0, 0)), lin, 0.75)),
            ],
            "left_shoulder": [
                (1.5, simple(quat(2.3, axis(-1, -0.2, 0)), lin, 3)),
                (0, simple(quat(0.45, axis(0, 0, -1)), lin, 0.35)),
                *cycle([(0, simple(quat(0.9, axis(0, 0, 1)), lin, 0.75)), (0, simple(quat(0.9, axis(0, 0, -1)), lin, 0.75))], 5),
            ],
        },
        name="flagging_wave",
    )
