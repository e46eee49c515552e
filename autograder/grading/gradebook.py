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

Rules (those of ``nbgrader autograde``, which a re-grade follows):

- A test cell's ``auto_score`` is the judge's score (capped to [0, points]); a test cell the
  judge returned nothing for scores 0.  A manual grade (``manual_score``), extra credit and a
  manual comment that an instructor entered are never touched; when a re-grade changes the
  auto score under a manual grade, the cell is marked for review (``needs_manual_grade``).
- A manually graded answer left as released scores 0 ("No response."), otherwise it waits for
  the instructor (``auto_score`` None, ``needs_manual_grade``): ``nbgrader.utils.determine_grade``.
- A solution cell's automatic comment is "No response." when the student left it as released,
  else the judge's messages for the test cells that follow it.
- A ``missing`` notebook creates no submission (exports show an empty score); it never deletes
  one recorded by an earlier run (a late submission graded alone leaves the others alone).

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
import shutil
import socket
import tempfile
import time
import uuid
from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path

import sqlalchemy as sa
from nbformat.v4 import nbjson
from nbgrader import api as nbapi
from nbgrader import utils as nbutils
from sqlalchemy import event
from sqlalchemy.engine import make_url
from sqlalchemy.exc import DatabaseError, IntegrityError, OperationalError
from sqlalchemy.orm import Session

from .cells import cell_role, nbgrader_meta
from .results import NotebookResult

#: nbgrader's course id for the class (formgrader's ``CourseDirectory.course_id``).
DEFAULT_COURSE_ID = "rotation-course"
#: Seconds a writer waits for another writer on SQLite before it stops.
DEFAULT_BUSY_TIMEOUT = 60.0
#: Attempts of one student's transaction on PostgreSQL conflicts (deadlock, duplicate insert).
RETRIES = 5
#: Folder of the course root that keeps the graded notebooks a re-grade replaced.
HISTORY_DIR = ".history"

META = sa.MetaData()
RUNS = sa.Table(
    "rotations_run", META,
    sa.Column("id", sa.String(32), primary_key=True),
    sa.Column("assignment", sa.String(128), nullable=False),
    sa.Column("key", sa.String(1024), nullable=False),
    sa.Column("started_at", sa.DateTime, nullable=False),
    sa.Column("finished_at", sa.DateTime),
    sa.Column("host", sa.String(255)),
    sa.Column("pid", sa.Integer),
)
RUN_STUDENTS = sa.Table(
    "rotations_run_student", META,
    sa.Column("run_id", sa.String(32), sa.ForeignKey("rotations_run.id"), primary_key=True),
    sa.Column("student_id", sa.String(128), primary_key=True),
    sa.Column("recorded_at", sa.DateTime, nullable=False),
)
RESULTS = sa.Table(
    "rotations_result", META,
    sa.Column("student_id", sa.String(128), primary_key=True),
    sa.Column("assignment", sa.String(128), primary_key=True),
    sa.Column("notebook", sa.String(128), primary_key=True),
    sa.Column("run_id", sa.String(32)),
    sa.Column("status", sa.String(16), nullable=False),
    sa.Column("score", sa.Float),
    sa.Column("max_score", sa.Float),
    sa.Column("flags", sa.Text, nullable=False, default="[]"),
    sa.Column("recorded_at", sa.DateTime, nullable=False),
)
HISTORY = sa.Table(
    "rotations_history", META,
    sa.Column("id", sa.Integer, primary_key=True, autoincrement=True),
    sa.Column("run_id", sa.String(32)),
    sa.Column("recorded_at", sa.DateTime, nullable=False),
    sa.Column("student_id", sa.String(128), nullable=False),
    sa.Column("assignment", sa.String(128), nullable=False),
    sa.Column("notebook", sa.String(128), nullable=False),
    #: the test cell, or "" for the notebook as a whole (score, status, flags)
    sa.Column("grade_id", sa.String(128), nullable=False),
    sa.Column("status", sa.String(16)),
    sa.Column("auto_score", sa.Float),
    sa.Column("max_score", sa.Float),
    sa.Column("message", sa.Text),
    sa.Column("flags", sa.Text),
)
SOURCES = sa.Table(
    "rotations_assignment_source", META,
    sa.Column("assignment", sa.String(128), primary_key=True),
    sa.Column("fingerprint", sa.String(64), nullable=False),
    sa.Column("recorded_at", sa.DateTime, nullable=False),
)

#: Advisory lock key of schema creation and assignment recording on PostgreSQL.
_SCHEMA_LOCK = 0x526F7461  # "Rota"


class GradebookError(RuntimeError):
    """The gradebook cannot take what it was given (the message says what and why)."""


class GradebookBusy(GradebookError):
    """Another grader holds the SQLite gradebook for longer than the busy timeout."""


@dataclass
class Run:
    """One grading run of one assignment.  ``recorded`` holds the students it has recorded
    already (not empty when the run is a resumed one)."""

    id: str
    assignment: str
    key: str
    resumed: bool = False
    recorded: set[str] = field(default_factory=set)


def _now() -> datetime.datetime:
    return datetime.datetime.now(datetime.UTC).replace(tzinfo=None)


def _lock_key(*parts: str) -> int:
    """A signed 64-bit advisory lock key from text (PostgreSQL's bigint)."""
    digest = hashlib.sha1("\0".join(parts).encode()).digest()
    return int.from_bytes(digest[:8], "big", signed=True)


def default_db_url(course_root: Path) -> str:
    """``sqlite:///<course_root>/gradebook.db``."""
    return f"sqlite:///{Path(course_root).resolve() / 'gradebook.db'}"


def describe_url(url: str) -> str:
    """The URL without its password, for messages."""
    return make_url(url).render_as_string(hide_password=True)


def make_engine(db_url: str, busy_timeout: float = DEFAULT_BUSY_TIMEOUT,
                readonly: bool = False) -> sa.Engine:
    """An engine whose transactions serialize writers: ``BEGIN IMMEDIATE`` on SQLite (the write
    lock is taken at the start, waiting ``busy_timeout`` seconds for another writer, so two
    writers can never deadlock half-way), plain transactions elsewhere.  ``readonly``: a
    reader's engine (plain transactions, never the write lock)."""
    url = make_url(db_url)
    if url.get_backend_name() == "sqlite":
        if url.database and url.database != ":memory:":
            Path(url.database).parent.mkdir(parents=True, exist_ok=True)
        engine = sa.create_engine(url, connect_args={"timeout": float(busy_timeout)})
        if readonly:
            return engine

        @event.listens_for(engine, "connect")
        def _no_driver_transactions(dbapi_connection, _record):
            dbapi_connection.isolation_level = None  # SQLAlchemy's recipe: we emit BEGIN

        @event.listens_for(engine, "begin")
        def _begin_immediate(conn):
            conn.exec_driver_sql("BEGIN IMMEDIATE")

        return engine
    return sa.create_engine(url, pool_pre_ping=True)


class ClassGradebook:
    """One nbgrader gradebook for a class, and the course folder its notebooks are kept in.

    ``course_root`` receives ``autograded/`` and ``submitted/`` (nbgrader's layout, what
    formgrader reads); ``db_url`` is any SQLAlchemy URL (default
    ``sqlite:///<course_root>/gradebook.db``).  The schema is created on first use.
    """

    def __init__(self, course_root: Path, db_url: str | None = None,
                 course_id: str = DEFAULT_COURSE_ID,
                 busy_timeout: float = DEFAULT_BUSY_TIMEOUT):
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
                        "recorded stays)") from exc
                if "readonly database" in text or "unable to open database" in text:
                    raise GradebookError(
                        f"{what}: the gradebook {describe_url(self.db_url)} cannot be written "
                        f"({text}); make it and its folder writable, or give another --out "
                        "or --db") from exc
                if not self.postgres or attempt == RETRIES - 1:
                    raise
            except IntegrityError:
                if not self.postgres or attempt == RETRIES - 1:
                    raise
            except DatabaseError as exc:
                raise GradebookError(
                    f"{what}: the gradebook {describe_url(self.db_url)} is damaged or not a "
                    f"gradebook ({exc.orig}); it was left as it is: move it away and restore "
                    "it from a backup, or give another --out or --db") from exc
            time.sleep(0.05 * (attempt + 1))
        raise AssertionError("unreachable")  # pragma: no cover

    def _create_schema(self, session: Session) -> None:
        conn = session.connection()
        if self.postgres:
            conn.execute(sa.text("SELECT pg_advisory_xact_lock(:k)"), {"k": _SCHEMA_LOCK})
        fresh = not sa.inspect(conn).has_table("alembic_version")
        nbapi.Base.metadata.create_all(conn)
        META.create_all(conn)
        if fresh:
            from ..nbgrader.api import alembic_head

            conn.execute(sa.text("CREATE TABLE alembic_version "
                                 "(version_num VARCHAR(32) NOT NULL)"))
            conn.execute(sa.text("INSERT INTO alembic_version (version_num) VALUES (:v)"),
                         {"v": alembic_head()})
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
            raise GradebookError(f"{source_folder} holds no notebooks: not an assignment's "
                                 "source folder (expected solutions/<assignment>/)")
        digest = hashlib.sha256()
        for path in notebooks:
            digest.update(path.name.encode() + b"\0" + path.read_bytes())
        fingerprint = digest.hexdigest()
        with self.engine.connect() as conn:
            known = conn.execute(sa.select(SOURCES.c.fingerprint)
                                 .where(SOURCES.c.assignment == assignment)).scalar()
        if known == fingerprint:
            return False
        layout = _generated_layout(source_folder, assignment)
        self._transaction(self._write_assignment, assignment, layout, fingerprint,
                          what=f"recording assignment {assignment}", lock=_SCHEMA_LOCK)
        return True

    def _write_assignment(self, s: Session, assignment: str, layout: dict, fingerprint: str):
        asg = s.query(nbapi.Assignment).filter_by(name=assignment).one_or_none()
        if asg is None:
            asg = nbapi.Assignment(name=assignment, course_id=self.course_id)
            s.add(asg)
        for nb_name, info in layout.items():
            nb = s.query(nbapi.Notebook).filter_by(name=nb_name, assignment=asg).one_or_none()
            if nb is None:
                nb = nbapi.Notebook(name=nb_name, assignment=asg)
                s.add(nb)
            nb.kernelspec = info["kernelspec"]
            _sync_cells(s, nb, nbapi.GradeCell, info["grade"], ("max_score", "cell_type"))
            _sync_cells(s, nb, nbapi.SolutionCell, info["solution"], ())
            _sync_cells(s, nb, nbapi.TaskCell, info["task"], ("max_score", "cell_type"))
            _sync_cells(s, nb, nbapi.SourceCell, info["source"],
                        ("cell_type", "locked", "source", "checksum"))
        s.flush()
        for nb in list(asg.notebooks):
            if nb.name not in layout:
                if nb.submissions:
                    raise GradebookError(
                        f"notebook {nb.name} of {assignment} is gone from the source but "
                        f"{len(nb.submissions)} students have it graded; put it back or "
                        "remove their submissions first")
                s.delete(nb)
        s.execute(SOURCES.delete().where(SOURCES.c.assignment == assignment))
        s.execute(SOURCES.insert().values(assignment=assignment, fingerprint=fingerprint,
                                          recorded_at=_now()))

    def record_students(self, students: Iterable[dict]) -> None:
        """Add or update students (``id`` and optionally ``first_name``, ``last_name``,
        ``email``, ``lms_user_id``: the roster), in one transaction."""
        def work(s: Session):
            for info in students:
                student = _ensure_student(s, str(info["id"]))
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
                sa.select(RUNS.c.id).where(RUNS.c.assignment == assignment, RUNS.c.key == key,
                                           RUNS.c.finished_at.is_(None))
                .order_by(RUNS.c.started_at.desc())).first()
        if resume and row is not None:
            return Run(row.id, assignment, key, resumed=True,
                       recorded=self.recorded_students(row.id))
        run = Run(uuid.uuid4().hex, assignment, key)

        def work(s: Session):
            s.execute(RUNS.insert().values(id=run.id, assignment=assignment, key=key,
                                           started_at=_now(), host=socket.gethostname(),
                                           pid=os.getpid()))
        self._transaction(work, what="starting a run")
        return run

    def recorded_students(self, run: Run | str) -> set[str]:
        """The students a run has recorded (committed) so far."""
        run_id = run.id if isinstance(run, Run) else run
        with self.engine.connect() as conn:
            return set(conn.execute(sa.select(RUN_STUDENTS.c.student_id)
                                    .where(RUN_STUDENTS.c.run_id == run_id)).scalars())

    def finish_run(self, run: Run) -> None:
        """Mark the run finished: a later run with the same key is a re-grade, not a resume."""
        def work(s: Session):
            s.execute(RUNS.update().where(RUNS.c.id == run.id).values(finished_at=_now()))
        self._transaction(work, what="finishing a run")

    # -- one student -------------------------------------------------------------------------
    def record_student(self, run: Run, results: list[NotebookResult],
                       submitted: dict[str, Path] | None = None,
                       timestamp: datetime.datetime | None = None) -> None:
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
                    f"{r.student_id}/{r.assignment} beside {student}/{run.assignment}")
        timestamp = timestamp or _now()
        self._transaction(self._write_student, run, student, results, timestamp,
                          submitted or {}, what=f"recording {student}",
                          lock=_lock_key(run.assignment, student))

    def _write_files(self, run: Run, student: str, results: list[NotebookResult],
                     submitted: dict[str, Path], timestamp: datetime.datetime) -> None:
        """The graded and the submitted notebooks, each replaced atomically (a kill leaves the
        previous file or the new one, never half of one).  A graded notebook that a re-grade
        replaces is kept in ``<course>/.history/<run>/<student>/<assignment>/``."""
        assignment = run.assignment
        for r in results:
            if r.status == "missing":
                continue
            old = self.course_root / "autograded" / student / assignment / f"{r.notebook}.ipynb"
            keep = self.course_root / HISTORY_DIR / run.id / student / assignment / old.name
            if old.exists() and not keep.exists():
                keep.parent.mkdir(parents=True, exist_ok=True)
                os.replace(old, keep)
            if r.executed is None:
                continue  # invalid: nothing to show in formgrader
            # one serialisation, without nbformat.write's validation (a third of the time)
            text = nbjson.writes(r.executed)
            for step in ("autograded", "submitted"):
                folder = self.course_root / step / student / assignment
                folder.mkdir(parents=True, exist_ok=True)
                dest = folder / f"{r.notebook}.ipynb"
                fd, tmp = tempfile.mkstemp(dir=folder, prefix=".tmp-", suffix=".ipynb")
                with os.fdopen(fd, "w", encoding="utf-8") as fh:
                    if step == "submitted" and r.notebook in submitted:
                        with open(submitted[r.notebook], encoding="utf-8") as src:
                            shutil.copyfileobj(src, fh)
                    else:
                        fh.write(text)
                os.replace(tmp, dest)
                if step == "submitted":
                    (folder / "timestamp.txt").write_text(
                        timestamp.strftime("%Y-%m-%d %H:%M:%S.%f UTC") + "\n")

    def _write_student(self, s: Session, run: Run, student: str,
                       results: list[NotebookResult], timestamp: datetime.datetime,
                       submitted: dict[str, Path]) -> None:
        now = _now()
        asg = s.query(nbapi.Assignment).filter_by(name=run.assignment).one_or_none()
        if asg is None:
            raise GradebookError(f"assignment {run.assignment} is not in the gradebook: call "
                                 "record_assignment(assignment, solutions/<assignment>) first")
        known = {n.name for n in asg.notebooks}
        for r in results:
            if r.notebook not in known:
                raise GradebookError(
                    f"{student}: notebook {r.notebook} is not part of {run.assignment} "
                    f"(its notebooks: {', '.join(sorted(known))})")
        # the files under the student's lock, so that they and the rows are of one writer
        self._write_files(run, student, results, submitted, timestamp)
        _ensure_student(s, student)
        handed_in = [r for r in results if r.status != "missing"]
        sub = (s.query(nbapi.SubmittedAssignment)
               .filter_by(assignment_id=asg.id, student_id=student).one_or_none())
        if handed_in:
            if sub is None:
                sub = nbapi.SubmittedAssignment(assignment=asg, student_id=student)
                s.add(sub)
            sub.timestamp = timestamp
            _complete_submission(s, sub)
        for r in results:
            nb = next((n for n in asg.notebooks if n.name == r.notebook), None)
            if nb is None:
                raise GradebookError(
                    f"{student}: notebook {r.notebook} is not part of {run.assignment} "
                    f"(its notebooks: {', '.join(sorted(n.name for n in asg.notebooks))})")
            keep_previous = r.status == "missing" and sub is not None
            cell_rows = [] if r.status == "missing" else self._write_scores(s, sub, nb, r)
            flags = list(r.flags) + (["missing-in-this-run:previous-submission-kept"]
                                     if keep_previous else [])
            if not keep_previous:
                s.execute(RESULTS.delete().where(RESULTS.c.student_id == student,
                                                 RESULTS.c.assignment == run.assignment,
                                                 RESULTS.c.notebook == r.notebook))
                s.execute(RESULTS.insert().values(
                    student_id=student, assignment=run.assignment, notebook=r.notebook,
                    run_id=run.id, status=r.status,
                    score=None if r.status == "missing" else float(r.score),
                    max_score=float(r.max_score), flags=json.dumps(r.flags), recorded_at=now))
            rows = [dict(grade_id="", status=r.status, auto_score=float(r.score),
                         max_score=float(r.max_score), message="", flags=json.dumps(flags))]
            rows += cell_rows
            s.execute(HISTORY.insert(), [dict(row, run_id=run.id, recorded_at=now,
                                              student_id=student, assignment=run.assignment,
                                              notebook=r.notebook) for row in rows])
        s.execute(RUN_STUDENTS.delete().where(RUN_STUDENTS.c.run_id == run.id,
                                              RUN_STUDENTS.c.student_id == student))
        s.execute(RUN_STUDENTS.insert().values(run_id=run.id, student_id=student,
                                               recorded_at=now))

    def _write_scores(self, s: Session, sub, nb, r: NotebookResult) -> list[dict]:
        """Set the auto scores and comments of one submitted notebook; the history rows."""
        snb = next(x for x in sub.notebooks if x.notebook_id == nb.id)
        grades = {g.cell_id: g for g in snb.grades}  # by id: no query per cell
        comments = {c.cell_id: c for c in snb.comments}
        answers = {c.name for c in nb.solution_cells}
        judged = {c.grade_id: c for c in r.cells}
        executed = _cells_by_id(r.executed)
        rows = []
        for cell in nb.grade_cells:
            grade = grades[cell.id]
            if cell.name in answers:  # a manually graded answer
                mine = executed.get(cell.name)
                new = 0.0 if mine is None else nbutils.determine_grade(mine)[0]
                message = "No response." if new == 0.0 else ""
            else:
                res = judged.get(cell.name)
                new = 0.0 if res is None else min(max(float(res.score), 0.0), cell.max_score)
                message = "no result from this test" if res is None else res.message
            previous = grade.auto_score
            grade.auto_score = new
            if grade.manual_score is not None:
                if previous != new:
                    grade.needs_manual_grade = True
            else:
                grade.needs_manual_grade = new is None
            rows.append(dict(grade_id=cell.name, status=r.status, auto_score=new,
                             max_score=float(cell.max_score), message=message, flags=None))
        for cell in nb.task_cells:
            grade = grades[cell.id]
            if grade.manual_score is None:
                grade.needs_manual_grade = True
        for cell in list(nb.solution_cells) + list(nb.task_cells):
            name, comment = cell.name, comments[cell.id]
            mine = executed.get(name)
            if mine is not None and not nbutils.is_task(mine) and (
                    nbgrader_meta(mine).get("checksum")
                    == nbutils.compute_checksum(mine)):
                comment.auto_comment = "No response."
            elif mine is None and r.executed is not None:
                comment.auto_comment = "No response (the cell is not in the notebook)."
            else:
                comment.auto_comment = _messages_after(r.executed, name, judged) or None
        return rows

    def record_verdict(self, run: Run, result: NotebookResult) -> None:
        """Record the judge's verdict on one notebook that ``nbgrader autograde`` graded: the
        latest status, score and flags (``rotations_result``) and the history rows, notebook
        and test cells (the result's ``detail``, why a notebook was not graded, is the
        notebook row's message).  nbgrader's own tables and files are written by its converter
        (``SaveAutoGrades`` scores the autograded notebook, which carries these verdicts)."""
        now = _now()
        r = result

        def work(s: Session):
            s.execute(RESULTS.delete().where(RESULTS.c.student_id == r.student_id,
                                             RESULTS.c.assignment == r.assignment,
                                             RESULTS.c.notebook == r.notebook))
            s.execute(RESULTS.insert().values(
                student_id=r.student_id, assignment=r.assignment, notebook=r.notebook,
                run_id=run.id, status=r.status, score=float(r.score),
                max_score=float(r.max_score), flags=json.dumps(r.flags), recorded_at=now))
            rows = [dict(grade_id="", status=r.status, auto_score=float(r.score),
                         max_score=float(r.max_score), message=r.detail,
                         flags=json.dumps(r.flags))]
            rows += [dict(grade_id=c.grade_id, status=r.status, auto_score=float(c.score),
                          max_score=float(c.points), message=c.message, flags=None)
                     for c in r.cells]
            s.execute(HISTORY.insert(), [dict(row, run_id=run.id, recorded_at=now,
                                              student_id=r.student_id, assignment=r.assignment,
                                              notebook=r.notebook) for row in rows])
            s.execute(RUN_STUDENTS.delete().where(RUN_STUDENTS.c.run_id == run.id,
                                                  RUN_STUDENTS.c.student_id == r.student_id))
            s.execute(RUN_STUDENTS.insert().values(run_id=run.id, student_id=r.student_id,
                                                   recorded_at=now))
        self._transaction(work, what=f"recording {r.student_id}",
                          lock=_lock_key(r.assignment, r.student_id))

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
        query = sa.select(RESULTS).order_by(RESULTS.c.student_id, RESULTS.c.assignment,
                                            RESULTS.c.notebook)
        if assignment is not None:
            query = query.where(RESULTS.c.assignment == assignment)
        with self.engine.connect() as conn:
            rows = [dict(row._mapping) for row in conn.execute(query)]
        for row in rows:
            row["flags"] = json.loads(row["flags"] or "[]")
        return rows


# -- helpers ---------------------------------------------------------------------------------
def _ensure_student(s: Session, student_id: str):
    student = s.get(nbapi.Student, student_id)
    if student is None:
        student = nbapi.Student(id=student_id)
        s.add(student)
        s.flush()
    return student


def _complete_submission(s: Session, sub) -> None:
    """Every notebook of the assignment and every cell gets its row, as nbgrader's
    ``Gradebook.add_submission`` makes them (also for cells added to the source later)."""
    have = {x.notebook_id: x for x in sub.notebooks}
    for notebook in sub.assignment.notebooks:
        snb = have.get(notebook.id)
        if snb is None:
            snb = nbapi.SubmittedNotebook(notebook=notebook, assignment=sub)
            s.add(snb)
        graded = {g.cell_id for g in snb.grades}
        commented = {c.cell_id for c in snb.comments}
        for cell in list(notebook.grade_cells) + list(notebook.task_cells):
            if cell.id not in graded:
                s.add(nbapi.Grade(cell=cell, notebook=snb))
        for cell in list(notebook.solution_cells) + list(notebook.task_cells):
            if cell.id not in commented:
                s.add(nbapi.Comment(cell=cell, notebook=snb))
    s.flush()


def _sync_cells(s: Session, nb, model, wanted: dict[str, dict], fields: tuple[str, ...]) -> None:
    """Make the notebook's cells of one kind those of ``wanted`` (name -> field values)."""
    have = {c.name: c for c in s.query(model).filter_by(notebook_id=nb.id)} if nb.id else {}
    for name, values in wanted.items():
        cell = have.get(name)
        if cell is None:
            cell = model(name=name, notebook=nb)
            s.add(cell)
        for key in fields:
            setattr(cell, key, values[key])
    for name, cell in have.items():
        if name not in wanted:
            graded = getattr(cell, "grades", None) or []
            if graded:
                raise GradebookError(
                    f"cell {name} of {nb.name} is gone from the source but {len(graded)} "
                    "students have a grade for it; put it back (with the same grade_id) or "
                    "remove their submissions first")
            for comment in list(getattr(cell, "comments", None) or []):
                s.delete(comment)
            s.delete(cell)


def _generated_layout(source_folder: Path, assignment: str) -> dict[str, dict]:
    """What nbgrader's ``generate_assignment`` records for the assignment, read back from a
    throwaway gradebook: notebook -> {"kernelspec", "grade", "solution", "task", "source"}."""
    from ..nbgrader.api import WORK_SOURCE, nbgrader_api, nbgrader_config
    from ..nbgrader.release import IGNORED

    with tempfile.TemporaryDirectory(prefix="autograder-gradebook-") as tmp:
        work = Path(tmp)
        shutil.copytree(source_folder, work / WORK_SOURCE / assignment, ignore=IGNORED)
        (work / "exchange").mkdir()  # else nbgrader logs a CRITICAL "Unwritable directory"
        api = nbgrader_api(nbgrader_config(work))
        result = api.generate_assignment(assignment, force=True, create=True)
        if not result.get("success"):
            raise GradebookError(f"nbgrader generate_assignment failed for {assignment}:\n"
                                 f"{result.get('log', '')}{result.get('error', '')}")
        layout = {}
        with nbapi.Gradebook(f"sqlite:///{work / 'gradebook.db'}") as gb:
            for nb in gb.find_assignment(assignment).notebooks:
                layout[nb.name] = {
                    "kernelspec": nb.kernelspec,
                    "grade": {c.name: {"max_score": c.max_score, "cell_type": c.cell_type}
                              for c in nb.grade_cells},
                    "solution": {c.name: {} for c in nb.solution_cells},
                    "task": {c.name: {"max_score": c.max_score, "cell_type": c.cell_type}
                             for c in nb.task_cells},
                    "source": {c.name: {"cell_type": c.cell_type, "locked": c.locked,
                                        "source": c.source, "checksum": c.checksum}
                               for c in nb.source_cells},
                }
    return layout


def _cells_by_id(nb) -> dict:
    if nb is None:
        return {}
    return {nbgrader_meta(c)["grade_id"]: c for c in nb.cells if nbgrader_meta(c).get("grade_id")}


def _messages_after(nb, name: str, judged: dict) -> str:
    """The judge's messages for the test cells between the answer cell ``name`` and the next
    answer cell: the comment formgrader shows beside the answer."""
    if nb is None:
        return ""
    lines, inside = [], False
    for cell in nb.cells:
        role, gid = cell_role(cell), nbgrader_meta(cell).get("grade_id")
        if role == "answer":
            if inside:
                break
            inside = gid == name
        elif inside and role == "test" and gid in judged:
            res = judged[gid]
            lines.append(f"{res.grade_id}: {res.score:g} / {res.points:g}"
                         + (f" - {res.message.strip()}" if res.message.strip() else ""))
    return "\n".join(lines)
