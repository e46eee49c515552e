"""Every task judged fairly: wrong work loses its points, right work keeps them, and each
diagnosis is shown only when the check has evidence for it.

The mistakes are written as a learner writes them (in the style of assignment_mistakes.py);
each test states what the check must say about it.
"""

import numpy as np
import pytest
import sympy as sp

import rotations
from autograder.checks import (
    check_euler_from_matrix,
    check_euler_solutions,
    check_slerp,
    check_symbolic_matrix,
)
from autograder.checks.euler import exact_lock
from rotations import symbolic as reference


def failure(check, *args, **kwargs) -> str:
    with pytest.raises(AssertionError) as info:
        check(*args, **kwargs)
    return str(info.value)


# ------------------------------------------------------------ gimbal lock, built exactly
def fixed_xyz_no_lock_branch(R):
    """01 task 3 with atan2 everywhere and no gimbal-lock branch."""
    R = np.asarray(R, dtype=float)
    beta = np.arctan2(-R[2, 0], np.hypot(R[0, 0], R[1, 0]))
    return np.array([np.arctan2(R[2, 1], R[2, 2]), beta, np.arctan2(R[1, 0], R[0, 0])])


def xyz_moving_no_lock_branch(R):
    """03 task 3 (R = R_x(a) R_y(b) R_z(c)) with no gimbal-lock branch."""
    R = np.asarray(R, dtype=float)
    beta = np.arctan2(R[0, 2], np.hypot(R[0, 0], R[0, 1]))
    return np.array([np.arctan2(-R[1, 2], R[2, 2]), beta, np.arctan2(-R[0, 1], R[0, 0])])


def zxz_lock_branch_at_zero_only(R):
    """03 task 2 (b): a gimbal-lock branch for beta = 0, none for beta = pi."""
    R = np.asarray(R, dtype=float)
    beta = np.arctan2(np.hypot(R[0, 2], R[1, 2]), R[2, 2])
    if abs(R[2, 2] - 1.0) < 1e-12:
        return np.array([np.arctan2(R[1, 0], R[0, 0]), 0.0, 0.0])
    return np.array([np.arctan2(R[0, 2], -R[1, 2]), beta, np.arctan2(R[2, 0], R[2, 1])])


def zyz_solutions_no_lock_branch(R):
    """02 task 2: both branches, no gimbal-lock branch."""
    R = np.asarray(R, dtype=float)
    beta = np.arctan2(np.hypot(R[0, 2], R[1, 2]), R[2, 2])
    first = np.array([np.arctan2(R[1, 2], R[0, 2]), beta, np.arctan2(R[2, 1], -R[2, 0])])
    second = first + np.array([np.pi, 0.0, np.pi])
    second[1] = -beta
    second = np.where(second > np.pi, second - 2 * np.pi, second)
    return np.stack([first, second])


@pytest.mark.parametrize("hidden", [False, True])
@pytest.mark.parametrize(
    "student, axes, frame",
    [
        (fixed_xyz_no_lock_branch, "xyz", "fixed"),
        (xyz_moving_no_lock_branch, "xyz", "moving"),
        (zxz_lock_branch_at_zero_only, "zxz", "moving"),
    ],
)
def test_an_extraction_without_its_gimbal_lock_branch_fails(student, axes, frame, hidden):
    msg = failure(check_euler_from_matrix, student, axes, frame, hidden=hidden)
    assert "built exactly" in msg and "gimbal lock" in msg
    assert (
        "Diagnosis: your function is right for ordinary inputs and fails at the singular" in msg
    ) or "And exactly at the lock: at gimbal lock" in msg


@pytest.mark.parametrize("hidden", [False, True])
def test_both_solutions_without_a_lock_branch_fail(hidden):
    msg = failure(
        check_euler_solutions, zyz_solutions_no_lock_branch, "zyz", "moving", hidden=hidden
    )
    assert "built exactly" in msg


@pytest.mark.parametrize(
    "axes, frame", [("xyz", "fixed"), ("xyz", "moving"), ("zxz", "moving"), ("zyz", "moving")]
)
def test_exact_lock_matrices_are_rotations_with_exact_zeros_at_both_locks(axes, frame):
    from autograder.checks.euler import _euler_matrix_cases

    exact = [
        c.args[0]
        for c in _euler_matrix_cases(axes, frame, False, False)
        if "built exactly" in c.label
    ]
    assert len(exact) == 2  # both signs of the lock (+-pi/2), or both locks (0 and pi)
    middles = set()
    for R in exact:
        assert np.all(rotations.is_rotation_matrix(R, 1e-15))
        assert np.sum(R == 0.0) >= 4 and np.sum(np.abs(R) == 1.0) >= 1
        with pytest.warns(rotations.GimbalLockWarning):  # these are the lock matrices
            middles.add(round(float(rotations.euler_from_matrix(R, axes, frame)[1]), 6))
    assert len(middles) == 2
    assert np.array_equal(exact_lock(np.eye(3) + 1e-17), np.eye(3))


def test_the_reference_and_a_textbook_extraction_pass_the_exact_locks(capsys):
    def with_branch(R):
        R = np.asarray(R, dtype=float)
        cos_beta = np.hypot(R[0, 0], R[1, 0])
        beta = np.arctan2(-R[2, 0], cos_beta)
        if cos_beta < 1e-12:
            return np.array([0.0, beta, np.arctan2(-R[0, 1], R[1, 1])])
        return np.array([np.arctan2(R[2, 1], R[2, 2]), beta, np.arctan2(R[1, 0], R[0, 0])])

    check_euler_from_matrix(with_branch, "xyz", "fixed", lock_zero=0, hidden=True)
    assert "cases passed" in capsys.readouterr().out


# ----------------------------------------------- 01: the expected split at the lock is the task's
def test_at_gimbal_lock_the_expected_angles_and_hint_follow_the_tasks_gamma_0():
    """01 asks for gamma = 0 (angles[0]) at the lock: the Expected line shows that split and the
    hint says the first angle, not the reference's own choice of the third."""

    def alpha_zero(R):  # sets alpha = 0 at lock and gets gamma wrong there
        R = np.asarray(R, dtype=float)
        cos_beta = np.hypot(R[0, 0], R[1, 0])
        beta = np.arctan2(-R[2, 0], cos_beta)
        if cos_beta < 1e-12:
            return np.array([np.arctan2(R[0, 1], R[1, 1]), beta, 0.0])
        return np.array([np.arctan2(R[2, 1], R[2, 2]), beta, np.arctan2(R[1, 0], R[0, 0])])

    msg = failure(check_euler_from_matrix, alpha_zero, "xyz", "fixed", lock_zero=0)
    expected = msg.split("Expected:\n", 1)[1].splitlines()[0]
    assert expected.strip().startswith("[0.") or expected.strip().startswith("[ 0.")
    assert "set the first angle to 0 (as the task says)" in msg
    assert "set the third" not in msg


# ------------------------------------------------------------ evidence-based diagnoses only
def test_an_unrelated_value_error_at_a_singular_input_is_not_called_a_division_by_zero():
    def raises_value_error(R):
        R = np.asarray(R, dtype=float)
        if np.allclose(R, np.eye(3)):
            raise ValueError("R must not be the identity")
        return rotations.euler_from_matrix(R, "zyz", "moving")

    msg = failure(check_euler_from_matrix, raises_value_error, "zyz", "moving")
    assert "ValueError: R must not be the identity" in msg
    assert "divides by" not in msg


def test_a_math_domain_error_is_named_as_such():
    import math

    def math_acos(R):
        R = np.asarray(R, dtype=float)
        beta = math.acos(R[2, 2] * (1 + 1e-15) if R[2, 2] > 0.999 else R[2, 2])
        return rotations.euler_from_matrix(R, "zyz", "moving") if beta < 4 else None

    msg = failure(check_euler_from_matrix, math_acos, "zyz", "moving")
    assert "math domain error" in msg and "just outside its domain" in msg


def test_a_slerp_failing_at_its_singular_inputs_is_not_told_about_euler_angles():
    def slerp_divides(q0, q1, t):
        q0, q1 = np.asarray(q0, dtype=float), np.asarray(q1, dtype=float)
        if q0 @ q1 < 0:
            q1 = -q1
        omega = np.arccos(np.clip(q0 @ q1, -1, 1))
        t = np.asarray(t, dtype=float)[..., None]
        return (np.sin((1 - t) * omega) * q0 + np.sin(t * omega) * q1) / np.sin(omega)

    msg = failure(check_slerp, slerp_divides)
    assert "gimbal" not in msg and "Euler" not in msg and "syllabus" not in msg


# ---------------------------------------------------------- sympy: equal on the unit sphere
_K = sp.symbols("k_x k_y k_z", real=True)
_ALPHA = sp.Symbol("alpha", real=True)


def test_05_an_answer_that_uses_a_unit_axis_is_right():
    """R = I + sin a [k] + (1 - cos a) [k]^2: equal to k k^T (1 - cos) + cos I + sin [k] only
    where |k| = 1, which the task's k is."""
    K = reference.skew(_K)
    R_aa = sp.eye(3) + sp.sin(_ALPHA) * K + (1 - sp.cos(_ALPHA)) * K * K
    expected = reference.exp_so3(sp.symbols("k_x k_y k_z"), sp.Symbol("alpha"))
    check_symbolic_matrix(R_aa, expected, name="R_aa", unit=("k_x", "k_y", "k_z"))
    check_symbolic_matrix(R_aa, expected, name="R_aa", unit=("k_x", "k_y", "k_z"), hidden=True)
    wrong = sp.eye(3) + sp.sin(_ALPHA) * K + (1 + sp.cos(_ALPHA)) * K * K
    assert "differs" in failure(
        check_symbolic_matrix, wrong, expected, name="R_aa", unit=("k_x", "k_y", "k_z")
    )


def test_07_v_rot_from_the_double_cross_product_is_right():
    k, theta = sp.Matrix(_K), sp.Symbol("theta", real=True)
    v = sp.Matrix(sp.symbols("v_x v_y v_z", real=True))
    v_perp = -k.cross(k.cross(v))  # = v - k (k . v) when |k| = 1
    v_rot = v - v_perp + sp.cos(theta) * v_perp + sp.sin(theta) * k.cross(v)
    expected = reference.exp_so3(list(sp.symbols("k_x k_y k_z")), sp.Symbol("theta")) * sp.Matrix(
        sp.symbols("v_x v_y v_z")
    )
    check_symbolic_matrix(v_rot, expected, name="v_rot", unit=("k_x", "k_y", "k_z"))
    assert "differs" in failure(check_symbolic_matrix, v_rot, expected, name="v_rot")


# ------------------------------------------------------------------- shapes, types, intervals
def _zx(a, b):
    return rotations.rot_z(a) @ rotations.rot_x(b)


def test_00_y_B_as_a_column_is_diagnosed_as_a_shape_problem():
    from autograder.checks import check_compose_answer

    column = _zx(np.radians(90), np.radians(30))[:, 1:2]
    msg = failure(
        check_compose_answer,
        column,
        a=np.radians(90),
        b=np.radians(30),
        first="z",
        second="x",
        frame="moving",
        column=1,
        name="y_B",
    )
    assert "expected shape (3,)" in msg
    assert "Diagnosis: the values are right, but y_B is a column matrix of shape (3, 1)" in msg


def test_00_rot_x_as_a_list_is_wrong_where_the_task_says_not_a_list(capsys):
    from autograder.checks import check_rot_x

    def rot_x(t):
        c, s = np.cos(t), np.sin(t)
        return [[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]]

    msg = failure(check_rot_x, rot_x, array_only=True)
    assert "the task asks for a numpy array, not a list" in msg
    check_rot_x(rot_x)  # elsewhere a list of the right numbers is judged by its values
    assert "cases passed" in capsys.readouterr().out


def test_02_singular_angles_outside_the_interval_and_strings_are_wrong():
    from autograder.checks import check_singular_middle_angles

    msg = failure(check_singular_middle_angles, [np.pi / 2, 3 * np.pi / 2], "zxy")
    assert "(-pi, pi]" in msg and "4.71238898038469" in msg
    msg = failure(
        check_singular_middle_angles, ["-1.5707963267948966", "1.5707963267948966"], "zxy"
    )
    assert "holds strings" in msg


def test_a_number_given_as_a_string_is_wrong():
    from autograder.checks import check_log_pi_count, check_raw_axis_length

    assert "expected a number" in failure(check_log_pi_count, "2")
    assert "expected a number" in failure(check_raw_axis_length, str(np.sqrt(20.0)))


def test_a_number_as_text_gets_no_credit_and_says_what_type_is_asked():
    from autograder.checks.answers import judge_number

    for text in ("2", b"2", ["1.0", 2.0, 3.0], np.array(["2"])):
        msg = failure(
            judge_number,
            text,
            2.0 if np.ndim(text) == 0 or isinstance(text, bytes) else [1.0, 2.0, 3.0],
            "count",
            atol=0.0,
        )
        assert "holds text" in msg and "expected a number" in msg and "without quotes" in msg


def test_a_float32_number_is_named_as_such_where_float64_digits_are_asked(capsys):
    from autograder.checks.answers import judge_number

    msg = failure(judge_number, np.float32(np.pi), np.pi, "angle", atol=1e-9)
    assert "float32" in msg and "float64" in msg
    msg = failure(
        judge_number, np.arange(1, 4, dtype=np.float32) / 3, np.arange(1, 4) / 3, "v", atol=1e-12
    )
    assert "float32" in msg
    judge_number(np.float32(np.pi), np.pi, "by_hand")  # 4 digits by hand: float32 is enough
    assert "by_hand: correct" in capsys.readouterr().out
    assert "float32" not in failure(judge_number, np.float32(3.0), np.pi, "far", atol=1e-9)


def test_04_notes_mistake_is_judged_with_the_learners_own_B_H_G(capsys):
    from autograder.checks import check_notes_mistake
    from autograder.checks.homogeneous import NOTES_B_H_G, W_H_B, W_H_G

    mine = W_H_G @ rotations.invert_transform(W_H_B)  # chained in the reversed order
    row, col = np.argwhere(np.abs(mine - NOTES_B_H_G) > 1e-9)[0]
    check_notes_mistake(
        (int(row), int(col), float(mine[row, col])), uses={"B_H_G": mine}, task="task 6 (a)"
    )
    assert "B_H_G is wrong: fix task 6 (a) first" in capsys.readouterr().out
    right = rotations.invert_transform(W_H_B) @ W_H_G
    assert "wrong" in failure(
        check_notes_mistake,
        (int(row), int(col), float(mine[row, col])),
        uses={"B_H_G": right},
        task="task 6 (a)",
    )


def test_an_angle_just_outside_its_range_is_printed_with_enough_digits():
    from autograder.checks.compare import euler_range_problems

    (problem,) = euler_range_problems([0.1, np.pi / 2 + 2e-12, 0.2], "xyz")
    assert repr(np.pi / 2 + 2e-12) in problem and "1.5707963267948966" in problem


# --------------------------------------------------------------- float32 named as such
def _f32(f):
    def wrapped(*args):
        out = f(*args)
        if isinstance(out, tuple):
            return tuple(np.asarray(o, dtype=np.float32) for o in out)
        return np.asarray(out, dtype=np.float32)

    wrapped.__name__ = f.__name__
    return wrapped


@pytest.mark.parametrize(
    "check, reference_fn",
    [
        ("check_axis_angle_from_matrix", "axis_angle_from_matrix"),
        ("check_quaternion_from_matrix", "quaternion_from_matrix"),
        ("check_slerp", "slerp"),
        ("check_log_so3", "log_so3"),
        ("check_rodrigues", "rodrigues"),
        ("check_exp_so3", "exp_so3"),
    ],
)
def test_float32_is_recognised_in_every_check(check, reference_fn):
    import autograder.checks as checks

    msg = failure(getattr(checks, check), _f32(getattr(rotations, reference_fn)))
    assert "Diagnosis: your result was computed in float32" in msg
    diagnosis = msg.split("Diagnosis:")[1].split("Other failing inputs")[0]
    assert "unit vector" not in diagnosis and "arccos" not in diagnosis


# --------------------------------------------------- 05 and 07: the mistake named rightly
def test_05_the_negative_angle_and_the_frobenius_norm_are_named():
    from autograder.checks import check_rotation_angle_between

    def negative(R1, R2):  # (-k, -alpha): the same rotation, the angle negated
        return -float(rotations.axis_angle_from_matrix(np.asarray(R1).T @ R2)[1])

    def frobenius(R1, R2):
        return float(np.linalg.norm(np.asarray(R1) - np.asarray(R2)))

    for student, words in (
        (negative, "the negative of the expected one"),
        (frobenius, "Frobenius norm"),
    ):
        msg = failure(check_rotation_angle_between, student)
        assert words in msg and "precision loss" not in msg, msg


def test_07_axes_returned_as_rows_are_named_as_such():
    from autograder.checks import check_rotate_frame

    def rotate_frame(F, k, theta):  # the right columns, stacked as rows
        F = np.asarray(F, dtype=float)
        return np.stack([rotations.rodrigues(F[:, i], k, theta) for i in range(3)])

    msg = failure(check_rotate_frame, rotate_frame)
    first = msg.split("Other failing inputs")[0]
    assert "you returned the rotated axes as ROWS" in first and "rotated the ROWS" not in first


def test_the_vectorisation_hint_speaks_of_the_inputs_own_shape():
    from autograder.checks import check_matrix_from_euler

    def one_at_a_time(angles):
        t1, t2, t3 = angles
        return rotations.rot_z(t3) @ rotations.rot_y(t2) @ rotations.rot_x(t1)

    msg = failure(check_matrix_from_euler, one_at_a_time, "xyz", "fixed", batch=True)
    assert "the input has shape (4, 3) and the answer must have shape (4, 3, 3)" in msg
    assert "theta.shape" not in msg


# ------------------------------------------------------------------ the CLI's excerpt
def test_the_cli_excerpt_shows_the_expected_value_and_names_cells_by_task():
    import nbformat

    from autograder.selfcheck import cell_errors, message_lines

    message = "\n".join(
        [
            "f: 2 of 9 cases failed.",
            "Input: R = I",
            "Your function returned:",
            "    [[1, 0, 0],",
            "     [0, 1, 0],",
            "     [0, 0, 1]]",
            "Expected:",
            "    [[0, 1, 0],",
            "     [1, 0, 0],",
            "     [0, 0, 1]]",
            "Problem: wrong values.",
            "Other failing inputs:",
            "  - x",
            "  - y",
        ]
    )
    shown = message_lines(message)
    assert shown[shown.index("Expected:") + 1].strip() == "[[0, 1, 0],"
    assert "Problem: wrong values." in shown

    nb = nbformat.v4.new_notebook()
    nb.cells = [
        nbformat.v4.new_markdown_cell("## Task 2: the product, symbolically (2 points)"),
        nbformat.v4.new_code_cell("R_xyz = Rz * Ry\nraise ValueError('oops')"),
    ]
    nb.cells[1].outputs = [
        nbformat.v4.new_output("error", ename="ValueError", evalue="oops", traceback=[])
    ]
    (line,) = cell_errors(nb)
    assert (
        line.startswith(
            "Task 2: the product, symbolically (2 points), the cell that starts 'R_xyz = Rz * Ry'"
        )
        and "cell 2" not in line
    )


def test_the_cli_shows_a_passing_cells_carried_forward_message():
    from pathlib import Path

    from autograder.checks._forward import carried_message
    from autograder.grading.results import CellResult
    from autograder.selfcheck import format_report

    carried = carried_message("identify_convention", "matrix_from_euler", 1)
    cells = [
        CellResult("test-convention", 2, 2, f"identify_convention: 12 cases passed\n{carried}"),
        CellResult("test-euler", 2, 2, "matrix_from_euler: 40 cases passed"),
    ]
    report = format_report(Path("03.ipynb"), cells, 1.0)
    assert "fix task 1 first (error carried forward" in " ".join(report.split())
    assert "cases passed" not in report  # a plain pass stays one line


# ------------------------------------------------------------------ closed forms (04)
@pytest.mark.parametrize(
    "inverse", [np.linalg.inv, np.linalg.pinv, lambda H: np.linalg.solve(H, np.eye(4))]
)
def test_04_a_general_inverse_fails_on_the_closed_forms_own_merit(inverse):
    from autograder.checks import check_invert_transform

    for hidden in (False, True):
        msg = failure(check_invert_transform, inverse, hidden=hidden)
        assert "right to rounding, but not exactly" in msg
        assert "a general matrix inverse (np.linalg.inv" in msg


def test_04_the_closed_form_written_any_way_passes(capsys):
    from autograder.checks import check_invert_transform

    def with_block(H):
        H = np.asarray(H, dtype=float)
        R, d = H[:3, :3], H[:3, 3]
        return np.block([[R.T, (-R.T @ d)[:, None]], [np.zeros((1, 3)), np.ones((1, 1))]])

    def with_rows(H):
        H = np.asarray(H, dtype=float)
        out = np.eye(4)
        out[:3, :3] = np.transpose(H[:3, :3])
        out[:3, 3] = -(H[:3, 3] @ H[:3, :3])
        return out

    for student in (with_block, with_rows):
        check_invert_transform(student, hidden=True)
    assert capsys.readouterr().out.count("cases passed") == 2


def test_04_the_derived_inverse_is_checked_without_giving_it_away():
    from autograder.checks import check_block_inverse
    from rotations import symbolic as _sym

    t = sp.Symbol("theta", real=True)
    d = sp.Matrix(sp.symbols("d_x d_y d_z", real=True))
    R = _sym.rot_z(t)
    check_block_inverse(R.T, -R.T * d)
    assert "y = -d: R y + d = 0" in failure(check_block_inverse, R.T, -d)
    assert "y = -R d" in failure(check_block_inverse, R.T, -R * d)
    assert "not answered yet" in failure(check_block_inverse, None, None)
    import nbformat

    from autograder.course import REPO_ROOT

    released = nbformat.read(
        REPO_ROOT / "exercises" / "04-homogeneous-transforms" / "04-homogeneous-transforms.ipynb",
        as_version=4,
    )
    text = "\n".join(c.source for c in released.cells)
    assert "-R^T d" not in text and "R^T, -R" not in text and "-R.T" not in text


def test_04_the_arm_tip_names_its_mistakes_and_carries_a_wrong_chain_forward(capsys):
    from autograder.checks import check_arm_tip
    from autograder.checks.homogeneous_examples import _tip, arm_frames

    assert "reversed order" in failure(check_arm_tip, _tip(arm_frames()[::-1]))
    assert "tool link is missing" in failure(check_arm_tip, _tip(arm_frames()[:3]))

    def reversed_chain(transforms):
        H = np.eye(4)
        for T in transforms:
            H = np.asarray(T, dtype=float) @ H
        return H

    check_arm_tip(reversed_chain(arm_frames())[:3, 3], uses={"chain": reversed_chain})
    assert "chain is wrong: fix task 5 (a) first" in capsys.readouterr().out
    constant = lambda transforms: np.eye(4)  # noqa: E731 - earns nothing downstream
    failure(check_arm_tip, np.zeros(3), uses={"chain": constant})


# ------------------------------------------- 05: the pair back from the matrix, derived
def test_05_the_trace_and_the_skew_part_are_derived_and_their_mistakes_named(capsys):
    from autograder.checks import check_rodrigues_inverse

    k = sp.Matrix(_K)
    K = reference.skew(_K)
    R = k * k.T * (1 - sp.cos(_ALPHA)) + sp.cos(_ALPHA) * sp.eye(3) + sp.sin(_ALPHA) * K

    def vee(M):
        return sp.Matrix([M[2, 1] - M[1, 2], M[0, 2] - M[2, 0], M[1, 0] - M[0, 1]])

    # the trace left with |k|^2 in it is right: k is a unit vector
    check_rodrigues_inverse(sp.expand(R.trace()), sp.simplify(vee(R) / 2))
    assert capsys.readouterr().out.count("correct") == 2
    assert "twice too long" in failure(check_rodrigues_inverse, 1 + 2 * sp.cos(_ALPHA), vee(R))
    assert "other sign" in failure(check_rodrigues_inverse, 1 + 2 * sp.cos(_ALPHA), vee(R.T) / 2)
    assert "cos(alpha) I alone" in failure(check_rodrigues_inverse, 3 * sp.cos(_ALPHA), vee(R) / 2)


# ------------------------------------------------------- 07: a stack of frames in one call
def test_07_rotate_frame_turns_a_stack_of_frames_and_carries_a_wrong_rodrigues(capsys):
    from autograder.checks import check_rotate_frame

    def rotate_frame(F, k, theta, rodrigues=rotations.rodrigues):
        return np.swapaxes(rodrigues(np.swapaxes(np.asarray(F, float), -1, -2), k, theta), -1, -2)

    check_rotate_frame(rotate_frame, batch=True, hidden=True)

    def one_frame_only(F, k, theta):
        F = np.asarray(F, dtype=float)
        return np.column_stack([rotations.rodrigues(F[:, i], k, theta) for i in range(3)])

    assert "shape (4, 3, 3)" in failure(check_rotate_frame, one_frame_only, batch=True)
    backwards = lambda v, k, t: rotations.rodrigues(v, k, -t)  # noqa: E731
    check_rotate_frame(
        lambda F, k, t: rotate_frame(F, k, t, backwards), batch=True, uses={"rodrigues": backwards}
    )
    assert "rodrigues is wrong: fix task 1 first" in capsys.readouterr().out


# ------------------------------------------------- 01: the angles read off the product
def test_01_the_pairs_read_off_the_product_are_checked_symbolically():
    from autograder.checks import check_angle_pairs

    a, b, g = sp.symbols("alpha beta gamma", real=True)
    R = reference.rot_z(a) * reference.rot_y(b) * reference.rot_x(g)
    check_angle_pairs((R[1, 0], R[0, 0]), (R[2, 1], R[2, 2]))
    assert "the other order" in failure(check_angle_pairs, (R[0, 0], R[1, 0]), (R[2, 1], R[2, 2]))
    assert "carries gamma, not alpha" in failure(
        check_angle_pairs, (R[2, 1], R[2, 2]), (R[1, 0], R[0, 0])
    )
    import nbformat

    from autograder.course import REPO_ROOT

    released = nbformat.read(
        REPO_ROOT / "exercises" / "01-fixed-angles" / "01-fixed-angles.ipynb", as_version=4
    )
    text = "\n".join(c.source for c in released.cells)
    assert "(r_{11}, r_{21})" not in text and "r_{31} = -\\sin\\beta" not in text


def test_check_tells_the_learner_what_the_grader_flags_about_closed_forms():
    from autograder.checks.integrity import closed_form_notes

    (note,) = closed_form_notes(
        ["unsandboxed", "integrity: uses numpy.linalg.inv (not allowed in this assignment)"]
    )
    assert "numpy.linalg.inv" in note and "costs no points by itself" in note
    assert "what the closed form is for" in note
    assert (
        closed_form_notes(["integrity: imports rotations (the course's reference package)"]) == []
    )


def test_a_general_inverse_or_expm_is_named_in_the_learners_own_run(capsys):
    """Flags are free, and the learner hears of them where the closed form is asked."""
    import scipy.linalg

    from autograder.checks import check_exp_so3, check_invert_transform

    def exp_so3(w):
        w1, w2, w3 = np.asarray(w, dtype=float)
        return scipy.linalg.expm(np.array([[0.0, -w3, w2], [w3, 0.0, -w1], [-w2, w1, 0.0]]))

    def invert_transform(H):
        return np.linalg.inv(H)

    assert "not a rotation to rounding" in failure(check_exp_so3, exp_so3)
    out = capsys.readouterr().out
    assert "uses scipy.linalg.expm" in out and "costs no points by itself" in out
    assert "the closed form" in failure(check_invert_transform, invert_transform)
    assert "uses numpy.linalg.inv" in capsys.readouterr().out


# ------------------------------------- closed forms (07, 08): what each form is for, tested
@pytest.mark.parametrize(
    "assignment, student",
    [
        ("07-rodrigues", "matrix-formed"),
        ("08-exponential-coordinates", "expm"),
        ("08-exponential-coordinates", "series-summed"),
    ],
)
def test_a_closed_form_computed_another_way_fails_on_what_the_form_is_for(assignment, student):
    """The corpus' answers that compute the same numbers another way (the matrix built for
    one axis, scipy.linalg.expm, the series summed) lose the task's points with the message
    that says what the closed form is for; every other task keeps its points."""
    from tests.autograder.assignment_mistakes import FULL, MISTAKES
    from tests.autograder.notebook_inprocess import run_source

    replace, expectations = MISTAKES[assignment][student]
    results = run_source(assignment, replace)
    for gid, (passed, text) in results.items():
        words = expectations.get(gid)
        if words is None or words == FULL:
            assert passed, (student, gid, text)
        else:
            assert not passed and words in text, (student, gid, text)


@pytest.mark.parametrize(
    "assignment, flagged",
    [
        ("07-rodrigues", "matrix_from_axis_angle"),
        ("08-exponential-coordinates", "scipy.linalg.expm"),
    ],
)
def test_the_learner_hears_the_closed_form_policy_in_the_test_cell(assignment, flagged):
    from tests.autograder.assignment_mistakes import MISTAKES
    from tests.autograder.notebook_inprocess import run_source

    student = {"07-rodrigues": "matrix-formed"}.get(assignment, "expm")
    results = run_source(assignment, MISTAKES[assignment][student][0], hidden=False)
    text = results["test-rodrigues" if assignment == "07-rodrigues" else "test-exp"][1]
    assert f"your function uses {flagged}" in text and "costs no points by itself" in text


def test_04_sympy_inv_in_the_derivation_keeps_its_point_and_is_flagged_and_said():
    """The policy of the closed forms for the derivation of task 2: the blocks read off
    H.inv() are the same (the check cannot tell: full marks), sympy.Matrix.inv is flagged for
    the instructor, and the learner is told that it is not allowed and costs nothing."""
    import nbformat

    from autograder.checks.integrity import closed_form_notes, forbidden_in, static_flags
    from autograder.course import REPO_ROOT
    from tests.autograder.assignment_mistakes import _BLOCKS_FROM_H_INV
    from tests.autograder.notebook_inprocess import run_source

    results = run_source("04-homogeneous-transforms", {"symbolic": _BLOCKS_FROM_H_INV})
    assert all(passed for passed, _ in results.values())
    source = nbformat.read(
        REPO_ROOT / "solutions" / "04-homogeneous-transforms" / "04-homogeneous-transforms.ipynb",
        as_version=4,
    )
    forbidden = [f for c in source.cells for f in forbidden_in(c.source)]
    flags = static_flags([_BLOCKS_FROM_H_INV], forbidden)
    assert flags == ["integrity: uses sympy.Matrix.inv (not allowed in this assignment)"]
    (note,) = closed_form_notes(flags)
    assert "sympy.Matrix.inv" in note and "a derivation" in note
    assert "costs no points by itself" in note
    # the derivation itself, and numpy's arrays, are not flagged
    solved = next(
        c.source
        for c in source.cells
        if c.metadata.get("nbgrader", {}).get("grade_id") == "symbolic"
    )
    assert static_flags([solved], forbidden) == []
    assert static_flags(["import numpy as np\nA = np.linalg.inv(H)"], ["sympy.Matrix.inv"]) == []


def test_a_given_function_is_flagged_where_a_students_function_calls_it_only():
    """07's forbidden matrix_from_axis_angle (the notebook gives it, to test rodrigues with):
    flagged where the learner's function builds on it, not in a cell that tests with it."""
    from autograder.checks import check_integrity
    from autograder.checks.integrity import static_flags

    test_cell = "assert np.allclose(matrix_from_axis_angle(k, t) @ v, rodrigues(v, k, t))"
    assert static_flags([test_cell], ["matrix_from_axis_angle"]) == []
    built = "def rodrigues(v, k, t):\n    return v @ matrix_from_axis_angle(k, t).T\n"
    assert static_flags([built], ["matrix_from_axis_angle"]) == [
        "integrity: uses matrix_from_axis_angle (not allowed in this assignment)"
    ]

    def matrix_from_axis_angle(k, t):
        return rotations.matrix_from_axis_angle(k, t)

    def rodrigues(v, k, t):
        return np.asarray(v) @ matrix_from_axis_angle(k, t).T

    assert check_integrity(rodrigues, forbidden=["matrix_from_axis_angle"], quiet=True)[0] == (
        "AUTOGRADER-FLAG: rodrigues: uses matrix_from_axis_angle (not allowed in this assignment)"
    )
