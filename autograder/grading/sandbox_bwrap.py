"""The sandbox's command line: bubblewrap (``bwrap``) and the launcher that sets the limits.

:func:`bwrap_argv` builds what the kernel sees (see :mod:`autograder.grading.sandbox`): a
read-only root of ``/usr``, ``/bin``, ``/lib*``, ``/etc`` and the grader's Python, a tmpfs home
holding copies of the student's files, private ``/tmp`` and ``/dev/shm``, its own ``/proc``, and
the runtime folder of the kernel's sockets. The launcher (:data:`LAUNCHER`, run by the sandbox's
Python with ``-I -S``) is the last step before the kernel: as root it hands the home to the
sandbox's uid, drops to it and makes a user namespace of its own; then no new privileges, the
``setrlimit`` bounds of :class:`Limits`, and ``exec`` of the kernel with the environment of
:func:`kernel_env`, built from nothing. :func:`sandbox_available` tries all of it once.
"""

from __future__ import annotations

import json
import os
import shutil
import stat
import subprocess
import sys
import tempfile
from dataclasses import asdict, dataclass
from functools import lru_cache
from pathlib import Path

__all__ = ["CONNECTION_FILE", "HOME", "INSTALL_HINT", "IPC_PREFIX", "KERNEL_TASKS", "LAUNCHER",
           "VENV", "Limits", "SandboxUnavailable", "bwrap_argv", "find_bwrap", "inside_python",
           "kernel_env", "open_files", "regular_files", "sandbox_available"]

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


def find_bwrap() -> str | None:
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
    """(host, inside) folders the kernel's Python needs: the venv (its tree of hard links,
    :mod:`autograder.grading.sandbox_venv`, at ``VENV``) and the installation it was made from
    (at its own path)."""
    from .sandbox_venv import linked_venv

    exe_root = os.path.dirname(os.path.dirname(os.path.realpath(sys.executable)))
    roots: list[tuple[str, str]] = []
    covered: list[str] = []
    if _in_venv():
        covered.append(os.path.realpath(sys.prefix))
        roots.append((linked_venv(covered[0], VENV), VENV))
    bases = {os.path.realpath(p) for p in (sys.base_prefix, sys.base_exec_prefix)}
    if not _in_venv():
        bases |= {os.path.realpath(sys.prefix), exe_root}
    for p in sorted(bases):
        if p in ("/", "/usr") or p.startswith("/usr/"):
            continue  # bound anyway
        if not any(p.startswith(h + "/") or p == h for h in covered):
            roots.append((p, p))
            covered.append(p)
    return roots


def bwrap_argv(bwrap: str, limits: Limits, as_root: bool, runtime: Path,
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


def regular_files(folder: Path, inside: str, top_only: bool) -> list[tuple[Path, str]]:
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


def open_files(pairs: list[tuple[Path, str]]) -> list[tuple[int, str]]:
    fds = []
    try:
        for path, dest in pairs:
            fds.append((os.open(path, os.O_RDONLY | os.O_NOFOLLOW | os.O_CLOEXEC), dest))
    except BaseException:
        for fd, _ in fds:
            os.close(fd)
        raise
    return fds



@lru_cache(maxsize=1)
def sandbox_available() -> str | None:
    """None when the sandbox can be used here, else a message saying what is missing and how
    to install it.  Tries a real sandbox once per process (about 0.05 s)."""
    if not sys.platform.startswith("linux"):
        return f"the sandbox needs Linux with bubblewrap; this is {sys.platform}"
    bwrap = find_bwrap()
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
        argv = bwrap_argv(bwrap, Limits(), as_root, runtime, [], []) + [
            inside_python(), "-I", "-S", "-c", LAUNCHER, json.dumps(cfg)]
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
