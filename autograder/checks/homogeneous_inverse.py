r"""Checks of the inverse of a homogeneous transform (assignment 04, tasks 2 and 3): derived
with sympy from H H^-1 = I, then in closed form::

    (^A H_B)^{-1} = ^B H_A = [[R^T, -R^T d], [0 0 0, 1]]   (closed form, no np.linalg.inv)

Typical mistakes diagnosed: the inverse taken as [[R^T, d]] or [[R^T, -d]] (the translation
not rotated) or [[R^T, -R d]]; the rotation block not inverted; the whole 4x4 transposed.
The course's closed-form policy: a general inverse (``np.linalg.inv``, ``solve``, ``pinv``,
sympy's ``.inv()``) is flagged by the hidden test's integrity check
(:func:`autograder.checks.integrity.check_integrity` with ``forbidden=``) and costs nothing by
itself; the test checks what the closed form is for, an inverse that is exactly a pose.
"""

from __future__ import annotations

import numpy as np

import rotations as _ref

from . import cases as _cases
from ._core import (
    Verdict,
    call_student,
    closed_form_note,
    judge_array,
    learner_facing,
    run_check,
    task_name,
)
from ._forward import carried_message, earlier_function, valid_values
from .compare import MATRIX_ATOL, matrix_error
from .homogeneous import _H, W_H_G, _blocks, _pose_cases

__all__ = ["check_block_inverse", "check_invert_transform"]


def _inverse_mistakes(H):
    R, d = _blocks(H)
    return [
        (
            "the inverse of H is not [[R^T, d]]: solving p_A = R p_B + d for p_B gives "
            "p_B = R^T p_A - R^T d, so the translation of the inverse is -R^T d.",
            _H(R.T, d),
        ),
        (
            "the translation is not rotated: -d is the offset written in {A}'s coordinates; the "
            "inverse needs it in {B}'s coordinates, -R^T d.",
            _H(R.T, -d),
        ),
        (
            "you rotated the translation with R instead of R^T: the inverse is "
            "[[R^T, -R^T d], [0, 0, 0, 1]].",
            _H(R.T, -R @ d),
        ),
        (
            "the rotation block is not inverted: the inverse of R is R^T, and the translation "
            "is -R^T d.",
            _H(R, -R.T @ d),
        ),
        (
            "the rotation block is not inverted (use R^T) and the translation is not rotated "
            "(use -R^T d).",
            _H(R, -d),
        ),
        (
            "you transposed the whole 4x4 matrix: H^T is not even a homogeneous transform (its "
            "bottom row is [d, 1]). Only the rotation block is inverted by transposing; the "
            "translation becomes -R^T d.",
            np.asarray(H, dtype=float).T,
        ),
        ("returned H unchanged.", np.asarray(H, dtype=float)),
    ]


@learner_facing
def check_invert_transform(student_fn, hidden: bool = False, uses: dict | None = None) -> None:
    """Check ``student_fn(H)`` = H^{-1} = [[R^T, -R^T d], [0, 0, 0, 1]] (closed form).

    Cases: the identity, the notes' W_H_B and W_H_G, a pure translation, a pure rotation, a
    half turn, random transforms. Diagnoses: [[R^T, d]], [[R^T, -d]] (translation not
    rotated), [[R^T, -R d]], the rotation not inverted, H^T, H returned unchanged.
    ``np.linalg.inv`` gives the right numbers; the hidden test's integrity check flags it.

    ``uses={"homogeneous": homogeneous}`` (task 1): called on (R^T, -R^T d) of every case; an
    inverse equal to what it builds, while it is wrong (finite 4x4 results that depend on
    their input), passes (error carried forward).
    """
    task = task_name(student_fn, "invert_transform")
    cases = [
        _cases.Case(
            f"H = [[R, d], [0, 0, 0, 1]] with {label}", (_ref.homogeneous(R, d),), kind=kind
        )
        for label, R, d, kind in _pose_cases("invert", hidden)
    ]
    cases.insert(2, _cases.Case("H = the notes' W_H_G", (W_H_G,), kind="special"))
    own_fn = earlier_function(uses, "homogeneous", "check_invert_transform")
    own = []
    if own_fn is not None:  # every call, unconditionally, before judging
        for case in cases:
            R, d = _blocks(case.args[0])
            own.append(call_student(own_fn, R.T.copy(), -R.T @ d))
    own_values = [None if o.raised else o.value for o in own]
    own_valid = bool(own) and not any(o.raised for o in own) and valid_values(own_values, (4, 4))
    own_wrong = own_valid and any(
        matrix_error(np.asarray(v, dtype=float), _ref.invert_transform(c.args[0])) > MATRIX_ATOL
        for v, c in zip(own_values, cases, strict=True)
    )
    index = {id(c): i for i, c in enumerate(cases)}
    carried = []

    def judge(case, value, expected):
        (H,) = case.args
        verdict = judge_array(value, expected, case, _inverse_mistakes(H), rotation=False)
        if verdict is None:
            verdict = _closed_form_verdict(H, value)
        if verdict is not None and verdict.error is not None and own_wrong:
            mine = np.asarray(own_values[index[id(case)]], dtype=float)
            if matrix_error(np.asarray(value, dtype=float), mine) <= MATRIX_ATOL:
                carried.append(case)
                return None
        return verdict

    closed_form_note(
        student_fn,
        task,
        ["numpy.linalg.inv", "numpy.linalg.pinv", "numpy.linalg.solve", "sympy.Matrix.inv"],
        "what the closed form is for: the inverse of a pose is exactly a pose",
    )
    run_check(task, student_fn, cases, _ref.invert_transform, judge)
    if carried:
        print(carried_message(task, "homogeneous", 1, len(carried), len(cases)))


#: Why the closed form: said when an inverse is right only up to rounding.
CLOSED_FORM = (
    "a general matrix inverse (np.linalg.inv, np.linalg.solve, np.linalg.pinv, or sympy's "
    ".inv()) gives R^T only up to rounding. The closed form transposes R, which is exact: the "
    "inverse of a pose is again exactly a pose (its rotation block exactly orthonormal, its "
    "bottom row exactly [0, 0, 0, 1]), with no LU factorisation to round. The task asks for "
    "the closed form: H^-1 from the blocks R and d of H."
)


def _closed_form_verdict(H, value) -> Verdict | None:
    """The inverse's rotation block must be R^T and its bottom row [0, 0, 0, 1] exactly (what
    the closed form gives, to the last bit); else a verdict that says why it matters."""
    R, _ = _blocks(H)
    got = np.asarray(value, dtype=float)
    off = max(
        float(np.max(np.abs(got[:3, :3] - R.T))),
        float(np.max(np.abs(got[3] - [0.0, 0.0, 0.0, 1.0]))),
    )
    if off == 0.0:
        return None
    return Verdict(
        f"right to rounding, but not exactly: the rotation block differs from R^T "
        f"(or the bottom row from [0, 0, 0, 1]) by {off:.2g}.",
        CLOSED_FORM,
        off,
    )


# ------------------------------------------------------- the inverse derived from H H^-1 = I
@learner_facing
def check_block_inverse(X, y, hidden: bool = False) -> None:
    """Check the blocks of H^-1 = [[X, y], [0, 0, 0, 1]] that solve H H^-1 = I for
    H = [[R_z(theta), d], [0, 0, 0, 1]], d = (d_x, d_y, d_z): X = R^T, y = -R^T d (sympy,
    entry by entry). The expected blocks live here, not in the test cell, so the released
    notebook does not give them away. Diagnoses: X = R (not inverted), y = d, -d (not rotated),
    -R d, R^T d (the sign). Blocks read off sympy's ``H.inv()`` are the same values, so they
    pass here; the task asks for the derivation, and the hidden test's integrity check flags
    ``sympy.Matrix.inv`` in the submitted cells (no points by itself), which the feedback and
    ``check`` say to the learner."""
    import sympy as sp

    from rotations import symbolic as _sym

    from .symbolic import check_symbolic_matrix

    t = sp.Symbol("theta")
    d = sp.Matrix(sp.symbols("d_x d_y d_z"))
    R = _sym.rot_z(t)
    check_symbolic_matrix(
        X,
        R.T,
        name="X_solved",
        hidden=hidden,
        wrong_answers=[
            (
                "X is R itself: the product R X must be I, so X = R^-1, which for a rotation is "
                "R^T.",
                R,
            )
        ],
    )
    check_symbolic_matrix(
        y,
        -R.T * d,
        name="y_solved",
        hidden=hidden,
        wrong_answers=[
            ("y = d: the top-right block of H H^-1 is R y + d, and it must be 0.", d),
            ("y = -d: R y + d = 0 gives y = -R^-1 d, and -d is not rotated back.", -d),
            ("y = -R d: R y = -d is solved by y = -R^-1 d = -R^T d.", -R * d),
            ("the sign: R y + d = 0 gives y = -R^T d.", R.T * d),
        ],
    )
