"""``grade`` and the class gradebook, end to end: kill -9 half-way, then resume.

A class is graded with one job; when two students are in the gradebook the ``grade`` process
is killed with SIGKILL. The gradebook must hold exactly the students finished before the kill,
and a second ``grade`` of the same SUBMISSIONS and OUT must finish the class without grading
anyone twice. Then a re-grade (the run was finished) records everyone again, with history.
"""

from __future__ import annotations

import csv
import os
import signal
import sqlite3
import subprocess
import sys
import time
from pathlib import Path

import pytest

from autograder.course import REPO_ROOT
from tests.autograder import graded_class
from tests.autograder.graded_class import ASSIGNMENT, NB
from tests.autograder.grading_corpus import Corpus, write

pytestmark = [pytest.mark.slow, pytest.mark.usefixtures("needs_bwrap")]

STUDENTS = [f"s{i}" for i in range(6)]


def recorded(db: Path) -> list[str]:
    if not db.exists():
        return []
    try:
        with sqlite3.connect(f"file:{db}?mode=ro", uri=True, timeout=5) as conn:
            return [
                r[0]
                for r in conn.execute(
                    "SELECT student_id FROM rotations_run_student ORDER BY student_id"
                )
            ]
    except sqlite3.OperationalError:  # the schema is not there yet
        return []


def _cmd(subs: Path, out: Path, *extra: str) -> list[str]:
    return [
        sys.executable,
        "-m",
        "autograder",
        "grade",
        ASSIGNMENT,
        str(subs),
        "--out",
        str(out),
        "--jobs",
        "1",
        "--no-progress",
        "--timeout",
        "20",
        *extra,
    ]


def grade(subs: Path, out: Path, *extra: str) -> subprocess.Popen:
    return subprocess.Popen(
        _cmd(subs, out, *extra),
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
    )


def test_kill_minus_9_then_resume_grades_nobody_twice(tmp_path):
    corpus = graded_class.corpus()
    subs, out = tmp_path / "subs", tmp_path / "out"
    for i, student in enumerate(STUDENTS):
        write(corpus.solved() if i % 2 == 0 else corpus.stub(), subs / student, NB)
    db = out / "gradebook.db"

    first = grade(subs, out)
    deadline = time.monotonic() + 600
    while len(recorded(db)) < 2:
        assert first.poll() is None, first.communicate()[1][-2000:]
        assert time.monotonic() < deadline, "grading did not record two students in time"
        time.sleep(0.2)
    os.kill(first.pid, signal.SIGKILL)  # the main process only, as a crash would
    first.wait(timeout=30)
    import psutil

    deadline = time.monotonic() + 30  # its worker (and that worker's sandbox) die with it
    while any(
        str(subs) in " ".join(p.info["cmdline"] or []) for p in psutil.process_iter(["cmdline"])
    ):
        assert time.monotonic() < deadline, "a grading worker outlived its killed grader"
        time.sleep(0.2)
    before = recorded(db)
    assert 2 <= len(before) < len(STUDENTS)
    with sqlite3.connect(db) as conn:  # consistent: each recorded student is complete
        assert conn.execute("PRAGMA integrity_check").fetchone()[0] == "ok"
        for student in before:
            n = conn.execute(
                "SELECT COUNT(*) FROM rotations_result WHERE student_id = ?", (student,)
            ).fetchone()[0]
            assert n == 1, student

    second = grade(subs, out)
    _, err = second.communicate(timeout=900)
    assert second.returncode == 0, err[-3000:]
    assert recorded(db) == sorted(STUDENTS)  # the class is complete ...
    with sqlite3.connect(db) as conn:  # ... and nobody was graded twice in this run
        counts = dict(
            conn.execute(
                "SELECT student_id, COUNT(*) FROM rotations_history WHERE grade_id = '' "
                "GROUP BY student_id"
            )
        )
    assert all(counts[s] == 1 for s in STUDENTS), counts
    with open(out / "grades.csv", newline="") as fh:
        rows = {r["student_id"]: r for r in csv.DictReader(fh)}
    assert set(rows) == set(STUDENTS)
    for i, student in enumerate(STUDENTS):
        assert float(rows[student]["score"]) == (10.0 if i % 2 == 0 else 0.0), rows[student]
    for student in STUDENTS:  # the feedback of the students graded before the kill is kept
        assert (out / "feedback" / student / ASSIGNMENT / f"{ASSIGNMENT}.html").exists(), student

    third = grade(subs, out)  # the run was finished: this is a re-grade of everyone
    _, err = third.communicate(timeout=900)
    assert third.returncode == 0, err[-3000:]
    with sqlite3.connect(db) as conn:
        counts = dict(
            conn.execute(
                "SELECT student_id, COUNT(*) FROM rotations_history WHERE grade_id = '' "
                "GROUP BY student_id"
            )
        )
    assert all(counts[s] == 2 for s in STUDENTS), counts  # the old scores stay recoverable


def test_grade_takes_a_canvas_download_and_a_roster(tmp_path):
    """A Canvas zip of flat files and a roster: every roster student gets a row (missing when
    nothing came in), the late one is flagged, a file of nobody on the roster is reported, and
    the export for Canvas has every student."""
    import zipfile

    import nbformat

    corpus = graded_class.corpus()
    zpath = tmp_path / "submissions.zip"
    with zipfile.ZipFile(zpath, "w") as z:
        z.writestr(f"doejane_12345_900001_{NB}", nbformat.writes(corpus.solved()))
        z.writestr(f"roerichard_LATE_23456_900003_{NB}", nbformat.writes(corpus.stub()))
        z.writestr(f"strangerzed_99999_900004_{NB}", nbformat.writes(corpus.solved()))
    roster = tmp_path / "roster.csv"
    roster.write_text(
        "student_id,first_name,last_name,email,lms_user_id\n"
        "jdoe,Jane,Doe,jdoe@uni.example,12345\n"
        "rroe,Richard,Roe,rroe@uni.example,23456\n"
        "nobody,Nils,Obody,nobody@uni.example,34567\n"
    )
    out = tmp_path / "out"
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "autograder",
            "grade",
            ASSIGNMENT,
            str(zpath),
            "--out",
            str(out),
            "--roster",
            str(roster),
            "--jobs",
            "2",
            "--no-progress",
        ],
        capture_output=True,
        text=True,
        timeout=900,
    )
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert "strangerzed" in proc.stderr  # reported, never silently dropped
    with open(out / "grades.csv", newline="") as fh:
        rows = {r["student_id"]: r for r in csv.DictReader(fh)}
    assert {"jdoe", "rroe", "nobody"} <= set(rows)
    assert (rows["jdoe"]["status"], float(rows["jdoe"]["score"])) == ("graded", 10.0)
    assert "late" in rows["rroe"]["flags"] and float(rows["rroe"]["score"]) == 0.0
    assert rows["nobody"]["status"] == "missing"
    export = tmp_path / "canvas.csv"
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "autograder",
            "export",
            str(out),
            "--format",
            "canvas",
            "--roster",
            str(roster),
            "--to",
            str(export),
        ],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert proc.returncode == 0, proc.stderr[-2000:]
    table = list(csv.reader(export.read_text().splitlines()))
    assert table[0][:5] == ["Student", "ID", "SIS User ID", "SIS Login ID", "Section"]
    by_login = {r[3]: r for r in table[2:]}
    assert {"jdoe", "rroe", "nobody"} <= set(by_login)
    assert by_login["nobody"][5] == ""  # nothing handed in: an empty cell, never a dropped row


# -- OUT holds a whole course ------------------------------------------------------------------
SECOND = "01-fixed-angles"


def corpus_of(assignment: str) -> Corpus:
    nb = f"{assignment}.ipynb"
    return Corpus(
        REPO_ROOT / "solutions" / assignment / nb, REPO_ROOT / "exercises" / assignment / nb
    )


def grades_of(out: Path) -> dict[tuple[str, str], dict]:
    with open(out / "grades.csv", newline="") as fh:
        return {(r["student_id"], r["assignment"]): r for r in csv.DictReader(fh)}


def run_grade(assignment: str, subs: Path, out: Path) -> None:
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "autograder",
            "grade",
            assignment,
            str(subs),
            "--out",
            str(out),
            "--jobs",
            "2",
            "--no-progress",
            "--timeout",
            "20",
        ],
        capture_output=True,
        text=True,
        timeout=900,
    )
    assert proc.returncode == 0, proc.stderr[-3000:]


def test_two_assignments_in_one_out_then_the_first_regraded(tmp_path):
    first, second = corpus_of(ASSIGNMENT), corpus_of(SECOND)
    out = tmp_path / "out"
    subs_a, subs_b, subs_a2 = tmp_path / "a", tmp_path / "b", tmp_path / "a2"
    write(first.solved(), subs_a / "ann", NB)
    write(first.stub(), subs_a / "ben", NB)
    write(second.solved(), subs_b / "ann", f"{SECOND}.ipynb")
    write(second.stub(), subs_b / "cid", f"{SECOND}.ipynb")
    run_grade(ASSIGNMENT, subs_a, out)
    run_grade(SECOND, subs_b, out)
    page = lambda s, a: out / "feedback" / s / a / f"{a}.html"  # noqa: E731
    for student, assignment in [
        ("ann", ASSIGNMENT),
        ("ben", ASSIGNMENT),
        ("ann", SECOND),
        ("cid", SECOND),
    ]:
        assert page(student, assignment).is_file(), (student, assignment)
    rows = grades_of(out)
    assert set(rows) == {("ann", ASSIGNMENT), ("ben", ASSIGNMENT), ("ann", SECOND), ("cid", SECOND)}
    assert float(rows[("ann", ASSIGNMENT)]["score"]) == 10.0
    for assignment in (ASSIGNMENT, SECOND):
        assert (out / "reports" / assignment / "summary.md").is_file()
        assert f"reports/{assignment}/summary.md" in (out / "summary.md").read_text()
    with open(out / "test_pass_rates.csv", newline="") as fh:
        assert {r["assignment"] for r in csv.DictReader(fh)} == {ASSIGNMENT, SECOND}

    # the first assignment again, ben now solved, ann's late copy not in this batch
    write(first.solved(), subs_a2 / "ben", NB)
    run_grade(ASSIGNMENT, subs_a2, out)
    rows = grades_of(out)
    assert set(rows) == {("ben", ASSIGNMENT), ("ann", SECOND), ("cid", SECOND)}
    assert float(rows[("ben", ASSIGNMENT)]["score"]) == 10.0
    assert page("ben", ASSIGNMENT).is_file() and not page("ann", ASSIGNMENT).exists()
    assert page("ann", SECOND).is_file() and page("cid", SECOND).is_file()
    with open(out / "test_pass_rates.csv", newline="") as fh:
        ran = {r["assignment"]: r["ran"] for r in csv.DictReader(fh)}
    assert ran == {ASSIGNMENT: "1", SECOND: "2"}
    with sqlite3.connect(out / "gradebook.db") as conn:
        history = conn.execute(
            "SELECT student_id, assignment, auto_score FROM rotations_history "
            "WHERE grade_id = '' ORDER BY id"
        ).fetchall()
    assert [h for h in history if h[:2] == ("ben", ASSIGNMENT)] == [
        ("ben", ASSIGNMENT, 0.0),
        ("ben", ASSIGNMENT, 10.0),
    ]
    full_second = sum(second.points().values())
    assert ("ann", ASSIGNMENT, 10.0) in history and ("ann", SECOND, full_second) in history
    assert float(rows[("ann", SECOND)]["score"]) == full_second


# -- faults: a signal, a busy, read-only or full OUT, a damaged gradebook -----------------------


def _error_lines(stderr: str) -> list[str]:
    assert "Traceback" not in stderr, stderr[-3000:]
    return [line for line in stderr.splitlines() if line.startswith("error:")]


def test_sigterm_stops_grading_and_leaves_no_scratch(tmp_path):
    corpus = corpus_of(ASSIGNMENT)
    subs, out, tmp = tmp_path / "subs", tmp_path / "out", tmp_path / "tmp"
    tmp.mkdir()
    for student in ("s0", "s1", "s2"):
        write(corpus.solved(), subs / student, NB)
    proc = subprocess.Popen(
        _cmd(subs, out),
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=dict(os.environ, TMPDIR=str(tmp)),
    )
    deadline = time.monotonic() + 300
    # a student's kernel runs: their notebook is in the run's scratch (rotations-grade-*)
    while not any(p.suffix == ".ipynb" for p in tmp.glob("rotations-grade-*/**/*")):
        assert proc.poll() is None, proc.communicate()[1][-2000:]
        assert time.monotonic() < deadline, "no student's scratch appeared"
        time.sleep(0.1)
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode != 0
    assert "Traceback" not in err, err[-3000:]
    assert sorted(p.name for p in tmp.iterdir()) == []  # the students' scratch is gone


def test_a_second_run_on_a_busy_out_stops_and_touches_nothing(tmp_path):
    from autograder.grading.run_control import out_lock

    subs, out = tmp_path / "subs", tmp_path / "out"
    write(corpus_of(ASSIGNMENT).solved(), subs / "s0", NB)
    (out / "work").mkdir(parents=True)
    (out / "work" / ".autograder-work").write_text("made by run A\n")
    (out / "work" / "kernel-lib").mkdir()  # what run A's kernels import
    with out_lock(out):  # run A, grading
        proc = subprocess.run(_cmd(subs, out), capture_output=True, text=True, timeout=300)
    assert proc.returncode == 2
    errors = _error_lines(proc.stderr)
    assert len(errors) == 1 and f"pid {os.getpid()}" in errors[0], proc.stderr
    assert (out / "work" / "kernel-lib").is_dir()
    assert not (out / "gradebook.db").exists() and not (out / "grades.csv").exists()


def test_a_damaged_gradebook_is_named_and_left_alone(tmp_path):
    subs, out = tmp_path / "subs", tmp_path / "out"
    write(corpus_of(ASSIGNMENT).solved(), subs / "s0", NB)
    out.mkdir()
    damaged = b"SQLite format 3\x00" + os.urandom(4096)
    (out / "gradebook.db").write_bytes(damaged)
    proc = subprocess.run(_cmd(subs, out), capture_output=True, text=True, timeout=300)
    assert proc.returncode == 1, proc.stderr[-3000:]
    errors = _error_lines(proc.stderr)
    assert len(errors) == 1 and "gradebook.db" in errors[0] and "backup" in errors[0], errors
    assert (out / "gradebook.db").read_bytes() == damaged


def _bwrap(*args: str) -> list[str]:
    import shutil

    if shutil.which("bwrap") is None:
        if os.environ.get("CI"):
            pytest.fail("bubblewrap is needed (apt-get install bubblewrap)")
        pytest.skip("needs bubblewrap for a read-only or full OUT: apt-get install bubblewrap")
    return ["bwrap", "--dev-bind", "/", "/", *args, "--"]


def _state(out: Path) -> dict[str, bytes]:
    return {
        p.relative_to(out).as_posix(): p.read_bytes()
        for p in sorted(out.rglob("*"))
        if p.is_file() and "work" not in p.relative_to(out).parts
    }


def test_a_read_only_out_ends_in_one_error_line_and_loses_nothing(tmp_path):
    subs, out = tmp_path / "subs", tmp_path / "out"
    write(corpus_of(ASSIGNMENT).solved(), subs / "s0", NB)
    wrap = _bwrap("--ro-bind", str(out), str(out))
    first = subprocess.run(_cmd(subs, out), capture_output=True, text=True, timeout=600)
    assert first.returncode == 0, first.stderr[-3000:]
    before = _state(out)
    proc = subprocess.run(
        wrap + _cmd(subs, out, "--no-sandbox"), capture_output=True, text=True, timeout=600
    )
    assert proc.returncode == 1, proc.stderr[-3000:]
    errors = _error_lines(proc.stderr)
    assert len(errors) == 1 and str(out) in errors[0] and "writable" in errors[0], errors
    assert _state(out) == before


FULL_SCRIPT = """
set -u
"$@" > /dev/null 2> "$KEEP/first.err"; echo "$?" > "$KEEP/first.rc"
cp "$OUT/grades.csv" "$OUT/gradebook.db" "$KEEP/"
dd if=/dev/zero of="$OUT/filler" bs=65536 2> /dev/null
"$@" > /dev/null 2> "$KEEP/second.err"; echo "$?" > "$KEEP/second.rc"
cp "$OUT/grades.csv" "$KEEP/grades-after.csv"; cp "$OUT/gradebook.db" "$KEEP/gradebook-after.db"
"""


def test_a_full_out_ends_in_one_error_line_and_loses_nothing(tmp_path):
    subs, small, keep = tmp_path / "subs", tmp_path / "small", tmp_path / "keep"
    write(corpus_of(ASSIGNMENT).solved(), subs / "s0", NB)
    small.mkdir()
    keep.mkdir()
    out = small / "out"
    wrap = _bwrap("--size", str(48 * 1024 * 1024), "--tmpfs", str(small))
    proc = subprocess.run(
        wrap + ["sh", "-c", FULL_SCRIPT, "sh", *_cmd(subs, out, "--no-sandbox", "--no-resume")],
        capture_output=True,
        text=True,
        timeout=900,
        env=dict(os.environ, OUT=str(out), KEEP=str(keep)),
    )
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert (keep / "first.rc").read_text().strip() == "0", (keep / "first.err").read_text()
    assert (keep / "second.rc").read_text().strip() == "1"
    errors = _error_lines((keep / "second.err").read_text())
    assert len(errors) == 1 and str(out) in errors[0] and "free space" in errors[0], errors
    assert (keep / "grades-after.csv").read_bytes() == (keep / "grades.csv").read_bytes()
    with sqlite3.connect(keep / "gradebook-after.db") as conn:
        assert conn.execute("PRAGMA integrity_check").fetchone()[0] == "ok"
        assert conn.execute("SELECT COUNT(*) FROM rotations_result").fetchone()[0] == 1
