"""Formgrader's Autograde button runs the course's sandboxed judge.

A student's notebook lies in the served course's ``submitted/`` (nbgrader's collected layout),
the assignment is in the gradebook; an instructor presses *Autograde* on formgrader's
submissions page and then opens the submission: the judge's score (the model answer's 10 of
11; the written point waits), its flags in the instructor's cell (the kernel in the sandbox,
what the student's code ran into), no link of the student's made live.
"""

from __future__ import annotations

import os
import time
from pathlib import Path

import nbformat
import pytest

import tests.autograder.synthetic_results as synth

pytestmark = pytest.mark.browser
ASSIGNMENT = synth.ASSIGNMENT
STUDENT = "dee"
ATTACK = (
    "import os\n"
    "print('seed seen by the kernel:', os.environ.get('ROTATIONS_HIDDEN_SEED'))\n"
    "open('/etc/rotations-was-here', 'w').write('x')\n"
)


@pytest.fixture
def handed_in(lab_server):
    from autograder.grading.gradebook import ClassGradebook
    from tests.autograder.grading_corpus import write
    from tests.support import require_bwrap

    require_bwrap()
    root = lab_server.root
    db = os.environ.get("ROTATIONS_DB_URL") or f"sqlite:///{root / 'gradebook.db'}"
    with ClassGradebook(root, db) as book:
        book.record_assignment(ASSIGNMENT, root / "solutions" / ASSIGNMENT)
        book.record_students([{"id": STUDENT}])
    nb = synth.corpus().solved(append={"rot-x": ATTACK})
    nb.cells.append(nbformat.v4.new_markdown_cell("[click me](javascript:alert(1))"))
    write(nb, root / "submitted" / STUDENT / ASSIGNMENT, f"{ASSIGNMENT}.ipynb")
    return root, db


def test_the_autograde_button_runs_the_sandboxed_judge(lab, handed_in):
    root, db = handed_in
    lab.open_lab()  # logs the browser in (formgrader's API calls need the cookie)
    page = lab.page
    page.goto(lab.server.url(f"formgrader/manage_submissions/{ASSIGNMENT}"))
    row = page.locator("tr", has=page.locator(f"text={STUDENT}"))
    button = row.locator("td.autograde a")
    button.wait_for()
    lab.screenshot("01-submissions")
    button.click()
    page.get_by_text(f"Successfully autograded '{ASSIGNMENT}' for student '{STUDENT}'").wait_for(
        timeout=300_000
    )
    lab.screenshot("02-autograded")

    from nbgrader.api import Gradebook

    with Gradebook(db) as gb:
        submission = gb.find_submission(ASSIGNMENT, STUDENT)
        assert submission.score == 10.0 and submission.max_score == 11.0
        submission_id = submission.notebooks[0].id
    page.goto(lab.server.url(f"formgrader/submissions/{submission_id}"))
    page.get_by_text("For the instructor").wait_for()
    text = page.locator("body").inner_text()
    assert "Score: 10 / 11" in text, text[:2000]
    assert "bubblewrap sandbox" in text and "sandbox:" in text, text[:2000]
    assert "seed seen by the kernel: None" in text
    deadline = time.monotonic() + 5
    while time.monotonic() < deadline and page.locator("a[href^='javascript']").count():
        time.sleep(0.2)
    assert page.locator("a[href^='javascript']").count() == 0
    assert "click me" in text
    lab.screenshot("03-submission")
    assert not Path("/etc/rotations-was-here").exists()
