r"""Checks for Rodrigues' formula applied to a frame (notes, section 7): the three axes of a frame
(the columns of F, or a stack of frames) rotated about one axis, each by the vector formula of
:mod:`autograder.checks.rodrigues`; error carried forward from the learner's own ``rodrigues``.
"""

from __future__ import annotations

import numpy as np

import rotations as _ref

from . import cases as _cases
from . import diagnose
from ._core import call_student, judge_array, learner_facing, run_check, task_name
from ._forward import carried_message, valid_values
from .compare import MATRIX_ATOL, matrix_error

__all__ = ["check_rotate_frame"]


def _frame_cases(hidden, batch=False):
    gen = _cases.rng("rodrigues/frame", hidden)
    C = _cases.Case
    n = 8 if hidden else 4
    F = _cases.random_rotation_matrices(gen, n + 2)
    k = _cases.random_unit_vectors(gen, n + 2)
    out = [
        C(
            "F = I (the axes of {A}), k = [0, 0, 1], theta = pi/2",
            (np.eye(3), np.array([0.0, 0, 1]), np.pi / 2),
            kind="special",
        ),
        C(
            f"F = a random frame, k = {np.round(k[0], 4).tolist()}, theta = pi",
            (F[0], k[0], np.pi),
            kind="singular",
        ),
        C("F = a random frame, theta = 0", (F[1], k[1], 0.0), kind="singular"),
    ]
    for i in range(2, n + 2):
        t = float(gen.uniform(-np.pi, np.pi))
        out.append(
            C(
                f"F = random frame #{i - 1}, k = {np.round(k[i], 4).tolist()}, theta = {t:.6g}",
                (F[i], k[i], t),
            )
        )
    if batch:  # the frames of several bodies, turned together
        stack = _cases.random_rotation_matrices(gen, 4)
        out.append(
            C(
                f"F = a stack of 4 frames, shape (4, 3, 3), k = "
                f"{np.round(k[0], 4).tolist()}, theta = 1.2",
                (stack, k[0], 1.2),
                kind="batch",
            )
        )
        if hidden:
            out.append(
                C(
                    "F = a stack of shape (2, 3, 3, 3), theta = -2.5",
                    (_cases.random_rotation_matrices(gen, 6).reshape(2, 3, 3, 3), k[1], -2.5),
                    kind="batch",
                )
            )
    return out


def _rotate_frame(F, k, theta):
    """The axes (columns) of F, or of each frame of a stack (..., 3, 3), rotated: the columns
    as a batch of vectors for one call of rodrigues."""
    F = np.asarray(F, dtype=float)
    return np.swapaxes(_ref.rodrigues(np.swapaxes(F, -1, -2), k, theta), -1, -2)


def _valid_moving_frames(frames, cases) -> bool:
    """Whether the frames built from a student's rodrigues move with the input: finite 3x3,
    and not the unmoved frame everywhere. (They need not be rotations: a rodrigues with a
    wrong term is wrong in task 1, and rotate_frame built on it is right for it.)"""
    moved = False
    for F_student, case in zip(frames, cases, strict=True):
        if (
            F_student is None
            or F_student.shape != np.shape(case.args[0])
            or not np.isfinite(F_student).all()
        ):
            return False
        F, k, theta = case.args
        if abs(theta) > 1e-3 and matrix_error(F_student, F) > 1e-6:
            moved = True
    return moved and valid_values(frames)


@learner_facing
def check_rotate_frame(
    student_fn, uses: dict | None = None, hidden: bool = False, batch: bool = False
) -> None:
    """Check ``student_fn(F, k, theta)``: the axes of the frame F (its COLUMNS) each rotated by
    theta about the unit axis k with Rodrigues' formula; returns them as the columns of a 3x3.

    ``uses={"rodrigues": rodrigues}`` (the learner's task-1 function): it is called on the same
    columns; when ``rotate_frame`` is wrong but equals what the learner's own (wrong, but
    valid and input-dependent) ``rodrigues`` gives, the task passes with the message "rotate_frame
    is right for your rodrigues; rodrigues is wrong: fix task 1 first" (error carried
    forward). Diagnoses: the rows of F rotated, the result's axes as rows, theta in degrees.
    ``batch=True``: also stacks of frames F (..., 3, 3), each frame's axes rotated.
    """
    task = task_name(student_fn, "rotate_frame")
    cases = _frame_cases(hidden, batch)
    earlier = (uses or {}).get("rodrigues")
    own = []
    if earlier is not None:  # every call, unconditionally, before any judging: axis by axis
        for case in cases:
            F, k, theta = case.args
            frames = np.asarray(F, dtype=float).reshape(-1, 3, 3)
            own.append(
                [call_student(earlier, G[:, i].copy(), k, theta) for G in frames for i in range(3)]
            )
    own_frames = []
    for outcomes, case in zip(own, cases, strict=False):
        try:
            cols = [np.asarray(o.value, dtype=float) for o in outcomes if not o.raised]
            ok = len(cols) == len(outcomes) and all(c.shape == (3,) for c in cols)
            own_frames.append(
                np.swapaxes(np.array(cols).reshape(-1, 3, 3), -1, -2).reshape(
                    np.shape(case.args[0])
                )
                if ok
                else None
            )
        except (TypeError, ValueError):
            own_frames.append(None)
    own_wrong = bool(own_frames) and any(
        f is None or matrix_error(f, _rotate_frame(*c.args)) > MATRIX_ATOL
        for f, c in zip(own_frames, cases, strict=True)
    )
    own_valid = bool(own_frames) and _valid_moving_frames(own_frames, cases)
    index = {id(c): i for i, c in enumerate(cases)}
    carried = []

    def judge(case, value, expected):
        F, k, theta = case.args
        F = np.asarray(F, dtype=float)
        if case.is_batch:
            verdict = judge_array(
                value,
                expected,
                case,
                [
                    (
                        "you returned each frame's rotated axes as ROWS; return them as the "
                        "COLUMNS (swap the last two axes back).",
                        lambda: np.swapaxes(expected, -1, -2),
                    ),
                    (diagnose.DEGREES_IN, lambda: _rotate_frame(F, k, np.radians(theta))),
                ],
                rotation=False,
            )
            return _forwarded(case, value, verdict)
        verdict = judge_array(
            value,
            expected,
            case,
            [
                (
                    "you returned the rotated axes as ROWS; return them as the COLUMNS of a 3x3 "
                    "(np.stack(axes, axis=-1), or np.column_stack).",
                    lambda: np.swapaxes(expected, -1, -2),
                ),
                (
                    "you rotated the ROWS of F; the axes of a frame are the COLUMNS of F (F[:, "
                    "i]).",
                    lambda: (
                        np.stack([_ref.rodrigues(F[i, :], k, theta) for i in range(3)], axis=0).T
                    ),
                ),
                (
                    "you rotated the ROWS of F and returned them as rows: the axes of a frame are "
                    "the COLUMNS of F (F[:, i]), and the result holds them as columns too.",
                    lambda: np.stack([_ref.rodrigues(F[i, :], k, theta) for i in range(3)], axis=0),
                ),
                (diagnose.DEGREES_IN, lambda: _rotate_frame(F, k, np.radians(theta))),
                (
                    "your frame is turned by -theta (the cross product k x v has the wrong sign in "
                    "rodrigues, or theta is negated).",
                    lambda: _rotate_frame(F, k, -theta),
                ),
            ],
            rotation=False,
        )
        return _forwarded(case, value, verdict)

    def _forwarded(case, value, verdict):
        if verdict is not None and verdict.error is not None and own_wrong and own_valid:
            mine = own_frames[index[id(case)]]
            if mine is not None and matrix_error(value, mine) <= MATRIX_ATOL:
                carried.append(case)
                return None
        return verdict

    run_check(task, student_fn, cases, _rotate_frame, judge)
    if carried:
        print(carried_message(task, "rodrigues", 1, len(carried), len(cases)))
