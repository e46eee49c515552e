"""The class gradebook on a real PostgreSQL server, written by two graders at once.

The fixture initdb's a cluster in a temporary folder, starts it on a free 127.0.0.1 port and
stops it at the end (as the user ``nobody`` when the tests run as root: postgres refuses to
run as root).  The binaries come from Debian's ``postgresql`` package (``initdb``, ``pg_ctl``
on PATH or in ``/usr/lib/postgresql/<version>/bin``); the driver is psycopg2.  Without them the
tests are skipped with the install hint; with ``CI`` set they fail instead.
"""

from __future__ import annotations

import glob
import os
import shutil
import socket
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import pytest

import tests.autograder.synthetic_results as synth
from autograder.grading.gradebook import ClassGradebook

pytestmark = pytest.mark.slow
ASSIGNMENT = synth.ASSIGNMENT
HINT = (
    "install Debian's PostgreSQL server and the Python driver: "
    "sudo apt-get install postgresql, and pip install psycopg2-binary (pinned in "
    "constraints.txt); .ci/run installs the server"
)


def unavailable(why: str) -> None:
    message = f"the PostgreSQL tests cannot run: {why}. To run them, {HINT}"
    if os.environ.get("CI"):
        pytest.fail(f"{message} (CI is set, so this is a failure, not a skip)", pytrace=False)
    pytest.skip(message)


def pg_bin(name: str) -> str | None:
    found = shutil.which(name)
    if found:
        return found
    candidates = sorted(
        glob.glob(f"/usr/lib/postgresql/*/bin/{name}"),
        key=lambda p: int(Path(p).parts[-3]) if Path(p).parts[-3].isdigit() else 0,
    )
    return candidates[-1] if candidates else None


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture(scope="module")
def postgres_url():
    try:
        import psycopg2
    except ImportError:
        unavailable("the Python driver psycopg2 is not installed")
    initdb, pg_ctl = pg_bin("initdb"), pg_bin("pg_ctl")
    if not (initdb and pg_ctl):
        unavailable("initdb / pg_ctl not found on PATH nor in /usr/lib/postgresql/*/bin")
    base = Path(tempfile.mkdtemp(prefix="rotations-pg-"))
    prefix: list[str] = []
    if os.geteuid() == 0:  # postgres refuses root: run it as nobody, who owns the folder
        runuser = shutil.which("runuser")
        if runuser is None:
            unavailable("running as root and runuser is missing")
        prefix = [runuser, "-u", "nobody", "--"]
        shutil.chown(base, "nobody")
    data, log = base / "data", base / "server.log"
    try:
        subprocess.run(
            [
                *prefix,
                initdb,
                "-D",
                str(data),
                "-U",
                "postgres",
                "--auth=trust",
                "-E",
                "UTF8",
                "--no-sync",
            ],
            check=True,
            capture_output=True,
            timeout=120,
        )
    except (subprocess.CalledProcessError, subprocess.TimeoutExpired) as exc:
        shutil.rmtree(base, ignore_errors=True)
        pytest.fail(f"initdb failed: {exc}\n{(exc.stderr or b'').decode(errors='replace')}")
    for attempt in range(3):  # a port taken between free_port() and the bind: another port
        port = free_port()
        options = f"-p {port} -k {base} -c listen_addresses=127.0.0.1 -c fsync=off"
        proc = subprocess.run(
            [
                *prefix,
                pg_ctl,
                "-D",
                str(data),
                "-l",
                str(log),
                "-o",
                options,
                "-w",
                "-t",
                "120",
                "start",
            ],
            capture_output=True,
            timeout=180,
        )
        if proc.returncode == 0:
            break
        server = log.read_text(errors="replace")[-3000:] if log.exists() else ""
        # a server still starting when pg_ctl gave up: stop it before the next try
        subprocess.run(
            [*prefix, pg_ctl, "-D", str(data), "-m", "immediate", "-w", "stop"],
            capture_output=True,
            timeout=120,
        )
        if attempt == 2:
            shutil.rmtree(base, ignore_errors=True)
            pytest.fail(
                f"PostgreSQL would not start (pg_ctl status {proc.returncode}):\n"
                f"{proc.stderr.decode(errors='replace')}\n{server}"
            )
    try:
        import psycopg2

        con = psycopg2.connect(host="127.0.0.1", port=port, user="postgres", dbname="postgres")
        con.autocommit = True
        con.cursor().execute("CREATE DATABASE rotations")
        con.close()
        yield f"postgresql+psycopg2://postgres@127.0.0.1:{port}/rotations"
    finally:
        subprocess.run(
            [*prefix, pg_ctl, "-D", str(data), "-m", "fast", "-w", "stop"],
            capture_output=True,
            timeout=120,
        )
        shutil.rmtree(base, ignore_errors=True)


def worker(course: Path, db: str, key: str, students: list[str]):
    env = dict(os.environ, PYTHONPATH=str(synth.ROOT))
    return subprocess.Popen(
        [sys.executable, str(synth.__file__), str(course), db, key, *students],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=env,
    )


def test_two_graders_at_once_lose_nothing_and_duplicate_nothing(postgres_url, tmp_path):
    from nbgrader.api import Gradebook

    first = [f"a{i:02d}" for i in range(25)] + ["both"]
    second = ["both"] + [f"b{i:02d}" for i in range(25)]
    # both start on an empty database: schema, assignment and students race too
    start = time.perf_counter()
    procs = [
        worker(tmp_path / "one", postgres_url, "grader-1", first),
        worker(tmp_path / "two", postgres_url, "grader-2", second),
    ]
    outs = [p.communicate(timeout=300) for p in procs]
    seconds = time.perf_counter() - start
    for p, (out, err) in zip(procs, outs, strict=True):
        assert p.returncode == 0, err[-3000:]
        assert out.rstrip().endswith("finished")
    times = sorted(
        float(line.split()[2])
        for out, _ in outs
        for line in out.splitlines()
        if line.startswith("recorded ")
    )
    print(
        f"PostgreSQL, two graders: {len(times)} records in {seconds:.1f} s, median "
        f"{times[len(times) // 2]:.4f} s, max {times[-1]:.4f} s per student"
    )
    everyone = sorted(set(first) | set(second))
    book = ClassGradebook(tmp_path / "one", postgres_url)
    with Gradebook(postgres_url, book.course_id) as gb:
        assert [a.name for a in gb.assignments] == [ASSIGNMENT]
        assert len(gb.find_assignment(ASSIGNMENT).notebooks) == 1
        subs = sorted(s.student.id for s in gb.assignment_submissions(ASSIGNMENT))
        assert subs == everyone  # nothing lost, nobody twice
        assert sorted(s.id for s in gb.students) == everyone
        cells = len(gb.find_assignment(ASSIGNMENT).notebooks[0].grade_cells)
        for sub in gb.assignment_submissions(ASSIGNMENT):
            assert len(sub.notebooks) == 1 and len(sub.notebooks[0].grades) == cells
            assert sub.score == 10.0
    whole = sorted(
        h["student_id"] for h in book.history(assignment=ASSIGNMENT) if h["grade_id"] == ""
    )
    assert whole == sorted(first + second)  # "both" once per grader, in the history
    results = book.results(ASSIGNMENT)
    assert sorted(r["student_id"] for r in results) == everyone
    book.close()


def test_a_regrade_on_postgres_keeps_the_manual_grade(postgres_url, tmp_path):
    from nbgrader.api import Gradebook

    c = synth.corpus()
    book = ClassGradebook(tmp_path, postgres_url)
    book.record_assignment(ASSIGNMENT, synth.SOURCE_FOLDER)
    run = book.begin_run(ASSIGNMENT, "regrade-pg")
    book.record_student(run, [synth.result(c, "pg-ada", 1.0)])
    book.finish_run(run)
    with Gradebook(postgres_url, book.course_id) as gb:
        gb.find_grade("explain-third-row", ASSIGNMENT, ASSIGNMENT, "pg-ada").manual_score = 1.0
        gb.db.commit()
    run = book.begin_run(ASSIGNMENT, "regrade-pg")
    book.record_student(run, [synth.result(c, "pg-ada", {"test-rot-x": 1.0})])
    with Gradebook(postgres_url, book.course_id) as gb:
        grade = gb.find_grade("explain-third-row", ASSIGNMENT, ASSIGNMENT, "pg-ada")
        assert grade.manual_score == 1.0
        assert gb.find_submission(ASSIGNMENT, "pg-ada").score == 2.0
    old = [h["auto_score"] for h in book.history("pg-ada") if h["grade_id"] == "test-rot-z"]
    assert old == [2.0, 0.0]
    book.close()
