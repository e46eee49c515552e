"""``python -m autograder check NOTEBOOK``: the learner's self-check."""

from __future__ import annotations

import subprocess
import sys
import time
from pathlib import Path

import pytest

from autograder.cli import main
from autograder.course import REPO_ROOT
from tests.autograder.grading_corpus import Corpus, write

ASSIGNMENT = "00-rotation-matrices"
SOURCE = REPO_ROOT / "solutions" / ASSIGNMENT / f"{ASSIGNMENT}.ipynb"
RELEASED = REPO_ROOT / "exercises" / ASSIGNMENT / f"{ASSIGNMENT}.ipynb"


def run_check(path: Path, *extra: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "autograder", "check", str(path), *extra],
        capture_output=True,
        text=True,
        timeout=300,
        cwd=REPO_ROOT,
    )


@pytest.fixture(scope="module")
def corpus() -> Corpus:
    return Corpus(SOURCE, RELEASED)


def test_a_file_that_is_not_a_notebook_is_a_usage_error(tmp_path, capsys):
    bad = tmp_path / "broken.ipynb"
    bad.write_text("{ this is not json")
    assert main(["check", str(bad)]) == 2
    assert "not a readable Jupyter notebook" in capsys.readouterr().err
    assert main(["check", str(tmp_path / "missing.ipynb")]) == 2
    assert "no notebook at" in capsys.readouterr().err


# -- running notebooks -----------------------------------------------------------------------


@pytest.mark.slow
def test_the_untouched_exercise_scores_zero_with_messages(corpus, tmp_path):
    path = write(corpus.stub(), tmp_path, f"{ASSIGNMENT}.ipynb")
    before = path.read_bytes()
    proc = run_check(path)
    assert proc.returncode == 0, proc.stderr
    out = proc.stdout
    total = sum(corpus.points().values())
    assert f"Score: 0 / {total:g}" in out
    for gid in corpus.test_ids():
        line = next(line for line in out.splitlines() if f" {gid} " in f"{line} ")
        assert line.strip().startswith("FAIL"), line
    assert out.count("not implemented yet") + out.count("not answered yet") == len(
        corpus.test_ids()
    )
    assert "Traceback" not in out and "File " not in out
    assert "hidden tests" in out
    assert path.read_bytes() == before  # the learner's file is not modified
    assert proc.stderr == ""  # no kernel chatter


@pytest.mark.slow
def test_the_model_answer_scores_full_marks(corpus, tmp_path):
    proc = run_check(write(corpus.solved(), tmp_path, f"{ASSIGNMENT}.ipynb"))
    assert proc.returncode == 0, proc.stderr
    total = sum(corpus.points().values())
    assert f"Score: {total:g} / {total:g}" in proc.stdout
    assert "FAIL" not in proc.stdout


@pytest.mark.slow
def test_a_transposed_answer_loses_points_and_is_told_why(corpus, tmp_path):
    proc = run_check(write(corpus.transposed(), tmp_path, f"{ASSIGNMENT}.ipynb"))
    assert proc.returncode == 0
    fails = [line for line in proc.stdout.splitlines() if line.strip().startswith("FAIL")]
    assert any("test-rot-x" in line for line in fails)
    assert "transpose" in proc.stdout.lower()
    total = sum(corpus.points().values())
    score = float(proc.stdout.split("Score: ")[1].split(" / ")[0])
    assert 0 < score < total


@pytest.mark.slow
def test_a_cell_that_never_ends_is_interrupted(corpus, tmp_path):
    nb = corpus.solved(prepend={"rot-z": "while True:\n    pass"})
    start = time.perf_counter()
    proc = run_check(write(nb, tmp_path, f"{ASSIGNMENT}.ipynb"), "--timeout", "3")
    assert proc.returncode == 0
    assert time.perf_counter() - start < 60
    line = next(line for line in proc.stdout.splitlines() if " test-rot-z " in f"{line} ")
    assert line.strip().startswith("FAIL")
    assert "Score:" in proc.stdout


@pytest.mark.slow
def test_a_cell_that_refuses_to_be_interrupted_ends_the_run(corpus, tmp_path):
    stubborn = (
        "import time\nwhile True:\n    try:\n        time.sleep(0.05)\n"
        "    except KeyboardInterrupt:\n        pass"
    )
    start = time.perf_counter()
    proc = run_check(
        write(corpus.solved(prepend={"rot-z": stubborn}), tmp_path, "nb.ipynb"), "--timeout", "2"
    )
    assert proc.returncode == 0, proc.stderr
    assert time.perf_counter() - start < 60  # not one timeout per remaining cell
    out = proc.stdout
    assert "could not be interrupted" in out and "catch KeyboardInterrupt" in out
    points = corpus.points()
    assert f"Score: {points['test-rot-x'] + points['test-rot-y']:g} / " in out


@pytest.mark.slow
def test_the_plan_cache_gives_the_same_report(corpus, tmp_path, monkeypatch):
    """The plans of the visible tests are kept in the cache folder: a check that reads them
    reports what a check that planned afresh reports, for a right and a wrong answer."""
    import re

    from autograder.grading.plan_cache import code_fingerprint

    cache = tmp_path / "cache"
    monkeypatch.setenv("ROTATIONS_CACHE_DIR", str(cache))
    for kind in ("solved", "transposed"):
        path = write(getattr(corpus, kind)(), tmp_path / kind, f"{ASSIGNMENT}.ipynb")
        reports = []
        for _ in range(2):
            proc = run_check(path)
            assert proc.returncode == 0, proc.stderr
            reports.append(re.sub(r"ran in [0-9.]+ s", "ran in - s", proc.stdout))
        assert reports[0] == reports[1], kind
        assert "Score: " in reports[0]
    entries = list(cache.glob("*.json"))
    assert len(entries) == 1  # one source notebook, one entry, read by the later checks
    # a broken entry is planned afresh (and rewritten), with the same report
    entries[0].write_text("{not json")
    proc = run_check(path)
    assert re.sub(r"ran in [0-9.]+ s", "ran in - s", proc.stdout) == reports[0]
    assert entries[0].read_text().startswith('{"format"')
    assert len(code_fingerprint()) == 64


@pytest.mark.slow
def test_the_fast_check_judges_as_the_grading_pipeline_does(corpus, tmp_path, monkeypatch):
    """``check`` (cached plans, a kernel started early that renders no figure or LaTeX) gives
    the scores and messages that the grading pipeline gives the same notebook with the
    visible tests (plans made afresh, every output rendered)."""
    import dataclasses

    from autograder.grading.check import check_notebook
    from autograder.grading.notebook import GradeOptions, grade_notebook, kernel_library
    from autograder.grading.source import load_assignment, solutions_for
    from autograder.grading.submission import read_notebook_file

    monkeypatch.setenv("ROTATIONS_CACHE_DIR", str(tmp_path / "cache"))
    info = load_assignment(REPO_ROOT, ASSIGNMENT, visible_only=True)
    solution = solutions_for(info)[ASSIGNMENT]
    for kind in ("solved", "stub", "transposed"):
        path = write(getattr(corpus, kind)(), tmp_path / kind, f"{ASSIGNMENT}.ipynb")
        for _ in range(2):  # planned, then from the cache
            fast, _, _, _ = check_notebook(path, REPO_ROOT)
        lib = kernel_library(tmp_path / kind)
        full = grade_notebook(
            dataclasses.replace(info),
            ASSIGNMENT,
            "self-check",
            read_notebook_file(path),
            tmp_path / kind / "scratch",
            GradeOptions(sandbox=fast.flags.count("unsandboxed") == 0),
            solution,
            lib,
        )
        assert fast.cells == full.cells, kind
        assert fast.status == full.status and fast.flags == full.flags, kind
