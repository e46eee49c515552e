r"""The helpers of lecture 03's table of the 24 conventions: what each row computes, by name.

For a convention's symbolic matrix :math:`R(\theta_1, \theta_2, \theta_3)` (from
:func:`rotations.symbolic.matrix_from_euler`) a row shows the product of elementary rotations,
the one entry that holds the middle angle only, the middle angles where that entry is
:math:`\pm 1` (solved by sympy) and whether :func:`rotations.euler_from_matrix` warns exactly
there.
"""

from __future__ import annotations

import functools
import warnings

import sympy as sp

__all__ = ["product_latex", "middle_entry", "singular_middles", "warns_only_at"]


def product_latex(axes: str, frame: str) -> str:
    r"""The matrix of the convention as a product, in mathtext: moving
    :math:`R_{a_1}(\theta_1) R_{a_2}(\theta_2) R_{a_3}(\theta_3)`, fixed the reverse order."""
    factors = [f"R_{a}(\\theta_{i + 1})" for i, a in enumerate(axes)]
    return "$" + "\\,".join(factors if frame == "moving" else factors[::-1]) + "$"


def middle_entry(M, middle):
    """``((i, j), M[i, j])``: the first entry of ``M`` whose only symbol is ``middle``."""
    return next(
        ((i, j), M[i, j]) for i in range(3) for j in range(3) if M[i, j].free_symbols == {middle}
    )


@functools.cache
def singular_middles(entry, middle, proper: bool) -> tuple:
    r"""The middle angles where ``entry`` is :math:`\pm 1`, solved by ``sympy.solveset`` over
    the middle angle's range: :math:`[0, \pi]` for a proper Euler sequence, :math:`[-\pi/2,
    \pi/2]` for a Tait-Bryan one. (Cached: the 24 conventions have four distinct entries.)"""
    interval = sp.Interval(0, sp.pi) if proper else sp.Interval(-sp.pi / 2, sp.pi / 2)
    return tuple(sorted(sp.solveset(entry**2 - 1, middle, interval)))


def _warns(axes, frame, middle) -> bool:
    import rotations as rot

    R = rot.matrix_from_euler([0.4, middle, -0.7], axes, frame)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        rot.euler_from_matrix(R, axes, frame)
    return any(issubclass(w.category, rot.GimbalLockWarning) for w in caught)


def warns_only_at(axes: str, frame: str, singular) -> bool:
    """True when ``rotations.euler_from_matrix`` warns of gimbal lock at every middle angle of
    ``singular`` and not 0.3 rad inside the range from it."""
    return all(
        _warns(axes, frame, float(s))
        and not _warns(axes, frame, float(s) + (0.3 if s < 1 else -0.3))
        for s in singular
    )
