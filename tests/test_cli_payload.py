"""The ``antiswing plan`` command on the ``payload`` method's input errors (issue 10).

Each must give exit code 2, exactly one line on stderr, no traceback, and write nothing.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from antiswing.cli import main
from antiswing.models.cranes import paper_crane
from antiswing.models.kinematics import tcp_position

REPO = Path(__file__).resolve().parents[1]
#: The defaults (the paper's crane at q = (-50, 60, -60) deg, 1 m cable), no key set.
MINIMAL = 'name = "minimal"\n'
P0 = tcp_position(paper_crane(), np.radians([-50.0, 60.0, -60.0])) - [0.0, 0.0, 1.0]
START = "[" + ",".join(repr(float(x)) for x in P0) + "]"
PAYLOAD = ["--method", "payload"]
ARC = [*PAYLOAD, "--set", "move.path='arc'", "--set", "move.slew_deg=90"]

CASES = [
    ("too-short", [*ARC, "--set", "move.duration=0.5"], "the shortest feasible duration is"),
    ("too-short-binding", [*ARC, "--set", "move.duration=0.5"], "bound by joint_"),
    ("unreachable", [*PAYLOAD, "--set", "move.to=[9,9,0]"], "outside the workspace"),
    ("empty-waypoints", [*PAYLOAD, "--set", "move.waypoints=[]"], "non-empty list"),
    (
        "repeated-waypoint",
        [*PAYLOAD, "--set", "move.waypoints=[[-1.2,-1,0.7],[-1.2,-1,0.7]]"],
        "equals move.waypoints[0]",
    ),
    ("waypoint-at-start", [*PAYLOAD, "--set", f"move.waypoints=[{START}]"], "equals the start"),
    ("winch-speed-0", [*PAYLOAD, "--set", "limits.winch_speed_m_s=0"], "winch_speed_m_s must"),
    ("winch-accel-0", [*PAYLOAD, "--set", "limits.winch_accel_m_s2=0"], "winch_accel_m_s2 must"),
    ("cable-too-short", [*ARC, "--set", "move.hoist_m=-0.95"], "at least 0.1 m"),
    (
        "below-the-deck",
        [*ARC, "--set", "move.hoist_m=0.7", "--set", "limits.deck_height=0.0"],
        "not above the deck",
    ),
    (
        "to-and-direction",
        [*PAYLOAD, "--set", "move.to=[-1,0,0.5]", "--set", "move.distance=2"],
        "not both",
    ),
    (
        "r-and-q",
        ["--set", "start.r=[-1,-1.2,1.6]", "--set", "start.q_deg=[-50,60,-60]"],
        "not both",
    ),
    ("hoist-line-method", ["--method", "exact", "--set", "move.hoist_m=0.5"], "needs planner"),
    ("arc-line-method", ["--method", "zv", "--set", "move.slew_deg=45"], "needs planner"),
    ("bad-path", [*PAYLOAD, "--set", "move.path='spiral'"], "move.path must be"),
]


@pytest.mark.parametrize(("argv", "match"), [c[1:] for c in CASES], ids=[c[0] for c in CASES])
def test_payload_errors_exit_2_with_one_line_and_write_nothing(
    argv: list[str], match: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "out"
    sc = tmp_path / "minimal.toml"
    sc.write_text(MINIMAL)
    code = main(["plan", str(sc), *argv, "--out", str(out)])
    text, err = capsys.readouterr()
    assert code == 2
    assert len(err.splitlines()) == 1, err
    assert err.startswith("antiswing: error: ")
    assert "Traceback" not in err
    assert match in err
    assert text == ""
    assert not out.exists() or not any(out.iterdir())


def test_start_r_picks_the_default_branch_and_plans(tmp_path: Path) -> None:
    r = tcp_position(paper_crane(), np.radians([-50.0, 60.0, -60.0]))
    out = tmp_path / "out"
    sc = tmp_path / "minimal.toml"
    sc.write_text(MINIMAL)
    argv = ["plan", str(sc), *PAYLOAD, "--set", f"start.r=[{','.join(map(repr, r.tolist()))}]"]
    assert (
        main([*argv, "--set", "move.duration='shortest'", "--out", str(out), "--no-figures"]) == 0
    )
    m = json.loads((out / "metrics.json").read_text())
    np.testing.assert_allclose(m["joints"]["q_start_deg"], [-50.0, 60.0, -60.0], atol=1e-9)
    assert m["binding_limit"]
    assert m["payload_path_max_error_m"] < 1e-3
    header = (out / "trajectory.csv").read_text().splitlines()[0].split(",")
    assert header[-6:] == ["l", "ld", "ldd", "px", "py", "pz"]


def test_validate_runs_a_payload_plan_on_a_mujoco_winch(tmp_path: Path) -> None:
    out = tmp_path / "out"
    argv = ["validate", str(REPO / "examples" / "waypoints.toml"), "--out", str(out), "--quiet"]
    assert main([*argv, "--mjcf", str(tmp_path / "winch.xml")]) == 0
    doc = json.loads((out / "validation.json").read_text())
    assert doc["winch"] is True
    assert doc["payload_path_max_error_m"] < 1e-2  # within 1 cm during the move
    assert doc["payload_rest_max_error_m"] < 1e-3  # within 1 mm after it
    assert doc["residual_swing_deg"] < 0.1
    assert "winch" in (tmp_path / "winch.xml").read_text()
