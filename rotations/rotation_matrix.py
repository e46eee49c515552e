r"""Rotation matrices: the elementary rotations R_x, R_y, R_z and the test for SO(3).

A rotation matrix :math:`{}^A_B R` holds in its columns the unit vectors of frame {B} written in
the coordinates of frame {A}; it maps coordinates in {B} to coordinates in {A}:
:math:`{}^A p = {}^A_B R \, {}^B p`. The set of all of them is the group

.. math::  SO(3) = \{ R \in \mathbb{R}^{3 \times 3} : R^T R = I,\ \det R = +1 \}.

The elementary rotations by an angle :math:`\theta` (right-handed: positive is counter-clockwise
when the axis points at the viewer) about the x, y and z axes are

.. math::

    R_x(\theta) = \begin{bmatrix} 1 & 0 & 0 \\ 0 & c\theta & -s\theta \\ 0 & s\theta & c\theta
                  \end{bmatrix},\quad
    R_y(\theta) = \begin{bmatrix} c\theta & 0 & s\theta \\ 0 & 1 & 0 \\ -s\theta & 0 & c\theta
                  \end{bmatrix},\quad
    R_z(\theta) = \begin{bmatrix} c\theta & -s\theta & 0 \\ s\theta & c\theta & 0 \\ 0 & 0 & 1
                  \end{bmatrix}.

Note the sign pattern of :math:`R_y`: the ``+s`` sits above the diagonal in row 0, because
z x x = y (the cyclic order x -> y -> z -> x), whereas for :math:`R_x` and :math:`R_z` it sits
below. They are the same matrices whether they are later composed about fixed or moving axes
(notes, sections 1 and 2); only the order of the product changes.
"""

from __future__ import annotations

import numpy as np

from ._validation import ROTATION_TOL, as_array, as_float_array, rotation_defects

__all__ = ["rot_x", "rot_y", "rot_z", "is_rotation_matrix"]


def _elementary(theta, axis: int, func: str) -> np.ndarray:
    """R_axis(theta) for every entry of ``theta``: shape ``theta.shape + (3, 3)``."""
    t = as_float_array(theta, "theta", func)
    c, s = np.cos(t), np.sin(t)
    R = np.zeros(t.shape + (3, 3))
    i, j = [(1, 2), (2, 0), (0, 1)][axis]  # the plane that turns: (y, z), (z, x), (x, y)
    R[..., axis, axis] = 1.0
    R[..., i, i] = c
    R[..., j, j] = c
    R[..., i, j] = -s
    R[..., j, i] = s
    return R


def rot_x(theta) -> np.ndarray:
    r"""Elementary rotation about the x axis by ``theta`` radians.

    .. math::  R_x(\theta) = \begin{bmatrix} 1 & 0 & 0 \\ 0 & \cos\theta & -\sin\theta \\
               0 & \sin\theta & \cos\theta \end{bmatrix}

    Parameters
    ----------
    theta : float or array_like, any shape
        Angle(s) in radians; positive turns y towards z (right-hand rule about x).

    Returns
    -------
    ndarray, shape ``np.shape(theta) + (3, 3)``
        One matrix per angle: a scalar gives (3, 3), a list of 5 angles gives (5, 3, 3).

    Examples
    --------
    >>> rot_x(np.pi / 2).round(12)  # y -> z, z -> -y
    array([[ 1.,  0.,  0.],
           [ 0.,  0., -1.],
           [ 0.,  1.,  0.]])
    >>> rot_x([0.0, 0.1, 0.2]).shape
    (3, 3, 3)
    """
    return _elementary(theta, 0, "rot_x")


def rot_y(theta) -> np.ndarray:
    r"""Elementary rotation about the y axis by ``theta`` radians.

    .. math::  R_y(\theta) = \begin{bmatrix} \cos\theta & 0 & \sin\theta \\ 0 & 1 & 0 \\
               -\sin\theta & 0 & \cos\theta \end{bmatrix}

    Positive ``theta`` turns z towards x (right-hand rule about y); that is why the
    ``+sin`` is in the first row, unlike in :func:`rot_x` and :func:`rot_z`.

    Returns an array of shape ``np.shape(theta) + (3, 3)``.

    >>> (rot_y(np.pi / 2) @ [0, 0, 1]).round(12)  # z -> x
    array([1., 0., 0.])
    """
    return _elementary(theta, 1, "rot_y")


def rot_z(theta) -> np.ndarray:
    r"""Elementary rotation about the z axis by ``theta`` radians.

    .. math::  R_z(\theta) = \begin{bmatrix} \cos\theta & -\sin\theta & 0 \\
               \sin\theta & \cos\theta & 0 \\ 0 & 0 & 1 \end{bmatrix}

    Positive ``theta`` turns x towards y (right-hand rule about z).

    Returns an array of shape ``np.shape(theta) + (3, 3)``.

    >>> (rot_z(np.pi / 2) @ [1, 0, 0]).round(12)  # x -> y
    array([0., 1., 0.])
    """
    return _elementary(theta, 2, "rot_z")


def is_rotation_matrix(R, tol: float = ROTATION_TOL):
    r"""Whether ``R`` is a rotation matrix: :math:`R^T R = I` (to ``tol``) and :math:`\det R = +1`.

    The test is :math:`\max_{ij} |(R^T R - I)_{ij}| \le` ``tol`` and :math:`\det R > 0`.
    Once R is orthogonal its determinant is :math:`\pm 1`, so the sign separates rotations from
    reflections (rotoreflections, det = -1), which are orthogonal too but are not rotations.

    Parameters
    ----------
    R : array_like, shape (..., 3, 3)
        One matrix or a batch with any leading dimensions.
    tol : float
        Allowed deviation of each entry of :math:`R^T R` from :math:`I` (default 1e-6, the
        tolerance every function of the package applies to its rotation-matrix inputs).

    Returns
    -------
    numpy.bool_ or ndarray of bool, shape ``R.shape[:-2]``
        ``False`` (not an exception) for a 3x3 matrix that is not a rotation.

    Raises
    ------
    ValueError
        When ``R`` is not an array of 3x3 matrices, is not numeric, or holds NaN or inf:
        those are not matrices one can answer the question for.

    Examples
    --------
    >>> print(is_rotation_matrix(rot_z(0.3)), is_rotation_matrix(np.diag([1, 1, -1])))
    True False
    >>> is_rotation_matrix([np.eye(3), 2 * np.eye(3)])
    array([ True, False])
    """
    a = as_array(R, (3, 3), "R", "is_rotation_matrix")
    err, det = rotation_defects(a)
    ok = (err <= tol) & (det > 0.0)
    return ok if ok.ndim else np.bool_(ok)
