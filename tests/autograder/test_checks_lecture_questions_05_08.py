"""The short-answer checks behind the lectures' "check yourself" questions (05-08).

Each accepts the right answer, names the typical wrong one, and through ``practice`` (the
lectures' way of calling them) never raises, whatever the learner wrote.
"""

import numpy as np
import pytest

from autograder import checks

S = np.sqrt(0.5)
A = np.array([2.0, -1.0, 2.0]) / 3
#: check -> (right answer, [(wrong answer, a phrase its diagnosis must contain), ...])
QUESTIONS = {
    "check_angle_from_trace": (2 * np.pi / 3, [(120.0, "degrees"), (np.pi / 2, "(tr R - 1)"),
                                               (np.pi / 3, "arccos(-1/2)"),
                                               (-0.5, "its arccos"),
                                               (-2 * np.pi / 3, "2 pi / 3 about -a"),
                                               (4 * np.pi / 3, "2 pi - 2 pi / 3")]),
    "check_half_turn_axis": (A, [(-A, "a_x > 0"), (A[0] * A, "divide it by its norm"),
                                 (2 * A[0] * A, "divide it by its norm"),
                                 (A[1] * A, "flip it"), (2 * A[1] * A, "flip it")]),
    "check_axis_digits_near_zero": ("b", [("a", "ANGLE"), ("c", "eps / delta^2"),
                                          ("d", "cannot turn it")]),
    "check_quaternion_90_about_y": ([0, S, 0, S], [([0, -S, 0, -S], "w > 0"),
                                                   ([0, 1, 0, 0], "HALF angle"),
                                                   ([0, -S, 0, S], "-90 degrees"),
                                                   ([S, 0, 0, S], "second component"),
                                                   ([S, 0, S, 0], "scalar FIRST"),
                                                   ([0, np.sin(45), 0, np.cos(45)], "45 rad"),
                                                   ([0, np.sin(90), 0, np.cos(90)], "HALF"),
                                                   ([0, 0, S, S], "second component")]),
    "check_long_way_angle": (2 * np.degrees(np.arccos(-0.6)),
                             [(360 - 2 * np.degrees(np.arccos(-0.6)), "SHORT way"),
                              (np.degrees(np.arccos(-0.6)), "TWICE"),
                              (2 * np.arccos(-0.6), "radians"),
                              (np.arccos(-0.6), "in radians"),
                              (np.degrees(np.arccos(0.6)), "short way")]),
    "check_quaternion_rate": ("a", [("b", "BODY"), ("c", "1/2")]),
    "check_rodrigues_by_hand": ([-2, 1, 3], [([-2, 1, 0], "parallel part"),
                                             ([2, -1, 3], "-90 degrees"),
                                             ([-2, 1, 6], "twice"),
                                             ([-2.2361, -0.0022, 3.0], "90 rad")]),
    "check_rotated_axes": ("a", [("b", "COLUMN"), ("c", "column by column")]),
    "check_log_rz90": ([0, 0, np.pi / 2], [([0, 0, 1], "unit axis"), ([0, 0, 90], "degrees"),
                                           ([0, 0, -np.pi / 2], "inverse"),
                                           ([np.pi / 2, 0, 0], "third component")]),
    "check_log_singularity": ("b", [("a", "SPLIT"), ("c", "two values")]),
    "check_spatial_velocity": ([0, 1, 0], [([0, -1, 0], "R^T"), ([1, 0, 0], "R = I"),
                                           ([0, 0, 1], "first column of R")]),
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
