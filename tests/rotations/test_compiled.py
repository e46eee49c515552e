"""The compiled kernels (rotations/_kernels.c) against the numpy kernels they stand in for.

The compiled loops exist for speed only, so they must be indistinguishable from the numpy
kernels but for rounding: the same matrices to a few units in the last place on random,
singular and extreme inputs, the same exact results where the numpy kernels are exact, the
same errors with the same messages. (test_quaternion.py, test_exponential.py and
test_extreme_norms.py run every one of their tests under both, see tests/conftest.py.)
"""

import os
import shutil
import subprocess
import sys
import sysconfig

import numpy as np
import pytest
from conftest import BUILT_KERNELS as BUILT
from conftest import kernels_as

from rotations import _compiled
from rotations.exponential import exp_se3, exp_so3
from rotations.quaternion import matrix_from_quaternion

needs_built = pytest.mark.skipif(BUILT is None, reason="rotations._kernels is not built")


def with_kernels(kind, func, *args, **kwargs):
    """func(*args) with the compiled (kind='compiled') or the numpy kernels."""
    with kernels_as(kind):
        return func(*args, **kwargs)


def both(func, *args, **kwargs):
    return (with_kernels("compiled", func, *args, **kwargs),
            with_kernels("numpy", func, *args, **kwargs))


def test_built_wherever_a_compiler_was_found():
    # CI and the README's machines have gcc: there the fast path must really be in use (an
    # optional extension that silently failed to build would otherwise pass every test).
    compiler = (sysconfig.get_config_var("CC") or "cc").split()[0]
    if os.environ.get("ROTATIONS_KERNELS", "").lower() == "numpy":
        assert _compiled.kernels is None and _compiled.which() == "numpy"
    elif shutil.which(compiler):
        assert BUILT is not None, (
            f"a C compiler ({compiler}) is here but rotations._kernels is not built: "
            "reinstall with `.venv/bin/python -m pip install -e .` and read its build log"
        )
        assert _compiled.which() == "compiled"
    else:
        pytest.skip(f"no C compiler ({compiler}) here: the numpy kernels are in use")


def test_environment_variable_selects_numpy():
    code = "from rotations import _compiled; print(_compiled.which())"
    env = dict(os.environ, ROTATIONS_KERNELS="numpy")
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True,
                         check=True).stdout.strip()
    assert out == "numpy"


def random_quaternions(rng, n):
    q = rng.normal(size=(n, 4))
    q[: n // 8] *= 10.0 ** rng.uniform(-300, 300, size=(n // 8, 1))  # extreme norms
    q[n // 8: n // 4, :3] = 0.0  # identities, exactly
    q[n // 4: 3 * n // 8, 3] = 0.0  # half turns, exactly
    q[3 * n // 8: n // 2, 3] *= 1e-9  # near half turns
    return q


@needs_built
@pytest.mark.parametrize("scalar_first", [False, True])
def test_quaternion_matrices_agree(scalar_first):
    q = random_quaternions(np.random.default_rng(1), 20_000)  # several blocks of either kernel
    R, R_numpy = both(matrix_from_quaternion, q, scalar_first=scalar_first)
    assert R.shape == (20_000, 3, 3)
    np.testing.assert_allclose(R, R_numpy, rtol=0, atol=4e-16)
    identities = R[20_000 // 8: 20_000 // 4] if not scalar_first else None
    if identities is not None:  # exactly I in both kernels
        np.testing.assert_array_equal(identities, np.broadcast_to(np.eye(3), identities.shape))


def random_rotation_vectors(rng, n):
    w = rng.normal(size=(n, 3))
    w /= np.linalg.norm(w, axis=1, keepdims=True)
    angles = rng.uniform(0, 3 * np.pi, size=n)
    angles[: n // 8] = 10.0 ** rng.uniform(-300, -5, size=n // 8)  # tiny
    angles[n // 8: n // 4] = np.pi + rng.uniform(-1e-9, 1e-9, size=n // 8)  # about pi
    angles[n // 4: n // 4 + 10] = 0.0  # exactly zero
    return w * angles[:, None]


@needs_built
def test_exp_so3_agrees():
    w = random_rotation_vectors(np.random.default_rng(2), 20_000)
    R, R_numpy = both(exp_so3, w)
    np.testing.assert_allclose(R, R_numpy, rtol=0, atol=1e-15)
    # tiny angles: the off-diagonal entries carry w to the last digits in both
    tiny = slice(0, 20_000 // 8)
    np.testing.assert_allclose(R[tiny, 2, 1], R_numpy[tiny, 2, 1], rtol=1e-15, atol=0)
    np.testing.assert_array_equal(R[5000:5010], np.broadcast_to(np.eye(3), (10, 3, 3)))
    # huge angles (reduced inside tan) agree too, as far as a huge angle means anything
    huge = np.array([[1e300, 0, 0], [0, -3e200, 1e200], [1e160, 1e160, 1e160]])
    np.testing.assert_allclose(*both(exp_so3, huge), rtol=0, atol=1e-15)


@needs_built
def test_exp_se3_rotation_block_is_exp_so3_bit_for_bit():
    rng = np.random.default_rng(3)
    xi = np.concatenate([random_rotation_vectors(rng, 5000), rng.normal(size=(5000, 3))], axis=1)
    for kind in ("compiled", "numpy"):
        H = with_kernels(kind, exp_se3, xi)
        np.testing.assert_array_equal(H[:, :3, :3], with_kernels(kind, exp_so3, xi[:, :3]))
    np.testing.assert_allclose(*both(exp_se3, xi), rtol=0, atol=1e-14)


@needs_built
def test_any_layout_and_dtype():
    rng = np.random.default_rng(4)
    q = rng.normal(size=(4, 5, 6))
    strided = np.moveaxis(q, 0, -1)  # (5, 6, 4), not contiguous
    R = matrix_from_quaternion(strided)
    assert R.shape == (5, 6, 3, 3)
    np.testing.assert_array_equal(R, matrix_from_quaternion(np.ascontiguousarray(strided)))
    np.testing.assert_array_equal(matrix_from_quaternion(np.array([0, 0, 0, 7], np.int32)),
                                  np.eye(3))
    w = rng.normal(size=(10, 3)).astype(np.float32)[::2]
    np.testing.assert_array_equal(exp_so3(w), exp_so3(w.astype(np.float64)))
    assert exp_so3(np.empty((0, 3))).shape == (0, 3, 3)
    assert matrix_from_quaternion(np.empty((2, 0, 4))).shape == (2, 0, 3, 3)


@needs_built
@pytest.mark.parametrize("func, value", [
    (matrix_from_quaternion, [0.0, 0.0, 0.0, 0.0]),
    (matrix_from_quaternion, [1.0, np.nan, 0.0, 0.0]),
    (matrix_from_quaternion, [1.0, 0.0, -np.inf, 0.0]),
    (exp_so3, [1.5e308, 1.5e308, 0.0]),  # |w| beyond the largest float
    (exp_so3, [np.nan, 0.0, 0.0]),
    (exp_se3, [1.5e308, -1.5e308, 0.0, 0.0, 0.0, 0.0]),
])
def test_same_errors(func, value):
    batch = np.array([[0.1] * len(value), value, [0.2] * len(value)])
    messages = []
    for kind in ("compiled", "numpy"):
        with pytest.raises(ValueError) as info:
            with_kernels(kind, func, batch)
        messages.append(str(info.value))
    assert messages[0] == messages[1]


@needs_built
def test_raw_kernels_refuse_what_they_cannot_read():
    # The package always passes C-contiguous float64 arrays; anything else is a clear error,
    # never a read or a write out of bounds.
    q, R = np.zeros((3, 4)), np.empty((3, 3, 3))
    with pytest.raises(ValueError, match="float64"):
        BUILT.matrix_from_quaternion(q.astype(np.float32), R)
    with pytest.raises(ValueError, match="27 numbers"):
        BUILT.matrix_from_quaternion(q, np.empty((2, 3, 3)))
    with pytest.raises(ValueError, match="a multiple of 3"):
        BUILT.angles(np.zeros(4), np.empty(1))
    with pytest.raises(ValueError, match="not C-contiguous"):
        BUILT.matrix_from_quaternion(q, np.empty((3, 3, 3)).transpose())
    with pytest.raises((TypeError, BufferError)):
        BUILT.exp_so3(np.zeros((1, 3)), np.zeros(1), np.zeros(1), np.empty((1, 3, 3)).tolist())
    assert BUILT.matrix_from_quaternion(np.array([[0.0, 0, 0, 1], [0, 0, 0, 0]]),
                                        np.empty((2, 3, 3))) == (_compiled.ZERO, 1)
