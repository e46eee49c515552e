"""Where the course lives: every ``python -m autograder`` command works on a *course folder*
holding ``solutions/<assignment>/*.ipynb`` (nbgrader's source), ``exercises/`` (its release)
and ``nbgrader_config.py``: the course's checkout, found by :func:`find_course`.  How nbgrader
is driven in-process with the course's configuration is :mod:`autograder.nbgrader.api`.
"""

from __future__ import annotations

import json
import os
import sys
from importlib import metadata
from pathlib import Path
from urllib.parse import unquote, urlparse

#: The folder holding this package: the checkout, when it runs from one (an editable install).
REPO_ROOT = Path(__file__).resolve().parents[1]
#: The course's nbgrader configuration, in the course folder; ``nbgrader`` commands run from
#: there read it too.
NBGRADER_CONFIG = "nbgrader_config.py"
#: Environment variable naming the course folder (``--course`` overrides it).
COURSE_ENV = "ROTATIONS_COURSE"

SOURCE_DIR = "solutions"
RELEASE_DIR = "exercises"


class UsageError(Exception):
    """A command was given something it cannot work with (exit status 2)."""


def is_course(folder: Path) -> bool:
    """Whether ``folder`` is a course folder: it holds ``solutions/`` and nbgrader_config.py."""
    return (Path(folder) / SOURCE_DIR).is_dir() and (Path(folder) / NBGRADER_CONFIG).is_file()


def _installed_from() -> Path | None:
    """The folder ``pip install`` was given when it installed this package (PEP 610)."""
    try:
        text = metadata.distribution("rotation-course").read_text("direct_url.json")
        url = urlparse(json.loads(text or "{}").get("url", ""))
    except (metadata.PackageNotFoundError, ValueError):
        return None
    return Path(unquote(url.path)) if url.scheme == "file" else None


def find_course(given: Path | None = None, start: Path | None = None) -> Path:
    """The course folder a command works on.

    ``given`` (``--course``), else ``$ROTATIONS_COURSE``; else the first course folder (see
    :func:`is_course`) at or above ``start`` (a notebook) or the working directory; else the
    checkout this package runs from or was installed from. A UsageError says what to do when
    there is none.
    """
    for folder, origin in ((given, "--course"), (os.environ.get(COURSE_ENV), COURSE_ENV)):
        if folder:
            folder = Path(folder).expanduser().resolve()
            if not is_course(folder):
                raise UsageError(
                    f"{origin} {folder} is not a course folder: expected "
                    f"{SOURCE_DIR}/ and {NBGRADER_CONFIG} in it (the course's "
                    "checkout holds both)"
                )
            return folder
    here = [Path(p).resolve() for p in (start, Path.cwd()) if p is not None]
    for folder in [d for p in here for d in (p, *p.parents)] + [REPO_ROOT, _installed_from()]:
        if folder is not None and is_course(folder):
            return folder
    raise UsageError(
        f"cannot find the course: no folder holding {SOURCE_DIR}/ and "
        f"{NBGRADER_CONFIG} at or above {here[0]}; run the command inside the "
        f"course's checkout, or give --course DIR (or set {COURSE_ENV}=DIR)"
    )


def assignments(course: Path) -> list[str]:
    """The assignments of a course: the folders of ``solutions/`` that hold notebooks."""
    src = Path(course) / SOURCE_DIR
    if not src.is_dir():
        return []
    return sorted(
        p.name
        for p in src.iterdir()
        if p.is_dir() and not p.name.startswith(".") and any(p.glob("*.ipynb"))
    )


def source_notebooks(course: Path, assignment: str) -> list[str]:
    """Notebook names (without ``.ipynb``) of one assignment, sorted."""
    folder = Path(course) / SOURCE_DIR / assignment
    return sorted(p.stem for p in folder.glob("*.ipynb"))


def require_assignment(course: Path, assignment: str) -> Path:
    """``solutions/<assignment>`` of the course, or a UsageError naming the ones that exist."""
    folder = Path(course) / SOURCE_DIR / assignment
    if "+" in assignment or assignment.strip() != assignment:
        raise UsageError(
            f"assignment names may not contain '+' or surrounding spaces: {assignment!r}"
        )
    if not folder.is_dir() or not any(folder.glob("*.ipynb")):
        known = ", ".join(assignments(course)) or "none"
        raise UsageError(
            f"no assignment {assignment!r} in {Path(course) / SOURCE_DIR} "
            f"(expected a folder of source notebooks; assignments found: {known})"
        )
    return folder


def ensure_tools_on_path() -> None:
    """Put this interpreter's bin folder first on PATH: nbgrader runs ``alembic``, kernels
    start as ``python``, both must be this environment's."""
    bindir = os.path.dirname(sys.executable)
    if bindir not in os.environ.get("PATH", "").split(os.pathsep):
        os.environ["PATH"] = bindir + os.pathsep + os.environ.get("PATH", "")
