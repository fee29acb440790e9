"""06: export the joint references as a ROS 2 JointTrajectory message and read them back.

Run: python examples/06_export_ros.py [OUT_DIR]
"""

import sys
import tempfile
from pathlib import Path

import yaml

from antiswing.outputs.export import render_outputs, write_outputs
from antiswing.planning.planner import plan
from antiswing.planning.scenario import load_scenario

out = Path(sys.argv[1]) if len(sys.argv) > 1 else Path(tempfile.mkdtemp())
p = plan(load_scenario(Path(__file__).with_name("paper.toml")), "exact")
write_outputs(render_outputs(p, formats=("csv", "ros"), figures=False), out)
msg = yaml.safe_load((out / "trajectory.ros.yaml").read_text())
first, last = msg["points"][0], msg["points"][-1]
print("joints:", msg["joint_names"], "points:", len(msg["points"]))
print("last point at", last["time_from_start"], "positions (rad):", last["positions"])
assert len(msg["points"]) == p.joints.t.size
assert first["velocities"] == [0.0, 0.0, 0.0] or max(map(abs, first["velocities"])) < 1e-9
