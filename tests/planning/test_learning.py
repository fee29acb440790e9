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
from pathlib import Path
from types import ModuleType
from typing import Any

import numpy as np
import pytest
from hypothesis import assume, example, given, settings
from hypothesis import strategies as st
from numpy.typing import NDArray
from scipy.integrate import solve_ivp

from antiswing.errors import LearningDivergedError, LimitViolationError, SimulationDivergedError
from antiswing.models import payload
from antiswing.models.antiswing_law import AntiswingGains
from antiswing.models.payload import LineRun, Pendulum
from antiswing.planning import planner
from antiswing.planning.learning import LearningParams, learn_displacement
from antiswing.planning.line_plan import half_times, line_grid
from antiswing.planning.planner import (
    LEARNING_MAX_STEP,
    LinePlan,
    LineProblem,
    paper_learning,
    plan_line,
)
from antiswing.planning.profiles import make_profile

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


def _general_rhs(pb: LineProblem, p_r: float) -> Callable[[float, FloatArray], list[float]]:
    """Eqs. (17)-(20) with the model's damping and line elevation (``docs/methods.md``)."""
    pend, gn, T = pb.pendulum, pb.gains, pb.duration
    l, g, phi = pend.cable_length, pend.g, pend.elevation
    c = 2 * pend.damping_ratio * pend.omega0

    def rhs(t: float, x: FloatArray) -> list[float]:
        _, sd, th, thd = x
        tau = t / T
        sdd_ref = p_r / T**2 * 60.0 * tau * (1 - tau) * (1 - 2 * tau) if 0.0 < t < T else 0.0
        sigma = thd + gn.alpha * th
        s_a = (-g * math.sin(th) + gn.alpha * l * thd + gn.beta * sigma) / math.cos(th)
        sdd = sdd_ref + gn.gamma * s_a
        return [sd, sdd, thd, -c * thd - (sdd * math.cos(th - phi) + g * math.sin(th)) / l]

    return rhs


def _dop853(pb: LineProblem, p_r: float, t_end: float, t_eval: FloatArray | None = None) -> Any:
    """The run of ``p_r`` from rest to ``t_end`` (s) by DOP853 at rtol 1e-12, split at ``T_f``
    where the reference's jerk jumps; samples at ``t_eval`` (all within ``[0, t_end]``)."""
    T = pb.duration
    rhs = _general_rhs(pb, p_r)
    first_eval = None if t_eval is None else t_eval[t_eval <= T]
    sol = solve_ivp(rhs, (0.0, min(t_end, T)), [0.0] * 4, method="DOP853", rtol=1e-12,
                    atol=1e-14, t_eval=first_eval)  # fmt: skip
    assert sol.success
    if t_end <= T:
        return sol.y
    x_tf = sol.y[:, -1] if t_eval is None else solve_ivp(
        rhs, (0.0, T), [0.0] * 4, method="DOP853", rtol=1e-12, atol=1e-14
    ).y[:, -1]  # fmt: skip
    second_eval = None if t_eval is None else t_eval[t_eval > T]
    after = solve_ivp(rhs, (T, t_end), x_tf, method="DOP853", rtol=1e-12, atol=1e-14,
                      t_eval=second_eval)  # fmt: skip
    assert after.success
    return np.concatenate([sol.y, after.y], axis=1)


def _dop853_learning(pb: LineProblem) -> tuple[FloatArray, FloatArray]:
    """Eqs. (23)-(24) with each iteration integrated by DOP853 at rtol 1e-12."""
    errors, prs = [], []
    p_r = pb.distance
    for _ in range(pb.learning.iterations):
        e = pb.distance - float(_dop853(pb, p_r, pb.duration)[0, -1])
        errors.append(e)
        prs.append(p_r)
        p_r = pb.learning.eta * e + p_r
    return np.array(errors), np.array(prs)


def _case(
    length: float, zeta: float, phi_deg: float, distance: float, duration: float,
    alpha: float, beta: float, gamma: float, eta: float,
) -> LineProblem:  # fmt: skip
    pend = Pendulum(length, zeta, G, math.radians(phi_deg))
    return LineProblem(
        pend, distance, duration, gains=AntiswingGains(alpha, beta, gamma),
        learning=LearningParams(eta, ITERATIONS),
    )  # fmt: skip


#: Cases nobody tuned the learning's grid to: cable, move, gains, damping, line elevation.
untuned_cases = st.builds(
    _case,
    st.floats(0.3, 6.0),
    st.floats(0.0, 0.15),
    st.floats(-20.0, 20.0),
    st.floats(0.5, 6.0),
    st.floats(1.5, 8.0),
    st.floats(2.0, 30.0),
    st.floats(2.0, 30.0),
    st.floats(0.05, 0.6),
    st.floats(0.5, 4.0),
)


def _plannable(pb: LineProblem) -> LinePlan:
    try:
        return plan_line(pb, "paper")
    except (LearningDivergedError, SimulationDivergedError, LimitViolationError):
        assume(False)  # blows up, or breaks the acceleration limit: no plan to compare
        raise


#: Each learning run's s(T_f) on the learning's grid against DOP853, per metre of its ``p_r``
#: (at least 1 m), m/m. Measured: at most 2.3e-9 over 608 runs of 180 random cases and 210 runs
#: at the corners of ``untuned_cases``' ranges, 1.2e-8 on the learning that amplifies below.
RUN_ERROR_PER_M = 2e-8
#: The plan's own run (1 ms grid) against DOP853, per metre of the learnt ``p_r(K)`` (at least
#: 1 m), m/m (m/s per m, rad per m for the swing). Measured over 900 random cases of
#: ``untuned_cases``: s at most 8.2e-10, s' 1.2e-10, the swing 1.8e-10 (rad, at p_r = 23 m). The
#: former 1e-9 m held on the cases the seed drew; absolute, it missed cases of large p_r (1.5e-9
#: m at p_r = 3.5 m) that hypothesis drew once the suite changed (1.02e-9, 1.04e-9 m/s).
FINAL_ERROR_PER_M = 2e-9


def _learning_run(pb: LineProblem) -> Callable[[float], float]:
    """``p_r -> s(T_f)`` of one learning run on the learning's own grid (planner.paper_learning)."""
    dt, n = line_grid(pb, None, closed_loop=True, max_step=LEARNING_MAX_STEP)
    unit = make_profile(pb.profile, 1.0, pb.duration).acceleration(half_times(dt, n))
    run = LineRun(pb.pendulum, dt, pb.gains)
    return lambda p_r: float(run.states(p_r * unit)[0, -1])


@settings(max_examples=8, deadline=None)
@given(untuned_cases)
@example(LineProblem(Pendulum(1.0), 3.0, 3.0))  # the paper's case
@example(LineProblem(Pendulum(0.4, 0.05), 2.0, 3.0))
@example(_case(1.0, 0.0, 0.0, 1.0, 2.0, 2.0, 7.0, 0.5, 4.0))  # a learning that amplifies
@example(_case(1.0, 0.0, 1.0, 3.5, 1.6875, 8.0, 9.0, 0.5, 0.5))  # a slow one, p_r to 13 m
@example(_case(0.3, 0.0, 20.0, 6.0, 1.5, 30.0, 30.0, 0.6, 0.5))  # a corner, p_r to 34 m
def test_the_learning_on_its_coarser_grid_agrees_with_an_independent_one(pb: LineProblem) -> None:
    """The learning's runs on their own grid (step <= 5 ms) against DOP853 at rtol 1e-12.

    Each run's ``s(T_f)``, at every ``p_r(k)`` the learning visits: within
    ``eps = RUN_ERROR_PER_M max(|p_r|, 1 m)``. The whole learning against the same learning with
    every run by DOP853: a run's error ``eps_k`` moves ``p_r(k + 1)`` by ``eta eps_k``, which
    the map ``e(k) -> e(k + 1) = r e(k)`` (``r = 1 - eta ds(T_f)/dp_r``, read off DOP853's
    errors) then carries on; to first order ``|p_r(k) diff| <= eta eps S_k`` and ``|e(k) diff|
    <= eps (1 + |1 - r| S_k)`` with ``S_k = sum_{i<k} |r|^i``: p_r(k) gathers every run's error
    where the learning contracts slowly (``r`` near 1) and both grow with ``e(k)`` where it
    amplifies (``|r| > 1``)."""
    lp = _plannable(pb)
    assert lp.learning is not None
    ours = lp.learning
    run = _learning_run(pb)
    eps = RUN_ERROR_PER_M * max(1.0, float(np.abs(ours.p_r_m).max()))
    for p_r, e in zip(ours.p_r_m.tolist(), ours.errors_m.tolist(), strict=True):
        s_tf = run(p_r)
        assert pb.distance - s_tf == e  # the learning's own run
        assert abs(s_tf - float(_dop853(pb, p_r, pb.duration)[0, -1])) <= eps
    errors, prs = _dop853_learning(pb)
    assert errors[0] != 0.0  # (a first run on target would leave nothing to learn)
    ratios = errors[1:] / errors[:-1]
    rho, kappa = float(np.abs(ratios).max()), float(np.abs(1.0 - ratios).max())
    S = np.concatenate([[0.0], np.cumsum(rho ** np.arange(errors.size - 1))])
    assert np.all(np.abs(ours.errors_m - errors) <= eps * (1.0 + kappa * S))
    assert np.all(np.abs(ours.p_r_m - prs) <= eps * pb.learning.eta * S)


@settings(max_examples=8, deadline=None)
@given(untuned_cases)
def test_the_plans_final_run_keeps_its_accuracy(pb: LineProblem) -> None:
    """The plan is the run of the learnt p_r(K) from rest on the plan's own grid (step <= 1 ms),
    not a learning run: against DOP853 at rtol 1e-12 with the same p_r(K) over the whole
    motion, s and s' within ``FINAL_ERROR_PER_M max(|p_r(K)|, 1 m)`` m (m/s), the swing within
    as many rad."""
    lp = _plannable(pb)
    assert lp.learning is not None
    assert lp.dt <= planner.MAX_STEP * (1 + 1e-12)
    p_r = float(lp.learning.p_r_m[-1])
    ref = _dop853(pb, p_r, lp.motion_end_s, t_eval=lp.t)
    tol = FINAL_ERROR_PER_M * max(1.0, abs(p_r))
    np.testing.assert_allclose(lp.s, ref[0], rtol=0, atol=tol)
    np.testing.assert_allclose(lp.sd, ref[1], rtol=0, atol=tol)
    np.testing.assert_allclose(lp.theta, ref[2], rtol=0, atol=tol)


def test_the_learning_runs_on_its_own_grid_of_at_most_5_ms(monkeypatch: pytest.MonkeyPatch) -> None:
    """On the paper's case the learning's 11 runs take 600 steps of 5 ms each (not 3000 of
    1 ms, the plan's grid); the plan's own run, from rest past T_f, is on the 1 ms grid."""
    steps: list[tuple[float, int]] = []
    rk4 = payload._rk4

    def spy(sdd_half: FloatArray, dt: float, *args: Any) -> Any:
        n = args[-2]  # the steps to take (< 0: those of sdd_half)
        steps.append((dt, n if n >= 0 else (sdd_half.size - 1) // 2))
        return rk4(sdd_half, dt, *args)

    monkeypatch.setattr(payload, "_rk4", spy)
    pb = LineProblem(Pendulum(1.0), 3.0, 3.0)
    hist = paper_learning(pb)
    assert steps == [(pytest.approx(5e-3, rel=1e-12), 600)] * ITERATIONS
    steps.clear()
    lp = plan_line(pb, "paper", rate_hz=100.0)
    assert lp.learning is not None
    np.testing.assert_array_equal(lp.learning.errors_m, hist.errors_m)
    assert lp.dt == pytest.approx(1e-3, rel=1e-12)
    # the learning and the plan's run; the hold (a swing of 3e-4 rad) is in closed form
    assert len(steps) == ITERATIONS + 1
    assert steps[:ITERATIONS] == [(pytest.approx(5e-3, rel=1e-12), 600)] * ITERATIONS
    dt, n = steps[ITERATIONS]
    assert dt == pytest.approx(1e-3, rel=1e-12)
    assert n > 3000  # from rest ...
    assert n * dt >= lp.motion_end_s  # ... on past T_f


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


def test_docs_learning_step_table_is_current(tool: Callable[[str], ModuleType]) -> None:
    page = (Path(__file__).resolve().parents[2] / "docs" / "methods.md").read_text()
    assert tool("learning_step_table.py").learning_step_table() in page, (
        "docs/methods.md is stale: run tools/learning_step_table.py"
    )
