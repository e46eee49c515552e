r"""Checks for compositions of two elementary rotations (assignment 00): the function that
composes them about fixed or moving axes (``check_compose``, with error carried forward from the
learner's own R_x, R_y, R_z) and numeric answers about the composed R, the whole matrix or one of
its columns (``check_compose_answer``).

About moving axes the second rotation post-multiplies, R = R_first(a) R_second(b); about fixed
axes it pre-multiplies, R = R_second(b) R_first(a) (notes, sections 1 and 2).
"""

from __future__ import annotations

import numpy as np

import rotations as _ref

from . import cases as _cases
from . import diagnose
from ._core import (
    CheckFailed,
    Verdict,
    call_student,
    form_verdict,
    format_value,
    judge_array,
    learner_facing,
    run_check,
    student_answer,
    task_name,
)
from ._forward import carried_message, valid_values
from .rotation_matrix import _ELEMENTARY

__all__ = [
    "check_compose",
    "check_compose_answer",
]

#: Tolerance of numeric answers to questions (entries of a matrix or vector).
ANSWER_ATOL = 1e-6


# ------------------------------------------------------------------------------ composition
def _compose_reference(first: str, second: str, frame: str):
    f1, f2 = _ELEMENTARY[first], _ELEMENTARY[second]
    if frame == "moving":
        return lambda a, b: f1(a) @ f2(b)
    return lambda a, b: f2(b) @ f1(a)


def _frame_words(first, second, frame):
    F, S = first.upper(), second.upper()
    if frame == "moving":
        return (
            (
                f"rotating about {first} by a, then about the NEW (moving) {second} axis by b "
                f"post-multiplies: R = R_{first}(a) R_{second}(b)"
            ),
            F,
            S,
        )
    return (
        (
            f"rotating about {first} by a, then about the FIXED {second} axis by b "
            f"pre-multiplies: R = R_{second}(b) R_{first}(a)"
        ),
        F,
        S,
    )


def _valid_pieces(outcomes) -> bool:
    """True when a student's elementary rotation returned rotation matrices that change with
    the angle (so that crediting work built on it is deserved, not a loophole for a function
    that returns the identity or zeros everywhere)."""
    values = []
    for o in outcomes:
        if o.raised:
            return False
        try:
            R = np.asarray(o.value, dtype=float)
        except (TypeError, ValueError):
            return False
        if R.shape[-2:] != (3, 3) or not np.isfinite(R).all():
            return False
        if not np.all(_ref.is_rotation_matrix(R, 1e-6)):
            return False
        values.append(R.reshape(-1, 9))
    spread = np.ptp(np.concatenate(values), axis=0).max() if values else 0.0
    return bool(spread > 1e-3)


@learner_facing
def check_compose(
    student_fn,
    first: str = "z",
    second: str = "x",
    frame: str = "moving",
    hidden: bool = False,
    batch: bool = False,
    name: str | None = None,
    uses: dict | None = None,
) -> None:
    """Check ``student_fn(a, b)``: rotate about ``first`` by a, then about ``second`` by b.

    ``frame="moving"``: the second rotation is about the new (rotated) axis, so
    R = R_first(a) R_second(b) (post-multiplication, notes section 2). ``frame="fixed"``: about
    the fixed axis, R = R_second(b) R_first(a) (pre-multiplication, notes section 1).

    ``uses={"rot_z": rot_z, "rot_x": rot_x}``: the student's own elementary rotations, which
    the composition is meant to use. They are called on the same angles; when the composition
    is right *for them* but they are wrong (valid rotations, just not the right ones), the
    composition passes, with a note saying which earlier function to fix (error carried
    forward), and a wrong composition is never blamed on the order when the pieces explain it.
    """
    first, second, frame = first.lower(), second.lower(), frame.lower()
    if first not in "xyz" or second not in "xyz" or frame not in ("fixed", "moving"):
        raise ValueError(
            "check_compose: first and second must be 'x', 'y' or 'z' and frame "
            f"'fixed' or 'moving'; got {first!r}, {second!r}, {frame!r}"
        )
    ref = _compose_reference(first, second, frame)
    other = _compose_reference(first, second, "fixed" if frame == "moving" else "moving")
    rule, _, _ = _frame_words(first, second, frame)
    task = name or task_name(student_fn, "compose")
    cases = _cases.angle_pair_cases(f"compose/{first}{second}/{frame}", hidden, batch)

    # the student's own pieces on the same angles: every call made, whatever comes back
    names = (f"rot_{first}", f"rot_{second}")
    pieces = {}
    if uses:
        for key in names:
            if key in uses:
                pieces[key] = [
                    call_student(uses[key], case.args[0 if key == names[0] else 1])
                    for case in cases
                ]
    own_ok = {key: _valid_pieces(outs) for key, outs in pieces.items()}
    own_right = {}
    for key, outs in pieces.items():
        axis = key[-1]
        own_right[key] = all(
            not o.raised
            and judge_array(
                o.value, _ELEMENTARY[axis](case.args[0 if key == names[0] else 1]), case
            )
            is None
            for o, case in zip(outs, cases, strict=True)
        )
    carried: set[str] = set()

    def own_product(index):
        A = np.asarray(pieces[names[0]][index].value, dtype=float)
        B = np.asarray(pieces[names[1]][index].value, dtype=float)
        return A @ B if frame == "moving" else B @ A

    def judge(case, value, expected):
        index = cases.index(case)
        wrong = [k for k in names if k in own_right and not own_right[k]]
        if len(pieces) == 2 and wrong:
            try:
                mine = own_product(index)
            except (TypeError, ValueError):
                mine = None
            if (
                mine is not None
                and form_ok(value, mine, case)
                and np.max(np.abs(np.asarray(value, dtype=float) - mine)) <= 1e-9
            ):
                fix = " and ".join(wrong)
                if all(own_ok[k] for k in wrong):
                    carried.update(wrong)
                    return None
                verb = "are" if len(wrong) > 1 else "is"
                return Verdict(
                    f"wrong values: your {task} is right for your {fix}, but {fix} "
                    f"{verb} wrong (not rotation matrices that change with the "
                    "angle).",
                    f"fix {fix} first; {task} will then be right too.",
                    1.0,
                )
        a, b = case.args
        alternatives = [
            (
                "fixed versus moving frame swapped: you multiplied in the other order. "
                + rule
                + ".",
                lambda: other(a, b),
            ),
            (
                "you swapped the two angles: a belongs to the rotation about "
                f"{first}, b to the rotation about {second}.",
                lambda: ref(b, a),
            ),
            (
                "the order of the product is right but both factors are transposed (each "
                "elementary rotation has its sin signs swapped).",
                lambda: (
                    np.swapaxes(_ELEMENTARY[first](a), -1, -2)
                    @ np.swapaxes(_ELEMENTARY[second](b), -1, -2)
                    if frame == "moving"
                    else np.swapaxes(_ELEMENTARY[second](b), -1, -2)
                    @ np.swapaxes(_ELEMENTARY[first](a), -1, -2)
                ),
            ),
            (diagnose.DEGREES_IN, lambda: ref(np.radians(a), np.radians(b))),
            (
                "you used element-wise multiplication (*) instead of the matrix product (@ or "
                "np.matmul).",
                lambda: _ELEMENTARY[first](a) * _ELEMENTARY[second](b),
            ),
        ]
        return judge_array(value, expected, case, alternatives)

    def form_ok(value, mine, case):
        return form_verdict(value, mine, case) is None

    run_check(task, student_fn, cases, ref, judge)
    for key in names:
        if key in carried:
            print(carried_message(task, key, {"rot_x": 1, "rot_y": 2, "rot_z": 3}.get(key)))


@learner_facing
def check_compose_answer(
    answer,
    a: float,
    b: float,
    first: str = "z",
    second: str = "x",
    frame: str = "moving",
    column: int | None = None,
    name: str = "answer",
    atol: float = ANSWER_ATOL,
    uses: dict | None = None,
    task: str | None = None,
    by_hand: bool = False,
) -> None:
    """Check a numeric answer about the composition R (see :func:`check_compose`).

    With ``column=None`` the answer is the whole matrix R; with ``column=j`` it is column j of
    R: the j-th axis of the rotated frame {B} in the coordinates of {A} (the columns of A_B R
    are the axes of {B}). The expected value is not shown in the failure message (it is the
    answer to the question); the diagnosis is. Tolerance: ``atol`` (default
    :data:`ANSWER_ATOL`), so compute the answer with numpy rather than typing rounded numbers;
    ``by_hand=True`` (a lecture's check-yourself question) uses the course's rule for numbers
    worked out by hand instead (4 significant digits, :func:`.answers.hand_tolerance`).
    A mistake is named only when it is the one cause the answer fits: when two known mistakes
    give the same numbers (the sign of the angle and a row instead of a column, for
    R_y(-90 deg)), the diagnosis names both.

    ``uses={"compose_zx": compose_zx}`` (and ``task``, e.g. "task 5 (a)", the task that writes
    it): the learner's composition, called at (a, b) and two other pairs; an answer right for
    it while it is wrong (3x3 results that depend on the angles) passes (error carried forward).
    """
    from .answers import hand_tolerance

    answer = student_answer(answer, name)
    own_name, own_fn = next(iter((uses or {}).items()), (None, None))
    own = []
    if own_fn is not None:  # every call, unconditionally, before judging
        own = [call_student(own_fn, *ab) for ab in ((a, b), (0.3, -1.1), (-2.0, 0.7))]
    ref = _compose_reference(first, second, frame)
    other = _compose_reference(first, second, "fixed" if frame == "moving" else "moving")
    R = ref(a, b)
    expected = R if column is None else R[:, column]
    alternatives = []
    if column is not None:
        alternatives.append(
            (
                f"you took row {column} of R; the axes of {{B}} in {{A}} are the COLUMNS of A_B R.",
                R[column, :],
            )
        )
        alternatives.append(
            (
                "fixed versus moving frame swapped: " + _frame_words(first, second, frame)[0] + ".",
                other(a, b)[:, column],
            )
        )
        alternatives.append((diagnose.DEGREES_IN, ref(np.radians(a), np.radians(b))[:, column]))
        alternatives.append(
            (
                "the sign of the angle: this is the axis for the opposite turn. "
                "R_y(t) has +sin t in row 0 and -sin t in row 2, the other way "
                "round from R_x(t) and R_z(t).",
                ref(-a, -b)[:, column],
            )
        )
    else:
        alternatives.append(
            (
                "fixed versus moving frame swapped: " + _frame_words(first, second, frame)[0] + ".",
                other(a, b),
            )
        )
    case = _cases.Case(f"{name} (a = {a:.6g}, b = {b:.6g})", (), kind="special")
    if answer is None:
        raise CheckFailed(
            f"{name}: not answered yet: it is still None. Assign your answer to "
            f"{name} in the cell above (and run that cell)."
        ) from None
    if isinstance(answer, (list, tuple)):  # a plain list of numbers is fine for an answer
        try:
            answer = np.asarray(answer, dtype=float)
        except (TypeError, ValueError):
            pass
    if by_hand:
        atol = hand_tolerance(expected)
    try:
        value = np.asarray(answer, dtype=float)
    except (TypeError, ValueError):
        value = None
    if value is not None:  # several mistakes fit the same numbers: name them all, not one
        fits = [
            m
            for m, c in alternatives
            if np.shape(c) == value.shape and np.max(np.abs(value - c), initial=0.0) <= atol
        ]
        if len(fits) > 1 and not np.allclose(value, expected, atol=atol):
            alternatives = [
                ("this answer fits more than one mistake; check each: " + " OR ".join(fits), value)
            ]
    verdict = judge_array(answer, expected, case, alternatives, rotation=column is None, atol=atol)
    if verdict is not None and column is not None and np.shape(answer) in ((3, 1), (1, 3)):
        flat = np.ravel(np.asarray(answer, dtype=float))
        if np.max(np.abs(flat - expected)) <= atol:
            verdict.diagnosis = (
                f"the values are right, but {name} is a "
                f"{'column' if np.shape(answer) == (3, 1) else 'row'} matrix "
                f"of shape {np.shape(answer)}; the task asks for a flat array "
                f"of 3 numbers, shape (3,): take the column with R[:, "
                f"{column}] (not R[:, {column}:{column + 1}]) or .ravel()."
            )
    if (
        verdict is not None
        and own
        and verdict.error is not None
        and not any(o.raised for o in own)
        and valid_values([o.value for o in own], (3, 3))
    ):
        mine = np.asarray(own[0].value, dtype=float)
        mine_answer = mine if column is None else mine[:, column]
        if (
            np.max(np.abs(mine - R)) > atol
            and np.max(np.abs(np.asarray(answer, dtype=float) - mine_answer)) <= atol
        ):
            print(f"{name}: correct for your {own_name}")
            print(carried_message(name, own_name, task))
            return
    if verdict is not None:
        lines = [
            f"{name}: wrong.",
            "Your answer:",
            format_value(answer, precision=8),
            f"Problem: {verdict.problem}",
        ]
        if verdict.error is not None and verdict.error < 1e-2 and not verdict.diagnosis:
            verdict.diagnosis = (
                f"close, but not right to 4 significant digits (within {atol:g})."
                if by_hand
                else f"close, but not within {atol:g}: compute the answer with "
                "numpy (np.cos, np.sin, @) instead of typing rounded numbers."
            )
        if verdict.diagnosis:
            lines.append(f"Diagnosis: {verdict.diagnosis}")
        raise CheckFailed("\n".join(lines)) from None
    print(f"{name}: correct")
