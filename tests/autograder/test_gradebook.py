"""The class gradebook (autograder.grading.gradebook) on SQLite, fed synthetic NotebookResults.

What nbgrader's own tools must find (generate_assignment's records, submissions, scores,
comments, the autograded notebook where formgrader looks); re-grades that keep an instructor's
manual grades and keep the old scores in the history; resume after kill -9 of a recording
process; two writers on one SQLite file.
"""

from __future__ import annotations

import os
import signal
import sqlite3
import subprocess
import sys
import time
from pathlib import Path

import nbformat
import pytest
from nbgrader.api import Gradebook

import tests.autograder.synthetic_results as synth
from autograder.grading.gradebook import ClassGradebook, GradebookBusy

ASSIGNMENT = synth.ASSIGNMENT
WORKER = Path(synth.__file__)


@pytest.fixture(scope="module")
def corpus():
    return synth.corpus()


@pytest.fixture
def book(tmp_path):
    book = ClassGradebook(tmp_path / "course")
    book.record_assignment(ASSIGNMENT, synth.SOURCE_FOLDER)
    yield book
    book.close()


def nbgrader_book(book: ClassGradebook) -> Gradebook:
    return Gradebook(book.db_url, book.course_id)


def grades(gb: Gradebook, student: str) -> dict:
    sub = gb.find_submission(ASSIGNMENT, student)
    return {g.name: g for g in sub.notebooks[0].grades}


def test_the_assignment_is_recorded_as_generate_assignment_records_it(book, corpus):
    with nbgrader_book(book) as gb:
        asg = gb.find_assignment(ASSIGNMENT)
        nb = asg.notebooks[0]
        tests = corpus.points()
        assert {c.name: c.max_score for c in nb.grade_cells} == {**tests, "explain-third-row": 1}
        assert asg.max_score == sum(tests.values()) + 1
        solution_ids = {c.name for c in nb.solution_cells}
        assert solution_ids == set(corpus.solution_ids())
        assert "explain-third-row" in solution_ids
        # the source cells hold the hidden tests (what nbgrader restores edited tests from)
        sources = {c.name: c for c in nb.source_cells}
        assert "### BEGIN HIDDEN TESTS" in sources["test-rot-x"].source
        assert all(c.checksum for c in nb.source_cells)
    assert book.record_assignment(ASSIGNMENT, synth.SOURCE_FOLDER) is False  # same source: no-op


def test_a_class_is_recorded_for_nbgrader_and_formgrader(book, corpus):
    run = book.begin_run(ASSIGNMENT, "class")
    total = sum(corpus.points().values())
    start = time.perf_counter()
    book.record_student(run, [synth.result(corpus, "ada", 1.0)])
    book.record_student(run, [synth.result(corpus, "stub-bo", 0.0, flags=["renamed:x.ipynb"])])
    book.record_student(run, [synth.result(corpus, "cy", status="missing")])
    print(f"recorded 3 students in {time.perf_counter() - start:.3f} s")
    book.finish_run(run)
    with nbgrader_book(book) as gb:
        assert sorted(s.id for s in gb.students) == ["ada", "cy", "stub-bo"]
        ada = gb.find_submission(ASSIGNMENT, "ada")
        assert (ada.score, ada.max_score) == (total, total + 1)
        assert ada.needs_manual_grade  # the written answer waits for the instructor
        g = grades(gb, "ada")
        assert g["explain-third-row"].auto_score is None
        assert g["test-rot-x"].auto_score == 1 and not g["test-rot-x"].needs_manual_grade
        comments = {c.name: c.auto_comment for c in ada.notebooks[0].comments}
        assert "test-y-B" in comments["compose"] and "all cases passed" in comments["compose"]
        bo = gb.find_submission(ASSIGNMENT, "stub-bo")
        assert bo.score == 0 and not bo.needs_manual_grade  # unanswered: 0, as nbgrader does
        assert {c.auto_comment for c in bo.notebooks[0].comments} == {"No response."}
        with pytest.raises(Exception, match="No such submission|does not exist"):
            gb.find_submission(ASSIGNMENT, "cy")  # nothing handed in: no submission, no score
    got = {(r["student_id"], r["status"]): r["flags"] for r in book.results(ASSIGNMENT)}
    assert got == {
        ("ada", "graded"): [],
        ("stub-bo", "graded"): ["renamed:x.ipynb"],
        ("cy", "missing"): [],
    }
    graded = book.course_root / "autograded" / "ada" / ASSIGNMENT / f"{ASSIGNMENT}.ipynb"
    nb = nbformat.read(graded, as_version=4)
    outputs = [c.outputs for c in nb.cells if c.cell_type == "code" and c.outputs]
    assert outputs and "all cases passed" in outputs[0][0]["text"]
    assert (book.course_root / "submitted" / "ada" / ASSIGNMENT / "timestamp.txt").is_file()
    assert not (book.course_root / "autograded" / "cy").exists()


def test_formgrader_sees_the_submissions(book, corpus):
    """nbgrader's server-side API (what formgrader's pages call) finds each submission
    autograded, with its score and the notebook on disk."""
    from autograder.nbgrader.api import nbgrader_api, nbgrader_config

    run = book.begin_run(ASSIGNMENT, "fg")
    book.record_student(run, [synth.result(corpus, "ada", 1.0)])
    cfg = nbgrader_config(book.course_root, db_url=book.db_url)
    cfg.CourseDirectory.course_id = book.course_id
    (book.course_root / "source").symlink_to(synth.SOURCE_FOLDER.parent)
    api = nbgrader_api(cfg)
    sub = api.get_submission(ASSIGNMENT, "ada")
    assert sub["autograded"] and sub["submitted"] and sub["score"] == 10.0
    assert sub["needs_manual_grade"]
    nbs = api.get_notebook_submissions(ASSIGNMENT, ASSIGNMENT)
    assert [n["student"] for n in nbs] == ["ada"]


def test_a_regrade_keeps_manual_grades_and_the_history_keeps_old_scores(book, corpus):
    run = book.begin_run(ASSIGNMENT, "first")
    book.record_student(run, [synth.result(corpus, "ada", 1.0)])
    book.finish_run(run)
    # the instructor grades the written answer, overrides a test and comments, in nbgrader
    with nbgrader_book(book) as gb:
        g = grades(gb, "ada")
        g["explain-third-row"].manual_score = 0.5
        g["explain-third-row"].needs_manual_grade = False
        g["test-compose"].manual_score = 0.5
        g["test-compose"].needs_manual_grade = False
        comment = gb.find_comment("explain-third-row", ASSIGNMENT, ASSIGNMENT, "ada")
        comment.manual_comment = "the height argument is missing"
        gb.db.commit()
    # a fix in the checks, then a re-grade: rot_x and compose now fail
    worse = {**corpus.points(), "test-rot-x": 0.0, "test-compose": 0.0}
    run2 = book.begin_run(ASSIGNMENT, "first")
    assert not run2.resumed and run2.id != run.id  # a finished run is never resumed
    book.record_student(run2, [synth.result(corpus, "ada", worse)])
    with nbgrader_book(book) as gb:
        g = grades(gb, "ada")
        assert g["explain-third-row"].manual_score == 0.5
        assert not g["explain-third-row"].needs_manual_grade
        assert g["test-compose"].manual_score == 0.5
        assert g["test-compose"].auto_score == 0.0
        assert g["test-compose"].needs_manual_grade  # auto score changed under a manual grade
        assert g["test-rot-x"].auto_score == 0.0
        comment = gb.find_comment("explain-third-row", ASSIGNMENT, ASSIGNMENT, "ada")
        assert comment.manual_comment == "the height argument is missing"
        sub = gb.find_submission(ASSIGNMENT, "ada")
        assert sub.score == sum(worse.values()) - 0.0 + 0.5 + 0.5  # manual grades count
    # the graded notebook the re-grade replaced is kept beside the history
    graded = book.course_root / "autograded" / "ada" / ASSIGNMENT / f"{ASSIGNMENT}.ipynb"
    kept = book.course_root / ".history" / run2.id / "ada" / ASSIGNMENT / f"{ASSIGNMENT}.ipynb"
    assert "test-rot-x: all cases passed" in kept.read_text()
    assert "test-rot-x: all cases passed" not in graded.read_text()
    history = book.history("ada", ASSIGNMENT)
    rot_x = [(h["run_id"], h["auto_score"]) for h in history if h["grade_id"] == "test-rot-x"]
    assert rot_x == [(run.id, 1.0), (run2.id, 0.0)]
    whole = [h["auto_score"] for h in history if h["grade_id"] == ""]
    assert whole == [sum(corpus.points().values()), sum(worse.values())]


def test_a_missing_notebook_never_deletes_an_earlier_submission(book, corpus):
    run = book.begin_run(ASSIGNMENT, "a")
    book.record_student(run, [synth.result(corpus, "ada", 1.0)])
    book.finish_run(run)
    late = book.begin_run(ASSIGNMENT, "late-only")
    book.record_student(late, [synth.result(corpus, "ada", status="missing")])
    book.record_student(late, [synth.result(corpus, "late-lu", 1.0)])
    with nbgrader_book(book) as gb:
        assert gb.find_submission(ASSIGNMENT, "ada").score == 10.0
        assert gb.find_submission(ASSIGNMENT, "late-lu").score == 10.0
    status = {r["student_id"]: r["status"] for r in book.results(ASSIGNMENT)}
    assert status == {"ada": "graded", "late-lu": "graded"}
    assert "missing-in-this-run" in book.history("ada")[-1]["flags"]


def test_the_roster_fills_in_the_students(book, corpus):
    book.record_students(
        [
            {
                "id": "ada",
                "first_name": "Ada",
                "last_name": "Lovelace",
                "email": "ada@uni.example",
                "lms_user_id": "101",
            }
        ]
    )
    run = book.begin_run(ASSIGNMENT, "r")
    book.record_student(run, [synth.result(corpus, "ada")])
    book.record_students([{"id": "ada", "first_name": "Ada"}])  # a partial row changes nothing
    with nbgrader_book(book) as gb:
        ada = gb.find_student("ada")
        assert (ada.first_name, ada.last_name, ada.email, ada.lms_user_id) == (
            "Ada",
            "Lovelace",
            "ada@uni.example",
            "101",
        )


def test_results_of_another_student_or_notebook_are_refused(book, corpus):
    run = book.begin_run(ASSIGNMENT, "x")
    a, b = synth.result(corpus, "ada"), synth.result(corpus, "bo")
    with pytest.raises(ValueError, match="one student's results"):
        book.record_student(run, [a, b])
    a.notebook = "other"
    with pytest.raises(Exception, match="not part of 00-rotation-matrices"):
        book.record_student(run, [a])
    assert book.recorded_students(run) == set()


# -- kill -9, resume, two writers ------------------------------------------------------------
def worker(course: Path, db: str, key: str, students: list[str], pause: float = 0.0):
    env = dict(os.environ, PYTHONPATH=str(synth.ROOT), SYNTHETIC_PAUSE=str(pause))
    return subprocess.Popen(
        [sys.executable, str(WORKER), str(course), db, key, *students],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=env,
    )


def check_consistent(db_path: Path, course: Path, students: list[str]) -> None:
    """Every student with a submission has all of it (one transaction each)."""
    con = sqlite3.connect(db_path)
    assert con.execute("PRAGMA integrity_check").fetchone() == ("ok",)
    con.close()
    book = ClassGradebook(course)
    with Gradebook(book.db_url, book.course_id) as gb:
        cells = len(gb.find_assignment(ASSIGNMENT).notebooks[0].grade_cells)
        for sub in gb.assignment_submissions(ASSIGNMENT):
            assert len(sub.notebooks) == 1 and len(sub.notebooks[0].grades) == cells
            assert sub.student.id in students
    book.close()


@pytest.mark.slow
def test_resume_after_kill_minus_9_grades_only_the_rest(tmp_path):
    course = tmp_path / "course"
    students = [f"s{i:02d}" for i in range(40)]
    proc = worker(course, "", "run-key", students, pause=0.02)
    printed = []
    for line in proc.stdout:
        if line.startswith("recorded "):
            printed.append(line.split()[1])
            if len(printed) == 12:
                proc.send_signal(signal.SIGKILL)
                break
    proc.wait(timeout=60)
    assert proc.returncode == -signal.SIGKILL
    check_consistent(course / "gradebook.db", course, students)
    book = ClassGradebook(course)
    run = book.begin_run(ASSIGNMENT, "run-key")
    assert run.resumed and set(printed) <= run.recorded and len(run.recorded) < len(students)
    before = run.recorded
    book.close()

    proc = worker(course, "", "run-key", students)
    out, err = proc.communicate(timeout=120)
    assert proc.returncode == 0, err
    again = [line.split()[1] for line in out.splitlines() if line.startswith("recorded ")]
    assert set(again) == set(students) - before and not set(again) & before
    book = ClassGradebook(course)
    with Gradebook(book.db_url, book.course_id) as gb:
        assert sorted(s.student.id for s in gb.assignment_submissions(ASSIGNMENT)) == students
    # each student recorded once in that run: one notebook row of history each
    rows = [h["student_id"] for h in book.history(assignment=ASSIGNMENT) if h["grade_id"] == ""]
    assert sorted(rows) == students
    assert not book.begin_run(ASSIGNMENT, "run-key").resumed  # finished: the next is a re-grade
    book.close()


@pytest.mark.slow
def test_two_writers_on_one_sqlite_file_serialize(tmp_path):
    course = tmp_path / "course"
    first = [f"a{i:02d}" for i in range(25)] + ["both"]
    second = ["both"] + [f"b{i:02d}" for i in range(25)]
    # both start on no gradebook at all: creating it and the assignment race too
    procs = [worker(course, "", "one", first), worker(course, "", "two", second)]
    outs = [p.communicate(timeout=180) for p in procs]
    for p, (out, err) in zip(procs, outs, strict=True):
        assert p.returncode == 0, err
        assert out.rstrip().endswith("finished")
    times = [
        float(line.split()[2])
        for out, _ in outs
        for line in out.splitlines()
        if line.startswith("recorded ")
    ]
    print(
        f"two writers: {len(times)} records, median {sorted(times)[len(times) // 2]:.4f} s, "
        f"max {max(times):.4f} s"
    )
    everyone = sorted(set(first) | set(second))
    check_consistent(course / "gradebook.db", course, everyone)
    book = ClassGradebook(course)
    with Gradebook(book.db_url, book.course_id) as gb:
        subs = [s.student.id for s in gb.assignment_submissions(ASSIGNMENT)]
        assert sorted(subs) == everyone  # nothing lost, nothing twice
    whole = [h["student_id"] for h in book.history(assignment=ASSIGNMENT) if h["grade_id"] == ""]
    assert sorted(whole) == sorted(first + second)  # "both" recorded by each run
    book.close()


@pytest.mark.slow
def test_a_writer_that_cannot_get_the_lock_stops_with_a_clear_message(tmp_path, corpus):
    book = ClassGradebook(tmp_path / "course", busy_timeout=0.3)
    book.record_assignment(ASSIGNMENT, synth.SOURCE_FOLDER)
    run = book.begin_run(ASSIGNMENT, "k")
    other = sqlite3.connect(tmp_path / "course" / "gradebook.db", isolation_level=None)
    other.execute("BEGIN IMMEDIATE")  # another grader in the middle of a write
    try:
        with pytest.raises(GradebookBusy, match="another grader.*PostgreSQL"):
            book.record_student(run, [synth.result(corpus, "ada")])
    finally:
        other.execute("ROLLBACK")
        other.close()
    book.record_student(run, [synth.result(corpus, "ada")])  # free again: it goes through
    assert book.recorded_students(run) == {"ada"}
    book.close()
