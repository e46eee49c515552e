"""The plans of a notebook's visible tests, kept on disk for ``python -m autograder check``.

A learner checks the same exercise again and again; the probes of its visible tests (planned
against the model solution with the public seed, :func:`autograder.grading.judge.plan_cell`)
depend only on the instructor's source notebook and on the code of the course's packages, never
on the learner's notebook.  So they are planned once and kept in a cache folder, keyed by a
hash of the source notebook, of every file of ``autograder`` and ``rotations`` and of the
Python and numpy versions: any change of those plans afresh.

Only the self-check reads this cache (it is the learner's own machine and only the visible
tests are in it); ``grade`` always plans, with the private seed.  The folder is
``$ROTATIONS_CACHE_DIR``, else ``$XDG_CACHE_HOME/rotations-course/plans``, else
``~/.cache/rotations-course/plans``; when it cannot be written the plans are simply made
every time.
"""

from __future__ import annotations

import hashlib
import json
import os
import sys
import tempfile
from functools import lru_cache
from pathlib import Path

__all__ = ["cache_dir", "code_fingerprint", "visible_plans"]

#: Format of a cache entry; a new format never reads an old entry.
FORMAT = 1
_PACKAGES = ("autograder", "rotations")


def cache_dir() -> Path:
    env = os.environ.get("ROTATIONS_CACHE_DIR")
    if env:
        return Path(env)
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "rotations-course" / "plans"


@lru_cache(maxsize=1)
def code_fingerprint() -> str:
    """A hash of the course's packages (every file but bytecode) and of Python's and numpy's
    versions: what planning depends on besides the source notebook."""
    import numpy

    digest = hashlib.sha256(f"{FORMAT}|{sys.version}|{numpy.__version__}".encode())
    root = Path(__file__).resolve().parents[2]
    for package in _PACKAGES:
        for path in sorted((root / package).rglob("*")):
            if (
                path.is_file()
                and "__pycache__" not in path.parts
                and path.suffix not in (".pyc", ".so")
            ):
                digest.update(str(path.relative_to(root)).encode() + b"\0")
                digest.update(hashlib.sha256(path.read_bytes()).digest())
    return digest.hexdigest()


def _key(source_path: Path, tests) -> str:
    digest = hashlib.sha256(code_fingerprint().encode())
    digest.update(Path(source_path).read_bytes())
    digest.update(json.dumps(tests).encode())
    return digest.hexdigest()


def _read(path: Path):
    try:
        entry = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    if not isinstance(entry, dict) or entry.get("format") != FORMAT:
        return None
    return entry.get("plans")


def _write(path: Path, plans: dict) -> None:
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=".plans-")
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            json.dump({"format": FORMAT, "plans": plans}, f)
        os.replace(tmp, path)  # whole entries only, also with two checks at once
    except OSError:
        pass


def visible_plans(source_path: Path, tests, solution) -> dict:
    """The plans (grade id -> ``CellPlan``) of ``tests`` (grade id, points, visible source) of
    the source notebook at ``source_path``: from the cache, else planned with ``solution()``
    (a function returning the model solution's namespace) and kept for the next check."""
    from .judge import CellPlan, plan_cell

    path = cache_dir() / f"{_key(source_path, tests)}.json"
    stored = _read(path)
    if isinstance(stored, dict) and set(stored) == {gid for gid, _, _ in tests}:
        return {
            gid: CellPlan(gid, list(p["probes"]), list(p["starts"])) for gid, p in stored.items()
        }
    namespace = solution()
    plans = {gid: plan_cell(gid, source, namespace) for gid, _, source in tests}
    data = {gid: {"probes": p.probes, "starts": p.starts} for gid, p in plans.items()}
    if json.loads(json.dumps(data)) == data:  # plain JSON data: a reread plan is the same
        _write(path, data)
    return plans
