r"""Checks for exponential coordinates (notes, section 8), against rotations.exponential.

::

    [w] = [[0, -w3, w2], [w3, 0, -w1], [-w2, w1, 0]],   [w] v = w x v
    exp([w]) = I + sin(t) [w_hat] + (1 - cos t) [w_hat]^2,   w = w_hat t, t = |w|
    log(R) = w = w_hat t with t in [0, pi]   (the VECTOR w, not the matrix [w])

log answers are compared by the rotation exp_so3(w) they build, so at t = pi both w and -w
are right; with ``check_ranges`` |w| <= pi is required as well.

Rigid motions (SE(3)): a twist xi = (omega, v) (angular part first, as in Modern Robotics)::

    exp([xi]) = [[exp([omega]), V v], [0, 1]],
    V = I + ((1 - cos t)/t^2) [omega] + ((t - sin t)/t^3) [omega]^2,   t = |omega|

(V = I at omega = 0: a pure translation), and log_se3 back: omega = log_so3(R), v = V^-1 d,
compared by the transform exp_se3(xi) it builds.
"""

from __future__ import annotations

import numpy as np

import rotations as _ref

from . import cases as _cases
from . import diagnose, short_answers
from ._core import (
    CheckFailed,
    Verdict,
    call_student,
    closed_form_note,
    form_verdict,
    judge_array,
    learner_facing,
    run_check,
    student_answer,
)
from ._forward import carried_message
from .answers import judge_choice, judge_number
from .compare import MATRIX_ATOL, ROTATION_ATOL, matrix_error

__all__ = ["check_exp_se3", "check_exp_series", "check_exp_so3", "check_log_pi_count",
           "check_log_se3", "check_log_so3", "check_skew", "check_unskew"]


def _vector_cases(topic, hidden, batch):
    gen = _cases.rng(f"vectors/{topic}", hidden)
    n = 12 if hidden else 6
    C = _cases.Case
    out = [C("w = [0, 0, 0]", (np.zeros(3),), kind="singular"),
           C("w = [1, 2, 3]", (np.array([1.0, 2.0, 3.0]),), kind="special")]
    out += [C(f"w = {np.round(w, 4).tolist()}", (w,)) for w in gen.normal(size=(n, 3))]
    if batch:
        out.append(C("w = a batch of shape (4, 3)", (gen.normal(size=(4, 3)),), kind="batch"))
    return out


def _rotation_vector_cases(topic, hidden, batch):
    """w = axis * angle for the axis-angle cases (0, pi, near 0 and pi, random, batch)."""
    out = []
    for c in _cases.axis_angle_cases(topic, hidden, batch):
        axis, angle = c.args
        w = np.asarray(axis) * np.asarray(angle)[..., None]
        out.append(_cases.Case(c.label.replace("axis = ", "w = axis * angle, axis = "), (w,),
                               kind=c.kind))
    if hidden:
        out.append(_cases.Case("w = [0, 0, 4] (|w| > pi)", (np.array([0.0, 0, 4.0]),),
                               kind="special"))
        out.append(_cases.Case("w = [1e-12, -2e-12, 0] (a tiny rotation)",
                               (np.array([1e-12, -2e-12, 0.0]),), kind="near"))
    return out


@learner_facing
def check_skew(student_fn, hidden: bool = False, batch: bool = False) -> None:
    """Check ``student_fn(w)`` = [w] = [[0, -w3, w2], [w3, 0, -w1], [-w2, w1, 0]]."""

    def judge(case, value, expected):
        return judge_array(value, expected, case, [
            ("your matrix is -[w] (the transpose): [w] v must equal np.cross(w, v); the "
             "entry [0, 1] is -w3.", lambda: -np.asarray(expected)),
        ], rotation=False)

    run_check("skew", student_fn, _vector_cases("skew", hidden, batch), _ref.skew, judge)


def _coefficients(t):
    """sin(t)/t and (1 - cos t)/t^2 of Rodrigues' formula in w, with their limits at 0."""
    if t < 1e-4:
        return 1.0 - t * t / 6.0, 0.5 - t * t / 24.0
    return np.sin(t) / t, 2.0 * np.sin(t / 2.0) ** 2 / (t * t)


def _own_skews(uses, inputs):
    """The learner's skew on every input (called unconditionally), the skews it gave (None
    where it raised or gave no finite 3x3), and whether to build on them: wrong somewhere,
    finite everywhere and input-dependent."""
    fn = (uses or {}).get("skew")
    if fn is None:
        return [], False
    own = _own_values(fn, [np.asarray(x, dtype=float).copy() for x in inputs], (3, 3))
    usable = all(W is not None for W in own) and _input_dependent(own) and any(
        matrix_error(W, _ref.skew(x)) > MATRIX_ATOL for W, x in zip(own, inputs, strict=True))
    return own, usable


@learner_facing
def check_exp_so3(student_fn, hidden: bool = False, batch: bool = False,
                  uses: dict | None = None) -> None:
    """Check ``student_fn(w)`` = exp([w]) (Rodrigues' formula) for rotation vectors w.

    Cases include w = 0 (where dividing by |w| gives NaN), tiny and near-pi rotations.
    ``uses={"skew": skew}`` (task 1): called on every w; an exp_so3 equal to Rodrigues'
    formula with the learner's own (wrong, input-dependent) skew passes (error carried
    forward).
    """
    ref = _ref.exp_so3
    cases = _rotation_vector_cases("exp_so3", hidden, batch)
    singles = [c for c in cases if not c.is_batch]
    own, usable = _own_skews(uses, [c.args[0] for c in singles])
    own_by_case = {id(c): W for c, W in zip(singles, own, strict=True)} if own else {}
    carried = []

    def judge(case, value, expected):
        verdict = _judge_exp_so3(case, value, expected)
        W = own_by_case.get(id(case))
        if verdict is not None and usable and W is not None and verdict.error is not None:
            A, B = _coefficients(float(np.linalg.norm(case.args[0])))
            if matrix_error(value, np.eye(3) + A * W + B * (W @ W)) <= MATRIX_ATOL:
                carried.append(case)
                return None
        return verdict

    def _judge_exp_so3(case, value, expected):
        (w,) = case.args
        w = np.asarray(w, dtype=float)
        t = np.linalg.norm(w, axis=-1)
        return judge_array(value, expected, case, [
            ("you used w itself where the formula needs the unit axis w_hat = w / |w|: "
             "R = I + sin(t) [w_hat] + (1 - cos t) [w_hat]^2 with t = |w|.",
             lambda: np.eye(3) + np.sin(t)[..., None, None] * _ref.skew(w)
             + (1 - np.cos(t))[..., None, None] * _ref.skew(w) @ _ref.skew(w)),
        ])

    def pattern(failures, cases):
        for f in failures:
            if f.nan and not np.any(np.asarray(f.case.args[0], dtype=float)):
                return ("NaN at w = 0: sin(t)/t and (1 - cos t)/t^2 (or w / |w|) are 0/0 there. "
                        "Their limits are 1 and 1/2, and e^[0] = I: handle t = |w| = 0 (and "
                        "tiny t, with the first terms of the series 1 - t^2/6 and "
                        "1/2 - t^2/24) separately.")
        return None

    closed_form_note(student_fn, "exp_so3", ["scipy.linalg.expm"],
                     "what the closed form gets right: w = 0 exactly, tiny angles and angles "
                     "near pi, to rounding")
    run_check("exp_so3", student_fn, cases, ref, judge, extra_pattern=pattern,
              singular=diagnose.SINGULAR_EXP)
    if carried:
        print(_carried_message("exp_so3", "skew", carried, len(cases)))


@learner_facing
def check_log_so3(student_fn, hidden: bool = False, batch: bool = False,
                  check_ranges: bool = True) -> None:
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
            return Verdict(f"returned a matrix of shape {np.shape(value)}; expected the vector "
                           f"w of shape {expected.shape}.",
                           "you returned the matrix logarithm [w] = [w_hat] theta (in so(3)); "
                           "the task asks for the exponential coordinates, the VECTOR "
                           "w = w_hat theta: read it off as (W[2, 1], W[0, 2], W[1, 0]).")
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
            if np.all(np.abs(np.linalg.norm(w, axis=-1) - 1) < 1e-9) and np.any(
                    np.abs(theta - 1) > 1e-6) and matrix_error(
                    ref_exp(w * theta[..., None]), R) <= ROTATION_ATOL:
                diagnosis = ("you returned the unit axis w_hat; the exponential coordinates "
                             "are w_hat * theta (the axis times the angle).")
            elif matrix_error(ref_exp(-w), R) <= ROTATION_ATOL:
                diagnosis = ("your w is the inverse rotation (-w): with v = (r32 - r23, "
                             "r13 - r31, r21 - r12) the axis is +v / |v|.")
            if diagnosis is None and w.shape == (3,):
                t_w, t_e = np.linalg.norm(w), np.linalg.norm(expected)
                diagnosis = diagnose.axis_sign_lost(w / t_w if t_w else w,
                                                    expected / t_e if t_e else expected, t_w)
            return Verdict(f"wrong rotation: exp_so3(your w) differs from R by {err:.3g}.",
                           diagnosis, err)
        if check_ranges and np.any(np.linalg.norm(w, axis=-1) > np.pi + 1e-12):
            return Verdict(f"|w| = {float(np.max(np.linalg.norm(w, axis=-1))):.6g} > pi.",
                           "the task asks for |w| <= pi: the angle theta in [0, pi].", 0.0)
        return None

    from .quaternion import _named_singular_pattern

    ref_exp = _ref.exp_so3
    run_check("log_so3", student_fn,
              _cases.rotation_matrix_cases("log_so3", hidden, batch)
              + _cases.rounding_cases("log_so3", hidden), ref, judge,
              extra_pattern=_named_singular_pattern, singular=diagnose.SINGULAR_LOG)


# ------------------------------------------------------------------------------------ unskew
def _skew_cases(hidden, batch):
    C = _cases.Case
    gen = _cases.rng("unskew", hidden)
    out = [C(f"W = skew({c.args[0].tolist() if c.args[0].ndim == 1 else 'a batch (4, 3)'})",
             (_ref.skew(c.args[0]),), kind=c.kind)
           for c in _vector_cases("unskew", hidden, batch)]
    W = _ref.skew(gen.normal(size=3))
    out.append(C("W = a skew matrix plus rounding noise of size 1e-13", (
        W + 1e-13 * gen.normal(size=(3, 3)),), kind="special"))
    return out


@learner_facing
def check_unskew(student_fn, hidden: bool = False, batch: bool = False) -> None:
    """Check ``student_fn(W)`` = w with [w] = W: w = (W[2, 1], W[0, 2], W[1, 0]).

    Diagnoses: -w (the entries of the other triangle), the upper triangle read row by row,
    a matrix returned.
    """

    def reference(W):
        return _ref.unskew(W, tol=1e-6)

    def judge(case, value, expected):
        (W,) = case.args
        W = np.asarray(W, dtype=float)
        return judge_array(value, expected, case, [
            ("your vector is -w: you read the entries of the other triangle. [w] has -w3 at "
             "[0, 1]; w = (W[2, 1], W[0, 2], W[1, 0]).", lambda: -np.asarray(expected)),
            ("you read the upper triangle row by row, (W[0, 1], W[0, 2], W[1, 2]) = "
             "(-w3, w2, -w1); w = (W[2, 1], W[0, 2], W[1, 0]).",
             lambda: np.stack([W[..., 0, 1], W[..., 0, 2], W[..., 1, 2]], axis=-1)),
            ("you read the lower triangle row by row, (W[1, 0], W[2, 0], W[2, 1]) = "
             "(w3, -w2, w1); w = (W[2, 1], W[0, 2], W[1, 0]).",
             lambda: np.stack([W[..., 1, 0], W[..., 2, 0], W[..., 2, 1]], axis=-1)),
        ], rotation=False, atol=1e-12)

    run_check("unskew", student_fn, _skew_cases(hidden, batch), reference, judge)


# ----------------------------------------------------------------------- SE(3): exp and log
def _twist_cases(topic, hidden, batch):
    gen = _cases.rng(f"twists/{topic}", hidden)
    C = _cases.Case
    n = 10 if hidden else 5
    k = _cases.random_unit_vectors(gen, n + 4)
    v = gen.normal(size=(n + 6, 3))
    out = [C(f"xi = (omega = [0, 0, 0], v = {np.round(v[0], 4).tolist()}) (a pure "
             "translation)", (np.concatenate([np.zeros(3), v[0]]),), kind="singular"),
           C("xi = (omega = [0, 0, pi/2], v = [1, 0, 0])",
             (np.array([0.0, 0, np.pi / 2, 1.0, 0, 0]),), kind="special"),
           C(f"xi = (omega = pi * {np.round(k[0], 4).tolist()}, v = "
             f"{np.round(v[1], 4).tolist()}) (|omega| = pi)",
             (np.concatenate([np.pi * k[0], v[1]]),), kind="singular"),
           C(f"xi = (omega = 1e-9 * {np.round(k[1], 4).tolist()}, v = "
             f"{np.round(v[2], 4).tolist()}) (|omega| = 1e-9)",
             (np.concatenate([1e-9 * k[1], v[2]]),), kind="near")]
    for i in range(2, n + 2):
        t = float(gen.uniform(0.1, 3.0))
        out.append(C(f"xi = (omega = {np.round(t * k[i], 4).tolist()}, v = "
                     f"{np.round(v[i + 1], 4).tolist()})",
                     (np.concatenate([t * k[i], v[i + 1]]),)))
    if batch:
        out.append(C("xi = a batch of shape (4, 6)", (np.concatenate(
            [k[-4:] * gen.uniform(0.1, 3, (4, 1)), gen.normal(size=(4, 3))], axis=-1),),
            kind="batch"))
    return out


def _H(R, d):
    R, d = np.asarray(R, float), np.asarray(d, float)
    H = np.zeros(R.shape[:-2] + (4, 4))
    H[..., :3, :3] = R
    H[..., :3, 3] = d
    H[..., 3, 3] = 1.0
    return H


def _V(w, sign=1.0):
    w = np.asarray(w, dtype=float)
    t = np.linalg.norm(w, axis=-1)[..., None, None]
    W = _ref.skew(w)
    with np.errstate(all="ignore"):
        B = np.where(t > 1e-6, (1 - np.cos(t)) / np.where(t > 0, t, 1) ** 2, 0.5 - t**2 / 24)
        C = np.where(t > 1e-4, (t - np.sin(t)) / np.where(t > 0, t, 1) ** 3, 1 / 6 - t**2 / 120)
    return np.eye(3) + sign * B * W + C * (W @ W)


_PURE_TRANSLATION = (
    "NaN at omega = 0 (a pure translation): the coefficients (1 - cos t)/t^2 and "
    "(t - sin t)/t^3 of V are 0/0 there. Their limits are 1/2 and 1/6, and [omega] = 0, so "
    "V = I and H = [[I, v], [0, 1]]: handle |omega| = 0 (or tiny) separately, e.g. with the "
    "first terms of their Taylor series below 1e-4."
)


def _twist_nan_pattern(failures, cases):
    for f in failures:
        args = f.case.args
        if f.nan and args and np.shape(args[0]) in ((6,), (4, 4)):
            x = np.asarray(args[0], float)
            pure = (np.all(x[:3] == 0) if x.shape == (6,)
                    else np.allclose(x[:3, :3], np.eye(3), atol=0, rtol=0))
            if pure:
                value = np.asarray(f.outcome.value, dtype=float)
                if value.shape == (4, 4) and not np.isfinite(value[:3, :3]).all():
                    return ("NaN at omega = 0 (a pure translation) in the ROTATION block: "
                            "e^[omega] with sin(t)/t and (1 - cos t)/t^2 is 0/0 at t = 0 (check "
                            "your exp_so3 at w = 0, where it must return I). "
                            + _PURE_TRANSLATION.split(": ", 1)[1])
                return _PURE_TRANSLATION
    return None


def _own_values(fn, inputs, shape):
    """Call the learner's earlier function on every input (unconditionally, in order) and keep
    each answer as a float array of ``shape``, or None when it raised or has another form."""
    values = []
    for x in inputs:
        outcome = call_student(fn, x)
        try:
            value = None if outcome.raised else np.asarray(outcome.value, dtype=float)
        except (TypeError, ValueError):
            value = None
        values.append(value if value is not None and value.shape == shape
                      and np.isfinite(value).all() else None)
    return values


def _input_dependent(values) -> bool:
    """At least two different answers among the learner's (constant answers earn no credit)."""
    found = [v for v in values if v is not None]
    return any(matrix_error(a, found[0]) > 1e-6 for a in found[1:])


def _carried_message(task, earlier, carried, n):
    return carried_message(task, earlier, _TASKS_08.get(earlier), len(carried), n)


#: The task of assignment 08 that writes each earlier function (for "fix task N first").
_TASKS_08 = {"skew": 1, "exp_so3": 3, "log_so3": 4}


@learner_facing
def check_exp_se3(student_fn, uses: dict | None = None, hidden: bool = False,
                  batch: bool = False) -> None:
    """Check ``student_fn(xi)`` = exp([xi]) (4, 4) for twists xi = (omega, v), angular first.

    ``uses={"exp_so3": exp_so3}``: the learner's exp_so3 is called on every omega; when it is
    wrong (but gives rotations that change with omega) and exp_se3 is right for it (rotation
    block = their exp_so3, translation V v right), the case passes (error carried forward).

    Cases: a pure translation (omega = 0), |omega| = pi, |omega| = 1e-9, random. Diagnoses:
    V left out (the translation is v instead of V v), omega and v swapped, the sign of the
    [omega] term of V, the translation R v, NaN at omega = 0.
    """
    ref = _ref.exp_se3
    cases = _twist_cases("exp_se3", hidden, batch)
    singles = [c for c in cases if not c.is_batch]
    earlier = (uses or {}).get("exp_so3")
    own = (_own_values(earlier, [np.asarray(c.args[0])[:3].copy() for c in singles], (3, 3))
           if earlier is not None else [])
    pairs = list(zip(singles, own, strict=True)) if own else []
    own_by_case = {id(c): R for c, R in pairs}
    own_wrong = any(R is None or matrix_error(R, _ref.exp_so3(np.asarray(c.args[0])[:3]))
                    > MATRIX_ATOL for c, R in pairs)
    own_valid = bool(own) and all(R is not None for R in own) and _input_dependent(own)
    skews, skew_usable = _own_skews(uses, [np.asarray(c.args[0])[:3] for c in singles])
    skew_by_case = {id(c): W for c, W in zip(singles, skews, strict=True)} if skews else {}
    carried, carried_skew = [], []

    def judge(case, value, expected):
        verdict = _judge_exp_se3(case, value, expected)
        if verdict is None or verdict.error is None:
            return verdict
        mine = own_by_case.get(id(case))
        R = mine if (own_wrong and own_valid and mine is not None) else expected[:3, :3]
        if own_wrong and own_valid and mine is not None and matrix_error(
                value, _H(mine, expected[:3, 3])) <= MATRIX_ATOL:
            carried.append(case)
            return None
        W = skew_by_case.get(id(case))
        if skew_usable and W is not None:
            xi = np.asarray(case.args[0], dtype=float)
            t = float(np.linalg.norm(xi[:3]))
            B = 0.5 - t * t / 24.0 if t < 1e-4 else (1.0 - np.cos(t)) / (t * t)
            C = 1.0 / 6.0 - t * t / 120.0 if t < 1e-4 else (t - np.sin(t)) / t**3
            V = np.eye(3) + B * W + C * (W @ W)
            A2, B2 = _coefficients(t)
            for rot in (R, np.eye(3) + A2 * W + B2 * (W @ W)):
                if matrix_error(value, _H(rot, V @ xi[3:])) <= MATRIX_ATOL:
                    carried_skew.append(case)
                    return None
        return verdict

    run_check("exp_se3", student_fn, cases, ref, judge, extra_pattern=_twist_nan_pattern)
    if carried:
        print(_carried_message("exp_se3", "exp_so3", carried, len(cases)))
    if carried_skew:
        print(_carried_message("exp_se3", "skew", carried_skew, len(cases)))


def _judge_exp_se3(case, value, expected):
    ref = _ref.exp_se3
    (xi,) = case.args
    xi = np.asarray(xi, dtype=float)
    w, v = xi[..., :3], xi[..., 3:]
    R = _ref.exp_so3(w)
    return judge_array(value, expected, case, [
        ("the V matrix is left out: the translation of e^[xi] is V v, not v, with "
         "V = I + ((1 - cos t)/t^2) [omega] + ((t - sin t)/t^3) [omega]^2, t = |omega| "
         "(the point moves along a screw, not a straight line).", lambda: _H(R, v)),
        ("omega and v are swapped: a twist is xi = (omega, v), the ANGULAR part first "
         "(xi[:3] = omega, xi[3:] = v), as in Modern Robotics.",
         lambda: ref(np.concatenate([v, w], axis=-1))),
        ("the [omega] term of V has the wrong sign (you used V^T): "
         "V = I + ((1 - cos t)/t^2) [omega] + ((t - sin t)/t^3) [omega]^2.",
         lambda: _H(R, (_V(w, -1.0) @ v[..., None])[..., 0])),
        ("your translation is R v; it is V v with V = I + ((1 - cos t)/t^2) [omega] + "
         "((t - sin t)/t^3) [omega]^2.", lambda: _H(R, (R @ v[..., None])[..., 0])),
    ], rotation=False)


def _transform_cases(hidden, batch):
    C = _cases.Case
    out = []
    for c in _twist_cases("log_se3", hidden, batch):
        H = _ref.exp_se3(c.args[0])
        out.append(C(c.label.replace("xi = ", "H = exp_se3 of xi = ", 1), (H,), kind=c.kind))
    return out


@learner_facing
def check_log_se3(student_fn, uses: dict | None = None, hidden: bool = False,
                  batch: bool = False) -> None:
    """Check ``student_fn(H)`` -> xi = (omega, v) (6,) with exp_se3(xi) = H and |omega| <= pi.

    ``uses={"log_so3": log_so3}``: the learner's log_so3 is called on every R; when it is wrong
    (but finite and input-dependent) and log_se3 returns (their omega, V(their omega)^-1 d),
    the case passes (error carried forward).

    Compared by the transform exp_se3(xi) builds (at |omega| = pi both signs of omega are
    right). Diagnoses: v = d (V^-1 left out), (v, omega) order, the 4x4 matrix [xi] returned,
    NaN at a pure translation.
    """
    ref = _ref.log_se3
    cases = _transform_cases(hidden, batch)
    singles = [c for c in cases if not c.is_batch]
    earlier = (uses or {}).get("log_so3")
    own = (_own_values(earlier, [np.asarray(c.args[0])[:3, :3].copy() for c in singles], (3,))
           if earlier is not None else [])
    pairs = list(zip(singles, own, strict=True)) if own else []
    own_by_case = {id(c): w for c, w in pairs}
    own_wrong = any(w is None or matrix_error(_ref.exp_so3(w), np.asarray(c.args[0])[:3, :3])
                    > ROTATION_ATOL for c, w in pairs)
    own_valid = bool(own) and all(w is not None for w in own) and _input_dependent(own)
    skews, skew_usable = _own_skews(
        uses, [_ref.log_so3(np.asarray(c.args[0])[:3, :3]) for c in singles])
    skew_by_case = {id(c): W for c, W in zip(singles, skews, strict=True)} if skews else {}
    carried, carried_skew = [], []

    def judge(case, value, expected):
        verdict = _judge(case, value, expected)
        if verdict is None or verdict.error is None:
            return verdict
        mine = own_by_case.get(id(case))
        d = np.asarray(case.args[0], dtype=float)[:3, 3]
        tol = 1e-9 * max(1.0, float(np.abs(d).max()))
        if verdict is not None and own_wrong and own_valid and mine is not None:
            mine_xi = np.concatenate([mine, np.linalg.solve(_V(mine), d)])
            if matrix_error(value, mine_xi) <= tol:
                carried.append(case)
                return None
        W = skew_by_case.get(id(case))
        if verdict is not None and skew_usable and W is not None:
            w = _ref.log_so3(np.asarray(case.args[0], dtype=float)[:3, :3])
            t = float(np.linalg.norm(w))
            D = 1.0 / 12.0 + t * t / 720.0 if t < 1e-4 else (
                1.0 - 0.5 * t / np.tan(0.5 * t)) / (t * t)
            B = 0.5 - t * t / 24.0 if t < 1e-4 else (1.0 - np.cos(t)) / (t * t)
            C = 1.0 / 6.0 - t * t / 120.0 if t < 1e-4 else (t - np.sin(t)) / t**3
            candidates = [(np.eye(3) - 0.5 * W + D * (W @ W)) @ d]
            try:
                candidates.append(np.linalg.solve(np.eye(3) + B * W + C * (W @ W), d))
            except np.linalg.LinAlgError:
                pass
            for v in candidates:
                if matrix_error(value, np.concatenate([w, v])) <= tol:
                    carried_skew.append(case)
                    return None
        return verdict

    def _judge(case, value, expected):
        (H,) = case.args
        H = np.asarray(H, dtype=float)
        expected = np.asarray(expected)
        if isinstance(value, np.ndarray) and value.shape[-2:] == (4, 4):
            return Verdict(f"returned a matrix of shape {value.shape}; expected the twist "
                           f"vector xi of shape {expected.shape}.",
                           "you returned the matrix [xi] = [[[omega], v], [0, 0]] (in se(3)); "
                           "the task asks for the 6-vector xi = (omega, v): omega = (W[2, 1], "
                           "W[0, 2], W[1, 0]) of its upper-left block, v = its last column.")
        verdict = form_verdict(value, expected, case)
        if verdict is not None:
            return verdict
        xi = np.asarray(value, dtype=float)
        err = matrix_error(_ref.exp_se3(xi), H)
        if err > ROTATION_ATOL:
            w = xi[..., :3]
            d = H[..., :3, 3]
            diagnosis = diagnose.first_match(xi, [
                ("you returned v = d, the translation itself: the V matrix is left out. With "
                 "omega = log(R), v = V^-1 d, V = I + ((1 - cos t)/t^2) [omega] + "
                 "((t - sin t)/t^3) [omega]^2.", lambda: np.concatenate([w, d], axis=-1)),
                ("your twist is (v, omega); the order is xi = (omega, v), the ANGULAR part "
                 "first.", lambda: np.concatenate([expected[..., 3:], expected[..., :3]],
                                                  axis=-1)),
            ], atol=1e-8)
            return Verdict(f"wrong twist: exp_se3(your xi) differs from H by {err:.3g}.",
                           diagnosis, err)
        if np.any(np.linalg.norm(xi[..., :3], axis=-1) > np.pi + 1e-12):
            return Verdict("|omega| > pi.", "the task asks for |omega| <= pi (omega = "
                           "log_so3(R), the angle in [0, pi]).", 0.0)
        return None

    run_check("log_se3", student_fn, cases, ref, judge, extra_pattern=_twist_nan_pattern)
    if carried:
        print(_carried_message("log_se3", "log_so3", carried, len(cases)))
    if carried_skew:
        print(_carried_message("log_se3", "skew", carried_skew, len(cases)))


# ------------------------------------------------------------- the series, symbolically
def _series_expected(order):
    import sympy as sp

    theta = sp.Symbol("theta")
    a = sum((-1) ** m * theta ** (2 * m + 1) / sp.factorial(2 * m + 1)
            for m in range((order + 1) // 2))
    b = sum((-1) ** m * theta ** (2 * m + 2) / sp.factorial(2 * m + 2)
            for m in range(order // 2))
    return theta, a, b


@learner_facing
def check_exp_series(coef_K, coef_K2, order: int = 9, hidden: bool = False) -> None:
    """Check the coefficients of K and K^2 in sum_{n=0}^{order} (K theta)^n / n!, reduced with
    K^3 = -K (K = [k], k a unit vector): the truncated series of sin(theta) and 1 - cos(theta).

    Both are sympy expressions in ``theta``. Diagnoses: the signs dropped (K^3 = +K: sinh and
    cosh - 1), the closed forms given instead of the sums, the series of cos for 1 - cos, the
    factorials left out, another truncation order.
    """
    import sympy as sp

    from .symbolic import _as_sympy, _rename

    coef_K = student_answer(coef_K, "coef_K")
    coef_K2 = student_answer(coef_K2, "coef_K2")
    theta, a, b = _series_expected(order)
    by_name = {"theta": theta}
    lines = []
    for name, value, expected in (("coef_K", coef_K, a),
                                   ("coef_K2", coef_K2, b)):
        student = _rename(_as_sympy(value, name, matrix=False), by_name, name)
        if sp.expand(student - expected) == 0:
            print(f"{name}: correct")
            continue
        n_terms = (order + 1) // 2 if name == "coef_K" else order // 2
        first = 1 if name == "coef_K" else 2
        unsigned = sum(theta ** (2 * m + first) / sp.factorial(2 * m + first)
                       for m in range(n_terms))
        no_factorial = sum((-1) ** m * theta ** (2 * m + first) for m in range(n_terms))
        closed = sp.sin(theta) if name == "coef_K" else 1 - sp.cos(theta)
        cos_series = 1 - b if name == "coef_K2" else None
        diagnosis = None
        if sp.expand(student - unsigned) == 0:
            diagnosis = ("the signs do not alternate: you used K^3 = +K. For a unit axis "
                         "K^3 = -K (check sp.simplify(K**3 + K) with kx^2 + ky^2 + kz^2 = 1), "
                         "so K^(n+2) = -K^n and the signs alternate (your sum is the series of "
                         "sinh or cosh - 1).")
        elif sp.simplify(student - closed) == 0:
            diagnosis = (f"that is the limit, {closed}; the question asks for the SUM up to "
                         f"n = {order} (a polynomial in theta), whose pattern you then "
                         "recognise.")
        elif cos_series is not None and sp.expand(student - cos_series) == 0:
            diagnosis = ("that is the series of cos(theta) (with the n = 0 term 1); the "
                         "coefficient of K^2 starts at n = 2: theta^2/2! - theta^4/4! + ...")
        elif sp.expand(student - no_factorial) == 0:
            diagnosis = "the factorials are missing: the n-th term is (K theta)^n / n!."
        else:
            poly = sp.Poly(sp.expand(student), theta) if student.is_polynomial(theta) else None
            if poly is not None and poly.degree() != sp.Poly(expected, theta).degree():
                diagnosis = (f"your polynomial has degree {poly.degree()}; summing up to "
                             f"n = {order} gives degree {sp.Poly(expected, theta).degree()}.")
        lines.append(f"{name}: not the coefficient of {'K' if name == 'coef_K' else 'K^2'} in "
                     f"the sum up to n = {order}. Your answer: {student}"
                     + (f"\nDiagnosis: {diagnosis}" if diagnosis else ""))
    if lines:
        raise CheckFailed("\n".join(lines)) from None


@learner_facing
def check_log_pi_count(answer, hidden: bool = False) -> None:
    """The number question: how many w with |w| <= pi have exp([w]) = R_x(pi)? Two: +-pi x."""
    judge_number(answer, 2, "log_pi_count", atol=0.0, wrong=(
        ("at theta = pi the rotation by pi about x equals the rotation by pi about -x "
         "(R(k, pi) = R(-k, pi) = 2 k k^T - I), so both w = pi x and w = -pi x have |w| = pi.",
         1),
    ))


# ----------------------------------------------------------------------------------------------
# short answers: the "check yourself" questions of lecture 08
# (course/08-exponential-coordinates.ipynb)
# ----------------------------------------------------------------------------------------------
@learner_facing
def check_log_rz90(answer, hidden: bool = False) -> None:
    """The exponential coordinates w = w_hat theta of R_z(90 degrees): (0, 0, pi/2)."""
    judge_number(answer, [0.0, 0.0, np.pi / 2], "my_w", wrong=short_answers.wrong(
        ("the axis of R_z is z, the third component: w = w_hat theta = (0, 0, pi/2).",
         [np.pi / 2, 0.0, 0.0]),
        ("the axis of R_z is z, the third component: w = w_hat theta = (0, 0, pi/2).",
         [0.0, np.pi / 2, 0.0]),
        ("that is the unit axis w_hat alone; the exponential coordinates are w_hat times the "
         "angle theta (in radians).", [0.0, 0.0, 1.0]),
        ("the angle is in degrees; exponential coordinates use radians.", [0.0, 0.0, 90.0]),
        ("that is the inverse rotation R_z(-90 degrees): the axis is +z.",
         [0.0, 0.0, -np.pi / 2]),
    ))


@learner_facing
def check_log_singularity(answer, hidden: bool = False) -> None:
    """Where the log map of SO(3) is singular: only at theta = pi."""
    judge_choice(answer, "b", {
        "a": "at theta = 0 and at theta = pi",
        "b": "only at theta = pi",
        "c": "only at theta = 0",
    }, "my_choice", why=short_answers.why({
        "a": "at theta = 0 only the SPLIT into axis and angle breaks (any axis times 0); the "
             "log itself is w = 0, and near 0 it is smooth: w = vee(R - R^T)/2 to first order.",
        "c": "at theta = 0 the log is w = 0 and smooth nearby; at theta = pi it has two "
             "values, +pi w_hat and -pi w_hat, and jumps between them.",
    }))


@learner_facing
def check_spatial_velocity(answer, hidden: bool = False) -> None:
    """omega_s = R omega_b for R = R_z(90 degrees), omega_b = (1, 0, 0): (0, 1, 0)."""
    judge_number(answer, [0.0, 1.0, 0.0], "my_omega_s", wrong=short_answers.wrong(
        ("z is the axis of the orientation R = R_z(90 degrees), not of the turn: the body "
         "turns about its own x axis, which in {s} is the first column of R.",
         [0.0, 0.0, 1.0]),
        ("that is R^T omega_b: the body-to-space map is omega_s = R omega_b (the columns of "
         "R are the body axes written in {s}).", [0.0, -1.0, 0.0]),
        ("that is omega_b itself: the two agree only when R = I. Write the body x axis in "
         "{s}: it is the first column of R.", [1.0, 0.0, 0.0]),
    ))

__all__ += ["check_log_rz90", "check_log_singularity", "check_spatial_velocity"]
