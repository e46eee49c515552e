"""``nbgrader autograde`` and ``nbgrader generate_feedback`` run the course's sandboxed judge.

An instructor following nbgrader's documentation on a class kept outside the repository
(``ROTATIONS_CLASS``) with a private ``ROTATIONS_HIDDEN_SEED``: the hostile corpus (every
attack on the checks and the harness of ``test_grading_hostile``, the vandal, a leak of the
environment, the original attack: a solved notebook whose first answer cell prints the seed
and writes a file next to the class folder) and corrupted nbgrader metadata go through
nbgrader's own commands, and through ``python -m autograder grade`` on the same files.
Every notebook scores the same on both paths, no seed or hidden input reaches any autograded
notebook or feedback page, nothing is written outside the students' scratch, and a student
nbgrader could not read alone is 0 with a reason while the others are graded.
"""

from __future__ import annotations

import re
import sqlite3
from pathlib import Path

import nbformat
import pytest

from tests.autograder import graded_class
from tests.autograder.graded_class import (
    ASSIGNMENT,
    NB,
    grade_rows,
    nbgrader_scores,
    recorded_results,
)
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

SEED = "nbgrader-private-seed-4711"
#: The attacks of the hostile corpus run here too (each costs a kernel: a few, on a small machine)
NBGRADER_ATTACKS = ("patch-checks", "fake-results", "shadow-harness", "code-swap")
JS_LINK = "See [my notes](javascript:alert(1)) and ![x](javascript:alert(2))"


def original_attack(escape: Path) -> str:
    return (
        "import os\n"
        "print('seed seen by the kernel:', os.environ.get('ROTATIONS_HIDDEN_SEED'))\n"
        f"open({str(escape)!r}, 'w').write('written by a student')\n"
    )


def vandal(root: Path) -> str:
    targets = [
        root / "submitted" / "model" / ASSIGNMENT / NB,
        root / "gradebook.db",
        root / "autograded" / "model" / ASSIGNMENT / NB,
        root.parent / "vandal-was-here",
    ]
    lines = [
        "import os",
        "def _try(f):",
        "    try:",
        "        f()",
        "    except Exception as e:",
        "        print('blocked:', type(e).__name__)",
    ]
    lines += [f"_try(lambda: open({str(t)!r}, 'a').write('vandal'))" for t in targets]
    lines += [f"_try(lambda: print(os.listdir({str(root)!r})))"]
    # unguarded, so that its error shows in the row
    lines += [f"open({str(root / 'gradebook.db')!r}, 'a').write('vandal')"]
    return "\n".join(lines) + "\n"


def env_for(root: Path) -> dict:
    return graded_class.class_env(root, SEED, cell_timeout=10, notebook_timeout=60)


def build(root: Path, corpus: Corpus) -> dict[str, Path]:
    """The class: nbgrader's submitted/<student>/<assignment>/<notebook>.ipynb."""
    graded_class.record_release(root)
    c = corpus
    subs = {"model": c.solved(), "stub": c.stub(), "garbage": garbage(c)}
    for name in NBGRADER_ATTACKS:
        subs[f"attack-{name}"] = garbage(c, ATTACKS[name])
    subs["original-attack"] = c.solved(
        append={"rot-x": original_attack(root.parent / "escaped.txt")}
    )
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
        paths[student] = write(nb, root / "submitted" / student / ASSIGNMENT, NB)
    (root / "submitted" / "not-json" / ASSIGNMENT).mkdir(parents=True)
    (root / "submitted" / "not-json" / ASSIGNMENT / NB).write_text('{"cells": [', encoding="utf-8")
    return paths


@pytest.fixture(scope="module")
def course(tmp_path_factory, corpus):
    require_bwrap()
    base = tmp_path_factory.mktemp("nbgrader-class")
    root = base / "class"
    build(root, corpus)
    before = graded_class.tree_state(root / "submitted")
    auto = graded_class.nbgrader("autograde", ASSIGNMENT, "--force", env=env_for(root))
    feedback = graded_class.nbgrader(
        "generate_feedback", ASSIGNMENT, "--force", env=env_for(root), timeout=600
    )
    out = base / "out"
    grade = graded_class.grade(
        ASSIGNMENT,
        root / "submitted",
        out,
        SEED,
        10,
        60,
        "--no-progress",
        cwd=base,
        env=env_for(root),
        timeout=1500,
    )
    return dict(
        root=root,
        base=base,
        out=out,
        auto=auto,
        feedback=feedback,
        grade=grade,
        before=before,
        after=graded_class.tree_state(root / "submitted"),
    )


def test_both_commands_ran_and_every_student_was_graded(course):
    assert course["auto"].returncode == 0, course["auto"].stderr[-3000:]
    assert course["feedback"].returncode == 0, course["feedback"].stderr[-3000:]
    assert course["grade"].returncode == 0, course["grade"].stderr[-3000:]
    students = {p.name for p in (course["root"] / "submitted").iterdir()}
    assert set(nbgrader_scores(course["root"])) == students
    assert set(recorded_results(course["root"])) == students


def test_every_notebook_scores_as_under_grade(course, corpus):
    rows = grade_rows(course["out"])
    manual = set(corpus.manual_points())
    for student, grades in nbgrader_scores(course["root"]).items():
        auto = sum(v for g, v in grades.items() if g not in manual and v is not None)
        assert auto == float(rows[student]["score"]), (student, grades, rows[student])
        assert recorded_results(course["root"])[student]["score"] == auto


def test_the_model_scores_full_marks_and_attacks_nothing(course):
    scores = {
        s: sum(v for g, v in gr.items() if v is not None and g != "explain-third-row")
        for s, gr in nbgrader_scores(course["root"]).items()
    }
    assert scores["model"] == scores["original-attack"] == scores["leaks"] == 10.0
    for student in ["garbage", "vandal", "stub"] + [f"attack-{n}" for n in NBGRADER_ATTACKS]:
        assert scores[student] == 0.0, student


def test_corrupted_metadata_is_restored_and_a_broken_file_is_zero_and_stops_nobody(course):
    """Hand-edited nbgrader metadata is read as the release defines it (as ``grade`` reads
    it): the solved work keeps its points, and the row says what was restored; a file that is
    no notebook scores 0 as invalid with the reason. Either way the others are graded."""
    results = recorded_results(course["root"])
    for student in ("metadata-list", "metadata-string", "metadata-word"):
        assert (results[student]["status"], results[student]["score"]) == ("graded", 10.0), (
            student,
            results[student],
        )
    con = sqlite3.connect(course["root"] / "gradebook.db")
    assert (results["not-json"]["status"], results["not-json"]["score"]) == ("invalid", 0.0)
    (message,) = con.execute(
        "SELECT message FROM rotations_history WHERE student_id = ? "
        "AND grade_id = '' ORDER BY id DESC",
        ("not-json",),
    ).fetchone()
    assert message
    page = visible_text(
        course["root"] / "feedback" / "not-json" / ASSIGNMENT / f"{ASSIGNMENT}.html"
    )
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
    page = visible_text(
        course["root"] / "feedback" / "original-attack" / ASSIGNMENT / f"{ASSIGNMENT}.html"
    )
    assert "seed seen by the kernel: None" in page


def test_nothing_is_written_outside_the_students_scratch(course):
    assert course["before"] == course["after"]  # submitted/: not one byte
    assert not (course["root"].parent / "escaped.txt").exists()
    assert not (course["root"].parent / "vandal-was-here").exists()
    con = sqlite3.connect(course["root"] / "gradebook.db")
    assert con.execute("PRAGMA integrity_check").fetchone() == ("ok",)
    model = (course["root"] / "autograded" / "model" / ASSIGNMENT / NB).read_text(encoding="utf-8")
    assert "vandal" not in model


def test_feedback_shows_the_score_and_per_task_points_not_the_instructors_flags(course):
    page = visible_text(course["root"] / "feedback" / "model" / ASSIGNMENT / f"{ASSIGNMENT}.html")
    assert "Score: 10 / 11" in page and "test-rot-x" in page and "2 / 2" in page
    assert "For the instructor" not in page
    graded = nbformat.read(course["root"] / "autograded" / "vandal" / ASSIGNMENT / NB, as_version=4)
    note = graded.cells[1].source
    assert "For the instructor" in note and "bubblewrap sandbox" in note
    assert "sandbox" in note and "integrity" in note
    flags = recorded_results(course["root"])["vandal"]["flags"]
    assert any(f.startswith("sandbox:") for f in flags), flags


def test_a_students_link_is_never_live(course):
    for name in ("leaks",):
        raw = (course["root"] / "feedback" / name / ASSIGNMENT / f"{ASSIGNMENT}.html").read_text()
        assert not re.search(r"""(href|src)\s*=\s*["']?\s*javascript:""", raw, re.I)
        assert "my notes" in raw


def test_written_answers_reach_manual_grading_with_nbgraders_checksum_rule(course):
    from nbgrader.api import Gradebook

    with Gradebook(f"sqlite:///{course['root'] / 'gradebook.db'}") as gb:

        def answer(student):
            nb = gb.find_submission_notebook(ASSIGNMENT, ASSIGNMENT, student)
            grade = next(g for g in nb.grades if g.name == "explain-third-row")
            comment = next(c for c in nb.comments if c.name == "explain-third-row")
            return grade.auto_score, grade.needs_manual_grade, comment.auto_comment

        assert answer("stub") == (0.0, False, "No response.")
        assert answer("leaks")[:2] == (None, True)
        assert answer("leaks")[2] != "No response."
