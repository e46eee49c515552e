r"""Angle-axis representation: a unit axis :math:`\vec a` and an angle :math:`\alpha` about it.

Attach :math:`\vec a` to the object and turn it by :math:`\alpha` (right-hand rule) about it
(notes, section 5). Every rotation has this form (Euler's rotation theorem), and

* :math:`(\vec a, \alpha)`, :math:`(-\vec a, -\alpha)` and :math:`(\vec a, \alpha + 2\pi k)` are
  the same rotation; we return :math:`\alpha \in [0, \pi]`, which leaves
* two singular cases: at :math:`\alpha = 0` every axis is right, at :math:`\alpha = \pi` both
  :math:`\vec a` and :math:`-\vec a` are.

Errata to the notes' extraction formula
---------------------------------------
The notes give

.. math::  \alpha = \arccos\frac{r_{11} + r_{22} + r_{33} - 1}{2}, \qquad
           \vec a = \frac{1}{2\sin\alpha}
           \begin{bmatrix} r_{32} - r_{23} \\ r_{13} - r_{31} \\ r_{21} - r_{12} \end{bmatrix},

and say it is undefined at :math:`\alpha = 0, 180^\circ`. It is worse than undefined *near*
them: :math:`\arccos` has infinite slope at :math:`\pm 1`, so a rounding error
:math:`\varepsilon` in the trace becomes an angle error :math:`\sim\sqrt{\varepsilon}` (1e-8
instead of 1e-16), and near :math:`180^\circ` both :math:`r_{32} - r_{23}` and
:math:`\sin\alpha` tend to 0, so the axis is a ratio of two rounding errors (libraries that use
it lose up to 0.2 rad of axis there). :func:`axis_angle_from_matrix` goes through the quaternion
instead (see there), and is exact to rounding at every angle.
"""

from __future__ import annotations

import numpy as np

from ._batch import _batch_shape
from ._validation import as_float_array, as_rotation_matrix, normalized
from .quaternion import _quaternion_from_checked_matrix, axis_angle_from_quaternion

__all__ = ["matrix_from_axis_angle", "axis_angle_from_matrix"]


def matrix_from_axis_angle(axis, angle) -> np.ndarray:
    r"""The rotation matrix :math:`R(\vec a, \alpha)` (Rodrigues' rotation formula, matrix form).

    .. math::  R = I + \sin\alpha\, [\vec a] + (1 - \cos\alpha)\, [\vec a]^2, \qquad
               [\vec a] = \begin{bmatrix} 0 & -a_z & a_y \\ a_z & 0 & -a_x \\
               -a_y & a_x & 0 \end{bmatrix},

    with :math:`[\vec a]^2 = \vec a \vec a^T - I` for a unit axis. Written out,
    :math:`r_{11} = 1 - (1 - \cos\alpha)(a_y^2 + a_z^2)`,
    :math:`r_{12} = (1 - \cos\alpha) a_x a_y - a_z \sin\alpha`, and so on.

    Stable coefficient: :math:`1 - \cos\alpha` is computed as :math:`2\sin^2(\alpha/2)`, which
    keeps full relative precision for small :math:`\alpha` (the subtraction leaves none below
    :math:`\alpha \approx 10^{-8}`). So the second-order part of R, e.g. the symmetric
    off-diagonal :math:`(r_{12} + r_{21})/2 = (1 - \cos\alpha) a_x a_y`, carries an error of
    about :math:`10^{-16}\alpha` (the rounding of the entries) instead of :math:`10^{-16}`.
    Any angle is valid (:math:`\alpha = 0` gives :math:`I` for every axis); R is
    :math:`e^{[\vec a]\alpha}` (see ``rotations.exponential``).

    Parameters
    ----------
    axis : array_like, shape (..., 3)
        Rotation axis; normalised here (any non-zero length).
    angle : float or array_like
        Angle(s) in radians, broadcast against ``axis[..., 0]``.

    Returns
    -------
    ndarray, shape ``broadcast(axis.shape[:-1], angle.shape) + (3, 3)``

    Raises
    ------
    ValueError
        For a zero axis.

    Examples
    --------
    >>> R = matrix_from_axis_angle([1, 1, 1], 2 * np.pi / 3)  # cycles x -> y -> z -> x
    >>> bool(np.allclose(R, [[0, 0, 1], [1, 0, 0], [0, 1, 0]], rtol=0, atol=1e-15))
    True
    """
    func = "matrix_from_axis_angle"
    a = normalized(axis, 3, "axis", func, "rotation axis")
    alpha = as_float_array(angle, "angle", func)
    _batch_shape(func, axis=a.shape[:-1], angle=alpha.shape)
    # 1 - cos(alpha) as 2 sin^2(alpha/2): no cancellation for small angles
    return _rodrigues_matrix(np.sin(alpha), a, 2.0 * np.sin(0.5 * alpha) ** 2, a)


def _rodrigues_matrix(s, v, c, a, out=None) -> np.ndarray:
    r""":math:`R = I + s\,[\vec v] + c\,[\vec a]^2`, entry by entry, for broadcastable batches.

    Rodrigues' formula :math:`R = I + \sin\alpha\,[\vec a] + (1 - \cos\alpha)[\vec a]^2`
    with its first-order part :math:`s\,\vec v = \sin\alpha\,\vec a` and
    :math:`c = 1 - \cos\alpha` given by the caller, each in the form that is accurate for its
    input (``exp_so3`` passes :math:`s = \sin t / t` and :math:`\vec v = \vec w`); ``s`` and
    ``c`` have the batch shape (or broadcast to it). ``a`` is a unit axis, so
    :math:`[\vec a]^2 = \vec a \vec a^T - I`; where :math:`c = 0` it may be anything finite
    (the zero vector at :math:`\alpha = 0`). Each entry is written straight into its place in
    ``out`` (made if not given).
    """
    vx, vy, vz = s * v[..., 0], s * v[..., 1], s * v[..., 2]
    ax, ay, az = a[..., 0], a[..., 1], a[..., 2]
    cx, cy, cz = c * ax, c * ay, c * az
    xx, yy, zz = cx * ax, cy * ay, cz * az  # c a_x^2, c a_y^2, c a_z^2
    xy, xz, yz = cx * ay, cx * az, cy * az  # c a_x a_y, c a_x a_z, c a_y a_z
    if out is None:
        out = np.empty(np.broadcast_shapes(vx.shape, xx.shape) + (3, 3))
    np.subtract(1.0, yy + zz, out=out[..., 0, 0])
    np.subtract(xy, vz, out=out[..., 0, 1])
    np.add(xz, vy, out=out[..., 0, 2])
    np.add(xy, vz, out=out[..., 1, 0])
    np.subtract(1.0, xx + zz, out=out[..., 1, 1])
    np.subtract(yz, vx, out=out[..., 1, 2])
    np.subtract(xz, vy, out=out[..., 2, 0])
    np.add(yz, vx, out=out[..., 2, 1])
    np.subtract(1.0, xx + yy, out=out[..., 2, 2])
    return out


def axis_angle_from_matrix(R):
    r"""The (unit axis, angle) of a rotation matrix, with the angle in :math:`[0, \pi]`.

    Computed through the unit quaternion :math:`\vec q = (\vec v, w) =
    (\vec a\sin\frac\alpha2, \cos\frac\alpha2)`, which
    :func:`~rotations.quaternion.quaternion_from_matrix` gets from R without loss of
    precision (Shepperd/Markley, canonical :math:`w \ge 0`), and then

    .. math::  \alpha = 2\operatorname{atan2}(\|\vec v\|, w), \qquad \vec a = \vec v/\|\vec v\|.

    Why this works where the notes' :math:`\arccos` / :math:`2\sin\alpha` formula (see the
    module's errata) breaks: near :math:`180^\circ` the quaternion is read from the column of
    :math:`K = 4\vec q\vec q^T` with the largest diagonal entry, i.e. from the large entries
    :math:`1 + 2r_{ii} - \operatorname{tr}R` and :math:`r_{ij} + r_{ji}` of R, not from the
    vanishing :math:`r_{ij} - r_{ji}`; and ``atan2`` of the pair
    :math:`(\sin\frac\alpha2, \cos\frac\alpha2)` is well conditioned at every angle, where
    :math:`\arccos` is not near 0 and :math:`\pi`. The angle is exact to a few ulps
    everywhere, and so is the axis except where it is inherently ill-determined (close to the
    identity its error is about :math:`10^{-16}/\alpha`, so :math:`\alpha\vec a` is accurate).

    Singular cases: :math:`\alpha = 0` returns the axis (1, 0, 0), documented (any axis is
    right); :math:`\alpha = \pi` returns one of :math:`\pm\vec a` (both are right): the
    one whose first non-zero component is positive when the quaternion's w comes out exactly 0,
    otherwise the sign the (tiny, positive) w of the rounded matrix implies.

    Parameters
    ----------
    R : array_like, shape (..., 3, 3)
        Rotation matrices (checked: orthogonal to 1e-6, det = +1).

    Returns
    -------
    axis : ndarray, shape (..., 3)
    angle : ndarray, shape (...), in :math:`[0, \pi]`

    Examples
    --------
    >>> axis, angle = axis_angle_from_matrix(np.diag([-1, -1, 1]))  # notes' formula: 0/0 here
    >>> print(axis, angle == np.pi)
    [0. 0. 1.] True
    """
    R = as_rotation_matrix(R, "axis_angle_from_matrix")
    return axis_angle_from_quaternion(_quaternion_from_checked_matrix(R))
