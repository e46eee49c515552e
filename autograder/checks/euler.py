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
"""

from __future__ import annotations

import numpy as np

import rotations as _ref
from rotations.euler import AXES, CONVENTIONS, describe_convention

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
from ._forward import (
    Earlier,
    carried_message,
    earlier_function,
    rotation_like,
    valid_values,
    varying,
)
from .answers import judge_choice, judge_number
from .compare import ROTATION_ATOL, euler_range_problems, euler_rotation_error

__all__ = [
    "check_angle_pairs",
    "check_drone_attitude",
    "check_euler_from_matrix",
    "check_euler_solutions",
    "check_gimbal_lock_combination",
    "check_identify_convention",
    "check_matrix_from_euler",
    "check_middle_angle_entry",
    "check_moving_equivalent",
    "check_singular_middle_angles",
]


def _rule(axes: str, frame: str) -> str:
    a1, a2, a3 = axes.lower()
    if frame == "fixed":
        return (f"about fixed axes each new rotation multiplies from the LEFT: "
                f"R = R_{a3}(t3) R_{a2}(t2) R_{a1}(t1)")
    return (f"about moving axes each new rotation multiplies from the RIGHT: "
            f"R = R_{a1}(t1) R_{a2}(t2) R_{a3}(t3)")


def _convention_mistakes(axes: str, frame: str):
    """``(message, (axes2, frame2, reversed))`` for every other way of reading angles."""
    asked = describe_convention(axes, frame)
    other = "moving" if frame == "fixed" else "fixed"
    out = [(f"fixed versus moving frame swapped: your function builds "
            f"{describe_convention(axes, other)}; the task asks for {asked}: "
            f"{_rule(axes, frame)}.", (axes, other, False)),
           ("angles in reversed order: you applied the angles in the opposite order to their "
            "axes. angles[i] is the rotation about axes[i] (the first angle about "
            f"{axes[0].upper()}); {_rule(axes, frame)}.", (axes, frame, True))]
    for ax2, fr2 in CONVENTIONS:
        if (ax2, fr2) != (axes, frame):
            out.append((f"your function builds {describe_convention(ax2, fr2)}; the task "
                        f"asks for {asked}.", (ax2, fr2, False)))
    for ax2, fr2 in CONVENTIONS:
        if (ax2, fr2) != (axes, frame):
            out.append((f"your function builds {describe_convention(ax2, fr2)} with the "
                        f"angles in reversed order; the task asks for {asked}.",
                        (ax2, fr2, True)))
    return out


def _angles_diagnosis(got, R, axes: str, frame: str, degrees: bool = False) -> str | None:
    """Why the angles ``got`` do not rebuild R in (axes, frame): another convention (named),
    reversed order, degrees (or radians where degrees are asked), the inverse rotation."""
    unit = np.radians if degrees else (lambda a: a)
    for message, (ax2, fr2, rev) in _convention_mistakes(axes, frame):
        if euler_rotation_error(unit(got[..., ::-1] if rev else got), R, ax2,
                                fr2) <= ROTATION_ATOL:
            return message.replace("your function builds", "your angles are")
    if not degrees and euler_rotation_error(np.radians(got), R, axes, frame) <= ROTATION_ATOL:
        return "your angles are in degrees; the task asks for radians."
    if degrees and euler_rotation_error(got, R, axes, frame) <= ROTATION_ATOL:
        return ("your angles are in radians; the task asks for degrees (np.degrees).")
    if euler_rotation_error(unit(got), np.swapaxes(R, -1, -2), axes, frame) <= ROTATION_ATOL:
        return ("your angles describe the inverse rotation R^T: you read the matrix "
                "transposed (r_ij where the formula has r_ji).")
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
        out.append(_cases.Case(f"R = matrix_from_euler({text}, {axes!r}, {frame!r}){note}",
                               (R,), kind=c.kind))
        if c.kind == "singular":
            out.append(_cases.Case(
                f"R = matrix_from_euler({text}, {axes!r}, {frame!r}) built exactly, its zeros "
                f"exactly 0 and its ones exactly +-1{note}", (exact_lock(R),), kind="singular"))
    gen = _cases.rng(f"euler-matrices/{axes}/{frame}", hidden)
    for i, R in enumerate(_cases.random_rotation_matrices(gen, 4 if hidden else 2)):
        out.append(_cases.Case(f"R = random rotation #{i + 1}", (R,)))
    out.append(_cases.Case("R = I (the identity)", (np.eye(3),), kind="singular"))
    return out


@learner_facing
def check_matrix_from_euler(student_fn, axes: str | None = None, frame: str | None = None,
                            hidden: bool = False, batch: bool = False,
                            generic: bool = False) -> None:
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
        alternatives = [(m, (lambda ax2=ax2, fr2=fr2, rev=rev: _ref.matrix_from_euler(
            a[..., ::-1] if rev else a, ax2, fr2))) for m, (ax2, fr2, rev) in
            _convention_mistakes(axes, frame)]
        alternatives.insert(2, (diagnose.DEGREES_IN, lambda: ref(np.radians(a))))
        return judge_array(value, expected, case, alternatives)

    cases = _cases.euler_angle_cases(axes, frame, hidden, batch)
    run_check(task, _caller(student_fn, axes, frame, generic), cases, ref, judge)


@learner_facing
def check_euler_from_matrix(student_fn, axes: str, frame: str, check_ranges: bool = True,
                            hidden: bool = False, batch: bool = False,
                            generic: bool = False, lock_zero: int = 2) -> None:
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
            return Verdict(f"your angles do not rebuild R: matrix_from_euler(your angles, "
                           f"{axes!r}, {frame!r}) differs from R by {err:.3g}.", diagnosis, err)
        if check_ranges:
            problems = euler_range_problems(got, axes)
            if problems:
                return Verdict("the angles rebuild R but are out of range: "
                               + "; ".join(problems) + ".",
                               "add or subtract 2 pi to bring the first and third angles into "
                               "(-pi, pi]; a middle angle out of range means you picked the "
                               "other of the two solutions (flip the sign of the square root).",
                               0.0)
        return None

    def pattern(failures, cases):
        if not all(f.case.kind in ("near", "singular") for f in failures):
            return None
        small = [f for f in failures if f.error is not None and ROTATION_ATOL < f.error < 1e-3]
        near = [f for f in small if f.case.kind == "near"]
        lock = [f for f in failures if f.case.kind == "singular" and f not in small]
        if not near:
            return None
        text = ("precision loss near gimbal lock: your angles are right for ordinary "
                "rotations but off by a small amount close to gimbal lock. asin or acos of a "
                "single entry near +-1 loses half the digits; compute the middle angle with "
                "atan2 of two quantities, e.g. atan2(-r31, sqrt(r11^2 + r21^2)) instead of "
                "asin(-r31).")
        if lock:
            text += " And exactly at the lock: " + diagnose.singular_euler(axes, lock_zero)
        return text

    run_check(task, _caller(student_fn, axes, frame, generic),
              _euler_matrix_cases(axes, frame, hidden, batch), ref, judge,
              extra_pattern=pattern, singular=diagnose.singular_euler(axes, lock_zero))





# ------------------------------------------------------------------ all 24 conventions at once
def _all_convention_cases(hidden: bool, batch: bool):
    """``(angles, axes, frame)`` for every convention: both gimbal locks, random angles."""
    out = []
    for axes, frame in CONVENTIONS:
        name = describe_convention(axes, frame)
        chosen = [c for c in _cases.euler_angle_cases(axes, frame, hidden, batch,
                                                      n=3 if hidden else 1)
                  if hidden or c.kind in ("singular", "random", "batch")]
        for c in chosen:
            text = c.label.removeprefix("angles = ")
            out.append(_cases.Case(f"angles = {text}, axes = {axes!r}, frame = {frame!r} "
                                   f"({name})", (c.args[0], axes, frame), kind=c.kind))
    return out


def _family_pattern(failures, cases) -> str | None:
    """When exactly one family of conventions fails (fixed, moving, proper, Tait-Bryan)."""
    failed = {(f.case.args[1], f.case.args[2]) for f in failures}
    everything = {(c.args[1], c.args[2]) for c in cases}
    families = [
        ("every fixed convention", {c for c in everything if c[1] == "fixed"},
         "about fixed axes each new rotation multiplies from the LEFT: "
         "R = R_a3(t3) R_a2(t2) R_a1(t1)"),
        ("every moving convention", {c for c in everything if c[1] == "moving"},
         "about moving axes each new rotation multiplies from the RIGHT: "
         "R = R_a1(t1) R_a2(t2) R_a3(t3)"),
        ("every proper Euler sequence (first axis = third)",
         {c for c in everything if c[0][0] == c[0][2]},
         "for a sequence such as 'zxz' the first and third factor are rotations about the "
         "SAME axis, each with its own angle"),
        ("every Tait-Bryan sequence (three different axes)",
         {c for c in everything if c[0][0] != c[0][2]},
         "each of the three axes gets its own elementary rotation"),
    ]
    for words, family, rule in families:
        if failed == family:
            return (f"your function is right for the other conventions and wrong for {words}: "
                    f"{rule}.")
    return None


def _check_all_conventions(student_fn, hidden: bool, batch: bool) -> None:
    def ref(angles, axes, frame):
        return _ref.matrix_from_euler(angles, axes, frame)

    def judge(case, value, expected):
        angles, axes, frame = case.args
        a = np.asarray(angles, dtype=float)
        alternatives = [(m, (lambda ax2=ax2, fr2=fr2, rev=rev: _ref.matrix_from_euler(
            a[..., ::-1] if rev else a, ax2, fr2))) for m, (ax2, fr2, rev) in
            _convention_mistakes(axes, frame)]
        alternatives.insert(2, (diagnose.DEGREES_IN, lambda: ref(np.radians(a), axes, frame)))
        return judge_array(value, expected, case, alternatives)

    run_check("matrix_from_euler", student_fn, _all_convention_cases(hidden, batch), ref, judge,
              extra_pattern=_family_pattern)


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
            problems.append(f"the middle angle {row[1]:.6g} is outside [-pi, 0] (the second "
                            "solution has sin(middle) <= 0)")
    elif np.cos(row[1]) > 1e-12:
        problems.append(f"the middle angle {row[1]:.6g} is inside (-pi/2, pi/2) (the second "
                        "solution has cos(middle) <= 0: pi - the first one's)")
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
            return Verdict("returned one angle triple, shape (3,); expected both solutions, "
                           "shape (2, 3): row 0 the standard one, row 1 the second one "
                           "(np.stack([first, second])).")
        verdict = form_verdict(value, np.asarray(expected), case,
                               "a numpy array of two angle triples (one per row)")
        if verdict is not None:
            return verdict
        (R,) = case.args
        got = np.asarray(value, dtype=float)
        err0 = euler_rotation_error(got[0], R, axes, frame)
        if err0 > ROTATION_ATOL:
            return Verdict(f"row 0 does not rebuild R: matrix_from_euler(row 0, {axes!r}, "
                           f"{frame!r}) differs from R by {err0:.3g}.",
                           _angles_diagnosis(got[0], R, axes, frame), err0)
        problems = euler_range_problems(got[0], axes)
        if problems:
            return Verdict("row 0 rebuilds R but is out of range: " + "; ".join(problems) + ".",
                           "row 0 is the standard solution; bring the first and third angles "
                           "into (-pi, pi] (add or subtract 2 pi) and take the middle angle "
                           "with the positive square root.", 0.0)
        err1 = euler_rotation_error(got[1], R, axes, frame)
        proper = axes[0] == axes[2]
        if err1 > ROTATION_ATOL:
            negated = got[0] * np.array([1.0, -1.0, 1.0]) if proper else np.array(
                [got[0][0], np.pi - got[0][1], got[0][2]])
            diagnosis = None
            if np.max(np.abs(got[1] - negated)) < 1e-9:
                diagnosis = ("changing the middle angle alone is no solution: the other "
                             "branch also turns the first and the third angle by pi, "
                             + ("(t1 + pi, -t2, t3 + pi)" if proper else
                                "(t1 + pi, pi - t2, t3 + pi)")
                             + ", wrapped into (-pi, pi].")
            return Verdict(f"row 1 does not rebuild R: matrix_from_euler(row 1, {axes!r}, "
                           f"{frame!r}) differs from R by {err1:.3g}.",
                           diagnosis or _angles_diagnosis(got[1], R, axes, frame), err1)
        problems = _second_branch_problems(got[1], axes)
        if problems and case.kind != "singular":
            same = np.max(np.abs(got[1] - got[0])) < 1e-9
            return Verdict("row 1 rebuilds R but is not the second solution: "
                           + "; ".join(problems) + ".",
                           ("row 1 is the same triple as row 0: give the OTHER solution, "
                            if same else "the second solution is ")
                           + ("(t1 + pi, -t2, t3 + pi)" if proper else
                              "(t1 + pi, pi - t2, t3 + pi)")
                           + ", with the first and third angles wrapped into (-pi, pi].", 0.0)
        return None

    run_check(task, student_fn, _euler_matrix_cases(axes, frame, hidden, False), ref, judge,
              singular=diagnose.singular_euler(axes))


# ------------------------------------------------------------------- which convention is it?
def _identify_cases(hidden: bool):
    """``(angles, R)`` with R built from the angles by one convention each."""
    gen = _cases.rng("identify-convention", hidden)
    chosen = list(CONVENTIONS)
    if not hidden:  # fixed and moving, Tait-Bryan and proper, and the reversed-rule pairs
        chosen = [("xyz", "fixed"), ("zyx", "moving"), ("zyx", "fixed"), ("xyz", "moving"),
                  ("zyz", "moving"), ("zxz", "fixed"), ("yzx", "moving"), ("xyx", "fixed")]
    else:
        chosen = [chosen[i] for i in gen.permutation(len(chosen))]
    out = []
    for axes, frame in chosen:
        lo, hi = (0.3, np.pi - 0.3) if axes[0] == axes[2] else (-1.2, 1.2)
        angles = np.array([gen.uniform(0.3, 2.8) * gen.choice([-1, 1]), gen.uniform(lo, hi),
                           gen.uniform(0.3, 2.8) * gen.choice([-1, 1])])
        R = _ref.matrix_from_euler(angles, axes, frame)
        out.append(_cases.Case(f"angles = {np.round(angles, 6).tolist()}, R = "
                               "matrix_from_euler(angles, <the convention to find>)",
                               (angles, R)))
    return out


def _parse_convention(value):
    """``(axes, frame)`` in lower case from the student's answer, or a problem in words."""
    expected = ("a tuple (axes, frame) of two strings, e.g. ('zyx', 'moving'); axes one of "
                + ", ".join(AXES[:3]) + ", ... (12 sequences) and frame 'fixed' or 'moving'")
    if value is None:
        return None, "returned None: did you forget the `return` statement?"
    if not isinstance(value, (tuple, list)) or len(value) != 2 or not all(
            isinstance(v, str) for v in value):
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
    earlier_right = earlier_fn is not None and not earlier.raised and all(
        euler_rotation_error_safe(earlier.values[(i, conv)], _ref.matrix_from_euler(
            c.args[0], *conv)) <= ROTATION_ATOL
        for i, c in enumerate(cases) for conv in CONVENTIONS)
    earlier_valid = earlier_fn is not None and not earlier.raised and all(
        rotation_like(v) for v in earlier.values.values()) and varying(
        [earlier.values[(0, conv)] for conv in CONVENTIONS])
    forwarded = []

    def ref(angles, R):
        for conv in CONVENTIONS:
            if np.max(np.abs(_ref.matrix_from_euler(angles, *conv) - R)) <= ROTATION_ATOL:
                return conv
        raise AssertionError("no convention rebuilds R")  # pragma: no cover - cases are built

    def judge(case, value, expected):
        conv, problem = _parse_convention(value)
        if problem and value is None and earlier_valid and not earlier_right and not any(
                euler_rotation_error_safe(earlier.values[(index[id(case)], c)], case.args[1])
                <= ROTATION_ATOL for c in CONVENTIONS):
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
            diagnosis = (f"fixed versus moving swapped: {describe_convention(*conv)} build a "
                         f"different matrix from these angles; {_rule(right_axes, right_frame)}"
                         ". Try both frames for each sequence.")
        elif axes == right_axes[::-1] and frame != right_frame:
            diagnosis = ("fixed a1a2a3 (t1, t2, t3) equals moving a3a2a1 (t3, t2, t1): with the "
                         "angles REVERSED. The angles here are given in the order of the axes "
                         "of the convention to find, so that twin does not rebuild R.")
        elif axes == right_axes[::-1]:
            diagnosis = ("the axis sequence is reversed: angles[i] is the rotation about "
                         "axes[i], the first angle about the first axis.")
        else:
            diagnosis = (f"{describe_convention(*conv)} do not rebuild R from these angles: "
                         "try every one of the 24 conventions with your matrix_from_euler and "
                         "compare with R (np.allclose).")
        return Verdict(f"matrix_from_euler(angles, {axes!r}, {frame!r}) differs from R by "
                       f"{err:.3g}.", diagnosis, err)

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
        angles = np.array([gen.uniform(-np.pi, np.pi), gen.uniform(lo, hi),
                           gen.uniform(-np.pi, np.pi)])
        out.append(_cases.Case(f"axes = {axes!r}, angles = {np.round(angles, 6).tolist()} "
                               "(fixed)", (axes, angles)))
    if hidden:
        for axes in ("xyz", "zyz"):
            b = np.column_stack([gen.uniform(-np.pi, np.pi, 4), gen.uniform(0.2, 1.3, 4),
                                 gen.uniform(-np.pi, np.pi, 4)])
            out.append(_cases.Case(f"axes = {axes!r}, angles = a batch of shape (4, 3) (fixed)",
                                   (axes, b), kind="batch"))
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
        if not isinstance(value, (tuple, list)) or len(value) != 2 or not isinstance(
                value[0], str):
            return Verdict(f"returned {type(value).__name__} {value!r:.60}; expected {want}.")
        axes2 = value[0].strip().lower()
        if axes2 not in AXES:
            return Verdict(f"returned the axes {value[0]!r}, which is not one of the 12 "
                           f"sequences; expected {want}.")
        try:
            angles2 = np.asarray(value[1], dtype=float)
        except (TypeError, ValueError):
            return Verdict(f"returned the angles {value[1]!r:.60}; expected an array of shape "
                           f"{angles.shape}.")
        if angles2.shape != angles.shape:
            return Verdict(f"returned angles of shape {angles2.shape}; expected {angles.shape}"
                           + (" (one triple per row of the batch: reverse the LAST axis, "
                              "angles[..., ::-1])" if case.is_batch else "") + ".")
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
            diagnosis = ("you returned the same axes and angles: the same numbers about the "
                         "moving axes are another rotation. Reverse both the axes and the "
                         "angles.")
        elif err <= ROTATION_ATOL:
            diagnosis = (f"your angles do rebuild R about the moving axes {axes2.upper()}, but "
                         "the rule asks for the reversed sequence a3a2a1 with the same three "
                         "angles in reversed order.")
        else:
            diagnosis = None
        return Verdict(f"matrix_from_euler(angles2, {axes2!r}, 'moving') differs from "
                       f"matrix_from_euler(angles, {axes!r}, 'fixed') by {err:.3g}"
                       if np.isfinite(err) else "the angles returned are not finite numbers.",
                       diagnosis, err)

    run_check(task, student_fn, _rule_cases(hidden), ref, judge)


# ------------------------------------------------------------- singular middle angles (answer)
def _as_numbers(answer, name: str) -> np.ndarray:
    import sympy as sp

    if isinstance(answer, sp.Set):
        if not isinstance(answer, sp.FiniteSet):
            raise CheckFailed(f"{name}: your answer is the sympy set {answer}; expected finitely "
                              "many angles (solve on an interval such as "
                              "sp.Interval.Lopen(-sp.pi, sp.pi)).") from None
        answer = list(answer)
    if isinstance(answer, (set, frozenset)):
        answer = sorted(answer, key=float)
    if not isinstance(answer, (list, tuple, np.ndarray)):
        answer = [answer]
    items = np.ravel(np.asarray(answer, dtype=object))
    if any(isinstance(x, str) for x in items):
        raise CheckFailed(f"{name}: your answer {answer!r:.80} holds strings; expected numbers "
                          "(radians), e.g. [0.5, 1.5] or float(s) of sympy's solutions, not "
                          "'0.5'.") from None
    try:
        return np.array([float(x) for x in items])
    except (TypeError, ValueError):
        raise CheckFailed(f"{name}: your answer is {type(answer).__name__} {answer!r:.80}; "
                          "expected a list of numbers (radians), e.g. [0.5, 1.5].") from None


def _wrapped(x: np.ndarray) -> np.ndarray:
    x = np.mod(x + np.pi, 2 * np.pi) - np.pi
    return np.where(np.isclose(x, -np.pi, atol=1e-9), np.pi, x)


@learner_facing
def check_singular_middle_angles(answer, axes: str, name: str = "singular_middle",
                                 hidden: bool = False) -> None:
    """Check a list of the middle angles in (-pi, pi] at which the extraction of the sequence
    ``axes`` is singular (gimbal lock): +-pi/2 for Tait-Bryan, 0 and pi for proper Euler.

    Accepts a list, tuple or array of numbers or sympy numbers (or a sympy FiniteSet); angles
    equal modulo 2 pi count as one. Diagnoses: degrees, one of the two missing, the locks of the
    other kind of sequence, extra values. The expected angles are never printed.
    """
    answer = student_answer(answer, name)
    if answer is None:
        raise CheckFailed(f"{name}: not answered yet: it is still None. Assign your answer to "
                          f"{name} in the cell above (and run that cell).") from None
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
        lines.append(f"Diagnosis: the task asks for the angles in (-pi, pi]; {outside[0]!r} is "
                     "outside it (the same angle as one inside, plus or minus 2 pi). Solve on "
                     "sp.Interval.Lopen(-sp.pi, sp.pi).")
    elif values.size and same_set(np.radians(values), expected):
        lines.append("Diagnosis: your angles are in degrees; give them in radians (sympy's "
                     "solveset gives exact multiples of pi).")
    elif values.size and same_set(values, other):
        kind = "Tait-Bryan (three different axes)" if proper else "proper Euler (first = third)"
        lines.append(f"Diagnosis: these are the singular middle angles of a {kind} sequence; "
                     f"{axes.upper()} is not one. Find the entry of the symbolic matrix that "
                     "depends on the middle angle only and solve entry**2 = 1.")
    elif values.size and set(np.round(_wrapped(values), 9)) < set(np.round(expected, 9)):
        lines.append("Diagnosis: one singular angle is missing: solve on the whole interval "
                     "(-pi, pi], e.g. sp.solveset(entry**2 - 1, b, sp.Interval.Lopen(-sp.pi, "
                     "sp.pi)).")
    else:
        lines.append("Diagnosis: at a singular middle angle the entry that depends on it alone "
                     "is +1 or -1 (then the four entries that carry the other two angles "
                     "vanish). Solve entry**2 = 1 with sympy on (-pi, pi].")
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
def check_gimbal_lock_combination(answer, axes: str, frame: str, middle: float,
                                  name: str = "lock_answer", hidden: bool = False) -> None:
    """Check a choice among :data:`LOCK_OPTIONS`: which combination of the first and third
    angle a rotation at the singular middle angle ``middle`` still determines (computed from
    the reference: shifting both angles by the same amount, or by opposite amounts)."""
    correct = _lock_key(axes.lower(), frame.lower(), middle)
    hint = ("Try it with numbers: add the same small angle to both the first and the third "
            "angle and see whether the matrix changes, then add it to one and subtract it from "
            "the other.")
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


# ------------------------------------------------------------------- a drone's attitude (answer)
#: A drone's attitude from its flight log, ^W_B R (the body frame {B} in the world frame {W}).
#: Assignment 01 asks for its roll, pitch and yaw in degrees (X-Y-Z fixed angles).
DRONE_ATTITUDE = np.array([
    [-0.716400192901162, -0.42405663733215176, 0.554027735718823],
    [0.4637591635932823, -0.8826999766038209, -0.07594859766232237],
    [0.5212467762916498, 0.2025258493085809, 0.829026584958167],
])


@learner_facing
def check_drone_attitude(answer, axes: str = "xyz", frame: str = "fixed",
                         name: str = "drone_rpy", hidden: bool = False,
                         uses: dict | None = None, task: str | None = None) -> None:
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
        own = [call_student(own_fn, M.copy()) for M in
               (DRONE_ATTITUDE, _ref.rot_x(0.4) @ _ref.rot_y(-0.7), _ref.rot_z(2.0))]
    if answer is None:
        raise CheckFailed(f"{name}: not answered yet: it is still None. Assign your answer to "
                          f"{name} in the cell above (and run that cell).") from None
    axes, frame = axes.lower(), frame.lower()
    try:
        got = np.asarray(answer, dtype=float)
    except (TypeError, ValueError):
        raise CheckFailed(f"{name}: your answer is {type(answer).__name__} {answer!r:.60}; "
                          "expected three numbers (angles in degrees).") from None
    if got.shape != (3,):
        raise CheckFailed(f"{name}: your answer has shape {got.shape}; expected three "
                          "numbers (angles in degrees).") from None
    R = DRONE_ATTITUDE
    expected = _ref.euler_from_matrix(R, axes, frame, degrees=True)
    if np.isfinite(got).all() and np.max(np.abs(got - expected)) <= 1e-6:
        print(f"{name}: correct")
        return
    if own and not any(o.raised for o in own) and valid_values([o.value for o in own], (3,)):
        mine = np.degrees(np.asarray(own[0].value, dtype=float))
        if (axes, frame) == ("zyx", "moving"):  # fixed X-Y-Z read in reverse
            mine = mine[::-1]
        wrong = euler_rotation_error(np.asarray(own[0].value, dtype=float), R, "xyz",
                                     "fixed") > 1e-8
        if wrong and np.max(np.abs(got - mine)) <= 1e-6:
            print(f"{name}: correct for your {own_name}")
            print(carried_message(name, own_name, task))
            return
    lines = [f"{name}: wrong.", "Your answer:", format_value(got)]
    err = euler_rotation_error(np.radians(got), R, axes, frame)
    if err <= 1e-8:
        diagnosis = ("your angles rebuild R but are out of range: the middle angle in "
                     + ("[0, 180]" if axes[0] == axes[2] else "[-90, 90]")
                     + ", the first and third in (-180, 180] (the other of the two solutions?).")
    elif err < 1e-3:
        diagnosis = ("close, but not within 1e-6 degrees: compute the angles with numpy "
                     "(your function, np.degrees) instead of typing rounded numbers.")
    else:
        diagnosis = _angles_diagnosis(got, R, axes, frame, degrees=True)
        if diagnosis and "reversed order" in diagnosis and (axes, frame) == ("xyz", "fixed"):
            diagnosis = ("your angles are (yaw, pitch, roll); the answer asks for (roll, "
                         "pitch, yaw) = (gamma, beta, alpha), the order in which the "
                         "rotations are applied.")
    if diagnosis:
        lines.append(f"Diagnosis: {diagnosis}")
    raise CheckFailed("\n".join(lines)) from None


# ---------------------------------------------------- the entry that gives the middle angle
def _middle_entry(axes: str, frame: str) -> tuple[int, int]:
    import sympy as sp

    from rotations import symbolic as _sym

    t = sp.symbols("t1:4", real=True)
    M = _sym.matrix_from_euler(t, axes, frame)
    return next((i, j) for i in range(3) for j in range(3) if M[i, j].free_symbols == {t[1]})


@learner_facing
def check_middle_angle_entry(answer, axes: str, frame: str, name: str = "middle_entry",
                             hidden: bool = False, uses: dict | None = None,
                             middle: str = "beta", task: str | None = None) -> None:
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
            accept = tuple((f"{name}: correct for your {own_name}\n{message}", e)
                           for e in entries)
    judge_number(answer, (i, j), name, atol=1e-9, accept=accept, wrong=(
        ("you counted from 1; Python indices start at 0 (r11 is R[0, 0]).", (i + 1, j + 1)),
        ("row and column are swapped: (row, column), r_ij is R[i - 1, j - 1].", (j, i)),
        ("row and column are swapped, and Python indices start at 0.", (j + 1, i + 1)),
    ))


@learner_facing
def check_angle_pairs(alpha_from, gamma_from, hidden: bool = False, uses: dict | None = None,
                      task: str | None = None) -> None:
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
    pairs = {"alpha_from": student_answer(alpha_from, "alpha_from"),
             "gamma_from": student_answer(gamma_from, "gamma_from")}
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
            raise CheckFailed(f"{name}: not answered yet: it is still None. Assign your answer "
                              f"to {name} in the cell above (and run that cell).") from None
        if not isinstance(pair, (tuple, list)) or len(pair) != 2:
            raise CheckFailed(f"{name}: expected a pair (two entries of R_xyz: the one with "
                              f"the sine first), got {type(pair).__name__} {pair!r:.60}."
                              ) from None
        sine, cosine = sp.cos(b) * sp.sin(angle), sp.cos(b) * sp.cos(angle)
        for part, value, expected, swapped in ((f"{name}[0]", pair[0], sine, cosine),
                                               (f"{name}[1]", pair[1], cosine, sine)):
            check_symbolic_equal(value, expected, symbols=(a, b, g), name=part, hidden=hidden,
                                 wrong_answers=[
                                     (f"the pair is in the other order: atan2 takes the "
                                      f"sine part first, {name} = (cos(beta) sin, cos(beta) "
                                      "cos).", swapped),
                                     (f"this entry carries {other}, not {angle}.",
                                      sp.cos(b) * (sp.sin(other) if part.endswith("[0]")
                                                   else sp.cos(other)))])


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
        points = [{a: gen.uniform(-3, 3), b: gen.uniform(-1.4, 1.4), g: gen.uniform(-3, 3)}
                  for _ in range(4)]
        if all(abs(float((own - right).subs(p).norm())) < 1e-9 for p in points):
            return False  # their matrix is right: the pairs are simply wrong
        for name, angle in (("alpha_from", a), ("gamma_from", g)):
            pair = pairs[name]
            if not isinstance(pair, (tuple, list)) or len(pair) != 2:
                return False
            if not all(any(sp.simplify(x - e) == 0 or sp.simplify(x + e) == 0
                           for e in entries) for x in pair):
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
    return [(r, c) for r in range(3) for c in range(3)
            if {s.name for s in matrix[r, c].free_symbols} == {symbol}]


# ----------------------------------------------------------------------------------------------
# lectures 01-03: check-yourself questions (ungraded, through autograder.checks.practice)
# ----------------------------------------------------------------------------------------------
@learner_facing
def check_locked_alpha(answer, hidden: bool = False) -> None:
    """Lecture 01: fixed X-Y-Z (gamma, beta, alpha) = (10, 90, 30) degrees is locked; with
    gamma = 50 the same matrix needs alpha = 70 (at beta = +90 only alpha - gamma counts)."""
    from .answers import judge_number

    judge_number(answer, 70.0, "locked_alpha", unit=" degrees", wrong=(
        ("that keeps alpha + gamma = 40. At beta = +90 degrees the X-Y-Z fixed matrix depends "
         "on alpha - gamma only (sympy's R_lock above): keep alpha - gamma = 20.", -10.0),
        ("that is the angle in radians; the question asks for degrees.", np.radians(70.0)),
        ("alpha did not change, but gamma did: the matrix changes too.", 30.0),
    ))


@learner_facing
def check_zyz_lock_at_180(answer, hidden: bool = False) -> None:
    """Lecture 02: at Z-Y-Z beta = 180 degrees only alpha - gamma is determined."""
    from .answers import judge_choice

    judge_choice(answer, "difference", {"sum": "alpha + gamma", "difference": "alpha - gamma"},
                 "zyz_lock_at_180", why={"sum": (
                     "the sum is what counts at beta = 0, where z'' = +z. At beta = 180 "
                     "degrees R_y(180) turns z onto -z, so the third turn runs the other way "
                     "round the same line: substitute beta = pi in R_zyz and simplify.")})


@learner_facing
def check_fixed_to_moving(axes_answer, angles_answer, hidden: bool = False) -> None:
    """Lecture 03: fixed z-x-y (10, 20, 30) degrees = moving y-x-z (30, 20, 10)."""
    axes_answer = student_answer(axes_answer, "my_axes")
    angles_answer = student_answer(angles_answer, "my_angles")
    if not isinstance(axes_answer, str) or axes_answer.strip().lower() not in _ref.AXES:
        raise CheckFailed(f"my_axes: {axes_answer!r} is not an axis sequence; expected one of "
                          + ", ".join(repr(a) for a in _ref.AXES) + ".") from None
    axes = axes_answer.strip().lower()
    if axes != "yxz":
        hint = (" That is the sequence itself: reverse it." if axes == "zxy" else "")
        raise CheckFailed(f"my_axes: {axes!r} is not the sequence that reproduces fixed z-x-y."
                          + hint + " Fixed a1 a2 a3 = moving a3 a2 a1.") from None
    try:
        angles = np.asarray(angles_answer, dtype=float)
    except (TypeError, ValueError):
        angles = None
    if angles is None or angles.shape != (3,) or not np.isfinite(angles).all():
        raise CheckFailed(f"my_angles: {angles_answer!r:.60} is not three numbers (degrees)."
                          ) from None
    from .answers import hand_tolerance

    tol = hand_tolerance([30.0, 20.0, 10.0])  # numbers worked out by hand: 4 digits
    if np.allclose(angles, [30.0, 20.0, 10.0], rtol=0.0, atol=tol):
        print("fixed_to_moving: correct")
        return
    known = {(10.0, 20.0, 30.0): "the axes are reversed but the angles are not: reverse both, "
             "each angle stays with its axis.",
             tuple(np.radians([30.0, 20.0, 10.0])): "those are radians; the question asks for "
             "degrees."}
    reason = next((m for v, m in known.items() if np.allclose(angles, v, rtol=0.0, atol=tol)),
                  "each angle stays with its axis: the angle about z (10), about x (20), "
                  "about y (30), read in the order of the new sequence.")
    raise CheckFailed(f"my_angles: {angles.tolist()} is not right.\nDiagnosis: {reason}"
                      ) from None


@learner_facing
def check_tait_bryan_lock(answer, hidden: bool = False) -> None:
    """Lecture 03: the positive middle angle (degrees) at which X-Z-Y moving locks: 90."""
    from .answers import judge_number

    judge_number(answer, 90.0, "tait_bryan_lock", unit=" degrees", wrong=(
        ("0 (and 180) are the locks of proper Euler sequences, whose first and last axes are "
         "the same. In X-Z-Y the first and last axes are different: they line up when the "
         "middle turn is a quarter turn.", 0.0),
        ("0 (and 180) are the locks of proper Euler sequences.", 180.0),
        ("that is the angle in radians; the question asks for degrees.", np.pi / 2),
    ))


__all__ += ["check_fixed_to_moving", "check_locked_alpha", "check_tait_bryan_lock",
            "check_zyz_lock_at_180"]
