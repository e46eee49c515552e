r"""Checks for exponential coordinates of rigid motions, SE(3) (notes, section 8), against
rotations.exponential.

A twist xi = (omega, v) (angular part first, as in Modern Robotics)::

    exp([xi]) = [[exp([omega]), V v], [0, 1]],
    V = I + ((1 - cos t)/t^2) [omega] + ((t - sin t)/t^3) [omega]^2,   t = |omega|

(V = I at omega = 0: a pure translation), and log_se3 back: omega = log_so3(R), v = V^-1 d,
compared by the transform exp_se3(xi) it builds. Both build on the learner's SO(3) functions
(error carried forward from exp_so3, log_so3 and skew, as in
:mod:`autograder.checks.exponential`).
"""

from __future__ import annotations

import numpy as np

import rotations as _ref

from . import cases as _cases
from . import diagnose
from ._core import (
    Verdict,
    form_verdict,
    judge_array,
    learner_facing,
    run_check,
)
from .compare import MATRIX_ATOL, ROTATION_ATOL, matrix_error
from .exponential import _carried_message, _coefficients, _input_dependent, _own_skews, _own_values

__all__ = ["check_exp_se3", "check_log_se3"]


def _twist_cases(topic, hidden, batch):
    gen = _cases.rng(f"twists/{topic}", hidden)
    C = _cases.Case
    n = 10 if hidden else 5
    k = _cases.random_unit_vectors(gen, n + 4)
    v = gen.normal(size=(n + 6, 3))
    out = [
        C(
            f"xi = (omega = [0, 0, 0], v = {np.round(v[0], 4).tolist()}) (a pure translation)",
            (np.concatenate([np.zeros(3), v[0]]),),
            kind="singular",
        ),
        C(
            "xi = (omega = [0, 0, pi/2], v = [1, 0, 0])",
            (np.array([0.0, 0, np.pi / 2, 1.0, 0, 0]),),
            kind="special",
        ),
        C(
            f"xi = (omega = pi * {np.round(k[0], 4).tolist()}, v = "
            f"{np.round(v[1], 4).tolist()}) (|omega| = pi)",
            (np.concatenate([np.pi * k[0], v[1]]),),
            kind="singular",
        ),
        C(
            f"xi = (omega = 1e-9 * {np.round(k[1], 4).tolist()}, v = "
            f"{np.round(v[2], 4).tolist()}) (|omega| = 1e-9)",
            (np.concatenate([1e-9 * k[1], v[2]]),),
            kind="near",
        ),
    ]
    for i in range(2, n + 2):
        t = float(gen.uniform(0.1, 3.0))
        out.append(
            C(
                f"xi = (omega = {np.round(t * k[i], 4).tolist()}, v = "
                f"{np.round(v[i + 1], 4).tolist()})",
                (np.concatenate([t * k[i], v[i + 1]]),),
            )
        )
    if batch:
        out.append(
            C(
                "xi = a batch of shape (4, 6)",
                (
                    np.concatenate(
                        [k[-4:] * gen.uniform(0.1, 3, (4, 1)), gen.normal(size=(4, 3))], axis=-1
                    ),
                ),
                kind="batch",
            )
        )
    return out


def _H(R, d):
    R, d = np.asarray(R, float), np.asarray(d, float)
    H = np.zeros(R.shape[:-2] + (4, 4))
    H[..., :3, :3] = R
    H[..., :3, 3] = d
    H[..., 3, 3] = 1.0
    return H


def _V(w, sign=1.0):
    w = np.asarray(w, dtype=float)
    t = np.linalg.norm(w, axis=-1)[..., None, None]
    W = _ref.skew(w)
    with np.errstate(all="ignore"):
        B = np.where(t > 1e-6, (1 - np.cos(t)) / np.where(t > 0, t, 1) ** 2, 0.5 - t**2 / 24)
        C = np.where(t > 1e-4, (t - np.sin(t)) / np.where(t > 0, t, 1) ** 3, 1 / 6 - t**2 / 120)
    return np.eye(3) + sign * B * W + C * (W @ W)


_PURE_TRANSLATION = (
    "NaN at omega = 0 (a pure translation): the coefficients (1 - cos t)/t^2 and "
    "(t - sin t)/t^3 of V are 0/0 there. Their limits are 1/2 and 1/6, and [omega] = 0, so "
    "V = I and H = [[I, v], [0, 1]]: handle |omega| = 0 (or tiny) separately, e.g. with the "
    "first terms of their Taylor series below 1e-4."
)


def _twist_nan_pattern(failures, cases):
    for f in failures:
        args = f.case.args
        if f.nan and args and np.shape(args[0]) in ((6,), (4, 4)):
            x = np.asarray(args[0], float)
            pure = (
                np.all(x[:3] == 0)
                if x.shape == (6,)
                else np.allclose(x[:3, :3], np.eye(3), atol=0, rtol=0)
            )
            if pure:
                value = np.asarray(f.outcome.value, dtype=float)
                if value.shape == (4, 4) and not np.isfinite(value[:3, :3]).all():
                    return (
                        "NaN at omega = 0 (a pure translation) in the ROTATION block: "
                        "e^[omega] with sin(t)/t and (1 - cos t)/t^2 is 0/0 at t = 0 (check "
                        "your exp_so3 at w = 0, where it must return I). "
                        + _PURE_TRANSLATION.split(": ", 1)[1]
                    )
                return _PURE_TRANSLATION
    return None


@learner_facing
def check_exp_se3(
    student_fn, uses: dict | None = None, hidden: bool = False, batch: bool = False
) -> None:
    """Check ``student_fn(xi)`` = exp([xi]) (4, 4) for twists xi = (omega, v), angular first.

    ``uses={"exp_so3": exp_so3}``: the learner's exp_so3 is called on every omega; when it is
    wrong (but gives rotations that change with omega) and exp_se3 is right for it (rotation
    block = their exp_so3, translation V v right), the case passes (error carried forward).

    Cases: a pure translation (omega = 0), |omega| = pi, |omega| = 1e-9, random. Diagnoses:
    V left out (the translation is v instead of V v), omega and v swapped, the sign of the
    [omega] term of V, the translation R v, NaN at omega = 0.
    """
    ref = _ref.exp_se3
    cases = _twist_cases("exp_se3", hidden, batch)
    singles = [c for c in cases if not c.is_batch]
    earlier = (uses or {}).get("exp_so3")
    own = (
        _own_values(earlier, [np.asarray(c.args[0])[:3].copy() for c in singles], (3, 3))
        if earlier is not None
        else []
    )
    pairs = list(zip(singles, own, strict=True)) if own else []
    own_by_case = {id(c): R for c, R in pairs}
    own_wrong = any(
        R is None or matrix_error(R, _ref.exp_so3(np.asarray(c.args[0])[:3])) > MATRIX_ATOL
        for c, R in pairs
    )
    own_valid = bool(own) and all(R is not None for R in own) and _input_dependent(own)
    skews, skew_usable = _own_skews(uses, [np.asarray(c.args[0])[:3] for c in singles])
    skew_by_case = {id(c): W for c, W in zip(singles, skews, strict=True)} if skews else {}
    carried, carried_skew = [], []

    def judge(case, value, expected):
        verdict = _judge_exp_se3(case, value, expected)
        if verdict is None or verdict.error is None:
            return verdict
        mine = own_by_case.get(id(case))
        R = mine if (own_wrong and own_valid and mine is not None) else expected[:3, :3]
        if (
            own_wrong
            and own_valid
            and mine is not None
            and matrix_error(value, _H(mine, expected[:3, 3])) <= MATRIX_ATOL
        ):
            carried.append(case)
            return None
        W = skew_by_case.get(id(case))
        if skew_usable and W is not None:
            xi = np.asarray(case.args[0], dtype=float)
            t = float(np.linalg.norm(xi[:3]))
            B = 0.5 - t * t / 24.0 if t < 1e-4 else (1.0 - np.cos(t)) / (t * t)
            C = 1.0 / 6.0 - t * t / 120.0 if t < 1e-4 else (t - np.sin(t)) / t**3
            V = np.eye(3) + B * W + C * (W @ W)
            A2, B2 = _coefficients(t)
            for rot in (R, np.eye(3) + A2 * W + B2 * (W @ W)):
                if matrix_error(value, _H(rot, V @ xi[3:])) <= MATRIX_ATOL:
                    carried_skew.append(case)
                    return None
        return verdict

    run_check("exp_se3", student_fn, cases, ref, judge, extra_pattern=_twist_nan_pattern)
    if carried:
        print(_carried_message("exp_se3", "exp_so3", carried, len(cases)))
    if carried_skew:
        print(_carried_message("exp_se3", "skew", carried_skew, len(cases)))


def _judge_exp_se3(case, value, expected):
    ref = _ref.exp_se3
    (xi,) = case.args
    xi = np.asarray(xi, dtype=float)
    w, v = xi[..., :3], xi[..., 3:]
    R = _ref.exp_so3(w)
    return judge_array(
        value,
        expected,
        case,
        [
            (
                "the V matrix is left out: the translation of e^[xi] is V v, not v, with "
                "V = I + ((1 - cos t)/t^2) [omega] + ((t - sin t)/t^3) [omega]^2, t = |omega| "
                "(the point moves along a screw, not a straight line).",
                lambda: _H(R, v),
            ),
            (
                "omega and v are swapped: a twist is xi = (omega, v), the ANGULAR part first "
                "(xi[:3] = omega, xi[3:] = v), as in Modern Robotics.",
                lambda: ref(np.concatenate([v, w], axis=-1)),
            ),
            (
                "the [omega] term of V has the wrong sign (you used V^T): "
                "V = I + ((1 - cos t)/t^2) [omega] + ((t - sin t)/t^3) [omega]^2.",
                lambda: _H(R, (_V(w, -1.0) @ v[..., None])[..., 0]),
            ),
            (
                "your translation is R v; it is V v with V = I + ((1 - cos t)/t^2) [omega] + "
                "((t - sin t)/t^3) [omega]^2.",
                lambda: _H(R, (R @ v[..., None])[..., 0]),
            ),
        ],
        rotation=False,
    )


def _transform_cases(hidden, batch):
    C = _cases.Case
    out = []
    for c in _twist_cases("log_se3", hidden, batch):
        H = _ref.exp_se3(c.args[0])
        out.append(C(c.label.replace("xi = ", "H = exp_se3 of xi = ", 1), (H,), kind=c.kind))
    return out


@learner_facing
def check_log_se3(
    student_fn, uses: dict | None = None, hidden: bool = False, batch: bool = False
) -> None:
    """Check ``student_fn(H)`` -> xi = (omega, v) (6,) with exp_se3(xi) = H and |omega| <= pi.

    ``uses={"log_so3": log_so3}``: the learner's log_so3 is called on every R; when it is wrong
    (but finite and input-dependent) and log_se3 returns (their omega, V(their omega)^-1 d),
    the case passes (error carried forward).

    Compared by the transform exp_se3(xi) builds (at |omega| = pi both signs of omega are
    right). Diagnoses: v = d (V^-1 left out), (v, omega) order, the 4x4 matrix [xi] returned,
    NaN at a pure translation.
    """
    ref = _ref.log_se3
    cases = _transform_cases(hidden, batch)
    singles = [c for c in cases if not c.is_batch]
    earlier = (uses or {}).get("log_so3")
    own = (
        _own_values(earlier, [np.asarray(c.args[0])[:3, :3].copy() for c in singles], (3,))
        if earlier is not None
        else []
    )
    pairs = list(zip(singles, own, strict=True)) if own else []
    own_by_case = {id(c): w for c, w in pairs}
    own_wrong = any(
        w is None or matrix_error(_ref.exp_so3(w), np.asarray(c.args[0])[:3, :3]) > ROTATION_ATOL
        for c, w in pairs
    )
    own_valid = bool(own) and all(w is not None for w in own) and _input_dependent(own)
    skews, skew_usable = _own_skews(
        uses, [_ref.log_so3(np.asarray(c.args[0])[:3, :3]) for c in singles]
    )
    skew_by_case = {id(c): W for c, W in zip(singles, skews, strict=True)} if skews else {}
    carried, carried_skew = [], []

    def judge(case, value, expected):
        verdict = _judge(case, value, expected)
        if verdict is None or verdict.error is None:
            return verdict
        mine = own_by_case.get(id(case))
        d = np.asarray(case.args[0], dtype=float)[:3, 3]
        tol = 1e-9 * max(1.0, float(np.abs(d).max()))
        if verdict is not None and own_wrong and own_valid and mine is not None:
            mine_xi = np.concatenate([mine, np.linalg.solve(_V(mine), d)])
            if matrix_error(value, mine_xi) <= tol:
                carried.append(case)
                return None
        W = skew_by_case.get(id(case))
        if verdict is not None and skew_usable and W is not None:
            w = _ref.log_so3(np.asarray(case.args[0], dtype=float)[:3, :3])
            t = float(np.linalg.norm(w))
            D = (
                1.0 / 12.0 + t * t / 720.0
                if t < 1e-4
                else (1.0 - 0.5 * t / np.tan(0.5 * t)) / (t * t)
            )
            B = 0.5 - t * t / 24.0 if t < 1e-4 else (1.0 - np.cos(t)) / (t * t)
            C = 1.0 / 6.0 - t * t / 120.0 if t < 1e-4 else (t - np.sin(t)) / t**3
            candidates = [(np.eye(3) - 0.5 * W + D * (W @ W)) @ d]
            try:
                candidates.append(np.linalg.solve(np.eye(3) + B * W + C * (W @ W), d))
            except np.linalg.LinAlgError:
                pass
            for v in candidates:
                if matrix_error(value, np.concatenate([w, v])) <= tol:
                    carried_skew.append(case)
                    return None
        return verdict

    def _judge(case, value, expected):
        (H,) = case.args
        H = np.asarray(H, dtype=float)
        expected = np.asarray(expected)
        if isinstance(value, np.ndarray) and value.shape[-2:] == (4, 4):
            return Verdict(
                f"returned a matrix of shape {value.shape}; expected the twist "
                f"vector xi of shape {expected.shape}.",
                "you returned the matrix [xi] = [[[omega], v], [0, 0]] (in se(3)); "
                "the task asks for the 6-vector xi = (omega, v): omega = (W[2, 1], "
                "W[0, 2], W[1, 0]) of its upper-left block, v = its last column.",
            )
        verdict = form_verdict(value, expected, case)
        if verdict is not None:
            return verdict
        xi = np.asarray(value, dtype=float)
        err = matrix_error(_ref.exp_se3(xi), H)
        if err > ROTATION_ATOL:
            w = xi[..., :3]
            d = H[..., :3, 3]
            diagnosis = diagnose.first_match(
                xi,
                [
                    (
                        "you returned v = d, the translation itself: the V matrix is left out. "
                        "With omega = log(R), v = V^-1 d, V = I + ((1 - cos t)/t^2) [omega] + ((t "
                        "- sin t)/t^3) [omega]^2.",
                        lambda: np.concatenate([w, d], axis=-1),
                    ),
                    (
                        "your twist is (v, omega); the order is xi = (omega, v), the ANGULAR part "
                        "first.",
                        lambda: np.concatenate([expected[..., 3:], expected[..., :3]], axis=-1),
                    ),
                ],
                atol=1e-8,
            )
            return Verdict(
                f"wrong twist: exp_se3(your xi) differs from H by {err:.3g}.", diagnosis, err
            )
        if np.any(np.linalg.norm(xi[..., :3], axis=-1) > np.pi + 1e-12):
            return Verdict(
                "|omega| > pi.",
                "the task asks for |omega| <= pi (omega = log_so3(R), the angle in [0, pi]).",
                0.0,
            )
        return None

    run_check("log_se3", student_fn, cases, ref, judge, extra_pattern=_twist_nan_pattern)
    if carried:
        print(_carried_message("log_se3", "log_so3", carried, len(cases)))
    if carried_skew:
        print(_carried_message("log_se3", "skew", carried_skew, len(cases)))
