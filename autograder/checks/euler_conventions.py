r"""Checks on the 24 conventions themselves: in which convention given angles build a given
matrix (``check_identify_convention``), and the rule fixed a1a2a3 (t1, t2, t3) = moving a3a2a1
(t3, t2, t1) (``check_moving_equivalent``, and lecture 03's question on it).

The conversions in each convention are checked in :mod:`autograder.checks.euler`.
"""

from __future__ import annotations

import numpy as np

import rotations as _ref
from rotations.euler import AXES, CONVENTIONS, describe_convention

from . import cases as _cases
from ._core import CheckFailed, Verdict, learner_facing, run_check, student_answer, task_name
from ._forward import Earlier, earlier_function, rotation_like, varying
from .compare import ROTATION_ATOL, euler_rotation_error
from .euler import _rule

__all__ = [
    "check_fixed_to_moving",
    "check_identify_convention",
    "check_moving_equivalent",
]


# ------------------------------------------------------------------- which convention is it?
def _identify_cases(hidden: bool):
    """``(angles, R)`` with R built from the angles by one convention each."""
    gen = _cases.rng("identify-convention", hidden)
    chosen = list(CONVENTIONS)
    if not hidden:  # fixed and moving, Tait-Bryan and proper, and the reversed-rule pairs
        chosen = [
            ("xyz", "fixed"),
            ("zyx", "moving"),
            ("zyx", "fixed"),
            ("xyz", "moving"),
            ("zyz", "moving"),
            ("zxz", "fixed"),
            ("yzx", "moving"),
            ("xyx", "fixed"),
        ]
    else:
        chosen = [chosen[i] for i in gen.permutation(len(chosen))]
    out = []
    for axes, frame in chosen:
        lo, hi = (0.3, np.pi - 0.3) if axes[0] == axes[2] else (-1.2, 1.2)
        angles = np.array(
            [
                gen.uniform(0.3, 2.8) * gen.choice([-1, 1]),
                gen.uniform(lo, hi),
                gen.uniform(0.3, 2.8) * gen.choice([-1, 1]),
            ]
        )
        R = _ref.matrix_from_euler(angles, axes, frame)
        out.append(
            _cases.Case(
                f"angles = {np.round(angles, 6).tolist()}, R = "
                "matrix_from_euler(angles, <the convention to find>)",
                (angles, R),
            )
        )
    return out


def _parse_convention(value):
    """``(axes, frame)`` in lower case from the student's answer, or a problem in words."""
    expected = (
        "a tuple (axes, frame) of two strings, e.g. ('zyx', 'moving'); axes one of "
        + ", ".join(AXES[:3])
        + ", ... (12 sequences) and frame 'fixed' or 'moving'"
    )
    if value is None:
        return None, "returned None: did you forget the `return` statement?"
    if (
        not isinstance(value, (tuple, list))
        or len(value) != 2
        or not all(isinstance(v, str) for v in value)
    ):
        return None, f"returned {type(value).__name__} {value!r:.60}; expected {expected}."
    axes, frame = value[0].strip().lower(), value[1].strip().lower()
    if axes not in AXES or frame not in ("fixed", "moving"):
        return None, f"returned {tuple(value)!r}, which is not a convention; expected {expected}."
    return (axes, frame), None


@learner_facing
def check_identify_convention(student_fn, uses=None, hidden: bool = False) -> None:
    """Check ``student_fn(angles, R)`` -> ``(axes, frame)``: the convention (of the 24) in which
    ``angles`` build R, i.e. matrix_from_euler(angles, axes, frame) = R.

    Any convention that rebuilds R is right (for the random angles of the cases it is unique).
    ``uses={"matrix_from_euler": f}``: the student's own generic matrix_from_euler(angles, axes,
    frame) of the earlier task; it is called on every case's angles in all 24 conventions, and
    an answer that is right for it (while it is wrong, and returns rotations that depend on the
    convention) passes with an error-carried-forward message. Diagnoses: fixed and moving
    swapped, the axes reversed, the reversed-rule twin (fixed a1a2a3 = moving a3a2a1 only with
    the angles reversed), a wrong answer format.
    """
    task = task_name(student_fn, "identify_convention")
    if not callable(student_fn):
        run_check(task, student_fn, [], None, None)
    earlier_fn = earlier_function(uses, "matrix_from_euler", "check_identify_convention")
    cases = _identify_cases(hidden)
    earlier = Earlier("matrix_from_euler", 1)
    if earlier_fn is not None:  # every call, for every case, before any judging
        for i, case in enumerate(cases):
            for conv in CONVENTIONS:
                earlier.call(earlier_fn, (i, conv), case.args[0], *conv)
    index = {id(c): i for i, c in enumerate(cases)}
    earlier_right = (
        earlier_fn is not None
        and not earlier.raised
        and all(
            euler_rotation_error_safe(
                earlier.values[(i, conv)], _ref.matrix_from_euler(c.args[0], *conv)
            )
            <= ROTATION_ATOL
            for i, c in enumerate(cases)
            for conv in CONVENTIONS
        )
    )
    earlier_valid = (
        earlier_fn is not None
        and not earlier.raised
        and all(rotation_like(v) for v in earlier.values.values())
        and varying([earlier.values[(0, conv)] for conv in CONVENTIONS])
    )
    forwarded = []

    def ref(angles, R):
        for conv in CONVENTIONS:
            if np.max(np.abs(_ref.matrix_from_euler(angles, *conv) - R)) <= ROTATION_ATOL:
                return conv
        raise AssertionError("no convention rebuilds R")  # pragma: no cover - cases are built

    def judge(case, value, expected):
        conv, problem = _parse_convention(value)
        if (
            problem
            and value is None
            and earlier_valid
            and not earlier_right
            and not any(
                euler_rotation_error_safe(earlier.values[(index[id(case)], c)], case.args[1])
                <= ROTATION_ATOL
                for c in CONVENTIONS
            )
        ):
            forwarded.append(case)  # no convention rebuilds R with their matrix_from_euler
            return None
        if problem:
            return Verdict(problem)
        angles, R = case.args
        err = float(np.max(np.abs(_ref.matrix_from_euler(angles, *conv) - R)))
        if err <= ROTATION_ATOL:
            return None
        if earlier_valid and not earlier_right:
            own = earlier.values[(index[id(case)], conv)]
            if euler_rotation_error_safe(own, R) <= ROTATION_ATOL:
                forwarded.append(case)
                return None
        axes, frame = conv
        right_axes, right_frame = expected
        if axes == right_axes and frame != right_frame:
            diagnosis = (
                f"fixed versus moving swapped: {describe_convention(*conv)} build a "
                f"different matrix from these angles; {_rule(right_axes, right_frame)}"
                ". Try both frames for each sequence."
            )
        elif axes == right_axes[::-1] and frame != right_frame:
            diagnosis = (
                "fixed a1a2a3 (t1, t2, t3) equals moving a3a2a1 (t3, t2, t1): with the "
                "angles REVERSED. The angles here are given in the order of the axes "
                "of the convention to find, so that twin does not rebuild R."
            )
        elif axes == right_axes[::-1]:
            diagnosis = (
                "the axis sequence is reversed: angles[i] is the rotation about "
                "axes[i], the first angle about the first axis."
            )
        else:
            diagnosis = (
                f"{describe_convention(*conv)} do not rebuild R from these angles: "
                "try every one of the 24 conventions with your matrix_from_euler and "
                "compare with R (np.allclose)."
            )
        return Verdict(
            f"matrix_from_euler(angles, {axes!r}, {frame!r}) differs from R by {err:.3g}.",
            diagnosis,
            err,
        )

    run_check(task, student_fn, cases, ref, judge)
    if forwarded:
        print(earlier.message(task, len(forwarded), len(cases)))


def euler_rotation_error_safe(value, expected) -> float:
    """``max |value - expected|`` for a student's matrix, inf when it is not comparable."""
    try:
        v = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        return float("inf")
    if v.shape != np.shape(expected) or not np.isfinite(v).all():
        return float("inf")
    return float(np.max(np.abs(v - expected)))


# -------------------------------------------------------- fixed a1a2a3 = moving a3a2a1 (rule)
def _rule_cases(hidden: bool):
    gen = _cases.rng("fixed-moving-rule", hidden)
    out = []
    for axes in AXES:
        lo, hi = (0.2, np.pi - 0.2) if axes[0] == axes[2] else (-1.3, 1.3)
        angles = np.array(
            [gen.uniform(-np.pi, np.pi), gen.uniform(lo, hi), gen.uniform(-np.pi, np.pi)]
        )
        out.append(
            _cases.Case(
                f"axes = {axes!r}, angles = {np.round(angles, 6).tolist()} (fixed)", (axes, angles)
            )
        )
    if hidden:
        for axes in ("xyz", "zyz"):
            b = np.column_stack(
                [
                    gen.uniform(-np.pi, np.pi, 4),
                    gen.uniform(0.2, 1.3, 4),
                    gen.uniform(-np.pi, np.pi, 4),
                ]
            )
            out.append(
                _cases.Case(
                    f"axes = {axes!r}, angles = a batch of shape (4, 3) (fixed)",
                    (axes, b),
                    kind="batch",
                )
            )
    return out


@learner_facing
def check_moving_equivalent(student_fn, hidden: bool = False) -> None:
    """Check ``student_fn(axes, angles)`` -> ``(axes2, angles2)``, the moving-axes convention
    equal to the fixed one by the rule fixed a1a2a3 (t1, t2, t3) = moving a3a2a1 (t3, t2, t1),
    on all 12 sequences (hidden: also batches of angles, shape (N, 3)).

    Right when ``axes2`` is the reversed sequence and matrix_from_euler(angles2, axes2,
    "moving") = matrix_from_euler(angles, axes, "fixed"). Diagnoses: axes or angles not
    reversed (or neither), another moving sequence whose angles happen to rebuild R.
    """
    task = task_name(student_fn, "moving_equivalent")

    def ref(axes, angles):
        return axes[::-1], np.asarray(angles, dtype=float)[..., ::-1]

    def judge(case, value, expected):
        axes, angles = case.args
        angles = np.asarray(angles, dtype=float)
        want = "a tuple (axes2, angles2), e.g. ('zyx', np.array([t3, t2, t1]))"
        if value is None:
            return Verdict("returned None: did you forget the `return` statement?")
        if not isinstance(value, (tuple, list)) or len(value) != 2 or not isinstance(value[0], str):
            return Verdict(f"returned {type(value).__name__} {value!r:.60}; expected {want}.")
        axes2 = value[0].strip().lower()
        if axes2 not in AXES:
            return Verdict(
                f"returned the axes {value[0]!r}, which is not one of the 12 "
                f"sequences; expected {want}."
            )
        try:
            angles2 = np.asarray(value[1], dtype=float)
        except (TypeError, ValueError):
            return Verdict(
                f"returned the angles {value[1]!r:.60}; expected an array of shape {angles.shape}."
            )
        if angles2.shape != angles.shape:
            return Verdict(
                f"returned angles of shape {angles2.shape}; expected {angles.shape}"
                + (
                    " (one triple per row of the batch: reverse the LAST axis, angles[..., ::-1])"
                    if case.is_batch
                    else ""
                )
                + "."
            )
        R = _ref.matrix_from_euler(angles, axes, "fixed")
        err = euler_rotation_error(angles2, R, axes2, "moving")
        if axes2 == axes[::-1] and err <= ROTATION_ATOL:
            return None
        rev = np.allclose(angles2, angles[..., ::-1], atol=1e-12)
        same = np.allclose(angles2, angles, atol=1e-12)
        if axes2 == axes[::-1] and same and axes != axes[::-1]:
            diagnosis = "you reversed the axes but not the angles: reverse both."
        elif axes2 == axes and rev and axes != axes[::-1]:
            diagnosis = "you reversed the angles but not the axes: reverse both."
        elif axes2 == axes and same:
            diagnosis = (
                "you returned the same axes and angles: the same numbers about the "
                "moving axes are another rotation. Reverse both the axes and the "
                "angles."
            )
        elif err <= ROTATION_ATOL:
            diagnosis = (
                f"your angles do rebuild R about the moving axes {axes2.upper()}, but "
                "the rule asks for the reversed sequence a3a2a1 with the same three "
                "angles in reversed order."
            )
        else:
            diagnosis = None
        return Verdict(
            f"matrix_from_euler(angles2, {axes2!r}, 'moving') differs from "
            f"matrix_from_euler(angles, {axes!r}, 'fixed') by {err:.3g}"
            if np.isfinite(err)
            else "the angles returned are not finite numbers.",
            diagnosis,
            err,
        )

    run_check(task, student_fn, _rule_cases(hidden), ref, judge)


# ----------------------------------------------------------------------------------------------
# lecture 03: check-yourself question (ungraded, through autograder.checks.practice)
# ----------------------------------------------------------------------------------------------
@learner_facing
def check_fixed_to_moving(axes_answer, angles_answer, hidden: bool = False) -> None:
    """Lecture 03: fixed z-x-y (10, 20, 30) degrees = moving y-x-z (30, 20, 10)."""
    axes_answer = student_answer(axes_answer, "my_axes")
    angles_answer = student_answer(angles_answer, "my_angles")
    if not isinstance(axes_answer, str) or axes_answer.strip().lower() not in _ref.AXES:
        raise CheckFailed(
            f"my_axes: {axes_answer!r} is not an axis sequence; expected one of "
            + ", ".join(repr(a) for a in _ref.AXES)
            + "."
        ) from None
    axes = axes_answer.strip().lower()
    if axes != "yxz":
        hint = " That is the sequence itself: reverse it." if axes == "zxy" else ""
        raise CheckFailed(
            f"my_axes: {axes!r} is not the sequence that reproduces fixed z-x-y."
            + hint
            + " Fixed a1 a2 a3 = moving a3 a2 a1."
        ) from None
    try:
        angles = np.asarray(angles_answer, dtype=float)
    except (TypeError, ValueError):
        angles = None
    if angles is None or angles.shape != (3,) or not np.isfinite(angles).all():
        raise CheckFailed(
            f"my_angles: {angles_answer!r:.60} is not three numbers (degrees)."
        ) from None
    from .answers import hand_tolerance

    tol = hand_tolerance([30.0, 20.0, 10.0])  # numbers worked out by hand: 4 digits
    if np.allclose(angles, [30.0, 20.0, 10.0], rtol=0.0, atol=tol):
        print("fixed_to_moving: correct")
        return
    known = {
        (10.0, 20.0, 30.0): "the axes are reversed but the angles are not: reverse both, "
        "each angle stays with its axis.",
        tuple(np.radians([30.0, 20.0, 10.0])): "those are radians; the question asks for degrees.",
    }
    reason = next(
        (m for v, m in known.items() if np.allclose(angles, v, rtol=0.0, atol=tol)),
        "each angle stays with its axis: the angle about z (10), about x (20), "
        "about y (30), read in the order of the new sequence.",
    )
    raise CheckFailed(f"my_angles: {angles.tolist()} is not right.\nDiagnosis: {reason}") from None
