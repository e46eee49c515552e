r"""Checks for unit quaternions in the notes' order q = (x, y, z, w), scalar w last.

Compared with :mod:`rotations.quaternion`. A quaternion that stands for a rotation is compared
up to sign (q and -q are the same rotation); products and conjugates, which are algebra, are
compared exactly. The notes' formulas (section 6), with s = sin(alpha/2), c = cos(alpha/2)::

    q = (a_x s, a_y s, a_z s, c),  |q| = 1

This module holds the conversions (axis-angle to q, R(q) derived and computed, q from R), the
comparison of axis-angle extractions that :mod:`autograder.checks.axis_angle` uses, and the
scalar-first reading question; the algebra (product, inverse) is checked in
:mod:`autograder.checks.quaternion_algebra`, slerp in :mod:`autograder.checks.quaternion_slerp`.
"""

from __future__ import annotations

import numpy as np

import rotations as _ref

from . import cases as _cases
from . import diagnose, short_answers
from ._core import (
    Verdict,
    form_verdict,
    judge_array,
    learner_facing,
    run_check,
    student_answer,
    task_name,
)
from ._forward import carried_message, valid_values
from .answers import judge_choice, judge_number
from .cases_matrices import rotation_matrix_cases
from .compare import (
    MATRIX_ATOL,
    ROTATION_ATOL,
    axis_angle_rotation_error,
    matrix_error,
    quaternion_error,
)

__all__ = [
    "check_matrix_from_quaternion",
    "check_quaternion_matrix_derivation",
    "check_quaternion_from_axis_angle",
    "check_quaternion_from_matrix",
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
        diagnosis = diagnose.first_match(q, [(diagnose.QUATERNION_ORDER,
                                              np.asarray(expected)[..., _WXYZ])],
                                         error=quaternion_error, atol=ROTATION_ATOL)
        diagnosis = diagnosis or diagnose.first_match(q, alternatives, error=quaternion_error,
                                                      atol=ROTATION_ATOL)
        diagnosis = diagnosis or diagnose.non_unit(q, "quaternion")
        return Verdict(f"wrong values: off by {err:.3g} (compared up to sign, q ~ -q).",
                       diagnosis, err)
    unit = diagnose.non_unit(q, "quaternion")
    if unit:
        return Verdict("the quaternion is not normalised.", unit, 0.0)
    if canonical and np.any(q[..., 3] < -ROTATION_ATOL):
        return Verdict("the scalar part w is negative.",
                       "the task asks for the canonical quaternion with w >= 0: when w < 0, "
                       "return -q (the same rotation).", 0.0)
    return None


@learner_facing
def check_quaternion_from_axis_angle(student_fn, hidden: bool = False,
                                     batch: bool = False) -> None:
    """Check ``student_fn(axis, angle)`` = (a sin(alpha/2), cos(alpha/2)) for a unit axis a.

    Compared up to sign. Diagnoses: scalar-first order, the full angle alpha used instead of
    alpha/2, degrees, non-unit output.
    """
    ref = _ref.quaternion_from_axis_angle

    def judge(case, value, expected):
        axis, angle = case.args
        return _judge_rotation_quaternion(case, value, expected, [
            ("you used the full angle alpha where the formula has the HALF angle alpha/2: "
             "q = (a sin(alpha/2), cos(alpha/2)).", lambda: ref(axis, 2 * np.asarray(angle))),
            (diagnose.DEGREES_IN, lambda: ref(axis, np.radians(angle))),
            ("sin and cos are swapped: the vector part is a sin(alpha/2) and the scalar part "
             "w = cos(alpha/2).", lambda: ref(axis, np.pi - np.asarray(angle))),
        ])

    run_check("quaternion_from_axis_angle", student_fn,
              _cases.axis_angle_cases("quaternion_from_axis_angle", hidden, batch), ref, judge)


# ------------------------------------------- R(q) derived from the sandwich q (x) (v, 0) (x) q*
#: The symbols of the derivation: q = (x, y, z, w), scalar last, and v = (v_x, v_y, v_z).
_Q_NAMES, _V_NAMES = ("x", "y", "z", "w"), ("v_x", "v_y", "v_z")


def _sym_hamilton(p, q, scalar_first: bool = False):
    """The Hamilton product of two sympy 4-vectors (x, y, z, w), scalar last, as a column
    Matrix. ``scalar_first=True``: the formula written for (w, x, y, z), applied to the same
    entries (the scalar-first mistake), its result in that order."""
    import sympy as sp

    if scalar_first:
        (pw, *u), (qw, *v) = p, q
    else:
        (*u, pw), (*v, qw) = p, q
    u, v = sp.Matrix(u), sp.Matrix(v)
    vec, scalar = pw * v + qw * u + u.cross(v), pw * qw - u.dot(v)
    return sp.Matrix([scalar, *vec] if scalar_first else [*vec, scalar])


def _sandwich():
    """(q, v, R(q), q (x) (v, 0) (x) q* and its mistakes) in sympy."""
    import sympy as sp

    from rotations import symbolic as _sym

    q = sp.symbols(_Q_NAMES)
    v = sp.Matrix(sp.symbols(_V_NAMES))
    pure = (v[0], v[1], v[2], 0)
    R = _sym.matrix_from_quaternion(q)
    no_conjugate = _sym_hamilton(_sym_hamilton(q, pure), q)[:3, 0]
    return q, v, R, no_conjugate


@learner_facing
def check_quaternion_matrix_derivation(v_rotated, R_q, hidden: bool = False) -> None:
    """Check the derivation of R(q) from the sandwich product: ``v_rotated``, the vector part
    of q (x) (v, 0) (x) q* (3x1 sympy, in x, y, z, w and v_x, v_y, v_z), must be R(q) v, and
    ``R_q`` (read off it, ``v_rotated.jacobian(v)``) R(q). q is a unit quaternion: an answer
    equal on the unit sphere (|q|^2 = 1 used, or not) is right. Diagnoses: q* (x) v (x) q (the
    inverse rotation), q (x) v (x) q (no conjugate), R_q read off by columns (transposed)."""
    from .symbolic import check_symbolic_matrix

    _, v, R, no_conjugate = _sandwich()
    check_symbolic_matrix(
        v_rotated, R * v, name="v_rotated", unit=_Q_NAMES, hidden=hidden, transposed=None,
        wrong_answers=[
            ("this is R(q)^T v, the inverse rotation: you computed q* (x) v (x) q (or your "
             "product has v x u where it has u x v). The rotation is q (x) (v, 0) (x) q*, q "
             "on the left.", R.T * v),
            ("you multiplied by q on the right, not by its conjugate q* = (-x, -y, -z, w).",
             no_conjugate)])
    check_symbolic_matrix(
        R_q, R, name="R_q", unit=_Q_NAMES, hidden=hidden,
        transposed=("R_q is the transpose of R(q) (the inverse rotation): row i of R(q) holds "
                    "the coefficients of v_x, v_y, v_z in entry i of v_rotated "
                    "(v_rotated.jacobian(v)), not column i."))


def _own_matrix(R_q):
    """The learner's sympy R_q as a function of a numeric q (x, y, z, w), or None when it is
    not a 3x3 sympy matrix in x, y, z, w."""
    import sympy as sp

    if not isinstance(R_q, sp.MatrixBase) or R_q.shape != (3, 3):
        return None
    symbols = sp.symbols(_Q_NAMES)
    by_name = {s.name: s for s in symbols}
    if any(s.name not in by_name for s in R_q.free_symbols):
        return None
    own = R_q.xreplace({s: by_name[s.name] for s in R_q.free_symbols})

    def at(*q):  # evaluated by sympy (no code generated from the learner's expression)
        return np.array(own.evalf(subs=dict(zip(symbols, q, strict=True))), dtype=float)

    return at


@learner_facing
def check_matrix_from_quaternion(student_fn, hidden: bool = False, batch: bool = False,
                                 uses: dict | None = None, task: str | None = None) -> None:
    """Check ``student_fn(q)`` = R(q) for unit quaternions q = (x, y, z, w).

    Diagnoses: q read scalar-first, transposed (the conjugate's matrix), not a rotation.

    ``uses={"R_q": R_q}``: the learner's sympy R(q) of the derivation (``task``). When it is
    wrong, a function that computes it (to rounding, on every single case where it is wrong)
    passes with "fix ``task`` first" (error carried forward).
    """
    ref = _ref.matrix_from_quaternion
    cases = _cases.quaternion_cases("matrix_from_quaternion", hidden, batch)
    own = {}
    name = next(iter(uses)) if uses else None
    if name is not None:
        fn = _own_matrix(student_answer(uses[name], name))
        for case in cases:
            q = np.asarray(case.args[0], dtype=float)
            if fn is not None and q.shape == (4,):
                try:
                    own[id(case)] = np.asarray(fn(*q), dtype=float)
                except Exception:
                    pass
    own_wrong = valid_values(list(own.values()), (3, 3)) and any(
        matrix_error(m, ref(c.args[0])) > MATRIX_ATOL for c in cases if (m := own.get(id(c)))
        is not None)
    carried = []

    def judge(case, value, expected):
        (q,) = case.args
        verdict = judge_array(value, expected, case, [
            (diagnose.QUATERNION_ORDER_IN, lambda: ref(q, scalar_first=True)),
        ])
        mine = own.get(id(case))
        if (verdict is not None and verdict.error is not None and own_wrong
                and mine is not None and matrix_error(np.asarray(value, dtype=float), mine)
                <= MATRIX_ATOL):
            carried.append(case)
            return None
        return verdict

    run_check("matrix_from_quaternion", student_fn, cases, ref, judge)
    if carried:
        print(carried_message(task_name(student_fn, "matrix_from_quaternion"), name, task,
                              len(carried), len(cases)))


@learner_facing
def check_quaternion_from_matrix(student_fn, hidden: bool = False, batch: bool = False,
                                 canonical: bool = False) -> None:
    """Check ``student_fn(R)``: the unit quaternion of R, up to sign (w >= 0 if ``canonical``).

    Cases include rotations by pi (w = 0, where a method that divides by w fails) and near pi
    (where reading w from the trace alone loses precision).
    """
    ref = _ref.quaternion_from_matrix

    def judge(case, value, expected):
        return _judge_rotation_quaternion(case, value, expected, [
            ("your quaternion is the conjugate (the inverse rotation R^T): the vector part has "
             "the wrong sign; x = (r32 - r23) / (4 w), not (r23 - r32) / (4 w).",
             lambda: _ref.quaternion_conjugate(expected)),
        ], canonical=canonical)

    def pattern(failures, cases):
        if all(f.case.kind in ("singular", "near") for f in failures) and any(
                f.nan for f in failures):
            return ("NaN at a rotation by pi: there w = cos(pi/2) = 0, and x = (r32 - r23) / "
                    "(4 w) divides by 0. Use the largest of w^2, x^2, y^2, z^2 (read from the "
                    "trace and the diagonal) to decide which component to divide by "
                    "(Shepperd's method).")
        return None

    run_check("quaternion_from_matrix", student_fn,
              rotation_matrix_cases("quaternion_from_matrix", hidden, batch), ref, judge,
              extra_pattern=pattern)


def _check_axis_angle_extraction(task, student_fn, cases, rotation_of, reference, check_ranges):
    """Shared by axis_angle_from_quaternion and axis_angle_from_matrix."""

    def judge(case, value, expected):
        axis_e, angle_e = expected
        if not isinstance(value, (tuple, list)) or len(value) != 2:
            return Verdict(f"returned {type(value).__name__} {value!r:.60}; expected a pair "
                           "(axis, angle): return axis, angle")
        axis, angle = value
        verdict = form_verdict(axis, np.asarray(axis_e), case, "a numpy array (the axis)")
        if verdict is None:
            verdict = form_verdict(np.asarray(angle, dtype=float) if isinstance(
                angle, (list, tuple)) else angle, np.asarray(angle_e), case, "a number")
        R = rotation_of(*case.args)
        if verdict is not None:
            if verdict.nan:
                verdict.diagnosis = (diagnose.arccos_nan(axis, R) or diagnose.arccos_nan(angle, R)
                                     or verdict.diagnosis)
            return verdict
        err = axis_angle_rotation_error(axis, angle, R)
        if err > ROTATION_ATOL:
            diagnosis = diagnose.axis_sign_lost(axis, axis_e, angle_e)
            if diagnosis is None and axis_angle_rotation_error(
                    axis, angle, np.swapaxes(R, -1, -2)) <= ROTATION_ATOL:
                diagnosis = ("your (axis, angle) is the inverse rotation, R^T: the axis points "
                             "the wrong way. With v = (r32 - r23, r13 - r31, r21 - r12) the "
                             "axis is +v / |v|.")
            elif diagnosis is None and axis_angle_rotation_error(
                    axis, np.radians(angle), R) <= ROTATION_ATOL:
                diagnosis = "your angle is in degrees; the task asks for radians."
            return Verdict(f"wrong rotation: R(axis, angle) differs from the input rotation by "
                           f"{err:.3g} (compared by the rotation they build).", diagnosis, err)
        unit = diagnose.non_unit(axis, "axis")
        if unit:
            return Verdict("the axis is not a unit vector.", unit, 0.0)
        if check_ranges:
            t = np.asarray(angle, dtype=float)
            if np.any(t < -1e-12) or np.any(t > np.pi + 1e-12):
                return Verdict(f"the angle {float(np.ravel(t)[0]):.6g} is outside [0, pi].",
                               "the task asks for the angle in [0, pi]: when it is negative, "
                               "flip the axis and the angle, (k, t) -> (-k, -t); above pi use "
                               "(-k, 2 pi - t).", 0.0)
        return None

    run_check(task, student_fn, cases, reference, judge, extra_pattern=_named_singular_pattern,
              singular=diagnose.SINGULAR_AXIS_ANGLE)


def _named_singular_pattern(failures, cases):
    """The diagnosis of arccos leaving its domain or of the axis sign at pi, when one failure
    has it: it is more precise than the general patterns (NaN at a singular input, ...)."""
    arccos = [f for f in failures if (f.verdict.diagnosis or "").startswith(
        diagnose.ARCCOS_NAN[:40])]
    if arccos:
        other_nan = [f for f in failures if f.nan and f not in arccos]
        text = f"at the input '{arccos[0].case.label}': " + arccos[0].verdict.diagnosis
        if other_nan:
            text += (" Other inputs give NaN for another reason (e.g. "
                     f"'{other_nan[0].case.label}'): where sin(alpha) = 0 (at 0 and pi, and "
                     "next to them once arccos has rounded alpha to 0 or pi) a division by "
                     "2 sin(alpha) is 0/0. At 0 any unit axis is right; at pi read the axis "
                     "from R + I = 2 k k^T (its largest column, normalised).")
        return text
    for f in failures:
        if f.verdict.diagnosis == diagnose.AXIS_SIGN_AT_PI:
            return f"at the input '{f.case.label}': " + diagnose.AXIS_SIGN_AT_PI
    return None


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
    judge_choice(answer, "b", _READING_OPTIONS, "scalar_first_reading", why={
        "a": "that is how THIS course's order (x, y, z, w) would read it; the library prints "
             "scalar-first, (w, x, y, z): w = 0.7071 is the first entry and z = 0.7071 the "
             "last, so the axis is z. Reading one order as the other is the scalar-first trap.",
        "c": "w = cos(alpha/2) = 0.7071 means alpha/2 = 45 degrees: the angle is twice that "
             "(the half angle of the quaternion formula).",
        "d": "0.7071^2 + 0.7071^2 = 1 (to the 4 digits printed): it is a unit quaternion.",
    })


# ----------------------------------------------------------------------------------------------
# short answers: the "check yourself" question of lecture 06 (course/06-quaternions.ipynb)
# ----------------------------------------------------------------------------------------------
@learner_facing
def check_quaternion_90_about_y(answer, hidden: bool = False) -> None:
    """q = (x, y, z, w) of a turn by 90 degrees about y, with w > 0: (0, s, 0, s), s = 1/sqrt 2."""
    s = np.sqrt(0.5)
    judge_number(answer, [0.0, s, 0.0, s], "my_q", wrong=short_answers.wrong(
        ("you wrote it scalar FIRST, (w, x, y, z): the scalar-first trap of section 1. This "
         "course stores (x, y, z, w), scalar last: read as (x, y, z, w) your numbers are a "
         "half turn about (1, 0, 1).", [s, 0.0, s, 0.0]),
        ("np.sin and np.cos take radians: np.sin(45) is the sine of 45 rad. Use "
         "np.radians(45) or np.pi / 4 for the half angle.", [0.0, np.sin(45), 0.0, np.cos(45)]),
        ("np.sin and np.cos take radians, and the angle in the formula is the HALF angle: "
         "sin(alpha/2) with alpha/2 = 45 degrees = np.pi / 4.",
         [0.0, np.sin(90), 0.0, np.cos(90)]),
        ("the axis is y, the second component; the third is z.", [0.0, 0.0, s, s]),
        ("this is -q: the same rotation (double cover), but the question asks for w > 0.",
         [0.0, -s, 0.0, -s]),
        ("you used the full angle: q = (a sin(alpha/2), cos(alpha/2)) has the HALF angle "
         "alpha/2 = 45 degrees.", [0.0, 1.0, 0.0, 0.0]),
        ("this is the turn by -90 degrees (the conjugate q*): the vector part is "
         "+a sin(alpha/2).", [0.0, -s, 0.0, s]),
        ("the axis is y, the second component: q = (a_x s, a_y s, a_z s, c).",
         [s, 0.0, 0.0, s]),
    ))
