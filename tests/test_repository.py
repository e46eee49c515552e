"""Repository hygiene: notebooks stored clean, generated artefacts never tracked."""

import json
import re
import subprocess

import pytest

from tests.support import ROOT


def _tracked() -> list[str]:
    try:
        out = subprocess.run(["git", "ls-files"], cwd=ROOT, capture_output=True,
                             text=True, check=True).stdout
    except (OSError, subprocess.CalledProcessError):  # pragma: no cover - not a git checkout
        pytest.skip("not a git checkout")
    return [line for line in out.splitlines() if line]


def _notebooks():
    folders = [ROOT / d for d in ("course", "solutions", "exercises")]
    found = (p for d in folders for p in d.rglob("*.ipynb"))
    return sorted(p for p in found if ".ipynb_checkpoints" not in p.parts)


@pytest.mark.parametrize("path", _notebooks(), ids=lambda p: str(p.relative_to(ROOT)))
def test_notebook_stored_without_outputs(path):
    nb = json.loads(path.read_text())
    dirty = [i for i, c in enumerate(nb["cells"]) if c["cell_type"] == "code"
             and (c.get("outputs") or c.get("execution_count") is not None)]
    assert not dirty, f"{path.name}: code cells {dirty} carry outputs or execution counts"


def test_generated_artefacts_are_not_tracked():
    bad = [f for f in _tracked() if any(part in f.split("/") for part in (
        "gradebook.db", "submitted", "autograded", "feedback", ".venv", "__pycache__",
        ".ipynb_checkpoints", "artifacts"))]
    assert not bad, f"generated files are tracked by git: {bad[:10]}"


def test_required_top_level_exists():
    for name in ("course", "exercises", "solutions", "autograder", "rotations",
                 "environment.yml", "README.md", "Makefile", "constraints.txt", ".ci/run"):
        assert (ROOT / name).exists(), f"{name} is missing at the repository root"


def test_ci_runs_the_readme_test_command():
    assert "make test" in (ROOT / ".ci/run").read_text()
    assert "make test" in (ROOT / "README.md").read_text()
    assert "make lab" in (ROOT / "README.md").read_text()


def _layout_rows():
    text = (ROOT / "README.md").read_text()
    table = text.split("## Layout")[1].split("\n\n")[2]
    return [[cell.strip() for cell in line.strip("|").split("|")]
            for line in table.splitlines()[2:]]


def test_readme_layout_table_points_to_real_files():
    rows = _layout_rows()
    assert len(rows) == 9
    released = sorted(p.name for p in (ROOT / "solutions").iterdir() if p.is_dir())
    named = [re.findall(r"(\d\d-[a-z-]+[a-z])", row[2])[0] for row in rows]
    assert set(released) <= set(named), "every assignment of solutions/ has a row"
    for row, name in zip(rows, named, strict=True):
        for cell in (row[1], row[3], row[4]):
            for path in re.findall(r"`([\w/.-]+\.(?:py|ipynb))`", cell):
                assert (ROOT / path).is_file(), f"README layout table: {path} does not exist"
        if (ROOT / "solutions" / name).is_dir():
            assert (ROOT / "exercises" / name / f"{name}.ipynb").is_file(), name
            assert "—" not in row[4], f"{name} is released but its checks column is empty"
