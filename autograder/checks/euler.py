r"""Checks for angle sets, all 24 conventions (notes, sections 1-3), against rotations.euler.

``angles[..., i]`` is the rotation about ``axes[i]``, applied in that order::

    fixed:   R = R_a3(t3) R_a2(t2) R_a1(t1)     (about the axes of the fixed frame {A})
    moving:  R = R_a1(t1) R_a2(t2) R_a3(t3)     (Euler angles, about the moving axes)

Extracted angles are compared by the rotation they build: matrix_from_euler(angles) = R to
``compare.ROTATION_ATOL``. At gimbal lock any split of the first and third angle that rebuilds R
is right. The ranges (first and third angle in (-pi, pi], middle in [-pi/2, pi/2] for
Tait-Bryan, [0, pi] for proper Euler sequences) are checked separately, with
``check_ranges=True``.

When the answer is wrong the check tries every one of the 24 conventions, and the angles in
reversed order, and names the one the student's function implements (with
``rotations.euler.describe_convention``).

The other checks on angle sets: :mod:`autograder.checks.euler_extraction` (both solutions, the
drone's attitude), :mod:`autograder.checks.euler_entries` (the entries of the symbolic matrix the
angles are read from), :mod:`autograder.checks.euler_lock`
(gimbal lock), :mod:`autograder.checks.euler_conventions` (which convention, fixed = moving
reversed) and :mod:`autograder.checks.euler_rates` (angular velocity).
"""

from __future__ import annotations

import numpy as np

import rotations as _ref
from rotations.euler import CONVENTIONS, describe_convention

from . import cases as _cases
from . import diagnose
from ._core import (
    Verdict,
    form_verdict,
    judge_array,
    learner_facing,
    run_check,
    task_name,
)
from .compare import ROTATION_ATOL, euler_range_problems, euler_rotation_error

__all__ = [
    "check_euler_from_matrix",
    "check_matrix_from_euler",
]


def _rule(axes: str, frame: str) -> str:
    a1, a2, a3 = axes.lower()
    if frame == "fixed":
        return (
            f"about fixed axes each new rotation multiplies from the LEFT: "
            f"R = R_{a3}(t3) R_{a2}(t2) R_{a1}(t1)"
        )
    return (
        f"about moving axes each new rotation multiplies from the RIGHT: "
        f"R = R_{a1}(t1) R_{a2}(t2) R_{a3}(t3)"
    )


def _convention_mistakes(axes: str, frame: str):
    """``(message, (axes2, frame2, reversed))`` for every other way of reading angles."""
    asked = describe_convention(axes, frame)
    other = "moving" if frame == "fixed" else "fixed"
    out = [
        (
            f"fixed versus moving frame swapped: your function builds "
            f"{describe_convention(axes, other)}; the task asks for {asked}: "
            f"{_rule(axes, frame)}.",
            (axes, other, False),
        ),
        (
            "angles in reversed order: you applied the angles in the opposite order to their "
            "axes. angles[i] is the rotation about axes[i] (the first angle about "
            f"{axes[0].upper()}); {_rule(axes, frame)}.",
            (axes, frame, True),
        ),
    ]
    for ax2, fr2 in CONVENTIONS:
        if (ax2, fr2) != (axes, frame):
            out.append(
                (
                    f"your function builds {describe_convention(ax2, fr2)}; the task "
                    f"asks for {asked}.",
                    (ax2, fr2, False),
                )
            )
    for ax2, fr2 in CONVENTIONS:
        if (ax2, fr2) != (axes, frame):
            out.append(
                (
                    f"your function builds {describe_convention(ax2, fr2)} with the "
                    f"angles in reversed order; the task asks for {asked}.",
                    (ax2, fr2, True),
                )
            )
    return out


def _angles_diagnosis(got, R, axes: str, frame: str, degrees: bool = False) -> str | None:
    """Why the angles ``got`` do not rebuild R in (axes, frame): another convention (named),
    reversed order, degrees (or radians where degrees are asked), the inverse rotation."""
    unit = np.radians if degrees else (lambda a: a)
    for message, (ax2, fr2, rev) in _convention_mistakes(axes, frame):
        if euler_rotation_error(unit(got[..., ::-1] if rev else got), R, ax2, fr2) <= ROTATION_ATOL:
            return message.replace("your function builds", "your angles are")
    if not degrees and euler_rotation_error(np.radians(got), R, axes, frame) <= ROTATION_ATOL:
        return "your angles are in degrees; the task asks for radians."
    if degrees and euler_rotation_error(got, R, axes, frame) <= ROTATION_ATOL:
        return "your angles are in radians; the task asks for degrees (np.degrees)."
    if euler_rotation_error(unit(got), np.swapaxes(R, -1, -2), axes, frame) <= ROTATION_ATOL:
        return (
            "your angles describe the inverse rotation R^T: you read the matrix "
            "transposed (r_ij where the formula has r_ji)."
        )
    return None


def _caller(student_fn, axes, frame, generic):
    if generic:
        return lambda x: student_fn(x, axes, frame)
    return student_fn


def exact_lock(R) -> np.ndarray:
    """A gimbal-lock matrix as a mathematician writes it: the entries that are 0 or +-1 in exact
    arithmetic (cos and sin of the locked middle angle, about 1e-17 off when computed) set
    exactly, so atan2 of two of them is atan2(0, 0) and an extraction without a gimbal-lock
    branch cannot rebuild R by luck."""
    R = np.array(R, dtype=float)
    R[np.abs(R) < 1e-12] = 0.0
    R[np.abs(R - 1.0) < 1e-12] = 1.0
    R[np.abs(R + 1.0) < 1e-12] = -1.0
    return R


def _euler_matrix_cases(axes, frame, hidden, batch):
    """Rotation matrices built from the Euler angle cases + random R. At each gimbal lock (both
    of them: middle angle +-pi/2 for Tait-Bryan, 0 and pi for proper Euler) the matrix is given
    twice: as computed (rounding noise where 0 belongs) and built exactly (:func:`exact_lock`)."""
    out = []
    for c in _cases.euler_angle_cases(axes, frame, hidden, batch):
        R = _ref.matrix_from_euler(c.args[0], axes, frame)
        text, note = c.label.removeprefix("angles = "), ""
        if "] (" in text:  # "[a, b, c] (gimbal lock ...)": keep the note outside the call
            text, note = text.split("] (", 1)
            text, note = text + "]", " (" + note
        out.append(
            _cases.Case(
                f"R = matrix_from_euler({text}, {axes!r}, {frame!r}){note}", (R,), kind=c.kind
            )
        )
        if c.kind == "singular":
            out.append(
                _cases.Case(
                    f"R = matrix_from_euler({text}, {axes!r}, {frame!r}) built exactly, its zeros "
                    f"exactly 0 and its ones exactly +-1{note}",
                    (exact_lock(R),),
                    kind="singular",
                )
            )
    gen = _cases.rng(f"euler-matrices/{axes}/{frame}", hidden)
    for i, R in enumerate(_cases.random_rotation_matrices(gen, 4 if hidden else 2)):
        out.append(_cases.Case(f"R = random rotation #{i + 1}", (R,)))
    out.append(_cases.Case("R = I (the identity)", (np.eye(3),), kind="singular"))
    return out


@learner_facing
def check_matrix_from_euler(
    student_fn,
    axes: str | None = None,
    frame: str | None = None,
    hidden: bool = False,
    batch: bool = False,
    generic: bool = False,
) -> None:
    """Check ``student_fn(angles)`` = matrix_from_euler(angles, axes, frame).

    ``generic=True``: the student's function takes the convention too,
    ``student_fn(angles, axes, frame)``. Without ``axes`` and ``frame`` the function is
    generic and is checked on all 24 conventions (gimbal lock of each included). Diagnoses:
    frame swapped, angles reversed, any other of the 24 conventions (named), degrees,
    transposed; over all 24, which family of conventions fails (fixed, moving, proper Euler,
    Tait-Bryan).
    """
    if axes is None and frame is None:
        _check_all_conventions(student_fn, hidden, batch)
        return
    axes, frame = axes.lower(), frame.lower()
    if (axes, frame) not in CONVENTIONS:
        raise ValueError(f"check_matrix_from_euler: unknown convention ({axes!r}, {frame!r})")
    task = "matrix_from_euler" if generic else task_name(student_fn, "matrix_from_euler")

    def ref(angles):
        return _ref.matrix_from_euler(angles, axes, frame)

    def judge(case, value, expected):
        (angles,) = case.args
        a = np.asarray(angles, dtype=float)
        alternatives = [
            (
                m,
                (
                    lambda ax2=ax2, fr2=fr2, rev=rev: _ref.matrix_from_euler(
                        a[..., ::-1] if rev else a, ax2, fr2
                    )
                ),
            )
            for m, (ax2, fr2, rev) in _convention_mistakes(axes, frame)
        ]
        alternatives.insert(2, (diagnose.DEGREES_IN, lambda: ref(np.radians(a))))
        return judge_array(value, expected, case, alternatives)

    cases = _cases.euler_angle_cases(axes, frame, hidden, batch)
    run_check(task, _caller(student_fn, axes, frame, generic), cases, ref, judge)


@learner_facing
def check_euler_from_matrix(
    student_fn,
    axes: str,
    frame: str,
    check_ranges: bool = True,
    hidden: bool = False,
    batch: bool = False,
    generic: bool = False,
    lock_zero: int = 2,
) -> None:
    """Check ``student_fn(R)`` -> angles (3,) with matrix_from_euler(angles, axes, frame) = R.

    Compared by the rotation the angles build (any split is right at gimbal lock); with
    ``check_ranges`` the ranges are checked too. Warnings the student's function emits (e.g. at
    gimbal lock) are captured and cost nothing. ``generic=True``: ``student_fn(R, axes, frame)``.
    Diagnoses: another convention (named), reversed order, degrees, the inverse rotation (R
    read transposed), NaN at gimbal lock, precision loss near it (asin/acos of one entry).
    ``lock_zero``: the angle (0 or 2, the first or the third) the task sets to 0 at gimbal
    lock; the expected angles shown there and the diagnosis follow it.
    """
    axes, frame = axes.lower(), frame.lower()
    if (axes, frame) not in CONVENTIONS:
        raise ValueError(f"check_euler_from_matrix: unknown convention ({axes!r}, {frame!r})")
    if lock_zero not in (0, 2):
        raise ValueError("check_euler_from_matrix: lock_zero is 0 (the first angle) or 2")
    task = "euler_from_matrix" if generic else task_name(student_fn, "euler_from_matrix")

    def ref(R):
        if lock_zero == 0:  # fixed a1a2a3 (t1, t2, t3) = moving a3a2a1 (t3, t2, t1), and back
            twin = "moving" if frame == "fixed" else "fixed"
            return _ref.euler_from_matrix(R, axes[::-1], twin)[..., ::-1]
        return _ref.euler_from_matrix(R, axes, frame)

    def judge(case, value, expected):
        verdict = form_verdict(value, np.asarray(expected), case, "a numpy array of 3 angles")
        if verdict is not None:
            return verdict
        (R,) = case.args
        got = np.asarray(value, dtype=float)
        err = euler_rotation_error(got, R, axes, frame)
        if err > ROTATION_ATOL:
            diagnosis = _angles_diagnosis(got, R, axes, frame)
            return Verdict(
                f"your angles do not rebuild R: matrix_from_euler(your angles, "
                f"{axes!r}, {frame!r}) differs from R by {err:.3g}.",
                diagnosis,
                err,
            )
        if check_ranges:
            problems = euler_range_problems(got, axes)
            if problems:
                return Verdict(
                    "the angles rebuild R but are out of range: " + "; ".join(problems) + ".",
                    "add or subtract 2 pi to bring the first and third angles into "
                    "(-pi, pi]; a middle angle out of range means you picked the "
                    "other of the two solutions (flip the sign of the square root).",
                    0.0,
                )
        return None

    def pattern(failures, cases):
        if not all(f.case.kind in ("near", "singular") for f in failures):
            return None
        small = [f for f in failures if f.error is not None and ROTATION_ATOL < f.error < 1e-3]
        near = [f for f in small if f.case.kind == "near"]
        lock = [f for f in failures if f.case.kind == "singular" and f not in small]
        if not near:
            return None
        text = (
            "precision loss near gimbal lock: your angles are right for ordinary "
            "rotations but off by a small amount close to gimbal lock. asin or acos of a "
            "single entry near +-1 loses half the digits; compute the middle angle with "
            "atan2 of two quantities, e.g. atan2(-r31, sqrt(r11^2 + r21^2)) instead of "
            "asin(-r31)."
        )
        if lock:
            text += " And exactly at the lock: " + diagnose.singular_euler(axes, lock_zero)
        return text

    run_check(
        task,
        _caller(student_fn, axes, frame, generic),
        _euler_matrix_cases(axes, frame, hidden, batch),
        ref,
        judge,
        extra_pattern=pattern,
        singular=diagnose.singular_euler(axes, lock_zero),
    )


# ------------------------------------------------------------------ all 24 conventions at once
def _all_convention_cases(hidden: bool, batch: bool):
    """``(angles, axes, frame)`` for every convention: both gimbal locks, random angles."""
    out = []
    for axes, frame in CONVENTIONS:
        name = describe_convention(axes, frame)
        chosen = [
            c
            for c in _cases.euler_angle_cases(axes, frame, hidden, batch, n=3 if hidden else 1)
            if hidden or c.kind in ("singular", "random", "batch")
        ]
        for c in chosen:
            text = c.label.removeprefix("angles = ")
            out.append(
                _cases.Case(
                    f"angles = {text}, axes = {axes!r}, frame = {frame!r} ({name})",
                    (c.args[0], axes, frame),
                    kind=c.kind,
                )
            )
    return out


def _family_pattern(failures, cases) -> str | None:
    """When exactly one family of conventions fails (fixed, moving, proper, Tait-Bryan)."""
    failed = {(f.case.args[1], f.case.args[2]) for f in failures}
    everything = {(c.args[1], c.args[2]) for c in cases}
    families = [
        (
            "every fixed convention",
            {c for c in everything if c[1] == "fixed"},
            "about fixed axes each new rotation multiplies from the LEFT: "
            "R = R_a3(t3) R_a2(t2) R_a1(t1)",
        ),
        (
            "every moving convention",
            {c for c in everything if c[1] == "moving"},
            "about moving axes each new rotation multiplies from the RIGHT: "
            "R = R_a1(t1) R_a2(t2) R_a3(t3)",
        ),
        (
            "every proper Euler sequence (first axis = third)",
            {c for c in everything if c[0][0] == c[0][2]},
            "for a sequence such as 'zxz' the first and third factor are rotations about the "
            "SAME axis, each with its own angle",
        ),
        (
            "every Tait-Bryan sequence (three different axes)",
            {c for c in everything if c[0][0] != c[0][2]},
            "each of the three axes gets its own elementary rotation",
        ),
    ]
    for words, family, rule in families:
        if failed == family:
            return (
                f"your function is right for the other conventions and wrong for {words}: {rule}."
            )
    return None


def _check_all_conventions(student_fn, hidden: bool, batch: bool) -> None:
    def ref(angles, axes, frame):
        return _ref.matrix_from_euler(angles, axes, frame)

    def judge(case, value, expected):
        angles, axes, frame = case.args
        a = np.asarray(angles, dtype=float)
        alternatives = [
            (
                m,
                (
                    lambda ax2=ax2, fr2=fr2, rev=rev: _ref.matrix_from_euler(
                        a[..., ::-1] if rev else a, ax2, fr2
                    )
                ),
            )
            for m, (ax2, fr2, rev) in _convention_mistakes(axes, frame)
        ]
        alternatives.insert(2, (diagnose.DEGREES_IN, lambda: ref(np.radians(a), axes, frame)))
        return judge_array(value, expected, case, alternatives)

    run_check(
        "matrix_from_euler",
        student_fn,
        _all_convention_cases(hidden, batch),
        ref,
        judge,
        extra_pattern=_family_pattern,
    )
