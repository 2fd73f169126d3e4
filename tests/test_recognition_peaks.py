"""motive.recognition.peaks is scipy.signal.find_peaks(x, prominence=p): the same peaks, on any signal."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.signal import find_peaks as scipy_find_peaks
from scipy.signal import peak_prominences

from motive.recognition import peaks as peaks_module
from motive.recognition.peaks import find_peaks, local_maxima, prominences

# small integers make plateaus and ties between peaks and bases common
signals = st.lists(st.integers(-4, 4), min_size=0, max_size=60).map(lambda v: np.asarray(v, dtype=np.float64))


def _both_searches(cells: int):
    mp = pytest.MonkeyPatch()
    mp.setattr(peaks_module, "BROADCAST_CELLS", cells)
    return mp


@pytest.mark.parametrize("cells", [0, 1 << 40], ids=["sparse-tables", "broadcast"])
@settings(max_examples=300, deadline=None)
@given(x=signals, p=st.sampled_from([0.0, 0.5, 1.0, 2.0, 3.5, 8.0]), nans=st.lists(st.integers(0, 59), max_size=3))
def test_same_peaks_as_scipy_on_integer_signals(cells: int, x: np.ndarray, p: float, nans: list[int]) -> None:
    """Both searches, on signals with plateaus, ties and (a lost sample) NaNs."""
    x = x.copy()
    x[[i for i in nans if i < x.size]] = np.nan
    want = scipy_find_peaks(x, prominence=p)[0] if x.size else np.zeros(0, dtype=np.int64)
    mp = _both_searches(cells)
    try:
        np.testing.assert_array_equal(find_peaks(x, p), want)
    finally:
        mp.undo()


@pytest.mark.parametrize("cells", [0, 1 << 40], ids=["sparse-tables", "broadcast"])
@settings(max_examples=100, deadline=None)
@given(seed=st.integers(0, 2**31 - 1), n=st.integers(3, 3000))
def test_same_peaks_and_prominences_as_scipy_on_noisy_swings(cells: int, seed: int, n: int) -> None:
    """Both of prominences' searches (forced by the size limit between them) give scipy's figures exactly."""
    mp = _both_searches(cells)
    try:
        _check_noisy_swing(seed, n)
    finally:
        mp.undo()


def _check_noisy_swing(seed: int, n: int) -> None:
    rng = np.random.default_rng(seed)
    t = np.linspace(0.0, 10.0, n)
    x = np.sin(rng.uniform(0.5, 6.0) * t) * rng.uniform(1, 40) + rng.normal(0, rng.uniform(0, 5), n)
    x = np.round(x, int(rng.integers(0, 3)))  # rounding: plateaus, as a quantised sensor gives
    peaks = local_maxima(x)
    np.testing.assert_array_equal(peaks, scipy_find_peaks(x)[0])
    if peaks.size:
        np.testing.assert_allclose(prominences(x, peaks), peak_prominences(x, peaks)[0], rtol=0, atol=0)
    for p in (0.0, 1.0, 5.0, 20.0):
        np.testing.assert_array_equal(find_peaks(x, p), scipy_find_peaks(x, prominence=p)[0])


def test_edges_and_plateaus() -> None:
    # a plateau in the middle is one peak at its middle; a rise to the end is no peak; a run at the start neither
    x = np.array([3.0, 3.0, 1.0, 2.0, 5.0, 5.0, 5.0, 5.0, 2.0, 4.0, 6.0])
    np.testing.assert_array_equal(local_maxima(x), [5])
    # its prominence: the bases are 1 on the left and 2 on the right (before the 6 > 5 at the end); the higher, 2
    np.testing.assert_array_equal(prominences(x, local_maxima(x)), [3.0])
    assert find_peaks(x, 3.0).tolist() == [5]
    assert find_peaks(x, 3.5).size == 0
    assert find_peaks(np.array([1.0, 2.0]), 0.0).size == 0


def test_classify_does_not_import_scipy_signal(tmp_path) -> None:
    """Start-up: scipy.signal (which imports scipy.stats, interpolate, ndimage) is not needed to classify."""
    code = ("import sys; from motive.cli import main; rc = main(['classify', 'salute']); "
            "print(rc, *(m in sys.modules for m in ('scipy.signal', 'scipy.stats', 'motive.mocap')))")
    env = {"XDG_DATA_HOME": str(tmp_path), "HOME": str(tmp_path), "PATH": "/usr/bin:/bin"}
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, check=True).stdout
    assert "salute" in out and out.strip().splitlines()[-1] == "0 False False False", out
