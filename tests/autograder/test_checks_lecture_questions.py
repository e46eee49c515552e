"""The lectures' check-yourself questions: right answers pass, typical wrong ones are diagnosed,
and practice() prints the verdict without raising or displaying a stray value."""

import numpy as np
import pytest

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
    (check_coordinates_in_B, ([0, -1, 0],), [(([0, 1, 0],), "active"),
                                             (([1, 0, 0],), "coordinates in {A}")]),
    (check_locked_alpha, (70,), [((-10,), "alpha + gamma"), ((np.radians(70),), "radians"),
                                 ((30,), "did not change")]),
    (check_zyz_lock_at_180, ("difference",), [(("sum",), "beta = 0"),
                                              (("product",), "not one of the options")]),
    (check_fixed_to_moving, ("yxz", [30, 20, 10]), [
        (("yxz", [10, 20, 30]), "reverse both"), (("zxy", [30, 20, 10]), "reverse it"),
        (("abc", [30, 20, 10]), "not an axis sequence")]),
    (check_tait_bryan_lock, (90,), [((0,), "proper Euler"), ((np.pi / 2,), "radians")]),
    (check_G_origin_in_B, ([8, 1, -1],), [(([8, 1, 0],), "notes' value"),
                                          (([2, 5, 0],), "world coordinates"),
                                          (([-1, 8, -1],), "d_G - d_B")]),
    (check_inverse_translation, ([3, 3, -1],), [(([-3, 3, -1],), "-d"),
                                                (([-3, -3, -1],), "-R d")]),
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
    for typed, exact in [(0.7071, 1 / np.sqrt(2)), (0.70710678, 1 / np.sqrt(2)),
                         (1.5708, np.pi / 2), (1.571, np.pi / 2), (1.570, np.pi / 2),
                         (0.6667, 2 / 3), (70.00, 70.0)]:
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
    check_compose_answer([0.0, 0.0, 1.0004], a=-np.pi / 2, b=0.0, first="y", second="x",
                         column=0, name="my_x_B", by_hand=True)
    assert capsys.readouterr().out.count("correct") == 5


def test_a_diagnosis_is_given_only_when_it_is_the_one_cause():
    # for R_y(-90 deg), the sign mistake (x_B of R_y(+90 deg)) is also row 0: name both
    with pytest.raises(CheckFailed) as info:
        check_compose_answer([0.0, 0.0, -1.0], a=-np.pi / 2, b=0.0, first="y", second="x",
                             column=0, name="my_x_B", by_hand=True)
    text = str(info.value)
    assert "more than one mistake" in text and "row 0" in text and "sign" in text, text
    # where only the row fits (a composition: row 0 is no longer the opposite turn's column),
    # the row is named alone
    a, b = 0.7, 0.4
    R = rot_y(a) @ rot_x(b)
    with pytest.raises(CheckFailed) as info:
        check_compose_answer(R[0, :], a=a, b=b, first="y", second="x", column=0,
                             name="my_x_B", by_hand=True)
    text = str(info.value)
    assert "row 0" in text and "more than one" not in text, text
