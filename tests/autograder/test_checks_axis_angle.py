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
    assert "Input: R = I" in msg and "NaN" in msg
    assert "singular" in msg and "R + I = 2 k k^T" in msg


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
        check_axis_angle_from_matrix, lambda R: rotations.log_so3(R))


def test_matrix_from_axis_angle_mistakes():
    assert "TRANSPOSE" in failure(check_matrix_from_axis_angle,
                                  lambda k, t: rotations.matrix_from_axis_angle(k, t).T)
    assert "DEGREES" in failure(check_matrix_from_axis_angle,
                                lambda k, t: rotations.matrix_from_axis_angle(k, np.radians(t)))

    def unsquared(k, t):  # [a] where the formula has [a]^2
        K = rotations.skew(k)
        return np.eye(3) + np.sin(t) * K + (1 - np.cos(t)) * K

    assert "not a rotation matrix" in failure(check_matrix_from_axis_angle, unsquared)
