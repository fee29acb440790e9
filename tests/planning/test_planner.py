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
from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from numpy.typing import NDArray
from scipy.integrate import solve_ivp
from scipy.interpolate import CubicSpline

from antiswing.errors import (
    AntiswingError,
    InfeasibleDurationError,
    LimitViolationError,
    SimulationDivergedError,
)
from antiswing.models.antiswing_law import AntiswingGains
from antiswing.models.kinematics import tcp_position
from antiswing.models.payload import AVERAGED_MAX_AMPLITUDE, LineRun, Pendulum
from antiswing.planning import line_plan, metrics, planner, sampling
from antiswing.planning.planner import (
    METHODS,
    LinePlan,
    LineProblem,
    plan,
    plan_line,
    shortest_feasible_duration,
)
from antiswing.planning.scenario import Scenario, load_scenario, scenario_from_dict
from antiswing.planning.trajectory import WorldTrajectory, joint_references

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
    with pytest.raises(InfeasibleDurationError, match=r"bound by joint_") as info:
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
        plan_line(LineProblem(Pendulum(1.0), 3.0, 3.0), "bangbang")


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
        LineProblem(Pendulum(1.0), **args)


# ----------------------------------------------------------------------------------------------
# Joint limits between the output samples (issue 8, adversarial 1)
# ----------------------------------------------------------------------------------------------


def _slow_slew(sc: Scenario, qd_max_deg_s: float) -> Scenario:
    qd_max = sc.crane.qd_max.copy()
    qd_max[0] = math.radians(qd_max_deg_s)
    return replace(sc, crane=replace(sc.crane, qd_max=qd_max))


@pytest.mark.parametrize("rate_hz", [100.0, 0.5])
def test_joint_limits_are_checked_whatever_the_output_rate(rate_hz: float) -> None:
    # the paper's quintic slews at up to 64 deg/s: 60 % above a 40 deg/s limit. At 0.5 Hz the
    # two output samples (t = 0, 2 s) see 24 deg/s, which once let the move through.
    sc = _slow_slew(replace(load_scenario(PAPER), rate_hz=rate_hz), 40.0)
    with pytest.raises(LimitViolationError, match=r"joint slew reaches speed 64\.0"):
        plan(sc, "quintic")


def test_joint_maxima_in_the_metrics_do_not_depend_on_the_output_rate() -> None:
    sc = load_scenario(PAPER)
    fine, coarse = plan(sc, "quintic"), plan(replace(sc, rate_hz=0.5), "quintic")
    assert coarse.joints.t.size == 3  # t = 0, 2, 3 s
    for key in ("max_abs_qd_deg_s", "max_abs_qdd_deg_s2"):
        np.testing.assert_allclose(coarse.metrics.joints[key], fine.metrics.joints[key], rtol=1e-9)
    # the true peaks: a 10 kHz reference of the same plan sees no more than 1e-5 above them
    dense = fine.joints_at(10_000.0)
    np.testing.assert_allclose(
        np.degrees(np.abs(dense.qd).max(axis=0)), fine.metrics.joints["max_abs_qd_deg_s"],
        rtol=1e-5,
    )  # fmt: skip
    # the output samples are unchanged by the check: the same as their own IK pass
    plain = fine.joints_at(sc.rate_hz)
    for name in ("t", "q", "qd", "qdd", "r"):
        np.testing.assert_array_equal(getattr(plain, name), getattr(fine.joints, name))


def test_shortest_duration_within_joint_limits_does_not_depend_on_the_output_rate() -> None:
    sc = _offshore([0.0, 30.0, -30.0], [0.0, 1.0, 0.0], 5.0, 3.0)
    sc = replace(sc, duration=shortest_feasible_duration(sc.line_problem()))
    found = []
    for rate_hz in (100.0, 0.5):
        with pytest.raises(InfeasibleDurationError, match=r"bound by joint_\w+") as info:
            plan(replace(sc, rate_hz=rate_hz))
        found.append(info.value.shortest_feasible_s)
    assert found[0] == pytest.approx(found[1], abs=1e-3)


def test_a_divergence_in_the_hold_is_timed_from_the_start_of_the_move() -> None:
    # 3 m in 1.8 s on a 1 m cable: the quintic leaves so much swing that the free swing after
    # the move passes 86 deg (where the model stops); the time is on the move's clock
    sc = replace(load_scenario(PAPER), duration=1.8)
    with pytest.raises(SimulationDivergedError) as info:
        plan(sc, "quintic")
    t = float(str(info.value).split("t = ")[1].split(" s")[0])
    assert 1.8 < t < 1.8 + 10 * Pendulum(1.0).period


# ----------------------------------------------------------------------------------------------
# Sizes bounded before anything is allocated (issue 8, adversarial 3)
# ----------------------------------------------------------------------------------------------


@pytest.fixture
def nothing_planned(monkeypatch: pytest.MonkeyPatch) -> None:
    """Fail if the line is planned at all: a refusal must come first."""

    def never(*args: object, **kwargs: object) -> None:
        raise AssertionError("the line was planned")

    monkeypatch.setattr(planner, "plan_line", never)


@pytest.mark.usefixtures("nothing_planned")
def test_too_many_output_samples_are_refused_before_planning() -> None:
    sc = replace(load_scenario(PAPER), duration=600.0, rate_hz=2000.0)
    with pytest.raises(AntiswingError, match=r"1,200,002 output samples .* to 333 Hz or less"):
        plan(sc, "exact")


@pytest.mark.usefixtures("nothing_planned")
def test_too_much_memory_is_refused_before_planning() -> None:
    # stiff antiswing gains force a 0.13 ms closed-loop step: 4.8 million steps over 600 s
    sc = replace(load_scenario(PAPER), duration=600.0, gains=AntiswingGains(2000.0, 2000.0, 1.0))
    size = planner.plan_size(sc, "paper")
    assert size.grid_steps > 4_000_000
    assert size.bytes > metrics.MAX_PLAN_BYTES
    with pytest.raises(AntiswingError, match=r"GiB .* more than 1 GiB"):
        plan(sc, "paper")


def test_the_size_bound_is_an_upper_bound() -> None:
    sc = load_scenario(PAPER)
    for method in METHODS[:5]:
        p = plan(sc, method)
        size = planner.plan_size(sc, method)
        assert p.line.t.size + p.line.t_hold.size <= size.grid_steps + 2
        assert p.joints.t.size <= size.output_samples
        assert p.metrics.motion_end_s <= size.motion_s + 1e-9


# ----------------------------------------------------------------------------------------------
# The residual swing includes the stop of a drifting TCP (issue 8, independent 3-D check)
# ----------------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("method", "closed_form"),
    [("paper", True), ("exact", True), ("zvd", True), ("zv", False), ("quintic", False)],
)
def test_the_hold_is_the_integrated_model_within_1e_7_of_its_amplitude(
    method: str, closed_form: bool, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Where the swing after the motion is small (paper, exact, zvd on the paper's case) the
    hold is the averaged closed form, otherwise (zv: 1.1e-3 rad; quintic) RK4; either way it
    is the swing that RK4 integrates from the same state (after the stop), within 1e-7 of the
    amplitude (where RK4 is the hold, this checks the state it starts from)."""
    closed: list[bool] = []
    averaged = line_plan.averaged_free_swing

    def spy(*args: Any) -> FloatArray | None:
        out = averaged(*args)
        closed.append(out is not None)
        return out

    monkeypatch.setattr(line_plan, "averaged_free_swing", spy)
    lp = plan(load_scenario(PAPER), method).line
    assert closed  # the hold was computed, by the path the plan took:
    assert set(closed) == {closed_form}
    pend = lp.problem.pendulum
    thetad = float(lp.thetad[-1]) + float(lp.sd[-1]) * math.cos(float(lp.theta[-1])) / (
        pend.cable_length
    )
    amplitude = math.hypot(float(lp.theta[-1]), thetad / pend.omega0)
    assert (amplitude < AVERAGED_MAX_AMPLITUDE) == closed_form
    h = float(lp.t_hold[1] - lp.t_hold[0])
    rk4 = LineRun(pend, h).swing_at_rest(
        lp.t_hold.size - 1, (0.0, 0.0, float(lp.theta[-1]), thetad)
    )
    assert float(np.abs(lp.theta_hold - rk4).max()) <= 1e-7 * amplitude + 1e-300
    assert lp.residual_swing == pytest.approx(float(np.abs(rk4).max()), rel=1e-7, abs=1e-300)


def test_paper_residual_swing_includes_stopping_the_drifting_tcp() -> None:
    # the paper's TCP still drifts at about -0.95 mm/s when its motion ends; the joint references
    # end there, so the crane stops it. Independent truth: the nonlinear pendulum (solve_ivp)
    # from the plan's last state, the TCP braked smoothly to rest within 5 ms, then held.
    lp = plan(load_scenario(PAPER), "paper").line
    pend = lp.problem.pendulum
    l, g = pend.cable_length, pend.g
    sd0 = float(lp.sd[-1])
    assert 5e-4 < abs(sd0) < 2e-3
    eps = 5e-3

    def rhs(t: float, x: FloatArray) -> list[float]:
        sdd = -sd0 / eps * (1 - math.cos(2 * math.pi * t / eps)) if t < eps else 0.0
        return [x[1], -(sdd * math.cos(x[0]) + g * math.sin(x[0])) / l]

    kw = {"method": "DOP853", "rtol": 1e-11, "atol": 1e-14}
    x0 = [float(lp.theta[-1]), float(lp.thetad[-1])]
    brake = solve_ivp(rhs, (0.0, eps), x0, max_step=eps / 20, **kw)
    span = 10 * pend.period
    held = solve_ivp(rhs, (eps, span), brake.y[:, -1], dense_output=True, **kw)
    truth = float(np.abs(held.sol(np.linspace(eps, span, 100_001))[0]).max())
    assert lp.residual_swing == pytest.approx(truth, rel=1e-3)
    assert math.degrees(lp.residual_swing) == pytest.approx(0.0172, abs=5e-4)


def test_plan_time_leaves_out_the_one_time_start_up(monkeypatch: pytest.MonkeyPatch) -> None:
    # a fresh process: the start-up (import + loading the compiled kernels) is not measured
    # yet; make loading the kernels take a known 1 s and see where the second goes
    import time

    monkeypatch.setattr(planner, "_startup_s", None)
    monkeypatch.setattr(planner, "_load_kernels", lambda: time.sleep(1.0))
    sc = load_scenario(PAPER)
    first = plan(sc, "exact").metrics
    assert first.startup_s >= 1.0
    assert first.plan_time_s < 1.0
    again = plan(sc, "exact").metrics
    assert again.startup_s == first.startup_s  # measured once per process
    assert planner.startup_time() == first.startup_s


def test_start_up_loads_a_methods_own_kernels_at_its_first_plan(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    # the swing design's kernels (exact, robust) are loaded at the first plan that needs them,
    # outside its plan_time_s, and only once; a plan of another method does not load them
    import time

    loads: list[str] = []

    def flat() -> None:
        loads.append("flat")
        time.sleep(0.5)

    monkeypatch.setattr(planner, "_startup_s", None)
    monkeypatch.setattr(planner, "_loaded", set())
    monkeypatch.setattr(planner, "_load_kernels", lambda: loads.append("line"))
    monkeypatch.setitem(planner._METHOD_KERNELS, "exact", flat)
    sc = load_scenario(PAPER)
    first = plan(sc, "quintic").metrics
    assert loads == ["line"]
    exact = plan(sc, "exact").metrics
    assert loads == ["line", "flat"]
    assert exact.startup_s >= first.startup_s + 0.5
    assert exact.plan_time_s < 0.5
    assert plan(sc, "exact").metrics.startup_s == exact.startup_s
    assert plan(sc, "quintic").metrics.startup_s == exact.startup_s
    assert loads == ["line", "flat"]


@pytest.mark.parametrize("method", ["quintic", "paper", "zv", "zvd", "exact"])
@pytest.mark.parametrize("case", ["paper", "offshore"])
def test_the_joint_check_finds_the_whole_planning_grids_extremes(method: str, case: str) -> None:
    # the check runs on the planning grid every CHECK_STEP, then on every grid sample around
    # each peak: its extremes are those of the IK along the whole grid, here computed directly
    if case == "paper":
        sc = replace(load_scenario(PAPER), rate_hz=0.5)
    else:
        sc = _offshore([20.0, 40.0, -50.0], [-1.0, 0.0, 0.0], 6.0, 2.0)
        sc = replace(sc, duration=12.0, rate_hz=0.5)
    p = plan(sc, method)  # type: ignore[arg-type]
    ln = p.line
    k = ln.t <= p.samples["t"][-1] + 1e-12
    world = WorldTrajectory.along_line(
        ln.t[k], sc.r_start, sc.direction, ln.s[k], ln.sd[k], ln.sdd[k]
    )
    full = joint_references(sc.crane, world, sc.q_start)
    for key, y in (("max_abs_qd_deg_s", full.qd), ("max_abs_qdd_deg_s2", full.qdd)):
        np.testing.assert_allclose(
            p.metrics.joints[key], np.degrees(np.abs(y).max(axis=0)), rtol=1e-12
        )


def _general_path(monkeypatch: pytest.MonkeyPatch) -> None:
    """Turn off the shortcuts taken where the output times are planning-grid times."""
    monkeypatch.setattr(sampling, "on_grid", lambda lp, t: None)


@pytest.mark.parametrize("method", ["exact", "paper", "zvd", "quintic"])
@pytest.mark.parametrize("rate_hz", [100.0, 50.0, 250.0, 1000.0, 37.0, 0.5])
def test_output_times_on_the_grid_take_the_general_paths_values(
    method: str, rate_hz: float, monkeypatch: pytest.MonkeyPatch
) -> None:
    # Where every output time is a grid time (100 Hz on the 1 ms grid: every 10th sample),
    # sample_line_plan takes the grid samples (the cubic Hermite's values there, to its
    # rounding), and the limit check's merge of output samples and grid knows the grid samples
    # that are output samples by their index: the same samples checked, the same limits found.
    sc = replace(load_scenario(PAPER), rate_hz=rate_hz)
    lp = plan_line(sc.line_problem(), method, rate_hz=rate_hz)  # type: ignore[arg-type]
    fast = sampling.sample_line_plan(lp, rate_hz)
    on = sampling.on_grid(lp, fast["t"])
    # off the grid: 37 Hz, and zvd's last sample (the motion ends a period after T_f, between
    # grid times); on it at 0.5 Hz too (t = 0, 2 s and the end of the motion)
    if rate_hz == 37.0 or method == "zvd":
        assert on is None
    else:
        assert on is not None
        np.testing.assert_array_equal(fast["s"], lp.s[on])
    fast_check = sampling.checked_joints(sc, lp, fast)
    _general_path(monkeypatch)
    hermite = sampling.sample_line_plan(lp, rate_hz)
    np.testing.assert_array_equal(fast["t"], hermite["t"])
    for key in ("s", "sd", "sdd", "theta", "thetad"):
        scale = float(np.abs(lp.sdd if key == "sdd" else getattr(lp, key)).max())
        np.testing.assert_allclose(fast[key], hermite[key], rtol=0, atol=1e-13 * scale)
    general = sampling.checked_joints(sc, lp, hermite)
    np.testing.assert_array_equal(fast_check.checked.t, general.checked.t)
    np.testing.assert_array_equal(fast_check.joints.t, general.joints.t)
    for got, want in zip(fast_check.checked.extremes, general.checked.extremes, strict=True):
        np.testing.assert_allclose(got, want, rtol=1e-12)
    for name in ("q", "qd", "qdd"):
        np.testing.assert_allclose(
            getattr(fast_check.joints, name), getattr(general.joints, name), rtol=1e-12,
            atol=1e-12,
        )  # fmt: skip
    bad = fast_check.checked.limit_violations(sc.crane)
    assert bad == general.checked.limit_violations(sc.crane)


def test_resampling_is_bounded_before_allocating() -> None:
    p = plan(load_scenario(PAPER), "exact")
    with pytest.raises(AntiswingError, match=r"3,000,002 output samples .* more than 200,000"):
        p.joints_at(1e6)  # 24 GB of references if it were sampled
    with pytest.raises(AntiswingError, match="finite rate"):
        p.joints_at(math.inf)
    assert p.joints_at(1e4, max_samples=40_000).t.size == 30_001


def test_plan_dispatches_by_its_table_of_planners() -> None:
    """plan() takes the method's planner from ``PLANNERS`` (one per method, a scenario in, a plan
    with its world trajectory out), and refuses a name without one in one line."""
    from antiswing.planning.planner import PLANNERS

    assert set(PLANNERS) == set(METHODS)
    sc = load_scenario(PAPER)
    direct = PLANNERS["quintic"](sc)
    p = plan(sc, "quintic")
    assert isinstance(direct.trajectory, WorldTrajectory)
    assert np.array_equal(direct.trajectory.r, p.trajectory.r)
    assert direct.metrics.method == p.metrics.method == "quintic"
    with pytest.raises(AntiswingError, match=r"unknown method 'spline'; expected one of quintic"):
        plan(sc, "spline")  # type: ignore[arg-type]
