"""The demo plans every method; one that needs a longer move is planned at its shortest
feasible duration and said so (issue 8, user 4)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from antiswing.campaigns.demo import comparison_table, plan_every_method, validation_table
from antiswing.planning.planner import METHODS, plan
from antiswing.planning.scenario import load_scenario

PAPER = str(Path(__file__).resolve().parents[2] / "examples" / "paper.toml")


def test_robust_is_planned_at_its_shortest_feasible_duration() -> None:
    # the first-order robust design (tolerance 0) needs 3.061 s, more than the paper's 3 s
    first_order = ["planner.robust.tolerance=0"]
    every = plan_every_method(load_scenario(PAPER, first_order))
    assert [p.method for p in every.plans] == list(METHODS)
    assert every.failed == {}
    durations = {p.method: p.scenario.duration for p in every.plans}
    assert durations == {m: 3.0 for m in METHODS if m != "robust"} | {"robust": 3.061}
    assert list(every.notes) == ["robust"]
    assert "shortest feasible duration, 3.061 s" in every.notes["robust"]
    assert "too short" in every.notes["robust"]
    robust = next(p for p in every.plans if p.method == "robust")
    assert robust.success  # it meets the objective at that duration
    # it is the plan of the 3.061 s move
    again = plan(load_scenario(PAPER, [*first_order, "move.duration=3.061"]), "robust")
    assert robust.metrics.residual_swing_deg == pytest.approx(
        again.metrics.residual_swing_deg, abs=1e-4
    )
    table = comparison_table(every.plans, every.notes).splitlines()
    assert "T_f s" in table[0]
    row = next(r for r in table if r.startswith("robust"))
    assert row.startswith("robust*")
    assert " 3.061 " in row
    assert table[-1].startswith("* robust: planned at its shortest feasible duration")


def test_the_mujoco_table_checks_a_payload_plan_on_its_winch(tmp_path: Path) -> None:
    """The demo's MuJoCo table takes every method: a payload plan goes to the winch model."""
    sc = load_scenario(PAPER)
    plans = [plan(sc, "exact"), plan(sc, "payload")]
    table = validation_table(plans, tmp_path).splitlines()
    assert table[1].startswith("exact ")
    assert table[2].startswith("payload  (MuJoCo winch) payload off its designed path by up to ")
    doc = json.loads((tmp_path / "payload" / "validation.json").read_text())
    assert doc["path_max_error_m"] < 0.01  # the 1 cm during the move
    assert doc["rest_max_error_m"] < 1e-3
    assert doc["residual_swing_deg"] < 0.1
