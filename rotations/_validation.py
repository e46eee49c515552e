"""Input checks shared by every module of the reference package.

Each public function turns its inputs into float arrays with these helpers, so that bad input
fails early with a ``ValueError`` that says what was wrong and what was expected, in the
vocabulary of the function the user called (``func`` below is that function's name).
"""

from __future__ import annotations

import numpy as np

from ._batch import _blockwise, _entries

#: Default tolerance on ``max |R^T R - I|`` when a function is handed a rotation matrix.
ROTATION_TOL = 1e-6


def _shape_text(trailing: tuple[int, ...]) -> str:
    inner = ", ".join(str(n) for n in trailing)
    return f"(..., {inner})" if trailing else "() or (...,)"


def as_float_array(x, name: str, func: str, check_finite: bool = True) -> np.ndarray:
    """``x`` as a float64 array (a copy only when needed); ValueError for non-numeric, NaN, inf.

    ``check_finite=False`` skips the NaN/inf scan, for a caller that detects them itself in a
    quantity it computes anyway (and then calls this again with the check, for the message).
    """
    if isinstance(x, np.ndarray) and x.dtype.kind in "fiub":
        a = x.astype(np.float64, copy=False)
    else:
        try:
            raw = np.asarray(x)
        except ValueError as exc:  # ragged nested lists
            raise ValueError(
                f"{func}: {name} must be numeric: a rectangular array of numbers, got a "
                f"ragged {type(x).__name__} {x!r:.80}"
            ) from exc
        if raw.dtype.kind not in "fiub":
            what = "complex numbers" if raw.dtype.kind == "c" else f"{type(x).__name__} {x!r:.80}"
            raise ValueError(
                f"{func}: {name} must be numeric: real numbers (a number, a list or a numpy "
                f"array of numbers), got {what}"
            )
        a = raw.astype(np.float64)
    if check_finite and not np.all(np.isfinite(a)):
        bad = np.argwhere(~np.isfinite(a))
        where = tuple(int(i) for i in bad[0]) if a.ndim else ()
        raise ValueError(
            f"{func}: {name} contains NaN or inf ({len(bad)} entries, first at index {where}); "
            "expected finite numbers"
        )
    return a


def as_array(
    x, trailing: tuple[int, ...], name: str, func: str, check_finite: bool = True
) -> np.ndarray:
    """``x`` as a float array whose last dimensions are ``trailing`` (any leading batch shape)."""
    a = as_float_array(x, name, func, check_finite)
    n = len(trailing)
    if a.ndim < n or a.shape[a.ndim - n :] != tuple(trailing):
        raise ValueError(
            f"{func}: {name} must have shape {_shape_text(trailing)} "
            f"(one item or a batch with any leading dimensions), got shape {a.shape}"
        )
    return a


def orthogonality_error(R: np.ndarray) -> np.ndarray:
    """``max |R^T R - I|`` over the entries of each matrix of the batch ``R`` (..., 3, 3)."""
    return _blockwise(_orthogonality_error_block, R, 2, ())


def _orthogonality_error_block(b: np.ndarray, out: np.ndarray) -> None:
    out[:] = _orthogonality_error_of(_entries(b))


def _orthogonality_error_of(e: np.ndarray) -> np.ndarray:
    """max |R^T R - I| of the matrices whose entries are e (3, 3, n) (``_entries``)."""
    c0, c1, c2 = e[:, 0], e[:, 1], e[:, 2]  # the columns, (3, n) each
    # the six distinct entries of the symmetric R^T R, dot products of the columns
    err = np.abs(_dot(c0, c0) - 1.0)
    for g in (_dot(c1, c1) - 1.0, _dot(c2, c2) - 1.0, _dot(c0, c1), _dot(c0, c2), _dot(c1, c2)):
        np.maximum(err, np.abs(g), out=err)
    return err


def _dot(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    return u[0] * v[0] + u[1] * v[1] + u[2] * v[2]


def determinant3(R: np.ndarray) -> np.ndarray:
    """Determinant of each 3x3 matrix of ``R`` (..., 3, 3), by cofactors along the first row."""
    return _blockwise(_determinant_block, R, 2, ())


def _determinant_block(b: np.ndarray, out: np.ndarray) -> None:
    out[:] = _determinant_of(_entries(b))


def _determinant_of(e: np.ndarray) -> np.ndarray:
    """det of the matrices whose entries are e (3, 3, n) (``_entries``)."""
    return (
        e[0, 0] * (e[1, 1] * e[2, 2] - e[1, 2] * e[2, 1])
        - e[0, 1] * (e[1, 0] * e[2, 2] - e[1, 2] * e[2, 0])
        + e[0, 2] * (e[1, 0] * e[2, 1] - e[1, 1] * e[2, 0])
    )


def rotation_defects(R: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``(orthogonality_error(R), determinant3(R))``, read from R in one pass over the batch."""
    both = _blockwise(_defects_block, R, 2, (2,))
    return both[..., 0], both[..., 1]


def _defects_block(b: np.ndarray, out: np.ndarray) -> None:
    e = _entries(b)
    out[:, 0] = _orthogonality_error_of(e)
    out[:, 1] = _determinant_of(e)


def as_rotation_matrix(R, func: str, name: str = "R", tol: float = ROTATION_TOL) -> np.ndarray:
    """``R`` as a float array (..., 3, 3) of rotation matrices, or a ValueError saying how far off.

    A rotation matrix is orthogonal (R^T R = I) with det R = +1; a matrix with det = -1 is a
    reflection (a rotoreflection), which no rotation representation can describe.
    """
    a = as_array(R, (3, 3), name, func)
    err, det = rotation_defects(a)
    worst = float(err.max()) if err.size else 0.0
    if worst > tol:
        idx = np.unravel_index(int(np.argmax(err)), err.shape) if err.ndim else ()
        where = f" (worst at batch index {tuple(int(i) for i in idx)})" if err.ndim else ""
        raise ValueError(
            f"{func}: {name} is not a rotation matrix: max |R^T R - I| = {worst:.3g}{where}, "
            f"expected at most {tol:g}. Rows and columns of a rotation matrix are orthonormal."
        )
    if np.any(det < 0):
        n = int(np.count_nonzero(det < 0))
        raise ValueError(
            f"{func}: {name} has det = -1 ({n} matrices): it is a reflection (rotoreflection), "
            "not a rotation; expected det = +1"
        )
    return a


def as_transform(H, func: str, name: str = "H", tol: float = ROTATION_TOL) -> np.ndarray:
    """``H`` as a float array (..., 4, 4) of homogeneous transforms [[R, d], [0 0 0 1]]."""
    a = as_array(H, (4, 4), name, func)
    bottom = a[..., 3, :]
    dev = np.abs(bottom - np.array([0.0, 0.0, 0.0, 1.0])).max(axis=-1)
    if np.any(dev > tol):
        first = bottom.reshape(-1, 4)[int(np.argmax(dev.reshape(-1)))]
        raise ValueError(
            f"{func}: the bottom row of {name} must be [0, 0, 0, 1], got {first.tolist()}"
        )
    as_rotation_matrix(a[..., :3, :3], func, name=f"the rotation block {name}[:3, :3]", tol=tol)
    return a


#: Squared norms in [2^-900, 2^900] (about 1e-271 to 1e271, i.e. norms between about 1e-135 and
#: 1e135) were summed from squares that neither overflowed nor lost anything that matters to
#: underflow: a square below the smallest normal number 2^-1022 is less than 2^-122 of such a sum.
#: Outside it (and at zero) a norm is taken of the :func:`rescaled` item instead.
SQUARED_NORM_RANGE = (2.0**-900, 2.0**900)


def rescaled(a: np.ndarray) -> np.ndarray:
    r"""Each item of ``a`` (..., n) times the power of two :math:`2^{-k}` that puts its largest
    component into :math:`1 \le \max_i |a_i| < 2`; all-zero items stay zero.

    Why: a norm :math:`\|\vec a\| = \sqrt{\sum_i a_i^2}` squares the components, and squares
    overflow to inf for :math:`|a_i| > 10^{154}` and underflow (to 0, or to a subnormal number
    with few digits) for :math:`|a_i| < 10^{-154}`. After this scaling the largest square is in
    [1, 4) and the sum in [1, 4n), so :math:`\|\vec a\| = 2^k\,\|2^{-k}\vec a\|` is exact to
    rounding at any scale (as in LAPACK's ``dnrm2``, which scales by the largest component;
    a component :math:`2^{-540}` times smaller than the largest may still underflow, but its
    square is far below the rounding of the sum). A power of two changes only the exponent, so
    the scaling itself is exact: ordinary inputs give the same bits as without it.
    """
    biggest = np.abs(a).max(axis=-1, keepdims=True)
    _, k = np.frexp(biggest)  # biggest = f 2^k with f in [1/2, 1) (k = 0 for zero)
    return np.ldexp(a, 1 - k)  # largest component 2 f, in [1, 2)


def sum_of_squares(u: np.ndarray) -> np.ndarray:
    """sum_i u_i^2 over the last axis, in a fixed order (the same bits for any memory layout)."""
    total = u[..., 0] * u[..., 0]
    for i in range(1, u.shape[-1]):
        total = total + u[..., i] * u[..., i]
    return total


def _plain_squares(a: np.ndarray):
    """sum_of_squares(a), or None where some item's squares overflow or underflow (or are 0)."""
    with np.errstate(over="ignore"):  # a huge component: inf, detected here
        n2 = sum_of_squares(a)
    low, high = SQUARED_NORM_RANGE
    if n2.size and not (low <= n2.min() and n2.max() <= high):
        return None
    return n2


def norm(a: np.ndarray) -> np.ndarray:
    """Euclidean norm over the last axis, without overflow or underflow (see :func:`rescaled`)."""
    n2 = _plain_squares(a)
    if n2 is not None:
        return np.sqrt(n2)
    biggest = np.abs(a).max(axis=-1)
    _, k = np.frexp(biggest)
    return np.ldexp(np.sqrt(sum_of_squares(np.ldexp(a, (1 - k)[..., None]))), k - 1)


def with_squares(a: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``(b, n2)``: ``b = a``, or :func:`rescaled` ``a`` where the squares of an item would
    overflow or underflow, and each item's sum of squares ``n2 = sum_of_squares(b)``.

    ``b`` has the direction of ``a`` item by item, so ``b / sqrt(n2)`` is the unit vector of
    ``a`` at any norm, from subnormal to the largest float; ``n2 = 0`` only for a zero item.
    """
    n2 = _plain_squares(a)
    if n2 is not None:
        return a, n2
    b = rescaled(a)
    return b, sum_of_squares(b)


def nonzero_with_squares(a: np.ndarray, name: str, func: str, what: str):
    """:func:`with_squares` of ``a``; ValueError when an item is zero (``what`` names it)."""
    b, n2 = with_squares(a)
    if np.any(n2 == 0.0):
        raise ValueError(f"{func}: {name} has zero norm; a {what} needs a non-zero {name}")
    return b, n2


def direction(a: np.ndarray) -> np.ndarray:
    """``a / |a|`` item by item over the last axis, at any norm (see :func:`with_squares`);
    all-zero items stay zero."""
    b, n2 = with_squares(a)
    return b / np.sqrt(np.where(n2 == 0.0, 1.0, n2))[..., None]


def unit_nonzero(a: np.ndarray, name: str, func: str, what: str) -> np.ndarray:
    """``a / |a|`` item by item (..., n), at any norm; ValueError for a zero item."""
    b, n2 = nonzero_with_squares(a, name, func, what)
    return b / np.sqrt(n2)[..., None]


def normalized(v, trailing_len: int, name: str, func: str, what: str) -> np.ndarray:
    """``v`` (..., n) divided by its norm; ValueError when a norm is zero (``what`` names it).

    Any non-zero norm, from subnormal to the largest float, means its direction.
    """
    return unit_nonzero(as_array(v, (trailing_len,), name, func), name, func, what)
