"""What the grading pipeline hands to the gradebook: one result per student and notebook.

The pipeline (the judge in the grader process, each student's kernel in a sandbox) builds these
after that student's kernel is gone; :mod:`autograder.grading.gradebook` records them.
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


@dataclass
class NotebookResult:
    """One student, one notebook of an assignment, as graded.

    ``executed`` is the notebook as graded (test cells carry the judge's messages as outputs),
    ``None`` when the notebook is missing or unreadable.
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

    def __post_init__(self):
        if self.status not in STATUSES:
            raise ValueError(f"NotebookResult.status must be one of {', '.join(STATUSES)}, "
                             f"got {self.status!r} (student {self.student_id!r})")


@dataclass
class Row:
    """One line of ``grades.csv``: one student and one notebook."""

    student_id: str
    assignment: str
    notebook: str
    score: float
    max_score: float
    status: str
    flags: list[str] = field(default_factory=list)
    tests: dict[str, tuple[float, float]] = field(default_factory=dict)
    detail: str = ""
    seconds: float = 0.0
