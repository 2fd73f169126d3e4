"""Quaternion algebra: properties and cross-checks against scipy."""

import numpy as np
import pytest
from hypothesis import given, strategies as st
from hypothesis.extra.numpy import arrays
from scipy.spatial.transform import Rotation

from motive import rotation as R

finite = st.floats(-10, 10, allow_nan=False, allow_infinity=False)
unit_q = arrays(np.float64, 4, elements=st.floats(-1, 1, allow_nan=False)).filter(lambda q: np.linalg.norm(q) > 0.1).map(
    lambda q: q / np.linalg.norm(q)
)


def test_axis_normalises_and_rejects_bad_input():
    np.testing.assert_allclose(R.axis(0, 3, 4), [0, 0.6, 0.8])
    for bad in [(0, 0, 0), (np.nan, 1, 0), (np.inf, 0, 0)]:
        with pytest.raises(ValueError, match="axis"):
            R.axis(*bad)


def test_quat_matches_reference_formula():
    q = R.quat(0.7854, R.axis(-1, 0, 0))
    np.testing.assert_allclose(q, [np.cos(0.3927), -np.sin(0.3927), 0, 0])


def test_quat_vectorised_and_rejects_nonfinite_angle():
    q = R.quat(np.array([0.1, 0.2]), np.array([[1, 0, 0], [0, 1, 0]]))
    assert q.shape == (2, 4)
    with pytest.raises(ValueError):
        R.quat(np.nan, [1, 0, 0])


@given(unit_q, unit_q, unit_q)
def test_product_associative(a, b, c):
    np.testing.assert_allclose(R.qmul(R.qmul(a, b), c), R.qmul(a, R.qmul(b, c)), atol=1e-12)


@given(unit_q, unit_q)
def test_product_preserves_norm_and_matches_scipy(a, b):
    p = R.qmul(a, b)
    assert abs(np.linalg.norm(p) - 1) < 1e-12
    ref = (Rotation.from_quat(a, scalar_first=True) * Rotation.from_quat(b, scalar_first=True)).as_matrix()
    np.testing.assert_allclose(R.as_matrix(p), ref, atol=1e-12)


@given(unit_q, unit_q)
def test_slerp_exact_at_ends(a, b):
    np.testing.assert_array_equal(R.slerp(a, b, 0.0), a)
    end = R.slerp(a, b, 1.0)
    assert np.array_equal(end, b) or np.array_equal(end, -b)


@given(unit_q, unit_q, st.floats(0, 1))
def test_slerp_is_the_short_way_and_unit(a, b, u):
    q = R.slerp(a, b, u)
    assert abs(np.linalg.norm(q) - 1) < 1e-9
    total = R.angle_between(a, b)
    assert R.angle_between(a, q) <= total + 1e-7
    assert total <= np.pi + 1e-12


def test_slerp_stable_for_nearly_equal():
    a = R.quat(0.3, [0, 1, 0])
    b = R.quat(0.3 + 1e-10, [0, 1, 0])
    q = R.slerp(a, b, np.linspace(0, 1, 5))
    assert np.all(np.isfinite(q))
    np.testing.assert_allclose(np.linalg.norm(q, axis=-1), 1, atol=1e-12)


def test_slerp_broadcasts():
    a = R.identity((3,))
    b = R.quat(np.array([0.2, 0.4, 0.6]), np.array([[1.0, 0, 0]] * 3))
    u = np.linspace(0, 1, 7)[:, None]
    assert R.slerp(a, b, u).shape == (7, 3, 4)


@given(unit_q)
def test_conversions_round_trip(q):
    # q and -q are one rotation: compare by the geodesic angle
    assert R.angle_between(R.from_matrix(R.as_matrix(q)), q) < 1e-7
    assert R.angle_between(R.from_rotvec(R.as_rotvec(q)), q) < 1e-7
    assert R.angle_between(R.from_scipy(R.to_scipy(q)), q) < 1e-7
    assert R.from_matrix(R.as_matrix(q))[0] >= 0
    ang, ax = R.as_angle_axis(q)
    np.testing.assert_allclose(R.quat(ang, ax), q, atol=1e-9)


@given(unit_q, arrays(np.float64, 3, elements=finite))
def test_rotate_matches_matrix(q, v):
    np.testing.assert_allclose(R.rotate(q, v), R.as_matrix(q) @ v, atol=1e-9)


def test_exp_map_keeps_full_turns():
    np.testing.assert_allclose(R.exp_map([2 * np.pi, 0, 0]), [-1, 0, 0, 0], atol=1e-12)
    np.testing.assert_allclose(R.exp_map([0, 0, 0]), [1, 0, 0, 0])


def test_angle_between_is_geodesic():
    a = R.quat(0.2, [0, 0, 1])
    b = R.quat(1.1, [0, 0, 1])
    assert R.angle_between(a, b) == pytest.approx(0.9)
    assert R.angle_between(a, -a) == pytest.approx(0.0, abs=1e-12)


def test_check_quaternion_names_the_problem():
    with pytest.raises(ValueError, match="initial"):
        R.check_quaternion([1, 1, 0, 0], name="initial")
    with pytest.raises(ValueError, match="shape"):
        R.check_quaternion([1, 0, 0], name="q")
