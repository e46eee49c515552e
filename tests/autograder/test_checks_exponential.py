"""Unit tests of the exponential-coordinate checks (skew, exp, log on SO(3))."""

import numpy as np
import pytest

import rotations
from autograder.checks import check_exp_so3, check_log_so3, check_skew


def failure(check, *args, **kwargs) -> str:
    with pytest.raises(AssertionError) as info:
        check(*args, **kwargs)
    return str(info.value)


@pytest.mark.parametrize("hidden", [False, True])
def test_reference_passes(hidden, capsys):
    check_skew(rotations.skew, hidden=hidden, batch=True)
    check_exp_so3(rotations.exp_so3, hidden=hidden, batch=True)
    check_log_so3(rotations.log_so3, hidden=hidden, batch=True)
    assert capsys.readouterr().out.count("cases passed") == 3


def test_skew_sign():
    assert "-[w] (the transpose)" in failure(check_skew, lambda w: -rotations.skew(w))


def test_exp_nan_at_zero():
    def divides(w):
        w = np.asarray(w, dtype=float)
        t = np.linalg.norm(w)
        K = rotations.skew(w / t)
        return np.eye(3) + np.sin(t) * K + (1 - np.cos(t)) * K @ K

    msg = failure(check_exp_so3, divides)
    assert "w = axis * angle, axis = [0, 0, 1], angle = 0" in msg and "NaN" in msg


def test_exp_with_w_instead_of_the_unit_axis():
    def no_unit(w):
        w = np.asarray(w, dtype=float)
        t = np.linalg.norm(w)
        K = rotations.skew(w)
        return np.eye(3) + np.sin(t) * K + (1 - np.cos(t)) * K @ K

    assert "unit axis w_hat = w / |w|" in failure(check_exp_so3, no_unit)


def test_log_returns_the_matrix_or_the_axis():
    msg = failure(check_log_so3, lambda R: rotations.skew(rotations.log_so3(R)))
    assert "matrix logarithm [w]" in msg and "VECTOR" in msg
    msg = failure(check_log_so3, lambda R: rotations.axis_angle_from_matrix(R)[0])
    assert "you returned the unit axis w_hat" in msg


def test_log_inverse_and_range():
    assert "inverse rotation (-w)" in failure(check_log_so3, lambda R: -rotations.log_so3(R))

    def long_way(R):
        w = rotations.log_so3(R)
        t = np.linalg.norm(w)
        return w if t == 0 else w * (1 - 2 * np.pi / t)

    assert "|w| <= pi" in failure(check_log_so3, long_way)
    check_log_so3(long_way, check_ranges=False)


# ------------------------------------------------ assignment 08: new checks and diagnoses
import sympy as sp  # noqa: E402

from autograder.checks import (  # noqa: E402
    _core,
    check_exp_se3,
    check_exp_series,
    check_log_pi_count,
    check_log_se3,
    check_unskew,
)
from autograder.checks.exponential_questions import _series_expected  # noqa: E402
from autograder.checks.exponential_se3 import _H, _V  # noqa: E402


def stub(*args):
    raise NotImplementedError()


@pytest.mark.parametrize("hidden", [False, True])
def test_the_new_reference_answers_pass(hidden, capsys):
    check_unskew(rotations.unskew, hidden=hidden, batch=True)
    check_exp_se3(rotations.exp_se3, uses={"exp_so3": rotations.exp_so3}, hidden=hidden, batch=True)
    check_log_se3(rotations.log_se3, uses={"log_so3": rotations.log_so3}, hidden=hidden, batch=True)
    _, a, b = _series_expected(9)
    check_exp_series(a, b, hidden=hidden)
    check_log_pi_count(2, hidden=hidden)
    out = capsys.readouterr()
    assert out.out.count("cases passed") == 3 and "fix that task" not in out.out
    assert out.err == ""


def test_unskew_mistakes():
    assert "-w" in failure(check_unskew, lambda W: -rotations.unskew(W))
    assert "upper triangle" in failure(
        check_unskew, lambda W: np.array([W[0, 1], W[0, 2], W[1, 2]])
    )
    assert "not implemented yet" in failure(check_unskew, stub)


def exp_no_v(xi):
    xi = np.asarray(xi, float)
    return _H(rotations.exp_so3(xi[..., :3]), xi[..., 3:])


@pytest.mark.parametrize(
    "mistake, words",
    [
        (exp_no_v, "V matrix is left out"),
        (lambda xi: rotations.exp_se3(np.concatenate([xi[3:], xi[:3]])), "swapped"),
        (lambda xi: _H(rotations.exp_so3(xi[:3]), _V(xi[:3], -1.0) @ xi[3:]), "wrong sign"),
        (
            lambda xi: _H(rotations.exp_so3(xi[:3]), rotations.exp_so3(xi[:3]) @ xi[3:]),
            "translation is R v",
        ),
    ],
)
def test_each_exp_se3_mistake_is_named(mistake, words):
    assert words in failure(check_exp_se3, mistake)


def test_nan_at_a_pure_translation_is_explained():
    def closed_form_only(xi):
        xi = np.asarray(xi, float)
        w, v = xi[:3], xi[3:]
        t = np.linalg.norm(w)
        W = rotations.skew(w)
        with np.errstate(all="ignore"):
            V = np.eye(3) + (1 - np.cos(t)) / t**2 * W + (t - np.sin(t)) / t**3 * W @ W
        return _H(rotations.exp_so3(w), V @ v)

    msg = failure(check_exp_se3, closed_form_only)
    assert "pure translation" in msg and "1/2 and 1/6" in msg


@pytest.mark.parametrize(
    "mistake, words",
    [
        (
            lambda H: np.concatenate([rotations.log_so3(H[:3, :3]), H[:3, 3]]),
            "V matrix is left out",
        ),
        (lambda H: np.roll(rotations.log_se3(H), 3), "(v, omega)"),
        (
            lambda H: (
                rotations.skew(rotations.log_so3(H[:3, :3])) @ np.eye(3)
                if False
                else np.block(
                    [
                        [rotations.skew(rotations.log_se3(H)[:3]), rotations.log_se3(H)[3:, None]],
                        [np.zeros((1, 4))],
                    ]
                )
            ),
            "the matrix [xi]",
        ),
    ],
)
def test_each_log_se3_mistake_is_named(mistake, words):
    assert words in failure(check_log_se3, mistake)


def test_log_se3_accepts_either_sign_at_pi_and_asks_for_the_range():
    def minus_at_pi(H):
        xi = rotations.log_se3(H)
        if abs(np.linalg.norm(xi[:3]) - np.pi) < 1e-9:
            w = -xi[:3]
            return np.concatenate([w, np.linalg.solve(_V(w), H[:3, 3])])
        return xi

    check_log_se3(minus_at_pi, hidden=True)


def test_error_carried_forward_through_exp_so3_and_log_so3(capsys):
    bad_exp = lambda w: rotations.exp_so3(w).T  # noqa: E731 - valid rotations, wrong
    right_for_it = lambda xi: _H(bad_exp(xi[:3]), rotations.exp_se3(xi)[:3, 3])  # noqa: E731
    check_exp_se3(right_for_it, uses={"exp_so3": bad_exp})
    assert "exp_se3 is right for your exp_so3; exp_so3 is wrong" in capsys.readouterr().out
    failure(check_exp_se3, right_for_it)  # no uses: no credit
    failure(check_exp_se3, lambda xi: _H(np.eye(3), xi[3:]), uses={"exp_so3": lambda w: np.eye(3)})

    unit = lambda R: rotations.log_so3(R) / max(np.linalg.norm(rotations.log_so3(R)), 1e-300)  # noqa: E731

    def se3_on_unit(H):
        w = unit(H[:3, :3])
        return np.concatenate([w, np.linalg.solve(_V(w), H[:3, 3])])

    check_log_se3(se3_on_unit, uses={"log_so3": unit})
    assert "log_se3 is right for your log_so3" in capsys.readouterr().out
    const = lambda R: np.array([0.0, 0, 1])  # noqa: E731 - not input-dependent
    failure(check_log_se3, lambda H: np.concatenate([const(H), H[:3, 3]]), uses={"log_so3": const})


def test_exp_so3_nan_at_zero_and_log_so3_new_diagnoses():
    def closed(w):
        t = np.linalg.norm(w)
        W = rotations.skew(w)
        with np.errstate(all="ignore"):
            return np.eye(3) + np.sin(t) / t * W + (1 - np.cos(t)) / t**2 * W @ W

    assert "NaN at w = 0" in failure(check_exp_so3, closed)

    def acos_log(R):
        t = np.arccos((np.trace(R) - 1) / 2)
        if t < 1e-12:
            return np.zeros(3)
        if abs(t - np.pi) < 1e-7:
            return rotations.log_so3(R)
        v = np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
        return v / (2 * np.sin(t)) * t

    assert "slightly above 1" in failure(check_log_so3, acos_log)


@pytest.mark.parametrize(
    "build, words",
    [
        (
            lambda th: (sum(th**n / sp.factorial(n) for n in (1, 3, 5, 7, 9)), None),
            "do not alternate",
        ),
        (lambda th: (sp.sin(th), None), "that is the limit"),
        (lambda th: (None, 1 - _series_expected(9)[2].subs("theta", th)), "series of cos"),
        (
            lambda th: (sum((-1) ** m * th ** (2 * m + 1) for m in range(5)), None),
            "factorials are missing",
        ),
        (lambda th: (sp.series(sp.sin(th), th, 0, 6).removeO(), None), "degree 5"),
    ],
)
def test_each_series_mistake_is_named(build, words):
    th = sp.Symbol("theta")
    _, a, b = _series_expected(9)
    wrong_a, wrong_b = build(th)
    msg = failure(
        check_exp_series, a if wrong_a is None else wrong_a, b if wrong_b is None else wrong_b
    )
    assert words in msg


def test_series_and_question_stubs():
    assert "not answered yet" in failure(check_exp_series, None, None)
    assert "not answered yet" in failure(check_log_pi_count, None)
    assert "both w = pi x and w = -pi x" in failure(check_log_pi_count, 1)
    assert "not implemented yet" in failure(check_exp_se3, stub)
    assert "not implemented yet" in failure(check_log_se3, stub)


def test_the_se3_checks_call_the_same_inputs_whatever_the_answers(monkeypatch):
    logs = []
    for exp, inner in ((rotations.exp_se3, rotations.exp_so3), (stub, lambda w: np.zeros(3))):
        seen = []

        class Recording(_core.LocalBoundary):
            def call(self, func, args, kwargs, seen=seen, inner=inner):
                seen.append(("inner" if func is inner else "task", repr(args)))
                return super().call(func, args, kwargs)

        monkeypatch.setattr(_core, "BOUNDARY", Recording())
        try:
            check_exp_se3(exp, uses={"exp_so3": inner})
        except AssertionError:
            pass
        logs.append(seen)
    # the stub stops the check at its first call (the not-implemented message) but the
    # calls made up to there are the same, in the same order
    assert logs[1] == logs[0][: len(logs[1])] and len(logs[1]) > 5


# ------------------------------------------ what the closed form of exp_so3 is for, tested
def _closed_forms():
    """The closed form as learners write it: the coefficients of [w], those of the unit axis,
    and cos I + sin [k] + (1 - cos) k k^T."""

    def in_w(w):
        w = np.asarray(w, dtype=float)
        t = np.linalg.norm(w)
        A, B = (
            (1 - t * t / 6, 0.5 - t * t / 24)
            if t < 1e-4
            else (np.sin(t) / t, (1 - np.cos(t)) / t**2)
        )
        W = rotations.skew(w)
        return np.eye(3) + A * W + B * (W @ W)

    def in_axis(w):
        w = np.asarray(w, dtype=float)
        t = np.linalg.norm(w)
        if t == 0:
            return np.eye(3)
        K = rotations.skew(w / t)
        return np.eye(3) + np.sin(t) * K + (1 - np.cos(t)) * (K @ K)

    def with_outer(w):
        w = np.asarray(w, dtype=float)
        t = np.linalg.norm(w)
        if t < 1e-8:
            return np.eye(3) + rotations.skew(w)
        k = w / t
        return (
            np.cos(t) * np.eye(3) + np.sin(t) * rotations.skew(k) + (1 - np.cos(t)) * np.outer(k, k)
        )

    return [in_w, in_axis, with_outer]


@pytest.mark.parametrize("hidden", [False, True])
def test_the_closed_form_written_any_way_passes_after_many_turns(hidden, capsys):
    for student in _closed_forms():
        check_exp_so3(student, hidden=hidden)
    out = capsys.readouterr().out
    assert out.count("cases passed") == 3 and "note:" not in out


@pytest.mark.parametrize("hidden", [False, True])
def test_expm_is_right_to_1e10_but_not_a_rotation_to_rounding(hidden, capsys):
    import scipy.linalg

    def exp_so3(w):
        return scipy.linalg.expm(rotations.skew(np.asarray(w, dtype=float)))

    msg = failure(check_exp_so3, exp_so3, hidden=hidden)
    assert "right to 1e-10, but not a rotation to rounding" in msg
    assert "Diagnosis: the closed form I + (sin t / t) [w]" in msg and "scipy.linalg.expm" in msg
    assert "|w| = 1000" in msg
    assert "uses scipy.linalg.expm" in capsys.readouterr().out


def test_a_summed_series_fails_after_many_turns_with_its_cause():
    def exp_so3(w):
        W = rotations.skew(np.asarray(w, dtype=float))
        R, term = np.eye(3), np.eye(3)
        for n in range(1, 60):
            term = term @ W / n
            R = R + term
        return R

    msg = failure(check_exp_so3, exp_so3)
    assert "fails after many turns" in msg and "loses all its digits" in msg
    assert msg.count("1 of") == 1  # the ordinary angles pass: only |w| = 1000 fails


def test_a_wrong_rotation_after_many_turns_is_not_called_a_series():
    def reduced_wrongly(w):  # the angle reduced modulo 6 (a rounded 2 pi)
        w = np.asarray(w, dtype=float)
        t = np.linalg.norm(w)
        return rotations.exp_so3(w / t * (t % 6.0)) if t > 2 * np.pi else rotations.exp_so3(w)

    msg = failure(check_exp_so3, reduced_wrongly)
    assert "loses all its digits" not in msg and "not a rotation to rounding" not in msg
