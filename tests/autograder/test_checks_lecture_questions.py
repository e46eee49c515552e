"""The lectures' check-yourself questions: right answers pass, typical wrong ones are diagnosed,
and practice() (the lectures' way of calling them) prints the verdict without raising or
displaying a stray value, whatever the learner wrote."""

import numpy as np
import pytest

from autograder import checks
from autograder.checks import (
    CheckFailed,
    check_compose_answer,
    check_coordinates_in_B,
    check_fixed_to_moving,
    check_G_origin_in_B,
    check_inverse_translation,
    check_locked_alpha,
    check_tait_bryan_lock,
    check_zyz_lock_at_180,
    practice,
)
from rotations import rot_x, rot_y

CASES = [  # (check, right answer(s), [(wrong answer(s), words of the diagnosis)])
    (
        check_coordinates_in_B,
        ([0, -1, 0],),
        [(([0, 1, 0],), "active"), (([1, 0, 0],), "coordinates in {A}")],
    ),
    (
        check_locked_alpha,
        (70,),
        [((-10,), "alpha + gamma"), ((np.radians(70),), "radians"), ((30,), "did not change")],
    ),
    (
        check_zyz_lock_at_180,
        ("difference",),
        [(("sum",), "beta = 0"), (("product",), "not one of the options")],
    ),
    (
        check_fixed_to_moving,
        ("yxz", [30, 20, 10]),
        [
            (("yxz", [10, 20, 30]), "reverse both"),
            (("zxy", [30, 20, 10]), "reverse it"),
            (("abc", [30, 20, 10]), "not an axis sequence"),
        ],
    ),
    (check_tait_bryan_lock, (90,), [((0,), "proper Euler"), ((np.pi / 2,), "radians")]),
    (
        check_G_origin_in_B,
        ([8, 1, -1],),
        [
            (([8, 1, 0],), "notes' value"),
            (([2, 5, 0],), "world coordinates"),
            (([-1, 8, -1],), "d_G - d_B"),
        ],
    ),
    (check_inverse_translation, ([3, 3, -1],), [(([-3, 3, -1],), "-d"), (([-3, -3, -1],), "-R d")]),
]


@pytest.mark.parametrize("check,right,wrongs", CASES, ids=[c[0].__name__ for c in CASES])
def test_right_passes_and_wrong_answers_are_diagnosed(check, right, wrongs, capsys):
    check(*right)
    assert "correct" in capsys.readouterr().out
    for wrong, words in wrongs:
        with pytest.raises(CheckFailed) as info:
            check(*wrong)
        assert words in str(info.value), (check.__name__, wrong, str(info.value))


@pytest.mark.parametrize("check,right,wrongs", CASES, ids=[c[0].__name__ for c in CASES])
def test_practice_never_raises_and_says_not_answered(check, right, wrongs, capsys):
    nothing = (None,) * len(right)
    assert practice(check, *nothing) == False  # noqa: E712 - it is a Passed, equal to False
    assert "Not answered yet" in capsys.readouterr().out
    assert practice(check, *wrongs[0][0]) == False  # noqa: E712
    assert "Not yet right" in capsys.readouterr().out
    assert practice(check, *right)
    assert "Well done" in capsys.readouterr().out


def test_practice_result_displays_nothing_in_a_notebook():
    result = practice(check_locked_alpha, None)
    assert not result and result == False and hasattr(result, "_ipython_display_")  # noqa: E712
    assert result._ipython_display_() is None


# ----------------------------------------------------------------------------------------------
# one tolerance rule for numbers worked out by hand: 4 significant digits
# ----------------------------------------------------------------------------------------------
def test_hand_tolerance_is_one_unit_of_the_fourth_significant_digit():
    from autograder.checks.answers import hand_tolerance, judge_number

    assert hand_tolerance(np.pi / 2) == pytest.approx(1e-3)
    assert hand_tolerance([0.0, -1.0, 0.0]) == pytest.approx(1e-3)
    assert hand_tolerance(2 / 3) == pytest.approx(1e-4)
    assert hand_tolerance(70.0) == pytest.approx(1e-2)
    for typed, exact in [
        (0.7071, 1 / np.sqrt(2)),
        (0.70710678, 1 / np.sqrt(2)),
        (1.5708, np.pi / 2),
        (1.571, np.pi / 2),
        (1.570, np.pi / 2),
        (0.6667, 2 / 3),
        (70.00, 70.0),
    ]:
        judge_number(typed, exact, "x")  # no CheckFailed
    for typed, exact in [(0.707, 1 / np.sqrt(2)), (1.569, np.pi / 2), (0.667, 2 / 3)]:
        with pytest.raises(CheckFailed) as info:
            judge_number(typed, exact, "x")
        text = str(info.value)
        assert "4 significant digits" in text, text
        assert f"{typed:g}" in text  # the echo shows the answer as typed


def test_the_echo_shows_enough_digits_to_see_the_difference():
    from autograder.checks.answers import judge_number

    with pytest.raises(CheckFailed) as info:
        judge_number(1.5688, np.pi / 2, "x")
    assert "1.5688" in str(info.value)


def test_lecture_questions_accept_four_significant_digits(capsys):
    check_locked_alpha(70.004)
    check_tait_bryan_lock(89.996)
    check_fixed_to_moving("yxz", [30.001, 20.0, 9.999])
    check_G_origin_in_B([8.0004, 1.0, -1.0])
    check_compose_answer(
        [0.0, 0.0, 1.0004],
        a=-np.pi / 2,
        b=0.0,
        first="y",
        second="x",
        column=0,
        name="my_x_B",
        by_hand=True,
    )
    assert capsys.readouterr().out.count("correct") == 5


def test_a_diagnosis_is_given_only_when_it_is_the_one_cause():
    # for R_y(-90 deg), the sign mistake (x_B of R_y(+90 deg)) is also row 0: name both
    with pytest.raises(CheckFailed) as info:
        check_compose_answer(
            [0.0, 0.0, -1.0],
            a=-np.pi / 2,
            b=0.0,
            first="y",
            second="x",
            column=0,
            name="my_x_B",
            by_hand=True,
        )
    text = str(info.value)
    assert "more than one mistake" in text and "row 0" in text and "sign" in text, text
    # where only the row fits (a composition: row 0 is no longer the opposite turn's column),
    # the row is named alone
    a, b = 0.7, 0.4
    R = rot_y(a) @ rot_x(b)
    with pytest.raises(CheckFailed) as info:
        check_compose_answer(
            R[0, :], a=a, b=b, first="y", second="x", column=0, name="my_x_B", by_hand=True
        )
    text = str(info.value)
    assert "row 0" in text and "more than one" not in text, text


# ----------------------------------------------------------------------------------------------
# the questions of lectures 05-08 (axis-angle, quaternions, Rodrigues, exponential coordinates)
# ----------------------------------------------------------------------------------------------
S = np.sqrt(0.5)
A = np.array([2.0, -1.0, 2.0]) / 3
#: check -> (right answer, [(wrong answer, a phrase its diagnosis must contain), ...])
QUESTIONS = {
    "check_angle_from_trace": (
        2 * np.pi / 3,
        [
            (120.0, "degrees"),
            (np.pi / 2, "(tr R - 1)"),
            (np.pi / 3, "arccos(-1/2)"),
            (-0.5, "its arccos"),
            (-2 * np.pi / 3, "2 pi / 3 about -a"),
            (4 * np.pi / 3, "2 pi - 2 pi / 3"),
        ],
    ),
    "check_half_turn_axis": (
        A,
        [
            (-A, "a_x > 0"),
            (A[0] * A, "divide it by its norm"),
            (2 * A[0] * A, "divide it by its norm"),
            (A[1] * A, "flip it"),
            (2 * A[1] * A, "flip it"),
        ],
    ),
    "check_axis_digits_near_zero": (
        "b",
        [("a", "ANGLE"), ("c", "eps / delta^2"), ("d", "cannot turn it")],
    ),
    "check_quaternion_90_about_y": (
        [0, S, 0, S],
        [
            ([0, -S, 0, -S], "w > 0"),
            ([0, 1, 0, 0], "HALF angle"),
            ([0, -S, 0, S], "-90 degrees"),
            ([S, 0, 0, S], "second component"),
            ([S, 0, S, 0], "scalar FIRST"),
            ([0, np.sin(45), 0, np.cos(45)], "45 rad"),
            ([0, np.sin(90), 0, np.cos(90)], "HALF"),
            ([0, 0, S, S], "second component"),
        ],
    ),
    "check_long_way_angle": (
        2 * np.degrees(np.arccos(-0.6)),
        [
            (360 - 2 * np.degrees(np.arccos(-0.6)), "SHORT way"),
            (np.degrees(np.arccos(-0.6)), "TWICE"),
            (2 * np.arccos(-0.6), "radians"),
            (np.arccos(-0.6), "in radians"),
            (np.degrees(np.arccos(0.6)), "short way"),
        ],
    ),
    "check_quaternion_rate": ("a", [("b", "BODY"), ("c", "1/2")]),
    "check_rodrigues_by_hand": (
        [-2, 1, 3],
        [
            ([-2, 1, 0], "parallel part"),
            ([2, -1, 3], "-90 degrees"),
            ([-2, 1, 6], "twice"),
            ([-2.2361, -0.0022, 3.0], "90 rad"),
        ],
    ),
    "check_rotated_axes": ("a", [("b", "COLUMN"), ("c", "column by column")]),
    "check_log_rz90": (
        [0, 0, np.pi / 2],
        [
            ([0, 0, 1], "unit axis"),
            ([0, 0, 90], "degrees"),
            ([0, 0, -np.pi / 2], "inverse"),
            ([np.pi / 2, 0, 0], "third component"),
        ],
    ),
    "check_log_singularity": ("b", [("a", "SPLIT"), ("c", "two values")]),
    "check_spatial_velocity": (
        [0, 1, 0],
        [([0, -1, 0], "R^T"), ([1, 0, 0], "R = I"), ([0, 0, 1], "first column of R")],
    ),
}
#: Answers worked out by hand, rounded to 4 significant digits: right by the course's rule.
ROUNDED = {
    "check_angle_from_trace": 2.094,
    "check_half_turn_axis": [0.6667, -0.3333, 0.6667],
    "check_quaternion_90_about_y": [0, 0.7071, 0, 0.7071],
    "check_long_way_angle": 253.7,
    "check_log_rz90": [0, 0, 1.571],
}


@pytest.mark.parametrize("name", sorted(QUESTIONS))
def test_right_answer_passes_and_wrong_ones_are_diagnosed(name, capsys):
    check = getattr(checks, name)
    right, wrongs = QUESTIONS[name]
    check(right)
    assert capsys.readouterr().out.strip().endswith("correct")
    for answer, phrase in wrongs:
        with pytest.raises(AssertionError) as info:
            check(answer)
        message = str(info.value)
        assert "Diagnosis:" in message and phrase in message.replace("\n", " "), message
        assert max(len(line) for line in message.splitlines()) <= 88, message


@pytest.mark.parametrize("name", sorted(ROUNDED))
def test_four_significant_digits_by_hand_pass(name, capsys):
    getattr(checks, name)(ROUNDED[name])
    assert capsys.readouterr().out.strip().endswith("correct")


@pytest.mark.parametrize("name", sorted(QUESTIONS))
def test_practice_never_raises(name, capsys):
    check = getattr(checks, name)
    assert not checks.practice(check, None)
    assert "Not answered yet" in capsys.readouterr().out
    for junk in ("zzz", [1, 2], float("nan"), QUESTIONS[name][1][0][0]):
        assert not checks.practice(check, junk)
        assert "Not yet right" in capsys.readouterr().out
    assert checks.practice(check, QUESTIONS[name][0])
    assert "Well done" in capsys.readouterr().out
