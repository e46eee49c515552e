"""Export of the class gradebook (autograder.reports.export, ``python -m autograder export``,
and nbgrader's own ``nbgrader export``): every student has a row, an assignment not handed in
is an empty cell, a manual grade counts."""

from __future__ import annotations

import csv
import io
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from nbgrader.api import Gradebook

import tests.autograder.synthetic_results as synth
from autograder.grading.gradebook import ClassGradebook
from autograder.grading.roster import read_roster
from autograder.reports.export import export, read_table, rows

ASSIGNMENT = synth.ASSIGNMENT
SECOND = "zz-second"


@pytest.fixture(scope="module")
def course(tmp_path_factory):
    """Two assignments; ada did both, bo the first, cy is missing from the first, dee is only
    on the roster; ada's written answer got 1 point in formgrader."""
    base = tmp_path_factory.mktemp("export")
    second = base / "solutions" / SECOND
    second.mkdir(parents=True)
    shutil.copy(synth.SOURCE, second / synth.SOURCE.name)
    c = synth.corpus()
    book = ClassGradebook(base / "course")
    book.record_assignment(ASSIGNMENT, synth.SOURCE_FOLDER)
    book.record_assignment(SECOND, second)
    run = book.begin_run(ASSIGNMENT, "k")
    book.record_student(run, [synth.result(c, "ada", 1.0)])
    book.record_student(run, [synth.result(c, "bo", {"test-rot-x": 1.0, "test-rot-y": 0.5})])
    book.record_student(run, [synth.result(c, "cy", status="missing")])
    run2 = book.begin_run(SECOND, "k")
    late = synth.result(c, "ada", 1.0)
    late.assignment = SECOND
    book.record_student(run2, [late])
    with Gradebook(book.db_url, book.course_id) as gb:
        grade = gb.find_grade("explain-third-row", ASSIGNMENT, ASSIGNMENT, "ada")
        grade.manual_score = 1.0
        gb.db.commit()
    book.close()
    roster = base / "roster.csv"
    roster.write_text(
        "student_id,first_name,last_name,email,lms_user_id,sis_user_id,section\n"
        "dee,Dee,Dell,dee@uni.example,777,S-7,A\n"
        "ada,Ada,Lovelace,ada@uni.example,101,S-1,A\n"
    )
    return book.db_url, base, read_roster(roster)


@pytest.mark.slow
def test_the_table_keeps_every_student_and_leaves_missing_scores_empty(course):
    db, _, roster = course
    table = read_table(db, roster)
    assert [s.student_id for s in table.students] == ["dee", "ada", "bo", "cy"]
    assert table.assignments == [ASSIGNMENT, SECOND]
    assert table.scores[("ada", ASSIGNMENT)] == 11.0  # 10 auto + the manual point
    assert table.scores[("bo", ASSIGNMENT)] == 1.5
    assert ("cy", ASSIGNMENT) not in table.scores and ("dee", ASSIGNMENT) not in table.scores
    assert table.total("ada") == 21.0 and table.total("cy") is None


@pytest.mark.slow
def test_csv_canvas_and_moodle_layouts(course):
    db, _, roster = course
    table = read_table(db, roster)
    plain = rows(table, "csv")
    assert plain[0] == [
        "student_id",
        "first_name",
        "last_name",
        "email",
        ASSIGNMENT,
        SECOND,
        "total",
    ]
    assert plain[1] == ["dee", "Dee", "Dell", "dee@uni.example", "", "", ""]
    assert plain[4] == ["cy", "", "", "", "", "", ""]
    canvas = rows(table, "canvas")
    assert canvas[0][:5] == ["Student", "ID", "SIS User ID", "SIS Login ID", "Section"]
    assert canvas[0][5:] == [ASSIGNMENT, SECOND, "Final Points"]
    assert canvas[1] == ["    Points Possible", "", "", "", "", "11", "11", "22"]
    assert canvas[3] == ["Lovelace, Ada", "101", "S-1", "ada", "A", "11", "10", "21"]
    assert canvas[4] == ["bo", "", "", "bo", "", "1.5", "", "1.5"]
    moodle = rows(table, "moodle")
    assert moodle[0] == [
        "First name",
        "Last name",
        "ID number",
        "Email address",
        ASSIGNMENT,
        SECOND,
        "Total",
    ]
    assert moodle[2] == ["Ada", "Lovelace", "ada", "ada@uni.example", "11", "10", "21"]
    assert len(plain) == len(moodle) == len(canvas) - 1 == 5


@pytest.mark.slow
def test_a_canvas_roster_with_assignment_ids_names_the_columns_canvas_matches(course, tmp_path):
    db, _, _ = course
    export_csv = tmp_path / "canvas-gradebook.csv"
    export_csv.write_text(
        "Student,ID,SIS User ID,SIS Login ID,Section,00 Rotation Matrices (4711),"
        "Quiz 1 (4712),Current Points,Final Points\n"
        "    Points Possible,,,,,11,5,(read only),(read only)\n"
        '"Lovelace, Ada",101,S-1,ada,A,,,,\n'
    )
    from autograder.grading.roster import canvas_assignment_ids

    ids = canvas_assignment_ids(export_csv)
    canvas = rows(read_table(db, read_roster(export_csv)), "canvas", ids)
    # the assignment Canvas knows is updated (its id), the one it does not know is created
    assert canvas[0][5:] == ["00 Rotation Matrices (4711)", SECOND, "Final Points"]
    plain = tmp_path / "roster.csv"
    plain.write_text("student_id,first_name\nada,Ada\n")
    assert canvas_assignment_ids(plain) == {}
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "autograder",
            "export",
            "--db",
            db,
            "--format",
            "canvas",
            "--roster",
            str(export_csv),
            "--to",
            "-",
        ],
        capture_output=True,
        text=True,
        cwd=tmp_path,
    )
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.splitlines()[0].endswith(
        f"Section,00 Rotation Matrices (4711),{SECOND},Final Points"
    )


@pytest.mark.parametrize("fmt", ["csv", "canvas", "moodle"])
def test_no_exported_cell_is_a_spreadsheet_formula(fmt):
    from autograder.grading.roster import Student
    from autograder.reports.export import Table

    evil = ['=HYPERLINK("http://evil","x")', "+SUM(1)", "-2+3", "@cmd", "\t=1"]
    students = [
        Student(
            f"s{i}",
            first_name=e,
            last_name=e,
            email=e,
            lms_user_id=e,
            sis_user_id=e,
            sis_login_id=e,
            section=e,
        )
        for i, e in enumerate(evil)
    ]
    students.append(Student("=1+1", first_name="Ann"))
    scores = {(s.student_id, "a"): -1.5 for s in students}
    table = Table(students, ["a"], {"a": 3.0}, scores)
    out = rows(table, fmt)
    cells = [c for row in out for c in row]
    assert not [c for c in cells if c[:1] in ("=", "+", "@", "\t")]
    assert all(c == "-1.5" or not c.startswith("-") for c in cells)  # numbers stay numbers
    assert "-1.5" in cells and "'-2+3" in cells


@pytest.mark.slow
def test_the_export_command(course, tmp_path):
    db, base, _ = course
    dest = tmp_path / "canvas.csv"
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "autograder",
            "export",
            str(base / "course"),
            "--format",
            "canvas",
            "--roster",
            str(base / "roster.csv"),
            "--to",
            str(dest),
        ],
        capture_output=True,
        text=True,
        cwd=tmp_path,
    )
    assert proc.returncode == 0, proc.stderr
    assert "exported 4 students" in proc.stdout
    got = list(csv.reader(io.StringIO(dest.read_text())))
    assert [r[3] for r in got[2:]] == ["dee", "ada", "bo", "cy"]
    bad = subprocess.run(
        [sys.executable, "-m", "autograder", "export", str(tmp_path / "no")],
        capture_output=True,
        text=True,
    )
    assert bad.returncode == 2 and "no gradebook at" in bad.stderr
    assert export(db, "csv", tmp_path / "x.csv") == 3  # without the roster: the gradebook's


@pytest.mark.slow
def test_nbgrader_export_works_on_the_gradebook(course, tmp_path):
    db, _, _ = course
    env = dict(os.environ, ROTATIONS_DB_URL=db)
    nbgrader = Path(sys.executable).with_name("nbgrader")
    proc = subprocess.run(
        [str(nbgrader), "export", "--to", str(tmp_path / "nb.csv")],
        capture_output=True,
        text=True,
        cwd=synth.ROOT,
        env=env,
        timeout=120,
    )
    assert proc.returncode == 0, proc.stderr[-2000:]
    got = list(csv.DictReader((tmp_path / "nb.csv").open()))
    scores = {(r["student_id"], r["assignment"]): float(r["raw_score"]) for r in got}
    assert scores[("ada", ASSIGNMENT)] == 11.0 and scores[("bo", ASSIGNMENT)] == 1.5
    assert scores[("cy", ASSIGNMENT)] == 0.0  # nbgrader's export has a row, with 0


@pytest.mark.slow
def test_nbgrader_generate_feedback_works_on_the_class_course(course):
    """``nbgrader generate_feedback`` from the repository root, with the class kept elsewhere
    (ROTATIONS_CLASS): the feedback page shows the scores, the manual point included."""
    db, base, _ = course
    env = dict(os.environ, ROTATIONS_DB_URL=db, ROTATIONS_CLASS=str(base / "course"))
    nbgrader = Path(sys.executable).with_name("nbgrader")
    proc = subprocess.run(
        [str(nbgrader), "generate_feedback", ASSIGNMENT],
        capture_output=True,
        text=True,
        cwd=synth.ROOT,
        env=env,
        timeout=300,
    )
    assert proc.returncode == 0, proc.stderr[-2000:]
    page = (base / "course" / "feedback" / "ada" / ASSIGNMENT / f"{ASSIGNMENT}.html").read_text()
    assert "Score: 11.0 / 11.0" in page and "all cases passed" in page
    assert (base / "course" / "feedback" / "bo" / ASSIGNMENT / f"{ASSIGNMENT}.html").is_file()
    assert not (base / "course" / "feedback" / "cy").exists()  # nothing handed in
