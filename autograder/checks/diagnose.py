"""Diagnoses of the typical mistakes, each with its own message a learner understands.

A check first compares the student's answer with the reference. When they differ, it asks the
functions here what went wrong. Each returns a message (a sentence or two: what the mistake is
and how to fix it) or ``None`` when that mistake does not explain the answer. The mistakes:

=============================  ==============================================================
mistake                        recognised by
=============================  ==============================================================
not implemented yet            the exercise stub's ``NotImplementedError``
an exception                   any other exception: which input raised what
no return value                ``None`` came back
a list instead of an array     ``list``/``tuple`` came back where an ndarray is asked for
wrong shape                    e.g. (9,) for (3, 3), or (3, 3) for a batch of 5 angles
not vectorised                 only the batch inputs fail
NaN at a singular case         NaN/inf in the answer at 0, pi or gimbal lock
precision loss (acos/asin)     only the near-singular inputs fail, by a small amount
transposed matrix              the answer equals R^T (the inverse rotation)
angles in degrees              the answer equals the reference at theta degrees (or theta
                               radians read as degrees)
another axis                   the answer is R_y(theta) where R_x(theta) is asked for
not a rotation                 R^T R != I, or det = -1 (a reflection)
reversed angle order           the answer matches the angles in the opposite order
fixed versus moving swapped    the answer matches the other frame
another of the 24 conventions  the answer matches another (axes, frame): named in words
quaternion order               the answer is (w, x, y, z) where (x, y, z, w) is asked for
non-unit output                a unit axis or unit quaternion has norm != 1
arccos of c just outside       NaN where rounding puts c = (tr R - 1)/2 just above 1 or
[-1, 1]                        below -1 (the identity, or a rotation by pi, with rounding)
axis sign lost at 180 degrees  at alpha = pi the axis has the right |k_i| but not their
                               relative signs (read from the diagonal of R alone)
=============================  ==============================================================

These judge one answer; the patterns over all the failures of a check (only batches fail, only
near-singular inputs, float32) are in :mod:`autograder.checks.patterns`.
"""

from __future__ import annotations

import numpy as np

from .cases import Case
from .compare import MATRIX_ATOL, UNIT_ATOL, matrix_error

__all__ = [
    "exception_message",
    "first_match",
    "low_precision",
    "nan_message",
    "non_unit",
    "not_a_rotation",
    "not_implemented_message",
    "transposed",
    "type_problem",
    "wrong_shape",
    "ARCCOS_NAN",
    "AXIS_SIGN_AT_PI",
    "arccos_nan",
    "axis_sign_lost",
    "PRECISION_LOSS",
    "SINGULAR_AXIS_ANGLE",
    "SINGULAR_EXP",
    "SINGULAR_LOG",
    "SINGULAR_SLERP",
    "singular_euler",
    "QUATERNION_ORDER",
    "TRANSPOSED",
]

# ---------------------------------------------------------------------------------- messages
TRANSPOSED = (
    "your matrix is the TRANSPOSE of the expected one, i.e. the inverse rotation R^T = R^-1 "
    "(a rotation by -theta instead of theta): the signs of the sin terms are swapped. "
    "Check which of the two off-diagonal sin entries carries the minus sign."
)
DEGREES_IN = (
    "your matrix is what the reference gives when the angle is read as DEGREES: you converted "
    "the angle (np.radians / np.deg2rad / * pi / 180), but the input is already in radians. "
    "Use np.cos(theta) and np.sin(theta) directly."
)
DEGREES_OUT = (
    "your matrix is what the reference gives for the angle converted to DEGREES: the input is "
    "in radians and np.cos / np.sin take radians; do not convert it with np.degrees."
)
PRECISION_LOSS = (
    "precision loss near a singular angle: your answer is right for ordinary inputs but off "
    "by a small amount (about 1e-8) close to 0 or pi (or close to gimbal lock). That is the "
    "pattern of acos or asin applied to a single number near +-1, where they lose half the "
    "digits (acos(1 - e) ~ sqrt(2 e)). Compute the angle with atan2(sin part, cos part) of two "
    "well-conditioned quantities instead, e.g. theta = atan2(|v|, (tr R - 1)/2) with v the "
    "vector (r32 - r23, r13 - r31, r21 - r12) / 2."
)
#: What to do at the singular inputs of each topic, said only by the check of that topic (see
#: :func:`.patterns.singular_nan_pattern` and :func:`.patterns.singular_pattern`).
SINGULAR_AXIS_ANGLE = (
    "at angle 0 the axis is undefined and (r32 - r23, ...) / (2 sin alpha) is 0/0: any unit axis "
    "is right there; at 180 degrees sin alpha = 0 too: read the axis from R + I = 2 k k^T (its "
    "largest column, normalised). Compute the angle with atan2(|v|, (tr R - 1)/2)."
)
SINGULAR_LOG = (
    "at |w| = 0 the log is 0 (no division by sin); at |w| = pi sin(|w|) = 0 and the axis comes "
    "from R + I = 2 k k^T (its largest column, normalised), times pi."
)
SINGULAR_EXP = (
    "at w = 0 the coefficients sin(t)/t and (1 - cos t)/t^2 are 0/0: use their limits (1 and "
    "1/2), or their Taylor series for small t."
)
SINGULAR_SLERP = (
    "when q0 and q1 are (almost) the same rotation, omega = 0 and sin(omega) = 0: the weights "
    "sin((1 - t) omega)/sin(omega) are 0/0. Below a threshold, use the linear interpolation "
    "(1 - t) q0 + t q1 and normalise."
)


def singular_euler(axes: str, lock_zero: int = 2) -> str:
    """What to do at gimbal lock for the sequence ``axes``, setting ``angles[lock_zero]`` to 0."""
    proper = axes[0] == axes[2]
    where = (
        "middle angle 0 or pi, where its sine is 0"
        if proper
        else "middle angle +-pi/2, where its cosine is 0"
    )
    which = {0: "first", 2: "third"}[lock_zero]
    other = {0: "third", 2: "first"}[lock_zero]
    return (
        f"at gimbal lock ({where}) the entries your formulas divide or take atan2 of are "
        "0 exactly, and only the sum or difference of the first and third angles is "
        f"determined. Detect the lock with a threshold, set the {which} angle to 0 (as the "
        f"task says) and solve the {other} one with atan2 from the entries of R that do not "
        "vanish there."
    )


QUATERNION_ORDER = (
    "your quaternion is in SCALAR-FIRST order (w, x, y, z); this course uses the notes' order "
    "(x, y, z, w) with the scalar part w = cos(alpha/2) LAST: q = (a_x s, a_y s, a_z s, c) with "
    "s = sin(alpha/2), c = cos(alpha/2)."
)
QUATERNION_ORDER_IN = (
    "your function reads the quaternion in SCALAR-FIRST order (w, x, y, z); this course uses "
    "the notes' order (x, y, z, w): the scalar part w = cos(alpha/2) is the LAST entry, q[3]."
)
REFLECTION = (
    "your matrix has determinant -1: it is a reflection, not a rotation (one sign is wrong, or "
    "two rows or columns are swapped)."
)
NOT_ORTHOGONAL = (
    "your matrix is not a rotation matrix: R^T R differs from I by {err:.3g} (its columns are "
    "not orthonormal). A sin or cos is probably in the wrong place, or has the wrong argument."
)

ARCCOS_NAN = (
    "NaN where rounding puts c = (tr R - 1)/2 just outside [-1, 1] (here c = {c!r}): "
    "np.arccos of a number slightly above 1 (or below -1) is NaN. The matrix is a rotation to "
    "1e-15; only its trace is rounded. Clip c to [-1, 1] (np.clip), or better compute the "
    "angle as atan2(|v|, c) with v = (r32 - r23, r13 - r31, r21 - r12) / 2, which never leaves "
    "its domain and is accurate at every angle."
)
AXIS_SIGN_AT_PI = (
    "at a rotation by pi (180 degrees) your axis has the right sizes |k_i| but not their "
    "relative signs: the diagonal gives only k_i^2 = (r_ii + 1)/2, and sqrt drops the signs. "
    "There R = 2 k k^T - I, so the off-diagonal entries carry the signs: take the largest "
    "k_i = sqrt((r_ii + 1)/2) and then k_j = (r_ij + r_ji) / (4 k_i) for the others. (The "
    "overall sign does not matter: k and -k are the same rotation by pi.)"
)


def arccos_nan(value, R) -> str | None:
    """ARCCOS_NAN when ``value`` holds NaN and (tr R - 1)/2 of a single R is outside [-1, 1]."""
    try:
        arr = np.asarray(value, dtype=float)
        R = np.asarray(R, dtype=float)
    except (TypeError, ValueError):
        return None
    if R.shape != (3, 3) or np.isfinite(arr).all():
        return None
    c = (float(np.trace(R)) - 1.0) / 2.0
    if abs(c) > 1.0:
        return ARCCOS_NAN.format(c=c)
    return None


def axis_sign_lost(axis, expected_axis, angle) -> str | None:
    """AXIS_SIGN_AT_PI when at angle ~ pi ``axis`` matches ``expected_axis`` only in |k_i|."""
    try:
        k = np.asarray(axis, dtype=float)
        e = np.asarray(expected_axis, dtype=float)
        t = float(np.asarray(angle, dtype=float))
    except (TypeError, ValueError):
        return None
    if k.shape != (3,) or e.shape != (3,) or not np.isfinite(k).all() or abs(abs(t) - np.pi) > 1e-6:
        return None
    nk, ne = np.linalg.norm(k), np.linalg.norm(e)
    if nk == 0 or ne == 0:
        return None
    k, e = k / nk, e / ne
    if np.max(np.abs(np.abs(k) - np.abs(e))) > 1e-6:
        return None
    if min(np.max(np.abs(k - e)), np.max(np.abs(k + e))) <= 1e-6:
        return None  # the same axis up to sign: not this mistake
    return AXIS_SIGN_AT_PI


def not_implemented_message(task: str) -> str:
    """The message for an untouched stub."""
    return (
        f"{task} is not implemented yet: it raised NotImplementedError. Replace the line "
        "`raise NotImplementedError()` with your code, run that cell, then run this test again."
    )


def exception_message(task: str, case: Case, exc: BaseException) -> str:
    """Which input raised what, with a hint for the exceptions that have a typical cause."""
    text = f"{type(exc).__name__}: {exc}"
    msg = f"{task}({case.label}) raised {text}"
    low = str(exc).lower()
    if isinstance(exc, SystemExit):
        return msg + ". Your function called exit(); return a value instead."
    if isinstance(exc, NameError):
        return msg + (
            ". A name is not defined: did you run the cell that defines it (and "
            "import numpy as np)?"
        )
    if (
        "only length-1 arrays" in low
        or "only 0-dimensional" in low
        or ("only size-1 arrays" in low)
        or "truth value of an array" in low
    ):
        hint = (
            " The input is an array (a batch), but your code treats it as one number: "
            "use numpy functions that work element-wise (np.cos, np.sin, np.where) instead "
            "of math.cos or an if on the value."
        )
        return msg + "." + hint
    if case.is_batch:
        return msg + (
            ". Your function fails on this batch input: it is probably not "
            "vectorised (see the diagnosis)."
        )
    if case.kind in ("singular", "near") and (
        isinstance(exc, (ZeroDivisionError, FloatingPointError))
        or (isinstance(exc, ValueError) and "math domain error" in low)
    ):
        what = (
            "divides by a quantity that is 0 here"
            if not isinstance(exc, ValueError)
            else "takes math.acos / math.asin / math.sqrt of a number just outside its domain"
        )
        return msg + f". This input is singular (angle 0 or pi, or gimbal lock): your code {what}."
    return msg + "."


def type_problem(value, expected: np.ndarray, what: str = "a numpy array") -> str | None:
    """Why ``value`` cannot be compared with ``expected`` (None, not numbers).

    Lists, tuples and ``np.matrix`` of numbers are judged by their values like arrays (a
    learner's answer is right or wrong by its numbers, not its container)."""
    if value is None:
        return "returned None: did you forget the `return` statement?"
    if isinstance(value, (list, tuple)):
        try:
            np.asarray(value, dtype=float)
            return None
        except (TypeError, ValueError):
            return (
                f"returned a Python {type(value).__name__} that is not a table of numbers; "
                f"expected {what} of shape {expected.shape}."
            )
    if not isinstance(value, (np.ndarray, np.generic, float, int)):
        return f"returned a {type(value).__name__}; expected {what} of shape {expected.shape}."
    arr = np.asarray(value)
    if arr.dtype.kind not in "fiub":
        return (
            f"returned an array of dtype {arr.dtype}; expected real numbers (float). "
            "Did you mix in sympy symbols or complex numbers?"
        )
    return None


def low_precision(value) -> str | None:
    """A diagnosis when ``value`` was computed in single (or half) precision."""
    dtype = getattr(value, "dtype", None)
    if dtype is not None and dtype.kind == "f" and dtype.itemsize < 8:
        return (
            f"your result was computed in {dtype} (about {7 if dtype.itemsize == 4 else 3} "
            "digits), not float64 (about 16): use float64, e.g. np.asarray(x, dtype=float) "
            "or np.zeros(shape) (float64 by default), and do not convert to np.float32."
        )
    return None


def wrong_shape(value, expected: np.ndarray, case: Case) -> str | None:
    """A message when the shapes differ; says "not vectorised" for a batch answered as one."""
    shape = np.shape(value)
    if shape == expected.shape:
        return None
    msg = f"returned an array of shape {shape}; expected shape {expected.shape}."
    if case.is_batch:
        msg += (
            " For a batch input the answer must have the batch shape in front (one answer "
            "per item): your function is not vectorised. Use numpy operations that work on "
            "whole arrays, index with [..., i] for the last axes, and allocate results with "
            "np.zeros(batch_shape + shape_of_one_answer)."
        )
        if np.size(value) == np.size(expected):
            msg += " (The number of entries is right: the axes are in the wrong order.)"
    elif np.size(value) == np.size(expected):
        msg += " The number of entries is right: reshape your result."
    return msg


def nan_message(value, case: Case) -> str | None:
    """A message when ``value`` holds NaN or inf (the diagnosis is left to the patterns)."""
    arr = np.asarray(value, dtype=float)
    if np.isfinite(arr).all():
        return None
    return "returned NaN or inf."


def transposed(got, expected, atol: float = MATRIX_ATOL) -> str | None:
    """``TRANSPOSED`` when ``got`` equals the transpose of ``expected`` (not symmetric)."""
    g, e = np.asarray(got, float), np.asarray(expected, float)
    eT = np.swapaxes(e, -1, -2)
    if matrix_error(e, eT) > atol and matrix_error(g, eT) <= atol:
        return TRANSPOSED
    return None


def first_match(got, alternatives, error=matrix_error, atol: float = MATRIX_ATOL) -> str | None:
    """The message of the first ``(message, candidate)`` whose candidate equals ``got``.

    ``alternatives`` may hold callables instead of candidates (computed lazily); a candidate
    that cannot be computed (raises) is skipped.
    """
    for message, candidate in alternatives:
        try:
            c = candidate() if callable(candidate) else candidate
        except Exception:
            continue
        if error(got, c) <= atol:
            return message
    return None


def not_a_rotation(got) -> str | None:
    """REFLECTION or NOT_ORTHOGONAL when a 3x3 ``got`` is not in SO(3), else None."""
    from rotations import is_rotation_matrix
    from rotations._validation import determinant3, orthogonality_error

    g = np.asarray(got, dtype=float)
    if g.shape[-2:] != (3, 3) or not np.isfinite(g).all():
        return None
    if np.all(is_rotation_matrix(g)):
        return None
    err = float(np.max(orthogonality_error(g)))
    if err <= 1e-6 and np.any(determinant3(g) < 0):
        return REFLECTION
    return NOT_ORTHOGONAL.format(err=err)


def non_unit(vec, what: str = "axis") -> str | None:
    """A message when the last axis of ``vec`` does not have norm 1 (to ``UNIT_ATOL``)."""
    norm = np.linalg.norm(np.asarray(vec, dtype=float), axis=-1)
    if np.all(np.abs(norm - 1.0) <= UNIT_ATOL):
        return None
    worst = float(np.ravel(norm)[int(np.argmax(np.abs(np.ravel(norm) - 1.0)))])
    return (
        f"your {what} is not a unit vector: its norm is {worst:.12g}, expected 1 "
        f"(to {UNIT_ATOL:g}). Divide it by its norm (np.linalg.norm)."
    )
