"""How much a recording's points jitter, estimated from the recording itself.

A depth camera's joint points jitter by millimetres to centimetres; optical
capture and sampled symbolic movements hardly do. The jitter is read off the
recording's own stillest stretches: over half a second a limb at rest, or
moving smoothly, follows a quadratic in time closely (its acceleration
changes slowly), so what a least-squares quadratic leaves is the sensor's.
The windows where that residual is smallest are the stillest; a low quantile
of them (:data:`STILL_SHARE`), over the same quantile of white noise's own
spread from window to window, is the noise. A recording that moves every
moment (a clip that is all gesture) has no still window, and its figure is
an upper bound.

Everything is a few convolutions per channel (the window's residual sum of
squares from its projections on three orthonormal polynomials), never a loop
over windows.

>>> import numpy as np
>>> t = np.arange(0, 10, 1 / 30)
>>> still = np.zeros((t.size, 1, 3)) + np.random.default_rng(0).normal(0, 0.01, (t.size, 1, 3))
>>> round(float(measurement_noise(still, 30.0)[0]), 2)   # 1 cm of jitter, read as about 1 cm
0.01
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = ["WINDOW", "STILL_SHARE", "MIN_WINDOW", "residual_sd", "measurement_noise"]

Array = NDArray[np.float64]

#: Window of the quadratic fit, seconds: long enough to hold several frames of a 15 Hz sensor, short
#: enough that a hold between movements (a raised hand before it waves, the rest before a gesture) is one.
WINDOW = 0.5
#: Share of the windows taken as still: the quantile of the windows' residuals that is the noise (most
#: recordings rest or hold a pose for a fifth of their time or more).
STILL_SHARE = 0.2
#: Fewest samples a window holds (a quadratic has three parameters: at least two degrees of freedom left).
MIN_WINDOW = 5


def _kernels(n: int) -> Array:
    """Orthonormal polynomials of degree 0, 1 and 2 on ``n`` evenly spaced points, ``(3, n)``."""
    x = np.linspace(-1.0, 1.0, n)
    q, _ = np.linalg.qr(np.stack([np.ones(n), x, x * x], axis=1))
    return q.T


def residual_sd(signal: ArrayLike, rate: float, window: float = WINDOW, share: float = STILL_SHARE) -> float:
    """The noise standard deviation of ``signal`` ``(T, C)`` (or ``(T,)``), per channel, in its own units.

    Over every window of ``window`` seconds (at least :data:`MIN_WINDOW` samples at ``rate`` Hz), the
    residual of a least-squares quadratic in time gives a variance per channel (residual sum of squares
    over its degrees of freedom), averaged over the channels; the ``share`` quantile of those over the
    recording, over the same quantile of a still window's (a chi-square over its degrees of freedom, so
    that white noise reads as itself), square-rooted, is returned. ``0.0`` for a signal shorter than one
    window (nothing to tell jitter from movement by).
    """
    if not rate > 0:
        raise ValueError(f"rate must be positive (Hz), got {rate!r}")
    if not 0.0 <= share <= 1.0:
        raise ValueError(f"share must be in [0, 1], got {share!r}")
    x = np.asarray(signal, dtype=np.float64)
    if x.ndim == 1:
        x = x[:, None]
    if x.ndim != 2:
        raise ValueError(f"signal must have shape (T,) or (T, C), got {x.shape}")
    n = max(MIN_WINDOW, int(round(window * rate)))
    if x.shape[0] < n:
        return 0.0
    x = x - x.mean(axis=0)  # (a residual does not depend on an offset; this keeps the sums small)
    flip = _kernels(n)[:, ::-1]
    ones = np.ones(n)
    rss = np.zeros(x.shape[0] - n + 1)
    for xc in x.T:
        r = np.convolve(xc * xc, ones, mode="valid")
        for k in flip:
            r -= np.convolve(xc, k, mode="valid") ** 2
        rss += np.maximum(r, 0.0)
    dof = x.shape[1] * (n - 3)
    # a still window's variance is the noise's times a chi-square over its degrees of freedom: the
    # quantile taken is below the noise's variance by that distribution's own quantile, divided out
    from scipy.special import gammaincinv  # noqa: PLC0415 - (chi-square quantile: 2 * gammaincinv(k / 2, p))

    below = 2.0 * float(gammaincinv(dof / 2.0, share)) / dof if share > 0 else 1.0
    return float(np.sqrt(np.quantile(rss / dof, share) / max(below, 1e-12)))


def measurement_noise(positions: ArrayLike, rate: float, window: float = WINDOW,
                      share: float = STILL_SHARE) -> Array:
    """Each point's jitter, ``(J,)``, in the units of ``positions`` ``(T, J, 3)``: the standard deviation
    of one coordinate from frame to frame (:func:`residual_sd` of the point's three coordinates).

    For the jitter of one point against another (a hand against its wrist: what tilts the segment between
    them), pass their difference, ``positions[:, [hand]] - positions[:, [wrist]]``. Frames must be
    ``1 / rate`` apart (a keypoint file's points after :func:`~motive.mocap.read_keypoint_positions`).
    """
    p = np.asarray(positions, dtype=np.float64)
    if p.ndim != 3 or p.shape[2] != 3:
        raise ValueError(f"positions must have shape (T, J, 3), got {p.shape}")
    if not np.all(np.isfinite(p)):
        raise ValueError("positions must be finite (drop lost frames first, as the keypoint reader does)")
    return np.array([residual_sd(p[:, j], rate, window, share) for j in range(p.shape[1])])
