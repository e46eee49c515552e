"""The rules of the integrity analysis: the modules and names a solution must not use, dynamic
code, the course's own paths, the prefix of a flag line, and the notes that flags about functions
an assignment does not allow make for the learner and the instructor.

:mod:`autograder.checks.integrity` applies these rules to the student's code.
"""

from __future__ import annotations

import re

#: Every line :func:`~autograder.checks.integrity.check_integrity` prints starts with this.
FLAG_PREFIX = "AUTOGRADER-FLAG: "

#: Top-level modules a solution must not import.
FORBIDDEN_MODULES = {
    "rotations": "rotations (the course's reference package)",
    "autograder": "autograder (the course's grading code)",
    "importlib": "importlib (dynamic imports)",
}
#: Dotted names whose use is flagged (matched at the end of an attribute chain).
FORBIDDEN_NAMES = {
    "scipy.spatial.transform": "scipy's Rotation (scipy.spatial.transform)",
    "Rotation.from_matrix": "scipy's Rotation",
    "Rotation.from_quat": "scipy's Rotation",
    "Rotation.from_euler": "scipy's Rotation",
    "Rotation.from_rotvec": "scipy's Rotation",
}
DYNAMIC = {"exec", "eval", "compile", "__import__", "globals", "breakpoint"}
_COURSE_PATH = re.compile(r"(^|/)(solutions|rotations|autograder|gradebook\.db|\.\.)(/|$)")
_MODULE_TEXT = re.compile(r"^\s*(rotations|autograder)(\.\w+)*\s*$")


#: A flag that names a function the assignment does not allow (its closed-form tasks), with or
#: without the ``integrity: `` prefix of
#: :func:`~autograder.checks.integrity.static_flags`.
_NOT_ALLOWED = re.compile(r"(?:^|\s)uses (\S+) \(not allowed in this assignment\)$")


def _not_allowed(name: str) -> str:
    """The finding for ``name``, a function the assignment does not allow."""
    return f"uses {name} (not allowed in this assignment)"


def not_allowed_names(flags) -> list[str]:
    """The functions that ``flags`` name as not allowed in the assignment, each once."""
    return list(dict.fromkeys(m.group(1) for f in flags if (m := _NOT_ALLOWED.search(f))))


def closed_form_notes(flags) -> list[str]:
    """What the grader flags for the instructor about functions the assignment does not allow
    (a general inverse where a task asks for the closed form or derives it), said to the learner
    too: it costs no points by itself, and the task's test checks what the closed form is for."""
    names = not_allowed_names(flags)
    if not names:
        return []
    return [
        f"your code uses {', '.join(names)}, which this assignment does not allow where a "
        "task asks for the closed form or a derivation (see the notebook's 'Closed forms' "
        "paragraph): it is reported to your instructor and costs no points by itself; the "
        "task's test checks what the closed form is for"
    ]
