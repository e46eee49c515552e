"""What the grader reads in ``/proc`` about a student's kernel and the processes it started.

A process is named by (pid, start time): a pid alone may be reused by a later process, so a
kill or a wait checks the start time first. Every file read here is readable by anyone.
"""

from __future__ import annotations

import os
import signal
import time

__all__ = [
    "children_map",
    "descendants",
    "kill_and_wait",
    "namespace_init",
    "proc_state",
    "start_time",
]


def start_time(pid: int) -> str | None:
    """Field 22 of /proc/PID/stat (start time): tells a process from a later one with its pid."""
    try:
        with open(f"/proc/{pid}/stat") as f:
            stat = f.read()
    except OSError:
        return None
    return stat.rsplit(")", 1)[1].split()[19]


def proc_state(pid: int) -> str | None:
    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().rsplit(")", 1)[1].split()[0]
    except OSError:
        return None


def children_map() -> dict[int, list[int]]:
    children: dict[int, list[int]] = {}
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                with open(f"/proc/{entry}/stat") as f:
                    ppid = int(f.read().rsplit(")", 1)[1].split()[1])
            except (OSError, IndexError, ValueError):
                continue
            children.setdefault(ppid, []).append(int(entry))
    return children


def descendants(pid: int) -> list[tuple[int, str]]:
    """``pid`` and all its descendants, as (pid, start time)."""
    children, out, todo = children_map(), [], [pid]
    while todo:
        p = todo.pop()
        start = start_time(p)
        if start is not None:
            out.append((p, start))
        todo.extend(children.get(p, []))
    return out


def namespace_init(bwrap_pid: int) -> tuple[int, str] | None:
    """(host pid, start time) of PID 1 of the sandbox: bwrap's descendant that is 1 in its
    namespace (``NSpid: <host pid> 1`` in /proc/PID/status, readable by anyone)."""
    for p, start in descendants(bwrap_pid):
        try:
            with open(f"/proc/{p}/status") as f:
                nspid = next(line for line in f if line.startswith("NSpid:")).split()[1:]
        except (OSError, StopIteration):
            continue
        if len(nspid) >= 2 and nspid[-1] == "1":
            return p, start
    return None


def kill_and_wait(procs: list[tuple[int, str]], timeout: float = 10.0) -> None:
    """SIGKILL each (pid, start time) still alive, and wait until each is gone or a zombie
    (a namespace's init becomes a zombie only after every process of its namespace is gone)."""
    for p, start in procs:
        if start_time(p) == start:
            try:
                os.kill(p, signal.SIGKILL)
            except ProcessLookupError:
                pass
    deadline = time.monotonic() + timeout
    for p, start in procs:
        while start_time(p) == start and proc_state(p) not in (None, "Z", "X"):
            if time.monotonic() > deadline:
                raise RuntimeError(f"process {p} of a student's kernel survived SIGKILL")
            time.sleep(0.01)
