"""Isolation on the classroom hub, each check tried as that Linux user (``runuser``).

One assignment (01-fixed-angles) goes through nbgrader's exchange on the command line, as the
hub's servers run it (the same venv, configuration and environment): the instructor generates
and releases it; ada submits three times (the stub, a wrong answer, then the model answer after
the deadline); bo submits a typical mistake on time and then tries to pass work off as ada's;
cy hands in by hand a submission that claims a time before the deadline. Then the instructor
collects and autogrades, and each student's reach is tried.

nbgrader's exchange hides a submission and its feedback by names no other student can list
(``inbound/`` and ``feedback/`` have no read bit for them) and by a secret only the submitter
and the instructor can read; the checks below try both: the listing, and the secret at its exact
path (the test knows it; a student does not).
"""

from __future__ import annotations

import datetime
import os
import pwd
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import nbformat
import pytest

from tests.autograder.assignment_mistakes import MISTAKES
from tests.autograder.grading_corpus import Corpus

pytestmark = pytest.mark.slow
REPO = Path(__file__).resolve().parents[2]
A = "01-fixed-angles"

PROBE = """
import os, sys
p = sys.argv[1]
try:
    if os.path.isdir(p):
        os.listdir(p)
    else:
        open(p, "rb").read(1)
    print("READ")
except PermissionError:
    print("EACCES")
except FileNotFoundError:
    print("ENOENT")
"""


def sh(room, user, *cmd, ok=True):
    proc = room.as_user(user, list(map(str, cmd)), timeout=900)
    if ok:
        assert proc.returncode == 0, (
            f"{user}: {' '.join(map(str, cmd))}\n{proc.stdout}{proc.stderr}"
        )
    return proc


def reach(room, user, path) -> str:
    """What ``user`` gets trying to read ``path`` (a file) or list it (a folder)."""
    return sh(room, user, "python", "-c", PROBE, path).stdout.strip()


def put_notebook(room, user, nb) -> None:
    """Write ``nb`` over the student's fetched copy, as the student would by saving."""
    path = Path(pwd.getpwnam(user).pw_dir) / A / f"{A}.ipynb"
    nbformat.write(nb, path)
    pw = pwd.getpwnam(user)
    os.chown(path, pw.pw_uid, pw.pw_gid)


def gradebook(room):
    """The instructor's gradebook, read as the instructor: {student: (score, late seconds)}."""
    code = (
        "import json; from nbgrader.api import Gradebook\n"
        f"gb = Gradebook('sqlite:///{room.course_root}/gradebook.db', {room.course_id!r})\n"
        "out = {s.student.id: (s.score, s.total_seconds_late) for s in "
        f"gb.assignment_submissions({A!r})}}\n"
        "print(json.dumps(out)); gb.close()"
    )
    import json

    return json.loads(sh(room, room.instructor, "python", "-c", code).stdout)


@pytest.fixture(scope="module")
def handed_in(room):
    """The whole story above, up to autograde; returns the names of the students."""
    ada, bo, cy = room.students
    t = room.instructor
    corpus = Corpus(REPO / "solutions" / A / f"{A}.ipynb", REPO / "exercises" / A / f"{A}.ipynb")
    replace, _ = MISTAKES[A]["moving-order"]
    sh(room, t, "nbgrader", "generate_assignment", A, "--force")
    sh(room, t, "nbgrader", "release_assignment", A, "--force")
    with ThreadPoolExecutor(3) as pool:
        list(pool.map(lambda s: sh(room, s, "nbgrader", "fetch_assignment", A), (ada, bo, cy)))
    put_notebook(room, ada, corpus.stub())
    sh(room, ada, "nbgrader", "submit", A)
    put_notebook(room, ada, corpus.solved(replace))
    sh(room, ada, "nbgrader", "submit", A)
    put_notebook(room, bo, corpus.solved(replace))
    sh(room, bo, "nbgrader", "submit", A)
    # the deadline (a whole second, after bo's submission) passes
    due = datetime.datetime.now(datetime.UTC) + datetime.timedelta(seconds=1)
    sh(room, t, "nbgrader", "db", "assignment", "add", A, f"--duedate={due:%Y-%m-%d %H:%M:%S} UTC")
    time.sleep(max(0.0, (due - datetime.datetime.now(datetime.UTC)).total_seconds()))
    put_notebook(room, ada, corpus.solved())
    sh(room, ada, "nbgrader", "submit", A)
    # bo, as ada: through nbgrader (refused), then by hand in inbound/ (ignored at collect)
    refused = sh(room, bo, "nbgrader", "submit", A, f"--student={ada}", ok=False)
    forged = f"{ada}+{A}+2999-01-01 00:00:00.000000 UTC+forged"
    sh(
        room,
        bo,
        "python",
        "-c",
        _HAND_IN,
        room.exchange / room.course_id / "inbound",
        forged,
        Path(pwd.getpwnam(bo).pw_dir) / A,
    )
    # cy, after the deadline, claims a time before it
    put_notebook(room, cy, corpus.solved())
    sh(
        room,
        cy,
        "python",
        "-c",
        _HAND_IN,
        room.exchange / room.course_id / "inbound",
        f"{cy}+{A}+2000-01-01 00:00:00.000000 UTC+early",
        Path(pwd.getpwnam(cy).pw_dir) / A,
    )
    collect = sh(room, t, "nbgrader", "collect", A, "--update")
    sh(room, t, "nbgrader", "autograde", A, "--force")
    sh(room, t, "nbgrader", "generate_feedback", A, "--force")
    sh(room, t, "nbgrader", "release_feedback", A)
    sh(room, ada, "nbgrader", "fetch_feedback", A)
    return dict(refused=refused, collect=collect, forged=forged, full=sum(corpus.points().values()))


#: A submission made by hand: inbound/NAME/ with the student's notebook and a timestamp.txt
#: (written into the student's folder first, so that it is copied in with the instructor's
#: group as nbgrader's own files are).
_HAND_IN = """
import os, shutil, sys
inbound, name, src = sys.argv[1:]
open(os.path.join(src, "timestamp.txt"), "w").write(name.split("+")[2])
open(os.path.join(src, "submission_secret.txt"), "w").write(os.urandom(32).hex())
shutil.copytree(src, os.path.join(inbound, name))
"""


def test_a_student_cannot_submit_as_someone_else(room, handed_in):
    ada, bo, _ = room.students
    assert handed_in["refused"].returncode != 0
    assert f"can submit only as yourself, not as {ada!r}" in (
        handed_in["refused"].stdout + handed_in["refused"].stderr
    )
    log = handed_in["collect"].stdout + handed_in["collect"].stderr
    assert (
        f"Not collected: {handed_in['forged']} names student {ada!r} but was made by {bo!r}" in log
    ), log
    # what was collected as ada's is ada's own last notebook (the model answer), not bo's
    collected = room.course_root / "submitted" / ada / A / f"{A}.ipynb"
    text = sh(room, room.instructor, "cat", collected).stdout
    assert "return rot_x(gamma) @ rot_y(beta) @ rot_z(alpha)" not in text  # bo's mistake


def test_three_submissions_are_graded_once_on_the_last_and_late_is_flagged(room, handed_in):
    ada, bo, cy = room.students
    book = gradebook(room)
    assert set(book) == {ada, bo, cy}  # one submission each: ada's three are one
    auto_full = handed_in["full"]
    assert book[ada][0] == auto_full, book  # her last, the model answer
    assert book[ada][1] > 0, "ada's last submission came after the deadline"
    assert book[bo][1] == 0 and book[bo][0] < auto_full, book
    assert book[cy][1] > 0, "cy's submission claims 2000-01-01 but was made after the deadline"
    # graded by the course's judge, with the kernel in its sandbox
    graded = sh(
        room, room.instructor, "cat", room.course_root / "autograded" / ada / A / f"{A}.ipynb"
    ).stdout
    assert "graded by the course's judge, the kernel in the bubblewrap sandbox" in graded


def test_a_student_cannot_reach_another_students_work_or_the_instructors(room, handed_in):
    ada, bo, cy = room.students
    course = room.exchange / room.course_id
    ada_home = Path(pwd.getpwnam(ada).pw_dir)
    [ada_entry] = [
        p
        for p in (course / "inbound").iterdir()
        if p.name.startswith(f"{ada}+")
        and "forged" not in p.name
        and p.stat().st_ctime
        == max(
            q.stat().st_ctime
            for q in (course / "inbound").glob(f"{ada}+*")
            if "forged" not in q.name
        )
    ]
    places = {
        "the exchange's inbound folder": course / "inbound",
        "the exchange's feedback folder": course / "feedback",
        "ada's submission in the exchange": ada_entry / f"{A}.ipynb",
        "ada's submission secret in the exchange": ada_entry / "submission_secret.txt",
        "ada's home": ada_home,
        "ada's notebook in her home": ada_home / A / f"{A}.ipynb",
        "ada's feedback in her home": ada_home / A / "feedback",
        "the instructor's course": room.course_root,
        "the gradebook": room.course_root / "gradebook.db",
        "the solutions": room.course_root / "solutions" / A / f"{A}.ipynb",
        "the seed": room.seed_file,
        "the collected submissions": room.course_root / "submitted",
        "the feedback before release": room.course_root / "feedback",
    }
    for what, path in places.items():
        assert path.exists(), f"{what}: {path} should exist for this check to mean anything"
        assert reach(room, bo, path) == "EACCES", f"bo can read {what} ({path})"
    # and what is theirs they do reach
    assert reach(room, ada, ada_entry / f"{A}.ipynb") == "READ"
    assert reach(room, room.instructor, ada_entry / f"{A}.ipynb") == "READ"
    assert reach(room, bo, course / "outbound" / A / f"{A}.ipynb") == "READ"
    [feedback] = (ada_home / A / "feedback").rglob("*.html")
    assert reach(room, ada, feedback) == "READ" and reach(room, bo, feedback) == "EACCES"


def test_the_seed_is_the_instructors_alone(room, handed_in):
    ada, bo, _ = room.students
    seed = room.seed_file.read_text().strip()
    env = sh(room, bo, "env").stdout
    assert seed not in env and "ROTATIONS_HIDDEN_SEED" not in env
    # feedback a student fetched does not quote it
    feedback = list((Path(pwd.getpwnam(ada).pw_dir) / A / "feedback").rglob("*.html"))
    assert feedback
    for html in feedback:
        assert seed not in html.read_text()
