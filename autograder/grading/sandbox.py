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

Its command line is built by :mod:`autograder.grading.sandbox_bwrap` and its launcher by
:mod:`autograder.grading.sandbox_launcher`; what bounds the sandbox as a whole (a uid of its
own, cgroups, the memory watcher) is :mod:`autograder.grading.sandbox_budget`.

For the caller:

- ``RLIMIT_AS`` and ``RLIMIT_CPU`` hold per process; the memory of the whole sandbox is the
  cgroup's or the watcher's.  ``file_mb`` bounds one file, not how many the kernel writes into
  scratch.
- What the kernel can still read about the host: the bind mounts in ``/proc/self/mountinfo``
  name the host folder of the Python installation the venv was made from, the venv's tree of
  hard links in its cache folder (:mod:`autograder.grading.sandbox_venv`) and the runtime
  folder; no folder of the checkout, the venv, OUT, SUBMISSIONS or the student's scratch.
  bwrap reads its options from a file (``--args``), so its command line (``/proc/1/cmdline``)
  names none either.  The venv's compiled ``.pyc`` files still hold the paths they were
  compiled at.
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
import json
import os
import shutil
import subprocess
import sys
import tempfile
from dataclasses import asdict
from pathlib import Path

from jupyter_client import BlockingKernelClient, KernelManager
from jupyter_client.kernelspec import KernelSpec

from .sandbox_budget import (
    SANDBOX_UID_BASE,
    UNCONTAINED_PROCESSES,
    Budget,
    bounds_hit,
    cgroup_support,
)
from .sandbox_bwrap import (
    CONNECTION_FILE,
    HOME,
    INSTALL_HINT,
    IPC_PREFIX,
    VENV,
    bwrap_argv,
    find_bwrap,
    inside_python,
    open_files,
    regular_files,
    sandbox_available,
)
from .sandbox_launcher import KERNEL_TASKS, LAUNCHER, Limits, SandboxUnavailable, kernel_env
from .sandbox_procs import descendants, kill_and_wait, namespace_init

__all__ = [
    "CONNECTION_FILE",
    "HOME",
    "INSTALL_HINT",
    "KERNEL_TASKS",
    "SANDBOX_UID_BASE",
    "UNCONTAINED_PROCESSES",
    "VENV",
    "Limits",
    "SandboxUnavailable",
    "bounds_hit",
    "cgroup_support",
    "kernel_env",
    "sandbox_available",
    "start_kernel",
    "stop_kernel",
]

_SUN_PATH_MAX = 107  # longest path of a Unix socket (sockaddr_un.sun_path, 108 with the NUL)
#: IPython draws LaTeX as PNG (sympy's outputs, after ``init_printing``) only with a LaTeX
#: installation (dvipng), never with matplotlib's mathtext: that fallback imports matplotlib in
#: every kernel that shows a formula, and cannot draw matrices anyway.
LATEX_PNG = "--LaTeXTool.backends=dvipng"


class SandboxedKernelManager(KernelManager):
    """A ``KernelManager`` whose kernel command is the sandbox (or plain launcher) built by
    :func:`start_kernel`; the connection file is handed to the sandbox's uid when needed."""

    def __init__(
        self,
        *,
        launch_prefix: list[str],
        launcher_cfg: dict,
        owner: tuple[int, int] | None,
        sandboxed: bool,
        limits: Limits,
        python: str,
        kernel_args: list[str],
        **kwargs,
    ):
        super().__init__(**kwargs)
        # the command is ours (format_kernel_cmd): no kernel spec is looked up on disk
        self._kernel_spec = KernelSpec(
            argv=[python, "-m", "ipykernel_launcher"],
            display_name="Python 3 (ipykernel)",
            language="python",
        )
        self._kernel_args = kernel_args
        self._launch_prefix = launch_prefix
        self._launcher_cfg = launcher_cfg
        self._owner = owner
        self._python = python
        self.sandboxed = sandboxed
        self.limits = limits
        self.home = launcher_cfg["cwd"]  # the student's folder, as the kernel sees it
        self.budget: Budget | None = None
        self._sandbox_init: tuple[int, str] | None = None  # (host pid, start time) of PID 1
        self._sandbox_client: BlockingKernelClient | None = None
        self._private_tmp: str | None = None  # the unsandboxed kernel's /tmp
        self._runtime: str | None = None  # connection file and sockets

    def format_kernel_cmd(self, extra_arguments=None) -> list[str]:
        cfg = dict(self._launcher_cfg)
        # parent_handle=1: "my parent is an init", so no parent poller (in a PID namespace it
        # would see parent pid 1 and quit) and no "Ctrl-C will not work" banner
        cfg["argv"] = [
            self._python,
            "-m",
            "ipykernel_launcher",
            "-f",
            self.connection_file,
            "--IPKernelApp.parent_handle=1",
            *self._kernel_args,
        ]
        return self._launch_prefix + [self._python, "-I", "-S", "-c", LAUNCHER, json.dumps(cfg)]

    def write_connection_file(self, **kwargs) -> None:
        super().write_connection_file(**kwargs)
        if self._owner is not None:
            os.chown(self.connection_file, *self._owner, follow_symlinks=False)


def _args_file(args: list[str]) -> int:
    """A file in memory holding ``args`` as bwrap's ``--args`` reads them (each NUL-ended),
    open at its start."""
    fd = os.memfd_create("bwrap-args")
    try:
        os.write(fd, b"".join(os.fsencode(a) + b"\0" for a in args))
        os.lseek(fd, 0, os.SEEK_SET)
    except BaseException:
        os.close(fd)
        raise
    return fd


def _runtime_folder() -> Path:
    """A fresh folder for the kernel's connection file and sockets, with a short path that
    names nothing of the grader's (``/tmp/rotations-kernel-XXXX``)."""
    base = "/tmp" if os.path.isdir("/tmp") and os.access("/tmp", os.W_OK) else None
    return Path(tempfile.mkdtemp(prefix="rotations-kernel-", dir=base))


def start_kernel(
    scratch: Path,
    limits: Limits,
    sandbox: bool = True,
    env: dict | None = None,
    extra_ro: dict[Path, Path] | None = None,
    *,
    startup_timeout: float = 60.0,
    log: Path | None = None,
    display_types: list[str] | None = None,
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
    ``["text/plain"]`` when no output is shown to anyone: no figure or LaTeX is rendered);
    LaTeX is drawn as PNG only by a LaTeX installation (:data:`LATEX_PNG`).  Raises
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
    budget = Budget(limits, sandbox)
    runtime = _runtime_folder()
    fds: list[tuple[int, str]] = []
    try:
        if len(os.fsencode(str(runtime / IPC_PREFIX))) + 2 > _SUN_PATH_MAX:
            raise ValueError(
                f"the kernel's sockets in {runtime} would have too long a path "
                f"(at most {_SUN_PATH_MAX} bytes): set a shorter TMPDIR"
            )
        if sandbox:
            pairs = regular_files(scratch, HOME, top_only=True)
            for host, inside in (extra_ro or {}).items():
                pairs += regular_files(Path(host).resolve(strict=True), str(inside), False)
            fds = open_files(pairs)
            argv = bwrap_argv(
                find_bwrap(),
                limits,
                as_root,
                runtime,
                fds,
                [str(inside) for inside in (extra_ro or {}).values()],
            )
            # bwrap reads its options from a file: its command line, which the kernel can read
            # (/proc/1/cmdline), then names no host folder
            fds.append((_args_file(argv[1:]), ""))
            prefix = budget.prefix() + [argv[0], "--args", str(fds[-1][0])]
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
    cfg = {
        "drop_to": list(owner) if owner else None,
        "home": home,
        "limits": {**asdict(limits), "processes": budget.processes},
        "kernel_tasks": KERNEL_TASKS,
        "env": kernel_env(home, env, tmp or "/tmp", python),
        "cwd": home,
    }
    km = SandboxedKernelManager(
        launch_prefix=prefix,
        launcher_cfg=cfg,
        owner=owner,
        sandboxed=sandbox,
        limits=limits,
        python=python,
        kernel_args=[f"--DisplayFormatter.active_types={t}" for t in display_types or ()]
        + [LATEX_PNG],
        transport="ipc",
        ip=str(runtime / IPC_PREFIX),
        connection_file=str(runtime / CONNECTION_FILE),
    )
    km._private_tmp = tmp
    km._runtime = str(runtime)
    km.budget = budget
    # the kernel's output goes to a file in the runtime folder (its path names nothing of the
    # grader's: the kernel can read where its stdout goes), appended to ``log`` when it stops
    km._log = (runtime / "kernel.log", Path(log)) if log is not None else None
    out = open(runtime / "kernel.log", "ab") if log is not None else None
    try:
        km.start_kernel(
            env={"PATH": "/usr/bin:/bin"},
            cwd="/" if sandbox else str(scratch),
            pass_fds=[fd for fd, _ in fds],
            **({"stdout": out, "stderr": subprocess.STDOUT} if out else {}),
        )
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
        raise RuntimeError(
            f"the {'sandboxed ' if sandbox else ''}kernel did not start{where}: {exc}"
        ) from exc
    if owner is not None:  # the sockets are made: the kernel may write nothing more there
        os.chown(runtime, 0, 0)
        os.chmod(runtime, 0o755)
    if sandbox:
        km._sandbox_init = namespace_init(km.provisioner.pid)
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
    tree = descendants(pid) if pid and not getattr(km, "sandboxed", False) else []
    try:
        if km.has_kernel:
            km.shutdown_kernel(now=True)
    except Exception:
        pass
    init = getattr(km, "_sandbox_init", None)
    if init is not None:
        kill_and_wait([init])
        km._sandbox_init = None
    kill_and_wait(tree)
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
