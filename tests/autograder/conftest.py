"""Fixtures of the grading tests (helpers: ``graded_class.py``, ``grading_corpus.py``)."""

import pytest

from tests.autograder import graded_class
from tests.autograder.grading_corpus import Corpus


@pytest.fixture(scope="module")
def corpus() -> Corpus:
    """Submissions of assignment 00 (rotation matrices), built from its source and release."""
    return graded_class.corpus()
