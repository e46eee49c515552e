"""The worker processes of a ``grade`` run: each grades one student at a time
(:func:`_grade_task`) and answers the parent through a pipe; a worker that dies or overruns
its hard time limit is killed with everything it started and replaced, and its student gets
an ``error`` or ``timeout`` row.  Workers die with the parent."""

from __future__ import annotations

import contextlib
import multiprocessing
import os
import signal
import sys
import time
from collections import deque
from multiprocessing.connection import wait
from pathlib import Path

from .feedback import render_html
from .notebook import grade_notebook
from .results import NotebookResult, not_graded
from .submission import prepare_submission, read_notebook_file

__all__ = ["run_workers"]


def _grade_task(info, task, opts, solutions, lib: Path) -> dict[str, NotebookResult]:
    reply = {}
    for nb, path in task["notebooks"].items():
        # short paths: the kernel's ipc sockets live in scratch (Unix sockets: <= 107 bytes)
        scratch = Path(task["scratch_root"]) / f"{task['index']}-{len(reply)}"
        try:
            student_nb = read_notebook_file(Path(path))
            prepare_submission(student_nb, info.sources[nb])
            result = grade_notebook(
                info, nb, task["student_id"], student_nb, scratch, opts, solutions[nb], lib
            )
            try:
                result.html = render_html(result.executed, opts.mathjax_url)
            except Exception as exc:
                result.html = None
                result.flags.append(f"no-feedback:{type(exc).__name__}")
            result.executed = dict(result.executed)  # plain data through the pipe
        except Exception as exc:
            result = not_graded(
                task["student_id"],
                info,
                nb,
                "error",
                ["autograder-error"],
                f"{type(exc).__name__}: {exc}"[:300],
            )
        reply[nb] = result
    return reply


def _die_with_parent(parent_end, parent_pid: int | None) -> None:
    """A worker must not outlive the grader (``kill -9`` of it, a crash): close our copy of the
    parent's end of the pipe (so a dead parent means EOF) and ask Linux for SIGKILL when the
    parent dies (the worker's sandboxes die with the worker)."""
    if parent_end is not None:
        parent_end.close()
    if sys.platform.startswith("linux"):
        import ctypes

        with contextlib.suppress(OSError, AttributeError):
            ctypes.CDLL(None, use_errno=True).prctl(1, signal.SIGKILL)  # PR_SET_PDEATHSIG
    if parent_pid is not None and os.getppid() != parent_pid:  # it died before the request
        os._exit(1)


def _worker_main(
    conn,
    info,
    opts,
    solutions,
    work: str,
    lib: str,
    log_path: str,
    parent_end=None,
    parent_pid: int | None = None,
) -> None:
    _die_with_parent(parent_end, parent_pid)
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # the parent stops us
    signal.signal(signal.SIGTERM, signal.SIG_DFL)  # not the parent's handler
    log = os.open(log_path, os.O_WRONLY | os.O_CREAT | os.O_APPEND, 0o600)
    os.dup2(log, 1)
    os.dup2(log, 2)
    os.close(log)
    while True:
        try:
            task = conn.recv()
        except EOFError:
            return
        if task is None:
            return
        conn.send(_grade_task(info, task, opts, solutions, Path(lib)))


def _kill_tree(proc) -> None:
    import psutil

    try:
        parent = psutil.Process(proc.pid)
        victims = parent.children(recursive=True) + [parent]
    except psutil.NoSuchProcess:
        victims = []
    for p in victims:
        with contextlib.suppress(psutil.NoSuchProcess):
            p.kill()
    psutil.wait_procs(victims, timeout=5)
    proc.join(timeout=5)


class _Slot:
    def __init__(self, index: int, spawn):
        self.index, self.spawn, self.generation = index, spawn, 0
        self.proc = self.conn = None
        self.task: dict | None = None
        self.started = 0.0
        self.start()

    def start(self) -> None:
        self.proc, self.conn = self.spawn(self.index, self.generation)
        self.generation += 1

    def restart(self) -> None:
        _kill_tree(self.proc)
        self.conn.close()
        self.task = None
        self.start()

    def stop(self) -> None:
        with contextlib.suppress(BrokenPipeError, OSError):
            self.conn.send(None)
        self.proc.join(timeout=10)
        if self.proc.is_alive():
            _kill_tree(self.proc)


def run_workers(info, tasks, opts, solutions, work: Path, lib: Path, on_done) -> None:
    """Grade ``tasks`` on ``opts.jobs`` worker processes; ``on_done(task, reply)`` per student."""
    ctx = multiprocessing.get_context("fork" if sys.platform.startswith("linux") else "spawn")

    def spawn(index: int, generation: int):
        parent_conn, child_conn = ctx.Pipe()
        log_path = work / f"worker{index}-{generation}.log"
        proc = ctx.Process(
            target=_worker_main,
            name=f"autograder-worker-{index}",
            daemon=True,
            args=(
                child_conn,
                info,
                opts,
                solutions,
                str(work),
                str(lib),
                str(log_path),
                parent_conn,
                os.getpid(),
            ),
        )
        proc.start()
        child_conn.close()
        return proc, parent_conn

    pending = deque(tasks)
    jobs = max(1, min(opts.jobs or os.cpu_count() or 1, len(tasks))) if tasks else 0
    slots = [_Slot(i, spawn) for i in range(jobs)]

    def failed(slot, status, flag, detail):
        return {
            nb: not_graded(
                slot.task["student_id"],
                info,
                nb,
                status,
                [flag],
                detail,
                time.perf_counter() - slot.started,
            )
            for nb in slot.task["notebooks"]
        }

    try:
        while pending or any(s.task for s in slots):
            for slot in slots:
                if slot.task is None and pending:
                    slot.task = pending.popleft()
                    slot.started = time.perf_counter()
                    slot.conn.send(slot.task)
            busy = [s for s in slots if s.task]
            ready = wait([s.conn for s in busy] + [s.proc.sentinel for s in busy], timeout=0.5)
            now = time.perf_counter()
            for slot in busy:
                if slot.conn in ready:
                    try:
                        reply = slot.conn.recv()
                    except (EOFError, OSError):
                        reply = None
                    if reply is not None:
                        task, slot.task = slot.task, None
                        on_done(task, reply)
                        continue
                if slot.proc.sentinel in ready or not slot.proc.is_alive():
                    task = slot.task
                    reply = failed(
                        slot,
                        "error",
                        "worker-died",
                        f"the grading process died (exit code {slot.proc.exitcode})",
                    )
                    slot.restart()
                    on_done(task, reply)
                elif now - slot.started > slot.task["hard_limit"]:
                    task = slot.task
                    reply = failed(
                        slot,
                        "timeout",
                        "hard-timeout",
                        f"grading took more than {task['hard_limit']:.0f} s",
                    )
                    slot.restart()
                    on_done(task, reply)
    finally:
        for slot in slots:
            if slot.task is None:
                slot.stop()
            else:
                _kill_tree(slot.proc)
