"""Quaternions, axes and rotation vectors of extreme norm: 1e-300 .. 1e300, subnormal, mixed.

Every function that reads a quaternion or an axis as a direction promises that any non-zero
norm means the rotation of its direction. Squaring raw components breaks that promise beyond
about 1e154 (the squares overflow to inf) and below about 1e-154 (they underflow to 0 or to a
subnormal number with few digits), so these tests go well past both ends. The oracles:

* exact expectations where the answer is known in closed form (a half turn about x is
  diag(1, -1, -1) to the last bit, whatever the scale of its quaternion);
* scipy's ``Rotation`` on the *normalised* input, the direction computed with mpmath at 50
  digits (independent of the package's own scaling), so scipy never sees an extreme norm;
* for exponential coordinates, the angle reduced modulo 2 pi with mpmath at 400 digits.

Zero is still no rotation (a clear ValueError), even next to extreme but valid items.
"""

import mpmath
import numpy as np
import pytest
from scipy.spatial.transform import Rotation, Slerp

from rotations.axis_angle import matrix_from_axis_angle
from rotations.exponential import exp_se3, exp_so3
from rotations.quaternion import (
    axis_angle_from_quaternion,
    matrix_from_quaternion,
    quaternion_from_axis_angle,
    slerp,
)
from rotations.rodrigues import rodrigues

# No warning either: no square overflows or underflows on the way.
pytestmark = pytest.mark.filterwarnings("error")

ATOL = 1e-15
SUBNORMALS = [5e-324, 1e-310]  # the smallest float (one bit), and one with 14 bits
SCALES = [1e-300, 1e-160, 1e160, 1e300, 1.7e308, *SUBNORMALS]
EXTREMES = [1e-300, 1e-200, 1e-160, 1e160, 1e200, 1e300]
# powers of two (2^-1074 is the smallest subnormal): scaling by them is exact, so the results
# must be the bits of the unscaled input
POWERS_OF_TWO = [2.0**-1074, 2.0**-1050, 2.0**-1000, 2.0**-530, 2.0**530, 2.0**1000, 2.0**1023]


def unit(x):
    """x / |x| for each row, normalised in mpmath at 50 digits (no overflow, no underflow)."""
    x = np.atleast_2d(np.asarray(x, dtype=float))
    out = np.empty_like(x)
    with mpmath.workdps(50):
        for i, row in enumerate(x):
            m = [mpmath.mpf(float(c)) for c in row]
            n = mpmath.sqrt(sum(c * c for c in m))
            out[i] = [float(c / n) for c in m]
    return out


def random_directions(n, dim, seed):
    v = np.random.default_rng(seed).normal(size=(n, dim))
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def mixed_batch(n, dim, seed):
    """n random directions, each times a scale drawn from the extremes, 1 and the subnormals.

    The direction of a subnormal item is what its rounded components say (it has few digits),
    which is why the oracle normalises the scaled input itself.
    """
    rng = np.random.default_rng(seed)
    scales = rng.choice(np.array([*EXTREMES, 1.0, *SUBNORMALS]), size=n)
    return random_directions(n, dim, seed) * scales[:, None]


# ---------------------------------------------------------------------------- quaternions


@pytest.mark.parametrize("c", SCALES)
def test_half_turns_at_any_scale(c):
    # The cases: 1e160 gave the identity, 1e-160 gave NaN.
    np.testing.assert_allclose(
        matrix_from_quaternion([c, 0, 0, 0]), np.diag([1.0, -1, -1]), rtol=0, atol=2 * ATOL
    )
    np.testing.assert_array_equal(matrix_from_quaternion([0, 0, 0, c]), np.eye(3))
    np.testing.assert_allclose(
        matrix_from_quaternion([c, c, 0, 0]),
        [[0.0, 1, 0], [1, 0, 0], [0, 0, -1]],
        rtol=0,
        atol=2 * ATOL,
    )
    np.testing.assert_allclose(
        matrix_from_quaternion([0, 0, 0, -c], scalar_first=True),
        np.diag([-1.0, -1, 1]),
        rtol=0,
        atol=2 * ATOL,
    )  # z = -c
    axis, angle = axis_angle_from_quaternion([c, 0, 0, 0])
    np.testing.assert_array_equal(axis, [1.0, 0, 0])
    assert angle == np.pi


@pytest.mark.parametrize("c", POWERS_OF_TWO)
def test_scaling_by_a_power_of_two_changes_no_bit(c):
    q = random_directions(30, 4, seed=0)
    np.testing.assert_array_equal(matrix_from_quaternion([c, 0, 0, 0]), np.diag([1.0, -1, -1]))
    np.testing.assert_array_equal(
        matrix_from_quaternion([c, c, 0, 0]), [[0.0, 1, 0], [1, 0, 0], [0, 0, -1]]
    )
    if c >= 2.0**-1000:  # (smaller ones turn the components of q into subnormals: rounded)
        np.testing.assert_array_equal(matrix_from_quaternion(q * c), matrix_from_quaternion(q))
        np.testing.assert_array_equal(
            axis_angle_from_quaternion(q * c)[0], axis_angle_from_quaternion(q)[0]
        )
        np.testing.assert_array_equal(
            matrix_from_axis_angle(q[:, :3] * c, 1.0), matrix_from_axis_angle(q[:, :3], 1.0)
        )


@pytest.mark.parametrize("c", SCALES)
def test_matrix_from_quaternion_matches_scipy_on_the_normalised_input(c):
    q = random_directions(50, 4, seed=1) * c
    expected = Rotation.from_quat(unit(q)).as_matrix()
    np.testing.assert_allclose(matrix_from_quaternion(q), expected, rtol=0, atol=2 * ATOL)


def test_mixed_batch_across_blocks_matches_scipy_and_keeps_ordinary_rows_bitwise():
    q = mixed_batch(5000, 4, seed=2)  # several kernel blocks, every one with extreme rows
    q[:1000] = random_directions(1000, 4, seed=3)  # one block of ordinary quaternions only
    R = matrix_from_quaternion(q)
    np.testing.assert_allclose(R, Rotation.from_quat(unit(q)).as_matrix(), rtol=0, atol=2 * ATOL)
    # the careful path rescales by powers of two, which changes no bit of an ordinary row
    np.testing.assert_array_equal(R[:1000], matrix_from_quaternion(q[:1000]))


def test_mixed_components_within_one_quaternion():
    # components 600 orders of magnitude apart: the small ones do not matter, the big one does
    q = np.array([[1e300, 1e-300, 0, 0], [1e-300, 0, 0, 1e-310], [1e154, 1e154, 1e154, 1e154]])
    expected = Rotation.from_quat(unit(q)).as_matrix()
    np.testing.assert_allclose(matrix_from_quaternion(q), expected, rtol=0, atol=2 * ATOL)


@pytest.mark.parametrize("c", SCALES)
def test_axis_angle_from_quaternion_at_any_scale(c):
    q = random_directions(50, 4, seed=4) * c
    axis, angle = axis_angle_from_quaternion(q)
    # as rotations (at a half turn, which the one-bit subnormals often are, a and -a are both
    # right), and as rotation vectors away from it
    np.testing.assert_allclose(
        Rotation.from_rotvec(axis * angle[:, None]).as_matrix(),
        Rotation.from_quat(unit(q)).as_matrix(),
        rtol=0,
        atol=8 * ATOL,
    )
    np.testing.assert_allclose(np.linalg.norm(axis, axis=-1), 1.0, rtol=0, atol=ATOL)
    if c not in SUBNORMALS:
        expected = Rotation.from_quat(unit(q)).as_rotvec()
        np.testing.assert_allclose(axis * angle[:, None], expected, rtol=0, atol=8 * ATOL)


@pytest.mark.parametrize("tiny", [1e-200, 1e-300, 5e-324])
def test_tiny_angle_next_to_a_unit_scalar_part(tiny):
    # |v| = 1e-200 squared is 0: the turn by 2e-200 about x must not become the identity
    axis, angle = axis_angle_from_quaternion([tiny, 0, 0, 1])
    np.testing.assert_array_equal(axis, [1.0, 0, 0])
    assert angle == 2 * tiny
    axis, angle = axis_angle_from_quaternion([0, 3 * tiny, -4 * tiny, 1])
    np.testing.assert_allclose(axis, [0, 0.6, -0.8], rtol=0, atol=ATOL if tiny > 1e-300 else 0.1)
    np.testing.assert_allclose(angle, 10 * tiny, rtol=1e-15 if tiny > 1e-300 else 0.2)


@pytest.mark.parametrize(
    ("c0", "c1"),
    [(1e-300, 1e300), (1e160, 1e-160), (5e-324, 1.0), (1e300, 1e300), (1e-160, 1e-160)],
)
def test_slerp_at_any_scale(c0, c1):
    # the case: slerp gave NaN
    p = random_directions(20, 4, seed=5)
    q = random_directions(20, 4, seed=6)
    if c0 == 5e-324:  # one bit: the only direction a subnormal this small can hold is an axis
        p = np.eye(4)[np.arange(20) % 4]
    t = np.linspace(0, 1, 20)  # (scipy's Slerp does not extrapolate)
    expected = np.array(
        [
            Slerp([0, 1], Rotation.from_quat([a, b]))([ti]).as_quat()[0]
            for a, b, ti in zip(unit(p * c0), unit(q * c1), t, strict=True)
        ]
    )
    out = slerp(p * c0, q * c1, t)
    sign = np.where(np.sum(out * expected, axis=-1) < 0, -1.0, 1.0)[:, None]
    np.testing.assert_allclose(out * sign, expected, rtol=0, atol=4 * ATOL)
    np.testing.assert_allclose(np.linalg.norm(out, axis=-1), 1.0, rtol=0, atol=ATOL)


# ---------------------------------------------------------------------------------- axes


@pytest.mark.parametrize("c", SCALES)
def test_axis_of_any_length_means_its_direction(c):
    # the case: matrix_from_axis_angle([1e200, 0, 0], 0.5) gave the identity
    np.testing.assert_allclose(
        matrix_from_axis_angle([c, 0, 0], 0.5),
        Rotation.from_rotvec([0.5, 0, 0]).as_matrix(),
        rtol=0,
        atol=ATOL,
    )
    a = random_directions(30, 3, seed=7) * c
    angle = np.linspace(-4, 4, 30)
    rotvec = unit(a) * angle[:, None]
    np.testing.assert_allclose(
        matrix_from_axis_angle(a, angle),
        Rotation.from_rotvec(rotvec).as_matrix(),
        rtol=0,
        atol=2 * ATOL,
    )
    q = quaternion_from_axis_angle(a, angle)
    expected = Rotation.from_rotvec(rotvec).as_quat()
    sign = np.where(np.sum(q * expected, axis=-1) < 0, -1.0, 1.0)[:, None]
    np.testing.assert_allclose(q * sign, expected, rtol=0, atol=2 * ATOL)
    v = random_directions(30, 3, seed=8)
    np.testing.assert_allclose(
        rodrigues(v, a, angle), Rotation.from_rotvec(rotvec).apply(v), rtol=0, atol=4 * ATOL
    )


def test_mixed_batch_of_axes():
    a = mixed_batch(3000, 3, seed=9)
    angle = np.random.default_rng(10).uniform(-np.pi, np.pi, 3000)
    expected = Rotation.from_rotvec(unit(a) * angle[:, None]).as_matrix()
    np.testing.assert_allclose(matrix_from_axis_angle(a, angle), expected, rtol=0, atol=2 * ATOL)


@pytest.mark.parametrize("c", [1e-300, 1e300])
def test_rodrigues_rotates_extreme_vectors_exactly_where_it_can(c):
    # v is not normalised (its length is kept), so an extreme v stays extreme, right to rounding
    out = rodrigues([c, 0, 0], [0, 0, 1e-300], np.pi / 2)
    np.testing.assert_allclose(out, [0, c, 0], rtol=0, atol=1e-16 * c)
    np.testing.assert_array_equal(rodrigues([c, 0, 0], [1e300, 0, 0], 1.0), [c, 0, 0])


# --------------------------------------------------------------- exponential coordinates


def reduced_angle(t):
    """t modulo 2 pi, from the exact value of the float t, with 400 digits (t up to 1e308)."""
    with mpmath.workdps(400):
        return float(mpmath.fmod(mpmath.mpf(float(t)), 2 * mpmath.pi))


@pytest.mark.parametrize("t", [1e160, 1e200, 1e300, 1.7e308])
def test_exp_so3_of_a_huge_angle_is_the_rotation_by_that_angle_mod_2pi(t):
    axes = np.eye(3)
    R = exp_so3(axes * t)  # |w| = t exactly, about x, y, z
    expected = Rotation.from_rotvec(axes * reduced_angle(t)).as_matrix()
    np.testing.assert_allclose(R, expected, rtol=0, atol=4 * ATOL)
    # Any direction: the angle mod 2 pi of a norm this large is not determined by the rounded
    # norm (one ulp of 1e160 is 1e144 radians), but R must be a rotation about that direction.
    w = random_directions(20, 3, seed=11) * t
    R = exp_so3(w)
    np.testing.assert_allclose(
        R @ np.swapaxes(R, -1, -2), np.broadcast_to(np.eye(3), R.shape), rtol=0, atol=4 * ATOL
    )
    np.testing.assert_allclose(np.linalg.det(R), 1.0, rtol=0, atol=4 * ATOL)
    a = unit(w)
    np.testing.assert_allclose(np.einsum("nij,nj->ni", R, a), a, rtol=0, atol=4 * ATOL)


@pytest.mark.parametrize("c", [1e-160, 1e-200, 1e-300, *SUBNORMALS])
def test_exp_so3_of_a_tiny_angle_is_first_order_exact(c):
    # R = I + [w] to rounding: the off-diagonal entries carry w to the last digit
    w = np.array([c, -2 * c, 3 * c])
    R = exp_so3(w)
    np.testing.assert_array_equal(np.diag(R), 1.0)
    # (subnormal entries carry an absolute rounding of 5e-324, a few of them here)
    atol = 0 if c not in SUBNORMALS else 4 * 5e-324
    np.testing.assert_allclose([R[2, 1], R[0, 2], R[1, 0]], w, rtol=0, atol=atol)
    np.testing.assert_allclose([R[1, 2], R[2, 0], R[0, 1]], -w, rtol=0, atol=atol)


@pytest.mark.parametrize("c", [1e-300, 1e-160, 1e160, 1e300, *SUBNORMALS])
def test_exp_se3_at_extreme_angles(c):
    v = np.array([1.0, 2.0, 3.0])
    H = exp_se3(np.concatenate(([c, 0, 0], v)))
    assert np.all(np.isfinite(H))
    t = reduced_angle(c)
    np.testing.assert_allclose(
        H[:3, :3], Rotation.from_rotvec([t, 0, 0]).as_matrix(), rtol=0, atol=4 * ATOL
    )
    # V v = v + (1 - cos c)/c [a] v + (1 - sin c / c) [a]^2 v with a = x: the x part of v is
    # kept; for tiny c the rest is v to rounding, for huge c it is rotated and scaled by 1/c
    with mpmath.workdps(400):
        cm = mpmath.mpf(c)
        b = (1 - mpmath.cos(cm)) / cm
        d = 1 - mpmath.sin(cm) / cm
        expected = [1.0, float(2 - 2 * d - 3 * b), float(3 - 3 * d + 2 * b)]
    np.testing.assert_allclose(H[:3, 3], expected, rtol=0, atol=8 * ATOL)
    np.testing.assert_array_equal(H[3], [0, 0, 0, 1])


# ------------------------------------------------------------------- zero is still an error


@pytest.mark.parametrize(
    "call",
    [
        lambda z: matrix_from_quaternion(z),
        lambda z: axis_angle_from_quaternion(z),
        lambda z: slerp(z, [0, 0, 0, 1], 0.5),
    ],
)
def test_zero_quaternion_next_to_extreme_ones_is_a_clear_error(call):
    batch = np.array([[1e-300, 0, 0, 0], [5e-324, 0, 0, 0], [0, 0, 0, 0], [1e300, 0, 0, 0]])
    with pytest.raises(ValueError, match="has zero norm; a rotation quaternion needs a non-zero"):
        call(batch)


@pytest.mark.parametrize(
    "call",
    [
        lambda z: matrix_from_axis_angle(z, 1.0),
        lambda z: quaternion_from_axis_angle(z, 1.0),
        lambda z: rodrigues([1, 0, 0], z, 1.0),
    ],
)
def test_zero_axis_next_to_extreme_ones_is_a_clear_error(call):
    batch = np.array([[1e-300, 0, 0], [0, 5e-324, 0], [0, 0, 0], [1e300, 0, 0]])
    with pytest.raises(ValueError, match="has zero norm; a rotation axis needs a non-zero"):
        call(batch)


def test_nan_and_inf_are_still_reported_as_such_on_the_fast_path():
    for bad in (np.nan, np.inf, -np.inf):
        q = np.tile([0.0, 0, 0, 1], (5000, 1))
        q[4321, 2] = bad
        with pytest.raises(
            ValueError,
            match=r"q contains NaN or inf \(1 entries, first at index "
            r"\(4321, 2\)\)",
        ):
            matrix_from_quaternion(q)


def test_largest_finite_components_are_a_rotation():
    big = np.finfo(float).max
    np.testing.assert_allclose(
        matrix_from_quaternion([big, big, big, -big]),
        matrix_from_quaternion([1, 1, 1, -1]),
        rtol=0,
        atol=2 * ATOL,
    )
    np.testing.assert_allclose(
        matrix_from_axis_angle([big, big, 0], np.pi),
        [[0, 1, 0], [1, 0, 0], [0, 0, -1]],
        rtol=0,
        atol=ATOL,
    )


def test_an_angle_beyond_the_largest_float_is_a_clear_error():
    big = np.finfo(float).max
    np.testing.assert_allclose(
        exp_so3([big, 0, 0]),
        Rotation.from_rotvec([reduced_angle(big), 0, 0]).as_matrix(),
        rtol=0,
        atol=4 * ATOL,
    )
    for call in (
        lambda: exp_so3([[0, 0, 1], [big, big, 0]]),
        lambda: exp_se3([big, big, 0, 1, 2, 3]),
    ):
        with pytest.raises(ValueError, match="norm .the angle. exceeds the largest float"):
            call()
