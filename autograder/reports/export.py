"""Export the class gradebook: one row per student, one column per assignment, and the total.

Scores are nbgrader's (a manual grade an instructor entered in formgrader counts instead of
the auto score, extra credit is added).  A student with no submission of an assignment gets an
empty cell there (never 0, never a dropped row); the total adds the assignments a student
handed in and is empty when there is none.  Every student of the gradebook and of the roster
(if one is given) has a row.

Formats (:data:`FORMATS`):

- ``csv``: ``student_id, first_name, last_name, email, <assignment>..., total``.
- ``canvas``: the columns of a Canvas gradebook export, which its "Import" accepts:
  ``Student, ID, SIS User ID, SIS Login ID, Section``, one column per assignment, then
  ``Final Points`` (a column Canvas computes itself and ignores on import); the second row is
  Canvas's ``Points Possible``.  Canvas finds each student by ``ID`` (the Canvas user id,
  the roster's ``lms_user_id``), ``SIS User ID`` or ``SIS Login ID`` (the roster's, else the
  student id); an empty score changes nothing in Canvas.  Canvas finds an assignment by a
  column headed ``Name (canvas id)`` (a header without the id creates a new assignment): when
  the roster is a Canvas gradebook export, each assignment whose name matches one of its
  columns (case, spaces and punctuation aside) is exported under that column's header.
- ``moodle``: ``First name, Last name, ID number, Email address``, one column per assignment,
  then ``Total``; in Moodle's "Import grades: CSV file" map ``ID number`` (the student id) or
  ``Email address`` to the user, and each assignment column to its grade item.

No cell is ever a spreadsheet formula: text that starts with ``=``, ``+``, ``-`` or ``@`` (a
name a student chose) gets a leading ``'`` (:func:`autograder.reports.grades.spreadsheet_safe`).
"""

from __future__ import annotations

import csv
import io
import sys
from dataclasses import dataclass
from pathlib import Path

import sqlalchemy as sa
from nbgrader import api as nbapi
from sqlalchemy.orm import Session

from ..grading.gradebook_db import make_engine
from ..grading.roster import Student, loose_key

FORMATS = ("csv", "canvas", "moodle")


@dataclass
class Table:
    students: list[Student]
    assignments: list[str]
    max_scores: dict[str, float]
    scores: dict[tuple[str, str], float]  # (student, assignment) -> score, only if submitted

    def total(self, student: str) -> float | None:
        got = [self.scores[(student, a)] for a in self.assignments if (student, a) in self.scores]
        return sum(got) if got else None


def read_table(db_url: str, roster: list[Student] | None = None) -> Table:
    """Students, assignments and scores of a gradebook (roster students first, in roster
    order, then the gradebook's others by id)."""
    engine = make_engine(db_url, readonly=True)
    try:
        with Session(engine) as s:
            assignments = (
                s.query(nbapi.Assignment)
                .order_by(nbapi.Assignment.duedate, nbapi.Assignment.name)
                .all()
            )
            names = [a.name for a in assignments]
            max_scores = {a.name: float(a.max_score) for a in assignments}
            known = {st.id: st for st in s.query(nbapi.Student).all()}
            rows = s.execute(
                sa.select(
                    nbapi.SubmittedAssignment.student_id,
                    nbapi.Assignment.name,
                    nbapi.SubmittedAssignment.score,
                ).join(
                    nbapi.Assignment, nbapi.SubmittedAssignment.assignment_id == nbapi.Assignment.id
                )
            ).all()
            scores = {(sid, name): float(score or 0.0) for sid, name, score in rows}
            students = list(roster or [])
            listed = {x.student_id for x in students}
            for sid in sorted(known):
                if sid not in listed:
                    st = known[sid]
                    students.append(
                        Student(
                            sid,
                            st.first_name or "",
                            st.last_name or "",
                            st.email or "",
                            st.lms_user_id or "",
                        )
                    )
            for x in students:  # fill what the roster leaves out from the gradebook
                st = known.get(x.student_id)
                if st is not None:
                    x.first_name = x.first_name or st.first_name or ""
                    x.last_name = x.last_name or st.last_name or ""
                    x.email = x.email or st.email or ""
                    x.lms_user_id = x.lms_user_id or st.lms_user_id or ""
    finally:
        engine.dispose()
    return Table(students, names, max_scores, scores)


def _num(value: float | None) -> str:
    return "" if value is None else f"{value:g}"


def rows(table: Table, fmt: str, canvas_ids: dict[str, str] | None = None) -> list[list[str]]:
    """The exported rows, header first, every cell safe for a spreadsheet.  ``canvas_ids``:
    ``{loose_key(name): "Name (id)"}`` of a Canvas gradebook export (the column headers
    Canvas's import matches)."""
    from .grades import spreadsheet_safe

    return [[spreadsheet_safe(cell) for cell in row] for row in _rows(table, fmt, canvas_ids)]


def _rows(table: Table, fmt: str, canvas_ids: dict[str, str] | None) -> list[list[str]]:
    if fmt not in FORMATS:
        raise ValueError(f"unknown export format {fmt!r}: expected one of {', '.join(FORMATS)}")
    a = table.assignments
    score = lambda sid, name: _num(table.scores.get((sid, name)))  # noqa: E731
    out: list[list[str]] = []
    if fmt == "csv":
        out.append(["student_id", "first_name", "last_name", "email", *a, "total"])
        for s in table.students:
            out.append(
                [
                    s.student_id,
                    s.first_name,
                    s.last_name,
                    s.email,
                    *(score(s.student_id, n) for n in a),
                    _num(table.total(s.student_id)),
                ]
            )
    elif fmt == "canvas":
        titles = [(canvas_ids or {}).get(loose_key(n), n) for n in a]
        out.append(
            ["Student", "ID", "SIS User ID", "SIS Login ID", "Section", *titles, "Final Points"]
        )
        out.append(
            [
                "    Points Possible",
                "",
                "",
                "",
                "",
                *(_num(table.max_scores[n]) for n in a),
                _num(sum(table.max_scores.values())),
            ]
        )
        for s in table.students:
            out.append(
                [
                    s.sortable_name,
                    s.lms_user_id,
                    s.sis_user_id,
                    s.sis_login_id or s.student_id,
                    s.section,
                    *(score(s.student_id, n) for n in a),
                    _num(table.total(s.student_id)),
                ]
            )
    else:
        out.append(["First name", "Last name", "ID number", "Email address", *a, "Total"])
        for s in table.students:
            out.append(
                [
                    s.first_name,
                    s.last_name,
                    s.student_id,
                    s.email,
                    *(score(s.student_id, n) for n in a),
                    _num(table.total(s.student_id)),
                ]
            )
    return out


def export(
    db_url: str,
    fmt: str,
    dest: Path | str,
    roster: list[Student] | None = None,
    canvas_ids: dict[str, str] | None = None,
) -> int:
    """Write the export to ``dest`` (``-`` for stdout); returns the number of students."""
    table = read_table(db_url, roster)
    buffer = io.StringIO()
    csv.writer(buffer, lineterminator="\n").writerows(rows(table, fmt, canvas_ids))
    if str(dest) == "-":
        sys.stdout.write(buffer.getvalue())
    else:
        Path(dest).parent.mkdir(parents=True, exist_ok=True)
        Path(dest).write_text(buffer.getvalue(), encoding="utf-8")
    return len(table.students)
