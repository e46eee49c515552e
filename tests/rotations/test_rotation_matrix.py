"""Elementary rotations R_x, R_y, R_z and the SO(3) test, against scipy and by their geometry.

Tolerances: entries of the elementary matrices are cos/sin of the same float, so they agree with
scipy's to 2 ulps of 1 (4.5e-16); compositions of two to 1e-15.
"""

import importlib

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from rotations.rotation_matrix import is_rotation_matrix, rot_x, rot_y, rot_z

ELEMENTARY = {"x": rot_x, "y": rot_y, "z": rot_z}
angles = st.floats(-4 * np.pi, 4 * np.pi, allow_nan=False)
EX, EY, EZ = np.eye(3)


@pytest.mark.parametrize("axis", "xyz")
@given(theta=angles)
def test_elementary_matches_scipy(axis, theta):
    expected = Rotation.from_euler(axis, theta).as_matrix()
    np.testing.assert_allclose(ELEMENTARY[axis](theta), expected, rtol=0, atol=4.5e-16)


@pytest.mark.parametrize(
    ("rot", "source", "target"),
    [(rot_x, EY, EZ), (rot_y, EZ, EX), (rot_z, EX, EY)],
    ids=["x: y->z", "y: z->x", "z: x->y"],
)
def test_right_handed_quarter_turns(rot, source, target):
    # A transposed matrix (the classic sign slip, e.g. in R_y) would send source to -target.
    np.testing.assert_allclose(rot(np.pi / 2) @ source, target, atol=1e-16)


def test_explicit_entries_of_rot_y():
    c, s = np.cos(0.3), np.sin(0.3)
    np.testing.assert_array_equal(rot_y(0.3), [[c, 0, s], [0, 1, 0], [-s, 0, c]])


@pytest.mark.parametrize("axis", "xyz")
@given(a=angles, b=angles)
def test_angles_about_one_axis_add(axis, a, b):
    rot = ELEMENTARY[axis]
    np.testing.assert_allclose(rot(a) @ rot(b), rot(a + b), rtol=0, atol=1e-14)
    np.testing.assert_allclose(rot(-a), rot(a).T, rtol=0, atol=0)


@pytest.mark.parametrize("axis", "xyz")
@pytest.mark.parametrize("shape", [(), (5,), (2, 3)])
def test_batch_shapes(axis, shape):
    rng = np.random.default_rng(0)
    theta = rng.uniform(-np.pi, np.pi, shape)
    R = ELEMENTARY[axis](theta)
    assert R.shape == shape + (3, 3)
    assert R.dtype == np.float64
    expected = Rotation.from_euler(axis, theta.reshape(-1, 1)).as_matrix().reshape(shape + (3, 3))
    np.testing.assert_allclose(R, expected, rtol=0, atol=4.5e-16)
    assert np.all(is_rotation_matrix(R, tol=1e-15))


def test_plain_lists_ints_and_float32():
    np.testing.assert_array_equal(rot_z([0, 1]), rot_z(np.array([0.0, 1.0])))
    np.testing.assert_array_equal(rot_x(1), rot_x(1.0))
    t32 = np.float32(0.25)
    assert rot_y(t32).dtype == np.float64
    np.testing.assert_array_equal(rot_y(t32), rot_y(float(t32)))
    np.testing.assert_array_equal(rot_x(0), np.eye(3))


def test_is_rotation_matrix_true_for_rotations():
    R = Rotation.random(50, random_state=1).as_matrix()
    result = is_rotation_matrix(R)
    assert result.shape == (50,) and result.dtype == np.bool_ and result.all()
    single = is_rotation_matrix(np.eye(3))
    assert isinstance(single, np.bool_) and single
    assert is_rotation_matrix(np.eye(3).tolist())
    assert is_rotation_matrix(np.eye(3, dtype=int))
    assert is_rotation_matrix(R[0].astype(np.float32))  # float32 rounding ~6e-8 < 1e-6


def test_is_rotation_matrix_false_for_non_rotations():
    R = Rotation.random(random_state=2).as_matrix()
    reflection = R @ np.diag([1.0, 1.0, -1.0])  # orthogonal, det = -1
    assert not is_rotation_matrix(reflection)
    assert not is_rotation_matrix(-np.eye(3))
    assert not is_rotation_matrix(2 * R)
    assert not is_rotation_matrix(np.zeros((3, 3)))
    assert not is_rotation_matrix(R + 1e-4)


def test_is_rotation_matrix_tolerance():
    R = Rotation.random(random_state=3).as_matrix()
    E = np.zeros((3, 3))
    E[0, 1] = 1e-7  # changes R^T R by about 1e-7
    assert is_rotation_matrix(R + E)
    assert not is_rotation_matrix(R + E, tol=1e-9)
    assert is_rotation_matrix(R + 100 * E, tol=1e-4)
    assert not is_rotation_matrix(R + 100 * E)


def test_is_rotation_matrix_mixed_batch():
    R = Rotation.random(6, random_state=4).as_matrix().reshape(2, 3, 3, 3)
    R[0, 1] = -R[0, 1]
    R[1, 2] *= 1.01
    expected = np.array([[True, False, True], [True, True, False]])
    np.testing.assert_array_equal(is_rotation_matrix(R), expected)


def test_public_names_are_re_exported_by_the_package():
    import rotations

    for module in ("rotation_matrix", "quaternion", "axis_angle", "rodrigues"):
        mod = importlib.import_module(f"rotations.{module}")
        assert mod.__all__, module
        for name in mod.__all__:
            assert getattr(rotations, name) is getattr(mod, name), name
