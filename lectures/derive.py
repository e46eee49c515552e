r"""sympy helpers of the lectures' derivations: the plumbing a cell needs and a reader need not see.

The lectures check trigonometric identities exactly: an entry of a rotation matrix is a polynomial
in the sines and cosines of its angles, and an identity holds when the difference of its two
sides vanishes using nothing but :math:`\sin^2\theta_i + \cos^2\theta_i = 1`. Written with plain
symbols :math:`c_i = \cos\theta_i`, :math:`s_i = \sin\theta_i`, that is a polynomial division by
:math:`s_i^2 + c_i^2 - 1` (sympy's ``reduced``): exact, and much quicker than ``sp.simplify``.
"""

from __future__ import annotations

import sympy as sp

__all__ = ["cos_sin", "merge_sums", "reduce_pythagoras", "reduce_trig", "turn_matrix", "UNIT"]

#: The unit axes of {A} as sympy columns.
UNIT = {"x": sp.Matrix([1, 0, 0]), "y": sp.Matrix([0, 1, 0]), "z": sp.Matrix([0, 0, 1])}


def cos_sin(angles):
    """Plain symbols ``c = (c1, ...)``, ``s = (s1, ...)`` for the cosines and sines of ``angles``
    and the substitution ``{cos(angle_i): c_i, sin(angle_i): s_i}``."""
    n = len(angles)
    c, s = sp.symbols(f"c1:{n + 1}"), sp.symbols(f"s1:{n + 1}")
    to_cs = {
        **{sp.cos(t): ci for t, ci in zip(angles, c, strict=True)},
        **{sp.sin(t): si for t, si in zip(angles, s, strict=True)},
    }
    return c, s, to_cs


def reduce_pythagoras(poly, c, s):
    """The remainder of the polynomial ``poly`` in ``c``, ``s`` modulo every
    ``s_i**2 + c_i**2 - 1``: 0 exactly when ``poly`` vanishes by Pythagoras alone.

    The divisors' leading terms :math:`s_i^2` share no variable, so they form a Groebner basis
    and the remainder is unique: each :math:`s_i^{2m+r}` becomes :math:`s_i^r (1 - c_i^2)^m`
    (what ``sp.reduced`` computes, done directly).
    """
    gens = (*s, *c)
    P = sp.Poly(poly, *gens)  # over every c_i and s_i: integer coefficients, quick arithmetic
    if P.is_zero:
        return sp.S.Zero
    n = len(s)
    one_minus_c2 = [sp.Poly(1 - ci**2, *gens) for ci in c]
    out = sp.Poly(0, *gens, domain=P.domain)
    for monom, coeff in P.terms():
        kept = tuple(e % 2 for e in monom[:n]) + tuple(monom[n:])
        term = sp.Poly.from_dict({kept: coeff}, *gens, domain=P.domain)
        for k, e in enumerate(monom[:n]):
            if e >= 2:
                term = term * one_minus_c2[k] ** (e // 2)
        out = out + term
    return out.as_expr()


def reduce_trig(expr, angles):
    """``expr``, a polynomial in the sines and cosines of ``angles``, reduced modulo
    :math:`\\sin^2 + \\cos^2 = 1` and written back in sines and cosines."""
    c, s, to_cs = cos_sin(angles)
    back = {v: k for k, v in to_cs.items()}
    return reduce_pythagoras(expr.subs(to_cs), c, s).subs(back)


def turn_matrix(k, c, s):
    r"""The matrix of the turn about the unit axis ``k`` (a sympy column) by the angle whose
    cosine is ``c`` and sine ``s``: its columns are the axes of {A} turned, each by what a turn
    does to a vector (the part along :math:`\hat k` stays, the part across it turns in its plane):

    .. math:: v \mapsto (\hat k\cdot v)\,\hat k + c\,\big(v - (\hat k\cdot v)\,\hat k\big)
              + s\,(\hat k \times v)

    (Rodrigues' formula, which lecture 07 studies in its own right).
    """
    columns = []
    for a in "xyz":
        v = UNIT[a]
        along = k * k.dot(v)
        columns.append(along + c * (v - along) + s * k.cross(v))
    return sp.Matrix.hstack(*columns)


def merge_sums(expr):
    r"""``expr`` with every :math:`\cos a\cos b \mp \sin a\sin b` and :math:`\sin a\cos b \pm
    \cos a\sin b` written as one cosine or sine of :math:`a \pm b` (sympy's rule ``TR10i`` of
    the ``fu`` simplifier, alone: the whole ``sp.fu`` tries dozens of rules)."""
    from sympy.simplify.fu import TR10i

    return TR10i(expr)
