"""What nbgrader's tools read of the class gradebook: an assignment's notebooks and cells as
nbgrader's ``generate_assignment`` records them, one student's scores and comments in them, and
the graded and submitted notebooks in nbgrader's folders.

Rules (those of ``nbgrader autograde``, which a re-grade follows):

- A test cell's ``auto_score`` is the judge's score (capped to [0, points]); a test cell the
  judge returned nothing for scores 0.  A manual grade (``manual_score``), extra credit and a
  manual comment that an instructor entered are never touched; when a re-grade changes the
  auto score under a manual grade, the cell is marked for review (``needs_manual_grade``).
- A manually graded answer left as released scores 0 ("No response."), otherwise it waits for
  the instructor (``auto_score`` None, ``needs_manual_grade``): ``nbgrader.utils.determine_grade``.
- A solution cell's automatic comment is "No response." when the student left it as released,
  else the judge's messages for the test cells that follow it.
- A ``missing`` notebook creates no submission (exports show an empty score); it never deletes
  one recorded by an earlier run (a late submission graded alone leaves the others alone).
"""

from __future__ import annotations

import datetime
import os
import shutil
import tempfile
from pathlib import Path

from nbformat.v4 import nbjson
from nbgrader import api as nbapi
from nbgrader import utils as nbutils
from sqlalchemy.orm import Session

from .cells import cell_role, nbgrader_meta
from .gradebook_db import HISTORY_DIR, SOURCES, GradebookError, utcnow
from .results import NotebookResult

__all__ = [
    "complete_submission",
    "ensure_student",
    "generated_layout",
    "write_assignment",
    "write_notebook_files",
    "write_scores",
]


def write_assignment(
    s: Session, course_id: str, assignment: str, layout: dict, fingerprint: str
) -> None:
    """Make the assignment's notebooks and cells in nbgrader's tables those of ``layout``
    (:func:`generated_layout`), and record the source's ``fingerprint``."""
    asg = s.query(nbapi.Assignment).filter_by(name=assignment).one_or_none()
    if asg is None:
        asg = nbapi.Assignment(name=assignment, course_id=course_id)
        s.add(asg)
    for nb_name, info in layout.items():
        nb = s.query(nbapi.Notebook).filter_by(name=nb_name, assignment=asg).one_or_none()
        if nb is None:
            nb = nbapi.Notebook(name=nb_name, assignment=asg)
            s.add(nb)
        nb.kernelspec = info["kernelspec"]
        _sync_cells(s, nb, nbapi.GradeCell, info["grade"], ("max_score", "cell_type"))
        _sync_cells(s, nb, nbapi.SolutionCell, info["solution"], ())
        _sync_cells(s, nb, nbapi.TaskCell, info["task"], ("max_score", "cell_type"))
        _sync_cells(
            s, nb, nbapi.SourceCell, info["source"], ("cell_type", "locked", "source", "checksum")
        )
    s.flush()
    for nb in list(asg.notebooks):
        if nb.name not in layout:
            if nb.submissions:
                raise GradebookError(
                    f"notebook {nb.name} of {assignment} is gone from the source but "
                    f"{len(nb.submissions)} students have it graded; put it back or "
                    "remove their submissions first"
                )
            s.delete(nb)
    s.execute(SOURCES.delete().where(SOURCES.c.assignment == assignment))
    s.execute(
        SOURCES.insert().values(
            assignment=assignment, fingerprint=fingerprint, recorded_at=utcnow()
        )
    )


def write_notebook_files(
    course_root: Path,
    run,
    student: str,
    results: list[NotebookResult],
    submitted: dict[str, Path],
    timestamp: datetime.datetime,
) -> None:
    """The graded and the submitted notebooks, each replaced atomically (a kill leaves the
    previous file or the new one, never half of one).  A graded notebook that a re-grade
    replaces is kept in ``<course>/.history/<run>/<student>/<assignment>/``."""
    assignment = run.assignment
    for r in results:
        if r.status == "missing":
            continue
        old = course_root / "autograded" / student / assignment / f"{r.notebook}.ipynb"
        keep = course_root / HISTORY_DIR / run.id / student / assignment / old.name
        if old.exists() and not keep.exists():
            keep.parent.mkdir(parents=True, exist_ok=True)
            os.replace(old, keep)
        if r.executed is None:
            continue  # invalid: nothing to show in formgrader
        # one serialisation, without nbformat.write's validation (a third of the time)
        text = nbjson.writes(r.executed)
        for step in ("autograded", "submitted"):
            folder = course_root / step / student / assignment
            folder.mkdir(parents=True, exist_ok=True)
            dest = folder / f"{r.notebook}.ipynb"
            fd, tmp = tempfile.mkstemp(dir=folder, prefix=".tmp-", suffix=".ipynb")
            with os.fdopen(fd, "w", encoding="utf-8") as fh:
                if step == "submitted" and r.notebook in submitted:
                    with open(submitted[r.notebook], encoding="utf-8") as src:
                        shutil.copyfileobj(src, fh)
                else:
                    fh.write(text)
            os.replace(tmp, dest)
            if step == "submitted":
                (folder / "timestamp.txt").write_text(
                    timestamp.strftime("%Y-%m-%d %H:%M:%S.%f UTC") + "\n"
                )


def write_scores(s: Session, sub, nb, r: NotebookResult) -> list[dict]:
    """Set the auto scores and comments of one submitted notebook; the history rows."""
    snb = next(x for x in sub.notebooks if x.notebook_id == nb.id)
    grades = {g.cell_id: g for g in snb.grades}  # by id: no query per cell
    comments = {c.cell_id: c for c in snb.comments}
    answers = {c.name for c in nb.solution_cells}
    judged = {c.grade_id: c for c in r.cells}
    executed = _cells_by_id(r.executed)
    rows = []
    for cell in nb.grade_cells:
        grade = grades[cell.id]
        if cell.name in answers:  # a manually graded answer
            mine = executed.get(cell.name)
            new = 0.0 if mine is None else nbutils.determine_grade(mine)[0]
            message = "No response." if new == 0.0 else ""
        else:
            res = judged.get(cell.name)
            new = 0.0 if res is None else min(max(float(res.score), 0.0), cell.max_score)
            message = "no result from this test" if res is None else res.message
        previous = grade.auto_score
        grade.auto_score = new
        if grade.manual_score is not None:
            if previous != new:
                grade.needs_manual_grade = True
        else:
            grade.needs_manual_grade = new is None
        rows.append(
            dict(
                grade_id=cell.name,
                status=r.status,
                auto_score=new,
                max_score=float(cell.max_score),
                message=message,
                flags=None,
            )
        )
    for cell in nb.task_cells:
        grade = grades[cell.id]
        if grade.manual_score is None:
            grade.needs_manual_grade = True
    for cell in list(nb.solution_cells) + list(nb.task_cells):
        name, comment = cell.name, comments[cell.id]
        mine = executed.get(name)
        if (
            mine is not None
            and not nbutils.is_task(mine)
            and (nbgrader_meta(mine).get("checksum") == nbutils.compute_checksum(mine))
        ):
            comment.auto_comment = "No response."
        elif mine is None and r.executed is not None:
            comment.auto_comment = "No response (the cell is not in the notebook)."
        else:
            comment.auto_comment = _messages_after(r.executed, name, judged) or None
    return rows


def ensure_student(s: Session, student_id: str):
    student = s.get(nbapi.Student, student_id)
    if student is None:
        student = nbapi.Student(id=student_id)
        s.add(student)
        s.flush()
    return student


def complete_submission(s: Session, sub) -> None:
    """Every notebook of the assignment and every cell gets its row, as nbgrader's
    ``Gradebook.add_submission`` makes them (also for cells added to the source later)."""
    have = {x.notebook_id: x for x in sub.notebooks}
    for notebook in sub.assignment.notebooks:
        snb = have.get(notebook.id)
        if snb is None:
            snb = nbapi.SubmittedNotebook(notebook=notebook, assignment=sub)
            s.add(snb)
        graded = {g.cell_id for g in snb.grades}
        commented = {c.cell_id for c in snb.comments}
        for cell in list(notebook.grade_cells) + list(notebook.task_cells):
            if cell.id not in graded:
                s.add(nbapi.Grade(cell=cell, notebook=snb))
        for cell in list(notebook.solution_cells) + list(notebook.task_cells):
            if cell.id not in commented:
                s.add(nbapi.Comment(cell=cell, notebook=snb))
    s.flush()


def _sync_cells(s: Session, nb, model, wanted: dict[str, dict], fields: tuple[str, ...]) -> None:
    """Make the notebook's cells of one kind those of ``wanted`` (name -> field values)."""
    have = {c.name: c for c in s.query(model).filter_by(notebook_id=nb.id)} if nb.id else {}
    for name, values in wanted.items():
        cell = have.get(name)
        if cell is None:
            cell = model(name=name, notebook=nb)
            s.add(cell)
        for key in fields:
            setattr(cell, key, values[key])
    for name, cell in have.items():
        if name not in wanted:
            graded = getattr(cell, "grades", None) or []
            if graded:
                raise GradebookError(
                    f"cell {name} of {nb.name} is gone from the source but {len(graded)} "
                    "students have a grade for it; put it back (with the same grade_id) or "
                    "remove their submissions first"
                )
            for comment in list(getattr(cell, "comments", None) or []):
                s.delete(comment)
            s.delete(cell)


def generated_layout(source_folder: Path, assignment: str) -> dict[str, dict]:
    """What nbgrader's ``generate_assignment`` records for the assignment, read back from a
    throwaway gradebook: notebook -> {"kernelspec", "grade", "solution", "task", "source"}."""
    from ..nbgrader.release import ReleaseError, generated

    try:
        with generated(source_folder, assignment) as work:
            return _layout(work / "gradebook.db", assignment)
    except ReleaseError as exc:
        raise GradebookError(str(exc)) from None


def _layout(gradebook: Path, assignment: str) -> dict[str, dict]:
    """The assignment's notebooks and cells as the gradebook file ``gradebook`` records them."""
    layout = {}
    with nbapi.Gradebook(f"sqlite:///{gradebook}") as gb:
        for nb in gb.find_assignment(assignment).notebooks:
            layout[nb.name] = {
                "kernelspec": nb.kernelspec,
                "grade": {
                    c.name: {"max_score": c.max_score, "cell_type": c.cell_type}
                    for c in nb.grade_cells
                },
                "solution": {c.name: {} for c in nb.solution_cells},
                "task": {
                    c.name: {"max_score": c.max_score, "cell_type": c.cell_type}
                    for c in nb.task_cells
                },
                "source": {
                    c.name: {
                        "cell_type": c.cell_type,
                        "locked": c.locked,
                        "source": c.source,
                        "checksum": c.checksum,
                    }
                    for c in nb.source_cells
                },
            }
    return layout


def _cells_by_id(nb) -> dict:
    if nb is None:
        return {}
    return {nbgrader_meta(c)["grade_id"]: c for c in nb.cells if nbgrader_meta(c).get("grade_id")}


def _messages_after(nb, name: str, judged: dict) -> str:
    """The judge's messages for the test cells between the answer cell ``name`` and the next
    answer cell: the comment formgrader shows beside the answer."""
    if nb is None:
        return ""
    lines, inside = [], False
    for cell in nb.cells:
        role, gid = cell_role(cell), nbgrader_meta(cell).get("grade_id")
        if role == "answer":
            if inside:
                break
            inside = gid == name
        elif inside and role == "test" and gid in judged:
            res = judged[gid]
            lines.append(
                f"{res.grade_id}: {res.score:g} / {res.points:g}"
                + (f" - {res.message.strip()}" if res.message.strip() else "")
            )
    return "\n".join(lines)
