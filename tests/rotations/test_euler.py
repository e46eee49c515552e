"""Tests of rotations.euler: the 24 angle-set conventions and gimbal lock.

Oracle: scipy's ``Rotation`` (tests only). scipy's lower-case sequences are extrinsic (our
"fixed"), upper-case ones intrinsic (our "moving"), with the angles in the same order as ours.
"""

from __future__ import annotations

import contextlib
import itertools
import warnings

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from rotations.euler import (
    AXES,
    CONVENTIONS,
    FRAMES,
    GIMBAL_LOCK_TOL,
    PROPER_EULER_AXES,
    TAIT_BRYAN_AXES,
    GimbalLockWarning,
    describe_convention,
    euler_from_matrix,
    matrix_from_euler,
)
from rotations.rotation_matrix import rot_x, rot_y, rot_z

PI = np.pi
REBUILD_TOL = 1e-13  # the module's promise: Frobenius norm of the rebuild error
DISTANCES = (0.0, 1e-15, 1e-12, 1e-10, 1e-8, 1e-6)  # of the middle angle from gimbal lock
ELEMENTARY = {"x": rot_x, "y": rot_y, "z": rot_z}

conventions = pytest.mark.parametrize(("axes", "frame"), CONVENTIONS, ids="-".join)


def scipy_seq(axes: str, frame: str) -> str:
    return axes if frame == "fixed" else axes.upper()


def is_proper(axes: str) -> bool:
    return axes[0] == axes[2]


def frobenius(A, B) -> np.ndarray:
    return np.linalg.norm(np.asarray(A) - np.asarray(B), axis=(-2, -1))


def rebuild_error(R, axes, frame) -> float:
    """Worst Frobenius distance between R and the matrix of its extracted angles."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", GimbalLockWarning)
        angles = euler_from_matrix(R, axes, frame)
    return float(frobenius(matrix_from_euler(angles, axes, frame), R).max())


def angle_difference(a, b) -> np.ndarray:
    """|a - b| modulo 2 pi (so that pi and -pi are 0 apart)."""
    return np.abs(np.angle(np.exp(1j * (np.asarray(a) - np.asarray(b)))))


def lock_angles(axes: str, distance: float, n: int, rng) -> np.ndarray:
    """(4, n, 3) angles whose middle angle is ``distance`` from a gimbal lock of ``axes``.

    The four families: both locks (Tait-Bryan -pi/2 and +pi/2, proper Euler 0 and pi), each
    approached from both sides; the first and third angles are random.
    """
    locks = (0.0, PI) if is_proper(axes) else (-PI / 2, PI / 2)
    t = rng.uniform(-PI, PI, (4, n, 3))
    for m, (lock, side) in enumerate(itertools.product(locks, (1.0, -1.0))):
        t[m, :, 1] = lock + side * distance
    return t


@contextlib.contextmanager
def no_gimbal_warning():
    """A context in which a GimbalLockWarning fails the test."""
    with warnings.catch_warnings():
        warnings.simplefilter("error", GimbalLockWarning)
        yield


# --------------------------------------------------------------------------- the conventions


def test_axes_frames_conventions():
    assert len(set(AXES)) == 12 and all(len(a) == 3 and set(a) <= set("xyz") for a in AXES)
    assert all(a[0] != a[1] != a[2] for a in AXES)  # no axis repeated twice in a row
    assert set(TAIT_BRYAN_AXES) == {"".join(p) for p in itertools.permutations("xyz")}
    assert all(is_proper(a) for a in PROPER_EULER_AXES) and len(PROPER_EULER_AXES) == 6
    assert FRAMES == ("fixed", "moving")
    assert len(set(CONVENTIONS)) == 24
    # documented order: the 12 fixed ones in the order of AXES, then the 12 moving ones
    assert CONVENTIONS[:12] == tuple((a, "fixed") for a in AXES)
    assert CONVENTIONS[12:] == tuple((a, "moving") for a in AXES)


def test_describe_convention():
    assert describe_convention("zyx", "moving") == "Z-Y'-X'' Euler angles about the moving axes"
    assert describe_convention("XYZ", "Fixed") == (
        "X-Y-Z fixed angles about the axes of the fixed frame"
    )
    assert describe_convention("ZxZ", "MOVING") == describe_convention("zxz", "moving")
    assert len({describe_convention(a, f) for a, f in CONVENTIONS}) == 24
    with pytest.raises(ValueError, match="describe_convention: unknown axis sequence"):
        describe_convention("xyy", "fixed")


# --------------------------------------------------------------------------- matrix_from_euler


@conventions
def test_matrix_from_euler_matches_scipy(axes, frame):
    t = np.random.default_rng(1).uniform(-7, 7, (500, 3))  # also beyond +-pi
    R = matrix_from_euler(t, axes, frame)
    expected = Rotation.from_euler(scipy_seq(axes, frame), t).as_matrix()
    assert R.shape == (500, 3, 3)
    assert np.abs(R - expected).max() < 1e-14


@conventions
def test_matrix_from_euler_is_the_product_of_the_notes(axes, frame):
    """fixed: R = R_a3(t3) R_a2(t2) R_a1(t1); moving: R = R_a1(t1) R_a2(t2) R_a3(t3)."""
    t = np.random.default_rng(2).uniform(-PI, PI, (20, 3))
    R1, R2, R3 = (ELEMENTARY[a](t[:, n]) for n, a in enumerate(axes))
    expected = R3 @ R2 @ R1 if frame == "fixed" else R1 @ R2 @ R3
    np.testing.assert_allclose(matrix_from_euler(t, axes, frame), expected, rtol=0, atol=1e-15)


def test_notes_fixed_xyz_formula():
    """The notes' section 1: A_B R ~ xyz(gamma, beta, alpha) = R_z(alpha) R_y(beta) R_x(gamma)."""
    gamma, beta, alpha = 0.3, -1.1, 2.5
    expected = rot_z(alpha) @ rot_y(beta) @ rot_x(gamma)
    np.testing.assert_allclose(
        matrix_from_euler([gamma, beta, alpha], "xyz", "fixed"), expected, atol=1e-15
    )
    # ... which is the Z-Y'-X'' Euler angle set (alpha, beta, gamma) about the moving axes
    np.testing.assert_allclose(
        matrix_from_euler([alpha, beta, gamma], "zyx", "moving"), expected, atol=1e-15
    )


@conventions
def test_fixed_equals_reversed_moving(axes, frame):
    """fixed (axes, t) == moving (reversed axes, reversed t), and the other way round."""
    t = np.random.default_rng(3).uniform(-PI, PI, (50, 3))
    other = "moving" if frame == "fixed" else "fixed"
    np.testing.assert_allclose(
        matrix_from_euler(t, axes, frame),
        matrix_from_euler(t[:, ::-1], axes[::-1], other),
        rtol=0,
        atol=1e-15,
    )


@given(
    convention=st.sampled_from(CONVENTIONS),
    t=st.tuples(*[st.floats(-10, 10, allow_nan=False)] * 3),
)
def test_matrix_from_euler_is_a_rotation_and_matches_scipy(convention, t):
    axes, frame = convention
    R = matrix_from_euler(list(t), axes, frame)
    assert R.shape == (3, 3)
    np.testing.assert_allclose(R.T @ R, np.eye(3), atol=1e-15)
    assert np.linalg.det(R) == pytest.approx(1.0, abs=1e-15)
    expected = Rotation.from_euler(scipy_seq(axes, frame), t).as_matrix()
    assert np.abs(R - expected).max() < 1e-14


def test_matrix_from_euler_degrees():
    t = np.random.default_rng(4).uniform(-180, 180, (10, 3))
    for axes, frame in CONVENTIONS[::5]:
        np.testing.assert_allclose(
            matrix_from_euler(t, axes, frame, degrees=True),
            matrix_from_euler(np.deg2rad(t), axes, frame),
            rtol=0,
            atol=1e-15,
        )
    np.testing.assert_allclose(
        matrix_from_euler([0, 90, 0], "xyz", "fixed", degrees=True),
        [[0, 0, 1], [0, 1, 0], [-1, 0, 0]],
        atol=1e-15,
    )


@pytest.mark.parametrize("shape", [(), (7,), (2, 3), (0,)])
def test_matrix_from_euler_batch_shapes(shape):
    t = np.random.default_rng(5).uniform(-PI, PI, shape + (3,))
    R = matrix_from_euler(t, "zyz", "moving")
    assert R.shape == shape + (3, 3)
    for idx in np.ndindex(*shape):
        np.testing.assert_array_equal(R[idx], matrix_from_euler(t[idx], "zyz", "moving"))


def test_matrix_from_euler_accepts_lists_and_ints():
    np.testing.assert_allclose(
        matrix_from_euler([[0, 0, 0], [1, 2, 3]], "xyz", "fixed"),
        matrix_from_euler(np.array([[0.0, 0, 0], [1, 2, 3]]), "xyz", "fixed"),
    )


# --------------------------------------------------------------------------- euler_from_matrix


def random_rotations(n: int, seed: int) -> np.ndarray:
    return Rotation.random(n, random_state=seed).as_matrix()


def assert_in_ranges(angles, axes, degrees=False):
    half_turn = 180.0 if degrees else PI
    first, middle, third = angles[..., 0], angles[..., 1], angles[..., 2]
    assert np.all((first > -half_turn) & (first <= half_turn))
    assert np.all((third > -half_turn) & (third <= half_turn))
    if is_proper(axes):
        assert np.all((middle >= 0) & (middle <= half_turn))
    else:
        assert np.all((middle >= -half_turn / 2) & (middle <= half_turn / 2))


@conventions
def test_round_trip_random_rotations(axes, frame):
    R = random_rotations(2000, seed=10)
    with no_gimbal_warning():
        angles = euler_from_matrix(R, axes, frame)
    assert angles.shape == (2000, 3)
    assert_in_ranges(angles, axes)
    assert frobenius(matrix_from_euler(angles, axes, frame), R).max() < REBUILD_TOL


@conventions
def test_recovers_the_angles_and_agrees_with_scipy_away_from_lock(axes, frame):
    """Where the angles are unique (inside the ranges, away from lock) they come back exactly."""
    rng = np.random.default_rng(11)
    t = rng.uniform(-PI + 1e-3, PI - 1e-3, (1000, 3))
    t[:, 1] = rng.uniform(1e-3, PI - 1e-3, 1000) - (0.0 if is_proper(axes) else PI / 2)
    R = matrix_from_euler(t, axes, frame)
    with no_gimbal_warning():
        angles = euler_from_matrix(R, axes, frame)
    assert np.abs(angles - t).max() < 1e-12
    theirs = Rotation.from_matrix(R).as_euler(scipy_seq(axes, frame))
    assert angle_difference(angles, theirs).max() < 1e-12


@given(
    convention=st.sampled_from(CONVENTIONS),
    q=st.tuples(*[st.floats(-1, 1, allow_nan=False)] * 4).filter(lambda q: np.dot(q, q) > 1e-6),
)
def test_round_trip_hypothesis(convention, q):
    axes, frame = convention
    R = Rotation.from_quat(q).as_matrix()  # any rotation, including exact half turns
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", GimbalLockWarning)
        angles = euler_from_matrix(R, axes, frame)
    assert angles.shape == (3,)
    assert_in_ranges(angles, axes)
    assert frobenius(matrix_from_euler(angles, axes, frame), R) < REBUILD_TOL


@given(
    convention=st.sampled_from(CONVENTIONS),
    outer=st.tuples(st.floats(-PI, PI), st.floats(-PI, PI)),
    lock=st.integers(0, 1),
    distance=st.sampled_from(DISTANCES) | st.floats(0, 1e-5),
    side=st.sampled_from([-1.0, 1.0]),
)
def test_round_trip_near_lock_hypothesis(convention, outer, lock, distance, side):
    axes, frame = convention
    locks = (0.0, PI) if is_proper(axes) else (-PI / 2, PI / 2)
    t = [outer[0], locks[lock] + side * distance, outer[1]]
    R = matrix_from_euler(t, axes, frame)
    assert rebuild_error(R, axes, frame) < REBUILD_TOL


@conventions
def test_round_trip_near_gimbal_lock(axes, frame):
    """Distances 0, 1e-15, ..., 1e-6 from both locks, from both sides: rebuild to 1e-13."""
    rng = np.random.default_rng(12)
    for distance in DISTANCES:
        t = lock_angles(axes, distance, 100, rng)
        R = matrix_from_euler(t, axes, frame)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", GimbalLockWarning)
            angles = euler_from_matrix(R, axes, frame)
        assert_in_ranges(angles, axes)
        err = frobenius(matrix_from_euler(angles, axes, frame), R).max()
        assert err < REBUILD_TOL, f"distance {distance:g}: rebuild error {err:.2e}"


@conventions
def test_round_trip_near_gimbal_lock_with_rounding_noise(axes, frame):
    """Matrices off SO(3) by rounding: perturbed by ~1e-15, or built by several products."""
    rng = np.random.default_rng(13)
    noisy_identity = rot_x(0.7) @ rot_y(-1.3) @ rot_z(2.9) @ rot_z(-2.9) @ rot_y(1.3) @ rot_x(-0.7)
    assert 0 < np.abs(noisy_identity - np.eye(3)).max() < 1e-14
    for distance in DISTANCES:
        R = matrix_from_euler(lock_angles(axes, distance, 100, rng), axes, frame)
        perturbed = R + 1e-15 * rng.standard_normal(R.shape)
        assert rebuild_error(perturbed, axes, frame) < REBUILD_TOL
        assert rebuild_error(R @ noisy_identity, axes, frame) < REBUILD_TOL
        assert rebuild_error(noisy_identity @ R, axes, frame) < REBUILD_TOL


# --------------------------------------------------------------------------- gimbal lock


@conventions
def test_gimbal_lock_warns_once_and_zeroes_the_third_angle(axes, frame):
    rng = np.random.default_rng(14)
    t = lock_angles(axes, 0.0, 25, rng).reshape(-1, 3)  # 100 rotations exactly at lock
    R = matrix_from_euler(t, axes, frame)
    with pytest.warns(GimbalLockWarning) as record:
        angles = euler_from_matrix(R, axes, frame)
    assert len(record) == 1
    message = str(record[0].message)
    assert "100 of 100" in message and describe_convention(axes, frame) in message
    assert record[0].filename == __file__  # points at the caller, not at the library
    np.testing.assert_array_equal(angles[:, 2], 0.0)
    assert_in_ranges(angles, axes)
    assert frobenius(matrix_from_euler(angles, axes, frame), R).max() < 1e-14


@conventions
def test_no_gimbal_warning_near_lock(axes, frame):
    """1e-12 away (and 1e-6 away) the angles are computed by the general formula, no warning."""
    rng = np.random.default_rng(15)
    for distance in (1e-12, 1e-6):
        R = matrix_from_euler(lock_angles(axes, distance, 25, rng), axes, frame)
        with no_gimbal_warning():
            angles = euler_from_matrix(R, axes, frame)
        assert np.all(angles[..., 2] != 0.0)


def test_gimbal_lock_in_a_mixed_batch():
    rng = np.random.default_rng(16)
    locked = matrix_from_euler(lock_angles("zyz", 0.0, 3, rng).reshape(-1, 3), "zyz", "moving")
    R = np.concatenate([random_rotations(8, seed=17), locked])  # 8 free, 12 locked
    with pytest.warns(GimbalLockWarning, match="12 of 20 rotations") as record:
        angles = euler_from_matrix(R, "zyz", "moving")
    assert len(record) == 1
    assert np.all(angles[:8, 2] != 0.0) and np.all(angles[8:, 2] == 0.0)


LOCKED_FIRST_ANGLE = [
    # (axes, frame, middle angle at lock, first angle when the third is 0)
    ("zyz", "moving", 0.0, lambda t1, t3: t1 + t3),
    ("zyz", "fixed", 0.0, lambda t1, t3: t1 + t3),
    ("zyz", "moving", PI, lambda t1, t3: t1 - t3),
    ("zyz", "fixed", PI, lambda t1, t3: t1 - t3),
    ("zyx", "moving", PI / 2, lambda t1, t3: t1 - t3),
    ("zyx", "moving", -PI / 2, lambda t1, t3: t1 + t3),
    ("xyz", "fixed", PI / 2, lambda t1, t3: t1 - t3),
    ("xyz", "fixed", -PI / 2, lambda t1, t3: t1 + t3),
]


@pytest.mark.parametrize(("axes", "frame", "middle", "expected"), LOCKED_FIRST_ANGLE)
def test_first_angle_carries_the_locked_rotation(axes, frame, middle, expected):
    """E.g. R_z(t1) R_y(0) R_z(t3) = R_z(t1 + t3): at lock the first angle is t1 + t3."""
    t1, t3 = np.meshgrid(np.linspace(-3, 3, 7), np.linspace(-3, 3, 7))
    t = np.stack([t1, np.full_like(t1, middle), t3], axis=-1)
    with pytest.warns(GimbalLockWarning):
        angles = euler_from_matrix(matrix_from_euler(t, axes, frame), axes, frame)
    assert angle_difference(angles[..., 0], expected(t1, t3)).max() < 1e-14
    assert np.abs(angles[..., 1] - middle).max() < 1e-15
    np.testing.assert_array_equal(angles[..., 2], 0.0)


def test_identity_and_exact_matrices():
    with no_gimbal_warning():
        for axes in TAIT_BRYAN_AXES:
            for frame in FRAMES:
                np.testing.assert_array_equal(euler_from_matrix(np.eye(3), axes, frame), 0.0)
    with pytest.warns(GimbalLockWarning, match="1 of 1"):  # identity: proper Euler locked
        np.testing.assert_array_equal(euler_from_matrix(np.eye(3), "zyz", "moving"), 0.0)
    # the notes' example: Z-X'-Z'' of the rotation block of B_H_G, an exact integer matrix
    B_R_G = [[0, 0, -1], [-1, 0, 0], [0, 1, 0]]
    with no_gimbal_warning():
        np.testing.assert_allclose(
            euler_from_matrix(B_R_G, "zxz", "moving", degrees=True), [-90, 90, 0], atol=1e-13
        )
    # a half turn about x at the +-pi boundary comes back as +pi, not -pi
    with no_gimbal_warning():
        np.testing.assert_allclose(euler_from_matrix(rot_x(PI), "xyz", "fixed"), [PI, 0, 0])


@conventions
def test_degrees(axes, frame):
    R = random_rotations(200, seed=18)
    radians = euler_from_matrix(R, axes, frame)
    degrees = euler_from_matrix(R, axes, frame, degrees=True)
    np.testing.assert_allclose(degrees, np.rad2deg(radians), rtol=0, atol=1e-12)
    assert_in_ranges(degrees, axes, degrees=True)
    rebuilt = matrix_from_euler(degrees, axes, frame, degrees=True)
    assert frobenius(rebuilt, R).max() < REBUILD_TOL


@pytest.mark.parametrize("shape", [(), (7,), (2, 3), (0,)])
def test_euler_from_matrix_batch_shapes(shape):
    n = int(np.prod(shape))
    R = random_rotations(max(n, 1), seed=19)[:n].reshape(shape + (3, 3))
    angles = euler_from_matrix(R, "xyz", "moving")
    assert angles.shape == shape + (3,)
    for idx in np.ndindex(*shape):
        np.testing.assert_array_equal(angles[idx], euler_from_matrix(R[idx], "xyz", "moving"))


def test_euler_from_matrix_accepts_lists_and_case():
    R = matrix_from_euler([0.1, 0.2, 0.3], "zyx", "moving")
    expected = euler_from_matrix(R, "zyx", "moving")
    np.testing.assert_array_equal(euler_from_matrix(R.tolist(), "ZYX", "Moving"), expected)
    np.testing.assert_allclose(expected, [0.1, 0.2, 0.3], atol=1e-15)


def test_gimbal_lock_tolerance_is_at_rounding_level():
    assert 1e-16 < GIMBAL_LOCK_TOL < 1e-14


# --------------------------------------------------------------------------- bad input


@pytest.mark.parametrize("axes", ["xyy", "xx", "xyzx", "abc", "", "x y z", None, 123, ["x"]])
def test_unknown_axes(axes):
    for call in (
        lambda: matrix_from_euler([0, 0, 0], axes, "fixed"),
        lambda: euler_from_matrix(np.eye(3), axes, "fixed"),
    ):
        with pytest.raises(ValueError, match="unknown axis sequence") as info:
            call()
        assert all(a in str(info.value) for a in AXES), "the message lists the valid sequences"


@pytest.mark.parametrize("frame", ["world", "intrinsic", "extrinsic", "", None, 1])
def test_unknown_frame(frame):
    for call in (
        lambda: matrix_from_euler([0, 0, 0], "xyz", frame),
        lambda: euler_from_matrix(np.eye(3), "xyz", frame),
    ):
        with pytest.raises(ValueError, match="unknown frame.*'fixed'.*'moving'"):
            call()


@pytest.mark.parametrize("angles", [[0, 0], [[0, 0, 0, 0]], 0.5, np.zeros((3, 2))])
def test_matrix_from_euler_bad_shape(angles):
    expected = r"matrix_from_euler: angles must have shape \(\.\.\., 3\)"
    with pytest.raises(ValueError, match=expected):
        matrix_from_euler(angles, "xyz", "fixed")


def test_bad_values():
    with pytest.raises(ValueError, match="matrix_from_euler: angles contains NaN"):
        matrix_from_euler([0, np.nan, 0], "xyz", "fixed")
    with pytest.raises(ValueError, match="matrix_from_euler: angles must be numeric"):
        matrix_from_euler(["a", "b", "c"], "xyz", "fixed")
    R = np.eye(3)
    R[1, 1] = np.nan
    with pytest.raises(ValueError, match="euler_from_matrix: R contains NaN"):
        euler_from_matrix(R, "xyz", "fixed")
    with pytest.raises(ValueError, match=r"euler_from_matrix: R must have shape \(\.\.\., 3, 3\)"):
        euler_from_matrix(np.eye(4), "xyz", "fixed")


def test_not_a_rotation():
    with pytest.raises(ValueError, match=r"euler_from_matrix: R is not a rotation matrix"):
        euler_from_matrix(2 * np.eye(3), "zyz", "moving")
    with pytest.raises(ValueError, match="euler_from_matrix: R has det = -1"):
        euler_from_matrix(np.diag([1.0, 1.0, -1.0]), "zyz", "moving")
    R = random_rotations(5, seed=20)
    R[3] += 1e-4
    with pytest.raises(ValueError, match=r"worst at batch index \(3,\)"):
        euler_from_matrix(R, "zyz", "moving")
