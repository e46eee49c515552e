r"""Checks on gimbal lock in angle sets: the middle angles at which an extraction is singular
(``check_singular_middle_angles``), which combination of the first and third angle a locked
rotation still determines (``check_gimbal_lock_combination``), and the lectures' check-yourself
questions on it.

At a singular middle angle (+-pi/2 for Tait-Bryan sequences, 0 and pi for proper Euler ones) the
first and third rotation turn about the same line, so R depends on one combination of their
angles only. How the conversion checks treat the lock is described in
:mod:`autograder.checks.euler`.
"""

from __future__ import annotations

import numpy as np

import rotations as _ref

from ._core import CheckFailed, format_value, learner_facing, student_answer
from .answers import judge_choice

__all__ = [
    "check_gimbal_lock_combination",
    "check_locked_alpha",
    "check_singular_middle_angles",
    "check_tait_bryan_lock",
    "check_zyz_lock_at_180",
]


# ------------------------------------------------------------- singular middle angles (answer)
def _as_numbers(answer, name: str) -> np.ndarray:
    import sympy as sp

    if isinstance(answer, sp.Set):
        if not isinstance(answer, sp.FiniteSet):
            raise CheckFailed(
                f"{name}: your answer is the sympy set {answer}; expected finitely "
                "many angles (solve on an interval such as "
                "sp.Interval.Lopen(-sp.pi, sp.pi))."
            ) from None
        answer = list(answer)
    if isinstance(answer, (set, frozenset)):
        answer = sorted(answer, key=float)
    if not isinstance(answer, (list, tuple, np.ndarray)):
        answer = [answer]
    items = np.ravel(np.asarray(answer, dtype=object))
    if any(isinstance(x, str) for x in items):
        raise CheckFailed(
            f"{name}: your answer {answer!r:.80} holds strings; expected numbers "
            "(radians), e.g. [0.5, 1.5] or float(s) of sympy's solutions, not "
            "'0.5'."
        ) from None
    try:
        return np.array([float(x) for x in items])
    except (TypeError, ValueError):
        raise CheckFailed(
            f"{name}: your answer is {type(answer).__name__} {answer!r:.80}; "
            "expected a list of numbers (radians), e.g. [0.5, 1.5]."
        ) from None


def _wrapped(x: np.ndarray) -> np.ndarray:
    x = np.mod(x + np.pi, 2 * np.pi) - np.pi
    return np.where(np.isclose(x, -np.pi, atol=1e-9), np.pi, x)


@learner_facing
def check_singular_middle_angles(
    answer, axes: str, name: str = "singular_middle", hidden: bool = False
) -> None:
    """Check a list of the middle angles in (-pi, pi] at which the extraction of the sequence
    ``axes`` is singular (gimbal lock): +-pi/2 for Tait-Bryan, 0 and pi for proper Euler.

    Accepts a list, tuple or array of numbers or sympy numbers (or a sympy FiniteSet); angles
    equal modulo 2 pi count as one. Diagnoses: degrees, one of the two missing, the locks of the
    other kind of sequence, extra values. The expected angles are never printed.
    """
    answer = student_answer(answer, name)
    if answer is None:
        raise CheckFailed(
            f"{name}: not answered yet: it is still None. Assign your answer to "
            f"{name} in the cell above (and run that cell)."
        ) from None
    axes = axes.lower()
    proper = axes[0] == axes[2]
    values = _as_numbers(answer, name)
    expected = np.array([0.0, np.pi]) if proper else np.array([-np.pi / 2, np.pi / 2])
    other = np.array([-np.pi / 2, np.pi / 2]) if proper else np.array([0.0, np.pi])

    def same_set(a, b):
        a = np.unique(np.round(_wrapped(a), 9))
        b = np.unique(np.round(_wrapped(b), 9))
        return a.shape == b.shape and np.allclose(a, b, atol=1e-8)

    inside = bool(np.all((values > -np.pi + 1e-9) & (values <= np.pi + 1e-9)))
    if values.size and np.isfinite(values).all() and same_set(values, expected) and inside:
        print(f"{name}: correct")
        return
    lines = [f"{name}: wrong.", "Your answer:", format_value(values)]
    if values.size and np.isfinite(values).all() and same_set(values, expected):
        outside = [float(v) for v in values if not -np.pi + 1e-9 < v <= np.pi + 1e-9]
        lines.append(
            f"Diagnosis: the task asks for the angles in (-pi, pi]; {outside[0]!r} is "
            "outside it (the same angle as one inside, plus or minus 2 pi). Solve on "
            "sp.Interval.Lopen(-sp.pi, sp.pi)."
        )
    elif values.size and same_set(np.radians(values), expected):
        lines.append(
            "Diagnosis: your angles are in degrees; give them in radians (sympy's "
            "solveset gives exact multiples of pi)."
        )
    elif values.size and same_set(values, other):
        kind = "Tait-Bryan (three different axes)" if proper else "proper Euler (first = third)"
        lines.append(
            f"Diagnosis: these are the singular middle angles of a {kind} sequence; "
            f"{axes.upper()} is not one. Find the entry of the symbolic matrix that "
            "depends on the middle angle only and solve entry**2 = 1."
        )
    elif values.size and set(np.round(_wrapped(values), 9)) < set(np.round(expected, 9)):
        lines.append(
            "Diagnosis: one singular angle is missing: solve on the whole interval "
            "(-pi, pi], e.g. sp.solveset(entry**2 - 1, b, sp.Interval.Lopen(-sp.pi, "
            "sp.pi))."
        )
    else:
        lines.append(
            "Diagnosis: at a singular middle angle the entry that depends on it alone "
            "is +1 or -1 (then the four entries that carry the other two angles "
            "vanish). Solve entry**2 = 1 with sympy on (-pi, pi]."
        )
    raise CheckFailed("\n".join(lines)) from None


# ----------------------------------------------- what a gimbal lock leaves determined (choice)
LOCK_OPTIONS = {
    "a": "only the SUM of the first and the third angle",
    "b": "only the DIFFERENCE of the first and the third angle",
    "c": "the first and the third angle, each on its own",
    "d": "neither: R does not depend on the first and third angles at all",
}


def _lock_key(axes: str, frame: str, middle: float) -> str:
    t = np.array([0.3, middle, 0.7])
    R = _ref.matrix_from_euler(t, axes, frame)
    if np.max(np.abs(_ref.matrix_from_euler(t + [0.2, 0, 0.2], axes, frame) - R)) < 1e-12:
        return "b"
    if np.max(np.abs(_ref.matrix_from_euler(t + [0.2, 0, -0.2], axes, frame) - R)) < 1e-12:
        return "a"
    return "c"


@learner_facing
def check_gimbal_lock_combination(
    answer, axes: str, frame: str, middle: float, name: str = "lock_answer", hidden: bool = False
) -> None:
    """Check a choice among :data:`LOCK_OPTIONS`: which combination of the first and third
    angle a rotation at the singular middle angle ``middle`` still determines (computed from
    the reference: shifting both angles by the same amount, or by opposite amounts)."""
    correct = _lock_key(axes.lower(), frame.lower(), middle)
    hint = (
        "Try it with numbers: add the same small angle to both the first and the third "
        "angle and see whether the matrix changes, then add it to one and subtract it from "
        "the other."
    )
    why = {
        "a": "R at this middle angle does not change when you add the same angle to the first "
        "and third angle, so the sum is not what it keeps. " + hint,
        "b": "R at this middle angle does not change when you add an angle to the first and "
        "subtract it from the third, so the difference is not what it keeps. " + hint,
        "c": "at gimbal lock the first and the third rotation turn about the same line, so "
        "one degree of freedom is lost: R cannot fix both angles. " + hint,
        "d": "R still depends on the two angles, through one combination of them. " + hint,
    }
    judge_choice(answer, correct, LOCK_OPTIONS, name, why)


# ----------------------------------------------------------------------------------------------
# lectures 01-03: check-yourself questions (ungraded, through autograder.checks.practice)
# ----------------------------------------------------------------------------------------------
@learner_facing
def check_locked_alpha(answer, hidden: bool = False) -> None:
    """Lecture 01: fixed X-Y-Z (gamma, beta, alpha) = (10, 90, 30) degrees is locked; with
    gamma = 50 the same matrix needs alpha = 70 (at beta = +90 only alpha - gamma counts)."""
    from .answers import judge_number

    judge_number(
        answer,
        70.0,
        "locked_alpha",
        unit=" degrees",
        wrong=(
            (
                "that keeps alpha + gamma = 40. At beta = +90 degrees the X-Y-Z fixed matrix "
                "depends on alpha - gamma only (sympy's R_lock above): keep alpha - gamma = 20.",
                -10.0,
            ),
            ("that is the angle in radians; the question asks for degrees.", np.radians(70.0)),
            ("alpha did not change, but gamma did: the matrix changes too.", 30.0),
        ),
    )


@learner_facing
def check_zyz_lock_at_180(answer, hidden: bool = False) -> None:
    """Lecture 02: at Z-Y-Z beta = 180 degrees only alpha - gamma is determined."""
    from .answers import judge_choice

    judge_choice(
        answer,
        "difference",
        {"sum": "alpha + gamma", "difference": "alpha - gamma"},
        "zyz_lock_at_180",
        why={
            "sum": (
                "the sum is what counts at beta = 0, where z'' = +z. At beta = 180 "
                "degrees R_y(180) turns z onto -z, so the third turn runs the other way "
                "round the same line: substitute beta = pi in R_zyz and simplify."
            )
        },
    )


@learner_facing
def check_tait_bryan_lock(answer, hidden: bool = False) -> None:
    """Lecture 03: the positive middle angle (degrees) at which X-Z-Y moving locks: 90."""
    from .answers import judge_number

    judge_number(
        answer,
        90.0,
        "tait_bryan_lock",
        unit=" degrees",
        wrong=(
            (
                "0 (and 180) are the locks of proper Euler sequences, whose first and last axes "
                "are the same. In X-Z-Y the first and last axes are different: they line up when "
                "the middle turn is a quarter turn.",
                0.0,
            ),
            ("0 (and 180) are the locks of proper Euler sequences.", 180.0),
            ("that is the angle in radians; the question asks for degrees.", np.pi / 2),
        ),
    )
