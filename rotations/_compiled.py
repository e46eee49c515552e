"""Which kernels run two conversions: the compiled loops of ``rotations/_kernels.c`` or numpy's.

``pip install -e .`` compiles ``rotations/_kernels.c`` (plain C, the Python C API only) where a
C compiler is found; it is optional, so an install without one goes on and ``kernels`` is None.
Both kinds compute the same formulas (the docstrings of ``matrix_from_quaternion`` and
``exp_so3`` give them; the numpy kernels are the ones to read) and the tests run both on the
same inputs. The compiled loops exist for speed only: numpy pays one pass over memory per
operation, and for these two conversions that costs more than scipy's single compiled loop
(``benchmarks/bench_reference.py`` prints the ratios and which kernels it measured).

``ROTATIONS_KERNELS=numpy`` in the environment (read at import) forces the numpy kernels;
tests switch by setting ``rotations._compiled.kernels = None``.
"""

from __future__ import annotations

import os

try:
    from . import _kernels as kernels
except ImportError:  # not compiled (no C compiler at install time)
    kernels = None

if os.environ.get("ROTATIONS_KERNELS", "").strip().lower() == "numpy":
    kernels = None

#: Status codes of the compiled kernels (rotations/_kernels.c).
DONE, NOT_FINITE, ZERO = 0, 1, 2


def which() -> str:
    """'compiled' or 'numpy': the kernels in use now."""
    return "numpy" if kernels is None else "compiled"
