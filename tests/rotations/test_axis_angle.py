"""Angle-axis: Rodrigues' matrix and its inverse, against scipy and on the singular families.

Tolerances (absolute): matrices vs scipy 2e-15, round trips 1e-15 (matrix) and 4e-15 (angle,
axis * angle). Near angle 0 the axis is compared as axis * angle; near and at pi the axis is
compared up to sign (a and -a are both right at exactly pi).
"""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays
from scipy.spatial.transform import Rotation

from rotations.axis_angle import axis_angle_from_matrix, matrix_from_axis_angle

ATOL = 1e-15
axes = arrays(np.float64, 3, elements=st.floats(-1, 1)).filter(lambda a: np.linalg.norm(a) > 0.1)


def random_axes(n, seed=0):
    a = np.random.default_rng(seed).normal(size=(n, 3))
    return a / np.linalg.norm(a, axis=-1, keepdims=True)


def same_axis_up_to_sign(axis, expected):
    sign = np.where(np.sum(axis * expected, axis=-1) < 0, -1.0, 1.0)
    return axis * sign[..., None]


@given(axis=axes, angle=st.floats(-3 * np.pi, 3 * np.pi))
def test_matrix_from_axis_angle_matches_scipy(axis, angle):
    unit = axis / np.linalg.norm(axis)
    expected = Rotation.from_rotvec(unit * angle).as_matrix()
    np.testing.assert_allclose(matrix_from_axis_angle(axis, angle), expected, rtol=0, atol=2 * ATOL)


def test_matrix_from_axis_angle_right_handed():
    # quarter turn about z sends x to y; a transposed [a] term would send it to -y
    R = matrix_from_axis_angle([0, 0, 1], np.pi / 2)
    np.testing.assert_allclose(R @ [1, 0, 0], [0, 1, 0], atol=ATOL)
    R = matrix_from_axis_angle([1, 1, 1], 2 * np.pi / 3)  # cycles x -> y -> z
    np.testing.assert_allclose(R, [[0, 0, 1], [1, 0, 0], [0, 1, 0]], atol=2 * ATOL)


def test_matrix_from_axis_angle_small_angles_keep_relative_precision():
    a = random_axes(10, seed=1)
    angles = np.logspace(-15, -5, 10)
    R = matrix_from_axis_angle(a, angles)
    # off-diagonal = a_z sin(angle) + O(angle^2): relative, not absolute, accuracy
    np.testing.assert_allclose(R[:, 1, 0] - R[:, 0, 1], 2 * a[:, 2] * np.sin(angles), rtol=1e-14)
    # second order: (r12 + r21)/2 = (1 - cos) a_x a_y to ~1e-16 * angle (1 - cos(angle) computed
    # by subtraction would be off by ~1e-16 absolute)
    angles = np.logspace(-6, -3, 10)
    R = matrix_from_axis_angle(a, angles)
    sym = 0.5 * (R[:, 0, 1] + R[:, 1, 0])
    error = np.abs(sym - 2 * np.sin(angles / 2) ** 2 * a[:, 0] * a[:, 1])
    assert np.all(error <= 2e-16 * angles), error / angles
    np.testing.assert_array_equal(matrix_from_axis_angle([3, 0, 4], 0.0), np.eye(3))


@pytest.mark.parametrize("shape", [(), (5,), (2, 3)])
def test_shapes_and_broadcasting(shape):
    rng = np.random.default_rng(2)
    axis = rng.normal(size=shape + (3,))
    angle = rng.uniform(-np.pi, np.pi, shape)
    R = matrix_from_axis_angle(axis, angle)
    assert R.shape == shape + (3, 3)
    unit = axis / np.linalg.norm(axis, axis=-1, keepdims=True)
    expected = Rotation.from_rotvec((unit * angle[..., None]).reshape(-1, 3)).as_matrix()
    np.testing.assert_allclose(R, expected.reshape(shape + (3, 3)), rtol=0, atol=2 * ATOL)
    a, t = axis_angle_from_matrix(R)
    assert a.shape == shape + (3,) and np.shape(t) == shape
    np.testing.assert_allclose(matrix_from_axis_angle(a, t), R, rtol=0, atol=2 * ATOL)
    assert matrix_from_axis_angle([1, 0, 0], np.zeros((4, 2))).shape == (4, 2, 3, 3)
    assert matrix_from_axis_angle(random_axes(4), 0.1).shape == (4, 3, 3)


def test_lists_and_ints():
    np.testing.assert_allclose(
        matrix_from_axis_angle([0, 0, 2], 1),
        matrix_from_axis_angle(np.array([0.0, 0.0, 1.0]), 1.0),
        rtol=0,
        atol=0,
    )
    a, t = axis_angle_from_matrix([[1, 0, 0], [0, 0, -1], [0, 1, 0]])  # quarter turn about x
    np.testing.assert_allclose(a, [1, 0, 0], atol=ATOL)
    assert t == pytest.approx(np.pi / 2, abs=ATOL)


@given(axis=axes, angle=st.floats(0, np.pi))
def test_axis_angle_round_trip(axis, angle):
    unit = axis / np.linalg.norm(axis)
    a, t = axis_angle_from_matrix(matrix_from_axis_angle(axis, angle))
    assert 0 <= t <= np.pi
    assert t == pytest.approx(angle, abs=4 * ATOL)
    np.testing.assert_allclose(np.linalg.norm(a), 1.0, atol=ATOL)
    if angle > np.pi - 1e-7:
        a = same_axis_up_to_sign(a, unit)
    np.testing.assert_allclose(a * t, unit * angle, rtol=0, atol=8 * ATOL)


def test_axis_angle_from_matrix_matches_scipy():
    R = Rotation.random(2000, random_state=5)
    a, t = axis_angle_from_matrix(R.as_matrix())
    np.testing.assert_allclose(a * t[:, None], R.as_rotvec(), rtol=0, atol=4 * ATOL)
    assert np.all((t >= 0) & (t <= np.pi))


def test_angles_beyond_pi_come_back_in_range():
    a = np.array([0.0, 0.6, 0.8])
    for angle, (axis_sign, expected) in {
        np.pi + 0.5: (-1, np.pi - 0.5),
        -0.3: (-1, 0.3),
        2 * np.pi + 0.2: (1, 0.2),
    }.items():
        axis, t = axis_angle_from_matrix(matrix_from_axis_angle(a, angle))
        assert t == pytest.approx(expected, abs=4 * ATOL)
        np.testing.assert_allclose(axis, axis_sign * a, atol=4 * ATOL)


@pytest.mark.parametrize("delta", [-1e-4, -1e-8, -1e-10, 0.0, 1e-10, 1e-8, 1e-4])
def test_near_and_at_pi(delta):
    a = random_axes(100, seed=6)
    R = Rotation.from_rotvec(a * (np.pi + delta)).as_matrix()
    axis, t = axis_angle_from_matrix(R)
    np.testing.assert_allclose(t, np.pi - abs(delta), rtol=0, atol=4 * ATOL)
    expected_axis = a if delta <= 0 else -a
    np.testing.assert_allclose(
        same_axis_up_to_sign(axis, expected_axis) if delta == 0 else axis,
        expected_axis,
        rtol=0,
        atol=4 * ATOL,
    )
    np.testing.assert_allclose(matrix_from_axis_angle(axis, t), R, rtol=0, atol=2 * ATOL)


def test_exactly_pi_built_as_2aaT_minus_I():
    a = random_axes(200, seed=7)
    R = 2.0 * a[:, :, None] * a[:, None, :] - np.eye(3)
    axis, t = axis_angle_from_matrix(R)
    np.testing.assert_allclose(t, np.pi, rtol=0, atol=4 * ATOL)
    np.testing.assert_allclose(same_axis_up_to_sign(axis, a), a, rtol=0, atol=2 * ATOL)
    # documented choice at an exact half turn: first non-zero component positive
    axis, t = axis_angle_from_matrix(np.diag([-1.0, 1.0, -1.0]))
    np.testing.assert_array_equal(axis, [0.0, 1.0, 0.0])
    assert t == np.pi


@pytest.mark.parametrize("angle", [1e-12, 1e-10, 1e-8, 1e-6, 1e-4])
def test_near_zero(angle):
    a = random_axes(100, seed=8)
    R = Rotation.from_rotvec(a * angle).as_matrix()
    axis, t = axis_angle_from_matrix(R)
    np.testing.assert_allclose(t, angle, rtol=1e-13, atol=0)
    np.testing.assert_allclose(axis * t[:, None], a * angle, rtol=0, atol=ATOL * angle + 1e-18)
    # rounding noise of 1e-16 in R: axis * angle stays accurate to about that (axis alone can't)
    noise = 1e-16 * np.random.default_rng(9).standard_normal(R.shape)
    axis, t = axis_angle_from_matrix(R + noise)
    np.testing.assert_allclose(axis * t[:, None], a * angle, rtol=0, atol=4 * ATOL)


def test_identity_returns_documented_axis():
    axis, t = axis_angle_from_matrix(np.eye(3))
    np.testing.assert_array_equal(axis, [1.0, 0.0, 0.0])
    assert t == 0.0
    axis, t = axis_angle_from_matrix(np.broadcast_to(np.eye(3), (2, 2, 3, 3)))
    np.testing.assert_array_equal(axis, np.broadcast_to([1.0, 0.0, 0.0], (2, 2, 3)))
    np.testing.assert_array_equal(t, np.zeros((2, 2)))


def test_the_notes_formula_fails_where_ours_does_not():
    """Backs the lecture's erratum: acos((tr - 1)/2) and (r32 - r23)/(2 sin) near 0 and pi."""
    a = np.array([2.0, -1.0, 2.0]) / 3.0
    for angle in (np.pi - 1e-9, 1e-9):
        R = Rotation.from_rotvec(a * angle).as_matrix()
        notes_angle = np.arccos(np.clip((np.trace(R) - 1) / 2, -1, 1))
        notes_axis = np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
        with np.errstate(divide="ignore", invalid="ignore"):  # at 1e-9 it divides by 0
            notes_axis /= 2 * np.sin(notes_angle)
        ours_axis, ours_angle = axis_angle_from_matrix(R)
        notes_error = np.nan_to_num(
            np.abs(np.r_[notes_angle - angle, notes_axis - a]).max(), nan=np.inf
        )  # NaN (0/0) counts as failure
        ours_error = max(abs(ours_angle - angle), np.abs(ours_axis - a).max())
        assert notes_error > 1e-9
        assert ours_error < 1e-15 / angle + 4 * ATOL
