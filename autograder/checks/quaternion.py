r"""Checks for unit quaternions in the notes' order q = (x, y, z, w), scalar w last.

Compared with :mod:`rotations.quaternion`. A quaternion that stands for a rotation is compared
up to sign (q and -q are the same rotation); products and conjugates, which are algebra, are
compared exactly. The notes' formulas (section 6), with s = sin(alpha/2), c = cos(alpha/2)::

    q = (a_x s, a_y s, a_z s, c),  |q| = 1

This module holds axis-angle to q, the comparison up to sign that the other quaternion checks
share, the scalar-first reading question and lecture 06's question on q of a turn about y.
R(q) and q from R are checked in :mod:`autograder.checks.quaternion_matrix`, the algebra
(product, inverse) in :mod:`autograder.checks.quaternion_algebra`, slerp in
:mod:`autograder.checks.quaternion_slerp`; the comparison of angle-axis extractions is in
:mod:`autograder.checks.axis_angle`.
"""

from __future__ import annotations

import numpy as np

import rotations as _ref

from . import cases as _cases
from . import diagnose, short_answers
from ._core import Verdict, form_verdict, learner_facing, run_check
from .answers import judge_choice, judge_number
from .compare import ROTATION_ATOL, quaternion_error

__all__ = [
    "check_quaternion_from_axis_angle",
    "check_quaternion_90_about_y",
    "check_scalar_first_reading",
]

_WXYZ = [3, 0, 1, 2]  # (x, y, z, w) -> (w, x, y, z)


def _judge_rotation_quaternion(case, value, expected, alternatives=(), canonical=False):
    """A quaternion that stands for a rotation: right up to sign, unit norm, (w >= 0)."""
    verdict = form_verdict(value, expected, case)
    if verdict is not None:
        return verdict
    q = np.asarray(value, dtype=float)
    err = quaternion_error(q, expected)
    if err > ROTATION_ATOL:
        diagnosis = diagnose.first_match(
            q,
            [(diagnose.QUATERNION_ORDER, np.asarray(expected)[..., _WXYZ])],
            error=quaternion_error,
            atol=ROTATION_ATOL,
        )
        diagnosis = diagnosis or diagnose.first_match(
            q, alternatives, error=quaternion_error, atol=ROTATION_ATOL
        )
        diagnosis = diagnosis or diagnose.non_unit(q, "quaternion")
        return Verdict(
            f"wrong values: off by {err:.3g} (compared up to sign, q ~ -q).", diagnosis, err
        )
    unit = diagnose.non_unit(q, "quaternion")
    if unit:
        return Verdict("the quaternion is not normalised.", unit, 0.0)
    if canonical and np.any(q[..., 3] < -ROTATION_ATOL):
        return Verdict(
            "the scalar part w is negative.",
            "the task asks for the canonical quaternion with w >= 0: when w < 0, "
            "return -q (the same rotation).",
            0.0,
        )
    return None


@learner_facing
def check_quaternion_from_axis_angle(student_fn, hidden: bool = False, batch: bool = False) -> None:
    """Check ``student_fn(axis, angle)`` = (a sin(alpha/2), cos(alpha/2)) for a unit axis a.

    Compared up to sign. Diagnoses: scalar-first order, the full angle alpha used instead of
    alpha/2, degrees, non-unit output.
    """
    ref = _ref.quaternion_from_axis_angle

    def judge(case, value, expected):
        axis, angle = case.args
        return _judge_rotation_quaternion(
            case,
            value,
            expected,
            [
                (
                    "you used the full angle alpha where the formula has the HALF angle alpha/2: "
                    "q = (a sin(alpha/2), cos(alpha/2)).",
                    lambda: ref(axis, 2 * np.asarray(angle)),
                ),
                (diagnose.DEGREES_IN, lambda: ref(axis, np.radians(angle))),
                (
                    "sin and cos are swapped: the vector part is a sin(alpha/2) and the scalar "
                    "part w = cos(alpha/2).",
                    lambda: ref(axis, np.pi - np.asarray(angle)),
                ),
            ],
        )

    run_check(
        "quaternion_from_axis_angle",
        student_fn,
        _cases.axis_angle_cases("quaternion_from_axis_angle", hidden, batch),
        ref,
        judge,
    )


_READING_OPTIONS = {
    "a": "a rotation by 90 degrees about x",
    "b": "a rotation by 90 degrees about z",
    "c": "a rotation by 45 degrees about z",
    "d": "not a rotation: its norm is not 1",
}


@learner_facing
def check_scalar_first_reading(answer, hidden: bool = False) -> None:
    """The choice question: a library prints (w, x, y, z) = [0.7071, 0, 0, 0.7071]; what is it?

    Right: ``"b"`` (w = cos 45 deg, z = sin 45 deg: 90 degrees about z). ``"a"`` reads it in
    this course's order (the scalar-first trap); ``"c"`` forgets the half angle.
    """
    judge_choice(
        answer,
        "b",
        _READING_OPTIONS,
        "scalar_first_reading",
        why={
            "a": "that is how THIS course's order (x, y, z, w) would read it; the library prints "
            "scalar-first, (w, x, y, z): w = 0.7071 is the first entry and z = 0.7071 the "
            "last, so the axis is z. Reading one order as the other is the scalar-first trap.",
            "c": "w = cos(alpha/2) = 0.7071 means alpha/2 = 45 degrees: the angle is twice that "
            "(the half angle of the quaternion formula).",
            "d": "0.7071^2 + 0.7071^2 = 1 (to the 4 digits printed): it is a unit quaternion.",
        },
    )


# ----------------------------------------------------------------------------------------------
# short answers: the "check yourself" question of lecture 06 (course/06-quaternions.ipynb)
# ----------------------------------------------------------------------------------------------
@learner_facing
def check_quaternion_90_about_y(answer, hidden: bool = False) -> None:
    """q = (x, y, z, w) of a turn by 90 degrees about y, with w > 0: (0, s, 0, s), s = 1/sqrt 2."""
    s = np.sqrt(0.5)
    judge_number(
        answer,
        [0.0, s, 0.0, s],
        "my_q",
        wrong=short_answers.wrong(
            (
                "you wrote it scalar FIRST, (w, x, y, z): the scalar-first trap of section 1. This "
                "course stores (x, y, z, w), scalar last: read as (x, y, z, w) your numbers are a "
                "half turn about (1, 0, 1).",
                [s, 0.0, s, 0.0],
            ),
            (
                "np.sin and np.cos take radians: np.sin(45) is the sine of 45 rad. Use "
                "np.radians(45) or np.pi / 4 for the half angle.",
                [0.0, np.sin(45), 0.0, np.cos(45)],
            ),
            (
                "np.sin and np.cos take radians, and the angle in the formula is the HALF angle: "
                "sin(alpha/2) with alpha/2 = 45 degrees = np.pi / 4.",
                [0.0, np.sin(90), 0.0, np.cos(90)],
            ),
            ("the axis is y, the second component; the third is z.", [0.0, 0.0, s, s]),
            (
                "this is -q: the same rotation (double cover), but the question asks for w > 0.",
                [0.0, -s, 0.0, -s],
            ),
            (
                "you used the full angle: q = (a sin(alpha/2), cos(alpha/2)) has the HALF angle "
                "alpha/2 = 45 degrees.",
                [0.0, 1.0, 0.0, 0.0],
            ),
            (
                "this is the turn by -90 degrees (the conjugate q*): the vector part is "
                "+a sin(alpha/2).",
                [0.0, -s, 0.0, s],
            ),
            (
                "the axis is y, the second component: q = (a_x s, a_y s, a_z s, c).",
                [s, 0.0, 0.0, s],
            ),
        ),
    )
