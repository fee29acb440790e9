"""05: drive a MuJoCo multibody model of the crane with the exact plan's joint references.

Run: python examples/05_validate_in_mujoco.py
"""

from pathlib import Path

from antiswing.checks.validation import validate
from antiswing.planning.planner import plan
from antiswing.planning.scenario import load_scenario

p = plan(load_scenario(Path(__file__).with_name("paper.toml")), "exact")
v = validate(p)
for key, value in v.to_dict().items():
    print(f"{key:>36}: {value}")
