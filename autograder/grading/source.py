"""What the instructor's source says: the test cells, their points and hidden parts (and the
student's names a test cell uses), the released answer stubs, the manually graded answers and
the forbidden functions of each notebook of an assignment (``solutions/<assignment>``, read with
its release)."""

from __future__ import annotations

import ast
import builtins
import re
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path

from ..course import RELEASE_DIR, UsageError, require_assignment, source_notebooks
from .cells import cell_role, nbgrader_meta

__all__ = [
    "Assignment",
    "SourceNotebook",
    "load_assignment",
    "load_source_notebook",
    "solutions_for",
    "split_hidden",
    "student_names",
    "visible",
]

HIDDEN_BEGIN = "### BEGIN HIDDEN TESTS"
HIDDEN_END = "### END HIDDEN TESTS"
_HIDDEN_BLOCK = re.compile(
    rf"^[ \t]*{HIDDEN_BEGIN}[ \t]*$(.*?)^[ \t]*{HIDDEN_END}[ \t]*$", re.MULTILINE | re.DOTALL
)
#: Builtin names that a test cell may use although they are not defined in it.
_BASE_NAMES = {"np", "numpy", "sp", "sympy", "math"}


def split_hidden(source: str) -> list[tuple[str, bool]]:
    """``source`` as (code, hidden) parts in order, split at the hidden-test markers."""
    parts, pos = [], 0
    for m in _HIDDEN_BLOCK.finditer(source):
        parts.append((source[pos : m.start()], False))
        parts.append((m.group(1), True))
        pos = m.end()
    parts.append((source[pos:], False))
    return [(code, hidden) for code, hidden in parts if code.strip()]


def student_names(source: str) -> list[str]:
    """The names a test cell uses without defining them: the student's objects."""
    loaded, stored = [], set()
    for code, _ in split_hidden(source):
        for node in ast.walk(ast.parse(code)):
            if isinstance(node, ast.Name):
                if isinstance(node.ctx, ast.Load):
                    loaded.append(node.id)
                else:
                    stored.add(node.id)
            elif isinstance(node, ast.alias):
                stored.add((node.asname or node.name).split(".")[0])
            elif isinstance(node, (ast.FunctionDef, ast.ClassDef)):
                stored.add(node.name)
            elif isinstance(node, ast.arg):
                stored.add(node.arg)
    out = []
    for name in loaded:
        if (
            name not in stored
            and name not in _BASE_NAMES
            and not hasattr(builtins, name)
            and name not in out
        ):
            out.append(name)
    return out


@dataclass
class SourceNotebook:
    name: str
    nb: object
    tests: list[tuple[str, float, str]]  # (grade_id, points, test source) in order
    known_tests: dict[str, set[str]]  # grade_id -> released and source versions
    stub_answers: dict[str, str]  # grade_id -> released answer cell source
    #: manually graded answers (graded in formgrader): (grade_id, points)
    manual: list[tuple[str, float]] = field(default_factory=list)
    #: grade_id -> the released cell (its nbgrader metadata carries the release's checksum)
    released_cells: dict[str, object] = field(default_factory=dict)
    #: the released notebook (what learners start from): its cells' nbgrader metadata is
    #: what a submission's cells are read with (:func:`prepare_submission`)
    released: object = None

    @cached_property
    def forbidden(self) -> list[str]:
        """The functions the assignment does not allow (``check_integrity(..., forbidden=[...])``
        in its test cells, hidden parts included); read when first asked for, since reading
        it imports the checks."""
        from ..checks.integrity import forbidden_in

        found: list[str] = []
        for cell in self.nb.cells if self.nb is not None else []:
            if cell_role(cell) == "test":
                found += [f for f in forbidden_in(cell.source) if f not in found]
        return found

    @property
    def max_score(self) -> float:
        """All the points: the autograded tests and the manually graded answers."""
        return float(sum(p for _, p, _ in self.tests) + sum(p for _, p in self.manual))


@dataclass
class Assignment:
    """The assignment as the grader knows it (also what :mod:`autograder.reports.grades` reads)."""

    name: str
    folder: Path
    notebooks: list[str]
    sources: dict[str, SourceNotebook]
    visible_only: bool = False

    @property
    def max_score(self) -> dict[str, float]:
        return {nb: s.max_score for nb, s in self.sources.items()}

    @property
    def tests(self) -> dict[str, list[tuple[str, float]]]:
        return {nb: [(g, p) for g, p, _ in s.tests] for nb, s in self.sources.items()}


def visible(source: str) -> str:
    """A test cell's code without its hidden part (what a learner's copy holds)."""
    return "".join(code for code, hidden in split_hidden(source) if not hidden)


def load_source_notebook(path: Path, released: Path | None, visible_only: bool = False):
    import nbformat

    nb = nbformat.read(path, as_version=4)
    rel = nbformat.read(released, as_version=4) if released and released.exists() else None
    tests, known, stubs, manual, rel_cells = [], {}, {}, [], {}
    for cell in nb.cells:
        meta = nbgrader_meta(cell)
        if cell_role(cell) == "answer" and meta.get("grade"):
            manual.append((meta["grade_id"], float(meta.get("points", 0) or 0)))
        if cell_role(cell) == "test":
            source = visible(cell.source) if visible_only else cell.source
            tests.append((meta["grade_id"], float(meta.get("points", 0) or 0), source))
            known[meta["grade_id"]] = {cell.source.strip()}
    for cell in rel.cells if rel is not None else []:
        meta = nbgrader_meta(cell)
        gid = meta.get("grade_id")
        if gid and isinstance(gid, str):
            rel_cells[gid] = cell
        if cell_role(cell) == "test" and gid in known:
            known[gid].add(cell.source.strip())
        elif cell_role(cell) == "answer" and gid:
            stubs[gid] = cell.source
    return SourceNotebook(path.stem, nb, tests, known, stubs, manual, rel_cells, rel)


def load_assignment(course: Path, assignment: str, visible_only: bool = False) -> Assignment:
    """Read ``solutions/<assignment>`` (and its release, to recognise edited test cells)."""
    folder = require_assignment(Path(course), assignment)
    names = source_notebooks(Path(course), assignment)
    sources = {
        nb: load_source_notebook(
            folder / f"{nb}.ipynb",
            Path(course) / RELEASE_DIR / assignment / f"{nb}.ipynb",
            visible_only,
        )
        for nb in names
    }
    return Assignment(assignment, folder, names, sources, visible_only)


def solutions_for(info: Assignment) -> dict[str, dict]:
    """The model solution's namespace of each notebook (run here once, before the workers)."""
    from .judge import SolutionError, solution_namespace

    try:
        return {nb: solution_namespace(src.nb, info.folder) for nb, src in info.sources.items()}
    except SolutionError as exc:
        raise UsageError(f"{info.name}: {exc}; fix solutions/{info.name} first") from None
