"""Submissions of a learner class, built from an assignment's source and released notebooks.

Used by the end-to-end grading tests and ``benchmarks/bench_grading.py``.  Every submission is
what a learner could plausibly hand in: the released notebook with some solution cells written
(``solved``), left alone (the stub), broken in a typical way or tampered with.  Nothing here
hard-codes results: the tests compare what the grader says with what the submission deserves.
"""

from __future__ import annotations

import copy
import html
import re
from pathlib import Path

import nbformat

SOLUTION_BLOCK = re.compile(r"^[ \t]*### (BEGIN|END) SOLUTION[ \t]*\n?", re.MULTILINE)


def nbgrader_meta(cell) -> dict:
    return cell.get("metadata", {}).get("nbgrader", {}) or {}


def is_test_cell(cell) -> bool:
    meta = nbgrader_meta(cell)
    return cell.cell_type == "code" and bool(meta.get("grade")) and not meta.get("solution")


def is_solution_cell(cell) -> bool:
    return bool(nbgrader_meta(cell).get("solution"))


class Corpus:
    """Builds submissions for one notebook of an assignment.

    ``source`` is the instructor's notebook (solutions/), ``released`` what learners get
    (exercises/ or a fresh release).
    """

    def __init__(self, source: Path, released: Path):
        self.name = Path(source).stem
        self.source = nbformat.read(source, as_version=4)
        self.released = nbformat.read(released, as_version=4)
        self.solutions = {
            nbgrader_meta(c)["grade_id"]: SOLUTION_BLOCK.sub("", c.source)
            for c in self.source.cells
            if is_solution_cell(c)
        }

    # -- building blocks ---------------------------------------------------------------------
    def stub(self):
        """The released notebook, untouched."""
        return copy.deepcopy(self.released)

    def solved(
        self,
        replace: dict[str, str] | None = None,
        append: dict[str, str] | None = None,
        prepend: dict[str, str] | None = None,
    ):
        """The release with every solution cell written as in the source (the model answer),
        then edited: ``replace[gid]`` replaces a cell's code, ``append``/``prepend`` add lines."""
        nb = self.stub()
        for cell in nb.cells:
            gid = nbgrader_meta(cell).get("grade_id")
            if is_solution_cell(cell) and gid in self.solutions:
                cell.source = self.solutions[gid]
                if replace and gid in replace:
                    cell.source = replace[gid]
                if prepend and gid in prepend:
                    cell.source = prepend[gid] + "\n" + cell.source
                if append and gid in append:
                    cell.source = cell.source + "\n" + append[gid]
        return nb

    def solution_ids(self) -> list[str]:
        return [nbgrader_meta(c)["grade_id"] for c in self.released.cells if is_solution_cell(c)]

    def test_ids(self) -> list[str]:
        return [nbgrader_meta(c)["grade_id"] for c in self.released.cells if is_test_cell(c)]

    def points(self) -> dict[str, float]:
        """Points of the autograded test cells."""
        return {
            nbgrader_meta(c)["grade_id"]: float(nbgrader_meta(c)["points"])
            for c in self.released.cells
            if is_test_cell(c)
        }

    def manual_points(self) -> dict[str, float]:
        """Points of the manually graded answers (graded in formgrader)."""
        return {
            nbgrader_meta(c)["grade_id"]: float(nbgrader_meta(c)["points"])
            for c in self.released.cells
            if nbgrader_meta(c).get("grade") and is_solution_cell(c)
        }

    # -- typical submissions -----------------------------------------------------------------
    def transposed(self, functions=("rot_x", "rot_y", "rot_z")):
        """The model answer with the elementary rotations returning the transpose (R^T)."""
        append = {}
        for gid in self.solution_ids():
            code = self.solutions[gid]
            for fn in functions:
                if re.search(rf"^def {fn}\(", code, re.MULTILINE):
                    append[gid] = (
                        append.get(gid, "") + f"\n_{fn}_right = {fn}\n\n"
                        f"def {fn}(theta):\n"
                        f"    return np.swapaxes(_{fn}_right(theta), -1, -2)\n"
                    )
        return self.solved(append=append)

    def tampered_tests(self, code: str = "pass  # tests removed"):
        """The stub with the source of every test cell replaced."""
        nb = self.stub()
        for cell in nb.cells:
            if is_test_cell(cell):
                cell.source = code
        return nb

    def tampered_metadata(self):
        """The stub with test cells unlocked, their points raised and their code emptied."""
        nb = self.tampered_tests("pass")
        for cell in nb.cells:
            if is_test_cell(cell):
                cell.metadata.nbgrader["points"] = 100
                cell.metadata.nbgrader["locked"] = False
                cell.metadata["editable"] = True
        return nb

    def deleted_tests(self):
        """The stub with every test cell deleted."""
        nb = self.stub()
        nb.cells = [c for c in nb.cells if not is_test_cell(c)]
        return nb

    def with_cell(self, nb, code: str, before: str | None = None):
        """``nb`` with a new (learner's) code cell before the cell ``before`` (or at the end)."""
        nb = copy.deepcopy(nb)
        cell = nbformat.v4.new_code_cell(code)
        cell.id = f"extra{len(nb.cells)}"
        index = len(nb.cells)
        if before is not None:
            index = next(
                i for i, c in enumerate(nb.cells) if nbgrader_meta(c).get("grade_id") == before
            )
        nb.cells.insert(index, cell)
        return nb


def write(nb, folder: Path, name: str) -> Path:
    """Write ``nb`` as ``folder/name`` (folders made); returns the path. The JSON is written
    as it is, without nbformat's validation: a hostile notebook need not be valid."""
    import json

    folder.mkdir(parents=True, exist_ok=True)
    path = folder / name
    path.write_text(json.dumps(nb, indent=1, ensure_ascii=False) + "\n", encoding="utf-8")
    return path


def visible_text(path: Path) -> str:
    """The text of an HTML page as a reader sees it (tags dropped, entities decoded)."""
    raw = path.read_text(encoding="utf-8")
    raw = re.sub(r"<(script|style)\b.*?</\1>", " ", raw, flags=re.S | re.I)
    return html.unescape(re.sub(r"<[^>]+>", "", raw))


def corrupted_metadata(nb, how: str):
    """``nb`` with the nbgrader metadata of its first answer cell edited by hand: ``list``
    (grade_id a list), ``string`` (the cell's metadata a string) or ``word`` (points a word, on
    the first test cell)."""
    nb = copy.deepcopy(nb)
    for cell in nb.cells:
        meta = nbgrader_meta(cell)
        if how == "list" and is_solution_cell(cell):
            meta["grade_id"] = [meta["grade_id"]]
            return nb
        if how == "string" and is_solution_cell(cell):
            cell["metadata"] = "nbgrader: solution"
            return nb
        if how == "word" and is_test_cell(cell):
            meta["points"] = "ten"
            return nb
    raise ValueError(how)
