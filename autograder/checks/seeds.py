"""The seeds the checks' inputs are drawn from: a public one, and the instructor's private one.

``hidden=False`` (visible test cells) draws from the public seed :data:`PUBLIC_SEED`.
``hidden=True`` (hidden test cells) draws from the seed in the environment variable
``ROTATIONS_HIDDEN_SEED`` (any text). The repository is public and holds the solutions, so an
instructor who wants hidden cases nobody can read sets a private seed at grading time::

    ROTATIONS_HIDDEN_SEED="my private text" python -m autograder grade ...

When the variable is unset, :data:`DEFAULT_HIDDEN_SEED` is used: the hidden cases still differ
from the visible ones, but anyone who reads this file can reproduce them. While the grader
judges one student (:func:`grading_student`, in the grader's process only) the hidden cases
are drawn for that student and that version of their code.
"""

from __future__ import annotations

import contextlib
import hashlib
import hmac
import os

import numpy as np

__all__ = [
    "DEFAULT_HIDDEN_SEED",
    "HIDDEN_SEED_ENV",
    "PUBLIC_SEED",
    "grading_student",
    "hidden_seed",
    "rng",
]

#: Seed text of the visible (public) cases.
PUBLIC_SEED = "rotations-course-public-2024"
#: Environment variable holding the instructor's private seed for hidden cases.
HIDDEN_SEED_ENV = "ROTATIONS_HIDDEN_SEED"
#: Seed text of the hidden cases when ``ROTATIONS_HIDDEN_SEED`` is unset (public, documented).
DEFAULT_HIDDEN_SEED = "rotations-course-hidden-default"

#: Set by the grader (in its own process, never in a student's kernel) while it plans and judges
#: one student's test cells: the private seed, the student's id and a digest of their code.
_GRADING = {"seed": None, "student": None, "work": ""}


def hidden_seed() -> str:
    """The seed text of the hidden cases: the grader's, else ``$ROTATIONS_HIDDEN_SEED``, else the
    documented default."""
    return _GRADING["seed"] or os.environ.get(HIDDEN_SEED_ENV) or DEFAULT_HIDDEN_SEED


@contextlib.contextmanager
def grading_student(seed: str | None, student: str, work: str = ""):
    """Within this block hidden cases are drawn for ``student`` from ``seed`` (the grader's).

    Each student, and each version of a student's code (``work``, a digest of the submitted
    code), gets other hidden inputs (HMAC-SHA256 keyed by the seed, of the student id, the
    work and the topic): inputs one student prints are of no use to another, and inputs a
    submission recorded and printed into its feedback are of no use to the next submission,
    while the same notebook graded again gets the same cases. The seed itself never leaves the
    grader process.
    """
    saved = dict(_GRADING)
    _GRADING.update(seed=seed, student=student, work=work or "")
    try:
        yield
    finally:
        _GRADING.update(saved)


def rng(topic: str, hidden: bool = False) -> np.random.Generator:
    """A generator seeded from SHA-256(seed text | topic): deterministic, distinct per topic.

    Hidden cases while grading a student: HMAC-SHA256(seed, student | work | topic) instead.
    """
    if hidden and _GRADING["student"] is not None:
        message = f"{_GRADING['student']}|{_GRADING['work']}|{topic}"
        digest = hmac.new(
            hidden_seed().encode(), message.encode("utf-8", "surrogatepass"), hashlib.sha256
        ).digest()
    else:
        seed_text = hidden_seed() if hidden else PUBLIC_SEED
        digest = hashlib.sha256(f"{seed_text}|{topic}".encode()).digest()
    return np.random.default_rng(int.from_bytes(digest[:16], "little"))
