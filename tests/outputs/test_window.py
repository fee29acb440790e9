"""The exports of a plan on a moving vessel cover its whole compensated window (the move and its
hold), and outside it every export holds q with zero speed (issue 17 part 2.4)."""

from __future__ import annotations

import io
from pathlib import Path
from typing import Any

import fmpy
import numpy as np
import pytest
import yaml

from antiswing.outputs.export import exported_plan, render_outputs
from antiswing.outputs.fmu import build_fmu
from antiswing.planning.planner import Plan, plan
from antiswing.planning.scenario import load_scenario

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
HOLD = 4.0


@pytest.fixture(scope="module")
def vessel_plan() -> Plan:
    return plan(load_scenario(str(EXAMPLES / "north-sea.toml"), [f"control.hold_s={HOLD}"]))


def _table(text: bytes) -> dict[str, Any]:
    names = text.decode().splitlines()[0].split(",")
    data = np.loadtxt(io.BytesIO(text), delimiter=",", skiprows=1)
    return {n: data[:, i] for i, n in enumerate(names)}


def test_the_exports_cover_the_move_and_its_hold(vessel_plan: Plan) -> None:
    p = vessel_plan
    t_move = p.metrics.motion_end_s
    assert np.abs(p.joints.qd[-1]).max() > 1e-3  # the move ends mid-compensation
    files = render_outputs(p, formats=("csv", "ros", "mcap"), figures=False)
    col = _table(files["trajectory.csv"])
    assert col["t"][-1] == pytest.approx(t_move + HOLD, abs=1e-9)
    assert np.all(np.diff(col["t"]) > 0)
    hold = col["t"] > t_move + 1e-9
    assert hold.sum() == round(HOLD * p.scenario.rate_hz)
    # in the hold the TCP stays still in the world at the move's end, the joints compensating
    end = np.array([col[c][~hold][-1] for c in ("xw", "yw", "zw")])
    world = np.column_stack([col[c][hold] for c in ("xw", "yw", "zw")])
    assert np.abs(world - end).max() < 1e-9
    q = np.column_stack([col[f"q{i}"] for i in (1, 2, 3)])
    assert np.ptp(q[hold], axis=0).min() > 1e-3  # the joints move in the hold
    base = p.scenario.vessel.base_state(col["t"][hold])
    np.testing.assert_allclose(base.dofs.x, np.column_stack([col[c][hold] for c in (
        "surge", "sway", "heave", "roll", "pitch", "yaw")]), atol=1e-12)  # fmt: skip
    np.testing.assert_array_equal(col["sd"][hold], 0.0)
    assert np.all(col["s"][hold] == col["s"][~hold][-1])
    # continuous across the move's end: one sample's step of the speed
    k = int((~hold).sum())
    dt = 1.0 / p.scenario.rate_hz
    qd = np.column_stack([col[f"qd{i}"] for i in (1, 2, 3)])
    np.testing.assert_allclose(q[k] - q[k - 1], 0.5 * dt * (qd[k] + qd[k - 1]), atol=1e-6)
    # and q' is q's derivative in the hold (central differences)
    mid = np.gradient(q[hold], col["t"][hold], axis=0)[1:-1]
    assert np.abs(mid - qd[hold][1:-1]).max() < 1e-4
    ros = yaml.safe_load(files["trajectory.ros.yaml"])
    assert len(ros["points"]) == col["t"].size
    np.testing.assert_array_equal(ros["points"][-1]["positions"], q[-1])


def test_the_fmu_covers_the_window_and_holds_outside_it(vessel_plan: Plan, tmp_path: Path) -> None:
    p = vessel_plan
    fmu = build_fmu(p, tmp_path / "v.fmu")
    win = exported_plan(p)
    t_end = float(win.joints.t[-1])
    start = 1.0
    res = fmpy.simulate_fmu(
        str(fmu), stop_time=start + t_end + 1.0, step_size=0.02, output_interval=0.02,
        start_values={"start_time": start},
    )  # fmt: skip
    tau = res["time"] - start
    inside = (tau >= -1e-9) & (tau <= t_end + 1e-9)
    before, after = tau < -1e-9, tau > t_end + 1e-9
    assert before.any()
    assert after.any()
    for i, name in enumerate(("slew", "boom", "jib")):
        q, qd = res[f"q_{name}"], res[f"qd_{name}"]
        np.testing.assert_allclose(
            q[inside], np.interp(tau[inside], win.joints.t, win.joints.q[:, i]), atol=1e-6
        )
        assert np.all(q[before] == win.joints.q[0, i])
        assert np.all(q[after] == win.joints.q[-1, i])
        assert np.all(qd[before] == 0.0)
        assert np.all(qd[after] == 0.0)


def test_a_plan_without_compensation_is_exported_as_planned() -> None:
    sc = load_scenario(str(EXAMPLES / "north-sea.toml"), ['control.compensation="none"'])
    p = plan(sc)
    assert exported_plan(p) is p
    assert np.abs(p.joints.qd[-1]).max() < 1e-12  # its joints end at rest


def test_a_hold_the_crane_cannot_compensate_is_refused(vessel_plan: Plan) -> None:
    """The hold's references are checked against the joint limits as the move's are."""
    from dataclasses import replace

    from antiswing.errors import LimitViolationError

    sc = vessel_plan.scenario
    k = vessel_plan.joints.t.size
    held = np.abs(exported_plan(vessel_plan).joints.qd[k:]).max(axis=0)
    slow = replace(sc.crane, qd_max=0.99 * held)
    p = replace(vessel_plan, scenario=replace(sc, crane=slow))
    with pytest.raises(LimitViolationError, match=r"in the hold after the move .* joint \w+"):
        exported_plan(p)
