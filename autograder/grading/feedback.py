"""The notebook as graded, which is the student's feedback and nbgrader's autograded notebook:
the student's cells with their outputs, each test cell's visible code with the judge's verdict
as outputs nbgrader scores alike, the score at the top and a note for the instructor; rendered
to HTML with nothing of the student's as HTML."""

from __future__ import annotations

from dataclasses import dataclass

from .assemble import assemble
from .cells import cell_role, nbgrader_meta
from .markdown import plain_markdown, student_markdown
from .source import SourceNotebook, visible

__all__ = [
    "NOTE_KEY",
    "feedback_notebook",
    "not_graded_notebook",
    "render_html",
    "score_note",
    "set_notes",
    "without_instructor_notes",
]


def _verdict_outputs(verdict) -> list[dict]:
    """The outputs of a graded test cell, scored by ``nbgrader.utils.determine_grade`` exactly
    as the judge scored it: an error for 0, nothing but text for full points, the score as the
    last result for partial credit."""
    text = {"output_type": "stream", "name": "stdout", "text": verdict.message + "\n"}
    if verdict.passed or verdict.points <= 0:
        return [text]
    if verdict.score <= 0:
        return [
            {
                "output_type": "error",
                "ename": "TestFailed",
                "evalue": f"{verdict.score:g} of {verdict.points:g} points",
                "traceback": verdict.message.splitlines() or ["failed"],
            }
        ]
    return [
        text,
        {
            "output_type": "execute_result",
            "execution_count": None,
            "metadata": {},
            "data": {"text/plain": repr(float(verdict.score))},
        },
    ]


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
        meta = next(
            (nbgrader_meta(c) for c in source.nb.cells if nbgrader_meta(c).get("grade_id") == gid),
            {},
        )
    cell.metadata = {
        k: v
        for k, v in dict(cell.get("metadata") or {}).items()
        if isinstance(k, str) and k != "nbgrader"
    }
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
            cell.source = visible(sources[gid]).rstrip() + "\n"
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
                    cell.metadata = {
                        k: v
                        for k, v in dict(cell.get("metadata") or {}).items()
                        if isinstance(k, str) and k != "nbgrader"
                    }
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
        at = next(
            (i for i, (_, g) in enumerate(placed) if g in order and order[g] > order[gid]),
            len(placed),
        )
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


def not_graded_notebook(
    source: SourceNotebook, status: str, detail: str, flags: list[str], sandboxed: bool = True
):
    """The graded notebook of a submission that could not be graded (unreadable, corrupted
    metadata, a grader error): the release with every test cell at 0 saying why."""
    import nbformat

    stub = nbformat.v4.new_notebook()
    stub.cells = [
        nbformat.from_dict(dict(c))
        for c in source.released_cells.values()
        if cell_role(c) == "answer"
    ]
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


def score_note(
    source: SourceNotebook,
    tests: dict,
    status: str = "graded",
    detail: str = "",
    notes: list[str] | None = None,
) -> str:
    """The score at the head of every graded page: the total and the points of each task, then
    ``notes`` for the student (what the grader flags that the student should know)."""
    auto = sum(score for score, _ in tests.values())
    auto_max = sum(p for _, p, _ in source.tests)
    manual = sum(p for _, p in source.manual)
    head = f"**Score: {auto:g} / {auto_max + manual:g}**"
    if manual:
        head += (
            f" (autograded tests {auto:g} / {auto_max:g}; the written answers, "
            f"{_points(manual)}, are graded by hand)"
        )
    lines = [head, ""]
    if status != "graded":
        lines += [
            f"Status: {plain_markdown(status)}" + (f": {plain_markdown(detail)}" if detail else ""),
            "",
        ]
    lines += ["| task | points |", "|---|---|"]
    for gid, points, _ in source.tests:
        score = tests.get(gid, (0.0, points))[0]
        lines.append(f"| {plain_markdown(gid)} | {score:g} / {points:g} |")
    for gid, points in source.manual:
        lines.append(
            f"| {plain_markdown(gid)} (written answer) | graded by hand, {_points(points)} |"
        )
    lines += [f"\nNote: {plain_markdown(note)}." for note in notes or ()]
    return "\n".join(lines)


def instructor_note(flags: list[str], sandboxed: bool) -> str:
    """What the judge noticed, for the instructor (formgrader), never in a student's feedback."""
    lines = [
        "**For the instructor** (not in the student's feedback): graded by the course's "
        "judge, "
        + (
            "the kernel in the bubblewrap sandbox."
            if sandboxed
            else "**the kernel without a sandbox** (unsandboxed)."
        )
    ]
    shown = [f for f in flags if f != "needs-manual-grade"]
    lines += ["", "Flags: " + ("; ".join(plain_markdown(f) for f in shown) if shown else "none")]
    return "\n".join(lines)


def set_notes(
    nb, score_text: str | None = None, flags: list[str] | None = None, sandboxed: bool = True
):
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
    nb.cells = [
        c
        for c in nb.cells
        if (c.get("metadata", {}).get(NOTE_KEY) or {}).get("role") != "instructor"
    ]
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
    body, _ = exporter.from_notebook_node(
        without_instructor_notes(copy.deepcopy(nb)), resources={"mathjax_cdn": mathjax.CDN}
    )
    return body
