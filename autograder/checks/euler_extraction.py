r"""Checks on reading angles off a rotation matrix, beyond the extraction function itself
(:func:`autograder.checks.euler.check_euler_from_matrix`): both solutions of the extraction
(``check_euler_solutions``) and a drone's roll, pitch and yaw read off its attitude matrix
(``check_drone_attitude``). The entries of the symbolic matrix that give the angles (assignment
01, task 2) are :mod:`autograder.checks.euler_entries`.

Angles are compared by the rotation they build, as in :mod:`autograder.checks.euler`, whose
diagnosis of a wrong angle triple (another convention, reversed order, degrees, R transposed)
they share.
"""

from __future__ import annotations

import numpy as np

import rotations as _ref
from rotations.euler import CONVENTIONS

from . import diagnose
from ._core import (
    CheckFailed,
    Verdict,
    call_student,
    form_verdict,
    format_value,
    learner_facing,
    run_check,
    student_answer,
    task_name,
)
from ._forward import carried_message, valid_values
from .compare import ROTATION_ATOL, euler_range_problems, euler_rotation_error
from .euler import _angles_diagnosis, _euler_matrix_cases

__all__ = ["check_drone_attitude", "check_euler_solutions"]


# ------------------------------------------------------------------- both solution branches
def _other_branch(angles, axes: str) -> np.ndarray:
    """The second solution: (t1 + pi, -t2, t3 + pi) for proper Euler sequences, (t1 + pi,
    pi - t2, t3 + pi) for Tait-Bryan ones, wrapped into (-pi, pi]."""
    t = np.asarray(angles, dtype=float)
    middle = -t[..., 1] if axes[0] == axes[2] else np.pi - t[..., 1]
    u = np.stack([t[..., 0] + np.pi, middle, t[..., 2] + np.pi], axis=-1)
    u = np.where(u > np.pi, u - 2 * np.pi, u)
    return np.where(u <= -np.pi, u + 2 * np.pi, u)


def _second_branch_problems(row, axes: str) -> list[str]:
    s = 1e-12
    problems = []
    for i, name in ((0, "first"), (2, "third")):
        if not (-np.pi - s < row[i] <= np.pi + s):
            problems.append(f"the {name} angle {row[i]:.6g} is outside (-pi, pi]")
    if axes[0] == axes[2]:
        if not (-np.pi - s <= row[1] <= s):
            problems.append(
                f"the middle angle {row[1]:.6g} is outside [-pi, 0] (the second "
                "solution has sin(middle) <= 0)"
            )
    elif np.cos(row[1]) > 1e-12:
        problems.append(
            f"the middle angle {row[1]:.6g} is inside (-pi/2, pi/2) (the second "
            "solution has cos(middle) <= 0: pi - the first one's)"
        )
    return problems


@learner_facing
def check_euler_solutions(student_fn, axes: str, frame: str, hidden: bool = False) -> None:
    """Check ``student_fn(R)`` -> a (2, 3) array: both angle triples that rebuild R.

    Row 0 is the standard solution (first and third angle in (-pi, pi], middle in [0, pi] for
    proper Euler sequences, [-pi/2, pi/2] for Tait-Bryan ones); row 1 the other branch: middle
    in [-pi, 0] (proper, (t1 + pi, -t2, t3 + pi)) or with cos(middle) <= 0 (Tait-Bryan,
    (t1 + pi, pi - t2, t3 + pi)), first and third in (-pi, pi]. At gimbal lock any split that
    rebuilds R is right in either row. Diagnoses: the first row as in
    :func:`check_euler_from_matrix`; a second row equal to the first; the middle angle negated
    without adding pi to the others; out of range.
    """
    axes, frame = axes.lower(), frame.lower()
    if (axes, frame) not in CONVENTIONS:
        raise ValueError(f"check_euler_solutions: unknown convention ({axes!r}, {frame!r})")
    task = task_name(student_fn, "euler_solutions")

    def ref(R):
        first = _ref.euler_from_matrix(R, axes, frame)
        return np.stack([first, _other_branch(first, axes)])

    def judge(case, value, expected):
        if np.shape(value) == (3,):
            return Verdict(
                "returned one angle triple, shape (3,); expected both solutions, "
                "shape (2, 3): row 0 the standard one, row 1 the second one "
                "(np.stack([first, second]))."
            )
        verdict = form_verdict(
            value, np.asarray(expected), case, "a numpy array of two angle triples (one per row)"
        )
        if verdict is not None:
            return verdict
        (R,) = case.args
        got = np.asarray(value, dtype=float)
        err0 = euler_rotation_error(got[0], R, axes, frame)
        if err0 > ROTATION_ATOL:
            return Verdict(
                f"row 0 does not rebuild R: matrix_from_euler(row 0, {axes!r}, "
                f"{frame!r}) differs from R by {err0:.3g}.",
                _angles_diagnosis(got[0], R, axes, frame),
                err0,
            )
        problems = euler_range_problems(got[0], axes)
        if problems:
            return Verdict(
                "row 0 rebuilds R but is out of range: " + "; ".join(problems) + ".",
                "row 0 is the standard solution; bring the first and third angles "
                "into (-pi, pi] (add or subtract 2 pi) and take the middle angle "
                "with the positive square root.",
                0.0,
            )
        err1 = euler_rotation_error(got[1], R, axes, frame)
        proper = axes[0] == axes[2]
        if err1 > ROTATION_ATOL:
            negated = (
                got[0] * np.array([1.0, -1.0, 1.0])
                if proper
                else np.array([got[0][0], np.pi - got[0][1], got[0][2]])
            )
            diagnosis = None
            if np.max(np.abs(got[1] - negated)) < 1e-9:
                diagnosis = (
                    "changing the middle angle alone is no solution: the other "
                    "branch also turns the first and the third angle by pi, "
                    + ("(t1 + pi, -t2, t3 + pi)" if proper else "(t1 + pi, pi - t2, t3 + pi)")
                    + ", wrapped into (-pi, pi]."
                )
            return Verdict(
                f"row 1 does not rebuild R: matrix_from_euler(row 1, {axes!r}, "
                f"{frame!r}) differs from R by {err1:.3g}.",
                diagnosis or _angles_diagnosis(got[1], R, axes, frame),
                err1,
            )
        problems = _second_branch_problems(got[1], axes)
        if problems and case.kind != "singular":
            same = np.max(np.abs(got[1] - got[0])) < 1e-9
            return Verdict(
                "row 1 rebuilds R but is not the second solution: " + "; ".join(problems) + ".",
                (
                    "row 1 is the same triple as row 0: give the OTHER solution, "
                    if same
                    else "the second solution is "
                )
                + ("(t1 + pi, -t2, t3 + pi)" if proper else "(t1 + pi, pi - t2, t3 + pi)")
                + ", with the first and third angles wrapped into (-pi, pi].",
                0.0,
            )
        return None

    run_check(
        task,
        student_fn,
        _euler_matrix_cases(axes, frame, hidden, False),
        ref,
        judge,
        singular=diagnose.singular_euler(axes),
    )


# ------------------------------------------------------------------- a drone's attitude (answer)
#: A drone's attitude from its flight log, ^W_B R (the body frame {B} in the world frame {W}).
#: Assignment 01 asks for its roll, pitch and yaw in degrees (X-Y-Z fixed angles).
DRONE_ATTITUDE = np.array(
    [
        [-0.716400192901162, -0.42405663733215176, 0.554027735718823],
        [0.4637591635932823, -0.8826999766038209, -0.07594859766232237],
        [0.5212467762916498, 0.2025258493085809, 0.829026584958167],
    ]
)


@learner_facing
def check_drone_attitude(
    answer,
    axes: str = "xyz",
    frame: str = "fixed",
    name: str = "drone_rpy",
    hidden: bool = False,
    uses: dict | None = None,
    task: str | None = None,
) -> None:
    """Check ``answer`` = the angles of :data:`DRONE_ATTITUDE` in the convention (axes, frame),
    in DEGREES, in the standard ranges. The default is roll, pitch, yaw: X-Y-Z fixed angles
    (gamma, beta, alpha), R = R_z(yaw) R_y(pitch) R_x(roll), pitch in [-90, 90], roll and yaw
    in (-180, 180]. The expected angles are never printed. Diagnoses: radians, the angles in
    reversed order ((yaw, pitch, roll) for roll-pitch-yaw), another convention (named), the
    inverse rotation, out of range, rounded numbers typed.

    ``uses={"fixed_xyz_from_matrix": f}``: the learner's X-Y-Z fixed extraction, called on the
    drone's matrix and two others; when it is wrong (finite angles that depend on R) the
    answer it gives (in degrees; reversed for the moving Z-Y'-X'' twin) passes (error carried
    forward, "fix ``task`` first")."""
    answer = student_answer(answer, name)
    own_name, own_fn = next(iter((uses or {}).items()), (None, None))
    own = []
    if own_fn is not None:  # every call, unconditionally, before judging
        own = [
            call_student(own_fn, M.copy())
            for M in (DRONE_ATTITUDE, _ref.rot_x(0.4) @ _ref.rot_y(-0.7), _ref.rot_z(2.0))
        ]
    if answer is None:
        raise CheckFailed(
            f"{name}: not answered yet: it is still None. Assign your answer to "
            f"{name} in the cell above (and run that cell)."
        ) from None
    axes, frame = axes.lower(), frame.lower()
    try:
        got = np.asarray(answer, dtype=float)
    except (TypeError, ValueError):
        raise CheckFailed(
            f"{name}: your answer is {type(answer).__name__} {answer!r:.60}; "
            "expected three numbers (angles in degrees)."
        ) from None
    if got.shape != (3,):
        raise CheckFailed(
            f"{name}: your answer has shape {got.shape}; expected three "
            "numbers (angles in degrees)."
        ) from None
    R = DRONE_ATTITUDE
    expected = _ref.euler_from_matrix(R, axes, frame, degrees=True)
    if np.isfinite(got).all() and np.max(np.abs(got - expected)) <= 1e-6:
        print(f"{name}: correct")
        return
    if own and not any(o.raised for o in own) and valid_values([o.value for o in own], (3,)):
        mine = np.degrees(np.asarray(own[0].value, dtype=float))
        if (axes, frame) == ("zyx", "moving"):  # fixed X-Y-Z read in reverse
            mine = mine[::-1]
        wrong = (
            euler_rotation_error(np.asarray(own[0].value, dtype=float), R, "xyz", "fixed") > 1e-8
        )
        if wrong and np.max(np.abs(got - mine)) <= 1e-6:
            print(f"{name}: correct for your {own_name}")
            print(carried_message(name, own_name, task))
            return
    lines = [f"{name}: wrong.", "Your answer:", format_value(got)]
    err = euler_rotation_error(np.radians(got), R, axes, frame)
    if err <= 1e-8:
        diagnosis = (
            "your angles rebuild R but are out of range: the middle angle in "
            + ("[0, 180]" if axes[0] == axes[2] else "[-90, 90]")
            + ", the first and third in (-180, 180] (the other of the two solutions?)."
        )
    elif err < 1e-3:
        diagnosis = (
            "close, but not within 1e-6 degrees: compute the angles with numpy "
            "(your function, np.degrees) instead of typing rounded numbers."
        )
    else:
        diagnosis = _angles_diagnosis(got, R, axes, frame, degrees=True)
        if diagnosis and "reversed order" in diagnosis and (axes, frame) == ("xyz", "fixed"):
            diagnosis = (
                "your angles are (yaw, pitch, roll); the answer asks for (roll, "
                "pitch, yaw) = (gamma, beta, alpha), the order in which the "
                "rotations are applied."
            )
    if diagnosis:
        lines.append(f"Diagnosis: {diagnosis}")
    raise CheckFailed("\n".join(lines)) from None
