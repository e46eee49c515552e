"""Tests of rotations.symbolic: the sympy twins agree with the numeric package and with scipy."""

from __future__ import annotations

import numpy as np
import pytest
import sympy as sp
from scipy.spatial.transform import Rotation

from rotations import symbolic as sym
from rotations.euler import CONVENTIONS, euler_from_matrix, matrix_from_euler
from rotations.exponential import exp_so3, skew
from rotations.homogeneous import homogeneous
from rotations.quaternion import matrix_from_quaternion
from rotations.rotation_matrix import rot_x, rot_y, rot_z

NUMERIC = {"rot_x": rot_x, "rot_y": rot_y, "rot_z": rot_z}

t1, t2, t3 = ANGLES = sp.symbols("t1 t2 t3", real=True)
theta = sp.Symbol("theta", real=True)


def numeric(M) -> np.ndarray:
    return np.array(M.evalf(30).tolist(), dtype=float)


# --- elementary rotations ------------------------------------------------------------------------


@pytest.mark.parametrize("name", ["rot_x", "rot_y", "rot_z"])
def test_sympy_proves_the_elementary_rotations_are_rotations(name):
    R = getattr(sym, name)(theta)
    assert sp.simplify(R.T * R - sp.eye(3)) == sp.zeros(3, 3)
    assert sp.simplify(R.det()) == 1
    assert R.subs(theta, 0) == sp.eye(3)
    # The generator: dR/dtheta at 0 is [e_axis], the skew matrix of the axis (notes section 8).
    axis = {"rot_x": (1, 0, 0), "rot_y": (0, 1, 0), "rot_z": (0, 0, 1)}[name]
    assert sp.diff(R, theta).subs(theta, 0) == sym.skew(axis)


@pytest.mark.parametrize("name", ["rot_x", "rot_y", "rot_z"])
def test_elementary_rotations_match_numeric(name):
    values = np.random.default_rng(0).uniform(-4, 4, size=7)
    f = sp.lambdify(theta, getattr(sym, name)(theta), "numpy")
    for v in values:
        np.testing.assert_allclose(f(v), NUMERIC[name](v), rtol=0, atol=1e-15)


# --- matrix_from_euler: all 24 conventions -------------------------------------------------------


def scipy_sequence(axes, frame):
    """scipy's spelling: upper case = intrinsic (moving axes), lower case = extrinsic (fixed)."""
    return axes.upper() if frame == "moving" else axes.lower()


@pytest.mark.parametrize(("axes", "frame"), CONVENTIONS)
def test_euler_symbolic_agrees_with_numeric_and_scipy(axes, frame):
    assert len(CONVENTIONS) == 24
    R = sym.matrix_from_euler(ANGLES, axes, frame)
    f = sp.lambdify(ANGLES, R, "numpy")
    rng = np.random.default_rng(sum(map(ord, axes + frame)))
    points = rng.uniform(-np.pi, np.pi, size=(6, 3))
    points[0, 1] = 0.0 if axes[0] == axes[2] else np.pi / 2  # a gimbal-lock point too
    for angles in points:
        expected = matrix_from_euler(angles, axes, frame)
        np.testing.assert_allclose(f(*angles), expected, rtol=0, atol=1e-15)
        oracle = Rotation.from_euler(scipy_sequence(axes, frame), angles).as_matrix()
        np.testing.assert_allclose(f(*angles), oracle, rtol=0, atol=1e-14)


@pytest.mark.parametrize(("axes", "frame"), CONVENTIONS[:12])
def test_fixed_equals_moving_reversed_symbolically(axes, frame):
    fixed = sym.matrix_from_euler((t1, t2, t3), axes, "fixed")
    moving = sym.matrix_from_euler((t3, t2, t1), axes[::-1], "moving")
    assert fixed == moving  # the same product, factor for factor


def test_euler_product_order_and_degrees():
    a, b, g = sp.symbols("alpha beta gamma")
    assert sym.matrix_from_euler((g, b, a), "xyz", "fixed") == (
        sym.rot_z(a) * sym.rot_y(b) * sym.rot_x(g)
    )  # the notes' section 1: xyz(gamma, beta, alpha) = R_z(alpha) R_y(beta) R_x(gamma)
    assert sym.matrix_from_euler((a, b, g), "ZYX", "Moving") == (
        sym.rot_z(a) * sym.rot_y(b) * sym.rot_x(g)
    )
    assert sym.matrix_from_euler((90, 0, 0), "zyx", "fixed", degrees=True) == sp.Matrix(
        [[0, -1, 0], [1, 0, 0], [0, 0, 1]]
    )
    d = np.array([10.0, -75.0, 130.0])
    np.testing.assert_allclose(
        numeric(sym.matrix_from_euler(d.tolist(), "zyz", "moving", degrees=True)),
        matrix_from_euler(d, "zyz", "moving", degrees=True),
        rtol=0,
        atol=1e-15,
    )


def test_notes_section_4_zxz_has_rx_in_the_middle():
    # Erratum in the notes: R_{z'x'z'} = R_z(alpha) R_x(beta) R_z(gamma), not R_z R_y R_z.
    a, b, g = sp.symbols("alpha beta gamma")
    R = sym.matrix_from_euler((a, b, g), "zxz", "moving")
    assert R == sym.rot_z(a) * sym.rot_x(b) * sym.rot_z(g)
    assert sp.simplify(R - sym.rot_z(a) * sym.rot_y(b) * sym.rot_z(g)) != sp.zeros(3, 3)
    # The worked example's ^B R_G = [[0, 0, -1], [-1, 0, 0], [0, 1, 0]]: r33 = cos(beta) = 0,
    # r13 = sin(alpha) sin(beta) = -1 and r32 = sin(beta) cos(gamma) = 1, so
    # (alpha, beta, gamma) = (-pi/2, pi/2, 0), exactly, and the numeric extraction agrees.
    target = sp.Matrix([[0, 0, -1], [-1, 0, 0], [0, 1, 0]])
    assert R.subs({a: -sp.pi / 2, b: sp.pi / 2, g: 0}) == target
    np.testing.assert_allclose(
        euler_from_matrix(numeric(target), "zxz", "moving"),
        [-np.pi / 2, np.pi / 2, 0],
        rtol=0,
        atol=1e-15,
    )


# --- skew, exp_so3, matrix_from_quaternion, homogeneous ------------------------------------------


def test_skew_is_the_cross_product_matrix_and_matches_numeric():
    w = sp.Matrix(sp.symbols("w1:4"))
    v = sp.Matrix(sp.symbols("v1:4"))
    assert sym.skew(w) * v == w.cross(v)
    assert sym.skew(w).T == -sym.skew(w)
    np.testing.assert_array_equal(numeric(sym.skew([1, -2, 3.5])), skew([1, -2, 3.5]))


def test_exp_so3_symbolic_agrees_with_numeric():
    rng = np.random.default_rng(1)
    kx, ky, kz = k = sp.symbols("k_x k_y k_z", real=True)
    f = sp.lambdify((kx, ky, kz, theta), sym.exp_so3(k, theta), "numpy")
    for _ in range(20):
        axis = rng.normal(size=3)
        axis /= np.linalg.norm(axis)
        angle = rng.uniform(-2 * np.pi, 2 * np.pi)
        expected = exp_so3(axis * angle)
        # (the textbook form evaluates 1 - cos theta by subtraction: a few ulps, not one)
        np.testing.assert_allclose(f(*axis, angle), expected, rtol=0, atol=4e-15)
        # A numeric, non-unit axis is normalised.
        np.testing.assert_allclose(
            numeric(sym.exp_so3((3 * axis).tolist(), angle)), expected, rtol=0, atol=4e-15
        )


def test_exp_so3_is_the_matrix_exponential_and_rodrigues():
    # e^{[z] theta} computed by sympy itself is R_z(theta).
    E = (sym.skew((0, 0, 1)) * theta).exp()
    E = E.applyfunc(lambda e: e.rewrite(sp.cos))
    assert sp.simplify(E - sym.rot_z(theta)) == sp.zeros(3, 3)
    assert sp.simplify(sym.exp_so3((0, 0, 1), theta) - sym.rot_z(theta)) == sp.zeros(3, 3)
    # I + sin(theta)[k] + (1 - cos theta)[k]^2 for an exactly unit rational axis.
    k = (sp.Rational(2, 3), sp.Rational(-1, 3), sp.Rational(2, 3))
    K = sym.skew(k)
    rodrigues = sp.eye(3) + sp.sin(theta) * K + (1 - sp.cos(theta)) * K * K
    R = sym.exp_so3(k, theta)
    assert sp.simplify(R - rodrigues) == sp.zeros(3, 3)
    assert sp.simplify(R.T * R) == sp.eye(3)


def test_quaternion_of_axis_angle_is_exp_so3():
    # Notes section 6: q = (a sin(alpha/2), cos(alpha/2)) gives the rotation by alpha about a.
    a = (sp.Rational(6, 7), sp.Rational(2, 7), sp.Rational(-3, 7))
    s, c = sp.sin(theta / 2), sp.cos(theta / 2)
    q = (a[0] * s, a[1] * s, a[2] * s, c)
    diff = sym.matrix_from_quaternion(q) - sym.exp_so3(a, theta)
    assert sp.simplify(diff) == sp.zeros(3, 3)
    assert sym.matrix_from_quaternion((c, a[0] * s, a[1] * s, a[2] * s), scalar_first=True) == (
        sym.matrix_from_quaternion(q)
    )


@pytest.mark.parametrize("scalar_first", [False, True])
def test_matrix_from_quaternion_symbolic_agrees_with_numeric(scalar_first):
    rng = np.random.default_rng(2)
    x, y, z, w = q = sp.symbols("x y z w", real=True)
    order = (w, x, y, z) if scalar_first else q
    f = sp.lambdify(order, sym.matrix_from_quaternion(order, scalar_first=scalar_first), "numpy")
    for _ in range(20):
        qn = rng.normal(size=4)
        qn /= np.linalg.norm(qn)
        expected = matrix_from_quaternion(qn, scalar_first=scalar_first)
        np.testing.assert_allclose(f(*qn), expected, rtol=0, atol=1e-15)
        # Numeric quaternions are normalised, as in the numeric package; -q is the same rotation.
        np.testing.assert_allclose(
            numeric(sym.matrix_from_quaternion((-2.5 * qn).tolist(), scalar_first=scalar_first)),
            expected,
            rtol=0,
            atol=1e-15,
        )


def test_homogeneous_symbolic_agrees_with_numeric():
    a = sp.Symbol("alpha")
    d = sp.symbols("d1:4")
    H = sym.homogeneous(sym.rot_z(a), d)
    assert H.shape == (4, 4)
    assert H[3, :] == sp.Matrix([[0, 0, 0, 1]])
    f = sp.lambdify((a, *d), H, "numpy")
    np.testing.assert_allclose(
        f(0.7, 1.0, -2.0, 3.0),
        homogeneous(rot_z(0.7), [1.0, -2.0, 3.0]),
        rtol=0,
        atol=1e-15,
    )
    # The closed-form inverse [[R^T, -R^T d], [0, 1]] holds symbolically.
    R = sym.rot_z(a)
    H_inv = sym.homogeneous(R.T, -R.T * sp.Matrix(d))
    assert sp.simplify(H_inv * H) == sp.eye(4)


# --- bad input -----------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("call", "message"),
    [
        (lambda: sym.matrix_from_euler((t1, t2, t3), "xyw", "fixed"), "unknown axis sequence"),
        (lambda: sym.matrix_from_euler((t1, t2, t3), "xyz", "body"), "unknown frame"),
        (lambda: sym.matrix_from_euler((t1, t2), "xyz", "fixed"), "angles must have 3 entries"),
        (lambda: sym.matrix_from_euler(t1, "xyz", "fixed"), "sequence of 3 entries"),
        (lambda: sym.rot_x([1, 2]), "theta must be a"),
        (lambda: sym.rot_x(object()), "theta must be a number or a sympy expression"),
        (lambda: sym.skew(sp.Matrix([1, 2, 3, 4])), "w must have 3 entries"),
        (lambda: sym.exp_so3((0, 0, 0), theta), "axis has zero norm"),
        (lambda: sym.matrix_from_quaternion((0, 0, 0, 0)), "q has zero norm"),
        (lambda: sym.matrix_from_quaternion((1, 0, 0)), "q must have 4 entries"),
        (lambda: sym.homogeneous(sp.eye(4), (0, 0, 0)), "R must be a 3x3 matrix"),
        (lambda: sym.homogeneous(sp.eye(3), (0, 0)), "d must have 3 entries"),
    ],
)
def test_bad_input_says_what_is_wrong(call, message):
    with pytest.raises(ValueError, match=message):
        call()
