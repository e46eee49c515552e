"""The student folders of SUBMISSIONS: who handed in what.  Each folder is one student; in it
each notebook of the assignment is matched to a file by name as a person means it (copies,
renames), the one holding the most work wins, and every other file and every symbolic link is
named in a flag.  What cannot be graded (missing, unreadable, a linked folder) is decided here
as a row without running anything."""

from __future__ import annotations

import os
import re
from dataclasses import dataclass, field
from pathlib import Path

from ..cells import nbgrader_meta
from ..results import NotebookResult, not_graded
from ..roster import SAFE_ID, loose_key
from ..source import Assignment, SourceNotebook
from ..submission import changed_test_cells, prepare_submission, read_notebook_file

__all__ = ["Submission", "match_notebooks", "notebook_key", "read_folders"]

#: Folders of SUBMISSIONS that are not students (made by tools, not by people).
NOT_STUDENTS = {".ipynb_checkpoints", ".git", "__MACOSX", "__pycache__"}


@dataclass
class Submission:
    student_id: str
    work_id: str
    to_grade: dict[str, Path] = field(default_factory=dict)
    flags: dict[str, list[str]] = field(default_factory=dict)
    decided: dict[str, NotebookResult] = field(default_factory=dict)


def _candidates(folder: Path, links: list[str] | None = None) -> list[Path]:
    """The notebooks of a student's folder: regular files only, found without following a
    symbolic link (a link could reach the solutions, another student or any file of the
    grader's); the links met are added to ``links`` (relative paths)."""
    found = []
    for root, dirs, names in os.walk(folder, followlinks=False):
        here = Path(root)
        for name in list(dirs):
            if (here / name).is_symlink():
                dirs.remove(name)
                if links is not None:
                    links.append((here / name).relative_to(folder).as_posix())
            elif name in NOT_STUDENTS:
                dirs.remove(name)
        for name in names:
            p = here / name
            if p.is_symlink():
                if links is not None:
                    links.append(p.relative_to(folder).as_posix())
                continue
            if name.endswith(".ipynb") and name not in NOT_STUDENTS:
                found.append(p)
    return sorted(found, key=lambda p: (len(p.relative_to(folder).parts), str(p)))


#: What browsers, Jupyter, the LMSs and people add to a notebook's name when they copy it.
_COPY_MARKS = re.compile(
    r"(^copy[ _-]*of[ _-]+)|([ _-]*\(\d+\)$)|([ _-]*copy\d*$)|([ _-]*checkpoint$)"
    r"|([ _-]+\d{1,2}$)",
    re.I,
)


def notebook_key(stem: str, copy_marks: bool = False) -> str:
    """A notebook's name as a person means it: case, spaces, underscores and dashes ignored;
    with ``copy_marks`` also the marks of a copy (``Copy of ``, `` (1)``, ``-Copy1``,
    Canvas's ``-1``)."""
    text = stem.strip()
    while copy_marks:
        shorter = _COPY_MARKS.sub("", text).strip()
        if shorter == text or not shorter:
            break
        text = shorter
    return loose_key(text)


def _work(nb, stubs: dict[str, str]) -> tuple[int, int]:
    """How much work a notebook holds: answer cells changed from the released stub, then the
    characters written in them and in the student's own cells."""
    changed, written = set(), 0
    for cell in nb.cells:
        gid = nbgrader_meta(cell).get("grade_id")
        text = str(cell.get("source", "")).strip()
        if gid in stubs:
            if text != stubs[gid].strip():
                changed.add(gid)
                written += len(text)
        elif not gid:
            written += len(text)
    return len(changed), written


def work_done(path: Path, source: SourceNotebook) -> tuple[int, int]:
    """How much work the notebook at ``path`` holds, its cells read as the release defines
    them (see :func:`_work`); (-1, 0) when it is unreadable."""
    try:
        nb = read_notebook_file(path)
    except (ValueError, OSError):
        return -1, 0
    prepare_submission(nb, source)
    return _work(nb, source.stub_answers)


def match_notebooks(folder: Path, info: Assignment):
    """Map each expected notebook to a file of ``folder``, and flags saying how.

    Names are compared as a person means them (:func:`notebook_key`: ``00 rotation
    matrices.ipynb``, ``00-rotation-matrices (1).ipynb``, ``Copy of 00_Rotation_Matrices.ipynb``
    are all ``00-rotation-matrices``).  Among the files of one notebook the one holding the
    most work is graded (:func:`_work`; the exact name, then the newest, on a tie).  When
    exactly one notebook is missing and exactly one file is left, that file is graded.  Every
    other file is named in a flag (``also-handed-in:``, ``unmatched:``), and so is every
    symbolic link (``link-not-followed:``): nothing handed in goes unmentioned.
    """
    links: list[str] = []
    cands = _candidates(folder, links)
    chosen: dict[str, Path] = {}
    flags: dict[str, list[str]] = {nb: [] for nb in info.notebooks}
    keys = {nb: notebook_key(nb) for nb in info.notebooks}
    # each file to the notebook whose name its own contains, the longest name first
    owner: dict[Path, str] = {}
    for p in cands:
        key, bare = notebook_key(p.stem), notebook_key(p.stem, copy_marks=True)
        hits = [nb for nb in info.notebooks if keys[nb] and keys[nb] in key]
        if hits:
            owner[p] = max(hits, key=lambda nb: (key == keys[nb], bare == keys[nb], len(keys[nb])))
    left = [p for p in cands if p not in owner]
    rel = lambda p: p.relative_to(folder).as_posix()  # noqa: E731
    for nb in info.notebooks:
        close = [p for p in cands if owner.get(p) == nb]
        if not close:
            continue
        src = info.sources[nb]
        pick = max(
            close,
            key=lambda p: (work_done(p, src), p.name == f"{nb}.ipynb", p.stat().st_mtime, str(p)),
        )
        chosen[nb] = pick
        flags[nb] += [f"also-handed-in:{rel(other)}" for other in close if other != pick]
    missing = [nb for nb in info.notebooks if nb not in chosen]
    if len(missing) == 1 and len(left) == 1:
        chosen[missing[0]] = left.pop()
    for nb, path in chosen.items():
        if path.name != f"{nb}.ipynb":
            flags[nb].insert(0, f"renamed:{rel(path)}")
    if left:
        unmatched = "unmatched:" + ",".join(rel(p) for p in left)
        for nb in [nb for nb in info.notebooks if nb not in chosen] or info.notebooks[:1]:
            flags[nb].append(unmatched)
    for nb in info.notebooks[:1]:
        flags[nb] += [f"link-not-followed:{link}" for link in links]
    return chosen, flags


def work_id_for(student_id: str, index: int, taken: set[str]) -> str:
    """A folder name for the student's scratch space (the id itself when it is safe)."""
    if SAFE_ID.match(student_id) and student_id not in taken:
        return student_id
    safe = re.sub(r"[^A-Za-z0-9_.@-]", "_", student_id).strip("._") or "student"
    return f"s{index:04d}-{safe}"


def student_name(folder_name: str) -> tuple[str, list[str]]:
    """The student id of a folder name, and flags: a name that is not UTF-8 (its bytes kept
    as ``\\xNN``) or holds control characters gets a printable alias."""
    flags = []
    try:
        folder_name.encode("utf-8")
        name = folder_name
    except UnicodeEncodeError:
        name = os.fsencode(folder_name).decode("utf-8", "backslashreplace")
        flags.append("folder-name-not-utf8")
    clean = re.sub(r"[\x00-\x1f\x7f]", lambda m: f"\\x{ord(m.group()):02x}", name)
    if clean != name and not flags:
        flags.append("folder-name-control-characters")
    return clean, flags


def read_folders(submissions: Path, info: Assignment) -> list[Submission]:
    """Every student folder of ``submissions`` (sorted by name), each with what to grade.

    A student folder that is a symbolic link is not read (its row says so); inside a folder
    only regular files are read (:func:`match_notebooks`)."""
    out: list[Submission] = []
    taken: set[str] = set()
    folders = sorted(
        p
        for p in submissions.iterdir()
        if p.name not in NOT_STUDENTS and (p.is_dir() or p.is_symlink())
    )
    for index, folder in enumerate(folders):
        student, name_flags = student_name(folder.name)
        sub = Submission(student, work_id_for(student, index, taken))
        taken.add(sub.work_id)
        out.append(sub)
        if folder.is_symlink():
            for nb in info.notebooks:
                sub.decided[nb] = not_graded(
                    student,
                    info,
                    nb,
                    "invalid",
                    name_flags + ["link-not-followed:."],
                    "the student's folder is a symbolic link (not "
                    "followed: it could point anywhere)",
                )
            continue
        try:
            chosen, flags = match_notebooks(folder, info)
        except OSError as exc:
            for nb in info.notebooks:
                sub.decided[nb] = not_graded(
                    student,
                    info,
                    nb,
                    "error",
                    name_flags + ["unreadable-folder"],
                    f"the folder cannot be read ({exc.strerror})",
                )
            continue
        for nb in info.notebooks:
            flags[nb] = name_flags + flags[nb]
            sub.flags[nb] = flags[nb]
            path = chosen.get(nb)
            if path is None:
                sub.decided[nb] = not_graded(
                    student, info, nb, "missing", flags[nb], f"no {nb}.ipynb in the folder"
                )
                continue
            try:
                parsed = read_notebook_file(path)
            except (ValueError, OSError) as exc:
                sub.decided[nb] = not_graded(student, info, nb, "invalid", flags[nb], str(exc))
                continue
            prepared = prepare_submission(parsed, info.sources[nb])
            sub.flags[nb] = (
                flags[nb] + prepared + changed_test_cells(parsed, info.sources[nb].known_tests)
            )
            sub.to_grade[nb] = path
    return out
