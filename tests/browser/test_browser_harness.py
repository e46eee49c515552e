"""The browser suite's own rules and detectors, checked without a browser (run by ``make test``).

Without Chromium the browser tests are skipped, and the reason says how to enable them; with
the environment variable CI set they fail instead: both run the browser suite in a child pytest
with ``ROTATIONS_CHROMIUM`` pointing at a file that does not exist. Then the finding of Chromium,
the reading of CI, and the telling of an exception from a warning in a cell's outputs.
"""

from __future__ import annotations

import os
import re
import subprocess
import sys

import pytest

from tests.support import in_ci

from .conftest import REPO
from .labdriver import CHROMIUM_ENV, Cell, find_chromium


def _run_browser_suite(**env_changes: str | None) -> subprocess.CompletedProcess:
    env = dict(os.environ)
    for name, value in env_changes.items():
        if value is None:
            env.pop(name, None)
        else:
            env[name] = value
    return subprocess.run(
        [
            sys.executable,
            "-m",
            "pytest",
            "-m",
            "browser",
            "-rs",
            "-q",
            "-p",
            "no:cacheprovider",
            "tests/browser",
        ],
        cwd=REPO,
        env=env,
        capture_output=True,
        text=True,
        timeout=120,
    )


@pytest.mark.slow
def test_without_chromium_the_browser_tests_skip_and_say_how_to_enable_them(tmp_path):
    run = _run_browser_suite(CI=None, **{CHROMIUM_ENV: str(tmp_path / "no-chromium")})
    out = run.stdout + run.stderr
    assert run.returncode == 0, out
    # every test that needs the browser skips (the pure helpers beside them may pass)
    skipped = re.search(r"(\d+) skipped", out)
    passed = re.search(r"(\d+) passed", out)
    assert skipped and int(skipped.group(1)) >= 10 and " error" not in out, out
    assert (int(passed.group(1)) if passed else 0) <= 2, out
    assert "apt-get install chromium" in out and f"{CHROMIUM_ENV}=" in out, out


@pytest.mark.slow
def test_without_chromium_the_browser_tests_fail_in_ci(tmp_path):
    run = _run_browser_suite(CI="true", **{CHROMIUM_ENV: str(tmp_path / "no-chromium")})
    out = run.stdout + run.stderr
    assert run.returncode != 0, out
    assert " skipped" not in out and " error" in out, out
    assert "CI is set" in out and "apt-get install chromium" in out, out


def test_find_chromium_prefers_the_environment_variable(monkeypatch, tmp_path):
    monkeypatch.setenv(CHROMIUM_ENV, sys.executable)  # any executable file will do
    assert find_chromium() == (sys.executable, f"${CHROMIUM_ENV}")
    not_executable = tmp_path / "chromium"
    not_executable.write_text("")
    monkeypatch.setenv(CHROMIUM_ENV, str(not_executable))
    path, why = find_chromium()
    assert path is None and str(not_executable) in why


def test_ci_is_set_unless_empty_or_false(monkeypatch):
    for value, expected in (
        ("true", True),
        ("1", True),
        ("yes", True),
        ("", False),
        ("0", False),
        ("false", False),
        ("False", False),
    ):
        monkeypatch.setenv("CI", value)
        assert in_ci() is expected, value
    monkeypatch.delenv("CI")
    assert in_ci() is False


def _cell(stderr: list[str]) -> Cell:
    return Cell(
        index=0,
        type="code",
        prompt="[1]:",
        outputs=stderr,
        stderr=stderr,
        images=[],
        mathjax=0,
        mathjax_errors=0,
    )


def test_a_cell_error_is_an_exception_not_a_warning():
    warning = "/tmp/ipykernel_1/2.py:2: UserWarning: hey\n  warnings.warn('hey')\nx\n"
    traceback = (
        "-----\nZeroDivisionError          Traceback (most recent call last)\n"
        "Cell In[2], line 1\n----> 1 1/0\n\nZeroDivisionError: division by zero\n"
    )
    syntax = "  Cell In[3], line 1\n    1/\n      ^\nSyntaxError: invalid syntax\n"
    assert _cell([warning]).error is None
    assert _cell([warning, traceback]).error == traceback
    assert _cell([syntax]).error == syntax
    assert _cell([]).error is None
