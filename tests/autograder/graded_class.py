"""A class graded as an instructor grades one, shared by the grading tests.

Assignment 00 (rotation matrices) is the assignment the grading tests hand in, as a
``grading_corpus.Corpus`` of its source and release.  A class is graded by
``python -m autograder grade`` over a folder of submissions (:func:`grade`, :func:`grade_rows`)
or by nbgrader's own commands in a class folder (:func:`record_release`, :func:`nbgrader`,
:func:`nbgrader_scores`, :func:`recorded_results`).
"""

from __future__ import annotations

import csv
import hashlib
import json
import os
import sqlite3
import subprocess
import sys
from pathlib import Path

from tests.autograder.grading_corpus import Corpus
from tests.support import ROOT

ASSIGNMENT = "00-rotation-matrices"
NB = f"{ASSIGNMENT}.ipynb"
SOURCE = ROOT / "solutions" / ASSIGNMENT / NB
RELEASED = ROOT / "exercises" / ASSIGNMENT / NB
NBGRADER = Path(sys.executable).with_name("nbgrader")


def corpus() -> Corpus:
    """Submissions of assignment 00, built from its source and release."""
    return Corpus(SOURCE, RELEASED)


def grade(
    assignment: str,
    subs: Path,
    out: Path,
    seed: str,
    cell_timeout: float,
    notebook_timeout: float,
    *more: str,
    cwd: Path,
    timeout: float = 1200,
    env: dict | None = None,
) -> subprocess.CompletedProcess:
    """``python -m autograder grade`` (sandboxed, 2 jobs, the private ``seed``) of the
    submissions in ``subs`` into ``out``, run from ``cwd``; ``more`` are further options."""
    return subprocess.run(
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
            "--seed",
            seed,
            "--timeout",
            str(cell_timeout),
            "--notebook-timeout",
            str(notebook_timeout),
            *more,
        ],
        capture_output=True,
        text=True,
        timeout=timeout,
        cwd=cwd,
        env=env,
    )


def grade_rows(out: Path) -> dict[str, dict]:
    """The rows of ``out/grades.csv`` by student."""
    with open(out / "grades.csv", newline="", encoding="utf-8") as fh:
        return {r["student_id"]: r for r in csv.DictReader(fh)}


def tree_state(folder: Path, mtimes: bool = False) -> dict:
    """Each file under ``folder``: its sha256 (and its mtime in ns, with ``mtimes``)."""

    def state(p: Path):
        digest = hashlib.sha256(p.read_bytes()).hexdigest()
        return (digest, p.stat().st_mtime_ns) if mtimes else digest

    return {
        p.relative_to(folder).as_posix(): state(p) for p in sorted(folder.rglob("*")) if p.is_file()
    }


def record_release(root: Path, assignment: str = ASSIGNMENT) -> None:
    """The class folder ``root`` with the assignment in its gradebook, as nbgrader's
    ``generate_assignment`` records it."""
    from autograder.grading.gradebook import ClassGradebook

    with ClassGradebook(root) as book:
        book.record_assignment(assignment, ROOT / "solutions" / assignment)


def class_env(
    root: Path, seed: str, cell_timeout: float, notebook_timeout: float, **more: str
) -> dict:
    """The environment of an nbgrader command on the class folder ``root`` (its own gradebook
    there, the private ``seed``, the timeouts); ``more`` adds or replaces variables."""
    env = dict(
        os.environ,
        ROTATIONS_CLASS=str(root),
        ROTATIONS_HIDDEN_SEED=seed,
        ROTATIONS_CELL_TIMEOUT=str(cell_timeout),
        ROTATIONS_NOTEBOOK_TIMEOUT=str(notebook_timeout),
        MPLCONFIGDIR=str(ROOT / ".venv" / "mplconfig"),
    )
    env.pop("ROTATIONS_DB_URL", None)
    env.update(more)
    return env


def nbgrader(*args: str, env: dict, timeout: float = 1500) -> subprocess.CompletedProcess:
    """An ``nbgrader`` command run from the repository (its ``nbgrader_config.py``)."""
    return subprocess.run(
        [str(NBGRADER), *args], cwd=ROOT, env=env, capture_output=True, text=True, timeout=timeout
    )


def nbgrader_scores(root: Path, assignment: str = ASSIGNMENT) -> dict[str, dict[str, float]]:
    """grade_id -> auto score of each student's notebook, as nbgrader's gradebook holds it."""
    from nbgrader.api import Gradebook

    with Gradebook(f"sqlite:///{root / 'gradebook.db'}") as gb:
        return {
            sub.student.id: {g.name: g.auto_score for g in sub.notebooks[0].grades}
            for sub in gb.assignment_submissions(assignment)
        }


def recorded_results(root: Path) -> dict[str, dict]:
    """The grader's own record of each student in the class gradebook (``rotations_result``)."""
    con = sqlite3.connect(root / "gradebook.db")
    try:
        rows = con.execute("SELECT student_id, status, score, flags FROM rotations_result")
        return {s: dict(status=st, score=sc, flags=json.loads(f)) for s, st, sc, f in rows}
    finally:
        con.close()
