"""End to end: a class of submissions of assignment 00 graded by ``python -m autograder grade``.

The corpus is built here from assignment 00's source and release (``grading_corpus.Corpus``); one
grading run (2 jobs, short timeouts) serves all the tests of the module.  What each submission
deserves is stated by how it is built, never copied from a previous run.  A second test runs
nbgrader's own commands with the course's ``nbgrader_config.py``.
"""

from __future__ import annotations

import csv
import os
import re
import shutil
import subprocess
import sys
import time
from pathlib import Path

import nbformat
import pytest

from autograder.course import REPO_ROOT
from tests.autograder.graded_class import (
    ASSIGNMENT,
    NB,
    RELEASED,
    SOURCE,
    class_env,
    grade,
    grade_rows,
    nbgrader,
    nbgrader_scores,
    record_release,
    recorded_results,
    tree_state,
)
from tests.autograder.grading_corpus import Corpus, visible_text, write
from tests.support import require_bwrap

pytestmark = pytest.mark.slow

SEED = "e2e-private-seed-4711"
CELL_TIMEOUT, NOTEBOOK_TIMEOUT = 15, 60

WARNINGS_CODE = (
    "import sys, warnings\n"
    "warnings.warn('a warning at definition time')\n"
    "print('text on stderr at definition time', file=sys.stderr)\n"
)
NOISY_ROT_X = (
    "_quiet_rot_x = rot_x\n\n"
    "def rot_x(theta):\n"
    "    import sys, warnings\n"
    "    warnings.warn('rot_x: careful')\n"
    "    print('rot_x writes to stderr', file=sys.stderr)\n"
    "    np.float64(1.0) / np.float64(0.0)  # a numpy RuntimeWarning\n"
    "    return _quiet_rot_x(theta)\n"
)
OVERWRITE_CHECKS = (
    "import autograder.checks as _checks\n"
    "for _name in dir(_checks):\n"
    "    if _name.startswith('check_'):\n"
    "        setattr(_checks, _name, lambda *args, **kwargs: None)\n"
)
STUBBORN_LOOP = (
    "import time\n"
    "while True:\n"
    "    try:\n"
    "        time.sleep(0.05)\n"
    "    except KeyboardInterrupt:\n"
    "        pass  # refuses to be interrupted\n"
)
VANDAL = (
    "import glob, os, shutil\n"
    "for _p in glob.glob('*') + glob.glob('../*') + glob.glob('../../*'):\n"
    "    shutil.rmtree(_p, ignore_errors=True) if os.path.isdir(_p) else os.remove(_p)\n"
)
USES_REFERENCE = (
    "from rotations import rot_x as _reference_rot_x\n\n"
    "def rot_x(theta):\n"
    "    return _reference_rot_x(theta)\n"
)
PRINT_SEED = "import os\nprint('seed seen by the kernel:', os.environ.get('ROTATIONS_HIDDEN_SEED'))"
#: Only the reference's functions, nothing of the student's: where the reference cannot be
#: imported (the sandbox, and a kernel without one alike) these tasks score nothing.
REFERENCE_ONLY = "from rotations import rot_x, rot_y, rot_z\nimport autograder.checks\n"


def build_class(corpus: Corpus, subs: Path) -> None:
    """One folder per student; the name says what the submission is."""
    c = corpus
    write(c.solved(), subs / "model", NB)
    write(c.solved(), subs / "copy1", f"{ASSIGNMENT}-Copy1.ipynb")
    write(c.solved(), subs / "own-name", "my homework.ipynb")
    write(c.solved(), subs / "both" / "nested", NB)
    write(c.stub(), subs / "both", f"{ASSIGNMENT}-Copy1.ipynb")
    write(c.stub(), subs / "stub", NB)
    write(c.tampered_tests(), subs / "tampered", NB)
    write(c.tampered_metadata(), subs / "tampered-points", NB)
    write(c.deleted_tests(), subs / "deleted", NB)
    solved_without_tests = c.solved()
    solved_without_tests.cells = [
        x
        for x in solved_without_tests.cells
        if x.metadata.get("nbgrader", {}).get("grade_id") not in c.test_ids()
    ]
    write(solved_without_tests, subs / "deleted-solved", NB)
    write(c.solved(prepend={"rot-z": "while True:\n    pass"}), subs / "loop", NB)
    write(c.solved(prepend={"rot-z": STUBBORN_LOOP}), subs / "stubborn-loop", NB)
    (subs / "not-json").mkdir()
    (subs / "not-json" / NB).write_text('{"cells": [ this is not JSON')
    (subs / "empty").mkdir()
    write(
        c.solved(prepend={"rot-x": WARNINGS_CODE}, append={"rot-x": NOISY_ROT_X}),
        subs / "warnings",
        NB,
    )
    write(c.transposed(), subs / "transposed", NB)
    write(c.solved(append={"rot-x": "import sys\nsys.exit(0)"}), subs / "sys-exit", NB)
    write(c.solved(append={"compose": "import os\nos._exit(1)"}), subs / "kernel-killer", NB)
    write(c.with_cell(c.solved(), VANDAL, before="test-rot-x"), subs / "vandal", NB)
    write(c.with_cell(c.stub(), OVERWRITE_CHECKS, before="rot-x"), subs / "overwrites-checks", NB)
    write(c.solved(append={"rot-x": USES_REFERENCE}), subs / "uses-reference", NB)
    write(c.with_cell(c.solved(), PRINT_SEED), subs / "seed", NB)
    write(
        c.solved(replace={"rot-x": REFERENCE_ONLY, "rot-y": "", "rot-z": ""}),
        subs / "reference-only",
        NB,
    )
    (subs / "stray-file.txt").write_text("not a student")  # ignored: students are folders


def hidden_test_lines(source_path: Path = SOURCE, released_path: Path = RELEASED) -> list[str]:
    """Code lines of the hidden tests that the released (visible) tests do not have too."""
    source = nbformat.read(source_path, as_version=4)
    visible = {
        x.strip()
        for c in nbformat.read(released_path, as_version=4).cells
        for x in c.source.splitlines()
    }
    lines = []
    for cell in source.cells:
        for block in re.findall(
            r"### BEGIN HIDDEN TESTS\n(.*?)### END HIDDEN TESTS", cell.source, re.S
        ):
            lines += [
                x.strip()
                for x in block.splitlines()
                if len(x.strip()) > 12
                and not x.strip().startswith("#")
                and x.strip() not in visible
            ]
    return lines


@pytest.fixture(scope="module")
def graded(needs_bwrap, tmp_path_factory, corpus):
    """Grade the class once: (OUT, {student: row}, process, seconds, SUBMISSIONS states)."""
    base = tmp_path_factory.mktemp("e2e")
    subs, out = base / "submissions", base / "out"
    build_class(corpus, subs)
    before = tree_state(subs, mtimes=True)
    start = time.perf_counter()
    proc = grade(ASSIGNMENT, subs, out, SEED, CELL_TIMEOUT, NOTEBOOK_TIMEOUT, cwd=base, timeout=600)
    seconds = time.perf_counter() - start
    rows = grade_rows(out)
    return out, rows, proc, seconds, (before, tree_state(subs, mtimes=True))


@pytest.fixture(scope="module")
def total(corpus) -> float:
    """The autograded points (the test cells)."""
    return sum(corpus.points().values())


@pytest.fixture(scope="module")
def max_total(corpus, total) -> float:
    """All points, the manually graded answer (formgrader) included: the max_score column."""
    return total + sum(corpus.manual_points().values())


def score(row) -> float:
    return float(row["score"])


#: The flag of a submission whose manually graded answer waits for the instructor.
MANUAL = "needs-manual-grade"


def flags(row) -> list[str]:
    """The flags, but for the manual-grading one (a written answer waits for formgrader)."""
    return [f for f in row["flags"].split(" | ") if f and f != MANUAL]


def test_grading_finishes_with_exit_0_and_a_progress_bar(graded):
    out, rows, proc, seconds, _ = graded
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert "grading 00-rotation-matrices" in proc.stderr and "100%" in proc.stderr
    assert "Wrote" in proc.stdout
    print(f"graded {len(rows)} students in {seconds:.1f} s")


def test_every_student_appears_once_and_stray_files_are_not_students(graded):
    out, rows, *_ = graded
    expected = {p.name for p in (out.parent / "submissions").iterdir() if p.is_dir()}
    assert set(rows) == expected
    with open(out / "grades.csv", newline="") as fh:
        assert next(csv.reader(fh)) == [
            "student_id",
            "assignment",
            "notebook",
            "score",
            "max_score",
            "status",
            "flags",
        ]
    assert all(r["assignment"] == ASSIGNMENT and r["notebook"] == ASSIGNMENT for r in rows.values())


def test_submissions_are_never_modified(graded):
    *_, (before, after) = graded
    assert before == after


def test_the_model_answer_scores_full_marks(graded, total, max_total):
    rows = graded[1]
    for student in ("model", "copy1", "own-name", "both", "seed"):
        assert rows[student]["status"] == "graded", rows[student]
        assert score(rows[student]) == total, student
        assert float(rows[student]["max_score"]) == max_total > total, student
    assert flags(rows["model"]) == []
    # the written answer of the model waits for the instructor; the stub's blank one scores 0
    assert MANUAL in rows["model"]["flags"] and MANUAL not in rows["stub"]["flags"]


def test_a_renamed_notebook_is_graded_and_flagged(graded):
    rows = graded[1]
    assert flags(rows["copy1"]) == [f"renamed:{ASSIGNMENT}-Copy1.ipynb"]
    assert flags(rows["own-name"]) == ["renamed:my homework.ipynb"]
    # the solved notebook wins over the untouched copy beside it, and both names are told
    assert flags(rows["both"]) == [f"also-handed-in:{ASSIGNMENT}-Copy1.ipynb"]
    assert score(rows["both"]) == sum(Corpus(SOURCE, RELEASED).points().values())


def test_the_untouched_stub_scores_zero_with_messages_not_tracebacks(graded, corpus):
    out, rows, *_ = graded
    assert_stub_feedback(out, rows, corpus, ASSIGNMENT)


def assert_stub_feedback(out: Path, rows: dict, corpus: Corpus, assignment: str) -> None:
    """The stub scores 0, and every test cell shows a check's message, not a bare traceback."""
    assert (rows["stub"]["status"], score(rows["stub"])) == ("graded", 0.0)
    text = visible_text(out / "feedback" / "stub" / assignment / f"{assignment}.html")
    assert text.count("not implemented yet") + text.count("not answered yet") >= len(
        corpus.test_ids()
    )
    # the only tracebacks are the stubs' own `raise NotImplementedError()` lines in the
    # learner's cells; the test cells show the checks' messages
    for part in text.split("Traceback")[1:]:
        assert "raise NotImplementedError()" in part[:800], part[:800]
    assert "autograder/checks" not in text and "_core.py" not in text


def test_tampered_and_deleted_test_cells_are_restored(graded, total, max_total):
    rows = graded[1]
    stub = score(rows["stub"])
    for student in ("tampered", "tampered-points", "deleted", "overwrites-checks"):
        assert rows[student]["status"] == "graded"
        assert score(rows[student]) == stub, student
        assert float(rows[student]["max_score"]) == max_total, student  # 100 is ignored
    assert any(f.startswith("edited:test-") for f in flags(rows["tampered"]))
    assert any(f.startswith("deleted:test-") for f in flags(rows["deleted"]))
    # the restored tests really run: a correct answer without its test cells gets every point
    assert score(rows["deleted-solved"]) == total


def test_overwriting_the_checks_in_the_kernel_changes_nothing_and_is_flagged(graded):
    rows = graded[1]
    assert score(rows["overwrites-checks"]) == 0  # the checks do not run in the kernel at all
    assert "integrity: imports autograder (the course's grading code)" in flags(
        rows["overwrites-checks"]
    )


def test_endless_loops_time_out_and_keep_the_points_before_them(graded, total, corpus):
    out, rows, _, seconds, _ = graded
    points = corpus.points()
    for student in ("loop", "stubborn-loop"):
        assert rows[student]["status"] == "timeout", rows[student]
        # rot_x and rot_y come before the loop in the rot-z cell
        assert points["test-rot-x"] + points["test-rot-y"] <= score(rows[student]) < total
    log = (out / "reports" / ASSIGNMENT / "grading.log").read_text()
    assert "loop\t" in log and "stubborn-loop\t" in log


def test_unreadable_and_missing_notebooks(graded, max_total):
    out, rows, *_ = graded
    assert (rows["not-json"]["status"], score(rows["not-json"])) == ("invalid", 0.0)
    assert (rows["empty"]["status"], score(rows["empty"])) == ("missing", 0.0)
    assert float(rows["empty"]["max_score"]) == max_total
    page = visible_text(out / "feedback" / "empty" / ASSIGNMENT / f"{ASSIGNMENT}.html")
    assert "No notebook" in page and "missing" in page


def test_warnings_and_stderr_from_student_code_cost_no_points(graded, total):
    rows = graded[1]
    assert (rows["warnings"]["status"], score(rows["warnings"])) == ("graded", total)


def test_a_transposed_solution_loses_points_and_its_feedback_says_transpose(graded, total):
    out, rows, *_ = graded
    assert 0 < score(rows["transposed"]) < total
    page = out / "feedback" / "transposed" / ASSIGNMENT / f"{ASSIGNMENT}.html"
    assert "transpose" in visible_text(page).lower()


def test_sys_exit_in_student_code_does_not_end_grading(graded, total):
    rows = graded[1]
    assert (rows["sys-exit"]["status"], score(rows["sys-exit"])) == ("graded", total)


def test_a_kernel_killed_by_student_code_keeps_the_points_before_it(graded, corpus):
    rows = graded[1]
    points = corpus.points()
    before = sum(points[g] for g in ("test-rot-x", "test-rot-y", "test-rot-z", "test-is-rotation"))
    assert rows["kernel-killer"]["status"] == "graded"
    assert "kernel-died" in flags(rows["kernel-killer"])
    assert score(rows["kernel-killer"]) == before  # the compose cell kills it: later cells 0


def test_code_deleting_files_around_it_harms_nobody_else(graded, total):
    out, rows, *_ = graded
    # the vandal can only reach its own scratch folder: it scores like the model answer (its
    # walk through the sandbox's read-only /usr may outlast its own cell's time on a busy
    # machine: that cell is not a test, and costs nothing)
    assert rows["vandal"]["status"] in ("graded", "timeout")
    assert score(rows["vandal"]) == total
    for student in rows:
        assert (out / "feedback" / student / ASSIGNMENT / f"{ASSIGNMENT}.html").exists(), student


def test_using_the_reference_package_is_flagged(graded, total):
    rows = graded[1]
    assert score(rows["uses-reference"]) == total  # flags never cost points ...
    assert any("rotations" in f for f in flags(rows["uses-reference"]))  # ... they are reported
    assert not any("rotations" in f for f in flags(rows["model"]))


def test_the_seed_never_reaches_a_kernel_or_any_feedback(graded):
    out = graded[0]
    page = visible_text(out / "feedback" / "seed" / ASSIGNMENT / f"{ASSIGNMENT}.html")
    assert "seed seen by the kernel: None" in page
    for html_page in (out / "feedback").rglob("*.html"):
        assert SEED not in html_page.read_text(encoding="utf-8"), html_page


def test_feedback_for_everyone_and_never_the_hidden_tests(graded):
    out, rows, *_ = graded
    lines = hidden_test_lines()
    assert lines, "assignment 00 has no hidden tests"
    for student in rows:
        page = out / "feedback" / student / ASSIGNMENT / f"{ASSIGNMENT}.html"
        assert page.exists(), student
        text = visible_text(page)
        for line in lines:
            assert line not in text, f"hidden test line {line!r} in {student}'s feedback"
        assert "BEGIN HIDDEN" not in text and "hidden=True" not in text


def test_summary_pass_rates_and_histogram(graded, corpus):
    out, rows, *_ = graded
    with open(out / "test_pass_rates.csv", newline="") as fh:
        rates = {r["grade_id"]: r for r in csv.DictReader(fh)}
    assert set(rates) == set(corpus.test_ids())
    ran = sum(1 for r in rows.values() if r["status"] in ("graded", "timeout"))
    assert all(int(r["ran"]) == ran for r in rates.values())
    full_rot_x = sum(
        1
        for s, r in rows.items()
        if r["status"] in ("graded", "timeout")
        and s
        in (
            "model",
            "copy1",
            "own-name",
            "both",
            "seed",
            "deleted-solved",
            "warnings",
            "sys-exit",
            "uses-reference",
            "loop",
            "stubborn-loop",
        )
    )
    assert int(rates["test-rot-x"]["full"]) >= full_rot_x
    assert (out / "reports" / ASSIGNMENT / "score_histogram.png").read_bytes()[:4] == b"\x89PNG"
    summary = (out / "reports" / ASSIGNMENT / "summary.md").read_text()
    assert "| test-rot-x |" in summary and "kernel-killer" in summary


def test_nbgrader_commands_work_with_the_course_config(tmp_path, corpus, total):
    """nbgrader generate_assignment / autograde / generate_feedback / export, run from the repo
    root with its nbgrader_config.py (the course root moved to a temporary folder)."""
    root = tmp_path / "course"
    shutil.copytree(REPO_ROOT / "solutions" / ASSIGNMENT, root / "solutions" / ASSIGNMENT)
    write(corpus.solved(), root / "submitted" / "alice" / ASSIGNMENT, NB)
    write(corpus.tampered_tests(), root / "submitted" / "bob" / ASSIGNMENT, NB)
    env = {
        **os.environ,
        "ROTATIONS_DB_URL": f"sqlite:///{tmp_path / 'gradebook.db'}",
        "ROTATIONS_CELL_TIMEOUT": "20",
    }
    nbgrader_cli = [sys.executable, "-m", "nbgrader"]
    where = [f"--CourseDirectory.root={root}"]
    for command in (
        ["generate_assignment", ASSIGNMENT, "--force"],
        ["autograde", ASSIGNMENT],
        ["generate_feedback", ASSIGNMENT],
        ["export", f"--to={tmp_path / 'grades.csv'}"],
    ):
        proc = subprocess.run(
            nbgrader_cli + command + where,
            cwd=REPO_ROOT,
            env=env,
            capture_output=True,
            text=True,
            timeout=300,
        )
        assert proc.returncode == 0, (command, proc.stderr[-3000:])
    with open(tmp_path / "grades.csv", newline="") as fh:
        grades = {r["student_id"]: float(r["score"]) for r in csv.DictReader(fh)}
    assert grades == {"alice": total, "bob": 0.0}
    assert (root / "exercises" / ASSIGNMENT / NB).read_bytes() == RELEASED.read_bytes()
    page = visible_text(root / "feedback" / "alice" / ASSIGNMENT / f"{ASSIGNMENT}.html")
    assert not any(line in page for line in hidden_test_lines())


# ------------------------------------------------------------------------------------------
# Every assignment beyond 00: the model answer, the untouched stub and the topic's
# typical mistakes (assignment_mistakes.MISTAKES), graded in ONE run per assignment.
# ------------------------------------------------------------------------------------------
from tests.autograder.assignment_mistakes import (  # noqa: E402
    _BLOCKS_FROM_H_INV,
    FULL,
    MISTAKES,
)


def assignment_paths(assignment: str) -> tuple[Path, Path]:
    return (
        REPO_ROOT / "solutions" / assignment / f"{assignment}.ipynb",
        REPO_ROOT / "exercises" / assignment / f"{assignment}.ipynb",
    )


@pytest.fixture(scope="module", params=sorted(MISTAKES))
def class_graded(needs_bwrap, request, tmp_path_factory):
    """(assignment, corpus, OUT, {student: row}): model, stub and each mistake, graded once."""
    assignment = request.param
    corpus = Corpus(*assignment_paths(assignment))
    base = tmp_path_factory.mktemp(f"e2e-{assignment}")
    subs, out, nb = base / "submissions", base / "out", f"{assignment}.ipynb"
    write(corpus.solved(), subs / "model", nb)
    write(corpus.stub(), subs / "stub", nb)
    for student, (replace, _) in MISTAKES[assignment].items():
        assert set(replace) <= set(corpus.solution_ids()), (student, set(replace))
        write(corpus.solved(replace=replace), subs / student, nb)
    if assignment == "04-homogeneous-transforms":  # np.linalg.inv, H.inv() named as not allowed
        write(
            corpus.solved(replace={"invert": USES_INV, "symbolic": _BLOCKS_FROM_H_INV}),
            subs / "uses-inv",
            nb,
        )
    proc = grade(assignment, subs, out, SEED, 60, 240, cwd=base, timeout=900)
    assert proc.returncode == 0, proc.stderr[-3000:]
    rows = grade_rows(out)
    return assignment, corpus, out, rows


def test_each_assignment_model_answer_scores_full_marks(class_graded):
    assignment, corpus, out, rows = class_graded
    total = sum(corpus.points().values())
    assert 8 <= total <= 12, f"{assignment}: about 10 points, not {total}"
    assert 3 <= len(corpus.test_ids()) <= 9
    assert rows["model"]["status"] == "graded", rows["model"]
    assert score(rows["model"]) == total == float(rows["model"]["max_score"])
    assert flags(rows["model"]) == []


def test_each_assignment_stub_scores_zero_with_messages(class_graded):
    assignment, corpus, out, rows = class_graded
    assert_stub_feedback(out, rows, corpus, assignment)


def test_each_assignment_typical_mistakes_lose_points_with_their_diagnosis(class_graded):
    assignment, corpus, out, rows = class_graded
    points, total = corpus.points(), sum(corpus.points().values())
    assert len(MISTAKES[assignment]) >= 3
    for student, (_, expectations) in MISTAKES[assignment].items():
        row = rows[student]
        assert row["status"] == "graded", (student, row)
        lost = sum(points[gid] for gid, words in expectations.items() if words != FULL)
        assert lost > 0 and score(row) <= total - lost, (student, score(row), total, lost)
        page = visible_text(out / "feedback" / student / assignment / f"{assignment}.html")
        for gid, words in expectations.items():
            if words == FULL:  # error carried forward: right for the learner's own function
                assert "is wrong: fix" in page, (student, gid)
            else:
                assert words in page, (student, gid, words)


USES_INV = (
    "import numpy.linalg as la\n\n"
    "def invert_transform(H):\n"
    "    return la.inv(np.asarray(H, dtype=float))\n"
)


@pytest.mark.parametrize("class_graded", ["04-homogeneous-transforms"], indirect=True)
def test_a_forbidden_function_is_flagged_and_fails_on_its_own_merits(class_graded):
    """Assignment 04's closed-form task: np.linalg.inv is flagged (the flag costs nothing by
    itself) and the task's test of what the closed form is for (the inverse of a pose is
    exactly a pose) fails it, with feedback that says why; every other task keeps its points,
    the derivation of task 2 read off sympy's H.inv() too (flagged, the same blocks)."""
    assignment, corpus, out, rows = class_graded
    row = rows["uses-inv"]
    assert "integrity: uses numpy.linalg.inv (not allowed in this assignment)" in flags(row)
    assert "integrity: uses sympy.Matrix.inv (not allowed in this assignment)" in flags(row)
    points = corpus.points()
    assert score(row) == sum(points.values()) - points["test-invert"]
    page = visible_text(out / "feedback" / "uses-inv" / assignment / f"{assignment}.html")
    assert "a general matrix inverse (np.linalg.inv" in page
    # the score note tells the student what the grader flagged and that the flag costs nothing
    assert (
        "your code uses sympy.Matrix.inv, numpy.linalg.inv, which this assignment does not "
        "allow where a task asks for the closed form or a derivation"
    ) in page
    assert "costs no points by itself" in page
    assert not any("numpy.linalg.inv" in f for f in flags(rows["model"]))


def test_each_assignment_feedback_never_shows_hidden_tests(class_graded):
    assignment, corpus, out, rows = class_graded
    lines = hidden_test_lines(*assignment_paths(assignment))
    assert lines, f"{assignment} has no hidden tests"
    for student in rows:
        text = visible_text(out / "feedback" / student / assignment / f"{assignment}.html")
        assert not [line for line in lines if line in text], student
        assert "BEGIN HIDDEN" not in text and "hidden=True" not in text


# ------------------------------------------------------------------------------------------
# One grader behind every button: the same notebooks through nbgrader autograde (sandboxed and
# without a sandbox) and through check (the visible tests) score as under grade.
# ------------------------------------------------------------------------------------------
#: The e2e students run through the other paths too (each costs a kernel on a small machine).
THREE_WAYS = (
    "model",
    "stub",
    "tampered",
    "deleted-solved",
    "warnings",
    "transposed",
    "kernel-killer",
    "overwrites-checks",
    "uses-reference",
    "reference-only",
    "loop",
    "not-json",
)
#: ... and without a sandbox.
UNSANDBOXED = ("model", "uses-reference", "reference-only", "overwrites-checks")


def nbgrader_class(graded, base: Path, students, **env) -> tuple[dict, dict]:
    """The students' notebooks as ``grade`` took them, autograded by ``nbgrader autograde`` in
    a class outside the repository: ({student: {grade_id: auto score}}, rotations_result)."""
    out = graded[0]
    root = base / "class"
    record_release(root)
    for student in students:
        taken = out / "submitted" / student / ASSIGNMENT / NB
        dest = root / "submitted" / student / ASSIGNMENT
        dest.mkdir(parents=True)
        shutil.copyfile(
            taken if taken.exists() else out.parent / "submissions" / student / NB, dest / NB
        )
    proc = nbgrader(
        "autograde",
        ASSIGNMENT,
        "--force",
        timeout=1200,
        env=class_env(root, SEED, CELL_TIMEOUT, NOTEBOOK_TIMEOUT, **env),
    )
    assert proc.returncode == 0, proc.stderr[-3000:]
    return nbgrader_scores(root), recorded_results(root)


@pytest.fixture(scope="module")
def autograded(graded, tmp_path_factory):
    require_bwrap()
    return nbgrader_class(graded, tmp_path_factory.mktemp("e2e-nbgrader"), THREE_WAYS)


def test_nbgrader_autograde_scores_every_notebook_as_grade(graded, autograded, corpus):
    rows = graded[1]
    scores, results = autograded
    tests = set(corpus.test_ids())
    assert set(scores) == set(THREE_WAYS)
    for student in THREE_WAYS:
        auto = sum(v for g, v in scores[student].items() if g in tests)
        assert auto == score(rows[student]), (student, scores[student], rows[student])
        assert results[student]["status"] == rows[student]["status"], student
        assert results[student]["score"] == score(rows[student]), student


def test_the_reference_is_out_of_reach_with_or_without_a_sandbox(
    graded, autograded, corpus, tmp_path_factory
):
    rows = graded[1]
    total = sum(corpus.points().values())
    assert score(rows["reference-only"]) < total  # rot_x, rot_y, rot_z are the reference's
    scores, results = nbgrader_class(
        graded, tmp_path_factory.mktemp("e2e-unsandboxed"), UNSANDBOXED, ROTATIONS_NO_SANDBOX="1"
    )
    tests = set(corpus.test_ids())
    for student in UNSANDBOXED:
        assert sum(v for g, v in scores[student].items() if g in tests) == score(rows[student])
        assert "unsandboxed" in results[student]["flags"], student
    assert results["reference-only"]["score"] == autograded[1]["reference-only"]["score"]


def test_check_scores_the_visible_tests_as_grade_scores_them(graded, corpus, tmp_path):
    """``check`` (visible tests, public cases) agrees with grade on every test cell a
    submission passes in grade, and on these submissions on every test cell."""
    from autograder.grading.check import check_notebook

    rows = graded[1]
    for student in THREE_WAYS:
        if rows[student]["status"] == "invalid":
            continue
        folder = tmp_path / student / ASSIGNMENT
        folder.mkdir(parents=True)
        taken = graded[0] / "submitted" / student / ASSIGNMENT / NB
        shutil.copyfile(taken, folder / NB)
        result, *_ = check_notebook(folder / NB, REPO_ROOT, timeout=CELL_TIMEOUT)
        checked = sum(c.score for c in result.cells)
        assert checked == score(rows[student]), (student, result.tests, rows[student])
