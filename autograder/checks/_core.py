"""The loop every check shares: call the student on each case, judge, report.

A check is :func:`run_check` with three ingredients:

* ``cases``: the inputs (:mod:`autograder.checks.cases`, :mod:`autograder.checks.cases_matrices`);
* ``reference``: the reference function of :mod:`rotations` giving the expected answer;
* ``judge(case, value, expected)``: returns ``None`` when ``value`` is right, else a
  :class:`Verdict` (what is wrong, the size of the error, the diagnosis).

On success the check prints one line, ``"<task>: <n> cases passed"``, and returns ``None``. On
failure it raises ``AssertionError`` with a message that shows the first failing input, what
came back, what was expected, and the diagnosis; the exception is raised ``from None`` so that a
learner sees the message, not the internals of the checks.
"""

from __future__ import annotations

import copy
import functools
import textwrap
import warnings
from dataclasses import dataclass

import numpy as np

from ..kernel.capture import Outcome
from ..kernel.capture import call_student as _call_directly
from . import diagnose, patterns
from .cases import Case
from .compare import matrix_error, worst_entry

__all__ = [
    "CheckFailed",
    "Failure",
    "Verdict",
    "call_student",
    "closed_form_note",
    "form_verdict",
    "format_value",
    "judge_array",
    "learner_facing",
    "run_check",
    "student_answer",
    "task_name",
]

#: At most this many other failing inputs are listed below the first one.
MAX_OTHER_FAILURES = 3


class CheckFailed(AssertionError):
    """An ``AssertionError`` raised by a check; its message is meant for the learner."""


def _short_traceback(shell, etype, value, tb, tb_offset=None):
    """IPython's handler of :class:`CheckFailed`: the traceback without the checks' frames
    (those that set ``__tracebackhide__``), so a learner sees the test cell and the message."""
    kept = []
    while tb is not None:
        if not tb.tb_frame.f_locals.get("__tracebackhide__"):
            kept.append(tb)
        tb = tb.tb_next
    for this, nxt in zip(kept, kept[1:] + [None], strict=True):
        this.tb_next = nxt
    shell.showtraceback((etype, value, kept[0] if kept else None), tb_offset=tb_offset)


def _install_short_tracebacks() -> None:
    """In a learner's IPython kernel, show check failures as the test cell and the message."""
    try:
        from IPython import get_ipython
    except ImportError:  # plain Python: nothing to do
        return
    shell = get_ipython()
    if shell is not None and not getattr(shell, "_rotations_short_tracebacks", False):
        shell.set_custom_exc((CheckFailed,), _short_traceback)
        shell._rotations_short_tracebacks = True


_install_short_tracebacks()


# ------------------------------------------------------------------------ the student boundary
class LocalBoundary:
    """How a check reaches the student's code in the learner's own kernel: directly.

    Every check touches student code in exactly two ways, and only through this object (see
    :func:`call_student` and :func:`student_answer`): it calls a student function on an input,
    or it reads a value the student computed. When grading, :mod:`autograder.grading` swaps in
    a boundary that records these requests as *probes* (planning, in the grader process), has
    the sandboxed kernel answer them with plain data, and replays the answers (judging, in the
    grader process again). For that to work a check must make the same sequence of requests
    whatever the student's answers are: never decide whether to call the student (or with what)
    from what an earlier call returned.
    """

    def call(self, func, args, kwargs) -> Outcome:
        return _call_directly(func, *args, **kwargs)

    def answer(self, value, name: str):
        return value


#: The boundary in force (grading replaces it for the duration of a check; see above).
BOUNDARY = LocalBoundary()


def call_student(func, *args, **kwargs) -> Outcome:
    """Call a student function ``func(*args, **kwargs)`` through the boundary; never raises.

    Returns an :class:`autograder.kernel.capture.Outcome` (value or exception, captured warnings and
    output). The arguments are deep-copied first, so a function that changes its input in place
    cannot change the next case.
    """
    return BOUNDARY.call(func, copy.deepcopy(args), copy.deepcopy(kwargs))


def student_answer(value, name: str):
    """A value the student computed (an answer variable, not a function), read through the
    boundary. Every check that takes an answer calls this once, first, on the argument."""
    return BOUNDARY.answer(value, name)


def learner_facing(check):
    """Decorator of every public check: a failure is re-raised from here, ``from None``.

    The traceback a learner sees then shows the test cell and the message only: the internals
    of the checks are cut (``from None``) and this wrapper's own frame is hidden
    (``__tracebackhide__``, honoured by IPython), and the message is the last thing printed.
    The check runs with warnings ignored and numpy floating-point errors silenced, so that
    computing a diagnosis (say, of a mistake that divides by zero) can never write to stderr,
    which would cost the test cell its points; the student's own calls are captured separately
    (:func:`autograder.kernel.capture.call_student`).
    """

    @functools.wraps(check)
    def wrapper(*args, **kwargs):
        __tracebackhide__ = True  # IPython (and pytest) leave this frame out of tracebacks
        try:
            with warnings.catch_warnings(), np.errstate(all="ignore"):
                warnings.simplefilter("ignore")
                return check(*args, **kwargs)
        except CheckFailed as failure:
            message = str(failure)
        raise CheckFailed(message) from None

    return wrapper


@dataclass
class Verdict:
    """Why one answer is wrong: ``problem`` (what), ``diagnosis`` (why, or None), ``error``
    (size of the numeric error, or None when the answer is not comparable), ``nan``."""

    problem: str
    diagnosis: str | None = None
    error: float | None = None
    nan: bool = False


@dataclass
class Failure:
    case: Case
    outcome: Outcome
    expected: object
    verdict: Verdict

    @property
    def error(self):
        return self.verdict.error

    @property
    def nan(self):
        return self.verdict.nan


def format_value(x, indent: str = "    ", precision: int = 6) -> str:
    """A value for a message: arrays with ``precision`` digits (tiny noise shown as 0)."""
    if isinstance(x, (bool, np.bool_)):
        return indent + str(bool(x))
    if isinstance(x, (float, int, np.floating, np.integer)):
        return indent + f"{float(x):.{precision}g}"
    if isinstance(x, tuple) and len(x) == 2 and any(isinstance(v, np.ndarray) for v in x):
        return "\n".join(format_value(v, indent, precision) for v in x)
    if isinstance(x, np.ndarray) or (
        isinstance(x, (list, tuple))
        and x
        and all(isinstance(v, (int, float, np.number, list, tuple, np.ndarray)) for v in x)
    ):
        try:
            arr = np.asarray(x, dtype=float)
        except (TypeError, ValueError):
            arr = None
        if arr is not None:
            with np.printoptions(
                precision=precision, suppress=True, threshold=40, edgeitems=2, linewidth=90
            ):
                text = np.array2string(arr, separator=", ")
            if not isinstance(x, np.ndarray):
                text = f"{type(x).__name__} {text}"
            return textwrap.indent(text, indent)
    text = repr(x)
    if len(text) > 400:
        text = text[:400] + " ..."
    return textwrap.indent(text, indent)


def task_name(student_fn, default: str) -> str:
    """The student's function name for messages, or ``default`` (for lambdas and partials)."""
    name = getattr(student_fn, "__name__", None)
    return name if isinstance(name, str) and name.isidentifier() else default


def form_verdict(value, expected, case: Case, what: str = "a numpy array") -> Verdict | None:
    """A verdict on the form of an answer: its type, its shape (``expected.shape``), NaN/inf."""
    expected = np.asarray(expected)
    problem = diagnose.type_problem(value, expected, what)
    if problem:
        return Verdict(problem)
    shape = diagnose.wrong_shape(value, expected, case)
    if shape:
        return Verdict(shape)
    nan = diagnose.nan_message(value, case)
    if nan:
        return Verdict(nan, nan=True)
    return None


def judge_array(
    value, expected, case: Case, alternatives=(), rotation: bool = True, atol: float | None = None
) -> Verdict | None:
    """Judge an answer that must be an ndarray equal to ``expected`` entry by entry.

    ``alternatives``: ``(message, candidate)`` pairs of known mistakes (see
    :func:`autograder.checks.diagnose.first_match`); the transpose is always tried when
    ``rotation``.
    """
    from .compare import MATRIX_ATOL

    atol = MATRIX_ATOL if atol is None else atol
    expected = np.asarray(expected)
    if isinstance(value, np.matrix):  # judged by its values: a (1, n) or (n, 1) row is a vector
        value = np.asarray(value)
        if expected.ndim == 1 and value.size == expected.size and 1 in value.shape:
            value = value.ravel()
    verdict = form_verdict(value, expected, case)
    if verdict is not None:
        return verdict
    err = matrix_error(value, expected)
    if err <= atol:
        return None
    idx, size = worst_entry(value, expected)
    where = f" at entry {list(idx)}" if idx else ""
    diagnosis = diagnose.low_precision(value) if err < 1e-2 else None
    if rotation and diagnosis is None:
        diagnosis = diagnose.transposed(value, expected, atol)
    diagnosis = diagnosis or diagnose.first_match(value, alternatives, atol=atol)
    if rotation and diagnosis is None:
        diagnosis = diagnose.not_a_rotation(value)
    return Verdict(f"wrong values: the largest difference is {size:.3g}{where}.", diagnosis, err)


def closed_form_note(student_fn, task: str, forbidden, purpose: str) -> None:
    """In the learner's own kernel, say it when ``student_fn`` uses a function the task's
    closed form replaces (``forbidden``: dotted names, ``numpy.linalg.inv``): the grader flags
    it for the instructor, it costs no points by itself, and the test checks ``purpose``.
    While grading it says nothing here (the grader reads the source, not this kernel)."""
    from .integrity import check_integrity, not_allowed_names

    if not isinstance(BOUNDARY, LocalBoundary) or not callable(student_fn):
        return
    used = not_allowed_names(check_integrity(student_fn, forbidden=list(forbidden), quiet=True))
    if used:
        print(
            f"{task_name(student_fn, task)}: note: this task asks for the closed form, and "
            f"your function uses {', '.join(used)}. That is reported to your "
            f"instructor and costs no points by itself; the test checks {purpose}."
        )


def _reference_value(reference, case: Case):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # e.g. GimbalLockWarning from the reference itself
        return reference(*case.args, **case.kwargs)


def _report(task: str, failures: list[Failure], n_cases: int, pattern: str | None) -> str:
    singles = [f for f in failures if not f.case.is_batch] or failures
    first = next((f for f in singles if f.verdict.diagnosis), singles[0])
    lines = [f"{task}: {len(failures)} of {n_cases} cases failed.", f"Input: {first.case.label}"]
    if first.outcome.raised:
        lines.append(f"Problem: {first.verdict.problem}")
    else:
        small = first.error is not None and first.error < 1e-5
        digits = 15 if small else 6
        lines += [
            "Your function returned:",
            format_value(first.outcome.value, precision=digits),
            "Expected:",
            format_value(first.expected, precision=digits),
            f"Problem: {first.verdict.problem}",
        ]
    diagnosis = pattern or first.verdict.diagnosis
    if diagnosis:
        lines.append(f"Diagnosis: {diagnosis}")
    others = [f for f in failures if f is not first]
    if others:
        lines.append("Other failing inputs:")
        for f in others[:MAX_OTHER_FAILURES]:
            extra = (
                f" -> {f.verdict.diagnosis}"
                if (f.verdict.diagnosis and f.verdict.diagnosis != diagnosis)
                else ""
            )
            lines.append(f"  - {f.case.label}: {f.verdict.problem}{extra}")
        if len(others) > MAX_OTHER_FAILURES:
            lines.append(f"  - ... and {len(others) - MAX_OTHER_FAILURES} more")
    return "\n".join(lines)


def run_check(
    task: str, student_fn, cases, reference, judge, extra_pattern=None, singular: str | None = None
) -> None:
    """Run ``student_fn`` on ``cases`` and compare with ``reference``; see the module docstring.

    ``extra_pattern(failures, cases)`` may return a diagnosis that explains all failures
    together (tried before the built-in patterns: not vectorised, NaN at singular inputs,
    precision loss). ``singular``: what to do at this task's singular inputs, said only when the
    failures are exactly those inputs (None: no such diagnosis, the values speak).
    """
    if not callable(student_fn):
        raise CheckFailed(
            f"{task}: expected a function, got {type(student_fn).__name__} {student_fn!r:.80}. "
            f"Pass the function itself (check_{task}({task})), without calling it."
        ) from None
    failures: list[Failure] = []
    n_warnings = 0
    for case in cases:
        expected = _reference_value(reference, case)
        outcome = call_student(student_fn, *case.args, **case.kwargs)
        n_warnings += len(outcome.warnings)
        if outcome.raised:
            if outcome.not_implemented:
                raise CheckFailed(diagnose.not_implemented_message(task)) from None
            verdict = Verdict(diagnose.exception_message(task, case, outcome.error))
        else:
            try:
                verdict = judge(case, outcome.value, expected)
            except Exception as exc:
                verdict = Verdict(
                    f"returned {type(outcome.value).__name__} "
                    f"{outcome.value!r:.80}, which cannot be compared with the "
                    f"expected answer ({type(exc).__name__}: {exc})."
                )
        if verdict is not None:
            failures.append(Failure(case, outcome, expected, verdict))
    if failures:
        pattern = patterns.float32_pattern(failures)
        if pattern is None and extra_pattern is not None:
            pattern = extra_pattern(failures, cases)
        pattern = (
            pattern
            or patterns.not_vectorised_pattern(failures, cases)
            or patterns.singular_nan_pattern(failures, singular)
            or patterns.precision_pattern(failures)
            or patterns.singular_pattern(failures, singular)
        )
        raise CheckFailed(_report(task, failures, len(cases), pattern)) from None
    note = ""
    if n_warnings:
        note = (
            f" (your function emitted {n_warnings} warning{'s' * (n_warnings != 1)}; "
            "they were captured and cost no points)"
        )
    print(f"{task}: {len(cases)} cases passed{note}")
