"""Unit tests of the angle-axis checks: equivalent answers pass, the notes' formula does not."""

import numpy as np
import pytest

import rotations
from autograder.checks import check_axis_angle_from_matrix, check_matrix_from_axis_angle


def failure(check, *args, **kwargs) -> str:
    with pytest.raises(AssertionError) as info:
        check(*args, **kwargs)
    return str(info.value)


def notes_formula(R):
    """The syllabus' section 5 as written: acos of the trace, divide by 2 sin(alpha)."""
    R = np.asarray(R)
    t = np.arccos((np.trace(R) - 1) / 2)
    v = np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
    return v / (2 * np.sin(t)), t


def notes_formula_with_special_cases(R):
    """The notes' formula plus the two singular angles handled: still acos near them."""
    R = np.asarray(R)
    t = np.arccos(np.clip((np.trace(R) - 1) / 2, -1, 1))
    if t < 1e-12:
        return np.array([1.0, 0, 0]), 0.0
    if np.pi - t < 1e-12:
        d = np.sqrt(np.clip((np.diag(R) + 1) / 2, 0, None))
        i = int(np.argmax(d))
        k = (R[:, i] + np.eye(3)[:, i]) / (2 * d[i])
        return k / np.linalg.norm(k), np.pi
    v = np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
    return v / (2 * np.sin(t)), t


@pytest.mark.parametrize("hidden", [False, True])
def test_reference_passes(hidden, capsys):
    check_axis_angle_from_matrix(rotations.axis_angle_from_matrix, hidden=hidden, batch=True)
    check_matrix_from_axis_angle(rotations.matrix_from_axis_angle, hidden=hidden, batch=True)
    assert capsys.readouterr().out.count("cases passed") == 2


def test_equivalent_pairs_pass_when_ranges_are_not_asked():
    def flipped(R):
        k, t = rotations.axis_angle_from_matrix(R)
        return -k, -t

    def wrapped(R):
        k, t = rotations.axis_angle_from_matrix(R)
        return k, t + 2 * np.pi

    for fn in (flipped, wrapped):
        check_axis_angle_from_matrix(fn, check_ranges=False)
        assert "outside [0, pi]" in failure(check_axis_angle_from_matrix, fn)


def test_notes_formula_fails_at_the_singular_angles():
    msg = failure(check_axis_angle_from_matrix, notes_formula)
    assert "R = I" in msg and "NaN" in msg
    assert "sin(alpha) = 0" in msg and "R + I = 2 k k^T" in msg


def test_acos_precision_loss_near_0_and_pi():
    msg = failure(check_axis_angle_from_matrix, notes_formula_with_special_cases)
    assert "precision loss near a singular angle" in msg and "atan2" in msg
    assert "tiny angle 1e-08" in msg


def test_inverse_degrees_and_unit_axis():
    def inverse(R):
        k, t = rotations.axis_angle_from_matrix(R)
        return -k, t

    assert "inverse rotation, R^T" in failure(check_axis_angle_from_matrix, inverse)

    def degrees(R):
        k, t = rotations.axis_angle_from_matrix(R)
        return k, np.degrees(t)

    assert "your angle is in degrees" in failure(check_axis_angle_from_matrix, degrees)

    def long_axis(R):
        k, t = rotations.axis_angle_from_matrix(R)
        return 2 * k, t

    assert "not a unit vector" in failure(check_axis_angle_from_matrix, long_axis)
    assert "expected a pair (axis, angle)" in failure(
        check_axis_angle_from_matrix, lambda R: rotations.log_so3(R)
    )


def test_matrix_from_axis_angle_mistakes():
    assert "TRANSPOSE" in failure(
        check_matrix_from_axis_angle, lambda k, t: rotations.matrix_from_axis_angle(k, t).T
    )
    assert "DEGREES" in failure(
        check_matrix_from_axis_angle,
        lambda k, t: rotations.matrix_from_axis_angle(k, np.radians(t)),
    )

    def unsquared(k, t):  # [a] where the formula has [a]^2
        K = rotations.skew(k)
        return np.eye(3) + np.sin(t) * K + (1 - np.cos(t)) * K

    assert "not a rotation matrix" in failure(check_matrix_from_axis_angle, unsquared)


# ------------------------------------------------ assignment 05: new cases, checks, diagnoses
from autograder.checks import check_equivalent_pairs, check_rotation_angle_between  # noqa: E402
from autograder.checks.cases_matrices import rounding_cases  # noqa: E402


def test_rounding_cases_leave_the_arccos_domain_but_are_rotations():
    for hidden in (False, True):
        above, below = (c.args[0] for c in rounding_cases("t", hidden))
        assert (np.trace(above) - 1) / 2 > 1 and (np.trace(below) - 1) / 2 < -1
        assert rotations.is_rotation_matrix(above) and rotations.is_rotation_matrix(below)


def test_arccos_without_clipping_is_named_with_its_input():
    def unclipped(R):  # the notes' formula with only the exact 0 and pi handled
        R = np.asarray(R)
        t = np.arccos((np.trace(R) - 1) / 2)  # NaN when rounding leaves [-1, 1]
        if t < 1e-12 or np.pi - t < 1e-12:
            return notes_formula_with_special_cases(R)
        v = np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
        return v / (2 * np.sin(t)), t

    msg = failure(check_axis_angle_from_matrix, unclipped)
    assert "np.arccos of a number slightly above 1" in msg and "at the input 'R = " in msg


def test_the_axis_sign_lost_at_pi_is_named():
    def diagonal_axis(R):
        k, t = rotations.axis_angle_from_matrix(R)
        if abs(t - np.pi) < 1e-12:
            return np.sqrt(np.clip((np.diag(R) + 1) / 2, 0, None)), t
        return k, t

    assert "relative signs" in failure(check_axis_angle_from_matrix, diagonal_axis)


def between(R1, R2):
    return rotations.axis_angle_from_matrix(np.asarray(R1).T @ R2)[1]


@pytest.mark.parametrize("hidden", [False, True])
def test_rotation_angle_between_passes_the_reference(hidden, capsys):
    check_rotation_angle_between(between, hidden=hidden)
    check_rotation_angle_between(lambda a, b: float(between(b, a)), hidden=hidden)  # symmetric
    assert capsys.readouterr().out.count("cases passed") == 2


@pytest.mark.parametrize(
    "mistake, words",
    [
        (lambda a, b: np.arccos((np.trace(a.T @ b) - 1) / 2), "slightly above 1"),
        (lambda a, b: np.arccos(np.clip((np.trace(a.T @ b) - 1) / 2, -1, 1)), "precision loss"),
        (lambda a, b: np.degrees(between(a, b)), "degrees"),
        (lambda a, b: between(a.T, b), "R1^T R2"),
        (lambda a, b: 2 * np.pi - between(a, b), "2 pi minus"),
        (lambda a, b: np.array([between(a, b)]), "one number"),
    ],
)
def test_rotation_angle_between_names_each_mistake(mistake, words):
    assert words in failure(check_rotation_angle_between, mistake)


def test_rotation_angle_between_stub_and_question():
    def stub(*args):
        raise NotImplementedError()

    assert "not implemented yet" in failure(check_rotation_angle_between, stub)
    check_equivalent_pairs("a")
    check_equivalent_pairs(" (A) ")
    assert "INVERSE" in failure(check_equivalent_pairs, "b")
    assert "2 pi, changes nothing" in failure(check_equivalent_pairs, "c")
    assert "UNIT" in failure(check_equivalent_pairs, "d")
    assert "not one of the options" in failure(check_equivalent_pairs, "e")
    assert "not answered yet" in failure(check_equivalent_pairs, None)
