"""Large mixed batches through quaternion -> matrix, exp_so3 and exp_se3, against scipy.

Each batch mixes ordinary items with the singular and extreme ones (extreme norms, exact
identities, exact and near half turns, tiny, zero and wrapped angles), so that a formula that
is right on ordinary input but not on its neighbours in the same batch fails here. Memory
layout and dtype must not change a bit, and a bad item deep in a batch is reported as such.
"""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from rotations.exponential import exp_se3, exp_so3
from rotations.quaternion import matrix_from_quaternion

N = 20_000


def mixed_quaternions(rng, n):
    q = rng.normal(size=(n, 4))
    q[: n // 8] *= 10.0 ** rng.uniform(-300, 300, size=(n // 8, 1))  # extreme norms
    q[n // 8 : n // 4, :3] = 0.0  # identities, exactly
    q[n // 4 : 3 * n // 8, 3] = 0.0  # half turns, exactly
    q[3 * n // 8 : n // 2, 3] *= 1e-9  # near half turns
    return q


def unit_rows(q):
    """q / |q| per row, the norm taken of q scaled by a power of two (scipy never sees 1e300)."""
    _, k = np.frexp(np.abs(q).max(axis=-1, keepdims=True))
    u = np.ldexp(q, -k)
    return u / np.linalg.norm(u, axis=-1, keepdims=True)


@pytest.mark.parametrize("scalar_first", [False, True])
def test_quaternion_matrices_of_a_mixed_batch_match_scipy(scalar_first):
    q = mixed_quaternions(np.random.default_rng(1), N)
    expected = Rotation.from_quat(unit_rows(q)).as_matrix()
    given = q[:, [3, 0, 1, 2]] if scalar_first else q
    R = matrix_from_quaternion(given, scalar_first=scalar_first)
    assert R.shape == (N, 3, 3)
    np.testing.assert_allclose(R, expected, rtol=0, atol=1e-15)
    identities = R[N // 8 : N // 4]
    np.testing.assert_array_equal(identities, np.broadcast_to(np.eye(3), identities.shape))


def mixed_rotation_vectors(rng, n):
    w = rng.normal(size=(n, 3))
    w /= np.linalg.norm(w, axis=1, keepdims=True)
    angles = rng.uniform(0, 3 * np.pi, size=n)
    angles[: n // 8] = 10.0 ** rng.uniform(-300, -5, size=n // 8)  # tiny
    angles[n // 8 : n // 4] = np.pi + rng.uniform(-1e-9, 1e-9, size=n // 8)  # about pi
    angles[n // 4 : n // 4 + 10] = 0.0  # exactly zero
    return w * angles[:, None]


def test_exp_so3_of_a_mixed_batch_matches_scipy():
    w = mixed_rotation_vectors(np.random.default_rng(2), N)
    R = exp_so3(w)
    np.testing.assert_allclose(R, Rotation.from_rotvec(w).as_matrix(), rtol=0, atol=1e-15)
    # tiny angles: the skew-symmetric part of R, sin(t)/t [w], carries w to its last digits
    tiny = slice(0, N // 8)
    t = np.linalg.norm(w[tiny], axis=-1)
    first_order = w[tiny] * (1.0 - t * t / 6.0)[:, None]  # sin(t)/t to 1e-21 for t < 1e-5
    skew_part = 0.5 * np.stack(
        [
            R[tiny, 2, 1] - R[tiny, 1, 2],
            R[tiny, 0, 2] - R[tiny, 2, 0],
            R[tiny, 1, 0] - R[tiny, 0, 1],
        ],
        axis=-1,
    )
    np.testing.assert_allclose(skew_part, first_order, rtol=4e-16, atol=0)
    np.testing.assert_array_equal(R[N // 4 : N // 4 + 10], np.broadcast_to(np.eye(3), (10, 3, 3)))


def test_exp_se3_rotation_block_is_exp_so3_bit_for_bit():
    rng = np.random.default_rng(3)
    xi = np.concatenate([mixed_rotation_vectors(rng, 5000), rng.normal(size=(5000, 3))], axis=1)
    H = exp_se3(xi)
    np.testing.assert_array_equal(H[:, :3, :3], exp_so3(xi[:, :3]))
    np.testing.assert_array_equal(H[:, 3], np.broadcast_to([0.0, 0, 0, 1], (5000, 4)))


def test_any_layout_and_dtype_give_the_same_bits():
    rng = np.random.default_rng(4)
    q = rng.normal(size=(4, 5, 6))
    strided = np.moveaxis(q, 0, -1)  # (5, 6, 4), not contiguous
    R = matrix_from_quaternion(strided)
    assert R.shape == (5, 6, 3, 3)
    np.testing.assert_array_equal(R, matrix_from_quaternion(np.ascontiguousarray(strided)))
    np.testing.assert_array_equal(
        matrix_from_quaternion(np.array([0, 0, 0, 7], np.int32)), np.eye(3)
    )
    w = rng.normal(size=(10, 3)).astype(np.float32)[::2]
    np.testing.assert_array_equal(exp_so3(w), exp_so3(w.astype(np.float64)))
    xi = np.asfortranarray(rng.normal(size=(7, 6)))
    np.testing.assert_array_equal(exp_se3(xi), exp_se3(np.ascontiguousarray(xi)))
    assert exp_so3(np.empty((0, 3))).shape == (0, 3, 3)
    assert exp_se3(np.empty((0, 6))).shape == (0, 4, 4)
    assert matrix_from_quaternion(np.empty((2, 0, 4))).shape == (2, 0, 3, 3)


@pytest.mark.parametrize(
    ("func", "value", "message"),
    [
        (
            matrix_from_quaternion,
            [0.0, 0.0, 0.0, 0.0],
            "matrix_from_quaternion: q has zero norm; a rotation quaternion needs a non-zero q",
        ),
        (
            matrix_from_quaternion,
            [1.0, np.nan, 0.0, 0.0],
            "matrix_from_quaternion: q contains NaN or inf (1 entries, first at index (1, 1))",
        ),
        (
            matrix_from_quaternion,
            [1.0, 0.0, -np.inf, 0.0],
            "matrix_from_quaternion: q contains NaN or inf (1 entries, first at index (1, 2))",
        ),
        (
            exp_so3,
            [1.5e308, 1.5e308, 0.0],
            "exp_so3: w has a rotation vector whose norm (the angle) exceeds the largest float",
        ),
        (
            exp_so3,
            [np.nan, 0.0, 0.0],
            "exp_so3: w contains NaN or inf (1 entries, first at index (1, 0))",
        ),
        (
            exp_se3,
            [1.5e308, -1.5e308, 0.0, 0.0, 0.0, 0.0],
            "exp_se3: xi has a rotation vector whose norm (the angle) exceeds the largest float",
        ),
    ],
)
def test_a_bad_item_between_good_ones_is_reported(func, value, message):
    batch = np.array([[0.1] * len(value), value, [0.2] * len(value)])
    with pytest.raises(ValueError) as info:
        func(batch)
    assert str(info.value).startswith(message)
