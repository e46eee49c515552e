"""Synthetic grading results of assignment 00 (rotation matrices), as the grading pipeline
hands them to the gradebook.

``executed`` notebooks are built from assignment 00's source and release with nbformat (the model
answer or the untouched stub, test cells carrying a judge's message as output); no kernel runs.
Also runnable as a script: one grader process recording a class into a gradebook
(``python synthetic_results.py COURSE DB KEY STUDENT...``, with the repository root on
``PYTHONPATH``), used by the kill -9, resume and
two-writer tests.  It prints ``recorded <student>`` after each committed student.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import nbformat

from autograder.grading.results import CellResult, NotebookResult
from tests.autograder.graded_class import ASSIGNMENT, SOURCE, corpus
from tests.autograder.grading_corpus import Corpus, is_test_cell, nbgrader_meta
from tests.support import ROOT

__all__ = [
    "ANSWER_ID",
    "ASSIGNMENT",
    "ROOT",
    "SOURCE",
    "SOURCE_FOLDER",
    "corpus",
    "points",
    "result",
]

SOURCE_FOLDER = SOURCE.parent
ANSWER_ID = "explain-third-row"


def points(c: Corpus) -> dict[str, float]:
    return c.points()


def result(
    c: Corpus,
    student: str,
    fraction: float | dict[str, float] = 1.0,
    status: str = "graded",
    flags: list[str] | None = None,
    answer: str | None = None,
) -> NotebookResult:
    """One student's notebook of assignment 00 as graded: each test cell scores ``fraction`` of its
    points (or ``fraction[grade_id]`` points).  ``fraction=0`` is the untouched stub, anything
    else the model answer (solution cells written).  ``answer`` replaces the
    written answer of Task 6 (b)."""
    pts = c.points()
    scores = {
        gid: (fraction.get(gid, 0.0) if isinstance(fraction, dict) else fraction * p)
        for gid, p in pts.items()
    }
    if status == "missing":
        return NotebookResult(
            student,
            ASSIGNMENT,
            ASSIGNMENT,
            "missing",
            0.0,
            sum(pts.values()) + 1,
            list(flags or []),
            [],
            None,
        )
    nb = c.stub() if fraction == 0.0 else c.solved()
    cells = []
    for cell in nb.cells:
        gid = nbgrader_meta(cell).get("grade_id")
        if gid == ANSWER_ID and answer is not None:
            cell.source = answer
        if is_test_cell(cell):
            ok = scores[gid] >= pts[gid]
            message = (
                f"{gid}: all cases passed"
                if ok
                else f"{gid}: wrong on the first case (input 0.5): expected ..., got ..."
            )
            cell.outputs = [nbformat.v4.new_output("stream", name="stdout", text=message + "\n")]
            cells.append(CellResult(gid, pts[gid], scores[gid], message))
    total = sum(x.score for x in cells)
    return NotebookResult(
        student,
        ASSIGNMENT,
        ASSIGNMENT,
        status,
        total,
        sum(pts.values()) + 1,
        list(flags or []),
        cells,
        nb,
    )


def main(argv: list[str]) -> int:
    """COURSE DB KEY STUDENT... : record each student (model answer, or the stub for names
    starting with "stub") in one run, resuming an unfinished run of the same KEY."""
    from autograder.grading.gradebook import ClassGradebook

    course, db, key, *students = argv
    pause = float(__import__("os").environ.get("SYNTHETIC_PAUSE", "0"))
    c = corpus()
    book = ClassGradebook(Path(course), db)
    book.record_assignment(ASSIGNMENT, SOURCE_FOLDER)
    run = book.begin_run(ASSIGNMENT, key)
    print(f"run {run.id} resumed={run.resumed} already={len(run.recorded)}", flush=True)
    for student in students:
        if student in run.recorded:
            continue
        res = result(c, student, 0.0 if student.startswith("stub") else 1.0)
        start = time.perf_counter()
        book.record_student(run, [res])
        print(f"recorded {student} {time.perf_counter() - start:.4f}", flush=True)
        if pause:
            time.sleep(pause)
    book.finish_run(run)
    print("finished", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
