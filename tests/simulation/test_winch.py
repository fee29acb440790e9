"""The MuJoCo winch check (``simulation.winch``, ``checks.payload_validation``): it passes a
payload plan with hoisting on both presets, and it fails a plan replayed on the wrong cable."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from antiswing.checks.payload_validation import validate_payload
from antiswing.models.kinematics import tcp_motion
from antiswing.planning.payload_path import design_payload_move, references_of
from antiswing.planning.planner import plan
from antiswing.planning.scenario import load_scenario, scenario_from_dict
from antiswing.simulation.winch import simulate_winch

REPO = Path(__file__).resolve().parents[2]


@pytest.mark.parametrize(
    "source",
    [
        {"planner": {"method": "payload"}, "move": {"slew_deg": 90.0, "hoist_m": 0.3,
                                                    "duration": 5.0}},
        REPO / "examples" / "slew-and-lower.toml",
    ],
    ids=["paper-arc-hoist", "offshore-slew-and-lower"],
)  # fmt: skip
def test_mujoco_payload_follows_the_designed_path_on_a_winch(source: object) -> None:
    sc = load_scenario(source) if isinstance(source, Path) else scenario_from_dict(source)
    p = plan(sc)
    v = validate_payload(p)
    assert v.path_max_error_m < 1e-2
    assert v.rest_max_error_m < 1e-3
    assert v.residual_swing_deg < 0.1
    # the winch did pay out the cable
    assert v.sim.cable_length[-1] - v.sim.cable_length[0] == pytest.approx(sc.move.hoist, abs=1e-4)


def test_the_winch_check_fails_a_plan_on_a_fixed_cable() -> None:
    """The same TCP motion with the winch held: MuJoCo's payload leaves the path and swings."""
    sc = scenario_from_dict(
        {
            "planner": {"method": "payload"},
            "move": {"slew_deg": 90.0, "hoist_m": 0.3, "duration": 3.0},
        }
    )
    p = plan(sc)
    mv = p.payload_move
    assert mv is not None
    t = np.linspace(0.0, mv.duration, 3001)
    d = design_payload_move(mv, t)
    jt = references_of(sc)(d.trajectory())
    m = tcp_motion(sc.crane, jt.q, jt.qd, jt.qdd)
    z = np.zeros_like(d.l)
    sim = simulate_winch(t, m.r, m.v, m.a, np.full_like(d.l, d.l[0]), z, z, payload_mass=1.0,
                         gravity=sc.gravity, settle_time=2.0)  # fmt: skip
    residual = math.degrees(float(sim.swing[t.size :].max()))
    assert residual > 0.1
    assert np.linalg.norm(sim.payload[: t.size] - d.y.p, axis=1).max() > 0.2
