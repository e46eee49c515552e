r"""The answers of assignment 08 and lecture 08 that are values, not functions: the exponential
series summed with sympy (task 2, where Rodrigues' formula appears from K^3 = -K), the number
of logarithms at pi (task 7), and lecture 08's check-yourself questions.
"""

from __future__ import annotations

import numpy as np

from . import short_answers
from ._core import (
    CheckFailed,
    learner_facing,
    student_answer,
)
from .answers import judge_choice, judge_number

__all__ = [
    "check_exp_series",
    "check_log_pi_count",
    "check_log_rz90",
    "check_log_singularity",
    "check_spatial_velocity",
]


def _series_expected(order):
    import sympy as sp

    theta = sp.Symbol("theta")
    a = sum(
        (-1) ** m * theta ** (2 * m + 1) / sp.factorial(2 * m + 1) for m in range((order + 1) // 2)
    )
    b = sum((-1) ** m * theta ** (2 * m + 2) / sp.factorial(2 * m + 2) for m in range(order // 2))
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
    for name, value, expected in (("coef_K", coef_K, a), ("coef_K2", coef_K2, b)):
        student = _rename(_as_sympy(value, name, matrix=False), by_name, name)
        if sp.expand(student - expected) == 0:
            print(f"{name}: correct")
            continue
        n_terms = (order + 1) // 2 if name == "coef_K" else order // 2
        first = 1 if name == "coef_K" else 2
        unsigned = sum(
            theta ** (2 * m + first) / sp.factorial(2 * m + first) for m in range(n_terms)
        )
        no_factorial = sum((-1) ** m * theta ** (2 * m + first) for m in range(n_terms))
        closed = sp.sin(theta) if name == "coef_K" else 1 - sp.cos(theta)
        cos_series = 1 - b if name == "coef_K2" else None
        diagnosis = None
        if sp.expand(student - unsigned) == 0:
            diagnosis = (
                "the signs do not alternate: you used K^3 = +K. For a unit axis "
                "K^3 = -K (check sp.simplify(K**3 + K) with kx^2 + ky^2 + kz^2 = 1), "
                "so K^(n+2) = -K^n and the signs alternate (your sum is the series of "
                "sinh or cosh - 1)."
            )
        elif sp.simplify(student - closed) == 0:
            diagnosis = (
                f"that is the limit, {closed}; the question asks for the SUM up to "
                f"n = {order} (a polynomial in theta), whose pattern you then "
                "recognise."
            )
        elif cos_series is not None and sp.expand(student - cos_series) == 0:
            diagnosis = (
                "that is the series of cos(theta) (with the n = 0 term 1); the "
                "coefficient of K^2 starts at n = 2: theta^2/2! - theta^4/4! + ..."
            )
        elif sp.expand(student - no_factorial) == 0:
            diagnosis = "the factorials are missing: the n-th term is (K theta)^n / n!."
        else:
            poly = sp.Poly(sp.expand(student), theta) if student.is_polynomial(theta) else None
            if poly is not None and poly.degree() != sp.Poly(expected, theta).degree():
                diagnosis = (
                    f"your polynomial has degree {poly.degree()}; summing up to "
                    f"n = {order} gives degree {sp.Poly(expected, theta).degree()}."
                )
        lines.append(
            f"{name}: not the coefficient of {'K' if name == 'coef_K' else 'K^2'} in "
            f"the sum up to n = {order}. Your answer: {student}"
            + (f"\nDiagnosis: {diagnosis}" if diagnosis else "")
        )
    if lines:
        raise CheckFailed("\n".join(lines)) from None


@learner_facing
def check_log_pi_count(answer, hidden: bool = False) -> None:
    """The number question: how many w with |w| <= pi have exp([w]) = R_x(pi)? Two: +-pi x."""
    judge_number(
        answer,
        2,
        "log_pi_count",
        atol=0.0,
        wrong=(
            (
                "at theta = pi the rotation by pi about x equals the rotation by pi about -x "
                "(R(k, pi) = R(-k, pi) = 2 k k^T - I), so both w = pi x and w = -pi x have |w| = "
                "pi.",
                1,
            ),
        ),
    )


# ----------------------------------------------------------------------------------------------
# short answers: the "check yourself" questions of lecture 08
# (course/08-exponential-coordinates.ipynb)
# ----------------------------------------------------------------------------------------------
@learner_facing
def check_log_rz90(answer, hidden: bool = False) -> None:
    """The exponential coordinates w = w_hat theta of R_z(90 degrees): (0, 0, pi/2)."""
    judge_number(
        answer,
        [0.0, 0.0, np.pi / 2],
        "my_w",
        wrong=short_answers.wrong(
            (
                "the axis of R_z is z, the third component: w = w_hat theta = (0, 0, pi/2).",
                [np.pi / 2, 0.0, 0.0],
            ),
            (
                "the axis of R_z is z, the third component: w = w_hat theta = (0, 0, pi/2).",
                [0.0, np.pi / 2, 0.0],
            ),
            (
                "that is the unit axis w_hat alone; the exponential coordinates are w_hat times "
                "the angle theta (in radians).",
                [0.0, 0.0, 1.0],
            ),
            ("the angle is in degrees; exponential coordinates use radians.", [0.0, 0.0, 90.0]),
            (
                "that is the inverse rotation R_z(-90 degrees): the axis is +z.",
                [0.0, 0.0, -np.pi / 2],
            ),
        ),
    )


@learner_facing
def check_log_singularity(answer, hidden: bool = False) -> None:
    """Where the log map of SO(3) is singular: only at theta = pi."""
    judge_choice(
        answer,
        "b",
        {
            "a": "at theta = 0 and at theta = pi",
            "b": "only at theta = pi",
            "c": "only at theta = 0",
        },
        "my_choice",
        why=short_answers.why(
            {
                "a": "at theta = 0 only the SPLIT into axis and angle breaks (any axis times 0); "
                "the log itself is w = 0, and near 0 it is smooth: w = vee(R - R^T)/2 to first "
                "order.",
                "c": "at theta = 0 the log is w = 0 and smooth nearby; at theta = pi it has two "
                "values, +pi w_hat and -pi w_hat, and jumps between them.",
            }
        ),
    )


@learner_facing
def check_spatial_velocity(answer, hidden: bool = False) -> None:
    """omega_s = R omega_b for R = R_z(90 degrees), omega_b = (1, 0, 0): (0, 1, 0)."""
    judge_number(
        answer,
        [0.0, 1.0, 0.0],
        "my_omega_s",
        wrong=short_answers.wrong(
            (
                "z is the axis of the orientation R = R_z(90 degrees), not of the turn: the body "
                "turns about its own x axis, which in {s} is the first column of R.",
                [0.0, 0.0, 1.0],
            ),
            (
                "that is R^T omega_b: the body-to-space map is omega_s = R omega_b (the columns of "
                "R are the body axes written in {s}).",
                [0.0, -1.0, 0.0],
            ),
            (
                "that is omega_b itself: the two agree only when R = I. Write the body x axis in "
                "{s}: it is the first column of R.",
                [1.0, 0.0, 0.0],
            ),
        ),
    )
