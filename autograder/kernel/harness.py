"""What a test cell runs in the student's kernel while grading: answer the grader's probes.

The grader replaces each test cell of the notebook it runs by::

    import autograder.kernel.harness as _h; _h.run_probes('<json>')

where the JSON holds the cell's ``grade_id`` and its *probes*, planned in the grader process by
running the cell's checks there (:mod:`autograder.grading.judge`):

* ``{"kind": "call", "name": "rot_x", "args": [...], "kwargs": {...}}``: call the student's
  ``rot_x`` on these (encoded) inputs, with warnings, stdout and stderr captured;
* ``{"kind": "value", "name": "y_B"}``: the value of the student's variable ``y_B``.

:func:`run_probes` looks each name up in the notebook's namespace, evaluates the probes in order
and displays one output of type :data:`MIME` holding the encoded outcomes. That is all: the
harness does not know the expected answers or the points, and whatever the student's code does
to it, the only way to score is to return right answers for the grader's inputs.
"""

from __future__ import annotations

import json
import sys

from .capture import call_student
from .decode import decode
from .encode import encode

__all__ = ["MIME", "answer_probe", "run_probes"]

#: The MIME type of the output that carries a test cell's outcomes to the grader.
MIME = "application/vnd.rotations.outcomes+json"
#: Captured text kept per probe (characters).
MAX_CAPTURED = 2000


def _namespace() -> dict:
    try:
        from IPython import get_ipython

        shell = get_ipython()
    except ImportError:  # pragma: no cover - run outside IPython (tests)
        shell = None
    if shell is not None:
        return shell.user_ns
    return sys.modules["__main__"].__dict__


def _error(exc: BaseException) -> dict:
    try:
        message = str(exc)
    except Exception:
        message = "<unprintable>"
    return {
        "type": type(exc).__name__[:100],
        "message": message[:1000],
        "not_implemented": isinstance(exc, NotImplementedError),
    }


def answer_probe(probe: dict, ns: dict) -> dict:
    """The outcome of one probe in namespace ``ns`` (plain data; never raises)."""
    name = probe.get("name")
    if not isinstance(name, str) or name not in ns:
        return {"missing": True}
    obj = ns[name]
    if probe.get("kind") == "value":
        return {"value": encode(obj)}
    if not callable(obj):
        return {"not_callable": type(obj).__name__}
    try:
        args = decode(probe.get("args", []))
        kwargs = decode(probe.get("kwargs", {"$": "d", "v": []}))
    except Exception as exc:
        return {"error": _error(exc)}
    outcome = call_student(obj, *args, **kwargs)
    out = {
        "n_warnings": len(outcome.warnings),
        "warnings": [str(w.message)[:200] for w in outcome.warnings[:3]],
        "stdout": outcome.stdout[:MAX_CAPTURED],
        "stderr": outcome.stderr[:MAX_CAPTURED],
    }
    if outcome.raised:
        out["error"] = _error(outcome.error)
    else:
        out["value"] = encode(outcome.value)
    return out


def run_probes(spec: str) -> None:
    """Answer the probes of one test cell (``spec``: JSON text) and display the outcomes."""
    from IPython.display import display

    plan = json.loads(spec)
    ns = _namespace()
    outcomes = [answer_probe(p, ns) for p in plan.get("probes", [])]
    display({MIME: {"cell": plan.get("cell"), "outcomes": outcomes}}, raw=True)
