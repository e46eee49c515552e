r"""Unit quaternions (Euler parameters), stored in the notes' order (x, y, z, w), w last.

A rotation by the angle :math:`\alpha` about the unit axis :math:`\vec a = (a_x, a_y, a_z)^T`
is the unit quaternion (notes, section 6)

.. math::

    \vec q = (q_1, q_2, q_3, q_4)^T
           = (a_x \sin\tfrac{\alpha}{2},\ a_y \sin\tfrac{\alpha}{2},\ a_z \sin\tfrac{\alpha}{2},\
              \cos\tfrac{\alpha}{2})^T = (\vec v, w),
    \qquad \|\vec q\| = 1 .

We call the vector part :math:`\vec v = (x, y, z)` and the scalar part :math:`w = q_4`.

Conventions (state them whenever you compare with another library):

* **Order.** Arrays are ``(x, y, z, w)`` (scalar last, as in the notes, scipy, ROS, Eigen's
  ``coeffs()``). Every function takes ``scalar_first=True`` for ``(w, x, y, z)`` (as in
  transforms3d, pytransform3d, Eigen's constructor); then inputs *and* outputs use that order.
* **Double cover.** :math:`\vec q` and :math:`-\vec q` are the same rotation (a turn by
  :math:`\alpha` about :math:`\vec a` equals a turn by :math:`2\pi - \alpha` about
  :math:`-\vec a`). Compare quaternions up to sign. :func:`quaternion_from_matrix` returns the
  canonical one, :math:`w \ge 0`.
* **Hamilton product**, so that quaternions compose like matrices:
  :math:`R(\vec p \otimes \vec q) = R(\vec p)\, R(\vec q)`.
* **Normalisation.** Functions that read a quaternion as a rotation divide by its norm first, so
  a non-unit quaternion means the rotation of its direction, at any norm from the smallest
  subnormal to the largest float (the norm is taken after scaling by a power of two, see
  ``rotations._validation.rescaled``); the zero quaternion is no rotation and raises
  ``ValueError``.
"""

from __future__ import annotations

import numpy as np

from ._batch import _batch_shape, _blockwise, _entries
from ._validation import (
    as_array,
    as_float_array,
    as_rotation_matrix,
    direction,
    nonzero_with_squares,
    norm,
    normalized,
    unit_nonzero,
)

__all__ = [
    "quaternion_from_matrix",
    "matrix_from_quaternion",
    "quaternion_from_axis_angle",
    "axis_angle_from_quaternion",
    "quaternion_multiply",
    "quaternion_conjugate",
    "slerp",
]

_TO_XYZW = [1, 2, 3, 0]  # (w, x, y, z) -> (x, y, z, w)
_TO_WXYZ = [3, 0, 1, 2]  # (x, y, z, w) -> (w, x, y, z)


def _read(q, name: str, func: str, scalar_first: bool, check_finite: bool = True) -> np.ndarray:
    """Quaternion(s) ``q`` as a float array (..., 4) in (x, y, z, w) order."""
    a = as_array(q, (4,), name, func, check_finite)
    return a[..., _TO_XYZW] if scalar_first else a


def _write(q: np.ndarray, scalar_first: bool) -> np.ndarray:
    """Quaternion(s) in (x, y, z, w) order, returned in the order the caller asked for."""
    return q[..., _TO_WXYZ] if scalar_first else q


def _dot4(p: np.ndarray, q: np.ndarray) -> np.ndarray:
    """p . q over the last axis, summed in a fixed order (bitwise reproducible for any layout)."""
    return (p[..., 0] * q[..., 0] + p[..., 1] * q[..., 1]) + (
        p[..., 2] * q[..., 2] + p[..., 3] * q[..., 3]
    )


def _canonical_sign(q: np.ndarray) -> np.ndarray:
    r"""+1 or -1 for each quaternion, so that ``sign * q`` is the canonical representative.

    Canonical means :math:`w > 0`; when :math:`w = 0` exactly (a half turn,
    :math:`\alpha = \pi`) the first non-zero of x, y, z is made positive. This picks one of
    :math:`\pm\vec q` deterministically for every rotation.
    """
    w = q[..., 3]
    flip = w < 0.0
    half_turn = w == 0.0
    if np.any(half_turn):
        x, y, z = q[..., 0], q[..., 1], q[..., 2]
        lead = np.where(x != 0.0, x, np.where(y != 0.0, y, z))
        flip |= half_turn & (lead < 0.0)
    return np.where(flip, -1.0, 1.0)


def quaternion_from_matrix(R, scalar_first: bool = False) -> np.ndarray:
    r"""The unit quaternion of a rotation matrix :math:`{}^A_B R` (Shepperd, Markley's form).

    For the rotation :math:`\vec q = (x, y, z, w)` the symmetric matrix

    .. math::

        K = \begin{bmatrix}
            1 + r_{11} - r_{22} - r_{33} & r_{12} + r_{21} & r_{13} + r_{31} & r_{32} - r_{23} \\
            r_{12} + r_{21} & 1 - r_{11} + r_{22} - r_{33} & r_{23} + r_{32} & r_{13} - r_{31} \\
            r_{13} + r_{31} & r_{23} + r_{32} & 1 - r_{11} - r_{22} + r_{33} & r_{21} - r_{12} \\
            r_{32} - r_{23} & r_{13} - r_{31} & r_{21} - r_{12} & 1 + r_{11} + r_{22} + r_{33}
            \end{bmatrix} = 4\, \vec q\, \vec q^{\,T}

    has every column proportional to :math:`\vec q`. Its diagonal is
    :math:`4(x^2, y^2, z^2, w^2)`, which sums to 4, so the largest diagonal entry is at least 1:
    the column through it (picked per matrix: the largest of :math:`r_{11}, r_{22}, r_{33}` and
    the trace) is far from zero, and dividing it by its norm loses no precision, at any angle.

    The textbook formula :math:`w = \tfrac12\sqrt{1 + \operatorname{tr} R}`,
    :math:`\vec v = (r_{32} - r_{23}, \dots) / (4w)` is the last column alone; it divides by
    :math:`w \to 0` and loses all digits near :math:`\alpha = 180^\circ`.

    Parameters
    ----------
    R : array_like, shape (..., 3, 3)
        Rotation matrices (checked: :math:`\max|R^T R - I| \le 10^{-6}` and det = +1). Slightly
        non-orthogonal input (rounding noise) gives the quaternion of the nearby rotation.
    scalar_first : bool
        Return (w, x, y, z) instead of (x, y, z, w).

    Returns
    -------
    ndarray, shape (..., 4)
        Unit quaternions, canonical: :math:`w \ge 0`, and at :math:`w = 0` exactly (half
        turns) the first non-zero of x, y, z is positive.

    Examples
    --------
    >>> quaternion_from_matrix([[0, -1, 0], [1, 0, 0], [0, 0, 1]])  # quarter turn about z
    array([0.        , 0.        , 0.70710678, 0.70710678])
    >>> quaternion_from_matrix(np.diag([-1, 1, -1]))  # half turn about y: w = 0, y > 0
    array([0., 1., 0., 0.])
    """
    R = as_rotation_matrix(R, "quaternion_from_matrix")
    return _write(_quaternion_from_checked_matrix(R), scalar_first)


def _quaternion_from_checked_matrix(R: np.ndarray) -> np.ndarray:
    """:func:`quaternion_from_matrix` (x, y, z, w) of an already validated float array R."""
    return _blockwise(_quaternion_from_matrix_block, R, 2, (4,))


def _quaternion_from_matrix_block(R: np.ndarray, q: np.ndarray) -> None:
    """Shepperd/Markley for a block of matrices R (n, 3, 3), written into q (n, 4)."""
    scaled = _scaled_quaternions(R)  # rows (x, y, z, w)
    np.multiply(scaled, 1.0 / np.sqrt(_dot4(scaled.T, scaled.T)), out=q.T)


def _scaled_quaternions(R: np.ndarray) -> np.ndarray:
    """The column of K = 4 q q^T through its largest diagonal entry, for a block of matrices R
    (n, 3, 3), with the canonical sign, as rows (x, y, z, w) of shape (4, n): 4 |q_k| times the
    canonical unit quaternion q of R (q_k its largest component, |q_k| >= 1/2)."""
    (r00, r01, r02), (r10, r11, r12), (r20, r21, r22) = _entries(R)
    trace = r00 + r11 + r22
    # the ten distinct entries of K = 4 q q^T
    k00 = 1.0 + 2.0 * r00 - trace
    k11 = 1.0 + 2.0 * r11 - trace
    k22 = 1.0 + 2.0 * r22 - trace
    k33 = 1.0 + trace
    k01, k02, k12 = r01 + r10, r02 + r20, r12 + r21
    k03, k13, k23 = r21 - r12, r02 - r20, r10 - r01
    K = np.array(
        [[k00, k01, k02, k03], [k01, k11, k12, k13], [k02, k12, k22, k23], [k03, k13, k23, k33]]
    )  # K[i, j, m]: entry (i, j) of K for matrix m
    # per matrix m, the column of K through its largest diagonal entry (the first on a tie)
    q, largest = K[:, 0], K[0, 0]
    for j in (1, 2, 3):
        q = np.where(K[j, j] > largest, K[:, j], q)
        largest = np.maximum(largest, K[j, j])
    q *= _canonical_sign(q.T)
    return q


def matrix_from_quaternion(q, scalar_first: bool = False) -> np.ndarray:
    r"""The rotation matrix of a quaternion :math:`\vec q = (x, y, z, w)`.

    For a unit quaternion

    .. math::

        R(\vec q) = \begin{bmatrix}
            1 - 2(y^2 + z^2) & 2(xy - zw) & 2(xz + yw) \\
            2(xy + zw) & 1 - 2(x^2 + z^2) & 2(yz - xw) \\
            2(xz - yw) & 2(yz + xw) & 1 - 2(x^2 + y^2)
            \end{bmatrix},

    i.e. :math:`R = I + 2w[\vec v] + 2[\vec v]^2` with :math:`[\cdot]` the skew-symmetric
    (cross-product) matrix. A non-unit quaternion is normalised first: the factor 2 becomes
    :math:`s = 2/\|\vec q\|^2`, which is exact without a square root. Any non-zero norm
    works, from the smallest subnormal number to the largest float: where its squares would
    overflow or underflow, :math:`\vec q` is first scaled by a power of two (exactly; see
    ``rotations._validation.rescaled``). :math:`\vec q` and :math:`-\vec q` give the same
    matrix.

    Parameters
    ----------
    q : array_like, shape (..., 4)
        Quaternions, any non-zero norm.
    scalar_first : bool
        Read ``q`` as (w, x, y, z).

    Returns
    -------
    ndarray, shape (..., 3, 3)

    Raises
    ------
    ValueError
        For a zero quaternion, which is no rotation, or NaN or inf.

    Examples
    --------
    >>> matrix_from_quaternion([0, 0, 1, 1])  # (0, 0, sin 45, cos 45), up to scale
    array([[ 0., -1.,  0.],
           [ 1.,  0.,  0.],
           [ 0.,  0.,  1.]])
    >>> matrix_from_quaternion([1, 0, 0, 0], scalar_first=True)  # w = 1: the identity
    array([[1., 0., 0.],
           [0., 1., 0.],
           [0., 0., 1.]])
    """
    q = _read(q, "q", "matrix_from_quaternion", scalar_first)
    return _blockwise(_matrix_from_quaternion_block, q, 1, (3, 3))


def _matrix_from_quaternion_block(q: np.ndarray, R: np.ndarray) -> None:
    """R(q / |q|) for a block of quaternions q (n, 4), written into R (n, 3, 3)."""
    q, n2 = nonzero_with_squares(q, "q", "matrix_from_quaternion", "rotation quaternion")
    s = 2.0 / n2
    x, y, z, w = q[:, 0], q[:, 1], q[:, 2], q[:, 3]
    sx, sy, sz = s * x, s * y, s * z
    xx, yy, zz = x * sx, y * sy, z * sz  # s x^2, s y^2, s z^2
    xy, xz, yz = x * sy, x * sz, y * sz  # s xy, s xz, s yz
    wx, wy, wz = w * sx, w * sy, w * sz  # s wx, s wy, s wz
    # each entry written straight into its place in R
    np.subtract(1.0, yy + zz, out=R[:, 0, 0])
    np.subtract(xy, wz, out=R[:, 0, 1])
    np.add(xz, wy, out=R[:, 0, 2])
    np.add(xy, wz, out=R[:, 1, 0])
    np.subtract(1.0, xx + zz, out=R[:, 1, 1])
    np.subtract(yz, wx, out=R[:, 1, 2])
    np.subtract(xz, wy, out=R[:, 2, 0])
    np.add(yz, wx, out=R[:, 2, 1])
    np.subtract(1.0, xx + yy, out=R[:, 2, 2])


def quaternion_from_axis_angle(axis, angle, scalar_first: bool = False) -> np.ndarray:
    r"""The quaternion of the rotation by ``angle`` :math:`\alpha` about ``axis`` :math:`\vec a`.

    .. math::  \vec q = (\vec a \sin\tfrac{\alpha}{2},\ \cos\tfrac{\alpha}{2})
               \qquad (\vec a \text{ normalised first})

    This is the notes' formula as it stands, so it is not canonicalised: for
    :math:`\pi < \alpha < 3\pi` it gives :math:`w < 0`, the other of the two quaternions
    :math:`\pm\vec q` of that rotation. Every angle is valid, including 0 (the identity
    (0, 0, 0, 1) for any axis).

    Parameters
    ----------
    axis : array_like, shape (..., 3)
        Rotation axis; normalised here (any non-zero length).
    angle : float or array_like
        Angle(s) in radians, broadcast against ``axis[..., 0]``: an axis (3,) with angles (5,)
        gives (5, 4); axes (5, 3) with one angle give (5, 4).
    scalar_first : bool
        Return (w, x, y, z).

    Returns
    -------
    ndarray, shape ``broadcast(axis.shape[:-1], angle.shape) + (4,)``

    Raises
    ------
    ValueError
        For a zero axis (no direction to turn about).

    Examples
    --------
    >>> quaternion_from_axis_angle([0, 0, 2], np.pi)  # half turn about z
    array([0.000000e+00, 0.000000e+00, 1.000000e+00, 6.123234e-17])
    """
    func = "quaternion_from_axis_angle"
    a = normalized(axis, 3, "axis", func, "rotation axis")
    half = 0.5 * as_float_array(angle, "angle", func)
    shape = _batch_shape(func, axis=a.shape[:-1], angle=half.shape)
    q = np.empty(shape + (4,))
    q[..., :3] = a * np.sin(half)[..., None]
    q[..., 3] = np.cos(half)
    return _write(q, scalar_first)


def axis_angle_from_quaternion(q, scalar_first: bool = False):
    r"""The (unit axis, angle) of a quaternion, with the angle in :math:`[0, \pi]`.

    With :math:`\vec q = (\vec v, w)` turned to :math:`w \ge 0` (replace :math:`\vec q` by
    :math:`-\vec q`, the same rotation, when :math:`w < 0`):

    .. math::  \alpha = 2 \operatorname{atan2}(\|\vec v\|, w), \qquad
               \vec a = \vec v / \|\vec v\| .

    ``atan2`` of the pair :math:`(\|\vec v\|, w) \propto (\sin\frac\alpha2, \cos\frac\alpha2)`
    is accurate at every angle, unlike :math:`2\arccos w`, which loses half the digits near
    :math:`\alpha = 0` (where :math:`\arccos` is flat). Neither needs :math:`\|\vec q\| = 1`;
    a non-unit quaternion means the rotation of its direction.

    Singular cases:

    * :math:`\alpha = 0` (:math:`\vec v = 0`): every axis is right. We return the documented
      choice :math:`\vec a = (1, 0, 0)` with :math:`\alpha = 0`. For tiny non-zero angles the
      axis is :math:`\vec v/\|\vec v\|`, correct, but as ill-determined as the rotation is
      close to the identity; compare :math:`\alpha\,\vec a` there.
    * :math:`\alpha = \pi` (:math:`w = 0`): :math:`\vec a` and :math:`-\vec a` are both
      right; we return :math:`\vec v/\|\vec v\|` as given.

    Parameters
    ----------
    q : array_like, shape (..., 4)
        Quaternions, any non-zero norm.
    scalar_first : bool
        Read ``q`` as (w, x, y, z).

    Returns
    -------
    axis : ndarray, shape (..., 3)
        Unit axes.
    angle : ndarray, shape (...)
        Angles in :math:`[0, \pi]` (a numpy float64 for one quaternion).

    Examples
    --------
    >>> axis, angle = axis_angle_from_quaternion([0, 0, -1, -1])  # w < 0: same as (0, 0, 1, 1)
    >>> print(axis, angle / np.pi)
    [0. 0. 1.] 0.5
    >>> axis_angle_from_quaternion([0, 0, 0, 1])  # identity: the documented axis (1, 0, 0)
    (array([1., 0., 0.]), np.float64(0.0))
    """
    func = "axis_angle_from_quaternion"
    q = _read(q, "q", func, scalar_first)
    # subnormal or huge: scaled by a power of two, the same rotation
    q, _ = nonzero_with_squares(q, "q", func, "rotation quaternion")
    sign = np.where(q[..., 3] < 0.0, -1.0, 1.0)
    v = q[..., :3] * sign[..., None]
    w = q[..., 3] * sign
    norm_v = norm(v)  # without squaring v: q = (1e-200, 0, 0, 1) is a turn by 2e-200
    angle = 2.0 * np.arctan2(norm_v, w)
    axis = direction(v) + 0.0  # + 0.0 turns -0.0 into 0.0
    axis[norm_v == 0.0] = (1.0, 0.0, 0.0)  # the identity: the documented axis
    return axis, angle


def quaternion_multiply(p, q, scalar_first: bool = False) -> np.ndarray:
    r"""The Hamilton product :math:`\vec p \otimes \vec q`: first rotate by q, then by p.

    With :math:`\vec p = (\vec u, p_w)` and :math:`\vec q = (\vec v, q_w)`:

    .. math::  \vec p \otimes \vec q = (p_w \vec v + q_w \vec u + \vec u \times \vec v,\
               p_w q_w - \vec u \cdot \vec v),

    which is the quaternion of the matrix product: :math:`R(\vec p \otimes \vec q) =
    R(\vec p)\,R(\vec q)`. So :math:`{}^A_C \vec q = {}^A_B \vec q \otimes {}^B_C \vec q`, in
    the same order as :math:`{}^A_C R = {}^A_B R\, {}^B_C R`. The product is not commutative
    (the cross product changes sign). It is bilinear, so it is not normalised: the norms multiply.

    Parameters
    ----------
    p, q : array_like, shape (..., 4)
        Quaternions; the batch dimensions broadcast (one p times many q, etc.).
    scalar_first : bool
        Read and return (w, x, y, z).

    Returns
    -------
    ndarray, shape ``broadcast(p.shape, q.shape)``

    Examples
    --------
    >>> i, j = [1, 0, 0, 0], [0, 1, 0, 0]
    >>> quaternion_multiply(i, j), quaternion_multiply(j, i)  # ij = k, ji = -k
    (array([0., 0., 1., 0.]), array([ 0.,  0., -1.,  0.]))
    """
    func = "quaternion_multiply"
    p = _read(p, "p", func, scalar_first)
    q = _read(q, "q", func, scalar_first)
    px, py, pz, pw = p[..., 0], p[..., 1], p[..., 2], p[..., 3]
    qx, qy, qz, qw = q[..., 0], q[..., 1], q[..., 2], q[..., 3]
    out = np.empty(_batch_shape(func, p=p.shape[:-1], q=q.shape[:-1]) + (4,))
    out[..., 0] = pw * qx + px * qw + (py * qz - pz * qy)
    out[..., 1] = pw * qy + py * qw + (pz * qx - px * qz)
    out[..., 2] = pw * qz + pz * qw + (px * qy - py * qx)
    out[..., 3] = pw * qw - (px * qx + py * qy + pz * qz)
    return _write(out, scalar_first)


def quaternion_conjugate(q, scalar_first: bool = False) -> np.ndarray:
    r"""The conjugate :math:`\vec q^{\,*} = (-\vec v, w)` of :math:`\vec q = (\vec v, w)`.

    For a unit quaternion it is the inverse rotation, :math:`R(\vec q^{\,*}) = R(\vec q)^T`, and
    :math:`\vec q \otimes \vec q^{\,*} = (0, 0, 0, 1)`. (For a general quaternion the inverse is
    :math:`\vec q^{\,*}/\|\vec q\|^2`.) No normalisation; the zero quaternion is allowed here.

    Parameters
    ----------
    q : array_like, shape (..., 4)
    scalar_first : bool
        Read and return (w, x, y, z).

    Returns
    -------
    ndarray, shape (..., 4)
    """
    q = _read(q, "q", "quaternion_conjugate", scalar_first)
    out = q.copy()
    out[..., :3] *= -1.0
    return _write(out, scalar_first)


def slerp(q0, q1, t, scalar_first: bool = False) -> np.ndarray:
    r"""Spherical linear interpolation from ``q0`` (t = 0) to ``q1`` (t = 1), the short way.

    With unit :math:`\vec q_0, \vec q_1` and :math:`\Omega` the angle between them as
    4-vectors (half the rotation angle from one orientation to the other):

    .. math::  \operatorname{slerp}(\vec q_0, \vec q_1; t)
               = \frac{\sin((1-t)\Omega)}{\sin\Omega}\,\vec q_0
               + \frac{\sin(t\Omega)}{\sin\Omega}\,\vec q_1 .

    It turns at constant angular velocity about one fixed axis. Details that matter:

    * **Shortest path.** :math:`\vec q_1` and :math:`-\vec q_1` are the same orientation but the
      arcs to them differ; when :math:`\vec q_0 \cdot \vec q_1 < 0` we use :math:`-\vec q_1`,
      so :math:`\Omega \le \pi/2` and the rotation turns by at most :math:`180^\circ`.
    * **Accurate angle.** :math:`\Omega = 2\operatorname{atan2}(\|\vec q_0 - \vec q_1\|,
      \|\vec q_0 + \vec q_1\|)`, accurate also when :math:`\Omega` is tiny (unlike
      :math:`\arccos(\vec q_0\cdot\vec q_1)`).
    * **q0 close to q1.** The weights are written with
      :math:`\operatorname{sinc} x = \sin x / x` as
      :math:`(1-t)\operatorname{sinc}((1-t)\Omega)/\operatorname{sinc}\Omega` and
      :math:`t\operatorname{sinc}(t\Omega)/\operatorname{sinc}\Omega`: no 0/0, and as
      :math:`\Omega \to 0` they become :math:`1-t` and :math:`t`, i.e. the normalised linear
      interpolation (nlerp) is the built-in limit, reached continuously without a threshold.
    * The inputs are normalised first and so is the result (rounding only).
      ``t`` outside [0, 1] extrapolates along the same great circle.

    Parameters
    ----------
    q0, q1 : array_like, shape (..., 4)
        Non-zero quaternions.
    t : float or array_like
        Interpolation parameter(s).
    scalar_first : bool
        Read and return (w, x, y, z).

    Returns
    -------
    ndarray, shape ``broadcast(q0.shape[:-1], q1.shape[:-1], np.shape(t)) + (4,)``
        For example q0, q1 of shape (4,) and t of shape (10,) give (10, 4), one orientation per
        t; batches (5, 4) with a scalar t give (5, 4).

    Examples
    --------
    >>> slerp([0, 0, 0, 1], [0, 0, 1, 0], 0.5)  # half way to a half turn: a quarter turn
    array([0.        , 0.        , 0.70710678, 0.70710678])
    >>> slerp([0, 0, 0, 1], [0, 0, 1, 0], [0, 1]).shape
    (2, 4)
    """
    func = "slerp"
    q0 = _read(q0, "q0", func, scalar_first)
    q1 = _read(q1, "q1", func, scalar_first)
    q0 = unit_nonzero(q0, "q0", func, "rotation quaternion")
    q1 = unit_nonzero(q1, "q1", func, "rotation quaternion")
    t = as_float_array(t, "t", func)
    _batch_shape(func, q0=q0.shape[:-1], q1=q1.shape[:-1], t=t.shape)
    t = t[..., None]
    q1 = q1 * np.where(_dot4(q0, q1) < 0.0, -1.0, 1.0)[..., None]
    omega = (
        2.0
        * np.arctan2(np.linalg.norm(q0 - q1, axis=-1), np.linalg.norm(q0 + q1, axis=-1))[..., None]
    )

    def sinc(x):
        return np.sinc(x / np.pi)

    denominator = sinc(omega)
    a = (1.0 - t) * sinc((1.0 - t) * omega) / denominator
    b = t * sinc(t * omega) / denominator
    out = a * q0 + b * q1
    out /= np.linalg.norm(out, axis=-1, keepdims=True)
    return _write(out, scalar_first)
