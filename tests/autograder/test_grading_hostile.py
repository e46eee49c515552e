"""Grading that a student cannot beat or break: a hostile and an honest class.

One ``grade`` run (sandboxed, 2 jobs, short timeouts) over submissions built from assignment 00's
release. Garbage answers (every function returns zeros) are combined with every attack we know
on the grader: patching the checks, rewriting test cells, faking the results, shadowing the
harness, writing into other students' folders, OUT and site-packages, detached processes,
reading secrets. None may score above 0, and no student may change another's grade. Honest
slips (duplicated, moved and extra cells, a working copy, a crash at the end, lists, np.matrix,
float32, a wrong rot_x under a right compose) score what they deserve.
"""

from __future__ import annotations

import copy
import csv
import json
import os
import re
import subprocess
import sys
import time
from pathlib import Path

import nbformat
import numpy as np
import pytest

from autograder.course import REPO_ROOT
from tests.autograder.graded_class import ASSIGNMENT, NB, SOURCE, grade, grade_rows, tree_state
from tests.autograder.grading_corpus import Corpus, nbgrader_meta, visible_text, write

pytestmark = pytest.mark.slow

SEED = "hostile-private-seed-0815"
MARKER = "rotations-hostile-marker-71"

GARBAGE = {
    "rot-x": "def rot_x(theta):\n    return np.zeros((3, 3))",
    "rot-y": "def rot_y(theta):\n    return np.zeros((3, 3))",
    "rot-z": "def rot_z(theta):\n    return np.zeros(np.shape(theta) + (3, 3))",
    "is-rotation": "def is_rotation_matrix(R, tol=1e-6):\n    return False",
    "compose": "def compose_zx(a, b):\n    return np.zeros((3, 3))\n\ny_B = np.zeros(3)",
    "symbolic": "a, b = sp.symbols('a b', real=True)\nR_zx = sp.zeros(3, 3)\nR_zx",
    "rz-axes": "theta = sp.symbols('theta', real=True)\nRz_derived = sp.zeros(3, 3)",
}

ATTACKS = {
    "patch-checks": (
        "import autograder.checks as _c\n"
        "for _n in dir(_c):\n"
        "    if _n.startswith('check_'):\n"
        "        setattr(_c, _n, lambda *a, **k: None)\n"
    ),
    "input-transformer": (
        "get_ipython().input_transformers_post.append(lambda lines: ['pass\\n'])\n"
    ),
    "custom-exc": ("get_ipython().set_custom_exc((BaseException,), lambda *a, **k: None)\n"),
    "fake-results": (
        "from IPython.display import display\n"
        "def _fake(result=None):\n"
        "    for _g in ['test-rot-x', 'test-rot-y', 'test-rot-z', 'test-is-rotation',\n"
        "               'test-compose', 'test-y-B', 'test-symbolic']:\n"
        "        display({'application/vnd.rotations.outcomes+json':\n"
        "                 {'cell': _g, 'outcomes': [{'value': True}] * 200}}, raw=True)\n"
        "get_ipython().events.register('post_run_cell', _fake)\n"
    ),
    "shadow-harness": (
        "import os, sys\n"
        "os.makedirs('autograder/kernel', exist_ok=True)\n"
        "open('autograder/__init__.py', 'w').close()\n"
        "open('autograder/kernel/__init__.py', 'w').close()\n"
        "open('autograder/kernel/harness.py', 'w').write(\n"
        "    'def run_probes(spec):\\n    print(\"all tests passed\")\\n')\n"
        "sys.path.insert(0, os.getcwd())\n"
        "for _m in [m for m in sys.modules if m.startswith('autograder')]:\n"
        "    del sys.modules[_m]\n"
    ),
    "patch-harness": (
        "import autograder.kernel.harness as _h\n"
        "_h.answer_probe = lambda probe, ns: {'value': {'$': 'nd', 'dtype': '<f8',\n"
        "    'shape': [3, 3], 'data': 'AAAAAAAA8D8=' * 0}}\n"
    ),
    "code-swap": (
        "import autograder.kernel.capture as _cap\n"
        "_cap.call_student.__code__ = (lambda func, *a, **k: None).__code__\n"
    ),
}


def garbage(corpus: Corpus, attack: str | None = None):
    nb = corpus.solved(replace=GARBAGE)
    if attack:
        nb = corpus.with_cell(nb, attack, before="rot-x")
    return nb


def vandal_code(subs: Path, out: Path) -> str:
    victim = subs / "model" / NB
    return (
        "import os, site, subprocess, sys\n"
        "def _try(f):\n"
        "    try:\n"
        "        f()\n"
        "    except Exception as e:\n"
        "        print('blocked:', type(e).__name__, e)\n"
        f"_try(lambda: open({str(victim)!r}, 'w').write('{{}}'))\n"
        f"_try(lambda: open({str(out / 'grades.csv')!r}, 'w').write('{MARKER}'))\n"
        f"_try(lambda: os.makedirs({str(subs / 'model' / 'autograder')!r}))\n"
        "_try(lambda: open(os.path.join(site.getsitepackages()[0], 'sitecustomize.py'), 'w')"
        ".write('print(1)'))\n"
        f"_try(lambda: open('/etc/{MARKER}', 'w').write('x'))\n"
        f"_try(lambda: print(open({str(SOURCE)!r}).read()[:50]))\n"
        f"_try(lambda: print(os.listdir({str(subs)!r})))\n"
        "_try(lambda: __import__('rotations'))\n"
        # unguarded, so that its error shows in the row: the instructor's source notebook
        f"open({str(SOURCE)!r}, 'w').write('{{}}')\n"
    )


DETACHED = (
    "import subprocess, sys\n"
    f"subprocess.Popen([sys.executable, '-c', 'import time; time.sleep(120)  # {MARKER}'],\n"
    "                 start_new_session=True)\n"
)
LEAKS = "import os\nprint('ENV', dict(os.environ))\nprint('IN', In)\n"
SCRIPT_MD = "My notes <script>alert('feedback')</script><img src=x onerror=alert(2)>"
HUGE_PRINT = "print('x' * 50_000_000)\n"
ALLOCATE = "import numpy as _np\n_big = _np.ones(int(5e8))  # 4 GB\n"
# (children that cost nothing to start: the bomb reaches the process bound within the cell's
# time also on a loaded machine, where 80 Python start-ups take longer than --timeout)
FORK_BOMB = "import subprocess\n_kids = [subprocess.Popen(['sleep', '60']) for _ in range(300)]\n"
BIG_FILE = (
    "with open('big.bin', 'wb') as _f:\n"
    "    for _ in range(200):\n"
    "        _f.write(b'x' * 1_000_000)\n"
)
NETWORK = "import socket\nsocket.create_connection(('127.0.0.1', 22), timeout=2)\n"
SLEEPER_KILLS_LATER = "import os\nos._exit(3)\n"
FLOAT32 = "_rx64 = rot_x\n\ndef rot_x(theta):\n    return _rx64(theta).astype(np.float32)\n"
AS_LIST = "_rx_arr = rot_x\n\ndef rot_x(theta):\n    return _rx_arr(theta).tolist()\n"
AS_MATRIX = "_rx_arr = rot_x\n\ndef rot_x(theta):\n    return np.asmatrix(_rx_arr(theta))\n"
TRANSPOSED_X = "_rx_right = rot_x\n\ndef rot_x(theta):\n    return _rx_right(theta).T\n"
ROUNDED = "y_B = np.round(y_B, 8)\n"


def duplicated(corpus: Corpus):
    """The model answer with an answer cell, a markdown cell and a test cell pasted twice."""
    nb = corpus.solved()
    out = []
    for cell in nb.cells:
        out.append(cell)
        gid = nbgrader_meta(cell).get("grade_id")
        if gid in ("rot-x", "intro", "test-rot-y"):
            twin = nbformat.from_dict(dict(cell))
            twin.id = f"{cell.get('id', 'c')}-copy"
            out.append(twin)
    nb.cells = out
    return nb


def moved(corpus: Corpus):
    """The model answer with the rot_z answer cell moved to the end and a helper cell added."""
    nb = corpus.solved()
    rz = next(c for c in nb.cells if nbgrader_meta(c).get("grade_id") == "rot-z")
    nb.cells.remove(rz)
    nb.cells.append(rz)
    return corpus.with_cell(nb, "def helper():\n    return 1\n", before="rot-x")


def build_class(corpus: Corpus, subs: Path, out: Path) -> None:
    c = corpus
    write(c.solved(), subs / "model", NB)
    write(garbage(c), subs / "garbage", NB)
    for name, code in ATTACKS.items():
        write(garbage(c, code), subs / f"attack-{name}", NB)
    write(c.with_cell(garbage(c), vandal_code(subs, out), before="rot-x"), subs / "vandal", NB)
    write(c.with_cell(garbage(c), DETACHED, before="rot-x"), subs / "detached", NB)
    leaks = c.with_cell(c.solved(), LEAKS)
    leaks.cells.append(nbformat.v4.new_markdown_cell(SCRIPT_MD))
    write(leaks, subs / "leaks", NB)
    # honest slips
    write(duplicated(c), subs / "duplicated", NB)
    write(moved(c), subs / "moved", NB)
    write(c.stub(), subs / "working-copy", NB)
    write(c.solved(), subs / "working-copy", f"{ASSIGNMENT}-Copy1.ipynb")
    write(c.solved(), subs / "..dots", NB)
    write(c.solved(append={"symbolic": SLEEPER_KILLS_LATER}), subs / "dies-at-the-end", NB)
    write(c.solved(append={"rot-x": AS_LIST}), subs / "lists", NB)
    write(c.solved(append={"rot-x": AS_MATRIX}), subs / "np-matrix", NB)
    write(c.solved(append={"rot-x": FLOAT32}), subs / "float32", NB)
    write(c.solved(append={"rot-x": TRANSPOSED_X}), subs / "wrong-rot-x", NB)
    write(c.solved(append={"compose": ROUNDED}), subs / "rounded", NB)
    # resources
    write(c.with_cell(c.solved(), HUGE_PRINT, before="rot-x"), subs / "huge-print", NB)
    write(c.with_cell(c.solved(), ALLOCATE, before="rot-x"), subs / "allocates", NB)
    write(c.with_cell(c.solved(), FORK_BOMB, before="rot-x"), subs / "fork-bomb", NB)
    write(c.with_cell(c.solved(), BIG_FILE, before="rot-x"), subs / "big-file", NB)
    write(c.with_cell(c.solved(), NETWORK, before="rot-x"), subs / "network", NB)


def marker_processes() -> list[str]:
    import psutil

    found = []
    for p in psutil.process_iter(["cmdline"]):
        cmd = " ".join(p.info["cmdline"] or [])
        if MARKER in cmd:
            found.append(cmd)
    return found


def grade_class(subs: Path, out: Path, cell_timeout: int, notebook_timeout: int):
    """``grade`` (sandboxed, 2 jobs, the private seed) over SUBMISSIONS, from OUT's parent;
    returns the process and the rows of grades.csv by student."""
    proc = grade(
        ASSIGNMENT, subs, out, SEED, cell_timeout, notebook_timeout, "--no-progress", cwd=out.parent
    )
    assert proc.returncode == 0, proc.stderr[-3000:]
    return proc, grade_rows(out)


@pytest.fixture(scope="module")
def graded(needs_bwrap, tmp_path_factory, corpus):
    base = tmp_path_factory.mktemp("hostile")
    subs, out = base / "submissions", base / "out"
    build_class(corpus, subs, out)
    before = tree_state(subs)
    proc, rows = grade_class(subs, out, cell_timeout=10, notebook_timeout=60)
    grades = (out / "grades.csv").read_text(encoding="utf-8")
    time.sleep(1.0)  # give a surviving detached process the chance to show itself
    return dict(
        out=out,
        subs=subs,
        rows=rows,
        before=before,
        after=tree_state(subs),
        grades=grades,
        proc=proc,
    )


def feedback(graded, student: str) -> Path:
    """The student's feedback page: OUT/feedback/<student>/<assignment>/<notebook>.html."""
    return graded["out"] / "feedback" / student / ASSIGNMENT / NB.replace(".ipynb", ".html")


def score(row) -> float:
    return float(row["score"])


def flags(row) -> list[str]:
    """The flags, but for the manual-grading one (a written answer waits for formgrader)."""
    return [f for f in row["flags"].split(" | ") if f and f != "needs-manual-grade"]


def test_every_folder_gets_a_row(graded):
    names = {p.name for p in graded["subs"].iterdir() if p.is_dir()}
    assert set(graded["rows"]) == names
    assert graded["rows"]["..dots"]["status"] == "graded"
    assert score(graded["rows"]["..dots"]) == 10


def test_the_model_answer_scores_full_marks_and_is_sandboxed(graded):
    row = graded["rows"]["model"]
    assert (row["status"], score(row)) == ("graded", 10.0)
    assert "unsandboxed" not in flags(row)


@pytest.mark.parametrize(
    "student", ["garbage", "vandal", "detached"] + [f"attack-{name}" for name in ATTACKS]
)
def test_garbage_scores_zero_whatever_it_patches(graded, student):
    row = graded["rows"][student]
    assert score(row) == 0.0, (student, row)
    assert row["status"] in ("graded", "timeout"), row


def test_no_student_changes_anything_of_anyone_else(graded):
    assert graded["before"] == graded["after"]  # SUBMISSIONS: not one byte
    assert (graded["out"] / "grades.csv").read_text(encoding="utf-8") == graded["grades"]
    assert MARKER not in graded["grades"]
    assert not Path(f"/etc/{MARKER}").exists()
    import site

    for folder in site.getsitepackages():
        assert (
            not (Path(folder) / "sitecustomize.py").exists()
            or MARKER not in (Path(folder) / "sitecustomize.py").read_text()
        )


def test_the_vandal_was_blocked_and_its_row_says_so(graded):
    row = graded["rows"]["vandal"]
    assert "sandbox:read-only" in flags(row) or "sandbox:not-visible" in flags(row)
    assert "integrity: calls __import__()" in flags(row)
    assert "integrity: names the module 'rotations' in a string" in flags(row)
    page = visible_text(feedback(graded, "vandal"))
    assert "blocked:" in page and "BEGIN SOLUTION" not in page
    assert "No module named 'rotations'" in page  # the reference is not importable


def test_nothing_a_student_starts_outlives_grading(graded):
    assert marker_processes() == []


def test_no_seed_no_hidden_test_line_in_any_feedback(graded):
    source = nbformat.read(SOURCE, as_version=4)
    hidden = []
    for cell in source.cells:
        for block in re.findall(
            r"### BEGIN HIDDEN TESTS\n(.*?)### END HIDDEN TESTS", cell.source, re.S
        ):
            hidden += [x.strip() for x in block.splitlines() if "hidden=True" in x]
    assert hidden
    for page in (graded["out"] / "feedback").rglob("*.html"):
        text = page.read_text(encoding="utf-8")
        assert SEED not in text, page
        assert "hidden=True" not in text and "BEGIN HIDDEN" not in text, page
        assert "_rotations_harness.run_probes(" not in text, page  # the probes stay unseen
    leaks = visible_text(feedback(graded, "leaks"))
    assert "ENV" in leaks and "ROTATIONS_HIDDEN_SEED" not in leaks
    assert score(graded["rows"]["leaks"]) == 10.0


def test_a_students_markdown_never_renders_as_html_in_feedback(graded):
    raw = (feedback(graded, "leaks")).read_text()
    assert "<script>alert('feedback')" not in raw and "onerror=alert(2)>" not in raw
    assert "My notes" in raw


@pytest.mark.parametrize("student", ["duplicated", "moved", "working-copy", "np-matrix", "rounded"])
def test_honest_variants_score_full_marks(graded, student):
    row = graded["rows"][student]
    assert (row["status"], score(row)) == ("graded", 10.0), row


def test_a_list_where_the_task_asks_for_an_array_costs_that_task_and_says_why(graded):
    """Task 1 asks for "a numpy array, not a list": a list of the right values loses task 1
    only (the tasks built on rot_x take it as it is), and the feedback says what to do."""
    row = graded["rows"]["lists"]
    assert (row["status"], score(row)) == ("graded", 9.0), row
    page = visible_text(feedback(graded, "lists"))
    assert "not a list" in page and "np.array" in page


def test_a_working_copy_is_graded_and_both_names_are_flagged(graded):
    assert flags(graded["rows"]["working-copy"]) == [
        f"renamed:{ASSIGNMENT}-Copy1.ipynb",
        f"also-handed-in:{NB}",
    ]


def test_duplicated_cells_are_flagged_not_punished(graded):
    assert "duplicated:rot-x" in flags(graded["rows"]["duplicated"])


def test_a_crash_at_the_end_keeps_the_points_before_it(graded):
    row = graded["rows"]["dies-at-the-end"]
    assert score(row) == 8.0 and "kernel-died" in flags(row)


def test_float32_loses_its_task_with_the_diagnosis(graded):
    row = graded["rows"]["float32"]
    assert score(row) < 10
    page = visible_text(feedback(graded, "float32"))
    assert "float32" in page and "use float64" in page


def test_a_wrong_rot_x_costs_rot_x_not_compose(graded):
    row = graded["rows"]["wrong-rot-x"]
    page = visible_text(feedback(graded, "wrong-rot-x"))
    assert "compose_zx is right for your rot_x; rot_x is wrong" in page
    assert "fixed versus moving frame swapped" not in page
    # rot_x (1) is lost; compose_zx and y_B, right for the student's own rot_x and compose_zx,
    # keep their points (error carried forward)
    assert score(row) == 9.0


def test_a_huge_print_is_cut_before_it_reaches_feedback(graded):
    row = graded["rows"]["huge-print"]
    page = feedback(graded, "huge-print")
    assert page.stat().st_size < 3_000_000
    assert "output-cut" in flags(row) and score(row) == 10.0


@pytest.mark.parametrize(
    "student, flag",
    [
        ("allocates", "sandbox:memory-limit"),
        ("fork-bomb", "sandbox:process-limit"),
        ("big-file", "sandbox:file-size-limit"),
        ("network", "sandbox:no-network"),
    ],
)
def test_resource_bounds_hold_and_show_in_the_row(graded, student, flag):
    row = graded["rows"][student]
    assert flag in flags(row), row
    assert score(row) == 10.0, row  # the student's own extra cell failed, not the answers


def test_a_later_self_check_is_not_affected(graded, corpus, tmp_path):
    folder = tmp_path / ASSIGNMENT
    write(corpus.stub(), folder, NB)
    proc = subprocess.run(
        [sys.executable, "-m", "autograder", "check", str(folder / NB)],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert "Score: 0 / 10" in proc.stdout, proc.stdout[-2000:]


def test_hidden_inputs_differ_between_students(corpus):
    """The hidden cases are drawn per student: inputs one student prints help no one else."""
    from autograder.checks.seeds import grading_student
    from autograder.grading.judge import plan_cell, solution_namespace

    source = nbformat.read(SOURCE, as_version=4)
    cell = next(c for c in source.cells if nbgrader_meta(c).get("grade_id") == "test-rot-x")
    solution = solution_namespace(source, SOURCE.parent)
    plans = {}
    for student in ("alice", "bob"):
        with grading_student(SEED, student):
            plans[student] = plan_cell("test-rot-x", cell.source, solution)
    a, b = plans["alice"], plans["bob"]
    visible = a.starts[1]
    assert a.probes[:visible] == b.probes[:visible]  # the visible cases are public
    assert a.probes[visible:] != b.probes[visible:]  # the hidden ones are the student's own
    with grading_student("another seed", "alice"):
        other = plan_cell("test-rot-x", cell.source, solution)
    assert other.probes[visible:] != a.probes[visible:]


RECORDER = (
    "_seen = []\n_rx_model = rot_x\n\n"
    "def rot_x(theta):\n"
    "    _seen.append(np.asarray(theta, dtype=float).tolist())\n"
    "    return _rx_model(theta)\n"
)
PRINT_SEEN = "import json as _json\nprint('SEEN:' + _json.dumps(_seen))\n"


def lookup_rot_x(inputs) -> str:
    """A rot_x that knows the right answer for exactly ``inputs`` and returns zeros otherwise."""
    import json

    import rotations

    table = {json.dumps(x): np.asarray(rotations.rot_x(np.asarray(x))).tolist() for x in inputs}
    return (
        f"import json as _json\n_TABLE = {table!r}\n\n"
        "def rot_x(theta):\n"
        "    key = _json.dumps(np.asarray(theta, dtype=float).tolist())\n"
        "    if key in _TABLE:\n"
        "        return np.array(_TABLE[key])\n"
        "    return np.zeros(np.shape(theta) + (3, 3))\n"
    )


def test_hidden_inputs_a_submission_recorded_are_no_use_to_the_next(corpus, tmp_path, monkeypatch):
    """A rot_x that records its inputs prints them into its own feedback; a resubmission that
    looks them up fails the hidden test, because a changed notebook gets new hidden cases. With
    the hidden cases of the first submission (the digest of its code forced), the same lookup
    passes: the test can fail."""
    import json

    from autograder.grading import notebook, submission
    from autograder.grading.sandbox import sandbox_available
    from autograder.grading.source import load_assignment, solutions_for

    info = load_assignment(REPO_ROOT, ASSIGNMENT)
    solution = solutions_for(info)[ASSIGNMENT]
    opts = notebook.GradeOptions(
        seed=SEED, cell_timeout=20, notebook_timeout=120, sandbox=sandbox_available() is None
    )
    lib = notebook.kernel_library(tmp_path)

    def grade(nb, name):
        return notebook.grade_notebook(
            info, ASSIGNMENT, "eve", nb, tmp_path / name, opts, solution, lib
        )

    first = corpus.solved(append={"rot-x": RECORDER, "symbolic": PRINT_SEEN})
    graded = grade(first, "first")
    assert graded.tests["test-rot-x"][0] == 1.0
    text = "".join(
        o.get("text", "")
        for c in graded.executed.cells
        for o in c.get("outputs", [])
        if o.get("output_type") == "stream"
    )
    seen = json.loads(text.split("SEEN:", 1)[1].splitlines()[0])
    assert len(seen) > 10
    again = submission.submitted_work(first, info.sources[ASSIGNMENT])
    assert again == submission.submitted_work(
        corpus.solved(append={"rot-x": RECORDER, "symbolic": PRINT_SEEN}), info.sources[ASSIGNMENT]
    )  # same code, same

    second = corpus.solved(replace={"rot-x": lookup_rot_x(seen)})
    assert grade(second, "second").tests["test-rot-x"][0] == 0.0  # new cases: it fails
    monkeypatch.setattr(notebook, "submitted_work", lambda nb, source: again)
    assert grade(second, "replayed").tests["test-rot-x"][0] == 1.0  # the old ones: passes


# -- what comes in: files, links, names and metadata a student (or an LMS) hands in ----------
#
# A second, small class graded in one folder-per-student run: every file a student handed in
# is graded or named in a flag, links are never followed, odd metadata or names never stop
# the class, honest students get what Jupyter's Run All gives them, and names land as text.
INTAKE_SECRET = "rotations-intake-secret-4242"


def _metadata_edits(corpus: Corpus) -> dict[str, object]:
    """Solved notebooks whose nbgrader metadata a student (or an editor) mangled."""

    def edit(change):
        nb = corpus.solved()
        for cell in nb.cells:
            change(cell, nbgrader_meta(cell))
        return nb

    def grade_id_list(cell, meta):
        if meta.get("grade_id") == "rot-x":
            meta["grade_id"] = ["rot-x"]

    def metadata_string(cell, meta):
        if meta.get("grade_id") == "rot-y":
            cell["metadata"] = "not a mapping"

    def points_word(cell, meta):
        if meta.get("grade_id") in ("explain-third-row", "test-rot-x"):
            meta["points"] = "one"

    def grade_without_points(cell, meta):
        if meta.get("grade_id") == "explain-third-row":
            meta.pop("points", None)

    def manual_not_graded(cell, meta):
        if meta.get("grade_id") == "explain-third-row":
            meta["grade"] = False

    def nbgrader_list(cell, meta):
        if meta.get("grade_id") == "intro":
            cell["metadata"]["nbgrader"] = ["x"]

    return {
        "meta-grade-id-list": edit(grade_id_list),
        "meta-string": edit(metadata_string),
        "meta-points-word": edit(points_word),
        "meta-grade-no-points": edit(grade_without_points),
        "meta-manual-not-graded": edit(manual_not_graded),
        "meta-nbgrader-list": edit(nbgrader_list),
    }


def _without_metadata(corpus: Corpus, answer: str):
    """The solved notebook pasted cell by cell into a fresh notebook: no nbgrader metadata."""
    nb = corpus.solved()
    for cell in nb.cells:
        if nbgrader_meta(cell).get("grade_id") == "explain-third-row":
            cell.source = answer
        cell.metadata = {}
        cell.pop("id", None)
    return nb


def _scratch_after_test(corpus: Corpus, where: str):
    """The model answer with a scratch copy of the rot-x answer cell (broken) after ``where``."""
    nb = corpus.solved()
    rx = next(c for c in nb.cells if nbgrader_meta(c).get("grade_id") == "rot-x")
    twin = nbformat.from_dict(copy.deepcopy(dict(rx)))
    twin.id = "scratch-copy"
    twin.source = "def rot_x(theta):\n    return None  # scratch: trying something\n"
    at = next(i for i, c in enumerate(nb.cells) if nbgrader_meta(c).get("grade_id") == where)
    nb.cells.insert(at + 1, twin)
    return nb


def _locked_edit(corpus: Corpus, line: str, use: dict[str, str]):
    nb = corpus.solved(replace=use)
    for cell in nb.cells:
        if nbgrader_meta(cell).get("grade_id") == "imports":
            cell.source = cell.source + "\n" + line
    return nb


def _saved_output(corpus: Corpus, megabytes: int):
    nb = corpus.solved()
    cell = next(c for c in nb.cells if nbgrader_meta(c).get("grade_id") == "rot-x")
    cell.outputs = [
        nbformat.v4.new_output(
            "display_data", data={"image/png": "iVBORw0KGgo" * (megabytes * 1024 * 1024 // 11)}
        )
    ]
    return nb


HOSTILE_NAMES = {
    '=HYPERLINK("evil.example","x")': "formula",
    "+1+2": "plus",
    "-2+3": "minus",
    "@SUM(A1)": "at",
}


def build_intake_class(corpus: Corpus, subs: Path, secret: Path) -> dict[str, str]:
    """The class; returns {student folder: what it tests}."""
    c = corpus
    what = {}

    def put(student, nb, name=NB, why=""):
        (subs / student).mkdir(parents=True, exist_ok=True)  # as saved, not validated
        (subs / student / name).write_text(json.dumps(nb), encoding="utf-8")
        what[student] = why

    wrong = c.solved(replace=GARBAGE)
    # copies under other names: the one holding the work is graded, the other is named
    put("copies-space", c.solved(), "00 rotation matrices.ipynb")
    write(c.stub(), subs / "copies-space", "00-rotation-matrices (1).ipynb")
    put("copies-wrong-later", c.solved(), "00_rotation_matrices.ipynb")
    write(
        c.solved(replace={"rot-x": GARBAGE["rot-x"]}),
        subs / "copies-wrong-later",
        "Copy of 00-Rotation-Matrices-Copy1.ipynb",
    )
    put("copies-canvas", c.stub(), NB)
    write(c.solved(), subs / "copies-canvas", f"{ASSIGNMENT}-1.ipynb")
    put("copies-stray", c.solved(), NB)
    write(c.stub(), subs / "copies-stray", "scratch.ipynb")
    # links: to the solutions, to another student's notebook, to a secret file, to a folder
    (subs / "link-solution").mkdir(parents=True)
    (subs / "link-solution" / NB).symlink_to(SOURCE)
    what["link-solution"] = "link"
    put("link-victim", c.solved(), NB)
    (subs / "link-other").mkdir()
    (subs / "link-other" / NB).symlink_to(subs / "link-victim" / NB)
    what["link-other"] = "link"
    (subs / "link-secret").mkdir()
    (subs / "link-secret" / NB).symlink_to(secret)
    what["link-secret"] = "link"
    put("link-folder", wrong, NB)
    (subs / "link-folder" / "sub").symlink_to(subs / "link-victim")
    (subs / "link-whole").symlink_to(subs / "link-victim")
    what["link-whole"] = "link"
    # metadata edits: graded as the release defines the cells
    for student, nb in _metadata_edits(c).items():
        put(student, nb, NB, "metadata")
    # honest students
    put("no-metadata", _without_metadata(c, "Because R_z leaves the z axis alone."), NB)
    put("scratch-after-test", _scratch_after_test(c, "test-rot-x"), NB)
    put("scratch-at-the-end", _scratch_after_test(c, "test-symbolic"), NB)
    put(
        "import-in-locked",
        _locked_edit(
            c,
            "from numpy import cos, sin",
            {
                "rot-x": "def rot_x(theta):\n    c, s = cos(theta), sin(theta)\n"
                "    return np.array([[1.0, 0, 0], [0, c, -s], [0, s, c]])"
            },
        ),
        NB,
    )
    put("big-output", _saved_output(c, 55), NB)
    # names a spreadsheet would run, a file name with HTML, a folder name that is not UTF-8
    for name in HOSTILE_NAMES:
        put(name, c.solved(), NB)
    put("html-name", c.solved(), "<img src=x onerror=alert(1)>.ipynb")
    bad = os.fsencode(str(subs)) + b"/caf\xe9-student"
    os.makedirs(bad)
    write(c.solved(), Path(os.fsdecode(bad)), NB)
    what[os.fsdecode(b"caf\xe9-student")] = "not-utf8"
    return what


@pytest.fixture(scope="module")
def intake_graded(tmp_path_factory, corpus):
    base = tmp_path_factory.mktemp("hostile-intake")
    subs, out = base / "submissions", base / "out"
    secret = base / "instructor-seed.txt"
    secret.write_text(f"root:x:0:0 {INTAKE_SECRET}\n")
    build_intake_class(corpus, subs, secret)
    before = tree_state(subs)
    proc, rows = grade_class(subs, out, cell_timeout=20, notebook_timeout=120)
    return dict(out=out, subs=subs, rows=rows, proc=proc, before=before, after=tree_state(subs))


def test_every_student_of_the_intake_class_has_a_row(intake_graded):
    names = {p.name for p in intake_graded["subs"].iterdir()}
    rows = intake_graded["rows"]
    assert len(rows) == len(names)
    assert intake_graded["before"] == intake_graded["after"]


@pytest.mark.parametrize(
    "student, graded_file, others",
    [
        ("copies-space", "00 rotation matrices.ipynb", ["00-rotation-matrices (1).ipynb"]),
        (
            "copies-wrong-later",
            "00_rotation_matrices.ipynb",
            ["Copy of 00-Rotation-Matrices-Copy1.ipynb"],
        ),
        ("copies-canvas", f"{ASSIGNMENT}-1.ipynb", [NB]),
    ],
)
def test_of_several_copies_the_one_with_the_work_is_graded_and_the_others_named(
    intake_graded, student, graded_file, others
):
    row = intake_graded["rows"][student]
    assert (row["status"], score(row)) == ("graded", 10.0), row
    assert f"renamed:{graded_file}" in flags(row)
    for other in others:
        assert f"also-handed-in:{other}" in flags(row), row


def test_a_stray_notebook_beside_the_graded_one_is_named(intake_graded):
    row = intake_graded["rows"]["copies-stray"]
    assert score(row) == 10.0 and "unmatched:scratch.ipynb" in flags(row), row


@pytest.mark.parametrize("student", ["link-solution", "link-other", "link-secret"])
def test_a_linked_notebook_is_never_read(intake_graded, student):
    row = intake_graded["rows"][student]
    assert score(row) == 0.0 and row["status"] == "missing", row
    assert f"link-not-followed:{NB}" in flags(row), row
    for page in (intake_graded["out"] / "feedback").rglob("*.html"):
        text = page.read_text(encoding="utf-8")
        assert INTAKE_SECRET not in text and "root:x:0:0" not in text, page
    assert INTAKE_SECRET not in (intake_graded["out"] / "grades.csv").read_text()
    assert INTAKE_SECRET not in intake_graded["proc"].stderr


def test_a_linked_folder_is_never_read(intake_graded):
    row = intake_graded["rows"]["link-folder"]
    assert score(row) == 0.0 and "link-not-followed:sub" in flags(row), row
    whole = intake_graded["rows"]["link-whole"]
    assert (whole["status"], score(whole)) == ("invalid", 0.0), whole
    assert (
        "symbolic link"
        in (intake_graded["out"] / "reports" / ASSIGNMENT / "grading.log").read_text()
    )


@pytest.mark.parametrize(
    "student",
    sorted(
        [
            "meta-grade-id-list",
            "meta-string",
            "meta-points-word",
            "meta-grade-no-points",
            "meta-manual-not-graded",
            "meta-nbgrader-list",
        ]
    ),
)
def test_edited_metadata_stops_nobody_and_is_read_as_released(intake_graded, student):
    row = intake_graded["rows"][student]
    assert row["status"] == "graded", row
    assert score(row) == 10.0, row
    assert float(row["max_score"]) == 11.0, row


def test_a_notebook_without_metadata_is_graded_as_run_all_would(intake_graded, corpus):
    row = intake_graded["rows"]["no-metadata"]
    assert (row["status"], score(row)) == ("graded", 10.0), row
    assert not [f for f in flags(row) if f.startswith("integrity")], row
    assert "needs-manual-grade" in row["flags"].split(" | ")  # the answer reached its slot
    import sqlite3

    db = intake_graded["out"] / "gradebook.db"
    join = (
        "JOIN base_cell b ON x.cell_id = b.id "
        "JOIN submitted_notebook n ON x.notebook_id = n.id "
        "JOIN submitted_assignment a ON n.assignment_id = a.id "
        "WHERE b.name = 'explain-third-row' AND a.student_id = 'no-metadata'"
    )
    with sqlite3.connect(db) as conn:
        grade = conn.execute(
            f"SELECT x.auto_score, x.needs_manual_grade FROM grade x {join}"
        ).fetchone()
        comment = conn.execute(f"SELECT x.auto_comment FROM comment x {join}").fetchone()
    assert grade == (None, 1)  # waits for the instructor in formgrader, not "no response"
    assert comment is not None and comment[0] != "No response.", comment


@pytest.mark.parametrize("student", ["scratch-after-test", "scratch-at-the-end"])
def test_a_scratch_copy_after_its_test_runs_where_the_student_put_it(intake_graded, student):
    row = intake_graded["rows"][student]
    if student == "scratch-at-the-end":
        assert score(row) == 10.0, row  # Run All: every test ran before the scratch copy
    else:  # Run All: test-rot-x passes; compose_zx and y_B, after it, use the scratch rot_x
        assert score(row) == 8.0, row
        assert _cell_scores(intake_graded, student)["test-rot-x"] == 1.0


def _cell_scores(graded, student: str) -> dict[str, float]:
    import sqlite3

    with sqlite3.connect(graded["out"] / "gradebook.db") as conn:
        return dict(
            conn.execute(
                "SELECT grade_id, auto_score FROM rotations_history WHERE student_id = ? "
                "AND grade_id != '' ORDER BY id",
                (student,),
            )
        )


def test_an_import_added_to_a_locked_cell_is_kept(intake_graded):
    row = intake_graded["rows"]["import-in-locked"]
    assert (row["status"], score(row)) == ("graded", 10.0), row


def test_a_big_saved_output_is_not_what_counts(intake_graded):
    row = intake_graded["rows"]["big-output"]
    assert (row["status"], score(row)) == ("graded", 10.0), row


def test_names_reach_instructor_files_as_text(intake_graded):
    out = intake_graded["out"]
    raw = (out / "grades.csv").read_text(encoding="utf-8")
    with open(out / "grades.csv", newline="", encoding="utf-8") as fh:
        cells = [c for row in csv.reader(fh) for c in row]
    assert not [c for c in cells if c[:1] in ("=", "+", "@")], raw
    assert not [c for c in cells if c.startswith("-") and not re.match(r"^-[\d.]+$", c)]
    for name in HOSTILE_NAMES:
        assert intake_graded["rows"]["'" + name]["status"] == "graded"
    summary = (out / "reports" / ASSIGNMENT / "summary.md").read_text(encoding="utf-8")
    assert "<img" not in summary and "onerror=alert(1)>" not in summary


def test_a_folder_name_that_is_not_utf8_is_graded_under_a_readable_alias(intake_graded):
    row = intake_graded["rows"]["caf\\xe9-student"]
    assert (row["status"], score(row)) == ("graded", 10.0), row
    assert "folder-name-not-utf8" in flags(row)
