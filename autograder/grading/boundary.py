"""The boundaries through which the checks reach student code while grading
(:data:`autograder.checks._core.BOUNDARY`), in the grader process.

While a test cell is **planned**, the student's names are :class:`Placeholder` s and the plan
boundary (:class:`PlanBoundary`) records each request a check makes of one (a call with its
encoded inputs, or a value) as a probe, answering it with the model solution's function or
value. While it is **judged**, the judge boundary (:class:`JudgeBoundary`) answers the same
requests, in the same order, with the student's outcomes decoded from the kernel's plain data;
a request that was not planned, or has no outcome, raises :class:`NoResults`.
"""

from __future__ import annotations

import builtins
import contextlib
import threading

from ..kernel.capture import Outcome, call_student
from ..kernel.decode import DecodeError, Opaque, decode
from ..kernel.encode import encode

__all__ = [
    "JudgeBoundary",
    "NoResults",
    "PlanBoundary",
    "Placeholder",
    "behind",
    "checks_core",
    "preload_checks",
]


def checks_core():
    """:mod:`autograder.checks._core`, imported when a cell is first planned or judged: the
    checks import sympy and every concept's module, which splitting a cell or reading a
    cached plan does not need."""
    from ..checks import _core

    return _core


def preload_checks() -> threading.Thread:
    """Import the checks in a background thread (started while the student's kernel runs, so
    that the import and the kernel's work overlap); the judge waits for it on first use."""
    thread = threading.Thread(target=checks_core, name="preload-checks", daemon=True)
    thread.start()
    return thread


class NoResults(BaseException):
    """A check asked for a student outcome that did not come back from the kernel.

    A ``BaseException``, so that no ``except Exception`` inside a check can swallow it."""


class Placeholder:
    """Stands for a student's object (function or value) named ``name`` in a test cell."""

    def __init__(self, name: str):
        self.__name__ = name
        self._name = name

    def __call__(self, *args, **kwargs):  # only ever called through the boundary
        raise NoResults(f"{self._name} was called outside the boundary")

    def __repr__(self) -> str:
        return self._name


_PENDING = Opaque("pending", "<not known while planning>")


class PlanBoundary:
    """Records the probes of a test cell and answers them with the model solution."""

    def __init__(self, solution: dict):
        self.solution, self.probes = solution, []

    def call(self, func, args, kwargs):
        if not isinstance(func, Placeholder):
            return call_student(func, *args, **kwargs)  # a function of the test cell itself
        self.probes.append(
            {
                "kind": "call",
                "name": func._name,
                "args": encode(tuple(args)),
                "kwargs": encode(dict(kwargs)),
            }
        )
        model = self.solution.get(func._name)
        if callable(model):
            return call_student(model, *args, **kwargs)
        return Outcome(value=_PENDING)

    def answer(self, value, name):
        if not isinstance(value, Placeholder):
            return value
        self.probes.append({"kind": "value", "name": value._name})
        return self.solution.get(value._name, _PENDING)


class _StudentError(Exception):
    """An exception the student's code raised in the kernel (type name kept for messages)."""


_BUILTIN_ERRORS = {
    name: getattr(builtins, name)
    for name in dir(builtins)
    if isinstance(getattr(builtins, name), type) and issubclass(getattr(builtins, name), Exception)
}


def _rebuild_error(data: dict) -> BaseException:
    name, message = str(data.get("type", "Exception")), str(data.get("message", ""))
    if data.get("not_implemented"):
        return NotImplementedError(message)
    cls = _BUILTIN_ERRORS.get(name)
    if cls is not None and cls not in (NotImplementedError,):
        try:
            return cls(message)
        except Exception:
            pass
    safe = name if name.isidentifier() else "Exception"
    return type(safe, (_StudentError,), {})(message)


class JudgeBoundary:
    """Replays the planned probes of a test cell with the student's outcomes."""

    def __init__(self, plan, outcomes: list | None):
        self.probes, self.outcomes = plan.probes, outcomes
        self.starts = list(plan.starts) + [len(plan.probes)]
        self.pos = self.end = 0

    def statement(self, number: int) -> None:
        """Each top-level statement replays its own planned span of probes."""
        self.pos, self.end = self.starts[number], self.starts[number + 1]

    def _next(self, kind: str, name: str, args=None, kwargs=None) -> dict:
        i = self.pos
        self.pos += 1
        if i >= self.end:
            raise NoResults(
                "the check asked for more results than it planned (a check whose "
                "requests depend on the answers)"
            )
        planned = self.probes[i]
        if (
            planned["kind"] != kind
            or planned["name"] != name
            or (
                kind == "call"
                and (
                    planned["args"] != encode(tuple(args))
                    or planned["kwargs"] != encode(dict(kwargs))
                )
            )
        ):
            raise NoResults(f"request {i} of the check differs from the plan")
        if self.outcomes is None or i >= len(self.outcomes):
            raise NoResults("no result came back from your kernel")
        got = self.outcomes[i]
        if not isinstance(got, dict):
            raise NoResults("malformed result from your kernel")
        return got

    def call(self, func, args, kwargs):
        if not isinstance(func, Placeholder):
            return call_student(func, *args, **kwargs)
        got = self._next("call", func._name, args, kwargs)
        if got.get("missing"):
            return Outcome(
                error=NameError(
                    f"name {func._name!r} is not defined: run the cell "
                    "that defines it (and check its spelling)"
                )
            )
        if "not_callable" in got:
            return Outcome(
                error=TypeError(f"{func._name} is a {got['not_callable']!s:.40}, not a function")
            )
        n = got.get("n_warnings", 0)
        outcome = Outcome(
            warnings=[None] * (n if isinstance(n, int) and 0 <= n < 10**6 else 0),
            stdout=str(got.get("stdout", ""))[:2000],
            stderr=str(got.get("stderr", ""))[:2000],
        )
        if isinstance(got.get("error"), dict):
            outcome.error = _rebuild_error(got["error"])
            return outcome
        try:
            outcome.value = decode(got.get("value"))
        except DecodeError as exc:
            outcome.value = Opaque("unreadable", f"<a result that could not be read: {exc}>")
        return outcome

    def answer(self, value, name):
        if not isinstance(value, Placeholder):
            return value
        got = self._next("value", value._name)
        if got.get("missing"):
            raise checks_core().CheckFailed(
                f"{value._name}: not defined. Run the cell that "
                f"assigns {value._name} (and check its spelling)."
            )
        try:
            return decode(got.get("value"))
        except DecodeError as exc:
            raise checks_core().CheckFailed(
                f"{value._name}: your answer could not be read ({exc})."
            ) from None


@contextlib.contextmanager
def behind(boundary):
    core = checks_core()
    saved = core.BOUNDARY
    core.BOUNDARY = boundary
    try:
        yield
    finally:
        core.BOUNDARY = saved
