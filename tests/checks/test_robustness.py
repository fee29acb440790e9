"""Tests of antiswing.checks.robustness: the residual swing when the cable is not as long as
planned."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.interpolate import CubicSpline

from antiswing.checks.robustness import RobustnessResult, replay_residual_swing, robustness
from antiswing.errors import AntiswingError
from antiswing.planning.planner import plan, plan_line
from antiswing.planning.problem import LINE_METHODS
from antiswing.planning.scenario import load_scenario

REPO = Path(__file__).resolve().parents[2]

PAPER = str(Path(__file__).resolve().parents[2] / "examples" / "paper.toml")


@pytest.fixture(scope="module")
def result() -> RobustnessResult:
    return robustness(load_scenario(PAPER))


def test_grid_is_minus_to_plus_twenty_percent_for_every_method(result: RobustnessResult) -> None:
    np.testing.assert_allclose(result.errors_pct, np.linspace(-20.0, 20.0, 9))
    # the minimax robust design plans the paper's 3 s (wherever exact does)
    assert list(result.residual_swing_deg) == list(LINE_METHODS)
    assert result.failed == {}
    assert result.notes == {}
    for m in result.residual_swing_deg:
        vals = result.residual_swing_deg[m]
        assert vals.shape == (9,)
        assert np.all(np.isfinite(vals))
        assert np.all(vals >= 0)
    assert result.nominal_cable_length_m == 1.0
    # within its +-10 % band it leaves less than exact, at the same 3 s
    band = slice(2, 7)
    assert (
        result.residual_swing_deg["robust"][band].max()
        < result.residual_swing_deg["exact"][band].max()
    )


def test_first_order_robust_is_planned_at_its_shortest_duration() -> None:
    """With planner.robust.tolerance = 0 (the first-order design) robust needs 3.061 s: it is
    planned at that duration, and the result says so."""
    res = robustness(
        load_scenario(PAPER, ["planner.robust.tolerance=0"]), methods=["exact", "robust"]
    )
    assert list(res.residual_swing_deg) == ["exact", "robust"]
    assert res.failed == {}
    assert res.durations_s == {"exact": 3.0, "robust": pytest.approx(3.061)}
    assert "planned at its shortest feasible duration, 3.061 s" in res.notes["robust"]


@pytest.mark.parametrize("method", ["quintic", "zv", "zvd", "exact"])
def test_zero_error_equals_the_plans_residual(result: RobustnessResult, method: str) -> None:
    p = plan(load_scenario(PAPER), method)  # type: ignore[arg-type]
    at_zero = result.residual_swing_deg[method][4]
    assert at_zero == pytest.approx(p.metrics.residual_swing_deg, rel=1e-9, abs=1e-12)


def test_zero_error_is_close_to_the_plans_residual_for_paper(result: RobustnessResult) -> None:
    """``paper`` is closed loop in the plan, replayed open loop from interpolated half steps:
    the two residuals agree to the replay's interpolation error (about 1e-4 deg here), not to
    rounding. Both include stopping the TCP, still drifting at the end of the motion
    (``docs/metrics.md``): about 0.017 deg, above the objective's 0.01 deg."""
    p = plan(load_scenario(PAPER), "paper")
    at_zero = result.residual_swing_deg["paper"][4]
    assert at_zero == pytest.approx(p.metrics.residual_swing_deg, abs=2e-4)
    assert 0.01 < at_zero < 0.02


def test_quintic_residual_is_large_and_the_shapers_beat_it(result: RobustnessResult) -> None:
    r = result.residual_swing_deg
    assert np.all(r["quintic"] > 5.0)
    # at the nominal length every swing-suppressing method is far below the quintic
    for m in ("paper", "zv", "zvd", "exact"):
        assert r[m][4] < 0.1
    # ZVD is the robust shaper: below ZV everywhere off nominal
    off = np.arange(9) != 4
    assert np.all(r["zvd"][off] < r["zv"][off])
    # the residual grows with the error for the exact design (it cancels one length only)
    assert np.all(np.diff(r["exact"][:5]) < 0)
    assert np.all(np.diff(r["exact"][4:]) > 0)


def test_replay_matches_an_independent_integration() -> None:
    sc = load_scenario(PAPER)
    lp = plan_line(sc.line_problem(), "exact")
    true_length = 1.15
    got = replay_residual_swing(lp, true_length)
    g = 9.81
    t_half = np.arange(lp.sdd_half.size) * (lp.dt / 2)
    accel = CubicSpline(t_half, lp.sdd_half)

    def rhs(t: float, x: np.ndarray) -> list[float]:
        a = float(accel(t))
        return [x[1], -(a * math.cos(x[0]) + g * math.sin(x[0])) / true_length]

    sol = solve_ivp(rhs, (0.0, t_half[-1]), [0.0, 0.0], method="DOP853", rtol=1e-11, atol=1e-13)
    th, thd = sol.y[:, -1]
    # amplitude of the free pendulum from its energy
    expect = math.acos(1 - (true_length * thd**2 / 2 + g * (1 - math.cos(th))) / g)
    assert got == pytest.approx(expect, rel=1e-4)
    assert math.degrees(got) > 1.0  # a 15 % error leaves a visible swing


def test_custom_errors_and_methods_and_progress() -> None:
    calls: list[tuple[int, int]] = []
    res = robustness(
        load_scenario(PAPER),
        errors_pct=[-10.0, 0.0, 10.0],
        methods=["quintic", "exact"],
        progress=lambda done, total: calls.append((done, total)),
    )
    assert calls == [(k, 6) for k in range(1, 7)]
    assert list(res.residual_swing_deg) == ["quintic", "exact"]
    doc = json.loads(json.dumps(res.to_dict()))
    assert doc["errors_pct"] == [-10.0, 0.0, 10.0]
    assert len(doc["residual_swing_deg"]["exact"]) == 3
    table = res.table().splitlines()
    assert len(table) == 5
    assert table[0].startswith("Residual swing (deg)")  # a title with the units
    assert "1 m cable" in table[0]
    assert "error %" in table[1]
    assert "quintic" in table[1]
    assert "exact" in table[1]
    assert doc["notes"] == {}


def test_the_robust_column_is_the_replay_of_the_robust_plan(
    result: RobustnessResult,
) -> None:
    """The robust column is the replay of the robust plan of the scenario's move."""
    sc = load_scenario(PAPER)
    lp = plan_line(sc.line_problem(), "robust")
    for i, e in enumerate(result.errors_pct):
        got = math.degrees(replay_residual_swing(lp, 1.0 + e / 100.0))
        assert result.residual_swing_deg["robust"][i] == pytest.approx(got, rel=1e-12)
    # robust is the flattest across the errors of the methods that cancel the nominal swing
    spread = {m: float(np.ptp(v)) for m, v in result.residual_swing_deg.items()}
    assert spread["robust"] < spread["exact"]
    assert "robust*" not in result.table()  # planned at the scenario's 3 s


@pytest.mark.parametrize("errs", [[], [-100.0], [math.nan], [[1.0, 2.0]]])
def test_bad_error_grids_raise(errs: list[float]) -> None:
    with pytest.raises(ValueError, match="errors_pct"):
        robustness(load_scenario(PAPER), errors_pct=errs, methods=["quintic"])


def test_through_tcp_waypoints_the_study_replays_the_path_in_3d() -> None:
    """On a TCP waypoint path the study plans each line method along the path and replays it
    in 3-D: at the planned cable it gives the plan's own residual swing (its 3-D replay);
    it was the straight line's study, of a move the scenario does not make."""
    from antiswing.planning.planner import plan
    from antiswing.planning.scenario import scenario_from_dict

    waypoints = [[-1.10, -1.00, 1.90], [-1.40, -0.30, 1.90], [-1.50, 0.10, 1.60]]
    sc = scenario_from_dict(
        {"move": {"path": "waypoints", "waypoints": waypoints, "duration": 5.0}}
    )
    res = robustness(sc, errors_pct=[-10.0, 0.0, 10.0], methods=["zvd", "exact"])
    line = robustness(
        scenario_from_dict({"move": {"distance": sc.distance, "duration": 5.0}}),
        errors_pct=[0.0],
        methods=["exact"],
    )
    for m in ("zvd", "exact"):
        own = plan(sc, m).metrics.residual_swing_deg
        assert res.residual_swing_deg[m][1] == pytest.approx(own, rel=1e-9), m
    assert res.residual_swing_deg["exact"][1] > 1.0  # the bent path swings (7.01 deg)
    assert line.residual_swing_deg["exact"][0] < 1e-6  # the straight line does not


def test_payload_paths_are_refused() -> None:
    from antiswing.planning.scenario import load_scenario

    sc = load_scenario(REPO / "examples" / "slew-and-lower.toml")
    with pytest.raises(AntiswingError, match="replays the line methods' plans"):
        robustness(sc, methods=["exact"])
