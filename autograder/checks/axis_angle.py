r"""Checks for the angle-axis representation (notes, section 5), against rotations.axis_angle.

A rotation by the angle alpha about the unit axis a (right-hand rule)::

    R(a, alpha) = I + sin(alpha) [a] + (1 - cos(alpha)) [a]^2      (Rodrigues, matrix form)

Extraction answers are compared by the rotation they build, so (a, alpha), (-a, -alpha) and
(a, alpha + 2 pi) are all right, and any axis is right at alpha = 0. The cases include the
singular angles 0 and pi, where the notes' formula alpha = acos((tr R - 1)/2),
a = (r32 - r23, r13 - r31, r21 - r12) / (2 sin alpha) divides by zero, and angles 1e-8 away from
them, where acos loses half the digits, and matrices whose rounding puts (tr R - 1)/2 just
outside [-1, 1] (where arccos gives NaN).

``check_rotation_angle_between`` grades the angle between two orientations, the angle of
R1^T R2 (an orientation error, as a robot controller measures it); its hard cases are two
orientations 1e-9 apart and exactly apart by pi. The comparison of angle-axis extractions and
the diagnosis of their singular inputs live here too (:mod:`autograder.checks.exponential_log`
uses the latter); lecture 05's questions are in :mod:`autograder.checks.axis_angle_questions`.
"""

from __future__ import annotations

import numpy as np

import rotations as _ref

from . import cases as _cases
from . import diagnose
from ._core import Verdict, form_verdict, judge_array, learner_facing, run_check
from .cases_matrices import rotation_matrix_cases, rounding_cases
from .compare import ROTATION_ATOL, axis_angle_rotation_error

__all__ = [
    "check_axis_angle_from_matrix",
    "check_matrix_from_axis_angle",
    "check_rodrigues_inverse",
    "check_rotation_angle_between",
]


@learner_facing
def check_rodrigues_inverse(trace_R, v_R, hidden: bool = False) -> None:
    """Check the two quantities of R(k, alpha) that give the pair back (lecture 05): its trace,
    1 + 2 cos(alpha), and v = (r32 - r23, r13 - r31, r21 - r12) / 2 = sin(alpha) k, both on the
    unit sphere of k (an answer that uses k_x^2 + k_y^2 + k_z^2 = 1 is right). The expected
    expressions live here, not in the test cell. Diagnoses: v without the 1/2, v of the
    transpose (the other sign), the trace of k k^T (1 - cos) alone."""
    import sympy as sp

    from .symbolic import check_symbolic_equal, check_symbolic_matrix

    k = sp.symbols("k_x k_y k_z")
    a = sp.Symbol("alpha")
    unit = ("k_x", "k_y", "k_z")
    check_symbolic_equal(
        trace_R,
        1 + 2 * sp.cos(a),
        symbols=k,
        name="trace_R",
        unit=unit,
        hidden=hidden,
        wrong_answers=[
            (
                "that is the trace of cos(alpha) I alone: k k^T (1 - cos alpha) "
                "adds |k|^2 (1 - cos alpha) = 1 - cos alpha to it.",
                3 * sp.cos(a),
            ),
            (
                "that is the trace of k k^T (1 - cos alpha) alone: the trace of "
                "cos(alpha) I is 3 cos(alpha), and [k] has zeros on its "
                "diagonal.",
                1 - sp.cos(a),
            ),
        ],
    )
    check_symbolic_matrix(
        v_R,
        sp.sin(a) * sp.Matrix(k),
        name="v_R",
        unit=unit,
        hidden=hidden,
        wrong_answers=[
            (
                "v is twice too long: the skew part (R - R^T)/2 has the 1/2, so "
                "v = (r32 - r23, r13 - r31, r21 - r12) / 2.",
                2 * sp.sin(a) * sp.Matrix(k),
            ),
            (
                "v has the other sign: (r32 - r23, r13 - r31, r21 - r12), row "
                "minus column in that order (or is R_aa transposed?).",
                -sp.sin(a) * sp.Matrix(k),
            ),
        ],
    )


@learner_facing
def check_matrix_from_axis_angle(student_fn, hidden: bool = False, batch: bool = False) -> None:
    """Check ``student_fn(axis, angle)`` = R(a, alpha) for unit axes a.

    Diagnoses: transposed (rotation by -alpha), degrees, the sign of the [a] term, not a
    rotation (e.g. 1 + cos instead of 1 - cos).
    """
    ref = _ref.matrix_from_axis_angle

    def judge(case, value, expected):
        axis, angle = case.args
        return judge_array(
            value,
            expected,
            case,
            [
                (diagnose.DEGREES_IN, lambda: ref(axis, np.radians(angle))),
            ],
        )

    run_check(
        "matrix_from_axis_angle",
        student_fn,
        _cases.axis_angle_cases("matrix_from_axis_angle", hidden, batch),
        ref,
        judge,
    )


def _check_axis_angle_extraction(task, student_fn, cases, rotation_of, reference, check_ranges):
    """Shared by axis_angle_from_quaternion and axis_angle_from_matrix."""

    def judge(case, value, expected):
        axis_e, angle_e = expected
        if not isinstance(value, (tuple, list)) or len(value) != 2:
            return Verdict(
                f"returned {type(value).__name__} {value!r:.60}; expected a pair "
                "(axis, angle): return axis, angle"
            )
        axis, angle = value
        verdict = form_verdict(axis, np.asarray(axis_e), case, "a numpy array (the axis)")
        if verdict is None:
            verdict = form_verdict(
                np.asarray(angle, dtype=float) if isinstance(angle, (list, tuple)) else angle,
                np.asarray(angle_e),
                case,
                "a number",
            )
        R = rotation_of(*case.args)
        if verdict is not None:
            if verdict.nan:
                verdict.diagnosis = (
                    diagnose.arccos_nan(axis, R)
                    or diagnose.arccos_nan(angle, R)
                    or verdict.diagnosis
                )
            return verdict
        err = axis_angle_rotation_error(axis, angle, R)
        if err > ROTATION_ATOL:
            diagnosis = diagnose.axis_sign_lost(axis, axis_e, angle_e)
            if (
                diagnosis is None
                and axis_angle_rotation_error(axis, angle, np.swapaxes(R, -1, -2)) <= ROTATION_ATOL
            ):
                diagnosis = (
                    "your (axis, angle) is the inverse rotation, R^T: the axis points "
                    "the wrong way. With v = (r32 - r23, r13 - r31, r21 - r12) the "
                    "axis is +v / |v|."
                )
            elif (
                diagnosis is None
                and axis_angle_rotation_error(axis, np.radians(angle), R) <= ROTATION_ATOL
            ):
                diagnosis = "your angle is in degrees; the task asks for radians."
            return Verdict(
                f"wrong rotation: R(axis, angle) differs from the input rotation by "
                f"{err:.3g} (compared by the rotation they build).",
                diagnosis,
                err,
            )
        unit = diagnose.non_unit(axis, "axis")
        if unit:
            return Verdict("the axis is not a unit vector.", unit, 0.0)
        if check_ranges:
            t = np.asarray(angle, dtype=float)
            if np.any(t < -1e-12) or np.any(t > np.pi + 1e-12):
                return Verdict(
                    f"the angle {float(np.ravel(t)[0]):.6g} is outside [0, pi].",
                    "the task asks for the angle in [0, pi]: when it is negative, "
                    "flip the axis and the angle, (k, t) -> (-k, -t); above pi use "
                    "(-k, 2 pi - t).",
                    0.0,
                )
        return None

    run_check(
        task,
        student_fn,
        cases,
        reference,
        judge,
        extra_pattern=_named_singular_pattern,
        singular=diagnose.SINGULAR_AXIS_ANGLE,
    )


def _named_singular_pattern(failures, cases):
    """The diagnosis of arccos leaving its domain or of the axis sign at pi, when one failure
    has it: it is more precise than the general patterns (NaN at a singular input, ...)."""
    arccos = [
        f for f in failures if (f.verdict.diagnosis or "").startswith(diagnose.ARCCOS_NAN[:40])
    ]
    if arccos:
        other_nan = [f for f in failures if f.nan and f not in arccos]
        text = f"at the input '{arccos[0].case.label}': " + arccos[0].verdict.diagnosis
        if other_nan:
            text += (
                " Other inputs give NaN for another reason (e.g. "
                f"'{other_nan[0].case.label}'): where sin(alpha) = 0 (at 0 and pi, and "
                "next to them once arccos has rounded alpha to 0 or pi) a division by "
                "2 sin(alpha) is 0/0. At 0 any unit axis is right; at pi read the axis "
                "from R + I = 2 k k^T (its largest column, normalised)."
            )
        return text
    for f in failures:
        if f.verdict.diagnosis == diagnose.AXIS_SIGN_AT_PI:
            return f"at the input '{f.case.label}': " + diagnose.AXIS_SIGN_AT_PI
    return None


@learner_facing
def check_axis_angle_from_matrix(
    student_fn, hidden: bool = False, batch: bool = False, check_ranges: bool = True
) -> None:
    """Check ``student_fn(R)`` -> ``(axis, angle)`` with a unit axis (angle in [0, pi]).

    Compared by the rotation R(axis, angle) they build, to ``compare.ROTATION_ATOL``. Cases:
    the identity, rotations by pi about coordinate and random axes, angles 1e-8 from 0 and pi
    (more and closer ones when hidden), the identity and a rotation by pi with rounding that
    puts (tr R - 1)/2 just outside [-1, 1], random rotations. Diagnoses: NaN at 0 or pi,
    arccos of a value just outside [-1, 1], the axis sign lost at pi, precision loss of acos
    near them, the inverse rotation, degrees, a non-unit axis, the angle range.
    """
    _check_axis_angle_extraction(
        "axis_angle_from_matrix",
        student_fn,
        rotation_matrix_cases("axis_angle_from_matrix", hidden, batch)
        + rounding_cases("axis_angle_from_matrix", hidden),
        lambda R: np.asarray(R, dtype=float),
        _ref.axis_angle_from_matrix,
        check_ranges,
    )


#: Absolute tolerance of an angle between orientations (radians). A careful float64 answer is
#: right to about 1e-16; arccos of the trace misses two orientations 1e-9 apart by ~1e-8.
ANGLE_ATOL = 1e-12


def _angle_pair_cases(hidden: bool):
    gen = _cases.rng("rotation_angle_between", hidden)
    C = _cases.Case
    R = _cases.random_rotation_matrices(gen, 16 if hidden else 10)
    k = _cases.random_unit_vectors(gen, 6)
    ref = _ref.matrix_from_axis_angle
    out = [
        C(
            "R1 = R2 (the same orientation, a random rotation)",
            (R[0], R[0].copy()),
            kind="singular",
        ),
        C(
            "R1 = I, R2 = R(k, a) R(k, -a) (the same orientation up to rounding)",
            (np.eye(3), np.asarray(rounding_cases("rotation_angle_between", hidden)[0].args[0])),
            kind="singular",
        ),
        C(
            f"R2 = R1 R(k, pi), k = {np.round(k[0], 4).tolist()} (half a turn apart)",
            (R[1], R[1] @ ref(k[0], np.pi)),
            kind="singular",
        ),
    ]
    for i, d in enumerate((1e-9, 1e-6) if not hidden else (1e-7, 1e-10, 3e-12)):
        out.append(
            C(
                f"R2 = R1 R(k, {d:g}) (two orientations {d:g} rad apart)",
                (R[2 + i], R[2 + i] @ ref(k[1 + i], d)),
                kind="near",
            )
        )
        out.append(
            C(f"R2 = R1 R(k, pi - {d:g})", (R[2 + i], R[2 + i] @ ref(k[4], np.pi - d)), kind="near")
        )
    for i in range(5, len(R) - 1):
        out.append(C(f"R1, R2 = random rotations #{i - 4}", (R[i], R[i + 1])))
    return out


def _angle_between(R1, R2):
    return _ref.axis_angle_from_matrix(np.swapaxes(R1, -1, -2) @ R2)[1]


@learner_facing
def check_rotation_angle_between(student_fn, hidden: bool = False) -> None:
    """Check ``student_fn(R1, R2)`` = the angle in [0, pi] of R1^T R2, to ``ANGLE_ATOL``.

    Hard cases: R1 = R2 (exactly, and up to rounding: (tr - 1)/2 = 1 + 2e-16), orientations
    1e-9 apart (1e-10 and 3e-12 when hidden) and pi apart. Diagnoses: NaN from arccos of a
    value above 1, precision loss of arccos near 0 and pi, degrees, 2 pi - angle, the product
    R1 R2 (no transpose).
    """

    def judge(case, value, expected):
        R1, R2 = case.args
        if isinstance(value, np.ndarray) and value.shape != ():
            return Verdict(
                f"returned an array of shape {value.shape}; expected one number "
                "(a float): the angle in radians."
            )
        verdict = form_verdict(value, np.asarray(expected), case, "a number (float)")
        if verdict is not None:
            if verdict.nan:
                verdict.diagnosis = (
                    diagnose.arccos_nan(value, np.swapaxes(R1, -1, -2) @ R2) or verdict.diagnosis
                )
            return verdict
        t = float(value)
        err = abs(t - float(expected))
        if err <= ANGLE_ATOL:
            return None
        diagnosis = None
        if expected > 1e-3 and abs(np.radians(t) - expected) <= 1e-9:
            diagnosis = "your angle is in degrees; the task asks for radians."
        elif expected > 1e-3 and abs(2 * np.pi - t - expected) <= 1e-9:
            diagnosis = (
                "your angle is 2 pi minus the expected one: the task asks for the "
                "angle in [0, pi] (the short way between the orientations)."
            )
        elif (
            abs(t - float(_angle_between(np.swapaxes(R1, -1, -2), R2))) <= 1e-9
            and abs(float(_angle_between(np.swapaxes(R1, -1, -2), R2)) - expected) > 1e-6
        ):
            diagnosis = (
                "you measured the angle of R1 R2; the rotation from R1 to R2 is "
                "R1^T R2 (R1^-1 = R1^T)."
            )
        elif expected > 1e-12 and abs(t + float(expected)) <= 1e-9:
            diagnosis = (
                "your angle is the negative of the expected one: (-k, -alpha) is the "
                "same rotation as (k, alpha), but the task asks for the angle in "
                "[0, pi] (take the axis so that the angle is positive)."
            )
        elif abs(t - _frobenius(R1, R2)) <= 1e-9 * max(1.0, t):
            diagnosis = (
                "you returned the Frobenius norm |R1 - R2|_F, a distance between the "
                "matrices: it is 2 sqrt(2) sin(theta / 2), not the angle theta. The "
                "angle of R1^T R2 is atan2(|v|, (tr - 1)/2), "
                "v = (r32 - r23, r13 - r31, r21 - r12) / 2."
            )
        return Verdict(f"wrong angle: off by {err:.3g} rad.", diagnosis, err)

    def pattern(failures, cases):
        named = _named_singular_pattern(failures, cases)
        if named:
            return named
        if all(
            f.case.kind in ("near", "singular")
            and f.verdict.diagnosis is None
            and f.error is not None
            and f.error < 1e-4
            for f in failures
        ):
            return (
                "precision loss near 0 or pi: your angle is right for the ordinary pairs "
                "and off by a small amount only where the orientations are (almost) equal "
                "or half a turn apart. arccos (or arcsin) of a number near +-1 loses half "
                "the digits (arccos(1 - e) ~ sqrt(2 e)): for orientations 1e-9 apart it is "
                "off by about 1e-8. Use atan2(|v|, (tr - 1)/2) with "
                "v = (r32 - r23, r13 - r31, r21 - r12) / 2 of R1^T R2."
            )
        return None

    run_check(
        "rotation_angle_between",
        student_fn,
        _angle_pair_cases(hidden),
        _angle_between,
        judge,
        extra_pattern=pattern,
    )


def _frobenius(R1, R2) -> float:
    return float(np.linalg.norm(np.asarray(R1, dtype=float) - np.asarray(R2, dtype=float)))
