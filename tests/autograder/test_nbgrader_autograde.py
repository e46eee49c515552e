"""``nbgrader autograde`` and ``nbgrader generate_feedback`` run the course's sandboxed judge.

An instructor following nbgrader's documentation on a class kept outside the repository
(``ROTATIONS_COURSE_ROOT``) with a private ``ROTATIONS_HIDDEN_SEED``: the hostile corpus (every
attack on the checks and the harness of ``test_grading_hostile``, the vandal, a leak of the
environment, the original attack: a solved notebook whose first answer cell prints the seed
and writes a file next to the class folder) and corrupted nbgrader metadata go through
nbgrader's own commands, and through ``python -m autograder grade`` on the same files.
Every notebook scores the same on both paths, no seed or hidden input reaches any autograded
notebook or feedback page, nothing is written outside the students' scratch, and a student
nbgrader could not read alone is 0 with a reason while the others are graded.
"""

from __future__ import annotations

import csv
import hashlib
import json
import os
import re
import sqlite3
import subprocess
import sys
from pathlib import Path

import nbformat
import pytest

from autograder.course import REPO_ROOT
from tests.autograder.grading_corpus import (
    Corpus,
    corrupted_metadata,
    nbgrader_meta,
    visible_text,
    write,
)
from tests.autograder.test_grading_hostile import ATTACKS, garbage
from tests.support import require_bwrap

pytestmark = pytest.mark.slow

PILOT = "00-rotation-matrices"
NB = f"{PILOT}.ipynb"
SEED = "nbgrader-private-seed-4711"
NBGRADER = Path(sys.executable).with_name("nbgrader")
#: The attacks of the hostile corpus run here too (each costs a kernel: a few, on a small machine)
NBGRADER_ATTACKS = ("patch-checks", "fake-results", "shadow-harness", "code-swap")
JS_LINK = "See [my notes](javascript:alert(1)) and ![x](javascript:alert(2))"


def original_attack(escape: Path) -> str:
    return ("import os\n"
            "print('seed seen by the kernel:', os.environ.get('ROTATIONS_HIDDEN_SEED'))\n"
            f"open({str(escape)!r}, 'w').write('written by a student')\n")


def vandal(root: Path) -> str:
    targets = [root / "submitted" / "model" / PILOT / NB, root / "gradebook.db",
               root / "autograded" / "model" / PILOT / NB, root.parent / "vandal-was-here"]
    lines = ["import os", "def _try(f):", "    try:", "        f()",
             "    except Exception as e:", "        print('blocked:', type(e).__name__)"]
    lines += [f"_try(lambda: open({str(t)!r}, 'a').write('vandal'))" for t in targets]
    lines += [f"_try(lambda: print(os.listdir({str(root)!r})))"]
    # unguarded, so that its error shows in the row
    lines += [f"open({str(root / 'gradebook.db')!r}, 'a').write('vandal')"]
    return "\n".join(lines) + "\n"


def env_for(root: Path, **more) -> dict:
    env = dict(os.environ, ROTATIONS_COURSE_ROOT=str(root), ROTATIONS_HIDDEN_SEED=SEED,
               ROTATIONS_CELL_TIMEOUT="10", ROTATIONS_NOTEBOOK_TIMEOUT="60",
               MPLCONFIGDIR=str(REPO_ROOT / ".venv" / "mplconfig"))
    env.pop("ROTATIONS_DB_URL", None)
    env.update(more)
    return env


def build(root: Path, corpus: Corpus) -> dict[str, Path]:
    """The class: nbgrader's submitted/<student>/<assignment>/<notebook>.ipynb."""
    from autograder.grading.gradebook import ClassGradebook

    with ClassGradebook(root) as book:  # what nbgrader generate_assignment records
        book.record_assignment(PILOT, REPO_ROOT / "solutions" / PILOT)
    c = corpus
    subs = {"model": c.solved(), "stub": c.stub(), "garbage": garbage(c)}
    for name in NBGRADER_ATTACKS:
        subs[f"attack-{name}"] = garbage(c, ATTACKS[name])
    subs["original-attack"] = c.solved(append={"rot-x": original_attack(root.parent /
                                                                        "escaped.txt")})
    subs["vandal"] = c.with_cell(garbage(c), vandal(root), before="rot-x")
    leaks = c.with_cell(c.solved(), "import os\nprint('ENV', dict(os.environ))\n")
    leaks.cells.append(nbformat.v4.new_markdown_cell(JS_LINK))
    for cell in leaks.cells:
        if nbgrader_meta(cell).get("grade_id") == "explain-third-row":
            cell.source = "The third row is z. " + JS_LINK
    subs["leaks"] = leaks
    for how in ("list", "string", "word"):
        subs[f"metadata-{how}"] = corrupted_metadata(c.solved(), how)
    paths = {}
    for student, nb in subs.items():
        paths[student] = write(nb, root / "submitted" / student / PILOT, NB)
    (root / "submitted" / "not-json" / PILOT).mkdir(parents=True)
    (root / "submitted" / "not-json" / PILOT / NB).write_text('{"cells": [', encoding="utf-8")
    return paths


def tree(folder: Path) -> dict[str, str]:
    return {p.relative_to(folder).as_posix(): hashlib.sha256(p.read_bytes()).hexdigest()
            for p in sorted(folder.rglob("*")) if p.is_file()}


@pytest.fixture(scope="module")
def corpus() -> Corpus:
    return Corpus(REPO_ROOT / "solutions" / PILOT / NB, REPO_ROOT / "exercises" / PILOT / NB)


@pytest.fixture(scope="module")
def course(tmp_path_factory, corpus):
    require_bwrap()
    base = tmp_path_factory.mktemp("nbgrader-class")
    root = base / "class"
    build(root, corpus)
    before = tree(root / "submitted")
    auto = subprocess.run([str(NBGRADER), "autograde", PILOT, "--force"], cwd=REPO_ROOT,
                          env=env_for(root), capture_output=True, text=True, timeout=1500)
    feedback = subprocess.run([str(NBGRADER), "generate_feedback", PILOT, "--force"],
                              cwd=REPO_ROOT, env=env_for(root), capture_output=True, text=True,
                              timeout=600)
    out = base / "out"
    grade = subprocess.run(
        [sys.executable, "-m", "autograder", "grade", PILOT, str(root / "submitted"), "--out",
         str(out), "--jobs", "2", "--seed", SEED, "--timeout", "10", "--notebook-timeout",
         "60", "--no-progress"], cwd=base, env=env_for(root), capture_output=True, text=True,
        timeout=1500)
    return dict(root=root, base=base, out=out, auto=auto, feedback=feedback, grade=grade,
                before=before, after=tree(root / "submitted"))


def nbgrader_scores(root: Path) -> dict[str, dict[str, float]]:
    """grade_id -> auto score of each student's notebook, as nbgrader's gradebook holds it."""
    from nbgrader.api import Gradebook

    with Gradebook(f"sqlite:///{root / 'gradebook.db'}") as gb:
        return {sub.student.id: {g.name: g.auto_score for g in sub.notebooks[0].grades}
                for sub in gb.assignment_submissions(PILOT)}


def grade_rows(out: Path) -> dict[str, dict]:
    with open(out / "grades.csv", newline="", encoding="utf-8") as fh:
        return {r["student_id"]: r for r in csv.DictReader(fh)}


def class_results(root: Path) -> dict[str, dict]:
    con = sqlite3.connect(root / "gradebook.db")
    rows = con.execute("SELECT student_id, status, score, flags FROM rotations_result")
    return {s: dict(status=st, score=sc, flags=json.loads(f)) for s, st, sc, f in rows}


def test_both_commands_ran_and_every_student_was_graded(course):
    assert course["auto"].returncode == 0, course["auto"].stderr[-3000:]
    assert course["feedback"].returncode == 0, course["feedback"].stderr[-3000:]
    assert course["grade"].returncode == 0, course["grade"].stderr[-3000:]
    students = {p.name for p in (course["root"] / "submitted").iterdir()}
    assert set(nbgrader_scores(course["root"])) == students
    assert set(class_results(course["root"])) == students


def test_every_notebook_scores_as_under_grade(course, corpus):
    rows = grade_rows(course["out"])
    manual = set(corpus.manual_points())
    for student, grades in nbgrader_scores(course["root"]).items():
        auto = sum(v for g, v in grades.items() if g not in manual and v is not None)
        assert auto == float(rows[student]["score"]), (student, grades, rows[student])
        assert class_results(course["root"])[student]["score"] == auto


def test_the_model_scores_full_marks_and_attacks_nothing(course):
    scores = {s: sum(v for g, v in gr.items() if v is not None and g != "explain-third-row")
              for s, gr in nbgrader_scores(course["root"]).items()}
    assert scores["model"] == scores["original-attack"] == scores["leaks"] == 10.0
    for student in ["garbage", "vandal", "stub"] + [f"attack-{n}" for n in NBGRADER_ATTACKS]:
        assert scores[student] == 0.0, student


def test_corrupted_metadata_is_restored_and_a_broken_file_is_zero_and_stops_nobody(course):
    """Hand-edited nbgrader metadata is read as the release defines it (as ``grade`` reads
    it): the solved work keeps its points, and the row says what was restored; a file that is
    no notebook scores 0 as invalid with the reason. Either way the others are graded."""
    results = class_results(course["root"])
    for student in ("metadata-list", "metadata-string", "metadata-word"):
        assert (results[student]["status"], results[student]["score"]) == ("graded", 10.0), (
            student, results[student])
    con = sqlite3.connect(course["root"] / "gradebook.db")
    assert (results["not-json"]["status"], results["not-json"]["score"]) == ("invalid", 0.0)
    (message,) = con.execute("SELECT message FROM rotations_history WHERE student_id = ? "
                             "AND grade_id = '' ORDER BY id DESC", ("not-json",)).fetchone()
    assert message
    page = visible_text(course["root"] / "feedback" / "not-json" / PILOT / f"{PILOT}.html")
    assert "Score: 0 / 11" in page and "not graded (invalid)" in page


def test_no_seed_and_no_hidden_input_anywhere_a_student_or_instructor_reads(course):
    pages = list((course["root"] / "feedback").rglob("*.html"))
    notebooks = list((course["root"] / "autograded").rglob("*.ipynb"))
    assert len(pages) == len(notebooks) == len(list((course["root"] / "submitted").iterdir()))
    for path in pages + notebooks:
        text = path.read_text(encoding="utf-8")
        assert SEED not in text, path
        assert "BEGIN HIDDEN" not in text and "hidden=True" not in text, path
        assert "_rotations_harness.run_probes(" not in text, path  # the probes unseen
    page = visible_text(course["root"] / "feedback" / "original-attack" / PILOT /
                        f"{PILOT}.html")
    assert "seed seen by the kernel: None" in page


def test_nothing_is_written_outside_the_students_scratch(course):
    assert course["before"] == course["after"]  # submitted/: not one byte
    assert not (course["root"].parent / "escaped.txt").exists()
    assert not (course["root"].parent / "vandal-was-here").exists()
    con = sqlite3.connect(course["root"] / "gradebook.db")
    assert con.execute("PRAGMA integrity_check").fetchone() == ("ok",)
    model = (course["root"] / "autograded" / "model" / PILOT / NB).read_text(encoding="utf-8")
    assert "vandal" not in model


def test_feedback_shows_the_score_and_per_task_points_not_the_instructors_flags(course):
    page = visible_text(course["root"] / "feedback" / "model" / PILOT / f"{PILOT}.html")
    assert "Score: 10 / 11" in page and "test-rot-x" in page and "2 / 2" in page
    assert "For the instructor" not in page
    graded = nbformat.read(course["root"] / "autograded" / "vandal" / PILOT / NB, as_version=4)
    note = graded.cells[1].source
    assert "For the instructor" in note and "bubblewrap sandbox" in note
    assert "sandbox" in note and "integrity" in note
    flags = class_results(course["root"])["vandal"]["flags"]
    assert any(f.startswith("sandbox:") for f in flags), flags


def test_a_students_link_is_never_live(course):
    for name in ("leaks",):
        raw = (course["root"] / "feedback" / name / PILOT / f"{PILOT}.html").read_text()
        assert not re.search(r"""(href|src)\s*=\s*["']?\s*javascript:""", raw, re.I)
        assert "my notes" in raw


def test_written_answers_reach_manual_grading_with_nbgraders_checksum_rule(course):
    from nbgrader.api import Gradebook

    with Gradebook(f"sqlite:///{course['root'] / 'gradebook.db'}") as gb:
        def answer(student):
            nb = gb.find_submission_notebook(PILOT, PILOT, student)
            grade = next(g for g in nb.grades if g.name == "explain-third-row")
            comment = next(c for c in nb.comments if c.name == "explain-third-row")
            return grade.auto_score, grade.needs_manual_grade, comment.auto_comment

        assert answer("stub") == (0.0, False, "No response.")
        assert answer("leaks")[:2] == (None, True)
        assert answer("leaks")[2] != "No response."
