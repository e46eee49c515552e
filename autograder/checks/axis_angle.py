r"""Checks for the angle-axis representation (notes, section 5), against rotations.axis_angle.

A rotation by the angle alpha about the unit axis a (right-hand rule)::

    R(a, alpha) = I + sin(alpha) [a] + (1 - cos(alpha)) [a]^2      (Rodrigues, matrix form)

Extraction answers are compared by the rotation they build, so (a, alpha), (-a, -alpha) and
(a, alpha + 2 pi) are all right, and any axis is right at alpha = 0. The cases include the
singular angles 0 and pi, where the notes' formula alpha = acos((tr R - 1)/2),
a = (r32 - r23, r13 - r31, r21 - r12) / (2 sin alpha) divides by zero, and angles 1e-8 away from
them, where acos loses half the digits.
"""

from __future__ import annotations

import numpy as np

import rotations as _ref

from .. import cases as _cases
from .. import diagnose
from ._core import judge_array, learner_facing, run_check
from .quaternion import _check_axis_angle_extraction

__all__ = ["check_axis_angle_from_matrix", "check_matrix_from_axis_angle"]


@learner_facing
def check_matrix_from_axis_angle(student_fn, hidden: bool = False, batch: bool = False) -> None:
    """Check ``student_fn(axis, angle)`` = R(a, alpha) for unit axes a.

    Diagnoses: transposed (rotation by -alpha), degrees, the sign of the [a] term, not a
    rotation (e.g. 1 + cos instead of 1 - cos).
    """
    ref = _ref.matrix_from_axis_angle

    def judge(case, value, expected):
        axis, angle = case.args
        return judge_array(value, expected, case, [
            (diagnose.DEGREES_IN, lambda: ref(axis, np.radians(angle))),
        ])

    run_check("matrix_from_axis_angle", student_fn,
              _cases.axis_angle_cases("matrix_from_axis_angle", hidden, batch), ref, judge)


@learner_facing
def check_axis_angle_from_matrix(student_fn, hidden: bool = False, batch: bool = False,
                                 check_ranges: bool = True) -> None:
    """Check ``student_fn(R)`` -> ``(axis, angle)`` with a unit axis (angle in [0, pi]).

    Compared by the rotation R(axis, angle) they build, to ``compare.ROTATION_ATOL``. Cases:
    the identity, rotations by pi about coordinate and random axes, angles 1e-8 from 0 and pi
    (more and closer ones when hidden), random rotations. Diagnoses: NaN at 0 or pi, precision
    loss of acos near them, the inverse rotation, degrees, a non-unit axis, the angle range.
    """
    _check_axis_angle_extraction(
        "axis_angle_from_matrix", student_fn,
        _cases.rotation_matrix_cases("axis_angle_from_matrix", hidden, batch),
        lambda R: np.asarray(R, dtype=float), _ref.axis_angle_from_matrix, check_ranges)
