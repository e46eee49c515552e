"""Plain data for what crosses between the grader and a student's kernel (both directions).

A value becomes JSON-able data made of ``None``, booleans, numbers, strings, lists and tagged
dicts; nothing that needs code to rebuild. The tags:

==========================  =================================================================
``{"$": "nd", ...}``        a numpy array (also ``np.matrix`` with ``"matrix": true``): dtype
                            string, shape, raw bytes in base64: exact, NaN and inf included
``{"$": "obj", ...}``       a numpy array of dtype object: shape and the encoded items
``{"$": "sc", ...}``        a numpy scalar (``np.float32(1.5)``): a one-item ``nd``
``{"$": "f", "v": text}``   a Python float that JSON cannot hold (``nan``, ``inf``, ``-inf``)
``{"$": "c", "v": [re, im]}``  a complex number (re and im encoded like floats)
``{"$": "t", "v": [...]}``  a tuple (lists are JSON lists)
``{"$": "d", "v": [[k, v], ...]}``  a dict, keys encoded like values
``{"$": "sym", "v": text}`` a sympy object as ``sympy.srepr`` text (rebuilt on the grader side
                            by a parser that accepts only sympy constructors and literals)
``{"$": "opaque", ...}``    anything else: its type name and the start of its ``repr``
==========================  =================================================================

Sizes are bounded (:data:`MAX_ITEMS`, :data:`MAX_DEPTH`, :data:`MAX_TEXT`): a value beyond them
is encoded as ``{"$": "toobig", ...}`` saying which bound it broke, never truncated silently.
Decoding (:mod:`autograder.kernel.decode`) trusts none of it.
"""

from __future__ import annotations

import base64
import math
import sys

import numpy as np

__all__ = ["MAX_DEPTH", "MAX_ITEMS", "MAX_TEXT", "encode"]

#: Largest number of array entries (or list items, counted over the whole value).
MAX_ITEMS = 1_000_000
#: Deepest nesting of lists, tuples and dicts.
MAX_DEPTH = 16
#: Longest string (characters); also the longest srepr of a sympy answer.
MAX_TEXT = 200_000
#: Array dtypes sent as raw bytes (the grader accepts exactly these).
NUMERIC_KINDS = "biufc"


class _Budget:
    def __init__(self):
        self.items = 0

    def spend(self, n: int) -> bool:
        self.items += n
        return self.items <= MAX_ITEMS


def _float(x: float):
    return x if math.isfinite(x) else {"$": "f", "v": repr(float(x))}


def _array(a: np.ndarray, budget: _Budget, depth: int):
    if not budget.spend(int(a.size)):
        return {"$": "toobig", "why": f"an array of {a.size} entries", "type": "ndarray"}
    if a.dtype.kind in NUMERIC_KINDS:
        a = np.ascontiguousarray(a)
        return {
            "$": "nd",
            "dtype": a.dtype.str,
            "shape": list(a.shape),
            "data": base64.b64encode(a.tobytes()).decode("ascii"),
        }
    if a.dtype.kind == "O":
        return {
            "$": "obj",
            "shape": list(a.shape),
            "v": [_encode(x, budget, depth + 1) for x in a.ravel().tolist()],
        }
    return {"$": "opaque", "type": f"ndarray of dtype {a.dtype}", "repr": repr(a)[:200]}


def _sympy(x):
    """srepr text when ``x`` is a sympy object (sympy is only looked at if already imported)."""
    sp = sys.modules.get("sympy")
    if sp is None:
        return None
    if isinstance(x, (sp.Basic, sp.MatrixBase)):
        text = sp.srepr(x)
        if len(text) > MAX_TEXT:
            return {
                "$": "toobig",
                "why": f"a sympy expression of {len(text)} characters",
                "type": type(x).__name__,
            }
        return {"$": "sym", "v": text}
    return None


def _encode(x, budget: _Budget, depth: int):
    if depth > MAX_DEPTH:
        return {
            "$": "toobig",
            "why": f"nested more than {MAX_DEPTH} levels deep",
            "type": type(x).__name__,
        }
    # exact types first: a subclass of int or float may carry behaviour of its own
    if x is None or type(x) is bool or type(x) is int:
        return x
    if type(x) is float:
        return _float(x)
    if type(x) is complex:
        return {"$": "c", "v": [_float(x.real), _float(x.imag)]}
    if type(x) is str:
        if len(x) > MAX_TEXT:
            return {"$": "toobig", "why": f"a string of {len(x)} characters", "type": "str"}
        return x
    if isinstance(x, np.ndarray):
        out = _array(np.asarray(x), budget, depth)
        if isinstance(x, np.matrix):
            out["matrix"] = True
        return out
    if isinstance(x, np.generic):
        a = np.asarray(x)
        if a.dtype.kind in NUMERIC_KINDS:
            out = _array(a.reshape(1), budget, depth)
            out["$"] = "sc"
            return out
    if type(x) in (list, tuple):
        if not budget.spend(len(x)):
            return {
                "$": "toobig",
                "why": f"a {type(x).__name__} of {len(x)} items",
                "type": type(x).__name__,
            }
        items = [_encode(v, budget, depth + 1) for v in x]
        return items if type(x) is list else {"$": "t", "v": items}
    if type(x) is dict:
        if not budget.spend(len(x)):
            return {"$": "toobig", "why": f"a dict of {len(x)} items", "type": "dict"}
        return {
            "$": "d",
            "v": [
                [_encode(k, budget, depth + 1), _encode(v, budget, depth + 1)] for k, v in x.items()
            ],
        }
    sym = _sympy(x)
    if sym is not None:
        return sym
    try:
        text = repr(x)[:200]
    except Exception:
        text = "<unprintable>"
    return {"$": "opaque", "type": type(x).__name__, "repr": text}


def encode(x):
    """``x`` as plain JSON-able data (see the module docstring); never raises."""
    try:
        return _encode(x, _Budget(), 0)
    except Exception as exc:
        return {
            "$": "opaque",
            "type": type(x).__name__,
            "repr": f"<could not be read: {type(exc).__name__}>",
        }
