"""Equivalence-aware comparison of a student's answer with the reference, with explicit tolerances.

Several representations describe one rotation in more than one way, and a check must accept
every one of them:

* a unit quaternion q and -q are the same rotation (the double cover of SO(3));
* an angle-axis pair (k, t) equals (-k, -t) and (k, t + 2 pi), and at t = 0 every axis is right;
* Euler angles are compared by the rotation they build, R(angles) = R_expected; their ranges
  are a separate question (:func:`euler_range_problems`), checked only where a task asks for
  them. At gimbal lock only a combination of the first and third angle is determined, and any
  split of it that rebuilds R is right.

Tolerances (absolute, on the largest entry of the difference). They are far above the rounding
error of a careful float64 implementation (about 1e-15) and far below every mistake the checks
diagnose, which changes entries by 1e-8 (acos near 0 or pi) to 1 (a transposed matrix):
"""

from __future__ import annotations

import numpy as np

__all__ = [
    "ANGLE_RANGE_SLACK",
    "MATRIX_ATOL",
    "ROTATION_ATOL",
    "UNIT_ATOL",
    "as_plain_array",
    "axis_angle_rotation_error",
    "euler_range_problems",
    "euler_rotation_error",
    "matrix_error",
    "quaternion_error",
    "worst_entry",
]

#: Matrices (and vectors) computed from given numbers: rot_x(theta), R(q), R(k, t), ...
MATRIX_ATOL = 1e-10
#: Answers compared by the rotation they build (Euler angles, angle-axis, quaternion up to sign).
#: Near 0 and pi, acos((tr R - 1) / 2) loses half the digits and misses by 1e-8: above this.
ROTATION_ATOL = 1e-10
#: How far the norm of a unit axis or unit quaternion may be from 1.
UNIT_ATOL = 1e-9
#: Slack at the ends of an angle range: within it of the open end -pi still counts as inside.
ANGLE_RANGE_SLACK = 1e-12


def as_plain_array(x) -> np.ndarray:
    """``x`` as a float array (for comparisons only; the type itself is judged by diagnose)."""
    return np.asarray(x, dtype=np.float64)


def matrix_error(got, expected) -> float:
    """``max |got - expected|`` over all entries (inf when the shapes differ or got has NaN)."""
    g, e = as_plain_array(got), as_plain_array(expected)
    if g.shape != e.shape:
        return float("inf")
    if g.size == 0:
        return 0.0
    d = np.abs(g - e)
    return float("inf") if np.isnan(d).any() else float(d.max())


def worst_entry(got, expected) -> tuple[tuple[int, ...], float]:
    """Index and size of the largest entry of ``|got - expected|`` (same shapes assumed)."""
    d = np.abs(as_plain_array(got) - as_plain_array(expected))
    d = np.where(np.isnan(d), np.inf, d)
    idx = np.unravel_index(int(np.argmax(d)), d.shape) if d.ndim else ()
    return tuple(int(i) for i in idx), float(d[idx] if d.ndim else d)


def quaternion_error(got, expected) -> float:
    """``max over the batch of min(|q - p|, |q + p|)``: q and -q are the same rotation."""
    g, e = as_plain_array(got), as_plain_array(expected)
    if g.shape != e.shape:
        return float("inf")
    minus = np.abs(g - e).max(axis=-1)
    plus = np.abs(g + e).max(axis=-1)
    d = np.minimum(minus, plus)
    return float("inf") if np.isnan(d).any() else float(np.max(d, initial=0.0))


def axis_angle_rotation_error(axis, angle, R_expected) -> float:
    """``max |R(axis, angle) - R_expected|``: angle-axis pairs compared by their rotation.

    This accepts (k, t), (-k, -t), (k, t + 2 pi) and any axis at t = 0 alike. The axis is
    normalised by the reference before building R; whether it is a unit vector is a separate
    question (``diagnose.non_unit``).
    """
    from rotations import matrix_from_axis_angle

    k, t = as_plain_array(axis), as_plain_array(angle)
    if k.shape[-1:] != (3,) or k.shape[:-1] != t.shape:
        return float("inf")
    if not (np.isfinite(k).all() and np.isfinite(t).all()):
        return float("inf")
    norm = np.linalg.norm(k, axis=-1)
    # a zero axis is only acceptable with a zero angle (the identity): give it any axis
    k = np.where((norm == 0)[..., None], np.array([0.0, 0.0, 1.0]), k)
    t = np.where(norm == 0, np.where(np.abs(t) < ROTATION_ATOL, 0.0, np.inf), t)
    if not np.isfinite(t).all():
        return float("inf")
    return matrix_error(matrix_from_axis_angle(k, t), R_expected)


def euler_rotation_error(angles, R_expected, axes: str, frame: str) -> float:
    """``max |R(angles) - R_expected|`` with R built by the reference for (axes, frame)."""
    from rotations import matrix_from_euler

    a = as_plain_array(angles)
    if a.shape[-1:] != (3,) or not np.isfinite(a).all():
        return float("inf")
    return matrix_error(matrix_from_euler(a, axes, frame), R_expected)


def euler_range_problems(angles, axes: str) -> list[str]:
    """The range rules ``angles`` break, in words (empty list: all in range).

    First and third angle in (-pi, pi]; middle angle in [-pi/2, pi/2] for Tait-Bryan sequences
    (three different axes) and in [0, pi] for proper Euler sequences (first axis = third).
    """
    a = as_plain_array(angles).reshape(-1, 3)
    s = ANGLE_RANGE_SLACK
    proper = axes[0].lower() == axes[2].lower()
    lo, hi, text = (0.0, np.pi, "[0, pi]") if proper else (-np.pi / 2, np.pi / 2, "[-pi/2, pi/2]")
    problems = []
    for i, name in ((0, "first"), (2, "third")):
        bad = (a[:, i] <= -np.pi - s) | (a[:, i] > np.pi + s)
        if bad.any():
            problems.append(f"the {name} angle {_beside(a[bad, i][0], np.pi)} is outside (-pi, pi]")
    bad = (a[:, 1] < lo - s) | (a[:, 1] > hi + s)
    if bad.any():
        kind = "proper Euler" if proper else "Tait-Bryan"
        edge = hi if a[bad, 1][0] > hi else lo
        problems.append(
            f"the middle angle {_beside(a[bad, 1][0], edge)} is outside {text} (the "
            f"range for a {kind} sequence such as {axes.upper()})"
        )
    return problems


def _beside(x: float, edge: float) -> str:
    """``x`` with enough digits to tell it from the end of its range ``edge`` (and that end's
    value when they are close): 1.5707963267948968 beside pi/2 = 1.5707963267948966."""
    if abs(x - edge) < 1e-4:
        return f"{float(x)!r} (the end of the range is {float(edge)!r}, {x - edge:+.2g} away)"
    return f"{x:.6g}"
