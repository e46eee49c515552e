"""Deterministic test cases for the checks: seeded random inputs plus the hard cases.

Every check calls the student's function on a list of :class:`Case` objects. This module holds
the record, the seeded samplers and the cases of angles, Euler angles, axis-angle pairs and
quaternions; the cases that are 3x3 matrices (rotations, matrices that are not rotations,
rotations rounded out of the arccos domain) are :mod:`autograder.checks.cases_matrices`. Both
modules give three kinds of case:

* **random cases** drawn from a ``numpy.random.Generator`` whose seed is derived (SHA-256) from a
  seed text and the topic name, so the same check always sees the same inputs;
* **hard cases** written out by hand: angles 0, pi/2, pi, -pi; rotations by pi and by tiny
  angles, where the syllabus' formulas divide by sin(alpha) = 0; gimbal lock (middle Euler angle
  +-pi/2 for Tait-Bryan sequences, 0 or pi for proper Euler sequences) and its neighbourhood;
* **batches** (one leading dimension and two, and a plain Python list) where a task asks for a
  vectorised function.

Public and hidden cases
-----------------------
``hidden=False`` (visible test cells) draws from the public seed; ``hidden=True`` (hidden test
cells) from the instructor's private one (:mod:`autograder.checks.seeds`), and adds harder cases
(more random draws, larger angles, points closer to the singularities, two-dimensional batches).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .seeds import rng

__all__ = [
    "Case",
    "NEAR",
    "angle_cases",
    "angle_pair_cases",
    "axis_angle_cases",
    "euler_angle_cases",
    "quaternion_cases",
    "random_rotation_matrices",
    "random_unit_vectors",
]

#: Distances from a singularity used for the "near" hard cases (visible, hidden).
NEAR = {False: (1e-8,), True: (1e-6, 1e-8, 1e-10)}


@dataclass(frozen=True)
class Case:
    """One call of the student's function: ``func(*args, **kwargs)``.

    ``label`` says in words what the input is (shown in failure messages); ``kind`` is one of
    ``"random"``, ``"special"``, ``"singular"`` (exactly at a singularity), ``"near"`` (close
    to one, where precision is lost by acos/asin) or ``"batch"``.
    """

    label: str
    args: tuple
    kwargs: dict = field(default_factory=dict)
    kind: str = "random"

    @property
    def is_batch(self) -> bool:
        return self.kind == "batch"


def _fmt(x: float) -> str:
    """An angle in words: multiples of pi by name, else the number (and its degrees)."""
    for num, text in (
        (0.0, "0"),
        (np.pi, "pi"),
        (np.pi / 2, "pi/2"),
        (2 * np.pi, "2 pi"),
        (np.pi / 4, "pi/4"),
        (np.pi / 3, "pi/3"),
        (np.pi / 6, "pi/6"),
    ):
        if x == num:
            return text
        if x == -num:
            return "-" + text
    return f"{x:.17g}" if abs(x) < 1e-3 else f"{x:.6g} ({np.degrees(x):.4g} degrees)"


def random_unit_vectors(gen: np.random.Generator, n: int) -> np.ndarray:
    """``n`` unit vectors uniform on the sphere (normalised Gaussian draws), shape (n, 3)."""
    v = gen.normal(size=(n, 3))
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def random_rotation_matrices(gen: np.random.Generator, n: int) -> np.ndarray:
    """``n`` rotation matrices uniform on SO(3) (normalised Gaussian quaternions), (n, 3, 3)."""
    from rotations import matrix_from_quaternion

    q = gen.normal(size=(n, 4))
    q /= np.linalg.norm(q, axis=-1, keepdims=True)
    return np.asarray(matrix_from_quaternion(q))


# --------------------------------------------------------------------------------------------
# angles (elementary rotations)
# --------------------------------------------------------------------------------------------
def angle_cases(topic: str, hidden: bool = False, batch: bool = False, n: int | None = None):
    """Cases ``(theta,)`` for functions of one angle (rot_x, rot_y, rot_z).

    Special angles 0, +-pi/2, pi, -pi, 2 pi, pi/6; ``n`` random angles in (-pi, pi] (hidden
    cases add angles up to +-20 rad); with ``batch`` an array of shape (5,), a plain list and
    (hidden) an array of shape (2, 3).
    """
    gen = rng(f"angles/{topic}", hidden)
    n = (12 if hidden else 6) if n is None else n
    cases = [
        Case(f"theta = {_fmt(t)}", (t,), kind="special")
        for t in (0.0, np.pi / 2, -np.pi / 2, np.pi, -np.pi, np.pi / 6, 2 * np.pi)
    ]
    thetas = gen.uniform(-np.pi, np.pi, n)
    if hidden:
        thetas = np.concatenate([thetas, gen.uniform(-20, 20, 3), [1e-9, -3e-7]])
    cases += [Case(f"theta = {_fmt(float(t))}", (float(t),)) for t in thetas]
    if batch:
        b = gen.uniform(-np.pi, np.pi, 5)
        cases.append(
            Case(
                f"theta = np.array({np.round(b, 3).tolist()}) (a batch of shape (5,))",
                (b,),
                kind="batch",
            )
        )
        cases.append(
            Case("theta = [0.0, 0.5, -1.0] (a plain list)", ([0.0, 0.5, -1.0],), kind="batch")
        )
        if hidden:
            b2 = gen.uniform(-np.pi, np.pi, (2, 3))
            cases.append(
                Case(
                    "theta = an array of shape (2, 3) (a two-dimensional batch)",
                    (b2,),
                    kind="batch",
                )
            )
    return cases


def angle_pair_cases(topic: str, hidden: bool = False, batch: bool = False, n: int | None = None):
    """Cases ``(a, b)`` for functions of two angles (a composition of two rotations).

    Special pairs (0, 0), (pi/2, pi/2), (pi, -pi/2), (pi/2, pi/6); ``n`` random pairs in
    (-pi, pi]^2; with ``batch`` two arrays of shape (4,) and (hidden) (2, 3).
    """
    gen = rng(f"angle-pairs/{topic}", hidden)
    n = (12 if hidden else 6) if n is None else n
    special = [(0.0, 0.0), (np.pi / 2, np.pi / 2), (np.pi, -np.pi / 2), (np.pi / 2, np.pi / 6)]
    cases = [Case(f"a = {_fmt(a)}, b = {_fmt(b)}", (a, b), kind="special") for a, b in special]
    ab = gen.uniform(-np.pi, np.pi, (n, 2))
    if hidden:
        ab = np.concatenate([ab, gen.uniform(-20, 20, (3, 2))])
    cases += [
        Case(f"a = {_fmt(float(a))}, b = {_fmt(float(b))}", (float(a), float(b))) for a, b in ab
    ]
    if batch:
        a, b = gen.uniform(-np.pi, np.pi, (2, 4))
        cases.append(Case("a, b = two arrays of shape (4,) (a batch)", (a, b), kind="batch"))
        if hidden:
            a, b = gen.uniform(-np.pi, np.pi, (2, 2, 3))
            cases.append(Case("a, b = two arrays of shape (2, 3)", (a, b), kind="batch"))
    return cases


# --------------------------------------------------------------------------------------------
# Euler angles, axis-angle, quaternions
# --------------------------------------------------------------------------------------------
def _is_proper(axes: str) -> bool:
    return axes[0] == axes[2]


def euler_angle_cases(
    axes: str, frame: str, hidden: bool = False, batch: bool = False, n: int | None = None
):
    """Cases ``(angles,)`` with angles (3,) for the sequence ``axes``.

    Random angles in the extraction ranges (first and third in (-pi, pi], middle in
    [-pi/2, pi/2] for Tait-Bryan, [0, pi] for proper Euler); gimbal lock exactly (middle angle
    +-pi/2, resp. 0 and pi) and ``NEAR`` away from it; with ``batch`` a (4, 3) stack.
    """
    axes = axes.lower()
    gen = rng(f"euler/{axes}/{frame}", hidden)
    n = (12 if hidden else 6) if n is None else n
    proper = _is_proper(axes)
    lock = (0.0, np.pi) if proper else (np.pi / 2, -np.pi / 2)
    lock_text = ("0", "pi") if proper else ("pi/2", "-pi/2")
    cases = []
    a1, a3 = gen.uniform(-np.pi, np.pi, 2)
    for m, text in zip(lock, lock_text, strict=True):
        cases.append(
            Case(
                f"angles = [{a1:.6g}, {text}, {a3:.6g}] (gimbal lock: middle angle {text})",
                (np.array([a1, m, a3]),),
                kind="singular",
            )
        )
    for d in NEAR[hidden]:
        m = lock[0] + d if proper else lock[0] - d
        cases.append(
            Case(
                f"angles = [{a3:.6g}, {lock_text[0]} {'+' if proper else '-'} {d:g}, "
                f"{a1:.6g}] (near gimbal lock)",
                (np.array([a3, m, a1]),),
                kind="near",
            )
        )
    lo, hi = (0.0, np.pi) if proper else (-np.pi / 2, np.pi / 2)
    ang = np.column_stack(
        [gen.uniform(-np.pi, np.pi, n), gen.uniform(lo, hi, n), gen.uniform(-np.pi, np.pi, n)]
    )
    mid = (lo + hi) / 2 + 0.3
    cases.append(
        Case(
            f"angles = [pi, {mid:.6g}, -pi/2] (first angle at the end of its range)",
            (np.array([np.pi, mid, -np.pi / 2]),),
            kind="special",
        )
    )
    cases += [Case(f"angles = {np.round(a, 6).tolist()}", (a,)) for a in ang]
    if batch:
        b = np.column_stack(
            [gen.uniform(-np.pi, np.pi, 4), gen.uniform(lo, hi, 4), gen.uniform(-np.pi, np.pi, 4)]
        )
        cases.append(Case("angles = a batch of shape (4, 3)", (b,), kind="batch"))
        if hidden:
            cases.append(
                Case("angles = a batch of shape (2, 2, 3)", (b.reshape(2, 2, 3),), kind="batch")
            )
    return cases


def axis_angle_cases(topic: str, hidden: bool = False, batch: bool = False, n: int | None = None):
    """Cases ``(axis, angle)``: unit axes, angles 0, pi, near 0 and near pi, random in (0, pi)."""
    gen = rng(f"axis-angle/{topic}", hidden)
    n = (12 if hidden else 6) if n is None else n
    k = random_unit_vectors(gen, n + 4)
    cases = [
        Case("axis = [0, 0, 1], angle = 0", (np.array([0.0, 0, 1]), 0.0), kind="singular"),
        Case("axis = [1, 0, 0], angle = pi", (np.array([1.0, 0, 0]), np.pi), kind="singular"),
        Case(f"axis = {np.round(k[0], 4).tolist()}, angle = pi", (k[0], np.pi), kind="singular"),
    ]
    for d in NEAR[hidden]:
        cases.append(
            Case(f"axis = {np.round(k[1], 4).tolist()}, angle = {d:g}", (k[1], d), kind="near")
        )
        cases.append(
            Case(
                f"axis = {np.round(k[2], 4).tolist()}, angle = pi - {d:g}",
                (k[2], np.pi - d),
                kind="near",
            )
        )
    for i in range(n):
        t = float(gen.uniform(0, np.pi))
        cases.append(
            Case(f"axis = {np.round(k[4 + i], 4).tolist()}, angle = {_fmt(t)}", (k[4 + i], t))
        )
    if batch:
        kb = random_unit_vectors(gen, 4)
        tb = gen.uniform(0, np.pi, 4)
        cases.append(
            Case("axis = a batch of shape (4, 3), angle = shape (4,)", (kb, tb), kind="batch")
        )
    return cases


def quaternion_cases(topic: str, hidden: bool = False, batch: bool = False, n: int | None = None):
    """Cases ``(q,)`` with unit quaternions (x, y, z, w), w last.

    Identity, w = 0 (rotations by pi), w < 0, w within ``NEAR`` of 0 (angles near pi) and of 1
    (tiny angles, where 2 acos(w) loses half the digits), random; batches.
    """
    gen = rng(f"quaternions/{topic}", hidden)
    n = (12 if hidden else 6) if n is None else n
    v = random_unit_vectors(gen, 3)
    cases = [
        Case("q = [0, 0, 0, 1] (the identity)", (np.array([0.0, 0, 0, 1]),), kind="singular"),
        Case(
            "q = [1, 0, 0, 0] (rotation by pi about x)",
            (np.array([1.0, 0, 0, 0]),),
            kind="singular",
        ),
        Case(
            f"q = [{', '.join(f'{c:.4g}' for c in v[0])}, 0] (rotation by pi)",
            (np.append(v[0], 0.0),),
            kind="singular",
        ),
    ]
    for d in NEAR[hidden]:
        q = np.append(v[1] * np.cos(d), np.sin(d))
        cases.append(
            Case(f"q = {np.round(q, 4).tolist()} (w = sin({d:g}), almost pi)", (q,), kind="near")
        )
        q = np.append(v[2] * np.sin(d / 2), np.cos(d / 2))
        cases.append(
            Case(
                f"q = [{', '.join(f'{c:.4g}' for c in q[:3])}, cos({d / 2:g})] "
                f"(a tiny angle {d:g})",
                (q,),
                kind="near",
            )
        )
    q = gen.normal(size=(n, 4))
    q /= np.linalg.norm(q, axis=-1, keepdims=True)
    cases += [
        Case(f"q = {np.round(qi, 6).tolist()}" + (" (w < 0)" if qi[3] < 0 else ""), (qi,))
        for qi in q
    ]
    if batch:
        qb = gen.normal(size=(4, 4))
        qb /= np.linalg.norm(qb, axis=-1, keepdims=True)
        cases.append(Case("q = a batch of shape (4, 4)", (qb,), kind="batch"))
        if hidden:
            cases.append(
                Case("q = a batch of shape (2, 2, 4)", (qb.reshape(2, 2, 4),), kind="batch")
            )
    return cases
