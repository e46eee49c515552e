r"""Checks for assignment 00 (rotation matrices): R_x, R_y, R_z, R_z derived from the axes,
the SO(3) test, and lecture 00's question on coordinates in a turned frame. Compositions of
elementary rotations are checked in :mod:`autograder.checks.rotation_matrix_composition`.

Each ``check_*`` takes the student's function, calls it on the cases of
:mod:`autograder.checks.cases` (the SO(3) test on those of :mod:`autograder.checks.cases_matrices`)
and compares with :mod:`rotations.rotation_matrix`. ``hidden=True`` (hidden test cells) draws
other, harder cases from the private seed ``ROTATIONS_HIDDEN_SEED``; ``batch=True`` adds batch
inputs (for the task that asks for a vectorised function).

The expected matrices, in the notes' notation, with c = cos(theta), s = sin(theta)::

    R_x = [[1, 0, 0], [0, c, -s], [0, s, c]]
    R_y = [[c, 0, s], [0, 1, 0], [-s, 0, c]]
    R_z = [[c, -s, 0], [s, c, 0], [0, 0, 1]]
"""

from __future__ import annotations

import numpy as np

import rotations as _ref

from . import cases as _cases
from . import diagnose
from ._core import Verdict, judge_array, learner_facing, run_check
from .cases_matrices import non_rotation_cases, rotation_matrix_cases

__all__ = [
    "check_coordinates_in_B",
    "check_is_rotation_matrix",
    "check_rot_x",
    "check_rot_y",
    "check_rot_z",
    "check_rz_from_axes",
]

_ELEMENTARY = {"x": _ref.rot_x, "y": _ref.rot_y, "z": _ref.rot_z}
_FORMULA = {
    "x": "R_x(theta) = [[1, 0, 0], [0, cos, -sin], [0, sin, cos]]",
    "y": "R_y(theta) = [[cos, 0, sin], [0, 1, 0], [-sin, 0, cos]] (the +sin is in row 0: "
    "positive theta turns z towards x)",
    "z": "R_z(theta) = [[cos, -sin, 0], [sin, cos, 0], [0, 0, 1]]",
}


def _check_elementary(
    axis: str, student_fn, hidden: bool, batch: bool, array_only: bool = False
) -> None:
    ref = _ELEMENTARY[axis]
    task = f"rot_{axis}"

    def judge(case, value, expected):
        (theta,) = case.args
        if array_only and isinstance(value, (list, tuple)):
            return Verdict(
                f"returned a Python {type(value).__name__}; the task asks for a "
                "numpy array, not a list.",
                "wrap the rows in np.array([...]): a "
                "list has no @, .T or .shape, so the next tasks could not use it.",
            )
        alternatives = [
            (diagnose.DEGREES_IN, lambda: ref(np.radians(theta))),
            (diagnose.DEGREES_OUT, lambda: ref(np.degrees(theta))),
        ]
        for other in "xyz".replace(axis, ""):
            f = _ELEMENTARY[other]
            alternatives.append(
                (
                    f"your matrix rotates about the {other} axis: it is R_{other}"
                    f"(theta), not R_{axis}(theta). The axis of R_{axis} is the row "
                    "and column that hold the 1.",
                    lambda f=f: f(theta),
                )
            )
            alternatives.append(
                (
                    f"your matrix is the transpose of R_{other}(theta): wrong axis "
                    "and the sin signs swapped.",
                    lambda f=f: np.swapaxes(f(theta), -1, -2),
                )
            )
        verdict = judge_array(value, expected, case, alternatives)
        if verdict is not None and verdict.diagnosis == diagnose.TRANSPOSED:
            verdict.diagnosis += " Expected " + _FORMULA[axis] + "."
        return verdict

    cases = _cases.angle_cases(task, hidden=hidden, batch=batch)
    run_check(task, student_fn, cases, ref, judge)


@learner_facing
def check_rot_x(
    student_fn, hidden: bool = False, batch: bool = False, array_only: bool = False
) -> None:
    """Check ``student_fn(theta)`` = R_x(theta) = [[1, 0, 0], [0, c, -s], [0, s, c]].

    ``batch=True``: also an array of angles of shape (5,) (and (2, 3) when hidden) and a plain
    list, each of which must give one matrix per angle, shape ``np.shape(theta) + (3, 3)``.
    ``array_only=True`` (where the task says "a numpy array, not a list"): a list of the right
    numbers is wrong.
    """
    _check_elementary("x", student_fn, hidden, batch, array_only)


@learner_facing
def check_rot_y(student_fn, hidden: bool = False, batch: bool = False) -> None:
    """Check ``student_fn(theta)`` = R_y(theta) = [[c, 0, s], [0, 1, 0], [-s, 0, c]]."""
    _check_elementary("y", student_fn, hidden, batch)


@learner_facing
def check_rot_z(student_fn, hidden: bool = False, batch: bool = False) -> None:
    """Check ``student_fn(theta)`` = R_z(theta) = [[c, -s, 0], [s, c, 0], [0, 0, 1]]."""
    _check_elementary("z", student_fn, hidden, batch)


# ------------------------------------------------------------------------- is_rotation_matrix
@learner_facing
def check_rz_from_axes(Rz_derived, hidden: bool = False) -> None:
    """Check the sympy matrix ``Rz_derived`` built from where R_z(theta) takes the axes: its
    columns are the images of x, y and z, so it must be R_z(theta). The expected matrix lives
    here, not in the test cell. Diagnoses: the images written as rows (R_z(-theta)), the
    image of y as (sin, cos, 0) (columns not perpendicular), and (sin, -cos, 0) (a
    reflection, det = -1)."""
    import sympy as sp

    from rotations import symbolic as _sym

    from .symbolic import check_symbolic_matrix

    t = sp.Symbol("theta")
    c, s = sp.cos(t), sp.sin(t)
    z = sp.Matrix([0, 0, 1])
    check_symbolic_matrix(
        Rz_derived,
        _sym.rot_z(t),
        name="Rz_derived",
        hidden=hidden,
        transposed=(
            "your matrix is R_z(-theta), the transpose: the images of x, y and z are "
            "the COLUMNS of R_z(theta) (sp.Matrix.hstack(x_image, y_image, z_image)), "
            "and x turns towards y, to (cos theta, sin theta, 0)."
        ),
        wrong_answers=[
            (
                "y's image (sin theta, cos theta, 0) is not perpendicular to x's image: R^T R is "
                "not I (check it with sp.simplify(Rz_derived.T * Rz_derived)). y points a quarter "
                "turn further on than x, so its image is at the angle theta + 90 degrees in the "
                "x-y plane: write it with cos and sin of that angle and expand.",
                sp.Matrix.hstack(sp.Matrix([c, s, 0]), sp.Matrix([s, c, 0]), z),
            ),
            (
                "your matrix has det = -1 (sp.simplify(Rz_derived.det())): a reflection, not a "
                "rotation. y's image is at the angle theta + 90 degrees in the x-y plane, not "
                "theta - 90 degrees.",
                sp.Matrix.hstack(sp.Matrix([c, s, 0]), sp.Matrix([s, -c, 0]), z),
            ),
        ],
    )


def _is_rotation_cases(hidden: bool, batch: bool):
    C = _cases.Case
    gen = _cases.rng("is_rotation_matrix/noise", hidden)
    out = [
        C(f"{c.label} (a rotation: expected True)", c.args, kind=c.kind)
        for c in rotation_matrix_cases(
            "is_rotation_matrix", hidden, near_singular=False, n=4 if not hidden else 8
        )
    ]
    R = _cases.random_rotation_matrices(gen, 4)
    out.append(
        C(
            "R = a rotation plus rounding noise of size 1e-9 (expected True: the default "
            "tol is 1e-6)",
            (R[0] + 1e-9 * gen.normal(size=(3, 3)),),
            kind="special",
        )
    )
    out += [
        C(f"R = {why} (expected False)", (M,), kind="special")
        for M, why in non_rotation_cases("is_rotation_matrix", hidden)
    ]
    out.append(
        C(
            "R = a rotation plus noise of size 1e-4, tol = 1e-2 (expected True)",
            (R[1] + 1e-4 * gen.normal(size=(3, 3)), 1e-2),
            kind="tol",
        )
    )
    out.append(
        C(
            "R = a rotation plus noise of size 1e-8, tol = 1e-12 (expected False)",
            (R[2] + 1e-8 * gen.normal(size=(3, 3)), 1e-12),
            kind="tol",
        )
    )
    if batch:
        stack = np.stack([R[3], R[3] @ np.diag([1.0, -1.0, 1.0]), 2 * R[3], np.eye(3)])
        out.append(
            C(
                "R = a batch of 4 matrices, shape (4, 3, 3): rotation, reflection, "
                "scaled rotation, identity (expected [True, False, False, True])",
                (stack,),
                kind="batch",
            )
        )
    return out


@learner_facing
def check_is_rotation_matrix(student_fn, hidden: bool = False, batch: bool = False) -> None:
    """Check ``student_fn(R, tol=1e-6)``: True iff max|R^T R - I| <= tol and det R > 0.

    Cases: rotations (True), a rotation with noise 1e-9 (True at the default tol), reflections
    (det = -1), scaled, sheared, zero and noisy matrices (False), the ``tol`` argument used both
    ways; with ``batch`` a stack of 4 matrices answered by an array of 4 booleans.
    """

    def judge(case, value, expected):
        expected = np.asarray(expected)
        if value is None:
            return Verdict("returned None: did you forget the `return` statement?")
        arr = np.asarray(value) if isinstance(value, (bool, np.bool_, np.ndarray)) else None
        if arr is None or arr.dtype != np.bool_:
            return Verdict(
                f"returned {type(value).__name__} {value!r:.60}; expected True or False (a "
                "bool" + (f" array of shape {expected.shape}" if expected.ndim else "") + "). "
                "Compare with a tolerance and combine with `and` / np.all, e.g. "
                "np.all(np.abs(R.T @ R - np.eye(3)) <= tol)."
            )
        if arr.shape != expected.shape:
            msg = f"returned an array of shape {arr.shape}; expected " + (
                f"shape {expected.shape}." if expected.ndim else "a single True or False."
            )
            if arr.shape == (3, 3):
                msg += (
                    " You returned the entry-by-entry comparison; reduce it to one answer "
                    "with np.all(...)."
                )
            elif case.is_batch:
                msg += " For a batch, answer each matrix: reduce over the last two axes only."
            return Verdict(msg)
        if np.array_equal(arr, expected):
            return None
        from rotations._validation import determinant3, orthogonality_error

        (R, *rest) = case.args
        R = np.asarray(R, dtype=float)
        det = determinant3(R)
        orth = orthogonality_error(R)
        wrong = arr != expected
        got_text = np.array2string(arr) if arr.ndim else str(bool(arr))
        verdict = Verdict(
            f"returned {got_text}; expected "
            f"{np.array2string(expected) if expected.ndim else bool(expected)}."
        )
        if case.kind == "tol":
            verdict.diagnosis = (
                "your function ignores its `tol` argument (or uses it differently): the test "
                "is max |R^T R - I| <= tol, with the tol that was passed in."
            )
        elif np.any(wrong & arr & (det < 0) & (orth <= 1e-6)):
            verdict.diagnosis = (
                "you accepted a matrix with det = -1: it is orthogonal (R^T R = I) but it is "
                "a reflection, not a rotation. Also require det(R) > 0."
            )
        elif np.any(wrong & ~arr & (orth <= 1e-6) & (det > 0)):
            verdict.diagnosis = (
                "you rejected a rotation: with floating-point rounding R^T R is never exactly "
                "I. Compare with the tolerance tol (max |R^T R - I| <= tol) instead of ==."
            )
        elif np.any(wrong & arr & (orth > 1e-6)):
            verdict.diagnosis = (
                f"you accepted a matrix whose R^T R differs from I by {np.max(orth):.3g}: "
                "check ALL entries of R^T R - I (np.abs(...).max() <= tol), not only the "
                "diagonal or the determinant."
            )
        return verdict

    def reference(R, *rest):
        return _ref.is_rotation_matrix(R, *rest)

    run_check("is_rotation_matrix", student_fn, _is_rotation_cases(hidden, batch), reference, judge)


# ----------------------------------------------------------------------------------------------
# lecture 00: check-yourself questions (ungraded, through autograder.checks.practice)
# ----------------------------------------------------------------------------------------------
@learner_facing
def check_coordinates_in_B(answer, hidden: bool = False) -> None:
    """Lecture 00, active versus passive: {B} is {A} turned by R_z(90 deg); the point with
    coordinates A_p = (1, 0, 0) in {A} has B_p = (A_B R)^T A_p = (0, -1, 0) in {B}."""
    from .answers import judge_number

    R = _ref.rot_z(np.pi / 2)
    p_A = np.array([1.0, 0.0, 0.0])
    judge_number(
        answer,
        R.T @ p_A,
        "coordinates_in_B",
        wrong=(
            (
                "you turned the point by A_B R (the active reading: where the point goes when it "
                "rotates with the frame). The point stays; only its coordinates change, and the "
                "coordinates in {B} are B_p = B_A R A_p = (A_B R)^T A_p.",
                R @ p_A,
            ),
            (
                "these are the coordinates in {A} again: a point's coordinates change with the "
                "frame they are written in.",
                p_A,
            ),
        ),
    )
