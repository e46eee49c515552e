"""Command line of the autograder: ``python -m autograder {release,check,grade,export}``.

Exit status: 0 when the command did its work (also when a learner's tests fail or some
submissions could not be graded: that is in the report), 1 when nbgrader could not release an
assignment, 2 for usage errors (a missing assignment, folder or notebook; bad options).
"""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

from .commands import cmd_check, cmd_class_report, cmd_export, cmd_grade, cmd_release
from .course import COURSE_ENV, UsageError

# nbformat validates notebooks with jsonschema, whose optional checker of the "iri" formats
# (rfc3987_syntax) builds lark parsers when it is imported: seconds for every command.  No
# notebook or nbgrader schema uses those formats, so the command line goes without it.
sys.modules.setdefault("rfc3987_syntax", None)

EPILOG = """\
examples:
  python -m autograder release                       # regenerate every exercises/<assignment>/
  python -m autograder check exercises/00-rotation-matrices/00-rotation-matrices.ipynb
  python -m autograder grade 00-rotation-matrices submissions/ --out graded/ --seed 4711
  python -m autograder export --format canvas graded/ --to canvas-import.csv --roster roster.csv
"""


COURSE_HELP = (
    f"course folder holding solutions/, exercises/ and nbgrader_config.py (default: "
    f"${COURSE_ENV}, else the checkout found above the notebook or the working "
    "directory, else the one this package was installed from)"
)


def _positive_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"expected a number >= 1, got {value}")
    return value


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="python -m autograder",
        description="Release, self-check and grade the course's nbgrader exercises.",
        epilog=EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    course = argparse.ArgumentParser(add_help=False)
    course.add_argument("--course", type=Path, default=None, metavar="DIR", help=COURSE_HELP)

    p = sub.add_parser(
        "release",
        parents=[course],
        help="regenerate exercises/ from solutions/ (nbgrader generate_assignment)",
        description="Regenerate exercises/<assignment>/ from solutions/ with "
        "nbgrader generate_assignment, byte-for-byte reproducibly.",
    )
    p.add_argument(
        "assignments",
        nargs="*",
        metavar="ASSIGNMENT",
        help="assignments to release (default: all of solutions/)",
    )

    p = sub.add_parser(
        "check",
        help="run a notebook and report its visible tests (learners)",
        description="Run NOTEBOOK headless in a fresh kernel (the file is not "
        "changed) and print each graded test cell's result and the "
        "score N / M.",
    )
    p.add_argument("notebook", type=Path, metavar="NOTEBOOK")
    p.add_argument(
        "--timeout",
        type=_positive_int,
        default=30,
        metavar="S",
        help="seconds one cell may run (default 30)",
    )
    p.add_argument("--course", type=Path, default=None, metavar="DIR", help=COURSE_HELP)
    p.add_argument(
        "--no-sandbox",
        action="store_true",
        help="run the kernel without bubblewrap (it is used when installed)",
    )

    p = sub.add_parser(
        "grade",
        parents=[course],
        help="grade a class's submissions (instructors)",
        description="Grade SUBMISSIONS (one folder per student with that "
        "assignment's notebooks) with nbgrader, in parallel. "
        "SUBMISSIONS is only read. OUT holds a whole course: "
        "OUT/grades.csv and OUT/test_pass_rates.csv (every "
        "assignment graded into OUT; a run replaces its own "
        "assignment's rows), OUT/feedback/<student>/<assignment>/"
        "<notebook>.html, OUT/summary.md and OUT/reports/"
        "<assignment>/ (summary.md, score_histogram.png, "
        "grading.log), the gradebook and nbgrader's autograded/ "
        "and submitted/.",
    )
    p.add_argument("assignment", metavar="ASSIGNMENT")
    p.add_argument("submissions", type=Path, metavar="SUBMISSIONS")
    p.add_argument("--out", type=Path, required=True, metavar="OUT")
    p.add_argument(
        "--jobs",
        type=_positive_int,
        default=os.cpu_count() or 1,
        metavar="N",
        help="notebooks graded at once (default: the number of cores, %(default)s)",
    )
    p.add_argument(
        "--seed",
        default=None,
        metavar="SEED",
        help="private seed for the hidden test cases, read by the grader only (no "
        "student's kernel sees it; default: $ROTATIONS_HIDDEN_SEED)",
    )
    p.add_argument(
        "--timeout",
        type=_positive_int,
        default=30,
        metavar="S",
        help="seconds one cell may run (default 30)",
    )
    p.add_argument(
        "--notebook-timeout",
        type=_positive_int,
        default=300,
        metavar="S",
        help="seconds one notebook may run in all; later cells score 0 (default 300)",
    )
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.add_argument(
        "--no-sandbox",
        action="store_true",
        help="run the students' kernels without the bubblewrap sandbox (only for "
        "code you trust: every row is flagged 'unsandboxed')",
    )
    p.add_argument(
        "--memory-mb",
        type=_positive_int,
        default=None,
        metavar="MB",
        help="memory of a student's sandbox, all its processes together, and "
        "address space of each (default 2048)",
    )
    p.add_argument(
        "--cpu-seconds",
        type=_positive_int,
        default=None,
        metavar="S",
        help="CPU time of a student's kernel (default 600)",
    )
    p.add_argument(
        "--processes",
        type=_positive_int,
        default=None,
        metavar="N",
        help="processes and threads a student's kernel may start (default 64)",
    )
    p.add_argument(
        "--file-mb",
        type=_positive_int,
        default=None,
        metavar="MB",
        help="largest file a student's kernel may write (default 64)",
    )
    p.add_argument(
        "--scratch-mb",
        type=_positive_int,
        default=None,
        metavar="MB",
        help="size of a student's writable home in the sandbox (default 256)",
    )
    p.add_argument(
        "--output-kb",
        type=_positive_int,
        default=None,
        metavar="KB",
        help="output text kept per cell for feedback and logs (default 256)",
    )
    p.add_argument(
        "--db",
        metavar="URL",
        default=None,
        help="the class gradebook, an SQLAlchemy URL (sqlite:///..., "
        "postgresql://...); default $ROTATIONS_DB_URL, else OUT/gradebook.db",
    )
    p.add_argument(
        "--roster",
        type=Path,
        metavar="CSV",
        default=None,
        help="roster.csv: every student on it gets a row ('missing' when nothing "
        "came in); maps LMS names to student ids",
    )
    p.add_argument(
        "--no-resume",
        action="store_true",
        help="grade everyone again, even after an interrupted run of the same "
        "SUBMISSIONS and OUT (by default only the students not yet recorded "
        "are graded)",
    )

    p = sub.add_parser(
        "export",
        help="export the class gradebook for Canvas, Moodle or as CSV",
        description="Export the class gradebook (GRADEBOOK/gradebook.db, or "
        "--db URL): one row per student, one column per assignment "
        "and the total. A student with no submission has an empty "
        "score, never a missing row.",
    )
    p.add_argument(
        "gradebook",
        nargs="?",
        type=Path,
        metavar="GRADEBOOK",
        help="folder holding gradebook.db (the course, or grade's OUT)",
    )
    p.add_argument(
        "--db",
        metavar="URL",
        default=None,
        help="gradebook as an SQLAlchemy URL instead (sqlite:///..., "
        "postgresql://...); default: $ROTATIONS_DB_URL when GRADEBOOK is not "
        "given",
    )
    p.add_argument(
        "--format",
        choices=("csv", "canvas", "moodle"),
        default="csv",
        help="csv (default), canvas (Canvas's gradebook import columns) or moodle "
        "(Moodle's CSV grade import: map 'ID number' or 'Email address')",
    )
    p.add_argument(
        "--roster",
        type=Path,
        metavar="CSV",
        help="roster.csv: every student on it gets a row; names, LMS ids, section",
    )
    p.add_argument(
        "--to",
        metavar="FILE",
        default=None,
        help="where to write ('-' for stdout; default GRADEBOOK/export-FORMAT.csv)",
    )
    p = sub.add_parser(
        "class-report",
        help="per task: who passed, the others' mistakes counted",
        description="Read a graded class (COURSE/gradebook.db and "
        "COURSE/autograded/, as grade --out or formgrader leave it) "
        "and write class_report_ASSIGNMENT.md, .csv and .png: for "
        "each task the share of students who passed and, for the "
        "others, the mistakes the checks diagnosed.",
    )
    p.add_argument(
        "course",
        type=Path,
        metavar="COURSE",
        help="folder holding gradebook.db and autograded/ (grade's OUT, a course)",
    )
    p.add_argument("assignment", metavar="ASSIGNMENT")
    p.add_argument(
        "--db",
        metavar="URL",
        default=None,
        help="gradebook as an SQLAlchemy URL (default COURSE/gradebook.db)",
    )
    p.add_argument("--out", type=Path, default=None, help="where to write (default COURSE)")
    return parser


COMMANDS = {
    "release": cmd_release,
    "check": cmd_check,
    "grade": cmd_grade,
    "export": cmd_export,
    "class-report": cmd_class_report,
}


def main(argv: list[str] | None = None) -> int:
    """Run one command; returns the exit status."""
    args = build_parser().parse_args(argv)
    try:
        return COMMANDS[args.command](args)
    except UsageError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # output piped into head & co.
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0
