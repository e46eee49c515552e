"""What tests in every folder share: the repository root, whether CI is set, and the rule for
tests that need bubblewrap's sandbox (skip with the install hint, fail under CI)."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def in_ci() -> bool:
    """True when the environment variable CI is set (to anything but '', '0', 'false', 'no')."""
    return os.environ.get("CI", "").strip().lower() not in ("", "0", "false", "no")


def require_bwrap() -> None:
    """Skip the calling test (a learner's machine) or, with CI set, fail it, when bubblewrap's
    sandbox cannot be used here; the reason says how to install it."""
    from autograder.grading.sandbox import sandbox_available

    problem = sandbox_available()
    if problem is None:
        return
    message = f"this test needs bubblewrap's sandbox: {problem}"
    if in_ci():
        pytest.fail(f"{message} (CI is set, so this is a failure, not a skip)", pytrace=False)
    pytest.skip(message)
