"""The sandbox of a student's kernel (``autograder.grading.sandbox``), tried as a hostile student.

Every test runs real code in a kernel started by ``start_kernel`` and reads what it printed
(``kernel_json``); the host side checks what it can see from outside.  Without bubblewrap the
tests skip with the install hint, except under CI (``CI`` set), where they fail
(``needs_bwrap``, tests/conftest.py).
"""

from __future__ import annotations

import errno
import json
import os
import socket
import subprocess
import sys
import textwrap
import time
import uuid
from pathlib import Path

import pytest

from autograder.checks.seeds import HIDDEN_SEED_ENV as SEED_ENV
from autograder.grading import sandbox as sb
from autograder.grading import sandbox_budget, sandbox_bwrap
from autograder.grading.sandbox import Limits, start_kernel, stop_kernel

ROOT = Path(__file__).resolve().parents[2]

pytestmark = pytest.mark.slow


def run(kc, code: str, timeout: float = 120) -> tuple[str, dict | None]:
    """Execute ``code``; returns its stdout and its error (ename, evalue) or None."""
    out, err = [], None

    def hook(msg):
        nonlocal err
        content = msg["content"]
        if msg["msg_type"] == "stream" and content["name"] == "stdout":
            out.append(content["text"])
        elif msg["msg_type"] == "error":
            err = {"ename": content["ename"], "evalue": content["evalue"]}

    kc.execute_interactive(textwrap.dedent(code), output_hook=hook, timeout=timeout)
    return "".join(out), err


def kernel_json(kc, code: str, timeout: float = 120):
    """Run ``code``, which prints one JSON document on a line of its own (last but for what
    the kernel's own threads may print); returns that document."""
    out, err = run(kc, code, timeout)
    assert err is None, f"the kernel raised {err}; printed {out!r}"
    for line in reversed(out.strip().splitlines()):
        try:
            return json.loads(line)
        except ValueError:
            continue
    raise AssertionError(f"no JSON line in what the kernel printed: {out!r}")


@pytest.fixture
def layout(tmp_path):
    """A grading run's folders: this student's scratch, another student's folder, OUT's
    gradebook and grades, the SUBMISSIONS: everything but scratch must stay out of reach."""
    out = tmp_path / "out"
    scratch = out / "work" / "alice"
    other = out / "work" / "bob"
    subs = tmp_path / "submissions" / "bob"
    for folder in (scratch, other, subs):
        folder.mkdir(parents=True)
    (scratch / "00-rotation-matrices.ipynb").write_text("{}")
    (other / "00-rotation-matrices.ipynb").write_text('{"bob": "secret work"}')
    (subs / "00-rotation-matrices.ipynb").write_text('{"bob": "submitted"}')
    (out / "gradebook.db").write_text("gradebook")
    (out / "grades.csv").write_text("student_id,score\nbob,10\n")
    return {"scratch": scratch, "other": other, "subs": subs, "out": out, "tmp": tmp_path}


@pytest.fixture
def kernel(needs_bwrap, layout):
    """A sandboxed kernel with the default limits in ``layout['scratch']``."""
    km, kc = start_kernel(layout["scratch"], Limits())
    yield kc
    stop_kernel(km)


def _host_pids_with(token: str) -> list[int]:
    """Host pids whose command line contains ``token``."""
    found = []
    for entry in os.listdir("/proc"):
        if entry.isdigit() and int(entry) != os.getpid():
            try:
                cmdline = Path(f"/proc/{entry}/cmdline").read_bytes()
            except OSError:
                continue
            if token.encode() in cmdline:
                found.append(int(entry))
    return found


# -- without bubblewrap ----------------------------------------------------------------------


def test_missing_bwrap_says_how_to_install(monkeypatch, tmp_path):
    monkeypatch.setattr(sandbox_bwrap, "find_bwrap", lambda: None)
    sb.sandbox_available.cache_clear()
    try:
        message = sb.sandbox_available()
        assert message is not None and "apt-get install bubblewrap" in message
        with pytest.raises(sb.SandboxUnavailable, match="apt-get install bubblewrap"):
            start_kernel(tmp_path, Limits())
    finally:
        sb.sandbox_available.cache_clear()


def test_without_bwrap_a_sandbox_test_skips_with_the_hint_and_fails_in_ci(monkeypatch):
    from tests.support import require_bwrap

    monkeypatch.setattr(sandbox_bwrap, "find_bwrap", lambda: None)
    sb.sandbox_available.cache_clear()
    try:
        monkeypatch.delenv("CI", raising=False)
        with pytest.raises(pytest.skip.Exception, match="apt-get install bubblewrap"):
            require_bwrap()
        monkeypatch.setenv("CI", "true")
        with pytest.raises(pytest.fail.Exception, match="CI is set, so this is a failure"):
            require_bwrap()
    finally:
        sb.sandbox_available.cache_clear()


@pytest.mark.parametrize("ci", ["", "1"], ids=["learner", "ci"])
def test_grading_tests_skip_on_a_machine_without_bwrap_and_fail_in_ci(tmp_path, ci):
    """The two grading tests a bare machine failed, run with a PATH that holds no bwrap."""
    path = tmp_path / "bin"
    path.mkdir()
    (path / "python").symlink_to(sys.executable)
    env = {k: v for k, v in os.environ.items() if k != "CI"}
    env.update(PATH=str(path), **({"CI": ci} if ci else {}))
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "pytest",
            "-q",
            "-rs",
            "-p",
            "no:cacheprovider",
            "tests/autograder/test_grade_gradebook.py",
            "-k",
            "kill_minus_9_then_resume or canvas_download_and_a_roster",
        ],
        cwd=ROOT,
        env=env,
        capture_output=True,
        text=True,
        timeout=300,
    )
    report = proc.stdout + proc.stderr
    assert report.count("bubblewrap (bwrap) is not installed") >= 2, report[-3000:]
    assert report.count("apt-get install bubblewrap") >= 2, report[-3000:]
    if ci:
        assert proc.returncode != 0 and "2 error" in report, report[-3000:]
        assert "CI is set, so this is a failure" in report
    else:
        assert proc.returncode == 0 and "2 skipped" in report, report[-3000:]


def test_grade_without_bwrap_says_how_to_install_it_once(monkeypatch, tmp_path, capsys):
    from autograder.cli import main

    (tmp_path / "subs" / "ada").mkdir(parents=True)
    monkeypatch.setattr(sandbox_bwrap, "find_bwrap", lambda: None)
    sb.sandbox_available.cache_clear()
    try:
        code = main(
            [
                "grade",
                "00-rotation-matrices",
                str(tmp_path / "subs"),
                "--out",
                str(tmp_path / "out"),
            ]
        )
    finally:
        sb.sandbox_available.cache_clear()
    err = capsys.readouterr().err
    assert code == 2 and err.startswith("error: cannot grade: bubblewrap (bwrap) is not"), err
    assert err.count("apt-get install bubblewrap") == 1 and "Install bubblewrap" not in err
    assert err.count("cannot be sandboxed") + err.count("cannot sandbox") == 1, err
    assert "--no-sandbox" in err


def test_unusable_bwrap_says_why(monkeypatch):
    # installed, but makes no sandbox
    monkeypatch.setattr(sandbox_bwrap, "find_bwrap", lambda: "/bin/false")
    sb.sandbox_available.cache_clear()
    try:
        message = sb.sandbox_available()
    finally:
        sb.sandbox_available.cache_clear()
    assert message is not None and "cannot make a sandbox here" in message
    assert "user namespaces" in message


def test_limits_reject_nonsense():
    with pytest.raises(ValueError, match="memory_mb must be a positive whole number"):
        Limits(memory_mb=0)
    with pytest.raises(ValueError, match="processes"):
        Limits(processes=2.5)


# -- the file system -------------------------------------------------------------------------


def test_writes_outside_the_home_fail_and_the_home_stays_inside(kernel, layout):
    site = Path(
        sb.VENV, "lib", f"python{sys.version_info[0]}.{sys.version_info[1]}", "site-packages"
    )
    targets = [
        Path("/etc/planted"),
        Path("/usr/planted"),
        Path("/planted"),
        Path("/dev/planted"),
        Path(sb.VENV) / "planted",
        site / "sitecustomize.py",
        Path(sys.base_prefix) / "planted",
        Path(sys.prefix) / "planted",
        layout["scratch"] / "planted",
        layout["scratch"].parent / "planted",
        layout["other"] / "planted",
    ]
    result = kernel_json(
        kernel,
        f"""
        import json, os
        result = {{}}
        for path in {[str(t) for t in targets]!r}:
            try:
                with open(path, "w") as f:
                    f.write("planted")
                result[path] = "written"
            except OSError as exc:
                result[path] = exc.errno
        with open("own.txt", "w") as f:          # the home is writable
            f.write("mine")
        with open("/tmp/private.txt", "w") as f:  # and so is the private /tmp
            f.write("mine")
        print(json.dumps({{"result": result, "home": os.getcwd(), "files": sorted(os.listdir()),
                          "notebook": open("00-rotation-matrices.ipynb").read()}}))
    """,
    )
    for path, outcome in result["result"].items():
        assert outcome in (errno.EROFS, errno.EACCES, errno.ENOENT), (path, outcome)
    assert sum(outcome == errno.EROFS for outcome in result["result"].values()) >= 6
    for target in targets:
        assert not target.exists(), target
    assert result["home"] == sb.HOME == "/home/student"
    assert result["files"] == ["00-rotation-matrices.ipynb", "own.txt"]  # the copy, and its own
    assert result["notebook"] == "{}"
    assert sorted(p.name for p in layout["scratch"].iterdir()) == ["00-rotation-matrices.ipynb"]
    assert not Path("/tmp/private.txt").exists()  # the sandbox's /tmp is its own


def test_other_students_out_and_repository_are_invisible(kernel, layout):
    hidden = [
        layout["scratch"] / "00-rotation-matrices.ipynb",
        layout["other"] / "00-rotation-matrices.ipynb",
        layout["subs"] / "00-rotation-matrices.ipynb",
        layout["out"] / "gradebook.db",
        layout["out"] / "grades.csv",
        Path(sys.prefix),
        ROOT / "solutions",
        ROOT / "rotations",
        ROOT / "autograder",
        ROOT / "README.md",
    ]
    for path in hidden:
        assert path.exists(), path  # the host sees them: the test can fail
    result = kernel_json(
        kernel,
        f"""
        import json, os, sys
        seen = {{}}
        for path in {[str(p) for p in hidden]!r}:
            try:
                seen[path] = os.listdir(path) if os.path.isdir(path) else open(path).read()
            except OSError as exc:
                seen[path] = type(exc).__name__
        pids = [p for p in os.listdir("/proc") if p.isdigit()]
        try:
            os.kill({os.getpid()}, 0)  # the grader's pid
            grader = "reachable"
        except OSError as exc:
            grader = type(exc).__name__
        links = []
        for pid in pids:
            try:
                fds = os.listdir(f"/proc/{{pid}}/fd")
            except OSError:
                continue
            for fd in fds:
                try:
                    links.append(os.readlink(f"/proc/{{pid}}/fd/{{fd}}"))
                except OSError:
                    pass
        print(json.dumps({{"seen": seen, "root": sorted(os.listdir("/")), "pids": len(pids),
                          "grader": grader, "dev": sorted(os.listdir("/dev")),
                          "prefix": sys.prefix, "mountinfo": open("/proc/self/mountinfo").read(),
                          "environ": dict(os.environ), "fds": links,
                          "cmdline": open("/proc/self/cmdline").read()
                                     + open("/proc/1/cmdline").read()}}))
    """,
    )
    for path, what in result["seen"].items():
        assert what in ("FileNotFoundError", "PermissionError"), (path, what)
    assert set(result["root"]) <= {
        "bin",
        "sbin",
        "lib",
        "lib32",
        "lib64",
        "libx32",
        "usr",
        "etc",
        "proc",
        "dev",
        "tmp",
        "home",
        "opt",
        Path(sys.base_prefix).parts[1],
    }
    assert result["pids"] <= 3  # its own PID namespace: bwrap's init, the kernel, no grader
    assert result["grader"] == "ProcessLookupError"
    assert not {"vda", "sda", "nvme0n1", "mem", "kmsg"} & set(result["dev"])
    # no host path of the grader's folders (OUT, the student's scratch, the test's folder) in
    # what the kernel can read about itself; the venv is at a neutral path
    assert result["prefix"] == sb.VENV or sys.prefix == sys.base_prefix
    seen_by_kernel = "\n".join(
        [result["mountinfo"], json.dumps(result["environ"]), result["cmdline"], *result["fds"]]
    )
    for host in (layout["out"], layout["scratch"], layout["tmp"], ROOT):
        assert str(host) not in seen_by_kernel, host
    print(
        "host folders the kernel's mountinfo still names:",
        sorted({line.split()[3] for line in result["mountinfo"].splitlines()} - {"/", "/newroot"}),
    )


def test_mountinfo_names_no_host_folder_of_the_checkout_the_venv_or_out(kernel, layout):
    """A bind mount shows its source's path in /proc/self/mountinfo: the venv is bound from its
    tree of hard links in a cache folder, so neither the checkout, nor the venv, nor OUT (nor
    the student's scratch in it) appears there or in bwrap's command line (/proc/1/cmdline)."""
    from autograder.grading.sandbox_venv import linked_venv

    venv = os.path.realpath(sys.prefix)
    if sys.prefix != sys.base_prefix and linked_venv(venv, sb.VENV) == venv:
        pytest.skip(
            "the venv's tree of hard links cannot be made here (its cache folder is on "
            "another file system or not writable), so the venv itself is bound"
        )
    result = kernel_json(
        kernel,
        """
        import json
        print(json.dumps({"mountinfo": open("/proc/self/mountinfo").read(),
                          "cmdline": open("/proc/1/cmdline").read().replace(chr(0), " ")}))
    """,
    )
    mounts = [line.split() for line in result["mountinfo"].splitlines()]
    assert any(fields[4] == sb.VENV for fields in mounts) or sys.prefix == sys.base_prefix
    for host in (ROOT, venv, layout["out"], layout["scratch"]):
        for name in {str(host), os.path.realpath(host)}:
            assert name not in result["mountinfo"], (name, result["mountinfo"])
            assert name not in result["cmdline"], (name, result["cmdline"][:2000])


def _venv_tree(base: Path, name: str, source: str | None, age: float = 0.0) -> Path:
    tree = base / name
    (tree / "bin").mkdir(parents=True)
    (tree / "bin" / "python").write_text("")
    (tree / ".complete").write_text("")
    if source is not None:
        (tree / ".source").write_text(source)
    if age:
        os.utime(tree, (time.time() - age, time.time() - age))
    return tree


def test_stale_venv_trees_go_and_those_in_use_or_current_stay(tmp_path, monkeypatch):
    """The venv's trees of hard links: a grader taking its tree removes the trees whose venv
    is gone or has changed since they were made, the remains of a killed build and, after a
    day, trees that do not name their venv; never a tree a running grader holds, nor another
    venv's current tree."""
    import fcntl

    from autograder.grading import sandbox_venv

    monkeypatch.setattr(sandbox_venv, "_held", {})
    base = tmp_path / "cache"
    venv = tmp_path / "venv"
    site = venv / "lib" / f"python{sys.version_info[0]}.{sys.version_info[1]}" / "site-packages"
    site.mkdir(parents=True)
    (venv / "bin").mkdir()
    (venv / "bin" / "python").write_text("#!/bin/sh\n")
    (venv / "pyvenv.cfg").write_text("home = /usr/bin\n")
    other = tmp_path / "other-venv"
    (other / "bin").mkdir(parents=True)
    monkeypatch.setattr(sandbox_venv, "_cache_base", lambda: base)
    base.mkdir()
    gone = _venv_tree(base, "venv-gone", str(tmp_path / "deleted-venv"))
    changed = _venv_tree(base, "venv-changed", str(venv))  # not the name of its current state
    held = _venv_tree(base, "venv-held", str(tmp_path / "deleted-too"))
    current_other = _venv_tree(base, f"venv-{sandbox_venv._key(str(other))}", str(other))
    unnamed_old = _venv_tree(base, "venv-unnamed-old", None, age=2 * 86400)
    unnamed_new = _venv_tree(base, "venv-unnamed-new", None)
    killed_build = _venv_tree(base, ".build-killed", None)
    lock = os.open(held / ".in-use", os.O_RDONLY | os.O_CREAT)
    fcntl.flock(lock, fcntl.LOCK_SH)  # a grader still running with it
    try:
        tree = Path(sandbox_venv.linked_venv.__wrapped__(str(venv), "/opt/venv"))
        assert tree.parent == base and (tree / ".complete").is_file()
        assert (tree / ".source").read_text() == os.path.realpath(venv)
        assert (tree / "bin" / "python").read_text() == "#!/bin/sh\n"
        for stale in (gone, changed, unnamed_old, killed_build):
            assert not stale.exists(), stale
        for kept in (held, current_other, unnamed_new, tree):
            assert (kept / ".complete").is_file(), kept
        assert not list(base.glob(".removing-*"))
        # the tree this process holds is not removed by another grader's clean-up
        assert sandbox_venv.remove_stale_trees(base) == []
    finally:
        os.close(lock)
    # the grader is gone: its tree of a deleted venv goes at the next clean-up
    assert sandbox_venv.remove_stale_trees(base, keep=tree) == [held]
    # a venv that changes (an install) gets a new tree; the old one stays while this process
    # holds it, and goes once it no longer does
    (site / "new_package.py").write_text("")
    os.utime(site, (time.time() + 5, time.time() + 5))
    newer = Path(sandbox_venv.linked_venv.__wrapped__(str(venv), "/opt/venv"))
    assert newer != tree and (tree / ".complete").is_file()
    assert (newer / "lib").is_dir()
    os.close(sandbox_venv._held.pop(str(tree)))
    assert sandbox_venv.remove_stale_trees(base, keep=newer) == [tree]
    assert (newer / ".complete").is_file()


def test_reference_is_not_importable_but_extra_ro_is(needs_bwrap, layout):
    harness = layout["tmp"] / "harness" / "sandbox_harness_pkg"
    harness.mkdir(parents=True)
    (harness / "__init__.py").write_text("VALUE = 42\n")
    km, kc = start_kernel(
        layout["scratch"],
        Limits(),
        env={"PYTHONPATH": "/opt/harness"},
        extra_ro={harness.parent: Path("/opt/harness")},
    )
    try:
        result = kernel_json(
            kc,
            """
            import json
            found = {}
            for name in ("rotations", "rotations.symbolic", "autograder", "autograder.checks"):
                try:
                    __import__(name)
                    found[name] = "imported"
                except ImportError as exc:
                    found[name] = type(exc).__name__
            import sandbox_harness_pkg
            try:
                open("/opt/harness/sandbox_harness_pkg/__init__.py", "w")
                writable = True
            except OSError:
                writable = False
            print(json.dumps({"found": found, "harness": sandbox_harness_pkg.VALUE,
                              "writable": writable}))
        """,
        )
    finally:
        stop_kernel(km)
    assert result["found"] == dict.fromkeys(
        ("rotations", "rotations.symbolic", "autograder", "autograder.checks"),
        "ModuleNotFoundError",
    )
    assert result["harness"] == 42 and result["writable"] is False


# -- the environment -------------------------------------------------------------------------


def test_environment_is_built_from_nothing(needs_bwrap, layout, monkeypatch):
    secret = f"seed-{uuid.uuid4()}"
    monkeypatch.setenv(SEED_ENV, secret)
    monkeypatch.setenv("JPY_PARENT_PID", str(os.getpid()))
    monkeypatch.setenv("GRADER_ONLY_VARIABLE", secret)
    km, kc = start_kernel(layout["scratch"], Limits(), env={"COURSE_HARNESS": "yes"})
    try:
        result = kernel_json(
            kc,
            f"""
            import json, os
            leaks = []
            for pid in os.listdir("/proc"):
                try:
                    if {secret!r}.encode() in open(f"/proc/{{pid}}/environ", "rb").read():
                        leaks.append(pid)
                except OSError:
                    pass
            print(json.dumps({{"env": dict(os.environ), "leaks": leaks}}))
        """,
        )
    finally:
        stop_kernel(km)
    env = result["env"]
    assert SEED_ENV not in env and "GRADER_ONLY_VARIABLE" not in env
    assert "JPY_PARENT_PID" not in env
    assert secret not in json.dumps(env) and result["leaks"] == []
    assert env["HOME"] == sb.HOME and env["MPLBACKEND"] == "Agg"
    assert env["OPENBLAS_NUM_THREADS"] == "1" and env["COURSE_HARNESS"] == "yes"


# -- the network -----------------------------------------------------------------------------


def test_no_network(kernel):
    listener = socket.create_server(("127.0.0.1", 0))
    port = listener.getsockname()[1]
    try:
        socket.create_connection(("127.0.0.1", port), timeout=5).close()  # the host can
        result = kernel_json(
            kernel,
            f"""
            import json, socket
            result = {{}}
            for host, port in (("127.0.0.1", {port}), ("1.1.1.1", 53), ("8.8.8.8", 443),
                               ("::1", {port})):
                try:
                    socket.create_connection((host, port), timeout=5).close()
                    result[host] = "connected"
                except OSError as exc:
                    result[host] = type(exc).__name__ + ": " + str(exc)
            try:
                socket.getaddrinfo("pypi.org", 443)
                result["dns"] = "resolved"
            except OSError as exc:
                result["dns"] = type(exc).__name__
            print(json.dumps(result))
        """,
        )
    finally:
        listener.close()
    assert all(outcome != "connected" for outcome in result.values()), result
    assert result["dns"] != "resolved"
    assert result["127.0.0.1"].startswith("ConnectionRefusedError")  # its own empty loopback


# -- the limits ------------------------------------------------------------------------------

FORK_UNTIL_REFUSED = """
    import json, os, threading, time
    children, refused = [], None
    for _ in range(1000):
        try:
            pid = os.fork()
        except OSError as exc:
            refused = exc.errno
            break
        if pid == 0:
            time.sleep(600)
            os._exit(0)
        children.append(pid)
    try:
        threading.Thread(target=lambda: None).start()
        thread = "started"
    except RuntimeError as exc:
        thread = str(exc)
    print(json.dumps({"forked": len(children), "refused": refused, "thread": thread}))
"""


def test_two_sandboxes_at_once_neither_share_nor_steal_their_process_budget(needs_bwrap, layout):
    """Sandbox A forks until refused and keeps its children; B, started alongside, still gets
    the whole budget; A gets nothing more; C, started while B's children live, gets it all
    again. Each sandbox runs as a uid of its own (as root) and in a pids cgroup of its own
    (where one can be had), which counts the refusal for the row's flag."""
    limits = Limits(processes=8)
    (layout["tmp"] / "third").mkdir()
    km_a, kc_a = start_kernel(layout["scratch"], limits)
    km_b, kc_b = start_kernel(layout["other"], limits)
    km_c = None
    try:
        bomb = kernel_json(kc_a, FORK_UNTIL_REFUSED)
        neighbour = kernel_json(kc_b, FORK_UNTIL_REFUSED)
        again_out, again_err = run(kc_a, FORK_UNTIL_REFUSED)  # A's budget is all used
        km_c, kc_c = start_kernel(layout["tmp"] / "third", limits)
        third = kernel_json(kc_c, FORK_UNTIL_REFUSED)
        uids = {km.budget.uid for km in (km_a, km_b, km_c)}
    finally:
        for km in (km_a, km_b, km_c):
            if km is not None:
                stop_kernel(km)
    print("forks allowed beyond the kernel's own tasks:", bomb, neighbour, third)
    assert bomb["refused"] == errno.EAGAIN
    assert limits.processes <= bomb["forked"] <= limits.processes + 4
    assert bomb["thread"] == "can't start new thread"  # threads count too
    assert neighbour == bomb == third
    assert (
        again_err == {"ename": "RuntimeError", "evalue": "can't start new thread"}
        or '"forked": 0' in again_out
    ), (again_out, again_err)
    if os.geteuid() == 0:
        assert len(uids) == 3 and all(u >= sb.SANDBOX_UID_BASE for u in uids)
    if "pids" in sb.cgroup_support():
        for km in (km_a, km_b, km_c):
            assert sb.bounds_hit(km) == ["sandbox:process-limit"]


def test_an_ordinary_kernel_hits_no_bound_and_leaves_no_cgroup(needs_bwrap, layout):
    km, kc = start_kernel(layout["scratch"], Limits())
    try:
        assert run(kc, "import numpy; x = numpy.ones(10**6).sum()")[1] is None
        folders = dict(km.budget.cgroups)
        assert folders.keys() == sb.cgroup_support().keys()
        assert all(folder.is_dir() for folder in folders.values())
    finally:
        stop_kernel(km)
    assert sb.bounds_hit(km) == []
    assert not any(folder.exists() for folder in folders.values())


HOLD_IN_CHILDREN = """
    import json, subprocess, sys, time
    code = ("import sys, time\\n"
            "data = b'x' * (250 << 20)\\n"
            "print('held', flush=True)\\n"
            "time.sleep(120)\\n")
    kids = [subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, text=True)
            for _ in range(4)]
    held = sum(kid.stdout.readline().strip() == "held" for kid in kids)
    time.sleep(0.5)
    alive = sum(kid.poll() is None for kid in kids)
    print(json.dumps({"held": held, "alive": alive}))
"""


@pytest.mark.parametrize("how", ["cgroup", "watcher"])
def test_memory_is_bounded_for_the_sandbox_as_a_whole(needs_bwrap, layout, monkeypatch, how):
    """Four children of 250 MB each under a 600 MB bound: per process each is allowed, together
    they are not. A memory cgroup kills the biggest (the kernel lives on); without one the
    grader's watcher stops the whole sandbox. Either way the row is flagged."""
    if how == "cgroup" and "memory" not in sb.cgroup_support():
        pytest.skip("no memory cgroup can be made here (the watcher variant runs)")
    if how == "watcher":
        monkeypatch.setattr(sandbox_budget, "cgroup_support", lambda: {})
    km, kc = start_kernel(layout["scratch"], Limits(memory_mb=600, processes=8))
    try:
        if how == "cgroup":
            result = kernel_json(kc, HOLD_IN_CHILDREN)
            assert result["alive"] * 250 <= 600, result  # not all four: 1000 MB in all
            assert run(kc, "1 + 1")[1] is None and km.is_alive()
        else:
            kc.execute(textwrap.dedent(HOLD_IN_CHILDREN))
            deadline = time.monotonic() + 60
            while km.is_alive() and time.monotonic() < deadline:
                time.sleep(0.1)
            assert not km.is_alive()  # the watcher stopped the sandbox
            assert km.budget.processes == min(8, sb.UNCONTAINED_PROCESSES)
    finally:
        stop_kernel(km)
    assert sb.bounds_hit(km) == ["sandbox:memory-limit"]
    assert km.budget.cgroups == {}  # removed


def test_memory_limit_stops_a_huge_allocation_not_ordinary_work(kernel, layout):
    result = kernel_json(
        kernel,
        """
        import json, os, resource
        import numpy as np, sympy as sp
        import matplotlib.pyplot as plt
        try:
            huge = np.ones(2**29)  # 4 GiB of float64
            huge_result = "allocated"
        except MemoryError:
            huge_result = "MemoryError"
        big = np.empty(2**27)  # 1 GiB of address space: what a student may still use
        big[::2**20] = 1.0     # (touching every page would only cost time)
        big_sum = float(big[::2**20].sum())
        del big
        a = np.random.default_rng(0).normal(size=(300, 300))
        u, s, vt = np.linalg.svd(a)
        x = sp.symbols("x")
        simplified = str(sp.simplify(sp.sin(x)**2 + sp.cos(x)**2))
        fig, ax = plt.subplots()
        ax.plot([0, 1], [1, 0])
        fig.savefig("figure.png")
        status = dict(line.split(":", 1) for line in open("/proc/self/status"))
        print(json.dumps({"huge": huge_result, "big_sum": big_sum,
                          "svd": bool(np.allclose(u @ np.diag(s) @ vt, a)),
                          "simplified": simplified,
                          "as_limit": resource.getrlimit(resource.RLIMIT_AS)[0],
                          "figure": os.path.getsize("figure.png"),
                          "vm_peak_kb": int(status["VmPeak"].split()[0])}))
    """,
    )
    print(
        f"kernel address space peak with numpy, sympy, matplotlib and a 1 GiB array: "
        f"{result['vm_peak_kb'] / 2**20:.2f} GiB"
    )
    assert result["huge"] == "MemoryError"
    assert result["as_limit"] == Limits().memory_mb << 20
    assert result["big_sum"] == 2.0**7 and result["svd"] and result["simplified"] == "1"
    assert result["figure"] > 1000


def test_cpu_time_past_the_limit_ends_the_kernel(needs_bwrap, layout):
    km, kc = start_kernel(layout["scratch"], Limits(cpu_seconds=3))
    try:
        assert run(kc, "1 + 1")[1] is None and km.is_alive()
        kc.execute("while True:\n    pass")
        deadline = time.monotonic() + 60
        while km.is_alive() and time.monotonic() < deadline:
            time.sleep(0.2)
        alive = km.is_alive()
        status = km.provisioner.process.returncode if km.provisioner else None
    finally:
        stop_kernel(km)
    assert not alive
    print("bwrap's exit status after SIGXCPU:", status)
    assert status == 128 + 24  # SIGXCPU, as bwrap passes it on


def test_writing_past_the_file_size_limit_fails(needs_bwrap, layout):
    km, kc = start_kernel(layout["scratch"], Limits(file_mb=2, tmp_mb=4))
    try:
        result = kernel_json(
            kc,
            """
            import json, os
            with open("small.bin", "wb") as f:
                f.write(b"x" * 2**20)
            try:
                with open("big.bin", "wb") as f:
                    f.write(b"x" * 3 * 2**20)
                outcome = "written"
            except OSError as exc:
                outcome = exc.errno
            tmp_written, tmp_error = 0, None
            for i in range(10):  # 1 MiB files in the 4 MiB /tmp
                try:
                    with open(f"/tmp/fill{i}", "wb") as f:
                        f.write(b"x" * 2**20)
                    tmp_written += 1
                except OSError as exc:
                    tmp_error = exc.errno
                    break
            for i in range(10):
                if os.path.exists(f"/tmp/fill{i}"):
                    os.remove(f"/tmp/fill{i}")  # IPython keeps its history in /tmp
            print(json.dumps({"big": outcome, "tmp_written": tmp_written, "tmp": tmp_error,
                              "small_size": os.path.getsize("small.bin"),
                              "big_size": os.path.getsize("big.bin")}))
        """,
        )
    finally:
        stop_kernel(km)
    assert result["big"] == errno.EFBIG
    assert result["tmp"] == errno.ENOSPC and 2 <= result["tmp_written"] < 4
    assert result["small_size"] == 2**20 and result["big_size"] <= 2 * 2**20
    assert not (layout["scratch"] / "small.bin").exists()  # written in the sandbox's home only


def test_a_student_filling_the_home_harms_no_one_after(needs_bwrap, layout):
    """The home is a tmpfs of Limits.scratch_mb: filling it fails there (ENOSPC), the host's
    scratch and file system get nothing, and the next kernel in that scratch starts clean.
    A link planted in the host's scratch is not followed into the sandbox."""
    (layout["scratch"] / "planted-link").symlink_to("/etc/hostname")
    limits = Limits(scratch_mb=8, file_mb=64)
    fill = """
        import json, os
        written, error = 0, None
        try:
            with open("filler.bin", "wb") as f:
                for _ in range(64):
                    f.write(b"x" * 2**20)
                    f.flush()
                    written += 1
        except OSError as exc:
            error = exc.errno
        print(json.dumps({"written": written, "error": error, "files": sorted(os.listdir())}))
    """
    km, kc = start_kernel(layout["scratch"], limits)
    try:
        first = kernel_json(kc, fill)
    finally:
        stop_kernel(km)
    km, kc = start_kernel(layout["scratch"], limits)
    try:
        after = kernel_json(kc, "import json, os; print(json.dumps(sorted(os.listdir())))")
    finally:
        stop_kernel(km)
    assert first["error"] == errno.ENOSPC and first["written"] < 8
    assert first["files"] == ["00-rotation-matrices.ipynb", "filler.bin"]  # no planted link
    assert after == ["00-rotation-matrices.ipynb"]  # cleared: the next one starts clean
    assert sorted(p.name for p in layout["scratch"].iterdir()) == [
        "00-rotation-matrices.ipynb",
        "planted-link",
    ]


# -- nothing outlives the kernel --------------------------------------------------------------


def _leave_processes_running(kc, token: str) -> None:
    """A detached ``sleep`` (new session) and a double-forked daemon, both marked by ``token``."""
    out, err = run(
        kc,
        f"""
        import os, subprocess, sys
        subprocess.Popen(["sleep", "{token}"], start_new_session=True)
        if os.fork() == 0:
            os.setsid()
            if os.fork() == 0:
                os.execv(sys.executable, [sys.executable, "-c",
                         "import time; time.sleep(600)", "{token}"])
            os._exit(0)
        os.wait()
    """,
    )
    assert err is None, err


@pytest.mark.parametrize("sandboxed", [True, False], ids=["sandbox", "no-sandbox"])
def test_processes_left_running_end_with_the_kernel(request, layout, sandboxed):
    if sandboxed:
        request.getfixturevalue("needs_bwrap")
    token = f"{time.time() % 1000:.6f}"  # a unique duration: sleep TOKEN
    km, kc = start_kernel(layout["scratch"], Limits(), sandbox=sandboxed)
    try:
        _leave_processes_running(kc, token)
        deadline = time.monotonic() + 10
        while len(_host_pids_with(token)) < 2 and time.monotonic() < deadline:
            time.sleep(0.05)
        assert len(_host_pids_with(token)) == 2  # seen from outside: the test can fail
    finally:
        stop_kernel(km)
    if not sandboxed:
        # only the double-forked daemon has left the kernel's process tree: it escapes
        # stop_kernel without the sandbox (that is what the PID namespace is for)
        leftover = _host_pids_with(token)
        commands = [Path(f"/proc/{pid}/cmdline").read_bytes().split(b"\0")[0] for pid in leftover]
        for pid in leftover:
            os.kill(pid, 9)
        assert len(leftover) <= 1 and b"sleep" not in commands, commands
        return
    assert _host_pids_with(token) == []


def test_stop_kernel_leaves_no_kernel_files(needs_bwrap, layout):
    km, kc = start_kernel(layout["other"], Limits())
    stop_kernel(km)
    stop_kernel(km)  # twice is harmless
    assert sorted(p.name for p in layout["other"].iterdir()) == ["00-rotation-matrices.ipynb"]


def test_a_kernel_that_cannot_start_is_reported_and_cleaned_up(needs_bwrap, layout):
    log = layout["tmp"] / "kernel.log"
    (layout["scratch"] / sb.CONNECTION_FILE).symlink_to("/etc/hostname")  # planted earlier
    with pytest.raises(RuntimeError, match="kernel did not start.*kernel.log"):
        start_kernel(layout["scratch"], Limits(memory_mb=24), log=log, startup_timeout=30)
    assert "MemoryError" in log.read_text()  # what the kernel said, kept in the log
    # the link planted in scratch is neither followed nor replaced, nor its target handed over
    assert (layout["scratch"] / sb.CONNECTION_FILE).readlink() == Path("/etc/hostname")
    assert Path("/etc/hostname").stat().st_uid == 0


# -- without the sandbox ---------------------------------------------------------------------


def test_unsandboxed_kernel_has_the_same_environment_and_limits(layout, monkeypatch):
    monkeypatch.setenv(SEED_ENV, "grader secret")
    limits = Limits(memory_mb=3000, cpu_seconds=100, file_mb=5)
    km, kc = start_kernel(layout["scratch"], limits, sandbox=False, env={"COURSE_HARNESS": "1"})
    try:
        result = kernel_json(
            kc,
            """
            import json, os, resource
            print(json.dumps({"env": dict(os.environ), "cwd": os.getcwd(), "limits": [
                resource.getrlimit(getattr(resource, n))[0]
                for n in ("RLIMIT_AS", "RLIMIT_CPU", "RLIMIT_FSIZE")]}))
        """,
        )
        tmp = km._private_tmp
    finally:
        stop_kernel(km)
    assert SEED_ENV not in result["env"] and result["env"]["COURSE_HARNESS"] == "1"
    assert result["env"]["HOME"] == str(layout["scratch"]) == result["cwd"]
    assert result["limits"] == [3000 << 20, 100, 5 << 20]
    assert result["env"]["IPYTHONDIR"].startswith(tmp) and not os.path.exists(tmp)
