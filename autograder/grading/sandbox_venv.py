"""The grader's virtual environment as the sandbox binds it: a copy made of hard links.

A bind mount shows its source's path in ``/proc/self/mountinfo`` (the path of the bound folder
within its file system), so binding the venv itself would tell every kernel where the course's
checkout and venv live on the grader's machine. The sandbox binds instead a tree of hard links
to the venv's files, kept in a cache folder whose path names nothing of the course
(``/var/cache/rotations-sandbox/venv-<hash>`` as root, else under ``~/.cache``): the same
files, no copy of their data. The few small files that name the venv or the checkout
(``pyvenv.cfg``, the editable install's finder and ``.pth``, ``direct_url.json``, the scripts'
``#!`` lines) are written anew without those paths; the editable install then maps nothing,
as it maps nothing the sandbox can reach anyway.

A tree is made once per state of the venv (its path and the times its top folders last
changed: an install or removal makes a new one), in a temporary folder renamed into place, so
two graders starting at once both get a whole tree. Where no such tree can be made (the cache
on another file system than the venv, no room for it) the venv itself is bound.

A grader holds a shared lock (``flock``) on the tree it binds (its ``.in-use`` file) for as long
as it runs, and each tree names the venv it was made from (``.source``). Whenever a grader takes
its tree, the trees nobody holds whose venv is gone or has changed since they were made are
removed (:func:`remove_stale_trees`), as are the remains of builds that were killed; a tree
made before trees named their venv is removed once nobody holds it and it is older than
:data:`UNNAMED_MAX_AGE`.
"""

from __future__ import annotations

import contextlib
import fcntl
import hashlib
import os
import shutil
import stat
import sys
import tempfile
import time
from functools import lru_cache
from pathlib import Path

__all__ = ["linked_venv", "remove_stale_trees"]

#: Files of at most this size that contain the venv's or the checkout's path are rewritten.
_REWRITE_MAX = 256 * 1024
#: Format of a tree; a new format makes new trees.
_FORMAT = 1
#: Files of a tree: it is whole, the venv it was made from, the lock its users hold.
_COMPLETE, _SOURCE, _IN_USE = ".complete", ".source", ".in-use"
#: Age (seconds) past which a tree that does not name its venv, and that nobody holds, goes.
UNNAMED_MAX_AGE = 24 * 3600
#: The locks this process holds (tree -> open file): released when it exits.
_held: dict[str, int] = {}


def _cache_base() -> Path:
    if os.geteuid() == 0:
        return Path("/var/cache/rotations-sandbox")
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "rotations-sandbox"


def _private_folder(folder: Path) -> bool:
    """``folder`` exists as a real folder of ours that nobody else may write to."""
    folder.mkdir(mode=0o755, parents=True, exist_ok=True)
    info = os.lstat(folder)
    return stat.S_ISDIR(info.st_mode) and info.st_uid == os.geteuid() and not info.st_mode & 0o022


def _key(venv: str) -> str:
    digest = hashlib.sha256(f"{_FORMAT}|{venv}".encode())
    site = Path(venv, "lib", f"python{sys.version_info[0]}.{sys.version_info[1]}", "site-packages")
    for path in (Path(venv), Path(venv, "bin"), site, Path(venv, "pyvenv.cfg")):
        try:
            digest.update(str(os.stat(path).st_mtime_ns).encode() + b"|")
        except OSError:
            digest.update(b"-|")
    return digest.hexdigest()[:24]


def _names(venv: str) -> list[bytes]:
    """The host paths a rewritten file must not name: the venv's and the checkout's."""
    checkout = Path(__file__).resolve().parents[2]
    return sorted(
        {os.fsencode(p) for p in (venv, os.path.abspath(sys.prefix), str(checkout))},
        key=len,
        reverse=True,
    )


def _neutral(data: bytes, names: list[bytes], inside: bytes) -> bytes:
    for name in names:
        data = data.replace(name, inside)
    return data


def _may_name_paths(folder: str, name: str) -> bool:
    """Whether a venv's file is one of those that pip and venv write with absolute paths:
    the venv's own top files, its scripts, ``.pth`` and ``.egg-link`` files and the records
    of where a package was installed from."""
    return (
        folder in (".", "bin") or name.endswith((".pth", ".egg-link")) or name == "direct_url.json"
    )


def _build(venv: str, dest: Path, inside: str) -> None:
    names = _names(venv)
    inside_b = os.fsencode(inside)
    for top, dirs, files in os.walk(venv):
        rel = os.path.relpath(top, venv)
        here = dest / rel if rel != "." else dest
        for name in dirs:
            src = os.path.join(top, name)
            if os.path.islink(src):
                os.symlink(os.readlink(src), here / name)
            else:
                (here / name).mkdir(mode=0o755)
        dirs[:] = [d for d in dirs if not os.path.islink(os.path.join(top, d))]
        for name in files:
            src, out = os.path.join(top, name), here / name
            info = os.lstat(src)
            if stat.S_ISLNK(info.st_mode):
                os.symlink(os.readlink(src), out)
                continue
            if not stat.S_ISREG(info.st_mode):
                continue
            if name.startswith("__editable__"):
                out.write_bytes(b"")  # the editable install: it maps nothing in the sandbox
                continue
            if info.st_size <= _REWRITE_MAX and _may_name_paths(rel, name):
                with open(src, "rb") as f:
                    data = f.read()
                if any(n in data for n in names):
                    if name == "pyvenv.cfg":  # its command line names the venv's folder
                        data = b"".join(
                            line
                            for line in data.splitlines(keepends=True)
                            if not line.startswith(b"command")
                        )
                    out.write_bytes(_neutral(data, names, inside_b))
                    os.chmod(out, stat.S_IMODE(info.st_mode))
                    continue
            os.link(src, out)


def _hold(tree: Path) -> bool:
    """Take a shared lock on ``tree`` for the rest of this process; False when the tree is
    not whole (being removed, or not made)."""
    if str(tree) in _held:
        return True
    try:
        fd = os.open(tree / _IN_USE, os.O_RDONLY | os.O_CREAT | os.O_CLOEXEC | os.O_NOFOLLOW, 0o644)
    except FileNotFoundError:  # removed meanwhile
        return False
    fcntl.flock(fd, fcntl.LOCK_SH)
    if not (tree / _COMPLETE).is_file():  # removed while we waited for the lock
        os.close(fd)
        return False
    _held[str(tree)] = fd
    return True


def _stale(tree: Path) -> bool:
    """Whether nobody needs ``tree`` any more, by what it records (not by its lock)."""
    if tree.name.startswith(".build-"):
        return True  # a build holds its folder's lock while it runs
    try:
        source = (tree / _SOURCE).read_text(encoding="utf-8")
    except FileNotFoundError:
        try:
            age = time.time() - os.lstat(tree).st_mtime
        except OSError:
            return False
        return age > UNNAMED_MAX_AGE
    except (OSError, UnicodeDecodeError):
        return False
    return not os.path.isdir(source) or tree.name != f"venv-{_key(source)}"


def remove_stale_trees(base: Path, keep: Path | None = None) -> list[Path]:
    """Remove the trees of ``base`` (but ``keep``) that are stale (:func:`_stale`) and that no
    process holds; returns those removed."""
    removed = []
    try:
        entries = sorted(base.iterdir())
    except OSError:
        return removed
    for tree in entries:
        if (
            tree == keep
            or not (tree.name.startswith(("venv-", ".build-")))
            or (str(tree) in _held)
            or tree.is_symlink()
            or not tree.is_dir()
        ):
            continue
        if not _stale(tree):
            continue
        try:
            fd = os.open(
                tree / _IN_USE, os.O_RDONLY | os.O_CREAT | os.O_CLOEXEC | os.O_NOFOLLOW, 0o644
            )
        except OSError:
            continue
        try:
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except OSError:
                continue  # a grader (or a build) holds it
            with contextlib.suppress(FileNotFoundError):
                os.unlink(tree / _COMPLETE)  # a grader waiting for the lock then builds anew
            gone = base / f".removing-{tree.name}-{os.getpid()}"
            try:
                os.rename(tree, gone)
            except OSError:
                continue
            shutil.rmtree(gone, ignore_errors=True)
            removed.append(tree)
        finally:
            os.close(fd)
    for gone in base.glob(".removing-*"):  # a removal that was killed
        shutil.rmtree(gone, ignore_errors=True)
    return removed


@lru_cache(maxsize=4)
def linked_venv(venv: str, inside: str) -> str:
    """The host folder to bind at ``inside`` for the venv ``venv``: its tree of hard links,
    made if needed (and held while this process runs), else ``venv`` itself."""
    venv = os.path.realpath(venv)
    base = _cache_base()
    try:
        if not _private_folder(base) or os.stat(base).st_dev != os.stat(venv).st_dev:
            return venv
        final = base / f"venv-{_key(venv)}"
        if not ((final / _COMPLETE).is_file() and _hold(final)):
            _make(venv, final, inside)
            if not _hold(final):
                return venv
        if not (final / _SOURCE).is_file():  # made before trees named their venv
            _write_source(final, venv)
        remove_stale_trees(base, keep=final)
        return str(final)
    except OSError:
        return venv


def _write_source(tree: Path, venv: str) -> None:
    fd, tmp = tempfile.mkstemp(dir=tree, prefix=".source-")
    with os.fdopen(fd, "w", encoding="utf-8") as f:
        f.write(venv)
    os.chmod(tmp, 0o644)
    os.replace(tmp, tree / _SOURCE)


def _make(venv: str, final: Path, inside: str) -> None:
    """Build the tree of ``venv`` in a temporary folder (locked while it is built) and rename
    it to ``final``."""
    build = Path(tempfile.mkdtemp(prefix=".build-", dir=final.parent))
    lock = os.open(build / _IN_USE, os.O_RDONLY | os.O_CREAT | os.O_CLOEXEC, 0o644)
    try:
        fcntl.flock(lock, fcntl.LOCK_SH)
        os.chmod(build, 0o755)
        _build(venv, build, inside)
        _write_source(build, venv)
        (build / _COMPLETE).write_text("")
        try:
            os.rename(build, final)
        except OSError:  # another grader made it first
            if not (final / _COMPLETE).is_file():
                raise
    finally:
        os.close(lock)
        shutil.rmtree(build, ignore_errors=True)
