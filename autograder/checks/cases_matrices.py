"""Test cases that are 3x3 matrices: rotation matrices with their hard cases, matrices that are
not rotations, and rotations whose rounding puts (tr R - 1) / 2 just outside [-1, 1].

The hard cases of a rotation matrix are the angles where the syllabus' angle-axis formula
divides by sin(alpha) = 0: the identity (angle 0), rotations by pi, and angles ``NEAR`` away
from both. Built from :class:`~autograder.checks.cases.Case` and the seeded generators of
:mod:`autograder.checks.cases` (public and hidden cases as described there).
"""

from __future__ import annotations

import numpy as np

from .cases import NEAR, Case, random_rotation_matrices, random_unit_vectors
from .seeds import rng

__all__ = ["non_rotation_cases", "rotation_matrix_cases", "rounding_cases"]


# --------------------------------------------------------------------------------------------
# rotation matrices and matrices that are not rotations
# --------------------------------------------------------------------------------------------
def rotation_matrix_cases(
    topic: str,
    hidden: bool = False,
    batch: bool = False,
    n: int | None = None,
    near_singular: bool = True,
):
    """Cases ``(R,)`` with R a rotation matrix.

    Identity; rotations by pi about a coordinate axis and about a random axis (where the
    syllabus' angle-axis formula divides by 0); with ``near_singular`` rotations by angles
    ``NEAR`` away from 0 and from pi; random rotations; with ``batch`` stacks of them.
    """
    from rotations import matrix_from_axis_angle

    gen = rng(f"matrices/{topic}", hidden)
    n = (12 if hidden else 6) if n is None else n
    cases = [Case("R = I (the identity, angle 0)", (np.eye(3),), kind="singular")]
    axis = random_unit_vectors(gen, 2)
    for k, text in (
        (np.array([1.0, 0, 0]), "the x axis"),
        (np.array([0, 0, 1.0]), "the z axis"),
        (axis[0], f"the axis {np.round(axis[0], 4).tolist()}"),
    ):
        R = np.asarray(matrix_from_axis_angle(k, np.pi))
        cases.append(Case(f"R = rotation by pi (180 degrees) about {text}", (R,), kind="singular"))
    if near_singular:
        for d in NEAR[hidden]:
            for ang, text in ((d, f"a tiny angle {d:g}"), (np.pi - d, f"pi - {d:g}")):
                R = np.asarray(matrix_from_axis_angle(axis[1], ang))
                cases.append(
                    Case(
                        f"R = rotation by {text} about {np.round(axis[1], 4).tolist()}",
                        (R,),
                        kind="near",
                    )
                )
    for i, R in enumerate(random_rotation_matrices(gen, n)):
        cases.append(Case(f"R = random rotation #{i + 1}", (R,)))
    if batch:
        Rs = random_rotation_matrices(gen, 4)
        cases.append(
            Case("R = a batch of 4 rotation matrices, shape (4, 3, 3)", (Rs,), kind="batch")
        )
        if hidden:
            Rs2 = random_rotation_matrices(gen, 6).reshape(2, 3, 3, 3)
            cases.append(Case("R = a batch of shape (2, 3, 3, 3)", (Rs2,), kind="batch"))
    return cases


def non_rotation_cases(topic: str, hidden: bool = False):
    """Cases ``(R, why)`` of 3x3 matrices that are NOT rotations, with the reason in words.

    A reflection (det = -1, orthogonal), -I, a rotation scaled by 2, a sheared matrix, the zero
    matrix, a rotation with noise 1e-3 (far above the default tolerance 1e-6), a rotation with
    two columns swapped (orthogonal, det = -1).
    """
    gen = rng(f"non-rotations/{topic}", hidden)
    R = random_rotation_matrices(gen, 4)
    shear = np.eye(3)
    shear[0, 1] = 0.5
    unit_columns = np.eye(3)
    unit_columns[:, 1] = [np.sqrt(0.5), np.sqrt(0.5), 0.0]  # unit columns, not orthogonal
    swapped = R[1][:, [1, 0, 2]]
    mirrored = R[2] @ np.diag([1.0, 1.0, -1.0])
    out = [
        (mirrored, "a reflection: R diag(1, 1, -1) is orthogonal with det = -1"),
        (-np.eye(3), "-I: orthogonal but det = -1 (a point reflection)"),
        (swapped, "a rotation with two columns swapped: orthogonal, det = -1"),
        (2.0 * R[0], "a rotation scaled by 2: R^T R = 4 I"),
        (shear, "a shear: columns not orthogonal"),
        (unit_columns, "unit columns that are not orthogonal (det > 0)"),
        (np.zeros((3, 3)), "the zero matrix"),
        (R[3] + 1e-3 * gen.normal(size=(3, 3)), "a rotation plus noise of size 1e-3"),
    ]
    if hidden:
        out.append((R[0] * (1 + 1e-4), "a rotation scaled by 1 + 1e-4"))
    return out


# --------------------------------------------------------------------------------------------
# rotation matrices whose rounding pushes (tr R - 1) / 2 outside [-1, 1]
# --------------------------------------------------------------------------------------------
def _first_rounded(gen, build, outside):
    """The first matrix ``build(gen)`` whose c = (tr R - 1) / 2 satisfies ``outside(c)``."""
    for _ in range(1000):
        R = build(gen)
        if outside((np.trace(R) - 1.0) / 2.0):
            return R
    raise RuntimeError("no rounded matrix found")  # pragma: no cover - about 1 in 3 qualify


def rounding_cases(topic: str, hidden: bool = False):
    """Cases ``(R,)`` of rotations where rounding puts c = (tr R - 1)/2 just outside [-1, 1].

    ``R(k, a) R(k, -a)``: the identity up to rounding, with c = 1 + 2.2e-16 (so ``arccos(c)``
    is NaN); and a rotation by exactly pi about a random axis with c = -1 - 2.2e-16. Both are
    rotation matrices to 1e-15: a robust extraction clips c, or better uses atan2.
    """
    from rotations import matrix_from_axis_angle

    gen = rng(f"rounding/{topic}", hidden)

    def undone(g):
        k = random_unit_vectors(g, 1)[0]
        a = float(g.uniform(0.5, 3.0))
        return np.asarray(matrix_from_axis_angle(k, a)) @ np.asarray(matrix_from_axis_angle(k, -a))

    def half_turn(g):
        return np.asarray(matrix_from_axis_angle(random_unit_vectors(g, 1)[0], np.pi))

    out = [
        Case(
            "R = R(k, a) R(k, -a), the identity up to rounding: (tr R - 1)/2 is slightly ABOVE 1",
            (_first_rounded(gen, undone, lambda c: c > 1.0),),
            kind="singular",
        ),
        Case(
            "R = rotation by pi about a random axis, rounded: (tr R - 1)/2 is slightly BELOW -1",
            (_first_rounded(gen, half_turn, lambda c: c < -1.0),),
            kind="singular",
        ),
    ]
    return out
