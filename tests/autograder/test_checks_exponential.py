"""Unit tests of the exponential-coordinate checks (skew, exp, log on SO(3))."""

import numpy as np
import pytest

import rotations
from autograder.checks import check_exp_so3, check_log_so3, check_skew


def failure(check, *args, **kwargs) -> str:
    with pytest.raises(AssertionError) as info:
        check(*args, **kwargs)
    return str(info.value)


@pytest.mark.parametrize("hidden", [False, True])
def test_reference_passes(hidden, capsys):
    check_skew(rotations.skew, hidden=hidden, batch=True)
    check_exp_so3(rotations.exp_so3, hidden=hidden, batch=True)
    check_log_so3(rotations.log_so3, hidden=hidden, batch=True)
    assert capsys.readouterr().out.count("cases passed") == 3


def test_skew_sign():
    assert "-[w] (the transpose)" in failure(check_skew, lambda w: -rotations.skew(w))


def test_exp_nan_at_zero():
    def divides(w):
        w = np.asarray(w, dtype=float)
        t = np.linalg.norm(w)
        K = rotations.skew(w / t)
        return np.eye(3) + np.sin(t) * K + (1 - np.cos(t)) * K @ K

    msg = failure(check_exp_so3, divides)
    assert "w = axis * angle, axis = [0, 0, 1], angle = 0" in msg and "NaN" in msg


def test_exp_with_w_instead_of_the_unit_axis():
    def no_unit(w):
        w = np.asarray(w, dtype=float)
        t = np.linalg.norm(w)
        K = rotations.skew(w)
        return np.eye(3) + np.sin(t) * K + (1 - np.cos(t)) * K @ K

    assert "unit axis w_hat = w / |w|" in failure(check_exp_so3, no_unit)


def test_log_returns_the_matrix_or_the_axis():
    msg = failure(check_log_so3, lambda R: rotations.skew(rotations.log_so3(R)))
    assert "matrix logarithm [w]" in msg and "VECTOR" in msg
    msg = failure(check_log_so3, lambda R: rotations.axis_angle_from_matrix(R)[0])
    assert "you returned the unit axis w_hat" in msg


def test_log_inverse_and_range():
    assert "inverse rotation (-w)" in failure(check_log_so3, lambda R: -rotations.log_so3(R))

    def long_way(R):
        w = rotations.log_so3(R)
        t = np.linalg.norm(w)
        return w if t == 0 else w * (1 - 2 * np.pi / t)

    assert "|w| <= pi" in failure(check_log_so3, long_way)
    check_log_so3(long_way, check_ranges=False)
