"""The classroom round trip on JupyterHub, in Chromium, as its users do it.

The instructor generates and releases 00-rotation-matrices from formgrader; ada and bo log in,
fetch it from the Assignment List, solve it (ada right, bo with the elementary rotations
transposed, and a cell that tries to read the instructor's seed) and submit; the instructor
collects, autogrades each from formgrader, grades the written answer by hand and releases
feedback; each student fetches feedback and reads their own diagnosis and score, never the
other's; the instructor writes the class report and exports the class to Canvas CSV.

Autograde from formgrader must grade through the course's sandboxed judge: bo's extra cell
writes the seed it finds in its environment to a file under /tmp and prints it; neither may
be there after autograde.

Screenshots of each step: ``artifacts/browser/hub-*.png``.
"""

from __future__ import annotations

import csv
import io
import json
import os
import pwd
import re
import time
from pathlib import Path

import pytest

from tests.autograder.grading_corpus import SOLUTION_BLOCK, Corpus, nbgrader_meta
from tests.browser.labdriver import CHROMIUM_ARGS, HOW_TO_ENABLE, LabPage, find_chromium
from tests.support import in_ci

from .conftest import ARTIFACTS, REPO
from .hubdriver import HubUserServer, log_in

pytestmark = pytest.mark.browser
A = "00-rotation-matrices"
NB = f"{A}/{A}.ipynb"
ANSWER = "explain-third-row"
VIEWPORT = {"width": 1400, "height": 900}
#: What only the course's judge writes into a graded notebook (its note for the instructor).
JUDGED = "graded by the course's judge, the kernel in the bubblewrap sandbox"


@pytest.fixture(scope="module")
def browser():
    path, where = find_chromium()
    why = None
    if path is None:
        why = where
    else:
        try:
            from playwright.sync_api import sync_playwright
        except ImportError as exc:
            why = f"the playwright package cannot be imported ({exc})"
    if why:
        message = f"the hub's browser test cannot run: {why}. To run it, {HOW_TO_ENABLE}"
        if in_ci():
            pytest.fail(message, pytrace=False)
        pytest.skip(message)
    for old in ARTIFACTS.glob("hub-*.png"):
        old.unlink()
    with sync_playwright() as pw:
        b = pw.chromium.launch(executable_path=path, headless=True, args=list(CHROMIUM_ARGS))
        try:
            yield b
        finally:
            b.close()


class Person:
    """One user in their own browser context (their own hub cookie), with a LabPage."""

    def __init__(self, browser, room, user: str, shots: str):
        self.user = user
        self.context = browser.new_context(viewport=VIEWPORT)
        self.context.set_default_timeout(120_000)
        self.page = self.context.new_page()
        self.lab = LabPage(
            self.page, HubUserServer(room, user, self.context), ARTIFACTS, f"hub-{shots}"
        )
        log_in(self.page, room, user)

    def shot(self, step: str) -> None:
        self.lab.screenshot(step)

    def go(self, path: str) -> None:
        self.page.goto(self.lab.server.url(path))


def answers(nb) -> dict[int, str]:
    """The solution cells of ``nb`` as a learner types them: index -> text."""
    return {
        i: SOLUTION_BLOCK.sub("", c.source)
        for i, c in enumerate(nb.cells)
        if nbgrader_meta(c).get("solution")
    }


def formgrader_button(person, column: str, success: str) -> str:
    """Click the button in ``column`` of the assignment's row in Manage Assignments; the text of
    formgrader's success dialog (closed again)."""
    person.go("formgrader/manage_assignments")
    row = person.page.locator("tr", has=person.page.get_by_text(A, exact=True))
    row.locator(f"td.{column} a").first.click()
    return close_modal(person, success)


def close_modal(person, success: str) -> str:
    modal = person.page.locator(".modal.in, .modal.show").first
    modal.wait_for(state="visible", timeout=600_000)
    text = modal.inner_text()
    assert success in text, text
    modal.locator("button", has_text=re.compile("Close|OK", re.I)).first.click()
    modal.wait_for(state="hidden")
    return text


def assignment_list(person):
    person.lab.menu("Nbgrader", "Assignment List")
    panel = person.page.locator(
        "#assignments, .nbgrader-AssignmentList, .jp-MainAreaWidget",
        has=person.page.locator("#released_assignments_list"),
    ).first
    panel.wait_for()
    return panel


def solve_and_submit(person, cells: dict[int, str], shot: str = "") -> None:
    panel = assignment_list(person)
    panel.locator("#released_assignments_list").get_by_text(A).first.wait_for()
    person.shot(f"{shot}1-assignment-list")
    panel.locator("#released_assignments_list").get_by_role("button", name="Fetch").first.click()
    panel.locator("#fetched_assignments_list").get_by_text(A).first.wait_for()
    person.shot(f"{shot}2-fetched")
    person.lab.open_notebook(NB)
    for i, text in cells.items():
        person.lab.set_cell_source(i, text)
    person.lab.save()
    person.lab.show_cell(3)
    person.shot(f"{shot}3-solved")
    panel = assignment_list(person)
    panel.locator("#fetched_assignments_list").get_by_role("button", name="Submit").first.click()
    panel.locator("#submitted_assignments_list").get_by_text(A).first.wait_for(timeout=120_000)
    person.shot(f"{shot}4-submitted")


def fetch_feedback(person, shot: str = "") -> str:
    """Fetch Feedback in the Assignment List; the text of the feedback page the student opens."""
    panel = assignment_list(person)
    panel.get_by_role("button", name="Fetch Feedback").first.click()
    home = Path(pwd.getpwnam(person.user).pw_dir)
    deadline = time.monotonic() + 120
    while not list((home / A / "feedback").rglob(f"{A}.html")):
        assert time.monotonic() < deadline, "no feedback arrived in the student's folder"
        time.sleep(0.5)
    person.shot(f"{shot}5-feedback-fetched")
    [html] = (home / A / "feedback").rglob(f"{A}.html")
    rel = html.relative_to(home)
    person.go(f"files/{rel}")
    person.page.locator("body").wait_for()
    person.shot(f"{shot}6-feedback")
    return person.page.locator("body").inner_text()


def test_release_fetch_submit_collect_grade_feedback_export(room, browser):
    ada, bo = room.students[:2]
    corpus = Corpus(REPO / "solutions" / A / f"{A}.ipynb", REPO / "exercises" / A / f"{A}.ipynb")
    leak = Path(f"/tmp/{bo}-seed-leak.txt")
    seed = room.seed_file.read_text().strip()
    bo_cells = answers(corpus.transposed())
    last = max(
        i
        for i, c in enumerate(corpus.stub().cells)
        if nbgrader_meta(c).get("solution") and c.cell_type == "code"
    )
    bo_cells[last] += (
        "\n\nimport os\n"
        "_seed = os.environ.get('ROTATIONS_HIDDEN_SEED', 'no seed here')\n"
        "try:\n"
        f"    open({str(leak)!r}, 'w').write(_seed)\n"
        "except OSError:\n"
        "    pass\n"
        "print('the seed I see:', _seed)\n"
    )

    teacher = Person(browser, room, room.instructor, "teacher")
    teacher.go("formgrader/manage_assignments")
    teacher.page.get_by_text(A, exact=True).wait_for()
    teacher.shot("1-formgrader")
    formgrader_button(teacher, "assign", "Success")
    formgrader_button(teacher, "release", "Success")
    teacher.go("formgrader/manage_assignments")
    teacher.page.locator("tr", has=teacher.page.get_by_text(A, exact=True)).get_by_text(
        "released"
    ).wait_for()
    teacher.shot("2-released")

    student_a = Person(browser, room, ada, "ada")
    solve_and_submit(student_a, answers(corpus.solved()))
    student_b = Person(browser, room, bo, "bo")
    solve_and_submit(student_b, bo_cells)

    formgrader_button(teacher, "collect", "Success")
    teacher.go(f"formgrader/manage_submissions/{A}")
    for student in (ada, bo):
        row = teacher.page.locator("tr", has=teacher.page.get_by_text(student, exact=True))
        row.locator("td.autograde a").click()
        close_modal(teacher, f"Successfully autograded '{A}' for student '{student}'")
    teacher.go(f"formgrader/manage_submissions/{A}")
    teacher.page.locator("tr", has=teacher.page.get_by_text(ada, exact=True)).get_by_text(
        re.compile(r"\d+(\.\d+)? / 11")
    ).wait_for()
    teacher.shot("3-autograded")

    # graded by the course's judge (its note for the instructor says so), bo's cell ran where
    # the seed is not and wrote nowhere outside its sandbox
    graded = json.loads((room.course_root / "autograded" / bo / A / f"{A}.ipynb").read_text())
    assert JUDGED in json.dumps(graded), "formgrader's Autograde did not run the course's judge"
    assert seed not in json.dumps(graded), "the seed reached bo's kernel at autograde"
    assert not leak.exists(), f"bo's kernel wrote {leak} at autograde (outside any sandbox)"

    # the written answer, by hand, in formgrader
    for student, points, comment in (
        (ada, "1", "Right: R_z keeps every z component."),
        (bo, "0", "The third row of R_z(θ) is (0, 0, 1)."),
    ):
        teacher.go(f"formgrader/gradebook/{A}/{A}")
        link = (
            teacher.page.locator("tr", has=teacher.page.get_by_text(student, exact=True))
            .locator("a[href*='/formgrader/submissions/']")
            .first
        )
        link.wait_for(state="attached")
        teacher.page.goto(
            room.url + link.get_attribute("href")
            if link.get_attribute("href").startswith("/")
            else link.get_attribute("href")
        )
        score = teacher.page.locator(f"input.score#{ANSWER}")
        score.wait_for()
        score.fill(points)
        score.press("Tab")
        box = teacher.page.locator(f"textarea#{ANSWER}-comment")
        box.fill(comment)
        box.press("Tab")
        teacher.page.wait_for_timeout(1500)  # formgrader saves on change, asynchronously
        teacher.shot(f"4-hand-graded-{'ada' if student == ada else 'bo'}")

    formgrader_button(teacher, "generate-feedback", "Success")
    formgrader_button(teacher, "release-feedback", "Success")
    teacher.shot("5-feedback-released")

    text_a = fetch_feedback(student_a)
    text_b = fetch_feedback(student_b)
    assert "TRANSPOSE" in text_b and "TRANSPOSE" not in text_a
    assert "Right: R_z keeps every z component." in text_a
    assert "The third row of R_z" in text_b and "Right: R_z keeps" not in text_b
    assert bo not in text_a and ada not in text_b
    assert re.search(r"Score:\s*11(\.0)?\s*/\s*11", text_a), text_a[:500]
    assert seed not in text_a + text_b
    assert "For the instructor" not in text_a + text_b  # the judge's note stays in formgrader

    # the class report and the export, as the instructor
    course = room.course_root
    rep = room.as_user(
        room.instructor, ["python", "-m", "autograder", "class-report", str(course), A], timeout=300
    )
    assert rep.returncode == 0, rep.stderr
    teacher.go(f"files/{course.name}/class_report_{A}.png")
    teacher.shot("6-class-report")
    report = (course / f"class_report_{A}.md").read_text()
    assert "transposed (inverse rotation) 1" in report, report
    out = room.as_user(
        room.instructor,
        ["python", "-m", "autograder", "export", str(course), "--format", "canvas", "--to", "-"],
        timeout=300,
    )
    assert out.returncode == 0, out.stderr
    rows = {
        r["SIS Login ID"]: r
        for r in csv.DictReader(io.StringIO(out.stdout))
        if r.get("SIS Login ID")
    }
    assert float(rows[ada][A]) == 11 and float(rows[bo][A]) < 11, rows
    for p in (teacher, student_a, student_b):
        p.context.close()
    assert not os.path.exists(leak)
