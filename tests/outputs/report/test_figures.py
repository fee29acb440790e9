"""The report's figures and the kinematics they draw."""

from __future__ import annotations

import numpy as np
import pytest

from antiswing.checks.validation import PLOT_PERIODS, ValidationResult
from antiswing.models.kinematics import crane_points, tcp_position
from antiswing.outputs.report.figures import fig_joints, fig_validation
from antiswing.outputs.report.tables import joint_usage
from antiswing.planning.planner import plan
from antiswing.planning.scenario import Scenario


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
