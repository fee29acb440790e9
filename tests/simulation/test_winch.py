"""The MuJoCo check of ``payload`` plans (``simulation.winch``, ``checks.payload_validation``):
the crane's own model (its hinge joints), the cable on a winch (a slide joint along it), the
vessel under it where one moves. It passes plans with hoisting on both presets, over waypoints
and on a moving vessel; it fails a plan replayed on a fixed cable; without compensation the
vessel swings MuJoCo's payload as it swings the library's independent replay."""

from __future__ import annotations

import json
import math
from dataclasses import replace
from pathlib import Path

import mujoco
import numpy as np
import pytest

from antiswing.checks.payload_validation import validate_payload
from antiswing.errors import AntiswingError, SimulationDivergedError
from antiswing.models.kinematics import tcp_position
from antiswing.planning.payload_path import design_payload_move, references_of, replay_payload
from antiswing.planning.planner import Plan, plan
from antiswing.planning.scenario import Scenario, load_scenario, scenario_from_dict
from antiswing.simulation.mujoco import build_mjcf
from antiswing.simulation.mujoco.model import WINCH_JOINT
from antiswing.simulation.winch import simulate_winch, winch_mjcf

REPO = Path(__file__).resolve().parents[2]
PAPER_ARC = {"planner": {"method": "payload"},
             "move": {"slew_deg": 90.0, "hoist_m": 0.3, "duration": 5.0}}  # fmt: skip


def stewart(compensation: str) -> Scenario:
    """A 45 deg arc paying out 0.3 m on the Stewart platform (harmonic roll, pitch, heave)."""
    return load_scenario(
        REPO / "examples" / "stewart.toml",
        ['planner.method="payload"', "output.rate_hz=50.0",
         f'control.compensation="{compensation}"', 'move.path="arc"', "move.slew_deg=45.0",
         "move.hoist_m=0.3", "move.duration=3.0"],
    )  # fmt: skip


SOURCES = {
    "paper-arc-hoist": lambda: scenario_from_dict(PAPER_ARC),
    "offshore-slew-and-lower": lambda: load_scenario(REPO / "examples" / "slew-and-lower.toml"),
    "paper-waypoints": lambda: load_scenario(REPO / "examples" / "waypoints.toml"),
    "stewart-arc-hoist-feedforward": lambda: stewart("feedforward"),
}


@pytest.mark.parametrize("case", list(SOURCES))
def test_mujoco_crane_payload_follows_the_designed_path(case: str) -> None:
    sc = SOURCES[case]()
    p = plan(sc)
    assert p.success, p.message
    v = validate_payload(p)
    assert v.path_max_error_m < 1e-2  # the goals of issue 10
    assert v.rest_max_error_m < 1e-3
    assert v.residual_swing_deg < 0.1
    # what was driven: the winch paid out the hoist, the crane's hinges followed the references
    sim, k = v.sim, v.move_samples
    assert sim.cable_length[-1] - sim.cable_length[0] == pytest.approx(sc.move.hoist, abs=1e-4)
    jt = p.joints_at(1.0 / (sim.t[1] - sim.t[0]))
    np.testing.assert_allclose(sim.q[:k], jt.q, atol=1e-4)
    assert v.tcp_max_error_m < 1e-4
    assert v.to_dict()["vessel_moves"] is sc.vessel.moves


def test_the_check_fails_a_plan_on_a_fixed_cable() -> None:
    """The same joint references with the winch held: MuJoCo's payload leaves the path and
    swings."""
    sc = scenario_from_dict({**PAPER_ARC, "move": {**PAPER_ARC["move"], "duration": 3.0}})
    p = plan(sc)
    mv = p.payload_move
    assert mv is not None
    t = np.linspace(0.0, mv.duration, 3001)
    d = design_payload_move(mv, t)
    jt = references_of(sc)(d.trajectory())
    tail = 2000  # 2 s held still after the move
    hold = np.repeat(jt.q[-1:], tail, axis=0)
    zq = np.zeros_like(hold)
    sim = simulate_winch(
        sc.crane, np.arange(t.size + tail) * 1e-3, np.vstack([jt.q, hold]),
        np.vstack([jt.qd, zq]), np.vstack([jt.qdd, zq]), np.full(t.size + tail, d.l[0]),
        np.zeros(t.size + tail), np.zeros(t.size + tail), payload_mass=1.0, gravity=sc.gravity,
    )  # fmt: skip
    assert np.ptp(sim.cable_length) < 1e-5  # held, to the tracking error
    assert math.degrees(float(sim.swing[t.size :].max())) > 0.1
    assert np.linalg.norm(sim.payload[: t.size] - d.y.p, axis=1).max() > 0.2


def test_without_compensation_mujoco_and_the_replay_swing_alike() -> None:
    """On the Stewart platform without compensation the vessel swings the payload off its path
    by about 0.1 m: the check says so, and MuJoCo's payload is the library's independent replay
    (the variable-length 3-D pendulum, models.spherical) to 1e-5 m."""
    sc = stewart("none")
    p = plan(sc)
    assert not p.success
    v = validate_payload(p)
    assert v.path_max_error_m > 5e-2
    assert p.payload_move is not None
    rp = replay_payload(sc.crane, p.payload_move, sc.q_start, joints=references_of(sc),
                        vessel=sc.vessel, compensation="none")  # fmt: skip
    mj = np.column_stack([np.interp(rp.t, v.sim.t, v.sim.payload[:, i]) for i in range(3)])
    gap = float(np.linalg.norm(mj - rp.payload, axis=1).max())
    assert gap < 1e-5  # measured 9e-7 m, with the payload 0.116 m off its path
    assert v.path_max_error_m == pytest.approx(rp.max_error, rel=1e-3)


def test_divergence_is_a_named_error() -> None:
    """A computed-torque feedback far beyond what the step resolves (Kp dt^2 = 25)."""
    sc = scenario_from_dict(PAPER_ARC)
    p = plan(sc)
    mv = p.payload_move
    assert mv is not None
    t = np.arange(1001) * 1e-3
    d = design_payload_move(mv, t)
    jt = references_of(sc)(d.trajectory())
    jt_q = jt.q + 1e-3  # start off the references, so the feedback acts
    with pytest.raises(SimulationDivergedError, match="diverged at t = "):
        simulate_winch(sc.crane, t, jt_q, jt.qd, jt.qdd, d.l, d.ld, d.ldd, payload_mass=1.0,
                       gravity=sc.gravity, bandwidth=5000.0)  # fmt: skip


def test_the_winch_model_is_the_crane_model_with_a_winch() -> None:
    """The winch model is build_mjcf's crane (same bodies, hinges by the crane's joint names),
    the payload at the cable's length below the TCP, the winch's position the cable length;
    without ``winch`` the model is unchanged (the line methods' check)."""
    sc = scenario_from_dict({})
    crane = sc.crane
    xml = winch_mjcf(crane, cable_length=1.7, payload_mass=3.0, timestep=1e-3, gravity=9.81)
    plain = build_mjcf(crane, cable_length=1.7, payload_mass=3.0)
    assert "winch" not in plain
    m = mujoco.MjModel.from_xml_string(xml)
    mp = mujoco.MjModel.from_xml_string(plain)
    for name in crane.joint_names:
        assert m.joint(name).type == mujoco.mjtJoint.mjJNT_HINGE
        np.testing.assert_allclose(m.joint(name).axis, mp.joint(name).axis)
    assert m.joint(WINCH_JOINT).type == mujoco.mjtJoint.mjJNT_SLIDE
    data = mujoco.MjData(m)
    q = np.radians([20.0, 40.0, -30.0])
    for i, name in enumerate(crane.joint_names):
        data.qpos[m.joint(name).qposadr[0]] = q[i]
    data.qpos[m.joint(WINCH_JOINT).qposadr[0]] = 2.5
    mujoco.mj_forward(m, data)
    ball = m.joint("payload").qposadr[0]  # the cable vertical: the ball undoes the link's turn
    mujoco.mju_negQuat(
        data.qpos[ball : ball + 4], data.xquat[m.body_parentid[m.body("payload").id]]
    )
    mujoco.mj_forward(m, data)
    tcp, pay = data.site_xpos[m.site("tcp").id], data.site_xpos[m.site("payload").id]
    np.testing.assert_allclose(tcp, tcp_position(crane, q), atol=1e-9)
    np.testing.assert_allclose(pay, tcp - [0.0, 0.0, 2.5], atol=1e-9)
    assert data.ten_length[0] == pytest.approx(2.5)
    # a mass of 3 kg hangs on the winch: its generalized gravity force is m g along the cable
    assert data.qfrc_bias[m.joint(WINCH_JOINT).dofadr[0]] == pytest.approx(-3.0 * 9.81)


def test_a_crane_joint_named_like_the_winch_is_refused() -> None:
    c = scenario_from_dict({}).crane
    # (the crane's own winch, for the exports, named otherwise: a crane refuses a joint named
    # as its winch_name)
    renamed = replace(c, joint_names=("slew", "boom", WINCH_JOINT), winch_name="hoist")
    with pytest.raises(ValueError, match="taken by the payload"):
        build_mjcf(renamed, cable_length=1.0, winch=True)


def test_validate_payload_refuses_a_line_method_plan() -> None:
    p: Plan = plan(scenario_from_dict({}), "exact")
    with pytest.raises(AntiswingError, match="payload method"):
        validate_payload(p)


def test_cli_validates_a_payload_plan_on_a_moving_vessel(tmp_path: Path) -> None:
    """``antiswing validate`` of a payload plan on a vessel runs this check (the crane on the
    vessel body, its joints compensating), not the line methods' closed loop, and ``--mjcf``
    writes that model, which plain MuJoCo compiles."""
    from antiswing.cli import main

    out, xml = tmp_path / "out", tmp_path / "crane.xml"
    sets = ['planner.method="payload"', "output.rate_hz=50.0", "move.distance=1.0",
            "move.duration=2.0"]  # fmt: skip
    argv = ["validate", str(REPO / "examples" / "stewart.toml"), "--out", str(out), "--quiet",
            "--mjcf", str(xml), *[a for s in sets for a in ("--set", s)]]  # fmt: skip
    assert main(argv) == 0
    doc = json.loads((out / "validation.json").read_text())
    assert doc["winch"] is True
    assert doc["vessel_moves"] is True
    assert doc["payload_path_max_error_m"] < 1e-2
    assert doc["payload_rest_max_error_m"] < 1e-3
    assert doc["residual_swing_deg"] < 0.1
    m = mujoco.MjModel.from_xml_path(str(xml))
    for name in ("vessel_heave", "vessel_roll", "slew", "boom", "jib", WINCH_JOINT):
        m.joint(name)


def test_a_check_too_long_for_its_timestep_is_refused_first() -> None:
    p = plan(scenario_from_dict(PAPER_ARC))
    with pytest.raises(AntiswingError, match="more than 1,000,000: use a timestep of at least"):
        validate_payload(p, timestep=1e-5)
