"""Tests of ``planner.timing = "optimal"`` (:mod:`antiswing.planning.timing`): the minimum-time
timing of a ``payload`` move along its designed path.

The pieces are held against independent truths: the piecewise timing against finite
differences and the integral of its top derivative; the CasADi FK, path and TCP expressions
against the numpy ones the planner uses. The plans (the paper's line, the offshore slew and
lower, a waypoint path with hoisting) against the smooth timing law's shortest move (shorter),
every limit recomputed here from the plan's output (not the planner's check), the control
objective in the independent replay, and the joint accelerations' continuity. The ratio to the
time-optimal bound is measured by ``benchmarks/bench_payload.py``, not here.
"""

from __future__ import annotations

import math
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from test_payload_path import MM, assert_meets_objective

from antiswing.cli import main
from antiswing.errors import AntiswingError
from antiswing.models.cranes import offshore_crane, paper_crane
from antiswing.models.kinematics import Crane, tcp_position
from antiswing.planning import timing
from antiswing.planning.paths import ArcPath, LinePath, PiecewiseTiming, WaypointPath, compose
from antiswing.planning.payload_path import tcp_from_payload, tcp_terms
from antiswing.planning.planner import Plan, plan
from antiswing.planning.scenario import load_scenario, scenario_from_dict

ca = pytest.importorskip("casadi")

REPO = Path(__file__).resolve().parents[2]
PAPER = REPO / "examples" / "paper.toml"
SLEW = REPO / "examples" / "slew-and-lower.toml"
LINE = ["planner.method='payload'", "move.duration='shortest'"]
WAYPOINTS = {
    "crane": "paper",
    "planner": {"method": "payload", "timing": "optimal"},
    "move": {
        "path": "waypoints",
        "waypoints": [[-1.0, -0.6, 0.75], [-0.8, -1.4, 0.75]],
        "hoist_m": 0.2,
        "duration": "shortest",
    },
}


def with_timing(p: Path, timing: str, extra: list[str] | None = None) -> Any:
    return load_scenario(p, [*(extra or []), f"planner.timing='{timing}'"])


@pytest.fixture(scope="module")
def line_plans() -> tuple[Plan, Plan]:
    return plan(with_timing(PAPER, "smooth", LINE)), plan(with_timing(PAPER, "optimal", LINE))


@pytest.fixture(scope="module")
def slew_plans() -> tuple[Plan, Plan, Plan]:
    return (
        plan(with_timing(SLEW, "smooth")),
        plan(with_timing(SLEW, "cruise")),
        plan(with_timing(SLEW, "optimal")),
    )


# ----------------------------------------------------------------------------------------------
# The pieces
# ----------------------------------------------------------------------------------------------


def test_piecewise_timing_is_its_top_derivative_integrated() -> None:
    """u^(n) piecewise constant, u..u^(n-1) continuous; checked against the cumulative
    integral of the top derivative on a fine grid and against central differences."""
    rng = np.random.default_rng(3)
    n, N, T = 5, 7, 2.0
    top = rng.normal(size=N) * 50
    times = np.linspace(0.0, T, N + 1)
    x = [np.zeros(n)]
    for k in range(N):  # the chain of integrators, stepped by its exact Taylor polynomial
        h = times[k + 1] - times[k]
        full = [*x[-1], top[k]]
        x.append(np.array([sum(full[j] * h ** (j - i) / math.factorial(j - i)
                               for j in range(i, n + 1)) for i in range(n)]))  # fmt: skip
    pt = PiecewiseTiming(times, np.vstack(x), top)
    t = np.linspace(0.0, T, 70001)
    ev = pt.evaluate(t)
    # each lower derivative is the trapezoidal integral of the next one
    for lo, hi in ((ev.u, ev.u1), (ev.u1, ev.u2), (ev.u2, ev.u3), (ev.u3, ev.u4)):
        integ = np.concatenate([[0.0], np.cumsum(0.5 * (hi[1:] + hi[:-1]) * np.diff(t))])
        np.testing.assert_allclose(lo, integ, atol=1e-6 * max(1.0, float(np.abs(lo).max())))
    # u'''' has slope top[k] (a central difference away from the nodes)
    dt = 1e-5
    tm = times[:-1] + 0.37 * np.diff(times)
    d4 = (pt.evaluate(tm + dt).u4 - pt.evaluate(tm - dt).u4) / (2 * dt)
    np.testing.assert_allclose(d4, top, rtol=1e-6)
    with pytest.raises(ValueError, match="do not match"):
        PiecewiseTiming(times, np.vstack(x), top[:-1])


@pytest.mark.parametrize("crane", [paper_crane(), offshore_crane()], ids=["paper", "offshore"])
def test_casadi_fk_is_the_planner_fk(crane: Crane) -> None:
    from antiswing.planning.timing import casadi_tcp

    q = ca.SX.sym("q", 3)
    f = ca.Function("r", [q], [casadi_tcp(crane, q)])
    rng = np.random.default_rng(0)
    for _ in range(5):
        qq = rng.uniform(crane.q_min, crane.q_max)
        np.testing.assert_allclose(np.asarray(f(qq)).ravel(), tcp_position(crane, qq), atol=1e-12)


def test_casadi_paths_and_tcp_are_the_numpy_ones() -> None:
    """The symbolic path derivatives and TCP of the optimal control problem equal the
    planner's numpy ones at random points (lines, arcs with a height change, waypoints)."""
    from antiswing.planning.timing import casadi_path

    p0 = np.array([-1.2, -1.0, 0.66])
    paths = [
        LinePath(p0, p0 + np.array([0.5, -1.0, 0.2])),
        ArcPath(p0, np.zeros(3), 1.3, -0.3),
        WaypointPath(p0, np.array([[-1.0, -0.6, 0.9], [-0.8, -1.4, 0.7]])),
    ]
    rng = np.random.default_rng(1)
    for path in paths:
        u = ca.MX.sym("u")
        pd = casadi_path(path, u)
        f = ca.Function("P", [u], list(pd))
        for uu in rng.uniform(0.0, path.length, 4):
            want = path.evaluate([uu])
            got = f(uu)
            for k in range(5):
                np.testing.assert_allclose(np.asarray(got[k]).ravel(), want[k][0], atol=1e-9)
    # the TCP terms, symbolically and in numpy, on an arc's composed motion
    path = paths[1]
    from antiswing.planning.paths import TimingLaw

    tm = TimingLaw(path.length, 2.0).evaluate(rng.uniform(0.0, 2.0, 3))
    y = compose(path, tm)
    l, ld, ldd = 1.0 + 0.1 * tm.u, 0.1 * tm.u1, 0.1 * tm.u2
    want = tcp_from_payload(y, l, ld, ldd, 9.81)
    for i in range(3):
        yi = type(y)(*(ca.DM(x[i]) for x in y))
        w = yi.d2 + ca.DM([0.0, 0.0, 9.81])
        got = tcp_terms(yi, l[i], ld[i], ldd[i], w, ca.dot, ca.norm_2)
        for g_, w_ in zip(got, want, strict=True):
            np.testing.assert_allclose(np.asarray(g_).ravel(), w_[i], atol=1e-12)


# ----------------------------------------------------------------------------------------------
# Plans
# ----------------------------------------------------------------------------------------------


def assert_every_limit_and_the_objective(p: Plan, sc: Any) -> None:
    """Every limit the planner checks, recomputed from the plan's output, and the control
    objective in its independent replay."""
    crane, tr, jt = sc.crane, p.trajectory, p.joints
    tol = 1 + 1e-9
    assert np.all(jt.q >= crane.q_min)
    assert np.all(jt.q <= crane.q_max)
    assert np.all(np.abs(jt.qd) <= crane.qd_max * tol)
    assert np.all(np.abs(jt.qdd) <= crane.qdd_max * tol)
    amax = sc.gravity if sc.max_accel is None else sc.max_accel
    assert np.linalg.norm(tr.a, axis=1).max() <= amax * tol
    assert np.abs(tr.cable_rate).max() <= sc.move.winch_speed * tol
    assert np.abs(tr.cable_accel).max() <= sc.move.winch_accel * tol
    cable = tr.r - tr.payload  # payload up to the TCP
    swing = np.arctan2(np.hypot(cable[:, 0], cable[:, 1]), cable[:, 2])
    ms = math.radians(60.0) if sc.move.max_swing is None else sc.move.max_swing
    assert swing.max() <= ms
    assert_meets_objective(p)
    # the joint accelerations are continuous: no jump between samples beyond their slope
    dq = np.abs(np.diff(jt.qdd, axis=0)).max(axis=0)
    assert np.all(dq < 0.25 * crane.qdd_max), np.degrees(dq)


def test_optimal_on_the_paper_line_beats_the_smooth_law_and_meets_everything(
    line_plans: tuple[Plan, Plan],
) -> None:
    smooth, opt = line_plans
    assert opt.payload_move is not None
    assert opt.payload_move.path_timing is not None
    assert opt.metrics.duration_s < 0.95 * smooth.metrics.duration_s
    assert_every_limit_and_the_objective(opt, with_timing(PAPER, "optimal", LINE))
    # the same designed path: the payload on the straight line through its two ends
    y = opt.trajectory.payload
    d = (y[-1] - y[0]) / np.linalg.norm(y[-1] - y[0])
    off = (y - y[0]) - np.outer((y - y[0]) @ d, d)
    assert np.abs(off).max() < 1e-9
    np.testing.assert_allclose(y[-1], smooth.trajectory.payload[-1], atol=1e-6)
    assert opt.metrics.binding_limit is not None
    assert opt.metrics.binding_limit.startswith(("joint_", "max_accel"))


def test_optimal_on_the_offshore_slew_beats_smooth_and_cruise(
    slew_plans: tuple[Plan, Plan, Plan],
) -> None:
    smooth, cruise, opt = slew_plans
    assert opt.metrics.duration_s < 0.75 * smooth.metrics.duration_s
    assert opt.metrics.duration_s < cruise.metrics.duration_s
    sc = with_timing(SLEW, "optimal")
    assert_every_limit_and_the_objective(opt, sc)
    # on the arc: constant radius about the slew axis, the height down by the hoist
    axis = sc.crane.link_points[0]
    y = opt.trajectory.payload
    rad = np.hypot(y[:, 0] - axis[0], y[:, 1] - axis[1])
    assert np.ptp(rad) < 1e-6
    assert y[0, 2] - y[-1, 2] == pytest.approx(5.0, abs=1e-6)
    assert opt.trajectory.cable_length[-1] == pytest.approx(13.0, abs=1e-6)


def test_optimal_on_a_waypoint_path_with_hoisting() -> None:
    sc = scenario_from_dict(WAYPOINTS)
    opt = plan(sc)
    smooth = plan(scenario_from_dict({**WAYPOINTS, "planner": {"method": "payload"}}))
    assert opt.metrics.duration_s < smooth.metrics.duration_s
    assert_every_limit_and_the_objective(opt, sc)
    np.testing.assert_allclose(opt.trajectory.payload[-1], [-0.8, -1.4, 0.75], atol=MM)


# ----------------------------------------------------------------------------------------------
# Errors
# ----------------------------------------------------------------------------------------------


def test_an_explicit_duration_with_optimal_is_an_error() -> None:
    with pytest.raises(AntiswingError, match=r"set move\.duration = 'shortest' \(got 3 s"):
        plan(load_scenario(PAPER, ["planner.method='payload'", "planner.timing='optimal'"]))


def test_optimal_without_casadi_says_what_to_install(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setitem(sys.modules, "casadi", None)  # import casadi raises ImportError
    with pytest.raises(AntiswingError, match=r"pip install antiswing\[optimal\]"):
        plan(with_timing(PAPER, "optimal", LINE))


def test_an_unknown_timing_is_refused() -> None:
    with pytest.raises(AntiswingError, match="'smooth', 'cruise' or 'optimal'"):
        with_timing(PAPER, "fastest", LINE)


def test_cli_error_of_optimal_with_a_duration_is_one_line_and_writes_nothing(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "out"
    argv = ["plan", str(PAPER), "--method", "payload", "--set", "planner.timing='optimal'"]
    code = main([*argv, "--out", str(out)])
    text, err = capsys.readouterr()
    assert code == 2
    assert len(err.splitlines()) == 1, err
    assert "move.duration = 'shortest'" in err
    assert "Traceback" not in err
    assert text == ""
    assert not out.exists() or not any(out.iterdir())


def test_optimal_on_a_compensated_moving_vessel_is_refused() -> None:
    sc = load_scenario(
        REPO / "examples" / "stewart.toml",
        ['planner.method="payload"', 'control.compensation="feedforward"',
         "move.distance=1.0", "move.duration='shortest'", "planner.timing='optimal'"],
    )  # fmt: skip
    assert sc.vessel.moves
    with pytest.raises(AntiswingError, match="plans on a still base"):
        plan(sc)


def test_optimal_through_too_many_waypoints_is_refused_up_front() -> None:
    """Issue 17 part 3 #4: 1000 waypoints ran for 13.5 min at 4.4 GB; now refused at once."""
    n = timing.MAX_OPTIMAL_WAYPOINTS + 1  # along the two waypoints' line, a little wavy
    line = np.linspace(WAYPOINTS["move"]["waypoints"][0], WAYPOINTS["move"]["waypoints"][1], n)
    many = (line + 0.01 * np.outer(np.arange(n) % 2, [0.0, 0.0, 1.0])).tolist()
    d = {**WAYPOINTS, "move": {**WAYPOINTS["move"], "waypoints": many, "hoist_m": 0.0}}
    with pytest.raises(AntiswingError, match="takes at most 10 waypoints, got 11"):
        plan(scenario_from_dict(d))


def test_optimal_stops_at_its_time_limit(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(timing, "OPTIMAL_TIME_LIMIT_S", 0.2)
    with pytest.raises(AntiswingError, match=r"within its time limit of 0\.2 s"):
        plan(with_timing(PAPER, "optimal", LINE))
