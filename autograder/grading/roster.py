"""The class roster: who should hand in, with the ids the LMSs know them by.

``roster.csv`` has a header row. Recognised columns (case and spaces do not matter):

- ``student_id`` (required; also ``id``, ``username``, ``login``): the id grades are kept under.
- ``first_name``, ``last_name`` or ``name`` ("Jane Doe" or "Doe, Jane"); ``email``.
- ``lms_user_id`` (also ``canvas_id``, ``canvas_user_id``, ``moodle_id``): the number Canvas
  puts in the file names of its bulk download (the Canvas user id), or Moodle's participant id.
- ``sis_user_id``, ``sis_login_id``, ``section``: copied into the Canvas export.

A Canvas gradebook export (``Student, ID, SIS User ID, SIS Login ID, Section, ...``) and a Moodle
grade export (``First name, Last name, ID number, ..., Email address``) are read as rosters too.
A Canvas export names its assignments ``Assignment Name (canvas id)``:
:func:`canvas_assignment_ids` reads those, so that an export for Canvas names the same columns
and Canvas's import updates those assignments instead of creating new ones.
"""

from __future__ import annotations

import csv
import re
import unicodedata
from dataclasses import dataclass
from pathlib import Path

_ALIASES = {
    "student_id": ("student_id", "studentid", "student", "id", "username", "login", "user"),
    "first_name": ("first_name", "firstname", "given_name"),
    "last_name": ("last_name", "lastname", "surname", "family_name"),
    "name": ("name", "full_name", "fullname"),
    "email": ("email", "email_address", "e_mail"),
    "lms_user_id": ("lms_user_id", "canvas_id", "canvas_user_id", "moodle_id", "lms_id"),
    "sis_user_id": ("sis_user_id",),
    "sis_login_id": ("sis_login_id",),
    "section": ("section",),
}
#: A student id usable as a folder name as it is (else intake and grading give an alias).
SAFE_ID = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.@-]*$")


class RosterError(ValueError):
    """The roster file cannot be read (the message names the file, the row and the fix)."""


@dataclass
class Student:
    student_id: str
    first_name: str = ""
    last_name: str = ""
    email: str = ""
    lms_user_id: str = ""
    sis_user_id: str = ""
    sis_login_id: str = ""
    section: str = ""

    @property
    def full_name(self) -> str:
        return " ".join(x for x in (self.first_name, self.last_name) if x)

    @property
    def sortable_name(self) -> str:
        """Canvas's "Last, First"."""
        if self.last_name and self.first_name:
            return f"{self.last_name}, {self.first_name}"
        return self.full_name or self.student_id

    def as_gradebook(self) -> dict:
        """The fields nbgrader's Student record has."""
        return {
            "id": self.student_id,
            "first_name": self.first_name,
            "last_name": self.last_name,
            "email": self.email,
            "lms_user_id": self.lms_user_id,
        }


def _key(header: str) -> str:
    return re.sub(r"[^a-z0-9]+", "_", header.strip().lower()).strip("_")


def _split_name(name: str) -> tuple[str, str]:
    name = " ".join(name.split())
    if "," in name:
        last, first = (x.strip() for x in name.split(",", 1))
        return first, last
    parts = name.rsplit(" ", 1)
    return (parts[0], parts[1]) if len(parts) == 2 else (name, "")


def read_roster(path: Path) -> list[Student]:
    """The students of ``roster.csv`` in file order; RosterError for a file that is not one."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8-sig")
    except (OSError, UnicodeDecodeError) as exc:
        raise RosterError(f"cannot read the roster {path}: {exc}") from None
    rows = list(csv.reader(text.splitlines()))
    if not rows:
        raise RosterError(
            f"the roster {path} is empty: expected a header row with a "
            "student_id column, then one row per student"
        )
    header = [_key(h) for h in rows[0]]
    canvas = "sis_login_id" in header and "student" in header and "id" in header
    moodle = "id_number" in header and "first_name" in header
    columns: dict[str, int] = {}
    for field, names in _ALIASES.items():
        for name in names:
            if name in header:
                columns.setdefault(field, header.index(name))
                break
    if canvas:  # Student = "Doe, Jane", ID = Canvas user id
        columns["name"], columns["lms_user_id"] = header.index("student"), header.index("id")
        columns["student_id"] = header.index("sis_login_id")
    elif moodle:
        columns["student_id"] = header.index("id_number")
    if "student_id" not in columns:
        raise RosterError(
            f"the roster {path} has no student_id column (its header: "
            f"{', '.join(rows[0])}); expected e.g. 'student_id,first_name,"
            "last_name,email,lms_user_id'"
        )
    students, seen = [], set()
    for number, row in enumerate(rows[1:], start=2):
        if not any(cell.strip() for cell in row):
            continue

        def get(field: str, row=row) -> str:
            i = columns.get(field)
            return row[i].strip() if i is not None and i < len(row) else ""

        sid = get("student_id")
        if canvas and not sid:
            sid = get("sis_user_id") or get("lms_user_id")
        if canvas and "points possible" in get("name").lower():
            continue  # the second row of a Canvas export
        if not sid:
            raise RosterError(f"{path}, row {number}: no student_id")
        if not SAFE_ID.match(sid):
            raise RosterError(
                f"{path}, row {number}: student_id {sid!r} must be letters, digits "
                "and . _ @ - (it becomes a folder name)"
            )
        if sid in seen:
            raise RosterError(f"{path}, row {number}: student_id {sid!r} appears twice")
        seen.add(sid)
        first, last = get("first_name"), get("last_name")
        if not (first or last) and get("name"):
            first, last = _split_name(get("name"))
        students.append(
            Student(
                sid,
                first,
                last,
                get("email"),
                get("lms_user_id"),
                get("sis_user_id"),
                get("sis_login_id"),
                get("section"),
            )
        )
    return students


_CANVAS_COLUMN = re.compile(r"^(?P<name>.*\S)\s*\((?P<id>\d+)\)\s*$")


def loose_key(name: str) -> str:
    """A name as a person means it, to compare two names of one thing (an assignment's in
    Canvas and in the course, a notebook's copies): case, spaces and punctuation ignored."""
    return re.sub(r"[\W_]+", "", unicodedata.normalize("NFKC", name).lower())


def canvas_assignment_ids(path: Path) -> dict[str, str]:
    """The assignments of a Canvas gradebook export: ``{loose_key(name): "Name (id)"}``
    for each column headed ``Name (id)``; empty for any other roster."""
    try:
        text = Path(path).read_text(encoding="utf-8-sig")
    except (OSError, UnicodeDecodeError) as exc:
        raise RosterError(f"cannot read the roster {path}: {exc}") from None
    rows = list(csv.reader(text.splitlines()[:1]))
    if not rows:
        return {}
    header = [_key(h) for h in rows[0]]
    if not ("sis_login_id" in header and "student" in header and "id" in header):
        return {}
    found = {}
    for title in rows[0]:
        m = _CANVAS_COLUMN.match(title.strip())
        if m:
            found.setdefault(loose_key(m["name"]), title.strip())
    return found
