"""The sandbox's command line: bubblewrap (``bwrap``), its mounts, and the probe.

:func:`bwrap_argv` builds what the kernel sees (see :mod:`autograder.grading.sandbox`): a
read-only root of ``/usr``, ``/bin``, ``/lib*``, ``/etc`` and the grader's Python, a tmpfs home
holding copies of the student's files (:func:`regular_files`, :func:`open_files`), private
``/tmp`` and ``/dev/shm``, its own ``/proc``, and the runtime folder of the kernel's sockets.
What runs inside it, the launcher that sets the limits and the kernel's environment, is
:mod:`autograder.grading.sandbox_launcher`. :func:`sandbox_available` tries all of it once.
"""

from __future__ import annotations

import json
import os
import shutil
import stat
import subprocess
import sys
import tempfile
from dataclasses import asdict
from functools import lru_cache
from pathlib import Path

from .sandbox_launcher import KERNEL_TASKS, LAUNCHER, Limits, kernel_env

__all__ = [
    "CONNECTION_FILE",
    "HOME",
    "INSTALL_HINT",
    "IPC_PREFIX",
    "VENV",
    "bwrap_argv",
    "find_bwrap",
    "inside_python",
    "open_files",
    "regular_files",
    "sandbox_available",
]

#: The uid of the probe that tells whether a sandbox can be made (``nobody`` on Debian); the
#: kernels run as uids of their own (``SANDBOX_UID_BASE``).
PROBE_UID = 65534

#: Connection file and ZMQ ipc socket prefix, in the kernel's runtime folder (a fresh temporary
#: folder of the grader, bound at the same path: the grader reaches the sockets there).
CONNECTION_FILE = "kernel.json"
IPC_PREFIX = "ipc"
#: The student's home in the sandbox: a tmpfs of ``Limits.scratch_mb`` holding the files of the
#: host's scratch folder (copied in, so no host path of it is mounted).
HOME = "/home/student"
#: Where a virtual environment of the grader's Python is bound in the sandbox.
VENV = "/opt/venv"

INSTALL_HINT = (
    "install it with `apt-get install bubblewrap` (Debian, Ubuntu; `dnf install "
    "bubblewrap` on Fedora)"
)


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


def bwrap_argv(
    bwrap: str,
    limits: Limits,
    as_root: bool,
    runtime: Path,
    files: list[tuple[int, str]],
    ro_folders: list[str],
) -> list[str]:
    """bwrap's command line: a root of read-only binds, the student's tmpfs home, the
    read-only tmpfs folders ``ro_folders``, ``files`` (fd, path inside) copied in, and the
    kernel's runtime folder bound read-write at its own path."""
    argv = [bwrap, "--die-with-parent", "--new-session", "--clearenv"]
    if as_root:
        # no user namespace (its uid 0 would be the real root, exempt from RLIMIT_NPROC): the
        # launcher keeps only the capabilities to hand the home to the sandbox's uid and to
        # drop to it, then makes its own
        argv += [
            "--unshare-ipc",
            "--unshare-pid",
            "--unshare-net",
            "--unshare-uts",
            "--unshare-cgroup-try",
            "--cap-drop",
            "ALL",
            "--cap-add",
            "CAP_CHOWN",
            "--cap-add",
            "CAP_SETUID",
            "--cap-add",
            "CAP_SETGID",
        ]
    else:
        argv += ["--unshare-all", "--unshare-user", "--disable-userns"]
    for top in ("/bin", "/sbin", "/lib", "/lib32", "/lib64", "/libx32"):
        if os.path.islink(top):
            argv += ["--symlink", os.readlink(top), top]
        elif os.path.isdir(top):
            argv += ["--ro-bind", top, top]
    argv += [
        "--ro-bind",
        "/usr",
        "/usr",
        "--ro-bind",
        "/etc",
        "/etc",
        "--proc",
        "/proc",
        "--dev",
        "/dev",
        "--remount-ro",
        "/dev",
        "--perms",
        "1777",
        "--size",
        str(limits.tmp_mb << 20),
        "--tmpfs",
        "/dev/shm",
        "--perms",
        "1777",
        "--size",
        str(limits.tmp_mb << 20),
        "--tmpfs",
        "/tmp",
        "--size",
        str(limits.scratch_mb << 20),
        "--tmpfs",
        HOME,
    ]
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
        return (
            "bubblewrap (bwrap) is not installed, so student kernels cannot be sandboxed: "
            + INSTALL_HINT
        )
    as_root = os.geteuid() == 0
    with tempfile.TemporaryDirectory(prefix="sandbox-probe-") as tmp:
        runtime = Path(tmp).resolve()
        if as_root:
            os.chown(runtime, PROBE_UID, PROBE_UID)
        cfg = {
            "drop_to": [PROBE_UID, PROBE_UID] if as_root else None,
            "home": HOME,
            "limits": asdict(Limits()),
            "kernel_tasks": KERNEL_TASKS,
            "env": kernel_env(HOME, python=inside_python()),
            "cwd": str(runtime),
            "argv": [
                inside_python(),
                "-I",
                "-S",
                "-c",
                "import os; open('probe', 'w').write(str(os.getuid()))",
            ],
        }
        argv = bwrap_argv(bwrap, Limits(), as_root, runtime, [], []) + [
            inside_python(),
            "-I",
            "-S",
            "-c",
            LAUNCHER,
            json.dumps(cfg),
        ]
        try:
            proc = subprocess.run(
                argv, capture_output=True, text=True, timeout=60, env={"PATH": "/usr/bin:/bin"}
            )
        except (OSError, subprocess.TimeoutExpired) as exc:
            return f"bubblewrap ({bwrap}) could not be run: {exc}; reinstall it: {INSTALL_HINT}"
        if proc.returncode != 0 or not (runtime / "probe").exists():
            version = subprocess.run(
                [bwrap, "--version"], capture_output=True, text=True
            ).stdout.strip()
            return (
                f"bubblewrap is installed ({version or bwrap}) but cannot make a sandbox "
                f"here: {proc.stderr.strip()[-800:] or f'exit status {proc.returncode}'}. "
                "It needs version 0.8 or later and user namespaces (in a container: "
                "allow them; on Ubuntu 24.04: sysctl "
                "kernel.apparmor_restrict_unprivileged_userns=0 or an AppArmor profile "
                "for bwrap)"
            )
    return None
