"""lectures.derive: the Pythagoras reduction is the remainder sympy's own division gives, it
proves true identities and refutes false ones; turn_matrix is the rotation about its axis."""

import numpy as np
import pytest
import sympy as sp

from lectures.conventions import middle_entry, product_latex, singular_middles, warns_only_at
from lectures.derive import UNIT, cos_sin, merge_sums, reduce_pythagoras, reduce_trig, turn_matrix
from rotations import matrix_from_axis_angle, symbolic

T = sp.symbols("theta1:4", real=True)


@pytest.mark.parametrize("seed", range(4))
def test_the_reduction_is_sympys_remainder(seed):
    c, s, _ = cos_sin(T)
    rng = np.random.default_rng(seed)
    terms = [
        int(rng.integers(-3, 4))
        * c[int(rng.integers(3))] ** int(rng.integers(0, 4))
        * s[int(rng.integers(3))] ** int(rng.integers(0, 5))
        for _ in range(8)
    ]
    poly = sp.expand(sp.Add(*terms) * (s[0] ** 2 + c[1]))
    pythagoras = [si**2 + ci**2 - 1 for si, ci in zip(s, c, strict=True)]
    expected = sp.reduced(poly, pythagoras, *s, *c)[1]
    assert sp.expand(reduce_pythagoras(poly, c, s) - expected) == 0


def test_identities_vanish_and_non_identities_do_not():
    a, b, g = T
    assert reduce_trig(sp.sin(a) ** 2 + sp.cos(a) ** 2 - 1, T) == 0
    R = symbolic.matrix_from_euler((a, b, g), "zyz", "moving")
    assert all(reduce_trig(e, T) == 0 for e in (R.T * R - sp.eye(3)))
    assert reduce_trig(sp.sin(a) ** 2 - sp.cos(a) ** 2, T) != 0
    assert reduce_trig(sp.sin(a) ** 3, T) == sp.sin(a) - sp.sin(a) * sp.cos(a) ** 2


@pytest.mark.parametrize("seed", range(3))
def test_turn_matrix_is_the_rotation_about_its_axis(seed):
    rng = np.random.default_rng(seed)
    k = rng.normal(size=3)
    k /= np.linalg.norm(k)
    angle = float(rng.uniform(-np.pi, np.pi))
    M = turn_matrix(sp.Matrix(k), np.cos(angle), np.sin(angle))
    assert np.allclose(np.array(M, dtype=float), matrix_from_axis_angle(k, angle), atol=1e-12)
    assert turn_matrix(UNIT["z"], 1, 0) == sp.eye(3)


def test_merge_sums_writes_products_as_one_angle():
    a, b, g = T
    M = symbolic.rot_x(a) * symbolic.rot_x(b) * symbolic.rot_y(g)
    assert M.applyfunc(merge_sums) == symbolic.rot_x(a + b) * symbolic.rot_y(g)


@pytest.mark.parametrize(
    ("axes", "frame", "expected"),
    [
        ("zyx", "moving", [-sp.pi / 2, sp.pi / 2]),
        ("xyz", "fixed", [-sp.pi / 2, sp.pi / 2]),
        ("zyz", "moving", [0, sp.pi]),
        ("xzx", "fixed", [0, sp.pi]),
    ],
)
def test_the_table_helpers_find_the_singular_middle_angles(axes, frame, expected):
    a, b, g = T
    M = symbolic.matrix_from_euler((a, b, g), axes, frame)
    (i, j), entry = middle_entry(M, b)
    assert entry.free_symbols == {b} and M[i, j] == entry
    singular = singular_middles(entry, b, proper=axes[0] == axes[2])
    assert list(singular) == expected
    assert warns_only_at(axes, frame, singular)
    assert not warns_only_at(axes, frame, [sp.pi / 4])  # no warning where it is regular
    factors = product_latex(axes, frame).strip("$").split("\\,")
    assert factors[0 if frame == "moving" else 2] == f"R_{axes[0]}(\\theta_1)"
