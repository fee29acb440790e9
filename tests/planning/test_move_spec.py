"""Scenario keys of issue 10 (``planning.move_spec``): ``move.to``, ``start.r``, the path."""

from __future__ import annotations

import numpy as np
import pytest

from antiswing.errors import ScenarioError
from antiswing.models.inverse_kinematics import ik_all
from antiswing.models.kinematics import tcp_position
from antiswing.planning.planner import plan
from antiswing.planning.scenario import scenario_from_dict

Q_DEFAULT = np.radians([-50.0, 60.0, -60.0])


def test_move_to_is_the_tcp_target_of_a_line_method_and_the_payload_target_of_payload() -> None:
    to = [-1.5, 0.5, 1.5]
    ex = plan(scenario_from_dict({"move": {"to": to, "duration": 4.0}}))
    np.testing.assert_allclose(ex.trajectory.r[-1], to, atol=1e-9)
    pa = plan(scenario_from_dict({"planner": {"method": "payload"},
                                  "move": {"to": to, "duration": 4.0}}))  # fmt: skip
    assert pa.trajectory.payload is not None
    np.testing.assert_allclose(pa.trajectory.payload[-1], to, atol=1e-9)
    assert pa.metrics.final_position_error_m < 1e-3


def test_start_r_picks_the_branch_within_limits_nearest_the_default_posture() -> None:
    q = np.radians([-30.0, 40.0, -80.0])
    r = tcp_position(scenario_from_dict({}).crane, q)
    sc = scenario_from_dict({"start": {"r": r.tolist()}})
    np.testing.assert_allclose(sc.q_start, q, atol=1e-9)
    assert sc.move.start_branch is not None
    # it is the nearest of the branches that exist
    sols = ik_all(sc.crane, r).q[:, 0, :]
    d = [np.linalg.norm(s - Q_DEFAULT) for s in sols if np.all(np.isfinite(s))]
    assert np.linalg.norm(sc.q_start - Q_DEFAULT) == pytest.approx(min(d), abs=1e-9)


def test_path_follows_the_keys_given() -> None:
    assert scenario_from_dict({"move": {"slew_deg": 30.0}}).move.path == "arc"
    assert scenario_from_dict({"move": {"waypoints": [[-1.0, -1.0, 0.7]]}}).move.path == "waypoints"
    assert scenario_from_dict({}).move.path == "line"
    with pytest.raises(ScenarioError, match=r"move\.slew_deg is for"):
        scenario_from_dict({"move": {"path": "line", "slew_deg": 30.0}})
    with pytest.raises(ScenarioError, match=r"needs move\.slew_deg"):
        scenario_from_dict({"move": {"path": "arc"}})


def test_a_hoist_pays_out_at_most_the_longest_cable() -> None:
    """Issue 17 part 3.11: ``move.hoist_m = 1e5`` was accepted (a 100 km cable), refused only
    later by the deck check; the cable after the hoist is bounded as ``payload.cable_length``."""
    sc = scenario_from_dict({"planner": {"method": "payload"}, "payload": {"cable_length": 150.0},
                             "move": {"hoist_m": 50.0}})  # fmt: skip
    assert sc.move.hoist == 50.0
    with pytest.raises(ScenarioError, match=r"of 200\.001 m; it must stay at most 200 m long$"):
        scenario_from_dict({"planner": {"method": "payload"}, "payload": {"cable_length": 150.0},
                            "move": {"hoist_m": 50.001}})  # fmt: skip
