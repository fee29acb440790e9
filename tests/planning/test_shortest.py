"""``move.duration = "shortest"`` for the line methods: every limit at once, and which binds."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import pytest

from antiswing.errors import AntiswingError, InfeasibleDurationError
from antiswing.planning.planner import plan, shortest_feasible_duration
from antiswing.planning.scenario import load_scenario
from antiswing.planning.shortest import line_violations

PAPER = str(Path(__file__).resolve().parents[2] / "examples" / "paper.toml")
OFFSHORE = str(Path(__file__).resolve().parents[2] / "examples" / "offshore.toml")


def test_exact_shortest_is_the_line_bound_on_the_papers_case() -> None:
    sc = load_scenario(PAPER, ["move.duration='shortest'", "planner.method='exact'"])
    p = plan(sc)
    assert p.metrics.duration_s == pytest.approx(shortest_feasible_duration(sc.line_problem()))
    assert p.metrics.binding_limit == "no_reversal"
    assert p.success


@pytest.mark.parametrize("method", ["quintic", "zvd", "exact"])
def test_shortest_meets_every_limit_and_a_little_less_does_not(method: str) -> None:
    sc = load_scenario(OFFSHORE, ["move.duration='shortest'", f"planner.method='{method}'"])
    p = plan(sc)
    best, limit = p.metrics.duration_s, p.metrics.binding_limit
    assert limit is not None
    assert limit.startswith("joint_")  # the offshore crane's slow joints bind
    assert not line_violations(replace(sc, duration=best), method)
    short = line_violations(replace(sc, duration=best - 0.01), method)
    assert limit in [v.limit for v in short]
    fixed = load_scenario(OFFSHORE, [f"move.duration={0.8 * best}", f"planner.method='{method}'"])
    with pytest.raises(InfeasibleDurationError) as e:
        plan(fixed)
    assert e.value.shortest_feasible_s == pytest.approx(best)
    assert f"bound by {limit}" in str(e.value)


def test_max_swing_limit_binds() -> None:
    sc = load_scenario(
        PAPER, ["move.duration='shortest'", "planner.method='exact'", "limits.max_swing_deg=5"]
    )
    p = plan(sc)
    assert p.metrics.binding_limit == "max_swing"
    assert p.metrics.max_swing_deg <= 5.0
    assert p.metrics.duration_s > 2.259


def test_paper_has_no_shortest_duration() -> None:
    sc = load_scenario(PAPER, ["move.duration='shortest'"])
    with pytest.raises(AntiswingError, match="not defined for the paper method"):
        plan(sc)
