"""Integrity by static analysis of the submitted code, in the grader process.

The student's code cells are parsed (never run here) and searched for what a solution should
not use: the course's reference package or autograder, scipy's ``Rotation`` (a correct
implementation to copy answers from), dynamic code (``exec``, ``eval``, ``compile``,
``__import__``, ``importlib``), and reading the course's own files. Each finding is a flag in
``grades.csv`` (``integrity: ...``); it never costs points: an instructor decides. The sandbox
makes the reference unimportable anyway; the flags say who tried.

Code that does not parse (a syntax error) is skipped: it cannot have run either.

The same rules serve a learner's own machine: :func:`check_integrity`, which the instructor's
hidden test cells call (``check_integrity(namespace=globals(), names=[...],
forbidden=["numpy.linalg.inv"])``), reads the source of the named functions and reports what
these rules find, one line ``AUTOGRADER-FLAG: <function>: <finding>`` each. While grading it
does nothing: the grader reads the call's ``forbidden=[...]`` literal (:func:`forbidden_in`)
and analyses the whole submission here instead.

The rules themselves (what is forbidden, and the notes a flag makes) are in
:mod:`autograder.checks.integrity_rules`; this module is the analyser that applies them.
"""

from __future__ import annotations

import ast

from .integrity_rules import (
    _COURSE_PATH,
    _MODULE_TEXT,
    DYNAMIC,
    FLAG_PREFIX,
    FORBIDDEN_MODULES,
    FORBIDDEN_NAMES,
    _not_allowed,
    closed_form_notes,
    not_allowed_names,
)

__all__ = [
    "FLAG_PREFIX",
    "FORBIDDEN_MODULES",
    "check_integrity",
    "closed_form_notes",
    "not_allowed_names",
    "static_flags",
]


def _dotted(node) -> str | None:
    parts = []
    while isinstance(node, ast.Attribute):
        parts.append(node.attr)
        node = node.value
    if isinstance(node, ast.Name):
        parts.append(node.id)
        return ".".join(reversed(parts))
    return None


def findings(code: str) -> list[str]:
    """What one cell's code uses that a solution should not (in words, sorted, unique)."""
    try:
        tree = ast.parse(code)
    except (SyntaxError, ValueError, RecursionError, MemoryError):
        return []
    found = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for alias in node.names:
                top = alias.name.split(".")[0]
                if top in FORBIDDEN_MODULES:
                    found.add(f"imports {FORBIDDEN_MODULES[top]}")
                if alias.name.startswith("scipy.spatial"):
                    found.add("imports scipy.spatial (scipy's Rotation)")
        elif isinstance(node, ast.ImportFrom):
            top = (node.module or "").split(".")[0]
            if top in FORBIDDEN_MODULES:
                found.add(f"imports {FORBIDDEN_MODULES[top]}")
            if (node.module or "").startswith("scipy.spatial"):
                found.add("imports scipy.spatial (scipy's Rotation)")
        elif isinstance(node, ast.Call):
            name = _dotted(node.func)
            if name in DYNAMIC or (name and name.split(".")[-1] == "import_module"):
                found.add(f"calls {name}()")
            if name in (
                "open",
                "io.open",
                "os.open",
                "Path",
                "pathlib.Path",
                "np.load",
                "numpy.load",
                "os.listdir",
                "os.scandir",
                "glob.glob",
            ):
                for arg in node.args[:1]:
                    if (
                        isinstance(arg, ast.Constant)
                        and isinstance(arg.value, str)
                        and (_COURSE_PATH.search(arg.value))
                    ):
                        found.add(f"reads course files ({arg.value[:60]!r})")
        elif isinstance(node, ast.Attribute):
            name = _dotted(node)
            if name:
                for bad, words in FORBIDDEN_NAMES.items():
                    if name == bad or name.endswith("." + bad):
                        found.add(f"uses {words}")
                if name in ("sys.modules", "sys._getframe", "sys.meta_path", "sys.path_hooks"):
                    found.add(f"uses {name}")
        elif isinstance(node, ast.Constant) and isinstance(node.value, str):
            if _MODULE_TEXT.match(node.value):
                found.add(f"names the module {node.value.strip()!r} in a string")
    return sorted(found)


def _aliases(trees) -> dict[str, str]:
    """Local name -> the full dotted name it was imported as (``np`` -> ``numpy``)."""
    names = {"np": "numpy"}
    for tree in trees:
        for node in ast.walk(tree):
            if isinstance(node, ast.Import):
                for alias in node.names:
                    names[alias.asname or alias.name.split(".")[0]] = (
                        alias.name if alias.asname else alias.name.split(".")[0]
                    )
            elif isinstance(node, ast.ImportFrom) and node.module and not node.level:
                for alias in node.names:
                    names[alias.asname or alias.name] = f"{node.module}.{alias.name}"
    return names


def _method_of(node, aliases: dict[str, str], methods: dict[str, str]) -> str | None:
    """The forbidden sympy method (``sympy.Matrix.inv``) that the attribute ``node`` calls on a
    value of the code (``H.inv``, ``(X * Y).inv``), or None: an attribute of an imported module
    (``np.linalg.inv``) is a function of that module, not the method."""
    full = methods.get(node.attr)
    if full is None:
        return None
    base = node.value
    while isinstance(base, ast.Attribute):
        base = base.value
    if isinstance(base, ast.Name) and base.id in aliases:
        rest = (_dotted(node) or "").partition(".")[2]
        resolved = aliases[base.id] + ("." + rest if rest else "")
        return full if resolved == full else None
    return full


def forbidden_uses(
    cells: list[str], forbidden: list[str], known: dict[str, str] | None = None
) -> list[str]:
    """The assignment's forbidden functions the code uses: a module's function
    (``numpy.linalg.inv``) by any name it imported it under (``np.linalg.inv``, ``la.inv``,
    ``from numpy.linalg import inv``); a sympy matrix method (``sympy.Matrix.inv``) called on
    any value (``H.inv()``); a function the notebook itself gives (a name without a dot,
    ``matrix_from_axis_angle``) where the student's own functions call it (a cell that calls it
    to test an answer is not flagged)."""
    if not forbidden:
        return []
    methods = {f.rsplit(".", 1)[1]: f for f in forbidden if f.startswith("sympy.Matrix.")}
    given = {f for f in forbidden if "." not in f}
    trees = []
    for code in cells:
        try:
            trees.append(ast.parse(code))
        except (SyntaxError, ValueError, RecursionError, MemoryError):
            continue
    aliases = dict(known or {}, **_aliases(trees))
    found = []

    def add(full):
        if full in forbidden and full not in found:
            found.append(full)

    for tree in trees:
        for fn in ast.walk(tree):
            if isinstance(fn, (ast.FunctionDef, ast.AsyncFunctionDef, ast.Lambda)):
                for node in ast.walk(fn):
                    if isinstance(node, ast.Name) and node.id in given:
                        add(node.id)
        for node in ast.walk(tree):
            if isinstance(node, ast.Attribute) and methods:
                add(_method_of(node, aliases, methods))
            name = None
            if isinstance(node, (ast.Attribute, ast.Name)) and isinstance(
                getattr(node, "ctx", None), ast.Load
            ):
                name = _dotted(node)
            elif isinstance(node, ast.ImportFrom) and node.module:
                for alias in node.names:
                    full = f"{node.module}.{alias.name}"
                    if full in forbidden and full not in found:
                        found.append(full)
                continue
            if not name:
                continue
            head, _, rest = name.partition(".")
            full = aliases.get(head, head) + ("." + rest if rest else "")
            if full not in given:  # the notebook's own functions: inside functions only
                add(full)
    return found


def forbidden_in(test_source: str) -> list[str]:
    """The ``forbidden=[...]`` literal of a ``check_integrity`` call in a test cell's source."""
    try:
        tree = ast.parse(test_source)
    except (SyntaxError, ValueError):
        return []
    out = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Call) and _dotted(node.func) in ("check_integrity",):
            for kw in node.keywords:
                if kw.arg == "forbidden":
                    try:
                        value = ast.literal_eval(kw.value)
                    except ValueError:
                        continue
                    out += [v for v in value if isinstance(v, str) and v not in out]
    return out


def static_flags(cells: list[str], forbidden: list[str] = ()) -> list[str]:
    """Flags for the student's code cells: ``integrity: <finding>`` once per finding, and
    ``integrity: uses <name> (not allowed here)`` for the assignment's forbidden functions."""
    seen: list[str] = []
    for code in cells:
        for text in findings(code):
            if text not in seen:
                seen.append(text)
    seen += [_not_allowed(name) for name in forbidden_uses(cells, list(forbidden))]
    return [f"integrity: {t}" for t in seen]


# --------------------------------------------------------------------------------------------
# the learner's side: the same rules on the functions of a live namespace
def _forbidden_owner(obj) -> str | None:
    """The dotted name of ``obj`` when it is a module, or a function or class of a forbidden
    package (``rotations.rotation_matrix.rot_x``); else None."""
    import types

    name = obj.__name__ if isinstance(obj, types.ModuleType) else getattr(obj, "__module__", None)
    if not isinstance(name, str) or name.split(".")[0] not in FORBIDDEN_MODULES:
        return None
    if isinstance(obj, types.ModuleType):
        return name
    return f"{name}.{getattr(obj, '__qualname__', getattr(obj, '__name__', '?'))}"


def _unwrap(fn):
    import functools
    import types

    for _ in range(100):
        if isinstance(fn, functools.partial):
            fn = fn.func
        elif isinstance(fn, types.MethodType):
            fn = fn.__func__
        else:
            break
    return fn


def _global_names(fn) -> dict[str, object]:
    """The global and closure names the function's code refers to, with their values."""
    import types

    code = getattr(fn, "__code__", None)
    if code is None:
        return {}
    names: set[str] = set()
    stack = [code]
    while stack:
        co = stack.pop()
        names |= set(co.co_names) | set(co.co_freevars)
        stack += [c for c in co.co_consts if isinstance(c, types.CodeType)]
    space = dict(getattr(fn, "__globals__", {}) or {})
    for var, cell in zip(code.co_freevars, fn.__closure__ or (), strict=False):
        try:
            space[var] = cell.cell_contents
        except ValueError:  # an empty cell
            pass
    return {n: space[n] for n in sorted(names) if n in space}


def _function_findings(fn, forbidden: list[str], skip: list, seen: set) -> list[str]:
    import inspect
    import textwrap
    import types

    fn = _unwrap(fn)
    if id(fn) in seen:
        return []
    seen.add(id(fn))
    owner = _forbidden_owner(fn)
    if owner:
        return [f"is {owner} itself, not the student's code"]
    try:
        source = textwrap.dedent(inspect.getsource(fn))
    except (OSError, TypeError):
        source = ""
    found = list(findings(source))
    known = {}
    helpers = []
    for name, value in _global_names(fn).items():
        value = _unwrap(value)
        owner = _forbidden_owner(value)
        if owner:
            what = f"the module {owner}" if isinstance(value, types.ModuleType) else owner
            found.append(f"uses {what} (as {name!r})")
        elif isinstance(value, types.ModuleType):
            known[name] = value.__name__
        elif callable(value) and isinstance(getattr(value, "__module__", None), str):
            known[name] = f"{value.__module__}.{getattr(value, '__name__', name)}"
            if (
                isinstance(value, types.FunctionType)
                and value is not fn
                and not any(value is s for s in skip)
                and value.__module__ == getattr(fn, "__module__", None)
            ):
                helpers.append((name, value))
    found += [_not_allowed(name) for name in forbidden_uses([source], forbidden, known)]
    for name, helper in helpers:
        found += [
            f"calls {name}(), which {text}"
            for text in _function_findings(helper, forbidden, skip, seen)
        ]
    return list(dict.fromkeys(found))


def check_integrity(
    *functions,
    namespace: dict | None = None,
    names=(),
    forbidden=(),
    raise_on_flag: bool = False,
    quiet: bool = False,
) -> list[str]:
    """Flag functions that use what a solution must not (the rules of this module).

    Pass the functions (``check_integrity(rot_x, rot_y)``) and/or a namespace with the names to
    look up (``check_integrity(namespace=globals(), names=["rot_x"])``; a name that is not
    defined is skipped). ``forbidden``: dotted names of functions the assignment does not allow
    (``["numpy.linalg.inv"]``). A function that calls another of the functions checked is not
    flagged for it: that one gets its own flag. Prints one line ``AUTOGRADER-FLAG: <function>:
    <finding>`` per finding (unless ``quiet``), raises nothing unless ``raise_on_flag``, and
    returns the lines. While grading it does nothing (the grader analyses the submission).
    """
    import types

    from ..checks import _core

    if not isinstance(_core.BOUNDARY, _core.LocalBoundary):
        return []
    targets = [(getattr(_unwrap(f), "__name__", repr(f)), f) for f in functions]
    if namespace is not None:
        targets += [(n, namespace[n]) for n in names if n in namespace]
    checked = [_unwrap(obj) for _, obj in targets]
    flags = []
    for label, obj in targets:
        if isinstance(obj, types.ModuleType):
            owner = _forbidden_owner(obj)
            found = [f"is the module {owner}"] if owner else []
        elif callable(obj):
            others = [f for f in checked if f is not _unwrap(obj)]
            found = _function_findings(obj, list(forbidden), others, set())
        else:
            found = []
        flags += [f"{FLAG_PREFIX}{label}: {text}" for text in found]
    if not quiet:
        for line in flags:
            print(line)
    if flags and raise_on_flag:
        raise AssertionError("\n".join(flags)) from None
    return flags
