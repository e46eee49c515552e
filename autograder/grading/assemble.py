"""The notebook the grader runs: the instructor's skeleton with the student's answers in it.

Students copy, paste, duplicate, move and add cells; none of that may cost points. So the
grader does not run the submitted notebook as it is but assembles one from

* the **source** notebook (``solutions/``) for every locked cell (instructions, imports, given
  functions) and every test cell: a test cell becomes the harness call with its planned probes
  (:meth:`autograder.grading.judge.CellPlan.harness_source`), so whatever the student did to
  their copy of a test cell (edited, deleted, duplicated, moved) the instructor's test runs,
  once, in its place;
* the **submission** for every answer cell: all of the student's cells that carry that cell's
  ``grade_id`` (a duplicated answer cell runs both copies, in the student's order, as it did
  for the student), each followed by the student's own extra cells that came after it.  A
  further copy that the student put after a later cell of the source (the answer's test) runs
  where the student put it, as Jupyter's Run All would run it: after that test.
* a locked code cell the student changed (an import added) runs as the instructor's cell,
  then the student's version of it, as the student's own code.

Extra cells the student added before the first known cell run first. An answer cell the
student deleted is simply absent (its tests then fail on a missing name). The result lists,
for each assembled cell, where it came from, so feedback can show the student's own code.
"""

from __future__ import annotations

import copy
from dataclasses import dataclass

import nbformat

from .cells import cell_role, nbgrader_meta

__all__ = ["Assembled", "assemble"]


@dataclass
class Assembled:
    nb: object  # the notebook to run (nbformat)
    origin: list[str]  # per cell: "source", "student" or "test:<grade_id>"
    duplicates: list[str]  # grade ids the student had more than once
    deleted: list[str]  # answer cells absent from the submission


def _text(source: str) -> str:
    return "\n".join(" ".join(line.split()) for line in str(source).splitlines() if line.strip())


def assemble(student_nb, source_nb, harness: dict[str, str]) -> Assembled:
    """Assemble the notebook to run; ``harness[grade_id]`` is each test cell's harness code."""
    src_ids = {
        nbgrader_meta(c).get("grade_id"): cell_role(c)
        for c in source_nb.cells
        if nbgrader_meta(c).get("grade_id")
    }
    locked_code = {
        nbgrader_meta(c)["grade_id"]: _text(c.source)
        for c in source_nb.cells
        if nbgrader_meta(c).get("grade_id")
        and cell_role(c) == "locked"
        and c.get("cell_type") == "code"
    }
    tests_of: dict[str, set[str]] = {}  # answer -> the test cells after it, to the next answer
    current = None
    for c in source_nb.cells:
        role, gid = cell_role(c), nbgrader_meta(c).get("grade_id")
        if role == "answer" and gid:
            current = gid
            tests_of[gid] = set()
        elif role == "test" and gid and current is not None:
            tests_of[current].add(gid)
    answers: dict[str, list] = {}
    extras: dict[str | None, list] = {None: []}
    anchor = None
    counts: dict[str, int] = {}
    seen: set[str] = set()
    for cell in student_nb.cells:
        gid = nbgrader_meta(cell).get("grade_id")
        if gid in src_ids:
            counts[gid] = counts.get(gid, 0) + 1
            if src_ids[gid] == "answer" and counts[gid] > 1 and tests_of.get(gid, set()) & seen:
                # a further copy put after the answer's test: Run All runs it after that
                # test, so it runs where the student put it
                extras.setdefault(anchor, []).append(cell)
                continue
            seen.add(gid)
            if src_ids[gid] == "answer":
                # each copy of an answer cell is its own anchor for the extras after it
                key = f"{gid}#{counts[gid]}"
                answers.setdefault(gid, []).append((key, cell))
                anchor = key
            else:
                anchor = gid
            extras.setdefault(anchor, [])
            if gid in locked_code and _text(cell.get("source", "")) != locked_code[gid]:
                # a line the student added to a locked cell (an import) runs right after the
                # instructor's cell, as the student's own code
                mine = copy.deepcopy(cell)
                mine.get("metadata", {}).pop("nbgrader", None)
                extras[anchor].append(mine)
            continue
        if cell.get("cell_type") == "code" or cell.get("cell_type") == "markdown":
            extras.setdefault(anchor, []).append(cell)

    out = nbformat.v4.new_notebook()
    out.metadata = copy.deepcopy(source_nb.metadata)
    origin: list[str] = []

    def emit(cell, where: str):
        out.cells.append(copy.deepcopy(cell))
        origin.append(where)

    for cell in extras[None]:
        emit(cell, "student")
    deleted = []
    for cell in source_nb.cells:
        gid = nbgrader_meta(cell).get("grade_id")
        role = cell_role(cell)
        if role == "answer" and gid:
            copies = answers.get(gid, [])
            if not copies:
                deleted.append(gid)
            for key, student_cell in copies:
                emit(student_cell, "student")
                for extra in extras.get(key, []):
                    emit(extra, "student")
            continue
        if role == "test" and gid:
            test = copy.deepcopy(cell)
            test.source = harness[gid]
            test.outputs = []
            out.cells.append(test)
            origin.append(f"test:{gid}")
        else:
            emit(cell, "source")
        for extra in extras.get(gid, []) if gid else []:
            emit(extra, "student")
    dups = sorted(g for g, n in counts.items() if n > 1)
    return Assembled(out, origin, dups, deleted)
