"""What ``python -m autograder grade`` writes into OUT, which holds a whole course.

Course-wide tables (a grading run replaces the rows of its assignment, the others stay):

- ``grades.csv``: one row per student, assignment and notebook, columns ``student_id,
  assignment, notebook, score, max_score, status, flags`` (flags separated by `` | ``).
- ``test_pass_rates.csv``: for each autograded test cell of each assignment, how many of the
  submissions that ran (status ``graded`` or ``timeout``) got full, partial and no points.
- ``summary.md``: one line per assignment graded into OUT, linking its own summary.

Per assignment, in ``reports/<assignment>/`` (replaced when that assignment is graded again):

- ``summary.md``: the scores, the test cells' pass rates and the students to look at.
- ``score_histogram.png``: the distribution of the students' total scores.
- ``grading.log``: what went wrong for each student whose status is not ``graded``.

Student-controlled text (ids, file names in flags) is escaped for where it lands: markdown in
``summary.md``, spreadsheet cells in the CSV files (:func:`spreadsheet_safe`).
"""

from __future__ import annotations

import csv
import io
import re
import statistics
from collections import Counter, defaultdict
from pathlib import Path

from ..grading.results import STATUSES, NotebookResult
from ..grading.run_control import replace_file
from ..grading.source import Assignment

#: Between the flags of one row in ``grades.csv``.
FLAG_SEPARATOR = " | "
GRADES_COLUMNS = ("student_id", "assignment", "notebook", "score", "max_score", "status", "flags")
PASS_RATE_COLUMNS = (
    "assignment",
    "notebook",
    "grade_id",
    "points",
    "ran",
    "full",
    "partial",
    "zero",
    "pass_rate",
)
#: Folder of OUT holding each assignment's summary, histogram and log.
REPORTS_DIR = "reports"
#: What makes a spreadsheet read a cell as a formula (OWASP's CSV injection list).
_FORMULA_START = ("=", "+", "-", "@", "\t", "\r")
_NUMBER = re.compile(r"^[+-]?(\d+(\.\d*)?|\.\d+)([eE][+-]?\d+)?$")


def _num(x: float) -> str:
    return f"{x:.6g}"


def spreadsheet_safe(value) -> str:
    """The text of a CSV cell that no spreadsheet evaluates: a cell that starts like a formula
    (``=``, ``+``, ``-``, ``@``, tab, carriage return) gets a leading ``'`` (OWASP), unless it
    is a plain number such as ``-1.5``."""
    text = "" if value is None else str(value)
    if text.startswith(_FORMULA_START) and not _NUMBER.match(text):
        return "'" + text
    return text


def markdown_text(value) -> str:
    """Text for a markdown table cell, shown as written: no HTML, link, emphasis or column
    break of its own."""
    text = " ".join(str(value).split())
    text = text.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")
    return re.sub(r"([\\`*_\[\]()|!#~])", r"\\\1", text)


def _one_line(value) -> str:
    """A log field on one line: newlines, tabs and other control characters escaped."""
    return re.sub(r"[\x00-\x1f\x7f]", lambda m: repr(m.group())[1:-1], str(value))


def _csv_text(header, records) -> str:
    buffer = io.StringIO()
    w = csv.writer(buffer, lineterminator="\r\n")
    w.writerow(header)
    for rec in records:
        w.writerow([spreadsheet_safe(x) for x in rec])
    return buffer.getvalue()


def _merged(path: Path, header, assignment: str, records: list[list[str]]) -> list[list[str]]:
    """The rows of the course table at ``path`` of every other assignment, then ``records``
    (the rows a run of ``assignment`` produced), sorted by assignment."""
    kept = []
    if path.exists():
        with open(path, newline="", encoding="utf-8") as fh:
            table = list(csv.reader(fh))
        if table and "assignment" in table[0]:
            old = table[0]
            col = old.index("assignment")
            for rec in table[1:]:
                if len(rec) == len(old) and rec[col] != assignment:
                    values = dict(zip(old, rec, strict=True))
                    # made safe again: a no-op on a cell written safe (it starts with ')
                    kept.append([spreadsheet_safe(values.get(h, "")) for h in header])
    ordered = kept + [[spreadsheet_safe(x) for x in rec] for rec in records]
    col = list(header).index("assignment")
    return sorted(ordered, key=lambda rec: rec[col])


def _write_table(path: Path, header, rows: list[list[str]]) -> None:
    buffer = io.StringIO()
    w = csv.writer(buffer, lineterminator="\r\n")
    w.writerow(header)
    w.writerows(rows)
    replace_file(path, buffer.getvalue())


def grade_records(rows: list[NotebookResult]) -> list[list[str]]:
    return [
        [
            r.student_id,
            r.assignment,
            r.notebook,
            _num(r.score),
            _num(r.max_score),
            r.status,
            FLAG_SEPARATOR.join(r.flags),
        ]
        for r in rows
    ]


def write_grades(rows: list[NotebookResult], path: Path, assignment: str | None = None) -> None:
    """``grades.csv``: with ``assignment``, the rows of the other assignments already in the
    file stay and only that assignment's rows are replaced."""
    if assignment is None:
        replace_file(path, _csv_text(GRADES_COLUMNS, grade_records(rows)))
        return
    _write_table(
        path, GRADES_COLUMNS, _merged(path, GRADES_COLUMNS, assignment, grade_records(rows))
    )


def pass_rates(rows: list[NotebookResult], info: Assignment) -> list[dict]:
    """Per test cell: submissions that ran, with full / partial / zero points, and the rate."""
    out = []
    for nb in info.notebooks:
        ran = [r for r in rows if r.notebook == nb and r.status in ("graded", "timeout")]
        for gid, points in info.tests[nb]:
            scores = [r.tests.get(gid, (0.0, points))[0] for r in ran]
            full = sum(1 for s in scores if s >= points)
            zero = sum(1 for s in scores if s <= 0.0 and points > 0)
            out.append(
                dict(
                    assignment=info.name,
                    notebook=nb,
                    grade_id=gid,
                    points=points,
                    ran=len(scores),
                    full=full,
                    partial=len(scores) - full - zero,
                    zero=zero,
                    pass_rate=full / len(scores) if scores else float("nan"),
                )
            )
    return out


def student_totals(rows: list[NotebookResult]) -> dict[str, tuple[float, float]]:
    """student_id -> (total score, total max score) over the assignment's notebooks."""
    totals: dict[str, list[float]] = defaultdict(lambda: [0.0, 0.0])
    for r in rows:
        totals[r.student_id][0] += r.score
        totals[r.student_id][1] += r.max_score
    return {k: (v[0], v[1]) for k, v in totals.items()}


def write_histogram(rows: list[NotebookResult], path: Path, title: str) -> None:
    """``score_histogram.png``: students per total score (one bar per point)."""
    import matplotlib

    matplotlib.use("Agg", force=True)
    import matplotlib.pyplot as plt

    totals = student_totals(rows)
    scores = [s for s, _ in totals.values()]
    top = max((m for _, m in totals.values()), default=1.0) or 1.0
    fig, ax = plt.subplots(figsize=(6, 3.5), dpi=100)
    nbins = max(1, min(int(round(top)), 40))
    ax.hist(scores, bins=nbins, range=(0, top), color="#4477aa", edgecolor="white")
    ax.set_xlabel(f"total score (of {top:g})")
    ax.set_ylabel("students")
    ax.set_title(title)
    ax.yaxis.get_major_locator().set_params(integer=True)
    fig.tight_layout()
    fig.savefig(path, metadata={"Software": None})
    plt.close(fig)


def handed_in(rows: list[NotebookResult]) -> dict[str, bool]:
    """student_id -> whether the student handed in anything (a notebook not ``missing``)."""
    out: dict[str, bool] = {}
    for r in rows:
        out[r.student_id] = out.get(r.student_id, False) or r.status != "missing"
    return out


def write_summary(rows: list[NotebookResult], info: Assignment, out: Path, seconds: float) -> str:
    """``test_pass_rates.csv`` (course-wide), the assignment's ``summary.md`` and histogram;
    returns the one-line summary."""
    rates = pass_rates(rows, info)
    records = [
        [
            r[c]
            if c not in ("points", "pass_rate")
            else (_num(r["points"]) if c == "points" else f"{r['pass_rate']:.3f}")
            for c in PASS_RATE_COLUMNS
        ]
        for r in rates
    ]
    _write_table(
        out / "test_pass_rates.csv",
        PASS_RATE_COLUMNS,
        _merged(out / "test_pass_rates.csv", PASS_RATE_COLUMNS, info.name, records),
    )
    folder = out / REPORTS_DIR / info.name
    folder.mkdir(parents=True, exist_ok=True)
    came = handed_in(rows)
    write_histogram(
        [r for r in rows if came[r.student_id]],
        folder / "score_histogram.png",
        f"{info.name}: total scores",
    )

    counts = Counter(r.status for r in rows)
    totals = student_totals(rows)
    scores = [s for sid, (s, _) in totals.items() if came[sid]]
    nothing = sum(1 for sid in totals if not came[sid])
    top = max((m for _, m in totals.values()), default=0.0)
    status_text = ", ".join(f"{counts[s]} {s}" for s in STATUSES if counts[s]) or "none"
    lines = [
        f"# Grading summary: {markdown_text(info.name)}",
        "",
        f"{len(totals)} students, {len(rows)} notebooks ({status_text}), "
        f"graded in {seconds:.1f} s.",
        "",
    ]
    if scores:
        lines += [
            f"Total score (of {top:g}) of the {len(scores)} students who handed in: "
            f"mean {statistics.fmean(scores):.2f}, median {statistics.median(scores):g}, "
            f"min {min(scores):g}, max {max(scores):g}."
        ]
    lines += [
        f"{nothing} students handed in nothing (not counted in the mean).",
        "",
        "![score histogram](score_histogram.png)",
        "",
    ]
    lines += [
        "## Test cells",
        "",
        "Over the submissions that ran (status graded or timeout).",
        "",
        "| notebook | test | points | ran | full | partial | zero | pass rate |",
        "|---|---|---:|---:|---:|---:|---:|---:|",
    ]
    for r in rates:
        rate = "-" if r["ran"] == 0 else f"{100 * r['pass_rate']:.0f} %"
        lines.append(
            f"| {markdown_text(r['notebook'])} | {markdown_text(r['grade_id'])} | "
            f"{r['points']:g} | {r['ran']} | {r['full']} | {r['partial']} | "
            f"{r['zero']} | {rate} |"
        )
    problems = [r for r in rows if r.status != "graded" or r.flags]
    if problems:
        lines += [
            "",
            "## Students to look at",
            "",
            "| student | notebook | status | flags |",
            "|---|---|---|---|",
        ]
        for r in problems:
            lines.append(
                f"| {markdown_text(r.student_id)} | {markdown_text(r.notebook)} | "
                f"{r.status} | {'; '.join(markdown_text(f) for f in r.flags) or '-'} |"
            )
    replace_file(folder / "summary.md", "\n".join(lines) + "\n")
    one_line = (
        f"{info.name}: {len(totals)} students, {status_text}"
        + (
            f"; mean {statistics.fmean(scores):.2f} of {top:g} over the {len(scores)} who handed in"
            if scores
            else ""
        )
        + (f", {nothing} handed in nothing" if nothing else "")
    )
    _write_index(out, info.name, one_line)
    return f"{info.name}: {len(totals)} students, {status_text}"


def _write_index(out: Path, assignment: str, line: str) -> None:
    """``OUT/summary.md``: one line per assignment graded into OUT, each linking its summary
    (kept in ``reports/<assignment>/index-line.txt`` so that a re-grade replaces its own)."""
    folder = out / REPORTS_DIR
    replace_file(folder / assignment / "index-line.txt", line + "\n")
    lines = [
        "# Grading summary",
        "",
        "Each assignment graded into this folder, with its "
        "summary (pass rates, students to look at):",
        "",
    ]
    for sub in sorted(p for p in folder.iterdir() if (p / "index-line.txt").is_file()):
        text = (sub / "index-line.txt").read_text(encoding="utf-8").strip()
        lines.append(
            f"- [{markdown_text(sub.name)}]({REPORTS_DIR}/{sub.name}/summary.md): "
            f"{markdown_text(text)}"
        )
    replace_file(out / "summary.md", "\n".join(lines) + "\n")


def write_log(rows: list[NotebookResult], path: Path) -> None:
    """``grading.log``: the reason behind every status other than ``graded``, one line each
    (tab-separated: student, notebook, status, reason)."""
    lines = [
        ("\t".join(_one_line(x) for x in (r.student_id, r.notebook, r.status, r.detail)) + "\n")
        for r in rows
        if r.status != "graded" or r.detail
    ]
    replace_file(path, "".join(lines))


def write_reports(rows: list[NotebookResult], info: Assignment, out: Path, seconds: float) -> str:
    """Everything but the feedback (written while grading); returns a one-line summary."""
    write_grades(rows, out / "grades.csv", info.name)
    write_log(rows, out / REPORTS_DIR / info.name / "grading.log")
    return write_summary(rows, info, out, seconds)
