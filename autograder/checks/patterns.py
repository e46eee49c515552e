"""Diagnoses from the pattern of all the failures of one check, not of one answer.

When a check fails on several inputs, what they have in common can name the mistake better than
any single failure: only the batch inputs fail (not vectorised), every failing answer is float32
and off by a little (single precision), only the near-singular inputs fail by a small amount
(acos/asin precision loss), or only the singular ones fail (NaN or wrong values at 0, pi or
gimbal lock: the topic's hint). :func:`autograder.checks._core.run_check` asks these in turn
after the check's own pattern; each returns a message or ``None``.
"""

from __future__ import annotations

import numpy as np

from .compare import ROTATION_ATOL
from .diagnose import PRECISION_LOSS, low_precision

__all__ = [
    "float32_pattern",
    "not_vectorised_pattern",
    "precision_pattern",
    "singular_nan_pattern",
    "singular_pattern",
]


def _shape_of(x):
    try:
        return np.shape(np.asarray(x, dtype=float))
    except (TypeError, ValueError):
        return None


def not_vectorised_pattern(failures, cases) -> str | None:
    """When every failure is a batch input and at least one single input passed; the shapes
    named are those of the first failing batch (its first array input and the expected
    answer)."""
    if failures and all(f.case.is_batch for f in failures) and any(not c.is_batch for c in cases):
        f = failures[0]
        shapes = [s for s in (_shape_of(a) for a in f.case.args) if s]
        expected = f.expected if not isinstance(f.expected, tuple) else f.expected[0]
        out = _shape_of(expected)
        example = ""
        if shapes and out is not None:
            example = f" Here the input has shape {shapes[0]} and the answer must have shape {out}."
        return (
            "your function is right for single inputs but fails on batches: it is not "
            "vectorised. The task asks for any leading batch shape (and plain lists): use "
            "np.asarray on the input, numpy functions that work element-wise, index with "
            "[..., i] for the last axes, and build the result with the batch shape in "
            "front (np.zeros(batch_shape + shape_of_one_answer))." + example
        )
    return None


def _low_precision_in(value) -> str | None:
    if isinstance(value, (tuple, list)):
        return next((m for m in (low_precision(v) for v in value) if m), None)
    return low_precision(value)


def float32_pattern(failures) -> str | None:
    """When the failing answers were computed in single precision (their dtype says so) and
    each is off by a small amount only: float32 explains them, whatever else they look like
    (not a unit vector, an arccos precision loss)."""
    found = [(f, _low_precision_in(f.outcome.value)) for f in failures if not f.outcome.raised]
    found = [(f, m) for f, m in found if m]
    if (
        found
        and len(found) == len(failures)
        and all(f.error is None or f.error < 1e-2 for f, _ in found)
    ):
        for f, _ in found:
            f.verdict.diagnosis = None
        return found[0][1]
    return None


def precision_pattern(failures, error_below: float = 1e-4) -> str | None:
    """When only near-singular inputs fail, each by a small amount: acos/asin precision loss."""
    if (
        failures
        and all(f.case.kind in ("near", "singular") for f in failures)
        and all(f.error is not None and ROTATION_ATOL < f.error < error_below for f in failures)
        and any(f.case.kind == "near" for f in failures)
    ):
        return PRECISION_LOSS
    return None


def singular_nan_pattern(failures, hint: str | None) -> str | None:
    """When the failures are NaN/inf at singular or near-singular inputs: the topic's ``hint``
    (None: no diagnosis; the values speak)."""
    if hint and failures and all(f.case.kind in ("near", "singular") and f.nan for f in failures):
        return "NaN or inf at the singular inputs: " + hint
    return None


def singular_pattern(failures, hint: str | None) -> str | None:
    """When only singular and near-singular inputs fail (NaN, exceptions or wrong values): the
    topic's ``hint`` (None: no diagnosis)."""
    if (
        hint
        and failures
        and all(f.case.kind in ("near", "singular") for f in failures)
        and any(f.case.kind == "singular" for f in failures)
    ):
        return "your function is right for ordinary inputs and fails at the singular ones: " + hint
    return None
