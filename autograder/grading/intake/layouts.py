"""Intake: whatever layout a class's work arrives in becomes one folder per student.

:func:`student_folders` reads (never writes) any of these and copies each student's files into
a folder of a fresh temporary tree, ``<tmp>/<student_id>/``:

- one folder per student: ``SUBMISSIONS/<student>/...``;
- nbgrader's collected layout: ``COURSE/submitted/<student>/<assignment>/`` (or the
  ``submitted`` folder itself);
- a Canvas bulk download ("Download Submissions"): a zip (or its unpacked folder) of flat files
  ``<name>_<canvas user id>_<submission id>_<file>``, with ``LATE`` after the name when late
  (``doejane_LATE_12345_67890_00-rotation-matrices.ipynb``) and ``-1``, ``-2`` before the
  extension of a resubmitted file of the same name;
- a Moodle bulk download ("Download all submissions"): folders
  ``<Full Name>_<participant id>_assignsubmission_file_/<file>`` or, with "download submissions
  in folders" off, flat files ``<Full Name>_<participant id>_assignsubmission_file_<file>``.

LMS names are mapped to student ids through the roster (Canvas: ``lms_user_id`` = the Canvas
user id, else the name; Moodle: ``lms_user_id`` = the participant id, else the full name);
without a roster the id is Canvas's login name (``doejane``) or Moodle's name as a slug
(``jane-doe``).  With a roster every roster student gets a folder (empty when nothing came
in: the pipeline grades it ``missing``); a student who is not on the roster is still graded
and reported; a file that matches no student is reported, never silently dropped.
"""

from __future__ import annotations

import re
import shutil
import tempfile
import unicodedata
import zipfile
from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path

from ..roster import SAFE_ID, Student, read_roster

#: Largest unpacked size of an LMS zip (bytes) and its number of members.
MAX_ZIP_BYTES = 4 * 1024**3
MAX_ZIP_MEMBERS = 20000
#: Files of an upload that are nobody's work.
JUNK = re.compile(r"^(\.DS_Store|Thumbs\.db|desktop\.ini|__MACOSX|\.ipynb_checkpoints|~\$.*)$")

CANVAS = re.compile(
    r"^(?P<name>[A-Za-z0-9]+)_(?P<late>LATE_)?(?P<uid>\d+)_(?P<sub>\d+)_"
    r"(?P<file>.+)$",
    re.I,
)
MOODLE = re.compile(
    r"^(?P<name>.+?)_(?P<pid>\d+)_assignsubmission_(?P<plugin>file|onlinetext)_"
    r"(?P<file>.*)$"
)
_RESUBMITTED = re.compile(r"^(?P<stem>.+)-(?P<n>\d+)$")


class IntakeError(ValueError):
    """SUBMISSIONS is not something intake can read (the message says what was expected)."""


@dataclass
class _Piece:
    """One file or folder of the input, attributed to a student (or not yet)."""

    source: Path
    dest_name: str  # name inside the student's folder
    student: str | None
    how: str  # "folder", "nbgrader", "canvas", "moodle"
    label: str  # what the LMS called the student, for messages
    late: bool = False
    attempt: int = 0
    lms_id: str = ""
    extra: dict = field(default_factory=dict)


def student_folders(
    path: Path,
    assignment_notebooks: Iterable[str],
    roster: Path | list[Student] | None = None,
    *,
    assignment: str | None = None,
    into: Path | None = None,
    flags: dict[str, list[str]] | None = None,
) -> tuple[dict[str, Path], list[str]]:
    """One folder per student from any intake layout (see the module's docstring).

    ``assignment_notebooks`` are the assignment's notebook names (without ``.ipynb``);
    ``assignment`` is the assignment's name (nbgrader's layout; default: the only notebook's
    name).  Returns ``({student_id: folder}, warnings)``; the folders are copies in ``into`` (a
    new temporary folder by default: the caller removes it), the input is only read.
    ``flags``, when given, receives per student what the grades should say: ``late`` (Canvas
    marked the file LATE), ``lms:<file>`` (the LMS file graded as the notebook).
    """
    path = Path(path)
    notebooks = [n[:-6] if n.endswith(".ipynb") else n for n in assignment_notebooks]
    if not path.exists():
        raise IntakeError(f"{path} does not exist (expected a folder of submissions or an LMS zip)")
    students = read_roster(roster) if isinstance(roster, (str, Path)) else roster
    warnings: list[str] = []
    out = Path(into) if into is not None else Path(tempfile.mkdtemp(prefix="autograder-intake-"))
    out.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix="autograder-unzip-") as unzip:
        root = _unpack(path, Path(unzip), warnings) if path.is_file() else path
        if (root / "submitted").is_dir():
            root = root / "submitted"
        pieces = _pieces(
            root, notebooks, assignment or (notebooks[0] if len(notebooks) == 1 else None), warnings
        )
        _attribute(pieces, students, warnings)
        folders = _copy(pieces, out, students, notebooks, warnings, flags)
    return folders, warnings


# -- reading the input -------------------------------------------------------------------------
def _unpack(zip_path: Path, dest: Path, warnings: list[str]) -> Path:
    """Unpack an LMS zip safely (no absolute or ``..`` paths, no links, bounded size)."""
    try:
        archive = zipfile.ZipFile(zip_path)
    except zipfile.BadZipFile:
        raise IntakeError(
            f"{zip_path} is a file but not a zip archive: give a folder of "
            "submissions or the LMS's bulk-download zip"
        ) from None
    with archive:
        members = archive.infolist()
        if len(members) > MAX_ZIP_MEMBERS:
            raise IntakeError(
                f"{zip_path} holds {len(members)} files (at most {MAX_ZIP_MEMBERS} are unpacked)"
            )
        total = 0
        for info in members:
            name = info.filename
            parts = Path(name).parts
            if name.startswith(("/", "\\")) or ".." in parts or (info.external_attr >> 28) == 0xA:
                warnings.append(
                    f"{zip_path.name}: skipped {name!r} (an absolute path, a '..' "
                    "or a link: not unpacked)"
                )
                continue
            total += info.file_size
            if total > MAX_ZIP_BYTES:
                raise IntakeError(f"{zip_path} unpacks to more than {MAX_ZIP_BYTES} bytes")
            archive.extract(info, dest)
    entries = [p for p in dest.iterdir() if not JUNK.match(p.name)]
    if len(entries) == 1 and entries[0].is_dir() and not MOODLE.match(entries[0].name):
        return entries[0]  # a zip of one top folder
    return dest


def _pieces(
    root: Path, notebooks: list[str], assignment: str | None, warnings: list[str]
) -> list[_Piece]:
    pieces = []
    for entry in sorted(root.iterdir()):
        if JUNK.match(entry.name):
            continue
        if entry.is_symlink():
            warnings.append(f"{entry.name}: a symbolic link, not followed (not graded)")
            continue
        m = MOODLE.match(entry.name)
        if m:
            name = " ".join(m["name"].split())
            if entry.is_dir():
                for inner in sorted(entry.iterdir()):
                    if inner.is_symlink():
                        warnings.append(
                            f"{entry.name}/{inner.name}: a symbolic link, not followed (not graded)"
                        )
                    elif not JUNK.match(inner.name):
                        pieces.append(
                            _Piece(inner, inner.name, None, "moodle", name, lms_id=m["pid"])
                        )
            elif m["file"]:
                pieces.append(_Piece(entry, m["file"], None, "moodle", name, lms_id=m["pid"]))
            continue
        if entry.is_dir():
            inner = entry / assignment if assignment else None
            if inner is not None and inner.is_dir() and not inner.is_symlink():
                pieces.append(_Piece(inner, "", entry.name, "nbgrader", entry.name))
            else:
                pieces.append(_Piece(entry, "", entry.name, "folder", entry.name))
            continue
        m = CANVAS.match(entry.name)
        if m:
            dest, attempt = _canonical_name(m["file"], notebooks)
            pieces.append(
                _Piece(
                    entry,
                    dest,
                    None,
                    "canvas",
                    m["name"],
                    late=bool(m["late"]),
                    attempt=attempt,
                    lms_id=m["uid"],
                )
            )
            continue
        warnings.append(
            f"{entry.name}: matches no student (not a student's folder, nor a "
            "Canvas or Moodle file name): not graded"
        )
    return pieces


def _canonical_name(filename: str, notebooks: list[str]) -> tuple[str, int]:
    """Canvas renames a resubmitted ``x.ipynb`` to ``x-1.ipynb``: the name back, and the
    resubmission number."""
    stem, dot, ext = filename.rpartition(".")
    if not dot:
        return filename, 0
    m = _RESUBMITTED.match(stem)
    if m and m["stem"] in notebooks:
        return f"{m['stem']}.{ext}", int(m["n"])
    return filename, 0


# -- who is who -----------------------------------------------------------------------------
def _norm(text: str) -> str:
    text = unicodedata.normalize("NFKD", text).encode("ascii", "ignore").decode()
    return re.sub(r"[^a-z0-9]+", "", text.lower())


def _slug(text: str) -> str:
    text = unicodedata.normalize("NFKD", text).encode("ascii", "ignore").decode()
    return re.sub(r"[^a-z0-9]+", "-", text.lower()).strip("-") or "student"


def _attribute(pieces: list[_Piece], students: list[Student] | None, warnings: list[str]) -> None:
    if students is not None:
        by_id = {s.student_id: s for s in students}
        by_lms = {s.lms_user_id: s for s in students if s.lms_user_id}
        by_canvas_name = {_norm(s.last_name + s.first_name): s for s in students}
        by_full_name = {_norm(s.first_name + s.last_name): s for s in students}
    unknown: dict[str, list[str]] = {}
    for piece in pieces:
        if piece.how in ("folder", "nbgrader"):
            if students is not None and piece.student not in by_id:
                unknown.setdefault(piece.student, []).append(piece.source.name)
            continue
        hit = None
        if students is not None:
            hit = by_lms.get(piece.lms_id) or (
                by_canvas_name.get(_norm(piece.label)) or by_id.get(piece.label.lower())
                if piece.how == "canvas"
                else by_full_name.get(_norm(piece.label))
            )
        if hit is not None:
            piece.student = hit.student_id
        elif students is not None:
            warnings.append(
                f"{piece.source.name}: {piece.how} names {piece.label!r} (id "
                f"{piece.lms_id}), who is on no row of the roster: not graded. Add "
                "the student (lms_user_id) to the roster and run again"
            )
        else:
            piece.student = piece.label.lower() if piece.how == "canvas" else _slug(piece.label)
    for sid, names in sorted(unknown.items()):
        warnings.append(f"{sid}: not on the roster, graded all the same ({', '.join(names)})")
    if students is None:  # without a roster: two people of one name stay apart by LMS id
        ids: dict[tuple[str, str], set[str]] = {}
        for piece in pieces:
            if piece.how in ("moodle", "canvas"):
                ids.setdefault((piece.how, piece.student), set()).add(piece.lms_id)
        told: set[tuple[str, str]] = set()
        for piece in pieces:
            if piece.how in ("moodle", "canvas") and len(ids[(piece.how, piece.student)]) > 1:
                lms = "Moodle participants" if piece.how == "moodle" else "Canvas users"
                if (piece.student, piece.lms_id) not in told:
                    told.add((piece.student, piece.lms_id))
                    warnings.append(
                        f"{piece.label!r} names two {lms}: told apart as "
                        f"{piece.student}-{piece.lms_id}"
                    )
                piece.student = f"{piece.student}-{piece.lms_id}"


# -- writing the folders --------------------------------------------------------------------
def _copy(
    pieces: list[_Piece],
    out: Path,
    students: list[Student] | None,
    notebooks: list[str],
    warnings: list[str],
    flags: dict[str, list[str]] | None,
) -> dict[str, Path]:
    folders: dict[str, Path] = {}

    def folder(sid: str) -> Path:
        if sid not in folders:
            if not SAFE_ID.match(sid):
                safe = _slug(sid)
                warnings.append(f"{sid!r} is not usable as a student id: graded as {safe!r}")
                sid_dir = out / safe
            else:
                sid_dir = out / sid
            sid_dir.mkdir(parents=True, exist_ok=True)
            folders[sid] = sid_dir
        return folders[sid]

    for s in students or []:
        folder(s.student_id)
    chosen: dict[tuple[str, str], _Piece] = {}
    replaced: dict[str, list[str]] = {}  # student -> files an LMS resubmission replaced
    for piece in pieces:
        if piece.student is None:
            continue
        dest = folder(piece.student)
        if piece.how in ("folder", "nbgrader"):
            links = _copytree(piece.source, dest, warnings)
            if flags is not None and links:
                flags.setdefault(piece.student, []).extend(
                    f"link-not-followed:{link}" for link in links
                )
            continue
        key = (piece.student, piece.dest_name)
        old = chosen.get(key)
        if old is not None:
            newer = max(old, piece, key=lambda p: (p.attempt, p.late, p.source.name))
            older = piece if newer is old else old
            warnings.append(
                f"{piece.student}: two files for {piece.dest_name} "
                f"({old.source.name}, {piece.source.name}): graded the newer, "
                f"{newer.source.name}"
            )
            replaced.setdefault(piece.student, []).append(older.source.name)
            if newer is old:
                continue
        chosen[key] = piece
        target = dest / piece.dest_name
        if piece.source.is_dir():
            if target.exists():
                shutil.rmtree(target)
            _copytree(piece.source, target, warnings)
        elif piece.source.is_symlink() or not piece.source.is_file():
            warnings.append(f"{piece.source.name}: not a regular file (a link?), not read")
            continue
        else:
            shutil.copyfile(piece.source, target, follow_symlinks=False)
        if piece.late:
            warnings.append(f"{piece.student}: {piece.source.name} was handed in LATE")
    if flags is not None:
        for (sid, _), piece in sorted(chosen.items()):
            got = flags.setdefault(sid, [])
            if piece.late and "late" not in got:
                got.append("late")
            got.append(f"lms:{piece.source.name}")
        for sid, names in sorted(replaced.items()):
            flags.setdefault(sid, []).extend(f"resubmitted:{name}" for name in names)
    if students is not None:
        empty = [s.student_id for s in students if not any(folders[s.student_id].iterdir())]
        if empty:
            warnings.append(
                f"{len(empty)} students of the roster handed in nothing (graded "
                f"missing): {', '.join(empty)}"
            )
    return folders


def _copytree(src: Path, dest: Path, warnings: list[str]) -> list[str]:
    """Copy a student's folder, leaving links out (a link could reach another student or any
    file of the grader's); returns the links left out, relative to ``src``."""
    links: list[str] = []

    def ignore(folder, names):
        skipped = [n for n in names if (Path(folder) / n).is_symlink()]
        for n in skipped:
            warnings.append(f"{Path(folder) / n}: a symbolic link, not copied")
            links.append((Path(folder) / n).relative_to(src).as_posix())
        return skipped

    shutil.copytree(src, dest, ignore=ignore, dirs_exist_ok=True)
    return links
