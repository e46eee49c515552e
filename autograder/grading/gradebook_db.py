"""The class gradebook's own tables beside nbgrader's (``rotations_*``), its errors, and the
engine every writer and reader of it uses (writers serialized: ``BEGIN IMMEDIATE`` on SQLite)."""

from __future__ import annotations

import datetime
import hashlib
from dataclasses import dataclass, field
from pathlib import Path

import sqlalchemy as sa
from sqlalchemy import event
from sqlalchemy.engine import make_url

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
    "rotations_run",
    META,
    sa.Column("id", sa.String(32), primary_key=True),
    sa.Column("assignment", sa.String(128), nullable=False),
    sa.Column("key", sa.String(1024), nullable=False),
    sa.Column("started_at", sa.DateTime, nullable=False),
    sa.Column("finished_at", sa.DateTime),
    sa.Column("host", sa.String(255)),
    sa.Column("pid", sa.Integer),
)
RUN_STUDENTS = sa.Table(
    "rotations_run_student",
    META,
    sa.Column("run_id", sa.String(32), sa.ForeignKey("rotations_run.id"), primary_key=True),
    sa.Column("student_id", sa.String(128), primary_key=True),
    sa.Column("recorded_at", sa.DateTime, nullable=False),
)
RESULTS = sa.Table(
    "rotations_result",
    META,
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
    "rotations_history",
    META,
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
    "rotations_assignment_source",
    META,
    sa.Column("assignment", sa.String(128), primary_key=True),
    sa.Column("fingerprint", sa.String(64), nullable=False),
    sa.Column("recorded_at", sa.DateTime, nullable=False),
)

#: Advisory lock key of schema creation and assignment recording on PostgreSQL.
SCHEMA_LOCK = 0x526F7461  # "Rota"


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


def utcnow() -> datetime.datetime:
    return datetime.datetime.now(datetime.UTC).replace(tzinfo=None)


def lock_key(*parts: str) -> int:
    """A signed 64-bit advisory lock key from text (PostgreSQL's bigint)."""
    digest = hashlib.sha1("\0".join(parts).encode()).digest()
    return int.from_bytes(digest[:8], "big", signed=True)


def default_db_url(course_root: Path) -> str:
    """``sqlite:///<course_root>/gradebook.db``."""
    return f"sqlite:///{Path(course_root).resolve() / 'gradebook.db'}"


def describe_url(url: str) -> str:
    """The URL without its password, for messages."""
    return make_url(url).render_as_string(hide_password=True)


def make_engine(
    db_url: str, busy_timeout: float = DEFAULT_BUSY_TIMEOUT, readonly: bool = False
) -> sa.Engine:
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
