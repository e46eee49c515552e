"""The judge: plan a test cell's probes, and judge the student's outcomes, in the grader process.

A test cell (from the instructor's source notebook, never the student's copy) is run here twice
with the same checks a learner runs in JupyterLab, each time behind another *boundary*
(:data:`autograder.checks._core.BOUNDARY`, through which every check reaches student code):

1. **plan** (:func:`plan_cell`): the student's names in the cell are :class:`Placeholder` s; each
   time a check calls one or reads one, the request is recorded as a probe (name, encoded
   inputs) and answered with the *model solution's* function or value (the source notebook run
   here, :func:`solution_namespace`), so the check takes the path of a right answer and asks
   for everything it would ask of one. Hidden cases are drawn for this student from the
   private seed (:func:`autograder.checks.cases.grading_student`), which never leaves this process.
2. The probes are sent into the student's sandboxed kernel, whose harness answers them with plain
   data (:mod:`autograder.kernel.harness`).
3. **judge** (:func:`judge_cell`): the same statements run again; each request is answered with
   the student's decoded outcome, and the checks compare with the reference, diagnose, and
   pass or fail. A request with no outcome (the cell did not finish, the kernel died, the data
   was malformed) fails the cell: no data, no points.

Each top-level statement of the cell is run separately, so one failing check still lets the
others report; the cell scores its points only when every statement passes. Messages of the
hidden statements are cut to their first line and diagnosis, so hidden inputs never reach
feedback.
"""

from __future__ import annotations

import ast
import builtins
import contextlib
import io
import json
import math
import os
import re
import threading
import warnings
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..kernel.capture import Outcome, call_student
from ..kernel.decode import DecodeError, Opaque, decode
from ..kernel.encode import encode
from .cells import cell_role, nbgrader_meta

__all__ = ["CellPlan", "CellVerdict", "NoResults", "Placeholder", "judge_cell", "plan_cell",
           "preload_checks", "solution_namespace", "split_hidden"]

HIDDEN_BEGIN = "### BEGIN HIDDEN TESTS"
HIDDEN_END = "### END HIDDEN TESTS"
_HIDDEN_BLOCK = re.compile(rf"^[ \t]*{HIDDEN_BEGIN}[ \t]*$(.*?)^[ \t]*{HIDDEN_END}[ \t]*$",
                           re.MULTILINE | re.DOTALL)
#: Builtin names that a test cell may use although they are not defined in it.
_BASE_NAMES = {"np", "numpy", "sp", "sympy", "math"}


def _checks_core():
    """:mod:`autograder.checks._core`, imported when a cell is first planned or judged: the
    checks import sympy and every concept's module, which splitting a cell or reading a
    cached plan does not need."""
    from ..checks import _core

    return _core


def preload_checks() -> threading.Thread:
    """Import the checks in a background thread (started while the student's kernel runs, so
    that the import and the kernel's work overlap); the judge waits for it on first use."""
    thread = threading.Thread(target=_checks_core, name="preload-checks", daemon=True)
    thread.start()
    return thread


class SolutionError(RuntimeError):
    """The instructor's source notebook does not run (the probes are planned against it)."""


class NoResults(BaseException):
    """A check asked for a student outcome that did not come back from the kernel.

    A ``BaseException``, so that no ``except Exception`` inside a check can swallow it."""


class Placeholder:
    """Stands for a student's object (function or value) named ``name`` in a test cell."""

    def __init__(self, name: str):
        self.__name__ = name
        self._name = name

    def __call__(self, *args, **kwargs):  # only ever called through the boundary
        raise NoResults(f"{self._name} was called outside the boundary")

    def __repr__(self) -> str:
        return self._name


def split_hidden(source: str) -> list[tuple[str, bool]]:
    """``source`` as (code, hidden) parts in order, split at the hidden-test markers."""
    parts, pos = [], 0
    for m in _HIDDEN_BLOCK.finditer(source):
        parts.append((source[pos:m.start()], False))
        parts.append((m.group(1), True))
        pos = m.end()
    parts.append((source[pos:], False))
    return [(code, hidden) for code, hidden in parts if code.strip()]


def _statements(source: str):
    """(code object, hidden, text) for each top-level statement of the cell."""
    for code, hidden in split_hidden(source):
        tree = ast.parse(code)
        for node in tree.body:
            text = ast.get_source_segment(code, node) or ""
            yield compile(ast.Module([node], type_ignores=[]), "<test cell>", "exec"), hidden, text


def student_names(source: str) -> list[str]:
    """The names a test cell uses without defining them: the student's objects."""
    loaded, stored = [], set()
    for code, _ in split_hidden(source):
        for node in ast.walk(ast.parse(code)):
            if isinstance(node, ast.Name):
                if isinstance(node.ctx, ast.Load):
                    loaded.append(node.id)
                else:
                    stored.add(node.id)
            elif isinstance(node, ast.alias):
                stored.add((node.asname or node.name).split(".")[0])
            elif isinstance(node, (ast.FunctionDef, ast.ClassDef)):
                stored.add(node.name)
            elif isinstance(node, ast.arg):
                stored.add(node.arg)
    out = []
    for name in loaded:
        if (name not in stored and name not in _BASE_NAMES and not hasattr(builtins, name)
                and name not in out):
            out.append(name)
    return out


def _namespace(source: str) -> dict:
    import sympy

    ns = {"__builtins__": builtins, "__name__": "__test_cell__", "np": np, "numpy": np,
          "sp": sympy, "sympy": sympy, "math": math}
    for name in student_names(source):
        ns[name] = Placeholder(name)
    return ns


def _strip_magics(code: str) -> str:
    return "\n".join("pass  # " + line if line.lstrip().startswith(("%", "!")) else line
                     for line in code.splitlines())


def solution_namespace(source_nb, folder: Path | None = None) -> dict:
    """Run the source notebook's non-test code cells here (trusted code) and return their
    namespace: the model answers the planner probes with."""
    from IPython.display import display

    ns: dict = {"__builtins__": builtins, "__name__": "__main__", "display": display}
    cwd = os.getcwd()
    os.environ.setdefault("MPLBACKEND", "Agg")
    try:
        if folder is not None:
            os.chdir(folder)
        with contextlib.redirect_stdout(io.StringIO()), warnings.catch_warnings():
            warnings.simplefilter("ignore")
            for number, cell in enumerate(source_nb.cells):
                meta = nbgrader_meta(cell)
                if cell.cell_type != "code" or cell_role(cell) == "test":
                    continue
                try:
                    exec(compile(_strip_magics(cell.source), "<solution>", "exec"), ns)
                except Exception as exc:
                    raise SolutionError(f"the model solution fails in cell {number} "
                                        f"({meta.get('grade_id', 'no grade id')}): "
                                        f"{type(exc).__name__}: {exc}") from exc
    finally:
        os.chdir(cwd)
    return ns


# ------------------------------------------------------------------------------- boundaries
_PENDING = Opaque("pending", "<not known while planning>")


class _PlanBoundary:
    def __init__(self, solution: dict):
        self.solution, self.probes = solution, []

    def call(self, func, args, kwargs):
        if not isinstance(func, Placeholder):
            return call_student(func, *args, **kwargs)  # a function of the test cell itself
        self.probes.append({"kind": "call", "name": func._name, "args": encode(tuple(args)),
                            "kwargs": encode(dict(kwargs))})
        model = self.solution.get(func._name)
        if callable(model):
            return call_student(model, *args, **kwargs)
        return Outcome(value=_PENDING)

    def answer(self, value, name):
        if not isinstance(value, Placeholder):
            return value
        self.probes.append({"kind": "value", "name": value._name})
        return self.solution.get(value._name, _PENDING)


class _StudentError(Exception):
    """An exception the student's code raised in the kernel (type name kept for messages)."""


_BUILTIN_ERRORS = {name: getattr(builtins, name) for name in dir(builtins)
                   if isinstance(getattr(builtins, name), type)
                   and issubclass(getattr(builtins, name), Exception)}


def _rebuild_error(data: dict) -> BaseException:
    name, message = str(data.get("type", "Exception")), str(data.get("message", ""))
    if data.get("not_implemented"):
        return NotImplementedError(message)
    cls = _BUILTIN_ERRORS.get(name)
    if cls is not None and cls not in (NotImplementedError,):
        try:
            return cls(message)
        except Exception:
            pass
    safe = name if name.isidentifier() else "Exception"
    return type(safe, (_StudentError,), {})(message)


class _JudgeBoundary:
    def __init__(self, plan, outcomes: list | None):
        self.probes, self.outcomes = plan.probes, outcomes
        self.starts = list(plan.starts) + [len(plan.probes)]
        self.pos = self.end = 0

    def statement(self, number: int) -> None:
        """Each top-level statement replays its own planned span of probes."""
        self.pos, self.end = self.starts[number], self.starts[number + 1]

    def _next(self, kind: str, name: str, args=None, kwargs=None) -> dict:
        i = self.pos
        self.pos += 1
        if i >= self.end:
            raise NoResults("the check asked for more results than it planned (a check whose "
                            "requests depend on the answers)")
        planned = self.probes[i]
        if planned["kind"] != kind or planned["name"] != name or (
                kind == "call" and (planned["args"] != encode(tuple(args))
                                    or planned["kwargs"] != encode(dict(kwargs)))):
            raise NoResults(f"request {i} of the check differs from the plan")
        if self.outcomes is None or i >= len(self.outcomes):
            raise NoResults("no result came back from your kernel")
        got = self.outcomes[i]
        if not isinstance(got, dict):
            raise NoResults("malformed result from your kernel")
        return got

    def call(self, func, args, kwargs):
        if not isinstance(func, Placeholder):
            return call_student(func, *args, **kwargs)
        got = self._next("call", func._name, args, kwargs)
        if got.get("missing"):
            return Outcome(error=NameError(f"name {func._name!r} is not defined: run the cell "
                                           "that defines it (and check its spelling)"))
        if "not_callable" in got:
            return Outcome(error=TypeError(f"{func._name} is a {got['not_callable']!s:.40}, not "
                                           "a function"))
        n = got.get("n_warnings", 0)
        outcome = Outcome(warnings=[None] * (n if isinstance(n, int) and 0 <= n < 10**6 else 0),
                          stdout=str(got.get("stdout", ""))[:2000],
                          stderr=str(got.get("stderr", ""))[:2000])
        if isinstance(got.get("error"), dict):
            outcome.error = _rebuild_error(got["error"])
            return outcome
        try:
            outcome.value = decode(got.get("value"))
        except DecodeError as exc:
            outcome.value = Opaque("unreadable", f"<a result that could not be read: {exc}>")
        return outcome

    def answer(self, value, name):
        if not isinstance(value, Placeholder):
            return value
        got = self._next("value", value._name)
        if got.get("missing"):
            raise _checks_core().CheckFailed(f"{value._name}: not defined. Run the cell that "
                                             f"assigns {value._name} (and check its spelling).")
        try:
            return decode(got.get("value"))
        except DecodeError as exc:
            raise _checks_core().CheckFailed(f"{value._name}: your answer could not be read "
                                             f"({exc}).") from None


@contextlib.contextmanager
def _behind(boundary):
    core = _checks_core()
    saved = core.BOUNDARY
    core.BOUNDARY = boundary
    try:
        yield
    finally:
        core.BOUNDARY = saved


# ------------------------------------------------------------------------------- the cell
@dataclass
class CellPlan:
    grade_id: str
    probes: list = field(default_factory=list)
    #: index of the first probe of each top-level statement of the cell
    starts: list = field(default_factory=list)

    def harness_source(self) -> str:
        """The code that replaces the test cell in the student's kernel."""
        spec = json.dumps({"cell": self.grade_id, "probes": self.probes}, separators=(",", ":"))
        return ("import autograder.kernel.harness as _rotations_harness\n"
                f"_rotations_harness.run_probes({spec!r})")


@dataclass
class StatementResult:
    hidden: bool
    passed: bool
    text: str  # what the learner may see


@dataclass
class CellVerdict:
    grade_id: str
    points: float
    score: float
    statements: list[StatementResult] = field(default_factory=list)
    no_results: bool = False

    @property
    def passed(self) -> bool:
        return self.score >= self.points

    @property
    def message(self) -> str:
        return "\n".join(s.text for s in self.statements if s.text)


def _run_statements(source: str, before=None):
    ns = _namespace(source)
    for number, (code, hidden, text) in enumerate(_statements(source)):
        if before is not None:
            before(number)
        buf = io.StringIO()
        err = None
        with contextlib.redirect_stdout(buf), contextlib.redirect_stderr(io.StringIO()), \
                warnings.catch_warnings(), np.errstate(all="ignore"):
            warnings.simplefilter("ignore")
            try:
                exec(code, ns)
            except NoResults as exc:
                err = exc
            except Exception as exc:
                err = exc
        yield hidden, text, buf.getvalue(), err


def plan_cell(grade_id: str, source: str, solution: dict) -> CellPlan:
    """The probes of one test cell, planned against the model solution."""
    boundary = _PlanBoundary(solution)
    plan = CellPlan(grade_id)
    with _behind(boundary):
        for _ in _run_statements(source, before=lambda n: plan.starts.append(
                len(boundary.probes))):
            pass
    plan.probes = boundary.probes
    return plan


def _hidden_text(message: str) -> str:
    lines = [ln for ln in message.splitlines() if ln.strip()]
    keep = lines[:1] + [ln for ln in lines[1:] if ln.startswith("Diagnosis:")][:1]
    return "A hidden test failed: " + "\n".join(keep) if keep else "A hidden test failed."


def judge_cell(plan: CellPlan, source: str, points: float, outcomes: list | None) -> CellVerdict:
    """Judge one test cell: run its statements on the student's ``outcomes`` (None: the cell
    sent none) and score it ``points`` when every statement passes, else 0."""
    verdict = CellVerdict(plan.grade_id, points, 0.0)
    boundary = _JudgeBoundary(plan, outcomes)
    all_ok = True
    with _behind(boundary):
        for hidden, _text, printed, err in _run_statements(source, before=boundary.statement):
            if err is None:
                shown = printed.strip()
                if hidden:
                    shown = "\n".join(f"(hidden test) {ln}" for ln in shown.splitlines()
                                      if ln.strip() and "AUTOGRADER-FLAG" not in ln)
                verdict.statements.append(StatementResult(hidden, True, shown))
                continue
            all_ok = False
            if isinstance(err, NoResults):
                verdict.no_results = True
                msg = ("No results came back from your kernel for this test: the notebook "
                       "stopped before this cell finished (an error, a time-out or a crash of "
                       "the kernel). Run the whole notebook top to bottom (Kernel > Restart "
                       "Kernel and Run All Cells) and make sure it finishes.")
                if not str(err).startswith("no result"):
                    msg = f"The grader could not judge this test ({err})."
            elif isinstance(err, _checks_core().CheckFailed):
                msg = str(err)
            elif isinstance(err, AssertionError):
                msg = str(err) or "AssertionError"
            else:
                msg = f"The test itself failed to run: {type(err).__name__}: {err}"
            if hidden and not isinstance(err, NoResults):
                msg = _hidden_text(msg)
                if any(not s.hidden and not s.passed and _hidden_text(s.text) == msg
                       for s in verdict.statements):
                    continue  # the visible test failed the same way (one answer): said once
            verdict.statements.append(StatementResult(hidden, False, msg))
    if all_ok and verdict.statements:
        verdict.score = float(points)
    return verdict
