"""Quaternion algebra, vectorised over leading axes.

Conventions (used everywhere in motive)
---------------------------------------
* A quaternion is a float64 numpy array of shape ``(..., 4)``, **scalar first**
  ``(w, x, y, z)``, as the reference writes ``[s, v]``.
* The product is Hamilton's (Eq. 2.1 of the reference):
  ``[s1, v1][s2, v2] = [s1 s2 - v1.v2, s1 v2 + s2 v1 + v1 x v2]``.
* Rotations are *active*: ``rotate(q, v)`` turns the vector ``v`` by ``q``;
  ``qmul(a, b)`` applies ``b`` first in the frame of ``a`` (post-multiplication
  is a rotation about an axis of the rotated frame).
* Angles are radians. Axes are unit vectors in the right-handed body frame
  (``+y`` up, ``+x`` the body's left, ``+z`` ahead).
* scipy's :class:`~scipy.spatial.transform.Rotation` is scalar *last* by
  default; :func:`to_scipy` and :func:`from_scipy` convert.

Every function broadcasts over leading axes, so ``qmul(a, b)`` with ``a`` of
shape ``(T, 1, 4)`` and ``b`` of shape ``(J, 4)`` returns ``(T, J, 4)``.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.spatial.transform import Rotation

from ._text import brief

__all__ = [
    "IDENTITY",
    "axis",
    "quat",
    "identity",
    "qmul",
    "qmul_parts",
    "conjugate",
    "inverse",
    "normalize",
    "check_quaternion",
    "rotate",
    "rotate_parts",
    "slerp",
    "exp_map",
    "as_angle_axis",
    "as_rotvec",
    "from_rotvec",
    "as_matrix",
    "from_matrix",
    "to_scipy",
    "from_scipy",
    "angle_between",
    "canonical",
]

Array = NDArray[np.float64]

IDENTITY: Array = np.array([1.0, 0.0, 0.0, 0.0])
IDENTITY.setflags(write=False)

_EPS = 1e-12


#: The attribute that marks an open value (:class:`motive.movement.Range`,
#: ``Choice``, ``FREE``): this module sits below :mod:`motive.movement` and
#: knows them only by it.
OPEN_MARK = "__motive_open__"


def _open_error(name: str, value: object) -> ValueError:
    """The error for an open value given where a rotation needs numbers, with the form that takes it."""
    return ValueError(f"{name}: {brief(value, 60)} is an open value, and a quaternion is one rotation: write an open "
                      "rotation as the pair (angle, axis), e.g. simple((Range(0.5, 1.0), axis(-1, 0, 0)), ...), "
                      "or give a number")


def _as_float(a: ArrayLike, name: str) -> Array:
    """``a`` as float64; ``ValueError`` naming ``name`` for text, open values, ragged arrays or numbers beyond float range."""
    if getattr(a, OPEN_MARK, False):
        raise _open_error(name, a)
    if isinstance(a, (str, bytes)):
        raise ValueError(f"{name}: expected numbers, got {brief(a)}")
    try:
        return np.asarray(a, dtype=np.float64)
    except OverflowError:
        raise ValueError(f"{name}: must be finite, got a number beyond the float range") from None
    except (TypeError, ValueError):
        raise ValueError(f"{name}: expected numbers (an array of one shape), got {brief(a)}") from None


def _unit_rows(v: Array) -> Array:
    """``v / |v|`` over the last axis, without overflow for components near 1e308.

    Vectors whose largest component is beyond ``1e150`` (or below ``1e-150``)
    are divided by it before the norm, so ``(1e308, 1e308, 1e308)``
    normalises to ``(1, 1, 1) / sqrt 3``; others are divided by their norm
    directly, exactly as before. Zero vectors stay zero.
    """
    m = np.max(np.abs(v), axis=-1, keepdims=True)
    extreme = (m > 1e150) | ((m < 1e-150) & (m > 0))
    if np.any(extreme):
        v = np.where(extreme, v / np.where(m > 0, m, 1.0), v)
    n = np.linalg.norm(v, axis=-1, keepdims=True)
    return v / np.where(n > 0, n, 1.0)


def axis(x: float, y: float, z: float) -> Array:
    """Return the unit vector along ``(x, y, z)``, shape ``(3,)``.

    Raises
    ------
    ValueError
        If a component is NaN or infinite, or the vector has zero length.

    Examples
    --------
    >>> axis(-1, 0, 0)
    array([-1.,  0.,  0.])
    """
    for c in (x, y, z):
        if getattr(c, OPEN_MARK, False):
            raise _open_error(f"axis({brief(x, 20)}, {brief(y, 20)}, {brief(z, 20)})", c)
        if isinstance(c, (bool, np.bool_)):
            raise ValueError(f"axis({x!r}, {y!r}, {z!r}): components must be numbers, not booleans")
    v = _as_float([x, y, z], f"axis({brief(x, 20)}, {brief(y, 20)}, {brief(z, 20)})")
    if v.shape != (3,):
        raise ValueError(f"axis({brief(x, 20)}, {brief(y, 20)}, {brief(z, 20)}): expected three numbers")
    if not np.all(np.isfinite(v)):
        raise ValueError(f"axis({x}, {y}, {z}): every component must be finite")
    with np.errstate(over="ignore"):  # a norm beyond the float range is not zero
        short = float(np.linalg.norm(v)) < _EPS
    if short:
        raise ValueError(f"axis({x}, {y}, {z}): a rotation axis cannot have zero length")
    return _unit_rows(v)


def _unit_axes(ax: ArrayLike) -> Array:
    v = _as_float(ax, "axis")
    if v.shape[-1:] != (3,):
        raise ValueError(f"an axis must have shape (..., 3), got {v.shape}")
    if not np.all(np.isfinite(v)):
        raise ValueError(f"an axis must be finite, got {brief(v.tolist())}")
    with np.errstate(over="ignore"):
        short = np.any(np.linalg.norm(v, axis=-1) < _EPS)
    if short:
        raise ValueError("a rotation axis cannot have zero length")
    return _unit_rows(v)


def quat(angle: ArrayLike, ax: ArrayLike) -> Array:
    """Quaternion of a rotation by ``angle`` radians about ``ax`` (Sec. 2.2.1).

    ``q = cos(angle/2) + sin(angle/2) (x i + y j + z k)`` with ``ax`` normalised.

    Parameters
    ----------
    angle : float or array, shape ``(...)``
        Radians.
    ax : array, shape ``(..., 3)``
        Rotation axis; normalised here, must not be zero.

    Returns
    -------
    ndarray, shape ``(..., 4)``
    """
    for what, v in (("angle", angle), ("axis", ax)):
        if getattr(v, OPEN_MARK, False):
            raise _open_error(f"quat: the {what}", v)
    a = _as_float(angle, "angle")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"quat: the angle must be finite, got {angle!r}")
    n = _unit_axes(ax)
    half = a[..., None] / 2.0
    return np.concatenate([np.cos(half), np.sin(half) * n], axis=-1)


def identity(shape: tuple[int, ...] = ()) -> Array:
    """Identity quaternions of the given leading shape, ``shape + (4,)``."""
    out = np.zeros(shape + (4,))
    out[..., 0] = 1.0
    return out


def qmul(a: ArrayLike, b: ArrayLike) -> Array:
    """Hamilton product ``a * b`` (Eq. 2.1), broadcasting over leading axes."""
    a = np.asarray(a, dtype=np.float64)
    b = np.asarray(b, dtype=np.float64)
    aw, ax_, ay, az = a[..., 0], a[..., 1], a[..., 2], a[..., 3]
    bw, bx, by, bz = b[..., 0], b[..., 1], b[..., 2], b[..., 3]
    out = np.empty(np.broadcast_shapes(a.shape, b.shape))
    out[..., 0] = aw * bw - ax_ * bx - ay * by - az * bz
    out[..., 1] = aw * bx + ax_ * bw + ay * bz - az * by
    out[..., 2] = aw * by - ax_ * bz + ay * bw + az * bx
    out[..., 3] = aw * bz + ax_ * by - ay * bx + az * bw
    return out


def qmul_parts(a: tuple, b: tuple) -> tuple:
    """Hamilton product on quaternion components ``(w, x, y, z)``: Python floats or arrays.

    For the places that hold quaternions as separate components (one
    quaternion as four floats in a loop over steps, or four arrays of
    samples) and would lose more to building ``(..., 4)`` arrays than the
    arithmetic costs.
    """
    aw, ax, ay, az = a
    bw, bx, by, bz = b
    return (
        aw * bw - ax * bx - ay * by - az * bz,
        aw * bx + ax * bw + ay * bz - az * by,
        aw * by - ax * bz + ay * bw + az * bx,
        aw * bz + ax * by - ay * bx + az * bw,
    )


def conjugate(q: ArrayLike) -> Array:
    """Conjugate ``[s, -v]``; the inverse of a unit quaternion."""
    q = np.asarray(q, dtype=np.float64)
    return q * np.array([1.0, -1.0, -1.0, -1.0])


def inverse(q: ArrayLike) -> Array:
    """Multiplicative inverse ``conj(q) / |q|^2`` (any non-zero quaternion)."""
    q = np.asarray(q, dtype=np.float64)
    n2 = np.sum(q * q, axis=-1, keepdims=True)
    if np.any(n2 < _EPS):
        raise ValueError("inverse: the zero quaternion has no inverse")
    return conjugate(q) / n2


def normalize(q: ArrayLike) -> Array:
    """Scale quaternions to unit norm; raises ``ValueError`` on zero or non-finite input."""
    q = _as_float(q, "normalize")
    if not np.all(np.isfinite(q)):
        raise ValueError("normalize: quaternion components must be finite")
    n = np.linalg.norm(q, axis=-1, keepdims=True)
    if np.any(n < _EPS):
        raise ValueError("normalize: the zero quaternion has no orientation")
    return q / n


def check_quaternion(q: ArrayLike, *, name: str = "quaternion", tol: float = 1e-6) -> Array:
    """Validate unit quaternions and return them as float64 ``(..., 4)``.

    Raises ``ValueError`` naming ``name`` when the shape is wrong, a value is not
    finite, or a norm differs from 1 by more than ``tol``. Quaternions within
    ``tol`` are renormalised.
    """
    arr = _as_float(q, name)
    if arr.shape[-1:] != (4,):
        raise ValueError(f"{name}: expected shape (..., 4) scalar first (w, x, y, z), got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name}: components must be finite, got {arr.tolist()}")
    n = np.linalg.norm(arr, axis=-1, keepdims=True)
    if np.any(np.abs(n - 1.0) > tol):
        raise ValueError(f"{name}: not a unit quaternion (norm {float(np.max(np.abs(n))):.6g})")
    return arr / n


def rotate(q: ArrayLike, v: ArrayLike) -> Array:
    """Rotate vectors ``v`` ``(..., 3)`` by unit quaternions ``q`` ``(..., 4)``.

    Uses ``v' = v + 2 w (u x v) + 2 u x (u x v)`` with ``q = [w, u]``, which
    broadcasts and avoids building matrices (see :func:`rotate_parts`).
    """
    q = np.asarray(q, dtype=np.float64)
    v = np.asarray(v, dtype=np.float64)
    out = np.empty(np.broadcast_shapes(q.shape[:-1], v.shape[:-1]) + (3,))
    out[..., 0], out[..., 1], out[..., 2] = rotate_parts(
        (q[..., 0], q[..., 1], q[..., 2], q[..., 3]), (v[..., 0], v[..., 1], v[..., 2])
    )
    return out


def rotate_parts(q: tuple, v: tuple) -> tuple:
    """:func:`rotate` on components: ``q = (w, x, y, z)``, ``v = (x, y, z)``, floats or arrays.

    The companion of :func:`qmul_parts` for quaternions held as separate
    component planes.
    """
    w, ux, uy, uz = q
    vx, vy, vz = v
    # t = 2 u x v; v' = v + w t + u x t (written out: np.cross costs more than the arithmetic)
    tx = 2.0 * (uy * vz - uz * vy)
    ty = 2.0 * (uz * vx - ux * vz)
    tz = 2.0 * (ux * vy - uy * vx)
    return (
        vx + w * tx + (uy * tz - uz * ty),
        vy + w * ty + (uz * tx - ux * tz),
        vz + w * tz + (ux * ty - uy * tx),
    )


def canonical(q: ArrayLike) -> Array:
    """Representative with ``w >= 0`` (``q`` and ``-q`` are the same rotation)."""
    q = np.asarray(q, dtype=np.float64)
    return np.where(q[..., :1] < 0.0, -q, q)


def slerp(q1: ArrayLike, q2: ArrayLike, u: ArrayLike) -> Array:
    """Spherical linear interpolation (Eq. 2.2), vectorised.

    ``slerp(q1, q2; u) = sin((1-u) theta)/sin(theta) q1 + sin(u theta)/sin(theta) q2``
    with ``cos(theta) = q1 . q2``.

    Hemisphere rule: when ``q1 . q2 < 0`` the second quaternion is negated
    first, so the path is the short way (at most half a turn) between the two
    orientations. The result is exactly ``q1`` at ``u = 0`` and exactly ``q2``
    (or ``-q2`` under the hemisphere rule) at ``u = 1``; for nearly equal
    inputs (``theta < 1e-6``) it falls back to a normalised linear blend.

    Parameters
    ----------
    q1, q2 : array, shape ``(..., 4)``
        Unit quaternions.
    u : float or array, shape ``(...)``
        Interpolation parameter, usually in ``[0, 1]``.

    Returns
    -------
    ndarray, shape: the broadcast of ``q1``, ``q2`` and ``u[..., None]``.
    """
    q1 = np.asarray(q1, dtype=np.float64)
    q2 = np.asarray(q2, dtype=np.float64)
    u = np.asarray(u, dtype=np.float64)[..., None]
    dot = np.sum(q1 * q2, axis=-1, keepdims=True)
    q2 = np.where(dot < 0.0, -q2, q2)
    dot = np.abs(dot)
    dot = np.clip(dot, -1.0, 1.0)
    theta = np.arccos(dot)
    sin_t = np.sin(theta)
    small = theta < 1e-6
    safe = np.where(small, 1.0, sin_t)
    w1 = np.where(small, 1.0 - u, np.sin((1.0 - u) * theta) / safe)
    w2 = np.where(small, u, np.sin(u * theta) / safe)
    out = w1 * q1 + w2 * q2
    out = np.where(small, out / np.linalg.norm(out, axis=-1, keepdims=True), out)
    # exact at the ends
    out = np.where(u == 0.0, np.broadcast_to(q1, out.shape), out)
    out = np.where(u == 1.0, np.broadcast_to(q2, out.shape), out)
    return out


def exp_map(rotvec: ArrayLike) -> Array:
    """Quaternion ``exp(r / 2)`` of rotation vectors ``r`` ``(..., 3)`` (angle = ``|r|``).

    Keeps angles beyond pi: a vector of length ``2 pi`` gives ``-1``, a full
    turn. Stable at zero.
    """
    r = np.asarray(rotvec, dtype=np.float64)
    theta = np.linalg.norm(r, axis=-1, keepdims=True)
    half = theta / 2.0
    # sin(half)/theta, with the series near zero
    small = theta < 1e-8
    k = np.where(small, 0.5 - theta**2 / 48.0, np.sin(half) / np.where(small, 1.0, theta))
    return np.concatenate([np.cos(half), k * r], axis=-1)


def as_angle_axis(q: ArrayLike) -> tuple[Array, Array]:
    """Angle in ``[0, 2 pi)`` and unit axis of unit quaternions.

    The sign of ``q`` is kept (``-q`` gives ``2 pi - angle`` about the same
    axis). For the identity the axis is ``(1, 0, 0)`` by convention.

    Returns
    -------
    angle : ndarray, shape ``(...)``
    axis : ndarray, shape ``(..., 3)``
    """
    q = np.asarray(q, dtype=np.float64)
    v = q[..., 1:]
    s = np.linalg.norm(v, axis=-1)
    angle = 2.0 * np.arctan2(s, q[..., 0])
    safe = np.where(s < _EPS, 1.0, s)
    ax = np.where((s < _EPS)[..., None], np.array([1.0, 0.0, 0.0]), v / safe[..., None])
    return angle, ax


def as_rotvec(q: ArrayLike) -> Array:
    """Rotation vectors ``(..., 3)`` of the short way (angle in ``[0, pi]``)."""
    angle, ax = as_angle_axis(canonical(q))
    return angle[..., None] * ax


def from_rotvec(r: ArrayLike) -> Array:
    """Quaternions from rotation vectors; an alias of :func:`exp_map`."""
    return exp_map(r)


def as_matrix(q: ArrayLike) -> Array:
    """Rotation matrices ``(..., 3, 3)`` of unit quaternions ``(..., 4)``."""
    q = np.asarray(q, dtype=np.float64)
    w, x, y, z = q[..., 0], q[..., 1], q[..., 2], q[..., 3]
    return np.stack(
        [
            np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)], -1),
            np.stack([2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)], -1),
            np.stack([2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], -1),
        ],
        -2,
    )


def from_matrix(m: ArrayLike) -> Array:
    """Unit quaternions (``w >= 0``) of rotation matrices ``(..., 3, 3)``."""
    m = np.asarray(m, dtype=np.float64)
    shape = m.shape[:-2]
    flat = m.reshape(-1, 3, 3)
    if flat.shape[0] == 0:
        return np.zeros(shape + (4,))
    q = Rotation.from_matrix(flat).as_quat(scalar_first=True)
    return canonical(q).reshape(shape + (4,))


def to_scipy(q: ArrayLike) -> Rotation:
    """A scipy ``Rotation`` (one object for the whole batch)."""
    q = np.asarray(q, dtype=np.float64)
    return Rotation.from_quat(q.reshape(-1, 4) if q.ndim > 2 else q, scalar_first=True)


def from_scipy(r: Rotation) -> Array:
    """Scalar-first quaternions from a scipy ``Rotation``."""
    return np.asarray(r.as_quat(scalar_first=True), dtype=np.float64)


def angle_between(q1: ArrayLike, q2: ArrayLike) -> Array:
    """Geodesic angle in ``[0, pi]`` between orientations (radians).

    ``2 acos(|q1 . q2|)``, computed with ``atan2`` for accuracy near 0 and pi.
    """
    d = qmul(conjugate(q1), q2)
    return 2.0 * np.arctan2(np.linalg.norm(d[..., 1:], axis=-1), np.abs(d[..., 0]))
