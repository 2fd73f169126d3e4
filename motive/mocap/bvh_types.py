"""Value types for BVH motion capture: :class:`BVHJoint`, :class:`BVH`, :class:`BVHError`.

Conventions
-----------
* A BVH file lists joints depth first; ``BVH.joints`` keeps that order, so a
  joint's parent always comes before it (``parent < index``; ``-1`` for a ROOT).
  A file may hold several ROOT hierarchies.
* ``BVH.motion`` is the MOTION section as written, shape ``(F, C)`` with
  ``C = sum(len(j.channels))``: rotation channels in **degrees**, position
  channels and offsets in the **file's length unit** (BVH declares none; CMU
  files use about 1/0.45 inch, Bandai files centimetres), times ``scale`` if a
  scale was applied on reading.
* Rotation channels of a joint are applied **intrinsically in the listed
  order**: ``Zrotation Yrotation Xrotation`` means ``R = Rz @ Ry @ Rx``.
  Position channels may sit anywhere in the list; their place does not matter.
* Position channels (on any joint) *replace* the matching OFFSET component
  (``position_mode="replace"``, as Blender reads them); ``"add"`` adds them to
  the OFFSET instead. Components without a channel keep the OFFSET value.
* Every number (offsets, End Sites, channel values) lies within
  :data:`VALUE_LIMIT` (``1e12``) in magnitude, so forward kinematics stays
  finite on any hierarchy; joint names hold no control characters, neither start nor end with a
  space of any kind, and are unique (compared exactly).
* The frame time lies from :data:`MIN_FRAME_TIME` (``1e-4`` s) to :data:`MAX_FRAME_TIME` (``1e6`` s).
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from functools import cached_property
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..movement import MAX_SECONDS

__all__ = [
    "BVHError",
    "BVHJoint",
    "BVH",
    "CHANNEL_NAMES",
    "PositionMode",
    "VALUE_LIMIT",
    "MIN_FRAME_TIME",
    "MAX_FRAME_TIME",
    "MAX_JOINTS",
    "check_name",
    "check_frame_time",
]

Array = NDArray[np.float64]
PositionMode = Literal["replace", "add"]

#: The six channel names, as written by :func:`~motive.mocap.bvh_write.format_bvh`.
CHANNEL_NAMES: tuple[str, ...] = (
    "Xposition",
    "Yposition",
    "Zposition",
    "Xrotation",
    "Yrotation",
    "Zrotation",
)


#: Largest magnitude of any BVH number (file units or degrees). Real captures
#: stay below ``1e6``; the bound keeps sums and rotations down any hierarchy finite.
VALUE_LIMIT = 1e12

#: Shortest frame time accepted, seconds (``1e-4``: 10 kHz). The fastest capture systems record a few kHz
#: (optical cameras at reduced resolution, inertial sensors); a shorter frame time is a corrupt or
#: mistyped field, and a clip's clock would collapse (``Frame Time: 0`` puts every frame at t = 0;
#: ``1e-12`` asks the recogniser for a heading window of 10**12 samples; ``5e-324`` for infinitely many).
MIN_FRAME_TIME = 1e-4

#: Longest frame time accepted, seconds (``1e6``, about 11.6 days): motive's longest duration
#: (:data:`motive.movement.MAX_SECONDS`). One frame interval longer than any movement motive can sample is a
#: corrupt field (``Frame Time: 1e12`` read as a rate of 10**-12 Hz, and gave durations of 10**14 s).
MAX_FRAME_TIME = MAX_SECONDS

#: Most joints in a hierarchy: 100,000. Real skeletons have tens to a few hundred (dense face rigs about a
#: thousand); each joint read costs about 2 KB of Python objects and arrays (name, offsets, channels), so
#: the bound keeps a hierarchy under ~200 MB, and the largest one can still be posed for 83 frames within
#: :data:`~motive.mocap.bvh_fk.MAX_JOINT_FRAMES`.
MAX_JOINTS = 100_000


class BVHError(ValueError):
    """A malformed BVH file or value, located by file, line and column.

    Parameters
    ----------
    message : str
        What was found and what was expected.
    source : str, optional
        File name (or ``"<string>"``).
    line, column : int, optional
        1-based position of the offending token.

    Attributes
    ----------
    message, source, line, column
        As given; ``str(err)`` is ``"source:line:column: message"`` on one
        line: control characters in the source or message (a joint name with a
        line break) are escaped by :func:`motive._text.escape`.
    """

    def __init__(
        self,
        message: str,
        *,
        source: str | None = None,
        line: int | None = None,
        column: int | None = None,
    ) -> None:
        self.message = message
        self.source = source
        self.line = line
        self.column = column
        where = source or "<bvh>"
        if line is not None:
            where += f":{line}"
            if column is not None:
                where += f":{column}"
        from .._text import escape  # noqa: PLC0415

        super().__init__(escape(f"{where}: {message}"))


def _frozen_array(a: ArrayLike, shape: tuple[int | None, ...], what: str) -> Array:
    if shape == (3,) and type(a) is tuple and len(a) == 3 and all(type(x) is float for x in a):
        # the reader's offsets: checked in Python (numpy calls cost more than the work on 3 floats)
        if not all(math.isfinite(x) for x in a):
            raise BVHError(f"{what}: values must be finite")
        if max(abs(x) for x in a) > VALUE_LIMIT:
            raise BVHError(f"{what}: values must be within +-{VALUE_LIMIT:g}, got {max(abs(x) for x in a)!r}")
        arr = np.array(a)
        arr.setflags(write=False)
        return arr
    if (isinstance(a, np.ndarray) and a.dtype == np.float64 and a.base is None and not a.flags.writeable
            and a.flags.c_contiguous):
        arr = a  # read-only and owning its data (the reader's arrays): nobody can change it, no copy
    else:
        arr = np.array(a, dtype=np.float64, copy=True)
    if arr.ndim != len(shape) or any(s is not None and s != n for s, n in zip(shape, arr.shape)):
        raise BVHError(f"{what}: expected shape {shape}, got {arr.shape}")
    if not _within_limit(arr):
        if not np.all(np.isfinite(arr)):
            raise BVHError(f"{what}: values must be finite")
        raise BVHError(f"{what}: values must be within +-{VALUE_LIMIT:g}, got {float(np.abs(arr).max())!r}")
    arr.setflags(write=False)
    return arr


def _within_limit(arr: np.ndarray) -> bool:
    """All values finite and within :data:`VALUE_LIMIT` (two reductions, no temporary array; nan fails)."""
    if arr.size == 0:
        return True
    return bool(-VALUE_LIMIT <= arr.min() and arr.max() <= VALUE_LIMIT)


def check_frame_time(value: float) -> str | None:
    """Why ``value`` is not an acceptable frame time (seconds), or None when it is.

    Accepted: finite, from :data:`MIN_FRAME_TIME` (``1e-4`` s, 10 kHz) to :data:`MAX_FRAME_TIME`
    (``1e6`` s). The reason names the bounds and how to fix the file.
    """
    if not math.isfinite(value):
        return f"frame time {value!r} is not finite"
    if value < 0:
        return f"frame time {value:g} s is negative; expected a frame time >= 0 (at least {MIN_FRAME_TIME:g} s)"
    if value < MIN_FRAME_TIME:
        return (f"frame time {value:g} s is below the minimum of {MIN_FRAME_TIME:g} s ({1 / MIN_FRAME_TIME:g} Hz, "
                f"faster than any capture system); set 'Frame Time:' to the seconds between frames "
                f"(e.g. 0.0333333 for 30 Hz)")
    if value > MAX_FRAME_TIME:
        return (f"frame time {value:g} s is above the maximum of {MAX_FRAME_TIME:g} s (motive's longest duration); "
                f"set 'Frame Time:' to the seconds between frames (e.g. 0.0333333 for 30 Hz)")
    return None


def check_name(name: str) -> int | None:
    """Index of the first character not allowed in a joint name, or None.

    Control characters (``\\x00``-``\\x1f``, ``\\x7f``-``\\x9f``, tabs
    included), line and paragraph separators and braces are refused.
    """
    m = _BAD_NAME_CHAR.search(name)
    return None if m is None else m.start()


#: Braces and the characters of Unicode categories Cc (C0, DEL, C1), Zl and Zp.
_BAD_NAME_CHAR = re.compile("[{}\x00-\x1f\x7f-\x9f\u2028\u2029]")


@dataclass(frozen=True, eq=False)
class BVHJoint:
    """One joint of a BVH hierarchy.

    Parameters
    ----------
    name : str
        As in the file (may contain ``:`` or spaces; no braces, line breaks or
        other control characters, see :func:`check_name`).
    parent : int
        Index of the parent joint in :attr:`BVH.joints`, ``-1`` for a ROOT.
    offset : array, shape ``(3,)``
        Rest offset from the parent, file length unit.
    channels : tuple of str
        Channel names in file order, each one of :data:`CHANNEL_NAMES`, no repeats.
    end_site : array, shape ``(3,)``, or None
        The ``End Site`` offset, or ``None`` when the joint has none.
    """

    name: str
    parent: int
    offset: Array
    channels: tuple[str, ...] = ()
    end_site: Array | None = None

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name or self.name != self.name.strip():
            raise BVHError(f"joint name {self.name!r}: must be a non-empty string without surrounding spaces")
        bad = check_name(self.name)
        if bad is not None:
            raise BVHError(
                f"joint name {self.name!r}: character {self.name[bad]!r} at {bad + 1} is not allowed "
                "(no braces, control characters or line breaks)"
            )
        object.__setattr__(self, "offset", _frozen_array(self.offset, (3,), f"joint {self.name!r} offset"))
        if self.end_site is not None:
            object.__setattr__(
                self, "end_site", _frozen_array(self.end_site, (3,), f"joint {self.name!r} End Site")
            )
        chans = tuple(self.channels)
        for c in chans:
            if c not in CHANNEL_NAMES:
                raise BVHError(f"joint {self.name!r}: unknown channel {c!r}; expected one of {CHANNEL_NAMES}")
        if len(set(chans)) != len(chans):
            raise BVHError(f"joint {self.name!r}: repeated channel in {chans}")
        object.__setattr__(self, "channels", chans)

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, BVHJoint):
            return NotImplemented
        same_end = (self.end_site is None and other.end_site is None) or (
            self.end_site is not None
            and other.end_site is not None
            and np.array_equal(self.end_site, other.end_site)
        )
        return (
            self.name == other.name
            and self.parent == other.parent
            and np.array_equal(self.offset, other.offset)
            and self.channels == other.channels
            and same_end
        )

    __hash__ = None  # type: ignore[assignment]


@dataclass(frozen=True, eq=False)
class BVH:
    """A BVH skeleton and its motion.

    Parameters
    ----------
    joints : tuple of BVHJoint
        Depth-first order of the file; each parent precedes its children. Names are unique (compared
        exactly, as written).
    frame_time : float
        Seconds per frame, from :data:`MIN_FRAME_TIME` (``1e-4``) to :data:`MAX_FRAME_TIME` (``1e6``).
    motion : array, shape ``(F, C)``
        Channel values per frame in file order (degrees; file length unit).
    position_mode : {"replace", "add"}
        How position channels combine with OFFSET (see module docs).

    Notes
    -----
    Arrays are copied and made read-only. Use :meth:`local_rotations`,
    :meth:`local_positions` and :meth:`forward_kinematics` to get poses.
    """

    joints: tuple[BVHJoint, ...]
    frame_time: float
    motion: Array = field(default_factory=lambda: np.zeros((0, 0)))
    position_mode: PositionMode = "replace"

    def __post_init__(self) -> None:
        joints = tuple(self.joints)
        if not joints:
            raise BVHError("a BVH needs at least one joint")
        if len(joints) > MAX_JOINTS:
            raise BVHError(f"{len(joints):,} joints: at most {MAX_JOINTS:,} (MAX_JOINTS)")
        for i, j in enumerate(joints):
            if not isinstance(j, BVHJoint):
                raise BVHError(f"joint {i}: expected a BVHJoint, got {type(j).__name__}")
            if not -1 <= j.parent < i:
                raise BVHError(f"joint {i} {j.name!r}: parent {j.parent} must be -1 or an earlier joint")
        object.__setattr__(self, "joints", joints)
        ft = float(self.frame_time)
        why = check_frame_time(ft)
        if why is not None:
            raise BVHError(why)
        seen: dict[str, int] = {}
        for i, j in enumerate(joints):
            k = seen.setdefault(j.name, i)
            if k != i:
                raise BVHError(f"joint {i} {j.name[:40]!r}: the same name as joint {k}; joint names must be unique")
        object.__setattr__(self, "frame_time", ft)
        n_ch = sum(len(j.channels) for j in joints)
        m = np.asarray(self.motion, dtype=np.float64)
        if m.size == 0 and m.ndim != 2:
            m = m.reshape(0, n_ch)
        object.__setattr__(self, "motion", _frozen_array(m, (None, n_ch), "motion"))
        if self.position_mode not in ("replace", "add"):
            raise BVHError(f"position_mode {self.position_mode!r}: expected 'replace' or 'add'")

    # -- shape -----------------------------------------------------------
    @property
    def n_frames(self) -> int:
        """Number of frames ``F``."""
        return int(self.motion.shape[0])

    @property
    def n_joints(self) -> int:
        """Number of joints ``J`` (End Sites not counted)."""
        return len(self.joints)

    @property
    def n_channels(self) -> int:
        """Number of channels per frame ``C``."""
        return int(self.motion.shape[1])

    @cached_property
    def names(self) -> tuple[str, ...]:
        """Joint names in order."""
        return tuple(j.name for j in self.joints)

    @property
    def parents(self) -> NDArray[np.int64]:
        """Parent indices, shape ``(J,)``, ``-1`` for roots."""
        return np.array([j.parent for j in self.joints], dtype=np.int64)

    @property
    def offsets(self) -> Array:
        """Rest offsets, shape ``(J, 3)``, file length unit."""
        return np.stack([j.offset for j in self.joints])

    @cached_property
    def channel_starts(self) -> tuple[int, ...]:
        """First motion column of each joint, length ``J``."""
        out, k = [], 0
        for j in self.joints:
            out.append(k)
            k += len(j.channels)
        return tuple(out)

    @property
    def duration(self) -> float:
        """``(F - 1) * frame_time`` in seconds (0 for fewer than two frames)."""
        return max(self.n_frames - 1, 0) * self.frame_time

    def index(self, name: str) -> int:
        """Index of the joint called ``name``; ``KeyError`` if absent."""
        for i, j in enumerate(self.joints):
            if j.name == name:
                return i
        raise KeyError(f"no joint named {name!r}; joints: {self.names}")

    def channel(self, joint: str | int, channel: str) -> Array:
        """Values of one channel over all frames, shape ``(F,)`` (read-only view)."""
        ji = self.index(joint) if isinstance(joint, str) else int(joint)
        j = self.joints[ji]
        if channel not in j.channels:
            raise KeyError(f"joint {j.name!r} has no channel {channel!r}; it has {j.channels}")
        return self.motion[:, self.channel_starts[ji] + j.channels.index(channel)]

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, BVH):
            return NotImplemented
        return (
            self.joints == other.joints
            and self.frame_time == other.frame_time
            and self.position_mode == other.position_mode
            and self.motion.shape == other.motion.shape
            and np.array_equal(self.motion, other.motion)
        )

    __hash__ = None  # type: ignore[assignment]

    # -- derived values ----------------------------------------------------
    def scaled(self, factor: float) -> "BVH":
        """A copy with offsets, End Sites and position channels multiplied by ``factor``."""
        factor = float(factor)
        if not np.isfinite(factor) or factor <= 0:
            raise BVHError(f"scale {factor!r}: must be finite and > 0")
        joints = tuple(
            BVHJoint(
                j.name,
                j.parent,
                j.offset * factor,
                j.channels,
                None if j.end_site is None else j.end_site * factor,
            )
            for j in self.joints
        )
        motion = np.array(self.motion)
        cols = [
            s + k
            for s, j in zip(self.channel_starts, self.joints)
            for k, c in enumerate(j.channels)
            if c.endswith("position")
        ]
        motion[:, cols] *= factor
        return BVH(joints, self.frame_time, motion, self.position_mode)

    def local_rotations(self) -> Array:
        """Local joint rotations as unit quaternions ``(F, J, 4)`` (w, x, y, z).

        See :func:`motive.mocap.bvh_fk.local_rotations`.
        """
        from .bvh_fk import local_rotations

        return local_rotations(self)

    def local_positions(self) -> Array:
        """Local joint translations from the parent ``(F, J, 3)``, file length unit.

        See :func:`motive.mocap.bvh_fk.local_positions`.
        """
        from .bvh_fk import local_positions

        return local_positions(self)

    def forward_kinematics(self) -> tuple[Array, Array]:
        """Global orientations ``(F, J, 4)`` and positions ``(F, J, 3)``.

        See :func:`motive.mocap.bvh_fk.forward_kinematics`.
        """
        from .bvh_fk import forward_kinematics

        return forward_kinematics(self)
