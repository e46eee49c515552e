"""The sandbox every student's kernel runs in while it is graded: bubblewrap (``bwrap``) on Linux.

``start_kernel(scratch, limits)`` starts an ipykernel that

- sees a read-only root made of ``/usr``, ``/bin``, ``/lib*``, ``/etc``, the grader's Python
  (a venv at ``VENV``, ``/opt/venv``, the installation it was made from at its own path), the
  read-only folders the caller asks for (``extra_ro``, copied into a read-only tmpfs), and its
  home ``HOME`` (``/home/student``): a tmpfs of ``Limits.scratch_mb`` holding copies of the
  regular files of the host's ``scratch`` folder (the student's notebook), the only writable
  place but ``/tmp``.  The host's ``scratch`` is not mounted: what the kernel writes never
  reaches the host and is gone with the kernel, and no path of OUT is mounted.  SUBMISSIONS,
  OUT, other students, the gradebook, ``solutions/`` and ``rotations/`` are simply not there
  (the venv's editable install of rotation-course points at the repository, which is not
  bound, so ``import rotations`` fails);
- has a private ``/tmp`` (a tmpfs of ``Limits.tmp_mb``), a new ``/proc`` of its own PID
  namespace and a minimal ``/dev``;
- has no network (new network namespace: only its own loopback, with nothing listening); the
  grader talks to it over ZMQ's ``ipc`` transport, with the connection file and the sockets in
  a fresh runtime folder ``/tmp/rotations-kernel-XXXX`` bound at its own path (as root, the
  kernel's uid may write there only until the kernel is ready);
- has an environment built from nothing (:func:`kernel_env`): no variable of the grader
  (``ROTATIONS_HIDDEN_SEED``, ``JPY_PARENT_PID``, ...) reaches it;
- runs in its own PID namespace with ``--die-with-parent``: :func:`stop_kernel` kills the
  namespace's init, and the Linux kernel then kills every process in it, detached ones too;
- is bounded by ``setrlimit`` set by a small launcher inside the sandbox just before it execs
  the kernel: address space (``RLIMIT_AS``), CPU seconds (``RLIMIT_CPU``, per process), tasks
  (``RLIMIT_NPROC``) and file size (``RLIMIT_FSIZE``); no core files.

Each sandbox is bounded as a whole, however many run at once (``_Budget``):

- **its own uid** (as root): ``RLIMIT_NPROC`` counts the tasks (processes and threads) of a
  real uid and is not enforced for root; one uid shared by every sandbox (``nobody``) made each
  sandbox's budget depend on what the others, and anything else of that uid, were running
  (Linux < 5.14 counts a uid's tasks across user namespaces).  So each live sandbox claims a uid
  of its own from ``SANDBOX_UID_BASE`` on (a lock file per uid; a uid that still has processes
  is skipped).  bwrap is started without a user namespace (its uid 0 would be the real root),
  keeping only the capabilities to change uid; the launcher drops to the sandbox's uid and
  enters a new user namespace of its own.  The scratch folder is handed to that uid
  (``lchown -R``).  As an ordinary user, bwrap makes the user namespace itself, and the count is
  per user namespace (Linux >= 5.14).  The limit is the tasks of that uid the launcher sees (1
  as root, 2 in bwrap's namespace), plus what the kernel needs (``KERNEL_TASKS``), plus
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

:func:`bounds_hit` tells which bound the sandbox ran into, after :func:`stop_kernel`.

Measured here (2 shared cores under a load of 4 to 7, ipykernel 7.4, bubblewrap 0.8.0):

- the sandbox's fixed cost: bwrap plus the launcher take a median 45-60 ms (min 18 ms) more than
  starting ``python -I -S`` bare; ``benchmark_start(9)``: a ready kernel in 0.80 s sandboxed,
  0.79 s bare (jupyter_client's default), 0.91 s with ``sandbox=False`` (IPython's history
  database on disk rather than on the sandbox's tmpfs), stop 0.11 s each: the sandbox costs
  +0.01 s per kernel, less than the load's noise;
- the kernel's address space: 0.22 GB idle, 0.43 GB with numpy, sympy and matplotlib loaded and
  a figure drawn, given ``MALLOC_ARENA_MAX=2`` (glibc's default, 8 arenas per core, reserves
  64 MB per thread and makes it 1.1 GB); hence ``memory_mb = 2048``: 1.6 GB left for the student.

For the caller:

- ``RLIMIT_AS`` and ``RLIMIT_CPU`` hold per process; the memory of the whole sandbox is the
  cgroup's or the watcher's (see above).  ``file_mb`` bounds one file, not how many the kernel
  writes into scratch.
- What the kernel can still read about the host: the bind mounts in ``/proc/self/mountinfo``
  (and bwrap's command line, ``/proc/1/cmdline``) name the host folders of the Python
  installation and of the venv (a bind shows its source's path within its file system; so do
  the venv's own files, e.g. its scripts' ``#!`` lines) and the runtime folder; no folder of
  OUT, SUBMISSIONS or the student's scratch.
- Without the sandbox the kernel works in ``scratch`` itself, which is then hostile after the
  kernel: it may hold symbolic links (to anything on the host), FIFOs and many files.  Read
  only regular files without following links (``O_NOFOLLOW``), and never write there as the
  grader.
- The sandbox dies with the *thread* that started it (``--die-with-parent``).
- ``extra_ro`` destinations must lie outside ``/usr``, ``/etc`` and the Python folders.

``sandbox=False`` starts the same kernel (same environment, launcher and limits) without bwrap,
for ``--no-sandbox``: no file system, network or PID isolation, and as root no process limit.
:func:`stop_kernel` then kills the kernel's process tree; a process that left that tree (a
double fork) survives it.
"""

from __future__ import annotations

import contextlib
import fcntl
import itertools
import json
import os
import shutil
import signal
import stat
import statistics
import subprocess
import sys
import tempfile
import threading
import time
from dataclasses import asdict, dataclass
from functools import lru_cache
from pathlib import Path

from jupyter_client import BlockingKernelClient, KernelManager
from jupyter_client.kernelspec import KernelSpec

#: The uid of the probe that tells whether a sandbox can be made (``nobody`` on Debian); the
#: kernels run as uids of their own (``SANDBOX_UID_BASE``).
PROBE_UID = 65534

#: Tasks an idle ipykernel needs: 12 in ipykernel 7.4 (main, IOPub, Heartbeat, Control,
#: Shell channel, history saving, two pipe watchers, four of ZMQ and Python) plus 1 for the
#: threads it starts while it runs a cell.
KERNEL_TASKS = 13

#: Connection file and ZMQ ipc socket prefix, in the kernel's runtime folder (a fresh temporary
#: folder of the grader, bound at the same path: the grader reaches the sockets there).
CONNECTION_FILE = "kernel.json"
IPC_PREFIX = "ipc"
#: The student's home in the sandbox: a tmpfs of ``Limits.scratch_mb`` holding the files of the
#: host's scratch folder (copied in, so no host path of it is mounted).
HOME = "/home/student"
#: Where a virtual environment of the grader's Python is bound in the sandbox.
VENV = "/opt/venv"

INSTALL_HINT = ("install it with `apt-get install bubblewrap` (Debian, Ubuntu; `dnf install "
                "bubblewrap` on Fedora)")

_SUN_PATH_MAX = 107  # longest path of a Unix socket (sockaddr_un.sun_path, 108 with the NUL)


@dataclass
class Limits:
    """Resource limits of one student's kernel (all configurable; defaults below).

    memory_mb:   address space of the kernel process (``RLIMIT_AS``).  The kernel itself takes
                 about 0.43 GB with numpy, sympy and matplotlib loaded, so 2048 leaves the
                 student 1.6 GB; a 4 GB numpy allocation raises ``MemoryError``.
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
_LAUNCHER = r"""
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


def kernel_env(scratch: Path | str, env: dict | None = None, tmp: str = "/tmp",
               python: str | None = None) -> dict[str, str]:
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


def _bwrap() -> str | None:
    """bubblewrap as found on the grader's PATH."""
    return shutil.which("bwrap")


def _in_venv() -> bool:
    return sys.prefix != sys.base_prefix


def inside_python() -> str:
    """The grader's Python as the sandbox sees it: a venv at ``VENV``, else where it is."""
    if _in_venv():
        return f"{VENV}/bin/{os.path.basename(sys.executable)}"
    return sys.executable


def _python_roots() -> list[tuple[str, str]]:
    """(host, inside) folders the kernel's Python needs: the venv (at ``VENV``) and the
    installation it was made from (at its own path)."""
    exe_root = os.path.dirname(os.path.dirname(os.path.realpath(sys.executable)))
    roots: list[tuple[str, str]] = []
    if _in_venv():
        roots.append((os.path.realpath(sys.prefix), VENV))
    bases = {os.path.realpath(p) for p in (sys.base_prefix, sys.base_exec_prefix)}
    if not _in_venv():
        bases |= {os.path.realpath(sys.prefix), exe_root}
    for p in sorted(bases):
        if p in ("/", "/usr") or p.startswith("/usr/"):
            continue  # bound anyway
        if not any(p.startswith(h + "/") or p == h for h, _ in roots):
            roots.append((p, p))
    return roots


def _bwrap_argv(bwrap: str, limits: Limits, as_root: bool, runtime: Path,
                files: list[tuple[int, str]], ro_folders: list[str]) -> list[str]:
    """bwrap's command line: a root of read-only binds, the student's tmpfs home, the
    read-only tmpfs folders ``ro_folders``, ``files`` (fd, path inside) copied in, and the
    kernel's runtime folder bound read-write at its own path."""
    argv = [bwrap, "--die-with-parent", "--new-session", "--clearenv"]
    if as_root:
        # no user namespace (its uid 0 would be the real root, exempt from RLIMIT_NPROC): the
        # launcher keeps only the capabilities to hand the home to the sandbox's uid and to
        # drop to it, then makes its own
        argv += ["--unshare-ipc", "--unshare-pid", "--unshare-net", "--unshare-uts",
                 "--unshare-cgroup-try", "--cap-drop", "ALL", "--cap-add", "CAP_CHOWN",
                 "--cap-add", "CAP_SETUID", "--cap-add", "CAP_SETGID"]
    else:
        argv += ["--unshare-all", "--unshare-user", "--disable-userns"]
    for top in ("/bin", "/sbin", "/lib", "/lib32", "/lib64", "/libx32"):
        if os.path.islink(top):
            argv += ["--symlink", os.readlink(top), top]
        elif os.path.isdir(top):
            argv += ["--ro-bind", top, top]
    argv += ["--ro-bind", "/usr", "/usr", "--ro-bind", "/etc", "/etc",
             "--proc", "/proc", "--dev", "/dev", "--remount-ro", "/dev",
             "--perms", "1777", "--size", str(limits.tmp_mb << 20), "--tmpfs", "/dev/shm",
             "--perms", "1777", "--size", str(limits.tmp_mb << 20), "--tmpfs", "/tmp",
             "--size", str(limits.scratch_mb << 20), "--tmpfs", HOME]
    binds = [("--ro-bind", host, inside) for host, inside in _python_roots()]
    binds += [("--tmpfs", None, folder) for folder in ro_folders]
    binds.append(("--bind", str(runtime), str(runtime)))
    bound = {"/usr", "/etc", "/proc", "/dev"}  # trees bwrap cannot make folders in
    made = {"/tmp", HOME}
    for option, source, dest in binds:
        # the folders leading to a bind would be made by bwrap with mode 0700 (as root): make
        # them 0555, so that the sandbox's uid can pass through them but not write there
        parts = Path(dest).parts
        for i in range(2, len(parts)):
            ancestor = str(Path(*parts[:i]))
            inside_bound = any(ancestor == b or ancestor.startswith(b + "/") for b in bound)
            if ancestor not in made and not inside_bound:
                argv += ["--perms", "0555", "--dir", ancestor]
                made.add(ancestor)
        argv += [option, dest] if source is None else [option, source, dest]
        bound.add(dest)
    for fd, dest in files:
        argv += ["--perms", "0644", "--file", str(fd), dest]
    for folder in ro_folders:
        argv += ["--remount-ro", folder]
    argv += ["--remount-ro", "/", "--chdir", "/"]  # the folders made above: read-only too
    return argv


def _regular_files(folder: Path, inside: str, top_only: bool) -> list[tuple[Path, str]]:
    """(host file, path inside) of the regular files of ``folder`` (links are not followed,
    FIFOs and the like skipped); ``top_only``: not its subfolders."""
    found = []
    for dirpath, dirnames, filenames in os.walk(folder):
        if top_only:
            dirnames.clear()
        dirnames[:] = [d for d in dirnames if d != "__pycache__"]
        for name in sorted(filenames):
            path = Path(dirpath, name)
            if stat.S_ISREG(os.lstat(path).st_mode):
                found.append((path, str(Path(inside, path.relative_to(folder)))))
    return found


def _open_files(pairs: list[tuple[Path, str]]) -> list[tuple[int, str]]:
    fds = []
    try:
        for path, dest in pairs:
            fds.append((os.open(path, os.O_RDONLY | os.O_NOFOLLOW | os.O_CLOEXEC), dest))
    except BaseException:
        for fd, _ in fds:
            os.close(fd)
        raise
    return fds


# -- the sandbox's budget: a uid of its own, cgroups, the memory watcher ------------------------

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
    raise SandboxUnavailable("no private folder for the sandboxes' uid locks in /run or "
                             f"{tempfile.gettempdir()}")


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
        fd = os.open(folder / f"{uid}.lock", os.O_RDWR | os.O_CREAT | os.O_CLOEXEC
                     | os.O_NOFOLLOW, 0o600)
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
        return Path(point) / path[len(root):].lstrip("/")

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
            limit = "memory.limit_in_bytes" if (probe / "memory.limit_in_bytes").exists() \
                else ("memory.max" if name == "memory" else "pids.max")
            if (probe / limit).exists():
                usable[name] = parent
        finally:
            with contextlib.suppress(OSError):
                probe.rmdir()
    return usable


class _Budget:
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
        script = ('n=$1; shift; while [ "$n" -gt 0 ]; do echo $$ > "$1" || exit 125; '
                  'shift; n=$((n-1)); done; exec "$@"')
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
                procs = _descendants(root_pid)
                if not procs:
                    return
                if sum(_pss(p) for p, _ in procs) > total:
                    self.hit.add("memory")
                    _kill_and_wait(procs)
                    return

        self._watcher = threading.Thread(target=run, name="sandbox-memory-watcher",
                                         daemon=True)
        self._watcher.start()

    def _events(self) -> None:
        for controller, folder in self.cgroups.items():
            names = (("memory.events", "oom_kill"), ("memory.oom_control", "oom_kill")) \
                if controller == "memory" else (("pids.events", "max"),)
            for file, key in names:
                try:
                    fields = dict(line.split() for line in (folder / file).read_text()
                                  .splitlines() if len(line.split()) == 2)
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


class SandboxedKernelManager(KernelManager):
    """A ``KernelManager`` whose kernel command is the sandbox (or plain launcher) built by
    :func:`start_kernel`; the connection file is handed to the sandbox's uid when needed."""

    def __init__(self, *, launch_prefix: list[str], launcher_cfg: dict,
                 owner: tuple[int, int] | None, sandboxed: bool, limits: Limits,
                 python: str, kernel_args: list[str], **kwargs):
        super().__init__(**kwargs)
        # the command is ours (format_kernel_cmd): no kernel spec is looked up on disk
        self._kernel_spec = KernelSpec(argv=[python, "-m", "ipykernel_launcher"],
                                       display_name="Python 3 (ipykernel)", language="python")
        self._kernel_args = kernel_args
        self._launch_prefix = launch_prefix
        self._launcher_cfg = launcher_cfg
        self._owner = owner
        self._python = python
        self.sandboxed = sandboxed
        self.limits = limits
        self.home = launcher_cfg["cwd"]  # the student's folder, as the kernel sees it
        self.budget: _Budget | None = None
        self._sandbox_init: tuple[int, str] | None = None  # (host pid, start time) of PID 1
        self._sandbox_client: BlockingKernelClient | None = None
        self._private_tmp: str | None = None  # the unsandboxed kernel's /tmp
        self._runtime: str | None = None  # connection file and sockets

    def format_kernel_cmd(self, extra_arguments=None) -> list[str]:
        cfg = dict(self._launcher_cfg)
        # parent_handle=1: "my parent is an init", so no parent poller (in a PID namespace it
        # would see parent pid 1 and quit) and no "Ctrl-C will not work" banner
        cfg["argv"] = [self._python, "-m", "ipykernel_launcher", "-f", self.connection_file,
                       "--IPKernelApp.parent_handle=1", *self._kernel_args]
        return self._launch_prefix + [self._python, "-I", "-S", "-c", _LAUNCHER,
                                      json.dumps(cfg)]

    def write_connection_file(self, **kwargs) -> None:
        super().write_connection_file(**kwargs)
        if self._owner is not None:
            os.chown(self.connection_file, *self._owner, follow_symlinks=False)


def _runtime_folder() -> Path:
    """A fresh folder for the kernel's connection file and sockets, with a short path that
    names nothing of the grader's (``/tmp/rotations-kernel-XXXX``)."""
    base = "/tmp" if os.path.isdir("/tmp") and os.access("/tmp", os.W_OK) else None
    return Path(tempfile.mkdtemp(prefix="rotations-kernel-", dir=base))


def start_kernel(scratch: Path, limits: Limits, sandbox: bool = True, env: dict | None = None,
                 extra_ro: dict[Path, Path] | None = None, *, startup_timeout: float = 60.0,
                 log: Path | None = None, display_types: list[str] | None = None
                 ) -> tuple[KernelManager, BlockingKernelClient]:
    """Start an ipykernel for the student whose files are in ``scratch``; returns a started
    jupyter_client KernelManager and a started, ready blocking client.

    Sandboxed, the regular files at the top of ``scratch`` are copied into the sandbox's home
    (``HOME``, a tmpfs of ``Limits.scratch_mb``: the only writable place but ``/tmp``), and
    ``scratch`` itself is not mounted: nothing the kernel writes reaches the host, and what it
    wrote is gone with it.  ``extra_ro`` (host folder -> folder in the sandbox) is copied in the
    same way, read-only (e.g. a harness on ``PYTHONPATH``, given in ``env``, which is added to
    :func:`kernel_env`).  ``sandbox=False``: the same kernel, environment and limits without
    bwrap, in ``scratch`` itself (see the module's docstring).  The kernel's stdout/stderr
    (and bwrap's messages) go to ``log`` if given, else to ours.  ``display_types``: the only
    MIME types the kernel's display formatters compute (IPython's ``active_types``; e.g.
    ``["text/plain"]`` when no output is shown to anyone: no figure or LaTeX is rendered).  Raises
    :class:`SandboxUnavailable` when ``sandbox`` and bwrap cannot be used, and ``RuntimeError``
    when the kernel does not become ready within ``startup_timeout``.
    """
    scratch = Path(scratch).resolve(strict=True)
    if not scratch.is_dir():
        raise NotADirectoryError(f"scratch must be a folder: {scratch}")
    as_root = os.geteuid() == 0
    owner = None
    if sandbox:
        problem = sandbox_available()
        if problem:
            raise SandboxUnavailable(problem)
    budget = _Budget(limits, sandbox)
    runtime = _runtime_folder()
    fds: list[tuple[int, str]] = []
    try:
        if len(os.fsencode(str(runtime / IPC_PREFIX))) + 2 > _SUN_PATH_MAX:
            raise ValueError(f"the kernel's sockets in {runtime} would have too long a path "
                             f"(at most {_SUN_PATH_MAX} bytes): set a shorter TMPDIR")
        if sandbox:
            pairs = _regular_files(scratch, HOME, top_only=True)
            for host, inside in (extra_ro or {}).items():
                pairs += _regular_files(Path(host).resolve(strict=True), str(inside), False)
            fds = _open_files(pairs)
            prefix = budget.prefix() + _bwrap_argv(
                _bwrap(), limits, as_root, runtime, fds,
                [str(inside) for inside in (extra_ro or {}).values()])
            if as_root:
                owner = (budget.uid, budget.uid)
                os.chown(runtime, *owner)  # the kernel makes its sockets there
            home, tmp, python = HOME, None, inside_python()
        else:
            prefix = budget.prefix()
            tmp = tempfile.mkdtemp(prefix="kernel-tmp-")  # removed by stop_kernel
            home, python = str(scratch), sys.executable
    except BaseException:
        for fd, _ in fds:
            os.close(fd)
        budget.close()
        shutil.rmtree(runtime, ignore_errors=True)
        raise
    cfg = {"drop_to": list(owner) if owner else None, "home": home,
           "limits": {**asdict(limits), "processes": budget.processes},
           "kernel_tasks": KERNEL_TASKS,
           "env": kernel_env(home, env, tmp or "/tmp", python), "cwd": home}
    km = SandboxedKernelManager(launch_prefix=prefix, launcher_cfg=cfg, owner=owner,
                                sandboxed=sandbox, limits=limits, python=python,
                                kernel_args=[f"--DisplayFormatter.active_types={t}"
                                             for t in display_types or ()],
                                transport="ipc", ip=str(runtime / IPC_PREFIX),
                                connection_file=str(runtime / CONNECTION_FILE))
    km._private_tmp = tmp
    km._runtime = str(runtime)
    km.budget = budget
    # the kernel's output goes to a file in the runtime folder (its path names nothing of the
    # grader's: the kernel can read where its stdout goes), appended to ``log`` when it stops
    km._log = (runtime / "kernel.log", Path(log)) if log is not None else None
    out = open(runtime / "kernel.log", "ab") if log is not None else None  # noqa: SIM115
    try:
        km.start_kernel(env={"PATH": "/usr/bin:/bin"}, cwd="/" if sandbox else str(scratch),
                        pass_fds=[fd for fd, _ in fds],
                        **({"stdout": out, "stderr": subprocess.STDOUT} if out else {}))
        budget.watch(km.provisioner.pid)
    except BaseException:
        stop_kernel(km)
        raise
    finally:
        for fd, _ in fds:
            os.close(fd)
        if out is not None:
            out.close()
    kc = km.blocking_client()
    km._sandbox_client = kc
    kc.start_channels()
    try:
        kc.wait_for_ready(timeout=startup_timeout)
    except (RuntimeError, TimeoutError) as exc:
        stop_kernel(km)
        where = f" (see {log})" if log else ""
        raise RuntimeError(f"the {'sandboxed ' if sandbox else ''}kernel did not start{where}: "
                           f"{exc}") from exc
    if owner is not None:  # the sockets are made: the kernel may write nothing more there
        os.chown(runtime, 0, 0)
        os.chmod(runtime, 0o755)
    if sandbox:
        km._sandbox_init = _namespace_init(km.provisioner.pid)
    return km, kc


def stop_kernel(km) -> None:
    """Kill the kernel and everything it started (nothing outlives it).

    Sandboxed: kill the PID namespace's init, whereupon Linux kills every process in the
    namespace, and wait until it has.  Without a sandbox: kill the kernel's process tree.
    Also stops the client made by :func:`start_kernel`.  Safe to call twice.
    """
    kc = getattr(km, "_sandbox_client", None)
    if kc is not None:
        kc.stop_channels()
        km._sandbox_client = None
    provisioner = getattr(km, "provisioner", None)
    pid = getattr(provisioner, "pid", None)
    tree = _descendants(pid) if pid and not getattr(km, "sandboxed", False) else []
    try:
        if km.has_kernel:
            km.shutdown_kernel(now=True)
    except Exception:  # noqa: BLE001 (a kernel already gone; the kills below still run)
        pass
    init = getattr(km, "_sandbox_init", None)
    if init is not None:
        _kill_and_wait([init])
        km._sandbox_init = None
    _kill_and_wait(tree)
    budget = getattr(km, "budget", None)
    if budget is not None:
        budget.close()
    km.cleanup_resources()
    logs = getattr(km, "_log", None)
    if logs is not None:
        km._log = None
        with contextlib.suppress(OSError), open(logs[0], "rb") as src, open(logs[1], "ab") as dst:
            shutil.copyfileobj(src, dst)
    for attr in ("_private_tmp", "_runtime"):
        folder = getattr(km, attr, None)
        if folder:
            shutil.rmtree(folder, ignore_errors=True)
            setattr(km, attr, None)


# -- /proc helpers ----------------------------------------------------------------------------

def _start_time(pid: int) -> str | None:
    """Field 22 of /proc/PID/stat (start time): tells a process from a later one with its pid."""
    try:
        with open(f"/proc/{pid}/stat") as f:
            stat = f.read()
    except OSError:
        return None
    return stat.rsplit(")", 1)[1].split()[19]


def _state(pid: int) -> str | None:
    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().rsplit(")", 1)[1].split()[0]
    except OSError:
        return None


def _children_map() -> dict[int, list[int]]:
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


def _descendants(pid: int) -> list[tuple[int, str]]:
    """``pid`` and all its descendants, as (pid, start time)."""
    children, out, todo = _children_map(), [], [pid]
    while todo:
        p = todo.pop()
        start = _start_time(p)
        if start is not None:
            out.append((p, start))
        todo.extend(children.get(p, []))
    return out


def _namespace_init(bwrap_pid: int) -> tuple[int, str] | None:
    """(host pid, start time) of PID 1 of the sandbox: bwrap's descendant that is 1 in its
    namespace (``NSpid: <host pid> 1`` in /proc/PID/status, readable by anyone)."""
    for p, start in _descendants(bwrap_pid):
        try:
            with open(f"/proc/{p}/status") as f:
                nspid = next(line for line in f if line.startswith("NSpid:")).split()[1:]
        except (OSError, StopIteration):
            continue
        if len(nspid) >= 2 and nspid[-1] == "1":
            return p, start
    return None


def _kill_and_wait(procs: list[tuple[int, str]], timeout: float = 10.0) -> None:
    """SIGKILL each (pid, start time) still alive, and wait until each is gone or a zombie
    (a namespace's init becomes a zombie only after every process of its namespace is gone)."""
    for p, start in procs:
        if _start_time(p) == start:
            try:
                os.kill(p, signal.SIGKILL)
            except ProcessLookupError:
                pass
    deadline = time.monotonic() + timeout
    for p, start in procs:
        while _start_time(p) == start and _state(p) not in (None, "Z", "X"):
            if time.monotonic() > deadline:
                raise RuntimeError(f"process {p} of a student's kernel survived SIGKILL")
            time.sleep(0.01)


# -- availability and cost --------------------------------------------------------------------

@lru_cache(maxsize=1)
def sandbox_available() -> str | None:
    """None when the sandbox can be used here, else a message saying what is missing and how
    to install it.  Tries a real sandbox once per process (about 0.05 s)."""
    if not sys.platform.startswith("linux"):
        return f"the sandbox needs Linux with bubblewrap; this is {sys.platform}"
    bwrap = _bwrap()
    if bwrap is None:
        return ("bubblewrap (bwrap) is not installed, so student kernels cannot be sandboxed: "
                + INSTALL_HINT)
    as_root = os.geteuid() == 0
    with tempfile.TemporaryDirectory(prefix="sandbox-probe-") as tmp:
        runtime = Path(tmp).resolve()
        if as_root:
            os.chown(runtime, PROBE_UID, PROBE_UID)
        cfg = {"drop_to": [PROBE_UID, PROBE_UID] if as_root else None, "home": HOME,
               "limits": asdict(Limits()), "kernel_tasks": KERNEL_TASKS,
               "env": kernel_env(HOME, python=inside_python()), "cwd": str(runtime),
               "argv": [inside_python(), "-I", "-S", "-c",
                        "import os; open('probe', 'w').write(str(os.getuid()))"]}
        argv = _bwrap_argv(bwrap, Limits(), as_root, runtime, [], []) + [
            inside_python(), "-I", "-S", "-c", _LAUNCHER, json.dumps(cfg)]
        try:
            proc = subprocess.run(argv, capture_output=True, text=True, timeout=60,
                                  env={"PATH": "/usr/bin:/bin"})
        except (OSError, subprocess.TimeoutExpired) as exc:
            return f"bubblewrap ({bwrap}) could not be run: {exc}; reinstall it: {INSTALL_HINT}"
        if proc.returncode != 0 or not (runtime / "probe").exists():
            version = subprocess.run([bwrap, "--version"], capture_output=True,
                                     text=True).stdout.strip()
            return (f"bubblewrap is installed ({version or bwrap}) but cannot make a sandbox "
                    f"here: {proc.stderr.strip()[-800:] or f'exit status {proc.returncode}'}. "
                    "It needs version 0.8 or later and user namespaces (in a container: "
                    "allow them; on Ubuntu 24.04: sysctl "
                    "kernel.apparmor_restrict_unprivileged_userns=0 or an AppArmor profile "
                    "for bwrap)")
    return None


def _start_bare(scratch: Path) -> tuple[KernelManager, BlockingKernelClient]:
    """A kernel as jupyter_client (and nbclient, nbgrader) start one by default: tcp, the
    grader's environment, IPython's files in ~/.ipython."""
    km = KernelManager()
    km.start_kernel(cwd=str(scratch))
    kc = km.blocking_client()
    kc.start_channels()
    kc.wait_for_ready(timeout=60)
    return km, kc


def _stop_bare(km: KernelManager, kc: BlockingKernelClient) -> None:
    kc.stop_channels()
    km.shutdown_kernel(now=True)


def benchmark_start(n: int = 5) -> dict[str, float]:
    """Median seconds to start a ready kernel and to stop it, over ``n`` rounds: sandboxed
    (``start_kernel``), unsandboxed (``start_kernel(sandbox=False)``: same environment and
    limits) and bare (jupyter_client's default kernel, what grading used before); the order
    is rotated every round.  Prints them and the sandbox's cost per kernel, start + stop."""
    problem = sandbox_available()
    if problem:
        raise SandboxUnavailable(problem)
    kinds = ("sandboxed", "unsandboxed", "bare")
    starts: dict[str, list[float]] = {k: [] for k in kinds}
    stops: dict[str, list[float]] = {k: [] for k in kinds}
    with tempfile.TemporaryDirectory(prefix="sandbox-bench-") as tmp:
        for i in range(n):
            for kind in kinds[i % 3:] + kinds[:i % 3]:
                scratch = Path(tmp) / f"{kind}{i}"
                scratch.mkdir()
                t0 = time.perf_counter()
                if kind == "bare":
                    km, kc = _start_bare(scratch)
                else:
                    km, kc = start_kernel(scratch, Limits(), sandbox=kind == "sandboxed")
                t1 = time.perf_counter()
                if kind == "bare":
                    _stop_bare(km, kc)
                else:
                    stop_kernel(km)
                starts[kind].append(t1 - t0)
                stops[kind].append(time.perf_counter() - t1)
    result = {}
    for kind in kinds:
        result[f"{kind}_start"] = statistics.median(starts[kind])
        result[f"{kind}_stop"] = statistics.median(stops[kind])
    total = {k: result[f"{k}_start"] + result[f"{k}_stop"] for k in kinds}
    result["sandbox_cost"] = total["sandboxed"] - total["bare"]
    result["sandbox_cost_vs_unsandboxed"] = total["sandboxed"] - total["unsandboxed"]
    print(f"kernel start until ready / stop, median of {n}: " + "; ".join(
        f"{k} {result[k + '_start']:.3f} s / {result[k + '_stop']:.3f} s" for k in kinds)
        + f".  The sandbox costs {result['sandbox_cost']:+.3f} s per kernel against a bare "
        f"kernel, {result['sandbox_cost_vs_unsandboxed']:+.3f} s against --no-sandbox")
    return result


__all__ = ["Limits", "SandboxUnavailable", "benchmark_start", "bounds_hit", "cgroup_support",
           "kernel_env", "sandbox_available", "start_kernel", "stop_kernel", "KERNEL_TASKS",
           "SANDBOX_UID_BASE"]


if __name__ == "__main__":  # python -m autograder.grading.sandbox [N]: the start cost
    benchmark_start(int(sys.argv[1]) if len(sys.argv) > 1 else 5)
