"""The questions of lecture 07 (course/07-rodrigues.ipynb) on Rodrigues' formula.

The number question on what the formula as written does with a non-unit axis, and the "check
yourself" questions: a vector turned by hand, and what rotating the three axes of a frame
gives. The exercises are checked in :mod:`autograder.checks.rodrigues`.
"""

from __future__ import annotations

import numpy as np

from . import short_answers
from ._core import learner_facing
from .answers import judge_choice, judge_number
from .rodrigues import _formula

__all__ = ["check_raw_axis_length", "check_rodrigues_by_hand", "check_rotated_axes"]


# ------------------------------------------------------------------------------- a question
@learner_facing
def check_raw_axis_length(answer, hidden: bool = False) -> None:
    """The number question: |v_rot| from the formula AS WRITTEN with k = (0, 0, 2) (not a unit
    vector), v = (1, 0, 1), theta = pi/2. The formula gives (0, 2, 4): sqrt(20), not |v|."""
    k, v = np.array([0.0, 0, 2]), np.array([1.0, 0, 1])
    expected = float(np.linalg.norm(_formula(v, k, np.pi / 2)))
    judge_number(
        answer,
        expected,
        "raw_axis_length",
        atol=1e-9,
        wrong=(
            (
                "that is |v| = sqrt 2: what a rotation (a unit k) would give. The question asks "
                "what the formula does with k = (0, 0, 2) as given, not normalised: compute v cos "
                "+ (k x v) sin + k (k . v)(1 - cos) with that k.",
                float(np.sqrt(2)),
            ),
            ("that is the squared length; the question asks for the length |v_rot|.", expected**2),
        ),
    )


# --------------------------------------------------------------------------------------------
# the "check yourself" questions of lecture 07 (course/07-rodrigues.ipynb)
# --------------------------------------------------------------------------------------------
@learner_facing
def check_rodrigues_by_hand(answer, hidden: bool = False) -> None:
    """v = (1, 2, 3) turned by 90 degrees about z: (-2, 1, 3)."""
    v, k = np.array([1.0, 2.0, 3.0]), np.array([0.0, 0.0, 1.0])
    in_radians_90 = v * np.cos(90) + np.cross(k, v) * np.sin(90) + k * (k @ v) * (1 - np.cos(90))
    judge_number(
        answer,
        [-2.0, 1.0, 3.0],
        "my_v_rot",
        wrong=short_answers.wrong(
            (
                "np.cos and np.sin take radians: np.cos(90) is the cosine of 90 rad. Here "
                "cos(90 degrees) = 0 and sin(90 degrees) = 1 (or use np.pi / 2).",
                in_radians_90,
            ),
            (
                "you dropped the parallel part k (k . v)(1 - cos theta) = (0, 0, 3): the component "
                "of v along the axis does not move.",
                [-2.0, 1.0, 0.0],
            ),
            (
                "this is the turn by -90 degrees: k x v = (0, 0, 1) x (1, 2, 3) = (-2, 1, 0), "
                "with a plus sign.",
                [2.0, -1.0, 3.0],
            ),
            (
                "you counted the parallel part twice: v cos(theta) is 0 here, and k (k . v) "
                "(1 - cos theta) = (0, 0, 3).",
                [-2.0, 1.0, 6.0],
            ),
        ),
    )


@learner_facing
def check_rotated_axes(answer, hidden: bool = False) -> None:
    """Rodrigues applied to x_hat, y_hat, z_hat of {A} gives the COLUMNS of A_B R."""
    judge_choice(
        answer,
        "a",
        {
            "a": "the columns of A_B R",
            "b": "the rows of A_B R",
            "c": "neither: Rodrigues' formula avoids the rotation matrix",
        },
        "my_choice",
        why=short_answers.why(
            {
                "b": "R e_i is the i-th COLUMN of R; the rows are the axes of {A} seen from {B} "
                "(the columns of R^T).",
                "c": "R e_i is the i-th column of R: rotating the three axes computes the whole "
                "matrix, column by column (that is the erratum of this lecture).",
            }
        ),
    )
