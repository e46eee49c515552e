r"""The check of the logarithm on SO(3) (notes, section 8), against rotations.exponential::

    log(R) = w = w_hat t with t in [0, pi]   (the VECTOR w, not the matrix [w])

Answers are compared by the rotation exp_so3(w) they build, so at t = pi both w and -w are
right; with ``check_ranges`` |w| <= pi is required as well. The cases are those of the angle-axis
extraction (:mod:`autograder.checks.cases_matrices`). The skew map, exp and unskew are
:mod:`autograder.checks.exponential`.
"""

from __future__ import annotations

import numpy as np

import rotations as _ref

from . import diagnose
from ._core import Verdict, form_verdict, learner_facing, run_check
from .cases_matrices import rotation_matrix_cases, rounding_cases
from .compare import ROTATION_ATOL, matrix_error

__all__ = ["check_log_so3"]


@learner_facing
def check_log_so3(
    student_fn, hidden: bool = False, batch: bool = False, check_ranges: bool = True
) -> None:
    """Check ``student_fn(R)`` -> w (3,) with exp_so3(w) = R (and |w| <= pi).

    Cases as for ``check_axis_angle_from_matrix`` (0, pi about random axes, 1e-8 from them,
    rounding that puts (tr R - 1)/2 outside [-1, 1]). Diagnoses: the matrix [w] returned
    instead of the vector w, the unit axis without the angle, the inverse rotation, NaN at 0
    or pi, arccos of a value just outside [-1, 1], the axis sign lost at pi, precision loss.
    """
    ref = _ref.log_so3

    def judge(case, value, expected):
        (R,) = case.args
        expected = np.asarray(expected)
        if np.shape(value) == np.shape(R) and isinstance(value, np.ndarray):
            return Verdict(
                f"returned a matrix of shape {np.shape(value)}; expected the vector "
                f"w of shape {expected.shape}.",
                "you returned the matrix logarithm [w] = [w_hat] theta (in so(3)); "
                "the task asks for the exponential coordinates, the VECTOR "
                "w = w_hat theta: read it off as (W[2, 1], W[0, 2], W[1, 0]).",
            )
        verdict = form_verdict(value, expected, case)
        if verdict is not None:
            if verdict.nan:
                verdict.diagnosis = diagnose.arccos_nan(value, R) or verdict.diagnosis
            return verdict
        w = np.asarray(value, dtype=float)
        err = matrix_error(ref_exp(w), R)
        if err > ROTATION_ATOL:
            diagnosis = None
            theta = np.linalg.norm(expected, axis=-1)
            if (
                np.all(np.abs(np.linalg.norm(w, axis=-1) - 1) < 1e-9)
                and np.any(np.abs(theta - 1) > 1e-6)
                and matrix_error(ref_exp(w * theta[..., None]), R) <= ROTATION_ATOL
            ):
                diagnosis = (
                    "you returned the unit axis w_hat; the exponential coordinates "
                    "are w_hat * theta (the axis times the angle)."
                )
            elif matrix_error(ref_exp(-w), R) <= ROTATION_ATOL:
                diagnosis = (
                    "your w is the inverse rotation (-w): with v = (r32 - r23, "
                    "r13 - r31, r21 - r12) the axis is +v / |v|."
                )
            if diagnosis is None and w.shape == (3,):
                t_w, t_e = np.linalg.norm(w), np.linalg.norm(expected)
                diagnosis = diagnose.axis_sign_lost(
                    w / t_w if t_w else w, expected / t_e if t_e else expected, t_w
                )
            return Verdict(
                f"wrong rotation: exp_so3(your w) differs from R by {err:.3g}.", diagnosis, err
            )
        if check_ranges and np.any(np.linalg.norm(w, axis=-1) > np.pi + 1e-12):
            return Verdict(
                f"|w| = {float(np.max(np.linalg.norm(w, axis=-1))):.6g} > pi.",
                "the task asks for |w| <= pi: the angle theta in [0, pi].",
                0.0,
            )
        return None

    from .axis_angle import _named_singular_pattern

    ref_exp = _ref.exp_so3
    run_check(
        "log_so3",
        student_fn,
        rotation_matrix_cases("log_so3", hidden, batch) + rounding_cases("log_so3", hidden),
        ref,
        judge,
        extra_pattern=_named_singular_pattern,
        singular=diagnose.SINGULAR_LOG,
    )
