"""Tests of the paper's iterative learning, Eqs. (23)-(24), and of the ``paper`` method.

The ``paper`` method is held against an independent implementation written in this file from
the paper's equations alone (Section III): scipy's ``solve_ivp`` at ``rtol = 1e-11`` on

    s'' = s_ref'' + gamma (-g sin th + alpha l th' + beta (th' + alpha th)) / cos th   (19, 20)
    l th'' + s'' cos th + g sin th = 0                                               (17)

with the quintic reference of Eq. (25) of displacement ``p_r(k)`` on ``[0, T_f]`` and zero after,
``p_r(1) = p_d``, ``e(k) = p_d - s(k, T_f)`` (23) and ``p_r(k+1) = eta e(k) + p_r(k)`` (24).
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
import pytest
from numpy.typing import NDArray
from scipy.integrate import solve_ivp

from antiswing.errors import LearningDivergedError
from antiswing.models.payload import Pendulum
from antiswing.planning.learning import LearningParams, learn_displacement
from antiswing.planning.planner import LineProblem, plan_line

FloatArray = NDArray[np.float64]
G = 9.81
ALPHA, BETA, GAMMA, ETA, ITERATIONS = 20.0, 20.0, 0.3, 3.5, 11


def _rhs(length: float, p_r: float, T: float) -> Callable[[float, FloatArray], list[float]]:
    def sdd_ref(t: float) -> float:
        if not 0.0 < t < T:
            return 0.0
        tau = t / T
        return p_r / T**2 * 60.0 * tau * (1 - tau) * (1 - 2 * tau)  # Eq. (25), twice derived

    def rhs(t: float, x: FloatArray) -> list[float]:
        _, sd, th, thd = x
        sigma = thd + ALPHA * th
        s_a = (-G * math.sin(th) + ALPHA * length * thd + BETA * sigma) / math.cos(th)
        sdd = sdd_ref(t) + GAMMA * s_a
        thdd = -(sdd * math.cos(th) + G * math.sin(th)) / length
        return [sd, sdd, thd, thdd]

    return rhs


def _independent_paper(length: float, p_d: float, T: float) -> tuple[FloatArray, FloatArray]:
    errors, prs = [], []
    p_r = p_d
    for _ in range(ITERATIONS):
        sol = solve_ivp(
            _rhs(length, p_r, T), (0.0, T), [0.0] * 4, method="DOP853", rtol=1e-11, atol=1e-12
        )
        assert sol.success
        e = p_d - sol.y[0, -1]
        errors.append(e)
        prs.append(p_r)
        p_r = ETA * e + p_r
    return np.array(errors), np.array(prs)


@pytest.mark.parametrize("length", [1.0, 2.5])
def test_paper_method_reproduces_eqs_17_to_24(length: float) -> None:
    p_d, T = 3.0, 3.0
    lp = plan_line(LineProblem(Pendulum(length), p_d, T), "paper")
    assert lp.learning is not None
    errors, prs = _independent_paper(length, p_d, T)
    assert lp.learning.errors_m.shape == (ITERATIONS,)
    np.testing.assert_allclose(lp.learning.errors_m, errors, rtol=0, atol=1e-6)
    np.testing.assert_allclose(lp.learning.p_r_m, prs, rtol=0, atol=1e-6)
    assert lp.learning.p_r_m[0] == p_d  # p_r(1) = p_d

    # The final motion: reference p_r(K) on [0, T_f], zero after, the antiswing term acting on.
    p_final = float(lp.learning.p_r_m[-1])
    rhs = _rhs(length, p_final, T)
    first = solve_ivp(rhs, (0.0, T), [0.0] * 4, method="DOP853", rtol=1e-11, atol=1e-12)
    t_after = lp.t[lp.t >= T]
    second = solve_ivp(
        rhs, (T, lp.motion_end_s), first.y[:, -1], t_eval=t_after, method="DOP853", rtol=1e-11,
        atol=1e-12,
    )  # fmt: skip
    k = lp.t >= T
    np.testing.assert_allclose(lp.s[k], second.y[0], atol=1e-6)
    np.testing.assert_allclose(lp.sd[k], second.y[1], atol=1e-6)
    np.testing.assert_allclose(lp.theta[k], second.y[2], atol=1e-7)
    # s(T_f) of the final run: the next learning error the paper would plot
    assert lp.at(T).s == pytest.approx(float(first.y[0, -1]), abs=1e-6)


def test_paper_learning_errors_shrink_as_in_fig_8() -> None:
    """Fig. 8: e(k) of eta = 3.5 decreases over 11 iterations (with a 1 m cable)."""
    lp = plan_line(LineProblem(Pendulum(1.0), 3.0, 3.0), "paper")
    assert lp.learning is not None
    e = lp.learning.errors_m
    assert np.all(np.diff(e) < 0)
    assert np.all(e > 0)
    assert e[-1] < 0.1 * e[0]


# ----------------------------------------------------------------------------------------------
# learn_displacement on a map with a known answer
# ----------------------------------------------------------------------------------------------


@pytest.mark.parametrize(("c", "eta"), [(0.5, 1.0), (0.076, 3.5), (1.0, 1.5), (2.0, 0.25)])
def test_learning_on_a_linear_map_follows_the_geometric_law(c: float, eta: float) -> None:
    """For s(T_f) = c p_r: e(k) = p_d (1 - c) (1 - eta c)^(k-1) and p_r(k) = (p_d - e(k)) / c."""
    p_d = 3.0
    hist = learn_displacement(lambda p: c * p, p_d, LearningParams(eta, 8))
    k = np.arange(8)
    expect = p_d * (1 - c) * (1 - eta * c) ** k
    np.testing.assert_allclose(hist.errors_m, expect, rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(hist.p_r_m, (p_d - expect) / c, rtol=1e-12)


def test_learning_records_the_error_before_the_update() -> None:
    seen: list[float] = []

    def final(p: float) -> float:
        seen.append(p)
        return 0.5 * p

    hist = learn_displacement(final, 2.0, LearningParams(1.0, 3))
    assert seen == [2.0, 3.0, 3.5]
    np.testing.assert_allclose(hist.p_r_m, seen)
    np.testing.assert_allclose(hist.errors_m, [1.0, 0.5, 0.25])


def test_diverging_learning_raises() -> None:
    # |1 - eta c| = 3 > 1: the error triples each iteration and passes 1000 p_d at k = 8
    with pytest.raises(LearningDivergedError, match="diverged at iteration 8"):
        learn_displacement(lambda p: 0.5 * p, 3.0, LearningParams(8.0, 50))


def test_non_finite_error_raises() -> None:
    with pytest.raises(LearningDivergedError, match="diverged"):
        learn_displacement(lambda p: math.nan, 3.0, LearningParams())


@pytest.mark.parametrize(
    "kwargs",
    [
        {"eta": math.nan},
        {"eta": math.inf},
        {"eta": "3.5"},
        {"iterations": 0},
        {"iterations": 2.0},
        {"iterations": 10_001},
    ],
)
def test_learning_params_validation(kwargs: dict[str, object]) -> None:
    with pytest.raises(ValueError, match="learning"):
        LearningParams(**kwargs)  # type: ignore[arg-type]


def test_default_learning_params_are_the_papers() -> None:
    params = LearningParams()
    assert (params.eta, params.iterations) == (3.5, 11)
