"""Unit tests of the symbolic checks: simplify first, random numeric points as the fallback."""

import numpy as np
import pytest
import sympy as sp

from autograder.checks import check_symbolic_equal, check_symbolic_matrix
from autograder.checks import symbolic as symbolic_checks
from rotations import symbolic as rs

a, b = sp.symbols("a b")
EXPECTED = rs.rot_z(a) * rs.rot_x(b)
OTHER_ORDER = ("you multiplied in the other order", rs.rot_x(b) * rs.rot_z(a))


def failure(check, *args, **kwargs) -> str:
    with pytest.raises(AssertionError) as info:
        check(*args, **kwargs)
    return str(info.value)


def student_matrix(real=True, simplify=False):
    x, y = sp.symbols("a b", real=real)  # other sympy objects than the expected ones
    Rz = sp.Matrix([[sp.cos(x), -sp.sin(x), 0], [sp.sin(x), sp.cos(x), 0], [0, 0, 1]])
    Rx = sp.Matrix([[1, 0, 0], [0, sp.cos(y), -sp.sin(y)], [0, sp.sin(y), sp.cos(y)]])
    M = Rz * Rx
    return sp.simplify(M) if simplify else M


@pytest.mark.parametrize("real", [True, False])
@pytest.mark.parametrize("hidden", [False, True])
def test_correct_matrix_passes_symbols_matched_by_name(real, hidden, capsys):
    check_symbolic_matrix(student_matrix(real), EXPECTED, name="R_zx", hidden=hidden)
    assert capsys.readouterr().out == "R_zx: correct (3x3 entries equal)\n"


def test_an_equal_but_differently_written_matrix_passes():
    M = student_matrix().applyfunc(lambda e: sp.expand_trig(sp.trigsimp(e)))
    M[2, 2] = sp.cos(sp.Symbol("b")) * (sp.sin(sp.Symbol("a")) ** 2 + sp.cos(sp.Symbol("a")) ** 2)
    check_symbolic_matrix(M, EXPECTED, name="R_zx")


def test_other_order_is_diagnosed_with_the_entry_and_a_point():
    msg = failure(
        check_symbolic_matrix,
        rs.rot_x(b) * rs.rot_z(a),
        EXPECTED,
        name="R_zx",
        wrong_answers=[OTHER_ORDER],
    )
    assert "R_zx: entry [0, 1] differs" in msg
    assert "At a = " in msg and "b = " in msg and "the expected entry there is" in msg
    assert "Diagnosis: you multiplied in the other order" in msg


def test_transpose_is_diagnosed():
    assert "TRANSPOSE" in failure(check_symbolic_matrix, EXPECTED.T, EXPECTED)


def test_one_wrong_entry_is_located():
    M = sp.Matrix(EXPECTED)
    M[2, 1] = -M[2, 1]
    msg = failure(check_symbolic_matrix, M, EXPECTED)
    assert "entry [2, 1] differs" in msg and "sin(b)" in msg
    assert "Diagnosis" not in msg


def test_wrong_symbol_names_shape_and_types():
    alpha = sp.Symbol("alpha")
    msg = failure(check_symbolic_matrix, rs.rot_z(alpha) * rs.rot_x(b), EXPECTED)
    assert "uses the symbol(s) alpha" in msg and "its symbols: a, b" in msg
    assert "shape (2, 2)" in failure(check_symbolic_matrix, sp.eye(2), EXPECTED)
    assert "expected a sympy Matrix" in failure(check_symbolic_matrix, np.eye(3), EXPECTED)
    assert "expected a sympy Matrix" in failure(check_symbolic_matrix, [[1, 0], [0, 1]], EXPECTED)
    assert "not answered yet" in failure(check_symbolic_matrix, None, EXPECTED)


def test_numeric_fallback_when_simplify_cannot_prove_it(monkeypatch):
    monkeypatch.setattr(symbolic_checks.sp, "simplify", lambda e: e)  # simplify "gives up"
    x = sp.Symbol("x", real=True)
    check_symbolic_equal(sp.sin(x) ** 2 + sp.cos(x) ** 2, sp.Integer(1), symbols=["x"])
    msg = failure(
        check_symbolic_equal, sp.sin(x) ** 2 - sp.cos(x) ** 2, sp.Integer(1), symbols=["x"]
    )
    assert "At x = " in msg and "the expected value is 1" in msg


def test_symbolic_equal_with_wrong_answers():
    check_symbolic_equal(sp.cos(a) * sp.sin(b), sp.sin(b) * sp.cos(a), name="r_21")
    msg = failure(
        check_symbolic_equal,
        sp.sin(a) * sp.cos(b),
        sp.sin(b) * sp.cos(a),
        name="r_21",
        wrong_answers=[("a and b swapped", sp.sin(a) * sp.cos(b))],
    )
    assert "r_21: not equal" in msg and "Diagnosis: a and b swapped" in msg
    assert "expected a single sympy expression" in failure(check_symbolic_equal, sp.eye(3), a)


def test_hidden_points_differ_from_visible_ones(monkeypatch):
    syms = [a, b]
    visible = symbolic_checks._points(syms, "t")
    hidden = symbolic_checks._points(syms, "t", hidden=True)
    monkeypatch.setenv("ROTATIONS_HIDDEN_SEED", "another private seed")
    hidden2 = symbolic_checks._points(syms, "t", hidden=True)
    assert visible != hidden and hidden != hidden2
    assert visible == symbolic_checks._points(syms, "t")


# ------------------------------------------- the derivations of 00, 02 and 06, and their mistakes
def test_00_rz_from_the_images_of_the_axes(capsys):
    from autograder.checks import check_rz_from_axes

    t = sp.Symbol("theta", real=True)
    c, s = sp.cos(t), sp.sin(t)
    x_img, z_img = sp.Matrix([c, s, 0]), sp.Matrix([0, 0, 1])
    check_rz_from_axes(
        sp.Matrix.hstack(x_img, sp.Matrix([sp.cos(t + sp.pi / 2), sp.sin(t + sp.pi / 2), 0]), z_img)
    )
    assert "Rz_derived: correct" in capsys.readouterr().out
    assert "not answered yet" in failure(check_rz_from_axes, None)
    swapped = sp.Matrix.hstack(x_img, sp.Matrix([s, c, 0]), z_img)
    assert "not perpendicular" in failure(check_rz_from_axes, swapped)
    assert "det = -1" in failure(
        check_rz_from_axes, sp.Matrix.hstack(x_img, sp.Matrix([s, -c, 0]), z_img)
    )
    assert "COLUMNS" in failure(check_rz_from_axes, rs.rot_z(t).T)


def _zxz_rates(body=False, order=(0, 1, 2)):
    a, b, g = sp.symbols("alpha beta gamma", real=True)
    R = rs.matrix_from_euler((a, b, g), "zxz", "moving")
    qs = (a, b, g)
    cols = []
    for j in order:
        W = R.T * R.diff(qs[j]) if body else R.diff(qs[j]) * R.T
        cols.append(sp.Matrix([W[2, 1], W[0, 2], W[1, 0]]))
    return sp.Matrix.hstack(*cols)


def test_02_euler_rate_matrix_and_its_determinant_with_error_carried_forward(capsys):
    from autograder.checks import check_euler_rate_determinant, check_euler_rate_matrix

    E = _zxz_rates()
    check_euler_rate_matrix(E)
    check_euler_rate_determinant(sp.simplify(E.det()), uses={"E_zxz": E}, task="task 6 (a)")
    out = capsys.readouterr().out
    assert "E_zxz: correct" in out and "det_E: correct" in out and "fix" not in out
    assert "body-frame" in failure(check_euler_rate_matrix, _zxz_rates(body=True))
    swapped = _zxz_rates(order=(1, 0, 2))
    assert "another order" in failure(check_euler_rate_matrix, swapped)
    assert "opposite sign" in failure(check_euler_rate_matrix, -E)
    check_euler_rate_determinant(
        sp.simplify(swapped.det()), uses={"E_zxz": swapped}, task="task 6 (a)"
    )
    assert "E_zxz is wrong: fix task 6 (a) first" in capsys.readouterr().out
    b = sp.Symbol("beta")
    assert "the sign" in failure(
        check_euler_rate_determinant, sp.sin(b), uses={"E_zxz": E}, task="task 6 (a)"
    )


def test_06_matrix_of_a_quaternion_from_the_sandwich(capsys):
    from autograder.checks import check_quaternion_matrix_derivation
    from autograder.checks.quaternion_algebra import _sym_hamilton

    q = sp.symbols("x y z w", real=True)
    v = sp.Matrix(sp.symbols("v_x v_y v_z", real=True))
    conj = (-q[0], -q[1], -q[2], q[3])
    pure = (v[0], v[1], v[2], 0)
    v_rot = sp.expand(_sym_hamilton(_sym_hamilton(q, pure), conj))[:3, 0]
    check_quaternion_matrix_derivation(v_rot, v_rot.jacobian(v))
    out = capsys.readouterr().out
    assert "v_rotated: correct" in out and "R_q: correct" in out
    inverse = sp.expand(_sym_hamilton(_sym_hamilton(conj, pure), q))[:3, 0]
    assert "inverse rotation" in failure(
        check_quaternion_matrix_derivation, inverse, inverse.jacobian(v)
    )
    assert "not column i" in failure(check_quaternion_matrix_derivation, v_rot, v_rot.jacobian(v).T)
    assert "not answered yet" in failure(check_quaternion_matrix_derivation, None, None)
