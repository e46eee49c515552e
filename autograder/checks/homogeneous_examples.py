r"""The planar robot arm of assignment 04 (task 5 (b)) and lecture 04's check-yourself
questions, against rotations.homogeneous. The arm's tool tip is the translation of the chain of
its four transforms::

    ^0H_T = ^0H_1 ^1H_2 ^2H_3 ^3H_T

The questions ask about the notes' poses W_H_B and W_H_G, those of
:mod:`autograder.checks.homogeneous`; the notes' worked example itself (task 6) is
:mod:`autograder.checks.homogeneous_worked_example`.
"""

from __future__ import annotations

import numpy as np

import rotations as _ref

from ._core import learner_facing, student_answer
from ._forward import Earlier, earlier_function, valid_values
from .answers import judge_number
from .homogeneous import W_H_B, W_H_G

__all__ = ["check_G_origin_in_B", "check_arm_tip", "check_inverse_translation"]


# ------------------------------------------------------------- a robot arm's chain of frames
#: The planar arm of assignment 04, task 5 (b): joint angles (radians) and link lengths (m).
ARM_JOINTS = np.radians([30.0, 45.0, -60.0])
ARM_LINKS = np.array([0.5, 0.4, 0.2])


def arm_frames(joints=ARM_JOINTS, links=ARM_LINKS, tool_first=False):
    """[^0H_1, ^1H_2, ^2H_3, ^3H_T]: joint i turns about its z axis by q_i; the next joint (and
    the tool tip T) sits L_i along the x axis of frame i. ``tool_first`` (a mistake): the
    offset put before the turn of each joint."""
    q, L = np.asarray(joints, dtype=float), np.asarray(links, dtype=float)
    offsets = [np.zeros(3), [L[0], 0.0, 0.0], [L[1], 0.0, 0.0]]
    frames = [_ref.homogeneous(_ref.rot_z(qi), off) for qi, off in zip(q, offsets, strict=True)]
    frames.append(_ref.homogeneous(np.eye(3), [L[2], 0.0, 0.0]))
    if tool_first:
        frames = [
            _ref.homogeneous(_ref.rot_z(qi), [Li, 0.0, 0.0]) for qi, Li in zip(q, L, strict=True)
        ]
    return frames


def _tip(frames):
    H = np.eye(4)
    for F in frames:
        H = H @ F
    return H[:3, 3]


@learner_facing
def check_arm_tip(
    answer, uses: dict | None = None, name: str = "arm_tip", hidden: bool = False
) -> None:
    """Check ``answer`` = the tool tip of the arm :func:`arm_frames` in the base frame, the
    translation of ^0H_1 ^1H_2 ^2H_3 ^3H_T. ``uses={"chain": chain, "homogeneous":
    homogeneous}`` (tasks 5 (a) and 1): the chain called on the arm's four transforms, the
    homogeneous on their blocks; a tip right for a wrong (input-dependent) one of them passes
    (error carried forward). Diagnoses: the product in reversed order, the joint angles read as
    degrees, the tool link left out, each link's offset put before its joint's turn. The
    expected point is never printed."""
    answer = student_answer(answer, name)
    chain_fn = earlier_function(uses, "chain", "check_arm_tip")
    own = Earlier("chain", "task 5 (a)")
    if chain_fn is not None:  # every call, unconditionally, before judging
        own.call(chain_fn, "arm", [F.copy() for F in arm_frames()])
        own.call(chain_fn, "two", [W_H_B.copy(), W_H_G.copy()])
        own.call(chain_fn, "one", [W_H_G.copy()])
    build_fn = earlier_function(uses, "homogeneous", "check_arm_tip")
    built = Earlier("homogeneous", 1)
    if build_fn is not None:  # the arm's four (R, d), as the task writes them
        for i, F in enumerate(arm_frames()):
            built.call(build_fn, i, F[:3, :3].copy(), F[:3, 3].copy())
    frames = arm_frames()
    accept = ()
    if chain_fn is not None and not own.raised and valid_values(list(own.values.values()), (4, 4)):
        mine = np.asarray(own.values["arm"], dtype=float)[:3, 3]
        if np.max(np.abs(mine - _tip(frames))) > 1e-9:
            accept += ((f"{name}: correct for your chain\n{own.message(name)}", mine),)
    if (
        build_fn is not None
        and not built.raised
        and valid_values(list(built.values.values()), (4, 4))
    ):
        mine = _tip([np.asarray(v, dtype=float) for v in built.values.values()])
        if np.max(np.abs(mine - _tip(frames))) > 1e-9:
            accept += ((f"{name}: correct for your homogeneous\n{built.message(name)}", mine),)
    judge_number(
        answer,
        _tip(frames),
        name,
        atol=1e-9,
        accept=accept,
        wrong=(
            (
                "you multiplied the chain in reversed order: the base frame's transform stands on "
                "the LEFT, ^0H_T = ^0H_1 ^1H_2 ^2H_3 ^3H_T.",
                _tip(frames[::-1]),
            ),
            (
                "you read the joint angles as degrees: they are given in radians (np.radians was "
                "applied already).",
                _tip(arm_frames(np.radians(ARM_JOINTS))),
            ),
            (
                "the tool link is missing: the tip sits L3 along the x axis of the last joint's "
                "frame, one more transform ^3H_T = homogeneous(I, [L3, 0, 0]).",
                _tip(frames[:3]),
            ),
            (
                "each link's offset is put in the same transform as its own joint's turn, "
                "homogeneous(rot_z(q_i), [L_i, 0, 0]): that moves L_i along the x axis of the "
                "frame BEFORE the joint turns. Joint i+1 sits L_i along the x axis of frame i, "
                "after joint i turned: ^iH_(i+1) = homogeneous(rot_z(q_(i+1)), [L_i, 0, 0]).",
                _tip(arm_frames(tool_first=True)),
            ),
        ),
    )


# ----------------------------------------------------------------------------------------------
# lecture 04: check-yourself questions (ungraded, through autograder.checks.practice)
# ----------------------------------------------------------------------------------------------
@learner_facing
def check_G_origin_in_B(answer, hidden: bool = False) -> None:
    """Lecture 04: the origin of {G} in {B}'s coordinates, (W_H_B)^-1 (2, 5, 0) = (8, 1, -1)."""
    origin_W = W_H_G[:3, 3]
    expected = _ref.transform_points(_ref.invert_transform(W_H_B), origin_W)
    judge_number(
        answer,
        expected,
        "G_origin_in_B",
        wrong=(
            (
                "that is the notes' value: the third entry is -1, {G} lies 1 below {B} (Errata box "
                "above).",
                [8.0, 1.0, 0.0],
            ),
            (
                "those are {G}'s world coordinates; map them into {B} with B_H_W = (W_H_B)^-1.",
                origin_W,
            ),
            (
                "you mapped with W_H_B itself; world coordinates go into {B} through its inverse "
                "B_H_W = (W_H_B)^-1.",
                _ref.transform_points(W_H_B, origin_W),
            ),
            (
                "you rotated without the translation: B_p = R^T (W_p - d), subtract d first.",
                W_H_B[:3, :3].T @ origin_W,
            ),
            (
                "that is the offset d_G - d_B between the origins, still along the world's axes; "
                "{B} is turned, so write the offset along {B}'s axes: B_p = R^T (W_p - d).",
                origin_W - W_H_B[:3, 3],
            ),
        ),
    )


@learner_facing
def check_inverse_translation(answer, hidden: bool = False) -> None:
    """Lecture 04: the translation column of (W_H_B)^-1, -R^T d = (3, 3, -1)."""
    R, d = W_H_B[:3, :3], W_H_B[:3, 3]
    judge_number(
        answer,
        -R.T @ d,
        "inverse_translation",
        wrong=(
            ("-d: the offset must be written along {B}'s axes too, -R^T d.", -d),
            ("-R d: the inverse rotation is R^T, so the offset is -R^T d.", -R @ d),
            ("R^T d: the sign: B_p = R^T W_p - R^T d.", R.T @ d),
        ),
    )
