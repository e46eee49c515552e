r"""Rodrigues' rotation formula: rotate vectors about an axis without building a matrix.

Given a vector :math:`\vec v \in \mathbb{R}^3`, a unit axis :math:`\vec k` and an angle
:math:`\theta` (positive is right-handed about :math:`\vec k`), the rotated vector is
(notes, section 7)

.. math::  \vec v_{rot} = \vec v\cos\theta + (\vec k \times \vec v)\sin\theta
                          + \vec k\,(\vec k \cdot \vec v)(1 - \cos\theta).

Why: split :math:`\vec v` into its part along the axis, :math:`\vec k(\vec k\cdot\vec v)`, which
does not move, and its part :math:`\vec v_\perp = \vec v - \vec k(\vec k\cdot\vec v)` in the
plane normal to :math:`\vec k`, which turns by :math:`\theta` towards
:math:`\vec k \times \vec v`: :math:`\vec v_{rot} = \vec k(\vec k\cdot\vec v)
+ \vec v_\perp\cos\theta + (\vec k\times\vec v)\sin\theta`, which rearranges to the formula.
Applied to the three columns of I it gives the matrix
:math:`R = I + \sin\theta[\vec k] + (1-\cos\theta)[\vec k]^2` of
:func:`rotations.axis_angle.matrix_from_axis_angle`, which is :math:`e^{[\vec k]\theta}`.
"""

from __future__ import annotations

import numpy as np

from ._batch import _batch_shape
from ._validation import as_array, as_float_array, normalized

__all__ = ["rodrigues"]


def rodrigues(v, k, theta) -> np.ndarray:
    r"""Rotate the vector(s) ``v`` by ``theta`` about the axis ``k`` (Rodrigues' formula).

    .. math::  \vec v_{rot} = \vec v\cos\theta + (\vec k \times \vec v)\sin\theta
                              + \vec k\,(\vec k \cdot \vec v)(1 - \cos\theta)

    ``k`` is normalised first, so any non-zero length means its direction (the formula needs a
    unit :math:`\vec k`; with :math:`\|\vec k\| \ne 1` it would also scale :math:`\vec v`).
    Every term is bounded by :math:`\|\vec v\|`, so the result is accurate to a few ulps of
    :math:`\|\vec v\|` at every angle, as the formula stands. The length of :math:`\vec v`
    and its component along :math:`\vec k` are preserved; :math:`\vec v = 0` stays 0.

    Parameters
    ----------
    v : array_like, shape (..., 3)
        Vector(s) to rotate.
    k : array_like, shape (..., 3)
        Rotation axis (non-zero).
    theta : float or array_like
        Angle(s) in radians.

    Returns
    -------
    ndarray, shape ``broadcast(v.shape[:-1], k.shape[:-1], theta.shape) + (3,)``
        For example one vector (3,) about one axis for 10 angles gives (10, 3); 100 vectors
        (100, 3) about one axis by one angle give (100, 3).

    Raises
    ------
    ValueError
        For a zero axis ``k``, wrong shapes, NaN or inf.

    Examples
    --------
    >>> rodrigues([1, 0, 0], [0, 0, 5], np.pi / 2).round(12)  # x -> y about z (k normalised)
    array([0., 1., 0.])
    >>> rodrigues([1, 0, 0], [0, 0, 1], np.linspace(0, np.pi, 5)).shape  # one v, five angles
    (5, 3)
    """
    func = "rodrigues"
    v = as_array(v, (3,), "v", func)
    k = normalized(k, 3, "k", func, "rotation axis")
    theta = as_float_array(theta, "theta", func)
    _batch_shape(func, v=v.shape[:-1], k=k.shape[:-1], theta=theta.shape)
    theta = theta[..., None]
    k_dot_v = np.einsum("...i,...i->...", k, v)[..., None]
    cos, sin = np.cos(theta), np.sin(theta)
    return v * cos + np.cross(k, v) * sin + k * k_dot_v * (1.0 - cos)
