"""The body on screen: meshes for any :class:`~motive.body.Body`, posed by a trajectory.

A body is drawn as

* a tube (cylinder) along every segment of non-zero length,
* a sphere at every joint (joints that coincide with their parent at rest,
  as captured skeletons have, get none),
* a head sphere with a small nose that shows which way the body faces,
* a tiled floor under the feet, optional text labels, and captions that
  show only while their time span lasts (``render --spans``).

Colours separate the sides: the body's **left** (``left_*`` joints, or
``+x`` when names say nothing) is blue, its **right** red, the middle grey.

All of a body's parts are one triangle mesh. Every vertex belongs to one
joint (a segment's tube to its heavy joint, whose orientation turns it, Eq.
2.4) and is stored relative to that joint's rest position, so a pose is one
vectorised expression::

    vertices = R[owner] @ rest_local + positions[owner] + offset

with ``R`` the joints' body-frame rotation matrices. No Python loop runs per
vertex or per joint when a frame changes.

The geometry is built with numpy; open3d is touched only by
:meth:`BodyMesh.to_open3d`, :func:`floor_geometry` and :func:`label_geometry`.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from typing import Any, Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..body import Body
from ..rotation import as_matrix
from ._o3d import open3d
from .camera import DEFAULT_DIRECTION

__all__ = [
    "LEFT",
    "RIGHT",
    "MIDDLE",
    "Clip",
    "BodyMesh",
    "Scene",
    "side_of",
    "joint_sides",
    "floor_geometry",
    "label_geometry",
    "LABEL_COLOUR",
    "CAPTION_COLOUR",
    "caption_at",
    "caption_texts",
    "held_peak",
    "wrap_name",
]

Array = NDArray[np.float64]

LEFT = np.array([0.22, 0.42, 0.88])
RIGHT = np.array([0.88, 0.24, 0.20])
MIDDLE = np.array([0.78, 0.76, 0.72])
HEAD = np.array([0.93, 0.80, 0.66])
NOSE = np.array([0.55, 0.35, 0.25])
FLOOR = (np.array([0.62, 0.63, 0.66]), np.array([0.72, 0.73, 0.76]))


# ---------------------------------------------------------------------------
# Trajectories as clips


@dataclass(frozen=True, eq=False)
class Clip:
    """Joint poses over time for one body, queried at any time.

    Parameters
    ----------
    body : Body
    times : array, shape ``(T,)``
        Seconds, increasing.
    orientations : array, shape ``(T, J, 4)``
        Body-frame joint orientations, scalar first.
    positions : array, shape ``(T, J, 3)``
        Joint positions, metres.
    name : str
        A label.

    :meth:`at` interpolates between samples (positions linearly,
    orientations by normalised linear blend on the short hemisphere) and holds
    the first/last pose outside ``[times[0], times[-1]]``.
    """

    body: Body
    times: Array
    orientations: Array
    positions: Array
    name: str = ""

    def __post_init__(self) -> None:
        t = np.asarray(self.times, dtype=np.float64).ravel()
        o = np.asarray(self.orientations, dtype=np.float64)
        p = np.asarray(self.positions, dtype=np.float64)
        J = len(self.body)
        if t.size == 0:
            raise ValueError("clip: needs at least one sample")
        if o.shape != (t.size, J, 4) or p.shape != (t.size, J, 3):
            raise ValueError(
                f"clip: expected orientations ({t.size}, {J}, 4) and positions ({t.size}, {J}, 3), got {o.shape} and {p.shape}"
            )
        if np.any(np.diff(t) < 0):
            raise ValueError("clip: times must be increasing")
        object.__setattr__(self, "times", t)
        object.__setattr__(self, "orientations", o)
        object.__setattr__(self, "positions", p)

    @classmethod
    def from_trajectory(cls, trajectory: Any, name: str | None = None) -> "Clip":
        """A clip of a :class:`~motive.kinematics.Trajectory` (or anything with
        ``body``, ``times``, ``orientations`` and ``positions``)."""
        if isinstance(trajectory, Clip):
            return trajectory
        if name is None:
            mv = getattr(trajectory, "movement", None)
            name = getattr(mv, "name", "") or ""
        return cls(trajectory.body, trajectory.times, trajectory.orientations, trajectory.positions, name)

    @property
    def start(self) -> float:
        return float(self.times[0])

    @property
    def end(self) -> float:
        return float(self.times[-1])

    @property
    def duration(self) -> float:
        return self.end - self.start

    def most_moved_time(self) -> float:
        """The moment of most movement, seconds: the time a still of a capture shows by default.

        Each sample's pose is measured against the clip's first and its last
        pose: the sum over joints of how far each joint is from where it was
        (``(T, J)`` distances in body heights, so bodies of any size compare),
        after taking away where the root is and which way it faces (a walk
        or a turn is not a gesture, and the camera follows the body anyway).
        The score of a sample is the smaller of its two sums, and the time of
        the highest wins (:func:`held_peak`: the middle of the first stretch
        within 2% of it, when the pose is held).

        Why both ends, and not the median pose: a capture usually starts
        and ends at rest (or in a calibration T-pose), the poses a still
        should not show, while a gesture held for most of the clip would
        make the median the gesture itself, and the still the rest pose.
        """
        if self.times.size < 2:
            return self.start
        rel = self.positions - self.positions[:, :1]  # (T, J, 3): the root's travel taken away
        root = as_matrix(self.orientations[:, 0])  # (T, 3, 3): and its turning
        rel = np.einsum("tji,tkj->tki", root, rel)  # root.T @ rel, each sample in its root's frame
        h = max(self.body.height, 1e-9)
        from_first = np.linalg.norm(rel - rel[:1], axis=-1).sum(axis=1) / h  # (T,)
        from_last = np.linalg.norm(rel - rel[-1:], axis=-1).sum(axis=1) / h
        return held_peak(np.minimum(from_first, from_last), self.times)

    def at(self, t: float) -> tuple[Array, Array]:
        """Orientations ``(J, 4)`` and positions ``(J, 3)`` at time ``t`` seconds."""
        times = self.times
        if t <= times[0] or times.size == 1:
            return self.orientations[0], self.positions[0]
        if t >= times[-1]:
            return self.orientations[-1], self.positions[-1]
        k = int(np.searchsorted(times, t, side="right")) - 1
        dt = times[k + 1] - times[k]
        u = 0.0 if dt <= 0 else (t - times[k]) / dt
        if u <= 1e-12:
            return self.orientations[k], self.positions[k]
        q0, q1 = self.orientations[k], self.orientations[k + 1]
        sign = np.where(np.sum(q0 * q1, axis=-1, keepdims=True) < 0, -1.0, 1.0)
        q = (1 - u) * q0 + u * sign * q1
        q /= np.linalg.norm(q, axis=-1, keepdims=True)
        p = (1 - u) * self.positions[k] + u * self.positions[k + 1]
        return q, p


def held_peak(score: ArrayLike, times: ArrayLike, tolerance: float = 0.02) -> float:
    """The time of the highest ``score`` ``(T,)`` at ``times`` ``(T,)`` seconds; when it is held, the middle of the hold.

    The hold is the first stretch of samples within ``tolerance`` (a
    fraction) of the highest score, so a pose kept for a while is shown
    half-way through, not at the sample that happens to be a hair higher.
    """
    sc = np.asarray(score, dtype=np.float64)
    t = np.asarray(times, dtype=np.float64)
    sc = np.where(np.isnan(sc), -np.inf, sc)  # a frame without a score is never the peak
    if not np.isfinite(sc).any():
        return float(t[len(t) // 2])
    top = float(sc[np.isfinite(sc)].max())
    near = sc >= top - tolerance * max(top, 1e-9)
    first = int(np.argmax(near))
    last = first + (int(np.argmin(near[first:])) if not near[first:].all() else len(near) - first) - 1
    return float(t[(first + last) // 2])


# ---------------------------------------------------------------------------
# Sides


_NAMESPACE = re.compile(r"^.*[:|]")


def side_of(name: str) -> int:
    """``+1`` for a left joint, ``-1`` for a right one, ``0`` when the name does not say.

    Recognises ``left_*``/``right_*`` (motive), ``LeftArm``/``RightUpLeg``
    (BVH, with or without a ``namespace:``), ``l_*``/``r_*`` and ``LShoulder``.
    """
    n = _NAMESPACE.sub("", name)
    low = n.lower()
    if "left" in low:
        return 1
    if "right" in low:
        return -1
    if re.match(r"^(l[_.\s]|L(?=[A-Z]))", n):
        return 1
    if re.match(r"^(r[_.\s]|R(?=[A-Z]))", n):
        return -1
    return 0


def joint_sides(body: Body) -> NDArray[np.int64]:
    """Side of every joint, ``(J,)``: ``+1`` left, ``-1`` right, ``0`` middle.

    From the names when any joint's name is sided; otherwise from the rest
    position's ``x`` relative to the base (``+x`` is the body's left).
    """
    sides = np.array([side_of(j) for j in body.joints], dtype=np.int64)
    if np.any(sides != 0):
        return sides
    x = body.rest_positions[:, 0] - body.rest_positions[0, 0]
    tol = 0.03 * body.height
    return np.where(x > tol, 1, np.where(x < -tol, -1, 0)).astype(np.int64)


def _side_colour(side: int) -> Array:
    return LEFT if side > 0 else RIGHT if side < 0 else MIDDLE


# ---------------------------------------------------------------------------
# Primitive geometry (numpy)


def _sphere(radius: float, n_lat: int = 10, n_lon: int = 16) -> tuple[Array, Array, NDArray[np.int32]]:
    """UV sphere centred at the origin: vertices, normals ``(V, 3)``, triangles ``(F, 3)``."""
    lat = np.linspace(0.0, np.pi, n_lat + 1)
    lon = np.linspace(0.0, 2 * np.pi, n_lon, endpoint=False)
    la, lo = np.meshgrid(lat[1:-1], lon, indexing="ij")
    ring = np.stack([np.sin(la) * np.cos(lo), np.cos(la), np.sin(la) * np.sin(lo)], -1).reshape(-1, 3)
    normals = np.vstack([[0.0, 1.0, 0.0], ring, [0.0, -1.0, 0.0]])
    tris = []
    top, bottom = 0, len(normals) - 1
    idx = lambda i, j: 1 + i * n_lon + (j % n_lon)  # noqa: E731
    for j in range(n_lon):
        tris.append((top, idx(0, j + 1), idx(0, j)))
        tris.append((bottom, idx(n_lat - 2, j), idx(n_lat - 2, j + 1)))
    for i in range(n_lat - 2):
        for j in range(n_lon):
            a, b, c, d = idx(i, j), idx(i, j + 1), idx(i + 1, j), idx(i + 1, j + 1)
            tris.append((a, b, d))
            tris.append((a, d, c))
    return radius * normals, normals.copy(), np.asarray(tris, dtype=np.int32)


def _tube(start: Array, end: Array, radius: float, n: int = 14) -> tuple[Array, Array, NDArray[np.int32]]:
    """Open cylinder from ``start`` to ``end`` (metres): vertices, normals, triangles."""
    axis = end - start
    length = float(np.linalg.norm(axis))
    a = axis / length
    helper = np.array([1.0, 0.0, 0.0]) if abs(a[0]) < 0.9 else np.array([0.0, 0.0, 1.0])
    u = np.cross(a, helper)
    u /= np.linalg.norm(u)
    w = np.cross(a, u)
    ang = np.linspace(0.0, 2 * np.pi, n, endpoint=False)
    ring = np.cos(ang)[:, None] * u + np.sin(ang)[:, None] * w  # (n, 3), outward normals
    verts = np.vstack([start + radius * ring, end + radius * ring])
    normals = np.vstack([ring, ring])
    tris = []
    for j in range(n):
        k = (j + 1) % n
        tris.append((j, n + j, k))
        tris.append((k, n + j, n + k))
    return verts, normals, np.asarray(tris, dtype=np.int32)[:, ::-1].copy()


def _triangle_normals(verts: Array, tris: NDArray[np.int32]) -> Array:
    """Unit normals ``(F, 3)`` of counter-clockwise triangles."""
    a, b, c = verts[tris[:, 0]], verts[tris[:, 1]], verts[tris[:, 2]]
    n = np.cross(b - a, c - a)
    return n / np.maximum(np.linalg.norm(n, axis=1, keepdims=True), 1e-12)


# ---------------------------------------------------------------------------
# The body mesh


@dataclass
class _Parts:
    verts: list[Array] = field(default_factory=list)
    normals: list[Array] = field(default_factory=list)
    tris: list[NDArray[np.int32]] = field(default_factory=list)
    colours: list[Array] = field(default_factory=list)
    owner: list[NDArray[np.int64]] = field(default_factory=list)
    count: int = 0

    def add(self, v: Array, n: Array, t: NDArray[np.int32], colour: Array, owner: int) -> None:
        self.verts.append(v)
        self.normals.append(n)
        self.tris.append(t + self.count)
        self.colours.append(np.broadcast_to(colour, v.shape))
        self.owner.append(np.full(len(v), owner, dtype=np.int64))
        self.count += len(v)


def _head_joint(body: Body) -> int | None:
    names = [_NAMESPACE.sub("", j).lower() for j in body.joints]
    for i, n in enumerate(names):
        if n == "head":
            return i
    for i, n in enumerate(names):
        if n.endswith("head") and "end" not in n:
            return i
    return None


class BodyMesh:
    """One body as a single posable triangle mesh.

    Parameters
    ----------
    body : Body
        Any body: the default humanoid, a retargeted or captured skeleton
        (zero-length segments are skipped).
    offset : (3,) array-like
        World translation added to every pose, metres (to stand several
        bodies side by side).
    radius : float, optional
        Tube radius of limb segments, metres; default ``0.02 * body.height``.

    Attributes
    ----------
    rest_local : ndarray, shape ``(V, 3)``
        Vertices relative to their owning joint's rest position, metres.
    normals_local : ndarray, shape ``(V, 3)``
    owner : ndarray of int, shape ``(V,)``
        The joint whose orientation and position carry each vertex.
    triangles : ndarray of int32, shape ``(F, 3)``
    colours : ndarray, shape ``(V, 3)``
        RGB in ``[0, 1]``.
    """

    def __init__(self, body: Body, offset: ArrayLike = (0.0, 0.0, 0.0), radius: float | None = None):
        self.body = body
        self.offset = np.asarray(offset, dtype=np.float64).reshape(3)
        h = body.height
        r_limb = 0.02 * h if radius is None else float(radius)
        r_trunk = 2.2 * r_limb
        rest = body.rest_positions
        sides = joint_sides(body)
        parents = body.parents
        lengths = np.linalg.norm(body.offsets, axis=1)
        tiny = 1e-6 * max(h, 1e-9)
        head = _head_joint(body)
        parts = _Parts()
        seg_radius = np.full(len(body), r_limb)
        # the head sphere stands in for the segment it sits on and its end joint
        covered: set[int] = set()
        if head is not None:
            kids = np.nonzero(parents == head)[0]
            covered = {int(kids[0])} if len(kids) and lengths[kids[0]] > tiny else {head}
        for i in range(1, len(body)):
            p = int(parents[i])
            side = sides[i] if sides[i] != 0 else sides[p]
            seg_radius[i] = r_trunk if side == 0 else r_limb
            if lengths[i] <= tiny or i in covered:
                continue
            v, n, t = _tube(rest[p], rest[i], seg_radius[i])
            parts.add(v - rest[p], n, t, _side_colour(side), p)
        for i in range(len(body)):
            if i > 0 and lengths[i] <= tiny or i in covered:
                continue
            kids = np.nonzero(parents == i)[0]
            rs = [seg_radius[i]] if i > 0 else []
            rs += [seg_radius[k] for k in kids]
            r = 1.25 * max(rs) if rs else r_limb
            if len(kids) > 2:  # a branch point (neck, pelvis) would make a ball
                r = 1.05 * min(rs)
            v, n, t = _sphere(r, 8, 12)
            parts.add(v, n, t, _side_colour(sides[i]), i)
        if head is not None:
            self._add_head(parts, head, rest, r_limb)
        self.rest_local = np.vstack(parts.verts)
        self.normals_local = np.vstack(parts.normals)
        self.triangles = np.vstack(parts.tris).astype(np.int32)
        self.colours = np.vstack(parts.colours).astype(np.float64)
        self.owner = np.concatenate(parts.owner)
        self.vertices = rest[self.owner] + self.rest_local + self.offset
        self.normals = self.normals_local.copy()
        self._mesh: Any = None

    def _add_head(self, parts: _Parts, head: int, rest: Array, r_limb: float) -> None:
        body = self.body
        kids = np.nonzero(body.parents == head)[0]
        if len(kids) and np.linalg.norm(body.offsets[kids[0]]) > 1e-9:
            owner, base, up = head, rest[head], body.offsets[kids[0]]
            centre = base + 0.55 * up
            size = np.linalg.norm(up)
        else:  # the head joint is the top of the head: ride on the neck
            owner = int(body.parents[head])
            up = body.offsets[head]
            size = np.linalg.norm(up)
            centre = rest[owner] + 0.6 * up
        radius = float(np.clip(0.45 * size, 2.5 * r_limb, 4.0 * r_limb)) if size > 0 else 3.5 * r_limb
        v, n, t = _sphere(radius, 12, 18)
        parts.add(v + centre - rest[owner], n, t, HEAD, owner)
        # nose: the body faces +z at rest
        v, n, t = _sphere(0.22 * radius, 6, 8)
        parts.add(v + centre + np.array([0.0, -0.1, 0.95]) * radius - rest[owner], n, t, NOSE, owner)

    # -- posing -----------------------------------------------------------------
    def pose(self, orientations: ArrayLike, positions: ArrayLike) -> None:
        """Move the vertices to a pose (vectorised; updates the open3d mesh if made).

        Parameters
        ----------
        orientations : array, shape ``(J, 4)``
            Body-frame orientations, scalar first.
        positions : array, shape ``(J, 3)``
            Joint positions, metres.
        """
        rot = as_matrix(np.asarray(orientations, dtype=np.float64))  # (J, 3, 3)
        pos = np.asarray(positions, dtype=np.float64) + self.offset
        ro = rot[self.owner]
        np.einsum("vij,vj->vi", ro, self.rest_local, out=self.vertices)
        self.vertices += pos[self.owner]
        np.einsum("vij,vj->vi", ro, self.normals_local, out=self.normals)
        if self._mesh is not None:
            np.asarray(self._mesh.vertices)[:] = self.vertices
            np.asarray(self._mesh.vertex_normals)[:] = self.normals

    def to_open3d(self) -> Any:
        """The ``open3d.geometry.TriangleMesh`` kept in step with :meth:`pose`."""
        if self._mesh is None:
            o3d = open3d()
            m = o3d.geometry.TriangleMesh()
            m.vertices = o3d.utility.Vector3dVector(self.vertices)
            m.triangles = o3d.utility.Vector3iVector(self.triangles)
            m.vertex_normals = o3d.utility.Vector3dVector(self.normals)
            m.vertex_colors = o3d.utility.Vector3dVector(self.colours)
            # the legacy renderer lights a mesh only when it has triangle normals;
            # with smooth shading it then uses the vertex normals, so these stay as built
            m.triangle_normals = o3d.utility.Vector3dVector(_triangle_normals(self.vertices, self.triangles))
            self._mesh = m
        return self._mesh


def floor_geometry(x: tuple[float, float], z: tuple[float, float], y: float, tile: float = 0.5) -> Any:
    """A tiled floor (two greys) covering ``x`` by ``z`` metres at height ``y``."""
    o3d = open3d()
    nx = max(1, int(np.ceil((x[1] - x[0]) / tile)))
    nz = max(1, int(np.ceil((z[1] - z[0]) / tile)))
    x0 = (x[0] + x[1]) / 2 - nx * tile / 2
    z0 = (z[0] + z[1]) / 2 - nz * tile / 2
    i, k = np.meshgrid(np.arange(nx), np.arange(nz), indexing="ij")
    i, k = i.ravel(), k.ravel()
    corners = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], dtype=np.float64)
    xs = x0 + (i[:, None] + corners[None, :, 0]) * tile
    zs = z0 + (k[:, None] + corners[None, :, 1]) * tile
    verts = np.stack([xs, np.full_like(xs, y), zs], -1).reshape(-1, 3)
    base = 4 * np.arange(len(i))[:, None]
    tris = np.vstack([base + [0, 2, 1], base + [0, 3, 2]]).astype(np.int32)
    colours = np.where(((i + k) % 2 == 0)[:, None, None], FLOOR[0], FLOOR[1])
    colours = np.broadcast_to(colours, (len(i), 4, 3)).reshape(-1, 3)
    m = o3d.geometry.TriangleMesh()
    m.vertices = o3d.utility.Vector3dVector(verts)
    m.triangles = o3d.utility.Vector3iVector(tris)
    m.vertex_normals = o3d.utility.Vector3dVector(np.tile([0.0, 1.0, 0.0], (len(verts), 1)))
    m.vertex_colors = o3d.utility.Vector3dVector(colours)
    m.triangle_normals = o3d.utility.Vector3dVector(np.tile([0.0, 1.0, 0.0], (len(tris), 1)))
    return m


def trace_geometry(points: ArrayLike, colour: ArrayLike, radius: float = 0.006, max_segments: int = 240) -> Any:
    """The path a joint takes, as a thin tube through ``points`` ``(N, 3)`` metres (static).

    Consecutive duplicates (a joint at rest) are dropped and long paths are
    thinned to ``max_segments`` pieces.
    """
    o3d = open3d()
    pts = np.asarray(points, dtype=np.float64)
    keep = np.concatenate([[True], np.linalg.norm(np.diff(pts, axis=0), axis=1) > 1e-6])
    pts = pts[keep]
    if len(pts) > max_segments + 1:
        pts = pts[np.linspace(0, len(pts) - 1, max_segments + 1).round().astype(int)]
    m = o3d.geometry.TriangleMesh()
    if len(pts) < 2:
        return m
    verts, normals, tris = [], [], []
    base = 0
    for a, b in zip(pts[:-1], pts[1:]):
        v, n, t = _tube(a, b, radius, n=8)
        verts.append(v)
        normals.append(n)
        tris.append(t + base)
        base += len(v)
    v, n, t = np.vstack(verts), np.vstack(normals), np.vstack(tris)
    m.vertices = o3d.utility.Vector3dVector(v)
    m.triangles = o3d.utility.Vector3iVector(t)
    m.vertex_normals = o3d.utility.Vector3dVector(n)
    m.triangle_normals = o3d.utility.Vector3dVector(_triangle_normals(v, t))
    m.vertex_colors = o3d.utility.Vector3dVector(np.tile(np.asarray(colour, dtype=np.float64), (len(v), 1)))
    return m


#: Caption text colour: light, to read on the floor, which the renderer's lights leave dark grey.
CAPTION_COLOUR = (0.98, 0.97, 0.90)
#: Label text colour: dark ink, to read on the pale background above the bodies.
LABEL_COLOUR = (0.10, 0.12, 0.20)
#: How far captions lean back from upright (degrees): they stand on the floor, tilted towards the sky.
LABEL_TILT_DEG = 45.0


def label_up() -> Array:
    """The direction up a caption's lines, ``(3,)``: up and away from a front camera, :data:`LABEL_TILT_DEG` from upright."""
    t = np.radians(LABEL_TILT_DEG)
    return np.array([0.0, np.cos(t), -np.sin(t)])


def label_yaw() -> float:
    """How far labels turn about ``+y`` (radians) to face the default camera (:data:`~motive.view.camera.DEFAULT_DIRECTION`)."""
    d = np.asarray(DEFAULT_DIRECTION, dtype=np.float64)
    return float(np.arctan2(d[0], d[2]))


def label_right() -> Array:
    """The direction along a label's lines, ``(3,)``: the image's right as the default camera sees it."""
    a = label_yaw()
    return np.array([np.cos(a), 0.0, -np.sin(a)])


#: open3d's text font: the height of a line (ascender to descender) in its mesh units, and the
#: advance of one character as a fraction of that height (the font is monospaced).
_FONT_LINE_UNITS = 13.0
LABEL_CHAR_WIDTH = 0.7


def label_geometry(text: str, centre: ArrayLike, height: float = 0.12, colour: ArrayLike = CAPTION_COLOUR,
                   tilt: float = LABEL_TILT_DEG, yaw: float = 0.0) -> Any:
    """Text readable from the front: by default standing on the floor, leaning back :data:`LABEL_TILT_DEG`.

    ``centre`` is the middle of the text's bottom edge; ``height`` is the
    height of a line of text in metres (every label of that height has
    letters of one size; a line is about ``LABEL_CHAR_WIDTH * height`` wide
    per character). ``tilt``: degrees leaning back from upright (0: upright);
    ``yaw``: radians turned about ``+y`` from facing ``+z``. Uses open3d's
    text mesh (``open3d.t.geometry.TriangleMesh.create_text``).
    """
    o3d = open3d()
    m = o3d.t.geometry.TriangleMesh.create_text(text or " ", depth=0.5).to_legacy()
    v = np.asarray(m.vertices)
    if len(v) == 0:
        return m
    lo, hi = v.min(0), v.max(0)
    scale = height / _FONT_LINE_UNITS
    mid = (lo + hi) / 2
    v = (v - [mid[0], lo[1], mid[2]]) * scale  # the font mesh is upright in the x-y plane, facing +z; bottom edge at 0
    # stand it on the floor facing +z, leaning back so it reads from a front camera and stays above the floor
    lean = np.radians(-tilt)
    c, s = np.cos(lean), np.sin(lean)
    rot = np.array([[1, 0, 0], [0, c, -s], [0, s, c]])
    cy, sy = np.cos(yaw), np.sin(yaw)
    rot = np.array([[cy, 0, sy], [0, 1, 0], [-sy, 0, cy]]) @ rot
    v = v @ rot.T + np.asarray(centre, dtype=np.float64)
    m.vertices = o3d.utility.Vector3dVector(v)
    m.compute_vertex_normals()
    m.paint_uniform_color(np.asarray(colour, dtype=np.float64))
    return m


def wrap_name(text: str, width: int | None) -> list[str]:
    """``text`` in lines of at most ``width`` characters, broken after ``_``, ``-`` or a space where it can be.

    ``wave_right_hand_hello`` at 12 is ``["wave_right_", "hand_hello"]``;
    a word longer than ``width`` is cut. ``None``: one line.
    """
    if width is None or len(text) <= width:
        return [text]
    width = max(1, int(width))
    pieces = re.findall(r"[^_\- ]*[_\- ]?", text)
    lines: list[str] = []
    line = ""
    for piece in (p for p in pieces if p):
        while len(piece) > width:  # a word longer than a line
            if line:
                lines.append(line)
                line = ""
            lines.append(piece[:width])
            piece = piece[width:]
        if len(line) + len(piece.rstrip()) > width:
            lines.append(line)
            line = ""
        line += piece
    if line:
        lines.append(line)
    return [x.rstrip() for x in lines if x.strip()] or [text[:width]]


# ---------------------------------------------------------------------------
# Captions: text that changes with time


def caption_at(captions: Sequence[tuple[float, float, str]], t: float) -> str:
    """The caption at time ``t`` seconds: the texts of every ``(start, end, text)`` covering ``t``, in order.

    Texts are joined by ``", "`` (each once, in the order of the spans'
    starts); ``""`` when no span covers ``t``. A span covers its ends.
    """
    out: list[str] = []
    for start, end, text in sorted(captions, key=lambda c: (c[0], c[1])):
        if start - 1e-9 <= t <= end + 1e-9 and text not in out:
            out.append(text)
    return ", ".join(out)


def caption_texts(captions: Sequence[tuple[float, float, str]]) -> list[str]:
    """Every distinct non-empty caption :func:`caption_at` gives, in time order.

    The caption is constant between consecutive span ends, so it is taken
    at every span end and between every two neighbouring ones.
    """
    edges = sorted({float(x) for s, e, _ in captions for x in (s, e)})
    probes = edges + [(a + b) / 2 for a, b in zip(edges[:-1], edges[1:])]
    texts = {}
    for t in sorted(probes):
        c = caption_at(captions, t)
        if c:
            texts.setdefault(c, t)
    return list(texts)


# ---------------------------------------------------------------------------
# A scene of one or more clips


class Scene:
    """Bodies playing clips side by side, a floor and optional labels.

    Parameters
    ----------
    clips : sequence of Clip
        Shown from the image's left to its right (``-x`` to ``+x``).
    labels : sequence of str, optional
        One per clip, written on the floor in front of its body.
    spacing : float, optional
        Distance between body centres, metres; default wide enough that the
        clips' reaches do not overlap.
    floor : bool
        Draw the floor.
    traces : sequence of str
        Joints whose whole path over the clip is drawn as a thin line (in the
        colour of their side, darker), e.g. ``["right_wrist"]``.
    captions : sequence of (start, end, text)
        Text shown on the floor in front of the bodies only while the time
        is within ``[start, end]`` seconds (the classes of the spans that
        ``motive render --spans`` finds); where spans overlap their texts
        are joined (:func:`caption_at`), and nothing is shown between
        spans. Light letters, like the labels, in front of them.
    """

    #: Most characters on a label line (``None``: a label's parts unwrapped); see :func:`motive.view.offscreen.fit_labels`.
    label_chars: int | None = None
    #: The tallest a label line may be, in body heights (:func:`~motive.view.offscreen.fit_labels` may raise it).
    label_cap: float = 0.09

    def __init__(self, clips: Sequence[Clip], labels: Sequence[str] | None = None, spacing: float | None = None, floor: bool = True,
                 traces: Sequence[str] = (), captions: Sequence[tuple[float, float, str]] = ()):
        if not clips:
            raise ValueError("scene: needs at least one clip")
        if labels is not None and len(labels) != len(clips):
            raise ValueError(f"scene: {len(clips)} clips but {len(labels)} labels")
        self.clips = list(clips)
        self.labels = list(labels) if labels is not None else None
        n = len(self.clips)
        widths = []
        for c in self.clips:
            x = c.positions[..., 0] - c.positions[:, :1, 0]
            widths.append(float(np.ptp(c.positions[..., 0])) if x.size else 1.0)
        if spacing is None:
            spacing = max(widths + [0.0]) + 0.35 * max(c.body.height for c in self.clips)
        self.spacing = float(spacing)
        self.bodies: list[BodyMesh] = []
        for k, c in enumerate(self.clips):
            centre_x = float(np.mean(c.positions[0, :, 0]))
            off = np.array([(k - (n - 1) / 2) * self.spacing - centre_x, 0.0, 0.0]) if n > 1 else np.zeros(3)
            self.bodies.append(BodyMesh(c.body, offset=off))
        self.floor = floor
        for c in self.clips:
            missing = [j for j in traces if j not in c.body]
            if missing:
                raise ValueError(f"scene: cannot trace {', '.join(missing)}: body {c.body.name!r} has no such joint")
        self.traces = tuple(traces)
        bad = [c for c in captions if not (np.isfinite(c[0]) and np.isfinite(c[1]) and c[0] <= c[1])]
        if bad:
            raise ValueError(f"scene: a caption needs finite start <= end seconds, got {bad[0]!r}")
        self.captions = [(float(a), float(b), str(t)) for a, b, t in captions]
        #: The distinct texts the captions show, one mesh each (built by :meth:`caption_geometries`).
        self.caption_texts = caption_texts(self.captions)
        self._caption_meshes: list[Any] | None = None
        self._caption_rest: list[Array] = []
        self._shown: int | None = None  # index into caption_texts of the caption on screen
        self._changed: list[int] = []  # captions whose visibility the last set_time changed
        self._static: list[Any] | None = None
        self.time = 0.0
        self.set_time(min(c.start for c in self.clips))

    @property
    def meshes_built(self) -> bool:
        """Whether the floor and label meshes are made (after that, :attr:`label_chars` and :attr:`label_cap` are fixed)."""
        return self._static is not None

    @property
    def start(self) -> float:
        return min(c.start for c in self.clips)

    @property
    def end(self) -> float:
        """Last time any clip moves, seconds."""
        return max(c.end for c in self.clips)

    def floor_height(self) -> float:
        """The lowest point any clip reaches, minus a little (metres)."""
        lows = [float(np.min(c.positions[..., 1])) for c in self.clips]
        return min(lows) - 0.02 * max(c.body.height for c in self.clips)

    def points(self) -> Array:
        """Joint positions of every clip at every sample, with the bodies' offsets, ``(N, 3)``."""
        pts = [(c.positions + b.offset).reshape(-1, 3) for c, b in zip(self.clips, self.bodies)]
        heads = []
        for c, b in zip(self.clips, self.bodies):
            h = _head_joint(c.body)
            if h is not None:  # leave room above the head sphere
                heads.append(c.positions[:, h] + b.offset + [0.0, 0.06 * c.body.height, 0.0])
        return np.vstack(pts + heads)

    def label_lines(self) -> list[list[str]]:
        """Each label as the lines it is written in: a label ``"class: exemplar"`` takes two lines.

        With :attr:`label_chars` set, a line longer than that is wrapped
        (:func:`wrap_name`) so the letters can be taller in the same width.
        """
        return [[line for part in parts for line in part] for parts in self._label_parts()]

    def _label_parts(self) -> list[list[list[str]]]:
        """Per label, its parts (split at ``": "``), each as its wrapped lines."""
        return [[wrap_name(part, self.label_chars) for part in text.split(": ")] for text in self.labels or []]

    def label_pixels(self, camera: Any) -> Array:
        """The height in pixels of every label line seen through ``camera``, ``(L,)`` (empty without labels).

        The distance between the projections of a line's bottom middle and
        its top (one :attr:`label_height` up the leaning label), so
        perspective and the lean are both counted.
        """
        places = [centre for lines in self.label_places() for centre, _, _ in lines]
        if not places:
            return np.zeros(0)
        bottom = np.asarray(places)
        top = bottom + [0.0, self.label_height, 0.0]
        return np.linalg.norm(camera.project(top) - camera.project(bottom), axis=-1)

    def label_boxes(self, camera: Any) -> Array:
        """Every label line's box in pixels through ``camera``, ``(L, 4)``: left, top, right, bottom."""
        boxes = []
        up = np.array([0.0, self.label_height, 0.0])
        for lines in self.label_places():
            for centre, width, _ in lines:
                half = width / 2 * label_right()
                corners = camera.project(np.array([centre - half, centre + half, centre - half + up, centre + half + up]))
                boxes.append([*corners.min(0), *corners.max(0)])
        return np.asarray(boxes, dtype=np.float64).reshape(-1, 4)

    def label_places(self) -> list[list[tuple[Array, float, str]]]:
        """Per clip, each line of its label: the middle of its bottom edge, its width (metres) and text.

        Labels stand upright over the bodies, above the highest any of them
        reaches (heads and raised hands), turned to face the default camera
        (:func:`label_right`), where a wide picture of a row of bodies has
        room to spare: the lines are stacked as on a sign, the first on top,
        the last lines of all labels on one level; each is at most
        :meth:`label_width` wide, so neighbours never overlap.
        """
        if not self.labels:
            return []
        pts = self.points()
        h = max(c.body.height for c in self.clips)
        lh = self.label_height
        y = float(pts[:, 1].max()) + 0.06 * h
        out = []
        for c, b, parts in zip(self.clips, self.bodies, self._label_parts()):
            x = float(np.mean(c.positions[0, :, 0]) + b.offset[0])
            base = np.array([x, y, float(np.mean(c.positions[0, :, 2]))])
            # from the bottom line up: 1.2 line heights a line, half a line more between parts (class, exemplar)
            rises, rise = [], 0.0
            for part in reversed(parts):
                for _ in part:
                    rises.append(rise)
                    rise += 1.2 * lh
                rise += 0.5 * lh
            lines = [t for part in parts for t in part]
            out.append([(base + [0.0, r, 0.0], LABEL_CHAR_WIDTH * lh * max(len(t), 1), t)
                        for r, t in zip(reversed(rises), lines)])
        return out

    def caption_place(self) -> tuple[Array, list[float]]:
        """Where captions stand, and how big: the middle of their bottom edge on the floor, and each one's line height (metres).

        In front of the bodies' feet, centred under them. Each caption (one per :attr:`caption_texts`) is as large
        as a label may be (0.09 body heights) unless it is too long to fit
        the width (1.6 body heights for one body, the row of bodies for
        several); a caption of several classes is one line (``"a, b"``):
        lines stacked up the leaning text would rise over the feet.
        """
        pts = self.points()
        h = max(c.body.height for c in self.clips)
        width = 1.6 * h if len(self.clips) == 1 else self.spacing * len(self.clips)
        heights = [float(min(0.09 * h, 0.95 * width / (LABEL_CHAR_WIDTH * max(len(t), 1)))) for t in self.caption_texts]
        x = float(np.mean([np.mean(c.positions[0, :, 0]) + b.offset[0] for c, b in zip(self.clips, self.bodies)]))
        zfront = float(pts[:, 2].max()) + 0.16 * h  # clear of the feet, whose spheres reach past their joints
        return np.array([x, self.floor_height() + 0.005, zfront]), heights

    @property
    def label_width(self) -> float:
        """The widest a label line may be, metres: most of the space between neighbours."""
        return float(0.9 * self.spacing) if len(self.clips) > 1 else float(1.2 * max(c.body.height for c in self.clips))

    @property
    def label_height(self) -> float:
        """Line height of the labels, metres: one size for all, small enough that neighbours do not run together.

        At most :attr:`label_cap` body heights, and as tall as the longest line
        (:meth:`label_lines`) allows in :attr:`label_width`.
        """
        h = max(c.body.height for c in self.clips)
        longest = max((len(t) for lines in self.label_lines() for t in lines), default=1) or 1
        return float(min(self.label_cap * h, self.label_width / (LABEL_CHAR_WIDTH * longest)))

    def framing_points(self, at: float | None = None) -> Array:
        """What a camera must keep in view: :meth:`points` and the labels' corners, ``(N, 3)`` metres.

        ``at``: instead of every pose, only the bodies' mesh vertices at
        ``at`` seconds, where they are then (a still framed on the pose it
        shows, root travel included: the camera goes where the body is). The
        scene is left posed at ``at``.
        """
        extra = []
        up = np.array([0.0, self.label_height, 0.0])
        for lines in self.label_places():
            for centre, width, _ in lines:
                half = width / 2 * label_right()
                extra += [centre - half, centre + half, centre - half + up, centre + half + up]
        if self.caption_texts:
            centre, heights = self.caption_place()
            half = max(LABEL_CHAR_WIDTH * lh * len(t) for t, lh in zip(self.caption_texts, heights)) / 2
            extra += [centre - [half, 0, 0], centre + [half, 0, 0], centre + max(heights) * label_up()]
        if at is None:
            body = self.points()
        else:
            self.set_time(at)
            body = np.vstack([b.vertices for b in self.bodies])
        return np.vstack([body] + ([np.asarray(extra)] if extra else []))

    def set_time(self, t: float) -> None:
        """Pose every body at time ``t`` seconds (clips hold their last pose)."""
        self.time = float(t)
        for c, b in zip(self.clips, self.bodies):
            b.pose(*c.at(self.time))
        self._changed = []
        if self.caption_texts:
            text = caption_at(self.captions, self.time)
            shown = self.caption_texts.index(text) if text else None
            if shown != self._shown:
                self._changed = [k for k in (self._shown, shown) if k is not None]
                self._shown = shown
                self._show_caption()

    @property
    def caption(self) -> str:
        """The caption on screen at the scene's time (``""``: none)."""
        return "" if self._shown is None else self.caption_texts[self._shown]

    def caption_geometries(self) -> list[Any]:
        """One open3d text mesh per distinct caption; all but the one on screen are folded to a point."""
        if self._caption_meshes is None:
            centre, heights = self.caption_place() if self.caption_texts else (np.zeros(3), [])
            self._caption_meshes = [label_geometry(text, centre, height=lh) for text, lh in zip(self.caption_texts, heights)]
            self._caption_rest = [np.asarray(m.vertices).copy() for m in self._caption_meshes]
            self._show_caption()
        return self._caption_meshes

    def _show_caption(self) -> None:
        """Give the caption on screen its letters and fold the others onto one point (no pixels)."""
        if self._caption_meshes is None:
            return
        for k, (m, rest) in enumerate(zip(self._caption_meshes, self._caption_rest)):
            v = np.asarray(m.vertices)
            if len(v):
                v[:] = rest if k == self._shown else rest[:1]

    def moving_geometries(self) -> list[Any]:
        """The open3d meshes :meth:`set_time` changed: every body, and the captions that appeared or went."""
        captions = self.caption_geometries()
        return [b.to_open3d() for b in self.bodies] + [captions[k] for k in self._changed]

    def static_geometries(self) -> list[Any]:
        """Floor and labels (open3d geometries built once)."""
        if self._static is None:
            out = []
            y = self.floor_height()
            h = max(c.body.height for c in self.clips)
            if self.floor:
                fp = self.framing_points()
                lo, hi = fp.min(0), fp.max(0)
                # a patch under the bodies: the software rasteriser pays per lit pixel,
                # and a floor to the horizon would halve the frame rate
                pad = 0.4 * h
                out.append(floor_geometry((lo[0] - pad, hi[0] + pad), (lo[2] - pad, hi[2] + pad), y, tile=0.2 * h))
            for lines in self.label_places():
                out += [label_geometry(text, centre, height=self.label_height, colour=LABEL_COLOUR, tilt=0.0, yaw=label_yaw())
                        for centre, _, text in lines]
            for c, b in zip(self.clips, self.bodies):
                for j in self.traces:
                    colour = 0.6 * _side_colour(side_of(j))
                    out.append(trace_geometry(c.positions[:, c.body.index(j)] + b.offset, colour, radius=0.004 * c.body.height))
            self._static = out
        return self._static

    def geometries(self) -> list[Any]:
        """Everything to add to a visualizer: bodies first, then captions, floor and labels."""
        return [b.to_open3d() for b in self.bodies] + self.caption_geometries() + self.static_geometries()
