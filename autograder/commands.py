"""What each command of :mod:`.cli` does: one function per command, taking the parsed arguments
and returning the exit status; an error the user must fix is a :class:`~.course.UsageError`.
"""

from __future__ import annotations

import os
import sys
import time
from pathlib import Path

from .course import UsageError, find_course


def cmd_class_report(args) -> int:
    from .reports.class_report import class_report

    if args.db is None and not (args.course / "gradebook.db").is_file():
        raise UsageError(
            f"no gradebook at {args.course / 'gradebook.db'}: grade the class "
            "first, or give --db URL"
        )
    try:
        paths = class_report(args.course, args.assignment, args.out, args.db)
    except ValueError as exc:
        raise UsageError(str(exc)) from None
    print(f"wrote {paths['md']}, {paths['csv'].name} and {paths['png'].name}")
    return 0


def cmd_release(args) -> int:
    from .nbgrader.release import ReleaseError, release

    try:
        done = release(find_course(args.course), args.assignments)
    except ReleaseError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 1
    for path in done:
        print(f"released {path}")
    return 0


def cmd_check(args) -> int:
    from .selfcheck import self_check

    report, _, _ = self_check(
        args.notebook,
        timeout=args.timeout,
        course=args.course,
        sandbox=False if args.no_sandbox else None,
    )
    print(report)
    return 0


def _limits(args):
    from dataclasses import replace

    from .grading.sandbox import Limits

    given = {
        name: getattr(args, name)
        for name in ("memory_mb", "cpu_seconds", "processes", "file_mb", "output_kb", "scratch_mb")
        if getattr(args, name) is not None
    }
    return replace(Limits(), **given)


def cmd_grade(args) -> int:
    from .grading.notebook import GradeOptions
    from .grading.pipeline import grade_submissions
    from .reports.grades import write_reports

    start = time.perf_counter()
    opts = GradeOptions(
        jobs=args.jobs,
        seed=args.seed,
        cell_timeout=args.timeout,
        notebook_timeout=args.notebook_timeout,
        progress=not args.no_progress,
        sandbox=not args.no_sandbox,
        limits=_limits(args),
        db_url=args.db,
        roster=args.roster,
        resume=not args.no_resume,
    )
    from .grading.gradebook_db import GradebookError
    from .grading.intake import IntakeError
    from .grading.roster import RosterError

    out = Path(args.out).resolve()
    try:
        rows, info = grade_submissions(
            find_course(args.course), args.assignment, args.submissions, args.out, opts
        )
        seconds = time.perf_counter() - start
        line = write_reports(rows, info, out, seconds)
    except (IntakeError, RosterError) as exc:
        raise UsageError(str(exc)) from None
    except GradebookError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 1
    except OSError as exc:
        print(f"error: {_os_error(exc, out)}", file=sys.stderr)
        return 1
    from .reports.class_report import class_report

    reports = out / "reports" / info.name
    try:  # the grades are in; a report that cannot be written must not hide them
        report = class_report(
            out,
            args.assignment,
            out=reports,
            db_url=args.db or os.environ.get("ROTATIONS_DB_URL") or None,
        )
        also = f"{report['md'].name}, "
    except (ValueError, OSError) as exc:
        print(f"warning: no class report: {exc}", file=sys.stderr)
        also = ""
    print(
        f"{line}; {seconds:.1f} s. Wrote {out / 'grades.csv'}, {reports / 'summary.md'}, "
        f"{also}and the feedback in {out / 'feedback'}/<student>/{info.name}/"
    )
    return 0


def _os_error(exc: OSError, out: Path) -> str:
    """One line for a file that could not be written: which file, why, what to do."""
    import errno

    where = exc.filename or out
    what = exc.strerror or str(exc)
    if exc.errno in (errno.ENOSPC, errno.EDQUOT):
        todo = "free space on that disk (or give another --out)"
    elif exc.errno in (errno.EROFS, errno.EACCES, errno.EPERM):
        todo = "make it writable, or give another --out"
    else:
        todo = "fix that, or give another --out"
    return (
        f"cannot write {where}: {what}; {todo}, then run grade again (what the "
        "gradebook has recorded stays)"
    )


def cmd_export(args) -> int:
    from sqlalchemy.engine import make_url

    from .grading.gradebook_db import describe_url
    from .grading.roster import RosterError, canvas_assignment_ids, read_roster
    from .reports.export import export

    url = args.db or (None if args.gradebook else os.environ.get("ROTATIONS_DB_URL"))
    if url is None:
        if args.gradebook is None:
            raise UsageError(
                "export needs the gradebook: a folder holding gradebook.db, or "
                "--db URL (or ROTATIONS_DB_URL)"
            )
        url = f"sqlite:///{(args.gradebook / 'gradebook.db').resolve()}"
    try:
        parsed = make_url(url)
    except Exception as exc:
        raise UsageError(
            f"--db {url!r} is not an SQLAlchemy URL ({exc}); expected e.g. "
            "sqlite:///path/gradebook.db or postgresql://user@host/db"
        ) from None
    if parsed.get_backend_name() == "sqlite" and not Path(parsed.database or "").is_file():
        raise UsageError(
            f"no gradebook at {parsed.database}: grade a class first, or give "
            "the folder that holds gradebook.db (or --db URL)"
        )
    try:
        roster = read_roster(args.roster) if args.roster else None
        canvas_ids = canvas_assignment_ids(args.roster) if args.roster else {}
    except RosterError as exc:
        raise UsageError(str(exc)) from None
    dest = args.to or str((args.gradebook or Path.cwd()) / f"export-{args.format}.csv")
    count = export(url, args.format, dest, roster, canvas_ids)
    if dest != "-":
        print(f"exported {count} students from {describe_url(url)} as {args.format} to {dest}")
    return 0
