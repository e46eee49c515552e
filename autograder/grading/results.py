"""The one record of a grading result, from a test cell to a notebook to a row of
``grades.csv``.  :func:`autograder.grading.notebook.grade_notebook` makes it (the judge in the
grader process, after the student's kernel is gone); the CSV and reports
(:mod:`autograder.reports.grades`), the class gradebook (:mod:`autograder.grading.gradebook`),
the nbgrader judge (:mod:`autograder.nbgrader.preprocessors`) and the self-check
(:mod:`autograder.selfcheck`) all read it.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

#: What happened to one student's notebook.
STATUSES = ("graded", "missing", "invalid", "timeout", "error")


@dataclass
class CellResult:
    """One autograded test cell: its points, the score the judge gave and what the judge said
    (the learner's feedback for this cell; never hidden inputs)."""

    grade_id: str
    points: float
    score: float
    message: str = ""

    @property
    def passed(self) -> bool:
        return self.score >= self.points


@dataclass
class NotebookResult:
    """One student, one notebook of an assignment, as graded: one line of ``grades.csv``.

    ``cells`` are the test cells the judge scored (none when the notebook did not run);
    ``detail`` says why a notebook was not (wholly) graded; ``executed`` is the notebook as
    graded (test cells carry the judge's messages as outputs), ``None`` when the notebook is
    missing or unreadable; ``html`` its feedback page.
    """

    student_id: str
    assignment: str
    notebook: str
    status: str
    score: float
    max_score: float
    flags: list[str] = field(default_factory=list)
    cells: list[CellResult] = field(default_factory=list)
    executed: Any = None  # nbformat.NotebookNode | None
    detail: str = ""
    seconds: float = 0.0
    html: str | None = None

    def __post_init__(self):
        if self.status not in STATUSES:
            raise ValueError(
                f"NotebookResult.status must be one of {', '.join(STATUSES)}, "
                f"got {self.status!r} (student {self.student_id!r})"
            )

    @property
    def tests(self) -> dict[str, tuple[float, float]]:
        """grade id -> (score, points) of each test cell the judge scored."""
        return {c.grade_id: (c.score, c.points) for c in self.cells}

    @property
    def messages(self) -> dict[str, str]:
        """grade id -> what the judge said about that test cell."""
        return {c.grade_id: c.message for c in self.cells}


def not_graded(
    student_id: str,
    info,
    notebook: str,
    status: str,
    flags: list[str],
    detail: str,
    seconds: float = 0.0,
) -> NotebookResult:
    """The result of a notebook of ``info`` (an Assignment) that was not run or not judged:
    no points, ``status`` and ``detail`` saying why."""
    return NotebookResult(
        student_id,
        info.name,
        notebook,
        status,
        0.0,
        info.max_score[notebook],
        list(flags),
        detail=detail,
        seconds=seconds,
    )
