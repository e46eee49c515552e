"""Error carried forward: credit a later task that is right for the student's own earlier one.

A task that builds on an earlier function of the same assignment takes that function in its
check's ``uses={"name": function}`` argument. The check calls the earlier function on the same
inputs (unconditionally, before judging, so the sequence of calls never depends on what the
student returned) and, when the later answer is wrong against the reference but right for what
the student's own earlier function returned, passes it with the message (:func:`carried_message`)::

    identify_convention is right for your matrix_from_euler; matrix_from_euler is wrong: fix
    task 1 first (error carried forward: identify_convention keeps its points)

An earlier *answer* (a sympy matrix, a computed array) is read through the boundary the same way
(``uses={"R_xyz": R_xyz}``) and judged the same way.

That credit is given only when the earlier function's results are *valid* (for a function that
returns rotations: finite rotation matrices) and *depend on their input* (they are not all the
same), so a submission whose functions return zeros or the identity everywhere never scores,
and never when the earlier function is right (then the later one is simply wrong).
"""

from __future__ import annotations

import numpy as np

from ._core import CheckFailed, call_student

__all__ = ["Earlier", "carried_message", "earlier_function", "valid_values"]


def carried_message(
    task: str, name: str, fix: str | int | None, carried: int | None = None, n: int | None = None
) -> str:
    """The one message of error carried forward. ``fix``: the task number (or words such as
    "task 5 (a)") of the earlier answer ``name``; ``carried`` of ``n`` cases were judged with
    it (when only some were)."""
    where = (f"task {fix}" if isinstance(fix, int) else fix) or name
    count = (
        f"; {carried} of {n} cases were judged with your {name}"
        if carried is not None and n is not None and carried < n
        else ""
    )
    return (
        f"{task} is right for your {name}; {name} is wrong: fix {where} first (error "
        f"carried forward: {task} keeps its points{count})."
    )


class Earlier:
    """The outcomes of the student's earlier function on the inputs a check needs."""

    def __init__(self, name: str, task_number: int | str | None):
        self.name = name
        self.task_number = task_number
        self.values: dict = {}
        self.raised = False

    def call(self, fn, key, *args, **kwargs):
        """Call the earlier function through the boundary; remember its value under ``key``."""
        outcome = call_student(fn, *args, **kwargs)
        if outcome.raised:
            self.raised = True
            self.values[key] = None
        else:
            self.values[key] = outcome.value
        return self.values[key]

    def message(self, task: str, carried: int | None = None, n: int | None = None) -> str:
        return carried_message(task, self.name, self.task_number, carried, n)


def earlier_function(uses, name: str, check: str):
    """``uses[name]``: the student's earlier function (or None when ``uses`` lacks it)."""
    if uses is None:
        return None
    if not isinstance(uses, dict):
        raise CheckFailed(f"{check}: uses= must be a dict such as {{{name!r}: {name}}}.")
    fn = uses.get(name)
    if fn is None:
        return None
    if not callable(fn):
        raise CheckFailed(
            f"{check}: uses[{name!r}] must be your function {name} itself, got {type(fn).__name__}."
        )
    return fn


def rotation_like(value) -> bool:
    """True for a finite real array of 3x3 rotation matrices (to 1e-6)."""
    from rotations import is_rotation_matrix

    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        return False
    if arr.shape[-2:] != (3, 3) or not np.isfinite(arr).all():
        return False
    return bool(np.all(is_rotation_matrix(arr)))


def varying(values) -> bool:
    """True when the arrays in ``values`` are not all the same (input-dependent results)."""
    arrays = []
    for v in values:
        try:
            arrays.append(np.asarray(v, dtype=float))
        except (TypeError, ValueError):
            return False
    if len(arrays) < 2:
        return False
    first = arrays[0]
    return any(
        a.shape != first.shape or np.max(np.abs(a - first), initial=0.0) > 1e-9 for a in arrays[1:]
    )


def valid_values(values, shape=None) -> bool:
    """True when every value is a finite real array (of ``shape``, when given) and they are not
    all the same: an earlier answer that earns credit downstream must depend on its input."""
    arrays = []
    for v in values:
        try:
            a = np.asarray(v, dtype=float)
        except (TypeError, ValueError):
            return False
        if (shape is not None and a.shape != shape) or not np.isfinite(a).all():
            return False
        arrays.append(a)
    return varying(arrays)
