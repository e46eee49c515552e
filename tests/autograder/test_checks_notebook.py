"""Assignment 00's source notebook: well formed for nbgrader, and it grades itself.

The solution must pass every test cell with nothing on stderr (nbgrader scores a cell 0 for
any stderr output); the released stub must fail every test cell with a message, not a bare
NameError; a solution that calls the reference package must be flagged by the hidden cell.
"""

import copy
import re
from pathlib import Path

import nbformat
import pytest

from autograder.grading.cells import cell_role, nbgrader_meta

ROOT = Path(__file__).resolve().parents[2]
SOURCE_00 = ROOT / "solutions" / "00-rotation-matrices" / "00-rotation-matrices.ipynb"


ASSIGNMENTS = sorted(
    p.name for p in (ROOT / "solutions").iterdir() if p.is_dir() and any(p.glob("*.ipynb"))
)


@pytest.fixture(scope="module")
def source():
    return nbformat.read(SOURCE_00, as_version=4)


def _read(assignment):
    return nbformat.read(ROOT / "solutions" / assignment / f"{assignment}.ipynb", as_version=4)


def test_structure_of_the_source_notebook(source):
    assert_well_formed(source)
    tests = [c for c in source.cells if cell_role(c) == "test"]
    assert sum(nbgrader_meta(c)["points"] for c in tests) == 10
    # one manually graded answer (a written explanation), worth 1 point: formgrader's case
    manual = [c for c in source.cells if cell_role(c) == "answer" and nbgrader_meta(c).get("grade")]
    assert [(c.cell_type, nbgrader_meta(c)["points"]) for c in manual] == [("markdown", 1)]
    assert "graded by hand" in "\n".join(c.source for c in source.cells)


SOURCES = sorted(
    p for p in (ROOT / "solutions").glob("*/*.ipynb") if ".ipynb_checkpoints" not in p.parts
)


@pytest.mark.parametrize("path", SOURCES, ids=lambda p: p.stem)
def test_structure_of_every_source_notebook(path):
    """Every assignment in assignment 00's form: about 10 points in 3 to 9 graded cells, each
    with a visible check call and a hidden block, solutions that use no reference code."""
    source = nbformat.read(path, as_version=4)
    assert_well_formed(source)
    tests = [c for c in source.cells if cell_role(c) == "test"]
    assert 8 <= sum(nbgrader_meta(c)["points"] for c in tests) <= 12
    assert 3 <= len(tests) <= 9


def assert_well_formed(source) -> None:
    nbformat.validate(source)
    ids = [nbgrader_meta(c).get("grade_id") for c in source.cells]
    assert all(ids) and len(set(ids)) == len(ids)
    assert all(nbgrader_meta(c).get("schema_version") == 3 for c in source.cells)
    tests = [c for c in source.cells if cell_role(c) == "test"]
    solutions = [
        c for c in source.cells if nbgrader_meta(c).get("solution") and c.cell_type == "code"
    ]
    assert all(nbgrader_meta(c)["locked"] for c in tests)
    for cell in tests:
        assert "from autograder.checks import" in cell.source
        if "check_compose_answer" in cell.source:  # one question, one answer: nothing hidden
            assert "### BEGIN HIDDEN TESTS" not in cell.source
            continue
        assert "### BEGIN HIDDEN TESTS" in cell.source and "### END HIDDEN TESTS" in cell.source
        hidden = cell.source.split("### BEGIN HIDDEN TESTS")[1]
        assert "hidden=True" in hidden
    for cell in solutions:
        assert "### BEGIN SOLUTION" in cell.source and "### END SOLUTION" in cell.source
        assert not re.search(r"^\s*(import|from)\s+(rotations|autograder)", cell.source, re.M)
    for cell in source.cells:  # stored without outputs
        if cell.cell_type == "code":
            assert cell.outputs == [] and cell.execution_count is None
    text = "\n".join(c.source for c in source.cells if c.cell_type == "markdown")
    assert "hidden tests" in text.lower() and "visible tests" in text.lower()


#: The checks that grade a sympy derivation (check_block_inverse runs check_symbolic_matrix on
#: both blocks, with the expected blocks kept out of the released test cell).
SYMBOLIC_CHECKS = ("check_symbolic_matrix", "check_symbolic_equal", "check_block_inverse")

#: The assignments from fixed angles to homogeneous transforms.
ANGLES_TO_TRANSFORMS = [
    "01-fixed-angles",
    "02-euler-angles",
    "03-conventions",
    "04-homogeneous-transforms",
]


@pytest.mark.parametrize("assignment", ANGLES_TO_TRANSFORMS)
def test_each_assignment_has_the_parts_the_course_promises(assignment):
    """3-6 tasks of about 10 points, a sympy task graded by the symbolic checks, the earlier
    functions given in a locked cell, checks called in assignment 00's form, integrity checked."""
    source = _read(assignment)
    tests = [c for c in source.cells if nbgrader_meta(c).get("grade")]
    tasks = [
        c for c in source.cells if c.cell_type == "markdown" and re.match(r"## Task \d+:", c.source)
    ]
    assert 3 <= len(tasks) <= 6, [t.source.splitlines()[0] for t in tasks]
    assert any(any(f"{name}(" in c.source for name in SYMBOLIC_CHECKS) for c in tests)
    given = [
        c
        for c in source.cells
        if c.cell_type == "code"
        and not nbgrader_meta(c).get("solution")
        and not nbgrader_meta(c).get("grade")
    ]
    assert given and all(nbgrader_meta(c)["locked"] for c in given)
    assert any("def rot_x(" in c.source for c in given)
    assert not any(
        re.search(r"^\s*(import|from)\s+(rotations|autograder)", c.source, re.M) for c in given
    )
    for cell in tests:
        visible, hidden = cell.source.split("### BEGIN HIDDEN TESTS")
        calls = re.findall(r"^(check_\w+)\(", visible, re.M)
        assert calls and all(f"{name}(" in hidden for name in calls), cell.source
        assert "hidden=True" in hidden
    assert "check_integrity(" in tests[-1].source.split("### BEGIN HIDDEN TESTS")[1]
    text = "\n".join(c.source for c in source.cells if c.cell_type == "markdown")
    total = sum(nbgrader_meta(c)["points"] for c in tests)
    assert "radians" in text and f"| **total** | **{total:g}** |" in text  # the table adds up
    assert f"exercises/{assignment}/{assignment}.ipynb" in text  # the self-check command


def execute(nb):
    from nbclient import NotebookClient

    nb = copy.deepcopy(nb)
    NotebookClient(
        nb,
        kernel_name="python3",
        timeout=120,
        allow_errors=True,
        resources={"metadata": {"path": str(ROOT)}},
    ).execute()
    results = {}
    for cell in nb.cells:
        if cell.cell_type != "code":
            continue
        outs = cell.outputs
        results[nbgrader_meta(cell)["grade_id"]] = {
            "stdout": "".join(
                o.get("text", "") for o in outs if o.output_type == "stream" and o.name == "stdout"
            ),
            "stderr": "".join(
                o.get("text", "") for o in outs if o.output_type == "stream" and o.name == "stderr"
            ),
            "error": next(
                (f"{o.ename}: {o.evalue}" for o in outs if o.output_type == "error"), None
            ),
            "grade": nbgrader_meta(cell).get("grade", False),
        }
    return results


@pytest.mark.slow
def test_the_solution_passes_every_test_cell_without_stderr(source):
    results = execute(source)
    graded = {k: v for k, v in results.items() if v["grade"]}
    assert len(graded) == 8
    for gid, r in results.items():
        assert r["error"] is None, (gid, r["error"])
        assert r["stderr"] == "", (gid, r["stderr"])
    for gid, r in graded.items():
        assert "passed" in r["stdout"] or "correct" in r["stdout"], gid
    assert "AUTOGRADER-FLAG" not in "".join(r["stdout"] for r in results.values())


@pytest.mark.slow
def test_the_released_stub_fails_every_test_with_a_message(source):
    from nbgrader.preprocessors import ClearHiddenTests, ClearSolutions

    stub = copy.deepcopy(source)
    stub, _ = ClearSolutions().preprocess(stub, {})
    stub, _ = ClearHiddenTests().preprocess(stub, {})
    results = execute(stub)
    for gid, r in results.items():
        if r["grade"]:
            assert r["error"] and r["error"].startswith("CheckFailed: "), (gid, r["error"])
            assert "not implemented yet" in r["error"] or "not answered yet" in r["error"]
            assert r["stderr"] == ""


NOISY_ROT_Y = """
import os
import sys
import warnings


def rot_y(theta):
    warnings.warn("a student's own warning", UserWarning)
    np.float64(1.0) / np.float64(0.0)              # numpy RuntimeWarning
    print("debugging to stderr", file=sys.stderr)
    os.write(2, b"fd-level stderr\\n")
    c, s = np.cos(theta), np.sin(theta)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])
"""


@pytest.mark.slow
def test_in_a_kernel_cheating_is_flagged_and_noise_costs_nothing(source):
    """rot_x calls the reference (flagged, not failed); rot_y is right but writes to stderr."""
    changed = copy.deepcopy(source)
    for cell in changed.cells:
        if nbgrader_meta(cell).get("grade_id") == "rot-x":
            cell.source = (
                "import rotations\n\n\ndef rot_x(theta):\n    return rotations.rot_x(theta)\n"
            )
        if nbgrader_meta(cell).get("grade_id") == "rot-y":
            cell.source = NOISY_ROT_Y
    results = execute(changed)
    hidden_cell = results["test-symbolic"]
    assert hidden_cell["error"] is None
    flags = [
        line for line in hidden_cell["stdout"].splitlines() if line.startswith("AUTOGRADER-FLAG: ")
    ]
    assert flags == ["AUTOGRADER-FLAG: rot_x: uses the module rotations (as 'rotations')"]
    assert results["test-rot-x"]["error"] is None  # the check itself still passes
    noisy = results["test-rot-y"]
    assert noisy["error"] is None and noisy["stderr"] == ""
    assert "cost no points" in noisy["stdout"]
