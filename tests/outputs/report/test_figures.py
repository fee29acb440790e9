"""The report's figures and the kinematics they draw."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from antiswing.checks.validation import PLOT_PERIODS, ValidationResult
from antiswing.models.kinematics import crane_points, tcp_position
from antiswing.outputs.plots import planned_path, plot_motion
from antiswing.outputs.report.figures import fig_animation, fig_joints, fig_motion, fig_validation
from antiswing.outputs.report.tables import fmt, joint_usage, scenario_tables
from antiswing.planning.planner import plan
from antiswing.planning.scenario import Scenario, load_scenario, scenario_from_dict


def test_crane_points_follow_the_product_of_exponentials(paper: Scenario) -> None:
    crane = paper.crane
    rng = np.random.default_rng(1)
    q = rng.uniform(crane.q_min, crane.q_max, size=(50, crane.n_joints))
    pts = crane_points(crane, q)
    assert pts.shape == (50, crane.n_joints + 1, 3)
    np.testing.assert_allclose(pts[:, -1], tcp_position(crane, q), atol=1e-12)
    # the first joint point lies on the first axis: it does not move
    np.testing.assert_allclose(pts[:, 0], np.broadcast_to(crane.link_points[0], (50, 3)))
    # link lengths are rigid
    lengths = np.linalg.norm(np.diff(pts, axis=1), axis=2)
    home = np.linalg.norm(np.diff(crane_points(crane, np.zeros(crane.n_joints)), axis=0), axis=1)
    np.testing.assert_allclose(lengths, np.broadcast_to(home, lengths.shape), atol=1e-12)
    with pytest.raises(ValueError, match="shape"):
        crane_points(crane, np.zeros(crane.n_joints + 1))


# ----------------------------------------------------------------------------------------------


def test_joint_figure_draws_each_limit_and_the_share_used(paper: Scenario) -> None:
    p = plan(paper, "exact")
    usage = joint_usage(p)
    fig = fig_joints(p, usage)
    c = paper.crane
    # dotted limit lines: q_min, q_max (panel 1), +-qd_max (2), +-qdd_max (3), deg
    ys = {
        (shape.yref, round(float(shape.y0), 6))
        for shape in fig.layout.shapes
        if shape.y0 == shape.y1
    }
    for i in range(c.n_joints):
        for yref, y in (
            ("y", c.q_min[i]),
            ("y", c.q_max[i]),
            ("y2", c.qd_max[i]),
            ("y2", -c.qd_max[i]),
            ("y3", c.qdd_max[i]),
            ("y3", -c.qdd_max[i]),
        ):
            assert (yref, round(float(np.degrees(y)), 6)) in ys, (i, yref, y)
    # the legend says how much of each limit is used
    names = [tr.name for tr in fig.data if tr.showlegend]
    assert len(names) == c.n_joints
    for name, u in zip(names, usage, strict=True):
        assert f"speed {u.speed_pct:.3g} %" in name, name
        assert f"acceleration {u.accel_pct:.3g} %" in name, name
        assert f"position {u.position_pct:.3g} %" in name, name


def test_validation_figure_puts_model_and_mujoco_on_one_plot_over_an_error_panel(
    paper_validation: ValidationResult,
) -> None:
    v = paper_validation
    fig = fig_validation(v)
    by_name = {tr.name: tr for tr in fig.data}
    model, mujoco = by_name["in-plane, model"], by_name["in-plane, MuJoCo"]
    assert model.yaxis == mujoco.yaxis == "y"  # one plot
    err = by_name["swing error, MuJoCo - model"]
    assert err.yaxis == "y2"  # the panel below it
    np.testing.assert_allclose(np.asarray(err.y), np.asarray(mujoco.y) - np.asarray(model.y))
    assert by_name["TCP error"].yaxis == "y3"
    # the time axis: the move and a few periods, not the whole ten-period settle
    t_end = float(np.max(model.x))
    period = v.plan.scenario.pendulum.damped_period
    assert t_end == pytest.approx(v.window_end_s, abs=2 * v.sim.timestep_s)
    assert v.window_end_s == pytest.approx(v.sim.motion_end_s + PLOT_PERIODS * period)
    assert v.window_end_s < float(v.sim.t[-1]) - 5 * period


# ----------------------------------------------------------------------------------------------
# the path planned, not the default line (issue 17 part 2, item 3)
# ----------------------------------------------------------------------------------------------

EXAMPLES = Path(__file__).resolve().parents[3] / "examples"
TCP_WAYPOINTS = [[-1.10, -1.00, 1.90], [-1.40, -0.30, 1.90], [-1.50, 0.10, 1.60]]


def _grey_lines(fig: Any) -> tuple[list[float], list[float]]:
    """The x of the vertical and the y of the horizontal reference lines of a plotly figure."""
    shapes = [sh for sh in fig.layout.shapes if sh.type == "line"]
    xs = [float(sh.x0) for sh in shapes if sh.x0 == sh.x1 and sh.xref != "paper"]
    ys = [float(sh.y0) for sh in shapes if sh.y0 == sh.y1 and sh.yref != "paper"]
    return xs, ys


@pytest.mark.parametrize(
    ("source", "kind", "subject", "end"),
    [
        ("waypoints.toml", "waypoints", "payload", [-1.5, 0.1, 0.6]),
        ("slew-and-lower.toml", "arc", "payload", None),
        ("tcp-waypoints", "waypoints", "TCP", TCP_WAYPOINTS[-1]),
    ],
)
def test_figures_and_tables_show_the_path_planned(
    source: str, kind: str, subject: str, end: list[float] | None
) -> None:
    """An arc or a waypoint move was shown as the default line ("3 m in 3 s", a target line at
    3 m, B unslewed); now as planned: its kind, length, duration and end point."""
    if source == "tcp-waypoints":
        move = {"path": "waypoints", "waypoints": TCP_WAYPOINTS, "duration": 5.0}
        sc = scenario_from_dict({"move": move, "planner": {"method": "exact"}})
    else:
        sc = load_scenario(EXAMPLES / source)
    p = plan(sc)
    path = planned_path(p)
    assert (path.kind, path.subject) == (kind, subject)
    assert path.length_m == pytest.approx(p.samples["s"][-1], rel=1e-9)
    assert abs(path.length_m - sc.distance) > 0.5  # not the default line's 3 m
    assert path.duration_s == p.metrics.duration_s
    if end is not None:
        np.testing.assert_allclose(path.end, end, atol=1e-9)
    else:  # the arc slews the payload by 90 deg counter-clockwise about the slew axis
        a, b = path.start[:2], path.end[:2]
        assert math.degrees(math.atan2(a[0] * b[1] - a[1] * b[0], a @ b)) == pytest.approx(90.0)
        assert path.slew_deg == 90.0
        assert path.hoist_m == 5.0
    b_text = ", ".join(f"{x:.3g}" for x in path.end)
    assert f"{path.length_m:.4g} m in {path.duration_s:.4g} s to ({b_text}) m" in path.describe()

    xs, ys = _grey_lines(fig_motion(sc, {p.method: p}))
    assert ys == [pytest.approx(path.length_m)]
    assert xs == [pytest.approx(path.duration_s)] * 3
    title = plot_motion([p]).axes[0].get_title()
    assert f"{subject} {'arc of 90 deg' if kind == 'arc' else kind}, " in title
    assert f"{path.length_m:.4g} m in {path.duration_s:.4g} s" in title
    html = scenario_tables(sc, path)
    assert f"{subject} target B (end of the {kind}), m" in html
    assert fmt([round(float(x), 4) for x in path.end]) in html
    assert fmt([round(float(x), 4) for x in sc.r_end]) not in html  # the unslewed default B
    marks = [tr for tr in fig_animation(sc, p).data if tr.name == f"A, B ({subject})"]
    np.testing.assert_allclose([marks[0].x[1], marks[0].y[1], marks[0].z[1]], path.end)


def test_a_line_keeps_its_p_d_t_f_and_b(paper: Scenario) -> None:
    p = plan(paper, "exact")
    path = planned_path(p)
    assert (path.kind, path.subject, path.length_m, path.duration_s) == ("line", "TCP", 3.0, 3.0)
    np.testing.assert_array_equal(path.end, paper.r_end)
    assert path.describe() == "TCP line, 3 m in 3 s to (-2.38, 1.45, 1.66) m"
