"""What recording one student writes into the class gradebook, inside the transaction (and
under the student's lock) that :class:`.gradebook.ClassGradebook` holds: nbgrader's submission
and scores (by :mod:`.gradebook_nbgrader`'s rules), the latest result, the history rows and the
run's note that the student is recorded (the tables of :mod:`.gradebook_db`).
"""

from __future__ import annotations

import datetime
import json
from pathlib import Path

from nbgrader import api as nbapi
from sqlalchemy.orm import Session

from .gradebook_db import HISTORY, RESULTS, RUN_STUDENTS, GradebookError, Run, utcnow
from .gradebook_nbgrader import (
    complete_submission,
    ensure_student,
    write_notebook_files,
    write_scores,
)
from .results import NotebookResult

__all__ = ["write_student", "write_verdict"]


def write_student(
    s: Session,
    course_root: Path,
    run: Run,
    student: str,
    results: list[NotebookResult],
    timestamp: datetime.datetime,
    submitted: dict[str, Path],
) -> None:
    """Write one student's results of ``run`` (one per notebook) and their graded notebooks
    under ``course_root`` (:meth:`.ClassGradebook.record_student`)."""
    now = utcnow()
    asg = s.query(nbapi.Assignment).filter_by(name=run.assignment).one_or_none()
    if asg is None:
        raise GradebookError(
            f"assignment {run.assignment} is not in the gradebook: call "
            "record_assignment(assignment, solutions/<assignment>) first"
        )
    known = {n.name for n in asg.notebooks}
    for r in results:
        if r.notebook not in known:
            raise GradebookError(
                f"{student}: notebook {r.notebook} is not part of {run.assignment} "
                f"(its notebooks: {', '.join(sorted(known))})"
            )
    # the files under the student's lock, so that they and the rows are of one writer
    write_notebook_files(course_root, run, student, results, submitted, timestamp)
    ensure_student(s, student)
    handed_in = [r for r in results if r.status != "missing"]
    sub = (
        s.query(nbapi.SubmittedAssignment)
        .filter_by(assignment_id=asg.id, student_id=student)
        .one_or_none()
    )
    if handed_in:
        if sub is None:
            sub = nbapi.SubmittedAssignment(assignment=asg, student_id=student)
            s.add(sub)
        sub.timestamp = timestamp
        complete_submission(s, sub)
    for r in results:
        nb = next((n for n in asg.notebooks if n.name == r.notebook), None)
        if nb is None:
            raise GradebookError(
                f"{student}: notebook {r.notebook} is not part of {run.assignment} "
                f"(its notebooks: {', '.join(sorted(n.name for n in asg.notebooks))})"
            )
        keep_previous = r.status == "missing" and sub is not None
        cell_rows = [] if r.status == "missing" else write_scores(s, sub, nb, r)
        flags = list(r.flags) + (
            ["missing-in-this-run:previous-submission-kept"] if keep_previous else []
        )
        rows = [
            dict(
                grade_id="",
                status=r.status,
                auto_score=float(r.score),
                max_score=float(r.max_score),
                message="",
                flags=json.dumps(flags),
            )
        ]
        rows += cell_rows
        _write_rows(
            s,
            run,
            student,
            run.assignment,
            r,
            rows,
            now,
            replace_result=not keep_previous,
            score=None if r.status == "missing" else float(r.score),
        )
    _mark_recorded(s, run, student, now)


def write_verdict(s: Session, run: Run, r: NotebookResult, now: datetime.datetime) -> None:
    """Write the judge's verdict on one notebook graded by ``nbgrader autograde``, recorded at
    ``now`` (:meth:`.ClassGradebook.record_verdict`)."""
    rows = [
        dict(
            grade_id="",
            status=r.status,
            auto_score=float(r.score),
            max_score=float(r.max_score),
            message=r.detail,
            flags=json.dumps(r.flags),
        )
    ]
    rows += [
        dict(
            grade_id=c.grade_id,
            status=r.status,
            auto_score=float(c.score),
            max_score=float(c.points),
            message=c.message,
            flags=None,
        )
        for c in r.cells
    ]
    _write_rows(s, run, r.student_id, r.assignment, r, rows, now, score=float(r.score))
    _mark_recorded(s, run, r.student_id, now)


def _write_rows(
    s: Session,
    run: Run,
    student: str,
    assignment: str,
    r: NotebookResult,
    rows: list[dict],
    now: datetime.datetime,
    *,
    score: float | None,
    replace_result: bool = True,
) -> None:
    """Replace the latest result of ``student``'s notebook ``r`` by ``r`` (with ``score``)
    unless not ``replace_result``, and add ``rows`` (the notebook's, then its cells') to the
    history of ``run``."""
    if replace_result:
        s.execute(
            RESULTS.delete().where(
                RESULTS.c.student_id == student,
                RESULTS.c.assignment == assignment,
                RESULTS.c.notebook == r.notebook,
            )
        )
        s.execute(
            RESULTS.insert().values(
                student_id=student,
                assignment=assignment,
                notebook=r.notebook,
                run_id=run.id,
                status=r.status,
                score=score,
                max_score=float(r.max_score),
                flags=json.dumps(r.flags),
                recorded_at=now,
            )
        )
    s.execute(
        HISTORY.insert(),
        [
            dict(
                row,
                run_id=run.id,
                recorded_at=now,
                student_id=student,
                assignment=assignment,
                notebook=r.notebook,
            )
            for row in rows
        ],
    )


def _mark_recorded(s: Session, run: Run, student: str, now: datetime.datetime) -> None:
    """Note that ``student`` is recorded in ``run`` (once, at ``now``)."""
    s.execute(
        RUN_STUDENTS.delete().where(
            RUN_STUDENTS.c.run_id == run.id, RUN_STUDENTS.c.student_id == student
        )
    )
    s.execute(RUN_STUDENTS.insert().values(run_id=run.id, student_id=student, recorded_at=now))
