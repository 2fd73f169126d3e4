"""motive.mocap.noise: a recording's jitter read off its own stillest stretches; scripts/sensor_noise.py."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from motive.mocap.noise import measurement_noise, residual_sd

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _scripts import load_script  # noqa: E402

DATA = Path(__file__).resolve().parents[2] / "shared" / "data"


@given(st.floats(0.001, 0.05), st.sampled_from([15.0, 30.0, 120.0]), st.integers(0, 2**32 - 1))
@settings(max_examples=40, deadline=None)
def test_white_jitter_on_a_smooth_movement_is_read_as_itself(sigma, rate, seed):
    """A point moving smoothly (a slow reach and a sway, over 8 s) with white jitter of ``sigma`` per
    coordinate: the estimate is the jitter's (the low quantile's own bias divided out), within the spread
    of a quantile over a few hundred windows, whatever the rate and the movement."""
    rng = np.random.default_rng(seed)
    t = np.arange(0.0, 8.0, 1.0 / rate)
    path = np.stack([0.3 * np.sin(0.4 * t), 0.2 * np.cos(0.3 * t), 0.05 * t], axis=1)
    got = residual_sd(path + rng.normal(0.0, sigma, path.shape), rate)
    assert 0.7 * sigma < got < 1.4 * sigma  # (3,000 seeds at 15 Hz, the widest: 0.83-1.23)


def test_a_still_or_smooth_point_has_no_jitter_and_a_gesture_all_along_is_an_upper_bound():
    t = np.arange(0.0, 6.0, 1.0 / 30)
    assert residual_sd(np.zeros((t.size, 3)), 30.0) == 0.0
    assert residual_sd(np.stack([t, t * t, np.sin(0.2 * t)], 1), 30.0) < 1e-4
    wave = 0.05 * np.sin(2 * np.pi * 2 * t)
    # waving throughout: no still window, the wave is counted (an upper bound) ...
    assert residual_sd(wave, 30.0) > 0.01
    # ... a rest before and after it is still, and says so
    assert residual_sd(np.where((t > 2) & (t < 4), wave, 0.0), 30.0) < 1e-9


def test_the_estimate_scales_with_the_jitter_and_ignores_an_offset():
    rng = np.random.default_rng(1)
    x = rng.normal(0.0, 0.01, (300, 1, 3))
    a = measurement_noise(x, 30.0)
    assert np.allclose(measurement_noise(3 * x + 7.0, 30.0), 3 * a, rtol=1e-9)


def test_bad_input_is_named():
    with pytest.raises(ValueError, match=r"shape \(T, J, 3\)"):
        measurement_noise(np.zeros((10, 3)), 30.0)
    with pytest.raises(ValueError, match="finite"):
        measurement_noise(np.full((10, 1, 3), np.nan), 30.0)
    with pytest.raises(ValueError, match="rate must be positive"):
        residual_sd(np.zeros(10), 0.0)
    assert residual_sd(np.zeros(3), 30.0) == 0.0  # shorter than a window: nothing to tell


def test_the_script_measures_the_simulated_sensor_in_proportion_to_its_jitter(capsys):
    """Without data the script still measures the simulated sensor; its hand-against-wrist jitter follows
    the jitter asked for."""
    sn = load_script("sensor_noise")
    rows = {j: np.median(np.array(sn.simulated(6, j, 30.0, 0)), axis=0) for j in (1.0, 0.5)}
    # the hand's 3 cm carry the wrist's 2.5: its own part, sqrt(3^2 - 2.5^2) = 1.66 cm, and the bone's
    # 3 % wobble (2.4 mm of an 8 cm bone)
    assert 0.015 < rows[1.0][4] < 0.021
    assert 0.45 < rows[0.5][4] / rows[1.0][4] < 0.7
    assert sn.main(["--data", "/nonexistent", "-n", "3", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    (name, figs), = out.items()
    assert name.startswith("simulated Kinect x1 at 30 Hz") and set(figs) >= {"hand-wrist", "hand tilt deg"}


@pytest.mark.skipif(not (DATA / "utkinect").is_dir(), reason="the UTKinect recordings are not in ../shared/data")
def test_a_real_depth_camera_jitters_less_than_the_simulated_one():
    """UTKinect's recordings stand still between actions: their hand jitters by millimetres against the
    wrist, several times less than the simulated sensor's (scripts/sensor_noise.py prints the table)."""
    sn = load_script("sensor_noise")
    real = np.median(np.array(next(v for k, v in sn.datasets(DATA, 10).items() if k.startswith("utkinect"))), axis=0)
    sim = np.median(np.array(sn.simulated(6, 1.0, 30.0, 0)), axis=0)
    assert real[4] < 0.005 and real[4] * 5 < sim[4]
