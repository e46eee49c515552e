r"""Checks for the algebra of quaternions q = (x, y, z, w), scalar last: the Hamilton product
(numeric, and symbolic through the identity R(p q) = R(p) R(q)), the inverse of any non-zero q,
and lecture 06's question on the product that gives q-dot.

This is algebra, not rotations: products and inverses are compared exactly, not up to sign.
"""

from __future__ import annotations

import numpy as np

import rotations as _ref

from . import cases as _cases
from . import diagnose, short_answers
from ._core import CheckFailed, judge_array, learner_facing, run_check, student_answer
from .answers import judge_choice

__all__ = [
    "check_quaternion_inverse",
    "check_quaternion_multiply",
    "check_quaternion_product_identity",
    "check_quaternion_rate",
]


def _quaternion_pair_cases(topic, hidden, batch):
    gen = _cases.rng(f"quaternion-pairs/{topic}", hidden)
    n = 12 if hidden else 6
    q = gen.normal(size=(2 * n + 8, 4))
    q /= np.linalg.norm(q, axis=-1, keepdims=True)
    C = _cases.Case
    ident = np.array([0.0, 0, 0, 1])
    out = [
        C("p = identity (0, 0, 0, 1), q = random", (ident, q[0]), kind="special"),
        C("p = random, q = identity (0, 0, 0, 1)", (q[1], ident), kind="special"),
        C(
            "p = (1, 0, 0, 0), q = (0, 1, 0, 0) (i j = k)",
            (np.array([1.0, 0, 0, 0]), np.array([0.0, 1, 0, 0])),
            kind="special",
        ),
    ]
    out += [
        C(
            f"p = {np.round(q[2 + 2 * i], 4).tolist()}, q = {np.round(q[3 + 2 * i], 4).tolist()}",
            (q[2 + 2 * i], q[3 + 2 * i]),
        )
        for i in range(n)
    ]
    if batch:
        out.append(C("p, q = two batches of shape (4, 4)", (q[-8:-4], q[-4:]), kind="batch"))
    return out


@learner_facing
def check_quaternion_multiply(student_fn, hidden: bool = False, batch: bool = False) -> None:
    """Check ``student_fn(p, q)`` = p (x) q, the Hamilton product, so that R(pq) = R(p) R(q).

    With p = (u, p_w), q = (v, q_w): p q = (p_w v + q_w u + u x v, p_w q_w - u . v).
    Compared exactly (no sign freedom: this is algebra). Diagnoses: reversed order (q p),
    scalar-first order, the sign of the cross product or of the dot product.
    """
    ref = _ref.quaternion_multiply

    def judge(case, value, expected):
        p, q = case.args
        verdict = judge_array(
            value,
            expected,
            case,
            [
                (
                    "you computed q p instead of p q (or the cross product u x v with the wrong "
                    "sign): the Hamilton product is not commutative; p q = (p_w v + q_w u + u x "
                    "v, p_w q_w - u . v).",
                    lambda: ref(q, p),
                ),
                (
                    diagnose.QUATERNION_ORDER_IN + " (Both p and q, and the result.)",
                    lambda: ref(p, q, scalar_first=True),
                ),
                (
                    "your product is -(p q): the same rotation, but the product itself is defined "
                    "with p_w q_w - u . v as the scalar part.",
                    lambda: -ref(p, q),
                ),
            ],
            rotation=False,
        )
        return verdict

    run_check(
        "quaternion_multiply",
        student_fn,
        _quaternion_pair_cases("quaternion_multiply", hidden, batch),
        ref,
        judge,
    )


# --------------------------------------------------------------------------------- inverse
def _inverse_cases(hidden, batch):
    gen = _cases.rng("quaternion-inverse", hidden)
    C = _cases.Case
    n = 10 if hidden else 5
    q = gen.normal(size=(n + 4, 4))
    q /= np.linalg.norm(q, axis=-1, keepdims=True)
    scale = gen.uniform(0.3, 3.0, n + 4)
    out = [
        C("q = [0, 0, 0, 2] (|q| = 2)", (np.array([0.0, 0, 0, 2]),), kind="special"),
        C("q = [1, 0, 0, 1] (|q| = sqrt 2)", (np.array([1.0, 0, 0, 1]),), kind="special"),
        C(f"q = {np.round(q[0], 4).tolist()} (a unit quaternion)", (q[0],)),
    ]
    out += [
        C(f"q = {np.round(q[i] * scale[i], 4).tolist()} (|q| = {scale[i]:.4g})", (q[i] * scale[i],))
        for i in range(1, n + 1)
    ]
    if batch:
        out.append(
            C("q = a batch of shape (3, 4) (non-unit)", (q[-3:] * scale[-3:, None],), kind="batch")
        )
    return out


def _quaternion_inverse(q):
    q = np.asarray(q, dtype=float)
    return _ref.quaternion_conjugate(q) / np.sum(q * q, axis=-1, keepdims=True)


@learner_facing
def check_quaternion_inverse(student_fn, hidden: bool = False, batch: bool = False) -> None:
    """Check ``student_fn(q)`` = q^-1 = q* / |q|^2 for any non-zero q (not only unit ones).

    Compared exactly (algebra: q q^-1 = (0, 0, 0, 1)). Diagnoses: the conjugate q* (the
    inverse of a UNIT quaternion only), q* / |q| (the norm not squared), the scalar part
    negated instead of the vector part, scalar-first order.
    """

    def judge(case, value, expected):
        (q,) = case.args
        q = np.asarray(q, dtype=float)
        n2 = np.sum(q * q, axis=-1, keepdims=True)
        conj = _ref.quaternion_conjugate(q)
        return judge_array(
            value,
            expected,
            case,
            [
                (
                    "you returned the conjugate q* = (-x, -y, -z, w): it is the inverse only of a "
                    "UNIT quaternion. For any q, q q* = |q|^2 (0, 0, 0, 1), so q^-1 = q* / |q|^2.",
                    conj,
                ),
                (
                    "you divided the conjugate by |q|; q q* = |q|^2, so divide by the SQUARED "
                    "norm: q^-1 = q* / |q|^2.",
                    lambda: conj / np.sqrt(n2),
                ),
                (
                    "you negated the scalar part w; the conjugate negates the VECTOR part: "
                    "q^-1 = (-x, -y, -z, w) / |q|^2 (w is the last entry).",
                    lambda: -expected,
                ),
                (
                    "you negated the wrong entries: with q = (x, y, z, w) the scalar is the LAST "
                    "entry; q^-1 = (-x, -y, -z, w) / |q|^2.",
                    lambda: q * [1, -1, -1, -1] / n2,
                ),
            ],
            rotation=False,
        )

    run_check(
        "quaternion_inverse", student_fn, _inverse_cases(hidden, batch), _quaternion_inverse, judge
    )


# ------------------------------------------------------------------ the product, symbolically
def _sym_hamilton(p, q, scalar_first: bool = False):
    """The Hamilton product of two sympy 4-vectors (x, y, z, w), scalar last, as a column
    Matrix. ``scalar_first=True``: the formula written for (w, x, y, z), applied to the same
    entries (the scalar-first mistake), its result in that order."""
    import sympy as sp

    if scalar_first:
        (pw, *u), (qw, *v) = p, q
    else:
        (*u, pw), (*v, qw) = p, q
    u, v = sp.Matrix(u), sp.Matrix(v)
    vec, scalar = pw * v + qw * u + u.cross(v), pw * qw - u.dot(v)
    return sp.Matrix([scalar, *vec] if scalar_first else [*vec, scalar])


def _sym_pq():
    import sympy as sp

    p = sp.symbols("p1 p2 p3 p4", real=True)
    q = sp.symbols("q1 q2 q3 q4", real=True)
    return sp, p, q


def _homogeneous_R(q):
    """R(q) |q|^2, the rotation matrix of q scaled by |q|^2: polynomial in the entries of q,
    and R_h(p q) = R_h(p) R_h(q) holds identically (|p q|^2 = |p|^2 |q|^2)."""
    import sympy as sp

    x, y, z, w = q
    return sp.Matrix(
        [
            [w**2 + x**2 - y**2 - z**2, 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), w**2 - x**2 + y**2 - z**2, 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), w**2 - x**2 - y**2 + z**2],
        ]
    )


@learner_facing
def check_quaternion_product_identity(pq, hidden: bool = False) -> None:
    """Check a symbolic Hamilton product ``pq`` (4 entries, in the symbols p1..p4, q1..q4 with
    p = (p1, p2, p3, p4) = (x, y, z, w), scalar last) by the identity it must satisfy:

        R(p (x) q) = R(p) R(q),

    proven by ``sympy.expand`` on the polynomial form R_h(q) = |q|^2 R(q), for which the
    identity holds for all p, q, unit or not. Both p q and -(p q) pass (the same rotation).
    Diagnoses: the reversed product q p (R(q) R(p)), the product formula written for
    scalar-first quaternions, a sign of the cross or dot product.
    """
    import sympy as sp

    pq = student_answer(pq, "pq")
    name = "pq"
    if pq is None:
        raise CheckFailed(
            f"{name}: not answered yet: it is still None. Assign your answer to "
            f"{name} in the cell above (and run that cell)."
        ) from None
    if isinstance(pq, sp.MatrixBase):
        entries = list(pq)
    elif isinstance(pq, (list, tuple)):
        entries = list(pq)
    else:
        raise CheckFailed(
            f"{name}: your answer is a {type(pq).__name__}; expected a sympy "
            "Matrix of the 4 entries (x, y, z, w) of p q, e.g. "
            "sp.Matrix([x, y, z, w])."
        ) from None
    if len(entries) != 4:
        raise CheckFailed(
            f"{name}: your answer has {len(entries)} entries; expected 4, "
            "(x, y, z, w) of the product."
        ) from None
    _, p, q = _sym_pq()
    by_name = {s.name: s for s in (*p, *q)}
    try:
        entries = [sp.sympify(e) for e in entries]
    except (sp.SympifyError, TypeError):
        raise CheckFailed(
            f"{name}: its entries must be sympy expressions in p1..p4, q1..q4."
        ) from None
    free = set().union(*(e.free_symbols for e in entries))
    unknown = sorted(s.name for s in free if s.name not in by_name)
    if unknown:
        raise CheckFailed(
            f"{name}: your answer uses the symbol(s) {', '.join(unknown)}; the "
            "question's symbols are p1, p2, p3, p4, q1, q2, q3, q4 (use the ones "
            "defined in the cell)."
        ) from None
    entries = [e.xreplace({s: by_name[s.name] for s in e.free_symbols}) for e in entries]
    Rp, Rq = _homogeneous_R(p), _homogeneous_R(q)
    residual = (_homogeneous_R(entries) - Rp * Rq).expand()
    if residual == sp.zeros(3, 3):
        print(f"{name}: correct: R(p q) = R(p) R(q) holds identically (sympy expand)")
        return
    lines = [
        f"{name}: R(pq) - R(p) R(q) is not zero, so pq is not the Hamilton product p q.",
        f"Your pq: {sp.Matrix(entries).T}",
    ]
    i, j = next((i, j) for i in range(3) for j in range(3) if residual[i, j] != 0)
    lines.append(
        f"Entry [{i}, {j}] of |p|^2 |q|^2 (R(pq) - R(p) R(q)) expands to "
        f"{str(residual[i, j])[:200]}."
    )
    candidates = [
        (
            "you computed q p, the product in the other order: R(q p) = R(q) R(p). The Hamilton "
            "product is not commutative; with p = (u, p4), q = (v, q4): p q = (p4 v + q4 u + "
            "u x v, p4 q4 - u . v).",
            _sym_hamilton(q, p),
        ),
        (
            "your formula is the product for SCALAR-FIRST quaternions (w, x, y, z) applied to "
            "entries ordered (x, y, z, w): here the scalar is the LAST entry, p4 and q4.",
            _sym_hamilton(p, q, scalar_first=True),
        ),
        (
            "the sign of the dot product is wrong: the scalar part is p4 q4 - u . v.",
            _sym_hamilton(p, q)[:3] + [p[3] * q[3] + sp.Matrix(p[:3]).dot(sp.Matrix(q[:3]))],
        ),
    ]
    for message, cand in candidates:
        if all(sp.expand(a - b) == 0 for a, b in zip(entries, cand, strict=True)) or all(
            sp.expand(a + b) == 0 for a, b in zip(entries, cand, strict=True)
        ):
            lines.append(f"Diagnosis: {message}")
            break
    raise CheckFailed("\n".join(lines)) from None


# ----------------------------------------------------------------------------------------------
# short answers: the "check yourself" question of lecture 06 (course/06-quaternions.ipynb)
# ----------------------------------------------------------------------------------------------
@learner_facing
def check_quaternion_rate(answer, hidden: bool = False) -> None:
    """The choice: which product gives q-dot for a SPATIAL angular velocity omega_s."""
    judge_choice(
        answer,
        "a",
        {
            "a": "q_dot = 1/2 (omega_s, 0) (x) q",
            "b": "q_dot = 1/2 q (x) (omega_s, 0)",
            "c": "q_dot = (omega_s, 0) (x) q",
        },
        "my_choice",
        why=short_answers.why(
            {
                "b": "q (x) (omega, 0) is the rate for the BODY angular velocity omega_b (in the "
                "moving frame); for omega_s, expressed in the fixed frame, the pure quaternion "
                "multiplies from the left.",
                "c": "the factor 1/2 is there because q holds the half angle: turning by d alpha "
                "moves q by d alpha / 2 on the unit sphere.",
            }
        ),
    )
