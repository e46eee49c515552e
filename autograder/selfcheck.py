"""``python -m autograder check NOTEBOOK``: a learner's self-check, no instructor needed.

The notebook goes through the very pipeline that ``grade`` uses (:mod:`autograder.grading`):
the instructor's visible test cells, the public seed, the kernel in the bubblewrap sandbox when
bubblewrap is installed, the judge in this process. So the self-check and the instructor's
grade never disagree on the visible tests. The file itself is not modified. The report lists
each test cell (grade id, points, pass/fail, the first lines of its message) and the score
``N / M``.

Only the visible tests run here: the hidden tests exist only in the instructor's copy.  What
does not depend on the learner's notebook is done once: the plans of the visible tests are kept
in a cache folder (:mod:`autograder.grading.plan_cache`), and the kernel starts while the grader
reads the assignment; it renders no figure or LaTeX, since the report shows verdicts only.
"""

from __future__ import annotations

import re
import textwrap
from pathlib import Path

from .course import UsageError, ensure_tools_on_path
from .grading.cells import cell_role, nbgrader_meta
from .grading.results import CellResult

#: Lines of a failure message shown per test cell, and the width they are wrapped to.
MESSAGE_LINES = 6
MESSAGE_WIDTH = 92

HIDDEN_TESTS_NOTE = (
    "These are the visible tests only. The grader also runs hidden tests (other random cases,\n"
    "batches and singular cases), so a full score here is necessary, not sufficient."
)


#: Message lines shown even beyond the first ``MESSAGE_LINES`` (the checks' diagnosis).
KEY_LINE = re.compile(r"^\s*(Diagnosis|Problem|Hint)\b.*:", re.IGNORECASE)

#: The lines of a passing cell's message that a learner must still read: a task passed on
#: error carried forward (an earlier answer is wrong) and the checks' notes.
PASSING_NOTE = re.compile(r"error carried forward|: note:")


def _wrap(line: str, width: int) -> list[str]:
    return textwrap.wrap(line.rstrip(), width, subsequent_indent="  ", break_on_hyphens=False) or [
        ""
    ]


def message_lines(text: str, n: int = MESSAGE_LINES, width: int = MESSAGE_WIDTH) -> list[str]:
    """The first ``n`` lines of a failure message, then its diagnosis lines; wrapped. A cut
    never falls between "Expected:" and the value it announces (the excerpt runs on to the
    "Problem:" line that follows the value, within a few lines)."""
    lines = text.strip().splitlines()
    if any(line.startswith(("Your function returned:", "Expected:")) for line in lines[:n]):
        end = next((i for i, line in enumerate(lines) if line.startswith("Problem:")), None)
        if end is not None and n <= end < n + 12:
            n = end + 1
    shown = [w for line in lines[:n] for w in _wrap(line, width)]
    extra = [line for line in lines[n:] if KEY_LINE.match(line)]
    if extra:
        shown.append("...")
        shown += [w for line in extra for w in _wrap(line, width)]
    if len(lines) > n:
        shown.append("... (run the test cell in Jupyter for the whole message)")
    return shown


def task_headings(nb) -> dict[int, str]:
    """``{cell index: the heading of the task it belongs to}`` ("Task 2: ..."): Jupyter shows
    no cell numbers, so cells are named by their task."""
    out, current = {}, ""
    for index, cell in enumerate(nb.cells):
        if cell.cell_type == "markdown":
            first = (cell.source.strip().splitlines() or [""])[0]
            heading = re.match(r"^#{2,3}\s+(Task\b.*)$", first)
            if heading:
                current = re.sub(r"\$([^$]*)\$", r"\1", heading.group(1)).strip()
        out[index] = current
    return out


def _first_line(source: str) -> str:
    return next((line.strip() for line in source.splitlines() if line.strip()), "")[:100]


def cell_errors(nb) -> list[str]:
    """One line per code cell outside the tests that ended in an error (a learner's cell that
    raised or ran out of time explains the test failures after it), named by its task and
    its first line."""
    out = []
    tasks = task_headings(nb)
    for index, cell in enumerate(nb.cells):
        if cell.cell_type != "code" or cell_role(cell) == "test":
            continue
        errors = [
            o
            for o in cell.get("outputs", [])
            if o.get("output_type") == "error" and o.get("ename") != "NotebookTimeoutError"
        ]  # not run: said in the note
        if not errors:
            continue
        # a timed-out cell has the interrupt's KeyboardInterrupt and the timeout: say timeout
        output = next((o for o in errors if o.get("ename") == "CellTimeoutError"), errors[0])
        gid = nbgrader_meta(cell).get("grade_id")
        where = (
            (f"{tasks[index]}, " if tasks.get(index) else "")
            + (
                f"the cell that starts {_first_line(cell.source)!r}"
                if cell.source.strip()
                else "an empty cell"
            )
            + (f" ({gid})" if gid else "")
        )
        first = (str(output.get("evalue", "")).strip().splitlines() or [""])[0]
        out.append(f"{where}: {output.get('ename', 'Error')}: {first}"[:200])
    return out


def format_report(
    path: Path,
    results: list[CellResult],
    seconds: float,
    note: str = "",
    errors: list[str] | None = None,
    about: dict[str, tuple[str, str]] | None = None,
) -> str:
    """The text a learner reads: one line per test cell, messages indented (for a passing
    cell only what it passed with: error carried forward, a note), the score last.
    ``about``: grade id -> (the heading of the task the cell tests, the cell's first line)."""
    about = about or {}
    width = max([len(r.grade_id) for r in results] + [8])
    lines = [f"Self-check of {path} ({len(results)} graded test cells, ran in {seconds:.1f} s)", ""]
    for r in results:
        status = "pass" if r.passed else "FAIL"
        heading, first_line = about.get(r.grade_id, ("", ""))
        task = f"  {heading}" if heading else ""
        lines.append(f"  {status}  {r.grade_id:<{width}}  {r.score:g} / {r.points:g}{task}")
        if not r.passed:
            if first_line:
                lines.append(f"        test: {first_line}")
            lines.extend("        " + text for text in message_lines(r.message or "no message"))
        else:
            lines.extend(
                "        " + text
                for line in (r.message or "").splitlines()
                if PASSING_NOTE.search(line)
                for text in _wrap(line, MESSAGE_WIDTH)
            )
    if errors:
        lines += ["", "Cells outside the tests that failed (fix these first):"]
        lines += [f"  {e}" for e in errors]
    if note:
        lines += ["", f"Note: {note}."]
    score = sum(r.score for r in results)
    total = sum(r.points for r in results)
    lines += ["", f"Score: {score:g} / {total:g}", "", HIDDEN_TESTS_NOTE]
    return "\n".join(lines)


def self_check(
    path: Path, timeout: int = 30, course: Path | None = None, sandbox: bool | None = None
) -> tuple[str, float, float]:
    """Run and score one notebook with the grader's pipeline (visible tests, public seed);
    returns (report text, score, max score)."""
    from .course import find_course
    from .grading.check import check_notebook

    path = Path(path)
    if not path.is_file():
        raise UsageError(f"no notebook at {path} (expected the path of an .ipynb file)")
    ensure_tools_on_path()
    result, info, nb_name, note = check_notebook(
        path, find_course(course, start=path), timeout=timeout, sandbox=sandbox
    )
    executed = result.executed
    tasks = task_headings(executed)
    task_of = {nbgrader_meta(c).get("grade_id"): tasks[i] for i, c in enumerate(executed.cells)}
    about = {
        gid: (task_of.get(gid, ""), _first_line(source))
        for gid, _, source in info.sources[nb_name].tests
    }
    from .checks.integrity import closed_form_notes  # the checks: imported while the kernel ran

    notes = [n for n in (note, result.detail) if n]
    notes += closed_form_notes(result.flags)
    if "kernel-died" in result.flags:
        notes.append(
            "the kernel died (the notebook's code ended the Python process); later "
            "cells did not run"
        )
    report = format_report(
        path, result.cells, result.seconds, "; ".join(notes), cell_errors(executed), about
    )
    return report, result.score, sum(c.points for c in result.cells)
