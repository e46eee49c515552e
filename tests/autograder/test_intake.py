"""Intake (autograder.grading.intake.layouts): every layout instructors receive work in becomes one
folder per student; with a roster every student gets a folder and nothing is dropped silently."""

from __future__ import annotations

import hashlib
import json
import zipfile
from pathlib import Path

import pytest

from autograder.grading.intake.layouts import IntakeError, student_folders
from autograder.grading.roster import RosterError, read_roster

NB = "00-rotation-matrices"
NOTEBOOKS = [NB]


def state(folder: Path) -> dict[str, str]:
    return {
        p.relative_to(folder).as_posix(): hashlib.sha256(p.read_bytes()).hexdigest()
        for p in sorted(folder.rglob("*"))
        if p.is_file()
    }


def files(folder: Path) -> list[str]:
    return sorted(p.relative_to(folder).as_posix() for p in folder.rglob("*") if p.is_file())


def notebook(text: str) -> str:
    return json.dumps({"cells": [], "metadata": {"x": text}, "nbformat": 4, "nbformat_minor": 5})


@pytest.fixture
def roster(tmp_path) -> Path:
    path = tmp_path / "roster.csv"
    path.write_text(
        "student_id,first_name,last_name,email,lms_user_id\n"
        "jdoe,Jane,Doe,jdoe@uni.example,12345\n"
        "rroe,Richard,Roe,rroe@uni.example,23456\n"
        "nobody,Nils,Obody,nobody@uni.example,34567\n"
    )
    return path


def test_one_folder_per_student_is_copied_never_touched(tmp_path):
    subs = tmp_path / "subs"
    (subs / "ada" / "nested").mkdir(parents=True)
    (subs / "ada" / f"{NB}.ipynb").write_text(notebook("ada"))
    (subs / "ada" / "nested" / "helper.py").write_text("x = 1\n")
    (subs / "bo").mkdir()
    (subs / "bo" / "my homework.ipynb").write_text(notebook("bo"))
    (subs / "stray.txt").write_text("not a student")
    (subs / "ada" / "link.ipynb").symlink_to(subs / "bo" / "my homework.ipynb")
    before = state(subs)
    got, warnings = student_folders(subs, NOTEBOOKS, into=tmp_path / "out")
    assert state(subs) == before
    assert sorted(got) == ["ada", "bo"]
    assert files(got["ada"]) == [f"{NB}.ipynb", "nested/helper.py"]  # the link is left out
    assert files(got["bo"]) == ["my homework.ipynb"]
    assert all(tmp_path / "out" in p.parents for p in got.values())
    assert any("stray.txt" in w and "matches no student" in w for w in warnings)
    assert any("link.ipynb" in w and "symbolic link" in w for w in warnings)


def test_nbgrader_collected_layout(tmp_path):
    course = tmp_path / "course"
    for student in ("ada", "bo"):
        folder = course / "submitted" / student / NB
        folder.mkdir(parents=True)
        (folder / f"{NB}.ipynb").write_text(notebook(student))
        (folder / "timestamp.txt").write_text("2026-12-01 10:00:00 UTC\n")
    for where in (course, course / "submitted"):
        got, warnings = student_folders(where, NOTEBOOKS)
        assert sorted(got) == ["ada", "bo"] and warnings == []
        assert files(got["ada"]) == [f"{NB}.ipynb", "timestamp.txt"]
        assert (got["bo"] / f"{NB}.ipynb").read_text() == notebook("bo")


def canvas_zip(tmp_path: Path) -> Path:
    path = tmp_path / "submissions.zip"
    with zipfile.ZipFile(path, "w") as z:
        z.writestr(f"doejane_12345_900001_{NB}.ipynb", notebook("jane first"))
        z.writestr(f"doejane_12345_900002_{NB}-1.ipynb", notebook("jane resubmitted"))
        z.writestr(f"roerichard_LATE_23456_900003_{NB}.ipynb", notebook("richard"))
        z.writestr(f"strangerzed_99999_900004_{NB}.ipynb", notebook("zed"))
        z.writestr("README.txt", "what Canvas never sends")
        z.writestr("../escape.ipynb", notebook("evil"))
        z.writestr("__MACOSX/._x", "junk")
    return path


def test_canvas_bulk_download_with_a_roster(tmp_path, roster):
    zpath = canvas_zip(tmp_path)
    before = zpath.read_bytes()
    flags: dict[str, list[str]] = {}
    got, warnings = student_folders(zpath, NOTEBOOKS, roster, flags=flags)
    assert zpath.read_bytes() == before
    assert flags == {
        "jdoe": [
            f"lms:doejane_12345_900002_{NB}-1.ipynb",
            f"resubmitted:doejane_12345_900001_{NB}.ipynb",
        ],
        "rroe": ["late", f"lms:roerichard_LATE_23456_900003_{NB}.ipynb"],
    }
    assert sorted(got) == ["jdoe", "nobody", "rroe"]  # every roster student, nobody missing
    assert files(got["jdoe"]) == [f"{NB}.ipynb"]
    assert (got["jdoe"] / f"{NB}.ipynb").read_text() == notebook("jane resubmitted")
    assert (got["rroe"] / f"{NB}.ipynb").read_text() == notebook("richard")
    assert files(got["nobody"]) == []  # graded missing by the pipeline
    text = "\n".join(warnings)
    assert "strangerzed" in text and "roster" in text  # a file of nobody: reported
    assert "README.txt" in text and "escape.ipynb" in text
    assert "rroe" in text and "LATE" in text
    assert "handed in nothing" in text and "nobody" in text
    assert not (tmp_path / "escape.ipynb").exists()


def test_canvas_bulk_download_without_a_roster_uses_the_login_names(tmp_path):
    got, warnings = student_folders(canvas_zip(tmp_path), NOTEBOOKS)
    assert sorted(got) == ["doejane", "roerichard", "strangerzed"]


def test_two_canvas_students_of_one_name_stay_apart_by_their_user_ids(tmp_path):
    path = tmp_path / "canvas.zip"
    with zipfile.ZipFile(path, "w") as z:
        z.writestr(f"leejo_101_900001_{NB}.ipynb", notebook("jo of 101"))
        z.writestr(f"leejo_102_900002_{NB}.ipynb", notebook("jo of 102"))
        z.writestr(f"leejo_LATE_102_900003_{NB}-1.ipynb", notebook("jo of 102, again"))
        z.writestr(f"kimal_103_900004_{NB}.ipynb", notebook("al"))
    got, warnings = student_folders(path, NOTEBOOKS)
    assert sorted(got) == ["kimal", "leejo-101", "leejo-102"]
    assert (got["leejo-101"] / f"{NB}.ipynb").read_text() == notebook("jo of 101")
    assert (got["leejo-102"] / f"{NB}.ipynb").read_text() == notebook("jo of 102, again")
    assert any("two Canvas users" in w for w in warnings)


def _links_to(secret: Path, other: Path) -> dict[str, Path]:
    return {f"{NB}.ipynb": secret, "other.ipynb": other, "etc": Path("/etc")}


def test_links_in_student_folders_are_never_followed(tmp_path):
    secret = tmp_path / "solutions.ipynb"
    secret.write_text(notebook("the instructor's solution"))
    subs = tmp_path / "subs"
    (subs / "bo").mkdir(parents=True)
    (subs / "bo" / f"{NB}.ipynb").write_text(notebook("bo"))
    (subs / "ada").mkdir()
    for name, target in _links_to(secret, subs / "bo" / f"{NB}.ipynb").items():
        (subs / "ada" / name).symlink_to(target)
    (subs / "cy").symlink_to(subs / "bo")  # a whole student folder that is a link
    flags: dict[str, list[str]] = {}
    got, warnings = student_folders(subs, NOTEBOOKS, [], flags=flags)
    assert files(got["ada"]) == []
    assert sorted(flags["ada"]) == [
        f"link-not-followed:{name}" for name in sorted(_links_to(secret, secret))
    ]
    assert "cy" not in got or files(got["cy"]) == []
    text = "\n".join(warnings)
    assert "symbolic link" in text and "the instructor's solution" not in text


def test_links_in_an_lms_zip_are_never_unpacked_or_followed(tmp_path, roster):
    path = tmp_path / "moodle.zip"
    with zipfile.ZipFile(path, "w") as z:
        link = zipfile.ZipInfo(f"Jane Doe_501_assignsubmission_file_/{NB}.ipynb")
        link.external_attr = 0o120777 << 16
        z.writestr(link, "/etc/passwd")
        link = zipfile.ZipInfo(f"doejane_12345_900001_{NB}.ipynb")
        link.external_attr = 0o120777 << 16
        z.writestr(link, "../../solutions/00-rotation-matrices/00-rotation-matrices.ipynb")
    got, warnings = student_folders(path, NOTEBOOKS, roster)
    assert all(files(folder) == [] for folder in got.values())
    assert any("link" in w for w in warnings)


def test_moodle_bulk_download_folders_and_flat_files(tmp_path, roster):
    path = tmp_path / "moodle.zip"
    with zipfile.ZipFile(path, "w") as z:
        z.writestr(f"Jane Doe_501_assignsubmission_file_/{NB}.ipynb", notebook("jane"))
        z.writestr(f"Richard Roe_502_assignsubmission_file_{NB}.ipynb", notebook("richard"))
        z.writestr("Una Known_503_assignsubmission_file_/x.ipynb", notebook("una"))
    got, warnings = student_folders(path, NOTEBOOKS, roster)
    assert sorted(got) == ["jdoe", "nobody", "rroe"]
    assert (got["jdoe"] / f"{NB}.ipynb").read_text() == notebook("jane")
    assert (got["rroe"] / f"{NB}.ipynb").read_text() == notebook("richard")
    assert any("Una Known" in w and "not graded" in w for w in warnings)
    got, warnings = student_folders(path, NOTEBOOKS)  # without a roster: names as slugs
    assert sorted(got) == ["jane-doe", "richard-roe", "una-known"]


def test_a_student_folder_not_on_the_roster_is_graded_and_reported(tmp_path, roster):
    subs = tmp_path / "subs"
    for student in ("jdoe", "walkin"):
        (subs / student).mkdir(parents=True)
        (subs / student / f"{NB}.ipynb").write_text(notebook(student))
    got, warnings = student_folders(subs, NOTEBOOKS, roster)
    assert sorted(got) == ["jdoe", "nobody", "rroe", "walkin"]
    assert any(w.startswith("walkin: not on the roster") for w in warnings)


def test_rosters_of_canvas_and_moodle_exports(tmp_path):
    canvas = tmp_path / "canvas.csv"
    canvas.write_text(
        "Student,ID,SIS User ID,SIS Login ID,Section,Quiz (1)\n"
        "    Points Possible,,,,,10\n"
        '"Doe, Jane",12345,S-1,jdoe,Sec A,9\n'
    )
    [jane] = read_roster(canvas)
    assert (
        jane.student_id,
        jane.first_name,
        jane.last_name,
        jane.lms_user_id,
        jane.sis_user_id,
        jane.section,
    ) == ("jdoe", "Jane", "Doe", "12345", "S-1", "Sec A")
    moodle = tmp_path / "moodle.csv"
    moodle.write_text(
        "First name,Last name,ID number,Institution,Email address\n"
        "Jane,Doe,s1234,Uni,jdoe@uni.example\n"
    )
    [jane] = read_roster(moodle)
    assert (jane.student_id, jane.email) == ("s1234", "jdoe@uni.example")
    bad = tmp_path / "bad.csv"
    bad.write_text("name,mail\nJane,j@x\n")
    with pytest.raises(RosterError, match="no student_id column"):
        read_roster(bad)
    bad.write_text("student_id\n../evil\n")
    with pytest.raises(RosterError, match="must be letters"):
        read_roster(bad)


def test_what_is_not_a_submission_gets_a_clear_error(tmp_path):
    with pytest.raises(IntakeError, match="does not exist"):
        student_folders(tmp_path / "nope", NOTEBOOKS)
    (tmp_path / "x.zip").write_text("not a zip")
    with pytest.raises(IntakeError, match="not a zip"):
        student_folders(tmp_path / "x.zip", NOTEBOOKS)
