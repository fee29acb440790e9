"""02: plan the paper's case with every method and compare them.

Run: python examples/02_plan_paper_case.py
"""

from pathlib import Path

from antiswing.demo import comparison_table
from antiswing.planner import METHODS, plan
from antiswing.scenario import load_scenario

scenario = load_scenario(Path(__file__).with_name("paper.toml"))
plans = [plan(scenario, m) for m in METHODS]
print(comparison_table(plans))
exact = plans[-1]
assert exact.success, exact.message
print("exact:", exact.message)
