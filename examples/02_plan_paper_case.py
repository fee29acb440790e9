"""02: plan the paper's case with every method and compare them.

Run: python examples/02_plan_paper_case.py
"""

from dataclasses import replace
from pathlib import Path

from antiswing.campaigns.demo import comparison_table
from antiswing.errors import InfeasibleDurationError
from antiswing.planning.planner import METHODS, plan
from antiswing.planning.scenario import load_scenario

scenario = load_scenario(Path(__file__).with_name("paper.toml"))
plans = []
for m in METHODS:
    try:
        plans.append(plan(scenario, m))
    except InfeasibleDurationError as e:  # robust needs a little more than the paper's 3 s
        print(f"{m}: {e}")
        plans.append(plan(replace(scenario, duration=e.shortest_feasible_s), m))
print(comparison_table(plans))
exact = next(p for p in plans if p.method == "exact")
assert exact.success, exact.message
print("exact:", exact.message)
