"""Gradebook benchmark: recording a class into the class gradebook against nbgrader's own way.

A class of synthetic results of assignment 00 (model answers and stubs, built with nbformat, no
kernel) is recorded, in the same run and on the same kind of database (a fresh SQLite file), by

1. ``ClassGradebook.record_student`` (one transaction per student: nbgrader's rows, the
   history, the run's resume record, the graded and submitted notebooks on disk), then a
   re-grade of the same class (the previous scores into the history, manual grades kept);
2. nbgrader's API as ``nbgrader autograde`` writes a student (``Gradebook.add_student``,
   ``add_submission``, then ``SaveAutoGrades``' find-grade / set / commit per cell), with the
   same notebook written to ``autograded/``.

It prints the seconds per student of each and their ratio.  Recording is a small part of
grading a student (a kernel start alone takes ~0.55 s on this kind of machine).

    .venv/bin/python benchmarks/bench_gradebook.py [--students 100]
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
import warnings
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / "tests" / "autograder"))
sys.path.insert(0, str(REPO))
import synthetic_results as synth  # noqa: E402


def with_class_gradebook(folder: Path, results) -> tuple[float, float]:
    from autograder.grading.gradebook import ClassGradebook

    book = ClassGradebook(folder)
    book.record_assignment(synth.ASSIGNMENT, synth.SOURCE_FOLDER)
    times = []
    for key in ("first", "regrade"):
        run = book.begin_run(synth.ASSIGNMENT, key)
        start = time.perf_counter()
        for r in results:
            book.record_student(run, [r])
        times.append((time.perf_counter() - start) / len(results))
        book.finish_run(run)
    book.close()
    return times[0], times[1]


def with_nbgrader_api(folder: Path, results) -> float:
    import nbformat
    from nbgrader import utils
    from nbgrader.api import Gradebook

    from autograder.grading.gradebook import ClassGradebook

    # nbgrader's add_submission itself triggers SQLAlchemy "not in session" warnings: not ours
    warnings.filterwarnings("ignore", message=".*not in session.*")
    db = f"sqlite:///{folder / 'gradebook.db'}"
    ClassGradebook(folder).record_assignment(synth.ASSIGNMENT, synth.SOURCE_FOLDER)  # same records
    start = time.perf_counter()
    with Gradebook(db, "rotation-course") as gb:
        for r in results:
            gb.update_or_create_student(r.student_id)
            gb.add_submission(synth.ASSIGNMENT, r.student_id)
            judged = {c.grade_id: c.score for c in r.cells}
            for cell in r.executed.cells:
                if utils.is_grade(cell):
                    gid = cell.metadata.nbgrader["grade_id"]
                    grade = gb.find_grade(gid, synth.ASSIGNMENT, synth.ASSIGNMENT, r.student_id)
                    grade.auto_score = judged.get(gid, utils.determine_grade(cell)[0])
                    grade.needs_manual_grade = grade.auto_score is None
                    gb.db.commit()
                if utils.is_solution(cell):
                    comment = gb.find_comment(
                        cell.metadata.nbgrader["grade_id"],
                        synth.ASSIGNMENT,
                        synth.ASSIGNMENT,
                        r.student_id,
                    )
                    comment.auto_comment = None
                    gb.db.commit()
            dest = folder / "autograded" / r.student_id / synth.ASSIGNMENT
            dest.mkdir(parents=True, exist_ok=True)
            nbformat.write(r.executed, dest / f"{synth.ASSIGNMENT}.ipynb")
    return (time.perf_counter() - start) / len(results)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--students", type=int, default=100)
    args = parser.parse_args(argv)
    c = synth.corpus()
    results = [synth.result(c, f"s{i:03d}", 1.0 if i % 2 else 0.0) for i in range(args.students)]
    with tempfile.TemporaryDirectory() as a, tempfile.TemporaryDirectory() as b:
        first, regrade = with_class_gradebook(Path(a), results)
        plain = with_nbgrader_api(Path(b), results)
    print(f"{args.students} students, SQLite, seconds per student:")
    print(f"  class gradebook, first record   {first:.4f}")
    print(f"  class gradebook, re-grade       {regrade:.4f}")
    print(f"  nbgrader API (autograde's way)  {plain:.4f}")
    print(
        f"  ratio class gradebook / nbgrader: first {first / plain:.2f}, "
        f"re-grade {regrade / plain:.2f}"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
