"""A non-editable install works outside the checkout.

``pip install .`` into a fresh venv, run from a folder outside the checkout; then
``python -m autograder check`` on a released notebook and ``release --course`` work, and a
command that cannot find the course says what to do. The dependencies are this environment's
(a .pth file in the fresh venv points at them; ``--no-deps`` keeps the test short), so only the
package itself is installed, from a copy of the checkout, as a wheel (setuptools builds in the
source folder: its ``build/`` and ``*.egg-info`` stay in the copy, and a stale ``build/lib``
of an earlier install can never be what is tested).
"""

import filecmp
import shutil
import subprocess
import sys
import sysconfig
from pathlib import Path

import pytest

from tests.support import ROOT

pytestmark = pytest.mark.slow

ASSIGNMENT = "00-rotation-matrices"
NOTEBOOK = f"{ASSIGNMENT}.ipynb"


def run(*argv, cwd, env=None, timeout=600):
    return subprocess.run(
        [str(a) for a in argv], cwd=cwd, env=env, capture_output=True, text=True, timeout=timeout
    )


@pytest.fixture(scope="module")
def venv(tmp_path_factory):
    """(python of a fresh venv holding a non-editable install, a folder outside the checkout)."""
    outside = tmp_path_factory.mktemp("outside")
    assert ROOT not in outside.parents
    subprocess.run([sys.executable, "-m", "venv", outside / "venv"], check=True)
    python = outside / "venv" / "bin" / "python"
    site = run(
        python, "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])", cwd=outside
    ).stdout.strip()
    (Path(site) / "course_dependencies.pth").write_text(sysconfig.get_paths()["purelib"] + "\n")
    source = outside / "source"
    shutil.copytree(
        ROOT,
        source,
        symlinks=True,
        ignore=shutil.ignore_patterns(
            ".git",
            ".venv",
            "build",
            "*.egg-info",
            "__pycache__",
            "node_modules",
            "site",
            "artifacts",
        ),
    )
    proc = run(
        python,
        "-m",
        "pip",
        "install",
        "--no-deps",
        "--quiet",
        "--disable-pip-version-check",
        source,
        cwd=outside,
    )
    assert proc.returncode == 0, proc.stderr[-3000:]
    return python, outside


def test_the_package_is_installed_not_linked(venv):
    python, outside = venv
    proc = run(
        python,
        "-c",
        "import autograder, rotations; print(autograder.__file__); print(rotations.__file__)",
        cwd=outside,
    )
    assert proc.returncode == 0, proc.stderr
    for path in proc.stdout.split():
        assert "site-packages" in path and ROOT not in Path(path).parents, path


def test_check_finds_the_course_above_a_released_notebook(venv):
    python, outside = venv
    # --no-sandbox: the sandbox shows the kernel the fresh venv only, not the dependencies
    # this test borrows through the .pth file
    proc = run(
        python,
        "-m",
        "autograder",
        "check",
        "--no-sandbox",
        ROOT / "exercises" / ASSIGNMENT / NOTEBOOK,
        cwd=outside,
    )
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert f"{ASSIGNMENT}.ipynb" in proc.stdout and "Score: 0 / " in proc.stdout, proc.stdout


def test_release_of_a_course_folder(venv):
    python, outside = venv
    course = outside / "course"
    shutil.copytree(ROOT / "solutions" / ASSIGNMENT, course / "solutions" / ASSIGNMENT)
    shutil.copy(ROOT / "nbgrader_config.py", course)
    proc = run(python, "-m", "autograder", "release", "--course", course, cwd=outside)
    assert proc.returncode == 0, proc.stderr[-3000:]
    released = course / "exercises" / ASSIGNMENT / NOTEBOOK
    assert f"released {released.parent}" in proc.stdout
    assert filecmp.cmp(released, ROOT / "exercises" / ASSIGNMENT / NOTEBOOK, shallow=False)


def test_a_course_that_is_not_there_is_a_clear_error(venv):
    python, outside = venv
    proc = run(python, "-m", "autograder", "release", "--course", outside / "nothing", cwd=outside)
    assert proc.returncode == 2
    assert "is not a course folder: expected solutions/ and nbgrader_config.py" in proc.stderr
