"""The course's steps in nbgrader's own pipeline (see ``nbgrader_config.py``).

``SandboxedJudge`` (autograde: ``nbgrader autograde`` and formgrader's Autograde button)
    Grades the notebook with the very function ``python -m autograder grade`` uses for each
    notebook (:func:`autograder.grading.notebook.grade_notebook`): the instructor's source
    notebook (``solutions/``) plans the probes here, the student's kernel runs in the
    bubblewrap sandbox and answers them with plain data, the verdicts are made here after the
    kernel is gone, and the private seed (``ROTATIONS_HIDDEN_SEED``) is read in this process
    only. It takes the notebook the student handed in (``submitted/<student>/<assignment>/``,
    not nbgrader's sanitised copy, so the score is ``grade``'s to the point) and replaces the
    notebook's cells by the graded notebook: each test cell carries the instructor's nbgrader
    metadata and outputs that nbgrader's ``SaveAutoGrades`` scores exactly as the judge did,
    the written answers reach manual grading with nbgrader's checksum semantics, and a first
    cell shows the score, a second (for the instructor only) the judge's flags. Status, score
    and flags also go into the class gradebook (:mod:`autograder.grading.gradebook`).
``RepairCellMetadata`` (first step of autograde's sanitising)
    nbgrader's sanitising steps stop on a student's corrupted nbgrader metadata (a list as
    grade_id, a word as points, metadata that is not a mapping), and an odd schema version
    stops ``nbgrader autograde`` for the whole class. The sanitised copy is not what is graded,
    so a cell whose nbgrader metadata nbgrader cannot validate loses it there; the judge reads
    the handed-in cells as the release defines them, as ``grade`` does (metadata restored from
    the release, flagged).
``TolerantNotebookExporter`` (autograde's reader, ``c.Autograde.exporter_class``)
    nbgrader reads a handed-in file with nbformat before any step runs, and a file that is not
    a notebook (bad JSON, not UTF-8, metadata that is not a mapping) ends that student there,
    with nothing in the gradebook. This reader gives such a file an empty notebook instead,
    so the judge, which reads the handed-in file itself, records it as ``invalid`` (0) with
    the reason.
``DropInstructorNotes`` (feedback)
    Removes the instructor's cell (the judge's flags) from the feedback a student gets.
``CanonicalReleaseMetadata`` (release)
    Notebook and cell metadata are reduced to what a learner's notebook needs, and missing cell
    ids are derived from the cell's position and grade id, so that releasing twice gives
    byte-for-byte the same ``exercises/``.
"""

from __future__ import annotations

import functools
import hashlib
import os
import shutil
import tempfile
from pathlib import Path

import nbformat
from nbconvert.exporters import NotebookExporter
from nbformat.notebooknode import NotebookNode
from nbgrader.preprocessors import NbGraderPreprocessor
from traitlets import Bool, Integer, List

from ..grading.cells import nbgrader_meta

__all__ = [
    "CanonicalReleaseMetadata",
    "DropInstructorNotes",
    "RepairCellMetadata",
    "SandboxedJudge",
    "TolerantNotebookExporter",
]

#: Set (to anything but 0/false/no) to grade without bubblewrap, like ``grade --no-sandbox``.
NO_SANDBOX_ENV = "ROTATIONS_NO_SANDBOX"


def _env_flag(name: str) -> bool:
    return os.environ.get(name, "").strip().lower() not in ("", "0", "false", "no")


class TolerantNotebookExporter(NotebookExporter):
    """nbgrader's notebook exporter, reading a file that is not a notebook as an empty one."""

    def from_file(self, file_stream, resources=None, **kw):
        try:
            nb = nbformat.reads(file_stream.read(), as_version=4)
            if not isinstance(nb.get("cells"), list):
                raise ValueError("no list of cells")
        except Exception:
            self.log.warning(
                "Not a readable notebook: sanitised as an empty one (the judge "
                "records it as invalid)"
            )
            nb = nbformat.v4.new_notebook()
        return self.from_notebook_node(nb, resources=resources, **kw)


class RepairCellMetadata(NbGraderPreprocessor):
    """Drop the nbgrader metadata nbgrader cannot validate, so its sanitising never stops."""

    def preprocess(self, nb, resources):
        from nbgrader.nbgraderformat import MetadataValidator

        validator = MetadataValidator()
        if not isinstance(nb.get("metadata"), dict):
            nb["metadata"] = NotebookNode({})
        cells = []
        for cell in nb.get("cells", []):
            if not isinstance(cell, dict) or not isinstance(cell.get("source", ""), str):
                continue
            if not isinstance(cell.get("metadata"), dict):
                cell["metadata"] = NotebookNode({})
            if "nbgrader" in cell["metadata"]:
                try:
                    meta = cell["metadata"]["nbgrader"]
                    if not isinstance(meta, dict) or not isinstance(meta.get("grade_id", ""), str):
                        raise ValueError("not nbgrader metadata")
                    validator.validate_cell(cell)
                    if meta.get("grade"):
                        float(meta["points"])
                except Exception:
                    self.log.warning(
                        "Cell metadata nbgrader cannot read is dropped from the "
                        "sanitised copy (the judge reports it)"
                    )
                    del cell["metadata"]["nbgrader"]
            cells.append(cell)
        nb["cells"] = cells
        return nb, resources


class DropInstructorNotes(NbGraderPreprocessor):
    """Remove the grader's cell for the instructor from a student's feedback."""

    def preprocess(self, nb, resources):
        from ..grading.feedback import without_instructor_notes

        return without_instructor_notes(nb), resources


@functools.lru_cache(maxsize=8)
def _assignment(course: str, assignment: str, stamp: tuple):
    """The assignment as the grader reads it and the model solution's namespaces (planned
    against), kept while the source files are unchanged (``stamp``)."""
    from ..grading.source import load_assignment, solutions_for

    info = load_assignment(Path(course), assignment)
    return info, solutions_for(info)


def _stamp(folder: Path) -> tuple:
    return tuple(
        sorted(
            (p.name, p.stat().st_mtime_ns, p.stat().st_size)
            for p in folder.iterdir()
            if p.is_file()
        )
    )


class SandboxedJudge(NbGraderPreprocessor):
    """nbgrader autograde's grading step: the course's judge (see the module docstring)."""

    sandbox = Bool(
        True,
        help="Run each student's kernel in the bubblewrap sandbox (as python -m autograder "
        "grade does). Without bubblewrap grading stops with an install hint, unless this is "
        "False (or ROTATIONS_NO_SANDBOX=1 in the environment): then kernels run unsandboxed "
        "and every notebook is flagged 'unsandboxed', as grade --no-sandbox.",
    ).tag(config=True)

    cell_timeout = Integer(30, help="Seconds one cell may run.").tag(config=True)
    notebook_timeout = Integer(
        300, help="Seconds one notebook may run in all; the cells not run by then score 0."
    ).tag(config=True)
    hide = List(
        [],
        help="Folders a kernel without a sandbox must not see besides the course "
        "checkout (the class folder is added).",
    ).tag(config=True)

    def _sandboxed(self) -> bool:
        return bool(self.sandbox) and not _env_flag(NO_SANDBOX_ENV)

    def preprocess(self, nb, resources):
        from nbgrader.coursedir import CourseDirectory

        from ..checks.seeds import HIDDEN_SEED_ENV
        from ..course import SOURCE_DIR
        from ..grading.gradebook import ClassGradebook
        from ..grading.notebook import GradeOptions
        from ..grading.sandbox import sandbox_available

        ids = resources["nbgrader"]
        student, assignment, name = ids["student"], ids["assignment"], ids["notebook"]
        coursedir = CourseDirectory(config=self.config)
        root = Path(coursedir.root).resolve()
        source = Path(coursedir.format_path(coursedir.source_directory, ".", assignment))
        source = source.resolve()
        if source.parent.name != SOURCE_DIR:
            raise RuntimeError(
                f"the course's judge reads the assignment from a folder named "
                f"{SOURCE_DIR}/ (nbgrader's source directory); got {source}"
            )
        sandboxed = self._sandboxed()
        if sandboxed:
            problem = sandbox_available()
            if problem:
                raise RuntimeError(
                    f"cannot sandbox the students' kernels: {problem}. Or, for code you trust, "
                    f"set {NO_SANDBOX_ENV}=1 (every notebook is then flagged 'unsandboxed')"
                )
        info, solutions = _assignment(str(source.parent.parent), assignment, _stamp(source))
        if name not in info.sources:
            raise RuntimeError(f"{name}.ipynb is not a notebook of {assignment} in {source}")
        submitted = (
            Path(coursedir.format_path(coursedir.submitted_directory, student, assignment))
            / f"{name}.ipynb"
        )
        opts = GradeOptions(
            jobs=1,
            seed=os.environ.get(HIDDEN_SEED_ENV) or None,
            cell_timeout=self.cell_timeout,
            notebook_timeout=self.notebook_timeout,
            progress=False,
            sandbox=sandboxed,
            hide=(str(root), *self.hide),
        )
        result = _judge(info, name, student, submitted, opts, solutions[name])
        graded = result.executed
        nb.cells = graded.cells
        for key in ("kernelspec", "language_info"):
            if key in graded.metadata:
                nb.metadata[key] = graded.metadata[key]
        with ClassGradebook(
            root, ids.get("db_url") or coursedir.db_url, course_id=coursedir.course_id
        ) as book:
            run = book.begin_run(assignment, key=f"nbgrader autograde {os.getpid()}", resume=False)
            book.record_verdict(run, result)
            book.finish_run(run)
        self.log.info(
            "Judged %s/%s/%s: %s, %g of %g points%s",
            student,
            assignment,
            name,
            result.status,
            result.score,
            result.max_score,
            f" (flags: {', '.join(result.flags)})" if result.flags else "",
        )
        return nb, resources


def _judge(info, name: str, student: str, submitted: Path, opts, solution):
    """Grade the handed-in file as ``grade`` grades one notebook; a submission that cannot be
    graded gets the release with every test at 0 and the reason."""
    from ..grading.feedback import not_graded_notebook, set_notes
    from ..grading.notebook import grade_notebook, kernel_library
    from ..grading.submission import changed_test_cells, prepare_submission, read_notebook_file

    src = info.sources[name]
    flags: list[str] = [] if opts.sandbox else ["unsandboxed"]
    try:
        student_nb = read_notebook_file(submitted)
    except (ValueError, OSError) as exc:
        detail = str(exc) if isinstance(exc, ValueError) else f"cannot read it ({exc.strerror})"
        return _failed(info, name, student, "invalid", detail, flags, opts, not_graded_notebook)
    flags += prepare_submission(student_nb, src)  # cells as the release defines them, as grade
    flags += changed_test_cells(student_nb, src.known_tests)
    work = Path(tempfile.mkdtemp(prefix="rotations-autograde-"))
    os.chmod(work, 0o711)
    try:
        lib = kernel_library(work)
        result = grade_notebook(info, name, student, student_nb, work / "s", opts, solution, lib)
    except Exception as exc:
        return _failed(
            info,
            name,
            student,
            "error",
            f"{type(exc).__name__}: {exc}"[:300],
            flags + ["autograder-error"],
            opts,
            not_graded_notebook,
        )
    finally:
        shutil.rmtree(work, ignore_errors=True)  # the student's scratch: untrusted
    result.flags = flags + [f for f in result.flags if f not in flags]
    set_notes(result.executed, flags=result.flags, sandboxed=opts.sandbox)
    return result


def _failed(info, name, student, status, detail, flags, opts, not_graded_notebook):
    """A notebook that cannot be graded: every test cell at 0, the release as its notebook."""
    from ..grading.results import CellResult, not_graded

    src = info.sources[name]
    result = not_graded(student, info, name, status, flags, detail)
    result.cells = [CellResult(gid, points, 0.0) for gid, points, _ in src.tests]
    result.executed = not_graded_notebook(src, status, detail, flags, opts.sandbox)
    return result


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
                {
                    k: v
                    for k, v in lang.items()
                    if k
                    in (
                        "name",
                        "file_extension",
                        "mimetype",
                        "codemirror_mode",
                        "pygments_lexer",
                        "nbconvert_exporter",
                    )
                }
            )
        used: set[str] = set()
        for index, cell in enumerate(nb.cells):
            for key in list(cell.metadata):
                if key not in self.cell_metadata:
                    del cell.metadata[key]
            if nb.nbformat == 4 and nb.nbformat_minor >= 5:
                cell_id = cell.get("id")
                if not cell_id or cell_id in used:
                    grade_id = nbgrader_meta(cell).get("grade_id", "")
                    digest = hashlib.sha1(f"{index}:{grade_id}:{cell.source}".encode()).hexdigest()
                    cell_id = digest[:12]
                    cell["id"] = cell_id
                used.add(cell_id)
        return nb, resources
