"""A pinhole camera that frames a body, and projection of 3-D points to pixels.

Conventions
-----------
* World coordinates are motive's body frame: metres, ``+y`` up, ``+x`` the
  body's left, ``+z`` ahead (the body faces ``+z``).
* The camera follows open3d's (and OpenCV's) pinhole model: in camera
  coordinates ``+x`` is image right, ``+y`` image down and ``+z`` the viewing
  direction. :meth:`Camera.extrinsic` maps world to camera coordinates.
* Pixels are ``(u, v)`` = (column, row) with ``(0, 0)`` the centre of the top
  left pixel, the layout of the arrays :mod:`motive.view.offscreen` returns.

In a front view (camera on ``+z`` looking along ``-z``) image right is world
``+x``, the body's left: the body's right arm appears on the image's left, as
when facing a person.

This module needs only numpy.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = ["Camera", "frame_points", "DEFAULT_DIRECTION"]

Array = NDArray[np.float64]

#: From the subject towards the camera: in front (+z), a little to the body's
#: right (-x) and a little above, so left/right and depth both read.
DEFAULT_DIRECTION: tuple[float, float, float] = (-0.35, 0.18, 1.0)


def _unit(v: ArrayLike) -> Array:
    a = np.asarray(v, dtype=np.float64)
    n = float(np.linalg.norm(a))
    if n < 1e-12:
        raise ValueError(f"camera: direction {a.tolist()} has zero length")
    return a / n


@dataclass(frozen=True)
class Camera:
    """A pinhole camera looking at ``lookat`` from ``eye``.

    Parameters
    ----------
    eye, lookat : (3,) array-like
        Camera centre and the point it looks at, metres, world frame.
    up : (3,) array-like
        World direction that should point up in the image (default ``+y``).
    fov_y : float
        Vertical field of view, degrees.
    width, height : int
        Image size in pixels.
    """

    eye: tuple[float, float, float]
    lookat: tuple[float, float, float]
    width: int
    height: int
    up: tuple[float, float, float] = (0.0, 1.0, 0.0)
    fov_y: float = 30.0

    def __post_init__(self) -> None:
        if int(self.width) < 8 or int(self.height) < 8:
            raise ValueError(f"camera: image size must be at least 8x8 pixels, got {self.width}x{self.height}")
        if not 1.0 <= float(self.fov_y) <= 170.0:
            raise ValueError(f"camera: fov_y must be in [1, 170] degrees, got {self.fov_y}")
        for name in ("eye", "lookat", "up"):
            object.__setattr__(self, name, tuple(float(x) for x in np.asarray(getattr(self, name), dtype=float)))
        object.__setattr__(self, "width", int(self.width))
        object.__setattr__(self, "height", int(self.height))

    # -- matrices ---------------------------------------------------------------
    def rotation(self) -> Array:
        """World-to-camera rotation ``(3, 3)``; rows are the camera's x (right), y (down), z (forward)."""
        forward = _unit(np.subtract(self.lookat, self.eye))
        right = np.cross(forward, _unit(self.up))
        if np.linalg.norm(right) < 1e-9:
            raise ValueError("camera: the view direction is parallel to 'up'")
        right = right / np.linalg.norm(right)
        down = np.cross(forward, right)
        return np.stack([right, down, forward])

    def extrinsic(self) -> Array:
        """World-to-camera transform ``(4, 4)`` (open3d's ``PinholeCameraParameters.extrinsic``)."""
        r = self.rotation()
        e = np.eye(4)
        e[:3, :3] = r
        e[:3, 3] = -r @ np.asarray(self.eye)
        return e

    @property
    def focal(self) -> float:
        """Focal length in pixels (square pixels)."""
        return 0.5 * self.height / np.tan(np.radians(self.fov_y) / 2.0)

    def intrinsic(self) -> Array:
        """Intrinsic matrix ``(3, 3)``; the principal point is the image centre."""
        f = self.focal
        return np.array([[f, 0.0, (self.width - 1) / 2.0], [0.0, f, (self.height - 1) / 2.0], [0.0, 0.0, 1.0]])

    # -- projection -------------------------------------------------------------
    def project(self, points: ArrayLike) -> Array:
        """Pixel coordinates ``(..., 2)`` (column, row) of world points ``(..., 3)``.

        Points behind the camera get NaN.
        """
        p = np.asarray(points, dtype=np.float64)
        c = (p - np.asarray(self.eye)) @ self.rotation().T
        z = c[..., 2]
        k = self.intrinsic()
        with np.errstate(divide="ignore", invalid="ignore"):
            u = k[0, 0] * c[..., 0] / z + k[0, 2]
            v = k[1, 1] * c[..., 1] / z + k[1, 2]
        out = np.stack([u, v], axis=-1)
        out[z <= 1e-9] = np.nan
        return out

    def resized(self, width: int, height: int) -> "Camera":
        """The same view at another image size."""
        return Camera(self.eye, self.lookat, width, height, self.up, self.fov_y)


def frame_points(
    points: ArrayLike,
    width: int,
    height: int,
    *,
    direction: ArrayLike = DEFAULT_DIRECTION,
    fov_y: float = 30.0,
    margin: float = 0.08,
    floor_y: float | None = None,
) -> Camera:
    """A camera looking along ``-direction`` that keeps every point in view.

    Parameters
    ----------
    points : array, shape ``(..., 3)``
        Everything that must be visible (e.g. all joint positions over a whole
        trajectory), metres.
    width, height : int
        Image size, pixels.
    direction : (3,) array-like
        From the subject towards the camera (default a front view from a
        little to the body's right and above).
    fov_y : float
        Vertical field of view, degrees.
    margin : float
        Fraction of the image kept free at each border.
    floor_y : float, optional
        Height of the floor; when given, the floor line under the points is
        kept in view too.

    Returns
    -------
    Camera
    """
    p = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    p = p[np.all(np.isfinite(p), axis=1)]
    if p.size == 0:
        raise ValueError("frame_points: no finite points to frame")
    if floor_y is not None:
        lo, hi = p.min(0), p.max(0)
        zc = (lo[2] + hi[2]) / 2.0
        p = np.vstack([p, [[lo[0], floor_y, zc], [hi[0], floor_y, zc]]])
    d = _unit(direction)
    lo, hi = p.min(0), p.max(0)
    centre = (lo + hi) / 2.0
    # project the points onto the image plane of a camera looking along -d and
    # find the distance at which the widest extent fits
    probe = Camera(tuple(centre + d), tuple(centre), width, height, fov_y=fov_y)
    r = probe.rotation()
    c = (p - centre) @ r.T  # camera axes, origin at the centre
    half_v = np.tan(np.radians(fov_y) / 2.0) * (1.0 - 2.0 * margin)
    half_u = half_v * width / height
    # centre the box on the image plane
    mid = (c.min(0) + c.max(0)) / 2.0
    mid[2] = 0.0
    target = centre + mid @ r
    c = c - mid
    # a point at (x, y, z) in these axes is seen at x / (dist + z) from the centre
    need_u = np.abs(c[:, 0]) / half_u - c[:, 2]
    need_v = np.abs(c[:, 1]) / half_v - c[:, 2]
    dist = float(max(need_u.max(), need_v.max(), 0.5))
    cam = Camera(tuple(target + dist * d), tuple(target), width, height, fov_y=fov_y)
    # perspective makes near points look bigger: re-centre on the projected
    # box and move back until it fits, a few times
    for _ in range(4):
        uv = cam.project(p)
        if not np.all(np.isfinite(uv)):
            break
        lo_uv, hi_uv = uv.min(0), uv.max(0)
        centre_uv = (lo_uv + hi_uv) / 2.0
        shift_px = centre_uv - np.array([(width - 1) / 2.0, (height - 1) / 2.0])
        depth = float(np.linalg.norm(np.subtract(cam.lookat, cam.eye)))
        shift = (shift_px[0] * r[0] + shift_px[1] * r[1]) * depth / cam.focal
        fill = max((hi_uv[0] - lo_uv[0]) / (width * (1 - 2 * margin)), (hi_uv[1] - lo_uv[1]) / (height * (1 - 2 * margin)))
        target = np.asarray(cam.lookat) + shift
        dist = depth * max(fill, 0.5)
        cam = Camera(tuple(target + dist * d), tuple(target), width, height, fov_y=fov_y)
    return cam
