"""07: the Python API, step by step as in a notebook (each ``# %%`` block is a cell).

A scenario from a dict, a plan, its numbers and joint references, an error handled, a scenario
file with overrides, and the MuJoCo check. Everything comes from ``import antiswing``.

Run: python examples/07_api.py
"""

# %% A scenario from a dict: the keys of a scenario file (docs/scenario.md), SI units
from pathlib import Path

import numpy as np

import antiswing

scenario = antiswing.scenario_from_dict(
    {
        "crane": "paper",
        "start": {"q_deg": [-50.0, 60.0, -60.0]},
        "move": {"direction": [-1.0, 2.0, 0.0], "distance": 3.0, "duration": 3.0},
        "payload": {"cable_length": 1.0},
    },
    name="api-example",
)
print(f"{scenario.name}: from {np.round(scenario.r_start, 3)} to {np.round(scenario.r_end, 3)} m")

# %% Plan it: a result object like scipy's solve_ivp (success, message, arrays, metrics)
p = antiswing.plan(scenario, "exact")
print(f"exact: success {p.success}: {p.message}")
print(
    f"residual swing {p.metrics.residual_swing_deg:.2g} deg, "
    f"s(T_f) error {p.metrics.final_position_error_m:.2g} m"
)

# %% The joint references a controller takes: t (K,), q, qd, qdd (K, 3) in s, rad, rad/s, rad/s^2
jt = p.joints
print(f"{jt.t.size} samples at {scenario.rate_hz:g} Hz, joints {', '.join(jt.joint_names)}")
print(f"q at the end: {np.round(np.degrees(jt.q[-1]), 2)} deg")

# %% A move too short for the limits raises a named error that says how long it must be
short = antiswing.scenario_from_dict(
    {**scenario.raw, "move": {**scenario.raw["move"], "duration": 1.5}}, name="api-example-short"
)
try:
    antiswing.plan(short, "exact")
except antiswing.InfeasibleDurationError as err:
    print(f"exact in 1.5 s: shortest feasible duration {err.shortest_feasible_s:.3f} s")
    longer = antiswing.scenario_from_dict(
        {**scenario.raw, "move": {**scenario.raw["move"], "duration": err.shortest_feasible_s}},
        name="api-example-longer",
    )
    print(f"exact at {longer.duration:.3f} s: {antiswing.plan(longer, 'exact').message}")

# %% A scenario file with overrides, as the command line's --set
overrides = ["payload.cable_length=2.0", "move.duration=4", "planner.method=exact"]
paper = antiswing.load_scenario(Path(__file__).with_name("paper.toml"), overrides)
print(f"{paper.name}, 2 m cable, 4 s, {paper.method}: {antiswing.plan(paper).message}")

# %% The MuJoCo check: the joint references driven in a multibody model (imports MuJoCo now)
check = antiswing.validate(p).to_dict()
print(
    f"MuJoCo: TCP error {check['tcp_max_error_m'] * 1e3:.3f} mm, residual swing "
    f"{check['residual_swing_deg']:.3g} deg (model {check['model_residual_swing_deg']:.3g} deg)"
)
