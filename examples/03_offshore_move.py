"""03: a 15 m move of the full-size offshore crane with an 8 m cable, joint references at 1 kHz.

Run: python examples/03_offshore_move.py
"""

from pathlib import Path

import numpy as np

from antiswing.errors import InfeasibleDurationError
from antiswing.planning.planner import plan
from antiswing.planning.scenario import load_scenario

path = Path(__file__).with_name("offshore.toml")
p = plan(load_scenario(path))
m = p.metrics
print(f"{m.distance_m:g} m in {m.duration_s:g} s: residual swing {m.residual_swing_deg:.2e} deg,")
print(f"  final error {m.final_position_error_m:.2e} m, max swing {m.max_swing_deg:.2f} deg")
jt = p.joints_at(1000.0)
print(
    f"  {jt.t.size} joint samples at 1 kHz, peak speeds", np.round(m.joints["max_abs_qd_deg_s"], 2)
)

try:
    plan(load_scenario(path, ["move.duration=8"]))
except InfeasibleDurationError as e:
    print("8 s is too short:", e)
    print(f"  shortest feasible: {e.shortest_feasible_s:.3f} s")
