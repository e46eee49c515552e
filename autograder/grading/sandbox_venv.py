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
"""

from __future__ import annotations

import hashlib
import os
import shutil
import stat
import sys
import tempfile
from functools import lru_cache
from pathlib import Path

__all__ = ["linked_venv"]

#: Files of at most this size that contain the venv's or the checkout's path are rewritten.
_REWRITE_MAX = 256 * 1024
#: Format of a tree; a new format makes new trees.
_FORMAT = 1


def _cache_base() -> Path:
    if os.geteuid() == 0:
        return Path("/var/cache/rotations-sandbox")
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "rotations-sandbox"


def _private_folder(folder: Path) -> bool:
    """``folder`` exists as a real folder of ours that nobody else may write to."""
    folder.mkdir(mode=0o755, parents=True, exist_ok=True)
    info = os.lstat(folder)
    return (stat.S_ISDIR(info.st_mode) and info.st_uid == os.geteuid()
            and not info.st_mode & 0o022)


def _key(venv: str) -> str:
    digest = hashlib.sha256(f"{_FORMAT}|{venv}".encode())
    site = Path(venv, "lib", f"python{sys.version_info[0]}.{sys.version_info[1]}",
                "site-packages")
    for path in (Path(venv), Path(venv, "bin"), site, Path(venv, "pyvenv.cfg")):
        try:
            digest.update(str(os.stat(path).st_mtime_ns).encode() + b"|")
        except OSError:
            digest.update(b"-|")
    return digest.hexdigest()[:24]


def _names(venv: str) -> list[bytes]:
    """The host paths a rewritten file must not name: the venv's and the checkout's."""
    checkout = Path(__file__).resolve().parents[2]
    return sorted({os.fsencode(p) for p in (venv, os.path.abspath(sys.prefix), str(checkout))},
                  key=len, reverse=True)


def _neutral(data: bytes, names: list[bytes], inside: bytes) -> bytes:
    for name in names:
        data = data.replace(name, inside)
    return data


def _may_name_paths(folder: str, name: str) -> bool:
    """Whether a venv's file is one of those that pip and venv write with absolute paths:
    the venv's own top files, its scripts, ``.pth`` and ``.egg-link`` files and the records
    of where a package was installed from."""
    return (folder in (".", "bin") or name.endswith((".pth", ".egg-link"))
            or name == "direct_url.json")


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
                        data = b"".join(line for line in data.splitlines(keepends=True)
                                        if not line.startswith(b"command"))
                    out.write_bytes(_neutral(data, names, inside_b))
                    os.chmod(out, stat.S_IMODE(info.st_mode))
                    continue
            os.link(src, out)


@lru_cache(maxsize=4)
def linked_venv(venv: str, inside: str) -> str:
    """The host folder to bind at ``inside`` for the venv ``venv``: its tree of hard links,
    made if needed, else ``venv`` itself."""
    venv = os.path.realpath(venv)
    base = _cache_base()
    try:
        if not _private_folder(base) or os.stat(base).st_dev != os.stat(venv).st_dev:
            return venv
        final = base / f"venv-{_key(venv)}"
        if (final / ".complete").is_file():
            return str(final)
        build = Path(tempfile.mkdtemp(prefix=".build-", dir=base))
        try:
            os.chmod(build, 0o755)
            _build(venv, build, inside)
            (build / ".complete").write_text("")
            try:
                os.rename(build, final)
            except OSError:  # another grader made it first
                if not (final / ".complete").is_file():
                    raise
        finally:
            shutil.rmtree(build, ignore_errors=True)
        return str(final)
    except OSError:
        return venv
