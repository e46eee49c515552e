"""``python -m autograder grade`` and ``check``: one pipeline, the judge outside the kernel.

For each student and notebook (:func:`grade_notebook`):

1. **plan** (grader process): the instructor's test cells are run against the model solution
   to record the probes, with hidden cases drawn for this student from the private seed
   (:mod:`autograder.grading.judge`);
2. **assemble**: the notebook to run is the instructor's skeleton with the student's answer
   cells in it and each test cell replaced by the harness call with its probes
   (:mod:`autograder.grading.assemble`): copied, duplicated, moved or edited cells cost nothing;
3. **run** in a kernel inside a bubblewrap sandbox (:mod:`autograder.grading.sandbox`) whose
   only writable place is a scratch folder holding that student's notebook; it cannot see the
   submissions, OUT, other students, the gradebook, the solutions, the reference package or the
   seed; cells and the notebook are time-bounded, output is capped
   (:mod:`autograder.grading.execute`); the kernel and all it started are gone after it;
4. **judge** (grader process, after the kernel is gone): the same test cells run again on the
   student's outcomes, as plain data; each test cell scores its points when every check in it
   passes; no data means 0 for that cell; cells that finished before a crash keep their points;
5. **integrity** by static analysis of the submitted code (:mod:`autograder.grading.integrity`):
   flags, never lost points;
6. the notebook as graded (feedback: the student's cells and outputs, the visible test code and
   each test's verdict) is rendered to HTML.

``grade`` runs that for every student folder on ``jobs`` worker processes; only the parent
process writes ``grades.csv``, the feedback and the reports. ``check`` runs it for one notebook
with the visible tests (public seed), so a self-check and a grade never disagree on them.
"""

from __future__ import annotations

import contextlib
import dataclasses
import errno
import multiprocessing
import os
import re
import shutil
import signal
import stat
import sys
import tempfile
import time
from collections import deque
from dataclasses import dataclass, field
from multiprocessing.connection import wait
from pathlib import Path

from ..course import RELEASE_DIR, SOURCE_DIR, UsageError, require_assignment, source_notebooks
from .assemble import assemble, cell_role, nbgrader_meta
from .markdown import plain_markdown, student_markdown
from .results import STATUSES
from .roster import SAFE_ID, loose_key

__all__ = ["Assignment", "GradeOptions", "Row", "STATUSES", "grade_notebook",
           "grade_submissions", "load_assignment"]

#: Marker file of a working folder this module made (and may therefore delete).
WORK_MARKER = ".autograder-work"
#: Seconds a worker may exceed the notebooks' own time bounds before it is killed.
HARD_GRACE = 60
#: Largest file read as a notebook (bytes), saved outputs included; bigger is ``invalid``.
MAX_NOTEBOOK_BYTES = 256 * 1024 * 1024
#: Most code and text the cells of a notebook may hold (bytes); more is ``invalid``.
MAX_SOURCE_BYTES = 4 * 1024 * 1024
#: Folders of SUBMISSIONS that are not students (made by tools, not by people).
NOT_STUDENTS = {".ipynb_checkpoints", ".git", "__MACOSX", "__pycache__"}
#: Where the kernel-side harness is mounted inside the sandbox.
KERNEL_MOUNT = Path("/opt/rotations-kernel")



# --------------------------------------------------------------------------------------------
# what the instructor's source says
@dataclass
class SourceNotebook:
    name: str
    nb: object
    tests: list[tuple[str, float, str]]        # (grade_id, points, test source) in order
    known_tests: dict[str, set[str]]           # grade_id -> released and source versions
    stub_answers: dict[str, str]               # grade_id -> released answer cell source
    #: manually graded answers (graded in formgrader): (grade_id, points)
    manual: list[tuple[str, float]] = field(default_factory=list)
    #: functions the assignment does not allow (``check_integrity(..., forbidden=[...])``)
    forbidden: list[str] = field(default_factory=list)
    #: grade_id -> the released cell (its nbgrader metadata carries the release's checksum)
    released_cells: dict[str, object] = field(default_factory=dict)
    #: the released notebook (what learners start from): its cells' nbgrader metadata is
    #: what a submission's cells are read with (:func:`prepare_submission`)
    released: object = None

    @property
    def max_score(self) -> float:
        """All the points: the autograded tests and the manually graded answers."""
        return float(sum(p for _, p, _ in self.tests) + sum(p for _, p in self.manual))


@dataclass
class Assignment:
    """The assignment as the grader knows it (also what :mod:`autograder.report` reads)."""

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


def _visible(source: str) -> str:
    from .judge import split_hidden  # (the judge imports the checks and sympy: when needed)

    return "".join(code for code, hidden in split_hidden(source) if not hidden)


def load_source_notebook(path: Path, released: Path | None, visible_only: bool = False):
    import nbformat

    nb = nbformat.read(path, as_version=4)
    rel = nbformat.read(released, as_version=4) if released and released.exists() else None
    from .integrity import forbidden_in

    tests, known, stubs, manual, forbidden, rel_cells = [], {}, {}, [], [], {}
    for cell in nb.cells:
        meta = nbgrader_meta(cell)
        if cell_role(cell) == "test":
            forbidden += [f for f in forbidden_in(cell.source) if f not in forbidden]
        if cell_role(cell) == "answer" and meta.get("grade"):
            manual.append((meta["grade_id"], float(meta.get("points", 0) or 0)))
        if cell_role(cell) == "test":
            source = _visible(cell.source) if visible_only else cell.source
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
    return SourceNotebook(path.stem, nb, tests, known, stubs, manual, forbidden, rel_cells, rel)


def load_assignment(course: Path, assignment: str, visible_only: bool = False) -> Assignment:
    """Read ``solutions/<assignment>`` (and its release, to recognise edited test cells)."""
    folder = require_assignment(Path(course), assignment)
    names = source_notebooks(Path(course), assignment)
    sources = {nb: load_source_notebook(folder / f"{nb}.ipynb",
                                        Path(course) / RELEASE_DIR / assignment / f"{nb}.ipynb",
                                        visible_only)
               for nb in names}
    return Assignment(assignment, folder, names, sources, visible_only)


# --------------------------------------------------------------------------------------------
# one student's notebook
@dataclass
class GradeOptions:
    """Settings of one grading run (the command line's options)."""

    jobs: int = 0
    seed: str | None = None
    cell_timeout: int = 30
    notebook_timeout: int = 300
    progress: bool = True
    sandbox: bool = True
    limits: object = None  # sandbox.Limits; None: the defaults
    #: the class gradebook (SQLAlchemy URL); None: $ROTATIONS_DB_URL, else OUT/gradebook.db
    db_url: str | None = None
    #: roster.csv: every student on it gets a row (missing when nothing came in)
    roster: Path | None = None
    #: False: re-grade everyone even if an interrupted run of the same SUBMISSIONS and OUT
    #: had recorded some students already
    resume: bool = True
    #: folders a kernel without a sandbox must not see besides the course checkout
    hide: tuple = ()
    #: where the feedback pages load MathJax from (None: its CDN); set by grade_submissions
    mathjax_url: str | None = None


def _read_regular_file(path: Path, limit: int) -> bytes:
    """The bytes of ``path`` if it is a regular file of at most ``limit`` bytes; never
    follows a symbolic link (``ValueError`` saying what it is instead)."""
    try:
        fd = os.open(path, os.O_RDONLY | os.O_NOFOLLOW | os.O_NONBLOCK)
    except OSError as exc:
        if exc.errno == errno.ELOOP:
            raise ValueError("a symbolic link, not a file: not followed") from None
        raise ValueError(f"cannot be opened ({exc.strerror})") from None
    with os.fdopen(fd, "rb") as fh:
        info = os.fstat(fh.fileno())
        if not stat.S_ISREG(info.st_mode):
            raise ValueError("not a regular file")
        if info.st_size == 0:
            raise ValueError("the file is empty")
        if info.st_size > limit:
            raise ValueError(f"the file is {info.st_size / 1e6:.0f} MB, more than a notebook "
                             f"can be (at most {limit / 1e6:.0f} MB, saved outputs included)")
        return fh.read(limit + 1)


def _strip_outputs(data: dict) -> None:
    """Drop saved outputs (the grader runs the notebook itself) of nbformat 3 and 4 cells,
    and cell metadata that is not a mapping."""
    cells = data.get("cells") if isinstance(data.get("cells"), list) else []
    for sheet in data.get("worksheets") or []:
        if isinstance(sheet, dict) and isinstance(sheet.get("cells"), list):
            cells = cells + sheet["cells"]
    for cell in cells:
        if isinstance(cell, dict):
            meta = cell.get("metadata")
            if not isinstance(meta, dict):  # a metadata nbformat would refuse: none
                cell["metadata"] = {}
            elif "nbgrader" in meta and not isinstance(meta["nbgrader"], dict):
                del meta["nbgrader"]
            if "outputs" in cell:
                cell["outputs"] = []
            for key in ("execution_count", "prompt_number"):
                if key in cell:
                    cell[key] = None
            cell.pop("attachments", None)


def _clean_metadata(nb) -> int:
    """Make each cell's metadata what the grader can read: a mapping, with an ``nbgrader``
    mapping whose ``grade_id`` is text, or none.  Returns how many cells needed it."""
    fixed = 0
    for cell in nb.cells:
        meta = cell.get("metadata")
        if not isinstance(meta, dict):
            cell["metadata"], fixed = {}, fixed + 1
            continue
        if "nbgrader" not in meta:
            continue
        nbg = meta["nbgrader"]
        if not isinstance(nbg, dict) or not isinstance(nbg.get("grade_id", ""), str):
            del meta["nbgrader"]
            fixed += 1
    if not isinstance(nb.get("metadata"), dict):
        nb["metadata"], fixed = {}, fixed + 1
    return fixed


def read_notebook_file(path: Path):
    """The notebook at ``path`` (nbformat 4, saved outputs dropped); ``ValueError`` saying why
    when it is unreadable.  Only a regular file is read (a symbolic link is refused), and no
    error quotes the file's content.  What counts against the bounds is what runs: the file
    may hold up to :data:`MAX_NOTEBOOK_BYTES` of saved outputs, its cells' source at most
    :data:`MAX_SOURCE_BYTES`."""
    import json

    import nbformat

    raw = _read_regular_file(Path(path), MAX_NOTEBOOK_BYTES)
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise ValueError(f"not UTF-8 text ({exc.reason} at byte {exc.start})") from None
    del raw
    try:
        data = json.loads(text)
    except json.JSONDecodeError as exc:
        raise ValueError(f"not a Jupyter notebook (not JSON: {exc.msg} at line {exc.lineno}, "
                         f"column {exc.colno})") from None
    except RecursionError:
        raise ValueError("not a Jupyter notebook (JSON nested too deeply)") from None
    del text
    if not isinstance(data, dict) or not isinstance(data.get("nbformat"), int):
        raise ValueError("not a Jupyter notebook (no nbformat version)")
    _strip_outputs(data)
    try:
        nb = nbformat.reads(json.dumps(data), as_version=4)
    except Exception as exc:  # noqa: BLE001 - nbformat's messages may quote the content
        raise ValueError(f"not a Jupyter notebook nbformat can read ({type(exc).__name__})"
                         ) from None
    if not isinstance(nb.get("cells"), list):
        raise ValueError("not a Jupyter notebook (no list of cells)")
    size = 0
    for cell in nb.cells:
        if not isinstance(cell, dict) or not isinstance(cell.get("source", ""), str):
            raise ValueError("not a Jupyter notebook (a cell without source text)")
        size += len(cell.get("source", ""))
    if size > MAX_SOURCE_BYTES:
        raise ValueError(f"its cells hold {size / 1e6:.1f} MB of code and text, more than a "
                         f"notebook can (at most {MAX_SOURCE_BYTES / 1e6:.0f} MB)")
    _clean_metadata(nb)
    return nb


def _cell_key(cell) -> tuple[str, str]:
    """A cell's type and source with its whitespace normalised (to recognise copies)."""
    lines = (" ".join(line.split()) for line in str(cell.get("source", "")).splitlines())
    return cell.get("cell_type", ""), "\n".join(x for x in lines if x)


def _similarity(a: str, b: str) -> float:
    import difflib

    return difflib.SequenceMatcher(None, a, b, autojunk=False).ratio()


def prepare_submission(nb, source: SourceNotebook) -> list[str]:
    """Read the submission's cells as the release defines them; returns flags saying what
    was restored.  The submission is changed in place.

    - A cell carrying a grade id of the release gets the release's nbgrader metadata (points,
      roles and checksums are the instructor's, whatever the student's copy says); a cell
      with nbgrader metadata the release does not know is the student's own cell.
    - Cells without nbgrader metadata (a solved notebook pasted into a fresh notebook) are
      matched to the release's cells whose grade ids are missing: by content (a copied test
      or instruction cell is recognised as the release's), and each answer by its place
      between recognised cells, so a written answer still reaches its slot.
    """
    import copy
    import difflib

    rel = source.released if source.released is not None else source.nb
    if rel is None:
        return []
    released = {nbgrader_meta(c).get("grade_id"): c for c in rel.cells
                if nbgrader_meta(c).get("grade_id")}
    flags, restored = [], []
    for cell in nb.cells:
        meta = cell.get("metadata", {})
        gid = nbgrader_meta(cell).get("grade_id")
        if gid in released:
            want = copy.deepcopy(dict(nbgrader_meta(released[gid])))
            if dict(meta.get("nbgrader", {})) != want and gid not in restored:
                restored.append(gid)
            meta["nbgrader"] = want
        elif "nbgrader" in meta:
            del meta["nbgrader"]
    if restored:
        flags.append("metadata-restored:" + ",".join(restored))

    present = {nbgrader_meta(c).get("grade_id") for c in nb.cells} - {None}
    absent = {gid for gid in released if gid not in present}
    if not absent:
        return flags
    rel_keys = [_cell_key(c) for c in rel.cells]
    mine = [c for c in nb.cells]
    stu_keys = [("#", nbgrader_meta(c)["grade_id"]) if nbgrader_meta(c).get("grade_id")
                else _cell_key(c) for c in mine]
    matched: list[str] = []

    def take(rel_cell, cell) -> None:
        gid = nbgrader_meta(rel_cell)["grade_id"]
        cell.setdefault("metadata", {})["nbgrader"] = copy.deepcopy(dict(nbgrader_meta(rel_cell)))
        absent.discard(gid)
        matched.append(gid)

    ops = difflib.SequenceMatcher(None, rel_keys, stu_keys, autojunk=False).get_opcodes()
    for op, i1, i2, j1, j2 in ops:
        if op == "equal":
            for rel_cell, cell in zip(rel.cells[i1:i2], mine[j1:j2], strict=True):
                if nbgrader_meta(rel_cell).get("grade_id") in absent:
                    take(rel_cell, cell)
        elif op == "replace":
            free = [c for c in mine[j1:j2] if not nbgrader_meta(c).get("grade_id")]
            for rel_cell in rel.cells[i1:i2]:
                gid = nbgrader_meta(rel_cell).get("grade_id")
                if gid not in absent:
                    continue
                same = [c for c in free if c.get("cell_type") == rel_cell.get("cell_type")]
                if not same:
                    continue
                stub = _cell_key(rel_cell)[1]
                best = max(same, key=lambda c: _similarity(stub, _cell_key(c)[1]))
                if cell_role(rel_cell) != "answer" and _similarity(
                        stub, _cell_key(best)[1]) < 0.6:
                    continue  # an instruction or test cell only when it looks like one
                take(rel_cell, best)
                free = free[free.index(best) + 1:]  # the student's order is kept
    if matched:
        flags.append("matched-by-content:" + ",".join(matched))
    return flags


def kernel_library(where: Path) -> Path:
    """A folder holding only ``autograder/kernel`` (and an empty ``autograder`` package): all
    of the course a kernel may import; and, as its ``sitecustomize``, the kernel's start-up
    (:mod:`autograder.kernel.startup`), which hides the course from a kernel without a
    sandbox."""
    lib = where / "kernel-lib"
    if not (lib / "sitecustomize.py").exists():
        pkg = lib / "autograder"
        here = Path(__file__).resolve().parents[1] / "kernel"
        shutil.copytree(here, pkg / "kernel", ignore=shutil.ignore_patterns("__pycache__"),
                        dirs_exist_ok=True)
        (pkg / "__init__.py").write_text('"""The kernel side of the course\'s grading only."""\n')
        shutil.copyfile(here / "startup.py", lib / "sitecustomize.py")
    return lib


def _payload_outcomes(run_cell, gid: str):
    for payload in reversed(run_cell.payloads if run_cell else []):
        if isinstance(payload, dict) and payload.get("cell") == gid and isinstance(
                payload.get("outcomes"), list):
            return payload["outcomes"]
    return None


def _verdict_outputs(verdict) -> list[dict]:
    """The outputs of a graded test cell, scored by ``nbgrader.utils.determine_grade`` exactly
    as the judge scored it: an error for 0, nothing but text for full points, the score as the
    last result for partial credit."""
    text = {"output_type": "stream", "name": "stdout", "text": verdict.message + "\n"}
    if verdict.passed or verdict.points <= 0:
        return [text]
    if verdict.score <= 0:
        return [{"output_type": "error", "ename": "TestFailed",
                 "evalue": f"{verdict.score:g} of {verdict.points:g} points",
                 "traceback": verdict.message.splitlines() or ["failed"]}]
    return [text, {"output_type": "execute_result", "execution_count": None, "metadata": {},
                   "data": {"text/plain": repr(float(verdict.score))}}]


def _cell(cell_dict):
    import nbformat

    return nbformat.from_dict(cell_dict)


def _with_release_meta(cell, source: SourceNotebook, gid: str):
    """``cell`` with the instructor's nbgrader metadata of ``gid`` (the released cell's, with
    its checksum: nbgrader's "No response." holds exactly when the source is unchanged)."""
    import copy

    ref = source.released_cells.get(gid)
    meta = nbgrader_meta(ref) if ref is not None else {}
    if not meta:  # no release: the source notebook's cell
        meta = next((nbgrader_meta(c) for c in source.nb.cells
                     if nbgrader_meta(c).get("grade_id") == gid), {})
    cell.metadata = {k: v for k, v in dict(cell.get("metadata") or {}).items()
                     if isinstance(k, str) and k != "nbgrader"}
    cell.metadata["nbgrader"] = copy.deepcopy(dict(meta))
    return cell


def feedback_notebook(asm, run, verdicts: dict, source: SourceNotebook):
    """The notebook as graded: the student's cells with their outputs, the visible part of each
    test cell and its verdict; no hidden test code, inputs or probes.

    It is also the autograded notebook nbgrader's ``SaveAutoGrades``, formgrader and
    ``generate_feedback`` read, so every cell of the source with nbgrader metadata is in it
    exactly once, with the instructor's metadata: each test cell (its outputs score what the
    judge gave, see :func:`_verdict_outputs`), each answer cell (the student's first copy that
    differs from the release, else the first; a deleted one as released, so it scores "No
    response."). The student's other cells carry no nbgrader metadata."""
    import nbformat

    nb = nbformat.from_dict(nbformat.v4.new_notebook())
    nb.metadata = dict(asm.nb.metadata)
    sources = {gid: src for gid, _, src in source.tests}
    order = {}  # grade_id -> position in the source
    answers = set()
    for i, c in enumerate(source.nb.cells):
        gid = nbgrader_meta(c).get("grade_id")
        if isinstance(gid, str) and gid:
            order.setdefault(gid, i)
            if cell_role(c) == "answer":
                answers.add(gid)
    chosen = {}
    for cell, where in zip(asm.nb.cells, asm.origin, strict=True):
        gid = nbgrader_meta(cell).get("grade_id") if where == "student" else None
        if isinstance(gid, str) and gid in answers:
            changed = cell.get("source", "").strip() != source.stub_answers.get(gid, "").strip()
            if gid not in chosen or (changed and not chosen[gid][1]):
                chosen[gid] = (id(cell), changed)
    placed = []  # (cell, grade_id or None)
    for index, (cell_in, where) in enumerate(zip(asm.nb.cells, asm.origin, strict=True)):
        cell = _cell(dict(cell_in))
        gid = None
        if where.startswith("test:"):
            gid = where[5:]
            cell.source = _visible(sources[gid]).rstrip() + "\n"
            cell.outputs = [nbformat.from_dict(o) for o in _verdict_outputs(verdicts[gid])]
            cell.execution_count = None
            cell = _with_release_meta(cell, source, gid)
        else:
            if cell.cell_type == "code":
                ran = run.cells.get(index) if run else None
                cell.outputs = list(ran.outputs) if ran else []
                cell.execution_count = None
            if where == "student":
                mine = nbgrader_meta(cell_in).get("grade_id")
                keep = isinstance(mine, str) and chosen.get(mine, (None,))[0] == id(cell_in)
                unchanged = keep and not chosen[mine][1]
                if cell.cell_type == "markdown" and not unchanged:
                    cell.source = student_markdown(cell.source)
                if keep:
                    gid = mine
                    cell = _with_release_meta(cell, source, gid)
                else:
                    cell.metadata = {k: v for k, v in dict(cell.get("metadata") or {}).items()
                                     if isinstance(k, str) and k != "nbgrader"}
            else:
                mine = nbgrader_meta(cell).get("grade_id")
                gid = mine if isinstance(mine, str) else None
        placed.append((cell, gid))
    for gid in sorted(answers - set(chosen), key=lambda g: order[g]):
        ref = source.released_cells.get(gid)
        if ref is None:
            continue
        stub = _with_release_meta(_cell(dict(ref)), source, gid)
        if stub.cell_type == "code":
            stub.outputs, stub.execution_count = [], None
        at = next((i for i, (_, g) in enumerate(placed)
                   if g in order and order[g] > order[gid]), len(placed))
        placed.insert(at, (stub, gid))
    nb.cells = [c for c, _ in placed]
    return nbformat.from_dict(nb)  # NotebookNode all the way down (outputs came as dicts)


@dataclass
class _NotJudged:
    """The verdict on a test cell of a notebook that could not be graded."""

    grade_id: str
    points: float
    message: str
    score: float = 0.0
    passed: bool = False


def not_graded_notebook(source: SourceNotebook, status: str, detail: str, flags: list[str],
                        sandboxed: bool = True):
    """The graded notebook of a submission that could not be graded (unreadable, corrupted
    metadata, a grader error): the release with every test cell at 0 saying why."""
    import nbformat

    stub = nbformat.v4.new_notebook()
    stub.cells = [nbformat.from_dict(dict(c)) for c in source.released_cells.values()
                  if cell_role(c) == "answer"]
    asm = assemble(stub, source.nb, {gid: "" for gid, _, _ in source.tests})
    why = f"not graded ({status}): {detail}" if detail else f"not graded ({status})"
    verdicts = {gid: _NotJudged(gid, points, why) for gid, points, _ in source.tests}
    nb = feedback_notebook(asm, None, verdicts, source)
    tests = {gid: (0.0, points) for gid, points, _ in source.tests}
    return set_notes(nb, score_note(source, tests, status, detail), flags, sandboxed)


#: Cell metadata key of the cells the grader adds (``{"role": "score" | "instructor"}``).
NOTE_KEY = "rotations"


def _note_cell(role: str, text: str):
    import nbformat

    cell = nbformat.v4.new_markdown_cell(text)
    cell.metadata[NOTE_KEY] = {"role": role}
    cell.pop("id", None)
    cell["id"] = f"rotations-{role}"
    return cell


def _points(n: float) -> str:
    return f"{n:g} point" + ("" if n == 1 else "s")


def score_note(source: SourceNotebook, tests: dict, status: str = "graded",
               detail: str = "") -> str:
    """The score at the head of every graded page: the total and the points of each task."""
    auto = sum(score for score, _ in tests.values())
    auto_max = sum(p for _, p, _ in source.tests)
    manual = sum(p for _, p in source.manual)
    head = f"**Score: {auto:g} / {auto_max + manual:g}**"
    if manual:
        head += (f" (autograded tests {auto:g} / {auto_max:g}; the written answers, "
                 f"{_points(manual)}, are graded by hand)")
    lines = [head, ""]
    if status != "graded":
        lines += [f"Status: {plain_markdown(status)}" + (f": {plain_markdown(detail)}"
                                                         if detail else ""), ""]
    lines += ["| task | points |", "|---|---|"]
    for gid, points, _ in source.tests:
        score = tests.get(gid, (0.0, points))[0]
        lines.append(f"| {plain_markdown(gid)} | {score:g} / {points:g} |")
    for gid, points in source.manual:
        lines.append(f"| {plain_markdown(gid)} (written answer) | graded by hand, "
                     f"{_points(points)} |")
    return "\n".join(lines)


def instructor_note(flags: list[str], sandboxed: bool) -> str:
    """What the judge noticed, for the instructor (formgrader), never in a student's feedback."""
    lines = ["**For the instructor** (not in the student's feedback): graded by the course's "
             "judge, " + ("the kernel in the bubblewrap sandbox." if sandboxed else
                          "**the kernel without a sandbox** (unsandboxed).")]
    shown = [f for f in flags if f != "needs-manual-grade"]
    lines += ["", "Flags: " + ("; ".join(plain_markdown(f) for f in shown) if shown else "none")]
    return "\n".join(lines)


def set_notes(nb, score_text: str | None = None, flags: list[str] | None = None,
              sandboxed: bool = True):
    """Put (or replace) the score cell and the instructor's cell at the top of ``nb``."""
    keep = {}
    for cell in nb.cells:
        role = (cell.get("metadata", {}).get(NOTE_KEY) or {}).get("role")
        if role:
            keep[role] = cell
    cells = [c for c in nb.cells if not (c.get("metadata", {}).get(NOTE_KEY) or {}).get("role")]
    head = []
    if score_text is not None:
        head.append(_note_cell("score", score_text))
    elif "score" in keep:
        head.append(keep["score"])
    if flags is not None:
        head.append(_note_cell("instructor", instructor_note(flags, sandboxed)))
    elif "instructor" in keep:
        head.append(keep["instructor"])
    nb.cells = head + cells
    return nb


def without_instructor_notes(nb):
    """``nb`` as a student may read it: the instructor's cell removed (in place)."""
    nb.cells = [c for c in nb.cells
                if (c.get("metadata", {}).get(NOTE_KEY) or {}).get("role") != "instructor"]
    return nb


def render_html(nb, mathjax_url: str | None = None) -> str:
    """Feedback HTML of a graded notebook. Nothing of the student's renders as HTML: their
    markdown is escaped (:func:`feedback_notebook`) and only text and PNG/JPEG outputs are kept
    (:mod:`autograder.grading.execute`); the instructor's markdown renders as written.
    Formulas are typeset by MathJax 3 from ``mathjax_url`` (the course's local copy beside the
    pages, :func:`autograder.grading.mathjax.feedback_url`), else from its CDN."""
    import copy

    from . import mathjax

    exporter = mathjax.feedback_exporter(mathjax_url)
    body, _ = exporter.from_notebook_node(without_instructor_notes(copy.deepcopy(nb)),
                                          resources={"mathjax_cdn": mathjax.CDN})
    return body


def _kernel_env(lib_inside: Path, hide: list[str] | None = None) -> dict:
    """The kernel's variables: its library, and (a kernel without a sandbox) the folders its
    start-up hides so that it sees what a sandboxed one does."""
    from ..kernel.startup import HIDE_ENV

    env = {"PYTHONPATH": str(lib_inside), "MPLBACKEND": "Agg", "PYTHONUNBUFFERED": "1"}
    if hide:
        env[HIDE_ENV] = os.pathsep.join(hide)
    return env


def hidden_from_kernels(*more) -> list[str]:
    """What a kernel without a sandbox must not see: the course checkout (its reference
    package, checks and solutions; the environment inside it stays visible) and ``more``."""
    from ..course import REPO_ROOT

    return [str(Path(p).resolve()) for p in (REPO_ROOT, *more) if p]


def submitted_work(student_nb, source: SourceNotebook) -> str:
    """A digest of the code the student wrote (the cells that run as theirs): the same
    notebook always gets the same hidden cases, a changed one gets new ones."""
    import hashlib

    asm = assemble(student_nb, source.nb, {gid: "" for gid, _, _ in source.tests})
    digest = hashlib.sha256()
    for cell, where in zip(asm.nb.cells, asm.origin, strict=True):
        if where == "student" and cell.get("cell_type") == "code":
            digest.update(cell.get("source", "").strip().encode("utf-8", "surrogatepass"))
            digest.update(b"\0")
    return digest.hexdigest()


def start_student_kernel(folder: Path, nb_name: str, student_nb, scratch: Path,
                         opts: GradeOptions, lib: Path, display_types: list[str] | None = None):
    """Fill the student's scratch folder (the support files of the assignment's ``folder`` and
    the notebook) and start its kernel there: (KernelManager, client, flags).
    ``display_types``: see :func:`autograder.grading.sandbox.start_kernel`."""
    from . import sandbox as sb

    scratch.mkdir(parents=True, exist_ok=True)
    for item in folder.iterdir():  # the assignment's support files, not its notebooks
        if item.suffix != ".ipynb" and not item.name.startswith(".") and item.is_file():
            shutil.copyfile(item, scratch / item.name)
    import nbformat

    nbformat.write(student_nb, scratch / f"{nb_name}.ipynb")
    limits = opts.limits or sb.Limits()
    flags: list[str] = []
    log = scratch.parent / f"{scratch.name}.kernel.log"  # outside scratch: out of its reach
    if opts.sandbox:
        km, kc = sb.start_kernel(scratch, limits, sandbox=True, log=log,
                                 env=_kernel_env(KERNEL_MOUNT), extra_ro={lib: KERNEL_MOUNT},
                                 display_types=display_types)
    else:
        km, kc = sb.start_kernel(scratch, limits, sandbox=False, log=log,
                                 env=_kernel_env(lib, hidden_from_kernels(*opts.hide)),
                                 display_types=display_types)
        flags.append("unsandboxed")
    return km, kc, flags


def grade_notebook(info: Assignment, nb_name: str, student_id: str, student_nb, scratch: Path,
                   opts: GradeOptions, solution: dict, lib: Path, *, plans: dict | None = None,
                   kernel=None) -> dict:
    """Grade one notebook of one student; returns the row's fields plus the feedback.

    ``plans`` (grade id -> plan) replaces planning against ``solution``; ``kernel`` (a future
    of :func:`start_student_kernel`, started by the caller) replaces starting the kernel."""
    from ..cases import grading_student
    from . import sandbox as sb
    from .execute import run_cells
    from .integrity import static_flags
    from .judge import judge_cell, plan_cell

    start = time.perf_counter()
    src = info.sources[nb_name]
    work = submitted_work(student_nb, src)

    def ctx():  # hidden cases for this student and this code, from the grader's seed
        return (contextlib.nullcontext() if info.visible_only
                else grading_student(opts.seed, student_id, work))

    if plans is None:
        with ctx():
            plans = {gid: plan_cell(gid, source, solution) for gid, _, source in src.tests}
    asm = assemble(student_nb, src.nb, {gid: p.harness_source() for gid, p in plans.items()})

    limits = opts.limits or sb.Limits()
    km, kc, flags = (kernel.result() if kernel is not None else
                     start_student_kernel(info.folder, nb_name, student_nb, scratch, opts, lib))
    try:
        code = {i: c.source for i, c in enumerate(asm.nb.cells) if c.cell_type == "code"}
        run = run_cells(km, kc, code, opts.cell_timeout, opts.notebook_timeout,
                        output_kb=getattr(limits, "output_kb", 256))
    finally:
        sb.stop_kernel(km)

    # the kernel is gone: judge
    verdicts = {}
    with ctx():
        for gid, points, source in src.tests:
            index = asm.origin.index(f"test:{gid}")
            outcomes = _payload_outcomes(run.cells.get(index), gid)
            verdicts[gid] = judge_cell(plans[gid], source, points, outcomes)
    if run.kernel_died:
        flags.append("kernel-died")
    if any(c.truncated for c in run.cells.values()):
        flags.append("output-cut")
    flags += [f"duplicated:{g}" for g in asm.duplicates]
    flags += sandbox_flags(run, asm, str(km.home))
    flags += [f for f in sb.bounds_hit(km) if f not in flags]  # the sandbox's cgroups, watcher
    answered = {nbgrader_meta(c).get("grade_id"): c.source for c in student_nb.cells}
    if any(gid in answered and answered[gid].strip() != src.stub_answers.get(gid, "").strip()
           for gid, _ in src.manual):
        flags.append("needs-manual-grade")  # a written answer waits for the instructor
    student_code = [c.source for c, w in zip(asm.nb.cells, asm.origin, strict=True)
                    if w == "student" and c.cell_type == "code"]
    flags += static_flags(student_code, src.forbidden)
    feedback = feedback_notebook(asm, run, verdicts, src)
    score = sum(v.score for v in verdicts.values())
    cell_timed_out = any(c.status == "timeout" for c in run.cells.values())
    status = "timeout" if (run.timed_out or cell_timed_out) and not run.kernel_died else "graded"
    detail = ""
    if run.stuck:
        detail = ("a cell ran out of time and could not be interrupted (does it catch "
                  "KeyboardInterrupt?); the cells after it did not run")
    elif run.timed_out or cell_timed_out:
        detail = "a cell or the notebook ran out of time; the cells before kept their points"
    elif run.kernel_died:
        detail = "the kernel died; the cells that finished before kept their points"
    tests = {gid: (v.score, v.points) for gid, v in verdicts.items()}
    set_notes(feedback, score_note(src, tests, status, detail), flags, sandboxed=opts.sandbox)
    return dict(status=status, score=score, flags=flags, detail=detail, tests=tests,
                messages={gid: v.message for gid, v in verdicts.items()},
                executed=feedback, seconds=time.perf_counter() - start)


#: What an error in a student's cell says about the sandbox's bounds (flag, words to find).
SANDBOX_SIGNS = (
    ("sandbox:memory-limit", ("MemoryError", "Cannot allocate memory", "Unable to allocate")),
    ("sandbox:file-size-limit", ("File too large",)),
    ("sandbox:process-limit", ("Resource temporarily unavailable", "can't start new thread")),
    ("sandbox:read-only", ("Read-only file system",)),
    ("sandbox:no-network", ("Network is unreachable", "Connection refused",
                            "Temporary failure in name resolution", "Name or service not known",
                            "gaierror")),
    ("sandbox:permission-denied", ("Permission denied", "Operation not permitted")),
)


def sandbox_flags(run, asm, scratch: str) -> list[str]:
    """Flags for the bounds the student's own cells ran into (as their errors say)."""
    found = []
    for index, cell_run in run.cells.items():
        if not asm.origin[index] == "student":
            continue
        for out in cell_run.outputs:
            if out.get("output_type") != "error":
                continue
            text = f"{out.get('ename', '')}: {out.get('evalue', '')}"
            for flag, signs in SANDBOX_SIGNS:
                if any(sign in text for sign in signs) and flag not in found:
                    found.append(flag)
            paths = re.findall(r"'(/[^']+)'", text)
            if ("No such file or directory" in text and any(
                    not p.startswith(scratch) for p in paths)
                    and "sandbox:not-visible" not in found):
                found.append("sandbox:not-visible")
    return found


# --------------------------------------------------------------------------------------------
# intake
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


@dataclass
class Submission:
    student_id: str
    work_id: str
    to_grade: dict[str, Path] = field(default_factory=dict)
    flags: dict[str, list[str]] = field(default_factory=dict)
    decided: dict[str, Row] = field(default_factory=dict)


def _candidates(folder: Path, links: list[str] | None = None) -> list[Path]:
    """The notebooks of a student's folder: regular files only, found without following a
    symbolic link (a link could reach the solutions, another student or any file of the
    grader's); the links met are added to ``links`` (relative paths)."""
    found = []
    for root, dirs, names in os.walk(folder, followlinks=False):
        here = Path(root)
        for name in list(dirs):
            if (here / name).is_symlink():
                dirs.remove(name)
                if links is not None:
                    links.append((here / name).relative_to(folder).as_posix())
            elif name in NOT_STUDENTS:
                dirs.remove(name)
        for name in names:
            p = here / name
            if p.is_symlink():
                if links is not None:
                    links.append(p.relative_to(folder).as_posix())
                continue
            if name.endswith(".ipynb") and name not in NOT_STUDENTS:
                found.append(p)
    return sorted(found, key=lambda p: (len(p.relative_to(folder).parts), str(p)))


#: What browsers, Jupyter, the LMSs and people add to a notebook's name when they copy it.
_COPY_MARKS = re.compile(
    r"(^copy[ _-]*of[ _-]+)|([ _-]*\(\d+\)$)|([ _-]*copy\d*$)|([ _-]*checkpoint$)"
    r"|([ _-]+\d{1,2}$)", re.I)


def notebook_key(stem: str, copy_marks: bool = False) -> str:
    """A notebook's name as a person means it: case, spaces, underscores and dashes ignored;
    with ``copy_marks`` also the marks of a copy (``Copy of ``, `` (1)``, ``-Copy1``,
    Canvas's ``-1``)."""
    text = stem.strip()
    while copy_marks:
        shorter = _COPY_MARKS.sub("", text).strip()
        if shorter == text or not shorter:
            break
        text = shorter
    return loose_key(text)


def _work(nb, stubs: dict[str, str]) -> tuple[int, int]:
    """How much work a notebook holds: answer cells changed from the released stub, then the
    characters written in them and in the student's own cells."""
    changed, written = set(), 0
    for cell in nb.cells:
        gid = nbgrader_meta(cell).get("grade_id")
        text = str(cell.get("source", "")).strip()
        if gid in stubs:
            if text != stubs[gid].strip():
                changed.add(gid)
                written += len(text)
        elif not gid:
            written += len(text)
    return len(changed), written


def work_done(path: Path, stubs: dict[str, str], source=None) -> tuple[int, int]:
    """How much work the notebook at ``path`` holds (see :func:`_work`); (-1, 0) when it is
    unreadable.  With ``source`` the cells are first read as the release defines them."""
    try:
        nb = read_notebook_file(path)
    except (ValueError, OSError):
        return -1, 0
    if source is not None:
        prepare_submission(nb, source)
    return _work(nb, stubs)


def match_notebooks(folder: Path, info):
    """Map each expected notebook to a file of ``folder``, and flags saying how.

    Names are compared as a person means them (:func:`notebook_key`: ``00 rotation
    matrices.ipynb``, ``00-rotation-matrices (1).ipynb``, ``Copy of 00_Rotation_Matrices.ipynb``
    are all ``00-rotation-matrices``).  Among the files of one notebook the one holding the
    most work is graded (:func:`_work`; the exact name, then the newest, on a tie).  When
    exactly one notebook is missing and exactly one file is left, that file is graded.  Every
    other file is named in a flag (``also-handed-in:``, ``unmatched:``), and so is every
    symbolic link (``link-not-followed:``): nothing handed in goes unmentioned.
    """
    if not isinstance(info, Assignment):  # a list of notebook names: no stubs to compare with
        info = Assignment("?", Path(folder), list(info),
                          {nb: SourceNotebook(nb, None, [], {}, {}) for nb in info})
    links: list[str] = []
    cands = _candidates(folder, links)
    chosen: dict[str, Path] = {}
    flags: dict[str, list[str]] = {nb: [] for nb in info.notebooks}
    keys = {nb: notebook_key(nb) for nb in info.notebooks}
    # each file to the notebook whose name its own contains, the longest name first
    owner: dict[Path, str] = {}
    for p in cands:
        key, bare = notebook_key(p.stem), notebook_key(p.stem, copy_marks=True)
        hits = [nb for nb in info.notebooks if keys[nb] and keys[nb] in key]
        if hits:
            owner[p] = max(hits, key=lambda nb: (key == keys[nb], bare == keys[nb],
                                                 len(keys[nb])))
    left = [p for p in cands if p not in owner]
    rel = lambda p: p.relative_to(folder).as_posix()  # noqa: E731
    for nb in info.notebooks:
        close = [p for p in cands if owner.get(p) == nb]
        if not close:
            continue
        src = info.sources[nb]
        pick = max(close, key=lambda p: (work_done(p, src.stub_answers,
                                                   src if src.nb is not None else None),
                                         p.name == f"{nb}.ipynb", p.stat().st_mtime, str(p)))
        chosen[nb] = pick
        flags[nb] += [f"also-handed-in:{rel(other)}" for other in close if other != pick]
    missing = [nb for nb in info.notebooks if nb not in chosen]
    if len(missing) == 1 and len(left) == 1:
        chosen[missing[0]] = left.pop()
    for nb, path in chosen.items():
        if path.name != f"{nb}.ipynb":
            flags[nb].insert(0, f"renamed:{rel(path)}")
    if left:
        unmatched = "unmatched:" + ",".join(rel(p) for p in left)
        for nb in [nb for nb in info.notebooks if nb not in chosen] or info.notebooks[:1]:
            flags[nb].append(unmatched)
    for nb in info.notebooks[:1]:
        flags[nb] += [f"link-not-followed:{link}" for link in links]
    return chosen, flags


def changed_test_cells(nb, known: dict[str, set[str]]) -> list[str]:
    """Flags for the test cells the submission edited or deleted (the instructor's run anyway)."""
    seen: dict[str, str] = {}
    for cell in nb.cells:
        gid = nbgrader_meta(cell).get("grade_id")
        if gid in known and gid not in seen:
            seen[gid] = cell.get("source", "")
    out = []
    for gid, versions in known.items():
        if gid not in seen:
            out.append(f"deleted:{gid}")
        elif seen[gid].strip() not in versions:
            out.append(f"edited:{gid}")
    return out


def work_id_for(student_id: str, index: int, taken: set[str]) -> str:
    """A folder name for the student's scratch space (the id itself when it is safe)."""
    if SAFE_ID.match(student_id) and student_id not in taken:
        return student_id
    safe = re.sub(r"[^A-Za-z0-9_.@-]", "_", student_id).strip("._") or "student"
    return f"s{index:04d}-{safe}"


def student_name(folder_name: str) -> tuple[str, list[str]]:
    """The student id of a folder name, and flags: a name that is not UTF-8 (its bytes kept
    as ``\\xNN``) or holds control characters gets a printable alias."""
    flags = []
    try:
        folder_name.encode("utf-8")
        name = folder_name
    except UnicodeEncodeError:
        name = os.fsencode(folder_name).decode("utf-8", "backslashreplace")
        flags.append("folder-name-not-utf8")
    clean = re.sub(r"[\x00-\x1f\x7f]", lambda m: f"\\x{ord(m.group()):02x}", name)
    if clean != name and not flags:
        flags.append("folder-name-control-characters")
    return clean, flags


def intake(submissions: Path, info: Assignment) -> list[Submission]:
    """Every student folder of ``submissions`` (sorted by name), each with what to grade.

    A student folder that is a symbolic link is not read (its row says so); inside a folder
    only regular files are read (:func:`match_notebooks`)."""
    out: list[Submission] = []
    taken: set[str] = set()
    folders = sorted(p for p in submissions.iterdir()
                     if p.name not in NOT_STUDENTS and (p.is_dir() or p.is_symlink()))
    for index, folder in enumerate(folders):
        student, name_flags = student_name(folder.name)
        sub = Submission(student, work_id_for(student, index, taken))
        taken.add(sub.work_id)
        out.append(sub)
        if folder.is_symlink():
            for nb in info.notebooks:
                sub.decided[nb] = Row(student, info.name, nb, 0.0, info.max_score[nb],
                                      "invalid", name_flags + ["link-not-followed:."],
                                      detail="the student's folder is a symbolic link (not "
                                             "followed: it could point anywhere)")
            continue
        try:
            chosen, flags = match_notebooks(folder, info)
        except OSError as exc:
            for nb in info.notebooks:
                sub.decided[nb] = Row(student, info.name, nb, 0.0, info.max_score[nb], "error",
                                      name_flags + ["unreadable-folder"],
                                      detail=f"the folder cannot be read ({exc.strerror})")
            continue
        for nb in info.notebooks:
            flags[nb] = name_flags + flags[nb]
            sub.flags[nb] = flags[nb]
            path = chosen.get(nb)
            if path is None:
                sub.decided[nb] = Row(student, info.name, nb, 0.0, info.max_score[nb], "missing",
                                      flags[nb], detail=f"no {nb}.ipynb in the folder")
                continue
            try:
                parsed = read_notebook_file(path)
            except (ValueError, OSError) as exc:
                sub.decided[nb] = Row(student, info.name, nb, 0.0, info.max_score[nb], "invalid",
                                      flags[nb], detail=str(exc))
                continue
            prepared = prepare_submission(parsed, info.sources[nb])
            sub.flags[nb] = (flags[nb] + prepared
                             + changed_test_cells(parsed, info.sources[nb].known_tests))
            sub.to_grade[nb] = path
    return out


# --------------------------------------------------------------------------------------------
# the worker processes
def _grade_task(info, task, opts, solutions, lib: Path) -> dict:
    reply = {}
    for nb, path in task["notebooks"].items():
        # short paths: the kernel's ipc sockets live in scratch (Unix sockets: <= 107 bytes)
        scratch = Path(task["scratch_root"]) / f"{task['index']}-{len(reply)}"
        try:
            student_nb = read_notebook_file(Path(path))
            prepare_submission(student_nb, info.sources[nb])
            result = grade_notebook(info, nb, task["student_id"], student_nb, scratch, opts,
                                    solutions[nb], lib)
            try:
                result["html"] = render_html(result["executed"], opts.mathjax_url)
            except Exception as exc:  # noqa: BLE001 - feedback is secondary to the score
                result["html"] = None
                result["flags"].append(f"no-feedback:{type(exc).__name__}")
            result["executed"] = dict(result["executed"])
        except Exception as exc:  # noqa: BLE001 - a bug or an odd notebook: this student only
            result = dict(status="error", score=0.0, flags=["autograder-error"], tests={},
                          messages={}, detail=f"{type(exc).__name__}: {exc}"[:300], seconds=0.0,
                          executed=None, html=None)
        reply[nb] = result
    return reply


def _die_with_parent(parent_end, parent_pid: int | None) -> None:
    """A worker must not outlive the grader (``kill -9`` of it, a crash): close our copy of the
    parent's end of the pipe (so a dead parent means EOF) and ask Linux for SIGKILL when the
    parent dies (the worker's sandboxes die with the worker)."""
    if parent_end is not None:
        parent_end.close()
    if sys.platform.startswith("linux"):
        import ctypes

        with contextlib.suppress(OSError, AttributeError):
            ctypes.CDLL(None, use_errno=True).prctl(1, signal.SIGKILL)  # PR_SET_PDEATHSIG
    if parent_pid is not None and os.getppid() != parent_pid:  # it died before the request
        os._exit(1)


def _worker_main(conn, info, opts, solutions, work: str, lib: str, log_path: str,
                 parent_end=None, parent_pid: int | None = None) -> None:
    _die_with_parent(parent_end, parent_pid)
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # the parent stops us
    signal.signal(signal.SIGTERM, signal.SIG_DFL)  # not the parent's handler
    log = os.open(log_path, os.O_WRONLY | os.O_CREAT | os.O_APPEND, 0o600)
    os.dup2(log, 1)
    os.dup2(log, 2)
    os.close(log)
    while True:
        try:
            task = conn.recv()
        except EOFError:
            return
        if task is None:
            return
        conn.send(_grade_task(info, task, opts, solutions, Path(lib)))


def _kill_tree(proc) -> None:
    import psutil

    try:
        parent = psutil.Process(proc.pid)
        victims = parent.children(recursive=True) + [parent]
    except psutil.NoSuchProcess:
        victims = []
    for p in victims:
        with contextlib.suppress(psutil.NoSuchProcess):
            p.kill()
    psutil.wait_procs(victims, timeout=5)
    proc.join(timeout=5)


class _Slot:
    def __init__(self, index: int, spawn):
        self.index, self.spawn, self.generation = index, spawn, 0
        self.proc = self.conn = None
        self.task: dict | None = None
        self.started = 0.0
        self.start()

    def start(self) -> None:
        self.proc, self.conn = self.spawn(self.index, self.generation)
        self.generation += 1

    def restart(self) -> None:
        _kill_tree(self.proc)
        self.conn.close()
        self.task = None
        self.start()

    def stop(self) -> None:
        with contextlib.suppress(BrokenPipeError, OSError):
            self.conn.send(None)
        self.proc.join(timeout=10)
        if self.proc.is_alive():
            _kill_tree(self.proc)


def run_workers(info, tasks, opts, solutions, work: Path, lib: Path, on_done) -> None:
    """Grade ``tasks`` on ``opts.jobs`` worker processes; ``on_done(task, reply)`` per student."""
    ctx = multiprocessing.get_context("fork" if sys.platform.startswith("linux") else "spawn")

    def spawn(index: int, generation: int):
        parent_conn, child_conn = ctx.Pipe()
        log_path = work / f"worker{index}-{generation}.log"
        proc = ctx.Process(target=_worker_main, name=f"autograder-worker-{index}", daemon=True,
                           args=(child_conn, info, opts, solutions, str(work), str(lib),
                                 str(log_path), parent_conn, os.getpid()))
        proc.start()
        child_conn.close()
        return proc, parent_conn

    pending = deque(tasks)
    jobs = max(1, min(opts.jobs or os.cpu_count() or 1, len(tasks))) if tasks else 0
    slots = [_Slot(i, spawn) for i in range(jobs)]

    def failed(slot, status, flag, detail):
        return {nb: dict(status=status, score=0.0, flags=[flag], tests={}, messages={},
                         detail=detail, seconds=time.perf_counter() - slot.started,
                         executed=None, html=None)
                for nb in slot.task["notebooks"]}

    try:
        while pending or any(s.task for s in slots):
            for slot in slots:
                if slot.task is None and pending:
                    slot.task = pending.popleft()
                    slot.started = time.perf_counter()
                    slot.conn.send(slot.task)
            busy = [s for s in slots if s.task]
            ready = wait([s.conn for s in busy] + [s.proc.sentinel for s in busy], timeout=0.5)
            now = time.perf_counter()
            for slot in busy:
                if slot.conn in ready:
                    try:
                        reply = slot.conn.recv()
                    except (EOFError, OSError):
                        reply = None
                    if reply is not None:
                        task, slot.task = slot.task, None
                        on_done(task, reply)
                        continue
                if slot.proc.sentinel in ready or not slot.proc.is_alive():
                    task = slot.task
                    reply = failed(slot, "error", "worker-died",
                                   f"the grading process died (exit code {slot.proc.exitcode})")
                    slot.restart()
                    on_done(task, reply)
                elif now - slot.started > slot.task["hard_limit"]:
                    task = slot.task
                    reply = failed(slot, "timeout", "hard-timeout",
                                   f"grading took more than {task['hard_limit']:.0f} s")
                    slot.restart()
                    on_done(task, reply)
    finally:
        for slot in slots:
            if slot.task is None:
                slot.stop()
            else:
                _kill_tree(slot.proc)


# --------------------------------------------------------------------------------------------
# the whole run
def solutions_for(info: Assignment) -> dict[str, dict]:
    """The model solution's namespace of each notebook (run here once, before the workers)."""
    from .judge import SolutionError, solution_namespace

    try:
        return {nb: solution_namespace(src.nb, info.folder) for nb, src in info.sources.items()}
    except SolutionError as exc:
        raise UsageError(f"{info.name}: {exc}; fix solutions/{info.name} first") from None


def _check_sandbox(opts: GradeOptions) -> None:
    from .sandbox import sandbox_available

    if not opts.sandbox:
        print("warning: --no-sandbox: student code runs with your permissions; every row is "
              "flagged 'unsandboxed'", file=sys.stderr)
        return
    problem = sandbox_available()
    if problem:
        raise UsageError(f"cannot grade: {problem}. For code you "
                         "trust, --no-sandbox grades without the sandbox")


def _write_feedback(out: Path, student: str, nb: str, html: str | None, info, row: Row) -> None:
    from html import escape

    from ..report import replace_file

    dest = out / "feedback" / student / info.name  # nbgrader's layout (generate_feedback's)
    if html:
        replace_file(dest / f"{nb}.html", html)  # a full disk leaves the previous page
        return
    text = {
        "missing": f"No notebook {nb}.ipynb was found in your submission.",
        "invalid": f"Your {nb}.ipynb could not be read as a Jupyter notebook: {row.detail}.",
        "timeout": f"Grading {nb}.ipynb took too long and was stopped ({row.detail}). "
                   "Look for a loop that never ends.",
        "error": f"{nb}.ipynb could not be graded: {row.detail}.",
    }.get(row.status, row.detail)
    replace_file(
        dest / f"{nb}.html",
        "<!DOCTYPE html>\n<html><head><meta charset='utf-8'><title>"
        f"{escape(info.name)}: {escape(nb)}</title></head><body>\n"
        f"<h1>{escape(info.name)} / {escape(nb)}</h1>\n<p>Score: {row.score:g} / "
        f"{row.max_score:g} (status: {escape(row.status)})</p>\n<p>{escape(text)}</p>\n"
        "</body></html>\n")


def _safe_name(student: str) -> str:
    """The student's folder name for OUT/feedback (never a path out of it)."""
    if student in (".", "..") or "/" in student or "\x00" in student:
        return "_" + re.sub(r"[/\x00]", "_", student)
    return student


def _needs_intake(submissions: Path, roster) -> bool:
    """True unless SUBMISSIONS is already one folder per student (then it is read as it is)."""
    if roster is not None or submissions.is_file() or (submissions / "submitted").is_dir():
        return True
    return any(p.is_file() and p.suffix in (".ipynb", ".zip") for p in submissions.iterdir())


def _notebook_result(row: Row, result: dict | None):
    from .results import CellResult, NotebookResult

    result = result or {}
    cells = [CellResult(gid, pts, score, result.get("messages", {}).get(gid, ""))
             for gid, (score, pts) in result.get("tests", {}).items()]
    executed = result.get("executed")
    if executed is not None:
        import nbformat

        executed = set_notes(nbformat.from_dict(executed), flags=list(row.flags),
                             sandboxed="unsandboxed" not in row.flags)
    return NotebookResult(row.student_id, row.assignment, row.notebook, row.status, row.score,
                          row.max_score, list(row.flags), cells, executed)


def grade_submissions(course: Path, assignment: str, submissions: Path, out: Path,
                      opts: GradeOptions) -> tuple[list[Row], Assignment]:
    """Grade every student of ``submissions``; returns the rows (sorted by student, then
    notebook) and the assignment. Writes nothing outside ``out`` (and the class gradebook);
    reads SUBMISSIONS only.

    SUBMISSIONS is one folder per student, nbgrader's ``submitted/`` layout, or an LMS bulk
    download (Canvas or Moodle, zip or unpacked; :mod:`autograder.grading.intake`). Each
    student's results go into the class gradebook (:mod:`autograder.grading.gradebook`) as
    soon as that student's kernel is gone, one transaction each: a run that is killed half-way
    and started again with the same SUBMISSIONS and OUT grades only the students not yet
    recorded.
    """
    from .gradebook import ClassGradebook

    submissions, out = Path(submissions).resolve(), Path(out).resolve()
    info = load_assignment(Path(course), assignment)
    if not submissions.exists():
        raise UsageError(f"SUBMISSIONS {submissions} does not exist (expected one folder per "
                         "student, nbgrader's submitted/ folder or an LMS zip)")
    if out == submissions or submissions in out.parents:
        raise UsageError(f"--out {out} is inside SUBMISSIONS {submissions}; choose a folder "
                         "outside it (SUBMISSIONS is never written to)")
    for generated in (out / "work", out / "feedback"):
        if submissions == generated or generated in submissions.parents:
            raise UsageError(f"SUBMISSIONS {submissions} is inside {generated}, which grading "
                             "replaces; move it")
    work = out / "work"
    if work.exists() and not (work / WORK_MARKER).exists():
        raise UsageError(f"{work} exists and was not made by the autograder; choose another "
                         "--out or remove it")
    if ((out / "feedback").exists() and not (work / WORK_MARKER).exists()
            and not (out / "gradebook.db").exists()):
        raise UsageError(f"{out / 'feedback'} exists and was not made by the autograder; "
                         "choose another --out or remove it")
    _check_sandbox(opts)
    if opts.seed is None:
        opts = dataclasses.replace(opts, seed=os.environ.get("ROTATIONS_HIDDEN_SEED") or None)
    out.mkdir(parents=True, exist_ok=True)
    with out_lock(out), _terminate_as_interrupt():
        from . import mathjax

        # the course's MathJax beside the feedback pages (formulas typeset offline)
        opts = dataclasses.replace(opts, mathjax_url=mathjax.feedback_url(out))
        book = ClassGradebook(out, opts.db_url or os.environ.get("ROTATIONS_DB_URL") or None)
        try:
            with _stops_deferred():
                book.record_assignment(assignment, info.folder)
            run = book.begin_run(assignment, key=f"{submissions}|{out}", resume=opts.resume)
            if work.exists():
                shutil.rmtree(work)
            work.mkdir(parents=True)
            (work / WORK_MARKER).write_text("made by python -m autograder grade; replaced by "
                                            "the next run\n")
            intake_flags: dict[str, list[str]] = {}
            folder = submissions
            if _needs_intake(submissions, opts.roster):
                from .intake import find_submissions
                from .roster import read_roster

                roster = read_roster(opts.roster) if opts.roster else None
                if roster:
                    book.record_students(s.as_gradebook() for s in roster)
                _, warnings = find_submissions(submissions, info.notebooks, roster,
                                               assignment=assignment, into=work / "intake",
                                               flags=intake_flags)
                for line in warnings:
                    print(f"intake: {line}", file=sys.stderr)
                (work / "intake-warnings.txt").write_text("".join(w + "\n" for w in warnings))
                folder = work / "intake"
            rows = _grade_class(info, folder, out, work, opts, book, run, intake_flags)
            book.finish_run(run)
            # this assignment's pages of students this run does not have are from an earlier
            # grading: gone with it (each page of this run replaced its old one in place)
            graded = {_safe_name(r.student_id) for r in rows}
            for page in _feedback_of(out, assignment):
                if page.parent.name not in graded:
                    shutil.rmtree(page)
        finally:
            book.close()
    return rows, info


def _feedback_of(out: Path, assignment: str) -> list[Path]:
    """The feedback folders of one assignment: ``OUT/feedback/<student>/<assignment>/``."""
    root = out / "feedback"
    if not root.is_dir():
        return []
    return [p / assignment for p in sorted(root.iterdir())
            if not p.is_symlink() and (p / assignment).is_dir()
            and not (p / assignment).is_symlink()]


#: The lock file of an OUT folder that a ``grade`` run is writing (it holds the run's pid).
LOCK_FILE = ".autograder.lock"


@contextlib.contextmanager
def out_lock(out: Path):
    """Hold OUT for one ``grade`` run: a second run on the same OUT stops at once with a
    message naming the running one (its pid, from the lock file) instead of replacing the
    working folder under it.  The lock is the kernel's (``flock``), so a run that was killed
    holds nothing."""
    import fcntl

    path = out / LOCK_FILE
    fd = os.open(path, os.O_RDWR | os.O_CREAT | os.O_NOFOLLOW, 0o644)
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            holder = os.pread(fd, 200, 0).decode("utf-8", "replace").split()
            pid = holder[0] if holder else "?"
            raise UsageError(f"{out} is being graded by another run (pid {pid}, lock file "
                             f"{path}); wait for it to finish, or grade into another --out"
                             ) from None
        os.ftruncate(fd, 0)
        os.pwrite(fd, f"{os.getpid()} {time.strftime('%Y-%m-%dT%H:%M:%S')}\n".encode(), 0)
        yield path
    finally:
        os.close(fd)  # releases the lock; the file stays (removing it would race a waiter)


@contextlib.contextmanager
def _terminate_as_interrupt():
    """SIGTERM (a scheduler, ``kill``) ends the run as Ctrl-C does: the workers and their
    sandboxes are stopped and the students' scratch is removed by the ``finally`` clauses on
    the way out; what was recorded stays recorded."""
    if _in_main_thread():
        def handler(signum, frame):
            raise KeyboardInterrupt(f"signal {signum}")

        previous = signal.signal(signal.SIGTERM, handler)
        try:
            yield
        finally:
            signal.signal(signal.SIGTERM, previous)
    else:
        yield


@contextlib.contextmanager
def _stops_deferred():
    """Within the block, Ctrl-C and SIGTERM wait (they are delivered when it ends): for work
    done in this process by code that would swallow the interrupt and report a failure of its
    own (nbgrader's in-process ``generate_assignment``)."""
    stops = {signal.SIGINT, signal.SIGTERM}
    if not _in_main_thread():
        yield
        return
    previous = signal.pthread_sigmask(signal.SIG_BLOCK, stops)
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, previous)


def _in_main_thread() -> bool:
    import threading

    return threading.current_thread() is threading.main_thread()


def _grade_class(info, folder: Path, out: Path, work: Path, opts, book, run,
                 intake_flags) -> list[Row]:
    lib = kernel_library(work)
    solutions = solutions_for(info)
    subs = intake(folder, info)
    for sub in subs:
        for nb in info.notebooks:
            extra = intake_flags.get(sub.student_id, [])
            sub.flags[nb] = extra + sub.flags.get(nb, [])
            if nb in sub.decided:
                sub.decided[nb].flags = extra + sub.decided[nb].flags
    earlier = {(r["student_id"], r["notebook"]): r for r in book.results(info.name)}
    scratch_root = tempfile.mkdtemp(prefix="rotations-grade-")
    os.chmod(scratch_root, 0o711)
    tasks = []
    for sub in subs:
        if sub.student_id in run.recorded or not sub.to_grade:
            continue
        n = len(sub.to_grade)
        tasks.append(dict(work_id=sub.work_id, student_id=sub.student_id,
                          index=len(tasks), scratch_root=scratch_root,
                          notebooks={nb: str(p) for nb, p in sorted(sub.to_grade.items())},
                          hard_limit=n * (opts.notebook_timeout + 2 * opts.cell_timeout)
                          + HARD_GRACE))
    bar = None
    if opts.progress and tasks:
        from tqdm import tqdm

        tqdm.monitor_interval = 0
        bar = tqdm(total=len(tasks), unit="student", desc=f"grading {info.name}",
                   file=sys.stderr, dynamic_ncols=True)
    by_id = {sub.work_id: sub for sub in subs}
    rows_by: dict[tuple[str, str], Row] = {}

    def record(sub, pairs) -> None:
        """Into the class gradebook, the student's notebooks in one transaction."""
        results = [_notebook_result(row, result) for row, result in pairs]
        book.record_student(run, results, submitted={
            nb: p for nb, p in sub.to_grade.items()})

    def on_done(task, reply):
        sub = by_id[task["work_id"]]
        pairs = []
        for nb in info.notebooks:
            if nb in sub.decided:
                row = sub.decided[nb]
                pairs.append((row, None))
                continue
            r = reply.get(nb) or dict(status="error", score=0.0, flags=["not-graded"], tests={},
                                      detail="no result from the grading process", seconds=0.0)
            known = sub.flags.get(nb, [])
            flags = known + [f for f in r["flags"] if f not in known]
            if not opts.sandbox and "unsandboxed" not in flags:
                flags.append("unsandboxed")
            row = Row(sub.student_id, info.name, nb, r["score"], info.max_score[nb],
                      r["status"], flags, r.get("tests", {}), r.get("detail", ""),
                      r.get("seconds", 0.0))
            rows_by[(sub.student_id, nb)] = row
            _write_feedback(out, _safe_name(sub.student_id), nb, r.get("html"), info, row)
            pairs.append((row, r))
        record(sub, pairs)
        if bar is not None:
            bar.update(1)

    try:
        run_workers(info, tasks, opts, solutions, work, lib, on_done)
    finally:
        if bar is not None:
            bar.close()
        shutil.rmtree(scratch_root, ignore_errors=True)  # the students' scratch: untrusted
    rows = []
    for sub in subs:
        resumed = sub.student_id in run.recorded
        if not sub.to_grade and not resumed:  # nothing to run: missing or invalid
            record(sub, [(sub.decided[nb], None) for nb in info.notebooks])
        for nb in info.notebooks:
            if resumed and (sub.student_id, nb) in earlier:  # graded by the interrupted run
                e = earlier[(sub.student_id, nb)]
                row = Row(sub.student_id, info.name, nb, float(e["score"]),
                          float(e["max_score"]), e["status"], list(e["flags"]))
            elif nb in sub.decided:
                row = sub.decided[nb]
                _write_feedback(out, _safe_name(sub.student_id), nb, None, info, row)
            else:
                row = rows_by.get((sub.student_id, nb)) or Row(
                    sub.student_id, info.name, nb, 0.0, info.max_score[nb], "error",
                    sub.flags.get(nb, []) + ["not-graded"], detail="grading was interrupted")
            rows.append(row)
    return rows


def check_notebook(path: Path, course: Path, timeout: int = 30, sandbox: bool | None = None):
    """A learner's self-check of one notebook: visible tests, public seed, the same pipeline.

    Returns (result dict, Assignment, notebook name, note)."""
    from concurrent.futures import ThreadPoolExecutor

    from ..course import require_assignment
    from . import sandbox as sb
    from .plan_cache import visible_plans

    path = Path(path).resolve()
    try:
        student_nb = read_notebook_file(path)
    except ValueError as exc:
        raise UsageError(f"{path} is not a readable Jupyter notebook ({exc}); expected an "
                         ".ipynb file saved by Jupyter") from None
    assignment = _assignment_of(path, course, student_nb)
    folder = require_assignment(Path(course), assignment)
    names = source_notebooks(Path(course), assignment)
    match = next((n for n in names if n.lower() in path.stem.lower()), None)
    if match is None and len(names) == 1:
        match = names[0]
    if match is None:
        raise UsageError(f"{path.name} is not a notebook of assignment {assignment} (expected "
                         f"one of {', '.join(n + '.ipynb' for n in names)})")
    note = ""
    if sandbox is None:
        sandbox = sb.sandbox_available() is None
        if not sandbox:
            note = ("bubblewrap is not installed, so your notebook ran without the sandbox the "
                    "grader uses (fine for your own code)")
    opts = GradeOptions(cell_timeout=timeout, notebook_timeout=max(300, 10 * timeout),
                        sandbox=sandbox)
    with tempfile.TemporaryDirectory(prefix="rotations-check-") as tmp, \
            ThreadPoolExecutor(1) as pool:
        os.chmod(tmp, 0o755)
        lib = kernel_library(Path(tmp))
        scratch = Path(tmp) / "scratch"
        # the kernel starts while the assignment is read and its visible tests are planned (or
        # read from the cache); the learner reads the verdicts, not the outputs, so it renders
        # no figure or LaTeX
        kernel = pool.submit(start_student_kernel, folder, match, student_nb, scratch, opts, lib,
                             ["text/plain"])
        try:
            info = load_assignment(course, assignment, visible_only=True)
            src = info.sources[match]
            prepare_submission(student_nb, src)  # cells as the release defines them, as grade
            plans = visible_plans(folder / f"{match}.ipynb", src.tests, lambda: solutions_for(
                dataclasses.replace(info, notebooks=[match], sources={match: src}))[match])
            result = grade_notebook(info, match, "self-check", student_nb, scratch, opts, {},
                                    lib, plans=plans, kernel=kernel)
        finally:
            if kernel.exception() is None:
                sb.stop_kernel(kernel.result()[0])  # (a second stop is harmless)
    return result, info, match, note


def _assignment_of(path: Path, course: Path, nb) -> str:
    """The assignment a learner's notebook belongs to: by its folder, its name, else by the
    grade ids of its cells."""
    from ..course import assignments

    known = assignments(course)
    for part in reversed(path.parts[:-1]):
        if part in known:
            return part
    for name in known:
        if path.stem.startswith(name):
            return name
    ids = {nbgrader_meta(c).get("grade_id") for c in nb.cells} - {None}
    best, overlap = None, 0
    for name in known:
        folder = Path(course) / SOURCE_DIR / name
        theirs = set()
        for f in folder.glob("*.ipynb"):
            theirs |= {m.group(1) for m in re.finditer(r'"grade_id":\s*"([^"]+)"',
                                                         f.read_text(encoding="utf-8"))}
        if len(ids & theirs) > overlap:
            best, overlap = name, len(ids & theirs)
    if best is None:
        raise UsageError(f"cannot tell which assignment {path.name} belongs to: keep it in a "
                         f"folder named after its assignment ({', '.join(known)})")
    return best
