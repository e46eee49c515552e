"""Bad input: every public function of the reference package (rotation matrices, quaternions,
angle-axis, Rodrigues) raises a ValueError that names the function, says what was wrong and what
was expected. The checks live in rotations._validation; these tests go through the public API.
"""

import re

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from rotations._validation import ROTATION_TOL, as_rotation_matrix
from rotations.axis_angle import axis_angle_from_matrix, matrix_from_axis_angle
from rotations.quaternion import (
    axis_angle_from_quaternion,
    matrix_from_quaternion,
    quaternion_conjugate,
    quaternion_from_axis_angle,
    quaternion_from_matrix,
    quaternion_multiply,
    slerp,
)
from rotations.rodrigues import rodrigues
from rotations.rotation_matrix import is_rotation_matrix, rot_x, rot_y, rot_z

Q = [0.0, 0.0, 0.0, 1.0]
V = [1.0, 2.0, 3.0]

MATRIX_FUNCTIONS = [quaternion_from_matrix, axis_angle_from_matrix]
# every function with a (..., 4) quaternion argument: (name, call with that argument)
QUATERNION_ARGS = [
    ("matrix_from_quaternion", "q", lambda q: matrix_from_quaternion(q)),
    ("axis_angle_from_quaternion", "q", lambda q: axis_angle_from_quaternion(q)),
    ("quaternion_multiply", "p", lambda q: quaternion_multiply(q, Q)),
    ("quaternion_multiply", "q", lambda q: quaternion_multiply(Q, q)),
    ("quaternion_conjugate", "q", lambda q: quaternion_conjugate(q)),
    ("slerp", "q0", lambda q: slerp(q, Q, 0.5)),
    ("slerp", "q1", lambda q: slerp(Q, q, 0.5)),
]
# every function with a (..., 3) vector argument
VECTOR_ARGS = [
    ("quaternion_from_axis_angle", "axis", lambda a: quaternion_from_axis_angle(a, 0.1)),
    ("matrix_from_axis_angle", "axis", lambda a: matrix_from_axis_angle(a, 0.1)),
    ("rodrigues", "v", lambda a: rodrigues(a, V, 0.1)),
    ("rodrigues", "k", lambda a: rodrigues(V, a, 0.1)),
]
# every scalar/array angle-like argument
ANGLE_ARGS = [
    ("rot_x", "theta", rot_x),
    ("rot_y", "theta", rot_y),
    ("rot_z", "theta", rot_z),
    ("quaternion_from_axis_angle", "angle", lambda t: quaternion_from_axis_angle(V, t)),
    ("matrix_from_axis_angle", "angle", lambda t: matrix_from_axis_angle(V, t)),
    ("rodrigues", "theta", lambda t: rodrigues(V, V, t)),
    ("slerp", "t", lambda t: slerp(Q, Q, t)),
]


def raises(func_name, *fragments):
    """pytest.raises(ValueError) whose message starts with the function name and has fragments."""
    pattern = "^" + re.escape(func_name + ":") + "".join(f"(?=.*{re.escape(f)})" for f in fragments)
    return pytest.raises(ValueError, match=re.compile(pattern, re.DOTALL))


# ----------------------------------------------------------------------------- wrong shape


@pytest.mark.parametrize("func", MATRIX_FUNCTIONS + [is_rotation_matrix])
@pytest.mark.parametrize("shape", [(3,), (4, 4), (3, 4), (2, 3), (5, 2, 3)])
def test_matrix_wrong_shape_names_expected(func, shape):
    with raises(func.__name__, "R must have shape (..., 3, 3)", f"got shape {shape}"):
        func(np.zeros(shape))


@pytest.mark.parametrize(("func_name", "arg", "call"), QUATERNION_ARGS)
@pytest.mark.parametrize("shape", [(3,), (), (2, 3), (4, 3)])
def test_quaternion_wrong_shape_names_expected(func_name, arg, call, shape):
    with raises(func_name, f"{arg} must have shape (..., 4)", f"got shape {shape}"):
        call(np.ones(shape))


@pytest.mark.parametrize(("func_name", "arg", "call"), VECTOR_ARGS)
@pytest.mark.parametrize("shape", [(4,), (), (3, 2)])
def test_vector_wrong_shape_names_expected(func_name, arg, call, shape):
    with raises(func_name, f"{arg} must have shape (..., 3)", f"got shape {shape}"):
        call(np.ones(shape))


def test_scalar_first_input_is_checked_before_reordering():
    with raises("matrix_from_quaternion", "q must have shape (..., 4)", "got shape (3,)"):
        matrix_from_quaternion([1.0, 0.0, 0.0], scalar_first=True)


@pytest.mark.parametrize(
    ("func_name", "call", "listed"),
    [
        (
            "quaternion_multiply",
            lambda: quaternion_multiply(np.ones((2, 4)), np.ones((3, 4))),
            "p (2,), q (3,)",
        ),
        (
            "slerp",
            lambda: slerp(np.ones((2, 4)), np.ones((2, 4)), np.zeros(3)),
            "q0 (2,), q1 (2,), t (3,)",
        ),
        (
            "quaternion_from_axis_angle",
            lambda: quaternion_from_axis_angle(np.ones((2, 3)), [1, 2, 3]),
            "axis (2,), angle (3,)",
        ),
        (
            "matrix_from_axis_angle",
            lambda: matrix_from_axis_angle(np.ones((4, 3)), np.ones((2, 3))),
            "axis (4,), angle (2, 3)",
        ),
        (
            "rodrigues",
            lambda: rodrigues(np.ones((2, 3)), np.ones((5, 3)), 0.1),
            "v (2,), k (5,), theta ()",
        ),
    ],
)
def test_incompatible_batches_name_the_shapes(func_name, call, listed):
    with raises(func_name, f"the batch shapes of {listed} do not broadcast", "expected"):
        call()


# ------------------------------------------------------------------------ NaN, inf, non-numeric


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_nan_and_inf_everywhere(bad):
    R = np.eye(3)
    R[1, 2] = bad
    for func in MATRIX_FUNCTIONS + [is_rotation_matrix]:
        with raises(
            func.__name__,
            "R contains NaN or inf",
            "first at index (1, 2)",
            "expected finite numbers",
        ):
            func(R)
    q = np.array([Q, Q])
    q[1, 3] = bad
    for func_name, arg, call in QUATERNION_ARGS:
        with raises(func_name, f"{arg} contains NaN or inf", "first at index (1, 3)"):
            call(q)
    for func_name, arg, call in VECTOR_ARGS:
        with raises(func_name, f"{arg} contains NaN or inf", "first at index (0,)"):
            call([bad, 1.0, 1.0])
    for func_name, arg, call in ANGLE_ARGS:
        with raises(func_name, f"{arg} contains NaN or inf", "1 entries"):
            call(bad)
        with raises(func_name, f"{arg} contains NaN or inf", "first at index (2,)"):
            call([0.0, 1.0, bad])


@pytest.mark.parametrize(
    "junk",
    [
        "abc",
        [1.0, "x", 2.0],
        {"a": 1},
        object(),
        None,
        [1.0, None, 2.0],
        [[1.0, 2.0], [3.0]],
        1 + 2j,
    ],
)
def test_non_numeric_input(junk):
    for func_name, arg, call in ANGLE_ARGS:
        with raises(func_name, f"{arg} must be numeric", "got"):
            call(junk)
    for func_name, arg, call in VECTOR_ARGS + QUATERNION_ARGS:
        with raises(func_name, f"{arg} must be numeric"):
            call(junk)
    for func in MATRIX_FUNCTIONS + [is_rotation_matrix]:
        with raises(func.__name__, "R must be numeric"):
            func(junk)


def test_ragged_lists_are_non_numeric():
    with raises("matrix_from_quaternion", "q must be numeric"):
        matrix_from_quaternion([[0, 0, 0, 1], [0, 0, 1]])


# ----------------------------------------------------------------------------- not a rotation


@pytest.mark.parametrize("func", MATRIX_FUNCTIONS)
def test_not_a_rotation_says_by_how_much(func):
    R = Rotation.random(4, random_state=0).as_matrix()
    R[2] *= 1.5  # R^T R = 2.25 I: off by 1.25
    with raises(
        func.__name__,
        "R is not a rotation matrix",
        "max |R^T R - I| = 1.25",
        "(worst at batch index (2,))",
        f"expected at most {ROTATION_TOL:g}",
    ):
        func(R)
    with raises(func.__name__, "max |R^T R - I| = 3", "expected at most"):
        func(2 * np.eye(3))
    with raises(func.__name__, "not a rotation matrix", "max |R^T R - I| = 1"):
        func(np.zeros((3, 3)))


@pytest.mark.parametrize("func", MATRIX_FUNCTIONS)
def test_small_deviation_is_accepted_large_is_not(func):
    R = Rotation.random(random_state=1).as_matrix()
    func(R + 1e-8)  # rounding-noise level: accepted
    with raises(func.__name__, "not a rotation matrix", "max |R^T R - I| = "):
        func(R + 1e-4)


@pytest.mark.parametrize("func", MATRIX_FUNCTIONS)
def test_reflection_det_minus_one(func):
    R = Rotation.random(3, random_state=2).as_matrix()
    R[1] = R[1] @ np.diag([1.0, 1.0, -1.0])
    with raises(func.__name__, "det = -1", "(1 matrices)", "reflection", "expected det = +1"):
        func(R)
    with raises(func.__name__, "det = -1"):
        func(-np.eye(3))


def test_is_rotation_matrix_answers_false_instead_of_raising():
    assert not is_rotation_matrix(-np.eye(3))
    assert not is_rotation_matrix(2 * np.eye(3))
    np.testing.assert_array_equal(is_rotation_matrix([np.eye(3), -np.eye(3)]), [True, False])


def test_message_names_the_called_function():
    with raises("axis_angle_from_matrix", "R is not a rotation matrix"):
        axis_angle_from_matrix(np.ones((3, 3)))
    with raises("some_function", "M is not a rotation matrix"):
        as_rotation_matrix(np.ones((3, 3)), "some_function", name="M")


# ----------------------------------------------------------------------- zero axis / quaternion


@pytest.mark.parametrize(("func_name", "arg", "call"), [a for a in VECTOR_ARGS if a[1] != "v"])
def test_zero_axis(func_name, arg, call):
    with raises(func_name, f"{arg} has zero norm", "rotation axis needs a non-zero"):
        call([0, 0, 0])
    with raises(func_name, f"{arg} has zero norm"):
        call([[1.0, 0.0, 0.0], [0.0, 0.0, 0.0]])


def test_zero_vector_v_is_fine():
    np.testing.assert_array_equal(rodrigues([0, 0, 0], V, 1.0), [0, 0, 0])


@pytest.mark.parametrize(
    ("func_name", "arg", "call"),
    [
        a
        for a in QUATERNION_ARGS
        if a[0] in ("matrix_from_quaternion", "axis_angle_from_quaternion", "slerp")
    ],
)
def test_zero_quaternion(func_name, arg, call):
    with raises(func_name, f"{arg} has zero norm", "rotation quaternion needs a non-zero"):
        call([0, 0, 0, 0])
    with raises(func_name, f"{arg} has zero norm"):
        call([Q, [0.0, 0.0, 0.0, 0.0]])


def test_zero_quaternion_is_fine_where_no_rotation_is_meant():
    # the product and the conjugate are algebra, not rotations: zero is a valid quaternion there
    np.testing.assert_array_equal(quaternion_multiply([0, 0, 0, 0], Q), [0, 0, 0, 0])
    np.testing.assert_array_equal(quaternion_conjugate([0, 0, 0, 0]), [0, 0, 0, 0])


def test_zero_quaternion_deep_in_a_large_batch():
    q = np.tile(Q, (20000, 1))
    q[17000] = 0.0  # in the third block of the blockwise kernel
    with raises("matrix_from_quaternion", "q has zero norm"):
        matrix_from_quaternion(q)
