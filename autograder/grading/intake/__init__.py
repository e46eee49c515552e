"""Intake: what the class handed in, whatever layout it arrived in, as one
:class:`~.folders.Submission` per student saying what to grade and what was decided already.

:func:`intake` is the one way in.  It reads SUBMISSIONS (never writes it) in two steps:

1. :mod:`.layouts`: an LMS bulk download (Canvas, Moodle; zip or unpacked), nbgrader's
   ``submitted/`` layout or a folder of loose notebooks is copied into one folder per student
   (mapped through the roster, when there is one); a folder that is already one folder per
   student is read as it is;
2. :mod:`.folders`: in each student's folder, each notebook of the assignment is matched to a
   file (copies and renames recognised, links never followed) and read; a missing, unreadable
   or linked notebook is decided there, without running anything.
"""

from __future__ import annotations

from pathlib import Path

from ..source import Assignment
from .folders import Submission, read_folders
from .layouts import IntakeError, student_folders

__all__ = ["IntakeError", "Submission", "intake"]


def intake(
    submissions: Path, info: Assignment, into: Path, roster=None
) -> tuple[list[Submission], list[str]]:
    """Every student of ``submissions`` (sorted by name) with what to grade, and the warnings
    of the copy into one folder per student.  ``roster`` (a list of
    :class:`~autograder.grading.roster.Student`): every student on it gets a submission
    (missing when nothing came in).  A copy, when one is needed, goes into ``into``."""
    submissions = Path(submissions)
    if not _needs_copy(submissions, roster):
        return read_folders(submissions, info), []
    flags: dict[str, list[str]] = {}
    _, warnings = student_folders(
        submissions, info.notebooks, roster, assignment=info.name, into=into, flags=flags
    )
    subs = read_folders(Path(into), info)
    for sub in subs:  # what the copy says about a student goes first on each notebook
        extra = flags.get(sub.student_id, [])
        for nb in info.notebooks:
            sub.flags[nb] = extra + sub.flags.get(nb, [])
            if nb in sub.decided:
                sub.decided[nb].flags = extra + sub.decided[nb].flags
    return subs, warnings


def _needs_copy(submissions: Path, roster) -> bool:
    """True unless SUBMISSIONS is already one folder per student (then it is read as it is)."""
    if roster is not None or submissions.is_file() or (submissions / "submitted").is_dir():
        return True
    return any(p.is_file() and p.suffix in (".ipynb", ".zip") for p in submissions.iterdir())
