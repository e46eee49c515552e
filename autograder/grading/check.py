"""``python -m autograder check``'s grading of one notebook: the visible tests, the public
seed, the same :func:`~autograder.grading.notebook.grade_notebook` as ``grade``; the kernel
starts as soon as the notebook and the assignment are read and the sandbox is tried; the plans
of the visible tests are read from the cache (or planned) and the checks imported while it
starts and runs."""

from __future__ import annotations

import dataclasses
import os
import re
import tempfile
from pathlib import Path

from ..course import SOURCE_DIR, UsageError, source_notebooks
from .cells import nbgrader_meta
from .notebook import GradeOptions, grade_notebook, kernel_library, start_student_kernel
from .source import load_assignment, solutions_for
from .submission import prepare_submission, read_notebook_file

__all__ = ["check_notebook"]


def check_notebook(path: Path, course: Path, timeout: int = 30, sandbox: bool | None = None):
    """A learner's self-check of one notebook: visible tests, public seed, the same pipeline.

    Returns (result dict, Assignment, notebook name, note)."""
    from concurrent.futures import ThreadPoolExecutor

    from ..course import require_assignment
    from . import sandbox as sb

    path = Path(path).resolve()
    with (
        tempfile.TemporaryDirectory(prefix="rotations-check-") as tmp,
        ThreadPoolExecutor(2) as pool,
    ):
        # whether bubblewrap can make a sandbox here is tried while the notebook is read
        probe = pool.submit(sb.sandbox_available) if sandbox is None else None
        try:
            student_nb = read_notebook_file(path)
        except ValueError as exc:
            raise UsageError(
                f"{path} is not a readable Jupyter notebook ({exc}); expected an "
                ".ipynb file saved by Jupyter"
            ) from None
        assignment = _assignment_of(path, course, student_nb)
        folder = require_assignment(Path(course), assignment)
        match = _notebook_of(path, course, assignment)
        note = ""
        if probe is not None:
            sandbox = probe.result() is None
            if not sandbox:
                note = (
                    "bubblewrap is not installed, so your notebook ran without the sandbox "
                    "the grader uses (fine for your own code)"
                )
        opts = GradeOptions(
            cell_timeout=timeout, notebook_timeout=max(300, 10 * timeout), sandbox=sandbox
        )
        info = load_assignment(course, assignment, visible_only=True)
        src = info.sources[match]
        prepare_submission(student_nb, src)  # cells as the release defines them, as grade
        os.chmod(tmp, 0o755)
        lib = kernel_library(Path(tmp))
        scratch = Path(tmp) / "scratch"
        # the kernel starts before the grader reads the plans of the visible tests (from the
        # cache) and imports the checks; the learner reads the verdicts, not the outputs, so it
        # renders no figure or LaTeX
        kernel = pool.submit(
            start_student_kernel, folder, match, student_nb, scratch, opts, lib, ["text/plain"]
        )
        try:
            from .judge import preload_checks
            from .plan_cache import visible_plans

            plans = visible_plans(
                folder / f"{match}.ipynb",
                src.tests,
                lambda: solutions_for(
                    dataclasses.replace(info, notebooks=[match], sources={match: src})
                )[match],
            )
            preload_checks()  # the judge needs them once the kernel is done: imported meanwhile
            result = grade_notebook(
                info,
                match,
                "self-check",
                student_nb,
                scratch,
                opts,
                {},
                lib,
                plans=plans,
                kernel=kernel,
            )
        finally:
            if kernel.exception() is None:
                sb.stop_kernel(kernel.result()[0])  # (a second stop is harmless)
    return result, info, match, note


def _notebook_of(path: Path, course: Path, assignment: str) -> str:
    """The name of the assignment's notebook that the learner's file at ``path`` is a copy
    of."""
    names = source_notebooks(Path(course), assignment)
    match = next((n for n in names if n.lower() in path.stem.lower()), None)
    if match is None and len(names) == 1:
        match = names[0]
    if match is None:
        raise UsageError(
            f"{path.name} is not a notebook of assignment {assignment} (expected "
            f"one of {', '.join(n + '.ipynb' for n in names)})"
        )
    return match


def _assignment_of(path: Path, course: Path, nb) -> str:
    """The assignment a learner's notebook belongs to: by its folder, its name, else by the
    grade ids of its cells."""
    from ..course import assignments

    known = assignments(course)
    for part in reversed(path.parts[:-1]):
        if part in known:
            return part
    for name in known:
        if path.stem.startswith(name):
            return name
    ids = {nbgrader_meta(c).get("grade_id") for c in nb.cells} - {None}
    best, overlap = None, 0
    for name in known:
        folder = Path(course) / SOURCE_DIR / name
        theirs = set()
        for f in folder.glob("*.ipynb"):
            theirs |= {
                m.group(1)
                for m in re.finditer(r'"grade_id":\s*"([^"]+)"', f.read_text(encoding="utf-8"))
            }
        if len(ids & theirs) > overlap:
            best, overlap = name, len(ids & theirs)
    if best is None:
        raise UsageError(
            f"cannot tell which assignment {path.name} belongs to: keep it in a "
            f"folder named after its assignment ({', '.join(known)})"
        )
    return best
