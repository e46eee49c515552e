"""nbgrader's file exchange, closed where a class on one machine needs it closed.

nbgrader's default exchange (``nbgrader.exchange.default``) is a folder every account can
write to. It hides one student's work from another only by names nobody else can list: a
submission lands in ``inbound/`` (mode 2733: write, no read) as
``<student>+<assignment>+<timestamp>+<random>``, a folder of mode 0777 with files of mode 0644,
and feedback is released as ``feedback/<hash>.html`` (0644). Two things in it are open:

- ``nbgrader submit --student ada`` run by bo, or a folder bo makes in ``inbound/`` by hand,
  is collected as ada's (collect only logs that the owner differs) and the latest one by its
  name's timestamp replaces ada's own;
- the name's timestamp and ``timestamp.txt`` are written by the student, so a late submission
  can claim any time.

The classes here (selected in the hub's nbgrader configuration, ``classroom/``) keep nbgrader's
protocol and file layout, so the Assignment List and formgrader work unchanged:

- :class:`PrivateSubmit` (the student's side) submits only as the logged-in user, and leaves
  the submission readable by its owner and the instructor's group only: ``inbound/`` is set-gid
  to that group, so a submission's files carry it (0770 folders, 0640 files).
- :class:`OwnerCheckedCollect` (the instructor's side) collects a submission only from a folder
  owned by the student it names; others are reported and left alone, and so is one that lacks
  nbgrader's timestamp and secret or holds files the instructor cannot read. Its time is the
  later of what the student wrote and when the folder's files last changed (``st_ctime``, which
  no unprivileged process can set back), so a submission made after the deadline is late.
"""

from __future__ import annotations

import datetime
import glob
import os
import pwd
import secrets
from collections import defaultdict

from nbgrader.exchange.default import ExchangeCollect, ExchangeSubmit
from nbgrader.utils import get_username

#: A claimed time this far (seconds) before the files' last change is replaced by that change.
CLOCK_TOLERANCE = 120.0
#: Modes of a submission's folders and files (owner and the inbound folder's group).
SUBMISSION_DIR_MODE = 0o770
SUBMISSION_FILE_MODE = 0o640
#: What ``nbgrader submit`` puts beside the notebooks; feedback cannot be released without them.
SUBMISSION_FILES = ("timestamp.txt", "submission_secret.txt")


class PrivateSubmit(ExchangeSubmit):
    """``nbgrader submit`` as the logged-in user only, readable by the instructor's group only."""

    def init_dest(self):
        me = get_username()
        if self.coursedir.student_id not in ("*", "", me):
            self.fail(
                f"You are logged in as {me!r} and can submit only as yourself, "
                f"not as {self.coursedir.student_id!r}."
            )
        super().init_dest()

    def copy_files(self):
        """nbgrader's submit, with the submission built whole in the student's cache first and
        then copied into ``inbound/`` at once: a folder made in the set-gid ``inbound/`` gives
        the instructor's group only to the files made in it before its own set-gid bit is
        cleared (which any chmod by a student, who is not in that group, does)."""
        self.init_release()
        name = self.assignment_filename
        cache = os.path.join(
            self.cache_path, name.rsplit("+", 1)[0] if self.add_random_string else name
        )
        dest = os.path.join(self.inbound_path, name)
        self.log.info("Source: %s", self.src_path)
        self.log.info("Destination: %s", dest)
        self.check_filename_diff()
        os.makedirs(self.cache_path, exist_ok=True)
        self.do_copy(self.src_path, cache)
        for fname, text in (
            ("timestamp.txt", self.timestamp),
            ("submission_secret.txt", secrets.token_hex(64)),
        ):
            with open(os.path.join(cache, fname), "w") as fh:
                fh.write(text)
        self.do_copy(cache, dest)
        for folder, _, files in os.walk(dest):
            for fname in files:
                os.chmod(os.path.join(folder, fname), SUBMISSION_FILE_MODE)
        for folder, _, _ in list(os.walk(dest))[::-1]:
            os.chmod(folder, SUBMISSION_DIR_MODE)
        self.log.info(
            "Submitted as: %s %s %s",
            self.coursedir.course_id,
            self.coursedir.assignment_id,
            self.timestamp,
        )


def owner_of(path: str) -> str:
    """The login name owning ``path`` (its uid as text when the account is gone)."""
    uid = os.lstat(path).st_uid
    try:
        return pwd.getpwuid(uid).pw_name
    except KeyError:
        return str(uid)


def _tree(path: str) -> list[str]:
    """``path`` and everything under it."""
    found = [path]
    for folder, dirs, files in os.walk(path):
        found += [os.path.join(folder, n) for n in dirs + files]
    return found


def last_change(path: str) -> datetime.datetime:
    """The latest ``st_ctime`` of ``path`` and everything under it, as naive UTC (nbgrader's
    form of a time, :func:`nbgrader.utils.parse_utc`)."""
    latest = max(os.lstat(p).st_ctime for p in _tree(path))
    return datetime.datetime.fromtimestamp(latest, datetime.UTC).replace(tzinfo=None)


class OwnerCheckedCollect(ExchangeCollect):
    """``nbgrader collect`` that takes a student's submission only from that student."""

    def init_src(self):
        super().init_src()  # paths, duedate and nbgrader's own checks; records rebuilt below
        student_id = self.coursedir.student_id or "*"
        pattern = os.path.join(self.inbound_path, f"{student_id}+{self.coursedir.assignment_id}+*")
        by_student = defaultdict(list)
        self.rejected = []
        for path in glob.glob(pattern):
            rec = self._path_to_record(path)
            owner = owner_of(path)
            if owner != rec["username"]:
                self.rejected.append((rec["filename"], owner))
                self.log.error(
                    "Not collected: %s names student %r but was made by %r",
                    rec["filename"],
                    rec["username"],
                    owner,
                )
                continue
            unreadable = [p for p in _tree(path) if not os.access(p, os.R_OK)]
            lacking = [f for f in SUBMISSION_FILES if not os.path.isfile(os.path.join(path, f))]
            if unreadable or lacking:
                self.rejected.append((rec["filename"], owner))
                self.log.error(
                    "Not collected: %s %s",
                    rec["filename"],
                    f"lacks {', '.join(lacking)}"
                    if lacking
                    else f"holds files the instructor cannot read: {unreadable[:3]}",
                )
                continue
            rec["claimed"] = rec["timestamp"]
            changed = last_change(path)
            if (changed - rec["timestamp"]).total_seconds() > CLOCK_TOLERANCE:
                rec["timestamp"] = changed
            by_student[rec["username"]].append(rec)
        self.src_records = []
        for records in by_student.values():
            records = self._sort_by_timestamp(records)
            if self.duedate is not None and self.before_duedate:
                before = [r for r in records if r["timestamp"] <= self.duedate]
                records = before or records
            self.src_records.append(records[0])

    def copy_files(self):
        super().copy_files()
        for rec in self.src_records:
            if rec["timestamp"] == rec["claimed"]:
                continue
            dest = self.coursedir.format_path(
                self.coursedir.submitted_directory, rec["username"], self.coursedir.assignment_id
            )
            stamp = rec["timestamp"].strftime("%Y-%m-%d %H:%M:%S.%f UTC")
            self.log.warning(
                "%s: submitted at %s, not at the %s it claims",
                rec["filename"],
                stamp,
                rec["claimed"],
            )
            with open(os.path.join(dest, "timestamp.txt"), "w") as fh:
                fh.write(stamp)


__all__ = ["OwnerCheckedCollect", "PrivateSubmit", "last_change", "owner_of"]
