"""Interpolation functions: the reference's profiles, monotonicity, values."""

import numpy as np
import pytest
from hypothesis import given, strategies as st

from motive.timing import Ease, LINEAR, Table, combine_interp, ease, interp, interp_from_dict, linear

REFERENCE_PROFILES = [
    [10, 0, 0, -5, -5],
    [5, 5, 5, 0, -15],
    [1000, 0, 10000, 0, 0, -4000],
    [50000, -1000, -50000],
    [1, 0, 0],
    [100, 0, 100, 0],
]

U = np.linspace(0, 1, 2001)


def _check_interp(f):
    v = f(U)
    assert v[0] == 0.0 and v[-1] == 1.0
    assert np.all(np.diff(v) >= -1e-15), "not monotone"
    assert np.all((v >= 0) & (v <= 1))


@pytest.mark.parametrize("acc", REFERENCE_PROFILES)
def test_reference_profiles_are_valid(acc):
    _check_interp(interp(acc))


def test_shape_of_listing_3_1_profile():
    f = interp([10, 0, 0, -5, -5])
    d = f.derivative(np.array([0.1, 0.5, 0.95]))
    # speeds up, holds, slows to rest at the end
    assert d[1] > d[0] and d[2] < d[1]


def test_negative_velocity_held_at_zero():
    f = interp([50000, -1000, -50000])
    # the last third has zero velocity: the function is flat at 1
    np.testing.assert_allclose(f(np.linspace(2 / 3, 1, 10)), 1.0, atol=1e-12)


def test_linear_profile():
    np.testing.assert_allclose(interp([1, 0, 0])(U), U, atol=1e-12)


@pytest.mark.parametrize("acc", [[0, 0, 0], [-1, 0, 0], [], [1, np.nan]])
def test_no_motion_or_bad_values_rejected(acc):
    with pytest.raises(ValueError):
        interp(acc)


@given(st.lists(st.floats(-1e4, 1e4, allow_nan=False), min_size=1, max_size=12))
def test_any_profile_that_moves_is_monotone(acc):
    try:
        f = interp(acc)
    except ValueError:
        return  # never moves
    _check_interp(f)


@given(st.lists(st.floats(-100, 100, allow_nan=False), min_size=1, max_size=8), st.floats(0, 1))
def test_combined_stays_valid(acc, alpha):
    try:
        f = interp(acc)
    except ValueError:
        return
    _check_interp(combine_interp(f, ease("in"), alpha))


def test_values_compare_print_and_round_trip():
    fs = [interp([10, 0, 0, -5, -5]), linear(), ease("in_out"), ease("out"), combine_interp(interp([1, 0]), ease("in"), 0.3),
          Table((0.0, 0.5, 1.0), (0.0, 0.2, 1.0))]
    for f in fs:
        _check_interp(f)
        g = interp_from_dict(f.to_dict())
        assert g == f and hash(g) == hash(f)
        assert "lambda" not in repr(f)
    assert interp([10, 0, 0, -5, -5]) != interp([5, 5, 5, 0, -15])
    assert repr(interp([1, 0, 0])) == "interp([1.0, 0.0, 0.0])"


def test_combine_interp_is_the_weighted_average():
    f1, f2 = interp([10, 0, 0, -5, -5]), LINEAR
    np.testing.assert_allclose(combine_interp(f1, f2, 0.25)(U), 0.25 * f1(U) + 0.75 * U)
    with pytest.raises(ValueError, match="alpha"):
        combine_interp(f1, f2, 1.5)


def test_outside_unit_interval_holds():
    f = interp([10, 0, 0, -5, -5])
    np.testing.assert_array_equal(f(np.array([-1.0, 2.0])), [0.0, 1.0])


def test_bad_data_names_the_problem():
    with pytest.raises(ValueError, match="unknown interpolation kind"):
        interp_from_dict({"kind": "spline"})
    with pytest.raises(ValueError, match="accelerations"):
        interp_from_dict({"kind": "profile"})
    with pytest.raises(ValueError, match="shape"):
        Ease("sideways")
