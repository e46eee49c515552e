"""``python -m autograder release``: regenerate ``exercises/`` from ``solutions/``.

Each assignment is released by nbgrader's own ``generate_assignment`` (solutions replaced by
stubs, hidden tests removed, outputs cleared, test cells locked, checksums computed) in a
throwaway working course with its own gradebook, then copied over ``exercises/<assignment>/``.
The course's ``CanonicalReleaseMetadata`` step makes the result byte-for-byte reproducible, so
``tests/autograder/test_cli_release.py`` can prove that ``exercises/`` is in step with
``solutions/``.
"""

from __future__ import annotations

import contextlib
import filecmp
import shutil
import tempfile
from collections.abc import Iterator
from pathlib import Path

from ..course import RELEASE_DIR, SOURCE_DIR, UsageError, assignments, require_assignment
from .api import WORK_RELEASE, WORK_SOURCE, nbgrader_api, nbgrader_config

#: Files never copied from a source folder into a release.
IGNORED = shutil.ignore_patterns(
    ".ipynb_checkpoints", "__pycache__", "*.pyc", ".DS_Store", "*.db", "*.db-journal", "feedback"
)


class ReleaseError(RuntimeError):
    """nbgrader could not release an assignment (its log says why)."""


@contextlib.contextmanager
def generated(source_folder: Path, assignment: str, course: Path | None = None) -> Iterator[Path]:
    """nbgrader's ``generate_assignment`` of the notebooks in ``source_folder`` as
    ``assignment``, configured by ``course``'s ``nbgrader_config.py`` (default: the course
    found by :func:`~autograder.course.find_course`), in a throwaway working course.

    Yields the working course: ``release/<assignment>`` holds the released notebooks and
    ``gradebook.db`` what nbgrader recorded of them.  It is removed on leaving the block.
    Raises :class:`ReleaseError` with nbgrader's log when nbgrader fails.
    """
    with tempfile.TemporaryDirectory(prefix="autograder-generate-") as tmp:
        work = Path(tmp)
        shutil.copytree(source_folder, work / WORK_SOURCE / assignment, ignore=IGNORED)
        (work / "exchange").mkdir()  # else nbgrader logs a CRITICAL "Unwritable directory"
        api = nbgrader_api(nbgrader_config(work, course=course))
        result = api.generate_assignment(assignment, force=True, create=True)
        if not result.get("success") or not (work / WORK_RELEASE / assignment).is_dir():
            raise ReleaseError(
                f"nbgrader generate_assignment failed for {assignment!r}:\n"
                f"{result.get('log', '')}{result.get('error', '')}"
            )
        yield work


def generate_release(course: Path, assignment: str, dest: Path) -> Path:
    """Release ``solutions/<assignment>`` of ``course`` into the folder ``dest`` (replaced).

    Returns ``dest``.  Nothing is written into ``course``; nbgrader works in a temporary folder.
    """
    src = require_assignment(course, assignment)
    dest = Path(dest)
    with generated(src, assignment, course=course) as work:
        if dest.exists():
            shutil.rmtree(dest)
        dest.parent.mkdir(parents=True, exist_ok=True)
        shutil.copytree(work / WORK_RELEASE / assignment, dest)
    return dest


def release(
    course: Path, names: list[str] | None = None, dest_root: Path | None = None
) -> list[Path]:
    """Release the named assignments (all when ``names`` is empty) into ``dest_root``
    (default ``course/exercises``); returns the released folders."""
    course = Path(course)
    names = list(names or assignments(course))
    if not names:
        raise UsageError(
            f"no assignments to release: {course / SOURCE_DIR} holds no folder of notebooks"
        )
    root = Path(dest_root) if dest_root is not None else course / RELEASE_DIR
    return [generate_release(course, name, root / name) for name in names]


def differences(a: Path, b: Path) -> list[str]:
    """Relative paths that differ between the folder trees ``a`` and ``b`` (byte comparison)."""
    out: list[str] = []

    def walk(cmp: filecmp.dircmp, prefix: str) -> None:
        out.extend(prefix + n for n in cmp.left_only + cmp.right_only + cmp.funny_files)
        _, mismatch, errors = filecmp.cmpfiles(cmp.left, cmp.right, cmp.common_files, shallow=False)
        out.extend(prefix + n for n in mismatch + errors)
        for name, sub in sorted(cmp.subdirs.items()):
            walk(sub, f"{prefix}{name}/")

    walk(filecmp.dircmp(a, b, ignore=[".ipynb_checkpoints", "__pycache__"]), "")
    return sorted(out)
