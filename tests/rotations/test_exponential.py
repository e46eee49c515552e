"""Tests of rotations.exponential: skew/unskew, exp/log on SO(3) and SE(3).

Oracles: scipy's Rotation (from_rotvec / as_rotvec), scipy.linalg.expm / logm, and mpmath's
matrix exponential at 50 digits where machine precision itself is in question.
"""

from __future__ import annotations

import importlib

import mpmath
import numpy as np
import pytest
import scipy.linalg
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays
from scipy.spatial.transform import Rotation

from rotations.exponential import exp_se3, exp_so3, log_se3, log_so3, skew, unskew
from rotations.homogeneous import homogeneous

exponential_module = importlib.import_module("rotations.exponential")

EPS = np.finfo(np.float64).eps
PI = np.pi

finite = st.floats(-10.0, 10.0, allow_nan=False, allow_infinity=False)
vectors = arrays(np.float64, 3, elements=finite)
# Rotation vectors with |w| up to 3 * sqrt(3) > pi: the exp side takes any angle.
rotvecs = arrays(np.float64, 3, elements=st.floats(-3.0, 3.0, allow_nan=False))
unit_axes = vectors.filter(lambda v: np.linalg.norm(v) > 1e-3).map(lambda v: v / np.linalg.norm(v))


def random_axes(rng, n):
    a = rng.normal(size=(n, 3))
    return a / np.linalg.norm(a, axis=-1, keepdims=True)


def se3_matrix(xi):
    """[xi] = [[[omega], v], [0, 0]] in se(3), 4x4."""
    M = np.zeros(np.shape(xi)[:-1] + (4, 4))
    M[..., :3, :3] = skew(np.asarray(xi)[..., :3])
    M[..., :3, 3] = np.asarray(xi)[..., 3:]
    return M


def mp_expm(M, digits=50):
    """The matrix exponential of a float matrix, in mpmath at ``digits`` digits, back to floats."""
    with mpmath.workdps(digits):
        E = mpmath.expm(mpmath.matrix(np.asarray(M).tolist()))
        return np.array(E.tolist(), dtype=float)


def assert_same_axis_up_to_sign(w, axis, atol):
    w_hat = w / np.linalg.norm(w, axis=-1, keepdims=True)
    np.testing.assert_allclose(np.linalg.norm(np.cross(w_hat, axis), axis=-1), 0.0, atol=atol)


# --- skew / unskew -------------------------------------------------------------------------------


@given(vectors, vectors)
def test_skew_is_the_cross_product_matrix(w, v):
    W = skew(w)
    np.testing.assert_allclose(W @ v, np.cross(w, v), rtol=0, atol=1e-13)
    np.testing.assert_array_equal(W.T, -W)
    np.testing.assert_array_equal(unskew(W), w)


def test_skew_unskew_batches_and_lists():
    assert skew([1, 2, 3]).tolist() == [[0, -3, 2], [3, 0, -1], [-2, 1, 0]]
    w = np.random.default_rng(0).normal(size=(2, 5, 3))
    W = skew(w)
    assert W.shape == (2, 5, 3, 3)
    np.testing.assert_array_equal(unskew(W), w)
    assert skew(np.zeros((0, 3))).shape == (0, 3, 3)


def test_unskew_tolerance_is_relative():
    w = np.array([1e-20, -2e-20, 3e-20])
    W = skew(w)
    np.testing.assert_array_equal(unskew(W), w)  # tiny but exactly skew: accepted
    noisy = W + np.diag([1e-31, 0, 0])  # 3e-11 relative: within 1e-9
    np.testing.assert_allclose(unskew(noisy), w, rtol=1e-15)
    with pytest.raises(ValueError, match=r"not skew-symmetric: max \|W \+ W\^T\| = 2e-28"):
        unskew(W + np.diag([1e-28, 0, 0]))  # 3e-9 relative
    # The symmetric part of a noisy matrix is averaged out, not copied.
    W2 = skew([1.0, 2.0, 3.0])
    W2[0, 1] += 1e-10
    np.testing.assert_allclose(unskew(W2), [1, 2, 3 - 0.5e-10], rtol=0, atol=1e-16)


def test_unskew_rejects_non_skew_and_names_the_batch_index():
    W = skew(np.ones((3, 3)))
    W[1] = np.eye(3)
    with pytest.raises(ValueError, match=r"unskew: W is not skew-symmetric.*batch index \(1,\)"):
        unskew(W)


# --- exp_so3 -------------------------------------------------------------------------------------


@given(rotvecs)
def test_exp_so3_matches_scipy(w):
    np.testing.assert_allclose(
        exp_so3(w), Rotation.from_rotvec(w).as_matrix(), rtol=0, atol=8 * EPS
    )


def test_exp_so3_matches_the_matrix_exponential_and_the_notes_rodrigues_form():
    rng = np.random.default_rng(1)
    axes = random_axes(rng, 20)
    angles = rng.uniform(-2 * PI, 2 * PI, size=20)
    w = axes * angles[:, None]
    R = exp_so3(w)
    # scipy's Pade expm is itself only good to ~2e-14 at |w| ~ 2 pi (ours: 2e-16, see the
    # 50-digit test below).
    np.testing.assert_allclose(R, scipy.linalg.expm(skew(w)), rtol=0, atol=1e-13)
    # Rot(w_hat, theta) = I + sin(theta)[w_hat] + (1 - cos theta)[w_hat]^2 (notes' section 8).
    K = skew(axes)
    s, c = np.sin(angles)[:, None, None], np.cos(angles)[:, None, None]
    np.testing.assert_allclose(R, np.eye(3) + s * K + (1 - c) * K @ K, rtol=0, atol=1e-15)
    # P(theta) = e^{[w_hat] theta} P(0) solves P' = [w_hat] P: d/dtheta R = [w_hat] R.
    h = 1e-6
    dR = (exp_so3(axes * (angles + h)[:, None]) - exp_so3(axes * (angles - h)[:, None])) / (2 * h)
    np.testing.assert_allclose(dR, K @ R, rtol=0, atol=1e-9)


def test_exp_so3_at_zero_is_exactly_the_identity():
    np.testing.assert_array_equal(exp_so3([0.0, 0.0, 0.0]), np.eye(3))
    np.testing.assert_array_equal(
        exp_so3(np.zeros((4, 2, 3))), np.broadcast_to(np.eye(3), (4, 2, 3, 3))
    )


@pytest.mark.parametrize("scale", [1e-300, 1e-100, 1e-12, 1e-10, 1e-8, 1e-6, 1e-4])
def test_exp_so3_tiny_angles_are_relatively_accurate(scale):
    rng = np.random.default_rng(2)
    w = random_axes(rng, 200) * scale
    R = exp_so3(w)
    # (R - R^T)/2 = (sin t / t) [w]: the first-order part carries w to the last digit.
    sinc = np.sin(scale) / scale
    np.testing.assert_allclose(unskew(0.5 * (R - np.swapaxes(R, -1, -2))), sinc * w, rtol=2 * EPS)
    # And the log gives w back with relative accuracy, where the notes' arccos loses it all.
    err = np.linalg.norm(log_so3(R) - w, axis=-1) / scale
    assert err.max() < 4 * EPS


@pytest.mark.parametrize("t", [1e-8, 0.3, 0.5, 1.0, PI - 1e-10, PI, PI + 1e-10, 5.0])
def test_exp_so3_against_50_digit_matrix_exponential(t):
    axis = np.array([2.0, -3.0, 6.0]) / 7.0
    w = axis * t
    np.testing.assert_allclose(exp_so3(w), mp_expm(skew(w)), rtol=0, atol=4 * EPS)  # a few ulps


# --- log_so3 -------------------------------------------------------------------------------------


@given(rotvecs)
def test_log_so3_matches_scipy_and_inverts_exp(w):
    R = Rotation.from_rotvec(w).as_matrix()
    v = log_so3(R)
    assert np.linalg.norm(v) <= PI * (1 + 4 * EPS)
    ref = Rotation.from_matrix(R).as_rotvec()
    if np.linalg.norm(ref) < PI - 1e-6:  # away from the sign ambiguity at pi
        np.testing.assert_allclose(v, ref, rtol=0, atol=16 * EPS)
    else:
        assert_same_axis_up_to_sign(v, ref / np.linalg.norm(ref), atol=1e-14)
    np.testing.assert_allclose(exp_so3(v), R, rtol=0, atol=1e-14)


@given(unit_axes, st.floats(0.0, PI - 1e-9))
def test_log_of_exp_is_the_identity_below_pi(axis, angle):
    w = axis * angle
    np.testing.assert_allclose(log_so3(exp_so3(w)), w, rtol=0, atol=8 * EPS * max(1.0, angle))


def test_log_so3_returns_axis_times_angle_not_the_unit_axis():
    # modern_robotics #22: the logarithm is [w_hat] theta, not [w_hat].
    R = exp_so3([0.0, 0.0, 2.0])
    np.testing.assert_allclose(log_so3(R), [0, 0, 2.0], rtol=0, atol=4 * EPS)
    rng = np.random.default_rng(3)
    R = Rotation.random(10, rng=rng).as_matrix()
    for Ri in R:
        np.testing.assert_allclose(
            skew(log_so3(Ri)), np.real(scipy.linalg.logm(Ri)), rtol=0, atol=1e-12
        )


def test_log_so3_of_the_identity_is_exactly_zero():
    np.testing.assert_array_equal(log_so3(np.eye(3)), [0.0, 0.0, 0.0])


@pytest.mark.parametrize("delta", [-1e-6, -1e-10, 0.0, 1e-10, 1e-6])
def test_log_so3_near_and_at_pi(delta):
    """Angle pi +- delta about random axes: the right angle, the right axis up to sign."""
    rng = np.random.default_rng(4)
    axes = random_axes(rng, 500)
    R = Rotation.from_rotvec(axes * (PI + delta)).as_matrix()
    w = log_so3(R)
    t = np.linalg.norm(w, axis=-1)
    assert t.max() <= PI * (1 + 4 * EPS)  # |axis * angle| with angle <= pi, to rounding
    np.testing.assert_allclose(t, PI - abs(delta), rtol=0, atol=8 * EPS)
    assert_same_axis_up_to_sign(w, axes, atol=4 * EPS)
    np.testing.assert_allclose(exp_so3(w), R, rtol=0, atol=1e-14)


def test_log_so3_of_exact_half_turns():
    """R = 2 a a^T - I is a rotation by exactly pi (the notes' formula divides 0 by 0 here)."""
    rng = np.random.default_rng(5)
    axes = np.concatenate((np.eye(3), -np.eye(3), random_axes(rng, 200)))
    R = 2 * axes[:, :, None] * axes[:, None, :] - np.eye(3)
    w = log_so3(R)
    np.testing.assert_allclose(np.linalg.norm(w, axis=-1), PI, rtol=0, atol=4 * EPS)
    assert_same_axis_up_to_sign(w, axes, atol=4 * EPS)
    np.testing.assert_allclose(exp_so3(w), R, rtol=0, atol=1e-14)


def test_so3_batches_keep_their_shape():
    rng = np.random.default_rng(6)
    w = rng.normal(size=(2, 3, 4, 3))
    R = exp_so3(w)
    assert R.shape == (2, 3, 4, 3, 3)
    assert log_so3(R).shape == (2, 3, 4, 3)
    np.testing.assert_allclose(exp_so3(log_so3(R)), R, rtol=0, atol=1e-14)
    assert exp_so3(np.zeros((0, 3))).shape == (0, 3, 3)


# --- exp_se3 / log_se3 ---------------------------------------------------------------------------


@given(rotvecs, vectors)
def test_exp_se3_matches_the_matrix_exponential(w, v):
    xi = np.concatenate((w, v))
    H = exp_se3(xi)
    np.testing.assert_allclose(H, scipy.linalg.expm(se3_matrix(xi)), rtol=0, atol=1e-13)
    np.testing.assert_array_equal(H[3], [0, 0, 0, 1])
    np.testing.assert_array_equal(H[:3, :3], exp_so3(w))


@pytest.mark.parametrize(
    "t", [0.0, 1e-12, 1e-6, 1e-3, 0.1, 0.5 - 1e-12, 0.5, 0.5 + 1e-12, 1.0, PI, 4.0]
)
def test_exp_se3_against_50_digits_across_the_series_switch(t):
    axis = np.array([2.0, -3.0, 6.0]) / 7.0
    xi = np.concatenate((axis * t, [0.3, -1.2, 2.5]))
    np.testing.assert_allclose(exp_se3(xi), mp_expm(se3_matrix(xi)), rtol=0, atol=4 * EPS)


@pytest.mark.parametrize(
    "t", [1e-12, 1e-6, 1e-3, 0.1, 0.5 - 1e-12, 0.5, 0.5 + 1e-12, 1.0, 2.0, PI - 1e-10]
)
def test_log_se3_of_a_50_digit_exponential_across_the_series_switch(t):
    axis = np.array([2.0, -3.0, 6.0]) / 7.0
    xi = np.concatenate((axis * t, [0.3, -1.2, 2.5]))
    np.testing.assert_allclose(log_se3(mp_expm(se3_matrix(xi))), xi, rtol=0, atol=16 * EPS)


def test_series_coefficients_are_the_taylor_coefficients():
    import sympy as sp

    x = sp.Symbol("x")
    closed = {
        "_C_SERIES": (x - sp.sin(x)) / x**3,
        "_D_SERIES": (1 - (x / 2) * sp.cot(x / 2)) / x**2,
    }
    for name, f in closed.items():
        coefficients = getattr(exponential_module, name)
        series = sp.series(f, x, 0, 2 * len(coefficients)).removeO()
        exact = [series.coeff(x, 2 * k) for k in range(len(coefficients))]
        assert list(coefficients) == [float(c) for c in exact], name
    # At the switch the truncated sums (at 40 digits, float coefficients) are within half an ulp.
    with mpmath.workdps(40):
        t = mpmath.mpf(exponential_module._SERIES_BELOW)
        c_exact = (t - mpmath.sin(t)) / t**3
        d_exact = (1 - (t / 2) * mpmath.cot(t / 2)) / t**2
        c = sum(a * t ** (2 * k) for k, a in enumerate(exponential_module._C_SERIES))
        d = sum(a * t ** (2 * k) for k, a in enumerate(exponential_module._D_SERIES))
        assert abs(c - c_exact) / c_exact < EPS / 2
        assert abs(d - d_exact) / d_exact < EPS / 2


def test_exp_se3_follows_modern_robotics_unit_screw_form():
    # e^{[S] theta} with a unit axis: p = (I theta + (1 - cos)[w] + (theta - sin)[w]^2) v.
    w = np.array([1.0, 2.0, 2.0]) / 3.0
    v = np.array([0.5, -1.0, 0.25])
    theta = 1.7
    K = skew(w)
    p = (np.eye(3) * theta + (1 - np.cos(theta)) * K + (theta - np.sin(theta)) * K @ K) @ v
    H = exp_se3(np.concatenate((w, v)) * theta)
    np.testing.assert_allclose(H[:3, 3], p, rtol=0, atol=1e-15)


def test_pure_translation_is_exact_both_ways():
    d = np.array([1.5, -2.25, 3.0])
    H = homogeneous(np.eye(3), d)
    np.testing.assert_array_equal(exp_se3(np.concatenate(([0, 0, 0], d))), H)
    np.testing.assert_array_equal(log_se3(H), np.concatenate(([0, 0, 0], d)))


@given(unit_axes, st.floats(0.0, PI - 1e-9), vectors)
def test_log_se3_inverts_exp_se3(axis, angle, v):
    xi = np.concatenate((axis * angle, v))
    scale = 1 + np.abs(v).max()
    np.testing.assert_allclose(log_se3(exp_se3(xi)), xi, rtol=0, atol=64 * EPS * scale)


def test_exp_se3_inverts_log_se3_on_random_transforms():
    rng = np.random.default_rng(7)
    R = Rotation.random(1000, rng=rng).as_matrix()
    H = homogeneous(R, rng.normal(scale=3.0, size=(1000, 3)))
    xi = log_se3(H)
    assert np.linalg.norm(xi[:, :3], axis=-1).max() <= PI * (1 + 4 * EPS)
    np.testing.assert_allclose(exp_se3(xi), H, rtol=0, atol=1e-14 * 3)
    for i in range(5):  # the real logarithm of H is [xi]
        np.testing.assert_allclose(
            se3_matrix(xi[i]), np.real(scipy.linalg.logm(H[i])), rtol=0, atol=1e-11
        )


@pytest.mark.parametrize("scale", [1e-12, 1e-8, 1e-4, 1e-2])
def test_se3_tiny_rotations_are_relatively_accurate(scale):
    rng = np.random.default_rng(8)
    omega = random_axes(rng, 200) * scale
    v = rng.normal(size=(200, 3))
    xi = log_se3(exp_se3(np.concatenate((omega, v), axis=-1)))
    err_w = np.linalg.norm(xi[:, :3] - omega, axis=-1) / scale
    assert err_w.max() < 4 * EPS
    np.testing.assert_allclose(xi[:, 3:], v, rtol=0, atol=8 * EPS)


@pytest.mark.parametrize("delta", [-1e-10, 0.0, 1e-10])
def test_se3_rotation_by_pi(delta):
    rng = np.random.default_rng(9)
    axes = random_axes(rng, 200)
    R = Rotation.from_rotvec(axes * (PI + delta)).as_matrix()
    H = homogeneous(R, rng.normal(size=(200, 3)))
    xi = log_se3(H)
    np.testing.assert_allclose(np.linalg.norm(xi[:, :3], axis=-1), PI - abs(delta), atol=8 * EPS)
    np.testing.assert_allclose(exp_se3(xi), H, rtol=0, atol=1e-14)
    # At exactly pi the [omega]^2 coefficient of V^{-1} is 1/pi^2 (cot(pi/2) = 0).
    w = np.array([0.0, 0.0, PI])
    H = homogeneous(exp_so3(w), [1.0, 2.0, 3.0])
    V_inv = np.eye(3) - 0.5 * skew(w) + skew(w) @ skew(w) / PI**2
    np.testing.assert_allclose(log_se3(H)[3:], V_inv @ [1.0, 2.0, 3.0], rtol=0, atol=1e-15)


def test_se3_batches_keep_their_shape():
    rng = np.random.default_rng(10)
    xi = rng.normal(size=(3, 1, 2, 6))
    H = exp_se3(xi)
    assert H.shape == (3, 1, 2, 4, 4)
    assert log_se3(H).shape == (3, 1, 2, 6)
    np.testing.assert_allclose(exp_se3(log_se3(H)), H, rtol=0, atol=1e-14)
    assert exp_se3([0, 0, 1, 0, 0, 0]).shape == (4, 4)


# --- bad input -----------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("call", "message"),
    [
        (lambda: skew([1, 2]), r"skew: w must have shape \(\.\.\., 3\)"),
        (lambda: skew([1, np.nan, 2]), "NaN or inf"),
        (lambda: skew("abc"), "must be numeric"),
        (lambda: unskew(np.eye(2)), r"W must have shape \(\.\.\., 3, 3\)"),
        (lambda: unskew(np.eye(3)), "not skew-symmetric"),
        (lambda: exp_so3([[1, 2, 3, 4]]), r"exp_so3: w must have shape \(\.\.\., 3\)"),
        (lambda: exp_so3([0, np.inf, 0]), "NaN or inf"),
        (lambda: log_so3(np.eye(4)), r"log_so3: R must have shape \(\.\.\., 3, 3\)"),
        (lambda: log_so3(np.diag([1.0, 1.0, -1.0])), r"log_so3: .*det = -1"),
        (lambda: log_so3(2 * np.eye(3)), r"log_so3: R is not a rotation matrix"),
        (lambda: log_so3(np.full((3, 3), np.nan)), "NaN or inf"),
        (lambda: exp_se3(np.zeros(3)), r"exp_se3: xi must have shape \(\.\.\., 6\)"),
        (lambda: exp_se3([0, 0, 0, 0, np.nan, 0]), "NaN or inf"),
        (lambda: log_se3(np.eye(3)), r"log_se3: H must have shape \(\.\.\., 4, 4\)"),
        (lambda: log_se3(np.ones((4, 4))), r"log_se3: the bottom row of H must be \[0, 0, 0, 1\]"),
        (lambda: log_se3(np.diag([1.0, 1.0, -1.0, 1.0])), "det = -1"),
    ],
)
def test_bad_input_says_what_is_wrong(call, message):
    with pytest.raises(ValueError, match=message):
        call()
