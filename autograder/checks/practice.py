"""Ungraded practice inside the lectures: run a check on a learner's answer, never raise.

A lecture's "check yourself" question stores the learner's answer in a variable (``None`` until
answered) and calls::

    from autograder.checks import practice, check_rot_x
    practice(check_rot_x, my_rot_x)

``practice`` runs the same check as the assignments and prints its message: the one-line success,
or the diagnosis of a wrong answer, or "not answered yet". It returns a :class:`Passed` (true
when the check passed, equal to True or False) that shows nothing in a notebook, so the cell's
output is the verdict alone, and it never raises, so a lecture still runs top to bottom (Run All,
CI) with its questions unanswered.
"""

from __future__ import annotations

import textwrap

from ._core import CheckFailed

__all__ = ["Passed", "practice"]


#: Width of a printed line: what a notebook column shows without wrapping mid-word.
WIDTH = 88


def _say(text: str) -> None:
    """Print ``text`` with its long lines wrapped at word boundaries to :data:`WIDTH`
    (indentation kept), so no line of a verdict is broken in the middle of a word."""
    out = []
    for line in text.splitlines() or [""]:
        if len(line) <= WIDTH:
            out.append(line)
            continue
        indent = line[: len(line) - len(line.lstrip())]
        out.extend(
            textwrap.wrap(
                line,
                WIDTH,
                initial_indent="",
                subsequent_indent=indent + "  ",
                break_long_words=False,
                break_on_hyphens=False,
            )
        )
    print("\n".join(out))


class Passed:
    """The outcome of :func:`practice`: true when the check passed; equal to True or False.

    As the last line of a cell it displays nothing (``_ipython_display_``), so a learner reads
    the printed verdict and not a stray ``False`` under it.
    """

    __slots__ = ("value",)

    def __init__(self, value: bool):
        self.value = bool(value)

    def __bool__(self) -> bool:
        return self.value

    def __eq__(self, other) -> bool:
        return self.value == bool(other) if isinstance(other, (bool, Passed)) else NotImplemented

    def __hash__(self) -> int:
        return hash(self.value)

    def __repr__(self) -> str:
        return f"Passed({self.value})"

    def _ipython_display_(self) -> None:  # the printed verdict says it all
        return None


def practice(check, *args, **kwargs) -> Passed:
    """Run ``check(*args, **kwargs)``; print its verdict; true when it passed."""
    if args and args[0] is None:
        _say(
            "Not answered yet: replace None with your answer in the cell above, run it, "
            "then run this cell again."
        )
        return Passed(False)
    try:
        check(*args, **kwargs)
    except CheckFailed as failure:
        text = str(failure)
        if "not implemented yet" in text:
            _say(
                "Not answered yet: write your code in the cell above (delete the "
                "`raise NotImplementedError()` line), run it, then run this cell again."
            )
        else:
            _say("Not yet right:\n" + text)
        return Passed(False)
    print("Well done.")
    return Passed(True)
