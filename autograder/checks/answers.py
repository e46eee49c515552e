"""Checks for short answers to reasoning questions: a choice among named options, or a number.

A reasoning question is auto-graded when its answer is one of a few named options ("a", "b",
...) or a number computed in the notebook. The expected answer lives in the check module that
asks the question (the topic's ``check_<question>`` calls :func:`judge_choice` or
:func:`judge_number`), never in the released test cell, so a visible test can say *why* an
answer is wrong without printing the right one.

>>> judge_choice("b", correct="a", options={"a": "...", "b": "..."}, name="q1",
...              why={"b": "b mixes up the frames."})          # doctest: +SKIP

One tolerance rule for numbers a learner works out by hand (every check-yourself question of
the course): an answer is right when it agrees with the exact value to :data:`HAND_DIGITS`
significant digits, i.e. within one unit of the 4th significant digit of the largest entry
(:func:`hand_tolerance`): 0.7071 for 1/sqrt(2), 1.571 (or 1.570) for pi/2, 0.6667 for 2/3,
70.00 for 70. A value computed with numpy passes the same way. The echo of a wrong answer shows
:data:`ECHO_DIGITS` significant digits, enough to see where it differs.
"""

from __future__ import annotations

import numpy as np

from ._core import CheckFailed, format_value, student_answer

__all__ = ["judge_choice", "judge_number", "hand_tolerance", "HAND_DIGITS"]

#: Significant digits a number worked out by hand must have right.
HAND_DIGITS = 4
#: Significant digits of the echo "Your answer:" of a wrong number.
ECHO_DIGITS = 8


def hand_tolerance(expected, digits: int = HAND_DIGITS) -> float:
    """One unit of the ``digits``-th significant digit of the largest entry of ``expected``
    (of 1 when every entry is 0): the tolerance of an answer worked out by hand."""
    scale = float(np.max(np.abs(np.asarray(expected, dtype=float)), initial=0.0)) or 1.0
    return float(10.0 ** (np.floor(np.log10(scale)) - (digits - 1)))


def _not_answered(name: str):
    raise CheckFailed(
        f"{name}: not answered yet: it is still None. Assign your answer to {name} "
        "in the cell above (and run that cell)."
    ) from None


def _has_text(answer) -> bool:
    """True when the answer is, or holds, a string (or bytes) where numbers are asked."""
    try:
        items = np.ravel(np.asarray(answer, dtype=object))
    except (TypeError, ValueError):
        return isinstance(answer, (str, bytes))
    return any(isinstance(x, (str, bytes, np.str_, np.bytes_)) for x in items)


def _single_precision(answer) -> bool:
    """True when the answer is a float32 number or holds float32 values."""
    try:
        if np.asarray(answer).dtype == np.float32:
            return True
        return any(isinstance(x, np.float32) for x in np.ravel(np.asarray(answer, dtype=object)))
    except (TypeError, ValueError):
        return False


def judge_choice(
    answer, correct: str, options: dict[str, str], name: str, why: dict[str, str] | None = None
) -> None:
    """Judge a choice: ``answer`` must be the key ``correct`` of ``options`` (case and spaces
    ignored). ``why[key]`` explains a wrong key; unknown keys get the list of options."""
    answer = student_answer(answer, name)
    if answer is None:
        _not_answered(name)
    keys = ", ".join(repr(k) for k in options)
    if not isinstance(answer, str):
        raise CheckFailed(
            f"{name}: your answer is {type(answer).__name__} {answer!r:.60}; "
            f"expected one of the strings {keys}."
        ) from None
    key = answer.strip().lower().strip("()")
    lowered = {k.lower(): k for k in options}
    if key not in lowered:
        raise CheckFailed(f"{name}: {answer!r} is not one of the options {keys}.") from None
    if lowered[key] == correct:
        print(f"{name}: correct")
        return
    lines = [f"{name}: {lowered[key]!r} is not right."]
    reason = (why or {}).get(lowered[key])
    if reason:
        lines.append(f"Diagnosis: {reason}")
    raise CheckFailed("\n".join(lines)) from None


def judge_number(
    answer,
    expected,
    name: str,
    atol: float | None = None,
    wrong: tuple[tuple[str, object], ...] = (),
    unit: str = "",
    accept: tuple[tuple[str, object], ...] = (),
) -> None:
    """Judge a numeric answer (a number or an array of numbers).

    ``atol=None`` (the default) is the course's rule for a number worked out by hand:
    :data:`HAND_DIGITS` significant digits (:func:`hand_tolerance`); give ``atol`` for an answer
    that must be computed (``0.0`` for a count). ``wrong``: ``(message, value)`` pairs of known
    mistakes (degrees for radians, a sign, ...) named when the answer matches one; when it
    matches several, all are named (no single cause can be told). ``accept``: ``(message,
    value)`` pairs of answers that are right for the learner's own earlier answer (error
    carried forward), passed with the message. The expected value is never printed.
    """
    answer = student_answer(answer, name)
    if answer is None:
        _not_answered(name)
    expected = np.asarray(expected, dtype=float)
    by_hand = atol is None
    if by_hand:
        atol = hand_tolerance(expected)
    wanted = "a number" + (f" array of shape {expected.shape}" if expected.ndim else "")
    if _has_text(answer):
        raise CheckFailed(
            f"{name}: your answer is {type(answer).__name__} {answer!r:.60}, "
            f"which holds text; expected {wanted} (int or float values, e.g. 2 "
            "or 2.0, not the string '2'): write the numbers without quotes, or "
            "compute them."
        ) from None
    try:
        value = np.asarray(answer, dtype=float)
    except (TypeError, ValueError):
        raise CheckFailed(
            f"{name}: your answer is {type(answer).__name__} {answer!r:.60}; expected {wanted}."
        ) from None
    if value.shape != expected.shape:
        raise CheckFailed(
            f"{name}: your answer has shape {value.shape}; expected "
            + (f"shape {expected.shape}." if expected.ndim else "one number.")
        ) from None
    if not np.isfinite(value).all():
        raise CheckFailed(f"{name}: your answer contains NaN or inf.") from None
    err = float(np.max(np.abs(value - expected), initial=0.0))
    if err <= atol:
        print(f"{name}: correct")
        return
    for message, candidate in accept:
        cand = np.asarray(candidate, dtype=float)
        if cand.shape == value.shape and np.max(np.abs(value - cand), initial=0.0) <= atol:
            print(message)
            return
    lines = [f"{name}: wrong.", "Your answer:", format_value(answer, precision=ECHO_DIGITS)]
    if _single_precision(answer) and err < 1e-5 * max(
        1.0, float(np.max(np.abs(expected), initial=0.0))
    ):
        lines.append(
            f"Diagnosis: your answer is float32 (single precision, about 7 "
            f"significant digits), so it is off by {err:.2g}; this answer must be "
            f"within {atol:g}{unit}. Compute it in float64, numpy's default (no "
            "dtype=np.float32 or .astype(np.float32))."
        )
        raise CheckFailed("\n".join(lines)) from None
    causes = [
        message
        for message, candidate in wrong
        if np.asarray(candidate, dtype=float).shape == value.shape
        and np.max(np.abs(value - np.asarray(candidate, dtype=float)), initial=0.0) <= atol
    ]
    if len(causes) == 1:
        lines.append(f"Diagnosis: {causes[0]}")
    elif causes:
        lines.append("Diagnosis: this answer fits more than one mistake; check each:")
        lines.extend(f"  - {message}" for message in causes)
    elif err < 1e-2 * max(1.0, float(np.max(np.abs(expected), initial=0.0))):
        if by_hand:
            lines.append(
                f"Diagnosis: close, but not right to {HAND_DIGITS} significant digits "
                f"(within {atol:g}{unit}): round the exact value, not an earlier "
                "rounded step, or compute it with numpy."
            )
        else:
            lines.append(
                f"Diagnosis: close, but not within {atol:g}{unit}: compute the answer "
                "with numpy instead of typing rounded numbers."
            )
    raise CheckFailed("\n".join(lines)) from None
