"""Pins for the checks' tolerances and branches that a mutation run found unguarded.

Each test fails on the named single-point mutant: the symbolic fallback's relative tolerance,
the NaN/inf axis branch of the angle-axis comparison, the inclusive matrix tolerance, the slack
at the ends of the Euler angle ranges, and the error size of right-but-out-of-range angles.
"""

from __future__ import annotations

import numpy as np
import pytest
import sympy as sp

import rotations
from autograder.checks import CheckFailed, check_euler_from_matrix, check_symbolic_equal
from autograder.checks._core import judge_array
from autograder.checks.cases import Case
from autograder.checks.compare import (
    ANGLE_RANGE_SLACK,
    MATRIX_ATOL,
    axis_angle_rotation_error,
    euler_range_problems,
)


def test_symbolic_fallback_tolerance_is_relative_to_the_expected_size(capsys):
    # sympy cannot prove sqrt(a**2) == Abs(a) for an a without assumptions; the numeric
    # fallback must, at points where |expected| > 1 too (mutant: 1 - abs(e) < 0 fails it)
    a = sp.Symbol("a")
    check_symbolic_equal(sp.sqrt(a**2), sp.Abs(a), name="r")
    assert "r: correct" in capsys.readouterr().out
    with pytest.raises(CheckFailed):
        check_symbolic_equal(sp.sqrt(a**2) + 1e-6 * a**2, sp.Abs(a), name="r")


@pytest.mark.parametrize("axis", [[np.nan, 0.0, 1.0], [np.inf, 0.0, 0.0], [0.0, -np.inf, 1.0]])
def test_a_nan_or_infinite_axis_is_never_close_to_anything(axis):
    R = rotations.matrix_from_axis_angle([0.0, 0.0, 1.0], 0.3)
    assert axis_angle_rotation_error(np.array(axis), 0.3, R) == float("inf")
    assert axis_angle_rotation_error(np.array([0.0, 0.0, 1.0]), np.nan, R) == float("inf")


def test_the_matrix_tolerance_is_inclusive():
    case = Case("theta = 0", (0.0,), kind="special")
    expected = np.eye(3)
    at = expected.copy()
    at[0, 1] = MATRIX_ATOL  # an entry where the expected value is exactly 0: error == atol
    assert judge_array(at, expected, case) is None
    beyond = expected.copy()
    beyond[0, 1] = 2 * MATRIX_ATOL
    assert judge_array(beyond, expected, case) is not None


@pytest.mark.parametrize("axes", ["zyx", "zyz"])
def test_the_angle_ranges_have_exactly_their_slack(axes):
    inside = ANGLE_RANGE_SLACK / 2
    outside = 2 * ANGLE_RANGE_SLACK
    middle = 0.3 if axes == "zyx" else 1.0
    assert euler_range_problems(np.array([np.pi + inside, middle, 0.1]), axes) == []
    assert euler_range_problems(np.array([-np.pi - inside, middle, 0.1]), axes) == []
    assert euler_range_problems(np.array([np.pi + outside, middle, 0.1]), axes)
    assert euler_range_problems(np.array([0.1, middle, -np.pi - outside]), axes)
    low, high = (-np.pi / 2, np.pi / 2) if axes == "zyx" else (0.0, np.pi)
    assert euler_range_problems(np.array([0.1, low - inside, 0.1]), axes) == []
    assert euler_range_problems(np.array([0.1, high + inside, 0.1]), axes) == []
    assert euler_range_problems(np.array([0.1, low - outside, 0.1]), axes)
    assert euler_range_problems(np.array([0.1, high + outside, 0.1]), axes)


def test_right_angles_out_of_range_near_lock_are_told_as_a_range_problem():
    """Angles that rebuild R but leave the range only near gimbal lock: the message must be
    the range, never "precision loss" (which a non-zero recorded error would trigger)."""

    def out_of_range_near_lock(R):
        angles = rotations.euler_from_matrix(R, "zyx", "fixed")
        if abs(abs(angles[1]) - np.pi / 2) < 1e-4:
            angles = angles + np.array([2 * np.pi, 0.0, 0.0])
        return angles

    with pytest.raises(CheckFailed) as info:
        check_euler_from_matrix(out_of_range_near_lock, "zyx", "fixed")
    text = str(info.value)
    assert "out of range" in text and "add or subtract 2 pi" in text
    assert "precision loss" not in text
