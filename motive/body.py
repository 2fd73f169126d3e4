"""Body model: joints, segments, limbs, bodies and poses (Sec. 2.1).

* A :class:`Joint` has one attribute, its orientation, and is named in
  ``snake_case`` with a ``left_``/``right_`` prefix where sided.
* A :class:`Segment` ``(heavy, light, length)`` is a rigid link; it leaves its
  heavy joint along a rest ``direction`` (body frame, unit), which the
  reference fixes to ``+y`` and motive lets be any direction (a shoulder sits
  beside the neck, an arm hangs along ``-y``).
* A :class:`Limb` is a chain of segments; its heavy-to-light order is derived
  from the segments and checked against the well-formedness rules of
  Sec. 2.1.3.
* A :class:`Body` is a tree of limbs joined at shared joints, with one base
  (root) joint. Every joint's orientation is the identity at rest.
* A :class:`Pose` maps joint names to *local* orientations (relative to the
  parent joint, the ``q_i`` of Eq. 2.5); joints it does not name are at rest.

Lengths are metres.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from functools import cached_property
from typing import Iterable, Iterator, Mapping, Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import rotation as R
from ._text import brief, plural

__all__ = [
    "BodyError",
    "Joint",
    "Segment",
    "Limb",
    "Body",
    "Pose",
    "default_body",
    "mirror_name",
    "JointLimits",
    "default_limits",
    "DEFAULT_LIMITS_SOURCE",
    "ANATOMICAL_AXES",
    "MAX_LENGTH",
]

Array = NDArray[np.float64]

#: Largest length or coordinate a body may have, metres (a thousand kilometres):
#: larger ones are mistakes, and near 1e308 positions overflow to infinity.
MAX_LENGTH = 1e6

_NAME = re.compile(r"^[A-Za-z_][A-Za-z0-9_.:\- ]*\Z")


class BodyError(ValueError):
    """A body, limb, segment or pose breaks a rule; the message names the joint and the rule."""


def _check_name(name: object) -> str:
    if isinstance(name, Joint):
        return name.name
    if not isinstance(name, str) or not name.strip() or not _NAME.match(name):
        raise BodyError(f"joint name {brief(name)}: must be a name of letters, digits, _, ., :, - and spaces, starting with a letter or _")
    return name


def mirror_name(name: str) -> str:
    """Swap a ``left_``/``right_`` prefix; other names are returned unchanged."""
    if name.startswith("left_"):
        return "right_" + name[5:]
    if name.startswith("right_"):
        return "left_" + name[6:]
    return name


@dataclass(frozen=True)
class Joint:
    """A joint, known by its name. Its orientation lives in a :class:`Pose`."""

    name: str

    def __post_init__(self) -> None:
        _check_name(self.name)

    def __str__(self) -> str:
        return self.name


@dataclass(frozen=True)
class Segment:
    """A rigid segment from ``heavy`` to ``light`` (Definition 2.2).

    Parameters
    ----------
    heavy, light : str or Joint
        Joint names; the heavy joint rotates the segment.
    length : float
        Metres, ``>= 0`` (0 for coincident joints, as captured skeletons have).
    direction : (3,) array-like
        Rest direction in the body frame (normalised here). Default ``+y``,
        the reference's convention.
    """

    heavy: str
    light: str
    length: float
    direction: tuple[float, float, float] = (0.0, 1.0, 0.0)

    def __post_init__(self) -> None:
        heavy = _check_name(self.heavy)
        light = _check_name(self.light)
        object.__setattr__(self, "heavy", heavy)
        object.__setattr__(self, "light", light)
        if heavy == light:
            raise BodyError(f"segment {heavy}->{light}: a joint cannot be used twice in one segment")
        try:
            length = float(self.length)
        except (TypeError, ValueError, OverflowError):
            raise BodyError(f"segment {heavy}->{light}: length must be a number of metres, got {self.length!r}"[:200]) from None
        if not np.isfinite(length) or length < 0 or length > MAX_LENGTH:
            raise BodyError(f"segment {heavy}->{light}: length must be finite, >= 0 and at most {MAX_LENGTH:g} m, got {self.length!r}")
        object.__setattr__(self, "length", length)
        d = np.asarray(self.direction, dtype=np.float64)
        if d.shape != (3,) or not np.all(np.isfinite(d)) or np.linalg.norm(d) < 1e-12:
            raise BodyError(f"segment {heavy}->{light}: direction must be a finite non-zero 3-vector, got {self.direction!r}")
        d = d / np.linalg.norm(d)
        object.__setattr__(self, "direction", tuple(float(x) for x in d))

    @property
    def offset(self) -> Array:
        """Rest vector from heavy to light joint, metres, shape ``(3,)``."""
        return self.length * np.asarray(self.direction)

    @classmethod
    def between(cls, heavy: str, light: str, offset: ArrayLike) -> "Segment":
        """Segment whose rest vector is ``offset`` (metres, body frame)."""
        try:
            v = np.asarray(offset, dtype=np.float64)
        except (TypeError, ValueError, OverflowError):
            raise BodyError(f"segment {heavy}->{light}: offset must be 3 numbers (metres), got {offset!r}"[:200]) from None
        if v.shape != (3,) or not np.all(np.isfinite(v)) or float(np.max(np.abs(v))) > MAX_LENGTH:
            raise BodyError(f"segment {heavy}->{light}: offset must be 3 finite numbers of at most {MAX_LENGTH:g} m, got {offset!r}"[:200])
        n = float(np.linalg.norm(v))
        return cls(heavy, light, n, tuple(v / n) if n > 0 else (0.0, 1.0, 0.0))


@dataclass(frozen=True)
class Limb:
    """A chain of segments (Definition 2.3), well formed per Sec. 2.1.3.

    The segments may be given in any order; :attr:`joints` derives the order
    from heaviest to lightest. Rules checked (each violation names the joint):
    a) every inner joint is used in exactly two segments, b) no segment uses a
    joint twice, c) an inner joint is heavy in one segment and light in the
    other; the root is only heavy (once) and the tip only light (once).
    """

    segments: tuple[Segment, ...]
    name: str = ""

    def __post_init__(self) -> None:
        segs = tuple(self.segments)
        object.__setattr__(self, "segments", segs)
        if not segs:
            raise BodyError(f"limb {self.name!r}: needs at least one segment")
        heavy_in: dict[str, list[Segment]] = {}
        light_in: dict[str, list[Segment]] = {}
        for s in segs:
            if not isinstance(s, Segment):
                raise BodyError(f"limb {self.name!r}: expected Segment, got {s!r}")
            heavy_in.setdefault(s.heavy, []).append(s)
            light_in.setdefault(s.light, []).append(s)
        label = f"limb {self.name!r}" if self.name else "limb"
        for j, ss in heavy_in.items():
            if len(ss) > 1:
                raise BodyError(f"{label}: joint {j!r} is heavy in {len(ss)} segments (rule c: heavy in one, light in the other)")
        for j, ss in light_in.items():
            if len(ss) > 1:
                raise BodyError(f"{label}: joint {j!r} is light in {len(ss)} segments (rule c: heavy in one, light in the other)")
        roots = [j for j in heavy_in if j not in light_in]
        if len(roots) != 1:
            raise BodyError(
                f"{label}: a chain has exactly one heaviest joint, found {len(roots)} ({', '.join(sorted(roots)) or 'a cycle'})"
            )
        order = [roots[0]]
        while order[-1] in heavy_in:
            nxt = heavy_in[order[-1]][0].light
            if nxt in order:
                raise BodyError(f"{label}: joint {nxt!r} closes a cycle")
            order.append(nxt)
        if len(order) != len(segs) + 1:
            missing = sorted(set(heavy_in) | set(light_in) - set(order))
            raise BodyError(f"{label}: segments do not form one chain; joints {missing} are not connected to {roots[0]!r}")
        object.__setattr__(self, "_order", tuple(order))

    @property
    def joints(self) -> tuple[str, ...]:
        """Joint names from heaviest (root) to lightest (tip)."""
        return self._order  # type: ignore[attr-defined]

    @property
    def root(self) -> str:
        return self.joints[0]

    @property
    def tip(self) -> str:
        return self.joints[-1]

    @classmethod
    def chain(cls, joints: Sequence[str], offsets: Sequence[ArrayLike], name: str = "") -> "Limb":
        """Limb from joint names heaviest first and the rest offsets between them."""
        if len(offsets) != len(joints) - 1:
            raise BodyError(f"limb {name!r}: {len(joints)} joints need {len(joints) - 1} offsets, got {len(offsets)}")
        return cls(tuple(Segment.between(a, b, o) for a, b, o in zip(joints[:-1], joints[1:], offsets)), name)


class Body:
    """A tree of limbs with one base joint.

    Parameters
    ----------
    limbs : sequence of Limb
        Chains joined at shared joints: each limb's root is the body's base or
        a joint of another limb.
    root_position : (3,) array-like
        Position of the base joint at rest, metres (body frame).
    name : str
        A label.

    Attributes
    ----------
    joints : tuple of str
        All joint names in topological order (every parent before its children).
    parents : ndarray of int, shape ``(J,)``
        Index of each joint's parent, ``-1`` for the base.
    offsets : ndarray, shape ``(J, 3)``
        Rest vector from the parent joint, metres (zero for the base).
    """

    def __init__(
        self,
        limbs: Sequence[Limb],
        root_position: ArrayLike = (0.0, 0.0, 0.0),
        name: str = "body",
        limits: Mapping[str, "JointLimits"] | None = None,
    ):
        limbs = tuple(limbs)
        if not limbs:
            raise BodyError(f"body {name!r}: needs at least one limb")
        parent: dict[str, str] = {}
        offset: dict[str, Array] = {}
        children: dict[str, list[str]] = {}
        seen_heavy: set[str] = set()
        for limb in limbs:
            if not isinstance(limb, Limb):
                raise BodyError(f"body {name!r}: expected Limb, got {limb!r}")
            for s in limb.segments:
                if s.light in parent:
                    raise BodyError(
                        f"body {name!r}: joint {s.light!r} is light in two segments ({parent[s.light]}->{s.light} and {s.heavy}->{s.light}); a joint has one heavier neighbour"
                    )
                parent[s.light] = s.heavy
                offset[s.light] = s.offset
                children.setdefault(s.heavy, []).append(s.light)
                seen_heavy.add(s.heavy)
        roots = sorted(j for j in seen_heavy if j not in parent)
        if len(roots) != 1:
            raise BodyError(
                f"body {name!r}: limbs must join into one tree with one base joint, found bases {roots or 'none (a cycle)'}"
            )
        order: list[str] = []
        stack = [roots[0]]
        while stack:
            j = stack.pop()
            order.append(j)
            stack.extend(reversed(children.get(j, [])))
        if len(order) != len(parent) + 1:
            lost = sorted(set(parent) - set(order))
            raise BodyError(f"body {name!r}: joints {lost} form a cycle not attached to {roots[0]!r}")
        index = {j: i for i, j in enumerate(order)}
        self._limbs = limbs
        self._joints = tuple(order)
        self._index = index
        par = np.array([-1] + [index[parent[j]] for j in order[1:]], dtype=np.int64)
        off = np.zeros((len(order), 3))
        for j in order[1:]:
            off[index[j]] = offset[j]
        par.setflags(write=False)
        off.setflags(write=False)
        self._parents = par
        self._offsets = off
        try:
            rp = np.array(root_position, dtype=np.float64)
        except (TypeError, ValueError, OverflowError):
            rp = np.full(1, np.nan)
        if rp.shape != (3,) or not np.all(np.isfinite(rp)) or float(np.max(np.abs(rp))) > MAX_LENGTH:
            raise BodyError(f"body {name!r}: root_position must be 3 finite numbers of at most {MAX_LENGTH:g} m, got {root_position!r}"[:240])
        rp.setflags(write=False)
        self._root_position = rp
        self.name = name
        lims = dict(limits or {})
        unknown = sorted(j for j in lims if j not in index)
        if unknown:
            raise BodyError(f"body {name!r}: limits for {plural('joint', len(unknown))} {unknown} it does not have")
        for j, l in lims.items():
            if not isinstance(l, JointLimits):
                raise BodyError(f"body {name!r}: limits of {j!r} must be JointLimits, got {l!r}")
        self._limits = lims

    # -- construction helpers -------------------------------------------------
    @classmethod
    def from_parents(
        cls,
        joints: Sequence[str],
        parents: Sequence[int],
        offsets: ArrayLike,
        root_position: ArrayLike = (0.0, 0.0, 0.0),
        name: str = "body",
    ) -> "Body":
        """Body from parallel arrays (joint names, parent indices, rest offsets).

        ``parents[i]`` is the index of joint ``i``'s parent or ``-1`` for the base;
        ``offsets`` is ``(J, 3)`` metres. The tree is split into limbs (chains)
        automatically.
        """
        joints = [str(j) for j in joints]
        offs = np.asarray(offsets, dtype=np.float64)
        if offs.shape != (len(joints), 3):
            raise BodyError(f"body {name!r}: offsets must have shape ({len(joints)}, 3), got {offs.shape}")
        if len(parents) != len(joints):
            raise BodyError(f"body {name!r}: {len(joints)} joints but {len(parents)} parents")
        kids: dict[int, list[int]] = {}
        for i, p in enumerate(parents):
            if p >= 0:
                if p >= len(joints):
                    raise BodyError(f"body {name!r}: joint {joints[i]!r} has parent index {p} out of range")
                kids.setdefault(int(p), []).append(i)
        limbs: list[Limb] = []
        roots = [i for i, p in enumerate(parents) if p < 0]
        if len(roots) != 1:
            raise BodyError(f"body {name!r}: needs exactly one base joint (parent -1), found {len(roots)}")
        if not kids:
            raise BodyError(f"body {name!r}: needs at least one segment")
        # start a new chain at the root and at every branch
        starts = [roots[0]]
        done: set[int] = set()
        while starts:
            s = starts.pop()
            for first in kids.get(s, []):
                chain = [s, first]
                while len(kids.get(chain[-1], [])) == 1:
                    chain.append(kids[chain[-1]][0])
                segs = tuple(Segment.between(joints[a], joints[b], offs[b]) for a, b in zip(chain[:-1], chain[1:]))
                limbs.append(Limb(segs, name=f"{joints[s]}->{joints[chain[-1]]}"))
                if chain[-1] in done:
                    raise BodyError(f"body {name!r}: joint {joints[chain[-1]]!r} is reached twice")
                done.add(chain[-1])
                if len(kids.get(chain[-1], [])) > 1:
                    starts.append(chain[-1])
        return cls(limbs, root_position=root_position, name=name)

    # -- queries --------------------------------------------------------------
    @property
    def limbs(self) -> tuple[Limb, ...]:
        return self._limbs

    @property
    def joints(self) -> tuple[str, ...]:
        return self._joints

    @property
    def parents(self) -> NDArray[np.int64]:
        return self._parents

    @property
    def offsets(self) -> Array:
        return self._offsets

    @property
    def root(self) -> str:
        return self._joints[0]

    @property
    def root_position(self) -> Array:
        return self._root_position

    @property
    def limits(self) -> dict[str, "JointLimits"]:
        """Anatomical ranges of motion by joint (empty: unconstrained); see :mod:`motive.limits`."""
        return dict(self._limits)

    def with_limits(self, limits: Mapping[str, "JointLimits"] | None, name: str | None = None) -> "Body":
        """The same body with other ranges of motion (``None``: none)."""
        return Body(self._limbs, self._root_position, name or self.name, limits)

    def __len__(self) -> int:
        return len(self._joints)

    def __contains__(self, name: object) -> bool:
        return name in self._index

    def index(self, name: str) -> int:
        """Index of a joint; ``KeyError`` naming the body's joints if unknown."""
        try:
            return self._index[name]
        except KeyError:
            raise KeyError(f"body {self.name!r} has no joint {name!r}; its joints are {', '.join(self._joints)}") from None

    def parent(self, name: str) -> str | None:
        p = int(self._parents[self.index(name)])
        return None if p < 0 else self._joints[p]

    def children(self, name: str) -> tuple[str, ...]:
        i = self.index(name)
        return tuple(self._joints[k] for k in np.nonzero(self._parents == i)[0])

    def chain_to(self, name: str) -> tuple[str, ...]:
        """Joints from the base down to ``name``, heaviest first."""
        out = [name]
        while (p := self.parent(out[-1])) is not None:
            out.append(p)
        return tuple(reversed(out))

    def segments(self) -> Iterator[Segment]:
        for limb in self._limbs:
            yield from limb.segments

    @cached_property
    def rest_positions(self) -> Array:
        """Joint positions at rest, ``(J, 3)`` metres."""
        pos = np.zeros((len(self), 3))
        pos[0] = self._root_position
        for i in range(1, len(self)):
            pos[i] = pos[self._parents[i]] + self._offsets[i]
        return pos

    @cached_property
    def height(self) -> float:
        """Vertical extent at rest, metres (a size to normalise distances by)."""
        y = self.rest_positions[:, 1]
        return float(y.max() - y.min()) or 1.0

    def scaled(self, factor: float, name: str | None = None) -> "Body":
        """The same body with every length (and the base position) times ``factor``."""
        if not np.isfinite(factor) or factor <= 0:
            raise BodyError(f"scale factor must be > 0, got {factor!r}")
        limbs = [Limb(tuple(Segment(s.heavy, s.light, s.length * factor, s.direction) for s in l.segments), l.name) for l in self._limbs]
        return Body(limbs, self._root_position * factor, name or f"{self.name}*{factor:g}", self._limits)

    def check_joints(self, names: Iterable[str], what: str = "movement") -> None:
        """Raise :class:`BodyError` naming every joint in ``names`` the body lacks."""
        missing = [n for n in names if n not in self._index]
        if missing:
            raise BodyError(
                f"{what} uses {plural('joint', len(missing))} {', '.join(repr(m) for m in missing)} that body {self.name!r} lacks; "
                f"its joints are {', '.join(self._joints)}"
            )

    def to_dict(self) -> dict:
        """Plain data: limbs of segments (heavy, light, length, direction), the base position, limits (degrees)."""
        return {
            "limits": {j: l.to_dict() for j, l in self._limits.items()},
            "name": self.name,
            "root_position": [float(x) for x in self._root_position],
            "limbs": [
                {
                    "name": l.name,
                    "segments": [
                        {"heavy": s.heavy, "light": s.light, "length": s.length, "direction": list(s.direction)}
                        for s in l.segments
                    ],
                }
                for l in self._limbs
            ],
        }

    @classmethod
    def from_dict(cls, data: Mapping) -> "Body":
        limbs = [
            Limb(
                tuple(Segment(s["heavy"], s["light"], s["length"], tuple(s.get("direction", (0.0, 1.0, 0.0)))) for s in l["segments"]),
                l.get("name", ""),
            )
            for l in data["limbs"]
        ]
        limits = {j: JointLimits.from_dict(l) for j, l in (data.get("limits") or {}).items()}
        return cls(limbs, data.get("root_position", (0.0, 0.0, 0.0)), data.get("name", "body"), limits)

    def __eq__(self, other: object) -> bool:
        return (
            isinstance(other, Body)
            and self._joints == other._joints
            and np.array_equal(self._parents, other._parents)
            and np.allclose(self._offsets, other._offsets, atol=1e-12)
            and np.allclose(self._root_position, other._root_position, atol=1e-12)
            and self._limits == other._limits
        )

    def __hash__(self) -> int:
        return hash((self._joints, tuple(np.round(self._offsets, 9).ravel())))

    def __repr__(self) -> str:
        return f"Body({self.name!r}, {len(self)} joints, height {self.height:.2f} m)"


# ---------------------------------------------------------------------------
# Ranges of motion (checked by motive.limits)

ANATOMICAL_AXES = ("flexion", "abduction", "rotation")


@dataclass(frozen=True)
class JointLimits:
    """Range of motion of one joint, radians, as ``(lowest, highest)`` per anatomical axis.

    ``flexion=(-extension, flexion)``, ``abduction=(-adduction, abduction)``,
    ``rotation=(-external, internal)``; ``None`` leaves an axis unlimited
    (for ``flexion`` and ``abduction``: elevation up to 180 degrees in those
    directions). ``backward=True`` names a joint whose flexion bends the
    segment backwards (the knee): its ``flexion`` range then reads backwards.
    """

    flexion: tuple[float, float] | None = None
    abduction: tuple[float, float] | None = None
    rotation: tuple[float, float] | None = None
    backward: bool = False

    def __post_init__(self) -> None:
        for k in ANATOMICAL_AXES:
            v = getattr(self, k)
            if v is None:
                continue
            lo, hi = (float(x) for x in v)
            if not (math.isfinite(lo) and math.isfinite(hi)) or lo > hi:
                raise ValueError(f"joint limits: {k} range must be finite with low <= high, got {v!r}")
            if k != "rotation" and (lo > 0 or hi < 0 or hi > math.pi or lo < -math.pi):
                raise ValueError(f"joint limits: {k} range must contain 0 and lie within +-180 degrees, got {v!r}")
            object.__setattr__(self, k, (lo, hi))

    @classmethod
    def degrees(cls, backward: bool = False, **ranges: tuple[float, float] | None) -> "JointLimits":
        """Limits from degree ranges: ``JointLimits.degrees(flexion=(-60, 180))``."""
        return cls(**{k: None if v is None else (math.radians(v[0]), math.radians(v[1])) for k, v in ranges.items()}, backward=backward)

    def reach(self, plane: Array) -> Array:
        """Largest elevation (radians) allowed in each plane of elevation ``phi`` (radians)."""
        full = math.pi
        flex = self.flexion or (-full, full)
        abd = self.abduction or (-full, full)
        forward, backward = (flex[1], -flex[0]) if not self.backward else (-flex[0], flex[1])
        # the forward sector up to 60 degrees across the midline reaches as far
        # as flexion does (an arm raised forward and across still goes
        # overhead); adduction proper (through the trunk's plane) is short
        knots = np.radians([-180.0, -90.0, -60.0, 0.0, 90.0, 180.0])
        values = [backward, -abd[0], forward, forward, abd[1], backward]
        return np.interp(np.asarray(plane), knots, values)

    def to_dict(self) -> dict:
        """Degrees, for the text format."""
        # 12 significant digits: degrees written by hand come back exactly
        out: dict = {k: [float(f"{math.degrees(v[0]):.12g}"), float(f"{math.degrees(v[1]):.12g}")]
                     for k in ANATOMICAL_AXES if (v := getattr(self, k)) is not None}
        if self.backward:
            out["backward"] = True
        return out

    @classmethod
    def from_dict(cls, data: Mapping) -> "JointLimits":
        unknown = set(data) - set(ANATOMICAL_AXES) - {"backward"}
        if unknown:
            raise ValueError(f"joint limits: unknown axis {sorted(unknown)}; expected {', '.join(ANATOMICAL_AXES)}")
        return cls.degrees(bool(data.get("backward", False)), **{k: tuple(v) for k, v in data.items() if k != "backward"})


DEFAULT_LIMITS_SOURCE = (
    "American Academy of Orthopaedic Surgeons, Joint Motion: Method of Measuring and Recording (1965), "
    "average adult active ranges as tabulated in Norkin & White, Measurement of Joint Motion, 5th ed. (2016); "
    "shoulder internal rotation with the arm at the side from Kapandji, The Physiology of the Joints, vol. 1 (2007)"
)


def default_limits() -> dict[str, JointLimits]:
    """Typical adult active ranges of motion (degrees in the comments), from :data:`DEFAULT_LIMITS_SOURCE`.

    shoulder: flexion 180, extension 60, abduction 180, adduction 45
    (across the body), external rotation 90, internal rotation 95 (the AAOS
    table lists 70, measured with the arm abducted; with the arm at the side,
    hand across the trunk, Kapandji gives 95);
    elbow: flexion 150, hyperextension 10; wrist:
    flexion 80, extension 70, radial/ulnar deviation 20/30; hip: flexion 120,
    extension 30, abduction 45, adduction 30, internal/external rotation 45;
    knee: flexion 135 (backwards), no hyperextension; neck: flexion 45,
    extension 45, lateral 45, rotation 80. Hinge joints (elbow, knee) carry
    no sideways limit: their range is given in their plane of flexion.
    """
    out: dict[str, JointLimits] = {}
    for side in ("right", "left"):
        out[f"{side}_shoulder"] = JointLimits.degrees(flexion=(-60, 180), abduction=(-45, 180), rotation=(-90, 95))
        out[f"{side}_elbow"] = JointLimits.degrees(flexion=(-10, 150))
        out[f"{side}_wrist"] = JointLimits.degrees(flexion=(-70, 80), abduction=(-20, 30))
        out[f"{side}_hip"] = JointLimits.degrees(flexion=(-30, 120), abduction=(-30, 45), rotation=(-45, 45))
        out[f"{side}_knee"] = JointLimits.degrees(flexion=(0, 135), backward=True)
    out["neck"] = JointLimits.degrees(flexion=(-45, 45), abduction=(-45, 45), rotation=(-80, 80))
    return out


# ---------------------------------------------------------------------------
# Poses


def _orientation_value(name: str, value: object) -> tuple[float, float, float, float]:
    """A local orientation from a quaternion or an ``(angle, axis)`` pair."""
    if isinstance(value, tuple) and len(value) == 2 and np.ndim(value[1]) == 1:
        q = R.quat(float(value[0]), value[1])  # type: ignore[arg-type]
    else:
        q = np.asarray(value, dtype=np.float64)
    q = R.check_quaternion(q, name=f"pose: joint {name!r}")
    return tuple(float(x) for x in q)  # type: ignore[return-value]


@dataclass(frozen=True)
class Pose:
    """Local joint orientations (relative to the parent, the ``q_i`` of Eq. 2.5).

    Parameters
    ----------
    orientations : mapping of joint name to quaternion ``(4,)`` or ``(angle, axis)``
        Joints not named are at rest (identity).
    name : str
        A label (the library's pose name).

    The empty pose is the rest pose. Values are stored as tuples, so poses
    compare equal and hash.
    """

    orientations: Mapping[str, tuple[float, float, float, float]] = field(default_factory=dict)
    name: str = ""

    def __post_init__(self) -> None:
        items = tuple(sorted((_check_name(k), _orientation_value(k, v)) for k, v in dict(self.orientations).items()))
        object.__setattr__(self, "orientations", _FrozenMap(items))

    @classmethod
    def rest(cls) -> "Pose":
        return cls({}, "rest")

    def __getitem__(self, joint: str) -> Array:
        return np.asarray(self.orientations.get(joint, (1.0, 0.0, 0.0, 0.0)))

    def local_array(self, body: Body) -> Array:
        """Local orientations as ``(J, 4)`` in ``body.joints`` order."""
        body.check_joints(self.orientations.keys(), what=f"pose {self.name!r}" if self.name else "pose")
        out = R.identity((len(body),))
        for j, q in self.orientations.items():
            out[body.index(j)] = q
        return out

    def with_joint(self, joint: str, q: object) -> "Pose":
        d = dict(self.orientations)
        d[joint] = q  # type: ignore[assignment]
        return Pose(d, self.name)

    def mirrored(self) -> "Pose":
        """Left and right swapped, rotations reflected through the sagittal plane."""
        out = {}
        for j, q in self.orientations.items():
            w, x, y, z = q
            out[mirror_name(j)] = (w, x, -y, -z)
        return Pose(out, self.name)

    def to_dict(self) -> dict:
        return {"name": self.name, "orientations": {k: list(v) for k, v in self.orientations.items()}}

    @classmethod
    def from_dict(cls, data: Mapping) -> "Pose":
        return cls({k: tuple(v) for k, v in data.get("orientations", {}).items()}, data.get("name", ""))


class _FrozenMap(Mapping):
    """An immutable, hashable mapping (used inside frozen values)."""

    __slots__ = ("_items", "_d")

    def __init__(self, items: Iterable[tuple]):
        self._items = tuple(items)
        self._d = dict(self._items)

    def __getitem__(self, k):
        return self._d[k]

    def __iter__(self):
        return iter(self._d)

    def __len__(self) -> int:
        return len(self._d)

    def __hash__(self) -> int:
        return hash(self._items)

    def __eq__(self, other: object) -> bool:
        if isinstance(other, _FrozenMap):
            return self._items == other._items
        return isinstance(other, Mapping) and dict(self._d) == dict(other)

    def __repr__(self) -> str:
        return repr(self._d)


# ---------------------------------------------------------------------------
# The default humanoid

# Rest offsets (metres), +y up, +x the body's left, +z ahead. About 1.75 m
# tall: hip centre at 0.98 m, neck at 1.50 m, top of the head at 1.75 m,
# wrists near 0.90 m, soles at 0 m.
_DEFAULT_CHAINS: list[tuple[str, list[str], list[tuple[float, float, float]]]] = [
    ("torso", ["hip", "spine", "neck"], [(0, 0.24, 0), (0, 0.28, 0)]),
    ("head", ["neck", "head"], [(0, 0.25, 0)]),
    ("right_arm", ["neck", "right_shoulder", "right_elbow", "right_wrist", "right_hand"],
     [(-0.18, -0.03, 0), (0, -0.30, 0), (0, -0.26, 0), (0, -0.08, 0)]),
    ("left_arm", ["neck", "left_shoulder", "left_elbow", "left_wrist", "left_hand"],
     [(0.18, -0.03, 0), (0, -0.30, 0), (0, -0.26, 0), (0, -0.08, 0)]),
    ("right_leg", ["hip", "right_hip", "right_knee", "right_ankle", "right_toe"],
     [(-0.09, -0.06, 0), (0, -0.44, 0), (0, -0.41, 0), (0, -0.07, 0.13)]),
    ("left_leg", ["hip", "left_hip", "left_knee", "left_ankle", "left_toe"],
     [(0.09, -0.06, 0), (0, -0.44, 0), (0, -0.41, 0), (0, -0.07, 0.13)]),
]


def default_body() -> Body:
    """An adult humanoid about 1.75 m tall standing at the origin facing ``+z``.

    Joints: ``hip`` (base), ``spine``, ``neck``, ``head`` (top of the head),
    ``{right,left}_{shoulder,elbow,wrist,hand}`` (``hand`` is the fingertip end)
    and ``{right,left}_{hip,knee,ankle,toe}``. At rest every orientation is the
    identity and the arms hang along ``-y``. It carries typical adult ranges
    of motion (:func:`default_limits`), which :mod:`motive.limits` checks on
    request; sampling never clamps.
    """
    return _DEFAULT


_DEFAULT = Body([Limb.chain(j, o, name) for name, j, o in _DEFAULT_CHAINS], root_position=(0.0, 0.98, 0.0), name="default",
                limits=default_limits())
