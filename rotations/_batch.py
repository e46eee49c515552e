"""Batch machinery shared by the modules of the reference package.

Every numeric function takes one item or a batch with any leading dimensions; these helpers
broadcast the batch shapes of several arguments (with an error that names them) and run a
vectorised formula over cache-sized blocks of a batch.
"""

from __future__ import annotations

import numpy as np


def _batch_shape(func: str, **batch_shapes: tuple) -> tuple:
    """The broadcast of the named batch shapes, or a ValueError that names them."""
    try:
        return np.broadcast_shapes(*batch_shapes.values())
    except ValueError:
        listed = ", ".join(f"{name} {shape}" for name, shape in batch_shapes.items())
        raise ValueError(
            f"{func}: the batch shapes of {listed} do not broadcast; expected shapes that numpy "
            "can broadcast (equal, or 1, or missing, dimension by dimension from the right)"
        ) from None


#: Items per block: small enough that one block's temporaries stay in the CPU cache (every
#: operation on a whole batch of 10^6 items is a trip to main memory), large enough that the
#: python overhead per block is negligible (benchmarks/bench_reference.py measures it).
_BLOCK = 8192


def _blockwise(
    formula, x: np.ndarray, item_ndim: int, out_item_shape: tuple, block: int = _BLOCK
) -> np.ndarray:
    """Run ``formula(x_block, out_block)`` over ``x`` (..., *item) in blocks of ``block`` items.

    ``x`` is flattened to (n, *item); ``formula`` writes its results for rows i of the block into
    the same rows of ``out`` (n, *out_item). Returns ``out`` reshaped to (..., *out_item).
    """
    batch = x.shape[: x.ndim - item_ndim]
    flat = x.reshape((-1,) + x.shape[x.ndim - item_ndim :])
    out = np.empty((flat.shape[0],) + tuple(out_item_shape))
    for start in range(0, flat.shape[0], block):
        formula(flat[start : start + block], out[start : start + block])
    return out.reshape(batch + tuple(out_item_shape))


def _entries(M: np.ndarray) -> np.ndarray:
    """The entries of a block of matrices M (n, r, c) as an array E (r, c, n) with
    E[i, j] = M[:, i, j], each a contiguous array: arithmetic on contiguous arrays is several
    times faster than on the strided views M[:, i, j]."""
    return np.ascontiguousarray(M.transpose(1, 2, 0))
