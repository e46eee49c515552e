"""Unit tests of the homogeneous-transform checks and of the notes' worked example answers.

Each check: the reference (and a plain textbook solution) passes, visible and hidden; every
diagnosed mistake is named; an untouched stub fails with the not-implemented message.
"""

import numpy as np
import pytest

import rotations
from autograder.checks import (
    check_chain,
    check_homogeneous,
    check_integrity,
    check_invert_transform,
    check_notes_mistake,
    check_transform_points,
    check_worked_example,
    check_worked_example_angles,
)
from autograder.checks.homogeneous import NOTES_B_H_G, W_H_B, W_H_G


def failure(check, *args, **kwargs) -> str:
    with pytest.raises(AssertionError) as info:
        check(*args, **kwargs)
    return str(info.value)


def stub(*args, **kwargs):
    raise NotImplementedError()


def H_of(R, d):
    H = np.eye(4)
    H[:3, :3], H[:3, 3] = R, d
    return H


def inverse_with(translation):
    """A wrong inverse [[R^T, translation(R, d)]]."""

    def invert(H):
        H = np.asarray(H, dtype=float)
        R, d = H[:3, :3], H[:3, 3]
        return H_of(R.T, translation(R, d))

    return invert


def textbook_inverse(H):
    H = np.asarray(H, dtype=float)
    return H_of(H[:3, :3].T, -H[:3, :3].T @ H[:3, 3])


def product(Hs):
    out = np.eye(4)
    for H in Hs:
        out = out @ H
    return out


B_H_G = rotations.invert_transform(W_H_B) @ W_H_G


@pytest.mark.parametrize("hidden", [False, True])
def test_right_answers_pass_visible_and_hidden(hidden, capsys):
    check_homogeneous(rotations.homogeneous, hidden=hidden)
    check_homogeneous(H_of, hidden=hidden)
    check_invert_transform(rotations.invert_transform, hidden=hidden)
    check_invert_transform(textbook_inverse, hidden=hidden)
    check_transform_points(rotations.transform_points, hidden=hidden)
    check_transform_points(lambda H, P: np.asarray(P) @ H[:3, :3].T + H[:3, 3], hidden=hidden)
    check_chain(product, hidden=hidden)
    check_worked_example(B_H_G, hidden=hidden)
    check_worked_example(B_H_G, uses={"invert_transform": textbook_inverse}, hidden=hidden)
    check_worked_example_angles([-90.0, 90.0, 0.0], hidden=hidden)
    check_notes_mistake((2, 3, -1), hidden=hidden)
    out = capsys.readouterr()
    assert out.err == "" and out.out.count("cases passed") == 7
    assert out.out.count(": correct") == 4


def test_stubs_fail_with_the_not_implemented_message():
    for check in (check_homogeneous, check_invert_transform, check_transform_points, check_chain):
        assert "not implemented yet" in failure(check, stub)
    for check in (check_worked_example, check_worked_example_angles, check_notes_mistake):
        assert "not answered yet" in failure(check, None)
    assert "not answered yet" in failure(
        check_worked_example, None, uses={"invert_transform": stub}
    )


def test_homogeneous_mistakes_are_named():
    def in_bottom_row(R, d):
        H = H_of(R, np.zeros(3))
        H[3, :3] = d
        return H

    assert "translation in the bottom ROW" in failure(check_homogeneous, in_bottom_row)
    assert "transpose of the right one" in failure(check_homogeneous, lambda R, d: H_of(R, d).T)
    assert "rotation block is transposed" in failure(
        check_homogeneous, lambda R, d: H_of(np.asarray(R).T, d)
    )
    assert "add the bottom row" in failure(
        check_homogeneous, lambda R, d: np.hstack([R, np.reshape(d, (3, 1))])
    )

    def zero_corner(R, d):
        H = H_of(R, d)
        H[3, 3] = 0
        return H

    assert "bottom row must be [0, 0, 0, 1]" in failure(check_homogeneous, zero_corner)


def test_inverse_mistakes_are_named():
    assert "is not [[R^T, d]]" in failure(check_invert_transform, inverse_with(lambda R, d: d))
    assert "translation is not rotated" in failure(
        check_invert_transform, inverse_with(lambda R, d: -d)
    )
    assert "with R instead of R^T" in failure(
        check_invert_transform, inverse_with(lambda R, d: -R @ d)
    )
    msg = failure(check_invert_transform, lambda H: np.asarray(H, float).T)
    assert "transposed the whole 4x4 matrix" in msg
    assert "rotation block is not inverted" in failure(
        check_invert_transform,
        lambda H: H_of(np.asarray(H)[:3, :3], -np.asarray(H)[:3, :3].T @ np.asarray(H)[:3, 3]),
    )
    assert "returned H unchanged" in failure(check_invert_transform, lambda H: H)


def test_np_linalg_inv_fails_on_exactness_and_is_flagged_by_integrity():
    def invert_transform(H):
        return np.linalg.inv(H)

    # the numbers are right to rounding, but the inverse of a pose is not exactly a pose
    assert "a general matrix inverse" in failure(check_invert_transform, invert_transform)
    flags = check_integrity(
        invert_transform, textbook_inverse, forbidden=["numpy.linalg.inv"], quiet=True
    )
    assert flags == [
        "AUTOGRADER-FLAG: invert_transform: uses numpy.linalg.inv (not allowed in this assignment)"
    ]  # ... flagged
    assert check_integrity(invert_transform, quiet=True) == []  # only where forbidden


def test_points_mistakes_are_named():
    msg = failure(check_transform_points, lambda H, P: H[:3, :3] @ P + H[:3, 3])
    assert "points as rows vs columns" in msg
    msg = failure(check_transform_points, lambda H, P: (np.asarray(P) @ H[:3, :3].T + H[:3, 3]).T)
    assert "points as columns" in msg  # (3, N) for N != 3, the transpose for N = 3
    assert "instead of R^T" in failure(
        check_transform_points, lambda H, P: np.asarray(P) @ H[:3, :3] + H[:3, 3]
    )
    assert "translation is not added" in failure(
        check_transform_points, lambda H, P: np.asarray(P) @ H[:3, :3].T
    )
    msg = failure(
        check_transform_points, lambda H, P: np.hstack([P, np.ones((len(P), 1))]) @ np.asarray(H).T
    )
    assert "homogeneous coordinates" in msg
    assert "applied the inverse transform" in failure(
        check_transform_points, lambda H, P: (np.asarray(P) - H[:3, 3]) @ H[:3, :3]
    )


def test_chain_mistakes_are_named():
    assert "reversed order" in failure(check_chain, lambda Hs: product(Hs[::-1]))

    def added(Hs):
        out = np.eye(4)
        for H in Hs:
            out[:3, :3] = out[:3, :3] @ H[:3, :3]
            out[:3, 3] += H[:3, 3]
        return out

    assert "translation is not rotated" in failure(check_chain, added)

    def elementwise(Hs):
        out = np.ones((4, 4))
        for H in Hs:
            out = out * H
        return out

    assert "element-wise" in failure(check_chain, elementwise)
    assert "only the last transform" in failure(check_chain, lambda Hs: Hs[-1])


def test_worked_example_mistakes_are_named_and_the_answer_never_shown():
    msg = failure(check_worked_example, NOTES_B_H_G)
    assert "printed in the notes, which contains a mistake" in msg
    assert "Expected" not in msg and "-1." not in msg.split("Problem")[0].split("answer:")[0]
    assert "order matters" in failure(
        check_worked_example, W_H_G @ rotations.invert_transform(W_H_B)
    )
    assert "^G H_B" in failure(check_worked_example, rotations.invert_transform(W_H_G) @ W_H_B)
    assert "did not invert W_H_B" in failure(check_worked_example, W_H_B @ W_H_G)
    assert "[[R^T, d]]" in failure(
        check_worked_example, inverse_with(lambda R, d: d)(W_H_B) @ W_H_G
    )
    assert "translation not rotated" in failure(
        check_worked_example, inverse_with(lambda R, d: -d)(W_H_B) @ W_H_G
    )
    assert "shape" in failure(check_worked_example, B_H_G[:3])


def test_worked_example_error_carried_forward(capsys):
    wrong = inverse_with(lambda R, d: -d)
    check_worked_example(wrong(W_H_B) @ W_H_G, uses={"invert_transform": wrong})
    assert (
        "B_H_G is right for your invert_transform; invert_transform is wrong: fix task 3 first"
    ) in capsys.readouterr().out
    # no credit when the earlier function is right, or returns the same matrix for every input
    assert "wrong" in failure(
        check_worked_example, wrong(W_H_B) @ W_H_G, uses={"invert_transform": textbook_inverse}
    )
    constant = H_of(np.eye(3), [1.0, 2.0, 3.0])
    assert "wrong" in failure(
        check_worked_example, constant @ W_H_G, uses={"invert_transform": lambda H: constant}
    )
    assert "wrong" in failure(
        check_worked_example,
        np.zeros((4, 4)),
        uses={"invert_transform": lambda H: np.zeros((4, 4))},
    )


def test_worked_example_angles_mistakes_are_named():
    assert "in radians" in failure(check_worked_example_angles, np.radians([-90, 90, 0]))
    msg = failure(check_worked_example_angles, [90.0, -90.0, 180.0])
    assert "other branch" in msg
    zyz = rotations.euler_from_matrix(B_H_G[:3, :3], "zyz", "moving", degrees=True)
    assert "Z-Y-Z angles: the notes write" in failure(check_worked_example_angles, zyz)
    inverse = rotations.euler_from_matrix(B_H_G[:3, :3].T, "zxz", "moving", degrees=True)
    assert "inverse rotation" in failure(check_worked_example_angles, inverse)
    for wrong in ([-90.0, 90.0, 0.0001], (1, 2, 3)):
        assert (
            "-90" not in failure(check_worked_example_angles, wrong).split("answer:")[-1]
            or wrong[0] == -90.0
        )


def test_notes_mistake_diagnoses_and_never_tells_the_entry():
    assert "counted from 1" in failure(check_notes_mistake, (3, 4, -1))
    assert "the one the notes print" in failure(check_notes_mistake, (2, 3, 0))
    msg = failure(check_notes_mistake, (0, 3, 8))
    assert "not the wrong one" in msg and "(2, 3" not in msg and "[2" not in msg
    assert "expected a number array of shape (3,)" in failure(check_notes_mistake, "row 2")


def test_worked_example_never_says_where_it_differs():
    for wrong in (NOTES_B_H_G, B_H_G + np.diag([0, 0, 0, 0]) + np.eye(4)[2:3].T @ np.eye(4)[3:]):
        msg = failure(check_worked_example, wrong)
        assert "entry" not in msg and "[2, 3]" not in msg, msg


def test_an_exception_on_ordinary_input_gets_no_singular_hint():
    msg = failure(check_transform_points, lambda H, P: H[:3, :3] @ P + H[:3, 3])
    assert "singular" not in msg


def test_every_new_answer_check_reads_its_answer_once_through_the_boundary(monkeypatch):
    from autograder.checks import (
        _core,
        check_drone_attitude,
        check_gimbal_lock_combination,
        check_middle_angle_entry,
        check_singular_middle_angles,
    )

    class Recording(_core.LocalBoundary):
        def __init__(self):
            self.answers, self.calls = [], 0

        def answer(self, value, name):
            self.answers.append(name)
            return value

        def call(self, func, args, kwargs):
            self.calls += 1
            return super().call(func, args, kwargs)

    cases = [
        (check_singular_middle_angles, ([0.0, np.pi], "zyz"), {}, 0),
        (check_drone_attitude, ([1.0, 2.0, 3.0],), {}, 0),
        (check_worked_example, (B_H_G,), {"uses": {"invert_transform": textbook_inverse}}, 2),
        (check_worked_example_angles, ([-90, 90, 0],), {}, 0),
        (check_notes_mistake, ((2, 3, -1),), {}, 0),
        (check_gimbal_lock_combination, ("b", "zxz", "moving", np.pi), {}, 0),
        (check_middle_angle_entry, ((2, 0), "xyz", "fixed"), {}, 0),
    ]
    for check, args, kwargs, calls in cases:
        for answer in (args[0], None):  # right and unanswered: the same requests
            boundary = Recording()
            monkeypatch.setattr(_core, "BOUNDARY", boundary)
            try:
                check(answer, *args[1:], **kwargs)
            except AssertionError:
                pass
            assert len(boundary.answers) == 1 and boundary.calls == calls, check.__name__
