"""Unit quaternions (x, y, z, w) against scipy's Rotation, on random inputs and singular families.

scipy also stores (x, y, z, w), so its quaternions are compared directly (up to sign where the
function does not promise the canonical one). Tolerances (absolute, on unit quaternions and
rotation matrices): oracle comparisons 1e-15 (a few ulps of 1), round trips 1e-15, products and
slerp 2e-15. Singular families: angle pi +- 1e-10, exactly pi about random axes, angles
1e-12..1e-4, the identity; there axis-angle results are compared as axis * angle.
"""

import warnings

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays
from scipy.spatial.transform import Rotation, Slerp

from rotations.quaternion import (
    axis_angle_from_quaternion,
    matrix_from_quaternion,
    quaternion_conjugate,
    quaternion_from_axis_angle,
    quaternion_from_matrix,
    quaternion_multiply,
    slerp,
)

ATOL = 1e-15
quats = arrays(np.float64, 4, elements=st.floats(-1, 1)).filter(lambda q: np.linalg.norm(q) > 0.1)
axes = arrays(np.float64, 3, elements=st.floats(-1, 1)).filter(lambda a: np.linalg.norm(a) > 0.1)
SHAPES = [(), (5,), (2, 3)]
IDENTITY = np.array([0.0, 0.0, 0.0, 1.0])


def random_quats(shape, seed=0):
    q = np.random.default_rng(seed).normal(size=shape + (4,))
    return q / np.linalg.norm(q, axis=-1, keepdims=True)


def random_axes(n, seed=0):
    a = np.random.default_rng(seed).normal(size=(n, 3))
    return a / np.linalg.norm(a, axis=-1, keepdims=True)


def up_to_sign(q, expected):
    """``q`` with the sign of ``expected`` (q and -q are the same rotation)."""
    sign = np.where(np.sum(q * expected, axis=-1) < 0, -1.0, 1.0)
    return q * sign[..., None]


def singular_matrices():
    """Rotations where naive formulas fail: near and at pi, near 0, the identity."""
    a = random_axes(40, seed=7)
    angles = np.concatenate(
        [
            np.full(10, np.pi),
            np.pi - np.logspace(-10, -4, 10),
            np.pi + np.logspace(-10, -4, 10),
            np.logspace(-12, -4, 10),
        ]
    )
    rotvecs = np.concatenate([a * angles[:, None], np.zeros((1, 3))])
    # exact half turns about the coordinate axes and diagonals: w = 0 exactly
    half_turns = [np.diag(d) for d in ([1.0, -1, -1], [-1.0, 1, -1], [-1.0, -1, 1])]
    half_turns.append(np.array([[0.0, 1, 0], [1, 0, 0], [0, 0, -1]]))  # axis (1, 1, 0)/sqrt2
    half_turns.append(np.array([[0.0, -1, 0], [-1, 0, 0], [0, 0, -1]]))  # axis (1, -1, 0)/sqrt2
    R = np.concatenate([Rotation.from_rotvec(rotvecs).as_matrix(), np.array(half_turns)])
    return R


# ----------------------------------------------------------------------------- matrix -> quaternion


@given(q=quats)
def test_quaternion_from_matrix_matches_scipy(q):
    R = Rotation.from_quat(q).as_matrix()
    expected = Rotation.from_matrix(R).as_quat(canonical=True)
    np.testing.assert_allclose(quaternion_from_matrix(R), expected, rtol=0, atol=ATOL)


def test_quaternion_from_matrix_batch_matches_scipy():
    R = Rotation.random(2000, random_state=3).as_matrix()
    q = quaternion_from_matrix(R)
    np.testing.assert_allclose(q, Rotation.from_matrix(R).as_quat(canonical=True), atol=ATOL)
    np.testing.assert_allclose(np.linalg.norm(q, axis=-1), 1.0, rtol=0, atol=3e-16)
    assert np.all(q[:, 3] >= 0)


def test_quaternion_from_matrix_singular_families():
    R = singular_matrices()
    q = quaternion_from_matrix(R)
    expected = Rotation.from_matrix(R).as_quat(canonical=True)
    # away from w = 0 the canonical sign is unique; at w ~ 1e-11 compare up to sign
    np.testing.assert_allclose(up_to_sign(q, expected), expected, rtol=0, atol=ATOL)
    np.testing.assert_allclose(matrix_from_quaternion(q), R, rtol=0, atol=ATOL)
    assert np.all(q[:, 3] >= 0)


def test_exact_half_turns_have_documented_sign():
    R = singular_matrices()[-5:]
    q = quaternion_from_matrix(R)
    s = np.sqrt(0.5)
    expected = [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [s, s, 0, 0], [s, -s, 0, 0]]
    np.testing.assert_allclose(q, expected, rtol=0, atol=ATOL)
    assert np.all(q[:, 3] == 0.0)


def test_exactly_pi_about_random_axes():
    a = random_axes(200, seed=11)
    R = 2.0 * a[:, :, None] * a[:, None, :] - np.eye(3)  # R = 2 a a^T - I: the half turn
    q = quaternion_from_matrix(R)
    expected = np.concatenate([a, np.zeros((200, 1))], axis=1)
    np.testing.assert_allclose(up_to_sign(q, expected), expected, rtol=0, atol=ATOL)


def test_near_identity_keeps_relative_precision():
    a = random_axes(20, seed=5)
    angles = np.logspace(-12, -4, 20)
    R = Rotation.from_rotvec(a * angles[:, None]).as_matrix()
    q = quaternion_from_matrix(R)
    # the vector part is a sin(angle/2): relative precision, not just absolute 1e-16
    np.testing.assert_allclose(q[:, :3], a * np.sin(angles / 2)[:, None], rtol=1e-13, atol=0)


def test_identity():
    np.testing.assert_array_equal(quaternion_from_matrix(np.eye(3)), IDENTITY)
    np.testing.assert_array_equal(matrix_from_quaternion(IDENTITY), np.eye(3))


# ----------------------------------------------------------------------------- quaternion -> matrix


@given(q=quats, scale=st.floats(1e-3, 1e3))
def test_matrix_from_quaternion_matches_scipy(q, scale):
    expected = Rotation.from_quat(q).as_matrix()
    np.testing.assert_allclose(matrix_from_quaternion(scale * q), expected, rtol=0, atol=2 * ATOL)


def test_matrix_from_quaternion_explicit_quarter_turn_about_z():
    # (0, 0, sin 45, cos 45): x -> y. A w-first reading or a transposed matrix both fail this.
    R = matrix_from_quaternion([0.0, 0.0, np.sqrt(0.5), np.sqrt(0.5)])
    np.testing.assert_allclose(R @ [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], atol=ATOL)
    np.testing.assert_allclose(R @ [0.0, 0.0, 1.0], [0.0, 0.0, 1.0], atol=ATOL)


@pytest.mark.parametrize("shape", SHAPES)
def test_round_trips_and_shapes(shape):
    q = random_quats(shape, seed=1)
    R = matrix_from_quaternion(q)
    assert R.shape == shape + (3, 3)
    np.testing.assert_allclose(
        R,
        Rotation.from_quat(q.reshape(-1, 4)).as_matrix().reshape(shape + (3, 3)),
        rtol=0,
        atol=ATOL,
    )
    back = quaternion_from_matrix(R)
    assert back.shape == shape + (4,)
    np.testing.assert_allclose(back, np.where(q[..., 3:] < 0, -q, q), rtol=0, atol=ATOL)
    np.testing.assert_allclose(matrix_from_quaternion(back), R, rtol=0, atol=ATOL)


def test_large_batch_crosses_block_boundaries():
    q = random_quats((3, 7001), seed=2)  # 21003 items: several blocks and a partial one
    R = matrix_from_quaternion(q)
    np.testing.assert_allclose(
        R,
        Rotation.from_quat(q.reshape(-1, 4)).as_matrix().reshape(3, 7001, 3, 3),
        rtol=0,
        atol=ATOL,
    )
    np.testing.assert_allclose(
        quaternion_from_matrix(R), np.where(q[..., 3:] < 0, -q, q), rtol=0, atol=ATOL
    )


def test_empty_batch():
    assert matrix_from_quaternion(np.zeros((0, 4))).shape == (0, 3, 3)
    assert quaternion_from_matrix(np.zeros((2, 0, 3, 3))).shape == (2, 0, 4)


def test_lists_ints_float32():
    np.testing.assert_array_equal(matrix_from_quaternion([0, 0, 0, 3]), np.eye(3))
    np.testing.assert_array_equal(quaternion_from_matrix(np.eye(3, dtype=int).tolist()), IDENTITY)
    q32 = random_quats((4,), seed=3).astype(np.float32)
    R = matrix_from_quaternion(q32)
    assert R.dtype == np.float64
    np.testing.assert_allclose(R, Rotation.from_quat(q32.astype(float)).as_matrix(), atol=ATOL)
    np.testing.assert_allclose(
        quaternion_from_matrix(R.astype(np.float32)),
        Rotation.from_matrix(R).as_quat(canonical=True),
        atol=1e-7,
    )


def test_non_unit_quaternions_are_normalised():
    q = random_quats((6,), seed=4)
    np.testing.assert_allclose(
        matrix_from_quaternion(q * 1e-5), matrix_from_quaternion(q), rtol=0, atol=ATOL
    )
    np.testing.assert_allclose(
        matrix_from_quaternion(-7 * q), matrix_from_quaternion(q), rtol=0, atol=2 * ATOL
    )


# ----------------------------------------------------------------------------- axis-angle


@given(axis=axes, angle=st.floats(-3 * np.pi, 3 * np.pi))
def test_quaternion_from_axis_angle_matches_scipy(axis, angle):
    unit = axis / np.linalg.norm(axis)
    q = quaternion_from_axis_angle(axis, angle)
    expected = Rotation.from_rotvec(unit * angle).as_quat()
    np.testing.assert_allclose(up_to_sign(q, expected), expected, rtol=0, atol=2 * ATOL)
    # it is the notes' formula, not canonicalised: w = cos(angle / 2)
    assert q[3] == pytest.approx(np.cos(angle / 2), abs=ATOL)


def test_quaternion_from_axis_angle_broadcasting():
    axis = random_axes(5, seed=1)
    assert quaternion_from_axis_angle(axis, 0.3).shape == (5, 4)
    assert quaternion_from_axis_angle(axis[0], np.linspace(0, 1, 7)).shape == (7, 4)
    assert quaternion_from_axis_angle(axis.reshape(5, 1, 3), np.zeros((5, 2))).shape == (5, 2, 4)
    q = quaternion_from_axis_angle(axis, np.arange(5.0))
    for i in range(5):
        np.testing.assert_array_equal(q[i], quaternion_from_axis_angle(axis[i], float(i)))
    np.testing.assert_array_equal(quaternion_from_axis_angle([0, 0, 2], 0), IDENTITY)


@given(q=quats)
def test_axis_angle_from_quaternion_matches_scipy(q):
    axis, angle = axis_angle_from_quaternion(q)
    assert 0.0 <= angle <= np.pi
    np.testing.assert_allclose(np.linalg.norm(axis), 1.0, atol=ATOL)
    rotvec = Rotation.from_quat(q).as_rotvec()
    if angle < np.pi - 1e-6:  # at pi, +axis and -axis are both right
        np.testing.assert_allclose(axis * angle, rotvec, rtol=0, atol=4 * ATOL)
    np.testing.assert_allclose(
        quaternion_from_axis_angle(axis, angle),
        up_to_sign(q / np.linalg.norm(q), quaternion_from_axis_angle(axis, angle)),
        rtol=0,
        atol=2 * ATOL,
    )


def test_axis_angle_from_quaternion_singular_cases():
    axis, angle = axis_angle_from_quaternion(IDENTITY)
    np.testing.assert_array_equal(axis, [1.0, 0.0, 0.0])
    assert angle == 0.0
    axis, angle = axis_angle_from_quaternion([0.0, 0.0, 0.0, -2.0])  # -identity: same rotation
    np.testing.assert_array_equal(axis, [1.0, 0.0, 0.0])
    assert angle == 0.0
    axis, angle = axis_angle_from_quaternion([0.0, 0.0, -3.0, 0.0])  # half turn
    np.testing.assert_array_equal(axis, [0.0, 0.0, -1.0])
    assert angle == np.pi
    # w < 0 is flipped: (a sin(a/2), cos(a/2)) for angle 2pi - 0.5 is the turn 0.5 about -a
    a = np.array([0.6, 0.0, 0.8])
    axis, angle = axis_angle_from_quaternion(quaternion_from_axis_angle(a, 2 * np.pi - 0.5))
    np.testing.assert_allclose(axis, -a, atol=ATOL)
    assert angle == pytest.approx(0.5, abs=4 * ATOL)


def test_axis_angle_from_quaternion_tiny_and_near_pi():
    a = random_axes(30, seed=9)
    angles = np.concatenate(
        [np.logspace(-12, -4, 10), np.pi - np.logspace(-10, -4, 10), np.full(10, np.pi)]
    )
    q = quaternion_from_axis_angle(a, angles)
    axis, angle = axis_angle_from_quaternion(q)
    np.testing.assert_allclose(angle, angles, rtol=0, atol=4 * ATOL)
    np.testing.assert_allclose(axis * angle[:, None], a * angles[:, None], rtol=0, atol=4 * ATOL)
    np.testing.assert_allclose(angle[:10], angles[:10], rtol=1e-14, atol=0)
    assert axis.shape == (30, 3) and angle.shape == (30,)


# ----------------------------------------------------------------------------- products


@given(p=quats, q=quats)
def test_multiply_composes_like_matrices(p, q):
    pq = quaternion_multiply(p, q)
    np.testing.assert_allclose(
        matrix_from_quaternion(pq),
        matrix_from_quaternion(p) @ matrix_from_quaternion(q),
        rtol=0,
        atol=4 * ATOL,
    )
    expected = (Rotation.from_quat(p) * Rotation.from_quat(q)).as_quat()
    np.testing.assert_allclose(
        up_to_sign(pq / np.linalg.norm(pq), expected), expected, rtol=0, atol=4 * ATOL
    )
    np.testing.assert_allclose(
        np.linalg.norm(pq), np.linalg.norm(p) * np.linalg.norm(q), rtol=1e-14
    )


def test_hamilton_units():
    i, j, k, one = np.eye(4)
    np.testing.assert_array_equal(quaternion_multiply(i, j), k)
    np.testing.assert_array_equal(quaternion_multiply(j, i), -k)
    np.testing.assert_array_equal(quaternion_multiply(j, k), i)
    np.testing.assert_array_equal(quaternion_multiply(k, i), j)
    np.testing.assert_array_equal(quaternion_multiply(i, i), -one)
    np.testing.assert_array_equal(quaternion_multiply(one, [1, 2, 3, 4]), [1, 2, 3, 4])


def test_multiply_broadcasting():
    p = random_quats((5,), seed=1)
    q = random_quats((2,), seed=2)
    assert quaternion_multiply(p[:, None], q[None]).shape == (5, 2, 4)
    assert quaternion_multiply(p, q[0]).shape == (5, 4)
    np.testing.assert_array_equal(quaternion_multiply(p, q[0])[3], quaternion_multiply(p[3], q[0]))


def test_conjugate_is_inverse():
    q = random_quats((3, 4), seed=6)
    qc = quaternion_conjugate(q)
    np.testing.assert_array_equal(qc, q * [-1, -1, -1, 1])
    np.testing.assert_allclose(
        quaternion_multiply(q, qc), np.broadcast_to(IDENTITY, q.shape), rtol=0, atol=2 * ATOL
    )
    np.testing.assert_allclose(
        matrix_from_quaternion(qc),
        np.swapaxes(matrix_from_quaternion(q), -1, -2),
        rtol=0,
        atol=ATOL,
    )
    np.testing.assert_array_equal(quaternion_conjugate([0, 0, 0, 0]), [0, 0, 0, 0])


# ----------------------------------------------------------------------------- slerp


@given(q0=quats, q1=quats, t=st.floats(0, 1))
def test_slerp_matches_scipy(q0, q1, t):
    result = slerp(q0, q1, t)
    expected = Slerp([0, 1], Rotation.from_quat([q0, q1]))([t]).as_quat()[0]
    np.testing.assert_allclose(up_to_sign(result, expected), expected, rtol=0, atol=1e-14)
    np.testing.assert_allclose(np.linalg.norm(result), 1.0, atol=ATOL)


def test_slerp_endpoints_constant_speed_and_shortest_path():
    q0, q1 = random_quats((2,), seed=8)
    q1 = q1 if q0 @ q1 > 0 else -q1
    t = np.linspace(0, 1, 11)
    path = slerp(q0, q1, t)
    assert path.shape == (11, 4)
    np.testing.assert_allclose(path[0], q0, atol=ATOL)
    np.testing.assert_allclose(path[-1], q1, atol=ATOL)
    # angle from q0 grows linearly in t (rotation angle = 2 * 4-vector angle)
    _, total = axis_angle_from_quaternion(quaternion_multiply(quaternion_conjugate(q0), q1))
    _, part = axis_angle_from_quaternion(quaternion_multiply(quaternion_conjugate(q0), path))
    np.testing.assert_allclose(part, t * total, rtol=0, atol=1e-14)
    # -q1 is the same orientation: the same (short) path, not the long way round
    np.testing.assert_allclose(slerp(q0, -q1, t), path, rtol=0, atol=2 * ATOL)
    np.testing.assert_allclose(slerp(3 * q0, 0.5 * q1, t), path, rtol=0, atol=2 * ATOL)


@pytest.mark.parametrize("gap", [0.0, 1e-300, 1e-15, 1e-12, 1e-8])
def test_slerp_nearly_equal_endpoints(gap):
    q0 = random_quats((), seed=10)
    q1 = q0 + gap * np.array([1.0, -2.0, 0.5, 0.3])
    t = np.array([0.0, 0.25, 0.5, 1.0, 1.5])
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no 0/0 RuntimeWarning
        result = slerp(q0, q1, t)
    lerp = (1 - t)[:, None] * q0 + t[:, None] * (q1 / np.linalg.norm(q1))
    lerp /= np.linalg.norm(lerp, axis=-1, keepdims=True)
    np.testing.assert_allclose(result, lerp, rtol=0, atol=2 * ATOL)


def test_slerp_broadcasting():
    q0 = random_quats((5,), seed=1)
    q1 = random_quats((5,), seed=2)
    assert slerp(q0, q1, 0.5).shape == (5, 4)
    assert slerp(q0[0], q1[0], np.zeros((2, 3))).shape == (2, 3, 4)
    assert slerp(q0[:, None], q1[0], np.zeros(7)).shape == (5, 7, 4)
    batch = slerp(q0, q1, np.linspace(0, 1, 5))
    for i, ti in enumerate(np.linspace(0, 1, 5)):
        np.testing.assert_allclose(batch[i], slerp(q0[i], q1[i], ti), rtol=0, atol=ATOL)


# ----------------------------------------------------------------------------- scalar_first


def test_scalar_first_everywhere():
    q = random_quats((4,), seed=12)
    p = random_quats((4,), seed=13)
    wxyz = q[..., [3, 0, 1, 2]]
    pwxyz = p[..., [3, 0, 1, 2]]

    def to_wxyz(x):
        return x[..., [3, 0, 1, 2]]

    R = matrix_from_quaternion(q)
    np.testing.assert_array_equal(matrix_from_quaternion(wxyz, scalar_first=True), R)
    np.testing.assert_array_equal(
        quaternion_from_matrix(R, scalar_first=True), to_wxyz(quaternion_from_matrix(R))
    )
    np.testing.assert_allclose(
        quaternion_from_matrix(R, scalar_first=True),
        Rotation.from_matrix(R).as_quat(canonical=True, scalar_first=True),
        rtol=0,
        atol=ATOL,
    )
    axis, angle = axis_angle_from_quaternion(q)
    axis_sf, angle_sf = axis_angle_from_quaternion(wxyz, scalar_first=True)
    np.testing.assert_array_equal(axis_sf, axis)
    np.testing.assert_array_equal(angle_sf, angle)
    np.testing.assert_array_equal(
        quaternion_from_axis_angle(axis, angle, scalar_first=True),
        to_wxyz(quaternion_from_axis_angle(axis, angle)),
    )
    np.testing.assert_array_equal(
        quaternion_multiply(pwxyz, wxyz, scalar_first=True), to_wxyz(quaternion_multiply(p, q))
    )
    np.testing.assert_array_equal(
        quaternion_conjugate(wxyz, scalar_first=True), to_wxyz(quaternion_conjugate(q))
    )
    np.testing.assert_array_equal(
        slerp(pwxyz, wxyz, 0.3, scalar_first=True), to_wxyz(slerp(p, q, 0.3))
    )
    # and the default really is scalar last: (1, 0, 0, 0) is a half turn about x, not identity
    np.testing.assert_array_equal(matrix_from_quaternion([1, 0, 0, 0]), np.diag([1, -1, -1]))
    np.testing.assert_array_equal(
        matrix_from_quaternion([1, 0, 0, 0], scalar_first=True), np.eye(3)
    )
