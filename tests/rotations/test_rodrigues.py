"""Rodrigues' formula for rotating vectors, against scipy's Rotation.apply and the matrix form.

Tolerances: relative to |v|, 2e-15 against scipy and the matrix form (a few ulps per term).
"""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays
from scipy.spatial.transform import Rotation

from rotations.axis_angle import matrix_from_axis_angle
from rotations.rodrigues import rodrigues

RTOL = 2e-15
vectors = arrays(np.float64, 3, elements=st.floats(-10, 10))
axes = arrays(np.float64, 3, elements=st.floats(-1, 1)).filter(lambda a: np.linalg.norm(a) > 0.1)
angles = st.floats(-3 * np.pi, 3 * np.pi)


@given(v=vectors, k=axes, theta=angles)
def test_matches_scipy_and_matrix_form(v, k, theta):
    unit = k / np.linalg.norm(k)
    result = rodrigues(v, k, theta)
    scale = 2 * np.abs(v).max()  # >= |v|, and no underflow for tiny v (unlike the norm)
    expected = Rotation.from_rotvec(unit * theta).apply(v)
    np.testing.assert_allclose(result, expected, rtol=0, atol=RTOL * scale)
    np.testing.assert_allclose(
        result, matrix_from_axis_angle(k, theta) @ v, rtol=0, atol=RTOL * scale
    )


@given(v=vectors, k=axes, theta=angles)
def test_preserves_length_and_axial_component(v, k, theta):
    unit = k / np.linalg.norm(k)
    result = rodrigues(v, k, theta)
    scale = 2 * np.abs(v).max() or 1.0
    v, result = v / scale, result / scale  # compare at unit scale: no underflow in the norms
    assert abs(np.linalg.norm(result) - np.linalg.norm(v)) <= RTOL
    assert abs(result @ unit - v @ unit) <= RTOL


def test_right_handed_and_explicit():
    np.testing.assert_allclose(rodrigues([1, 0, 0], [0, 0, 1], np.pi / 2), [0, 1, 0], atol=1e-16)
    np.testing.assert_allclose(rodrigues([0, 1, 0], [1, 0, 0], np.pi / 2), [0, 0, 1], atol=1e-16)
    np.testing.assert_allclose(rodrigues([0, 0, 1], [0, 1, 0], np.pi / 2), [1, 0, 0], atol=1e-16)
    np.testing.assert_allclose(
        rodrigues([1, 0, 0], [1, 1, 1], 2 * np.pi / 3), [0, 1, 0], atol=1e-15
    )
    np.testing.assert_array_equal(rodrigues([1, 2, 3], [0, 0, 1], 0.0), [1, 2, 3])
    np.testing.assert_array_equal(rodrigues([0, 0, 0], [0, 0, 1], 1.0), [0, 0, 0])


def test_axis_is_normalised():
    v = np.array([0.3, -1.2, 2.0])
    k = np.array([1.0, 2.0, -2.0])
    np.testing.assert_allclose(
        rodrigues(v, 1e-3 * k, 0.7), rodrigues(v, k / 3, 0.7), rtol=0, atol=RTOL * np.linalg.norm(v)
    )
    np.testing.assert_allclose(
        rodrigues(v, 50 * k, 0.7), rodrigues(v, k / 3, 0.7), rtol=0, atol=RTOL * np.linalg.norm(v)
    )


@pytest.mark.parametrize("theta", [1e-15, 1e-10, 1e-6])
def test_small_angles_first_order_term_is_kept(theta):
    v = np.array([0.3, -1.2, 2.0])
    k = np.array([0.0, 0.6, 0.8])
    change = rodrigues(v, k, theta) - v
    np.testing.assert_allclose(
        change, theta * np.cross(k, v), rtol=max(1e-7, 4 * theta), atol=1e-16 * np.linalg.norm(v)
    )


def test_broadcasting():
    rng = np.random.default_rng(0)
    v = rng.normal(size=(5, 3))
    k = rng.normal(size=(4, 3))
    assert rodrigues(v, k[0], 0.3).shape == (5, 3)
    assert rodrigues(v[0], k[0], np.linspace(0, 1, 10)).shape == (10, 3)
    out = rodrigues(v[:, None], k[None], rng.uniform(-3, 3, (5, 4)))
    assert out.shape == (5, 4, 3)
    theta = rng.uniform(-3, 3, (2, 3))
    out = rodrigues(v[:2, None], k[None, :3], theta)
    for i in range(2):
        for j in range(3):
            np.testing.assert_allclose(
                out[i, j], rodrigues(v[i], k[j], theta[i, j]), rtol=0, atol=0
            )
    assert rodrigues([[1, 0, 0]] * 3, [0, 0, 1], [0, np.pi / 2, np.pi]).shape == (3, 3)


def test_lists_ints_float32():
    np.testing.assert_allclose(
        rodrigues([1, 0, 0], [0, 0, 1], 1),
        rodrigues(np.array([1.0, 0, 0]), np.array([0, 0, 1.0]), 1.0),
        rtol=0,
        atol=0,
    )
    v32 = np.array([1.0, 2.0, 3.0], dtype=np.float32)
    out = rodrigues(v32, np.float32([0, 1, 0]), np.float32(0.5))
    assert out.dtype == np.float64
    np.testing.assert_allclose(
        out, Rotation.from_rotvec([0, 0.5, 0]).apply(v32.astype(float)), rtol=0, atol=1e-7
    )
