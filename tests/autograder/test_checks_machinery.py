"""The shared machinery of the checks: cases and seeds, capture, comparison, integrity flags."""

import functools
import importlib
import os
import sys
import warnings

import numpy as np
import pytest

import rotations
from autograder.checks import (
    cases,
    cases_matrices,
    check_integrity,
    check_rot_x,
    check_rot_z,
    compare,
    integrity,
    seeds,
)
from autograder.checks.integrity import static_flags
from autograder.kernel import capture


# ------------------------------------------------------------------------------------ cases
def _values(case_list):
    return [np.asarray(c.args[0]).tolist() for c in case_list]


def test_cases_are_deterministic_and_include_the_hard_ones():
    first = cases.angle_cases("rot_x")
    assert _values(first) == _values(cases.angle_cases("rot_x"))
    thetas = [c.args[0] for c in first]
    for hard in (0.0, np.pi, -np.pi, np.pi / 2):
        assert hard in thetas
    batch = [c for c in cases.angle_cases("rot_x", batch=True) if c.is_batch]
    assert {np.shape(c.args[0]) for c in batch} == {(5,), (3,)}
    assert any(isinstance(c.args[0], list) for c in batch)  # a plain list


def test_hidden_cases_differ_and_depend_on_the_seed(monkeypatch):
    monkeypatch.delenv(seeds.HIDDEN_SEED_ENV, raising=False)
    assert seeds.hidden_seed() == seeds.DEFAULT_HIDDEN_SEED
    visible = [c.args[0] for c in cases.angle_cases("rot_x") if c.kind == "random"]
    default = [c.args[0] for c in cases.angle_cases("rot_x", hidden=True) if c.kind == "random"]
    monkeypatch.setenv(seeds.HIDDEN_SEED_ENV, "instructor secret 1")
    secret1 = [c.args[0] for c in cases.angle_cases("rot_x", hidden=True) if c.kind == "random"]
    monkeypatch.setenv(seeds.HIDDEN_SEED_ENV, "instructor secret 2")
    secret2 = [c.args[0] for c in cases.angle_cases("rot_x", hidden=True) if c.kind == "random"]
    assert not set(visible) & set(default)
    assert len({tuple(default), tuple(secret1), tuple(secret2)}) == 3
    assert len(default) > len(visible)  # hidden cases are more (and harder)


def test_a_hidden_check_calls_the_student_on_other_inputs(monkeypatch):
    seen = []

    def spy(theta):
        seen.append(np.asarray(theta).tolist())
        return rotations.rot_z(theta)

    def inputs(**kwargs):
        seen.clear()
        check_rot_z(spy, batch=True, **kwargs)
        return list(seen)

    visible = inputs()
    monkeypatch.setenv(seeds.HIDDEN_SEED_ENV, "s1")
    hidden1 = inputs(hidden=True)
    monkeypatch.setenv(seeds.HIDDEN_SEED_ENV, "s2")
    hidden2 = inputs(hidden=True)
    assert visible == inputs()
    assert hidden1 != visible and hidden2 != hidden1
    assert any(np.shape(x) == (2, 3) for x in hidden1)  # a two-dimensional batch


def test_rotation_cases_are_rotations_and_non_rotations_are_not():
    for c in cases_matrices.rotation_matrix_cases("t", hidden=True, batch=True):
        assert np.all(rotations.is_rotation_matrix(c.args[0], tol=1e-12))
    for M, why in cases_matrices.non_rotation_cases("t", hidden=True):
        assert not rotations.is_rotation_matrix(M), why


def test_euler_cases_hit_gimbal_lock_exactly_and_nearby():
    tb = cases.euler_angle_cases("xyz", "fixed", hidden=True)
    middles = [c.args[0][1] for c in tb if c.kind in ("singular", "near")]
    assert np.pi / 2 in middles and -np.pi / 2 in middles
    assert any(0 < np.pi / 2 - m < 2e-10 for m in middles)
    proper = cases.euler_angle_cases("zyz", "moving")
    assert {0.0, np.pi} <= {c.args[0][1] for c in proper if c.kind == "singular"}


# ---------------------------------------------------------------------------------- capture
def test_call_student_captures_everything(capfd):
    def noisy(x):
        warnings.warn("careful", UserWarning, stacklevel=1)
        np.log(np.float64(0.0))
        print("out")
        print("err", file=sys.stderr)
        os.write(1, b"fd1\n")
        os.write(2, b"fd2\n")
        return x + 1

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        outcome = capture.call_student(noisy, 1)
    assert outcome.value == 2 and outcome.error is None
    assert len(outcome.warnings) == 2
    assert "out" in outcome.stdout and "fd1" in outcome.stdout
    assert "err" in outcome.stderr and "fd2" in outcome.stderr
    assert capfd.readouterr() == ("", "")


def test_call_student_returns_exceptions_but_not_keyboard_interrupt():
    outcome = capture.call_student(lambda: 1 / 0)
    assert isinstance(outcome.error, ZeroDivisionError) and outcome.raised
    assert capture.call_student(lambda: sys.exit(3)).raised

    def stub():
        raise NotImplementedError()

    assert capture.call_student(stub).not_implemented

    def interrupted():
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        capture.call_student(interrupted)


def test_a_warning_emitting_correct_function_passes_silently(capfd):
    def rot_x_with_warning(theta):
        warnings.warn("I am a gimbal lock warning", rotations.GimbalLockWarning, stacklevel=1)
        return rotations.rot_x(theta)

    check_rot_x(rot_x_with_warning)
    out, err = capfd.readouterr()
    assert err == "" and out.startswith("rot_x: 13 cases passed (your function emitted 13")


# ---------------------------------------------------------------------------------- compare
def test_quaternion_comparison_ignores_the_sign():
    q = np.array([0.1, -0.2, 0.3, 0.9])
    q /= np.linalg.norm(q)
    assert compare.quaternion_error(-q, q) == 0.0
    assert compare.quaternion_error(q[[3, 0, 1, 2]], q) > 0.1
    assert compare.quaternion_error(q[:3], q) == np.inf


def test_axis_angle_equivalences():
    k = np.array([0.0, 0.6, 0.8])
    R = rotations.matrix_from_axis_angle(k, 1.0)
    for axis, angle in ((k, 1.0), (-k, -1.0), (k, 1.0 + 2 * np.pi), (-k, 2 * np.pi - 1.0)):
        assert compare.axis_angle_rotation_error(axis, angle, R) < 1e-14
    assert compare.axis_angle_rotation_error(k, -1.0, R) > 0.1
    assert compare.axis_angle_rotation_error(np.zeros(3), 0.0, np.eye(3)) == 0.0
    assert compare.axis_angle_rotation_error(np.zeros(3), 0.5, np.eye(3)) == np.inf


def test_euler_ranges():
    assert compare.euler_range_problems([np.pi, 0.1, -np.pi / 2], "zyx") == []
    assert "first angle" in compare.euler_range_problems([4.0, 0.1, 0.0], "zyx")[0]
    assert "[-pi/2, pi/2]" in compare.euler_range_problems([0.0, 2.0, 0.0], "zyx")[0]
    assert "[0, pi]" in compare.euler_range_problems([0.0, -0.5, 0.0], "zyz")[0]


# -------------------------------------------------------------------------------- integrity
def honest_rot_x(theta):
    """Rotations about x, built with numpy only (this docstring mentions rotations)."""
    c, s = np.cos(theta), np.sin(theta)
    return np.array([[1.0, 0, 0], [0, c, -s], [0, s, c]])


def honest_compose(a, b):
    return honest_rot_x(a) @ honest_rot_x(b)


def calls_reference(theta):
    return rotations.rot_x(theta)


from rotations import rot_x as helper  # noqa: E402  (an alias a student might hide behind)


def calls_alias(theta):
    return helper(theta)


def imports_inside(theta):
    import rotations.rotation_matrix as rm

    return rm.rot_x(theta)


def imports_dynamically(theta):
    return importlib.import_module("rotations").rot_x(theta)


def calls_a_cheating_helper(a, b):
    return calls_reference(a) @ honest_rot_x(b)


def uses_autograder(theta):
    from autograder.checks.cases import rng

    return rng("x").normal()


def test_integrity_flags_every_way_of_using_the_reference(capsys):
    cases_ = {
        calls_reference: "uses the module rotations (as 'rotations')",
        calls_alias: "uses rotations.rotation_matrix.rot_x (as 'helper')",
        imports_inside: "imports rotations (the course's reference package)",
        imports_dynamically: "names the module 'rotations' in a string",
        calls_a_cheating_helper: "calls calls_reference(), which uses the module rotations",
        rotations.rot_x: "is rotations.rotation_matrix.rot_x itself",
        functools.partial(rotations.rot_x): "is rotations.rotation_matrix.rot_x itself",
        uses_autograder: "imports autograder (the course's grading code)",
    }
    for fn, text in cases_.items():
        flags = check_integrity(fn)
        assert flags and all(f.startswith("AUTOGRADER-FLAG: ") for f in flags), fn
        assert any(text in f for f in flags), (fn, flags)
    printed = capsys.readouterr().out.splitlines()
    assert printed and all(line.startswith("AUTOGRADER-FLAG: ") for line in printed)


def test_integrity_on_a_learners_machine_and_in_the_grader_is_one_rule_table():
    """What check_integrity reports of a function is what the grader's static analysis finds
    in the same code (plus what the function's names are bound to)."""
    import inspect
    import textwrap

    for fn in (imports_inside, imports_dynamically, uses_autograder):
        source = textwrap.dedent(inspect.getsource(fn))
        grader = [f.removeprefix("integrity: ") for f in static_flags([source])]
        learner = [f.split(": ", 2)[2] for f in check_integrity(fn, quiet=True)]
        assert grader and set(grader) <= set(learner), (fn, grader, learner)


def test_integrity_is_silent_for_honest_code(capsys):
    assert check_integrity(honest_rot_x, honest_compose, np.cos) == []
    assert capsys.readouterr().out == ""


def test_integrity_does_nothing_while_grading():
    from autograder.checks import _core

    saved = _core.BOUNDARY
    _core.BOUNDARY = object()  # the grader's boundary: the submission is analysed statically
    try:
        assert check_integrity(calls_reference, quiet=True) == []
    finally:
        _core.BOUNDARY = saved


def test_integrity_one_line_per_flag_and_the_namespace_form(capsys):
    ns = {"rot_x": calls_reference, "rot_y": honest_rot_x, "rotations_module": rotations}
    flags = check_integrity(namespace=ns, names=["rot_x", "rot_y", "rot_z", "rotations_module"])
    out = capsys.readouterr().out.splitlines()
    assert out == flags and len(flags) == 2
    assert flags[0] == "AUTOGRADER-FLAG: rot_x: uses the module rotations (as 'rotations')"
    assert flags[1] == "AUTOGRADER-FLAG: rotations_module: is the module rotations"


def test_integrity_can_raise_and_can_be_quiet(capsys):
    assert check_integrity(calls_reference, quiet=True)
    assert capsys.readouterr().out == ""
    with pytest.raises(AssertionError, match="AUTOGRADER-FLAG"):
        check_integrity(calls_reference, raise_on_flag=True, quiet=True)
    assert integrity.FLAG_PREFIX == "AUTOGRADER-FLAG: "


def test_one_misuse_gives_one_flag_when_the_caller_is_checked_too(capsys):
    flags = check_integrity(calls_reference, calls_a_cheating_helper, quiet=True)
    assert len(flags) == 1 and flags[0].startswith("AUTOGRADER-FLAG: calls_reference: ")
    ns = {"rot_x": calls_reference, "R": np.eye(3)}  # a non-function value is skipped
    assert len(check_integrity(namespace=ns, names=["rot_x", "R"], quiet=True)) == 1


def test_integrity_flags_a_forbidden_function_under_any_name():
    import numpy.linalg as la
    from numpy.linalg import inv

    def direct(H):
        return np.linalg.inv(H)

    def aliased(H):
        return la.inv(H)

    def imported(H):
        return inv(H)

    def helper(H):
        return np.linalg.inv(H)

    def via_helper(H):
        return helper(H)

    def closed_form(H):
        return np.linalg.norm(H) * 0 + H.T

    flags = check_integrity(
        direct,
        aliased,
        imported,
        via_helper,
        closed_form,
        forbidden=["numpy.linalg.inv"],
        quiet=True,
    )
    assert flags == [
        "AUTOGRADER-FLAG: direct: uses numpy.linalg.inv (not allowed in this assignment)",
        "AUTOGRADER-FLAG: aliased: uses numpy.linalg.inv (not allowed in this assignment)",
        "AUTOGRADER-FLAG: imported: uses numpy.linalg.inv (not allowed in this assignment)",
        "AUTOGRADER-FLAG: via_helper: calls helper(), which uses numpy.linalg.inv (not allowed "
        "in this assignment)",
    ]
    assert check_integrity(direct, quiet=True) == []  # allowed unless forbidden
    assert check_integrity(direct, forbidden=["no.such.module"], quiet=True) == []


@pytest.mark.slow
def test_a_learner_sees_the_test_cell_and_the_message_not_the_checks_frames():
    """In IPython (JupyterLab's kernel) a failing check shows the cell's line and the message."""
    import subprocess
    import sys

    code = "from autograder.checks import check_rot_x; check_rot_x(lambda t: None)"
    proc = subprocess.run(
        [sys.executable, "-m", "IPython", "--colors=NoColor", "-c", code],
        capture_output=True,
        text=True,
        timeout=120,
    )
    text = proc.stdout + proc.stderr
    assert "Cell In[1], line 1" in text and "forget the `return` statement" in text
    assert "_core.py" not in text and "wrapper" not in text
