"""The judge: plan a test cell's probes, and judge the student's outcomes, in the grader process.

A test cell (from the instructor's source notebook, never the student's copy) is run here twice
with the same checks a learner runs in JupyterLab, each time behind another *boundary*
(:data:`autograder.checks._core.BOUNDARY`, through which every check reaches student code;
:mod:`autograder.grading.boundary`):

1. **plan** (:func:`plan_cell`): the student's names in the cell are :class:`Placeholder` s; each
   time a check calls one or reads one, the request is recorded as a probe (name, encoded
   inputs) and answered with the *model solution's* function or value (the source notebook run
   here, :func:`solution_namespace`), so the check takes the path of a right answer and asks
   for everything it would ask of one. Hidden cases are drawn for this student from the
   private seed (:func:`autograder.checks.seeds.grading_student`), which never leaves this process.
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
import warnings
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .boundary import (
    JudgeBoundary,
    NoResults,
    Placeholder,
    PlanBoundary,
    behind,
    checks_core,
    preload_checks,
)
from .cells import cell_role, nbgrader_meta
from .source import split_hidden, student_names

__all__ = [
    "CellPlan",
    "CellVerdict",
    "NoResults",
    "Placeholder",
    "SolutionError",
    "judge_cell",
    "plan_cell",
    "preload_checks",
    "solution_namespace",
]


class SolutionError(RuntimeError):
    """The instructor's source notebook does not run (the probes are planned against it)."""


def _statements(source: str):
    """(code object, hidden, text) for each top-level statement of the cell."""
    for code, hidden in split_hidden(source):
        tree = ast.parse(code)
        for node in tree.body:
            text = ast.get_source_segment(code, node) or ""
            yield compile(ast.Module([node], type_ignores=[]), "<test cell>", "exec"), hidden, text


def _namespace(source: str) -> dict:
    import sympy

    ns = {
        "__builtins__": builtins,
        "__name__": "__test_cell__",
        "np": np,
        "numpy": np,
        "sp": sympy,
        "sympy": sympy,
        "math": math,
    }
    for name in student_names(source):
        ns[name] = Placeholder(name)
    return ns


def _strip_magics(code: str) -> str:
    return "\n".join(
        "pass  # " + line if line.lstrip().startswith(("%", "!")) else line
        for line in code.splitlines()
    )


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
                    raise SolutionError(
                        f"the model solution fails in cell {number} "
                        f"({meta.get('grade_id', 'no grade id')}): "
                        f"{type(exc).__name__}: {exc}"
                    ) from exc
    finally:
        os.chdir(cwd)
    return ns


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
        return (
            "import autograder.kernel.harness as _rotations_harness\n"
            f"_rotations_harness.run_probes({spec!r})"
        )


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
        with (
            contextlib.redirect_stdout(buf),
            contextlib.redirect_stderr(io.StringIO()),
            warnings.catch_warnings(),
            np.errstate(all="ignore"),
        ):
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
    boundary = PlanBoundary(solution)
    plan = CellPlan(grade_id)
    with behind(boundary):
        for _ in _run_statements(source, before=lambda n: plan.starts.append(len(boundary.probes))):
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
    boundary = JudgeBoundary(plan, outcomes)
    all_ok = True
    with behind(boundary):
        for hidden, _text, printed, err in _run_statements(source, before=boundary.statement):
            if err is None:
                shown = printed.strip()
                if hidden:
                    shown = "\n".join(
                        f"(hidden test) {ln}"
                        for ln in shown.splitlines()
                        if ln.strip() and "AUTOGRADER-FLAG" not in ln
                    )
                verdict.statements.append(StatementResult(hidden, True, shown))
                continue
            all_ok = False
            if isinstance(err, NoResults):
                verdict.no_results = True
                msg = (
                    "No results came back from your kernel for this test: the notebook "
                    "stopped before this cell finished (an error, a time-out or a crash of "
                    "the kernel). Run the whole notebook top to bottom (Kernel > Restart "
                    "Kernel and Run All Cells) and make sure it finishes."
                )
                if not str(err).startswith("no result"):
                    msg = f"The grader could not judge this test ({err})."
            elif isinstance(err, checks_core().CheckFailed):
                msg = str(err)
            elif isinstance(err, AssertionError):
                msg = str(err) or "AssertionError"
            else:
                msg = f"The test itself failed to run: {type(err).__name__}: {err}"
            if hidden and not isinstance(err, NoResults):
                msg = _hidden_text(msg)
                if any(
                    not s.hidden and not s.passed and _hidden_text(s.text) == msg
                    for s in verdict.statements
                ):
                    continue  # the visible test failed the same way (one answer): said once
            verdict.statements.append(StatementResult(hidden, False, msg))
    if all_ok and verdict.statements:
        verdict.score = float(points)
    return verdict
