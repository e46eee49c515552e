"""Checks for derivations with sympy: is the student's expression (or matrix) the expected one?

Two expressions are equal when ``sympy.simplify`` reduces their difference to 0. Simplification
can fail to prove a true identity, so when it does not reach 0 the difference is evaluated at
:data:`N_POINTS` random points (seeded, values in [-3, 3], in (0.1, 3] for positive symbols):
the answer is accepted when every point agrees to :data:`SYMBOLIC_ATOL` (relative to the size of
the expected value), and rejected with the first point where it does not.

``unit=("k_x", "k_y", "k_z")`` names symbols that form a unit vector in the task (the axis k
of a rotation): an answer that uses k_x^2 + k_y^2 + k_z^2 = 1 is equal on the unit sphere only,
so then the numeric points put those symbols on the unit sphere (and the answer is right when it
agrees there).

Symbols are matched by name: a student who writes ``a, b = sp.symbols("a b", real=True)`` has
other sympy objects than the expected ``sp.symbols("a b")``, but the same variables.
"""

from __future__ import annotations

import numpy as np
import sympy as sp

from . import cases as _cases
from ._core import CheckFailed, learner_facing, student_answer
from ._forward import carried_message

__all__ = ["N_POINTS", "SYMBOLIC_ATOL", "check_symbolic_equal", "check_symbolic_matrix"]

#: Number of random points of the numeric fallback.
N_POINTS = 12
#: Agreement required at each point: |student - expected| <= SYMBOLIC_ATOL * (1 + |expected|).
SYMBOLIC_ATOL = 1e-10


#: The diagnosis of a transposed rotation matrix.
TRANSPOSED = (
    "your matrix is the TRANSPOSE of the expected one (the inverse rotation): check "
    "the sign of the sin terms in each factor."
)


def _fail(msg: str):
    raise CheckFailed(msg)


def _expected_symbols(expected, symbols) -> dict[str, sp.Symbol]:
    found = {s.name: s for s in sp.sympify(expected).free_symbols}
    for s in symbols or ():
        s = sp.Symbol(s) if isinstance(s, str) else s
        found.setdefault(s.name, s)
    return found


def _rename(student, by_name: dict[str, sp.Symbol], name: str):
    """``student`` with its symbols replaced by the expected ones of the same name."""
    free = student.free_symbols
    unknown = sorted(s.name for s in free if s.name not in by_name)
    if unknown:
        allowed = ", ".join(sorted(by_name)) or "none"
        _fail(
            f"{name}: your answer uses the symbol(s) {', '.join(unknown)}, which the question "
            f"does not have (its symbols: {allowed}). Define them with the names the "
            f"question gives, e.g. {', '.join(sorted(by_name)) or 'a'} = "
            f"sp.symbols('{' '.join(sorted(by_name)) or 'a'}')."
        )
    return student.xreplace({s: by_name[s.name] for s in free})


def _as_sympy(value, name: str, matrix: bool):
    if value is None:
        _fail(
            f"{name}: not answered yet: it is still None. Assign your answer to {name} in the "
            "cell above (and run that cell)."
        )
    if matrix:
        if isinstance(value, sp.MatrixBase):
            return sp.ImmutableMatrix(value)
        kind = type(value).__name__
        hint = (
            "Build it with sp.Matrix([[...], [...], [...]]) or as a product of sympy "
            "matrices (use * or @ between sympy matrices, not np.dot)."
        )
        if isinstance(value, (list, tuple, np.ndarray)):
            _fail(f"{name}: your answer is a {kind}; expected a sympy Matrix. {hint}")
        _fail(f"{name}: your answer is a {kind} {value!r:.60}; expected a sympy Matrix. {hint}")
    if isinstance(value, sp.MatrixBase):
        _fail(f"{name}: your answer is a matrix; expected a single sympy expression.")
    try:
        return sp.sympify(value, strict=True)
    except (sp.SympifyError, TypeError):
        _fail(f"{name}: your answer is a {type(value).__name__}; expected a sympy expression.")


def _points(symbols: list[sp.Symbol], topic: str, hidden: bool = False, unit=()):
    """Seeded random points; the symbols named in ``unit`` together on the unit sphere."""
    gen = _cases.rng(f"symbolic/{topic}", hidden)
    pts = []
    for _ in range(N_POINTS):
        pt = {}
        for s in symbols:
            pt[s] = float(gen.uniform(0.1, 3.0) if s.is_positive else gen.uniform(-3.0, 3.0))
        on_sphere = [s for s in symbols if s.name in unit]
        if on_sphere:
            norm = float(np.sqrt(sum(pt[s] ** 2 for s in on_sphere)))
            for s in on_sphere:
                pt[s] /= norm
        pts.append(pt)
    return pts


def _value(expr, point) -> complex:
    try:
        return complex(sp.sympify(expr).evalf(subs=point))
    except (TypeError, ValueError):
        return complex("nan")


def _compare(student, expected, symbols, topic, hidden=False, unit=()):
    """None when equal (on the unit sphere of the ``unit`` symbols, when given), else
    (point, student value, expected value)."""
    diff = sp.expand(student - expected)
    if diff == 0:
        return None
    try:
        if sp.simplify(diff) == 0:
            return None
    except Exception:
        pass
    for pt in _points(symbols, topic, hidden, unit):
        s, e = _value(student, pt), _value(expected, pt)
        if not (abs(s - e) <= SYMBOLIC_ATOL * (1 + abs(e))):
            return pt, s, e
    return None


def _num(z: complex) -> str:
    return f"{z.real:.6g}" if abs(z.imag) < 1e-12 else f"{z:.6g}"


def _point_text(pt) -> str:
    return ", ".join(f"{s} = {v:.4g}" for s, v in sorted(pt.items(), key=lambda kv: kv[0].name))


@learner_facing
def check_symbolic_equal(
    student_expr,
    expected,
    symbols=None,
    name: str = "expression",
    wrong_answers=(),
    hidden: bool = False,
    unit=(),
    uses: dict | None = None,
    built=None,
    task: str | None = None,
) -> None:
    """Check that a sympy expression equals ``expected`` (simplify, then random points).

    ``symbols``: extra symbols (or names) the answer may use besides those of ``expected``.
    ``wrong_answers``: ``(message, expression)`` pairs of known mistakes, named on a match.
    ``hidden=True`` draws the numeric points from the private seed (``ROTATIONS_HIDDEN_SEED``).
    ``unit``: names of symbols that form a unit vector (equal on the unit sphere is equal).

    Error carried forward, as in :func:`check_symbolic_matrix`: ``uses={"E": (E,
    expected_E)}`` is the learner's earlier matrix with its right value and ``built(E)`` what
    this expression is made of it (``E.det()``, say).
    """
    student_expr = student_answer(student_expr, name)
    own_name, own, own_expected = None, None, None
    if uses:
        own_name, (own, own_expected) = next(iter(uses.items()))
        own = student_answer(own, own_name)
    by_name = _expected_symbols(expected, symbols)
    expected = sp.sympify(expected)
    student = _rename(_as_sympy(student_expr, name, matrix=False), by_name, name)
    syms = sorted(by_name.values(), key=lambda s: s.name)
    bad = _compare(student, expected, syms, name, hidden, unit)
    if bad is None:
        print(f"{name}: correct")
        return
    if own_name is not None and _carried(
        sp.ImmutableMatrix([[student]]),
        own,
        own_expected,
        None if built is None else (lambda m: sp.ImmutableMatrix([[built(m)]])),
        by_name,
        syms,
        unit,
    ):
        print(f"{name}: correct for your {own_name}")
        print(carried_message(name, own_name, task))
        return
    pt, s, e = bad
    lines = [
        f"{name}: not equal to the expected expression.",
        f"Your answer: {student}",
        f"At {_point_text(pt)} your answer is {_num(s)}, the expected value is {_num(e)}.",
    ]
    for message, wrong in wrong_answers:
        if _compare(student, sp.sympify(wrong), syms, name, unit=unit) is None:
            lines.append(f"Diagnosis: {message}")
            break
    raise CheckFailed("\n".join(lines)) from None


@learner_facing
def check_symbolic_matrix(
    student_matrix,
    expected,
    symbols=None,
    name: str = "matrix",
    wrong_answers=(),
    hidden: bool = False,
    unit=(),
    uses: dict | None = None,
    built=None,
    task: str | None = None,
    transposed: str | None = TRANSPOSED,
) -> None:
    """Check that a sympy Matrix equals ``expected`` entry by entry.

    On failure the message names the first entry that differs, shows both entries and a point
    where their values differ. The transpose of ``expected`` is recognised (the inverse
    rotation), and so is each ``(message, matrix)`` of ``wrong_answers`` (e.g. the product in
    the other order). ``hidden=True`` draws the numeric points from the private seed.
    ``unit``: names of symbols that form a unit vector (equal on the unit sphere is equal).
    ``transposed``: the diagnosis of the transpose (by default that of a rotation matrix; say
    what it means for another square matrix, or None not to try it).

    Error carried forward: ``uses={"v_rot": (v_rot, expected_v_rot)}`` is the learner's earlier
    answer (read after this one) with its right value, and ``built(v_rot)`` what this answer
    is made of it. When the earlier answer is wrong and this one equals ``built`` of it, it
    passes with "fix ``task`` first".
    """
    student_matrix = student_answer(student_matrix, name)
    own_name, own, own_expected = None, None, None
    if uses:
        own_name, (own, own_expected) = next(iter(uses.items()))
        own = student_answer(own, own_name)
    expected = sp.ImmutableMatrix(expected)
    by_name = _expected_symbols(expected, symbols)
    student = _as_sympy(student_matrix, name, matrix=True)
    student = _rename(student, by_name, name)
    syms = sorted(by_name.values(), key=lambda s: s.name)
    if student.shape != expected.shape:
        raise CheckFailed(
            f"{name}: your matrix has shape {student.shape}; expected {expected.shape}."
        ) from None
    for i in range(expected.rows):
        for j in range(expected.cols):
            bad = _compare(student[i, j], expected[i, j], syms, f"{name}[{i},{j}]", hidden, unit)
            if bad is None:
                continue
            if own_name is not None and _carried(
                student, own, own_expected, built, by_name, syms, unit
            ):
                print(f"{name}: correct for your {own_name}")
                print(carried_message(name, own_name, task))
                return
            pt, s, e = bad
            lines = [
                f"{name}: entry [{i}, {j}] differs from the expected one.",
                f"Your entry [{i}, {j}]: {student[i, j]}",
                f"At {_point_text(pt)} it is {_num(s)}; the expected entry there is {_num(e)}.",
            ]
            candidates = (
                [(transposed, expected.T)]
                if (transposed and expected.shape[0] == expected.shape[1])
                else []
            )
            candidates += list(wrong_answers)
            for message, wrong in candidates:
                wrong = sp.ImmutableMatrix(wrong)
                if wrong.shape == student.shape and all(
                    _compare(student[k, m], wrong[k, m], syms, f"{name}-alt", unit=unit) is None
                    for k in range(wrong.rows)
                    for m in range(wrong.cols)
                ):
                    lines.append(f"Diagnosis: {message}")
                    break
            raise CheckFailed("\n".join(lines)) from None
    print(f"{name}: correct ({expected.rows}x{expected.cols} entries equal)")


def _same(a, b, syms, unit) -> bool:
    return a.shape == b.shape and all(
        _compare(a[k, m], b[k, m], syms, "forward", unit=unit) is None
        for k in range(a.rows)
        for m in range(a.cols)
    )


def _carried(student, own, own_expected, built, by_name, syms, unit) -> bool:
    """Whether ``student`` is ``built(own)`` for a wrong earlier answer ``own``."""
    if built is None or not isinstance(own, sp.MatrixBase):
        return False
    try:
        own_expected = sp.ImmutableMatrix(own_expected)
        names = {s.name: s for s in own_expected.free_symbols} | by_name
        free = own.free_symbols
        if any(s.name not in names for s in free):
            return False
        own = sp.ImmutableMatrix(own.xreplace({s: names[s.name] for s in free}))
        syms = sorted(set(syms) | own_expected.free_symbols, key=lambda s: s.name)
        if _same(own, own_expected, syms, unit):
            return False  # the earlier answer is right: this one is simply wrong
        mine = sp.ImmutableMatrix(built(own))
    except Exception:
        return False
    return _same(student, mine, syms, unit)
