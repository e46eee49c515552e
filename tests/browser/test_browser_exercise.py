"""Flow 1 of the browser tests: a learner works through exercise 00 (rotation matrices) in
JupyterLab.

The learner opens (a copy of) ``exercises/00-rotation-matrices/00-rotation-matrices.ipynb``,
runs it untouched and reads the self-checks' messages, fills in the answer cells by typing into
their editors, runs it again and sees every visible test pass, then validates it with nbgrader's
Validate button. The answers typed are the instructor's solutions from ``solutions/``, without
the ``### BEGIN/END SOLUTION`` marker lines; nothing the test expects is written in the test.
"""

from __future__ import annotations

import json
import re

import pytest

from .conftest import REPO

pytestmark = pytest.mark.browser

ASSIGNMENT = "00-rotation-matrices"
EXERCISE = f"exercises/{ASSIGNMENT}/{ASSIGNMENT}.ipynb"
SOLUTION = REPO / "solutions" / ASSIGNMENT / f"{ASSIGNMENT}.ipynb"

#: What a passing self-check prints (autograder.checks): "<task>: <n> cases passed" for a
#: function, "<name>: correct ..." for a value.
PASSED = re.compile(r"^\S+: (\d+ cases passed|correct\b)", re.M)
NOT_IMPLEMENTED = "is not implemented yet"
VALIDATION_FAILED_CELL = "The following cell failed"
VALIDATION_SUCCESS = "Success! Your notebook passes all the tests."
SOLUTION_MARKERS = ("### BEGIN SOLUTION", "### END SOLUTION")


def _source(cell: dict) -> str:
    src = cell["source"]
    return src if isinstance(src, str) else "".join(src)


def _nbgrader(cell: dict) -> dict:
    return cell.get("metadata", {}).get("nbgrader", {})


def _learner_answer(instructor_source: str) -> str:
    """The instructor's solution cell as a learner would type it: without the marker lines."""
    return "\n".join(
        line for line in instructor_source.splitlines() if line.strip() not in SOLUTION_MARKERS
    )


def test_exercise_untouched_then_solved(lab):
    exercise = json.loads((lab.server.root / EXERCISE).read_text())
    cells = exercise["cells"]
    answers = [i for i, c in enumerate(cells) if _nbgrader(c).get("solution")]
    tests = [
        i
        for i, c in enumerate(cells)
        if c["cell_type"] == "code"
        and _nbgrader(c).get("grade")
        and not _nbgrader(c).get("solution")
    ]
    assert answers and tests, f"{EXERCISE}: no nbgrader answer cells or test cells"
    solutions = {
        _nbgrader(c)["grade_id"]: _source(c)
        for c in json.loads(SOLUTION.read_text())["cells"]
        if _nbgrader(c).get("solution")
    }
    typed = {i: _learner_answer(solutions[_nbgrader(cells[i])["grade_id"]]) for i in answers}
    stubs = re.findall(r"^def (\w+)\(", "\n".join(_source(cells[i]) for i in answers), re.M)

    lab.open_notebook(EXERCISE)
    lab.wait_for_cell_count(len(cells))
    lab.screenshot("01-opened")

    # Untouched, Run All: the first test cell says its stub is not implemented, and JupyterLab
    # stops the run there.
    lab.run_all()
    shown = lab.cells()
    failing = [c for c in shown if c.error]
    lab.show_cell(failing[0].index if failing else tests[0])
    lab.screenshot("02-untouched-run-all")
    assert failing, "Run All of the untouched exercise showed no failing self-check"
    first = failing[0]
    assert first.index == tests[0], (
        f"the first exception is in cell {first.index}, not in the first test cell {tests[0]}:"
        f"\n{first.error}"
    )
    assert NOT_IMPLEMENTED in first.error, first.error
    assert not [c.index for c in shown[first.index + 1 :] if c.executed], (
        "cells after the failing test cell ran: Run All should stop at the first exception"
    )
    assert not [c.index for c in shown if PASSED.search(c.text)], "a stub passed its self-check"

    # Untouched, Validate: every test cell fails; each stub function says it is not implemented.
    report = lab.validate()
    lab.screenshot("03-untouched-validate")
    lab.close_dialog("Ok")
    # ... and each written answer (graded by hand) says it has no response yet
    written = [i for i in answers if cells[i]["cell_type"] == "markdown"]
    assert report.count(VALIDATION_FAILED_CELL) == len(tests) + len(written), report
    assert report.count("You did not provide a response") == len(written), report
    for name in stubs:
        assert f"{name} {NOT_IMPLEMENTED}" in report, f"no not-implemented message for {name}"

    # The first task answered, then its cells run with Shift+Enter: its test passes.
    lab.set_cell_source(answers[0], typed[answers[0]])
    first_test = min(i for i in tests if i > answers[0])
    lab.run_by_keyboard(first_test - answers[0] + 1)
    lab.show_cell(first_test)
    lab.screenshot("04-first-task-shift-enter")
    after = lab.cells()[first_test]
    assert after.error is None and PASSED.search(after.text), after.text

    # Every task answered, Kernel > Restart Kernel and Run All Cells: every test passes.
    for i in answers[1:]:
        lab.set_cell_source(i, typed[i])
    lab.screenshot("05-answers-typed")
    lab.restart_and_run_all()
    shown = lab.cells()
    lab.show_cell(tests[-1])
    lab.screenshot("06-solved-run-all")
    errors = {c.index: c.error for c in shown if c.error}
    assert not errors, f"cells show exceptions after the answers were typed in: {errors}"
    assert not [c.index for c in shown if c.type == "code" and not c.executed]
    not_passed = {i: shown[i].text for i in tests if not PASSED.search(shown[i].text)}
    assert not not_passed, f"test cells without a passing self-check: {not_passed}"

    # Saved: the notebook on disk holds exactly what was typed.
    lab.save()
    saved = json.loads((lab.server.root / EXERCISE).read_text())["cells"]
    assert {i: _source(saved[i]) for i in answers} == typed

    # Validate: nbgrader runs the saved notebook and every test passes.
    report = lab.validate()
    lab.screenshot("07-solved-validate")
    lab.close_dialog("Ok")
    assert VALIDATION_SUCCESS in report, report
