"""Which course folder a command works on: --course, $ROTATIONS_COURSE, the folders above the
notebook or the working directory, the package's own checkout; else an error that says what to
do (autograder.course.find_course)."""

import shutil
from pathlib import Path

import pytest

from autograder import course
from autograder.cli import main
from autograder.course import COURSE_ENV, REPO_ROOT, UsageError, find_course

NOTEBOOK = REPO_ROOT / "exercises" / "00-rotation-matrices" / "00-rotation-matrices.ipynb"


def make_course(folder: Path) -> Path:
    (folder / "solutions").mkdir(parents=True)
    shutil.copy(REPO_ROOT / "nbgrader_config.py", folder)
    return folder


@pytest.fixture
def nowhere(tmp_path, monkeypatch):
    """A working directory outside any course, no environment variable, no checkout around."""
    monkeypatch.delenv(COURSE_ENV, raising=False)
    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr(course, "REPO_ROOT", tmp_path / "site-packages")
    monkeypatch.setattr(course, "_installed_from", lambda: None)
    return tmp_path


def test_the_option_wins_then_the_environment_variable(tmp_path, monkeypatch):
    a, b = make_course(tmp_path / "a"), make_course(tmp_path / "b")
    monkeypatch.setenv(COURSE_ENV, str(b))
    assert find_course(a) == a.resolve()
    assert find_course() == b.resolve()


def test_found_above_the_notebook_or_the_working_directory(nowhere, monkeypatch):
    root = make_course(nowhere / "checkout")
    notebook = root / "exercises" / "00" / "00.ipynb"
    notebook.parent.mkdir(parents=True)
    assert find_course(start=notebook) == root.resolve()
    monkeypatch.chdir(notebook.parent)
    assert find_course() == root.resolve()


def test_the_checkout_the_package_was_installed_from(nowhere, monkeypatch):
    root = make_course(nowhere / "checkout")
    monkeypatch.setattr(course, "_installed_from", lambda: root)
    assert find_course() == root


def test_no_course_anywhere_says_what_to_do(nowhere):
    with pytest.raises(
        UsageError,
        match=r"cannot find the course: no folder holding solutions/ "
        r"and nbgrader_config.py at or above .*; run the command "
        r"inside the course's checkout, or give --course DIR "
        r"\(or set ROTATIONS_COURSE=DIR\)",
    ):
        find_course()


@pytest.mark.parametrize("via", ["option", "environment"])
def test_a_folder_that_is_no_course_is_named(tmp_path, monkeypatch, capsys, via):
    (tmp_path / "solutions").mkdir()  # but no nbgrader_config.py
    argv = ["release"]
    if via == "option":
        argv += ["--course", str(tmp_path)]
    else:
        monkeypatch.setenv(COURSE_ENV, str(tmp_path))
    assert main(argv) == 2
    err = capsys.readouterr().err
    origin = "--course" if via == "option" else COURSE_ENV
    assert (
        f"error: {origin} {tmp_path.resolve()} is not a course folder: expected solutions/ "
        "and nbgrader_config.py in it"
    ) in err


def test_check_without_a_course_is_a_usage_error(nowhere, capsys):
    notebook = nowhere / "00-rotation-matrices.ipynb"
    shutil.copy(NOTEBOOK, notebook)
    assert main(["check", str(notebook)]) == 2
    assert "cannot find the course" in capsys.readouterr().err


def _nbgrader_config_of_the_checkout():
    from traitlets.config.loader import PyFileConfigLoader

    return PyFileConfigLoader("nbgrader_config.py", path=str(REPO_ROOT)).load_config()


def test_the_class_folder_is_nbgraders_course_root_and_the_course_is_not(tmp_path, monkeypatch):
    """ROTATIONS_CLASS moves the grading folders and the gradebook; solutions/ and exercises/
    stay the checkout's (ROTATIONS_COURSE is the checkout, not the class)."""
    monkeypatch.setenv("ROTATIONS_CLASS", str(tmp_path))
    monkeypatch.delenv("ROTATIONS_DB_URL", raising=False)
    cfg = _nbgrader_config_of_the_checkout().CourseDirectory
    assert cfg.root == str(tmp_path)
    assert cfg.db_url == f"sqlite:///{tmp_path / 'gradebook.db'}"
    assert (tmp_path / cfg.source_directory).resolve() == REPO_ROOT / "solutions"
    assert (tmp_path / cfg.release_directory).resolve() == REPO_ROOT / "exercises"


def test_the_class_folders_old_name_stops_with_the_new_one(tmp_path, monkeypatch):
    monkeypatch.setenv("ROTATIONS_COURSE_ROOT", str(tmp_path))
    with pytest.raises(RuntimeError, match="ROTATIONS_COURSE_ROOT is now called ROTATIONS_CLASS"):
        _nbgrader_config_of_the_checkout()
