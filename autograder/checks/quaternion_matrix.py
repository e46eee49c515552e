r"""Checks between a unit quaternion q = (x, y, z, w), scalar last, and its rotation matrix
R(q), against rotations.quaternion: R(q) derived with sympy from the sandwich product, R(q)
computed, and q from R. The notes' formula (section 6)::

    (R(q) v, 0) = q (x) (v, 0) (x) q*,   q* = (-x, -y, -z, w)

A quaternion read from R is compared up to sign (q and -q are the same rotation), as
:mod:`autograder.checks.quaternion` compares every quaternion that stands for a rotation.
"""

from __future__ import annotations

import numpy as np

import rotations as _ref

from . import cases as _cases
from . import diagnose
from ._core import judge_array, learner_facing, run_check, student_answer, task_name
from ._forward import carried_message, valid_values
from .cases_matrices import rotation_matrix_cases
from .compare import MATRIX_ATOL, matrix_error
from .quaternion import _judge_rotation_quaternion
from .quaternion_algebra import _sym_hamilton

__all__ = [
    "check_matrix_from_quaternion",
    "check_quaternion_from_matrix",
    "check_quaternion_matrix_derivation",
]


# ------------------------------------------- R(q) derived from the sandwich q (x) (v, 0) (x) q*
#: The symbols of the derivation: q = (x, y, z, w), scalar last, and v = (v_x, v_y, v_z).
_Q_NAMES, _V_NAMES = ("x", "y", "z", "w"), ("v_x", "v_y", "v_z")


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
        v_rotated,
        R * v,
        name="v_rotated",
        unit=_Q_NAMES,
        hidden=hidden,
        transposed=None,
        wrong_answers=[
            (
                "this is R(q)^T v, the inverse rotation: you computed q* (x) v (x) q (or your "
                "product has v x u where it has u x v). The rotation is q (x) (v, 0) (x) q*, q "
                "on the left.",
                R.T * v,
            ),
            (
                "you multiplied by q on the right, not by its conjugate q* = (-x, -y, -z, w).",
                no_conjugate,
            ),
        ],
    )
    check_symbolic_matrix(
        R_q,
        R,
        name="R_q",
        unit=_Q_NAMES,
        hidden=hidden,
        transposed=(
            "R_q is the transpose of R(q) (the inverse rotation): row i of R(q) holds "
            "the coefficients of v_x, v_y, v_z in entry i of v_rotated "
            "(v_rotated.jacobian(v)), not column i."
        ),
    )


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
def check_matrix_from_quaternion(
    student_fn,
    hidden: bool = False,
    batch: bool = False,
    uses: dict | None = None,
    task: str | None = None,
) -> None:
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
        matrix_error(m, ref(c.args[0])) > MATRIX_ATOL
        for c in cases
        if (m := own.get(id(c))) is not None
    )
    carried = []

    def judge(case, value, expected):
        (q,) = case.args
        verdict = judge_array(
            value,
            expected,
            case,
            [
                (diagnose.QUATERNION_ORDER_IN, lambda: ref(q, scalar_first=True)),
            ],
        )
        mine = own.get(id(case))
        if (
            verdict is not None
            and verdict.error is not None
            and own_wrong
            and mine is not None
            and matrix_error(np.asarray(value, dtype=float), mine) <= MATRIX_ATOL
        ):
            carried.append(case)
            return None
        return verdict

    run_check("matrix_from_quaternion", student_fn, cases, ref, judge)
    if carried:
        print(
            carried_message(
                task_name(student_fn, "matrix_from_quaternion"),
                name,
                task,
                len(carried),
                len(cases),
            )
        )


@learner_facing
def check_quaternion_from_matrix(
    student_fn, hidden: bool = False, batch: bool = False, canonical: bool = False
) -> None:
    """Check ``student_fn(R)``: the unit quaternion of R, up to sign (w >= 0 if ``canonical``).

    Cases include rotations by pi (w = 0, where a method that divides by w fails) and near pi
    (where reading w from the trace alone loses precision).
    """
    ref = _ref.quaternion_from_matrix

    def judge(case, value, expected):
        return _judge_rotation_quaternion(
            case,
            value,
            expected,
            [
                (
                    "your quaternion is the conjugate (the inverse rotation R^T): the vector part "
                    "has the wrong sign; x = (r32 - r23) / (4 w), not (r23 - r32) / (4 w).",
                    lambda: _ref.quaternion_conjugate(expected),
                ),
            ],
            canonical=canonical,
        )

    def pattern(failures, cases):
        if all(f.case.kind in ("singular", "near") for f in failures) and any(
            f.nan for f in failures
        ):
            return (
                "NaN at a rotation by pi: there w = cos(pi/2) = 0, and x = (r32 - r23) / "
                "(4 w) divides by 0. Use the largest of w^2, x^2, y^2, z^2 (read from the "
                "trace and the diagonal) to decide which component to divide by "
                "(Shepperd's method)."
            )
        return None

    run_check(
        "quaternion_from_matrix",
        student_fn,
        rotation_matrix_cases("quaternion_from_matrix", hidden, batch),
        ref,
        judge,
        extra_pattern=pattern,
    )
