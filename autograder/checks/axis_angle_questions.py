"""The questions of lecture 05 (course/05-axis-angle.ipynb) on the angle-axis representation.

``check_equivalent_pairs`` grades the choice question on which pairs (k, alpha) describe the
same rotation; the short answers are the angle read from the trace, the axis of a half turn and
the digits the notes' axis loses near alpha = 0. The exercises on angle-axis are checked in
:mod:`autograder.checks.axis_angle`.
"""

from __future__ import annotations

import numpy as np

from . import short_answers
from ._core import learner_facing
from .answers import judge_choice, judge_number

__all__ = [
    "check_angle_from_trace",
    "check_axis_digits_near_zero",
    "check_equivalent_pairs",
    "check_half_turn_axis",
]


_EQUIVALENT_OPTIONS = {
    "a": "(-k, -alpha) and (k, alpha + 2 pi)",
    "b": "(-k, alpha) and (k, -alpha)",
    "c": "(k, alpha + pi) and (-k, alpha + pi)",
    "d": "(2 k, alpha) and (k / 2, alpha)",
}


@learner_facing
def check_equivalent_pairs(answer, hidden: bool = False) -> None:
    """The choice question: which two pairs describe the same rotation as (k, alpha)?

    Options: ``"a"``: (-k, -alpha) and (k, alpha + 2 pi) (right); ``"b"``: (-k, alpha) and
    (k, -alpha) (the inverse rotation); ``"c"``: alpha + pi (a different rotation);
    ``"d"``: rescaled axes (the task asks for unit axes).
    """
    judge_choice(
        answer,
        "a",
        _EQUIVALENT_OPTIONS,
        "same_rotation",
        why={
            "b": "(-k, alpha) turns the other way round: it is the INVERSE rotation R^T, and so "
            "is (k, -alpha). Flipping the axis AND the angle gives the same rotation.",
            "c": "adding pi gives another rotation (R(k, alpha + pi) = R(k, alpha) R(k, pi)); a "
            "whole turn, 2 pi, changes nothing.",
            "d": "the formula R = I + sin(alpha) [k] + (1 - cos alpha) [k]^2 holds for a UNIT "
            "axis k only: with 2 k the result is not even a rotation matrix.",
        },
    )


# ----------------------------------------------------------------------------------------------
# short answers: the "check yourself" questions of lecture 05 (course/05-axis-angle.ipynb)
# ----------------------------------------------------------------------------------------------
#: The half turn of the question check_half_turn_axis: about (2, -1, 2) / 3 (a_x > 0).
HALF_TURN_AXIS = np.array([2.0, -1.0, 2.0]) / 3.0


@learner_facing
def check_angle_from_trace(answer, hidden: bool = False) -> None:
    """The angle (radians) of a rotation whose matrix has trace 0: tr R = 1 + 2 cos(alpha),
    so alpha = arccos(-1/2) = 2 pi / 3."""
    judge_number(
        answer,
        2 * np.pi / 3,
        "my_angle",
        wrong=short_answers.wrong(
            ("that is the angle in degrees; the course works in radians (np.radians).", 120.0),
            (
                "you used arccos(tr R / 2); the trace is 1 + 2 cos(alpha), so cos(alpha) = "
                "(tr R - 1) / 2.",
                np.pi / 2,
            ),
            ("(tr R - 1) / 2 = -1/2, so alpha = arccos(-1/2); you took arccos(+1/2).", np.pi / 3),
            ("that is cos(alpha) = (tr R - 1) / 2; the angle is its arccos.", -0.5),
            (
                "-2 pi / 3 about a has the same trace (cos is even): it is the turn by 2 pi / 3 "
                "about -a. The trace alone cannot tell the sign, so the angle read from it is the "
                "one in [0, pi] that arccos returns.",
                -2 * np.pi / 3,
            ),
            (
                "4 pi / 3 has the same trace: 4 pi / 3 = 2 pi - 2 pi / 3, the turn by 2 pi / 3 "
                "about -a. The angle read from the trace is the one in [0, pi] that arccos "
                "returns.",
                4 * np.pi / 3,
            ),
        ),
    )


@learner_facing
def check_half_turn_axis(answer, hidden: bool = False) -> None:
    """The unit axis (with a_x > 0) of the half turn R = 2 a a^T - I about (2, -1, 2) / 3."""
    a = HALF_TURN_AXIS
    judge_number(
        answer,
        a,
        "my_axis",
        wrong=short_answers.wrong(
            (
                "this is -a: at 180 degrees a and -a are the same rotation, but the question asks "
                "for the sign with a_x > 0.",
                -a,
            ),
            (
                "a column of (R + I) / 2 = a a^T is a_i * a, not a unit vector: divide it by its "
                "norm.",
                a[0] * a,
            ),
            ("a column of R + I = 2 a a^T is 2 a_i a: divide it by its norm.", 2 * a[0] * a),
            (
                "that is the middle column of (R + I) / 2, a_y a with a_y < 0: a multiple of a, "
                "but divide it by its norm, and flip it so that a_x > 0.",
                a[1] * a,
            ),
            (
                "that is the middle column of R + I, 2 a_y a with a_y < 0: divide it by its norm, "
                "and flip it so that a_x > 0.",
                2 * a[1] * a,
            ),
        ),
    )


@learner_facing
def check_axis_digits_near_zero(answer, hidden: bool = False) -> None:
    """How many digits the notes' axis loses at alpha = 1e-5, and where: about 10, in its
    length (error eps / delta^2); its direction stays right."""
    judge_choice(
        answer,
        "b",
        {
            "a": "about 5, in its length: the error grows like eps / delta",
            "b": "about 10, in its length: the error grows like eps / delta^2",
            "c": "none: the axis comes from the off-diagonal entries, which are accurate",
            "d": "about 10, in its direction: the error grows like eps / delta^2",
        },
        "my_choice",
        why=short_answers.why(
            {
                "a": "eps / delta is the error of the ANGLE from arccos. The axis divides by "
                "2 sin(alpha), and sin of that angle has a RELATIVE error eps / delta^2 "
                "(the angle itself is only delta): 1e-16 / 1e-10 = 1e-6, 10 digits gone.",
                "c": "the off-diagonal entries are accurate, and so is the axis's direction; but "
                "they are divided by 2 sin(alpha), with alpha from arccos near 1: the LENGTH has a "
                "relative error eps / delta^2.",
                "d": "dividing a vector by a wrong number cannot turn it: the direction is that of "
                "the accurate off-diagonal differences; the eps / delta^2 of sin(alpha) goes "
                "into the LENGTH.",
            }
        ),
    )
