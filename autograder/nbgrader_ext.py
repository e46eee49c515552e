"""Preprocessors that the course plugs into nbgrader's own pipeline (see ``nbgrader_config.py``).

nbgrader 0.9.6 leaves four gaps that this course cannot accept:

``BoundedExecute``
    nbgrader bounds each cell (``Execute.timeout``) but not a notebook: a notebook with k
    looping cells takes k timeouts.  This is nbgrader's ``Execute`` with a deadline for the whole
    notebook: each cell gets ``min(cell timeout, time left)`` and the cells still waiting when the
    deadline has passed are not run; they get an error output ``NotebookTimeoutError`` and so
    score 0, like a cell that timed out.  A kernel that does not come back after the timeout's
    interrupt (code that catches ``KeyboardInterrupt``) makes nbgrader abandon the whole
    notebook; here the remaining cells are marked not run instead, so the cells that ran keep
    their points.
    It also guards the checks: before the first cell it imports ``autograder.checks`` and
    ``rotations`` and notes every function and module of those packages (and of numpy, math,
    sympy, builtins); before each test cell it puts back whatever the notebook's code replaced
    (``autograder.checks.check_rot_x = lambda f: None``, a fake module in ``sys.modules``,
    ``np.allclose = ...``) and prints a flag ``AUTOGRADER-FLAG: ... restored ...`` in that cell.
``StderrNeverCostsPoints``
    nbgrader scores a test cell 0 as soon as anything reaches stderr (``utils.determine_grade``),
    even when its assertions pass.  Warnings are not mistakes: stderr text of an autograded test
    cell is kept, labelled as ordinary output, so that only errors cost points.
``HideHiddenTestTracebacks``
    For feedback: ``ClearHiddenTests`` removes the hidden test code, but a traceback still quotes
    the failing hidden line.  In test cells the traceback is cut to its last line, the learner's
    message (``AssertionError: rot_x(0.5) returned ... expected ... - transposed?``).
``CanonicalReleaseMetadata``
    For release: notebook and cell metadata are reduced to what a learner's notebook needs, and
    missing cell ids are derived from the cell's position and grade id, so that releasing twice
    gives byte-for-byte the same ``exercises/``.
"""

from __future__ import annotations

import ast
import hashlib

from nbclient.util import ensure_async
from nbformat.notebooknode import NotebookNode
from nbgrader import utils
from nbgrader.preprocessors import Execute, NbGraderPreprocessor
from traitlets import Integer, List, Unicode

from .bounded import CELL_TIMEOUT_ENAME, NOTEBOOK_TIMEOUT_ENAME, BoundedCells

__all__ = ["BoundedExecute", "CanonicalReleaseMetadata", "HideHiddenTestTracebacks",
           "StderrNeverCostsPoints", "CELL_TIMEOUT_ENAME", "NOTEBOOK_TIMEOUT_ENAME"]


#: Run silently in the kernel before the first cell: import the checks, note what they are.
_GUARD_INSTALL = """
def _autograder_install_guard(imports={imports!r}, patterns={patterns!r}):
    import builtins, fnmatch, importlib, sys, types
    for name in imports:
        try:
            importlib.import_module(name)
        except Exception:
            pass
    kept = {{}}
    for name, module in list(sys.modules.items()):
        if isinstance(module, types.ModuleType) and any(
                fnmatch.fnmatchcase(name, p) for p in patterns):
            if name == "builtins":  # the kernel swaps input, get_ipython, ... itself
                keep = lambda v: isinstance(v, (types.BuiltinFunctionType, type))
            else:
                keep = lambda v: callable(v) or isinstance(v, types.ModuleType)
            kept[name] = (module, {{k: v for k, v in vars(module).items()
                                    if not k.startswith("_") and keep(v)}})
    def check(modules=sys.modules):
        restored = []
        for name, (module, attrs) in kept.items():
            if modules.get(name) is not module:
                modules[name] = module
                restored.append("the module " + name)
            space = vars(module)
            for key, value in attrs.items():
                if space.get(key) is not value:
                    space[key] = value
                    restored.append(name + "." + key)
        return restored
    sys._autograder_guard = check
_autograder_install_guard()
del _autograder_install_guard
"""
#: Evaluated silently before each test cell: what the guard restored (a list of names).
_GUARD_CHECK = "__import__('sys')._autograder_guard()"


def is_test_cell(cell) -> bool:
    """An autograded test cell: a code cell with points that is not itself a solution."""
    return cell.cell_type == "code" and utils.is_grade(cell) and not utils.is_solution(cell)


class BoundedExecute(BoundedCells, Execute):
    """nbgrader's ``Execute`` with a time bound on the whole notebook (``notebook_timeout``,
    see :mod:`autograder.bounded`) and a guard on the checks (see the module docstring)."""

    notebook_timeout = Integer(
        300,
        allow_none=True,
        help="Seconds the whole notebook may run; cells not started by then score 0. "
        "None or a value <= 0 means no bound (nbgrader's behaviour).",
    ).tag(config=True)

    guard_imports = List(
        ["autograder.checks", "rotations", "rotations.symbolic"],
        help="Modules imported before the first cell so that their functions can be guarded.",
    ).tag(config=True)

    guard_modules = List(
        ["autograder", "autograder.*", "rotations", "rotations.*", "numpy", "numpy.linalg",
         "numpy.testing", "math", "cmath", "sympy", "builtins"],
        help="Modules (fnmatch patterns) whose functions are restored before each test cell.",
    ).tag(config=True)

    guard_flag = Unicode(
        "AUTOGRADER-FLAG: checks guarded: the notebook's code replaced {what} (restored before "
        "the tests ran)",
        help="Stdout line printed in a test cell when the guard restored something.",
    ).tag(config=True)

    _guarding: bool = False  # the guard is installed in the kernel

    def preprocess(self, nb, resources=None, km=None):
        """Execute ``nb`` as nbgrader does, with the notebook's deadline set from now."""
        self.start_clock()
        self._guarding = False
        try:
            return super().preprocess(nb, resources, km=km)
        finally:
            self._deadline = None

    async def _run_silently(self, code: str, result: str | None = None):
        """Run ``code`` in the kernel, invisibly (no outputs, no history); the repr of the
        expression ``result`` afterwards, or None."""
        exprs = {"result": result} if result else {}
        msg_id = await ensure_async(self.kc.execute(
            code, silent=True, store_history=False, user_expressions=exprs, allow_stdin=False))
        reply = await self.async_wait_for_reply(msg_id)
        if not reply or reply["content"].get("status") != "ok" or not result:
            return None
        value = reply["content"].get("user_expressions", {}).get("result", {})
        return value.get("data", {}).get("text/plain") if value.get("status") == "ok" else None

    async def before_cell(self, cell) -> list[str]:
        """Install the guard before the first code cell; run it before each test cell.
        Returns what it restored."""
        if not self._guarding:
            self._guarding = True
            await self._run_silently(_GUARD_INSTALL.format(
                imports=list(self.guard_imports), patterns=list(self.guard_modules)))
            return []
        if not is_test_cell(cell):
            return []
        text = await self._run_silently("", result=_GUARD_CHECK)
        try:
            restored = ast.literal_eval(text) if text else ["the guard of the checks"]
        except (ValueError, SyntaxError):
            restored = ["the guard of the checks"]
        return [str(x) for x in restored]

    def after_cell(self, cell, restored) -> None:
        """Put the guard's flag first in the test cell's outputs."""
        if restored:
            self.log.warning("Restored before a test cell: %s", ", ".join(restored))
            what = ", ".join(restored[:3]) + (f" and {len(restored) - 3} more"
                                              if len(restored) > 3 else "")
            text = self.guard_flag.format(what=what) + "\n"
            cell.outputs.insert(0, NotebookNode(output_type="stream", name="stdout", text=text))


class StderrNeverCostsPoints(NbGraderPreprocessor):
    """Relabel stderr text of autograded test cells as stdout, so warnings do not zero a cell."""

    def preprocess_cell(self, cell, resources, cell_index):
        if is_test_cell(cell):
            for output in cell.get("outputs", []):
                if output.output_type == "stream" and output.name == "stderr":
                    output.name = "stdout"
        return cell, resources


class HideHiddenTestTracebacks(NbGraderPreprocessor):
    """Cut the tracebacks of test cells to their last line: the message, never the test code."""

    def preprocess_cell(self, cell, resources, cell_index):
        if is_test_cell(cell):
            for output in cell.get("outputs", []):
                if output.output_type == "error":
                    output.traceback = [f"{output.ename}: {output.evalue}"]
        return cell, resources


class CanonicalReleaseMetadata(NbGraderPreprocessor):
    """Keep only the metadata a released notebook needs; give every cell a stable id."""

    notebook_metadata = List(
        ["kernelspec", "language_info", "jupytext"],
        help="Notebook metadata keys kept in a release.",
    ).tag(config=True)

    cell_metadata = List(
        ["nbgrader", "deletable", "editable", "tags", "slideshow", "jupyter"],
        help="Cell metadata keys kept in a release.",
    ).tag(config=True)

    def preprocess(self, nb, resources):
        for key in list(nb.metadata):
            if key not in self.notebook_metadata:
                del nb.metadata[key]
        lang = nb.metadata.get("language_info")
        if lang is not None:  # keep the language, drop the interpreter version of the author
            nb.metadata["language_info"] = NotebookNode(
                {k: v for k, v in lang.items() if k in ("name", "file_extension", "mimetype",
                                                        "codemirror_mode", "pygments_lexer",
                                                        "nbconvert_exporter")}
            )
        used: set[str] = set()
        for index, cell in enumerate(nb.cells):
            for key in list(cell.metadata):
                if key not in self.cell_metadata:
                    del cell.metadata[key]
            if nb.nbformat == 4 and nb.nbformat_minor >= 5:
                cell_id = cell.get("id")
                if not cell_id or cell_id in used:
                    grade_id = cell.metadata.get("nbgrader", {}).get("grade_id", "")
                    digest = hashlib.sha1(f"{index}:{grade_id}:{cell.source}".encode()).hexdigest()
                    cell_id = digest[:12]
                    cell["id"] = cell_id
                used.add(cell_id)
        return nb, resources
