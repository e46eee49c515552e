"""Homogeneous transformations: a rotation and a translation in one 4x4 matrix (lecture 04).

A frame {B} whose orientation in {A} is the rotation ^A R_B and whose origin sits at the point
^A d_B (in {A}'s coordinates) is described by the homogeneous transform

    ^A H_B = [[^A R_B, ^A d_B],
              [0 0 0,  1     ]]          (an element of SE(3), the notes' section 8)

It maps the coordinates of a point in {B} to its coordinates in {A}:

    [^A p; 1] = ^A H_B [^B p; 1],   that is   ^A p = ^A R_B ^B p + ^A d_B.

Transforms chain like the frames they join, ^A H_C = ^A H_B ^B H_C, and the inverse swaps the
frames, ^B H_A = (^A H_B)^{-1}. The notes' worked example (section 4) uses both:

    ^B H_G = (^W H_B)^{-1} ^W H_G.

Conventions: every function takes one item or a batch with any leading dimensions (and plain
lists); rotation blocks are checked to be rotations (``max |R^T R - I| <= 1e-6`` and det = +1)
and the bottom row to be [0, 0, 0, 1], with a ``ValueError`` saying what is wrong otherwise.
"""

from __future__ import annotations

import numpy as np

from ._validation import as_array, as_float_array, as_rotation_matrix, as_transform

__all__ = ["homogeneous", "invert_transform", "transform_points"]


def _broadcast_batch(shape_a: tuple[int, ...], shape_b: tuple[int, ...], what: str, func: str):
    """The broadcast of two batch shapes, or a ValueError naming both."""
    try:
        return np.broadcast_shapes(shape_a, shape_b)
    except ValueError:
        raise ValueError(
            f"{func}: the batch shapes of {what} do not broadcast: {shape_a} and {shape_b}; "
            "expected equal batch shapes, or one of them 1 or missing (numpy broadcasting)"
        ) from None


def homogeneous(R, d) -> np.ndarray:
    """The homogeneous transform H = [[R, d], [0, 0, 0, 1]] of a rotation R and a translation d.

    ^A H_B = [[^A R_B, ^A d_B], [0 0 0, 1]]: the pose of frame {B} in frame {A}, with ^A R_B the
    orientation of {B} in {A} and ^A d_B the position of {B}'s origin in {A}.

    Parameters
    ----------
    R : array_like, shape (..., 3, 3)
        Rotation matrices (checked: ``max |R^T R - I| <= 1e-6`` and det R = +1).
    d : array_like, shape (..., 3)
        Translations. The batch shapes of ``R`` and ``d`` broadcast against each other, e.g. one
        R (3, 3) with d (N, 3) gives N transforms that share the rotation.

    Returns
    -------
    H : ndarray, shape (broadcast batch shape, 4, 4)

    Raises
    ------
    ValueError
        For shapes other than (..., 3, 3) and (..., 3), batch shapes that do not broadcast,
        NaN or inf, or an R that is not a rotation (by how much, or that det = -1).

    Examples
    --------
    >>> homogeneous([[0, -1, 0], [1, 0, 0], [0, 0, 1]], [3, -3, 1])
    array([[ 0., -1.,  0.,  3.],
           [ 1.,  0.,  0., -3.],
           [ 0.,  0.,  1.,  1.],
           [ 0.,  0.,  0.,  1.]])
    """
    func = "homogeneous"
    R = as_rotation_matrix(R, func)
    d = as_array(d, (3,), "d", func)
    batch = _broadcast_batch(R.shape[:-2], d.shape[:-1], "R (..., 3, 3) and d (..., 3)", func)
    H = np.zeros(batch + (4, 4))
    H[..., :3, :3] = R
    H[..., :3, 3] = d
    H[..., 3, 3] = 1.0
    return H


def invert_transform(H) -> np.ndarray:
    """The inverse of a homogeneous transform, in closed form (no general matrix inversion).

    (^A H_B)^{-1} = ^B H_A = [[R^T, -R^T d], [0 0 0, 1]]   for ^A H_B = [[R, d], [0 0 0, 1]],

    because a rotation's inverse is its transpose (R^T R = I): from ^A p = R ^B p + d follows
    ^B p = R^T ^A p - R^T d. It is exact up to rounding, and cheaper and more accurate than
    ``np.linalg.inv``. Chained with a product it relates two frames known in a third one:
    ^B H_G = (^W H_B)^{-1} ^W H_G.

    Parameters
    ----------
    H : array_like, shape (..., 4, 4)
        Homogeneous transforms: bottom row [0, 0, 0, 1] and a rotation block H[..., :3, :3].

    Returns
    -------
    H_inv : ndarray, shape (..., 4, 4)

    Raises
    ------
    ValueError
        For a shape other than (..., 4, 4), NaN or inf, a bottom row other than [0, 0, 0, 1]
        (it says so), or a rotation block that is not a rotation.

    Examples
    --------
    The notes' worked example (section 4), ^B H_G = (^W H_B)^{-1} ^W H_G:

    >>> W_H_B = [[0, -1, 0, 3], [1, 0, 0, -3], [0, 0, 1, 1], [0, 0, 0, 1]]
    >>> W_H_G = [[1, 0, 0, 2], [0, 0, -1, 5], [0, 1, 0, 0], [0, 0, 0, 1]]
    >>> invert_transform(W_H_B)
    array([[ 0.,  1.,  0.,  3.],
           [-1.,  0.,  0.,  3.],
           [ 0.,  0.,  1., -1.],
           [ 0.,  0.,  0.,  1.]])
    >>> invert_transform(W_H_B) @ W_H_G
    array([[ 0.,  0., -1.,  8.],
           [-1.,  0.,  0.,  1.],
           [ 0.,  1.,  0., -1.],
           [ 0.,  0.,  0.,  1.]])

    Erratum: the notes print the translation of ^B H_G as (8, 1, 0); the third entry is
    [0, 0, 1, -1] . [2, 5, 0, 1] = -1 (B's origin is 1 above W's xy plane, G's is on it).
    """
    func = "invert_transform"
    H = as_transform(H, func)
    Rt = np.swapaxes(H[..., :3, :3], -1, -2)
    out = np.zeros(H.shape)
    out[..., :3, :3] = Rt
    out[..., :3, 3] = -np.einsum("...ij,...j->...i", Rt, H[..., :3, 3])
    out[..., 3, 3] = 1.0
    return out


def transform_points(H, p) -> np.ndarray:
    """Map points from frame {B} to frame {A}: ^A p = ^A R_B ^B p + ^A d_B.

    This is [^A p; 1] = ^A H_B [^B p; 1] without forming the homogeneous coordinates.

    Broadcasting: the batch shape of ``H`` (H.shape[:-2]) and that of ``p`` (p.shape[:-1])
    broadcast against each other like numpy arrays, and the result has the broadcast shape
    followed by 3:

    ==================  ===============  ===========  =====================================
    H                   p                result       meaning
    ==================  ===============  ===========  =====================================
    (4, 4)              (3,)             (3,)         one point
    (4, 4)              (N, 3)           (N, 3)       N points, one transform
    (N, 4, 4)           (3,)             (N, 3)       one point seen through N transforms
    (N, 4, 4)           (N, 3)           (N, 3)       point i through transform i
    (M, 1, 4, 4)        (N, 3)           (M, N, 3)    every point through every transform
    ==================  ===============  ===========  =====================================

    Parameters
    ----------
    H : array_like, shape (..., 4, 4)
        Homogeneous transforms ^A H_B (bottom row [0, 0, 0, 1], rotation block checked).
    p : array_like, shape (..., 3)
        Points ^B p in Cartesian coordinates (not homogeneous [x, y, z, 1]).

    Returns
    -------
    ndarray, shape (broadcast batch shape, 3)

    Raises
    ------
    ValueError
        For wrong shapes (a homogeneous point (..., 4) included: pass p[..., :3]), batch shapes
        that do not broadcast, NaN or inf, or an H that is not a homogeneous transform.
    """
    func = "transform_points"
    H = as_transform(H, func)
    p = as_float_array(p, "p", func)
    if p.ndim >= 1 and p.shape[-1] == 4:
        raise ValueError(
            f"{func}: p must have shape (..., 3) (Cartesian points), got shape {p.shape}; "
            "for homogeneous points [x, y, z, 1] pass p[..., :3]"
        )
    p = as_array(p, (3,), "p", func)
    _broadcast_batch(H.shape[:-2], p.shape[:-1], "H (..., 4, 4) and p (..., 3)", func)
    R = H[..., :3, :3]
    d = H[..., :3, 3]
    if H.ndim == 2:  # one transform, any number of points: one matrix product
        return p @ R.T + d
    return np.einsum("...ij,...j->...i", R, p) + d
