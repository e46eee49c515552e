"""The pinned environment stays in one piece: constraints.txt, environment.yml, pyproject."""

import re
from importlib.metadata import PackageNotFoundError, requires, version

from tests.support import ROOT


def _constraints() -> dict[str, str]:
    pins = {}
    for line in (ROOT / "constraints.txt").read_text().splitlines():
        line = line.split("#", 1)[0].strip()
        if line:
            name, _, version = line.partition("==")
            assert version, f"constraints.txt: {line!r} is not pinned with =="
            pins[_norm(name)] = version
    return pins


def _norm(name: str) -> str:
    return re.sub(r"[-_.]+", "-", name).lower()


def _environment_yml() -> dict[str, str]:
    pins = {}
    for line in (ROOT / "environment.yml").read_text().splitlines():
        m = re.match(r"^\s*-\s+([A-Za-z0-9_.\-]+)=([^=\s]+)\s*$", line)
        if m and m.group(1) != "python":
            pins[_norm(m.group(1))] = m.group(2)
    return pins


def test_environment_yml_matches_constraints():
    pins, env = _constraints(), _environment_yml()
    assert len(env) >= 10, f"environment.yml lists too few pinned packages: {sorted(env)}"
    drift = {n: (v, pins.get(n)) for n, v in env.items() if pins.get(n) != v}
    assert not drift, (
        "environment.yml drifted from constraints.txt (name: (environment.yml, constraints.txt)): "
        f"{drift}. Update one of them (`make lock` rewrites constraints.txt from .venv)."
    )


def test_required_packages_are_pinned_everywhere():
    pins, env = _constraints(), _environment_yml()
    required = [
        "jupyterlab",
        "notebook",
        "nbgrader",
        "numpy",
        "sympy",
        "matplotlib",
        "ipywidgets",
        "pytest",
        "hypothesis",
        "scipy",
        "nbclient",
        "ruff",
        "playwright",
    ]
    for name in required:
        assert name in pins, f"{name} is not pinned in constraints.txt"
        assert name in env, f"{name} is missing from environment.yml"


def test_pyproject_dependencies_are_all_pinned():
    deps = requires("rotation-course")  # pyproject's dependencies and extras, as installed
    assert deps, "rotation-course is installed without dependencies; run `make test`"
    pins = _constraints()
    for dep in deps:
        name = _norm(re.match(r"[A-Za-z0-9_.\-]+", dep).group(0))
        assert name in pins, f"pyproject dependency {dep!r} has no pin in constraints.txt"


def test_installed_versions_are_the_pinned_ones():
    pins = _constraints()
    for name in ["numpy", "sympy", "matplotlib", "nbgrader", "jupyterlab", "scipy", "hypothesis"]:
        try:
            got = version(name)
        except PackageNotFoundError:  # pragma: no cover - make test installs them all
            raise AssertionError(f"{name} is not installed; run `make test`") from None
        assert got == pins[name], f"{name}: installed {got}, pinned {pins[name]}"


def test_every_imported_package_is_a_declared_dependency():
    """What rotations/ and autograder/ import is declared in pyproject.toml, not only brought
    by another package (nbgrader, jupyterlab) that could stop bringing it."""
    import ast
    import sys
    from importlib.metadata import packages_distributions

    declared = {
        _norm(re.match(r"[A-Za-z0-9_.\-]+", dep).group(0)) for dep in requires("rotation-course")
    }
    dists = packages_distributions()
    missing = {}
    for path in [*ROOT.glob("rotations/**/*.py"), *ROOT.glob("autograder/**/*.py")]:
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom) and not node.level:
                names = [node.module]
            else:
                continue
            for top in {n.split(".")[0] for n in names}:
                if top in sys.stdlib_module_names or top in ("rotations", "autograder"):
                    continue
                if not {_norm(d) for d in dists.get(top, [top])} & declared:
                    missing.setdefault(top, path.relative_to(ROOT).as_posix())
    assert not missing, f"imported but not declared in pyproject.toml (module: a file): {missing}"


def test_one_version_and_the_command_line_script():
    from importlib.metadata import entry_points

    import rotations

    assert version("rotation-course") == rotations.__version__
    scripts = {e.name: e.value for e in entry_points(group="console_scripts")}
    assert scripts.get("rotation-course") == "autograder.cli:main"
    assert (ROOT / "LICENSE").read_text().startswith("MIT License")
