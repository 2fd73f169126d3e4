"""Peaks of a 1-D signal with at least a given prominence, in numpy.

This is :func:`scipy.signal.find_peaks` with only its ``prominence`` argument
(the same peaks, the same order), written here because ``import scipy.signal``
pulls in ``scipy.stats``, ``scipy.interpolate`` and ``scipy.ndimage``: about a
third of ``motive classify salute``'s CPU time (``scripts/bench_startup.py
--cpu``), for one function. ``tests/test_recognition_peaks.py`` checks it
against scipy's on random signals with plateaus, ties and NaNs (a NaN is a
wall, as in scipy: no comparison with it holds).

The definitions are scipy's:

* a *peak* is a sample, or the middle ``(left + right) // 2`` of a flat run of
  equal samples, whose neighbours on both sides are lower; the first and last
  samples are never peaks;
* its *prominence* is its height above the higher of its two *bases*, each
  the lowest sample between the peak and the nearest strictly higher sample on
  that side (or the end of the signal).

For ``T`` samples and ``P`` peaks, the nearest higher samples and the bases
are found for all peaks at once: for a short signal by one ``(P, T)``
comparison (few numpy calls), for a long one by binary lifting over a sparse
table of range maxima and range-minimum queries over another (``O((T + P)
log T)`` time and ``O(T log T)`` memory). Neither loops over samples.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

Array = NDArray[np.float64]


def local_maxima(x: Array) -> NDArray[np.int64]:
    """Indices ``(P,)`` of the peaks of ``x`` ``(T,)``: samples (or middles of flat runs) higher than both neighbours."""
    x = np.asarray(x, dtype=np.float64)
    if x.size < 3:
        return np.zeros(0, dtype=np.int64)
    # runs of equal samples: start indices, and each run's value
    start = np.flatnonzero(np.concatenate([[True], x[1:] != x[:-1]]))
    end = np.concatenate([start[1:], [x.size]]) - 1
    v = x[start]
    inner = np.zeros(v.size, dtype=bool)
    inner[1:-1] = (v[1:-1] > v[:-2]) & (v[1:-1] > v[2:])
    return ((start[inner] + end[inner]) // 2).astype(np.int64)


def _sparse_tables(x: Array) -> tuple[list[Array], list[Array]]:
    """``hi[k][i] = max(x[i : i + 2**k])`` and ``lo[k][i] = min(...)`` for ``i <= T - 2**k``."""
    hi, lo = [x], [x]
    k = 1
    while 2 * k <= x.size:
        hi.append(np.maximum(hi[-1][:-k], hi[-1][k:]))
        lo.append(np.minimum(lo[-1][:-k], lo[-1][k:]))
        k *= 2
    return hi, lo


def _range_min(lo: list[Array], a: NDArray[np.int64], b: NDArray[np.int64]) -> Array:
    """``min(x[a : b + 1])`` for each pair (``a <= b``), from the minimum table ``lo``."""
    n = b - a + 1
    k = np.floor(np.log2(n)).astype(np.int64)
    out = np.empty(a.size)
    for level in np.unique(k):  # (at most log2 T levels)
        m = k == level
        t = lo[int(level)]
        out[m] = np.minimum(t[a[m]], t[b[m] - (1 << int(level)) + 1])
    return out


#: Above this many peak-sample pairs, :func:`prominences` searches by sparse tables; at or below it, by one
#: ``(P, T)`` comparison, which is fewer numpy calls -- the common case, a stretch of a few hundred samples.
BROADCAST_CELLS = 1 << 14


def prominences(x: Array, peaks: NDArray[np.int64]) -> Array:
    """The prominence ``(P,)`` of each peak ``peaks`` ``(P,)`` of ``x`` ``(T,)`` (``scipy.signal.peak_prominences``
    with no window)."""
    x = np.asarray(x, dtype=np.float64)
    peaks = np.asarray(peaks, dtype=np.int64)
    if peaks.size == 0:
        return np.zeros(0)
    if peaks.size * x.size <= BROADCAST_CELLS:
        return _prominences_broadcast(x, peaks)
    return _prominences_tables(x, peaks)


def _prominences_broadcast(x: Array, peaks: NDArray[np.int64]) -> Array:
    """:func:`prominences` by comparing every sample with every peak: ``O(P T)`` time and memory."""
    v = x[peaks]
    j = np.arange(x.size)
    p = peaks[:, None]
    higher = ~(x <= v[:, None])                                        # (P, T); a NaN stops a search too
    left = np.where(higher & (j < p), j, -1).max(axis=1)               # nearest higher sample on each side
    right = np.where(higher & (j > p), j, x.size).min(axis=1)          # (-1 and T: none, the signal's end)
    inside = (j > left[:, None]) & (j < right[:, None])
    xs = np.broadcast_to(x, higher.shape)
    left_min = np.where(inside & (j <= p), xs, np.inf).min(axis=1)     # the bases
    right_min = np.where(inside & (j >= p), xs, np.inf).min(axis=1)
    return v - np.maximum(left_min, right_min)


def _prominences_tables(x: Array, peaks: NDArray[np.int64]) -> Array:
    """:func:`prominences` by binary lifting over sparse tables: ``O((T + P) log T)``."""
    hi, lo = _sparse_tables(x)
    v = x[peaks]
    # left: the smallest ``left`` with every sample of x[left:peak] <= v (the nearest higher one is left - 1)
    left = peaks.copy()
    right = peaks + 1  # right: one past the largest ``r`` with every sample of x[peak:r] <= v
    for k in range(len(hi) - 1, -1, -1):
        step = 1 << k
        t = hi[k]
        can = left - step >= 0
        ok = can.copy()
        ok[can] = t[left[can] - step] <= v[can]
        left[ok] -= step
        can = right + step <= x.size
        ok = can.copy()
        ok[can] = t[right[can]] <= v[can]
        right[ok] += step
    base = np.maximum(_range_min(lo, left, peaks), _range_min(lo, peaks, right - 1))
    return v - base


def find_peaks(x: Array, prominence: float) -> NDArray[np.int64]:
    """Indices ``(P,)``, ascending, of the peaks of ``x`` ``(T,)`` whose prominence is at least ``prominence``
    (``scipy.signal.find_peaks(x, prominence=prominence)[0]``)."""
    x = np.asarray(x, dtype=np.float64)
    peaks = local_maxima(x)
    return peaks[prominences(x, peaks) >= prominence]
