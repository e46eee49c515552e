"""Unit tests of the quaternion checks (order (x, y, z, w), scalar last)."""

import numpy as np
import pytest

import rotations
from autograder.checks import (
    check_matrix_from_quaternion,
    check_quaternion_from_axis_angle,
    check_quaternion_from_matrix,
    check_quaternion_multiply,
    check_slerp,
)

WXYZ = [3, 0, 1, 2]


def failure(check, *args, **kwargs) -> str:
    with pytest.raises(AssertionError) as info:
        check(*args, **kwargs)
    return str(info.value)


@pytest.mark.parametrize("hidden", [False, True])
def test_reference_passes(hidden, capsys):
    r = rotations
    check_quaternion_from_axis_angle(r.quaternion_from_axis_angle, hidden=hidden, batch=True)
    check_matrix_from_quaternion(r.matrix_from_quaternion, hidden=hidden, batch=True)
    check_quaternion_from_matrix(
        r.quaternion_from_matrix, hidden=hidden, batch=True, canonical=True
    )
    check_quaternion_multiply(r.quaternion_multiply, hidden=hidden, batch=True)
    check_slerp(r.slerp, hidden=hidden, batch=True)
    out = capsys.readouterr()
    assert out.out.count("cases passed") == 5 and out.err == ""


def test_minus_q_is_the_same_rotation():
    check_quaternion_from_axis_angle(lambda k, t: -rotations.quaternion_from_axis_angle(k, t))
    check_quaternion_from_matrix(lambda R: -rotations.quaternion_from_matrix(R))
    msg = failure(
        check_quaternion_from_matrix, lambda R: -rotations.quaternion_from_matrix(R), canonical=True
    )
    assert "w >= 0" in msg


def test_scalar_first_is_diagnosed_both_ways():
    msg = failure(
        check_quaternion_from_axis_angle,
        lambda k, t: rotations.quaternion_from_axis_angle(k, t, scalar_first=True),
    )
    assert "SCALAR-FIRST order (w, x, y, z)" in msg and "LAST" in msg
    msg = failure(
        check_matrix_from_quaternion,
        lambda q: rotations.matrix_from_quaternion(q, scalar_first=True),
    )
    assert "reads the quaternion in SCALAR-FIRST order" in msg
    msg = failure(
        check_quaternion_from_matrix, lambda R: rotations.quaternion_from_matrix(R)[..., WXYZ]
    )
    assert "SCALAR-FIRST" in msg
    msg = failure(
        check_quaternion_multiply,
        lambda p, q: rotations.quaternion_multiply(p, q, scalar_first=True),
    )
    assert "SCALAR-FIRST" in msg


def test_half_angle_degrees_and_non_unit():
    assert "HALF angle" in failure(
        check_quaternion_from_axis_angle,
        lambda k, t: rotations.quaternion_from_axis_angle(k, 2 * np.asarray(t)),
    )
    assert "DEGREES" in failure(
        check_quaternion_from_axis_angle,
        lambda k, t: rotations.quaternion_from_axis_angle(k, np.radians(t)),
    )

    def swapped(k, t):
        return np.append(np.asarray(k) * np.cos(t / 2), np.sin(t / 2))

    assert "sin and cos are swapped" in failure(check_quaternion_from_axis_angle, swapped)
    msg = failure(
        check_quaternion_from_axis_angle,
        lambda k, t: 2 * rotations.quaternion_from_axis_angle(k, t),
    )
    assert "not a unit vector: its norm is 2" in msg


def test_matrix_from_quaternion_transposed():
    msg = failure(check_matrix_from_quaternion, lambda q: rotations.matrix_from_quaternion(q).T)
    assert "TRANSPOSE" in msg


def test_trace_only_quaternion_from_matrix_fails_at_pi():
    def trace_method(R):
        R = np.asarray(R)
        w = np.sqrt(1 + np.trace(R)) / 2
        return np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1], 4 * w * w]) / (
            4 * w
        )

    msg = failure(check_quaternion_from_matrix, trace_method)
    assert "rotation by pi" in msg and "Shepperd" in msg


def test_conjugated_quaternion_from_matrix():
    msg = failure(
        check_quaternion_from_matrix, lambda R: rotations.quaternion_from_matrix(np.asarray(R).T)
    )
    assert "conjugate (the inverse rotation R^T)" in msg


def test_multiply_in_the_wrong_order_and_with_the_wrong_sign():
    msg = failure(check_quaternion_multiply, lambda p, q: rotations.quaternion_multiply(q, p))
    assert "q p instead of p q" in msg
    msg = failure(check_quaternion_multiply, lambda p, q: -rotations.quaternion_multiply(p, q))
    assert "-(p q)" in msg


def test_slerp_mistakes():
    def lerp(q0, q1, t):
        return (1 - t) * np.asarray(q0) + t * np.asarray(q1)

    assert "not a unit vector" in failure(check_slerp, lerp)

    def long_way(q0, q1, t):
        q0, q1 = np.asarray(q0), np.asarray(q1)
        om = np.arccos(np.clip(q0 @ q1, -1, 1))
        if om < 1e-12:
            return q0
        return (np.sin((1 - t) * om) * q0 + np.sin(t * om) * q1) / np.sin(om)

    assert "LONG way round" in failure(check_slerp, long_way)
    assert "t runs the wrong way" in failure(
        check_slerp, lambda q0, q1, t: rotations.slerp(q0, q1, 1 - t)
    )


# ------------------------------------------------ assignment 06: new checks and diagnoses
import sympy as sp  # noqa: E402

from autograder.checks import (  # noqa: E402
    check_quaternion_inverse,
    check_quaternion_product_identity,
    check_scalar_first_reading,
)


def inverse(q):
    q = np.asarray(q, float)
    return rotations.quaternion_conjugate(q) / np.sum(q * q, axis=-1, keepdims=True)


def stub(*args):
    raise NotImplementedError()


@pytest.mark.parametrize("hidden", [False, True])
def test_the_inverse_passes_for_any_norm(hidden, capsys):
    check_quaternion_inverse(inverse, hidden=hidden, batch=True)
    assert "cases passed" in capsys.readouterr().out


@pytest.mark.parametrize(
    "mistake, words",
    [
        (rotations.quaternion_conjugate, "inverse only of a UNIT quaternion"),
        (lambda q: rotations.quaternion_conjugate(q) / np.linalg.norm(q), "SQUARED norm"),
        (lambda q: -inverse(q), "negated the scalar part"),
        (lambda q: np.asarray(q) * [1, -1, -1, -1] / (np.asarray(q) @ q), "LAST entry"),
    ],
)
def test_each_inverse_mistake_is_named(mistake, words):
    assert words in failure(check_quaternion_inverse, mistake)


P = sp.symbols("p1 p2 p3 p4")
Q = sp.symbols("q1 q2 q3 q4")


def hamilton(p, q):
    u, v = sp.Matrix(p[:3]), sp.Matrix(q[:3])
    vec = p[3] * v + q[3] * u + u.cross(v)
    return sp.Matrix([*vec, p[3] * q[3] - u.dot(v)])


def test_the_product_identity_accepts_pq_and_minus_pq(capsys):
    check_quaternion_product_identity(hamilton(P, Q))
    check_quaternion_product_identity(-hamilton(P, Q))
    real = sp.symbols("p1 p2 p3 p4", real=True), sp.symbols("q1 q2 q3 q4", real=True)
    check_quaternion_product_identity(list(hamilton(*real)))  # other assumptions, a list
    assert capsys.readouterr().out.count("holds identically") == 3


def test_the_product_identity_names_each_mistake():
    assert "other order" in failure(check_quaternion_product_identity, hamilton(Q, P))
    wxyz = [3, 0, 1, 2]
    first = hamilton([P[i] for i in wxyz], [Q[i] for i in wxyz])  # w-first formula misapplied
    msg = failure(
        check_quaternion_product_identity,
        sp.Matrix([first[i] for i in (1, 2, 3, 0)]).subs({}, simultaneous=True),
    )
    assert "R(pq) - R(p) R(q) is not zero" in msg
    dot = hamilton(P, Q)
    dot[3] = P[3] * Q[3] + sum(P[i] * Q[i] for i in range(3))
    assert "sign of the dot product" in failure(check_quaternion_product_identity, dot)
    assert "not answered yet" in failure(check_quaternion_product_identity, None)
    assert "expected 4" in failure(check_quaternion_product_identity, sp.Matrix(P[:3]))
    assert "symbol(s) a" in failure(
        check_quaternion_product_identity, sp.Matrix([sp.Symbol("a"), 0, 0, 1])
    )
    assert "expected a sympy Matrix" in failure(check_quaternion_product_identity, 3.0)


def test_the_scalar_first_formula_is_named():
    from autograder.checks.quaternion_algebra import _sym_hamilton, _sym_pq

    _, p, q = _sym_pq()
    assert "SCALAR-FIRST" in failure(
        check_quaternion_product_identity, sp.Matrix(_sym_hamilton(p, q, scalar_first=True))
    )


def test_the_scalar_first_question():
    check_scalar_first_reading("b")
    assert "scalar-first trap" in failure(check_scalar_first_reading, "a")
    assert "HALF angle" in failure(check_scalar_first_reading, "c") or "twice" in failure(
        check_scalar_first_reading, "c"
    )
    assert "unit quaternion" in failure(check_scalar_first_reading, "d")


def test_slerp_lerp_and_nlerp_are_named_and_opposite_endpoints_are_tried():
    from autograder.checks.quaternion_slerp import _lerp

    assert "without renormalising" in failure(check_slerp, lambda a, b, t: _lerp(a, b, t, False))
    assert "nlerp" in failure(check_slerp, lambda a, b, t: _lerp(a, b, t, True))

    def formula_only(q0, q1, t):  # the short way, but 0/0 at q1 = +-q0
        q0, q1 = np.asarray(q0), np.asarray(q1)
        q1 = -q1 if q0 @ q1 < 0 else q1
        w = np.arccos(np.clip(q0 @ q1, -1, 1))
        with np.errstate(all="ignore"):
            return np.sin((1 - t) * w) / np.sin(w) * q0 + np.sin(t * w) / np.sin(w) * q1

    msg = failure(check_slerp, formula_only)
    assert "q1 = -q0" in msg or "q0 = q1" in msg


def test_new_quaternion_stubs():
    assert "not implemented yet" in failure(check_quaternion_inverse, stub)
    assert "not answered yet" in failure(check_scalar_first_reading, None)
