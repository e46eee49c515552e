"""Rebuild values from the plain data of :mod:`autograder.kernel.encode`, trusting none of it.

Used on both sides: the kernel decodes the inputs the grader sends, the grader decodes what the
student's kernel answered. Every tag is checked (known dtype, shape that matches the bytes,
bounded sizes); anything malformed raises :class:`DecodeError`, which the grader turns into "no
usable result" for that probe.

sympy answers arrive as ``srepr`` text. They are rebuilt by :func:`parse_srepr`, a parser of
our own: the text is parsed with :func:`ast.parse` (which only parses) and every node must be a
call of an allowed sympy constructor (:data:`SYMPY_CONSTRUCTORS`), a number, a string, a
tuple/list, ``True``/``False``/``None`` or a keyword argument of those. Names are looked up in
that allow-list only, so nothing of the text can reach a builtin, an attribute or an import.
``eval``, ``sympify`` and ``parse_expr`` are never applied to student text.
"""

from __future__ import annotations

import ast
import base64
import math

import numpy as np

from .encode import MAX_DEPTH, MAX_ITEMS, MAX_TEXT, NUMERIC_KINDS

__all__ = ["DecodeError", "Opaque", "SYMPY_CONSTRUCTORS", "decode", "parse_srepr"]


class DecodeError(ValueError):
    """The data is not a well-formed encoding of a value."""


class Opaque:
    """A value the kernel could not send as data: its type name and the start of its repr."""

    def __init__(self, type_name: str, text: str, why: str = ""):
        self.type_name, self.text, self.why = type_name, text, why

    def __repr__(self) -> str:
        return self.text if not self.why else f"<{self.type_name}: {self.why}>"


#: The sympy names an srepr text may call: atoms, arithmetic, the functions a rotation course
#: uses, matrices, and the assumption keywords of Symbol. Nothing else is reachable.
SYMPY_CONSTRUCTORS = (
    "Symbol",
    "Dummy",
    "Integer",
    "Rational",
    "Float",
    "Half",
    "One",
    "Zero",
    "NegativeOne",
    "Pi",
    "Exp1",
    "ImaginaryUnit",
    "Infinity",
    "NegativeInfinity",
    "ComplexInfinity",
    "NaN",
    "pi",
    "E",
    "I",
    "oo",
    "zoo",
    "nan",
    "Add",
    "Mul",
    "Pow",
    "Abs",
    "sign",
    "sqrt",
    "exp",
    "log",
    "sin",
    "cos",
    "tan",
    "cot",
    "sec",
    "csc",
    "asin",
    "acos",
    "atan",
    "atan2",
    "acot",
    "sinh",
    "cosh",
    "tanh",
    "re",
    "im",
    "conjugate",
    "Max",
    "Min",
    "Piecewise",
    "ExprCondPair",
    "Eq",
    "Ne",
    "Lt",
    "Le",
    "Gt",
    "Ge",
    "StrictLessThan",
    "LessThan",
    "StrictGreaterThan",
    "GreaterThan",
    "Equality",
    "Unequality",
    "And",
    "Or",
    "Not",
    "BooleanTrue",
    "BooleanFalse",
    "true",
    "false",
    "Tuple",
    "FiniteSet",
    "EmptySet",
    "Interval",
    "Union",
    "MutableDenseMatrix",
    "ImmutableDenseMatrix",
    "Matrix",
    "ImmutableMatrix",
    "MutableSparseMatrix",
    "ImmutableSparseMatrix",
    "Quaternion",
    "Derivative",
    "Function",
    "AppliedUndef",
    "Integral",
    "Lambda",
)
_LITERALS = {"True": True, "False": False, "None": None}
#: sympy's singletons, which srepr writes as bare names (srepr(sp.pi) == "pi").
_CONSTANTS = (
    "pi",
    "E",
    "I",
    "oo",
    "zoo",
    "nan",
    "true",
    "false",
    "EulerGamma",
    "GoldenRatio",
    "Catalan",
    "EmptySet",
)


def _constant(name: str):
    import sympy as sp

    return getattr(sp.S, name) if name == "EmptySet" else getattr(sp, name)


#: Deepest nesting of an srepr expression tree (far beyond any honest answer).
MAX_SREPR_DEPTH = 200


def _sympy_namespace():
    import sympy as sp

    names = {}
    for name in SYMPY_CONSTRUCTORS:
        obj = getattr(sp, name, None)
        if obj is not None:
            names[name] = obj
    names["Half"] = lambda: sp.S.Half
    names["One"] = lambda: sp.S.One
    names["Zero"] = lambda: sp.S.Zero
    names["NegativeOne"] = lambda: sp.S.NegativeOne
    names["Pi"] = lambda: sp.pi
    names["Exp1"] = lambda: sp.E
    names["ImaginaryUnit"] = lambda: sp.I
    names["Infinity"] = lambda: sp.oo
    names["NegativeInfinity"] = lambda: -sp.oo
    names["ComplexInfinity"] = lambda: sp.zoo
    names["NaN"] = lambda: sp.nan
    names["BooleanTrue"] = lambda: sp.true
    names["BooleanFalse"] = lambda: sp.false
    names["EmptySet"] = lambda: sp.S.EmptySet
    return names


def parse_srepr(text: str):
    """The sympy object described by the srepr ``text``; :class:`DecodeError` if it is not one
    built from :data:`SYMPY_CONSTRUCTORS` and literals only."""
    if not isinstance(text, str) or len(text) > MAX_TEXT:
        raise DecodeError("a sympy answer must be srepr text of bounded length")
    try:
        tree = ast.parse(text, mode="eval")
    except (SyntaxError, ValueError, RecursionError, MemoryError) as exc:
        raise DecodeError(f"not srepr text ({type(exc).__name__})") from None
    names = _sympy_namespace()

    def build(node, depth: int):
        if depth > MAX_SREPR_DEPTH:
            raise DecodeError("sympy expression nested too deeply")
        if isinstance(node, ast.Constant):
            if isinstance(node.value, (int, float, str, bool)) or node.value is None:
                if isinstance(node.value, str) and len(node.value) > 1000:
                    raise DecodeError("string too long inside a sympy answer")
                if isinstance(node.value, int) and abs(node.value) > 10**4000:
                    raise DecodeError("integer too large inside a sympy answer")
                return node.value
            raise DecodeError(f"literal of type {type(node.value).__name__} not allowed")
        if (
            isinstance(node, ast.UnaryOp)
            and isinstance(node.op, ast.USub)
            and isinstance(node.operand, ast.Constant)
            and isinstance(node.operand.value, (int, float))
        ):
            return -node.operand.value
        if isinstance(node, (ast.Tuple, ast.List)):
            items = [build(e, depth + 1) for e in node.elts]
            return tuple(items) if isinstance(node, ast.Tuple) else items
        if isinstance(node, ast.Name) and node.id in _LITERALS:
            return _LITERALS[node.id]
        if isinstance(node, ast.Name) and node.id in _CONSTANTS:  # srepr(pi) is "pi"
            return _constant(node.id)
        if isinstance(node, ast.Call) and isinstance(node.func, ast.Name):
            func = names.get(node.func.id)
            if func is None:
                raise DecodeError(f"{node.func.id!r} is not an allowed sympy constructor")
            args = [build(a, depth + 1) for a in node.args]
            kwargs = {}
            for kw in node.keywords:
                if kw.arg is None:
                    raise DecodeError("** arguments are not allowed")
                kwargs[kw.arg] = build(kw.value, depth + 1)
            try:
                return func(*args, **kwargs)
            except DecodeError:
                raise
            except Exception as exc:
                raise DecodeError(f"{node.func.id}(...) failed: {type(exc).__name__}") from None
        raise DecodeError(f"{type(node).__name__} is not allowed in a sympy answer")

    try:
        return build(tree.body, 0)
    except RecursionError:
        raise DecodeError("sympy expression nested too deeply") from None


class _Budget:
    def __init__(self):
        self.items = 0

    def spend(self, n: int):
        self.items += n
        if self.items > MAX_ITEMS:
            raise DecodeError(f"more than {MAX_ITEMS} items")


def _float(v):
    if isinstance(v, bool):
        raise DecodeError("a boolean where a float was expected")
    if isinstance(v, (int, float)):
        return float(v)
    if isinstance(v, dict) and v.get("$") == "f" and v.get("v") in ("nan", "inf", "-inf"):
        return float(v["v"])
    raise DecodeError("not a float")


def _array(d: dict, budget: _Budget) -> np.ndarray:
    try:
        dtype = np.dtype(d["dtype"])
        shape = tuple(int(n) for n in d["shape"])
        raw = base64.b64decode(d["data"], validate=True)
    except (KeyError, TypeError, ValueError) as exc:
        raise DecodeError(f"malformed array ({type(exc).__name__})") from None
    if dtype.kind not in NUMERIC_KINDS or dtype.hasobject or any(n < 0 for n in shape):
        raise DecodeError(f"array dtype {dtype} not allowed")
    size = math.prod(shape)
    budget.spend(size)
    if size * dtype.itemsize != len(raw):
        raise DecodeError("array bytes do not match its shape and dtype")
    return np.frombuffer(raw, dtype=dtype).reshape(shape).copy()


def _decode(x, budget: _Budget, depth: int):
    if depth > MAX_DEPTH + 1:
        raise DecodeError("nested too deeply")
    if x is None or isinstance(x, (bool, int, str)):
        return x
    if isinstance(x, float):
        return x
    if isinstance(x, list):
        budget.spend(len(x))
        return [_decode(v, budget, depth + 1) for v in x]
    if not isinstance(x, dict):
        raise DecodeError(f"unexpected {type(x).__name__}")
    tag = x.get("$")
    if tag == "nd":
        a = _array(x, budget)
        if x.get("matrix") is True and a.ndim == 2:
            import warnings

            with warnings.catch_warnings():  # np.matrix's PendingDeprecationWarning
                warnings.simplefilter("ignore")
                return np.asmatrix(a)
        return a
    if tag == "sc":
        a = _array(x, budget)
        if a.shape != (1,):
            raise DecodeError("a numpy scalar must have one entry")
        return a[0]
    if tag == "obj":
        shape = tuple(int(n) for n in x.get("shape", ()))
        items = x.get("v")
        if not isinstance(items, list) or len(items) != math.prod(shape):
            raise DecodeError("malformed object array")
        budget.spend(len(items))
        out = np.empty(len(items), dtype=object)
        for i, v in enumerate(items):
            out[i] = _decode(v, budget, depth + 1)
        return out.reshape(shape)
    if tag == "f":
        return _float(x)
    if tag == "c":
        v = x.get("v")
        if not isinstance(v, list) or len(v) != 2:
            raise DecodeError("malformed complex")
        return complex(_float(v[0]), _float(v[1]))
    if tag == "t":
        v = x.get("v")
        if not isinstance(v, list):
            raise DecodeError("malformed tuple")
        budget.spend(len(v))
        return tuple(_decode(e, budget, depth + 1) for e in v)
    if tag == "d":
        v = x.get("v")
        if not isinstance(v, list):
            raise DecodeError("malformed dict")
        budget.spend(len(v))
        out = {}
        for pair in v:
            if not isinstance(pair, list) or len(pair) != 2:
                raise DecodeError("malformed dict item")
            key = _decode(pair[0], budget, depth + 1)
            try:
                out[key] = _decode(pair[1], budget, depth + 1)
            except TypeError:
                raise DecodeError("unhashable dict key") from None
        return out
    if tag == "sym":
        return parse_srepr(x.get("v"))
    if tag in ("opaque", "toobig"):
        return Opaque(
            str(x.get("type", "object"))[:100],
            str(x.get("repr", ""))[:200],
            str(x.get("why", ""))[:200] if tag == "toobig" else "",
        )
    raise DecodeError(f"unknown tag {tag!r}")


def decode(data):
    """The value encoded in ``data``; :class:`DecodeError` when it is malformed."""
    return _decode(data, _Budget(), 0)
