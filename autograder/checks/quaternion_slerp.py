r"""Checks for spherical linear interpolation of unit quaternions q = (x, y, z, w): slerp the
short way (compared as rotations, up to sign), and lecture 06's question on the long way round.
"""

from __future__ import annotations

import numpy as np

import rotations as _ref

from . import cases as _cases
from . import diagnose, short_answers
from ._core import learner_facing, run_check
from .answers import judge_number
from .quaternion import _judge_rotation_quaternion

__all__ = [
    "check_long_way_angle",
    "check_slerp",
]


def _slerp_cases(hidden, batch):
    gen = _cases.rng("slerp", hidden)
    n = 10 if hidden else 5
    q = gen.normal(size=(2 * n + 4, 4))
    q /= np.linalg.norm(q, axis=-1, keepdims=True)
    C = _cases.Case
    out = []
    for i in range(n):
        q0, q1 = q[2 * i], q[2 * i + 1]
        t = float(gen.uniform(0.05, 0.95))
        long = " (q0 . q1 < 0: the short way is to -q1)" if q0 @ q1 < 0 else ""
        out.append(
            C(
                f"q0 = {np.round(q0, 4).tolist()}, q1 = {np.round(q1, 4).tolist()}, "
                f"t = {t:.4g}{long}",
                (q0, q1, t),
            )
        )
    q0 = q[-1]
    out.append(C("q0 = q1 (t = 0.3)", (q0, q0.copy(), 0.3), kind="singular"))
    close = q0 + 1e-9 * gen.normal(size=4)
    out.append(
        C("q1 within 1e-9 of q0 (t = 0.5)", (q0, close / np.linalg.norm(close), 0.5), kind="near")
    )
    out.append(C("t = 0", (q[0], q[1], 0.0), kind="special"))
    out.append(C("t = 1", (q[0], q[1], 1.0), kind="special"))
    if q[2] @ q[3] > 0:
        out.append(C("q1 -> -q1 (q0 . q1 < 0), t = 0.5", (q[2], -q[3], 0.5), kind="special"))
    out.append(
        C("q1 = -q0 (the same rotation, opposite signs), t = 0.4", (q0, -q0, 0.4), kind="singular")
    )
    far = q[4] + 1e-9 * gen.normal(size=4)
    out.append(
        C(
            "q1 within 1e-9 of -q0 (nearly the same rotation, opposite signs), t = 0.7",
            (q[4], -far / np.linalg.norm(far), 0.7),
            kind="near",
        )
    )
    if batch:
        out.append(
            C(
                "q0 (4, 4), q1 (4, 4), t (4,)",
                (q[-5:-1], q[-4:], np.linspace(0, 1, 4)),
                kind="batch",
            )
        )
    return out


@learner_facing
def check_slerp(student_fn, hidden: bool = False, batch: bool = False) -> None:
    """Check ``student_fn(q0, q1, t)``: slerp the short way, compared as rotations (up to sign).

    slerp(q0, q1; t) = sin((1-t) W)/sin W q0 + sin(t W)/sin W q1 with cos W = |q0 . q1|
    (q1 replaced by -q1 when q0 . q1 < 0). Diagnoses: the long way round, a non-unit result
    (linear interpolation without renormalising), nlerp (normalised but not constant speed),
    NaN when q0 = +-q1 (sin W = 0).
    """
    ref = _ref.slerp

    def judge(case, value, expected):
        q0, q1, t = case.args
        return _judge_rotation_quaternion(
            case,
            value,
            expected,
            [
                (
                    "you interpolated the LONG way round: when q0 . q1 < 0, replace q1 by -q1 (the "
                    "same orientation) so that the path turns by at most 180 degrees.",
                    lambda: _long_slerp(q0, q1, t),
                ),
                (
                    "t runs the wrong way: slerp(q0, q1, 0) must be q0 and slerp(q0, q1, 1) q1.",
                    lambda: ref(q0, q1, 1 - np.asarray(t)),
                ),
                (
                    "you interpolated linearly, (1 - t) q0 + t q1, without renormalising: the "
                    "result is not a unit quaternion (it cuts the chord of the sphere). slerp "
                    "follows the arc: sin((1-t) W)/sin W q0 + sin(t W)/sin W q1 with cos W = q0 . "
                    "q1.",
                    lambda: _lerp(q0, q1, t, normalise=False),
                ),
                (
                    "you normalised the linear interpolation (nlerp): the right rotations at t = "
                    "0 and 1 and on the way, but not at constant angular speed. slerp follows the "
                    "arc at constant speed: sin((1-t) W)/sin W q0 + sin(t W)/sin W q1, cos W = q0 "
                    ". q1.",
                    lambda: _lerp(q0, q1, t, normalise=True),
                ),
            ],
        )

    run_check(
        "slerp",
        student_fn,
        _slerp_cases(hidden, batch),
        ref,
        judge,
        singular=diagnose.SINGULAR_SLERP,
    )


def _lerp(q0, q1, t, normalise):
    """The mistakes, not the reference: (1 - t) q0 + t q1 the short way, maybe normalised."""
    q0, q1, t = np.asarray(q0, float), np.asarray(q1, float), np.asarray(t, float)
    q1 = np.where((np.sum(q0 * q1, axis=-1) < 0)[..., None], -q1, q1)
    q = (1 - t)[..., None] * q0 + t[..., None] * q1
    return q / np.linalg.norm(q, axis=-1, keepdims=True) if normalise else q


def _long_slerp(q0, q1, t):
    """The mistake, not the reference: slerp along the arc to q1 even when q0 . q1 < 0."""
    q0, q1, t = np.asarray(q0, float), np.asarray(q1, float), np.asarray(t, float)
    d = np.clip(np.sum(q0 * q1, axis=-1), -1, 1)
    om = np.arccos(d)
    s = np.sin(om)
    return (np.sin((1 - t) * om) / s)[..., None] * q0 + (np.sin(t * om) / s)[..., None] * q1


# ----------------------------------------------------------------------------------------------
# short answers: the "check yourself" question of lecture 06 (course/06-quaternions.ipynb)
# ----------------------------------------------------------------------------------------------
@learner_facing
def check_long_way_angle(answer, hidden: bool = False) -> None:
    """The turn (degrees) of slerp from q0 to q1 = -0.6 q0 + ... WITHOUT flipping q1.

    With q0 . q1 = cos(Omega) = -0.6 the arc on S^3 has Omega = arccos(-0.6) = 126.87 deg and
    the frames turn by 2 Omega = 253.74 deg, the long way; flipping q1 gives 360 - 253.74.
    """
    omega = np.degrees(np.arccos(-0.6))
    judge_number(
        answer,
        2 * omega,
        "my_turn",
        unit=" degrees",
        wrong=short_answers.wrong(
            (
                "that is the turn the SHORT way (slerp to -q1); the question asks for the arc to "
                "q1 itself, q0 . q1 = -0.6 < 0.",
                360 - 2 * omega,
            ),
            (
                "that is the angle Omega of the arc on the unit sphere S^3; the frames turn by "
                "TWICE it (a quaternion holds the half angle).",
                omega,
            ),
            ("that is in radians; the question asks for degrees.", 2 * np.arccos(-0.6)),
            (
                "that is the arc Omega on S^3, in radians: the question asks for the turn of the "
                "frames, TWICE the arc, in degrees.",
                np.arccos(-0.6),
            ),
            (
                "arccos(+0.6) is the arc to -q1, the short way; the formula applied to q1 as it is "
                "uses q0 . q1 = -0.6, and the frames turn by TWICE the arc.",
                np.degrees(np.arccos(0.6)),
            ),
        ),
    )
