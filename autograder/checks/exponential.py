r"""Checks for exponential coordinates on SO(3) (notes, section 8), against
rotations.exponential: the skew map and back, exp in closed form.

::

    [w] = [[0, -w3, w2], [w3, 0, -w1], [-w2, w1, 0]],   [w] v = w x v
    exp([w]) = I + sin(t) [w_hat] + (1 - cos t) [w_hat]^2,   w = w_hat t, t = |w|

The course's closed-form policy for exp: ``scipy.linalg.expm`` is flagged and costs nothing by
itself; the test checks what the closed form is for, a rotation to rounding at any angle, many
turns included. The log is :mod:`autograder.checks.exponential_log`; rigid motions are
:mod:`autograder.checks.exponential_se3`; the series and the questions of 08 are
:mod:`autograder.checks.exponential_questions`. The learner's earlier functions are called
here for error carried forward (:func:`_own_values`), for those modules too.
"""

from __future__ import annotations

import numpy as np

import rotations as _ref

from . import cases as _cases
from . import diagnose
from ._core import (
    Verdict,
    call_student,
    closed_form_note,
    judge_array,
    learner_facing,
    run_check,
)
from ._forward import carried_message
from .compare import MATRIX_ATOL, matrix_error

__all__ = ["check_exp_so3", "check_skew", "check_unskew"]


def _vector_cases(topic, hidden, batch):
    gen = _cases.rng(f"vectors/{topic}", hidden)
    n = 12 if hidden else 6
    C = _cases.Case
    out = [
        C("w = [0, 0, 0]", (np.zeros(3),), kind="singular"),
        C("w = [1, 2, 3]", (np.array([1.0, 2.0, 3.0]),), kind="special"),
    ]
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
        out.append(
            _cases.Case(c.label.replace("axis = ", "w = axis * angle, axis = "), (w,), kind=c.kind)
        )
    if hidden:
        out.append(
            _cases.Case("w = [0, 0, 4] (|w| > pi)", (np.array([0.0, 0, 4.0]),), kind="special")
        )
        out.append(
            _cases.Case(
                "w = [1e-12, -2e-12, 0] (a tiny rotation)",
                (np.array([1e-12, -2e-12, 0.0]),),
                kind="near",
            )
        )
    return out


@learner_facing
def check_skew(student_fn, hidden: bool = False, batch: bool = False) -> None:
    """Check ``student_fn(w)`` = [w] = [[0, -w3, w2], [w3, 0, -w1], [-w2, w1, 0]]."""

    def judge(case, value, expected):
        return judge_array(
            value,
            expected,
            case,
            [
                (
                    "your matrix is -[w] (the transpose): [w] v must equal np.cross(w, v); the "
                    "entry [0, 1] is -w3.",
                    lambda: -np.asarray(expected),
                ),
            ],
            rotation=False,
        )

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
    usable = (
        all(W is not None for W in own)
        and _input_dependent(own)
        and any(
            matrix_error(W, _ref.skew(x)) > MATRIX_ATOL for W, x in zip(own, inputs, strict=True)
        )
    )
    return own, usable


#: A closed form's matrix is a rotation to rounding at any angle: R^T R = I to this.
ORTHONORMAL_ATOL = 1e-13
#: Many turns: where a series summed term by term has lost its digits, and a general matrix
#: exponential has squared its rounding error up.
MANY_TURNS = 1000.0

#: Why the closed form: said when a matrix is right to 1e-10 but not a rotation to rounding.
CLOSED_FORM_EXP = (
    "the closed form I + (sin t / t) [w] + ((1 - cos t) / t^2) [w]^2 evaluates one sine and one "
    "cosine, so its matrix is a rotation to rounding (R^T R = I to about 1e-15) at any angle, "
    "many turns included. A general matrix exponential (scipy.linalg.expm) scales [w] down and "
    "squares the result back up, again and again for a large angle, and each squaring doubles "
    "its rounding error. The task asks for the closed form, the formula task 2 derives."
)
#: Why the closed form: said when only the inputs of many turns fail.
SERIES_EXP = (
    f"your function is right for ordinary angles and fails after many turns (|w| = "
    f"{MANY_TURNS:g}). A series summed term by term loses all its digits there: its terms "
    "(t^n / n!) grow to about 1e432 before they shrink. The closed form evaluates sin t and "
    "cos t once and is right at any angle: I + (sin t / t) [w] + ((1 - cos t) / t^2) [w]^2."
)


def _many_turn_cases(hidden):
    """w = |w| * a unit axis with |w| of many turns (what the closed form is right for too)."""
    gen = _cases.rng("exp_so3/turns", hidden)
    sizes = (MANY_TURNS,) if not hidden else (MANY_TURNS, 2 * MANY_TURNS, MANY_TURNS / 2)
    axes = _cases.random_unit_vectors(gen, len(sizes))
    return [
        _cases.Case(
            f"w = {t:g} * {np.round(k, 4).tolist()} (|w| = {t:g} rad, about "
            f"{t / (2 * np.pi):.0f} turns)",
            (t * k,),
            kind="special",
        )
        for t, k in zip(sizes, axes, strict=True)
    ]


def _orthonormal_verdict(w, value) -> Verdict | None:
    """Where |w| > 1 (away from a tiny angle's series branch), the matrix must be a rotation
    to rounding, as the closed form gives it; else a verdict that says why that matters."""
    R = np.asarray(value, dtype=float)
    big = np.linalg.norm(np.asarray(w, dtype=float), axis=-1) > 1.0
    if not np.any(big):
        return None
    gram = np.swapaxes(R, -1, -2) @ R - np.eye(3)
    off = float(np.max(np.abs(gram[big])))
    if off <= ORTHONORMAL_ATOL:
        return None
    return Verdict(
        f"right to 1e-10, but not a rotation to rounding: R^T R differs from I by "
        f"{off:.2g} (the closed form keeps it below {ORTHONORMAL_ATOL:g} at any "
        "angle).",
        CLOSED_FORM_EXP,
        off,
    )


def _blown_up(outcome) -> bool:
    """Whether a returned matrix has entries no rotation has (beyond 2, or not finite): the
    evidence of a series whose terms grew past what float arithmetic keeps."""
    if outcome.raised:
        return False
    try:
        R = np.asarray(outcome.value, dtype=float)
    except (TypeError, ValueError):
        return False
    return bool(R.size) and not bool(np.all(np.abs(R) <= 2.0))


@learner_facing
def check_exp_so3(
    student_fn, hidden: bool = False, batch: bool = False, uses: dict | None = None
) -> None:
    """Check ``student_fn(w)`` = exp([w]) (Rodrigues' formula) for rotation vectors w.

    Cases include w = 0 (where dividing by |w| gives NaN), tiny and near-pi rotations, and
    many turns (|w| = 1000), where the closed form is still right and a rotation to rounding.
    What the closed form is for, tested: where |w| > 1 the matrix must satisfy R^T R = I to
    1e-13 (one sine and one cosine; ``scipy.linalg.expm`` squares its rounding error up and
    fails), and after many turns it must be right at all (a summed series is not).
    ``scipy.linalg.expm`` is flagged by the hidden test's integrity check; in the learner's
    own run :func:`closed_form_note` says so. ``uses={"skew": skew}`` (task 1): called on
    every w; an exp_so3 equal to Rodrigues' formula with the learner's own (wrong,
    input-dependent) skew passes (error carried forward).
    """
    ref = _ref.exp_so3
    cases = _rotation_vector_cases("exp_so3", hidden, batch) + _many_turn_cases(hidden)
    singles = [c for c in cases if not c.is_batch]
    own, usable = _own_skews(uses, [c.args[0] for c in singles])
    own_by_case = {id(c): W for c, W in zip(singles, own, strict=True)} if own else {}
    carried = []

    def judge(case, value, expected):
        verdict = _judge_exp_so3(case, value, expected)
        if verdict is None:
            return _orthonormal_verdict(case.args[0], value)
        W = own_by_case.get(id(case))
        if usable and W is not None and verdict.error is not None:
            A, B = _coefficients(float(np.linalg.norm(case.args[0])))
            if matrix_error(value, np.eye(3) + A * W + B * (W @ W)) <= MATRIX_ATOL:
                carried.append(case)
                return None
        return verdict

    def _judge_exp_so3(case, value, expected):
        (w,) = case.args
        w = np.asarray(w, dtype=float)
        t = np.linalg.norm(w, axis=-1)
        return judge_array(
            value,
            expected,
            case,
            [
                (
                    "you used w itself where the formula needs the unit axis w_hat = w / |w|: "
                    "R = I + sin(t) [w_hat] + (1 - cos t) [w_hat]^2 with t = |w|.",
                    lambda: (
                        np.eye(3)
                        + np.sin(t)[..., None, None] * _ref.skew(w)
                        + (1 - np.cos(t))[..., None, None] * _ref.skew(w) @ _ref.skew(w)
                    ),
                ),
            ],
        )

    def many_turns(case):
        return float(np.max(np.linalg.norm(case.args[0], axis=-1))) >= MANY_TURNS / 2

    def pattern(failures, cases):
        for f in failures:
            if f.nan and not np.any(np.asarray(f.case.args[0], dtype=float)):
                return (
                    "NaN at w = 0: sin(t)/t and (1 - cos t)/t^2 (or w / |w|) are 0/0 there. "
                    "Their limits are 1 and 1/2, and e^[0] = I: handle t = |w| = 0 (and "
                    "tiny t, with the first terms of the series 1 - t^2/6 and "
                    "1/2 - t^2/24) separately."
                )
        if all(many_turns(f.case) and _blown_up(f.outcome) for f in failures):
            return SERIES_EXP
        return None

    closed_form_note(
        student_fn,
        "exp_so3",
        ["scipy.linalg.expm"],
        "what the closed form is for: a rotation to rounding at any angle, many turns included",
    )
    run_check(
        "exp_so3",
        student_fn,
        cases,
        ref,
        judge,
        extra_pattern=pattern,
        singular=diagnose.SINGULAR_EXP,
    )
    if carried:
        print(_carried_message("exp_so3", "skew", carried, len(cases)))


# ------------------------------------------------------------------------------------ unskew
def _skew_cases(hidden, batch):
    C = _cases.Case
    gen = _cases.rng("unskew", hidden)
    out = [
        C(
            f"W = skew({c.args[0].tolist() if c.args[0].ndim == 1 else 'a batch (4, 3)'})",
            (_ref.skew(c.args[0]),),
            kind=c.kind,
        )
        for c in _vector_cases("unskew", hidden, batch)
    ]
    W = _ref.skew(gen.normal(size=3))
    out.append(
        C(
            "W = a skew matrix plus rounding noise of size 1e-13",
            (W + 1e-13 * gen.normal(size=(3, 3)),),
            kind="special",
        )
    )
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
        return judge_array(
            value,
            expected,
            case,
            [
                (
                    "your vector is -w: you read the entries of the other triangle. [w] has -w3 at "
                    "[0, 1]; w = (W[2, 1], W[0, 2], W[1, 0]).",
                    lambda: -np.asarray(expected),
                ),
                (
                    "you read the upper triangle row by row, (W[0, 1], W[0, 2], W[1, 2]) = "
                    "(-w3, w2, -w1); w = (W[2, 1], W[0, 2], W[1, 0]).",
                    lambda: np.stack([W[..., 0, 1], W[..., 0, 2], W[..., 1, 2]], axis=-1),
                ),
                (
                    "you read the lower triangle row by row, (W[1, 0], W[2, 0], W[2, 1]) = "
                    "(w3, -w2, w1); w = (W[2, 1], W[0, 2], W[1, 0]).",
                    lambda: np.stack([W[..., 1, 0], W[..., 2, 0], W[..., 2, 1]], axis=-1),
                ),
            ],
            rotation=False,
            atol=1e-12,
        )

    run_check("unskew", student_fn, _skew_cases(hidden, batch), reference, judge)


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
        values.append(
            value
            if value is not None and value.shape == shape and np.isfinite(value).all()
            else None
        )
    return values


def _input_dependent(values) -> bool:
    """At least two different answers among the learner's (constant answers earn no credit)."""
    found = [v for v in values if v is not None]
    return any(matrix_error(a, found[0]) > 1e-6 for a in found[1:])


def _carried_message(task, earlier, carried, n):
    return carried_message(task, earlier, _TASKS_08.get(earlier), len(carried), n)


#: The task of assignment 08 that writes each earlier function (for "fix task N first").
_TASKS_08 = {"skew": 1, "exp_so3": 3, "log_so3": 4}
