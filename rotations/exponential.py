"""Exponential coordinates of rotations and rigid motions (lecture 08; the notes' section 8).

A point P turning about the unit axis w_hat with unit angular speed moves as

    P'(t) = w_hat x P(t) = [w_hat] P(t),

a linear differential equation like x' = a x, whose solution is the exponential:
P(t) = e^{[w_hat] t} P(0), so after turning by the angle theta

    P(theta) = e^{[w_hat] theta} P(0),      Rot(w_hat, theta) = e^{[w_hat] theta}.

Vocabulary (Modern Robotics, Lynch & Park, ch. 3):

- [w] is the skew-symmetric (cross-product) matrix of w in R^3: [w] v = w x v. The skew
  matrices form so(3), the Lie algebra of the rotation group SO(3).
- w = w_hat theta in R^3 (a unit axis times an angle) are the *exponential coordinates* of
  R = e^{[w]} in SO(3); [w] = [w_hat] theta in so(3) is the *matrix logarithm* of R. Note well:
  ``log_so3`` returns w = w_hat theta, the axis *times* the angle, not the unit axis w_hat
  (the confusion of modern_robotics issue #22: MatrixLog3 returns [w_hat] theta, not [w_hat]).
  Recover the two with theta = |w|, w_hat = w / theta.
- Rigid motions H = [[R, d], [0, 1]] form SE(3); their exponential coordinates are twists
  xi = (omega, v) in R^6, ordered as in Modern Robotics (angular part first), with
  [xi] = [[[omega], v], [0, 0]] in se(3) and H = e^{[xi]}.

Every function takes one item or a batch with any leading dimensions (and plain lists) and is
accurate to machine precision everywhere, including tiny angles (|w| down to 1e-300, and w = 0
exactly) and angles at or near pi, where the notes' formulas divide 0 by 0.
"""

from __future__ import annotations

import math

import numpy as np

from ._batch import _blockwise
from ._validation import as_array, as_rotation_matrix, as_transform, norm
from .axis_angle import _rodrigues_matrix
from .quaternion import _scaled_quaternions

__all__ = ["skew", "unskew", "exp_so3", "log_so3", "exp_se3", "log_se3"]

#: Relative tolerance of ``unskew`` on max |W + W^T| / max |W|.
SKEW_TOL = 1e-9

# Below this angle the coefficients C(t) = (t - sin t)/t^3 and D(t) = (1 - (t/2)cot(t/2))/t^2
# are summed from their Taylor series (truncation error < 1e-17 relative at t = 0.5); above it the
# closed forms lose at most a few ulps.
_SERIES_BELOW = 0.5
# (t - sin t)/t^3 = sum_k (-1)^k t^(2k) / (2k+3)!
_C_SERIES = tuple((-1) ** k / math.factorial(2 * k + 3) for k in range(7))
# (1 - (t/2) cot(t/2))/t^2 = 1/12 + t^2/720 + t^4/30240 + ... (sympy: series of the closed form)
_D_SERIES = (
    1 / 12,
    1 / 720,
    1 / 30240,
    1 / 1209600,
    1 / 47900160,
    691 / 1307674368000,
    1 / 74724249600,
    3617 / 10670622842880000,
)


def _horner(coefficients, x):
    """sum_k coefficients[k] x^k."""
    result = np.full_like(x, coefficients[-1])
    for c in coefficients[-2::-1]:
        result = result * x + c
    return result


def _cross(a, b):
    """a x b for (..., 3) arrays (written out: faster than np.cross on large batches)."""
    a0, a1, a2 = a[..., 0], a[..., 1], a[..., 2]
    b0, b1, b2 = b[..., 0], b[..., 1], b[..., 2]
    return np.stack((a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0), axis=-1)


def skew(w) -> np.ndarray:
    """The skew-symmetric matrix [w] with [w] v = w x v for every v.

        [w] = [[  0, -w3,  w2],
               [ w3,   0, -w1],
               [-w2,  w1,   0]]      for w = (w1, w2, w3);   [w]^T = -[w],  [w] in so(3).

    Parameters
    ----------
    w : array_like, shape (..., 3)

    Returns
    -------
    ndarray, shape (..., 3, 3)

    Raises
    ------
    ValueError
        For a shape other than (..., 3), NaN or inf, or non-numeric input.

    Examples
    --------
    >>> skew([1, 2, 3])
    array([[ 0., -3.,  2.],
           [ 3.,  0., -1.],
           [-2.,  1.,  0.]])
    """
    w = as_array(w, (3,), "w", "skew")
    W = np.zeros(w.shape[:-1] + (3, 3))
    W[..., 0, 1] = -w[..., 2]
    W[..., 0, 2] = w[..., 1]
    W[..., 1, 0] = w[..., 2]
    W[..., 1, 2] = -w[..., 0]
    W[..., 2, 0] = -w[..., 1]
    W[..., 2, 1] = w[..., 0]
    return W


def unskew(W, tol: float = SKEW_TOL) -> np.ndarray:
    """The vector w of a skew-symmetric matrix W = [w] (the inverse of ``skew``).

        w = (W32, W13, W21), read from the skew-symmetric part (W - W^T)/2, so that rounding noise
        in a nearly skew matrix is averaged out.

    Parameters
    ----------
    W : array_like, shape (..., 3, 3)
        Skew-symmetric matrices: max |W + W^T| <= tol * max |W| for each matrix.
    tol : float
        Relative tolerance on the symmetric part (default 1e-9).

    Returns
    -------
    ndarray, shape (..., 3)

    Raises
    ------
    ValueError
        For a shape other than (..., 3, 3), NaN or inf, or a matrix that is not skew-symmetric
        (the message gives max |W + W^T| and its ratio to max |W|).
    """
    func = "unskew"
    W = as_array(W, (3, 3), "W", func)
    asym = np.abs(W + np.swapaxes(W, -1, -2)).max(axis=(-2, -1))
    scale = np.abs(W).max(axis=(-2, -1))
    bad = asym > tol * scale
    if np.any(bad):
        ratio = asym / np.where(scale == 0.0, 1.0, scale)
        i = np.unravel_index(int(np.argmax(np.where(bad, ratio, -1.0))), bad.shape)
        where = f" (worst at batch index {tuple(int(k) for k in i)})" if bad.ndim else ""
        raise ValueError(
            f"{func}: W is not skew-symmetric: max |W + W^T| = {float(asym[i]):.3g}, "
            f"{float(ratio[i]):.3g} times max |W|{where}; expected W^T = -W within a relative "
            f"{tol:g}. A skew matrix [w] has zero diagonal and W[j, i] = -W[i, j]."
        )
    return 0.5 * np.stack(
        (
            W[..., 2, 1] - W[..., 1, 2],
            W[..., 0, 2] - W[..., 2, 0],
            W[..., 1, 0] - W[..., 0, 1],
        ),
        axis=-1,
    )


def _angle(w, func: str, name: str):
    """t = |w| of rotation vectors w (n, 3), and t_or_1: t, but 1 where t = 0 (the divisor of
    every term that is 0 there: w / t_or_1 is the unit axis, or the zero vector at w = 0).

    |w| is taken without overflow or underflow (``rotations._validation.norm``), so that
    |w| = 1e-300 or 1e300 is no 0 or inf; a norm beyond the largest float is a ValueError.
    (Where t is subnormal, w/t is a unit vector only to the few digits t has, but there every
    term the axis enters, (1 - cos t) [a]^2 and those of exp_se3, is 0.)
    """
    with np.errstate(over="ignore"):  # a norm beyond the largest float: reported below
        t = norm(w)
    if not np.all(np.isfinite(t)):
        raise ValueError(
            f"{func}: {name} has a rotation vector whose norm (the angle) exceeds the largest "
            "float, 1.8e308; expected |omega| at most that (the rotation of such an angle is "
            "undetermined: one unit in its last digit is many turns)"
        )
    return t, np.where(t == 0.0, 1.0, t)


def exp_so3(w) -> np.ndarray:
    """The rotation matrix R = e^{[w]} of the exponential coordinates w = w_hat theta.

    Rodrigues' formula (the notes' section 8: Rot(w_hat, theta) = e^{[w_hat] theta}), with
    t = |w| = theta and the unit axis w_hat = w / t:

        R = I + sin(theta) [w_hat] + (1 - cos theta) [w_hat]^2
          = I + (sin t / t) [w] + (1 - cos t) [w_hat]^2.

    The second line is how it is computed, entry by entry: sin t / t (exactly 1 for tiny t)
    times w keeps the first-order part exact for tiny angles (the off-diagonal entries of R
    carry w to the last digit, so log_so3 gets it back), and 1 - cos t is computed as
    2 sin^2(t/2), without cancellation.
    w = 0 gives R = I exactly; t = |w| is taken without overflow or underflow (|w| from 1e-300
    to 1e300 and beyond). Any angle is accepted (|w| > pi wraps around); R is a rotation to
    rounding error.

    Parameters
    ----------
    w : array_like, shape (..., 3)
        Rotation vectors: unit axis times angle in radians (right hand rule).

    Returns
    -------
    R : ndarray, shape (..., 3, 3)

    Raises
    ------
    ValueError
        For a shape other than (..., 3), NaN or inf, non-numeric input, or a norm beyond the
        largest float.

    Examples
    --------
    >>> np.round(exp_so3([0, 0, np.pi / 2]), 12) + 0.0
    array([[ 0., -1.,  0.],
           [ 1.,  0.,  0.],
           [ 0.,  0.,  1.]])
    """
    w = as_array(w, (3,), "w", "exp_so3")
    return _blockwise(_exp_so3_block, w, 1, (3, 3))


def _exp_so3_block(w, R):
    """exp_so3 of a block of rotation vectors w (n, 3), written into R (n, 3, 3)."""
    t, t_or_1 = _angle(w, "exp_so3", "w")
    sin_half = np.sin(0.5 * t)
    axis = w / t_or_1[:, None]
    _rodrigues_matrix(np.sin(t) / t_or_1, w, 2.0 * sin_half * sin_half, axis, out=R)


def _log_so3(R):
    """w = w_hat theta of already validated rotation matrices R, theta in [0, pi]."""
    return _blockwise(_log_so3_block, R, 2, (3,))


def _log_so3_block(R, w):
    """log_so3 of a block of rotation matrices R (n, 3, 3), written into w (n, 3).

    From the unit quaternion (v, q_w) = (w_hat sin(theta/2), cos(theta/2)) of R, canonical
    q_w >= 0: theta = 2 atan2(|v|, q_w) and w = w_hat theta = v theta / |v| (w = 0 at v = 0).
    Both are the same for any positive multiple of q, so the column of K = 4 q q^T it is read
    from needs no normalising.
    """
    q = _scaled_quaternions(R)  # rows (x, y, z, w)
    v, cos_half = q[:3], q[3]
    sin_half = norm(v.T)  # without squaring v: a turn by 1e-200 stays one
    theta = 2.0 * np.arctan2(sin_half, cos_half)
    theta /= np.where(sin_half == 0.0, 1.0, sin_half)
    np.multiply(v, theta, out=w.T)


def log_so3(R) -> np.ndarray:
    """The exponential coordinates w = w_hat theta of a rotation matrix: R = e^{[w]}, |w| <= pi.

    The inverse of ``exp_so3``: theta in [0, pi] is the rotation angle and w_hat the unit axis,
    read from the unit quaternion (v, q_w) = (w_hat sin(theta/2), cos(theta/2)) of R
    (``rotations.quaternion.quaternion_from_matrix``, canonical q_w >= 0) as

        theta = 2 atan2(|v|, q_w),      w = w_hat theta = v theta / |v|,

    accurate everywhere, including where the notes' section-5 formulas,
    theta = arccos((tr R - 1)/2) and w_hat = (R32 - R23, R13 - R31, R21 - R12) / (2 sin theta),
    divide 0 by 0 (``rotations.axis_angle.axis_angle_from_matrix`` takes the same route).

    Returns w = w_hat theta, *not* the unit axis w_hat (the matrix logarithm [w] = [w_hat] theta
    is in so(3), like MatrixLog3 in Modern Robotics; see modern_robotics issue #22). Use
    ``skew(log_so3(R))`` for the matrix logarithm itself.

    Singular cases: R = I gives w = 0 exactly (the axis is undefined). At theta = pi both w and -w
    describe R; the sign is that of the canonical quaternion (``quaternion_from_matrix``: at
    q_w = 0 exactly, the first non-zero of v is positive), and ``exp_so3`` of either rebuilds R.
    Near pi the axis is still determined to machine precision.

    Parameters
    ----------
    R : array_like, shape (..., 3, 3)
        Rotation matrices (checked: ``max |R^T R - I| <= 1e-6`` and det R = +1).

    Returns
    -------
    w : ndarray, shape (..., 3), with |w| <= pi (to rounding: |w| = theta |w_hat|).

    Raises
    ------
    ValueError
        For a shape other than (..., 3, 3), NaN or inf, or a matrix that is not a rotation.
    """
    return _log_so3(as_rotation_matrix(R, "log_so3"))


def exp_se3(xi) -> np.ndarray:
    """The homogeneous transform H = e^{[xi]} of a twist xi = (omega, v) (Modern Robotics order).

        [xi] = [[[omega], v], [0, 0]] in se(3),   e^{[xi]} = [[e^{[omega]}, V v], [0, 1]] in SE(3),

        V = I + ((1 - cos t) / t^2) [omega] + ((t - sin t) / t^3) [omega]^2,   t = |omega|.

    With omega = w_hat theta and v = v_hat theta this is Modern Robotics' (3.88): the translation
    is (I theta + (1 - cos theta)[w_hat] + (theta - sin theta)[w_hat]^2) v_hat. The rotation is
    ``exp_so3(omega)``. (1 - cos t)/t^2 is computed as 2 sin^2(t/2)/t^2 and (t - sin t)/t^3 from
    its Taylor series for t < 0.5, so both are exact at t = 0 and accurate for tiny t; they are
    applied as (1 - cos t)/t and (t - sin t)/t to the unit axis w/t, so that no angle, however
    large or small, overflows.

    Singular case: omega = 0 (pure translation) gives H = [[I, v], [0, 1]] exactly.

    Parameters
    ----------
    xi : array_like, shape (..., 6)
        Twists (omega_1, omega_2, omega_3, v_1, v_2, v_3).

    Returns
    -------
    H : ndarray, shape (..., 4, 4)

    Raises
    ------
    ValueError
        For a shape other than (..., 6), NaN or inf, or non-numeric input.
    """
    xi = as_array(xi, (6,), "xi", "exp_se3")
    return _blockwise(_exp_se3_block, xi, 1, (4, 4))


def _exp_se3_block(xi, H):
    """exp_se3 of a block of twists xi (n, 6), written into H (n, 4, 4).

    V v = v + B [w] v + C [w]^2 v is computed with the unit axis a = w / t as
    v + (B t) a x v + (C t^2) a x (a x v), whose coefficients B t = (1 - cos t)/t and
    C t^2 = 1 - sin t / t stay bounded at every angle (B and C themselves underflow for a huge
    t while [w]^2 v overflows).
    """
    w, v = xi[:, :3], xi[:, 3:]
    t, t_or_1 = _angle(w, "exp_se3", "xi")
    a = w / t_or_1[:, None]
    sin_over_t = np.sin(t) / t_or_1
    one_minus_cos = 2.0 * np.sin(0.5 * t) ** 2
    _rodrigues_matrix(sin_over_t, w, one_minus_cos, a, out=H[:, :3, :3])  # exp_so3
    Bt = one_minus_cos / t_or_1  # 0 at t = 0, where a = 0 too
    small = t < _SERIES_BELOW
    t2 = np.where(small, t, 0.0) ** 2  # (squaring a huge t would overflow, though unused)
    Ct2 = np.where(small, t2 * _horner(_C_SERIES, t2), 1.0 - sin_over_t)  # no cancellation
    axv = _cross(a, v)
    H[:, :3, 3] = v + Bt[:, None] * axv + Ct2[:, None] * _cross(a, axv)
    H[:, 3, :3] = 0.0
    H[:, 3, 3] = 1.0


def log_se3(H) -> np.ndarray:
    """The twist xi = (omega, v) with e^{[xi]} = H, for H = [[R, d], [0, 1]] in SE(3).

        omega = log_so3(R)   (|omega| = t <= pi),     v = V^{-1} d,

        V^{-1} = I - (1/2) [omega] + (1/t^2) (1 - (t/2) cot(t/2)) [omega]^2.

    The [omega]^2 coefficient D(t) = (1 - (t/2)cot(t/2))/t^2 tends to 1/12 at t = 0 (summed from
    its Taylor series 1/12 + t^2/720 + t^4/30240 + ... for t < 0.5) and equals 1/pi^2 at t = pi
    (cot(pi/2) = 0), so log_se3 is accurate for tiny rotations and correct at a half turn
    (Modern Robotics' form (1/t - cot(t/2)/2) for unit axes is the same coefficient).

    Singular cases: a pure translation (R = I) gives xi = (0, 0, 0, d) exactly. At t = pi the
    sign of omega is ambiguous (see ``log_so3``); v follows the omega returned, and
    ``exp_se3(log_se3(H))`` rebuilds H either way. Like ``log_so3`` it returns exponential
    coordinates (axis times angle), not a unit screw axis.

    Parameters
    ----------
    H : array_like, shape (..., 4, 4)
        Homogeneous transforms (bottom row [0, 0, 0, 1], rotation block checked).

    Returns
    -------
    xi : ndarray, shape (..., 6)

    Raises
    ------
    ValueError
        For a shape other than (..., 4, 4), NaN or inf, a bottom row other than [0, 0, 0, 1],
        or a rotation block that is not a rotation.
    """
    func = "log_se3"
    H = as_transform(H, func)
    w = _log_so3(H[..., :3, :3])
    t = norm(w)  # the angle theta, to rounding
    d = H[..., :3, 3]
    small = t < _SERIES_BELOW
    h = np.where(small, 1.0, 0.5 * t)
    D = np.where(
        small,
        _horner(_D_SERIES, t * t),
        (1.0 - h * np.cos(h) / np.sin(h)) / (4.0 * h * h),
    )
    wxd = _cross(w, d)
    v = d - 0.5 * wxd + D[..., None] * _cross(w, wxd)
    return np.concatenate((w, v), axis=-1)
