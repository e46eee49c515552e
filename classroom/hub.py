"""The classroom on one machine, as nbgrader's "Using nbgrader with JupyterHub" describes it.

Run as root (``make hub`` does): ``python -m classroom.hub setup`` then ``start``.

What :meth:`Classroom.setup` makes, each in the place and with the modes that keep students out
of what is not theirs:

- **Accounts**: real Linux users (``useradd``), the instructor and each student, homes 0700.
  JupyterHub's local process spawner runs each user's server as that user.
- **The course, installed once for every account**: a venv under STATE (``STATE/venv``, world
  readable) with the course's pinned packages (``constraints.txt``) and the course package
  installed editable from ``STATE/course-src``, a copy of ``rotations/``, ``autograder/`` and
  ``nbgrader_config.py`` only. No account's server reads this repository, which holds the
  solutions.
- **nbgrader's exchange**, ``STATE/exchange`` (1777), the course ``<course_id>/`` in it owned by
  the instructor: ``outbound/`` 0755 (released exercises), ``inbound/`` 3733 with the
  instructor's group (students write and cannot list; the set-gid group lets the instructor read
  submissions that :class:`autograder.nbgrader.exchange.PrivateSubmit` closes to everyone else; the
  sticky bit keeps one student from renaming another's), ``feedback/`` 0711.
- **The instructor's course**, ``~instructor/rotation-course`` (0700): ``solutions/`` (nbgrader's
  source, hidden tests), ``exercises/`` (the release), the repository's ``nbgrader_config.py``,
  the hidden-test seed ``.hidden-seed`` (0600). The gradebook, ``submitted/``, ``autograded/``
  and ``feedback/`` are written there by nbgrader. Students get only the release, through the
  exchange.
- **Per-role Jupyter configuration**, ``STATE/jupyter/{instructor,student}`` (on each server's
  ``JUPYTER_CONFIG_PATH``): formgrader and the course list for the instructor only, the
  Assignment List and Validate for everyone, the exchange classes of
  ``autograder.nbgrader.exchange``.

STATE is ``$ROTATIONS_HUB_STATE`` (default ``/srv/rotation-course-hub``); ``STATE/classroom.json``
records the class for ``classroom/jupyterhub_config.py``. Nothing is written into the repository.
"""

from __future__ import annotations

import argparse
import grp
import hashlib
import json
import os
import pwd
import secrets
import shutil
import signal
import socket
import subprocess
import sys
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
HUB_CONFIG = REPO / "classroom" / "jupyterhub_config.py"
PROXY = REPO / "classroom" / "node_modules" / ".bin" / "configurable-http-proxy"
DEFAULT_STATE = Path("/srv/rotation-course-hub")
STATE_ENV = "ROTATIONS_HUB_STATE"
COURSE_FOLDER = "rotation-course"
SEED_FILE = ".hidden-seed"
#: What of the repository the shared venv's course package is installed from (no solutions).
COURSE_SRC = (
    "rotations",
    "autograder",
    "lectures",
    "nbgrader_config.py",
    "pyproject.toml",
    "README.md",
    "LICENSE",
)
#: Files whose change means the shared venv is rebuilt.
VENV_INPUTS = ("pyproject.toml", "constraints.txt")
IGNORE = shutil.ignore_patterns("__pycache__", "*.pyc", "*.egg-info", "*.so", "build")

#: Lab plugins and server extensions of nbgrader that only the instructor gets.
INSTRUCTOR_ONLY_LAB = (
    "@jupyter/nbgrader:formgrader",
    "@jupyter/nbgrader:create-assignment",
    "@jupyter/nbgrader:course-list",
)
INSTRUCTOR_ONLY_SERVER = (
    "nbgrader.server_extensions.formgrader",
    "nbgrader.server_extensions.course_list",
)


class ClassroomError(RuntimeError):
    """The classroom cannot be set up here (not root, a tool missing, ...): says what to do."""


def run(cmd: list[str], **kw) -> subprocess.CompletedProcess:
    """Run ``cmd``; on failure a ClassroomError with its output."""
    proc = subprocess.run(cmd, capture_output=True, text=True, **kw)
    if proc.returncode != 0:
        raise ClassroomError(
            f"{' '.join(map(str, cmd))} failed ({proc.returncode}):\n"
            f"{proc.stdout[-2000:]}{proc.stderr[-2000:]}"
        )
    return proc


def base_python() -> str:
    """The interpreter the shared venv is made from: the one running this (its base, not a venv),
    so the venv gets the very Python the pinned set was made for."""
    exe = Path(sys.base_prefix) / "bin" / f"python{sys.version_info[0]}.{sys.version_info[1]}"
    return str(exe if exe.exists() else Path(sys.executable).resolve())


def closed_folders(path: str) -> list[Path]:
    """The folders above ``path`` that other accounts cannot enter (no o+x)."""
    real = Path(os.path.realpath(path))
    return [p for p in reversed(real.parents) if not os.stat(p).st_mode & 0o001]


def what_is_missing() -> str | None:
    """Why a hub cannot run on this machine (with the install hint), or None."""
    if os.geteuid() != 0:
        return (
            "the hub runs each user's server as that Linux user and creates the accounts: "
            "run it as root (sudo make hub)"
        )
    for tool, hint in (
        ("useradd", "apt-get install passwd"),
        ("runuser", "apt-get install util-linux"),
        ("node", "apt-get install nodejs npm"),
    ):
        if shutil.which(tool) is None:
            return f"{tool} is not installed ({hint})"
    if not PROXY.exists() and shutil.which("npm") is None:
        return "npm is not installed, so configurable-http-proxy cannot be (apt-get install npm)"
    return None


def install_proxy() -> Path:
    """configurable-http-proxy from npm into classroom/node_modules (package-lock.json pins it)."""
    if not PROXY.exists():
        run(["npm", "ci", "--no-audit", "--no-fund", "--prefix", str(PROXY.parents[2])])
    return PROXY


def free_ports(n: int = 3) -> int:
    """A port p with p .. p+n-1 free on 127.0.0.1 (the proxy, the hub, the proxy's API)."""
    for _ in range(200):
        base = 20000 + secrets.randbelow(30000)
        try:
            socks = []
            for p in range(base, base + n):
                s = socket.socket()
                s.bind(("127.0.0.1", p))
                socks.append(s)
            return base
        except OSError:
            continue
        finally:
            for s in socks:
                s.close()
    raise RuntimeError("no free ports")


def user_exists(name: str) -> bool:
    try:
        pwd.getpwnam(name)
        return True
    except KeyError:
        return False


def home_of(name: str) -> Path:
    return Path(pwd.getpwnam(name).pw_dir)


def chown_tree(path: Path, user: str, group: str | None = None) -> None:
    uid = pwd.getpwnam(user).pw_uid
    gid = grp.getgrnam(group).gr_gid if group else pwd.getpwnam(user).pw_gid
    for folder, _, files in os.walk(path):
        os.chown(folder, uid, gid)
        for name in files:
            os.chown(os.path.join(folder, name), uid, gid)


def inputs_hash(repo: Path) -> str:
    h = hashlib.sha256(base_python().encode())
    for rel in VENV_INPUTS:
        h.update((repo / rel).read_bytes())
    return h.hexdigest()[:16]


@dataclass
class Classroom:
    """One course on one hub: who is in it and where its parts live."""

    state: Path = DEFAULT_STATE
    instructor: str = "instructor"
    students: list[str] = field(default_factory=lambda: ["student1", "student2"])
    course_id: str = "rotation-course"
    port: int = 8000
    #: The demo authenticator's shared passwords, the students' and the instructor's (see the
    #: README: not for production).
    password: str = ""
    admin_password: str = ""
    #: The shared venv (default STATE/venv); tests keep one across runs outside the repository.
    venv: Path | None = None
    #: Accounts this classroom created (teardown removes these and no other).
    created: list[str] = field(default_factory=list)
    #: Folders above the interpreter opened for other accounts (o+x), with their old modes.
    opened: dict[str, int] = field(default_factory=dict)
    repo: Path = REPO

    def __post_init__(self):
        self.state = Path(self.state)
        self.venv = Path(self.venv) if self.venv else self.state / "venv"
        self.repo = Path(self.repo)

    # --- places ---------------------------------------------------------------------------
    @property
    def exchange(self) -> Path:
        return self.state / "exchange"

    @property
    def course_src(self) -> Path:
        return self.venv.parent / (self.venv.name + "-course-src")

    @property
    def course_root(self) -> Path:
        return home_of(self.instructor) / COURSE_FOLDER

    @property
    def seed_file(self) -> Path:
        return self.course_root / SEED_FILE

    def config_dir(self, role: str) -> Path:
        return self.state / "jupyter" / role

    def role(self, user: str) -> str:
        return "instructor" if user == self.instructor else "student"

    @property
    def users(self) -> list[str]:
        return [self.instructor, *self.students]

    @property
    def url(self) -> str:
        return f"http://127.0.0.1:{self.port}"

    # --- record ---------------------------------------------------------------------------
    def save(self) -> Path:
        path = self.state / "classroom.json"
        data = {k: str(v) if isinstance(v, Path) else v for k, v in asdict(self).items()}
        path.write_text(json.dumps(data, indent=1))
        os.chmod(path, 0o600)  # holds the demo password
        return path

    @classmethod
    def load(cls, state: Path | str) -> Classroom:
        data = json.loads((Path(state) / "classroom.json").read_text())
        return cls(**data)

    # --- setup ----------------------------------------------------------------------------
    def setup(self, log=print) -> Classroom:
        missing = what_is_missing()
        if missing:
            raise ClassroomError(f"the classroom hub cannot run here: {missing}")
        self.state.mkdir(parents=True, exist_ok=True)
        os.chmod(self.state, 0o755)
        if not self.password:
            self.password = secrets.token_urlsafe(12)
        if not self.admin_password:
            self.admin_password = secrets.token_urlsafe(32)
        self.save()  # early: a failed setup still knows which accounts it made
        install_proxy()
        self.make_accounts(log)
        self.save()
        self.build_venv(log)
        self.make_exchange()
        self.make_course()
        self.write_configs()
        self.save()
        log(
            f"classroom ready in {self.state}: instructor {self.instructor}, "
            f"students {', '.join(self.students)}"
        )
        return self

    def make_accounts(self, log=print) -> None:
        for user in self.users:
            if not user_exists(user):
                run(["useradd", "--create-home", "--user-group", "--shell", "/bin/bash", user])
                self.created.append(user)
                log(f"account {user} created")
            os.chmod(home_of(user), 0o700)

    def build_venv(self, log=print) -> None:
        """The venv every account runs (built once per change of the pinned inputs)."""
        src = self.course_src
        src.mkdir(parents=True, exist_ok=True)
        for rel in COURSE_SRC:
            origin = self.repo / rel
            if origin.is_dir():
                shutil.copytree(origin, src / rel, ignore=IGNORE, dirs_exist_ok=True)
            else:
                shutil.copy2(origin, src / rel)
        stamp = self.venv / ".classroom-installed"
        want = inputs_hash(self.repo)
        if not (stamp.exists() and stamp.read_text() == want):
            log(f"building the course's venv for every account in {self.venv} (a few minutes)")
            if not (self.venv / "bin" / "python").exists():
                run([base_python(), "-m", "venv", str(self.venv)])
            pip = [
                str(self.venv / "bin" / "python"),
                "-m",
                "pip",
                "install",
                "--quiet",
                "--disable-pip-version-check",
                "-c",
                str(self.repo / "constraints.txt"),
            ]
            run(pip + ["pip"])
            run(pip + ["-e", f"{src}[course]"])
            stamp.write_text(want)
        # JupyterLab's defaults for every account: no news or update checks on the internet
        settings = self.venv / "share" / "jupyter" / "lab" / "settings"
        settings.mkdir(parents=True, exist_ok=True)
        (settings / "overrides.json").write_text(
            json.dumps(
                {
                    "@jupyterlab/apputils-extension:notification": {
                        "fetchNews": "false",
                        "checkForUpdates": False,
                    }
                }
            )
        )
        for tree in (self.venv, src):
            run(["chmod", "-R", "a+rX", str(tree)])
        # Every account runs this interpreter: a folder above it that they cannot enter (a
        # pyenv under /root) is opened for passing through only (o+x: no listing), and closed
        # again by teardown.
        for folder in closed_folders(base_python()):
            mode = os.stat(folder).st_mode & 0o7777
            self.opened.setdefault(str(folder), mode)
            os.chmod(folder, mode | 0o001)
            log(
                f"{folder}: opened for passing through (o+x) so every account can run "
                f"{base_python()}"
            )
        for parent in (self.venv.parent,):
            os.chmod(parent, os.stat(parent).st_mode | 0o055)

    def make_exchange(self) -> None:
        ex = self.exchange
        ex.mkdir(parents=True, exist_ok=True)
        os.chmod(ex, 0o1777)  # nbgrader wants 0777 (it re-checks); sticky: none renames another's
        course = ex / self.course_id
        for path, mode in (
            (course, 0o755),
            (course / "outbound", 0o755),
            (course / "inbound", 0o3733),
            (course / "feedback", 0o711),
        ):
            path.mkdir(exist_ok=True)
            os.chown(
                path, pwd.getpwnam(self.instructor).pw_uid, pwd.getpwnam(self.instructor).pw_gid
            )
            os.chmod(path, mode)

    def make_course(self) -> None:
        root = self.course_root
        root.mkdir(exist_ok=True)
        for rel in ("solutions", "exercises"):
            shutil.copytree(self.repo / rel, root / rel, ignore=IGNORE, dirs_exist_ok=True)
        shutil.copy2(self.repo / "nbgrader_config.py", root / "nbgrader_config.py")
        if not self.seed_file.exists():
            self.seed_file.write_text(secrets.token_hex(32) + "\n")
        chown_tree(root, self.instructor)
        os.chmod(root, 0o700)
        os.chmod(self.seed_file, 0o600)

    def write_configs(self) -> None:
        """The per-role Jupyter configuration folders (root-owned, world-readable)."""
        for role in ("instructor", "student"):
            d = self.config_dir(role)
            (d / "labconfig").mkdir(parents=True, exist_ok=True)
            lines = [
                "# The classroom hub's nbgrader settings for this role (classroom/hub.py).",
                f"c.Exchange.root = {str(self.exchange)!r}",
                f"c.CourseDirectory.course_id = {self.course_id!r}",
                'c.ExchangeFactory.submit = "autograder.nbgrader.exchange.PrivateSubmit"',
            ]
            if role == "instructor":
                lines += [
                    f"c.CourseDirectory.root = {str(self.course_root)!r}",
                    "c.ExchangeFactory.collect = "
                    '"autograder.nbgrader.exchange.OwnerCheckedCollect"',
                ]
            (d / "nbgrader_config.py").write_text("\n".join(lines) + "\n")
            off = role != "instructor"
            (d / "jupyter_server_config.json").write_text(
                json.dumps(
                    {
                        "ServerApp": {
                            "jpserver_extensions": {ext: not off for ext in INSTRUCTOR_ONLY_SERVER}
                        }
                    },
                    indent=1,
                )
            )
            (d / "labconfig" / "page_config.json").write_text(
                json.dumps({"disabledExtensions": {p: off for p in INSTRUCTOR_ONLY_LAB}}, indent=1)
            )
            run(["chmod", "-R", "a+rX", str(self.state / "jupyter")])

    def environment(self, user: str) -> dict[str, str]:
        """What a user's server gets in its environment (beyond JupyterHub's own)."""
        env = {
            "PATH": f"{self.venv / 'bin'}:/usr/local/bin:/usr/bin:/bin",
            "JUPYTER_CONFIG_PATH": str(self.config_dir(self.role(user))),
            "ROTATIONS_EXCHANGE": str(self.exchange),
            "ROTATIONS_COURSE_ID": self.course_id,
            "MPLBACKEND": "module://matplotlib_inline.backend_inline",
        }
        if self.role(user) == "instructor":
            env["ROTATIONS_HIDDEN_SEED"] = self.seed_file.read_text().strip()
        return env

    def as_user(self, user: str, cmd: list[str], **kw) -> subprocess.CompletedProcess:
        """Run ``cmd`` as the Linux user ``user`` in their home, with the environment their
        server gets (``runuser``; nothing else of root's environment passes). The environment
        goes to the process itself, never on a command line (which every account can read)."""
        home = home_of(user)
        env = {
            "HOME": str(home),
            "USER": user,
            "LOGNAME": user,
            "SHELL": "/bin/bash",
            "LANG": "C.UTF-8",
            **self.environment(user),
        }
        runuser = shutil.which("runuser") or "/usr/sbin/runuser"
        return subprocess.run(
            [runuser, "-u", user, "--", *cmd],
            cwd=home,
            env=env,
            capture_output=True,
            text=True,
            **kw,
        )

    # --- running --------------------------------------------------------------------------
    def hub_command(self) -> list[str]:
        return [str(Path(sys.executable).with_name("jupyterhub")), "-f", str(HUB_CONFIG)]

    def start(self, log_path: Path | None = None) -> subprocess.Popen:
        """JupyterHub in its own session (stop() ends it and everything it started)."""
        env = dict(os.environ, **{STATE_ENV: str(self.state)})
        out = open(log_path, "w") if log_path else None
        return subprocess.Popen(
            self.hub_command(),
            cwd=self.state,
            env=env,
            stdout=out,
            stderr=subprocess.STDOUT,
            start_new_session=True,
        )

    def teardown(self, hub: subprocess.Popen | None = None, keep_venv: bool = True) -> None:
        """Stop the hub, end the class's processes, remove the accounts made and STATE."""
        if hub is not None and hub.poll() is None:
            for sig in (signal.SIGTERM, signal.SIGKILL):
                try:
                    os.killpg(hub.pid, sig)
                    hub.wait(20)
                    break
                except subprocess.TimeoutExpired:
                    continue
                except ProcessLookupError:
                    break
        for user in self.created:
            end_processes_of(user)
            subprocess.run(["userdel", "--remove", user], capture_output=True)
            subprocess.run(["groupdel", user], capture_output=True)
        for folder, mode in self.opened.items():
            os.chmod(folder, mode)
        self.opened = {}
        keep = {self.venv, self.course_src} if keep_venv else set()
        if self.state.exists():
            for child in self.state.iterdir():
                if child not in keep:
                    shutil.rmtree(child, ignore_errors=True) if child.is_dir() else child.unlink()
            if not any(self.state.iterdir()):
                self.state.rmdir()


def end_processes_of(user: str, timeout: float = 10.0) -> None:
    """SIGTERM, then SIGKILL, every process running as ``user`` (an account made for a class)."""
    try:
        uid = pwd.getpwnam(user).pw_uid
    except KeyError:
        return

    def pids():
        found = []
        for entry in os.listdir("/proc"):
            if entry.isdigit():
                try:
                    if os.stat(f"/proc/{entry}").st_uid == uid:
                        found.append(int(entry))
                except OSError:
                    pass
        return found

    for sig in (signal.SIGTERM, signal.SIGKILL):
        for pid in pids():
            try:
                os.kill(pid, sig)
            except ProcessLookupError:
                pass
        deadline = time.monotonic() + timeout
        while pids() and time.monotonic() < deadline:
            time.sleep(0.1)


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m classroom.hub", description=__doc__.split("\n")[0])
    p.add_argument("command", choices=("setup", "start", "teardown"))
    p.add_argument("--state", type=Path, default=Path(os.environ.get(STATE_ENV, DEFAULT_STATE)))
    p.add_argument("--instructor", default="instructor")
    p.add_argument(
        "--students",
        default="student1,student2",
        help="comma-separated login names (default: student1,student2)",
    )
    p.add_argument("--port", type=int, default=8000)
    args = p.parse_args(argv)
    try:
        if args.command == "teardown":
            Classroom.load(args.state).teardown(keep_venv=False)
            return 0
        if (args.state / "classroom.json").exists():
            room = Classroom.load(args.state)
            room.port = args.port
        else:
            room = Classroom(
                state=args.state,
                instructor=args.instructor,
                students=[s for s in args.students.split(",") if s],
                port=args.port,
            )
        room.setup()
        if args.command == "start":
            print(
                f"JupyterHub on {room.url} (demo logins, not for production, see the README):\n"
                f"  instructor {room.instructor}, password {room.admin_password}\n"
                f"  students {', '.join(room.students)}, password {room.password}",
                flush=True,
            )
            env = dict(os.environ, **{STATE_ENV: str(room.state)})
            os.chdir(room.state)
            os.execve(room.hub_command()[0], room.hub_command(), env)
    except ClassroomError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
