"""Run an assignment's source notebook in this process, with some solution cells rewritten.

Faster than grading in a sandbox (no kernel, no nbgrader): the test cells, hidden tests
included, run in one namespace as they would in a learner's kernel (their source in
linecache, where the integrity check reads a function's source), and each test cell's
outcome (its printed lines, or the message of the check that failed) is returned. Used by the
tests of error carried forward and of the tasks' judgements.
"""

from __future__ import annotations

import contextlib
import io
import linecache
import re
from pathlib import Path

import nbformat

ROOT = Path(__file__).resolve().parents[2]
SOLUTION_BLOCK = re.compile(r"^[ \t]*### (BEGIN|END) SOLUTION[ \t]*\n?", re.MULTILINE)
HIDDEN_BLOCK = re.compile(r"^[ \t]*### (BEGIN|END) HIDDEN TESTS[ \t]*\n?", re.MULTILINE)


def _meta(cell) -> dict:
    return cell.get("metadata", {}).get("nbgrader", {}) or {}


def run_source(
    assignment: str, replace: dict[str, str] | None = None, hidden: bool = True
) -> dict[str, tuple[bool, str]]:
    """``{test grade_id: (passed, text)}`` for the model answer of ``assignment`` with the
    solution cells in ``replace`` (grade_id -> code) rewritten; ``hidden=False`` leaves the
    hidden tests out (what a learner's own run shows)."""
    nb = nbformat.read(ROOT / "solutions" / assignment / f"{assignment}.ipynb", as_version=4)
    namespace: dict = {"__name__": "__main__", "display": lambda *args, **kwargs: None}
    results = {}
    for cell in nb.cells:
        if cell.cell_type != "code":
            continue
        meta = _meta(cell)
        gid = meta.get("grade_id")
        source = SOLUTION_BLOCK.sub("", cell.source)
        if replace and gid in replace:
            source = replace[gid]
        is_test = meta.get("grade") and not meta.get("solution")
        if is_test:
            if hidden:
                source = HIDDEN_BLOCK.sub("", source)
            else:
                source = source.split("### BEGIN HIDDEN TESTS")[0]
        out = io.StringIO()
        filename = f"<{gid}>"  # in linecache, as IPython keeps a cell's source: the checks
        linecache.cache[filename] = (len(source), None, source.splitlines(True), filename)
        try:
            with contextlib.redirect_stdout(out):
                exec(compile(source, filename, "exec"), namespace)
        except AssertionError as exc:
            if not is_test:
                raise
            results[gid] = (False, out.getvalue() + str(exc))
            continue
        except Exception as exc:
            if not is_test:
                continue
            results[gid] = (False, out.getvalue() + f"{type(exc).__name__}: {exc}")
            continue
        if is_test:
            results[gid] = (True, out.getvalue())
    return results
