"""What runs inside the sandbox: the launcher, the limits it sets and the kernel's environment.

The launcher (:data:`LAUNCHER`, run by the sandbox's Python with ``-I -S``) is the last step
before the kernel: as root it hands the home to the sandbox's uid, drops to it and makes a user
namespace of its own; then no new privileges, the ``setrlimit`` bounds of :class:`Limits`
(``RLIMIT_NPROC`` counting :data:`KERNEL_TASKS`), and ``exec`` of the kernel with the
environment of :func:`kernel_env`, built from nothing. :class:`SandboxUnavailable` is what the
sandbox raises when it cannot be made. The bubblewrap command line around the launcher is
:mod:`autograder.grading.sandbox_bwrap`.
"""

from __future__ import annotations

import os
import sys
from dataclasses import asdict, dataclass
from pathlib import Path

__all__ = ["KERNEL_TASKS", "LAUNCHER", "Limits", "SandboxUnavailable", "kernel_env"]

#: Tasks an idle ipykernel needs: 12 in ipykernel 7.4 (main, IOPub, Heartbeat, Control,
#: Shell channel, history saving, two pipe watchers, four of ZMQ and Python) plus 1 for the
#: threads it starts while it runs a cell.
KERNEL_TASKS = 13


@dataclass
class Limits:
    """Resource limits of one student's kernel (all configurable; defaults below).

    memory_mb:   address space of the kernel process (``RLIMIT_AS``).  The kernel itself, with
                 numpy, sympy and matplotlib loaded, takes a fraction of the default, which
                 leaves the student most of it; a 4 GB numpy allocation raises ``MemoryError``.
    cpu_seconds: CPU time of each process (``RLIMIT_CPU``); past it the kernel is killed
                 by ``SIGXCPU`` (bwrap then exits with 152), or ``SIGKILL`` a second later if
                 it catches that.  Wall time is the caller's cell timeout, not this.
    processes:   processes and threads the sandbox may start beyond what the kernel needs
                 (``RLIMIT_NPROC``); past it ``fork`` and ``Thread.start`` fail (``EAGAIN``).
    file_mb:     largest file the kernel may write (``RLIMIT_FSIZE``); past it ``write``
                 fails with ``EFBIG`` (Python ignores ``SIGXFSZ``).
    output_kb:   stdout/stderr/display text kept per cell; enforced by the grader's client,
                 carried here so that one object holds every limit.
    tmp_mb:      size of the sandbox's private ``/tmp`` and of its ``/dev/shm`` (tmpfs, each;
                 their pages are memory that ``RLIMIT_AS`` does not count, hence small).
    scratch_mb:  size of the student's writable home (``HOME``, a tmpfs holding a copy of the
                 notebook): one student filling it touches nobody else's.
    """

    memory_mb: int = 2048
    cpu_seconds: int = 600
    processes: int = 64
    file_mb: int = 64
    output_kb: int = 256
    tmp_mb: int = 64
    scratch_mb: int = 256

    def __post_init__(self):
        for name, value in asdict(self).items():
            if not isinstance(value, int) or isinstance(value, bool) or value <= 0:
                raise ValueError(f"Limits.{name} must be a positive whole number, got {value!r}")


class SandboxUnavailable(RuntimeError):
    """bubblewrap is missing or cannot make a sandbox on this machine (the message says why)."""


# The launcher runs inside the sandbox (python -I -S: standard library only, no site, nothing
# from the environment), as the last step before the kernel: drop root, new user namespace,
# no new privileges, limits, then exec the kernel with the environment built by kernel_env.
LAUNCHER = r"""
import ctypes, json, os, resource, sys
cfg = json.loads(sys.argv[1])
libc = ctypes.CDLL(None, use_errno=True)
def ok(ret, what):
    if ret != 0:
        err = ctypes.get_errno()
        raise OSError(err, f"sandbox launcher: {what}: {os.strerror(err)}")
def own_tasks():  # tasks of our uid that we can see (those in inner user namespaces count too)
    uid, n = os.getuid(), 0
    for pid in os.listdir("/proc"):
        if not pid.isdigit():
            continue
        try:
            with open(f"/proc/{pid}/status") as f:
                status = dict(line.split(":", 1) for line in f if ":" in line)
        except OSError:
            continue
        if int(status["Uid"].split()[0]) == uid:
            n += int(status["Threads"])
    return n
drop = cfg["drop_to"]
if drop:
    uid, gid = drop
    for top, dirs, files in os.walk(cfg["home"]):  # the student's copies are the student's
        for name in [top] + [os.path.join(top, n) for n in dirs + files]:
            os.lchown(name, uid, gid)
    os.setgroups([])
    os.setgid(gid)
    os.setuid(uid)
    ok(libc.unshare(0x10000000), "unshare(CLONE_NEWUSER)")
    ok(libc.prctl(4, 1, 0, 0, 0), "prctl(PR_SET_DUMPABLE)")
    for name, text in (("setgroups", "deny"), ("uid_map", f"{uid} {uid} 1"),
                       ("gid_map", f"{gid} {gid} 1")):
        with open(f"/proc/self/{name}", "w") as f:
            f.write(text)
    base = 1
else:
    base = own_tasks()
os.chdir(cfg["cwd"])
ok(libc.prctl(38, 1, 0, 0, 0), "prctl(PR_SET_NO_NEW_PRIVS)")
lim = cfg["limits"]
for name, value in (("RLIMIT_AS", lim["memory_mb"] << 20), ("RLIMIT_CPU", lim["cpu_seconds"]),
                    ("RLIMIT_NPROC", base + cfg["kernel_tasks"] + lim["processes"]),
                    ("RLIMIT_FSIZE", lim["file_mb"] << 20), ("RLIMIT_CORE", 0)):
    # CPU: SIGXCPU at the limit (tells the cause), SIGKILL a second later if it is caught
    hard = value + 1 if name == "RLIMIT_CPU" else value
    resource.setrlimit(getattr(resource, name), (value, hard))
os.execve(cfg["argv"][0], cfg["argv"], cfg["env"])
"""


def kernel_env(
    scratch: Path | str, env: dict | None = None, tmp: str = "/tmp", python: str | None = None
) -> dict[str, str]:
    """The kernel's whole environment, built from nothing: what a kernel needs, then ``env``.

    Nothing comes from the grader's own environment.  Caches and configuration of IPython,
    Jupyter and matplotlib go to ``tmp`` (the sandbox's private ``/tmp``; a fresh folder for
    an unsandboxed kernel), so ``scratch`` keeps only what the student writes; ``HOME`` is
    ``scratch`` (the sandbox's ``HOME``).  ``python``: the kernel's Python (its folder comes
    first on ``PATH``), by default the grader's.
    """
    base = {
        "PATH": f"{os.path.dirname(python or sys.executable)}:/usr/local/bin:/usr/bin:/bin",
        "HOME": str(scratch),
        "LANG": "C.UTF-8",
        "TMPDIR": tmp,
        "MPLBACKEND": "Agg",
        "MPLCONFIGDIR": f"{tmp}/matplotlib",
        "IPYTHONDIR": f"{tmp}/ipython",
        "JUPYTER_CONFIG_DIR": f"{tmp}/jupyter",
        "JUPYTER_DATA_DIR": f"{tmp}/jupyter/data",
        "JUPYTER_RUNTIME_DIR": f"{tmp}/jupyter/runtime",
        "XDG_CACHE_HOME": f"{tmp}/cache",
        "XDG_CONFIG_HOME": f"{tmp}/config",
        "PYTHONNOUSERSITE": "1",
        "PYTHONDONTWRITEBYTECODE": "1",
        "PYTHONUNBUFFERED": "1",
        "PYDEVD_DISABLE_FILE_VALIDATION": "1",
        # one thread per numerical library, and few malloc arenas: threads then cost little
        # address space under RLIMIT_AS
        "OPENBLAS_NUM_THREADS": "1",
        "OMP_NUM_THREADS": "1",
        "MKL_NUM_THREADS": "1",
        "NUMEXPR_NUM_THREADS": "1",
        "VECLIB_MAXIMUM_THREADS": "1",
        "BLIS_NUM_THREADS": "1",
        "MALLOC_ARENA_MAX": "2",
    }
    base.update({str(k): str(v) for k, v in (env or {}).items()})
    base.pop("JPY_PARENT_PID", None)  # in a PID namespace, ipykernel would think its parent died
    return base
