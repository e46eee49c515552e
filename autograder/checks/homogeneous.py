r"""Checks for homogeneous transforms (lecture 04, notes section 4), against rotations.homogeneous:
building a transform, mapping points, chaining frames.

The pose of a frame {B} in a frame {A}, with ^A_B R its orientation and ^A d_B its origin::

    ^A H_B = [[^A_B R, ^A d_B], [0 0 0, 1]],      [^A p; 1] = ^A H_B [^B p; 1]
    ^A H_C = ^A H_B ^B H_C                         (chaining)

Typical mistakes diagnosed: the translation in the bottom row (points as rows where they are
columns); the product of a chain in reversed order, element-wise, or with the translations
simply added (not rotated into the outer frame); points P (N, 3), one per row, multiplied as
columns (R @ P) or by R instead of R^T, the translation not added, homogeneous coordinates
returned. The inverse is :mod:`autograder.checks.homogeneous_inverse`; the robot arm and
lecture 04's questions are :mod:`autograder.checks.homogeneous_examples`, the notes' worked
example :mod:`autograder.checks.homogeneous_worked_example`. The poses they share (the notes'
W_H_B, W_H_G and their printed B_H_G) and the cases live here.
"""

from __future__ import annotations

import numpy as np

import rotations as _ref

from . import cases as _cases
from ._core import (
    Verdict,
    judge_array,
    learner_facing,
    run_check,
    task_name,
)

__all__ = ["check_chain", "check_homogeneous", "check_transform_points"]

#: The notes' worked example (section 4): the body {B} and the goal {G} in the world {W}.
W_H_B = np.array([[0.0, -1, 0, 3], [1, 0, 0, -3], [0, 0, 1, 1], [0, 0, 0, 1]])
W_H_G = np.array([[1.0, 0, 0, 2], [0, 0, -1, 5], [0, 1, 0, 0], [0, 0, 0, 1]])
#: ^B H_G as the notes print it (one entry is wrong; see check_notes_mistake).
NOTES_B_H_G = np.array([[0.0, 0, -1, 8], [-1, 0, 0, 1], [0, 1, 0, 0], [0, 0, 0, 1]])


def _H(R, d) -> np.ndarray:
    """[[R, d], [0, 0, 0, 1]] for any R (3, 3) and d (3,), rotation or not (for mistakes)."""
    H = np.zeros((4, 4))
    H[:3, :3], H[:3, 3], H[3, 3] = R, d, 1.0
    return H


def _blocks(H):
    H = np.asarray(H, dtype=float)
    return H[:3, :3], H[:3, 3]


def _pose_cases(topic: str, hidden: bool):
    """(R, d) pairs: identity, pure rotation, pure translation, the notes' W_H_B, a half turn
    (rotation by pi), random rotations with translations in [-5, 5]. A homogeneous transform
    has no singular pose, so none is of kind "singular" (whose hints speak of division by 0)."""
    gen = _cases.rng(f"homogeneous/{topic}", hidden)
    half = np.asarray(_ref.matrix_from_axis_angle(_cases.random_unit_vectors(gen, 1)[0], np.pi))
    out = [
        ("R = I, d = 0 (the identity)", np.eye(3), np.zeros(3), "special"),
        (
            "R = R_z(90 degrees), d = [3, -3, 1] (the notes' W_H_B)",
            W_H_B[:3, :3],
            W_H_B[:3, 3],
            "special",
        ),
        ("R = I, d = [1, 2, 3] (a pure translation)", np.eye(3), np.array([1.0, 2, 3]), "special"),
        (
            "R = R_x(30 degrees), d = 0 (a pure rotation)",
            _ref.rot_x(np.pi / 6),
            np.zeros(3),
            "special",
        ),
        (
            "R = a rotation by pi (180 degrees), d = [0.5, -2, 1]",
            half,
            np.array([0.5, -2.0, 1.0]),
            "special",
        ),
    ]
    Rs = _cases.random_rotation_matrices(gen, 8 if hidden else 3)
    for i, R in enumerate(Rs):
        d = gen.uniform(-5, 5, 3)
        out.append((f"R = random rotation #{i + 1}, d = {np.round(d, 4).tolist()}", R, d, "random"))
    return out


# ---------------------------------------------------------------------------------- build H
@learner_facing
def check_homogeneous(student_fn, hidden: bool = False) -> None:
    """Check ``student_fn(R, d)`` = [[R, d], [0, 0, 0, 1]] (a (4, 4) array).

    Diagnoses: the translation in the bottom row (H transposed: d as a row), the rotation
    block transposed, a bottom row other than [0, 0, 0, 1], -d, a (3, 4) result.
    """
    task = task_name(student_fn, "homogeneous")
    cases = [
        _cases.Case(label, (R, d), kind=kind) for label, R, d, kind in _pose_cases("build", hidden)
    ]

    def judge(case, value, expected):
        R, d = case.args
        if np.shape(value) == (3, 4):
            return Verdict(
                "returned an array of shape (3, 4); expected (4, 4): add the bottom "
                "row [0, 0, 0, 1] (np.vstack, or start from np.eye(4))."
            )
        no_one = _H(R, d)
        no_one[3, 3] = 0.0
        alternatives = [
            (
                "you put the translation in the bottom ROW: d belongs in the last COLUMN, "
                "H[:3, 3] = d, because points are columns [p; 1] and H [p; 1] = [R p + d; 1]. The "
                "bottom row is [0, 0, 0, 1].",
                _H(R, np.zeros(3)) + np.vstack([np.zeros((3, 4)), np.append(d, 0.0)]),
            ),
            (
                "your H is the transpose of the right one: the rotation block is R^T and the "
                "translation sits in the bottom row. H = [[R, d], [0, 0, 0, 1]].",
                _H(R, d).T,
            ),
            (
                "the rotation block is transposed: H[:3, :3] must be R itself, not R^T.",
                _H(np.asarray(R).T, d),
            ),
            ("the bottom row must be [0, 0, 0, 1]: H[3, 3] is 1.", no_one),
            ("the translation has the wrong sign: H[:3, 3] = d.", _H(R, -np.asarray(d))),
        ]
        return judge_array(value, expected, case, alternatives, rotation=False)

    run_check(task, student_fn, cases, _ref.homogeneous, judge)


# ---------------------------------------------------------------------------- points (N, 3)
@learner_facing
def check_transform_points(student_fn, hidden: bool = False) -> None:
    """Check ``student_fn(H, P)`` = the points P (N, 3), one per ROW, mapped by H: row i of the
    result is R P[i] + d, i.e. ``P @ R.T + d`` (shape (N, 3)).

    Cases include N = 3 (where treating the rows as columns gives the right shape and wrong
    numbers) and N = 1. Diagnoses: points treated as columns (R @ P), the result transposed,
    rows multiplied by R instead of R^T, the translation not added (or subtracted), the
    inverse transform applied, homogeneous coordinates (N, 4) returned.
    """
    task = task_name(student_fn, "transform_points")
    gen = _cases.rng("homogeneous/points", hidden)
    poses = _pose_cases("points", hidden)
    cases = []
    for i, (label, R, d, kind) in enumerate(poses):
        n = (5, 3, 1, 4, 3, 2)[i % 6]
        P = gen.uniform(-3, 3, (n, 3))
        cases.append(
            _cases.Case(
                f"H with {label}; P = {n} points, shape ({n}, 3)",
                (_ref.homogeneous(R, d), P),
                kind=kind,
            )
        )

    def judge(case, value, expected):
        H, P = case.args
        R, d = _blocks(H)
        shape = np.shape(value)
        n = P.shape[0]
        if shape == (n, 4):
            return Verdict(
                f"returned an array of shape {shape}; expected ({n}, 3): you "
                "returned homogeneous coordinates [x, y, z, 1]; drop the last column "
                "(result[:, :3])."
            )
        if shape == (3, n) and n != 3:
            return Verdict(
                f"returned an array of shape {shape}; expected ({n}, 3): one point "
                "per ROW, as in P. Your result has the points as columns: transpose "
                "it, or compute P @ R.T + d directly."
            )
        alternatives = [
            (
                "points as rows vs columns: R @ P treats the COLUMNS of P as points, but each ROW "
                "of P is a point. For rows, p_i^T R^T: compute P @ R.T + d.",
                lambda: R @ P + d,
            ),
            (
                "you returned the points as columns (the transpose); return one point per row, "
                "shape (N, 3).",
                lambda: (P @ R.T + d).T,
            ),
            (
                "you multiplied the rows by R instead of R^T: for points stored as rows the "
                "formula R p + d becomes P @ R.T + d.",
                lambda: P @ R + d,
            ),
            ("the translation is not added: each point is R p + d.", lambda: P @ R.T),
            (
                "the translation is subtracted: each point is R p + d, not R p - d.",
                lambda: P @ R.T - d,
            ),
            (
                "you applied the inverse transform (from {A} to {B}): H maps coordinates in {B} "
                "to coordinates in {A}, p_A = R p_B + d.",
                lambda: (P - d) @ R,
            ),
        ]
        return judge_array(value, expected, case, alternatives, rotation=False)

    run_check(task, student_fn, cases, _ref.transform_points, judge)


# ------------------------------------------------------------------------------- the chain
@learner_facing
def check_chain(student_fn, hidden: bool = False) -> None:
    """Check ``student_fn(transforms)`` = transforms[0] @ transforms[1] @ ... (a list of
    (4, 4) arrays: ^A H_B, ^B H_C, ... -> ^A H_last).

    Cases: chains of 1 to 4 transforms (hidden: up to 6). Diagnoses: the product in reversed
    order, the element-wise product, the rotations multiplied but the translations simply
    added (not rotated into the outer frame), only the first or last transform returned.
    """
    task = task_name(student_fn, "chain")
    gen = _cases.rng("homogeneous/chain", hidden)
    lengths = (2, 3, 1, 4) if not hidden else (2, 3, 1, 4, 5, 6, 3)
    cases = []
    for n in lengths:
        Rs = _cases.random_rotation_matrices(gen, n)
        Hs = [_ref.homogeneous(R, gen.uniform(-4, 4, 3)) for R in Rs]
        cases.append(
            _cases.Case(
                f"transforms = a list of {n} random transform{'s' * (n != 1)}", (Hs,), kind="random"
            )
        )
    cases.insert(
        0,
        _cases.Case(
            "transforms = [W_H_B, W_H_G] (the notes' two transforms)",
            ([W_H_B, W_H_G],),
            kind="special",
        ),
    )

    def product(Hs):
        out = np.eye(4)
        for H in Hs:
            out = out @ np.asarray(H, dtype=float)
        return out

    def judge(case, value, expected):
        (Hs,) = case.args
        added = np.eye(4)
        added[:3, :3] = product(Hs)[:3, :3]
        added[:3, 3] = sum(np.asarray(H)[:3, 3] for H in Hs)
        elementwise = np.ones((4, 4))
        for H in Hs:
            elementwise = elementwise * H
        alternatives = [
            (
                "you multiplied in reversed order: ^A H_C = ^A H_B ^B H_C, the transform of the "
                "outer frame on the LEFT (transforms[0] @ transforms[1] @ ...).",
                product(Hs[::-1]),
            ),
            (
                "the translation is not rotated: you added the translations, but the offset of "
                "an inner frame is written in its parent's axes and must be rotated into the "
                "outer frame first: d = d_AB + R_AB d_BC. The matrix product does this.",
                added,
            ),
            (
                "you used element-wise multiplication (*) instead of the matrix product (@).",
                elementwise,
            ),
            ("you returned only the last transform of the list.", np.asarray(Hs[-1], float)),
            ("you returned only the first transform of the list.", np.asarray(Hs[0], float)),
        ]
        if len(Hs) == 1:
            alternatives = alternatives[:1]
        return judge_array(value, expected, case, alternatives, rotation=False)

    run_check(task, student_fn, cases, product, judge)
