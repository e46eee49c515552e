"""The class gradebook: one nbgrader gradebook for the whole class, written by the grader only.

Every student's results go into nbgrader's own tables (``nbgrader.api``), so formgrader,
``nbgrader export`` and ``nbgrader generate_feedback`` see the class as if nbgrader had graded
it; a few tables of this module (``rotations_*``) sit beside them in the same database:

- ``rotations_run`` and ``rotations_run_student``: each grading run and the students it has
  recorded, so a run killed half-way is resumed and grades only the students it had not
  recorded (:meth:`ClassGradebook.begin_run`, :meth:`ClassGradebook.recorded_students`).
- ``rotations_result``: the latest status, score and flags of each (student, assignment,
  notebook), which nbgrader has no place for (``missing``, ``timeout``, ``kernel-died``, ...).
- ``rotations_history``: every score ever recorded, cell by cell and run by run: a re-grade
  replaces the autograded scores in nbgrader's tables, the previous ones stay here.

The rules a re-grade follows are :mod:`.gradebook_nbgrader`'s; the tables :mod:`.gradebook_db`'s;
what recording one student writes :mod:`.gradebook_record`'s.

One student is one transaction: a kill leaves the gradebook with that student wholly recorded
or not at all.  Writers serialize: on SQLite each transaction starts with ``BEGIN IMMEDIATE``
and waits up to ``busy_timeout`` seconds for another writer, then stops with
:class:`GradebookBusy`; on PostgreSQL a transaction-scoped advisory lock per student orders two
graders that write the same student, and a conflicting insert is retried.

The graded notebook is written where formgrader looks for it:
``<course>/autograded/<student>/<assignment>/<notebook>.ipynb``, and the submission beside it
in ``<course>/submitted/<student>/<assignment>/`` (with nbgrader's ``timestamp.txt``); the
graded notebook a re-grade replaces moves to ``<course>/.history/<run id>/...``.

How the grading pipeline calls it (the grader process only, never a student's kernel)::

    book = ClassGradebook(course_root, db_url)              # once per run
    book.record_assignment(assignment, solutions / assignment)
    book.record_students(s.as_gradebook() for s in roster)  # with --roster
    run = book.begin_run(assignment, key=f"{submissions}|{out}")
    for student in students:                                # skip run.recorded: a resume
        ...grade it; after its kernel is gone:
        book.record_student(run, [NotebookResult, ...], submitted={notebook: path})
    book.finish_run(run)
"""

from __future__ import annotations

import datetime
import hashlib
import json
import os
import socket
import time
import uuid
from collections.abc import Iterable
from pathlib import Path

import sqlalchemy as sa
from nbgrader import api as nbapi
from sqlalchemy.exc import DatabaseError, IntegrityError, OperationalError
from sqlalchemy.orm import Session

from .gradebook_db import (
    DEFAULT_BUSY_TIMEOUT,
    DEFAULT_COURSE_ID,
    HISTORY,
    META,
    RESULTS,
    RETRIES,
    RUN_STUDENTS,
    RUNS,
    SCHEMA_LOCK,
    SOURCES,
    GradebookBusy,
    GradebookError,
    Run,
    default_db_url,
    describe_url,
    lock_key,
    make_engine,
    utcnow,
)
from .gradebook_nbgrader import ensure_student, generated_layout, write_assignment
from .gradebook_record import write_student, write_verdict
from .results import NotebookResult


class ClassGradebook:
    """One nbgrader gradebook for a class, and the course folder its notebooks are kept in.

    ``course_root`` receives ``autograded/`` and ``submitted/`` (nbgrader's layout, what
    formgrader reads); ``db_url`` is any SQLAlchemy URL (default
    ``sqlite:///<course_root>/gradebook.db``).  The schema is created on first use.
    """

    def __init__(
        self,
        course_root: Path,
        db_url: str | None = None,
        course_id: str = DEFAULT_COURSE_ID,
        busy_timeout: float = DEFAULT_BUSY_TIMEOUT,
    ):
        self.course_root = Path(course_root).resolve()
        self.db_url = db_url or default_db_url(self.course_root)
        self.course_id = course_id
        self.busy_timeout = busy_timeout
        self.engine = make_engine(self.db_url, busy_timeout)
        self.postgres = self.engine.dialect.name == "postgresql"
        self._transaction(self._create_schema, what="creating the gradebook")

    # -- plumbing ----------------------------------------------------------------------------
    def close(self) -> None:
        self.engine.dispose()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def _transaction(self, work, *args, what: str, lock: int | None = None):
        """Run ``work(session, *args)`` in one transaction and commit it; retried on
        PostgreSQL's conflicts, stopped with :class:`GradebookBusy` on a locked SQLite file."""
        for attempt in range(RETRIES):
            try:
                with Session(self.engine, expire_on_commit=False) as session, session.begin():
                    if self.postgres and lock is not None:
                        session.execute(sa.text("SELECT pg_advisory_xact_lock(:k)"), {"k": lock})
                    return work(session, *args)
            except OperationalError as exc:
                text = str(exc.orig)
                if "database is locked" in text or "database is busy" in text:
                    raise GradebookBusy(
                        f"{what}: the gradebook {describe_url(self.db_url)} is being written "
                        f"by another grader and stayed locked for {self.busy_timeout:g} s. "
                        "Wait for the other run to finish (or give a longer busy timeout); "
                        "for several graders at once use PostgreSQL (--db postgresql://...)."
                    ) from exc
                if "disk is full" in text or "disk I/O error" in text:
                    raise GradebookError(
                        f"{what}: the gradebook {describe_url(self.db_url)} cannot be written "
                        f"({text}); free space on its disk, then run again (what it has "
                        "recorded stays)"
                    ) from exc
                if "readonly database" in text or "unable to open database" in text:
                    raise GradebookError(
                        f"{what}: the gradebook {describe_url(self.db_url)} cannot be written "
                        f"({text}); make it and its folder writable, or give another --out "
                        "or --db"
                    ) from exc
                if not self.postgres or attempt == RETRIES - 1:
                    raise
            except IntegrityError:
                if not self.postgres or attempt == RETRIES - 1:
                    raise
            except DatabaseError as exc:
                raise GradebookError(
                    f"{what}: the gradebook {describe_url(self.db_url)} is damaged or not a "
                    f"gradebook ({exc.orig}); it was left as it is: move it away and restore "
                    "it from a backup, or give another --out or --db"
                ) from exc
            time.sleep(0.05 * (attempt + 1))
        raise AssertionError("unreachable")  # pragma: no cover

    def _create_schema(self, session: Session) -> None:
        conn = session.connection()
        if self.postgres:
            conn.execute(sa.text("SELECT pg_advisory_xact_lock(:k)"), {"k": SCHEMA_LOCK})
        fresh = not sa.inspect(conn).has_table("alembic_version")
        nbapi.Base.metadata.create_all(conn)
        META.create_all(conn)
        if fresh:
            from ..nbgrader.api import alembic_head

            conn.execute(sa.text("CREATE TABLE alembic_version (version_num VARCHAR(32) NOT NULL)"))
            conn.execute(
                sa.text("INSERT INTO alembic_version (version_num) VALUES (:v)"),
                {"v": alembic_head()},
            )
        if session.get(nbapi.Course, self.course_id) is None:
            session.add(nbapi.Course(id=self.course_id))

    # -- the assignment ----------------------------------------------------------------------
    def record_assignment(self, assignment: str, source_folder: Path) -> bool:
        """Record an assignment as nbgrader's ``generate_assignment`` does (notebooks, grade,
        solution, task and source cells with their checksums and hidden tests), from its source
        folder (``solutions/<assignment>``).  Idempotent: returns False when the gradebook
        already holds this very source.  Cells added since are added; a cell that was removed
        from the source is removed unless a student has a grade for it (then GradebookError).
        """
        source_folder = Path(source_folder)
        notebooks = sorted(source_folder.glob("*.ipynb"))
        if not notebooks:
            raise GradebookError(
                f"{source_folder} holds no notebooks: not an assignment's "
                "source folder (expected solutions/<assignment>/)"
            )
        digest = hashlib.sha256()
        for path in notebooks:
            digest.update(path.name.encode() + b"\0" + path.read_bytes())
        fingerprint = digest.hexdigest()
        with self.engine.connect() as conn:
            known = conn.execute(
                sa.select(SOURCES.c.fingerprint).where(SOURCES.c.assignment == assignment)
            ).scalar()
        if known == fingerprint:
            return False
        layout = generated_layout(source_folder, assignment)
        self._transaction(
            write_assignment,
            self.course_id,
            assignment,
            layout,
            fingerprint,
            what=f"recording assignment {assignment}",
            lock=SCHEMA_LOCK,
        )
        return True

    def record_students(self, students: Iterable[dict]) -> None:
        """Add or update students (``id`` and optionally ``first_name``, ``last_name``,
        ``email``, ``lms_user_id``: the roster), in one transaction."""

        def work(s: Session):
            for info in students:
                student = ensure_student(s, str(info["id"]))
                for key in ("first_name", "last_name", "email", "lms_user_id"):
                    if info.get(key):
                        setattr(student, key, str(info[key]))

        self._transaction(work, what="recording the roster")

    # -- runs and resume -------------------------------------------------------------------
    def begin_run(self, assignment: str, key: str, resume: bool = True) -> Run:
        """Start a grading run of ``assignment``, or resume the unfinished one with the same
        ``key`` (say, the resolved SUBMISSIONS and OUT folders).  Grade only the students not
        in ``run.recorded``; a run that was finished is never resumed (a re-run is a re-grade).
        """
        with self.engine.connect() as conn:
            row = conn.execute(
                sa.select(RUNS.c.id)
                .where(
                    RUNS.c.assignment == assignment, RUNS.c.key == key, RUNS.c.finished_at.is_(None)
                )
                .order_by(RUNS.c.started_at.desc())
            ).first()
        if resume and row is not None:
            return Run(
                row.id, assignment, key, resumed=True, recorded=self.recorded_students(row.id)
            )
        run = Run(uuid.uuid4().hex, assignment, key)

        def work(s: Session):
            s.execute(
                RUNS.insert().values(
                    id=run.id,
                    assignment=assignment,
                    key=key,
                    started_at=utcnow(),
                    host=socket.gethostname(),
                    pid=os.getpid(),
                )
            )

        self._transaction(work, what="starting a run")
        return run

    def recorded_students(self, run: Run | str) -> set[str]:
        """The students a run has recorded (committed) so far."""
        run_id = run.id if isinstance(run, Run) else run
        with self.engine.connect() as conn:
            return set(
                conn.execute(
                    sa.select(RUN_STUDENTS.c.student_id).where(RUN_STUDENTS.c.run_id == run_id)
                ).scalars()
            )

    def finish_run(self, run: Run) -> None:
        """Mark the run finished: a later run with the same key is a re-grade, not a resume."""

        def work(s: Session):
            s.execute(RUNS.update().where(RUNS.c.id == run.id).values(finished_at=utcnow()))

        self._transaction(work, what="finishing a run")

    # -- one student -------------------------------------------------------------------------
    def record_student(
        self,
        run: Run,
        results: list[NotebookResult],
        submitted: dict[str, Path] | None = None,
        timestamp: datetime.datetime | None = None,
    ) -> None:
        """Record one student's results (one per notebook of the assignment) in one
        transaction, and write the graded notebooks for formgrader.

        ``submitted`` maps a notebook name to the file the student handed in (copied to
        ``submitted/``; without it the graded notebook is put there).  ``timestamp`` is the
        submission's time (default: now).
        """
        if not results:
            raise ValueError("record_student needs at least one NotebookResult")
        student = results[0].student_id
        for r in results:
            if r.student_id != student or r.assignment != run.assignment:
                raise ValueError(
                    f"record_student takes one student's results of {run.assignment}; got "
                    f"{r.student_id}/{r.assignment} beside {student}/{run.assignment}"
                )
        timestamp = timestamp or utcnow()
        self._transaction(
            write_student,
            self.course_root,
            run,
            student,
            results,
            timestamp,
            submitted or {},
            what=f"recording {student}",
            lock=lock_key(run.assignment, student),
        )

    def record_verdict(self, run: Run, result: NotebookResult) -> None:
        """Record the judge's verdict on one notebook that ``nbgrader autograde`` graded: the
        latest status, score and flags (``rotations_result``) and the history rows, notebook
        and test cells (the result's ``detail``, why a notebook was not graded, is the
        notebook row's message).  nbgrader's own tables and files are written by its converter
        (``SaveAutoGrades`` scores the autograded notebook, which carries these verdicts)."""
        now = utcnow()
        self._transaction(
            write_verdict,
            run,
            result,
            now,
            what=f"recording {result.student_id}",
            lock=lock_key(result.assignment, result.student_id),
        )

    # -- reading ---------------------------------------------------------------------------
    def history(self, student: str | None = None, assignment: str | None = None) -> list[dict]:
        """Every recorded score, oldest first (optionally of one student / assignment)."""
        query = sa.select(HISTORY).order_by(HISTORY.c.id)
        if student is not None:
            query = query.where(HISTORY.c.student_id == student)
        if assignment is not None:
            query = query.where(HISTORY.c.assignment == assignment)
        with self.engine.connect() as conn:
            return [dict(row._mapping) for row in conn.execute(query)]

    def results(self, assignment: str | None = None) -> list[dict]:
        """The latest status, score and flags of each (student, assignment, notebook)."""
        query = sa.select(RESULTS).order_by(
            RESULTS.c.student_id, RESULTS.c.assignment, RESULTS.c.notebook
        )
        if assignment is not None:
            query = query.where(RESULTS.c.assignment == assignment)
        with self.engine.connect() as conn:
            rows = [dict(row._mapping) for row in conn.execute(query)]
        for row in rows:
            row["flags"] = json.loads(row["flags"] or "[]")
        return rows
