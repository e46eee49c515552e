r"""Checks for unit quaternions in the notes' order q = (x, y, z, w), scalar w last.

Compared with :mod:`rotations.quaternion`. A quaternion that stands for a rotation is compared
up to sign (q and -q are the same rotation); products and conjugates, which are algebra, are
compared exactly. The notes' formulas (section 6), with s = sin(alpha/2), c = cos(alpha/2)::

    q = (a_x s, a_y s, a_z s, c),  |q| = 1
"""

from __future__ import annotations

import numpy as np

import rotations as _ref

from . import cases as _cases
from . import diagnose, short_answers
from ._core import (
    CheckFailed,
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
    "check_quaternion_inverse",
    "check_quaternion_multiply",
    "check_quaternion_product_identity",
    "check_scalar_first_reading",
    "check_slerp",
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


def _sym_hamilton(p, q):
    """The Hamilton product of two sympy 4-vectors (x, y, z, w), scalar last."""
    import sympy as sp

    u, v = sp.Matrix(p[:3]), sp.Matrix(q[:3])
    vec = p[3] * v + q[3] * u + u.cross(v)
    return sp.Matrix([vec[0], vec[1], vec[2], p[3] * q[3] - u.dot(v)])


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
              _cases.rotation_matrix_cases("quaternion_from_matrix", hidden, batch), ref, judge,
              extra_pattern=pattern)


def _quaternion_pair_cases(topic, hidden, batch):
    gen = _cases.rng(f"quaternion-pairs/{topic}", hidden)
    n = 12 if hidden else 6
    q = gen.normal(size=(2 * n + 8, 4))
    q /= np.linalg.norm(q, axis=-1, keepdims=True)
    C = _cases.Case
    ident = np.array([0.0, 0, 0, 1])
    out = [C("p = identity (0, 0, 0, 1), q = random", (ident, q[0]), kind="special"),
           C("p = random, q = identity (0, 0, 0, 1)", (q[1], ident), kind="special"),
           C("p = (1, 0, 0, 0), q = (0, 1, 0, 0) (i j = k)",
             (np.array([1.0, 0, 0, 0]), np.array([0.0, 1, 0, 0])), kind="special")]
    out += [C(f"p = {np.round(q[2 + 2 * i], 4).tolist()}, q = {np.round(q[3 + 2 * i], 4).tolist()}",
              (q[2 + 2 * i], q[3 + 2 * i])) for i in range(n)]
    if batch:
        out.append(C("p, q = two batches of shape (4, 4)", (q[-8:-4], q[-4:]), kind="batch"))
    return out


@learner_facing
def check_quaternion_multiply(student_fn, hidden: bool = False, batch: bool = False) -> None:
    """Check ``student_fn(p, q)`` = p (x) q, the Hamilton product, so that R(pq) = R(p) R(q).

    With p = (u, p_w), q = (v, q_w): p q = (p_w v + q_w u + u x v, p_w q_w - u . v).
    Compared exactly (no sign freedom: this is algebra). Diagnoses: reversed order (q p),
    scalar-first order, the sign of the cross product or of the dot product.
    """
    ref = _ref.quaternion_multiply

    def judge(case, value, expected):
        p, q = case.args
        verdict = judge_array(value, expected, case, [
            ("you computed q p instead of p q (or the cross product u x v with the wrong sign): "
             "the Hamilton product is not commutative; p q = (p_w v + q_w u + u x v, "
             "p_w q_w - u . v).", lambda: ref(q, p)),
            (diagnose.QUATERNION_ORDER_IN + " (Both p and q, and the result.)",
             lambda: ref(p, q, scalar_first=True)),
            ("your product is -(p q): the same rotation, but the product itself is defined "
             "with p_w q_w - u . v as the scalar part.", lambda: -ref(p, q)),
        ], rotation=False)
        return verdict

    run_check("quaternion_multiply", student_fn,
              _quaternion_pair_cases("quaternion_multiply", hidden, batch), ref, judge)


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


def _slerp_cases(hidden, batch):
    gen = _cases.rng("slerp", hidden)
    n = 10 if hidden else 5
    q = gen.normal(size=(2 * n + 4, 4))
    q /= np.linalg.norm(q, axis=-1, keepdims=True)
    C = _cases.Case
    out = []
    for i in range(n):
        q0, q1 = q[2 * i], q[2 * i + 1]
        t = float(gen.uniform(0.05, 0.95))
        long = " (q0 . q1 < 0: the short way is to -q1)" if q0 @ q1 < 0 else ""
        out.append(C(f"q0 = {np.round(q0, 4).tolist()}, q1 = {np.round(q1, 4).tolist()}, "
                     f"t = {t:.4g}{long}", (q0, q1, t)))
    q0 = q[-1]
    out.append(C("q0 = q1 (t = 0.3)", (q0, q0.copy(), 0.3), kind="singular"))
    close = q0 + 1e-9 * gen.normal(size=4)
    out.append(C("q1 within 1e-9 of q0 (t = 0.5)", (q0, close / np.linalg.norm(close), 0.5),
                 kind="near"))
    out.append(C("t = 0", (q[0], q[1], 0.0), kind="special"))
    out.append(C("t = 1", (q[0], q[1], 1.0), kind="special"))
    if q[2] @ q[3] > 0:
        out.append(C("q1 -> -q1 (q0 . q1 < 0), t = 0.5", (q[2], -q[3], 0.5), kind="special"))
    out.append(C("q1 = -q0 (the same rotation, opposite signs), t = 0.4", (q0, -q0, 0.4),
                 kind="singular"))
    far = q[4] + 1e-9 * gen.normal(size=4)
    out.append(C("q1 within 1e-9 of -q0 (nearly the same rotation, opposite signs), t = 0.7",
                 (q[4], -far / np.linalg.norm(far), 0.7), kind="near"))
    if batch:
        out.append(C("q0 (4, 4), q1 (4, 4), t (4,)", (q[-5:-1], q[-4:], np.linspace(0, 1, 4)),
                     kind="batch"))
    return out


@learner_facing
def check_slerp(student_fn, hidden: bool = False, batch: bool = False) -> None:
    """Check ``student_fn(q0, q1, t)``: slerp the short way, compared as rotations (up to sign).

    slerp(q0, q1; t) = sin((1-t) W)/sin W q0 + sin(t W)/sin W q1 with cos W = |q0 . q1|
    (q1 replaced by -q1 when q0 . q1 < 0). Diagnoses: the long way round, a non-unit result
    (linear interpolation without renormalising), nlerp (normalised but not constant speed),
    NaN when q0 = +-q1 (sin W = 0).
    """
    ref = _ref.slerp

    def judge(case, value, expected):
        q0, q1, t = case.args
        return _judge_rotation_quaternion(case, value, expected, [
            ("you interpolated the LONG way round: when q0 . q1 < 0, replace q1 by -q1 (the "
             "same orientation) so that the path turns by at most 180 degrees.",
             lambda: _long_slerp(q0, q1, t)),
            ("t runs the wrong way: slerp(q0, q1, 0) must be q0 and slerp(q0, q1, 1) q1.",
             lambda: ref(q0, q1, 1 - np.asarray(t))),
            ("you interpolated linearly, (1 - t) q0 + t q1, without renormalising: the result "
             "is not a unit quaternion (it cuts the chord of the sphere). slerp follows the "
             "arc: sin((1-t) W)/sin W q0 + sin(t W)/sin W q1 with cos W = q0 . q1.",
             lambda: _lerp(q0, q1, t, normalise=False)),
            ("you normalised the linear interpolation (nlerp): the right rotations at t = 0 "
             "and 1 and on the way, but not at constant angular speed. slerp follows the arc "
             "at constant speed: sin((1-t) W)/sin W q0 + sin(t W)/sin W q1, cos W = q0 . q1.",
             lambda: _lerp(q0, q1, t, normalise=True)),
        ])

    run_check("slerp", student_fn, _slerp_cases(hidden, batch), ref, judge,
              singular=diagnose.SINGULAR_SLERP)


def _lerp(q0, q1, t, normalise):
    """The mistakes, not the reference: (1 - t) q0 + t q1 the short way, maybe normalised."""
    q0, q1, t = np.asarray(q0, float), np.asarray(q1, float), np.asarray(t, float)
    q1 = np.where((np.sum(q0 * q1, axis=-1) < 0)[..., None], -q1, q1)
    q = (1 - t)[..., None] * q0 + t[..., None] * q1
    return q / np.linalg.norm(q, axis=-1, keepdims=True) if normalise else q


def _long_slerp(q0, q1, t):
    """The mistake, not the reference: slerp along the arc to q1 even when q0 . q1 < 0."""
    q0, q1, t = np.asarray(q0, float), np.asarray(q1, float), np.asarray(t, float)
    d = np.clip(np.sum(q0 * q1, axis=-1), -1, 1)
    om = np.arccos(d)
    s = np.sin(om)
    return (np.sin((1 - t) * om) / s)[..., None] * q0 + (np.sin(t * om) / s)[..., None] * q1



# --------------------------------------------------------------------------------- inverse
def _inverse_cases(hidden, batch):
    gen = _cases.rng("quaternion-inverse", hidden)
    C = _cases.Case
    n = 10 if hidden else 5
    q = gen.normal(size=(n + 4, 4))
    q /= np.linalg.norm(q, axis=-1, keepdims=True)
    scale = gen.uniform(0.3, 3.0, n + 4)
    out = [C("q = [0, 0, 0, 2] (|q| = 2)", (np.array([0.0, 0, 0, 2]),), kind="special"),
           C("q = [1, 0, 0, 1] (|q| = sqrt 2)", (np.array([1.0, 0, 0, 1]),), kind="special"),
           C(f"q = {np.round(q[0], 4).tolist()} (a unit quaternion)", (q[0],))]
    out += [C(f"q = {np.round(q[i] * scale[i], 4).tolist()} (|q| = {scale[i]:.4g})",
              (q[i] * scale[i],)) for i in range(1, n + 1)]
    if batch:
        out.append(C("q = a batch of shape (3, 4) (non-unit)",
                     (q[-3:] * scale[-3:, None],), kind="batch"))
    return out


def _quaternion_inverse(q):
    q = np.asarray(q, dtype=float)
    return _ref.quaternion_conjugate(q) / np.sum(q * q, axis=-1, keepdims=True)


@learner_facing
def check_quaternion_inverse(student_fn, hidden: bool = False, batch: bool = False) -> None:
    """Check ``student_fn(q)`` = q^-1 = q* / |q|^2 for any non-zero q (not only unit ones).

    Compared exactly (algebra: q q^-1 = (0, 0, 0, 1)). Diagnoses: the conjugate q* (the
    inverse of a UNIT quaternion only), q* / |q| (the norm not squared), the scalar part
    negated instead of the vector part, scalar-first order.
    """

    def judge(case, value, expected):
        (q,) = case.args
        q = np.asarray(q, dtype=float)
        n2 = np.sum(q * q, axis=-1, keepdims=True)
        conj = _ref.quaternion_conjugate(q)
        return judge_array(value, expected, case, [
            ("you returned the conjugate q* = (-x, -y, -z, w): it is the inverse only of a UNIT "
             "quaternion. For any q, q q* = |q|^2 (0, 0, 0, 1), so q^-1 = q* / |q|^2.", conj),
            ("you divided the conjugate by |q|; q q* = |q|^2, so divide by the SQUARED norm: "
             "q^-1 = q* / |q|^2.", lambda: conj / np.sqrt(n2)),
            ("you negated the scalar part w; the conjugate negates the VECTOR part: "
             "q^-1 = (-x, -y, -z, w) / |q|^2 (w is the last entry).", lambda: -expected),
            ("you negated the wrong entries: with q = (x, y, z, w) the scalar is the LAST "
             "entry; q^-1 = (-x, -y, -z, w) / |q|^2.", lambda: q * [1, -1, -1, -1] / n2),
        ], rotation=False)

    run_check("quaternion_inverse", student_fn, _inverse_cases(hidden, batch),
              _quaternion_inverse, judge)


# ------------------------------------------------------------------ the product, symbolically
def _sym_pq():
    import sympy as sp

    p = sp.symbols("p1 p2 p3 p4", real=True)
    q = sp.symbols("q1 q2 q3 q4", real=True)
    return sp, p, q


def _hamilton_sym(p, q, scalar_first=False):
    import sympy as sp

    if scalar_first:  # the formula written for (w, x, y, z), applied to (x, y, z, w) entries
        (pw, *u), (qw, *v) = p, q
    else:
        (*u, pw), (*v, qw) = p, q
    u, v = sp.Matrix(u), sp.Matrix(v)
    vec = pw * v + qw * u + u.cross(v)
    scal = pw * qw - u.dot(v)
    return list(vec) + [scal] if not scalar_first else [scal] + list(vec)


def _homogeneous_R(q):
    """R(q) |q|^2, the rotation matrix of q scaled by |q|^2: polynomial in the entries of q,
    and R_h(p q) = R_h(p) R_h(q) holds identically (|p q|^2 = |p|^2 |q|^2)."""
    import sympy as sp

    x, y, z, w = q
    return sp.Matrix([
        [w**2 + x**2 - y**2 - z**2, 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), w**2 - x**2 + y**2 - z**2, 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), w**2 - x**2 - y**2 + z**2]])


@learner_facing
def check_quaternion_product_identity(pq, hidden: bool = False) -> None:
    """Check a symbolic Hamilton product ``pq`` (4 entries, in the symbols p1..p4, q1..q4 with
    p = (p1, p2, p3, p4) = (x, y, z, w), scalar last) by the identity it must satisfy:

        R(p (x) q) = R(p) R(q),

    proven by ``sympy.expand`` on the polynomial form R_h(q) = |q|^2 R(q), for which the
    identity holds for all p, q, unit or not. Both p q and -(p q) pass (the same rotation).
    Diagnoses: the reversed product q p (R(q) R(p)), the product formula written for
    scalar-first quaternions, a sign of the cross or dot product.
    """
    import sympy as sp

    pq = student_answer(pq, "pq")
    name = "pq"
    if pq is None:
        raise CheckFailed(f"{name}: not answered yet: it is still None. Assign your answer to "
                          f"{name} in the cell above (and run that cell).") from None
    if isinstance(pq, sp.MatrixBase):
        entries = list(pq)
    elif isinstance(pq, (list, tuple)):
        entries = list(pq)
    else:
        raise CheckFailed(f"{name}: your answer is a {type(pq).__name__}; expected a sympy "
                          "Matrix of the 4 entries (x, y, z, w) of p q, e.g. "
                          "sp.Matrix([x, y, z, w]).") from None
    if len(entries) != 4:
        raise CheckFailed(f"{name}: your answer has {len(entries)} entries; expected 4, "
                          "(x, y, z, w) of the product.") from None
    _, p, q = _sym_pq()
    by_name = {s.name: s for s in (*p, *q)}
    try:
        entries = [sp.sympify(e) for e in entries]
    except (sp.SympifyError, TypeError):
        raise CheckFailed(f"{name}: its entries must be sympy expressions in p1..p4, q1..q4."
                          ) from None
    free = set().union(*(e.free_symbols for e in entries))
    unknown = sorted(s.name for s in free if s.name not in by_name)
    if unknown:
        raise CheckFailed(f"{name}: your answer uses the symbol(s) {', '.join(unknown)}; the "
                          "question's symbols are p1, p2, p3, p4, q1, q2, q3, q4 (use the ones "
                          "defined in the cell).") from None
    entries = [e.xreplace({s: by_name[s.name] for s in e.free_symbols}) for e in entries]
    Rp, Rq = _homogeneous_R(p), _homogeneous_R(q)
    residual = (_homogeneous_R(entries) - Rp * Rq).expand()
    if residual == sp.zeros(3, 3):
        print(f"{name}: correct: R(p q) = R(p) R(q) holds identically (sympy expand)")
        return
    lines = [f"{name}: R(pq) - R(p) R(q) is not zero, so pq is not the Hamilton product p q.",
             f"Your pq: {sp.Matrix(entries).T}"]
    i, j = next((i, j) for i in range(3) for j in range(3) if residual[i, j] != 0)
    lines.append(f"Entry [{i}, {j}] of |p|^2 |q|^2 (R(pq) - R(p) R(q)) expands to "
                 f"{str(residual[i, j])[:200]}.")
    candidates = [
        ("you computed q p, the product in the other order: R(q p) = R(q) R(p). The Hamilton "
         "product is not commutative; with p = (u, p4), q = (v, q4): p q = (p4 v + q4 u + "
         "u x v, p4 q4 - u . v).", _hamilton_sym(q, p)),
        ("your formula is the product for SCALAR-FIRST quaternions (w, x, y, z) applied to "
         "entries ordered (x, y, z, w): here the scalar is the LAST entry, p4 and q4.",
         _hamilton_sym(p, q, scalar_first=True)),
        ("the sign of the dot product is wrong: the scalar part is p4 q4 - u . v.",
         _hamilton_sym(p, q)[:3] + [p[3] * q[3] + sp.Matrix(p[:3]).dot(sp.Matrix(q[:3]))]),
    ]
    for message, cand in candidates:
        if all(sp.expand(a - b) == 0 for a, b in zip(entries, cand, strict=True)) or all(
                sp.expand(a + b) == 0 for a, b in zip(entries, cand, strict=True)):
            lines.append(f"Diagnosis: {message}")
            break
    raise CheckFailed("\n".join(lines)) from None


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
# short answers: the "check yourself" questions of lecture 06 (course/06-quaternions.ipynb)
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


@learner_facing
def check_long_way_angle(answer, hidden: bool = False) -> None:
    """The turn (degrees) of slerp from q0 to q1 = -0.6 q0 + ... WITHOUT flipping q1.

    With q0 . q1 = cos(Omega) = -0.6 the arc on S^3 has Omega = arccos(-0.6) = 126.87 deg and
    the frames turn by 2 Omega = 253.74 deg, the long way; flipping q1 gives 360 - 253.74.
    """
    omega = np.degrees(np.arccos(-0.6))
    judge_number(answer, 2 * omega, "my_turn", unit=" degrees", wrong=short_answers.wrong(
        ("that is the turn the SHORT way (slerp to -q1); the question asks for the arc to q1 "
         "itself, q0 . q1 = -0.6 < 0.", 360 - 2 * omega),
        ("that is the angle Omega of the arc on the unit sphere S^3; the frames turn by "
         "TWICE it (a quaternion holds the half angle).", omega),
        ("that is in radians; the question asks for degrees.", 2 * np.arccos(-0.6)),
        ("that is the arc Omega on S^3, in radians: the question asks for the turn of the "
         "frames, TWICE the arc, in degrees.", np.arccos(-0.6)),
        ("arccos(+0.6) is the arc to -q1, the short way; the formula applied to q1 as it is "
         "uses q0 . q1 = -0.6, and the frames turn by TWICE the arc.",
         np.degrees(np.arccos(0.6))),
    ))


@learner_facing
def check_quaternion_rate(answer, hidden: bool = False) -> None:
    """The choice: which product gives q-dot for a SPATIAL angular velocity omega_s."""
    judge_choice(answer, "a", {
        "a": "q_dot = 1/2 (omega_s, 0) (x) q",
        "b": "q_dot = 1/2 q (x) (omega_s, 0)",
        "c": "q_dot = (omega_s, 0) (x) q",
    }, "my_choice", why=short_answers.why({
        "b": "q (x) (omega, 0) is the rate for the BODY angular velocity omega_b (in the "
             "moving frame); for omega_s, expressed in the fixed frame, the pure quaternion "
             "multiplies from the left.",
        "c": "the factor 1/2 is there because q holds the half angle: turning by d alpha "
             "moves q by d alpha / 2 on the unit sphere.",
    }))

__all__ += ["check_long_way_angle", "check_quaternion_90_about_y", "check_quaternion_rate"]
