"""Grading benchmark: ``python -m autograder grade --jobs 2`` (sandboxed) against nbgrader's
stock autograde, and a learner's ``python -m autograder check``.

A class of submissions of the pilot assignment (default 40: model answers, untouched stubs,
transposed rotations) is graded, in the same run, by

1. ``python -m autograder grade 00-rotation-matrices SUBS --out OUT --jobs 2`` (feedback,
   reports and all), timed from the command's start to its end;
2. nbgrader as it comes: a temporary ``nbgrader_config.py`` of its own (only the course folder,
   nothing of the course's configuration), so ``nbgrader autograde`` runs nbgrader's default
   preprocessors, the tests executed inside the student's kernel; one
   ``nbgrader generate_assignment``, then ``nbgrader autograde ASSIGNMENT --student S`` for each
   student, one command after the other (``--single`` also times one ``nbgrader autograde``
   command for the whole class);

and the floor is measured: starting a kernel and importing what the tests import, per notebook,
and the sandbox's own cost per kernel start (``autograder.grading.sandbox.benchmark_start``).
Goal: (1) takes at most 0.2 of (2).  The scores of both are compared and every difference is
printed (stock nbgrader scores a test cell 0 when anything in it writes to stderr).

3. ``python -m autograder check`` of a solved copy of the pilot, as a learner runs it after
   every change: the first check (the plans of the visible tests not yet in the cache folder)
   and the median of the next ``--checks``; wall seconds and the CPU seconds of the command
   and its kernel.  Goal: at most 2 s on a quiet machine (the load average is printed).

    .venv/bin/python benchmarks/bench_grading.py [--students 40] [--jobs 2] [--single]
        [--checks 5] [--check-only]
"""

from __future__ import annotations

import argparse
import csv
import os
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / "tests" / "autograder"))
from grading_corpus import Corpus, write  # noqa: E402

PILOT = "00-rotation-matrices"
SOURCE = REPO / "solutions" / PILOT / f"{PILOT}.ipynb"
RELEASED = REPO / "exercises" / PILOT / f"{PILOT}.ipynb"
FLOOR_IMPORTS = "import numpy, sympy, autograder.checks, rotations, rotations.symbolic"


def build_class(n: int, subs: Path) -> None:
    """``n`` students: 3 in 5 hand in the model answer, 1 in 5 the stub, 1 in 5 transposed."""
    corpus = Corpus(SOURCE, RELEASED)
    kinds = [corpus.solved(), corpus.solved(), corpus.solved(), corpus.stub(),
             corpus.transposed()]
    for i in range(n):
        write(kinds[i % len(kinds)], subs / f"student{i:03d}", f"{PILOT}.ipynb")


def run(cmd: list[str], **kw) -> float:
    start = time.perf_counter()
    proc = subprocess.run(cmd, capture_output=True, text=True, **kw)
    seconds = time.perf_counter() - start
    if proc.returncode != 0:
        raise SystemExit(f"failed ({proc.returncode}): {' '.join(cmd)}\n{proc.stderr[-3000:]}")
    return seconds


def floor_per_notebook(repeats: int = 3) -> float:
    """Seconds to start a kernel, import what the test cells import, and shut it down."""
    from jupyter_client.manager import start_new_kernel

    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        km, kc = start_new_kernel(kernel_name="python3", stderr=subprocess.DEVNULL)
        kc.execute_interactive(FLOOR_IMPORTS, timeout=120)
        kc.stop_channels()
        km.shutdown_kernel(now=False)
        times.append(time.perf_counter() - start)
    return statistics.median(times)


#: nbgrader's own configuration for the baseline: its defaults, only the course folder set.
STOCK_CONFIG = """\
c = get_config()  # noqa: F821
c.CourseDirectory.root = {root!r}
c.CourseDirectory.source_directory = "solutions"
c.CourseDirectory.db_url = {db!r}
c.Execute.timeout = 120
"""


def timed_check(notebook: Path, env: dict) -> tuple[float, float]:
    """(wall seconds, CPU seconds of the command and its kernel) of one ``check``."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    proc = subprocess.run([sys.executable, "-m", "autograder", "check", str(notebook)],
                          capture_output=True, text=True, env=env, cwd=REPO)
    wall = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if "Score: 10 / 10" not in proc.stdout:
        raise SystemExit(f"check of the model answer did not score 10 / 10:\n{proc.stdout}"
                         f"{proc.stderr[-2000:]}")
    return wall, (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def check_latency(tmp: Path, env: dict, n: int) -> dict[str, float]:
    """The learner's wait for ``check`` on a solved notebook: first and repeated checks."""
    folder = tmp / "learner" / PILOT
    write(Corpus(SOURCE, RELEASED).solved(), folder, f"{PILOT}.ipynb")
    env = {**env, "ROTATIONS_CACHE_DIR": str(tmp / "plan-cache")}
    first, first_cpu = timed_check(folder / f"{PILOT}.ipynb", env)
    runs = [timed_check(folder / f"{PILOT}.ipynb", env) for _ in range(n)]
    result = {"first": first, "first_cpu": first_cpu,
              "median": statistics.median(w for w, _ in runs),
              "median_cpu": statistics.median(c for _, c in runs)}
    print(f"python -m autograder check (solved {PILOT}): first {first:.2f} s "
          f"(CPU {first_cpu:.2f} s), then median of {n} {result['median']:.2f} s "
          f"(CPU {result['median_cpu']:.2f} s); load average {os.getloadavg()[0]:.2f} "
          f"(goal <= 2 s on a quiet machine)")
    return result


def read_scores(path: Path, key: str = "student_id") -> dict[str, float]:
    with open(path, newline="") as fh:
        return {r[key]: float(r["score"]) for r in csv.DictReader(fh)}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--students", type=int, default=40)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--single", action="store_true",
                    help="also time one `nbgrader autograde` command for the whole class")
    ap.add_argument("--checks", type=int, default=5, help="repeated `check` runs to time")
    ap.add_argument("--check-only", action="store_true", help="only time `check`")
    args = ap.parse_args()
    bindir = os.path.dirname(sys.executable)
    env = {**os.environ, "PATH": bindir + os.pathsep + os.environ.get("PATH", "")}
    print(f"{args.students} submissions of {PILOT}; {os.cpu_count()} cores; "
          f"load average {os.getloadavg()[0]:.2f}")

    with tempfile.TemporaryDirectory(prefix="bench-grading-") as tmp:
        tmp = Path(tmp)
        check_latency(tmp, env, args.checks)
        if args.check_only:
            return 0
        subs = tmp / "submissions"
        build_class(args.students, subs)

        # 1. the course's grader
        ours = run([sys.executable, "-m", "autograder", "grade", PILOT, str(subs),
                    "--out", str(tmp / "out"), "--jobs", str(args.jobs), "--no-progress"],
                   cwd=REPO, env=env)
        our_scores = read_scores(tmp / "out" / "grades.csv")
        print(f"python -m autograder grade --jobs {args.jobs}: {ours:7.1f} s "
              f"({ours / args.students:.2f} s per student, feedback and reports included)")

        # 2. stock nbgrader, serial, from a folder holding only its own nbgrader_config.py
        course = tmp / "course"
        shutil.copytree(REPO / "solutions" / PILOT, course / "solutions" / PILOT)
        for folder in sorted(subs.iterdir()):
            shutil.copytree(folder, course / "submitted" / folder.name / PILOT)
        (course / "nbgrader_config.py").write_text(STOCK_CONFIG.format(
            root=str(course), db=f"sqlite:///{tmp / 'gradebook.db'}"))
        nbg_env = {k: v for k, v in env.items() if not k.startswith("ROTATIONS_")}
        nbgrader = [sys.executable, "-m", "nbgrader"]
        release = run(nbgrader + ["generate_assignment", PILOT, "--force"], cwd=course,
                      env=nbg_env)
        serial = 0.0
        for folder in sorted(subs.iterdir()):
            serial += run(nbgrader + ["autograde", PILOT, f"--student={folder.name}", "--force"],
                          cwd=course, env=nbg_env)
        run(nbgrader + ["export", f"--to={tmp / 'nbgrader.csv'}"], cwd=course, env=nbg_env)
        nb_scores = read_scores(tmp / "nbgrader.csv")
        baseline = release + serial
        print(f"nbgrader generate_assignment + {args.students} x autograde --student: "
              f"{baseline:7.1f} s ({release:.1f} s + {serial:.1f} s, "
              f"{serial / args.students:.2f} s per student)")
        print(f"ratio autograder / nbgrader serial: {ours / baseline:.2f} "
              f"(goal <= 0.2: {'met' if ours <= 0.2 * baseline else 'NOT met'})")

        if args.single:
            single = run(nbgrader + ["autograde", PILOT, "--force"], cwd=course, env=nbg_env)
            print(f"nbgrader autograde (one command, all students): {single:7.1f} s; "
                  f"ratio {ours / (release + single):.2f}")

        floor = floor_per_notebook()
        print(f"floor: kernel start + `{FLOOR_IMPORTS}`: {floor:.2f} s per notebook; "
              f"x {args.students} / {args.jobs} jobs = {floor * args.students / args.jobs:.1f} s")
        from autograder.grading.sandbox import benchmark_start

        start = benchmark_start(5)
        print("sandbox: " + ", ".join(f"{k} {v:.3f} s" for k, v in start.items())
              + " (per kernel; the difference is the sandbox's cost per notebook)")

        disagree = {s: (our_scores.get(s), nb_scores.get(s)) for s in nb_scores
                    if our_scores.get(s) != nb_scores.get(s)}
        if disagree or set(our_scores) != set(nb_scores):
            print(f"scores differ (autograder, stock nbgrader): {disagree}")
        else:
            print(f"both graders agree on all {len(nb_scores)} scores "
                  f"(mean {statistics.fmean(nb_scores.values()):.2f})")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
