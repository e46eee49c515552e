"""nbgrader driven in-process with the course's configuration.  nbgrader always runs in a
throwaway *working course* (a temporary or ``OUT/work`` folder with its own gradebook),
configured by the course's ``nbgrader_config.py`` with only the course root, the folders
inside it and the gradebook overridden: nothing is written into the course except the released
notebooks."""

from __future__ import annotations

import functools
import logging
from pathlib import Path

from ..course import NBGRADER_CONFIG, ensure_tools_on_path, find_course

__all__ = ["WORK_RELEASE", "WORK_SOURCE", "alembic_head", "nbgrader_api", "nbgrader_config"]

#: Names nbgrader uses inside a working course.
WORK_SOURCE, WORK_RELEASE = "source", "release"


def nbgrader_config(work: Path, db_url: str | None = None, course: Path | None = None):
    """The nbgrader ``Config`` of ``course`` (default: :func:`find_course`) re-rooted at the
    working course ``work``.

    ``work`` holds ``source/<assignment>`` and receives ``release/``, ``submitted/``,
    ``autograded/``, ``feedback/``; the gradebook is ``work/gradebook.db`` unless ``db_url``.
    """
    from traitlets.config.loader import PyFileConfigLoader

    ensure_tools_on_path()
    cfg = PyFileConfigLoader(NBGRADER_CONFIG, path=str(find_course(course))).load_config()
    work = Path(work).resolve()
    cfg.CourseDirectory.root = str(work)
    cfg.CourseDirectory.source_directory = WORK_SOURCE
    cfg.CourseDirectory.release_directory = WORK_RELEASE
    cfg.CourseDirectory.db_url = db_url or f"sqlite:///{work / 'gradebook.db'}"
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
def alembic_head() -> str:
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

    nbgrader.api.get_alembic_version = alembic_head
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
