"""Tests of rotations.homogeneous: H = [[R, d], [0, 1]], its closed-form inverse, mapping points."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays
from scipy.spatial.transform import Rotation

from rotations.homogeneous import homogeneous, invert_transform, transform_points

EPS = np.finfo(np.float64).eps
finite = st.floats(-10.0, 10.0, allow_nan=False, allow_infinity=False)
vectors = arrays(np.float64, 3, elements=finite)
rotvecs = arrays(np.float64, 3, elements=st.floats(-4.0, 4.0, allow_nan=False))


def random_transforms(rng, shape):
    """Transforms with random rotations (scipy) and translations, shape ``shape + (4, 4)``."""
    n = int(np.prod(shape))
    R = Rotation.random(n, rng=rng).as_matrix().reshape(shape + (3, 3))
    H = np.zeros(shape + (4, 4))
    H[..., :3, :3] = R
    H[..., :3, 3] = rng.normal(scale=5.0, size=shape + (3,))
    H[..., 3, 3] = 1.0
    return H


def with_ones(p):
    """Points (..., 3) in homogeneous coordinates (..., 4, 1), for the textbook product H p."""
    return np.concatenate((p, np.ones(p.shape[:-1] + (1,))), axis=-1)[..., None]


# --- the notes' worked example (section 4) -------------------------------------------------------

W_H_G = np.array([[1, 0, 0, 2], [0, 0, -1, 5], [0, 1, 0, 0], [0, 0, 0, 1]], dtype=float)
W_H_B = np.array([[0, -1, 0, 3], [1, 0, 0, -3], [0, 0, 1, 1], [0, 0, 0, 1]], dtype=float)


def test_notes_worked_example_with_the_erratum_corrected():
    # ^B H_G = (^W H_B)^{-1} ^W H_G.
    # The notes' inverse (^W H_B)^{-1} = [[0, 1, 0, 3], [-1, 0, 0, 3], [0, 0, 1, -1]] is right.
    B_H_W = invert_transform(W_H_B)
    np.testing.assert_array_equal(B_H_W, [[0, 1, 0, 3], [-1, 0, 0, 3], [0, 0, 1, -1], [0, 0, 0, 1]])
    B_H_G = B_H_W @ W_H_G
    # ERRATUM: the notes print the translation of ^B H_G as (8, 1, 0). Its third entry is
    # [0, 0, 1, -1] . [2, 5, 0, 1] = -1, so the translation is (8, 1, -1): G's origin sits one
    # unit below B's origin along B's z axis (W's z: B is 1 up, G at height 0).
    expected = np.array([[0, 0, -1, 8], [-1, 0, 0, 1], [0, 1, 0, -1], [0, 0, 0, 1]], dtype=float)
    np.testing.assert_array_equal(B_H_G, expected)
    assert B_H_G[2, 3] != 0.0  # the notes' value
    # Independent checks: a general inverse, and G's origin mapped from W into B.
    np.testing.assert_allclose(np.linalg.inv(W_H_B) @ W_H_G, expected, atol=1e-15)
    np.testing.assert_array_equal(transform_points(B_H_W, W_H_G[:3, 3]), [8, 1, -1])


# --- homogeneous ---------------------------------------------------------------------------------


def test_homogeneous_blocks_and_plain_lists():
    R = [[0, -1, 0], [1, 0, 0], [0, 0, 1]]
    H = homogeneous(R, [3, -3, 1])
    np.testing.assert_array_equal(H, W_H_B)
    assert H.dtype == np.float64


@pytest.mark.parametrize(
    ("R_shape", "d_shape", "out_shape"),
    [
        ((), (), ()),
        ((), (5,), (5,)),
        ((5,), (), (5,)),
        ((5,), (5,), (5,)),
        ((2, 1), (1, 4), (2, 4)),
        ((0,), (), (0,)),
    ],
)
def test_homogeneous_broadcasts_batches(R_shape, d_shape, out_shape):
    rng = np.random.default_rng(1)
    R = Rotation.random(max(int(np.prod(R_shape)), 1), rng=rng).as_matrix()
    R = R[: int(np.prod(R_shape))].reshape(R_shape + (3, 3))
    d = rng.normal(size=d_shape + (3,))
    H = homogeneous(R, d)
    assert H.shape == out_shape + (4, 4)
    Rb = np.broadcast_to(R, out_shape + (3, 3))
    db = np.broadcast_to(d, out_shape + (3,))
    np.testing.assert_array_equal(H[..., :3, :3], Rb)
    np.testing.assert_array_equal(H[..., :3, 3], db)
    np.testing.assert_array_equal(H[..., 3, :], np.broadcast_to([0, 0, 0, 1.0], out_shape + (4,)))


# --- invert_transform ----------------------------------------------------------------------------


@given(rotvecs, vectors)
def test_inverse_is_the_closed_form_and_undoes_H(w, d):
    R = Rotation.from_rotvec(w).as_matrix()
    H = homogeneous(R, d)
    Hi = invert_transform(H)
    np.testing.assert_array_equal(Hi[:3, :3], R.T)
    np.testing.assert_allclose(Hi[:3, 3], -R.T @ d, rtol=0, atol=4 * EPS * (1 + np.abs(d).max()))
    np.testing.assert_array_equal(Hi[3], [0, 0, 0, 1])
    scale = 1 + np.abs(d).max()
    np.testing.assert_allclose(Hi @ H, np.eye(4), rtol=0, atol=8 * EPS * scale)
    np.testing.assert_allclose(H @ Hi, np.eye(4), rtol=0, atol=8 * EPS * scale)
    np.testing.assert_allclose(invert_transform(Hi), H, rtol=0, atol=8 * EPS * scale)


def test_inverse_of_a_batch_matches_numpy_inv():
    rng = np.random.default_rng(2)
    H = random_transforms(rng, (4, 7))
    Hi = invert_transform(H)
    assert Hi.shape == (4, 7, 4, 4)
    np.testing.assert_allclose(Hi, np.linalg.inv(H), rtol=0, atol=1e-14)
    # Chaining: (H1 H2)^{-1} = H2^{-1} H1^{-1}.
    H1, H2 = H[0], H[1]
    np.testing.assert_allclose(invert_transform(H1 @ H2), Hi[1] @ Hi[0], rtol=0, atol=1e-13)


# --- transform_points ----------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("H_shape", "p_shape", "out_shape"),
    [
        ((), (), ()),
        ((), (6,), (6,)),
        ((), (2, 3), (2, 3)),
        ((6,), (), (6,)),
        ((6,), (6,), (6,)),
        ((4, 1), (5,), (4, 5)),
        ((2, 1, 3), (4, 1), (2, 4, 3)),
    ],
)
def test_transform_points_broadcasting_table(H_shape, p_shape, out_shape):
    rng = np.random.default_rng(3)
    H = random_transforms(rng, H_shape)
    p = rng.normal(size=p_shape + (3,))
    out = transform_points(H, p)
    assert out.shape == out_shape + (3,)
    # The textbook product [^A p; 1] = ^A H_B [^B p; 1], broadcast the same way.
    expected = (H @ with_ones(p))[..., :3, 0]
    np.testing.assert_allclose(out, expected, rtol=0, atol=1e-13)


@given(rotvecs, vectors, rotvecs, vectors, vectors)
def test_transform_points_follows_the_chain_rule(w1, d1, w2, d2, p):
    A_H_B = homogeneous(Rotation.from_rotvec(w1).as_matrix(), d1)
    B_H_C = homogeneous(Rotation.from_rotvec(w2).as_matrix(), d2)
    # ^A p = ^A H_B (^B H_C ^C p) = (^A H_B ^B H_C) ^C p, and back with the inverse.
    A_p = transform_points(A_H_B, transform_points(B_H_C, p))
    np.testing.assert_allclose(transform_points(A_H_B @ B_H_C, p), A_p, rtol=0, atol=1e-13)
    C_p = transform_points(invert_transform(A_H_B @ B_H_C), A_p)
    np.testing.assert_allclose(C_p, p, rtol=0, atol=1e-13)


def test_transform_points_preserves_distances():
    rng = np.random.default_rng(4)
    H = random_transforms(rng, ())
    p = rng.normal(size=(50, 3))
    q = transform_points(H, p)
    np.testing.assert_allclose(
        np.linalg.norm(q[:, None] - q[None], axis=-1),
        np.linalg.norm(p[:, None] - p[None], axis=-1),
        rtol=0,
        atol=1e-13,
    )


# --- bad input -----------------------------------------------------------------------------------

I3 = np.eye(3)


@pytest.mark.parametrize(
    ("call", "message"),
    [
        (lambda: homogeneous(np.eye(4), [0, 0, 0]), r"R must have shape \(\.\.\., 3, 3\)"),
        (lambda: homogeneous(I3, [0, 0]), r"d must have shape \(\.\.\., 3\)"),
        (lambda: homogeneous(I3, [0, np.nan, 0]), "d contains NaN or inf"),
        (lambda: homogeneous(np.diag([1.0, 1.0, -1.0]), [0, 0, 0]), "det = -1"),
        (lambda: homogeneous(1.01 * I3, [0, 0, 0]), r"not a rotation matrix: max \|R\^T R - I\|"),
        (lambda: homogeneous("I", [0, 0, 0]), "R must be numeric"),
        (lambda: homogeneous(np.tile(I3, (2, 1, 1)), np.zeros((3, 3))), "do not broadcast"),
        (lambda: invert_transform(np.eye(3)), r"H must have shape \(\.\.\., 4, 4\)"),
        (lambda: invert_transform(np.ones((4, 4))), r"bottom row of H must be \[0, 0, 0, 1\]"),
        (lambda: invert_transform(np.diag([2.0, 1, 1, 1])), "rotation block"),
        (lambda: invert_transform(np.full((4, 4), np.inf)), "NaN or inf"),
        (lambda: transform_points(np.eye(4), [1, 2, 3, 1]), r"pass p\[\.\.\., :3\]"),
        (lambda: transform_points(np.eye(4), [1, 2]), r"p must have shape \(\.\.\., 3\)"),
        (
            lambda: transform_points(np.tile(np.eye(4), (2, 1, 1)), np.zeros((3, 3))),
            "do not broadcast",
        ),
    ],
)
def test_bad_input_says_what_is_wrong(call, message):
    with pytest.raises(ValueError, match=message):
        call()


def test_bottom_row_error_names_the_function_and_the_row():
    H = np.eye(4)
    H[3, 0] = 0.5
    with pytest.raises(ValueError, match=r"transform_points: .*got \[0.5, 0.0, 0.0, 1.0\]"):
        transform_points(H, [0, 0, 0])
