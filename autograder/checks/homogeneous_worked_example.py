r"""The notes' worked example end to end (assignment 04, task 6), against rotations.homogeneous:
the goal {G} seen from the body {B}, its Z-X-Z Euler angles, and the entry the notes print
wrong::

    ^B H_G = (^W H_B)^{-1} ^W H_G,      ^B_G R = R_z(alpha) R_x(beta) R_z(gamma)

The notes print that matrix with one wrong entry (lecture 04, Errata); :func:`check_notes_mistake`
asks the learner to find it, :func:`check_worked_example` compares with the correct value. The
poses (W_H_B, W_H_G and the printed B_H_G) are those of :mod:`autograder.checks.homogeneous`.
"""

from __future__ import annotations

import numpy as np

import rotations as _ref

from . import cases as _cases
from ._core import (
    CheckFailed,
    format_value,
    judge_array,
    learner_facing,
    student_answer,
)
from ._forward import Earlier, carried_message, earlier_function, valid_values, varying
from .answers import judge_number
from .compare import (
    MATRIX_ATOL,
    ROTATION_ATOL,
    euler_range_problems,
    euler_rotation_error,
    matrix_error,
)
from .homogeneous import _H, NOTES_B_H_G, W_H_B, W_H_G, _blocks

__all__ = ["check_notes_mistake", "check_worked_example", "check_worked_example_angles"]


def _worked_example_mistakes():
    inv = _ref.invert_transform
    R, d = _blocks(W_H_B)
    return [
        (
            "this is the matrix printed in the notes, which contains a mistake: compute B_H_G "
            "with your functions instead of copying it.",
            NOTES_B_H_G,
        ),
        (
            "the order matters (the notes say it does not): ^B H_G = ^B H_W ^W H_G = "
            "(W_H_B)^-1 @ W_H_G, the frames chaining B -> W -> G. W_H_G @ (W_H_B)^-1 means "
            "nothing here.",
            W_H_G @ inv(W_H_B),
        ),
        (
            "you computed ^G H_B = (W_H_G)^-1 @ W_H_B, the body seen from the goal: the task "
            "asks for the goal seen from the body.",
            inv(W_H_G) @ W_H_B,
        ),
        ("you did not invert W_H_B: ^B H_G = (W_H_B)^-1 @ W_H_G.", W_H_B @ W_H_G),
        (
            "your inverse of W_H_B is [[R^T, d]]: the translation of the inverse is -R^T d.",
            _H(R.T, d) @ W_H_G,
        ),
        (
            "your inverse of W_H_B has -d where it needs -R^T d (the translation not rotated).",
            _H(R.T, -d) @ W_H_G,
        ),
    ]


@learner_facing
def check_worked_example(answer, uses=None, name: str = "B_H_G", hidden: bool = False) -> None:
    """Check ``answer`` = ^B H_G = (W_H_B)^{-1} W_H_G of the notes' example (the correct value,
    not the notes' print).

    ``uses={"invert_transform": f}``: the student's inverse of the earlier task, called on
    W_H_B and W_H_G (always, before judging). An answer that equals f(W_H_B) @ W_H_G while f is
    wrong (and returns 4x4 transforms that depend on their input) passes with an
    error-carried-forward message. Diagnoses: the notes' printed matrix, the other order,
    ^G H_B, no inverse, the inverse taken as [[R^T, d]] or [[R^T, -d]]. The expected matrix
    is never printed.
    """
    answer = student_answer(answer, name)
    earlier_fn = earlier_function(uses, "invert_transform", "check_worked_example")
    earlier = Earlier("invert_transform", 3)
    if earlier_fn is not None:
        earlier.call(earlier_fn, "W_H_B", W_H_B.copy())
        earlier.call(earlier_fn, "W_H_G", W_H_G.copy())
    chain_fn = earlier_function(uses, "chain", "check_worked_example")
    chained = Earlier("chain", 5)
    if chain_fn is not None:  # the right inverse chained by the learner's chain, and two more
        chained.call(chain_fn, "B_H_G", [_ref.invert_transform(W_H_B), W_H_G.copy()])
        chained.call(chain_fn, "W_H_G W_H_B", [W_H_G.copy(), W_H_B.copy()])
        chained.call(chain_fn, "W_H_B", [W_H_B.copy()])
    if answer is None:
        raise CheckFailed(
            f"{name}: not answered yet: it is still None. Assign your answer to "
            f"{name} in the cell above (and run that cell)."
        ) from None
    expected = _ref.invert_transform(W_H_B) @ W_H_G
    case = _cases.Case(name, (), kind="special")
    if isinstance(answer, (list, tuple)):
        try:
            answer = np.asarray(answer, dtype=float)
        except (TypeError, ValueError):
            pass
    verdict = judge_array(
        answer, expected, case, _worked_example_mistakes(), rotation=False, atol=1e-9
    )
    if verdict is None:
        print(f"{name}: correct")
        return
    if verdict.error is not None and earlier_fn is not None and not earlier.raised:
        own_inv = earlier.values["W_H_B"]
        ok = all(_is_transform(v) for v in earlier.values.values()) and varying(
            list(earlier.values.values())
        )
        wrong = (
            ok and np.max(np.abs(np.asarray(own_inv, float) - _ref.invert_transform(W_H_B))) > 1e-9
        )
        if (
            wrong
            and np.max(np.abs(np.asarray(answer, float) - np.asarray(own_inv, float) @ W_H_G))
            <= 1e-9
        ):
            print(f"{name}: correct for your invert_transform")
            print(earlier.message(name))
            return
    if (
        verdict.error is not None
        and chain_fn is not None
        and not chained.raised
        and valid_values(list(chained.values.values()), (4, 4))
    ):
        mine = np.asarray(chained.values["B_H_G"], dtype=float)
        if (
            np.max(np.abs(mine - expected)) > 1e-9
            and np.max(np.abs(np.asarray(answer, float) - mine)) <= 1e-9
        ):
            print(f"{name}: correct for your chain")
            print(chained.message(name))
            return
    problem = verdict.problem
    if verdict.error is not None:  # never say where it differs: that would give away task (c)
        problem = f"your {name} is not (W_H_B)^-1 W_H_G."
    lines = [f"{name}: wrong.", "Your answer:", format_value(answer), f"Problem: {problem}"]
    if verdict.diagnosis:
        lines.append(f"Diagnosis: {verdict.diagnosis}")
    raise CheckFailed("\n".join(lines)) from None


def _is_transform(value) -> bool:
    try:
        H = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        return False
    if H.shape != (4, 4) or not np.isfinite(H).all():
        return False
    return bool(np.allclose(H[3], [0, 0, 0, 1]) and _ref.is_rotation_matrix(H[:3, :3]))


@learner_facing
def check_worked_example_angles(
    answer,
    name: str = "zxz_angles",
    hidden: bool = False,
    uses: dict | None = None,
    task: str | None = None,
) -> None:
    """Check ``answer`` = the Z-X-Z Euler angles (moving axes) of ^B_G R in DEGREES, first and
    third in (-180, 180], middle in [0, 180]: R = R_z(alpha) R_x(beta) R_z(gamma).

    Compared by the rotation they rebuild, then the ranges. Diagnoses: radians, the notes'
    R_z R_y R_z (Z-Y-Z angles), another convention (named), the angles of ^G_B R (the inverse),
    the other solution branch. The expected angles are never printed.

    ``uses={"B_H_G": B_H_G}`` (and ``task``, the task that computes it): the learner's own
    transform, read after the answer; when it is wrong but its rotation block is a rotation,
    angles that rebuild that block (in range) pass (error carried forward).
    """
    answer = student_answer(answer, name)
    own_name, own = next(iter((uses or {}).items()), (None, None))
    if own_name is not None:
        own = student_answer(own, own_name)
    if answer is None:
        raise CheckFailed(
            f"{name}: not answered yet: it is still None. Assign your answer to "
            f"{name} in the cell above (and run that cell)."
        ) from None
    try:
        got = np.asarray(answer, dtype=float)
    except (TypeError, ValueError):
        raise CheckFailed(
            f"{name}: your answer is {type(answer).__name__} {answer!r:.60}; "
            "expected three numbers (alpha, beta, gamma) in degrees."
        ) from None
    if got.shape != (3,) or not np.isfinite(got).all():
        raise CheckFailed(
            f"{name}: your answer has shape {got.shape}; expected three finite "
            "numbers (alpha, beta, gamma) in degrees."
        ) from None
    R = (_ref.invert_transform(W_H_B) @ W_H_G)[:3, :3]
    err = euler_rotation_error(np.radians(got), R, "zxz", "moving")
    if err > ROTATION_ATOL * 100 and own_name is not None and _is_transform(own):
        own_R = np.asarray(own, dtype=float)[:3, :3]
        if (
            np.max(np.abs(own_R - R)) > 1e-9
            and euler_rotation_error(np.radians(got), own_R, "zxz", "moving") <= ROTATION_ATOL * 100
            and not euler_range_problems(np.radians(got), "zxz")
        ):
            print(f"{name}: correct for your {own_name}")
            print(carried_message(name, own_name, task))
            return
    if err <= ROTATION_ATOL * 100:
        problems = euler_range_problems(np.radians(got), "zxz")
        if not problems:
            print(f"{name}: correct")
            return
        lines = [
            f"{name}: wrong.",
            "Your answer:",
            format_value(got),
            "Diagnosis: your angles rebuild B_R_G but are not the standard solution: "
            "beta in [0, 180] degrees (sin beta >= 0), alpha and gamma in (-180, 180]. "
            "You found the other branch (alpha + 180, -beta, gamma + 180).",
        ]
        raise CheckFailed("\n".join(lines)) from None
    from .euler import _angles_diagnosis

    # the likely mistakes first: with these right angles many conventions coincide
    t, tol = np.radians(got), ROTATION_ATOL * 100
    likely = [
        (
            euler_rotation_error(t, R, "zyz", "moving") <= tol,
            "your angles are Z-Y-Z angles: the notes write R_z(alpha) R_y(beta) R_z(gamma), but "
            "Z-X-Z has R_x in the middle: R_z(alpha) R_x(beta) R_z(gamma).",
        ),
        (
            euler_rotation_error(t, R.T, "zxz", "moving") <= tol,
            "your angles describe the inverse rotation G_R_B = (B_R_G)^T: take the angles of the "
            "rotation block of B_H_G (the goal seen from the body).",
        ),
        (
            euler_rotation_error(t, R, "zxz", "fixed") <= tol,
            "fixed versus moving frame swapped: your angles are Z-X-Z fixed angles "
            "(R_z(gamma) R_x(beta) R_z(alpha)); Euler angles are about the moving axes.",
        ),
        (
            euler_rotation_error(t, R, "zxz", "moving") > tol
            and euler_rotation_error(got, R, "zxz", "moving") <= tol,
            "your angles are in radians; the task asks for degrees (np.degrees).",
        ),
    ]
    diagnosis = next((text for hit, text in likely if hit), None) or _angles_diagnosis(
        got, R, "zxz", "moving", degrees=True
    )
    lines = [
        f"{name}: wrong.",
        "Your answer:",
        format_value(got),
        f"Problem: R_z(alpha) R_x(beta) R_z(gamma) with your angles differs from B_R_G "
        f"by {err:.3g}.",
    ]
    if diagnosis:
        lines.append(f"Diagnosis: {diagnosis}")
    raise CheckFailed("\n".join(lines)) from None


@learner_facing
def check_notes_mistake(
    answer,
    name: str = "notes_mistake",
    hidden: bool = False,
    uses: dict | None = None,
    task: str | None = None,
) -> None:
    """Check ``answer`` = (row, column, correct value) of the one wrong entry of the notes'
    ^B H_G, with Python indices from 0. Diagnoses: indices from 1, the notes' (wrong) value
    instead of the correct one. Neither the entry nor the value is ever printed. (The answer
    is read through the boundary by :func:`judge_number`, once.)

    ``uses={"B_H_G": B_H_G}``: the learner's matrix the entry is found by comparing with the
    notes' print (``task``). When it is wrong, an entry where it differs from the print, with
    its value there, is right for it (error carried forward)."""
    expected_H = _ref.invert_transform(W_H_B) @ W_H_G
    accept = ()
    if uses:
        own_name, own = next(iter(uses.items()))
        own = student_answer(own, own_name)
        try:
            own = np.asarray(own, dtype=float)
        except (TypeError, ValueError):
            own = None
        if (
            own is not None
            and own.shape == (4, 4)
            and np.isfinite(own).all()
            and matrix_error(own, expected_H) > MATRIX_ATOL
        ):
            message = carried_message(name, own_name, task)
            accept = tuple(
                (message, (int(r), int(c), float(own[r, c])))
                for r, c in np.argwhere(np.abs(own - NOTES_B_H_G) > 1e-9)
            )
    ((row, col),) = np.argwhere(np.abs(expected_H - NOTES_B_H_G) > 1e-12)
    right = (int(row), int(col), float(expected_H[row, col]))
    printed = float(NOTES_B_H_G[row, col])
    wrong = (
        (
            "you counted from 1; Python indices start at 0 (row 0 is the first row).",
            (row + 1, col + 1, right[2]),
        ),
        (
            "the entry is right, but the value you give is the one the notes print; give the "
            "correct value.",
            (row, col, printed),
        ),
        (
            "you counted from 1 (Python indices start at 0), and the value is the one the "
            "notes print; give the correct value.",
            (row + 1, col + 1, printed),
        ),
    )
    try:
        judge_number(answer, right, name, atol=1e-9, wrong=wrong, accept=accept)
    except CheckFailed as failure:
        text = str(failure)
        if "Diagnosis:" not in text and text.startswith(f"{name}: wrong."):
            text += (
                "\nDiagnosis: that entry of the notes' matrix is not the wrong one (or "
                "the value is not right): compare the notes' B_H_G with yours entry by "
                "entry (np.argwhere(~np.isclose(B_H_G, notes_B_H_G)))."
            )
        raise CheckFailed(text) from None
