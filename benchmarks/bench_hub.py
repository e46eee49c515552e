"""Classroom hub benchmark: ten students submit within the same minute, the instructor grades
them in one press, and the hub keeps answering.

As root (it makes Linux accounts, like ``make hub``): a class of N students (default 10) on a
fresh hub (classroom/hub.py; accounts and state removed afterwards). The instructor generates
and releases 00-rotation-matrices; every student fetches it and saves an answer (model answers,
transposed rotations and untouched stubs, in turn); all submit at once, through the exchange
(``nbgrader submit`` as each user, in parallel). Then the instructor collects and autogrades
the whole class with one command (``nbgrader autograde 00-rotation-matrices``: what formgrader's
buttons run, for everyone), while a probe requests the hub's login page every 0.2 s.

Printed: how many submissions were made, collected and graded (each once), the seconds from a
student's submit to their graded notebook (median, max), the autograde wall time per student,
and the hub's response time idle and while grading (median, 95th percentile, and their ratio).

    .venv/bin/python benchmarks/bench_hub.py [--students 10]
"""

from __future__ import annotations

import argparse
import datetime
import os
import pwd
import secrets
import statistics
import sys
import tempfile
import threading
import time
import urllib.request
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))
sys.path.insert(0, str(REPO / "tests" / "autograder"))
from grading_corpus import Corpus  # noqa: E402

from classroom.hub import Classroom, free_ports, what_is_missing  # noqa: E402

A = "00-rotation-matrices"


def probe(url: str, stop: threading.Event, out: list[float]) -> None:
    while not stop.is_set():
        t = time.perf_counter()
        try:
            with urllib.request.urlopen(url, timeout=30) as r:
                r.read()
            out.append(time.perf_counter() - t)
        except OSError:
            out.append(float("inf"))
        stop.wait(0.2)


def p95(xs: list[float]) -> float:
    xs = sorted(xs)
    return xs[min(len(xs) - 1, int(0.95 * len(xs)))]


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--students", type=int, default=10)
    args = ap.parse_args()
    missing = what_is_missing()
    if missing:
        print(f"cannot run: {missing}")
        return 2
    tag = secrets.token_hex(2)
    state = Path(tempfile.mkdtemp(prefix="rotation-hub-bench-", dir="/tmp"))
    os.chmod(state, 0o755)
    students = [f"s{i:02d}{tag}" for i in range(args.students)]
    room = Classroom(
        state=state,
        instructor=f"teach{tag}",
        students=students,
        port=free_ports(),
        venv=os.environ.get("ROTATIONS_HUB_VENV", "/var/cache/rotation-course-hub/venv"),
    )
    hub = None
    try:
        room.setup(log=lambda m: print(f"[setup] {m}"))
        hub = room.start(state / "hub.log")
        login = f"{room.url}/hub/login"
        for _ in range(300):
            try:
                urllib.request.urlopen(login, timeout=2).read()
                break
            except OSError:
                time.sleep(0.3)

        def sh(user, *cmd):
            p = room.as_user(user, list(cmd), timeout=3600)
            if p.returncode != 0:
                raise RuntimeError(f"{user}: {' '.join(cmd)}\n{p.stdout}{p.stderr}")
            return p

        sh(room.instructor, "nbgrader", "generate_assignment", A, "--force")
        sh(room.instructor, "nbgrader", "release_assignment", A, "--force")
        corpus = Corpus(
            REPO / "solutions" / A / f"{A}.ipynb", REPO / "exercises" / A / f"{A}.ipynb"
        )
        kinds = [corpus.solved(), corpus.transposed(), corpus.stub()]
        import nbformat

        with ThreadPoolExecutor(4) as pool:
            list(pool.map(lambda s: sh(s, "nbgrader", "fetch_assignment", A), students))
        for i, s in enumerate(students):
            path = Path(pwd.getpwnam(s).pw_dir) / A / f"{A}.ipynb"
            nbformat.write(kinds[i % len(kinds)], path)
            os.chown(path, pwd.getpwnam(s).pw_uid, pwd.getpwnam(s).pw_gid)

        submitted: dict[str, float] = {}

        def submit(s):
            sh(s, "nbgrader", "submit", A)
            submitted[s] = time.time()

        t0 = time.time()
        with ThreadPoolExecutor(len(students)) as pool:
            list(pool.map(submit, students))
        spread = max(submitted.values()) - t0

        idle: list[float] = []
        stop = threading.Event()
        th = threading.Thread(target=probe, args=(login, stop, idle))
        th.start()
        time.sleep(10)
        stop.set()
        th.join()

        busy: list[float] = []
        stop = threading.Event()
        th = threading.Thread(target=probe, args=(login, stop, busy))
        th.start()
        g0 = time.time()
        sh(room.instructor, "nbgrader", "collect", A, "--update")
        sh(room.instructor, "nbgrader", "autograde", A)
        graded_wall = time.time() - g0
        stop.set()
        th.join()

        root = room.course_root
        code = (
            "import json; from nbgrader.api import Gradebook\n"
            f"gb = Gradebook('sqlite:///{root}/gradebook.db', {room.course_id!r})\n"
            f"subs = gb.assignment_submissions({A!r})\n"
            "print(json.dumps([[s.student.id, s.score] for s in subs])); gb.close()"
        )
        import json

        rows = json.loads(sh(room.instructor, "python", "-c", code).stdout)
        graded = {s: score for s, score in rows}
        notebooks = {s: root / "autograded" / s / A / f"{A}.ipynb" for s in students}
        lag = [
            notebooks[s].stat().st_mtime - submitted[s] for s in students if notebooks[s].exists()
        ]
        print(
            f"\n{len(students)} students, submitted within {spread:.1f} s "
            f"({datetime.datetime.now():%Y-%m-%d %H:%M}, {os.cpu_count()} cores)"
        )
        print(
            f"collected and graded: {len(graded)} of {len(students)} "
            f"(gradebook rows {len(rows)}, each student once: {len(rows) == len(set(graded))}),"
            f" lost: {len(set(students) - set(graded))}"
        )
        print(f"scores: {sorted(graded.values())}")
        print(
            f"one press (collect + autograde of the class): {graded_wall:.1f} s, "
            f"{graded_wall / len(students):.2f} s per student"
        )
        print(f"submit -> graded: median {statistics.median(lag):.1f} s, max {max(lag):.1f} s")
        print(
            f"hub login page: idle median {1000 * statistics.median(idle):.0f} ms, "
            f"p95 {1000 * p95(idle):.0f} ms ({len(idle)} requests); while grading median "
            f"{1000 * statistics.median(busy):.0f} ms, p95 {1000 * p95(busy):.0f} ms "
            f"({len(busy)} requests, {sum(x == float('inf') for x in busy)} failed); "
            f"ratio of medians {statistics.median(busy) / statistics.median(idle):.2f}"
        )
    finally:
        room.teardown(hub)
    return 0


if __name__ == "__main__":
    sys.exit(main())
