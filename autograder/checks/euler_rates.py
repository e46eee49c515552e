r"""Checks for Euler-angle rates (lecture 02, section 6): the matrix E with omega = E q-dot.

For angles q = (alpha, beta, gamma) about the moving axes, R = R_a1(alpha) R_a2(beta)
R_a3(gamma), the angular velocity in {A}'s coordinates is linear in the rates::

    [omega] = R-dot R^T,     column j of E = vee(dR/dq_j R^T)

Column j is the axis the j-th rotation turns about, in {A}'s coordinates; E is singular
(det E = 0) exactly at gimbal lock. The assignment derives E for Z-X-Z (the convention of
assignment 04) with sympy; the expected matrices live here, not in the released test cell.

Typical mistakes diagnosed: the body-frame matrix R^T E (R^T dR/dq: omega in {B}, what a
gyroscope reads), every column of the opposite sign (vee of the transpose), the fixed axes
z, x, z as columns, the columns in another order, the transpose; det E of the opposite sign.
"""

from __future__ import annotations

import itertools

from ._core import learner_facing
from .symbolic import check_symbolic_equal, check_symbolic_matrix

__all__ = ["check_euler_rate_determinant", "check_euler_rate_matrix"]


def _zxz():
    """(R, E, the symbols) of Z-X-Z about the moving axes."""
    import sympy as sp

    from rotations import symbolic as _sym

    a, b, g = sp.symbols("alpha beta gamma")
    R = _sym.matrix_from_euler((a, b, g), "zxz", "moving")
    E = sp.Matrix(
        [
            [0, sp.cos(a), sp.sin(a) * sp.sin(b)],
            [0, sp.sin(a), -sp.cos(a) * sp.sin(b)],
            [1, 0, sp.cos(b)],
        ]
    )
    return R, E, (a, b, g)


@learner_facing
def check_euler_rate_matrix(E_zxz, hidden: bool = False) -> None:
    """Check ``E_zxz`` = E(alpha, beta) of Z-X-Z moving angles: omega = E (alpha-dot,
    beta-dot, gamma-dot), column j = vee(dR/dq_j R^T) (sympy, entry by entry)."""
    import sympy as sp

    R, E, (a, b, g) = _zxz()
    cols = [E[:, j] for j in range(3)]
    check_symbolic_matrix(
        E_zxz,
        E,
        name="E_zxz",
        symbols=(g,),
        hidden=hidden,
        transposed=(
            "your matrix is the transpose of E: each rotation's axis is a COLUMN of "
            "E (omega = E q-dot adds the columns, weighted by the rates), so put "
            "vee(dR/dq_j R^T) in column j (sp.Matrix.hstack)."
        ),
        wrong_answers=[
            (
                "this is the body-frame matrix R^T E (you computed vee(R^T dR/dq_j)): it gives "
                "omega in {B}'s coordinates, what a gyroscope on the body reads. omega in {A}'s "
                "coordinates is vee(dR/dq_j R^T), R^T on the right.",
                sp.simplify(R.T * E),
            ),
            (
                "every column has the opposite sign: vee reads W = dR/dq_j R^T as (W[2, 1], "
                "W[0, 2], W[1, 0]), W = [[0, -w3, w2], [w3, 0, -w1], [-w2, w1, 0]]; (R dR/dq_j^T) "
                "is -W.",
                -E,
            ),
            (
                "your columns are the fixed axes z, x, z of {A}: only the first rotation turns "
                "about a fixed axis; the second turns about the x axis the first one left, "
                "R_z(alpha) x, and the third about R_z(alpha) R_x(beta) z.",
                sp.Matrix([[0, 1, 0], [0, 0, 0], [1, 0, 1]]),
            ),
        ]
        + [
            (
                "your columns are the right ones in another order: column j belongs to the "
                "j-th angle, (alpha-dot, beta-dot, gamma-dot) in that order.",
                sp.Matrix.hstack(*(cols[j] for j in order)),
            )
            for order in itertools.permutations(range(3))
            if order != (0, 1, 2)
        ],
    )


@learner_facing
def check_euler_rate_determinant(
    det_E, hidden: bool = False, uses: dict | None = None, task: str | None = None
) -> None:
    """Check ``det_E`` = det E of Z-X-Z = -sin(beta), zero exactly at gimbal lock.

    ``uses={"E_zxz": E_zxz}``: the learner's E of part (a); the determinant of a wrong E_zxz
    passes with "fix ``task`` first" (error carried forward)."""
    import sympy as sp

    _, E, (a, b, g) = _zxz()
    own = {name: (value, E) for name, value in (uses or {}).items()}
    check_symbolic_equal(
        det_E,
        -sp.sin(b),
        name="det_E",
        symbols=(a, g),
        hidden=hidden,
        uses=own or None,
        built=lambda m: m.det(),
        task=task,
        wrong_answers=[
            (
                "the sign: det E = -sin(beta) here. Swapping two columns of E flips "
                "the sign of its determinant: are yours in the order (alpha, beta, "
                "gamma)?",
                sp.sin(b),
            )
        ],
    )
