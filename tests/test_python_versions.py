"""Python 3.11 or newer: what the project says, what `make` enforces, and that the pinned set
(constraints.txt with the project's dependencies) resolves for 3.12 and 3.13 as well."""

import json
import re
import shutil
import subprocess
import sys
import tomllib

import pytest

from tests.support import ROOT

PYPROJECT = tomllib.loads((ROOT / "pyproject.toml").read_text())


def test_the_project_says_3_11_everywhere():
    assert PYPROJECT["project"]["requires-python"] == ">=3.11"
    assert PYPROJECT["tool"]["ruff"]["target-version"] == "py311"
    assert "3.11 or newer" in (ROOT / "README.md").read_text()
    assert sys.version_info >= (3, 11)


@pytest.mark.skipif(shutil.which("make") is None, reason="make is not installed")
def test_make_stops_at_once_on_an_older_python(tmp_path):
    old = tmp_path / "python3.10"  # Python 3.10 as far as the Makefile's check can tell
    old.write_text(
        "#!/bin/sh\nexec " + sys.executable + ' -c "import sys; '
        'sys.version_info = (3, 10, 14, \'final\', 0); exec(sys.argv[1])" "$2"\n'
    )
    old.chmod(0o755)
    venv = tmp_path / "venv"
    proc = subprocess.run(
        ["make", f"PYTHON={old}", f"VENV={venv}", f"{venv}/.installed"],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert proc.returncode != 0
    assert (
        f"the course needs Python 3.11 or newer, and {old} is Python 3.10: install a newer "
        "one and run make PYTHON=python3.11"
    ) in proc.stderr
    assert not venv.exists()


def _pins() -> dict[str, str]:
    pins = {}
    for line in (ROOT / "constraints.txt").read_text().splitlines():
        name, _, version = line.split("#", 1)[0].strip().partition("==")
        if version:
            pins[re.sub(r"[-_.]+", "-", name).lower()] = version
    return pins


@pytest.mark.slow
@pytest.mark.parametrize("python", ["3.12", "3.13"])
def test_the_pinned_set_resolves(python, tmp_path):
    """pip resolves constraints.txt with every dependency of pyproject.toml (extras included)
    for that Python from wheels, to exactly the pinned versions. Needs the package index."""
    project = PYPROJECT["project"]
    deps = project["dependencies"] + [
        d for extra in project["optional-dependencies"].values() for d in extra
    ]
    report = tmp_path / "report.json"
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "pip",
            "install",
            "--dry-run",
            "--quiet",
            "--ignore-installed",
            "--only-binary=:all:",
            "--python-version",
            python,
            "--disable-pip-version-check",
            "-c",
            str(ROOT / "constraints.txt"),
            "--report",
            str(report),
            *deps,
        ],
        capture_output=True,
        text=True,
        timeout=900,
    )
    assert proc.returncode == 0, proc.stderr[-3000:]
    pins = _pins()
    got = {
        re.sub(r"[-_.]+", "-", item["metadata"]["name"]).lower(): item["metadata"]["version"]
        for item in json.loads(report.read_text())["install"]
    }
    assert got and {n: (v, pins.get(n)) for n, v in got.items() if pins.get(n) != v} == {}
