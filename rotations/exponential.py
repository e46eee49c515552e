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

from . import _compiled
from . import axis_angle as _axis_angle
from ._batch import _blockwise
from ._validation import SQUARED_NORM_RANGE, as_array, as_transform, norm
from .quaternion import _QUATERNION_BLOCK, _matrix_from_rows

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
    1 / 12, 1 / 720, 1 / 30240, 1 / 1209600, 1 / 47900160,
    691 / 1307674368000, 1 / 74724249600, 3617 / 10670622842880000,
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


class _AngleOverflow(ArithmeticError):
    """|w| is larger than the largest float (1.8e308): no angle, no rotation."""


def _too_large(func: str, name: str) -> ValueError:
    return ValueError(
        f"{func}: {name} has a rotation vector whose norm (the angle) exceeds the largest "
        "float, 1.8e308; expected |omega| at most that (the rotation of such an angle is "
        "undetermined: one unit in its last digit is many turns)"
    )


def _angle(w, squares):
    """t = |w| for the rows w (3, n) of a block, given their squares (3, n), and whether every
    t > 0: the plain sqrt(w . w) where the squares are safe, else the norm of w rescaled by a
    power of two (exact), so that |w| = 1e-300 or 1e300 is no 0 or inf."""
    n2 = np.add.reduce(squares, axis=0)
    low, high = SQUARED_NORM_RANGE
    if n2.size and not (low <= n2.min() and n2.max() <= high):  # zero rows land here too
        with np.errstate(over="ignore"):
            t = norm(w.T)
        if not np.all(np.isfinite(t)):
            raise _AngleOverflow
        return t, bool(np.all(t > 0.0))
    return np.sqrt(n2, out=n2), True


def _rotation_into(R, w):
    """Write e^[w] for a block w (n, 3) into R (n, 3, 3) (a view is fine); return t, k, tau.

    e^[w] is the rotation by t = |w| about w/t, whose unit quaternion is
    (sin(t/2) w/t, cos(t/2)). With tau = tan(t/4), sin(t/2) = 2 tau/(1 + tau^2) and
    cos(t/2) = (1 - tau^2)/(1 + tau^2), so that quaternion is (k w, 1 - tau^2) / (1 + tau^2)
    with k = 2 tau / t (k = 1/2 at t = 0, its limit). The matrix of a quaternion does not depend
    on its scale, so R is the matrix of (k w, 1 - tau^2), normalised by its computed norm
    (which keeps R orthogonal to rounding), with no sine or cosine (numpy's float64 sin and cos
    are not vectorised, its tan is: three times faster). |k w| = 2 |tau| and |tau| < 1e17 for
    any float t, so no angle, 1e-300 or 1e300, overflows or loses digits. This is
    Rodrigues' formula of exp_so3: 2 cos(t/2) sin(t/2)/t = sin t / t, 2 sin^2(t/2)/t^2 =
    (1 - cos t)/t^2.
    """
    n = w.shape[0]
    if _compiled.kernels is not None:  # R bit for bit as exp_so3 computes it
        rotation = np.empty((n, 3, 3))
        t, tau = _exp_so3_compiled(np.ascontiguousarray(w), rotation)
        R[...] = rotation
        return t, np.divide(tau + tau, t, out=np.full(n, 0.5), where=t != 0.0), tau
    w = np.ascontiguousarray(w.T)  # rows w_1, w_2, w_3: contiguous memory for what follows
    with np.errstate(over="ignore"):  # squares of huge components: _angle takes the safe path
        t, positive = _angle(w, w * w)
    tau = np.tan(0.25 * t)
    if positive:
        k = np.divide(tau + tau, t)
    else:
        k = np.divide(tau + tau, t, out=np.full(n, 0.5), where=t != 0.0)
    q = np.empty((4, n))  # rows x, y, z, w of the quaternion (k w, 1 - tau^2)
    np.multiply(w, k, out=q[:3])
    np.multiply(tau, tau, out=q[3])
    np.subtract(1.0, q[3], out=q[3])
    _matrix_from_rows(q, R, check=False)  # |q|^2 = (1 + tau^2)^2, tau finite
    return t, k, tau


def _exp_so3_compiled(w, R):
    """The compiled twin of ``_rotation_into`` (rotations/_kernels.c, the same formulas): e^[w]
    for a C-contiguous block w (n, 3) into R (n, 3, 3); returns t = |w| and tau = tan(t/4).

    Two compiled loops around numpy's tan, which is vectorised (SIMD) and several times faster
    than the C library's: t at any scale (as ``_angle``), then R from w, t and tau."""
    kernels = _compiled.kernels
    t = np.empty(w.shape[0])
    if kernels.angles(w, t)[0] != _compiled.DONE:
        raise _AngleOverflow
    tau = np.tan(np.multiply(t, 0.25))
    kernels.exp_so3(w, t, tau, R)
    return t, tau


def exp_so3(w) -> np.ndarray:
    """The rotation matrix R = e^{[w]} of the exponential coordinates w = w_hat theta.

    Rodrigues' formula (the notes' section 8: Rot(w_hat, theta) = e^{[w_hat] theta}), with
    t = |w| = theta:

        R = I + (sin t / t) [w] + ((1 - cos t) / t^2) [w]^2
          = I + sin(theta) [w_hat] + (1 - cos theta) [w_hat]^2.

    The coefficients are computed without cancellation, through the quaternion
    (k w, 1 - tau^2) with tau = tan(t/4) and k = 2 tau / t (1/2 at t = 0), which is the unit
    quaternion (sin(t/2) w/t, cos(t/2)) times 1 + tau^2 (see ``_rotation_into``): exact at
    w = 0 (R = I), relatively accurate for |w| ~ 1e-12 (the off-diagonal entries of R carry w
    to the last digit, so log_so3 gets it back) and near t = pi. t = |w| is taken without
    overflow or underflow (|w| from 1e-300 to 1e300 and beyond). Any angle is accepted
    (|w| > pi wraps around); R is a rotation to rounding error.

    Where ``rotations/_kernels.c`` is compiled, C loops compute the same formula around numpy's
    tan (``_exp_so3_compiled``; ``rotations/_compiled.py`` says which kernels run).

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
        For a shape other than (..., 3), NaN or inf, or non-numeric input.

    Examples
    --------
    >>> np.round(exp_so3([0, 0, np.pi / 2]), 12) + 0.0
    array([[ 0., -1.,  0.],
           [ 1.,  0.,  0.],
           [ 0.,  0.,  1.]])
    """
    w = as_array(w, (3,), "w", "exp_so3")
    try:
        if _compiled.kernels is not None:  # the same formula, compiled (rotations/_compiled.py)
            return _blockwise(_exp_so3_compiled, np.ascontiguousarray(w), 1, (3, 3))
        return _blockwise(_exp_so3_block, w, 1, (3, 3), block=_QUATERNION_BLOCK)
    except _AngleOverflow:
        raise _too_large("exp_so3", "w") from None


def _exp_so3_block(w, R):
    """Kernel of exp_so3 for a block w (n, 3), written into R (n, 3, 3)."""
    _rotation_into(R, w)


def _log_so3(R, func):
    """(w, theta) of rotation matrices R (validated there): w = axis * theta, theta in [0, pi]."""
    try:
        axis, angle = _axis_angle.axis_angle_from_matrix(R)
    except ValueError as exc:  # name the function the user called
        raise ValueError(str(exc).replace("axis_angle_from_matrix", func, 1)) from None
    return axis * angle[..., None], angle


def log_so3(R) -> np.ndarray:
    """The exponential coordinates w = w_hat theta of a rotation matrix: R = e^{[w]}, |w| <= pi.

    The inverse of ``exp_so3``: theta in [0, pi] is the rotation angle and w_hat the unit axis,
    computed by ``rotations.axis_angle.axis_angle_from_matrix`` (accurate everywhere, including
    where the notes' section-5 formulas, theta = arccos((tr R - 1)/2) and
    w_hat = (R32 - R23, R13 - R31, R21 - R12) / (2 sin theta), divide 0 by 0).

    Returns w = w_hat theta, *not* the unit axis w_hat (the matrix logarithm [w] = [w_hat] theta
    is in so(3), like MatrixLog3 in Modern Robotics; see modern_robotics issue #22). Use
    ``skew(log_so3(R))`` for the matrix logarithm itself.

    Singular cases: R = I gives w = 0 exactly (the axis is undefined). At theta = pi both w and -w
    describe R; ``axis_angle_from_matrix`` returns one of them (the sign rule is in its
    docstring), and ``exp_so3`` of either rebuilds R. Near pi the axis is still determined to
    machine precision.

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
    return _log_so3(R, "log_so3")[0]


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
    try:
        return _blockwise(_exp_se3_block, xi, 1, (4, 4), block=_QUATERNION_BLOCK)
    except _AngleOverflow:
        raise _too_large("exp_se3", "xi") from None


def _exp_se3_block(xi, H):
    """Kernel of exp_se3 for a block xi (n, 6), written into H (n, 4, 4).

    V v = v + B [w] v + C [w]^2 v is computed with the unit axis a = w / t, as
    v + (B t) a x v + (C t^2) a x (a x v), whose coefficients B t = (1 - cos t)/t
    = 2 sin^2(t/2)/t and C t^2 = 1 - sin t / t stay bounded at every angle (B and C themselves
    underflow for huge t while [w]^2 v overflows).
    """
    w, v = xi[:, :3], xi[:, 3:]
    t, k, tau = _rotation_into(H[:, :3, :3], w)
    c = 1.0 / (1.0 + tau * tau)
    g = k * c  # sin(t/2) / t
    sin_half, cos_half = (tau + tau) * c, (1.0 - tau * tau) * c
    small = t < _SERIES_BELOW
    # C t^2 = 1 - sin t / t = 1 - 2 g cos(t/2), from its Taylor series where that cancels
    t_small = np.where(small, t, 0.0)  # (squaring a huge t would overflow, though unused)
    t2 = t_small * t_small
    Ct2 = np.where(small, t2 * _horner(_C_SERIES, t2), 1.0 - 2.0 * g * cos_half)
    Bt = 2.0 * g * sin_half  # (1 - cos t)/t = 2 sin^2(t/2)/t
    a = w / np.where(t == 0.0, 1.0, t)[:, None]  # unit axis (0 at t = 0, where Bt = Ct2 = 0)
    axv = _cross(a, v)
    H[:, :3, 3] = v + Bt[:, None] * axv + Ct2[:, None] * _cross(a, axv)  # V v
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
    w, t = _log_so3(H[..., :3, :3], func)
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

