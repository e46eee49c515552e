"""``python -m autograder grade``: intake, matching, reports and usage errors (no kernels).

The end-to-end runs over a class of submissions are in ``test_grading_e2e.py``.
"""

from __future__ import annotations

import csv
import dataclasses
import os
import time
from pathlib import Path

import nbformat
import pytest

from autograder.cli import build_parser, main
from autograder.course import REPO_ROOT
from autograder.grading.intake.folders import match_notebooks, work_id_for
from autograder.grading.pipeline import WORK_MARKER
from autograder.grading.results import CellResult, NotebookResult
from autograder.grading.source import Assignment, SourceNotebook
from autograder.grading.submission import changed_test_cells, read_notebook_file
from autograder.reports.grades import (
    GRADES_COLUMNS,
    pass_rates,
    spreadsheet_safe,
    write_grades,
    write_log,
    write_reports,
)
from tests.autograder.graded_class import ASSIGNMENT, RELEASED


def touch(folder: Path, name: str, text: str = "{}", age: float = 0.0) -> Path:
    path = folder / name
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text)
    if age:
        t = time.time() - age
        os.utime(path, (t, t))
    return path


# -- which file is the student's notebook ----------------------------------------------------


def named(*notebooks: str) -> Assignment:
    """An assignment of these notebooks whose sources hold no cells (nothing to compare with)."""
    return Assignment(
        "?",
        Path("."),
        list(notebooks),
        {nb: SourceNotebook(nb, None, [], {}, {}) for nb in notebooks},
    )


def test_the_exact_name_wins_over_copies(tmp_path):
    touch(tmp_path, "hw-Copy1.ipynb")
    exact = touch(tmp_path, "hw.ipynb", age=100)
    chosen, flags = match_notebooks(tmp_path, named("hw"))
    assert chosen == {"hw": exact} and flags == {"hw": ["also-handed-in:hw-Copy1.ipynb"]}


def test_a_copy_is_graded_and_flagged(tmp_path):
    copy = touch(tmp_path, "hw-Copy1.ipynb")
    chosen, flags = match_notebooks(tmp_path, named("hw"))
    assert chosen == {"hw": copy} and flags == {"hw": ["renamed:hw-Copy1.ipynb"]}


def test_of_several_copies_the_newest_is_graded(tmp_path):
    touch(tmp_path, "hw-Copy1.ipynb", age=1000)
    newest = touch(tmp_path, "Copy of hw (2).ipynb")
    chosen, _ = match_notebooks(tmp_path, named("hw"))
    assert chosen["hw"] == newest


def test_the_only_notebook_of_a_folder_is_graded_whatever_its_name(tmp_path):
    only = touch(tmp_path, "my homework.ipynb")
    chosen, flags = match_notebooks(tmp_path, named("hw"))
    assert chosen == {"hw": only} and flags["hw"] == ["renamed:my homework.ipynb"]


def test_two_unrelated_notebooks_are_not_guessed(tmp_path):
    touch(tmp_path, "a.ipynb")
    touch(tmp_path, "b.ipynb")
    chosen, flags = match_notebooks(tmp_path, named("hw"))
    assert chosen == {} and flags["hw"] == ["unmatched:a.ipynb,b.ipynb"]


def test_nested_folders_count_and_checkpoints_do_not(tmp_path):
    touch(tmp_path, ".ipynb_checkpoints/hw-checkpoint.ipynb")
    assert match_notebooks(tmp_path, named("hw"))[0] == {}
    nested = touch(tmp_path, "hw/hw.ipynb")
    chosen, flags = match_notebooks(tmp_path, named("hw"))
    assert chosen == {"hw": nested} and flags["hw"] == []


def test_an_empty_folder_has_no_notebook(tmp_path):
    assert match_notebooks(tmp_path, named("hw")) == ({}, {"hw": []})


def test_two_notebooks_each_find_their_file(tmp_path):
    a = touch(tmp_path, "part-a-Copy1.ipynb")
    b = touch(tmp_path, "part-b.ipynb")
    chosen, flags = match_notebooks(tmp_path, named("part-a", "part-b"))
    assert chosen == {"part-a": a, "part-b": b}
    assert flags == {"part-a": ["renamed:part-a-Copy1.ipynb"], "part-b": []}


# -- is it a notebook ------------------------------------------------------------------------


@pytest.mark.parametrize(
    "content, why",
    [
        (b"", "empty"),
        (b"not json at all", "not a Jupyter notebook"),
        (
            b'{"cells": "nope", "nbformat": 4, "nbformat_minor": 5, "metadata": {}}',
            "not a Jupyter notebook",
        ),
        (b'{"hello": 1}', "not a Jupyter notebook"),
        (b"\xff\xfe\x00binary", "not UTF-8"),
    ],
)
def test_unreadable_files_are_told_apart(tmp_path, content, why):
    path = tmp_path / "hw.ipynb"
    path.write_bytes(content)
    with pytest.raises(ValueError, match=why):
        read_notebook_file(path)


def test_copies_are_recognised_whatever_the_name_and_the_work_decides(tmp_path, corpus):
    from autograder.grading.source import load_assignment
    from tests.autograder.grading_corpus import write

    info = load_assignment(REPO_ROOT, ASSIGNMENT)
    solved = write(corpus.solved(), tmp_path, "00 rotation matrices.ipynb")
    os.utime(solved, (1, 1))  # the oldest: the work decides, not the time
    write(
        corpus.solved(replace={"rot-x": "def rot_x(t):\n    return 0"}),
        tmp_path,
        "00-rotation-matrices (1).ipynb",
    )
    write(corpus.stub(), tmp_path, "Copy of 00_Rotation_Matrices-Copy1.ipynb")
    write(corpus.stub(), tmp_path, "notes.ipynb")
    chosen, flags = match_notebooks(tmp_path, info)
    assert chosen == {ASSIGNMENT: solved}
    assert flags[ASSIGNMENT] == [
        "renamed:00 rotation matrices.ipynb",
        "also-handed-in:00-rotation-matrices (1).ipynb",
        "also-handed-in:Copy of 00_Rotation_Matrices-Copy1.ipynb",
        "unmatched:notes.ipynb",
    ]


def test_a_link_is_never_read_and_no_error_quotes_a_file(tmp_path):
    secret = tmp_path / "passwd"
    secret.write_text("root:x:0:0:root:/root:/bin/bash\n")
    (tmp_path / "hw").mkdir()
    (tmp_path / "hw" / "hw.ipynb").symlink_to(RELEASED)
    with pytest.raises(ValueError, match="symbolic link"):
        read_notebook_file(tmp_path / "hw" / "hw.ipynb")
    chosen, flags = match_notebooks(tmp_path / "hw", named("hw"))
    assert chosen == {} and flags["hw"] == ["link-not-followed:hw.ipynb"]
    with pytest.raises(ValueError) as info:
        read_notebook_file(secret)
    assert "root" not in str(info.value) and "not JSON" in str(info.value)
    (tmp_path / "evil.ipynb").write_text('{"nbformat": 4, "cells": [{"source": "root:x:0"}]}')
    with pytest.raises(ValueError) as info:
        read_notebook_file(tmp_path / "evil.ipynb")
    assert "root" not in str(info.value)


@pytest.mark.slow
def test_saved_outputs_do_not_count_against_the_size_bound(tmp_path):
    nb = nbformat.read(RELEASED, as_version=4)
    nb.cells[1].outputs = [nbformat.v4.new_output("stream", text="x" * 60_000_000)]
    nbformat.write(nb, tmp_path / "big.ipynb")
    got = read_notebook_file(tmp_path / "big.ipynb")
    assert got.cells[1].outputs == [] and len(got.cells) == len(nb.cells)
    nb.cells[1].outputs = []
    nb.cells[1].source = "x = 1\n" * 1_000_000
    nbformat.write(nb, tmp_path / "code.ipynb")
    with pytest.raises(ValueError, match="MB of code and text"):
        read_notebook_file(tmp_path / "code.ipynb")


def test_a_released_notebook_reads(tmp_path):
    nb = read_notebook_file(RELEASED)
    assert nb.nbformat == 4 and nb.cells


def test_edited_and_deleted_test_cells_are_noticed():
    nb = nbformat.read(RELEASED, as_version=4)
    tests = [c for c in nb.cells if c.metadata.get("nbgrader", {}).get("grade")]
    known = {c.metadata.nbgrader.grade_id: (c.source, c.source + "\n# hidden") for c in tests}
    assert changed_test_cells(nb, known) == []
    tests[0].source = "pass"
    nb.cells.remove(tests[1])
    assert changed_test_cells(nb, known) == [
        f"edited:{tests[0].metadata.nbgrader.grade_id}",
        f"deleted:{tests[1].metadata.nbgrader.grade_id}",
    ]


def test_student_ids_that_nbgrader_cannot_use_get_a_safe_alias():
    taken: set[str] = set()
    assert work_id_for("alice", 0, taken) == "alice"
    assert work_id_for("o'brien [2]*", 3, taken) == "s0003-o_brien__2"
    assert work_id_for(".hidden", 4, taken) == "s0004-hidden"
    assert work_id_for("alice", 5, {"alice"}) == "s0005-alice"


# -- reports ---------------------------------------------------------------------------------


def row(
    student: str,
    score: float,
    status: str,
    flags: list[str] | None = None,
    tests: dict[str, tuple[float, float]] | None = None,
    detail: str = "",
) -> NotebookResult:
    """A row of assignment a0's notebook nb (3 points); ``tests``: grade id -> (score, points)."""
    cells = [CellResult(gid, points, got) for gid, (got, points) in (tests or {}).items()]
    return NotebookResult(
        student, "a0", "nb", status, score, 3.0, list(flags or []), cells, detail=detail
    )


def sample_rows() -> tuple[list[NotebookResult], Assignment]:
    source = SourceNotebook("nb", None, [("t1", 1.0, ""), ("t2", 2.0, "")], {}, {})
    info = Assignment("a0", Path("."), ["nb"], {"nb": source})
    rows = [
        row("s1", 3.0, "graded", [], {"t1": (1.0, 1.0), "t2": (2.0, 2.0)}),
        row("s2", 1.0, "graded", ["renamed:x.ipynb"], {"t1": (1.0, 1.0), "t2": (0.0, 2.0)}),
        row("s3", 0.5, "timeout", [], {"t1": (0.0, 1.0), "t2": (0.5, 2.0)}),
        row("s4", 0.0, "missing", detail="no nb.ipynb"),
    ]
    return rows, info


def test_grades_csv_has_the_agreed_columns_and_one_row_each(tmp_path):
    rows, _ = sample_rows()
    write_grades(rows, tmp_path / "grades.csv")
    with open(tmp_path / "grades.csv", newline="") as fh:
        table = list(csv.reader(fh))
    assert tuple(table[0]) == GRADES_COLUMNS
    assert [r[0] for r in table[1:]] == ["s1", "s2", "s3", "s4"]
    assert table[2] == ["s2", "a0", "nb", "1", "3", "graded", "renamed:x.ipynb"]


def test_pass_rates_count_only_the_submissions_that_ran():
    rows, info = sample_rows()
    rates = {r["grade_id"]: r for r in pass_rates(rows, info)}
    assert (rates["t1"]["ran"], rates["t1"]["full"], rates["t1"]["zero"]) == (3, 2, 1)
    assert (rates["t2"]["full"], rates["t2"]["partial"], rates["t2"]["zero"]) == (1, 1, 1)
    assert rates["t1"]["pass_rate"] == pytest.approx(2 / 3)


def test_reports_are_written(tmp_path):
    rows, info = sample_rows()
    line = write_reports(rows, info, tmp_path, 1.0)
    assert "4 students" in line and "1 missing" in line
    reports = tmp_path / "reports" / "a0"
    assert (reports / "score_histogram.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    summary = (reports / "summary.md").read_text()
    assert "| nb | t2 | 2 | 3 | 1 | 1 | 1 | 33 % |" in summary
    # the mean is over the 3 who handed in (3 + 1 + 0.5), the one who did not is counted apart
    assert "of the 3 students who handed in: mean 1.50" in summary
    assert "1 students handed in nothing" in summary
    assert (reports / "grading.log").read_text().splitlines() == [
        "s3\tnb\ttimeout\t",
        "s4\tnb\tmissing\tno nb.ipynb",
    ]
    assert "[a0](reports/a0/summary.md)" in (tmp_path / "summary.md").read_text()


def test_grading_log_is_one_line_per_row_whatever_the_detail(tmp_path):
    rows = [
        row("a\nb", 0.0, "error", detail="Traceback:\n  line 1\n"),
        row("c", 0.0, "invalid", detail="not JSON"),
    ]
    write_log(rows, tmp_path / "grading.log")
    text = (tmp_path / "grading.log").read_text()
    assert text.endswith("\n") and text.count("\n") == 2
    assert text.splitlines()[1] == "c\tnb\tinvalid\tnot JSON"


def test_a_second_assignment_keeps_the_first_ones_rows_until_it_is_graded_again(tmp_path):
    rows, info = sample_rows()
    write_reports(rows, info, tmp_path, 1.0)
    other = dataclasses.replace(info, name="a1")
    write_reports(
        [dataclasses.replace(r, assignment="a1", score=r.score / 2) for r in rows[:2]],
        other,
        tmp_path,
        1.0,
    )
    with open(tmp_path / "grades.csv", newline="") as fh:
        table = [(r["student_id"], r["assignment"]) for r in csv.DictReader(fh)]
    assert table == [(f"s{i}", "a0") for i in range(1, 5)] + [("s1", "a1"), ("s2", "a1")]
    with open(tmp_path / "test_pass_rates.csv", newline="") as fh:
        rates = [(r["assignment"], r["grade_id"]) for r in csv.DictReader(fh)]
    assert rates == [("a0", "t1"), ("a0", "t2"), ("a1", "t1"), ("a1", "t2")]
    assert (tmp_path / "reports" / "a0" / "summary.md").is_file()
    index = (tmp_path / "summary.md").read_text()
    assert "reports/a0/summary.md" in index and "reports/a1/summary.md" in index
    write_reports(rows[:1], info, tmp_path, 1.0)  # a0 again: its rows replaced, a1's kept
    with open(tmp_path / "grades.csv", newline="") as fh:
        table = [(r["student_id"], r["assignment"]) for r in csv.DictReader(fh)]
    assert table == [("s1", "a0"), ("s1", "a1"), ("s2", "a1")]


@pytest.mark.parametrize(
    "name", ['=HYPERLINK("http://x")', "+1+1", "-2+3", "@SUM(A1)", "\t=1", "-cmd|' /C calc'!A0"]
)
def test_student_controlled_cells_are_never_formulas(tmp_path, name):
    rows = [row(name, -1.5, "graded", [f"renamed:{name}.ipynb", name])]
    write_grades(rows, tmp_path / "grades.csv", "a0")
    with open(tmp_path / "grades.csv", newline="") as fh:
        table = list(csv.reader(fh))
    student, _, _, score_cell, _, _, flag_cell = table[1]
    assert student == "'" + name and score_cell == "-1.5"  # a number stays a number
    assert flag_cell.startswith("renamed:")
    assert spreadsheet_safe(flag_cell.split(" | ")[1]) == spreadsheet_safe(name)


def test_names_in_the_summary_are_text_not_html_or_links(tmp_path):
    rows, info = sample_rows()
    evil = "<img src=x onerror=alert(1)>[x](javascript:alert(2))|"
    rows[1].flags = [f"lms:{evil}.ipynb"]
    rows[1].student_id = "<b>bob</b>"
    write_reports(rows, info, tmp_path, 1.0)
    summary = (tmp_path / "reports" / "a0" / "summary.md").read_text()
    assert "<img" not in summary and "<b>" not in summary and "](javascript" not in summary
    table_line = next(x for x in summary.splitlines() if "bob" in x)
    assert table_line.count(" | ") == 3  # the name's "|" does not add a column


# -- usage errors: exit 2, nothing graded ----------------------------------------------------


def test_grade_usage_errors(tmp_path, capsys):
    subs = tmp_path / "subs"
    subs.mkdir()
    assert main(["grade", "no-such-assignment", str(subs), "--out", str(tmp_path / "o")]) == 2
    assert "no assignment" in capsys.readouterr().err
    assert main(["grade", ASSIGNMENT, str(tmp_path / "nowhere"), "--out", str(tmp_path / "o")]) == 2
    assert "does not exist" in capsys.readouterr().err
    assert main(["grade", ASSIGNMENT, str(subs), "--out", str(subs / "out")]) == 2
    assert "inside SUBMISSIONS" in capsys.readouterr().err
    foreign = tmp_path / "o2" / "work"
    foreign.mkdir(parents=True)
    (foreign / "precious.txt").write_text("not ours")
    assert main(["grade", ASSIGNMENT, str(subs), "--out", str(tmp_path / "o2")]) == 2
    assert "was not made by the autograder" in capsys.readouterr().err
    assert (foreign / "precious.txt").exists() and not (foreign / WORK_MARKER).exists()


@pytest.mark.parametrize(
    "argv",
    [
        ["grade", ASSIGNMENT, "subs"],  # no --out
        ["grade", ASSIGNMENT, "subs", "--out", "o", "--jobs", "0"],
        ["grade", ASSIGNMENT, "subs", "--out", "o", "--timeout", "-1"],
        ["check"],
        ["frobnicate"],
    ],
)
def test_bad_command_lines_exit_2(argv, capsys):
    with pytest.raises(SystemExit) as info:
        build_parser().parse_args(argv)
    assert info.value.code == 2
    assert "error:" in capsys.readouterr().err
