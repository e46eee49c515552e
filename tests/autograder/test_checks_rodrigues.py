"""Unit tests of the Rodrigues checks: right answers pass, each typical mistake is named, a stub
fails with the not-implemented message, and error carried forward is granted only when due."""

import numpy as np
import pytest

import rotations
from autograder.checks import (
    _core,
    check_raw_axis_length,
    check_rodrigues,
    check_rodrigues_axis,
    check_rotate_frame,
)


def failure(check, *args, **kwargs) -> str:
    with pytest.raises(AssertionError) as info:
        check(*args, **kwargs)
    return str(info.value)


def formula(v, k, t, cross=1.0, one_plus=False, along=True, normalise=True):
    """Rodrigues' formula on the arrays as they come: one axis and angle, or one per vector."""
    v, k = np.asarray(v, float), np.asarray(k, float)
    if normalise:
        k = k / np.linalg.norm(k, axis=-1, keepdims=True)
    t = np.asarray(t, float)[..., None]
    c, s = np.cos(t), np.sin(t)
    out = v * c + cross * np.cross(k, v) * s
    if along:
        out = out + np.sum(k * v, axis=-1, keepdims=True) * k * ((1 + c) if one_plus else (1 - c))
    return out


def frame_with(rod):
    def rotate_frame(F, k, t):
        return np.column_stack([rod(np.asarray(F)[:, i], k, t) for i in range(3)])

    return rotate_frame


def stub(*args, **kwargs):
    raise NotImplementedError()


@pytest.mark.parametrize("hidden", [False, True])
def test_right_answers_pass(hidden, capsys):
    check_rodrigues(rotations.rodrigues, hidden=hidden, batch=True)
    check_rodrigues(formula, hidden=hidden, batch=True)
    check_rodrigues_axis(rotations.rodrigues, hidden=hidden)
    check_rotate_frame(frame_with(formula), uses={"rodrigues": formula}, hidden=hidden)
    check_rotate_frame(
        lambda F, k, t: rotations.matrix_from_axis_angle(np.asarray(k) / np.linalg.norm(k), t) @ F,
        hidden=hidden,
    )
    check_raw_axis_length(np.sqrt(20.0), hidden=hidden)
    out = capsys.readouterr()
    assert out.out.count("cases passed") == 5 and "zero axis raises ValueError" in out.out
    assert out.err == "" and "fix task 1" not in out.out


@pytest.mark.parametrize(
    "mistake, words",
    [
        (lambda v, k, t: formula(v, k, t, cross=-1.0), "v x k where the formula has k x v"),
        (lambda v, k, t: formula(v, k, t, one_plus=True), "(1 + cos theta)"),
        (lambda v, k, t: formula(v, k, t, along=False), "term along the axis"),
        (lambda v, k, t: formula(v, k, np.radians(t)), "DEGREES"),
        (lambda v, k, t: formula(v, k, np.pi / 2 - t), "sin and cos are swapped"),
    ],
)
def test_each_rodrigues_mistake_is_named(mistake, words):
    assert words in failure(check_rodrigues, mistake)


def test_a_loop_over_single_vectors_is_not_vectorised():
    def single(v, k, t):
        v = np.asarray(v, float)
        if v.ndim != 1:
            raise ValueError("shapes (6,3) and (3,) not aligned")
        return formula(v, k, t)

    check_rodrigues(single)
    assert "vectorised" in failure(check_rodrigues, single, batch=True)


def test_a_non_unit_axis_and_the_zero_axis():
    raw = failure(check_rodrigues_axis, lambda v, k, t: formula(v, k, t, normalise=False))
    assert "not a unit vector" in raw and "stretched" in raw
    assert "instead of raising ValueError" in raw  # the raw formula returns v for k = 0

    def nan_for_zero(v, k, t):
        with np.errstate(all="ignore"):
            return formula(v, k, t)

    msg = failure(check_rodrigues_axis, nan_for_zero)
    assert "instead of raising ValueError" in msg and "not a unit" not in msg

    def wrong_error(v, k, t):
        if not np.any(k):
            raise ZeroDivisionError("division by zero")
        return formula(v, k, t)

    assert "expected ValueError" in failure(check_rodrigues_axis, wrong_error)


def test_stubs_fail_with_the_not_implemented_message():
    for check in (check_rodrigues, check_rodrigues_axis, check_rotate_frame):
        assert "not implemented yet" in failure(check, stub)
    assert "not implemented yet" in failure(check_rotate_frame, stub, uses={"rodrigues": stub})
    assert "not answered yet" in failure(check_raw_axis_length, None)


def test_frame_mistakes_are_named():
    rows = failure(
        check_rotate_frame,
        lambda F, k, t: np.column_stack([formula(np.asarray(F)[i, :], k, t) for i in range(3)]),
    )
    assert "ROWS of F" in rows
    as_rows = failure(check_rotate_frame, lambda F, k, t: frame_with(formula)(F, k, t).T)
    assert "as ROWS" in as_rows


def test_error_carried_forward_only_for_a_valid_input_dependent_earlier_function(capsys):
    backwards = lambda v, k, t: formula(v, k, t, cross=-1.0)  # noqa: E731 - a rotation by -t
    check_rotate_frame(frame_with(backwards), uses={"rodrigues": backwards})
    assert (
        "rotate_frame is right for your rodrigues; rodrigues is wrong: fix task 1 first"
        in capsys.readouterr().out
    )
    # without uses= there is no credit, and with a right rodrigues neither
    assert "v x k" not in failure(check_rotate_frame, frame_with(backwards))
    failure(check_rotate_frame, frame_with(backwards), uses={"rodrigues": formula})
    # an earlier function that returns its input unchanged (or zeros) earns nothing
    same = lambda v, k, t: np.asarray(v, float)  # noqa: E731
    failure(check_rotate_frame, frame_with(same), uses={"rodrigues": same})
    zeros = lambda v, k, t: np.zeros(3)  # noqa: E731
    failure(check_rotate_frame, frame_with(zeros), uses={"rodrigues": zeros})


class Recording(_core.LocalBoundary):
    """Records which function each call went to and its arguments (the judge's probes)."""

    def __init__(self, names):
        self.names, self.log = names, []

    def call(self, func, args, kwargs):
        self.log.append((self.names[id(func)], repr(args), repr(kwargs)))
        return super().call(func, args, kwargs)


@pytest.mark.parametrize(
    "check, right, wrong, uses",
    [
        (
            check_rotate_frame,
            frame_with(formula),
            frame_with(lambda v, k, t: -formula(v, k, t)),
            "rodrigues",
        ),
        (check_rodrigues_axis, rotations.rodrigues, lambda v, k, t: np.zeros(3), None),
    ],
)
def test_the_calls_do_not_depend_on_the_answers(monkeypatch, check, right, wrong, uses):
    logs = []
    for fn, earlier in ((right, formula), (wrong, stub)):
        rec = Recording({id(fn): "task", id(earlier): "earlier"})
        monkeypatch.setattr(_core, "BOUNDARY", rec)
        try:
            check(fn, **({"uses": {uses: earlier}} if uses else {}))
        except AssertionError:
            pass
        logs.append(rec.log)
    assert logs[0] == logs[1] and len(logs[0]) > 5


def test_the_raw_axis_question():
    assert "what a rotation (a unit k) would give" in failure(check_raw_axis_length, np.sqrt(2.0))
    assert "squared length" in failure(check_raw_axis_length, 20.0)
    assert "compute the answer with numpy" in failure(check_raw_axis_length, 4.4721)


# --------------------------------------- what the vector form is for: one rotation per vector
@pytest.mark.parametrize("hidden", [False, True])
def test_a_matrix_built_for_one_axis_fails_where_each_vector_has_its_own(hidden, capsys):
    def rodrigues(v, k, t):
        k = np.asarray(k, dtype=float)
        return (
            np.asarray(v, dtype=float)
            @ rotations.matrix_from_axis_angle(k / np.linalg.norm(k), t).T
        )

    check_rodrigues(rodrigues, hidden=hidden)  # one axis: the matrix gives the same numbers
    msg = failure(check_rodrigues, rodrigues, batch=True, hidden=hidden)
    assert "each about its own axis by its own angle" in msg
    assert "Diagnosis: your function is right for one axis and fails when each vector" in msg
    assert "what the vector form is for" in msg
    check_rodrigues(formula, batch=True, hidden=hidden)  # the formula on the arrays as they come


def test_a_loop_over_single_vectors_is_still_called_not_vectorised():
    def one_axis_loop(v, k, t):
        v = np.asarray(v, float)
        if v.ndim == 1:
            return formula(v, k, t)
        return np.array([one_axis_loop(x, k, t) for x in v])

    msg = failure(check_rodrigues, one_axis_loop, batch=True)
    assert "each about its own axis" in msg and "right for one axis" in msg
