r"""Checks for Rodrigues' formula (notes, section 7), against rotations.rodrigues.

Rotate a vector v by the angle theta about the unit axis k without forming a matrix::

    v_rot = v cos(theta) + (k x v) sin(theta) + k (k . v)(1 - cos(theta))

and (:mod:`autograder.checks.rodrigues_frames`) the three axes of a frame, the columns of F.
Why it holds: the part of v along k, k (k . v), does not move; the part across it,
v - k (k . v), turns by theta in the plane normal to k, towards k x v. The formula needs a
UNIT k: with |k| != 1 it also stretches v (the course's ``rodrigues`` normalises k, and raises
ValueError for k = 0).

The matrix form is checked by :func:`autograder.checks.check_matrix_from_axis_angle`; the
questions of lecture 07 are in :mod:`autograder.checks.rodrigues_questions`.
"""

from __future__ import annotations

import numpy as np

import rotations as _ref

from . import cases as _cases
from . import diagnose
from ._core import (
    CheckFailed,
    call_student,
    closed_form_note,
    judge_array,
    learner_facing,
    run_check,
    task_name,
)
from .compare import MATRIX_ATOL

__all__ = ["check_rodrigues", "check_rodrigues_axis"]


def _formula(v, k, theta, cross_sign=1.0, one_plus=False, along=True):
    """The formula as written, with k used as given (the mistakes are variations of it)."""
    v, k, t = (np.asarray(x, dtype=float) for x in (v, k, theta))
    t = t[..., None]
    c, s = np.cos(t), np.sin(t)
    out = v * c + cross_sign * np.cross(k, v) * s
    if along:
        kv = np.sum(k * v, axis=-1, keepdims=True)
        out = out + k * kv * ((1 + c) if one_plus else (1 - c))
    return out


def _mistakes(v, k, theta):
    """(message, candidate) pairs of the typical mistakes of Rodrigues' formula."""
    return [
        (
            "you used v x k where the formula has k x v (np.cross(k, v)): that turns v the "
            "other way, by -theta.",
            lambda: _formula(v, k, theta, cross_sign=-1.0),
        ),
        (
            "the term along the axis has (1 + cos theta); it is k (k . v)(1 - cos theta): at "
            "theta = 0 the result must be v itself.",
            lambda: _formula(v, k, theta, one_plus=True),
        ),
        (
            "the term along the axis, k (k . v)(1 - cos theta), is missing: without it the part "
            "of v along k shrinks by cos theta instead of staying put.",
            lambda: _formula(v, k, theta, along=False),
        ),
        (
            diagnose.DEGREES_IN.replace("your matrix is", "your vector is"),
            lambda: _formula(v, k, np.radians(theta)),
        ),
        (
            "sin and cos are swapped: v_rot = v cos(theta) + (k x v) sin(theta) + "
            "k (k . v)(1 - cos(theta)).",
            lambda: _formula(v, k, np.pi / 2 - np.asarray(theta, dtype=float)),
        ),
    ]


def _vector_cases(topic, hidden, batch):
    gen = _cases.rng(f"rodrigues/{topic}", hidden)
    n = 10 if hidden else 5
    k = _cases.random_unit_vectors(gen, n + 4)
    v = gen.normal(size=(n + 4, 3)) * 2
    C = _cases.Case
    ez = np.array([0.0, 0, 1])
    out = [
        C(
            "v = [1, 0, 0], k = [0, 0, 1], theta = pi/2 (x turns into y)",
            (np.array([1.0, 0, 0]), ez, np.pi / 2),
            kind="special",
        ),
        C(
            "v = [0, 0, 3] along k = [0, 0, 1], theta = 1 (stays put)",
            (np.array([0.0, 0, 3]), ez, 1.0),
            kind="special",
        ),
        C(
            f"v = {np.round(v[0], 4).tolist()}, k = {np.round(k[0], 4).tolist()}, theta = 0",
            (v[0], k[0], 0.0),
            kind="singular",
        ),
        C(
            f"v = {np.round(v[1], 4).tolist()}, k = {np.round(k[1], 4).tolist()}, theta = pi",
            (v[1], k[1], np.pi),
            kind="singular",
        ),
        C(
            "v = [0, 0, 0], k = [1, 0, 0], theta = 1 (the zero vector)",
            (np.zeros(3), np.array([1.0, 0, 0]), 1.0),
            kind="special",
        ),
    ]
    for i in range(2, n + 2):
        t = float(gen.uniform(-np.pi, np.pi))
        out.append(
            C(
                f"v = {np.round(v[i], 4).tolist()}, k = {np.round(k[i], 4).tolist()}, "
                f"theta = {t:.6g}",
                (v[i], k[i], t),
            )
        )
    if batch:
        vb = gen.normal(size=(6, 3))
        out.append(
            C(
                "v = a batch of 6 vectors, shape (6, 3), one k and one theta",
                (vb, k[-1], 0.7),
                kind="batch",
            )
        )
        # what the vector form is for: every vector its own rotation, no matrix per vector
        out.append(
            C(
                "6 vectors, each about its own axis by its own angle: v and k of shape "
                "(6, 3), theta of shape (6,)",
                (
                    gen.normal(size=(6, 3)),
                    _cases.random_unit_vectors(gen, 6),
                    gen.uniform(-np.pi, np.pi, 6),
                ),
                kind="batch",
            )
        )
        if hidden:
            out.append(
                C(
                    "v = a batch of shape (2, 3, 3), one k and one theta",
                    (gen.normal(size=(2, 3, 3)), k[-2], -2.0),
                    kind="batch",
                )
            )
            out.append(
                C(
                    "each vector about its own axis by its own angle: v and k of shape "
                    "(2, 3, 3), theta of shape (2, 3)",
                    (
                        gen.normal(size=(2, 3, 3)),
                        _cases.random_unit_vectors(gen, 6).reshape(2, 3, 3),
                        gen.uniform(-np.pi, np.pi, (2, 3)),
                    ),
                    kind="batch",
                )
            )
    return out


def _own_axes(case) -> bool:
    """Whether the case turns each vector about its own axis (k has a batch shape)."""
    return np.ndim(case.args[1]) > 1


#: Why the vector form: said when only the inputs with one axis per vector fail.
VECTOR_FORM = (
    "your function is right for one axis and fails when each vector has its own axis and "
    "angle. That is what the vector form is for: every vector its own rotation, in one call, "
    "with no 3x3 matrix per vector (for many vectors about ONE axis, building R once is "
    "cheaper: lecture 07). A matrix R(k, theta) built for one axis (matrix_from_axis_angle) "
    "cannot do this; the formula on the arrays as they come can: np.cross(k, v), "
    "np.sum(k * v, axis=-1) for k . v, np.linalg.norm(k, axis=-1, keepdims=True) for each "
    "axis' length, and [..., None] to multiply a dot product or np.cos(theta) (shape (n,)) "
    "with vectors (n, 3)."
)


def _vector_form_pattern(failures, cases):
    if (
        failures
        and all(_own_axes(f.case) for f in failures)
        and any(not _own_axes(c) for c in cases)
    ):
        return VECTOR_FORM
    return None


def _judge_vector(case, value, expected, first=()):
    v, k, theta = case.args
    k = np.asarray(k, dtype=float)
    khat = k / np.linalg.norm(k, axis=-1, keepdims=True)
    scale = max(1.0, float(np.max(np.abs(v))))
    return judge_array(
        value,
        expected,
        case,
        list(first) + _mistakes(v, khat, theta),
        rotation=False,
        atol=MATRIX_ATOL * scale,
    )


@learner_facing
def check_rodrigues(student_fn, hidden: bool = False, batch: bool = False) -> None:
    """Check ``student_fn(v, k, theta)`` = v_rot for unit axes k (Rodrigues' formula).

    Cases: x -> y about z, v along k, theta = 0 and pi, v = 0, random; with ``batch`` a stack
    of vectors (6, 3) rotated about one axis, and 6 vectors each about its own axis by its own
    angle (k (6, 3), theta (6,)), what the vector form is for (and (2, 3, 3) of both when
    hidden). Diagnoses: v x k for k x v, (1 + cos), the along-axis term missing, degrees, sin
    and cos swapped, a function right for one axis only (a matrix built for it).
    ``matrix_from_axis_angle`` (the notebook's given matrix) is flagged by the hidden test's
    integrity check; in the learner's own run :func:`closed_form_note` says so.
    """
    closed_form_note(
        student_fn,
        "rodrigues",
        ["matrix_from_axis_angle"],
        "what the vector form is for: each vector turned about its own axis by "
        "its own angle, in one call, with no matrix per vector",
    )
    run_check(
        "rodrigues",
        student_fn,
        _vector_cases("unit", hidden, batch),
        _ref.rodrigues,
        _judge_vector,
        extra_pattern=_vector_form_pattern,
    )


def _axis_cases(hidden):
    gen = _cases.rng("rodrigues/axis", hidden)
    C = _cases.Case
    k = _cases.random_unit_vectors(gen, 6)
    v = gen.normal(size=(6, 3))
    lengths = (2.0, 0.5, 1e-3, 1e5) if not hidden else (3.0, 0.1, 1e-6, 1e8, 7.0)
    out = [
        C(
            "v = [1, 0, 0], k = [0, 0, 2] (|k| = 2), theta = pi/2",
            (np.array([1.0, 0, 0]), np.array([0.0, 0, 2]), np.pi / 2),
            kind="special",
        )
    ]
    for i, n in enumerate(lengths):
        t = float(gen.uniform(-np.pi, np.pi))
        out.append(
            C(
                f"v = {np.round(v[i], 4).tolist()}, k = {n:g} * "
                f"{np.round(k[i], 4).tolist()} (|k| = {n:g}), theta = {t:.6g}",
                (v[i], k[i] * n, t),
                kind="special",
            )
        )
    return out


@learner_facing
def check_rodrigues_axis(student_fn, hidden: bool = False) -> None:
    """Check what ``student_fn(v, k, theta)`` does with a NON-unit axis and with k = 0.

    The task: k of any non-zero length means the rotation about its direction k / |k|; k = 0
    raises ``ValueError`` (there is no axis). Diagnoses: k used without normalising (the
    result is stretched), NaN or a value for k = 0 instead of the error.
    """
    task = task_name(student_fn, "rodrigues")
    zero_cases = [
        _cases.Case(
            "v = [1, 2, 3], k = [0, 0, 0], theta = 0.5 (no axis: expected ValueError)",
            (np.array([1.0, 2, 3]), np.zeros(3), 0.5),
            kind="singular",
        )
    ]
    if hidden:
        zero_cases.append(
            _cases.Case(
                "v = [0, 1, 0], k = [0, 0, 0], theta = 0 (expected ValueError)",
                (np.array([0.0, 1, 0]), np.zeros(3), 0.0),
                kind="singular",
            )
        )
    # every call is made, whatever the answers: first the zero axes, then the others
    zero_outcomes = [call_student(student_fn, *c.args) for c in zero_cases]

    def judge(case, value, expected):
        v, k, theta = case.args
        raw = (
            diagnose.non_unit(k, "axis k") + " The formula needs a unit k: with |k| != 1 "
            "the cross and along-axis terms are scaled by |k| and |k|^2, so v is stretched, "
            "not only rotated.",
            lambda: _formula(v, k, theta),
        )
        return _judge_vector(case, value, expected, first=[raw])

    def reference(v, k, theta):
        return _ref.rodrigues(v, k, theta)

    failures = []
    for case, outcome in zip(zero_cases, zero_outcomes, strict=True):
        if outcome.not_implemented:
            raise CheckFailed(diagnose.not_implemented_message(task)) from None
        if outcome.raised and isinstance(outcome.error, ValueError):
            continue
        if outcome.raised:
            failures.append(
                f"{task}({case.label}) raised {type(outcome.error).__name__}: "
                f"{outcome.error}; expected ValueError with a message that says "
                "the axis k must not be zero."
            )
        else:
            failures.append(
                f"{task}({case.label}) returned {outcome.value!r:.80} instead of "
                "raising ValueError: a zero axis has no direction, so the rotation "
                "is undefined. Check np.linalg.norm(k) == 0 first and raise "
                'ValueError("rodrigues: the axis k must be non-zero").'
            )
    try:
        run_check(task, student_fn, _axis_cases(hidden), reference, judge)
    except CheckFailed as exc:
        failures.insert(0, str(exc))
    if failures:
        raise CheckFailed("\n".join(failures)) from None
    print(f"{task}: a zero axis raises ValueError")
