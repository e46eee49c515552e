"""Unit tests of the assignment-00 checks: the reference passes, each mistake gets ITS message."""

import math
import traceback
import warnings

import numpy as np
import pytest

import rotations
from autograder.checks import (
    CheckFailed,
    check_compose,
    check_compose_answer,
    check_is_rotation_matrix,
    check_rot_x,
    check_rot_y,
    check_rot_z,
)


def failure(check, *args, **kwargs) -> str:
    """The message of the AssertionError the check raises (the test fails if it passes)."""
    with pytest.raises(AssertionError) as info:
        check(*args, **kwargs)
    return str(info.value)


def textbook_rot_x(theta):
    c, s = np.cos(theta), np.sin(theta)
    return np.array([[1.0, 0, 0], [0, c, -s], [0, s, c]])


def stub(*args, **kwargs):
    raise NotImplementedError()


# ------------------------------------------------------------------------- correct functions
@pytest.mark.parametrize(
    "check, ref",
    [
        (check_rot_x, rotations.rot_x),
        (check_rot_y, rotations.rot_y),
        (check_rot_z, rotations.rot_z),
    ],
)
@pytest.mark.parametrize("hidden", [False, True])
@pytest.mark.parametrize("batch", [False, True])
def test_reference_passes(check, ref, hidden, batch, capsys):
    assert check(ref, hidden=hidden, batch=batch) is None
    out = capsys.readouterr()
    assert out.out.count("\n") == 1 and "cases passed" in out.out
    assert out.err == ""


def test_textbook_solution_passes_single_angles(capsys):
    check_rot_x(textbook_rot_x)
    check_rot_x(textbook_rot_x, hidden=True)
    assert "rot_x: " in capsys.readouterr().out


def test_stub_says_not_implemented():
    for check in (check_rot_x, check_rot_y, check_rot_z, check_is_rotation_matrix):
        assert "not implemented yet" in failure(check, stub)
    assert "not implemented yet" in failure(check_compose, stub)


# ------------------------------------------------------------------------------- the mistakes
def test_transposed_matrix_is_diagnosed():
    msg = failure(check_rot_x, lambda t: rotations.rot_x(t).T)
    assert "TRANSPOSE" in msg and "inverse rotation" in msg
    assert "Input: theta = " in msg and "Your function returned:" in msg and "Expected:" in msg
    assert "R_x(theta) = [[1, 0, 0], [0, cos, -sin], [0, sin, cos]]" in msg


def test_classic_rot_y_sign_mistake_is_transpose_with_the_hint():
    def rot_y_like_x_and_z(t):  # the -sin above the diagonal, as in R_x and R_z
        c, s = np.cos(t), np.sin(t)
        return np.array([[c, 0, -s], [0, 1, 0], [s, 0, c]])

    msg = failure(check_rot_y, rot_y_like_x_and_z)
    assert "TRANSPOSE" in msg and "row 0" in msg


def test_degrees_both_ways():
    assert "read as DEGREES" in failure(check_rot_z, lambda t: rotations.rot_z(np.radians(t)))
    assert "converted to DEGREES" in failure(check_rot_z, lambda t: rotations.rot_z(np.degrees(t)))


def test_wrong_axis_is_named():
    assert "rotates about the y axis" in failure(check_rot_x, rotations.rot_y)
    assert "rotates about the x axis" in failure(check_rot_z, rotations.rot_x)
    assert "transpose of R_z(theta)" in failure(check_rot_y, lambda t: rotations.rot_z(t).T)


def test_lists_tuples_and_np_matrix_are_judged_by_their_values(capsys):
    check_rot_x(lambda t: textbook_rot_x(t).tolist())
    check_rot_x(lambda t: tuple(map(tuple, textbook_rot_x(t))))
    check_rot_x(lambda t: np.asmatrix(textbook_rot_x(t)))
    assert capsys.readouterr().out.count("cases passed") == 3
    assert "wrong values" in failure(check_rot_x, lambda t: (textbook_rot_x(t).T).tolist())


def test_float32_fails_with_its_diagnosis():
    msg = failure(check_rot_x, lambda t: textbook_rot_x(t).astype(np.float32))
    assert "float32" in msg and "use float64" in msg


def test_missing_return():
    assert "forget the `return` statement" in failure(check_rot_x, lambda t: None)


def test_wrong_shape():
    msg = failure(check_rot_x, lambda t: textbook_rot_x(t).ravel())
    assert "shape (9,)" in msg and "expected shape (3, 3)" in msg and "reshape" in msg


def test_reflection_and_non_orthogonal_output():
    def reflected(t):
        c, s = np.cos(t), np.sin(t)
        return np.array([[1.0, 0, 0], [0, c, -s], [0, -s, -c]])

    def not_orthogonal(t):
        c, s = np.cos(t), np.sin(t)
        return np.array([[1.0, 0, 0], [0, c, -s], [0, s, s]])

    assert "determinant -1" in failure(check_rot_x, reflected)
    assert "not a rotation matrix" in failure(check_rot_x, not_orthogonal)


def test_not_vectorised_when_batches_are_asked_for():
    def scalar_only(t):
        return np.array([[np.cos(t), -np.sin(t), 0], [np.sin(t), np.cos(t), 0], [0, 0, 1]])

    msg = failure(check_rot_z, scalar_only, batch=True)
    assert "not vectorised" in msg and "batch" in msg
    scalar_only(0.3)  # and it is right for one angle:
    check_rot_z(scalar_only)


def test_math_cos_on_a_batch_gets_the_element_wise_hint():
    def with_math(t):
        c, s = math.cos(t), math.sin(t)
        return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1.0]])

    msg = failure(check_rot_z, with_math, batch=True)
    assert "element-wise" in msg and "not vectorised" in msg


def test_batch_with_wrong_axis_order():
    def stacked_last(t):
        t = np.asarray(t, dtype=float)
        c, s, z, o = np.cos(t), np.sin(t), np.zeros_like(t), np.ones_like(t)
        return np.array([[c, -s, z], [s, c, z], [z, z, o]])  # (3, 3, n) for a batch

    msg = failure(check_rot_z, stacked_last, batch=True)
    assert "shape (3, 3, 5)" in msg and "wrong order" in msg


def test_exception_names_input_and_error():
    def raises(t):
        if t == 0:
            raise ValueError("I do not like zero")
        return rotations.rot_x(t)

    msg = failure(check_rot_x, raises)
    assert "rot_x(theta = 0) raised ValueError: I do not like zero" in msg


def test_nan_output():
    msg = failure(check_rot_x, lambda t: textbook_rot_x(t) * (np.sin(t) / np.sin(t)))
    assert "NaN" in msg


def test_passing_a_value_instead_of_the_function():
    msg = failure(check_rot_x, rotations.rot_x(0.1))
    assert "expected a function" in msg


def test_traceback_is_short_and_without_context():
    with pytest.raises(CheckFailed) as info:
        check_rot_x(lambda t: rotations.rot_x(t).T)
    frames = traceback.extract_tb(info.value.__traceback__)
    assert len(frames) == 2  # this test's call and the learner-facing wrapper
    assert info.value.__cause__ is None and info.value.__suppress_context__
    assert isinstance(info.value, AssertionError)


# -------------------------------------------------------------- warnings never cost points
def test_warnings_and_stderr_of_a_correct_function_are_captured(capfd):
    import os
    import sys

    def noisy(theta):
        warnings.warn("student warning", UserWarning, stacklevel=1)
        np.float64(1.0) / np.float64(0.0)  # a numpy RuntimeWarning
        print("debug print")
        print("to stderr", file=sys.stderr)
        os.write(2, b"fd-level stderr\n")
        return rotations.rot_x(theta)

    with warnings.catch_warnings():
        warnings.simplefilter("error")  # a warning escaping the capture would raise here
        check_rot_x(noisy)
    out = capfd.readouterr()
    assert out.err == ""
    assert out.out.strip().startswith("rot_x: 13 cases passed")
    assert "cost no points" in out.out and "debug print" not in out.out


# ------------------------------------------------------------------------ is_rotation_matrix
def textbook_is_rotation(R, tol=1e-6):
    R = np.asarray(R, dtype=float)
    return bool(np.max(np.abs(R.T @ R - np.eye(3))) <= tol and np.linalg.det(R) > 0)


@pytest.mark.parametrize("hidden", [False, True])
def test_is_rotation_matrix_correct(hidden, capsys):
    check_is_rotation_matrix(rotations.is_rotation_matrix, hidden=hidden, batch=True)
    check_is_rotation_matrix(textbook_is_rotation, hidden=hidden)
    assert capsys.readouterr().out.count("cases passed") == 2


def test_is_rotation_matrix_without_determinant():
    msg = failure(
        check_is_rotation_matrix, lambda R, tol=1e-6: bool(np.abs(R.T @ R - np.eye(3)).max() <= tol)
    )
    assert "det = -1" in msg and "reflection" in msg


def test_is_rotation_matrix_exact_comparison():
    msg = failure(
        check_is_rotation_matrix,
        lambda R, tol=1e-6: bool(np.all(R.T @ R == np.eye(3)) and np.linalg.det(R) > 0),
    )
    assert "tolerance" in msg and "instead of ==" in msg


def test_is_rotation_matrix_ignoring_tol():
    msg = failure(check_is_rotation_matrix, lambda R, tol=1e-6: textbook_is_rotation(R))
    assert "ignores its `tol` argument" in msg


def test_is_rotation_matrix_only_column_norms():
    def norms_only(R, tol=1e-6):
        R = np.asarray(R)
        return bool(np.all(np.abs(np.linalg.norm(R, axis=0) - 1) <= tol) and np.linalg.det(R) > 0)

    assert "ALL entries" in failure(check_is_rotation_matrix, norms_only)


def test_is_rotation_matrix_returns_the_elementwise_matrix():
    msg = failure(check_is_rotation_matrix, lambda R, tol=1e-6: np.abs(R.T @ R - np.eye(3)) <= tol)
    assert "shape (3, 3)" in msg and "np.all" in msg


def test_is_rotation_matrix_returns_a_number():
    msg = failure(
        check_is_rotation_matrix, lambda R, tol=1e-6: float(np.abs(R.T @ R - np.eye(3)).max())
    )
    assert "expected True or False" in msg


def test_is_rotation_matrix_batch_not_vectorised():
    msg = failure(check_is_rotation_matrix, textbook_is_rotation, batch=True)
    assert "batch" in msg


# ---------------------------------------------------------------------------- composition
def test_compose_correct_both_frames(capsys):
    check_compose(
        lambda a, b: rotations.rot_z(a) @ rotations.rot_x(b),
        name="compose_zx",
        batch=True,
        hidden=True,
    )
    check_compose(
        lambda a, b: rotations.rot_x(b) @ rotations.rot_y(a), first="y", second="x", frame="fixed"
    )
    out = capsys.readouterr().out
    assert "compose_zx: " in out and "compose: " in out


def test_compose_frame_swapped():
    msg = failure(
        check_compose, lambda a, b: rotations.rot_x(b) @ rotations.rot_z(a), name="compose_zx"
    )
    assert "fixed versus moving frame swapped" in msg and "R = R_z(a) R_x(b)" in msg


def test_compose_angles_swapped_and_elementwise_product():
    assert "swapped the two angles" in failure(
        check_compose, lambda a, b: rotations.rot_z(b) @ rotations.rot_x(a)
    )
    assert "element-wise multiplication" in failure(
        check_compose, lambda a, b: rotations.rot_z(a) * rotations.rot_x(b)
    )


def test_compose_with_transposed_factors():
    msg = failure(check_compose, lambda a, b: rotations.rot_z(a).T @ rotations.rot_x(b).T)
    assert "both factors are transposed" in msg


# ------------------------------------------------------------------------ numeric question
A, B = np.radians(90), np.radians(30)


def test_compose_answer_right(capsys):
    y_B = (rotations.rot_z(A) @ rotations.rot_x(B))[:, 1]
    check_compose_answer(y_B, A, B, column=1, name="y_B")
    check_compose_answer(y_B.tolist(), A, B, column=1, name="y_B")  # a list is fine here
    assert capsys.readouterr().out == "y_B: correct\ny_B: correct\n"


def test_compose_answer_mistakes_and_expected_not_revealed():
    R = rotations.rot_z(A) @ rotations.rot_x(B)
    msg = failure(check_compose_answer, R[1, :], A, B, column=1, name="y_B")
    assert "row 1" in msg and "COLUMNS" in msg
    msg = failure(
        check_compose_answer,
        (rotations.rot_x(B) @ rotations.rot_z(A))[:, 1],
        A,
        B,
        column=1,
        name="y_B",
    )
    assert "fixed versus moving" in msg
    msg = failure(check_compose_answer, np.round(R[:, 1], 3), A, B, column=1, name="y_B")
    assert "rounded numbers" in msg
    for text in (f"{v:.6f}" for v in R[:, 1] if abs(v) > 0.1):
        assert text not in msg  # the expected vector is the answer: never shown
    assert "not answered yet" in failure(check_compose_answer, None, A, B, column=1)
