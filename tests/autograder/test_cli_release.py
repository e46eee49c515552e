"""``python -m autograder release``: exercises/ is nbgrader's release of solutions/, in step.

These run nbgrader's generate_assignment in-process (no kernels), a second or two each.
"""

from __future__ import annotations

import hashlib
import re
import shutil
from pathlib import Path

import nbformat
import pytest

from autograder.cli import main
from autograder.course import REPO_ROOT, assignments
from autograder.grading.cells import cell_role, nbgrader_meta
from autograder.nbgrader.release import differences, release

ASSIGNMENTS = assignments(REPO_ROOT)
ASSIGNMENT = "00-rotation-matrices"


def tree_digest(folder: Path) -> dict[str, str]:
    return {
        p.relative_to(folder).as_posix(): hashlib.sha256(p.read_bytes()).hexdigest()
        for p in sorted(folder.rglob("*"))
        if p.is_file()
    }


@pytest.fixture(scope="module")
def fresh_release(tmp_path_factory) -> Path:
    """Every assignment of solutions/ released into a temporary folder."""
    dest = tmp_path_factory.mktemp("release")
    release(REPO_ROOT, ASSIGNMENTS, dest_root=dest)
    return dest


def test_assignment_00_exists():
    assert ASSIGNMENT in ASSIGNMENTS


@pytest.mark.slow
@pytest.mark.parametrize("assignment", ASSIGNMENTS)
def test_exercises_are_in_step_with_solutions(fresh_release, assignment):
    committed = REPO_ROOT / "exercises" / assignment
    assert committed.is_dir(), (
        f"exercises/{assignment} is missing: run python -m autograder release"
    )
    diff = differences(committed, fresh_release / assignment)
    assert diff == [], (
        f"exercises/{assignment} is not what solutions/{assignment} releases; "
        f"differing files: {diff}. Run: python -m autograder release {assignment}"
    )


@pytest.mark.slow
def test_release_is_byte_for_byte_deterministic(fresh_release, tmp_path):
    release(REPO_ROOT, ASSIGNMENTS, dest_root=tmp_path)
    assert tree_digest(tmp_path) == tree_digest(fresh_release)


@pytest.mark.slow
@pytest.mark.parametrize("assignment", ASSIGNMENTS)
def test_release_hides_solutions_and_hidden_tests(fresh_release, assignment):
    for path in sorted((fresh_release / assignment).glob("*.ipynb")):
        text = path.read_text(encoding="utf-8")
        for marker in ("BEGIN SOLUTION", "END SOLUTION", "BEGIN HIDDEN TESTS", "hidden=True"):
            assert marker not in text, f"{path.name} contains {marker!r}"
        nb = nbformat.read(path, as_version=4)
        nbformat.validate(nb)
        source = nbformat.read(REPO_ROOT / "solutions" / assignment / path.name, as_version=4)
        assert [c.get("id") for c in nb.cells] == [c.get("id") for c in source.cells]
        for cell in nb.cells:
            meta = nbgrader_meta(cell)
            if cell.cell_type == "code":
                assert cell.outputs == [] and cell.execution_count is None
            if meta.get("solution") and cell.cell_type == "code":
                assert "raise NotImplementedError()" in cell.source
            if cell_role(cell) == "test":
                assert meta["locked"] and meta.get("checksum"), meta
                assert cell.metadata.get("editable") is False
        assert set(nb.metadata) <= {"kernelspec", "language_info", "jupytext"}


@pytest.mark.slow
@pytest.mark.parametrize("assignment", ASSIGNMENTS)
def test_released_tests_are_the_visible_part_of_the_source(fresh_release, assignment):
    folder = fresh_release / assignment
    released = nbformat.read(folder / f"{assignment}.ipynb", as_version=4)
    source = nbformat.read(
        REPO_ROOT / "solutions" / assignment / f"{assignment}.ipynb", as_version=4
    )
    hidden = re.compile(r"\n?[ \t]*### BEGIN HIDDEN TESTS.*?### END HIDDEN TESTS[ \t]*", re.S)
    by_id = {nbgrader_meta(c).get("grade_id"): c for c in source.cells}
    tests = [c for c in released.cells if cell_role(c) == "test"]
    assert tests, f"{assignment} has no graded test cells"
    # a manually graded answer is released as nbgrader's text stub
    answers = [
        c for c in released.cells if cell_role(c) == "answer" and nbgrader_meta(c).get("grade")
    ]
    assert all(c.source == "YOUR ANSWER HERE" for c in answers if c.cell_type == "markdown")
    for cell in tests:
        expected = hidden.sub("", by_id[nbgrader_meta(cell)["grade_id"]].source)
        assert cell.source.strip() == expected.strip()


NBGRADER_LEFTOVERS = (
    "gradebook.db",
    ".nbgrader.log",
    "source",
    "release",
    "submitted",
    "autograded",
    "feedback",
)


@pytest.mark.slow
def test_release_writes_nothing_into_the_course(tmp_path):
    def leftovers():
        return {
            n: (REPO_ROOT / n).stat().st_mtime_ns
            for n in NBGRADER_LEFTOVERS
            if (REPO_ROOT / n).exists()
        }

    before, solutions = leftovers(), tree_digest(REPO_ROOT / "solutions")
    release(REPO_ROOT, [ASSIGNMENT], dest_root=tmp_path)
    assert leftovers() == before
    assert tree_digest(REPO_ROOT / "solutions") == solutions


@pytest.mark.slow
def test_cli_release_replaces_a_stale_release(tmp_path, capsys):
    course = tmp_path / "course"
    shutil.copytree(REPO_ROOT / "solutions" / ASSIGNMENT, course / "solutions" / ASSIGNMENT)
    shutil.copy(REPO_ROOT / "nbgrader_config.py", course)
    stale = course / "exercises" / ASSIGNMENT
    stale.mkdir(parents=True)
    (stale / "old-notebook.ipynb").write_text("{}")
    assert main(["release", "--course", str(course)]) == 0
    assert f"released {stale}" in capsys.readouterr().out
    assert differences(stale, REPO_ROOT / "exercises" / ASSIGNMENT) == []


def test_cli_release_of_an_unknown_assignment_is_a_usage_error(capsys):
    assert main(["release", "no-such-assignment"]) == 2
    err = capsys.readouterr().err
    assert "no assignment 'no-such-assignment'" in err and ASSIGNMENT in err
