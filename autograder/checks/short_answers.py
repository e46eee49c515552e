"""Helpers of the lectures' short-answer checks (``check_<question>`` in the topic modules).

Diagnoses are printed in a notebook's output column, which shows about 88 characters; these
helpers fold them to 76 (``"Diagnosis: "`` comes in front).
"""

from __future__ import annotations

import textwrap

__all__ = ["why", "wrong"]

WIDTH = 76


def wrong(*pairs):
    """The ``wrong=`` argument of :func:`judge_number`: ``(message, value)`` pairs, folded."""
    return tuple((textwrap.fill(message, WIDTH), value) for message, value in pairs)


def why(reasons: dict[str, str]) -> dict[str, str]:
    """The ``why=`` argument of :func:`judge_choice`, folded."""
    return {key: textwrap.fill(text, WIDTH) for key, text in reasons.items()}
