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
orientations 1e-9 apart and exactly apart by pi. ``check_equivalent_pairs`` grades the choice
question on which pairs (k, alpha) describe the same rotation.
"""

from __future__ import annotations

import numpy as np

import rotations as _ref

from . import cases as _cases
from . import diagnose, short_answers
from ._core import Verdict, form_verdict, judge_array, learner_facing, run_check
from .answers import judge_choice, judge_number
from .cases_matrices import rotation_matrix_cases, rounding_cases
from .quaternion import _check_axis_angle_extraction, _named_singular_pattern

__all__ = ["check_axis_angle_from_matrix", "check_equivalent_pairs",
           "check_matrix_from_axis_angle", "check_rodrigues_inverse",
           "check_rotation_angle_between"]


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
    check_symbolic_equal(trace_R, 1 + 2 * sp.cos(a), symbols=k, name="trace_R", unit=unit,
                         hidden=hidden, wrong_answers=[
                             ("that is the trace of cos(alpha) I alone: k k^T (1 - cos alpha) "
                              "adds |k|^2 (1 - cos alpha) = 1 - cos alpha to it.",
                              3 * sp.cos(a)),
                             ("that is the trace of k k^T (1 - cos alpha) alone: the trace of "
                              "cos(alpha) I is 3 cos(alpha), and [k] has zeros on its "
                              "diagonal.", 1 - sp.cos(a))])
    check_symbolic_matrix(v_R, sp.sin(a) * sp.Matrix(k), name="v_R", unit=unit, hidden=hidden,
                          wrong_answers=[
                              ("v is twice too long: the skew part (R - R^T)/2 has the 1/2, so "
                               "v = (r32 - r23, r13 - r31, r21 - r12) / 2.",
                               2 * sp.sin(a) * sp.Matrix(k)),
                              ("v has the other sign: (r32 - r23, r13 - r31, r21 - r12), row "
                               "minus column in that order (or is R_aa transposed?).",
                               -sp.sin(a) * sp.Matrix(k))])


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
    (more and closer ones when hidden), the identity and a rotation by pi with rounding that
    puts (tr R - 1)/2 just outside [-1, 1], random rotations. Diagnoses: NaN at 0 or pi,
    arccos of a value just outside [-1, 1], the axis sign lost at pi, precision loss of acos
    near them, the inverse rotation, degrees, a non-unit axis, the angle range.
    """
    _check_axis_angle_extraction(
        "axis_angle_from_matrix", student_fn,
        rotation_matrix_cases("axis_angle_from_matrix", hidden, batch)
        + rounding_cases("axis_angle_from_matrix", hidden),
        lambda R: np.asarray(R, dtype=float), _ref.axis_angle_from_matrix, check_ranges)


#: Absolute tolerance of an angle between orientations (radians). A careful float64 answer is
#: right to about 1e-16; arccos of the trace misses two orientations 1e-9 apart by ~1e-8.
ANGLE_ATOL = 1e-12


def _angle_pair_cases(hidden: bool):
    gen = _cases.rng("rotation_angle_between", hidden)
    C = _cases.Case
    R = _cases.random_rotation_matrices(gen, 16 if hidden else 10)
    k = _cases.random_unit_vectors(gen, 6)
    ref = _ref.matrix_from_axis_angle
    out = [C("R1 = R2 (the same orientation, a random rotation)", (R[0], R[0].copy()),
             kind="singular"),
           C("R1 = I, R2 = R(k, a) R(k, -a) (the same orientation up to rounding)",
             (np.eye(3), np.asarray(rounding_cases("rotation_angle_between", hidden)[0]
                                    .args[0])), kind="singular"),
           C(f"R2 = R1 R(k, pi), k = {np.round(k[0], 4).tolist()} (half a turn apart)",
             (R[1], R[1] @ ref(k[0], np.pi)), kind="singular")]
    for i, d in enumerate((1e-9, 1e-6) if not hidden else (1e-7, 1e-10, 3e-12)):
        out.append(C(f"R2 = R1 R(k, {d:g}) (two orientations {d:g} rad apart)",
                     (R[2 + i], R[2 + i] @ ref(k[1 + i], d)), kind="near"))
        out.append(C(f"R2 = R1 R(k, pi - {d:g})", (R[2 + i], R[2 + i] @ ref(k[4], np.pi - d)),
                     kind="near"))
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
            return Verdict(f"returned an array of shape {value.shape}; expected one number "
                           "(a float): the angle in radians.")
        verdict = form_verdict(value, np.asarray(expected), case, "a number (float)")
        if verdict is not None:
            if verdict.nan:
                verdict.diagnosis = diagnose.arccos_nan(
                    value, np.swapaxes(R1, -1, -2) @ R2) or verdict.diagnosis
            return verdict
        t = float(value)
        err = abs(t - float(expected))
        if err <= ANGLE_ATOL:
            return None
        diagnosis = None
        if expected > 1e-3 and abs(np.radians(t) - expected) <= 1e-9:
            diagnosis = "your angle is in degrees; the task asks for radians."
        elif expected > 1e-3 and abs(2 * np.pi - t - expected) <= 1e-9:
            diagnosis = ("your angle is 2 pi minus the expected one: the task asks for the "
                         "angle in [0, pi] (the short way between the orientations).")
        elif abs(t - float(_angle_between(np.swapaxes(R1, -1, -2), R2))) <= 1e-9 and abs(
                float(_angle_between(np.swapaxes(R1, -1, -2), R2)) - expected) > 1e-6:
            diagnosis = ("you measured the angle of R1 R2; the rotation from R1 to R2 is "
                         "R1^T R2 (R1^-1 = R1^T).")
        elif expected > 1e-12 and abs(t + float(expected)) <= 1e-9:
            diagnosis = ("your angle is the negative of the expected one: (-k, -alpha) is the "
                         "same rotation as (k, alpha), but the task asks for the angle in "
                         "[0, pi] (take the axis so that the angle is positive).")
        elif abs(t - _frobenius(R1, R2)) <= 1e-9 * max(1.0, t):
            diagnosis = ("you returned the Frobenius norm |R1 - R2|_F, a distance between the "
                         "matrices: it is 2 sqrt(2) sin(theta / 2), not the angle theta. The "
                         "angle of R1^T R2 is atan2(|v|, (tr - 1)/2), "
                         "v = (r32 - r23, r13 - r31, r21 - r12) / 2.")
        return Verdict(f"wrong angle: off by {err:.3g} rad.", diagnosis, err)

    def pattern(failures, cases):
        named = _named_singular_pattern(failures, cases)
        if named:
            return named
        if all(f.case.kind in ("near", "singular") and f.verdict.diagnosis is None and
               f.error is not None and f.error < 1e-4 for f in failures):
            return ("precision loss near 0 or pi: your angle is right for the ordinary pairs "
                    "and off by a small amount only where the orientations are (almost) equal "
                    "or half a turn apart. arccos (or arcsin) of a number near +-1 loses half "
                    "the digits (arccos(1 - e) ~ sqrt(2 e)): for orientations 1e-9 apart it is "
                    "off by about 1e-8. Use atan2(|v|, (tr - 1)/2) with "
                    "v = (r32 - r23, r13 - r31, r21 - r12) / 2 of R1^T R2.")
        return None

    run_check("rotation_angle_between", student_fn, _angle_pair_cases(hidden), _angle_between,
              judge, extra_pattern=pattern)


def _frobenius(R1, R2) -> float:
    return float(np.linalg.norm(np.asarray(R1, dtype=float) - np.asarray(R2, dtype=float)))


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
    judge_choice(answer, "a", _EQUIVALENT_OPTIONS, "same_rotation", why={
        "b": "(-k, alpha) turns the other way round: it is the INVERSE rotation R^T, and so "
             "is (k, -alpha). Flipping the axis AND the angle gives the same rotation.",
        "c": "adding pi gives another rotation (R(k, alpha + pi) = R(k, alpha) R(k, pi)); a "
             "whole turn, 2 pi, changes nothing.",
        "d": "the formula R = I + sin(alpha) [k] + (1 - cos alpha) [k]^2 holds for a UNIT "
             "axis k only: with 2 k the result is not even a rotation matrix.",
    })


# ----------------------------------------------------------------------------------------------
# short answers: the "check yourself" questions of lecture 05 (course/05-axis-angle.ipynb)
# ----------------------------------------------------------------------------------------------
#: The half turn of the question check_half_turn_axis: about (2, -1, 2) / 3 (a_x > 0).
HALF_TURN_AXIS = np.array([2.0, -1.0, 2.0]) / 3.0


@learner_facing
def check_angle_from_trace(answer, hidden: bool = False) -> None:
    """The angle (radians) of a rotation whose matrix has trace 0: tr R = 1 + 2 cos(alpha),
    so alpha = arccos(-1/2) = 2 pi / 3."""
    judge_number(answer, 2 * np.pi / 3, "my_angle", wrong=short_answers.wrong(
        ("that is the angle in degrees; the course works in radians (np.radians).", 120.0),
        ("you used arccos(tr R / 2); the trace is 1 + 2 cos(alpha), so cos(alpha) = "
         "(tr R - 1) / 2.", np.pi / 2),
        ("(tr R - 1) / 2 = -1/2, so alpha = arccos(-1/2); you took arccos(+1/2).", np.pi / 3),
        ("that is cos(alpha) = (tr R - 1) / 2; the angle is its arccos.", -0.5),
        ("-2 pi / 3 about a has the same trace (cos is even): it is the turn by 2 pi / 3 "
         "about -a. The trace alone cannot tell the sign, so the angle read from it is the "
         "one in [0, pi] that arccos returns.", -2 * np.pi / 3),
        ("4 pi / 3 has the same trace: 4 pi / 3 = 2 pi - 2 pi / 3, the turn by 2 pi / 3 "
         "about -a. The angle read from the trace is the one in [0, pi] that arccos "
         "returns.", 4 * np.pi / 3),
    ))


@learner_facing
def check_half_turn_axis(answer, hidden: bool = False) -> None:
    """The unit axis (with a_x > 0) of the half turn R = 2 a a^T - I about (2, -1, 2) / 3."""
    a = HALF_TURN_AXIS
    judge_number(answer, a, "my_axis", wrong=short_answers.wrong(
        ("this is -a: at 180 degrees a and -a are the same rotation, but the question asks "
         "for the sign with a_x > 0.", -a),
        ("a column of (R + I) / 2 = a a^T is a_i * a, not a unit vector: divide it by its "
         "norm.", a[0] * a),
        ("a column of R + I = 2 a a^T is 2 a_i a: divide it by its norm.", 2 * a[0] * a),
        ("that is the middle column of (R + I) / 2, a_y a with a_y < 0: a multiple of a, but "
         "divide it by its norm, and flip it so that a_x > 0.", a[1] * a),
        ("that is the middle column of R + I, 2 a_y a with a_y < 0: divide it by its norm, "
         "and flip it so that a_x > 0.", 2 * a[1] * a),
    ))


@learner_facing
def check_axis_digits_near_zero(answer, hidden: bool = False) -> None:
    """How many digits the notes' axis loses at alpha = 1e-5, and where: about 10, in its
    length (error eps / delta^2); its direction stays right."""
    judge_choice(answer, "b", {
        "a": "about 5, in its length: the error grows like eps / delta",
        "b": "about 10, in its length: the error grows like eps / delta^2",
        "c": "none: the axis comes from the off-diagonal entries, which are accurate",
        "d": "about 10, in its direction: the error grows like eps / delta^2",
    }, "my_choice", why=short_answers.why({
        "a": "eps / delta is the error of the ANGLE from arccos. The axis divides by "
             "2 sin(alpha), and sin of that angle has a RELATIVE error eps / delta^2 "
             "(the angle itself is only delta): 1e-16 / 1e-10 = 1e-6, 10 digits gone.",
        "c": "the off-diagonal entries are accurate, and so is the axis's direction; but they "
             "are divided by 2 sin(alpha), with alpha from arccos near 1: the LENGTH has a "
             "relative error eps / delta^2.",
        "d": "dividing a vector by a wrong number cannot turn it: the direction is that of "
             "the accurate off-diagonal differences; the eps / delta^2 of sin(alpha) goes "
             "into the LENGTH.",
    }))

__all__ += ["check_angle_from_trace", "check_axis_digits_near_zero", "check_half_turn_axis"]
