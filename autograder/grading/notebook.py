"""Grading one student's notebook (:func:`grade_notebook`): plan the probes in this process,
assemble the notebook to run, run it in the student's kernel (in the sandbox, bounded), judge
the outcomes here once that kernel is gone, add the flags (integrity, bounds hit) and build
the graded notebook."""

from __future__ import annotations

import contextlib
import os
import re
import shutil
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path

from .assemble import assemble
from .cells import nbgrader_meta
from .feedback import feedback_notebook, score_note, set_notes
from .results import CellResult, NotebookResult
from .source import Assignment
from .submission import submitted_work

__all__ = [
    "GradeOptions",
    "grade_notebook",
    "hidden_from_kernels",
    "kernel_library",
    "start_student_kernel",
]

#: Where the kernel-side harness is mounted inside the sandbox.
KERNEL_MOUNT = Path("/opt/rotations-kernel")


@dataclass
class GradeOptions:
    """Settings of one grading run (the command line's options)."""

    jobs: int = 0
    seed: str | None = None
    cell_timeout: int = 30
    notebook_timeout: int = 300
    progress: bool = True
    sandbox: bool = True
    limits: object = None  # sandbox.Limits; None: the defaults
    #: the class gradebook (SQLAlchemy URL); None: $ROTATIONS_DB_URL, else OUT/gradebook.db
    db_url: str | None = None
    #: roster.csv: every student on it gets a row (missing when nothing came in)
    roster: Path | None = None
    #: False: re-grade everyone even if an interrupted run of the same SUBMISSIONS and OUT
    #: had recorded some students already
    resume: bool = True
    #: folders a kernel without a sandbox must not see besides the course checkout
    hide: tuple = ()
    #: where the feedback pages load MathJax from (None: its CDN); set by grade_submissions
    mathjax_url: str | None = None


def kernel_library(where: Path) -> Path:
    """A folder holding only ``autograder/kernel`` (and an empty ``autograder`` package): all
    of the course a kernel may import; and, as its ``sitecustomize``, the kernel's start-up
    (:mod:`autograder.kernel.startup`), which hides the course from a kernel without a
    sandbox."""
    lib = where / "kernel-lib"
    if not (lib / "sitecustomize.py").exists():
        pkg = lib / "autograder"
        here = Path(__file__).resolve().parents[1] / "kernel"
        shutil.copytree(
            here, pkg / "kernel", ignore=shutil.ignore_patterns("__pycache__"), dirs_exist_ok=True
        )
        (pkg / "__init__.py").write_text('"""The kernel side of the course\'s grading only."""\n')
        shutil.copyfile(here / "startup.py", lib / "sitecustomize.py")
    return lib


def _payload_outcomes(run_cell, gid: str):
    for payload in reversed(run_cell.payloads if run_cell else []):
        if (
            isinstance(payload, dict)
            and payload.get("cell") == gid
            and isinstance(payload.get("outcomes"), list)
        ):
            return payload["outcomes"]
    return None


def _kernel_env(lib_inside: Path, hide: list[str] | None = None) -> dict:
    """The kernel's variables: its library, and (a kernel without a sandbox) the folders its
    start-up hides so that it sees what a sandboxed one does."""
    from ..kernel.startup import HIDE_ENV

    env = {"PYTHONPATH": str(lib_inside), "MPLBACKEND": "Agg", "PYTHONUNBUFFERED": "1"}
    if hide:
        env[HIDE_ENV] = os.pathsep.join(hide)
    return env


def hidden_from_kernels(*more) -> list[str]:
    """What a kernel without a sandbox must not see: the course checkout (its reference
    package, checks and solutions; the environment inside it stays visible) and ``more``."""
    from ..course import REPO_ROOT

    return [str(Path(p).resolve()) for p in (REPO_ROOT, *more) if p]


def start_student_kernel(
    folder: Path,
    nb_name: str,
    student_nb,
    scratch: Path,
    opts: GradeOptions,
    lib: Path,
    display_types: list[str] | None = None,
):
    """Fill the student's scratch folder (the support files of the assignment's ``folder`` and
    the notebook) and start its kernel there: (KernelManager, client, flags).
    ``display_types``: see :func:`autograder.grading.sandbox.start_kernel`; by default the
    output kinds the grader keeps (:data:`autograder.grading.execute.KEEP_MIME`), so that the
    kernel computes no LaTeX, HTML or SVG that the feedback would drop."""
    from . import sandbox as sb
    from .execute import KEEP_MIME

    display_types = list(display_types or KEEP_MIME)

    scratch.mkdir(parents=True, exist_ok=True)
    for item in folder.iterdir():  # the assignment's support files, not its notebooks
        if item.suffix != ".ipynb" and not item.name.startswith(".") and item.is_file():
            shutil.copyfile(item, scratch / item.name)
    import nbformat

    nbformat.write(student_nb, scratch / f"{nb_name}.ipynb")
    limits = opts.limits or sb.Limits()
    flags: list[str] = []
    log = scratch.parent / f"{scratch.name}.kernel.log"  # outside scratch: out of its reach
    if opts.sandbox:
        km, kc = sb.start_kernel(
            scratch,
            limits,
            sandbox=True,
            log=log,
            env=_kernel_env(KERNEL_MOUNT),
            extra_ro={lib: KERNEL_MOUNT},
            display_types=display_types,
        )
    else:
        km, kc = sb.start_kernel(
            scratch,
            limits,
            sandbox=False,
            log=log,
            env=_kernel_env(lib, hidden_from_kernels(*opts.hide)),
            display_types=display_types,
        )
        flags.append("unsandboxed")
    return km, kc, flags


def grade_notebook(
    info: Assignment,
    nb_name: str,
    student_id: str,
    student_nb,
    scratch: Path,
    opts: GradeOptions,
    solution: dict,
    lib: Path,
    *,
    plans: dict | None = None,
    kernel=None,
) -> NotebookResult:
    """Grade one notebook of one student: its result, with the graded notebook.

    ``plans`` (grade id -> plan) replaces planning against ``solution``; ``kernel`` (a future
    of :func:`start_student_kernel`, started by the caller) replaces starting the kernel, which
    otherwise starts while the probes are planned."""
    from .judge import judge_cell, plan_cell

    start = time.perf_counter()
    src = info.sources[nb_name]
    work = submitted_work(student_nb, src)

    def ctx():  # hidden cases for this student and this code, from the grader's seed
        if info.visible_only:
            return contextlib.nullcontext()
        from ..checks.seeds import grading_student

        return grading_student(opts.seed, student_id, work)

    with ThreadPoolExecutor(1) as pool:  # its thread outlives the kernel (--die-with-parent)
        if kernel is None:  # the kernel starts while the probes are planned
            kernel = pool.submit(
                start_student_kernel, info.folder, nb_name, student_nb, scratch, opts, lib
            )
        try:
            if plans is None:
                with ctx():
                    plans = {gid: plan_cell(gid, source, solution) for gid, _, source in src.tests}
            asm = assemble(
                student_nb, src.nb, {gid: p.harness_source() for gid, p in plans.items()}
            )
        except BaseException:
            if kernel.exception() is None:
                from . import sandbox as sb

                sb.stop_kernel(kernel.result()[0])
            raise
        km, run, flags = _run_in_kernel(asm, opts, kernel)
    verdicts = {}  # the kernel is gone: judge
    with ctx():
        for gid, points, source in src.tests:
            index = asm.origin.index(f"test:{gid}")
            outcomes = _payload_outcomes(run.cells.get(index), gid)
            verdicts[gid] = judge_cell(plans[gid], source, points, outcomes)
    from ..checks.integrity import closed_form_notes

    flags = _flags(flags, run, asm, km, student_nb, src)
    status, detail = _run_status(run)
    feedback = feedback_notebook(asm, run, verdicts, src)
    cells = [CellResult(gid, v.points, v.score, v.message) for gid, v in verdicts.items()]
    set_notes(
        feedback,
        score_note(
            src,
            {c.grade_id: (c.score, c.points) for c in cells},
            status,
            detail,
            closed_form_notes(flags),
        ),
        flags,
        sandboxed=opts.sandbox,
    )
    return NotebookResult(
        student_id,
        info.name,
        nb_name,
        status,
        sum(c.score for c in cells),
        info.max_score[nb_name],
        flags,
        cells,
        feedback,
        detail,
        time.perf_counter() - start,
    )


def _run_in_kernel(asm, opts: GradeOptions, kernel):
    """Run the assembled notebook's code cells in the student's kernel (``kernel``: a future
    of :func:`start_student_kernel`), bounded, and stop the kernel: (the kernel manager, the
    run, the kernel's flags)."""
    from . import sandbox as sb
    from .execute import run_cells

    limits = opts.limits or sb.Limits()
    km, kc, flags = kernel.result()
    try:
        code = {i: c.source for i, c in enumerate(asm.nb.cells) if c.cell_type == "code"}
        run = run_cells(
            km,
            kc,
            code,
            opts.cell_timeout,
            opts.notebook_timeout,
            output_kb=getattr(limits, "output_kb", 256),
        )
    finally:
        sb.stop_kernel(km)
    return km, run, flags


def _flags(kernel_flags: list[str], run, asm, km, student_nb, src) -> list[str]:
    """What the run, the assembly and the code say beyond the scores: the kernel died, output
    cut, duplicated answers, bounds hit, a written answer to grade by hand, integrity; after
    the kernel's own flags."""
    from ..checks.integrity import static_flags
    from . import sandbox as sb

    flags = list(kernel_flags)
    if run.kernel_died:
        flags.append("kernel-died")
    if any(c.truncated for c in run.cells.values()):
        flags.append("output-cut")
    flags += [f"duplicated:{g}" for g in asm.duplicates]
    flags += sandbox_flags(run, asm, str(km.home))
    flags += [f for f in sb.bounds_hit(km) if f not in flags]  # the sandbox's cgroups, watcher
    answered = {nbgrader_meta(c).get("grade_id"): c.source for c in student_nb.cells}
    if any(
        gid in answered and answered[gid].strip() != src.stub_answers.get(gid, "").strip()
        for gid, _ in src.manual
    ):
        flags.append("needs-manual-grade")  # a written answer waits for the instructor
    student_code = [
        c.source
        for c, w in zip(asm.nb.cells, asm.origin, strict=True)
        if w == "student" and c.cell_type == "code"
    ]
    return flags + static_flags(student_code, src.forbidden)


def _run_status(run) -> tuple[str, str]:
    """The notebook's status and why it was not wholly run (empty when it was)."""
    cell_timed_out = any(c.status == "timeout" for c in run.cells.values())
    status = "timeout" if (run.timed_out or cell_timed_out) and not run.kernel_died else "graded"
    detail = ""
    if run.stuck:
        detail = (
            "a cell ran out of time and could not be interrupted (does it catch "
            "KeyboardInterrupt?); the cells after it did not run"
        )
    elif run.timed_out or cell_timed_out:
        detail = "a cell or the notebook ran out of time; the cells before kept their points"
    elif run.kernel_died:
        detail = "the kernel died; the cells that finished before kept their points"
    return status, detail


#: What an error in a student's cell says about the sandbox's bounds (flag, words to find).
SANDBOX_SIGNS = (
    ("sandbox:memory-limit", ("MemoryError", "Cannot allocate memory", "Unable to allocate")),
    ("sandbox:file-size-limit", ("File too large",)),
    ("sandbox:process-limit", ("Resource temporarily unavailable", "can't start new thread")),
    ("sandbox:read-only", ("Read-only file system",)),
    (
        "sandbox:no-network",
        (
            "Network is unreachable",
            "Connection refused",
            "Temporary failure in name resolution",
            "Name or service not known",
            "gaierror",
        ),
    ),
    ("sandbox:permission-denied", ("Permission denied", "Operation not permitted")),
)


def sandbox_flags(run, asm, scratch: str) -> list[str]:
    """Flags for the bounds the student's own cells ran into (as their errors say)."""
    found = []
    for index, cell_run in run.cells.items():
        if not asm.origin[index] == "student":
            continue
        for out in cell_run.outputs:
            if out.get("output_type") != "error":
                continue
            text = f"{out.get('ename', '')}: {out.get('evalue', '')}"
            for flag, signs in SANDBOX_SIGNS:
                if any(sign in text for sign in signs) and flag not in found:
                    found.append(flag)
            paths = re.findall(r"'(/[^']+)'", text)
            if (
                "No such file or directory" in text
                and any(not p.startswith(scratch) for p in paths)
                and "sandbox:not-visible" not in found
            ):
                found.append("sandbox:not-visible")
    return found
