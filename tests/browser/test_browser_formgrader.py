"""The class gradebook in formgrader: a graded class, a manual grade, the export.

A class is graded by ``python -m autograder grade`` (sandboxed, with a roster) into the served
course (its ``gradebook.db`` and ``autograded/``, where the repository's ``nbgrader_config.py``
points formgrader); then, as an instructor would:
formgrader lists the class with its scores, the written answer of Task 6 (b) is graded by
typing a score and a comment into formgrader, and ``python -m autograder export`` holds it.
"""

from __future__ import annotations

import csv
import io
import os
import sys
import time

import pytest

import tests.autograder.synthetic_results as synth

pytestmark = pytest.mark.browser
ASSIGNMENT = synth.ASSIGNMENT
ANSWER = synth.ANSWER_ID


@pytest.fixture
def graded_class(needs_bwrap, lab_server, tmp_path):
    """ada: the model answer (10 points, her written answer waiting); bo: the stub; cy: on the
    roster, nothing handed in. Graded by ``grade`` into the served course."""
    import subprocess

    from autograder.grading.gradebook import ClassGradebook
    from tests.autograder.grading_corpus import write

    root = lab_server.root
    c = synth.corpus()
    subs = tmp_path / "submissions"
    write(c.solved(), subs / "ada", f"{ASSIGNMENT}.ipynb")
    write(c.stub(), subs / "bo", f"{ASSIGNMENT}.ipynb")
    roster = tmp_path / "roster.csv"
    roster.write_text(
        "student_id,email\nada,ada@uni.example\nbo,bo@uni.example\ncy,cy@uni.example\n"
    )
    db = os.environ.get("ROTATIONS_DB_URL") or f"sqlite:///{root / 'gradebook.db'}"
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "autograder",
            "grade",
            ASSIGNMENT,
            str(subs),
            "--out",
            str(root),
            "--roster",
            str(roster),
            "--db",
            db,
            "--jobs",
            "2",
            "--no-progress",
        ],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert proc.returncode == 0, proc.stderr[-3000:]
    book = ClassGradebook(root, db)
    yield book
    book.close()


def manual(book, student: str):
    from nbgrader.api import Gradebook

    with Gradebook(book.db_url, book.course_id) as gb:
        grade = gb.find_grade(ANSWER, ASSIGNMENT, ASSIGNMENT, student)
        comment = gb.find_comment(ANSWER, ASSIGNMENT, ASSIGNMENT, student)
        return grade.manual_score, comment.manual_comment


def test_formgrader_shows_the_class_and_saves_a_manual_grade_that_the_export_holds(
    lab, graded_class
):
    book = graded_class
    lab.open_lab()
    lab.menu("Nbgrader", "Formgrader")
    formgrader = lab.page.frame_locator("iframe[src*='formgrader']")
    formgrader.get_by_role("link", name="Manage Students").click()
    table = formgrader.locator("table")
    for student in ("ada", "bo", "cy"):
        table.get_by_text(student, exact=True).wait_for()
    row = table.locator("tr", has=lab.page.get_by_text("ada", exact=True))
    assert "10" in row.inner_text(), row.inner_text()  # 10 of 11: the written point waits
    lab.screenshot("01-formgrader-students")

    # Manual grading: the notebook's submissions, ada's, her written answer.
    page = lab.page
    page.goto(lab.server.url(f"formgrader/gradebook/{ASSIGNMENT}/{ASSIGNMENT}"))
    # the student's row links to the submission (the link text is hidden until the names
    # are toggled on, a click that can land before formgrader's script is ready: go by href)
    link = (
        page.locator("tr", has=page.get_by_text("ada", exact=True))
        .locator("a[href*='/formgrader/submissions/']")
        .first
    )
    link.wait_for(state="attached")
    page.goto(lab.server.url(link.get_attribute("href")))
    score = page.locator(f"input.score#{ANSWER}")
    score.wait_for()
    lab.screenshot("02-submission")
    score.fill("1")
    score.press("Tab")
    comment = page.locator(f"textarea#{ANSWER}-comment")
    comment.fill("Right: a rotation about z_A keeps every z_A component.")
    comment.press("Tab")
    deadline = time.monotonic() + 30
    while manual(book, "ada") != (1.0, "Right: a rotation about z_A keeps every z_A component."):
        assert time.monotonic() < deadline, f"formgrader did not save: {manual(book, 'ada')}"
        time.sleep(0.25)
    lab.screenshot("03-manual-grade-saved")
    # nbgrader's submission page loads MathJax from a CDN (nbconvert's mathjax macro, no
    # local option): offline, as here, the page works but its formulas stay LaTeX source.
    errors = [e for e in lab.page_errors if e != "MathJax is not defined"]
    assert not errors, errors

    from autograder.reports.export import export

    path = lab.server.root / "export-canvas.csv"
    # one row per student of the gradebook (the served course is shared by the browser tests,
    # so other tests' students may be there too): ada, bo and cy among them
    exported = export(book.db_url, "canvas", path)
    rows = {r["SIS Login ID"]: r for r in csv.DictReader(io.StringIO(path.read_text()))}
    assert exported >= 3 and {"ada", "bo", "cy"} <= set(rows), (exported, sorted(rows))
    assert rows["ada"][ASSIGNMENT] == "11"  # 10 autograded + the manual point typed in formgrader
    assert rows["bo"][ASSIGNMENT] == "0" and rows["cy"][ASSIGNMENT] == ""
