"""Run one call of a student's function with its warnings, stdout and stderr captured.

Why: nbgrader scores a test cell 0 as soon as anything reaches stderr, even when every
assertion of the cell passes (``nbgrader/utils.py: determine_grade``). A correct function that
triggers a numpy ``RuntimeWarning`` or emits its own ``UserWarning`` (say, a gimbal-lock
warning) must not lose its points, so every call a check makes to student code goes through
:func:`call_student`:

* warnings are recorded (``warnings.catch_warnings(record=True)``), never shown;
* ``sys.stdout`` and ``sys.stderr`` are redirected into buffers;
* the file descriptors 1 and 2 are redirected too, so output written below Python
  (``os.write(2, ...)``, C extensions) cannot reach the notebook either;
* numpy floating-point errors are reported as warnings (``np.errstate(all="warn")``) and so
  are recorded like any other warning;
* an exception raised by the student's code is caught and returned, so that the check can say
  which input raised what (:class:`Outcome`).

What was captured is kept on the :class:`Outcome` so that a check can mention it ("your function
printed 2 lines"), but it is never written to the real stderr.
"""

from __future__ import annotations

import contextlib
import io
import os
import sys
import tempfile
import warnings
from dataclasses import dataclass, field

import numpy as np

__all__ = ["Outcome", "call_student", "quiet"]


@dataclass
class Outcome:
    """What one call of student code did.

    ``value`` is the return value (``None`` when it raised), ``error`` the exception it raised
    (``None`` when it returned), ``warnings`` the list of ``warnings.WarningMessage`` it emitted,
    ``stdout``/``stderr`` the text it printed.
    """

    value: object = None
    error: BaseException | None = None
    warnings: list = field(default_factory=list)
    stdout: str = ""
    stderr: str = ""

    @property
    def raised(self) -> bool:
        return self.error is not None

    @property
    def not_implemented(self) -> bool:
        """True when the call raised ``NotImplementedError`` (an untouched exercise stub)."""
        return isinstance(self.error, NotImplementedError)


@contextlib.contextmanager
def _fd_redirected(fd: int):
    """Point the OS-level file descriptor ``fd`` at a temporary file; yield a reader."""
    try:
        saved = os.dup(fd)
    except OSError:  # no such descriptor (embedded interpreters): nothing to redirect
        yield lambda: ""
        return
    with tempfile.TemporaryFile(mode="w+b") as tmp:
        os.dup2(tmp.fileno(), fd)

        def read() -> str:
            tmp.seek(0)
            return tmp.read().decode("utf-8", "replace")

        try:
            yield read
        finally:
            os.dup2(saved, fd)
            os.close(saved)


def _flush_std() -> None:
    for stream in (sys.stdout, sys.stderr, sys.__stdout__, sys.__stderr__):
        with contextlib.suppress(Exception):
            stream.flush()


@contextlib.contextmanager
def quiet():
    """Context manager: capture warnings, Python-level and fd-level stdout/stderr.

    Yields an :class:`Outcome` whose ``warnings``, ``stdout`` and ``stderr`` are filled in when
    the block ends (``value``/``error`` are left to the caller).
    """
    outcome = Outcome()
    out_buf, err_buf = io.StringIO(), io.StringIO()
    _flush_std()
    with contextlib.ExitStack() as stack:
        read_fd1 = stack.enter_context(_fd_redirected(1))
        read_fd2 = stack.enter_context(_fd_redirected(2))
        stack.enter_context(contextlib.redirect_stdout(out_buf))
        stack.enter_context(contextlib.redirect_stderr(err_buf))
        caught = stack.enter_context(warnings.catch_warnings(record=True))
        warnings.simplefilter("always")
        stack.enter_context(np.errstate(all="warn"))
        try:
            yield outcome
        finally:
            _flush_std()
            outcome.warnings = list(caught)
            outcome.stdout = out_buf.getvalue() + read_fd1()
            outcome.stderr = err_buf.getvalue() + read_fd2()


def call_student(func, *args, **kwargs) -> Outcome:
    """Call ``func(*args, **kwargs)`` with everything it could emit captured; never raises.

    Returns an :class:`Outcome`. ``KeyboardInterrupt`` is not swallowed (an interrupted or
    timed-out cell must stop); every other exception, ``SystemExit`` included, is returned in
    ``Outcome.error``.
    """
    with quiet() as outcome:
        try:
            outcome.value = func(*args, **kwargs)
        except KeyboardInterrupt:
            raise
        except BaseException as exc:
            outcome.error = exc
    return outcome
