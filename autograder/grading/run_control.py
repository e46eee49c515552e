"""One ``grade`` run per OUT folder (:func:`out_lock`); how a run stops (SIGTERM as Ctrl-C, and
both deferred while nbgrader works in this process); how it writes a file of OUT (whole or not
at all: :func:`replace_file`)."""

from __future__ import annotations

import contextlib
import os
import signal
import tempfile
import time
from pathlib import Path

from ..course import UsageError

__all__ = ["LOCK_FILE", "out_lock", "replace_file", "stops_deferred", "terminate_as_interrupt"]


#: The lock file of an OUT folder that a ``grade`` run is writing (it holds the run's pid).
LOCK_FILE = ".autograder.lock"


@contextlib.contextmanager
def out_lock(out: Path):
    """Hold OUT for one ``grade`` run: a second run on the same OUT stops at once with a
    message naming the running one (its pid, from the lock file) instead of replacing the
    working folder under it.  The lock is the kernel's (``flock``), so a run that was killed
    holds nothing."""
    import fcntl

    path = out / LOCK_FILE
    fd = os.open(path, os.O_RDWR | os.O_CREAT | os.O_NOFOLLOW, 0o644)
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            holder = os.pread(fd, 200, 0).decode("utf-8", "replace").split()
            pid = holder[0] if holder else "?"
            raise UsageError(
                f"{out} is being graded by another run (pid {pid}, lock file "
                f"{path}); wait for it to finish, or grade into another --out"
            ) from None
        os.ftruncate(fd, 0)
        os.pwrite(fd, f"{os.getpid()} {time.strftime('%Y-%m-%dT%H:%M:%S')}\n".encode(), 0)
        yield path
    finally:
        os.close(fd)  # releases the lock; the file stays (removing it would race a waiter)


@contextlib.contextmanager
def terminate_as_interrupt():
    """SIGTERM (a scheduler, ``kill``) ends the run as Ctrl-C does: the workers and their
    sandboxes are stopped and the students' scratch is removed by the ``finally`` clauses on
    the way out; what was recorded stays recorded."""
    if _in_main_thread():

        def handler(signum, frame):
            raise KeyboardInterrupt(f"signal {signum}")

        previous = signal.signal(signal.SIGTERM, handler)
        try:
            yield
        finally:
            signal.signal(signal.SIGTERM, previous)
    else:
        yield


@contextlib.contextmanager
def stops_deferred():
    """Within the block, Ctrl-C and SIGTERM wait (they are delivered when it ends): for work
    done in this process by code that would swallow the interrupt and report a failure of its
    own (nbgrader's in-process ``generate_assignment``)."""
    stops = {signal.SIGINT, signal.SIGTERM}
    if not _in_main_thread():
        yield
        return
    previous = signal.pthread_sigmask(signal.SIG_BLOCK, stops)
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, previous)


def _in_main_thread() -> bool:
    import threading

    return threading.current_thread() is threading.main_thread()


def replace_file(path: Path, text: str) -> None:
    """Write ``path`` atomically: a failure (a full disk) leaves the previous file whole."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        os.fchmod(fd, 0o644)  # readable as a plainly written file would be
        with os.fdopen(fd, "w", encoding="utf-8", newline="") as fh:
            fh.write(text)
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise
