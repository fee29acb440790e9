"""04: residual swing when the true cable is 20 % shorter to 20 % longer than planned.

Run: python examples/04_robustness.py
"""

from pathlib import Path

from antiswing.checks.robustness import robustness
from antiswing.planning.scenario import load_scenario

result = robustness(load_scenario(Path(__file__).with_name("paper.toml")))
print(result.table())
