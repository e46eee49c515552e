"""The class report: for each task, the share of students who passed it and, for those who did
not, which mistakes the checks diagnosed.

The checks name a mistake in the message they give a student (``autograder/checks/diagnose.py``: the
TRANSPOSE of the expected matrix, an angle read as DEGREES, a SCALAR-FIRST quaternion, fixed
versus moving frame swapped, ...). This module reads a graded class in nbgrader's layout, the
gradebook (scores per test cell) and ``autograded/<student>/<assignment>/<notebook>.ipynb`` (the
judge's message in each test cell's output), and counts those names. Both a class graded by
``python -m autograder grade --out OUT`` and an nbgrader course graded from formgrader (the
hub's ``~instructor/rotation-course``) have that layout.

It writes, for one assignment, into ``OUT``:

- ``class_report_<assignment>.md``: a table per task (passed, not passed, the mistakes counted);
- ``class_report_<assignment>.csv``: the same counts, one row per task and mistake;
- ``class_report_<assignment>.png``: one figure, a bar per task split into passed and each
  mistake.

``python -m autograder class-report COURSE ASSIGNMENT`` writes it.
"""

from __future__ import annotations

import csv
import re
from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path

import nbformat

from ..grading.cells import nbgrader_meta
from ..grading.gradebook_db import DEFAULT_COURSE_ID

#: The mistakes a check's message can name, most specific first: (label, pattern).
_MISTAKES = (
    ("not attempted", r"NotImplementedError|not implemented yet|not answered yet"),
    ("earlier task wrong", r"\bfix \w+ first\b"),
    ("transposed (inverse rotation)", r"\bTRANSPOSE"),
    ("w-first quaternion", r"SCALAR-FIRST|\(w, x, y, z\)"),
    ("fixed / moving swapped", r"fixed versus moving|moving versus fixed"),
    ("reversed order", r"reversed (angle )?order|opposite order"),
    ("another convention", r"another of the 24|another convention"),
    ("degrees / radians", r"(?-i:\bDEGREES\b)|asks for degrees|radians where degrees"),
    ("counted from 1", r"counted from 1"),
    ("precision loss near a singularity", r"precision loss"),
    ("fails at singular inputs", r"\bNaN\b|singular (inputs?|cases?|angles?|ones)|gimbal lock"),
    ("not vectorised", r"not vectori[sz]ed"),
    ("not a rotation", r"not a rotation|reflection|determinant -1"),
    ("not unit length", r"not a unit|norm is"),
    ("wrong sign", r"wrong sign"),
    ("wrong shape or type", r"\bshape\b|float32|instead of an array|numpy array"),
    ("an exception", r"raised|Traceback|Error\b"),
)
MISTAKES: tuple[tuple[str, re.Pattern], ...] = tuple(
    (label, re.compile(rx, re.I)) for label, rx in _MISTAKES
)
OTHER = "wrong, no diagnosis"
NOT_RUN = "not run"
COLUMNS = ("assignment", "notebook", "task", "points", "students", "passed", "mistake", "count")


def diagnose(message: str) -> str:
    """The mistake a check's message names (:data:`MISTAKES`), :data:`OTHER` when none.

    The checks' ``Diagnosis:`` lines are read first (the rest of a message shows inputs and
    values, which may mention degrees or a singular angle without that being the mistake)."""
    lines = message.splitlines()
    diagnosis = "\n".join(ln for ln in lines if ln.lstrip().startswith("Diagnosis:"))
    for text in (diagnosis, message):
        for label, pattern in MISTAKES:
            if text and pattern.search(text):
                return label
    return OTHER


@dataclass
class Task:
    """One graded cell of an assignment, over the class."""

    notebook: str
    grade_id: str
    points: float
    manual: bool = False
    passed: int = 0
    students: int = 0
    mistakes: Counter = field(default_factory=Counter)

    @property
    def share(self) -> float:
        return self.passed / self.students if self.students else float("nan")


def _cell_text(cell) -> str:
    parts = []
    for out in cell.get("outputs", []):
        if out.get("output_type") == "stream":
            parts.append(out.get("text", ""))
        elif out.get("output_type") == "error":  # the judge's message is in the traceback
            parts += [out.get("ename", ""), out.get("evalue", ""), *out.get("traceback", [])]
        else:
            parts.append(str(out.get("data", {}).get("text/plain", "")))
    return "\n".join(parts)


def _messages(path: Path) -> dict[str, str]:
    """grade_id -> the text a graded notebook shows under each of its cells."""
    try:
        nb = nbformat.read(path, as_version=4)
    except (OSError, ValueError):
        return {}
    out = {}
    for cell in nb.cells:
        gid = nbgrader_meta(cell).get("grade_id")
        if gid:
            out[gid] = _cell_text(cell)
    return out


def collect(
    course: Path, assignment: str, db_url: str | None = None, course_id: str = DEFAULT_COURSE_ID
) -> list[Task]:
    """Every graded cell of ``assignment`` with who passed it and the others' mistakes."""
    from nbgrader.api import Gradebook, MissingEntry

    course = Path(course)
    db_url = db_url or f"sqlite:///{course / 'gradebook.db'}"
    tasks: dict[tuple[str, str], Task] = {}
    with Gradebook(db_url, course_id) as gb:
        try:
            info = gb.find_assignment(assignment)
        except MissingEntry:
            raise ValueError(f"{assignment!r} is not in the gradebook {db_url}") from None
        for nb in info.notebooks:
            for cell in nb.grade_cells:
                tasks[nb.name, cell.name] = Task(
                    nb.name, cell.name, cell.max_score, manual=cell.cell_type == "markdown"
                )
        for sub in gb.assignment_submissions(assignment):
            student = sub.student.id
            for snb in sub.notebooks:
                said = _messages(course / "autograded" / student / assignment / f"{snb.name}.ipynb")
                for grade in snb.grades:
                    task = tasks.get((snb.name, grade.name))
                    if task is None:
                        continue
                    task.students += 1
                    if grade.score >= task.points:
                        task.passed += 1
                    elif task.manual:
                        task.mistakes[
                            "below full marks (by hand)"
                            if grade.manual_score is not None
                            else "waiting for a hand grade"
                        ] += 1
                    elif grade.name not in said:
                        task.mistakes[NOT_RUN] += 1
                    else:
                        task.mistakes[diagnose(said[grade.name])] += 1
    return list(tasks.values())


def write(tasks: list[Task], out: Path, assignment: str) -> dict[str, Path]:
    """``class_report_<assignment>.{md,csv,png}`` in ``out``; returns their paths."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    paths = {ext: out / f"class_report_{assignment}.{ext}" for ext in ("md", "csv", "png")}
    with open(paths["csv"], "w", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh)
        w.writerow(COLUMNS)
        for t in tasks:
            rows = [("passed", t.passed), *t.mistakes.most_common()]
            for mistake, count in rows:
                w.writerow(
                    [
                        assignment,
                        t.notebook,
                        t.grade_id,
                        f"{t.points:g}",
                        t.students,
                        t.passed,
                        mistake,
                        count,
                    ]
                )
    _figure(tasks, paths["png"], assignment)
    students = max((t.students for t in tasks), default=0)
    lines = [
        f"# Class report: {assignment}",
        "",
        f"{students} students graded. For each task: the share who passed it and, for "
        "the others, the mistake the checks diagnosed in their feedback.",
        "",
        f"![tasks and mistakes]({paths['png'].name})",
        "",
        "| task | points | passed | mistakes of the others |",
        "|---|---:|---:|---|",
    ]
    for t in tasks:
        share = "-" if not t.students else f"{t.passed}/{t.students} ({100 * t.share:.0f} %)"
        said = ", ".join(f"{m} {n}" for m, n in t.mistakes.most_common()) or "-"
        name = f"{t.grade_id} (by hand)" if t.manual else t.grade_id
        lines.append(f"| {name} | {t.points:g} | {share} | {said} |")
    counts = Counter()
    for t in tasks:
        counts.update({m: n for m, n in t.mistakes.items() if not t.manual})
    if counts:
        lines += [
            "",
            "Across the tasks: " + ", ".join(f"{m} {n}" for m, n in counts.most_common()) + ".",
        ]
    paths["md"].write_text("\n".join(lines) + "\n", encoding="utf-8")
    return paths


def _figure(tasks: list[Task], path: Path, assignment: str) -> None:
    import matplotlib

    matplotlib.use("Agg", force=True)
    import matplotlib.pyplot as plt

    labels = [t.grade_id + (" (hand)" if t.manual else "") for t in tasks]
    mistakes = [m for m, _ in sum((t.mistakes for t in tasks), Counter()).most_common()]
    # passed green, not attempted and waiting grey; each diagnosed mistake its own colour
    fixed = {
        "not attempted": "#bbbbbb",
        "waiting for a hand grade": "#dddddd",
        "below full marks (by hand)": "#99aabb",
        NOT_RUN: "#777777",
    }
    palette = [c for i, c in enumerate(plt.get_cmap("tab10").colors) if i not in (2, 7)]
    fig, ax = plt.subplots(figsize=(8, 0.45 * len(tasks) + 1.6), dpi=100)
    share = [t.passed / t.students if t.students else 0.0 for t in tasks]
    ax.barh(labels, share, color="#228833", label="passed")
    left = share
    diagnosed = [m for m in mistakes if m not in fixed]
    for m in diagnosed + [m for m in mistakes if m in fixed]:
        colour = fixed.get(m) or palette[diagnosed.index(m) % len(palette)]
        part = [t.mistakes.get(m, 0) / t.students if t.students else 0.0 for t in tasks]
        ax.barh(labels, part, left=left, color=colour, label=m)
        left = [a + b for a, b in zip(left, part, strict=True)]
    ax.invert_yaxis()
    ax.set_xlim(0, 1)
    ax.xaxis.set_major_formatter(matplotlib.ticker.PercentFormatter(1.0))
    ax.set_xlabel("share of the class")
    ax.set_title(f"{assignment}: who passed each task, and the others' mistakes")
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8, frameon=False)
    fig.tight_layout()
    fig.savefig(path, metadata={"Software": None})
    plt.close(fig)


def class_report(
    course: Path, assignment: str, out: Path | None = None, db_url: str | None = None
) -> dict[str, Path]:
    """Read the graded class in ``course`` and write its report into ``out`` (default: the
    course folder itself)."""
    return write(collect(course, assignment, db_url), out or course, assignment)
