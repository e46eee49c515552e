"""Grading benchmark: ``python -m autograder grade --jobs 2`` (sandboxed) against nbgrader's
stock autograde, and a learner's ``python -m autograder check``.

A class of submissions of assignment 00 (default 40: model answers, untouched stubs,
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
and the sandbox's own cost per kernel start (:func:`sandbox_start_cost`).
Goal: (1) takes at most 0.2 of (2).  The scores of both are compared and every difference is
printed (stock nbgrader scores a test cell 0 when anything in it writes to stderr).

3. ``python -m autograder check`` of a solved copy of assignment 00, as a learner runs it after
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
sys.path.insert(0, str(REPO))
from tests.autograder.graded_class import ASSIGNMENT, NB, corpus  # noqa: E402
from tests.autograder.grading_corpus import write  # noqa: E402

FLOOR_IMPORTS = "import numpy, sympy, autograder.checks, rotations, rotations.symbolic"


def build_class(n: int, subs: Path) -> None:
    """``n`` students: 3 in 5 hand in the model answer, 1 in 5 the stub, 1 in 5 transposed."""
    corpus_00 = corpus()
    kinds = [
        corpus_00.solved(),
        corpus_00.solved(),
        corpus_00.solved(),
        corpus_00.stub(),
        corpus_00.transposed(),
    ]
    for i in range(n):
        write(kinds[i % len(kinds)], subs / f"student{i:03d}", NB)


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


class CpuMeter:
    """CPU seconds of a command and of every process it starts, the sandboxed kernel included.

    The kernel is not a child the command waits for (its sandbox is killed), so
    ``RUSAGE_CHILDREN`` misses it; a cgroup v1 ``cpuacct`` group of our own counts it (as root,
    where one can be made), else ``RUSAGE_CHILDREN`` is all there is and says so."""

    ROOT = Path("/sys/fs/cgroup/cpuacct")

    def __init__(self):
        self.group = self.ROOT / f"bench-grading-{os.getpid()}"
        try:
            self.group.mkdir()
        except OSError:
            self.group = None
        self.what = (
            "grader + kernel, cpuacct cgroup"
            if self.group
            else "the command only: no cpuacct cgroup here, the kernel is not counted"
        )

    def run(self, cmd: list[str], **kw) -> tuple[subprocess.CompletedProcess, float, float]:
        """(process, wall seconds, CPU seconds) of ``cmd``."""
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        if self.group:
            (self.group / "cpuacct.usage").write_text("0")
            procs = self.group / "cgroup.procs"
            kw["preexec_fn"] = lambda: procs.write_text(str(os.getpid()))
        start = time.perf_counter()
        proc = subprocess.run(cmd, capture_output=True, text=True, **kw)
        wall = time.perf_counter() - start
        if self.group:
            return proc, wall, int((self.group / "cpuacct.usage").read_text()) / 1e9
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        return proc, wall, ((after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime))

    def close(self) -> None:
        if self.group:
            self.group.rmdir()


def timed_check(notebook: Path, env: dict, meter: CpuMeter) -> tuple[float, float]:
    """(wall seconds, CPU seconds of the command and its kernel) of one ``check``."""
    proc, wall, cpu = meter.run(
        [sys.executable, "-m", "autograder", "check", str(notebook)], env=env, cwd=REPO
    )
    if "Score: 10 / 10" not in proc.stdout:
        raise SystemExit(
            f"check of the model answer did not score 10 / 10:\n{proc.stdout}{proc.stderr[-2000:]}"
        )
    return wall, cpu


def check_latency(tmp: Path, env: dict, n: int) -> dict[str, float]:
    """The learner's wait for ``check`` on a solved notebook: first and repeated checks."""
    folder = tmp / "learner" / ASSIGNMENT
    write(corpus().solved(), folder, NB)
    env = {**env, "ROTATIONS_CACHE_DIR": str(tmp / "plan-cache")}
    meter = CpuMeter()
    try:
        first, first_cpu = timed_check(folder / NB, env, meter)
        runs, loads = [], []
        for _ in range(n):
            runs.append(timed_check(folder / NB, env, meter))
            loads.append(os.getloadavg()[0])
    finally:
        meter.close()
    result = {
        "first": first,
        "first_cpu": first_cpu,
        "median": statistics.median(w for w, _ in runs),
        "median_cpu": statistics.median(c for _, c in runs),
    }
    print(
        f"python -m autograder check (solved {ASSIGNMENT}): first {first:.2f} s wall "
        f"({first_cpu:.2f} s CPU), then median of {n}: {result['median']:.2f} s wall, "
        f"{result['median_cpu']:.2f} s CPU ({meter.what}); load average "
        f"{min(loads):.2f}-{max(loads):.2f} (goal <= 2 s on a quiet machine)"
    )
    return result


def _start_bare(scratch: Path):
    """A kernel as jupyter_client (and nbclient, nbgrader) start one by default: tcp, the
    grader's environment, IPython's files in ~/.ipython."""
    from jupyter_client import KernelManager

    km = KernelManager()
    km.start_kernel(cwd=str(scratch))
    kc = km.blocking_client()
    kc.start_channels()
    kc.wait_for_ready(timeout=60)
    return km, kc


def _stop_bare(km, kc) -> None:
    kc.stop_channels()
    km.shutdown_kernel(now=True)


def sandbox_start_cost(n: int = 5) -> dict[str, float]:
    """Median seconds to start a ready kernel and to stop it, over ``n`` rounds: sandboxed
    (``start_kernel``), unsandboxed (``start_kernel(sandbox=False)``: same environment and
    limits) and bare (jupyter_client's default kernel, what grading used before); the order
    is rotated every round.  Prints them and the sandbox's cost per kernel, start + stop."""
    from autograder.grading.sandbox import (
        Limits,
        SandboxUnavailable,
        sandbox_available,
        start_kernel,
        stop_kernel,
    )

    problem = sandbox_available()
    if problem:
        raise SandboxUnavailable(problem)
    kinds = ("sandboxed", "unsandboxed", "bare")
    starts: dict[str, list[float]] = {k: [] for k in kinds}
    stops: dict[str, list[float]] = {k: [] for k in kinds}
    with tempfile.TemporaryDirectory(prefix="sandbox-bench-") as tmp:
        for i in range(n):
            for kind in kinds[i % 3 :] + kinds[: i % 3]:
                scratch = Path(tmp) / f"{kind}{i}"
                scratch.mkdir()
                t0 = time.perf_counter()
                if kind == "bare":
                    km, kc = _start_bare(scratch)
                else:
                    km, kc = start_kernel(scratch, Limits(), sandbox=kind == "sandboxed")
                t1 = time.perf_counter()
                if kind == "bare":
                    _stop_bare(km, kc)
                else:
                    stop_kernel(km)
                starts[kind].append(t1 - t0)
                stops[kind].append(time.perf_counter() - t1)
    result = {}
    for kind in kinds:
        result[f"{kind}_start"] = statistics.median(starts[kind])
        result[f"{kind}_stop"] = statistics.median(stops[kind])
    total = {k: result[f"{k}_start"] + result[f"{k}_stop"] for k in kinds}
    result["sandbox_cost"] = total["sandboxed"] - total["bare"]
    result["sandbox_cost_vs_unsandboxed"] = total["sandboxed"] - total["unsandboxed"]
    print(
        f"kernel start until ready / stop, median of {n}: "
        + "; ".join(
            f"{k} {result[k + '_start']:.3f} s / {result[k + '_stop']:.3f} s" for k in kinds
        )
        + f".  The sandbox costs {result['sandbox_cost']:+.3f} s per kernel against a bare "
        f"kernel, {result['sandbox_cost_vs_unsandboxed']:+.3f} s against --no-sandbox"
    )
    return result


def read_scores(path: Path, key: str = "student_id") -> dict[str, float]:
    with open(path, newline="") as fh:
        return {r[key]: float(r["score"]) for r in csv.DictReader(fh)}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--students", type=int, default=40)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument(
        "--single",
        action="store_true",
        help="also time one `nbgrader autograde` command for the whole class",
    )
    ap.add_argument("--checks", type=int, default=5, help="repeated `check` runs to time")
    ap.add_argument("--check-only", action="store_true", help="only time `check`")
    args = ap.parse_args()
    bindir = os.path.dirname(sys.executable)
    env = {**os.environ, "PATH": bindir + os.pathsep + os.environ.get("PATH", "")}
    print(
        f"{args.students} submissions of {ASSIGNMENT}; {os.cpu_count()} cores; "
        f"load average {os.getloadavg()[0]:.2f}"
    )

    with tempfile.TemporaryDirectory(prefix="bench-grading-") as tmp:
        tmp = Path(tmp)
        check_latency(tmp, env, args.checks)
        if args.check_only:
            return 0
        subs = tmp / "submissions"
        build_class(args.students, subs)

        # 1. the course's grader
        ours = run(
            [
                sys.executable,
                "-m",
                "autograder",
                "grade",
                ASSIGNMENT,
                str(subs),
                "--out",
                str(tmp / "out"),
                "--jobs",
                str(args.jobs),
                "--no-progress",
            ],
            cwd=REPO,
            env=env,
        )
        our_scores = read_scores(tmp / "out" / "grades.csv")
        print(
            f"python -m autograder grade --jobs {args.jobs}: {ours:7.1f} s "
            f"({ours / args.students:.2f} s per student, feedback and reports included)"
        )

        # 2. stock nbgrader, serial, from a folder holding only its own nbgrader_config.py
        course = tmp / "course"
        shutil.copytree(REPO / "solutions" / ASSIGNMENT, course / "solutions" / ASSIGNMENT)
        for folder in sorted(subs.iterdir()):
            shutil.copytree(folder, course / "submitted" / folder.name / ASSIGNMENT)
        (course / "nbgrader_config.py").write_text(
            STOCK_CONFIG.format(root=str(course), db=f"sqlite:///{tmp / 'gradebook.db'}")
        )
        nbg_env = {k: v for k, v in env.items() if not k.startswith("ROTATIONS_")}
        nbgrader = [sys.executable, "-m", "nbgrader"]
        release = run(
            nbgrader + ["generate_assignment", ASSIGNMENT, "--force"], cwd=course, env=nbg_env
        )
        serial = 0.0
        for folder in sorted(subs.iterdir()):
            serial += run(
                nbgrader + ["autograde", ASSIGNMENT, f"--student={folder.name}", "--force"],
                cwd=course,
                env=nbg_env,
            )
        run(nbgrader + ["export", f"--to={tmp / 'nbgrader.csv'}"], cwd=course, env=nbg_env)
        nb_scores = read_scores(tmp / "nbgrader.csv")
        baseline = release + serial
        print(
            f"nbgrader generate_assignment + {args.students} x autograde --student: "
            f"{baseline:7.1f} s ({release:.1f} s + {serial:.1f} s, "
            f"{serial / args.students:.2f} s per student)"
        )
        print(
            f"ratio autograder / nbgrader serial: {ours / baseline:.2f} "
            f"(goal <= 0.2: {'met' if ours <= 0.2 * baseline else 'NOT met'})"
        )

        if args.single:
            single = run(nbgrader + ["autograde", ASSIGNMENT, "--force"], cwd=course, env=nbg_env)
            print(
                f"nbgrader autograde (one command, all students): {single:7.1f} s; "
                f"ratio {ours / (release + single):.2f}"
            )

        floor = floor_per_notebook()
        print(
            f"floor: kernel start + `{FLOOR_IMPORTS}`: {floor:.2f} s per notebook; "
            f"x {args.students} / {args.jobs} jobs = {floor * args.students / args.jobs:.1f} s"
        )
        start = sandbox_start_cost(5)
        print(
            "sandbox: "
            + ", ".join(f"{k} {v:.3f} s" for k, v in start.items())
            + " (per kernel; the difference is the sandbox's cost per notebook)"
        )

        disagree = {
            s: (our_scores.get(s), nb_scores.get(s))
            for s in nb_scores
            if our_scores.get(s) != nb_scores.get(s)
        }
        if disagree or set(our_scores) != set(nb_scores):
            print(f"scores differ (autograder, stock nbgrader): {disagree}")
        else:
            print(
                f"both graders agree on all {len(nb_scores)} scores "
                f"(mean {statistics.fmean(nb_scores.values()):.2f})"
            )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
