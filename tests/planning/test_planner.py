"""Tests of antiswing.planning.planner, above all the ``exact`` method: the paper's control
objective met.

The objective (Section III.A): reach ``p_d`` in ``T_f`` without overshoot, ``s' >= 0``,
``|s''| < g``, ``s'(T_f) = s''(T_f) = 0``, and no residual swing. Each plan is checked by an
independent replay: its half-step acceleration ``sdd_half`` interpolated by a cubic spline and
fed to the nonlinear pendulum written out here, integrated by scipy's ``solve_ivp``. The
residual swing after the move follows from the energy left at ``T_f`` (free pendulum, TCP held):
``cos th_max = 1 - (l th'^2 / 2 + g (1 - cos th)) / g``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from numpy.typing import NDArray
from scipy.integrate import solve_ivp
from scipy.interpolate import CubicSpline

from antiswing.errors import InfeasibleDurationError, LimitViolationError
from antiswing.models.kinematics import tcp_position
from antiswing.models.payload import Pendulum
from antiswing.planning.planner import (
    METHODS,
    LinePlan,
    LineProblem,
    plan,
    plan_line,
    shortest_feasible_duration,
)
from antiswing.planning.scenario import Scenario, load_scenario, scenario_from_dict

FloatArray = NDArray[np.float64]
PAPER = str(Path(__file__).resolve().parents[2] / "examples" / "paper.toml")
POSITION_TOL_M = 1e-3
SPEED_TOL_M_S = 1e-3
SWING_TOL_DEG = 0.01


@dataclass
class Replay:
    s_end: float
    sd_end: float
    residual_swing_deg: float
    max_swing_deg: float
    min_speed: float
    peak_accel: float


def replay(lp: LinePlan) -> Replay:
    """Replay ``lp.sdd_half`` on the nonlinear pendulum with scipy, independently of the code."""
    pend = lp.problem.pendulum
    l, g, phi = pend.cable_length, pend.g, pend.elevation
    c = 2 * pend.damping_ratio * math.sqrt(g / l)
    th_half = np.arange(lp.sdd_half.size) * (lp.dt / 2)
    accel = CubicSpline(th_half, lp.sdd_half)
    t_end = float(th_half[-1])

    def rhs(t: float, x: FloatArray) -> list[float]:
        a = float(accel(t))
        return [x[1], a, x[3], -c * x[3] - (a * math.cos(x[2] - phi) + g * math.sin(x[2])) / l]

    sol = solve_ivp(
        rhs, (0.0, t_end), [0.0] * 4, method="DOP853", rtol=1e-10, atol=1e-12, dense_output=True
    )
    assert sol.success
    s, sd, th, thd = sol.y[:, -1]
    energy = l * thd**2 / 2 + g * (1 - math.cos(th))  # per unit mass and length
    residual = math.acos(max(-1.0, 1 - energy / g))
    tt = np.linspace(0.0, t_end, 4001)
    y = sol.sol(tt)
    return Replay(
        s_end=float(s),
        sd_end=float(sd),
        residual_swing_deg=math.degrees(residual),
        max_swing_deg=math.degrees(float(np.abs(y[2]).max())),
        min_speed=float(y[1].min()),
        peak_accel=float(np.abs(accel(tt)).max()),
    )


def assert_objective_met(lp: LinePlan) -> Replay:
    pb = lp.problem
    # the plan's own samples
    assert lp.motion_end_s == pytest.approx(pb.duration)
    assert abs(lp.s[-1] - pb.distance) < POSITION_TOL_M
    assert abs(lp.sd[-1]) < SPEED_TOL_M_S
    assert math.degrees(lp.residual_swing) < SWING_TOL_DEG
    assert lp.sd.min() >= -1e-9
    assert np.abs(lp.sdd).max() <= pb.accel_limit
    assert lp.s.max() <= pb.distance + POSITION_TOL_M
    # the independent replay
    rp = replay(lp)
    assert abs(rp.s_end - pb.distance) < POSITION_TOL_M
    assert abs(rp.sd_end) < SPEED_TOL_M_S
    assert rp.residual_swing_deg < SWING_TOL_DEG
    assert rp.min_speed >= -1e-7
    assert rp.peak_accel <= pb.accel_limit * (1 + 1e-6)
    assert rp.max_swing_deg == pytest.approx(math.degrees(np.abs(lp.theta).max()), abs=1e-3)
    return rp


# ----------------------------------------------------------------------------------------------
# exact on the paper's case
# ----------------------------------------------------------------------------------------------


def test_exact_meets_the_objective_on_the_papers_case() -> None:
    sc = load_scenario(PAPER)
    p = plan(sc, "exact")
    assert p.success, p.message
    m = p.metrics
    assert m.final_position_error_m < 1e-6
    assert m.rest_position_error_m < 1e-6
    assert m.tcp_speed_at_tf_m_s < 1e-6
    assert m.residual_swing_deg < 1e-6
    assert m.min_tcp_speed_m_s >= -1e-9
    assert m.peak_tcp_accel_m_s2 <= 9.81
    assert m.overshoot_m < 1e-6
    assert m.motion_end_s == pytest.approx(3.0)
    assert m.learning is None
    rp = assert_objective_met(p.line)
    assert abs(rp.s_end - 3.0) < 1e-6
    assert rp.residual_swing_deg < 1e-4
    # the joint references realise the line: FK of q is r_A + s u
    jt = p.joints
    r = sc.r_start + p.samples["s"][:, None] * sc.direction
    np.testing.assert_allclose(tcp_position(sc.crane, jt.q), r, atol=1e-9)
    np.testing.assert_allclose(jt.r[-1], sc.r_end, atol=1e-6)
    # the paper's q_B (Section IV.A) within its printed rounding
    np.testing.assert_allclose(np.degrees(jt.q[-1]), [31.3, -8.62, -5.64], atol=0.06)


def test_exact_on_the_paper_case_is_a_forward_monotone_move() -> None:
    lp = plan_line(load_scenario(PAPER).line_problem(), "exact")
    assert np.all(np.diff(lp.s) >= -1e-12)
    # s'' = s''' = 0 at both ends (zero jerk): the first and last steps of s'' are tiny
    assert abs(lp.sdd[0]) < 1e-9
    assert abs(lp.sdd[-1]) < 1e-9
    assert abs(lp.sdd[1]) < 1e-4 * np.abs(lp.sdd).max()


# ----------------------------------------------------------------------------------------------
# exact on random lines (hypothesis)
# ----------------------------------------------------------------------------------------------


@given(
    length=st.floats(0.5, 10.0),
    distance=st.floats(0.5, 20.0),
    stretch=st.floats(1.0, 3.0),
)
@settings(max_examples=40, deadline=None)
def test_exact_meets_the_objective_on_random_lines(
    length: float, distance: float, stretch: float
) -> None:
    pb = LineProblem(Pendulum(length), distance, 1.0)
    shortest = shortest_feasible_duration(pb)
    lp = plan_line(replace(pb, duration=shortest * stretch), "exact")
    assert_objective_met(lp)


@pytest.mark.parametrize(
    ("length", "distance", "duration"),
    [
        (1.0, 3.0, 0.5),
        (0.5, 20.0, 3.5),
        (10.0, 0.5, 0.5),
        (4.5, 12.0, 3.25),
        (2.0, 8.0, 3.0),
        (1.0, 3.0, 1.75),
        (0.5, 20.0, 0.5),
        (4.5, 12.0, 4.5),
    ],
)
def test_too_short_duration_raises_with_the_correct_shortest_duration(
    length: float, distance: float, duration: float
) -> None:
    pb = LineProblem(Pendulum(length), distance, duration)
    with pytest.raises(InfeasibleDurationError) as info:
        plan_line(pb, "exact")
    shortest = info.value.shortest_feasible_s
    assert math.isfinite(shortest)
    assert f"shortest feasible duration is {shortest:.3f} s" in str(info.value)
    assert shortest > pb.duration
    assert shortest == pytest.approx(shortest_feasible_duration(pb), abs=1e-9)
    # feasible at the shortest duration, infeasible at 97 % of it
    assert_objective_met(plan_line(replace(pb, duration=shortest), "exact"))
    with pytest.raises(InfeasibleDurationError):
        plan_line(replace(pb, duration=0.97 * shortest), "exact")


def test_too_short_duration_on_the_paper_case() -> None:
    sc = load_scenario(PAPER, ["move.duration=1.0"])
    with pytest.raises(InfeasibleDurationError, match="shortest feasible duration") as info:
        plan(sc, "exact")
    shortest = info.value.shortest_feasible_s
    assert 1.0 < shortest < 3.0
    ok = plan(replace(sc, duration=shortest), "exact")
    assert ok.success, ok.message


# ----------------------------------------------------------------------------------------------
# exact, full plans on the offshore crane
# ----------------------------------------------------------------------------------------------


def _offshore(
    q_deg: list[float], direction: list[float], distance: float, length: float
) -> Scenario:
    return scenario_from_dict(
        {
            "crane": "offshore",
            "start": {"q_deg": q_deg},
            "move": {"direction": direction, "distance": distance, "duration": 1.0},
            "payload": {"cable_length": length},
            "planner": {"method": "exact"},
        },
        name="offshore",
    )


@pytest.mark.parametrize(
    ("q_deg", "direction", "distance", "length", "stretch"),
    [
        ([0.0, 30.0, -30.0], [0.0, 1.0, 0.0], 5.0, 3.0, 3.0),
        ([0.0, 30.0, -30.0], [1.0, 0.0, 0.0], 5.0, 3.0, 2.0),
        ([0.0, 30.0, -60.0], [0.0, 1.0, 0.0], 10.0, 5.0, 4.0),
        ([0.0, 30.0, -60.0], [1.0, 1.0, 0.0], 8.0, 8.0, 6.0),
    ],
)
def test_exact_full_plan_on_the_offshore_crane(
    q_deg: list[float], direction: list[float], distance: float, length: float, stretch: float
) -> None:
    sc = _offshore(q_deg, direction, distance, length)
    shortest = shortest_feasible_duration(sc.line_problem())
    sc = replace(sc, duration=stretch * shortest)
    p = plan(sc)
    assert p.success, p.message
    assert_objective_met(p.line)
    jt = p.joints
    np.testing.assert_allclose(tcp_position(sc.crane, jt.q), jt.r, atol=1e-8)
    np.testing.assert_allclose(jt.r[-1], sc.r_end, atol=1e-6)
    assert np.all(np.abs(jt.qd) <= sc.crane.qd_max)
    assert np.all(np.abs(jt.qdd) <= sc.crane.qdd_max)


@pytest.mark.parametrize(
    ("q_deg", "direction", "distance", "length"),
    [
        ([0.0, 30.0, -30.0], [0.0, 1.0, 0.0], 5.0, 3.0),
        ([0.0, 30.0, -30.0], [1.0, 0.0, 0.0], 5.0, 3.0),
        ([20.0, 40.0, -50.0], [-1.0, 0.0, 0.0], 6.0, 2.0),
    ],
)
def test_exact_too_fast_for_the_joints_reports_the_shortest_duration(
    q_deg: list[float], direction: list[float], distance: float, length: float
) -> None:
    sc = _offshore(q_deg, direction, distance, length)
    line_shortest = shortest_feasible_duration(sc.line_problem())
    sc = replace(sc, duration=line_shortest)  # feasible on the line, too fast for the joints
    with pytest.raises(InfeasibleDurationError, match="joint limits") as info:
        plan(sc)
    shortest = info.value.shortest_feasible_s
    assert shortest > line_shortest
    assert f"shortest feasible duration is {shortest:.3f} s" in str(info.value)
    p = plan(replace(sc, duration=shortest))
    assert p.success, p.message
    assert np.all(np.abs(p.joints.qd) <= sc.crane.qd_max)
    assert np.all(np.abs(p.joints.qdd) <= sc.crane.qdd_max)
    with pytest.raises(InfeasibleDurationError):
        plan(replace(sc, duration=0.97 * shortest))


def test_non_exact_methods_too_fast_for_the_joints_raise_limit_violation() -> None:
    sc = _offshore([0.0, 30.0, -30.0], [0.0, 1.0, 0.0], 5.0, 3.0)
    sc = replace(sc, duration=3.0)
    with pytest.raises(LimitViolationError, match="joint slew reaches speed"):
        plan(sc, "quintic")


# ----------------------------------------------------------------------------------------------
# Other methods, problems and plans
# ----------------------------------------------------------------------------------------------


def test_quintic_leaves_a_large_residual_swing() -> None:
    p = plan(load_scenario(PAPER), "quintic")
    assert not p.success
    assert p.metrics.residual_swing_deg > 5.0
    assert "residual swing" in p.message
    # the quintic itself is exact: rest-to-rest at p_d in T_f
    assert p.metrics.final_position_error_m < 1e-9
    rp = replay(p.line)
    assert rp.residual_swing_deg == pytest.approx(p.metrics.residual_swing_deg, rel=1e-4)


@pytest.mark.parametrize("method", METHODS)
def test_every_method_plans_the_papers_case(method: str) -> None:
    sc = load_scenario(PAPER)
    if method == "robust":  # the first-order design needs a little more than the paper's 3 s
        first_order = load_scenario(PAPER, ["planner.robust.tolerance=0"])
        with pytest.raises(InfeasibleDurationError):
            plan(first_order, "robust")
    p = plan(sc, method)  # type: ignore[arg-type]
    assert p.method == method
    assert p.metrics.method == method
    assert p.metrics.motion_end_s >= sc.duration - 1e-12
    t = p.samples["t"]
    assert t[0] == 0.0
    assert t[-1] == pytest.approx(p.metrics.motion_end_s, abs=1e-12)
    np.testing.assert_allclose(tcp_position(sc.crane, p.joints.q), p.joints.r, atol=1e-9)


def test_joints_at_one_kilohertz() -> None:
    sc = load_scenario(PAPER)
    p = plan(sc, "exact")
    jt = p.joints_at(1000.0)
    assert jt.t.size == 3001
    np.testing.assert_allclose(np.diff(jt.t), 1e-3, atol=1e-12)
    # the 100 Hz references are every tenth sample of the 1 kHz ones
    np.testing.assert_allclose(jt.q[::10], p.joints.q, atol=1e-12)
    np.testing.assert_allclose(jt.qd[::10], p.joints.qd, atol=1e-12)
    # and qd is the derivative of q (central differences at 1 kHz)
    fd = (jt.q[2:] - jt.q[:-2]) / 2e-3
    np.testing.assert_allclose(fd, jt.qd[1:-1], atol=1e-5)


def test_acceleration_limit_is_enforced() -> None:
    pb = LineProblem(Pendulum(1.0), 3.0, 3.0, max_accel=1.0)
    with pytest.raises(LimitViolationError, match="max_accel"):
        plan_line(pb, "quintic")  # the quintic peaks at 10/sqrt(3) p/T^2 = 1.92 m/s^2
    assert np.abs(plan_line(replace(pb, max_accel=2.0), "quintic").sdd).max() <= 2.0


def test_unknown_method() -> None:
    with pytest.raises(ValueError, match="unknown method"):
        plan_line(LineProblem(Pendulum(1.0), 3.0, 3.0), "bangbang")  # type: ignore[arg-type]


@pytest.mark.parametrize(
    "kwargs",
    [
        {"distance": 0.0},
        {"distance": -1.0},
        {"distance": math.nan},
        {"duration": 0.0},
        {"duration": math.inf},
        {"duration": 2e4},
        {"max_accel": 0.0},
        {"max_accel": math.nan},
    ],
)
def test_line_problem_validation(kwargs: dict[str, float]) -> None:
    args: dict[str, float] = {"distance": 3.0, "duration": 3.0} | kwargs
    with pytest.raises(ValueError, match=r"distance|duration|max_accel"):
        LineProblem(Pendulum(1.0), **args)  # type: ignore[arg-type]
