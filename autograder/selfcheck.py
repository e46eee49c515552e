"""``python -m autograder check NOTEBOOK``: a learner's self-check, no instructor needed.

The notebook is run headless (nbclient, a fresh kernel, the notebook's folder as working
directory; the file itself is not modified).  Each graded test cell is then scored by nbgrader's
rule (an error costs the cell's points; a number as the cell's result is partial credit) with
this course's one change: text on stderr (a warning) never costs points.  The report lists each
test cell (grade id, points, pass/fail, the first lines of its message) and the score ``N / M``.

Only the visible tests run here: the hidden tests exist only in the instructor's copy.
"""

from __future__ import annotations

import os
import re
import subprocess
import textwrap
import time
from dataclasses import dataclass, field
from pathlib import Path

from .course import UsageError, ensure_tools_on_path

#: Lines of a failure message shown per test cell.
MESSAGE_LINES = 6

HIDDEN_TESTS_NOTE = (
    "These are the visible tests only. The grader also runs hidden tests (other random cases,\n"
    "batches and singular cases), so a full score here is necessary, not sufficient."
)


@dataclass
class CellResult:
    """The outcome of one graded test cell."""

    grade_id: str
    points: float
    score: float
    message: str = ""
    ename: str = ""
    stdout: list[str] = field(default_factory=list)

    @property
    def passed(self) -> bool:
        return self.score >= self.points


def _nbgrader_meta(cell) -> dict:
    return cell.get("metadata", {}).get("nbgrader", {}) or {}


def is_test_cell(cell) -> bool:
    """A code cell with points that is not a solution cell (nbgrader's autograded tests)."""
    meta = _nbgrader_meta(cell)
    return cell.get("cell_type") == "code" and bool(meta.get("grade")) and not meta.get("solution")


def partial_credit(output, points: float) -> float:
    """nbgrader's partial credit (``utils.get_partial_grade``): a cell whose result is a single
    number in [0, points] scores that number; any other result scores full points.  (nbgrader
    raises for a number above the points; it is capped here.)"""
    text = output.get("data", {}).get("text/plain")
    if isinstance(text, list):
        if len(text) != 1:
            return points
        text = text[0]
    try:
        value = float(text)
    except (TypeError, ValueError):
        return points
    return min(value, points) if value >= 0.0 else points


def grade_cell(cell) -> CellResult:
    """Score an executed test cell as nbgrader's ``utils.determine_grade`` does, except that
    stderr text does not zero the cell."""
    meta = _nbgrader_meta(cell)
    points = float(meta.get("points", 0) or 0)
    result = CellResult(grade_id=str(meta.get("grade_id", "?")), points=points, score=points)
    for output in cell.get("outputs", []):
        kind = output.get("output_type")
        if kind == "stream":
            text = output.get("text", "")
            result.stdout.extend(("".join(text) if isinstance(text, list) else text).splitlines())
        elif kind == "error":
            result.score = 0.0
            result.ename = output.get("ename", "Error")
            result.message = f"{result.ename}: {output.get('evalue', '')}"
            return result
        elif kind == "execute_result":
            result.score = partial_credit(output, points)
            if result.score < points:
                result.message = f"partial credit: {result.score:g} of {points:g} points"
            return result
    return result


def _timeout_hook(cell, cell_index, execute_reply):
    """Record the error of a reply that has no output of its own (a timed-out cell)."""
    content = execute_reply.get("content", {}) if execute_reply else {}
    if content.get("status") != "error":
        return
    if any(o.get("output_type") == "error" and o.get("ename") == content.get("ename")
           for o in cell.outputs):
        return
    import nbformat

    cell.outputs.append(nbformat.v4.new_output(
        "error", ename=content.get("ename", "Error"), evalue=content.get("evalue", ""),
        traceback=content.get("traceback", []),
    ))


def _client_class():
    """``NotebookClient`` with :class:`autograder.bounded.BoundedCells` (imported lazily)."""
    from nbclient import NotebookClient
    from traitlets import Integer

    from .bounded import BoundedCells

    class SelfCheckClient(BoundedCells, NotebookClient):
        """Runs a learner's notebook; a cell that cannot be interrupted ends the run."""

        notebook_timeout = Integer(0, allow_none=True)  # a learner can stop it; no bound

    return SelfCheckClient


def run_notebook(path: Path, timeout: int = 30):
    """Execute a copy of the notebook at ``path`` in a fresh kernel; returns (nb, seconds, note)."""
    import nbformat
    from nbclient.exceptions import DeadKernelError

    try:
        nb = nbformat.read(path, as_version=4)
    except Exception as exc:  # JSON or schema errors: not a notebook we can run
        raise UsageError(f"{path} is not a readable Jupyter notebook ({type(exc).__name__}: "
                         f"{exc}); expected an .ipynb file saved by Jupyter") from exc
    ensure_tools_on_path()
    os.environ.setdefault("MPLBACKEND", "Agg")
    kernel = nb.metadata.get("kernelspec", {}).get("name") or "python3"
    client = _client_class()(
        nb, timeout=timeout, kernel_name=kernel, allow_errors=True, interrupt_on_timeout=True,
        raise_on_iopub_timeout=True, shutdown_kernel="immediate",
        error_on_timeout={"ename": "CellTimeoutError",
                          "evalue": f"the cell ran longer than {timeout} s and was interrupted",
                          "traceback": [f"CellTimeoutError: the cell ran longer than {timeout} s"]},
        resources={"metadata": {"path": str(Path(path).resolve().parent)}},
        on_cell_executed=_timeout_hook,
    )
    client.start_clock()
    start, note = time.perf_counter(), ""
    try:  # the kernel's own log lines (not the cells' outputs) are not the learner's business
        client.execute(stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    except DeadKernelError:
        note = ("the kernel died (the notebook's code ended the Python process); later cells "
                "did not run")
    if client._stuck:
        note = note or ("a cell ran out of time and could not be interrupted (does it catch "
                        "KeyboardInterrupt?); the cells after it did not run")
    return nb, time.perf_counter() - start, note


#: Message lines shown even beyond the first ``MESSAGE_LINES`` (the checks' diagnosis).
KEY_LINE = re.compile(r"^\s*(Diagnosis|Problem|Hint)\b.*:", re.IGNORECASE)


def _wrap(line: str, width: int) -> list[str]:
    return textwrap.wrap(line.rstrip(), width, subsequent_indent="  ",
                         break_on_hyphens=False) or [""]


def message_lines(text: str, n: int = MESSAGE_LINES, width: int = 92) -> list[str]:
    """The first ``n`` lines of a failure message, then its diagnosis lines; wrapped."""
    lines = text.strip().splitlines()
    shown = [w for line in lines[:n] for w in _wrap(line, width)]
    extra = [line for line in lines[n:] if KEY_LINE.match(line)]
    if extra:
        shown.append("...")
        shown += [w for line in extra for w in _wrap(line, width)]
    if len(lines) > n:
        shown.append("... (run the test cell in Jupyter for the whole message)")
    return shown


def cell_errors(nb) -> list[str]:
    """One line per code cell outside the tests that ended in an error (a learner's cell that
    raised or ran out of time explains the test failures after it)."""
    out = []
    for index, cell in enumerate(nb.cells, start=1):
        if cell.cell_type != "code" or is_test_cell(cell):
            continue
        errors = [o for o in cell.get("outputs", []) if o.get("output_type") == "error"
                  and o.get("ename") != "NotebookTimeoutError"]  # not run: said in the note
        if not errors:
            continue
        # a timed-out cell has the interrupt's KeyboardInterrupt and the timeout: say timeout
        output = next((o for o in errors if o.get("ename") == "CellTimeoutError"), errors[0])
        gid = _nbgrader_meta(cell).get("grade_id")
        where = f"cell {index}" + (f" ({gid})" if gid else "")
        first = (str(output.get("evalue", "")).strip().splitlines() or [""])[0]
        out.append(f"{where}: {output.get('ename', 'Error')}: {first}"[:200])
    return out


def format_report(path: Path, results: list[CellResult], seconds: float, note: str = "",
                  errors: list[str] | None = None) -> str:
    """The text a learner reads: one line per test cell, messages indented, the score last."""
    width = max([len(r.grade_id) for r in results] + [8])
    lines = [f"Self-check of {path} ({len(results)} graded test cells, ran in {seconds:.1f} s)", ""]
    for r in results:
        status = "pass" if r.passed else "FAIL"
        lines.append(f"  {status}  {r.grade_id:<{width}}  {r.score:g} / {r.points:g}")
        if not r.passed:
            lines.extend("        " + text for text in message_lines(r.message or "no message"))
    if errors:
        lines += ["", "Cells outside the tests that failed (fix these first):"]
        lines += [f"  {e}" for e in errors]
    if note:
        lines += ["", f"Note: {note}."]
    score = sum(r.score for r in results)
    total = sum(r.points for r in results)
    lines += ["", f"Score: {score:g} / {total:g}", "", HIDDEN_TESTS_NOTE]
    return "\n".join(lines)


def self_check(path: Path, timeout: int = 30) -> tuple[str, float, float]:
    """Run and score one notebook; returns (report text, score, max score)."""
    path = Path(path)
    if not path.is_file():
        raise UsageError(f"no notebook at {path} (expected the path of an .ipynb file)")
    nb, seconds, note = run_notebook(path, timeout=timeout)
    results = [grade_cell(cell) for cell in nb.cells if is_test_cell(cell)]
    if not note and any(c.cell_type == "code" and c.source.strip() and c.get("execution_count")
                        is None for c in nb.cells):
        note = note or "some cells did not run"
    report = format_report(path, results, seconds, note, cell_errors(nb))
    return report, sum(r.score for r in results), sum(r.points for r in results)
