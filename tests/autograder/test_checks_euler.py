"""Unit tests of the Euler-angle checks, all 24 conventions."""

import warnings

import numpy as np
import pytest

import rotations
from autograder.checks import check_euler_from_matrix, check_matrix_from_euler
from rotations.euler import CONVENTIONS


def failure(check, *args, **kwargs) -> str:
    with pytest.raises(AssertionError) as info:
        check(*args, **kwargs)
    return str(info.value)


def builder(axes, frame, transform=lambda a: a, post=lambda R: R):
    return lambda angles: post(
        rotations.matrix_from_euler(transform(np.asarray(angles)), axes, frame)
    )


def extractor(axes, frame, **kwargs):
    return lambda R: rotations.euler_from_matrix(R, axes, frame, **kwargs)


@pytest.mark.parametrize("axes, frame", CONVENTIONS)
def test_reference_passes_every_convention(axes, frame, capsys):
    check_matrix_from_euler(rotations.matrix_from_euler, axes, frame, generic=True, batch=True)
    check_euler_from_matrix(
        rotations.euler_from_matrix, axes, frame, generic=True, batch=True, hidden=True
    )
    out = capsys.readouterr()
    assert out.out.count("cases passed") == 2 and out.err == ""


def test_frame_swapped_reversed_and_other_conventions_are_named():
    msg = failure(check_matrix_from_euler, builder("xyz", "moving"), "xyz", "fixed")
    assert "fixed versus moving frame swapped" in msg
    assert "X-Y'-Z'' Euler angles about the moving axes" in msg
    assert "X-Y-Z fixed angles" in msg and "R = R_z(t3) R_y(t2) R_x(t1)" in msg
    msg = failure(
        check_matrix_from_euler, builder("zyx", "moving", lambda a: a[..., ::-1]), "zyx", "moving"
    )
    assert "angles in reversed order" in msg
    msg = failure(check_matrix_from_euler, builder("zyz", "moving"), "zxz", "moving")
    assert (
        "your function builds Z-Y'-Z'' Euler angles about the moving axes; the task asks "
        "for Z-X'-Z'' Euler angles about the moving axes"
    ) in msg
    # fixed Y-X-Z with the angles reversed is moving Z-X'-Y'' in order: named the simple way
    msg = failure(
        check_matrix_from_euler, builder("yxz", "fixed", lambda a: a[..., ::-1]), "xyz", "moving"
    )
    assert "your function builds Z-X'-Y'' Euler angles about the moving axes" in msg
    msg = failure(
        check_matrix_from_euler, builder("yzy", "fixed", lambda a: a[..., ::-1]), "xyz", "moving"
    )
    assert "Y-Z-Y fixed angles" in msg or "Y-Z'-Y''" in msg


def test_matrix_from_euler_degrees_and_transpose():
    msg = failure(check_matrix_from_euler, builder("zyx", "fixed", np.radians), "zyx", "fixed")
    assert "read as DEGREES" in msg
    msg = failure(
        check_matrix_from_euler, builder("zyx", "fixed", post=lambda R: R.T), "zyx", "fixed"
    )
    assert "TRANSPOSE" in msg


def test_matrix_from_euler_batches():
    def one_at_a_time(angles):
        t1, t2, t3 = angles
        return rotations.rot_z(t3) @ rotations.rot_y(t2) @ rotations.rot_x(t1)

    check_matrix_from_euler(one_at_a_time, "xyz", "fixed")
    assert "not vectorised" in failure(
        check_matrix_from_euler, one_at_a_time, "xyz", "fixed", batch=True
    )


# ---------------------------------------------------------------------- euler_from_matrix
def textbook_xyz_fixed(R):
    """R = R_z(a) R_y(b) R_x(g): atan2 everywhere and a gimbal-lock branch (Craig 2.66)."""
    R = np.asarray(R)
    cb = np.hypot(R[0, 0], R[1, 0])
    b = np.arctan2(-R[2, 0], cb)
    if cb < 1e-12:
        return np.array([0.0, b, np.arctan2(-R[0, 1], R[1, 1])])
    return np.array([np.arctan2(R[2, 1], R[2, 2]), b, np.arctan2(R[1, 0], R[0, 0])])


def asin_xyz_fixed(R):
    R = np.asarray(R)
    b = np.arcsin(-R[2, 0])
    return np.array([np.arctan2(R[2, 1], R[2, 2]), b, np.arctan2(R[1, 0], R[0, 0])])


def test_a_textbook_atan2_solution_passes_also_hidden(capsys):
    check_euler_from_matrix(textbook_xyz_fixed, "xyz", "fixed")
    check_euler_from_matrix(textbook_xyz_fixed, "xyz", "fixed", hidden=True)
    assert capsys.readouterr().out.count("cases passed") == 2


def test_asin_loses_precision_near_gimbal_lock():
    msg = failure(check_euler_from_matrix, asin_xyz_fixed, "xyz", "fixed")
    assert "precision loss near gimbal lock" in msg and "atan2" in msg
    # no gimbal-lock branch either: the exact lock matrices fail too, and both are said
    assert "3 of " in msg and "near gimbal lock" in msg and "exactly at the lock" in msg


def test_no_gimbal_lock_branch_fails_at_the_lock():
    def acos_zyz(R):  # the notes' way: t2 from acos, t1 and t3 from the small entries
        R = np.asarray(R)
        return np.array(
            [
                np.arctan2(R[1, 2], R[0, 2]),
                np.arccos(np.clip(R[2, 2], -1, 1)),
                np.arctan2(R[2, 1], -R[2, 0]),
            ]
        )

    msg = failure(check_euler_from_matrix, acos_zyz, "zyz", "moving")
    assert "gimbal lock" in msg


def test_any_split_at_gimbal_lock_is_right():
    changed = []

    def other_split(R):
        t = rotations.euler_from_matrix(R, "xyz", "fixed")
        if np.isclose(abs(t[1]), np.pi / 2, atol=1e-12):  # locked: move 0.3 from t1 to t3
            for sign in (1, -1):
                u = t + [-0.3, 0, sign * 0.3]
                if np.abs(rotations.matrix_from_euler(u, "xyz", "fixed") - R).max() < 1e-12:
                    changed.append(u)
                    return u
        return t

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        check_euler_from_matrix(other_split, "xyz", "fixed", check_ranges=False)
    assert len(changed) >= 2  # both locks were answered with a split the reference does not use


def test_reference_warnings_at_gimbal_lock_cost_nothing(capfd):
    check_euler_from_matrix(extractor("zyz", "moving"), "zyz", "moving", hidden=True)
    out, err = capfd.readouterr()
    assert err == "" and "warnings; they were captured and cost no points" in out


def test_euler_from_matrix_names_the_convention_the_angles_belong_to():
    msg = failure(check_euler_from_matrix, extractor("zyx", "fixed"), "xyz", "fixed")
    assert (
        "your angles are Z-Y-X fixed angles about the axes of the fixed frame; the task "
        "asks for X-Y-Z fixed angles"
    ) in msg
    msg = failure(check_euler_from_matrix, extractor("xyz", "moving"), "xyz", "fixed")
    assert "fixed versus moving frame swapped: your angles are X-Y'-Z'' Euler angles" in msg
    msg = failure(
        check_euler_from_matrix,
        lambda R: rotations.euler_from_matrix(R, "zyz", "moving")[::-1],
        "zyz",
        "moving",
    )
    assert "reversed order" in msg or "frame swapped" in msg  # both readings are true for ZYZ


def test_euler_from_matrix_degrees_transpose_shape_and_ranges():
    assert "your angles are in degrees" in failure(
        check_euler_from_matrix, extractor("zyz", "moving", degrees=True), "zyz", "moving"
    )
    assert "inverse rotation R^T" in failure(
        check_euler_from_matrix,
        lambda R: rotations.euler_from_matrix(np.asarray(R).T, "zyx", "moving"),
        "zyx",
        "moving",
    )
    # a list of the right angles is judged by its values: it passes
    check_euler_from_matrix(
        lambda R: list(rotations.euler_from_matrix(R, "zyx", "fixed")), "zyx", "fixed"
    )

    def shifted(R):
        return rotations.euler_from_matrix(R, "zyx", "moving") + [2 * np.pi, 0, 0]

    msg = failure(check_euler_from_matrix, shifted, "zyx", "moving")
    assert "out of range" in msg and "outside (-pi, pi]" in msg
    check_euler_from_matrix(shifted, "zyx", "moving", check_ranges=False)


def test_other_middle_solution_is_out_of_range_only():
    def other_solution(R):  # (t1 + pi, pi - t2, t3 + pi) is the same rotation for Tait-Bryan
        t = rotations.euler_from_matrix(R, "zyx", "moving")
        u = np.array([t[0] + np.pi, np.pi - t[1], t[2] + np.pi])
        return np.where(u > np.pi, u - 2 * np.pi, u)

    msg = failure(check_euler_from_matrix, other_solution, "zyx", "moving")
    assert "middle angle" in msg and "[-pi/2, pi/2]" in msg
    check_euler_from_matrix(other_solution, "zyx", "moving", check_ranges=False)


def test_dividing_by_the_sine_of_the_middle_angle_gets_the_gimbal_lock_hint():
    def divides_zyz(R):  # t1, t3 from entries divided by sin(t2): NaN at the lock
        R = np.asarray(R)
        t2 = np.arccos(np.clip(R[2, 2], -1, 1))
        with np.errstate(divide="ignore", invalid="ignore"):
            s = np.sin(t2)
            return np.array(
                [np.arctan2(R[1, 2] / s, R[0, 2] / s), t2, np.arctan2(R[2, 1] / s, -R[2, 0] / s)]
            )

    msg = failure(check_euler_from_matrix, divides_zyz, "zyz", "moving")
    assert "gimbal lock" in msg and "set the third angle to 0" in msg, msg


# --------------------------------------------------------------- the checks of assignments 01-03
import sympy as sp  # noqa: E402

from autograder.checks import (  # noqa: E402
    _core,
    check_drone_attitude,
    check_euler_solutions,
    check_gimbal_lock_combination,
    check_identify_convention,
    check_middle_angle_entry,
    check_moving_equivalent,
    check_singular_middle_angles,
)
from autograder.checks.euler_extraction import DRONE_ATTITUDE, _other_branch  # noqa: E402


def stub(*args, **kwargs):
    raise NotImplementedError()


def test_all_24_conventions_at_once(capsys):
    check_matrix_from_euler(rotations.matrix_from_euler)
    check_matrix_from_euler(rotations.matrix_from_euler, hidden=True)
    assert capsys.readouterr().out.count("cases passed") == 2
    assert "not implemented yet" in failure(check_matrix_from_euler, stub)

    def moving_wrong(angles, axes, frame):
        return rotations.matrix_from_euler(angles, axes, "fixed")

    msg = failure(check_matrix_from_euler, moving_wrong)
    assert "wrong for every moving convention" in msg and "frame swapped" in msg

    def proper_wrong(angles, axes, frame):  # the third axis replaced for proper sequences
        if axes[0] == axes[2]:
            axes = axes[:2] + ("xyz".replace(axes[0], "").replace(axes[1], ""))
        return rotations.matrix_from_euler(angles, axes, frame)

    assert "every proper Euler sequence" in failure(check_matrix_from_euler, proper_wrong)


def both(axes, frame):
    def solutions(R):
        first = rotations.euler_from_matrix(R, axes, frame)
        return np.stack([first, _other_branch(first, axes)])

    return solutions


@pytest.mark.parametrize(
    "axes, frame", [("zyz", "moving"), ("zxz", "fixed"), ("xyz", "fixed"), ("zyx", "moving")]
)
def test_both_solutions_of_reference_pass(axes, frame, capsys):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        check_euler_solutions(both(axes, frame), axes, frame)
        check_euler_solutions(both(axes, frame), axes, frame, hidden=True)
    assert capsys.readouterr().out.count("cases passed") == 2


def test_other_branch_rebuilds_every_convention():
    gen = np.random.default_rng(5)
    for axes, frame in CONVENTIONS:
        mid = (0.2, 2.9) if axes[0] == axes[2] else (-1.4, 1.4)
        t = np.column_stack([gen.uniform(-3, 3, 50), gen.uniform(*mid, 50), gen.uniform(-3, 3, 50)])
        R = rotations.matrix_from_euler(t, axes, frame)
        assert (
            np.abs(rotations.matrix_from_euler(_other_branch(t, axes), axes, frame) - R).max()
            < 1e-12
        )


def test_both_solutions_mistakes_are_named():
    def negated_only(R):
        first = rotations.euler_from_matrix(R, "zyz", "moving")
        return np.stack([first, first * [1, -1, 1]])

    assert "changing the middle angle alone is no solution" in failure(
        check_euler_solutions, negated_only, "zyz", "moving"
    )

    def same_twice(R):
        first = rotations.euler_from_matrix(R, "zyz", "moving")
        return np.stack([first, first])

    assert "row 1 is the same triple as row 0" in failure(
        check_euler_solutions, same_twice, "zyz", "moving"
    )

    def unwrapped(R):
        first = rotations.euler_from_matrix(R, "zyz", "moving")
        return np.stack([first, first * [1, -1, 1] + [np.pi, 0, np.pi]])

    assert "wrapped into (-pi, pi]" in failure(check_euler_solutions, unwrapped, "zyz", "moving")

    def other_convention(R):
        return both("zxz", "moving")(R)

    msg = failure(check_euler_solutions, other_convention, "zyz", "moving")
    assert "Z-X'-Z'' Euler angles" in msg
    assert "not implemented yet" in failure(check_euler_solutions, stub, "zyz", "moving")
    assert "shape (2, 3): row 0 the standard one" in failure(
        check_euler_solutions,
        lambda R: rotations.euler_from_matrix(R, "zyz", "moving"),
        "zyz",
        "moving",
    )


def identify(mfe):
    def identify_convention(angles, R):
        for conv in CONVENTIONS:
            if np.allclose(mfe(angles, *conv), R, atol=1e-9):
                return conv
        return None

    return identify_convention


def swapped(angles, axes, frame):
    return rotations.matrix_from_euler(angles, axes, "moving" if frame == "fixed" else "fixed")


def test_identify_convention_right_and_error_carried_forward(capsys):
    check_identify_convention(identify(rotations.matrix_from_euler))
    check_identify_convention(
        identify(rotations.matrix_from_euler),
        hidden=True,
        uses={"matrix_from_euler": rotations.matrix_from_euler},
    )
    out = capsys.readouterr().out
    assert "identify_convention: 8 cases passed" in out and "24 cases passed" in out
    assert "fix task 1 first" not in out
    check_identify_convention(identify(swapped), uses={"matrix_from_euler": swapped})
    assert (
        "identify_convention is right for your matrix_from_euler; matrix_from_euler "
        "is wrong: fix task 1 first"
    ) in capsys.readouterr().out


def test_identify_convention_no_credit_for_constant_earlier_functions():
    def identity(angles, axes, frame):
        return np.eye(3)

    def zeros(angles, axes, frame):
        return np.zeros((3, 3))

    for earlier in (identity, zeros):
        msg = failure(
            check_identify_convention,
            lambda a, R: ("xyz", "fixed"),
            uses={"matrix_from_euler": earlier},
        )
        assert "cases failed" in msg and "fix task 1 first" not in msg
    assert "not implemented yet" in failure(
        check_identify_convention, stub, uses={"matrix_from_euler": stub}
    )


def test_identify_convention_mistakes_are_named():
    msg = failure(check_identify_convention, identify(swapped))
    assert "fixed versus moving swapped" in msg

    def twin(angles, R):  # the reversed-rule twin: right only with the angles reversed
        axes, frame = identify(rotations.matrix_from_euler)(angles, R)
        return axes[::-1], "moving" if frame == "fixed" else "fixed"

    assert "with the angles REVERSED" in failure(check_identify_convention, twin)
    assert "expected a tuple (axes, frame)" in failure(
        check_identify_convention, lambda a, R: "zyx moving"
    )
    assert "not a convention" in failure(check_identify_convention, lambda a, R: ("abc", "fixed"))


def test_identify_convention_calls_the_student_the_same_way_whatever_it_returns(monkeypatch):
    """The contract: the sequence of calls never depends on what the student returned."""

    class Recording(_core.LocalBoundary):
        def __init__(self):
            self.calls = []

        def call(self, func, args, kwargs):
            self.calls.append(
                (
                    getattr(func, "__name__", "?"),
                    repr(
                        [np.round(a, 12).tolist() if isinstance(a, np.ndarray) else a for a in args]
                    ),
                )
            )
            return super().call(func, args, kwargs)

    sequences = []
    for student, earlier in (
        (identify(rotations.matrix_from_euler), rotations.matrix_from_euler),
        (identify(swapped), swapped),
        (lambda a, R: None, stub),
    ):
        boundary = Recording()
        monkeypatch.setattr(_core, "BOUNDARY", boundary)
        try:
            check_identify_convention(student, uses={"matrix_from_euler": earlier})
        except AssertionError:
            pass
        sequences.append([args for _, args in boundary.calls])
    assert sequences[0] == sequences[1] == sequences[2] and len(sequences[0]) == 8 * 24 + 8


def test_moving_equivalent(capsys):
    def rule(axes, angles):
        return axes[::-1], np.asarray(angles)[..., ::-1]

    check_moving_equivalent(rule)
    check_moving_equivalent(rule, hidden=True)
    assert capsys.readouterr().out.count("cases passed") == 2
    assert "reversed the axes but not the angles" in failure(
        check_moving_equivalent, lambda axes, angles: (axes[::-1], angles)
    )
    assert "reversed the angles but not the axes" in failure(
        check_moving_equivalent, lambda axes, angles: (axes, np.asarray(angles)[::-1])
    )
    assert "same axes and angles" in failure(
        check_moving_equivalent, lambda axes, angles: (axes, angles)
    )

    def euler_zyz(axes, angles):  # any moving sequence rebuilds R, but it is not the rule
        R = rotations.matrix_from_euler(angles, axes, "fixed")
        return "zyz", rotations.euler_from_matrix(R, "zyz", "moving")

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        assert "the rule asks for the reversed sequence" in failure(
            check_moving_equivalent, euler_zyz
        )
    msg = failure(
        check_moving_equivalent, lambda axes, angles: (axes[::-1], angles[::-1]), hidden=True
    )  # reverses the batch's rows, not each triple
    assert "batch" in msg
    assert "not implemented yet" in failure(check_moving_equivalent, stub)


def test_singular_middle_angles(capsys):
    check_singular_middle_angles([-np.pi / 2, np.pi / 2], "zxy")
    check_singular_middle_angles(sp.FiniteSet(-sp.pi / 2, sp.pi / 2), "zxy")
    check_singular_middle_angles([sp.pi, 0], "zyz")
    assert capsys.readouterr().out.count("correct") == 3
    # the task fixes the interval (-pi, pi]: -pi is the same angle as pi, but outside it
    assert "outside it" in failure(check_singular_middle_angles, [0.0, -np.pi], "yxy")
    assert "in degrees" in failure(check_singular_middle_angles, [-90, 90], "zxy")
    assert "proper Euler" in failure(check_singular_middle_angles, [0, np.pi], "zxy")
    assert "Tait-Bryan" in failure(check_singular_middle_angles, [-np.pi / 2, np.pi / 2], "zyz")
    assert "one singular angle is missing" in failure(
        check_singular_middle_angles, [np.pi / 2], "zxy"
    )
    assert "entry**2 = 1" in failure(check_singular_middle_angles, [0.3, 1.0], "zxy")
    assert "not answered yet" in failure(check_singular_middle_angles, None, "zxy")
    assert "expected finitely many" in failure(
        check_singular_middle_angles, sp.Interval(0, 1), "zxy"
    )


@pytest.mark.slow
def test_gimbal_lock_combination_matches_sympy():
    a, b, g = sp.symbols("alpha beta gamma")
    for axes, frame, middle in (
        ("xyz", "fixed", sp.pi / 2),
        ("xyz", "fixed", -sp.pi / 2),
        ("zyz", "moving", 0),
        ("zyz", "moving", sp.pi),
    ):
        from rotations import symbolic

        R = symbolic.matrix_from_euler((g, middle, a), axes, frame)
        u = sp.symbols("u")
        sum_kept = sp.simplify(R.subs({g: g + u, a: a - u}) - R) == sp.zeros(3)
        key = "a" if sum_kept else "b"
        check_gimbal_lock_combination(key, axes, frame, float(middle))
        wrong = "b" if key == "a" else "a"
        assert "Try it with numbers" in failure(
            check_gimbal_lock_combination, wrong, axes, frame, float(middle)
        )
    assert "is not one of the options" in failure(
        check_gimbal_lock_combination, "e", "zyz", "moving", 0.0
    )
    assert "one degree of freedom is lost" in failure(
        check_gimbal_lock_combination, "c", "zyz", "moving", 0.0
    )


def test_drone_attitude():
    assert rotations.is_rotation_matrix(DRONE_ATTITUDE, tol=1e-12)
    rpy = rotations.euler_from_matrix(DRONE_ATTITUDE, "xyz", "fixed", degrees=True)
    check_drone_attitude(rpy)
    check_drone_attitude(rpy[::-1], "zyx", "moving", name="zyx")
    assert "asks for degrees" in failure(check_drone_attitude, np.radians(rpy))
    assert "(yaw, pitch, roll)" in failure(check_drone_attitude, rpy[::-1])
    assert "typing rounded numbers" in failure(check_drone_attitude, np.round(rpy, 2))
    assert np.abs(rpy - np.round(rpy, 1)).max() > 1e-3  # not round numbers: computed, not typed
    assert "reversed order" in failure(check_drone_attitude, rpy, "zyx", "moving")
    assert "not answered yet" in failure(check_drone_attitude, None)
    msg = failure(check_drone_attitude, [1.0, 2.0, 3.0])
    assert f"{rpy[0]:.3f}" not in msg  # the expected angles are never shown


def test_middle_angle_entry():
    for axes, frame, entry in (
        ("xyz", "fixed", (2, 0)),
        ("zyz", "moving", (2, 2)),
        ("xyz", "moving", (0, 2)),
        ("zyx", "moving", (2, 0)),
    ):
        check_middle_angle_entry(entry, axes, frame)
    assert "counted from 1" in failure(check_middle_angle_entry, (3, 1), "xyz", "fixed")
    assert "row and column are swapped" in failure(check_middle_angle_entry, (0, 2), "xyz", "fixed")
    assert "not answered yet" in failure(check_middle_angle_entry, None, "xyz", "fixed")
