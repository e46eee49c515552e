r"""Checks on the entries of the symbolic Euler-angle matrix that give the angles (assignment 01,
task 2): the one entry that depends on the middle angle alone (``check_middle_angle_entry``,
found with sympy for any convention) and the pairs of entries of R_z(alpha) R_y(beta) R_x(gamma)
whose atan2 gives the outer angles (``check_angle_pairs``).

Both accept, for error carried forward, entries of the learner's own (wrong) sympy matrix that
do what the task asks of them. Extracting the angles numerically is
:mod:`autograder.checks.euler` and :mod:`autograder.checks.euler_extraction`.
"""

from __future__ import annotations

import numpy as np

from . import cases as _cases
from ._core import CheckFailed, learner_facing, student_answer
from ._forward import carried_message
from .answers import judge_number

__all__ = ["check_angle_pairs", "check_middle_angle_entry"]


# ---------------------------------------------------- the entry that gives the middle angle
def _middle_entry(axes: str, frame: str) -> tuple[int, int]:
    import sympy as sp

    from rotations import symbolic as _sym

    t = sp.symbols("t1:4", real=True)
    M = _sym.matrix_from_euler(t, axes, frame)
    return next((i, j) for i in range(3) for j in range(3) if M[i, j].free_symbols == {t[1]})


@learner_facing
def check_middle_angle_entry(
    answer,
    axes: str,
    frame: str,
    name: str = "middle_entry",
    hidden: bool = False,
    uses: dict | None = None,
    middle: str = "beta",
    task: str | None = None,
) -> None:
    """Check ``answer`` = (row, column), Python indices from 0, of the one entry of the
    convention's matrix that depends on the middle angle alone (found with sympy here, e.g.
    r31 = -sin(beta) for X-Y-Z fixed: (2, 0)). Diagnoses: indices from 1, row and column
    swapped. The expected entry is never printed.

    ``uses={"R_xyz": R_xyz}``: the learner's own sympy matrix (read first); when it is wrong
    there (the right entry does not depend on the symbol named ``middle`` alone) an entry of it
    that does is right for it (error carried forward, "fix ``task`` first")."""
    i, j = _middle_entry(axes.lower(), frame.lower())
    accept = ()
    if uses:
        own_name, own = next(iter(uses.items()))
        own = student_answer(own, own_name)
        entries = _entries_of_one_symbol(own, middle)
        if entries and (i, j) not in entries:
            message = carried_message(name, own_name, task)
            accept = tuple((f"{name}: correct for your {own_name}\n{message}", e) for e in entries)
    judge_number(
        answer,
        (i, j),
        name,
        atol=1e-9,
        accept=accept,
        wrong=(
            ("you counted from 1; Python indices start at 0 (r11 is R[0, 0]).", (i + 1, j + 1)),
            ("row and column are swapped: (row, column), r_ij is R[i - 1, j - 1].", (j, i)),
            ("row and column are swapped, and Python indices start at 0.", (j + 1, i + 1)),
        ),
    )


@learner_facing
def check_angle_pairs(
    alpha_from, gamma_from, hidden: bool = False, uses: dict | None = None, task: str | None = None
) -> None:
    """Assignment 01, task 2 (c): the pairs of entries of R_z(alpha) R_y(beta) R_x(gamma) that
    give the outer angles, read off the expanded product: ``alpha_from`` = (r21, r11) =
    cos(beta) (sin(alpha), cos(alpha)), ``gamma_from`` = (r32, r33) = cos(beta) (sin(gamma),
    cos(gamma)), so alpha = atan2(*alpha_from) for cos(beta) > 0. Each entry is checked with
    the symbolic checks; the expected entries are not in the test cell. Diagnoses: the pair
    in the other order (atan2 takes the sine first), a pair of the other angle.

    ``uses={"R_xyz": R_xyz}`` (task 2 (a), read after the pairs): when the learner's matrix is
    wrong, pairs of its own entries whose atan2 is the angle pass (error carried forward)."""
    import sympy as sp

    from .symbolic import check_symbolic_equal

    a, b, g = sp.symbols("alpha beta gamma")
    pairs = {
        "alpha_from": student_answer(alpha_from, "alpha_from"),
        "gamma_from": student_answer(gamma_from, "gamma_from"),
    }
    if uses:
        own_name, own = next(iter(uses.items()))
        own = student_answer(own, own_name)
        right = _sym_matrix_from_euler_named()
        if _pairs_fit(own, right, pairs, a, b, g):
            print(f"alpha_from, gamma_from: correct for your {own_name}")
            print(carried_message("alpha_from and gamma_from", own_name, task))
            return
    for name, angle, other in (("alpha_from", a, g), ("gamma_from", g, a)):
        pair = pairs[name]
        if pair is None:
            raise CheckFailed(
                f"{name}: not answered yet: it is still None. Assign your answer "
                f"to {name} in the cell above (and run that cell)."
            ) from None
        if not isinstance(pair, (tuple, list)) or len(pair) != 2:
            raise CheckFailed(
                f"{name}: expected a pair (two entries of R_xyz: the one with "
                f"the sine first), got {type(pair).__name__} {pair!r:.60}."
            ) from None
        sine, cosine = sp.cos(b) * sp.sin(angle), sp.cos(b) * sp.cos(angle)
        for part, value, expected, swapped in (
            (f"{name}[0]", pair[0], sine, cosine),
            (f"{name}[1]", pair[1], cosine, sine),
        ):
            check_symbolic_equal(
                value,
                expected,
                symbols=(a, b, g),
                name=part,
                hidden=hidden,
                wrong_answers=[
                    (
                        f"the pair is in the other order: atan2 takes the "
                        f"sine part first, {name} = (cos(beta) sin, cos(beta) "
                        "cos).",
                        swapped,
                    ),
                    (
                        f"this entry carries {other}, not {angle}.",
                        sp.cos(b) * (sp.sin(other) if part.endswith("[0]") else sp.cos(other)),
                    ),
                ],
            )


def _sym_matrix_from_euler_named():
    import sympy as sp

    from rotations import symbolic as _sym

    a, b, g = sp.symbols("alpha beta gamma")
    return _sym.rot_z(a) * _sym.rot_y(b) * _sym.rot_x(g)


def _pairs_fit(own, right, pairs, a, b, g) -> bool:
    """Whether ``own`` (the learner's sympy matrix) is wrong and each pair is two of its entries
    (or their negatives) with atan2(pair) = the angle at random points (cos(beta) > 0): right
    for their matrix."""
    import sympy as sp

    if not isinstance(own, sp.MatrixBase) or own.shape != (3, 3):
        return False
    try:
        names = {"alpha": a, "beta": b, "gamma": g}
        own = own.xreplace({s: names.get(s.name, s) for s in own.free_symbols})
        entries = list(own)
        gen = _cases.rng("angle-pairs/forward")
        points = [
            {a: gen.uniform(-3, 3), b: gen.uniform(-1.4, 1.4), g: gen.uniform(-3, 3)}
            for _ in range(4)
        ]
        if all(abs(float((own - right).subs(p).norm())) < 1e-9 for p in points):
            return False  # their matrix is right: the pairs are simply wrong
        for name, angle in (("alpha_from", a), ("gamma_from", g)):
            pair = pairs[name]
            if not isinstance(pair, (tuple, list)) or len(pair) != 2:
                return False
            if not all(
                any(sp.simplify(x - e) == 0 or sp.simplify(x + e) == 0 for e in entries)
                for x in pair
            ):
                return False
            for p in points:
                s, c = float(pair[0].subs(p)), float(pair[1].subs(p))
                if abs(np.arctan2(s, c) - float(angle.subs(p))) > 1e-9:
                    return False
        return True
    except (TypeError, ValueError, AttributeError):
        return False


def _entries_of_one_symbol(matrix, symbol: str) -> list[tuple[int, int]]:
    """The (row, column) of the entries of a 3x3 sympy matrix whose only symbol is named
    ``symbol`` (none when ``matrix`` is not such a matrix)."""
    import sympy as sp

    if not isinstance(matrix, sp.MatrixBase) or matrix.shape != (3, 3):
        return []
    return [
        (r, c)
        for r in range(3)
        for c in range(3)
        if {s.name for s in matrix[r, c].free_symbols} == {symbol}
    ]
