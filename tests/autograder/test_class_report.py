"""The class report (autograder/reports/class_report.py): who passed each task, and the others'
diagnosed mistakes, from a class graded by ``python -m autograder grade``."""

from __future__ import annotations

import csv
import subprocess
import sys

import pytest

import tests.autograder.synthetic_results as synth
from autograder.checks import diagnose, patterns
from autograder.reports.class_report import OTHER
from autograder.reports.class_report import diagnose as name_mistake
from tests.autograder.grading_corpus import write


class _Failure:
    """A failure at a singular input that gave NaN (what the singular diagnoses look at)."""

    class case:  # stands for a Case
        kind = "singular"

    nan = True


@pytest.mark.parametrize(
    "message, mistake",
    [
        (diagnose.TRANSPOSED, "transposed (inverse rotation)"),
        (diagnose.DEGREES_IN, "degrees / radians"),
        (diagnose.DEGREES_OUT, "degrees / radians"),
        (diagnose.QUATERNION_ORDER, "w-first quaternion"),
        (diagnose.QUATERNION_ORDER_IN, "w-first quaternion"),
        (diagnose.PRECISION_LOSS, "precision loss near a singularity"),
        (
            patterns.singular_nan_pattern([_Failure()], diagnose.SINGULAR_EXP),
            "fails at singular inputs",
        ),
        (
            patterns.singular_pattern([_Failure()], diagnose.SINGULAR_LOG),
            "fails at singular inputs",
        ),
        (diagnose.REFLECTION, "not a rotation"),
        (diagnose.not_implemented_message("rot_x"), "not attempted"),
        (
            "matrix_from_fixed_xyz: fixed versus moving frame swapped: your function builds ...",
            "fixed / moving swapped",
        ),
        (
            "the angles in reversed order: you applied the angles in the opposite order",
            "reversed order",
        ),
        ("compose_zx: right for your rot_x, but fix rot_x first", "earlier task wrong"),
    ],
)
def test_each_diagnosis_of_the_checks_is_named(message, mistake):
    assert name_mistake(message) == mistake


def test_a_message_that_names_no_mistake_is_other():
    assert (
        name_mistake("rot_x: wrong on the first case (input 0.5): expected ..., got ...") == OTHER
    )


@pytest.mark.slow
def test_a_graded_class_gets_a_report_with_its_mistakes_counted(tmp_path):
    c = synth.corpus()
    subs = tmp_path / "subs"
    write(c.solved(), subs / "ada", f"{synth.ASSIGNMENT}.ipynb")
    write(c.transposed(), subs / "bo", f"{synth.ASSIGNMENT}.ipynb")
    write(c.stub(), subs / "cy", f"{synth.ASSIGNMENT}.ipynb")
    out = tmp_path / "out"
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "autograder",
            "grade",
            synth.ASSIGNMENT,
            str(subs),
            "--out",
            str(out),
            "--no-sandbox",
            "--jobs",
            "2",
            "--no-progress",
        ],
        capture_output=True,
        text=True,
        timeout=900,
    )
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert f"class_report_{synth.ASSIGNMENT}.md" in proc.stdout

    out = out / "reports" / synth.ASSIGNMENT  # beside the assignment's summary
    rows = list(csv.DictReader(open(out / f"class_report_{synth.ASSIGNMENT}.csv")))
    by_task: dict[str, dict[str, int]] = {}
    for r in rows:
        assert r["students"] == "3"
        by_task.setdefault(r["task"], {})[r["mistake"]] = int(r["count"])
    auto = {t: m for t, m in by_task.items() if t in c.points()}
    assert set(auto) == set(c.points())
    # every autograded task: ada passed, cy (the stub) did not attempt it
    for task, mistakes in auto.items():
        assert mistakes["passed"] >= 1, (task, mistakes)
        assert mistakes.get("not attempted") == 1, (task, mistakes)
    # bo's transposed rotations are named where they are tested
    transposed = [t for t, m in auto.items() if m.get("transposed (inverse rotation)")]
    assert transposed, by_task
    assert all(auto[t]["passed"] == 1 for t in transposed)
    # the written answer waits for a hand grade (ada's; the stub's too)
    assert by_task[synth.ANSWER_ID].get("waiting for a hand grade", 0) >= 1

    md = (out / f"class_report_{synth.ASSIGNMENT}.md").read_text()
    assert "transposed (inverse rotation) 1" in md
    png = out / f"class_report_{synth.ASSIGNMENT}.png"
    assert png.stat().st_size > 10_000
