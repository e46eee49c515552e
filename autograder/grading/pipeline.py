"""``python -m autograder grade``: every student of SUBMISSIONS, graded on worker processes.

For each student and notebook (:func:`autograder.grading.notebook.grade_notebook`):

1. **plan** (grader process): the instructor's test cells are run against the model solution
   to record the probes, with hidden cases drawn for this student from the private seed
   (:mod:`autograder.grading.judge`);
2. **assemble**: the notebook to run is the instructor's skeleton with the student's answer
   cells in it and each test cell replaced by the harness call with its probes
   (:mod:`autograder.grading.assemble`): copied, duplicated, moved or edited cells cost nothing;
3. **run** in a kernel inside a bubblewrap sandbox (:mod:`autograder.grading.sandbox`) whose
   only writable place is a scratch folder holding that student's notebook; it cannot see the
   submissions, OUT, other students, the gradebook, the solutions, the reference package or the
   seed; cells and the notebook are time-bounded, output is capped
   (:mod:`autograder.grading.execute`); the kernel and all it started are gone after it;
4. **judge** (grader process, after the kernel is gone): the same test cells run again on the
   student's outcomes, as plain data; each test cell scores its points when every check in it
   passes; no data means 0 for that cell; cells that finished before a crash keep their points;
5. **integrity** by static analysis of the submitted code (:mod:`autograder.checks.integrity`):
   flags, never lost points;
6. the notebook as graded (feedback: the student's cells and outputs, the visible test code and
   each test's verdict) is rendered to HTML (:mod:`autograder.grading.feedback`).

``grade`` runs that for every student (:mod:`autograder.grading.intake`) on ``jobs``
worker processes (:mod:`autograder.grading.workers`); only the parent process writes
``grades.csv``, the feedback and the class gradebook.  ``check`` runs it for one notebook with
the visible tests (:mod:`autograder.grading.check`), so a self-check and a grade never disagree
on them.
"""

from __future__ import annotations

import dataclasses
import os
import re
import shutil
import sys
import tempfile
from pathlib import Path

from ..course import UsageError
from .feedback import set_notes
from .intake import Submission, intake
from .notebook import GradeOptions, kernel_library
from .results import NotebookResult, not_graded
from .run_control import out_lock, replace_file, stops_deferred, terminate_as_interrupt
from .source import Assignment, load_assignment, solutions_for
from .workers import run_workers

__all__ = ["grade_submissions"]

#: Marker file of a working folder this module made (and may therefore delete).
WORK_MARKER = ".autograder-work"
#: Seconds a worker may exceed the notebooks' own time bounds before it is killed.
HARD_GRACE = 60


def grade_submissions(
    course: Path, assignment: str, submissions: Path, out: Path, opts: GradeOptions
) -> tuple[list[NotebookResult], Assignment]:
    """Grade every student of ``submissions``; returns the rows (sorted by student, then
    notebook) and the assignment. Writes nothing outside ``out`` (and the class gradebook);
    reads SUBMISSIONS only.

    SUBMISSIONS is one folder per student, nbgrader's ``submitted/`` layout, or an LMS bulk
    download (Canvas or Moodle, zip or unpacked; :mod:`autograder.grading.intake`). Each
    student's results go into the class gradebook (:mod:`autograder.grading.gradebook`) as
    soon as that student's kernel is gone, one transaction each: a run that is killed half-way
    and started again with the same SUBMISSIONS and OUT grades only the students not yet
    recorded.
    """
    from ..checks.seeds import HIDDEN_SEED_ENV
    from . import mathjax
    from .gradebook import ClassGradebook

    submissions, out = Path(submissions).resolve(), Path(out).resolve()
    info = load_assignment(Path(course), assignment)
    work = out / "work"
    _check_folders(submissions, out, work)
    _check_sandbox(opts)
    if opts.seed is None:
        opts = dataclasses.replace(opts, seed=os.environ.get(HIDDEN_SEED_ENV) or None)
    out.mkdir(parents=True, exist_ok=True)
    with out_lock(out), terminate_as_interrupt():
        # the course's MathJax beside the feedback pages (formulas typeset offline)
        opts = dataclasses.replace(opts, mathjax_url=mathjax.feedback_url(out))
        book = ClassGradebook(out, opts.db_url or os.environ.get("ROTATIONS_DB_URL") or None)
        try:
            with stops_deferred():
                book.record_assignment(assignment, info.folder)
            run = book.begin_run(assignment, key=f"{submissions}|{out}", resume=opts.resume)
            _fresh_work_folder(work)
            subs = _intake(submissions, info, opts, book, work)
            rows = _ClassRun(info, out, work, opts, book, run).grade(subs)
            book.finish_run(run)
            _remove_stale_feedback(out, assignment, rows)
        finally:
            book.close()
    return rows, info


def _check_folders(submissions: Path, out: Path, work: Path) -> None:
    """SUBMISSIONS exists and is apart from OUT; OUT's working and feedback folders, if there,
    were made by the autograder (they are replaced)."""
    if not submissions.exists():
        raise UsageError(
            f"SUBMISSIONS {submissions} does not exist (expected one folder per "
            "student, nbgrader's submitted/ folder or an LMS zip)"
        )
    if out == submissions or submissions in out.parents:
        raise UsageError(
            f"--out {out} is inside SUBMISSIONS {submissions}; choose a folder "
            "outside it (SUBMISSIONS is never written to)"
        )
    for generated in (work, out / "feedback"):
        if submissions == generated or generated in submissions.parents:
            raise UsageError(
                f"SUBMISSIONS {submissions} is inside {generated}, which grading replaces; move it"
            )
    if work.exists() and not (work / WORK_MARKER).exists():
        raise UsageError(
            f"{work} exists and was not made by the autograder; choose another --out or remove it"
        )
    if (
        (out / "feedback").exists()
        and not (work / WORK_MARKER).exists()
        and not (out / "gradebook.db").exists()
    ):
        raise UsageError(
            f"{out / 'feedback'} exists and was not made by the autograder; "
            "choose another --out or remove it"
        )


def _check_sandbox(opts: GradeOptions) -> None:
    from .sandbox import sandbox_available

    if not opts.sandbox:
        print(
            "warning: --no-sandbox: student code runs with your permissions; every row is "
            "flagged 'unsandboxed'",
            file=sys.stderr,
        )
        return
    problem = sandbox_available()
    if problem:
        raise UsageError(
            f"cannot grade: {problem}. For code you trust, --no-sandbox grades without the sandbox"
        )


def _fresh_work_folder(work: Path) -> None:
    if work.exists():
        shutil.rmtree(work)
    work.mkdir(parents=True)
    (work / WORK_MARKER).write_text(
        "made by python -m autograder grade; replaced by the next run\n"
    )


def _intake(
    submissions: Path, info: Assignment, opts: GradeOptions, book, work: Path
) -> list[Submission]:
    """Every student of SUBMISSIONS with what to grade (the roster's students recorded in the
    class gradebook first); the intake's warnings printed and kept in the working folder."""
    from .roster import read_roster

    roster = read_roster(opts.roster) if opts.roster else None
    if roster:
        book.record_students(s.as_gradebook() for s in roster)
    subs, warnings = intake(submissions, info, work / "intake", roster)
    for line in warnings:
        print(f"intake: {line}", file=sys.stderr)
    if (work / "intake").exists():  # a copy was made
        (work / "intake-warnings.txt").write_text("".join(w + "\n" for w in warnings))
    return subs


def _remove_stale_feedback(out: Path, assignment: str, rows: list[NotebookResult]) -> None:
    """This assignment's pages of students this run does not have are from an earlier
    grading: gone with it (each page of this run replaced its old one in place)."""
    graded = {_safe_name(r.student_id) for r in rows}
    for page in _feedback_of(out, assignment):
        if page.parent.name not in graded:
            shutil.rmtree(page)


def _feedback_of(out: Path, assignment: str) -> list[Path]:
    """The feedback folders of one assignment: ``OUT/feedback/<student>/<assignment>/``."""
    root = out / "feedback"
    if not root.is_dir():
        return []
    return [
        p / assignment
        for p in sorted(root.iterdir())
        if not p.is_symlink() and (p / assignment).is_dir() and not (p / assignment).is_symlink()
    ]


def _safe_name(student: str) -> str:
    """The student's folder name for OUT/feedback (never a path out of it)."""
    if student in (".", "..") or "/" in student or "\x00" in student:
        return "_" + re.sub(r"[/\x00]", "_", student)
    return student


def _write_feedback(
    out: Path, student: str, nb: str, html: str | None, info, row: NotebookResult
) -> None:
    from html import escape

    dest = out / "feedback" / student / info.name  # nbgrader's layout (generate_feedback's)
    if html:
        replace_file(dest / f"{nb}.html", html)  # a full disk leaves the previous page
        return
    text = {
        "missing": f"No notebook {nb}.ipynb was found in your submission.",
        "invalid": f"Your {nb}.ipynb could not be read as a Jupyter notebook: {row.detail}.",
        "timeout": f"Grading {nb}.ipynb took too long and was stopped ({row.detail}). "
        "Look for a loop that never ends.",
        "error": f"{nb}.ipynb could not be graded: {row.detail}.",
    }.get(row.status, row.detail)
    replace_file(
        dest / f"{nb}.html",
        "<!DOCTYPE html>\n<html><head><meta charset='utf-8'><title>"
        f"{escape(info.name)}: {escape(nb)}</title></head><body>\n"
        f"<h1>{escape(info.name)} / {escape(nb)}</h1>\n<p>Score: {row.score:g} / "
        f"{row.max_score:g} (status: {escape(row.status)})</p>\n<p>{escape(text)}</p>\n"
        "</body></html>\n",
    )


class _ClassRun:
    """One run over the class: the students to grade as worker tasks, each student's rows
    recorded (gradebook, feedback) as soon as its worker answers, then every row in order."""

    def __init__(self, info: Assignment, out: Path, work: Path, opts: GradeOptions, book, run):
        self.info, self.out, self.work, self.opts = info, out, work, opts
        self.book, self.run = book, run
        self.subs: list[Submission] = []
        self.by_id: dict[str, Submission] = {}
        self.graded: dict[tuple[str, str], NotebookResult] = {}
        self.bar = None

    def grade(self, subs: list[Submission]) -> list[NotebookResult]:
        lib = kernel_library(self.work)
        solutions = solutions_for(self.info)
        self.subs = subs
        self.by_id = {sub.work_id: sub for sub in self.subs}
        earlier = {(r["student_id"], r["notebook"]): r for r in self.book.results(self.info.name)}
        scratch_root = tempfile.mkdtemp(prefix="rotations-grade-")
        os.chmod(scratch_root, 0o711)
        tasks = self._tasks(scratch_root)
        self._start_progress(len(tasks))
        try:
            run_workers(self.info, tasks, self.opts, solutions, self.work, lib, self._on_done)
        finally:
            if self.bar is not None:
                self.bar.close()
            shutil.rmtree(scratch_root, ignore_errors=True)  # the students' scratch: untrusted
        return [row for sub in self.subs for row in self._final_rows(sub, earlier)]

    def _tasks(self, scratch_root: str) -> list[dict]:
        """A worker task per student with notebooks to run who is not recorded yet."""
        opts, tasks = self.opts, []
        for sub in self.subs:
            if sub.student_id in self.run.recorded or not sub.to_grade:
                continue
            n = len(sub.to_grade)
            tasks.append(
                dict(
                    work_id=sub.work_id,
                    student_id=sub.student_id,
                    index=len(tasks),
                    scratch_root=scratch_root,
                    notebooks={nb: str(p) for nb, p in sorted(sub.to_grade.items())},
                    hard_limit=n * (opts.notebook_timeout + 2 * opts.cell_timeout) + HARD_GRACE,
                )
            )
        return tasks

    def _start_progress(self, total: int) -> None:
        if self.opts.progress and total:
            from tqdm import tqdm

            tqdm.monitor_interval = 0
            self.bar = tqdm(
                total=total,
                unit="student",
                desc=f"grading {self.info.name}",
                file=sys.stderr,
                dynamic_ncols=True,
            )

    def _record(self, sub: Submission, results: list[NotebookResult]) -> None:
        """Into the class gradebook, the student's notebooks in one transaction."""
        self.book.record_student(
            self.run, results, submitted={nb: p for nb, p in sub.to_grade.items()}
        )

    def _graded(self, sub: Submission, nb: str, reply: dict) -> NotebookResult:
        """The result of a notebook a worker graded: the intake's flags, then the grader's;
        the graded notebook's note for the instructor lists them all."""
        import nbformat

        r = reply.get(nb) or not_graded(
            sub.student_id,
            self.info,
            nb,
            "error",
            ["not-graded"],
            "no result from the grading process",
        )
        known = sub.flags.get(nb, [])
        r.flags = known + [f for f in r.flags if f not in known]
        if not self.opts.sandbox and "unsandboxed" not in r.flags:
            r.flags.append("unsandboxed")
        if r.executed is not None:
            r.executed = set_notes(
                nbformat.from_dict(r.executed),
                flags=list(r.flags),
                sandboxed="unsandboxed" not in r.flags,
            )
        return r

    def _on_done(self, task: dict, reply: dict) -> None:
        sub = self.by_id[task["work_id"]]
        results = []
        for nb in self.info.notebooks:
            if nb in sub.decided:
                results.append(sub.decided[nb])
                continue
            r = self._graded(sub, nb, reply)
            self.graded[(sub.student_id, nb)] = r
            _write_feedback(self.out, _safe_name(sub.student_id), nb, r.html, self.info, r)
            results.append(r)
        self._record(sub, results)
        for r in results:  # recorded: the rows need not keep the notebooks
            r.executed = r.html = None
        if self.bar is not None:
            self.bar.update(1)

    def _final_rows(self, sub: Submission, earlier: dict) -> list[NotebookResult]:
        """The student's rows: graded now, by the interrupted run (a resume), or decided at
        intake (missing, invalid: recorded here, having nothing to run)."""
        info, rows = self.info, []
        resumed = sub.student_id in self.run.recorded
        if not sub.to_grade and not resumed:  # nothing to run: missing or invalid
            self._record(sub, [sub.decided[nb] for nb in info.notebooks])
        for nb in info.notebooks:
            if resumed and (sub.student_id, nb) in earlier:  # graded by the interrupted run
                e = earlier[(sub.student_id, nb)]
                row = NotebookResult(
                    sub.student_id,
                    info.name,
                    nb,
                    e["status"],
                    float(e["score"]),
                    float(e["max_score"]),
                    list(e["flags"]),
                )
            elif nb in sub.decided:
                row = sub.decided[nb]
                _write_feedback(self.out, _safe_name(sub.student_id), nb, None, info, row)
            else:
                row = self.graded.get((sub.student_id, nb)) or not_graded(
                    sub.student_id,
                    info,
                    nb,
                    "error",
                    sub.flags.get(nb, []) + ["not-graded"],
                    "grading was interrupted",
                )
            rows.append(row)
        return rows
