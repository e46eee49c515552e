"""Where the course lives and how to drive nbgrader in-process with the course's configuration.

Every ``python -m autograder`` command works on a *course folder* (the repository by default)
holding ``solutions/<assignment>/*.ipynb`` (nbgrader's source) and ``exercises/`` (its release).
nbgrader itself always runs in a throwaway *working course* (a temporary or ``OUT/work`` folder
with its own gradebook), configured by the repository's ``nbgrader_config.py`` with only the
course root, the gradebook and the timeouts overridden: nothing is written into the repository
except the released notebooks.
"""

from __future__ import annotations

import functools
import logging
import os
import sys
from pathlib import Path

#: The repository (the package is installed editable from it).
REPO_ROOT = Path(__file__).resolve().parents[1]
#: The course's nbgrader configuration, also read by ``nbgrader`` commands run from the repo root.
NBGRADER_CONFIG = REPO_ROOT / "nbgrader_config.py"

SOURCE_DIR = "solutions"
RELEASE_DIR = "exercises"
#: Names nbgrader uses inside a working course.
WORK_SOURCE, WORK_RELEASE = "source", "release"

#: Environment variable from which the checks draw the hidden test cases.
SEED_ENV = "ROTATIONS_HIDDEN_SEED"


class UsageError(Exception):
    """A command was given something it cannot work with (exit status 2)."""


def assignments(course: Path) -> list[str]:
    """The assignments of a course: the folders of ``solutions/`` that hold notebooks."""
    src = Path(course) / SOURCE_DIR
    if not src.is_dir():
        return []
    return sorted(
        p.name for p in src.iterdir()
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
        raise UsageError(f"assignment names may not contain '+' or surrounding spaces: "
                         f"{assignment!r}")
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


def nbgrader_config(work: Path, db_url: str | None = None, cell_timeout: int | None = None,
                    notebook_timeout: int | None = None):
    """The course's nbgrader ``Config`` re-rooted at the working course ``work``.

    ``work`` holds ``source/<assignment>`` and receives ``release/``, ``submitted/``,
    ``autograded/``, ``feedback/``; the gradebook is ``work/gradebook.db`` unless ``db_url``.
    """
    from traitlets.config.loader import PyFileConfigLoader

    ensure_tools_on_path()
    cfg = PyFileConfigLoader(NBGRADER_CONFIG.name, path=str(NBGRADER_CONFIG.parent)).load_config()
    work = Path(work).resolve()
    cfg.CourseDirectory.root = str(work)
    cfg.CourseDirectory.source_directory = WORK_SOURCE
    cfg.CourseDirectory.release_directory = WORK_RELEASE
    cfg.CourseDirectory.db_url = db_url or f"sqlite:///{work / 'gradebook.db'}"
    if cell_timeout is not None:
        cfg.SandboxedJudge.cell_timeout = int(cell_timeout)
    if notebook_timeout is not None:
        cfg.SandboxedJudge.notebook_timeout = int(notebook_timeout)
    # the API would otherwise look for an exchange in /srv/nbgrader/exchange
    cfg.Exchange.root = str(work / "exchange")
    return cfg


def quiet_nbgrader_logging() -> None:
    """nbgrader logs to the root handlers at INFO; the CLI keeps its own output readable."""
    for name in ("traitlets", "NbGraderAPI"):
        logger = logging.getLogger(name)
        logger.propagate = False
        if not any(isinstance(h, logging.NullHandler) for h in logger.handlers):
            logger.addHandler(logging.NullHandler())


@functools.cache
def _alembic_head() -> str:
    """The gradebook schema version nbgrader stamps on a new gradebook, read in-process.

    nbgrader (``api.get_alembic_version``) runs the ``alembic`` command for it, a subprocess of
    several seconds on a loaded machine; the value is the same.
    """
    from alembic.config import Config as AlembicConfig
    from alembic.script import ScriptDirectory
    from nbgrader.dbutil import ALEMBIC_DIR

    cfg = AlembicConfig()
    cfg.set_main_option("script_location", ALEMBIC_DIR)
    return ScriptDirectory.from_config(cfg).get_current_head()


def nbgrader_api(cfg):
    """An in-process ``NbGraderAPI`` (saves the ~2 s import of each ``nbgrader`` command)."""
    import nbgrader.api
    from nbgrader.apps import NbGraderAPI
    from nbgrader.coursedir import CourseDirectory

    nbgrader.api.get_alembic_version = _alembic_head
    quiet_nbgrader_logging()
    coursedir = CourseDirectory(config=cfg)
    api = NbGraderAPI(coursedir=coursedir, config=cfg)
    api.log_level = logging.INFO
    for handler in list(api.log.handlers):
        if not isinstance(handler, logging.NullHandler):
            api.log.removeHandler(handler)
    api.log.propagate = False
    api.log.addHandler(logging.NullHandler())
    return api
