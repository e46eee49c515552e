"""Repository hygiene: notebooks stored clean, generated artefacts never tracked, no
definition that only its own test reaches."""

import ast
import json
import re
import subprocess

import pytest

from tests.support import ROOT


def _tracked() -> list[str]:
    try:
        out = subprocess.run(
            ["git", "ls-files"], cwd=ROOT, capture_output=True, text=True, check=True
        ).stdout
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
    dirty = [
        i
        for i, c in enumerate(nb["cells"])
        if c["cell_type"] == "code" and (c.get("outputs") or c.get("execution_count") is not None)
    ]
    assert not dirty, f"{path.name}: code cells {dirty} carry outputs or execution counts"


def test_generated_artefacts_are_not_tracked():
    bad = [
        f
        for f in _tracked()
        if any(
            part in f.split("/")
            for part in (
                "gradebook.db",
                "submitted",
                "autograded",
                "feedback",
                ".venv",
                "__pycache__",
                ".ipynb_checkpoints",
                "artifacts",
            )
        )
    ]
    assert not bad, f"generated files are tracked by git: {bad[:10]}"


def test_required_top_level_exists():
    for name in (
        "course",
        "exercises",
        "solutions",
        "autograder",
        "rotations",
        "environment.yml",
        "README.md",
        "Makefile",
        "constraints.txt",
        ".ci/run",
    ):
        assert (ROOT / name).exists(), f"{name} is missing at the repository root"


def test_ci_runs_the_readme_test_command():
    assert "make test" in (ROOT / ".ci/run").read_text()
    assert "make test" in (ROOT / "README.md").read_text()
    assert "make lab" in (ROOT / "README.md").read_text()


def _layout_rows():
    text = (ROOT / "README.md").read_text()
    table = text.split("## Layout")[1].split("\n\n")[2]
    return [
        [cell.strip() for cell in line.strip("|").split("|")] for line in table.splitlines()[2:]
    ]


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


# -- every public definition is used by the course, not only by its test -----------------------
#: Where definitions are looked for: the packages.
DEFINED_IN = ("rotations", "autograder", "lectures")
#: Where a use counts: everything but tests/ (code, notebooks, the website, the classroom, the
#: benchmarks, the root's configuration files).
USED_IN = (
    "rotations",
    "autograder",
    "lectures",
    "course",
    "solutions",
    "exercises",
    "website",
    "classroom",
    "benchmarks",
)


def _is_docstring(node) -> bool:
    return (
        isinstance(node, ast.Expr)
        and isinstance(node.value, ast.Constant)
        and isinstance(node.value.value, str)
    )


def _names_used(source: str) -> set[str]:
    """The identifiers a piece of Python uses: names, attributes, imported names and the
    identifiers in its strings (entry points, config values), but not docstrings and not the
    strings of ``__all__`` (a name listed there is exported, not used)."""
    try:
        tree = ast.parse(source)
    except SyntaxError:  # a notebook cell with IPython magics: its words
        return set(re.findall(r"[A-Za-z_][A-Za-z0-9_]*", source))
    skip = set()
    for node in ast.walk(tree):
        body = getattr(node, "body", None)
        if isinstance(body, list) and body and _is_docstring(body[0]):
            skip.add(id(body[0].value))
        targets = (
            node.targets
            if isinstance(node, ast.Assign)
            else ([node.target] if isinstance(node, ast.AugAssign) else [])
        )
        if any(isinstance(t, ast.Name) and t.id == "__all__" for t in targets):
            skip.update(id(n) for n in ast.walk(node.value))
    used = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Name):
            used.add(node.id)
        elif isinstance(node, ast.Attribute):
            used.add(node.attr)
        elif isinstance(node, ast.alias):
            used.update(node.name.split("."))
        elif (
            isinstance(node, ast.Constant) and isinstance(node.value, str) and id(node) not in skip
        ):
            used.update(re.findall(r"[A-Za-z_][A-Za-z0-9_]*", node.value))
    return used


def _sources(root):
    """The Python source of every file where a use counts; a notebook gives its code cells."""
    for folder in USED_IN:
        for path in sorted((root / folder).rglob("*")):
            if ".ipynb_checkpoints" in path.parts or "node_modules" in path.parts:
                continue
            if path.suffix == ".py":
                yield path.read_text(encoding="utf-8")
            elif path.suffix == ".ipynb":
                cells = json.loads(path.read_text(encoding="utf-8"))["cells"]
                yield "\n".join("".join(c["source"]) for c in cells if c["cell_type"] == "code")
    for path in sorted(root.glob("*.py")):
        yield path.read_text(encoding="utf-8")
    if (root / "pyproject.toml").exists():  # the entry points, as one string
        yield repr((root / "pyproject.toml").read_text(encoding="utf-8"))


def _public_api(root) -> set[str]:
    """The names the reference package exports (its modules' ``__all__``): its public API."""
    names = set()
    for path in (root / "rotations").glob("*.py"):
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            targets = (
                node.targets
                if isinstance(node, ast.Assign)
                else ([node.target] if isinstance(node, ast.AugAssign) else [])
            )
            if any(isinstance(t, ast.Name) and t.id == "__all__" for t in targets):
                names.update(
                    n.value
                    for n in ast.walk(node.value)
                    if isinstance(n, ast.Constant) and isinstance(n.value, str)
                )
    return names


def unused_definitions(root=ROOT) -> list[str]:
    """``path:name`` of every public top-level def and class of the packages that no file
    outside tests/ uses and that is not the reference package's public API."""
    used = set()
    for source in _sources(root):
        used |= _names_used(source)
    public = _public_api(root)
    found = []
    for folder in DEFINED_IN:
        for path in sorted((root / folder).rglob("*.py")):
            for node in ast.parse(path.read_text(encoding="utf-8")).body:
                if not isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
                    continue
                if node.name.startswith("_") or node.name in used or node.name in public:
                    continue
                found.append(f"{path.relative_to(root).as_posix()}:{node.name}")
    return found


def test_every_public_definition_is_used_outside_its_tests():
    unused = unused_definitions()
    assert not unused, (
        "defined but used by no code, notebook, page or benchmark, only (if at "
        "all) by tests: delete them, or use them:\n  " + "\n  ".join(unused)
    )


def test_the_search_finds_a_definition_used_only_by_a_test(tmp_path):
    """The finder is not blind: a public function that only a test calls (or a docstring, or
    ``__all__`` outside the reference package) is found; one the code calls is not."""
    for folder in DEFINED_IN:
        (tmp_path / folder).mkdir()
    (tmp_path / "rotations" / "m.py").write_text(
        "__all__ = ['kept']\n\ndef kept():\n    pass\n\n"
        'def orphan():\n    """Nothing calls orphan."""\n\n'
        "def helper():\n    pass\n\nhelper()\n"
    )
    (tmp_path / "autograder" / "a.py").write_text(
        "__all__ = ['listed']\n\ndef listed():\n    pass\n\nclass Called:\n    pass\n"
    )
    (tmp_path / "lectures" / "b.py").write_text("from autograder.a import Called\n")
    (tmp_path / "tests").mkdir()
    (tmp_path / "tests" / "test_m.py").write_text("from rotations.m import orphan\norphan()\n")
    found = sorted(unused_definitions(tmp_path))
    assert found == ["autograder/a.py:listed", "rotations/m.py:orphan"]
