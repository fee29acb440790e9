"""The ``payload`` method on a moving vessel (``examples/stewart.toml``, docs/vessel.md).

With feedforward compensation the payload's path is designed in the world frame: it starts
below the world TCP at A, arcs turn about the slew axis where it is at ``t = 0``, the joint
references take the world TCP into the base frame, and the replay hangs the pendulum from the
world TCP ``b + R FK(q)``. Held here against the world TCP recomputed from the joint angles and
the base pose, and against a second replay (``second_replay``: a cubic spline of that world TCP
and scipy's ``solve_ivp``). Without compensation the references are those of the same move on a
still base, and the vessel swings the payload.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from test_payload_path import MM, assert_meets_objective, second_replay

from antiswing.models.vessel import FileMotion, Vessel
from antiswing.planning.planner import Plan, plan
from antiswing.planning.scenario import Scenario, load_scenario
from antiswing.planning.trajectory import world_tcp

REPO = Path(__file__).resolve().parents[2]
#: Short moves on the Stewart platform, at a coarse output rate.
MOVES = {
    "line": ["move.distance=1.0", "move.duration=2.0"],
    "arc": ['move.path="arc"', "move.slew_deg=45.0", "move.duration=3.0"],
}


def stewart(move: str, compensation: str) -> Scenario:
    return load_scenario(
        REPO / "examples" / "stewart.toml",
        ['planner.method="payload"', "output.rate_hz=50.0",
         f'control.compensation="{compensation}"', *MOVES[move]],
    )  # fmt: skip


@pytest.mark.parametrize("move", list(MOVES))
def test_feedforward_payload_follows_the_world_path(move: str) -> None:
    sc = stewart(move, "feedforward")
    assert sc.vessel.moves
    p = plan(sc)
    assert_meets_objective(p)  # library replay: on the path within 1 mm, < 0.01 deg after
    tr = p.trajectory
    assert tr.payload is not None
    # the payload starts hanging below the world TCP at A, not below the base-frame one
    hang = np.array([0.0, 0.0, sc.cable_length])
    np.testing.assert_allclose(tr.payload[0], sc.r_start_world - hang, atol=1e-12)
    assert np.linalg.norm(sc.r_start_world - sc.r_start) > 0.01
    # the joints compensate: b + R FK(q) at the output samples is the designed world TCP
    rw = world_tcp(sc.crane, p.joints.q, sc.vessel.base_state(tr.t))
    assert np.abs(rw - tr.r).max() < 1e-9
    assert p.metrics.tcp_world_max_error_m is not None
    assert p.metrics.tcp_world_max_error_m < 1e-9
    assert p.metrics.tcp_speed_at_tf_m_s < 1e-9  # still in the world at T
    # a second replay from the world TCP alone agrees
    assert second_replay(p) < MM
    if move == "arc":  # about the slew axis's world position at t = 0, world +z
        c = sc.vessel.base_state([0.0]).to_world(sc.crane.link_points[0])[0]
        rad = np.hypot(tr.payload[:, 0] - c[0], tr.payload[:, 1] - c[1])
        np.testing.assert_allclose(rad, rad[0], rtol=1e-12)
        np.testing.assert_allclose(tr.payload[:, 2], tr.payload[0, 2], atol=1e-12)


def still_base_plan(sc: Scenario) -> Plan:
    return plan(replace(sc, vessel=Vessel()))


@pytest.mark.parametrize("move", list(MOVES))
def test_without_compensation_the_vessel_swings_the_payload(move: str) -> None:
    sc = stewart(move, "none")
    p = plan(sc)
    fixed = still_base_plan(sc)
    # the references of the same move on a still base
    np.testing.assert_allclose(p.joints.q, fixed.joints.q, rtol=0, atol=1e-12)
    assert fixed.success, fixed.message
    m = p.metrics
    # what the vessel does: the world TCP leaves the design, the payload its path, and it swings
    assert m.tcp_world_max_error_m is not None
    assert m.tcp_world_max_error_m > 0.05
    assert m.payload_path_max_error_m is not None
    assert m.payload_path_max_error_m > 0.05
    assert m.residual_swing_deg > 0.5
    assert not p.success
    # the second replay (world TCP from b + R FK(q), splined) sees the same departure
    assert second_replay(p) == pytest.approx(m.payload_path_max_error_m, abs=MM)


def test_without_compensation_the_hold_ends_with_a_motion_log() -> None:
    # the stewart motion recorded for the move and 5 s after it: shorter than the replay's hold
    # (10 swing periods, 20 s); the hold stops at the log's end, and the swing is as with the
    # harmonic motion over those 5 s
    sc = stewart("line", "none")
    t = np.arange(0.0, sc.duration + 5.0 + 1e-9, 0.01)
    log = Vessel(FileMotion(t, sc.vessel.motion.dofs(t).x), sc.vessel.crane_position)
    p = plan(replace(sc, vessel=log))
    assert p.line.t_hold[-1] == pytest.approx(t[-1])
    harmonic = plan(sc)
    assert p.metrics.payload_path_max_error_m == pytest.approx(
        harmonic.metrics.payload_path_max_error_m, abs=MM
    )
    upto = harmonic.line.t_hold <= t[-1]
    peak = float(np.degrees(harmonic.line.theta_hold[upto]).max())
    assert p.metrics.residual_swing_deg == pytest.approx(peak, abs=0.02)


def test_feedforward_on_the_north_sea() -> None:
    # the offshore preset in an irregular sea (RAOs), a 3 m line of the payload in 8 s
    sc = load_scenario(
        REPO / "examples" / "north-sea.toml",
        ['planner.method="payload"', "move.distance=3.0", "move.duration=8.0",
         "output.rate_hz=20.0"],
    )  # fmt: skip
    assert sc.vessel.moves
    assert sc.control.compensation == "feedforward"
    p = plan(sc)
    assert_meets_objective(p)
    assert second_replay(p) < MM


@pytest.mark.parametrize("method", ["exact", "payload"])
def test_the_deck_heaves_under_a_compensated_move(method: str) -> None:
    """With feedforward compensation the payload holds its world path while the deck heaves
    under it: ``limits.deck_height`` (base frame) is checked at every sample, not only at rest.
    The paper crane's payload hangs 0.16 m above a deck at 0.5 m; a 0.1 m heave leaves it clear,
    a 0.3 m heave brings the deck 0.14 m above the payload's lowest point."""
    from antiswing.errors import AntiswingError

    def case(heave: float) -> Scenario:
        return load_scenario(
            REPO / "examples" / "stewart.toml",
            [
                f"vessel.harmonic.amplitude=[0, 0, {heave}, 0, 0, 0]",
                "limits.deck_height=0.5",
                f'planner.method="{method}"',
            ],
        )

    assert plan(case(0.1)).success
    lowest = {
        "exact": r"TCP comes down to z = 1\.360 m",
        "payload": r"payload goes down to z = 0\.360 m",
    }
    with pytest.raises(AntiswingError, match=lowest[method] + r" in the moving base frame.*deck"):
        plan(case(0.3))
