"""What bounds one sandbox as a whole, however many run at once (:class:`Budget`).

- **its own uid** (as root): ``RLIMIT_NPROC`` counts the tasks (processes and threads) of a
  real uid and is not enforced for root; one uid shared by every sandbox (``nobody``) would make
  each sandbox's budget depend on what the others, and anything else of that uid, were running
  (Linux < 5.14 counts a uid's tasks across user namespaces).  So each live sandbox claims a uid
  of its own from ``SANDBOX_UID_BASE`` on (a lock file per uid; a uid that still has processes
  is skipped).  bwrap is started without a user namespace (its uid 0 would be the real root),
  keeping only the capabilities to change uid; the launcher drops to the sandbox's uid and
  enters a new user namespace of its own.  As an ordinary user, bwrap makes the user namespace
  itself, and the count is per user namespace (Linux >= 5.14).  The limit is the tasks of that
  uid the launcher sees, plus what the kernel needs (``KERNEL_TASKS``), plus
  ``Limits.processes``.
- **its own cgroups** where they can be had (:func:`cgroup_support`: root and a writable
  cgroup v1 hierarchy, or cgroup v2 with the controllers delegated to the grader's cgroup): a
  ``pids`` cgroup refuses the task one before ``RLIMIT_NPROC`` would and counts the refusal
  (``pids.events``), and a ``memory`` cgroup bounds the resident memory of all its processes
  together to ``Limits.memory_mb`` (the kernel's OOM killer ends the biggest process past it;
  ``memory.events`` counts it).  Every process of the sandbox is born inside them (a shell
  joins them, then execs bwrap).
- **without a memory cgroup**, a watcher thread of the grader adds up the sandbox's memory
  (proportional set size) every ``WATCH_INTERVAL`` seconds and kills the whole sandbox past
  ``Limits.memory_mb``; the sandbox then gets at most ``UNCONTAINED_PROCESSES`` processes.

:func:`bounds_hit` tells which bound the sandbox ran into, after the kernel stopped.
"""

from __future__ import annotations

import contextlib
import fcntl
import itertools
import os
import stat
import tempfile
import threading
import time
from functools import lru_cache
from pathlib import Path

from .sandbox_launcher import KERNEL_TASKS, Limits, SandboxUnavailable
from .sandbox_procs import descendants, kill_and_wait

__all__ = [
    "SANDBOX_UID_BASE",
    "UNCONTAINED_PROCESSES",
    "WATCH_INTERVAL",
    "Budget",
    "bounds_hit",
    "cgroup_support",
]

#: The uids a sandbox runs as when the grader is root: one per live sandbox, claimed with a lock
#: file (``_claim_uid``), so that ``RLIMIT_NPROC`` (which counts the tasks of a uid) counts that
#: sandbox's tasks only, on every Linux version, however many sandboxes run at once.
SANDBOX_UID_BASE = 1_900_000_000
SANDBOX_UID_COUNT = 4096
#: Seconds between two looks of the memory watcher (used when no memory cgroup can be had).
WATCH_INTERVAL = 0.1
#: Processes a sandbox may start when no memory cgroup bounds its total: ``RLIMIT_AS`` holds
#: per process, so fewer processes keep what they can take between two looks of the watcher small.
UNCONTAINED_PROCESSES = 16


def _lock_dir() -> Path:
    """Root's folder of the uid locks (``/run/rotations-sandbox``, else one in TMPDIR), mode
    0700 and checked to be root's own folder (not a link another user planted)."""
    for base in ("/run", tempfile.gettempdir()):
        folder = Path(base) / "rotations-sandbox-uids"
        try:
            folder.mkdir(mode=0o700, exist_ok=True)
            info = os.lstat(folder)
        except OSError:
            continue
        if stat.S_ISDIR(info.st_mode) and info.st_uid == 0 and not info.st_mode & 0o077:
            return folder
    raise SandboxUnavailable(
        f"no private folder for the sandboxes' uid locks in /run or {tempfile.gettempdir()}"
    )


def _uid_has_processes(uid: int) -> bool:
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                if os.stat(f"/proc/{entry}").st_uid == uid:
                    return True
            except OSError:
                continue
    return False


def _claim_uid() -> tuple[int, int]:
    """(uid, lock fd): a uid of the reserved range that no live sandbox uses and no process
    has; the uid is this sandbox's until the fd is closed (by :func:`stop_kernel`, or by the
    end of the grader)."""
    folder = _lock_dir()
    for uid in range(SANDBOX_UID_BASE, SANDBOX_UID_BASE + SANDBOX_UID_COUNT):
        fd = os.open(
            folder / f"{uid}.lock", os.O_RDWR | os.O_CREAT | os.O_CLOEXEC | os.O_NOFOLLOW, 0o600
        )
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            os.close(fd)
            continue
        if _uid_has_processes(uid):  # a sandbox of a grader that died is still going away
            os.close(fd)
            continue
        return uid, fd
    raise SandboxUnavailable(f"all {SANDBOX_UID_COUNT} sandbox uids are in use")


def _own_cgroups() -> dict[str, Path]:
    """Controller ('memory', 'pids') -> the folder of this process's cgroup in which a child
    cgroup with that controller can be made: a cgroup v1 hierarchy of that controller, else
    the cgroup v2 tree when our cgroup enables it for its children."""
    try:
        own = [line.rstrip("\n").split(":", 2) for line in open("/proc/self/cgroup")]
        mounts = [line.split() for line in open("/proc/self/mountinfo")]
    except OSError:
        return {}
    found: dict[str, Path] = {}

    def folder(root: str, point: str, path: str) -> Path | None:
        if path != root and not path.startswith(root.rstrip("/") + "/"):
            return None  # our cgroup is outside what this mount shows
        return Path(point) / path[len(root) :].lstrip("/")

    for fields in mounts:
        sep = fields.index("-")
        fstype, options = fields[sep + 1], fields[sep + 3].split(",")
        root, point = fields[3], fields[4]
        for _, controllers, path in own:
            names = controllers.split(",") if controllers else []
            if fstype == "cgroup":
                for name in ("memory", "pids"):
                    if name in names and name in options and name not in found:
                        where = folder(root, point, path)
                        if where is not None and where.is_dir():
                            found[name] = where
            elif fstype == "cgroup2" and not controllers:
                where = folder(root, point, path)
                try:
                    enabled = (where / "cgroup.subtree_control").read_text().split()
                except (OSError, TypeError):
                    continue
                for name in ("memory", "pids"):
                    if name in enabled and name not in found:
                        found[name] = where
    return found


@lru_cache(maxsize=1)
def cgroup_support() -> dict[str, Path]:
    """The controllers whose child cgroups this grader can make (tried once per process):
    'memory' bounds a sandbox's memory as a whole, 'pids' its tasks; empty when none can be
    had (not root, a read-only /sys/fs/cgroup, cgroup v2 without the controllers delegated)."""
    usable = {}
    for name, parent in _own_cgroups().items():
        probe = parent / f"rotations-sandbox-probe-{os.getpid()}"
        try:
            probe.mkdir()
        except OSError:
            continue
        try:
            limit = (
                "memory.limit_in_bytes"
                if (probe / "memory.limit_in_bytes").exists()
                else ("memory.max" if name == "memory" else "pids.max")
            )
            if (probe / limit).exists():
                usable[name] = parent
        finally:
            with contextlib.suppress(OSError):
                probe.rmdir()
    return usable


class Budget:
    """What bounds one sandbox as a whole: its uid (as root), its cgroups, or the watcher."""

    _count = itertools.count()

    def __init__(self, limits: Limits, sandboxed: bool):
        self.limits = limits
        self.uid: int | None = None
        self._lock: int | None = None
        self.cgroups: dict[str, Path] = {}
        self.hit: set[str] = set()
        self._watcher: threading.Thread | None = None
        self._stop = threading.Event()
        if sandboxed and os.geteuid() == 0:
            self.uid, self._lock = _claim_uid()
        name = f"rotations-sandbox-{os.getpid()}-{next(self._count)}"
        for controller, parent in cgroup_support().items():
            folder = parent / name
            try:
                folder.mkdir()
                self.cgroups[controller] = folder
                self._set_limit(controller, folder)
            except OSError:
                self.cgroups.pop(controller, None)
                with contextlib.suppress(OSError):
                    folder.rmdir()

    def _set_limit(self, controller: str, folder: Path) -> None:
        if controller == "pids":
            (folder / "pids.max").write_text(str(self.pids_max))
            return
        total = self.limits.memory_mb << 20
        if (folder / "memory.limit_in_bytes").exists():  # cgroup v1
            (folder / "memory.limit_in_bytes").write_text(str(total))
            with contextlib.suppress(OSError):  # swap accounting may be off
                (folder / "memory.memsw.limit_in_bytes").write_text(str(total))
        else:
            (folder / "memory.max").write_text(str(total))
            with contextlib.suppress(OSError):
                (folder / "memory.swap.max").write_text("0")

    @property
    def processes(self) -> int:
        """``Limits.processes``, or fewer when no cgroup bounds the memory as a whole."""
        if "memory" in self.cgroups:
            return self.limits.processes
        return min(self.limits.processes, UNCONTAINED_PROCESSES)

    @property
    def pids_max(self) -> int:
        """Tasks of the cgroup: bwrap, the namespace's init, the kernel's own and the student's
        (one less than ``RLIMIT_NPROC`` allows, so the cgroup refuses first and counts it)."""
        return 2 + KERNEL_TASKS + self.processes

    def prefix(self) -> list[str]:
        """The command that puts itself into the cgroups, then runs the rest (bwrap): every
        process of the sandbox is born inside them."""
        procs = [str(folder / "cgroup.procs") for folder in self.cgroups.values()]
        if not procs:
            return []
        script = (
            'n=$1; shift; while [ "$n" -gt 0 ]; do echo $$ > "$1" || exit 125; '
            'shift; n=$((n-1)); done; exec "$@"'
        )
        return ["/bin/sh", "-c", script, "sh", str(len(procs)), *procs]

    def watch(self, root_pid: int) -> None:
        """Without a memory cgroup: a thread adds up the sandbox's memory (proportional set
        size, so pages shared between forked processes count once) every ``WATCH_INTERVAL``
        and kills the whole sandbox past ``Limits.memory_mb``."""
        if "memory" in self.cgroups:
            return
        total = self.limits.memory_mb << 20

        def run():
            while not self._stop.wait(WATCH_INTERVAL):
                procs = descendants(root_pid)
                if not procs:
                    return
                if sum(_pss(p) for p, _ in procs) > total:
                    self.hit.add("memory")
                    kill_and_wait(procs)
                    return

        self._watcher = threading.Thread(target=run, name="sandbox-memory-watcher", daemon=True)
        self._watcher.start()

    def _events(self) -> None:
        for controller, folder in self.cgroups.items():
            names = (
                (("memory.events", "oom_kill"), ("memory.oom_control", "oom_kill"))
                if controller == "memory"
                else (("pids.events", "max"),)
            )
            for file, key in names:
                try:
                    fields = dict(
                        line.split()
                        for line in (folder / file).read_text().splitlines()
                        if len(line.split()) == 2
                    )
                except (OSError, ValueError):
                    continue
                if int(fields.get(key, 0)) > 0:
                    self.hit.add("memory" if controller == "memory" else "processes")

    def close(self) -> None:
        """After the sandbox's processes are gone: what was hit, and nothing left behind."""
        self._stop.set()
        if self._watcher is not None and self._watcher is not threading.current_thread():
            self._watcher.join(timeout=5)
        self._events()
        for folder in self.cgroups.values():
            for _ in range(100):  # the last processes may still be leaving the cgroup
                try:
                    folder.rmdir()
                    break
                except FileNotFoundError:
                    break
                except OSError:
                    time.sleep(0.02)
        self.cgroups = {}
        if self._lock is not None:
            os.close(self._lock)
            self._lock = None


def _pss(pid: int) -> int:
    """Bytes of memory of ``pid``: its proportional set size (0 when it is gone)."""
    try:
        with open(f"/proc/{pid}/smaps_rollup") as f:
            for line in f:
                if line.startswith("Pss:"):
                    return int(line.split()[1]) << 10
    except (OSError, ValueError, IndexError):
        pass
    return 0


def bounds_hit(km) -> list[str]:
    """The row flags of the bounds the sandbox of ``km`` ran into as a whole, known after
    :func:`stop_kernel`: ``sandbox:memory-limit`` (its cgroup killed a process for memory, or
    the watcher stopped the sandbox), ``sandbox:process-limit`` (its cgroup refused a task)."""
    budget = getattr(km, "budget", None)
    names = {"memory": "sandbox:memory-limit", "processes": "sandbox:process-limit"}
    return sorted(names[h] for h in budget.hit) if budget is not None else []
