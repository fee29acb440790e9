"""Tests of the ``antiswing`` command line: fk, ik, plan (its files) and every error path.

Every error caused by the input must give exit code 2, exactly one line on stderr, no traceback,
and write nothing into ``--out``.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

from antiswing.cli import main
from antiswing.models.cranes import paper_crane
from antiswing.models.kinematics import tcp_position
from antiswing.outputs.export import TRAJECTORY_COLUMNS
from antiswing.planning.scenario import load_scenario

REPO = Path(__file__).resolve().parents[1]
PAPER = str(REPO / "examples" / "paper.toml")

METRIC_KEYS = {
    "method",
    "cable_length_m",
    "distance_m",
    "duration_s",
    "motion_end_s",
    "final_position_error_m",
    "rest_position_error_m",
    "tcp_speed_at_tf_m_s",
    "max_swing_deg",
    "residual_swing_deg",
    "peak_tcp_accel_m_s2",
    "overshoot_m",
    "min_tcp_speed_m_s",
    "plan_time_s",
    "startup_s",
    "learning",
    "joints",
}
JOINT_KEYS = {"q_start_deg", "q_end_deg", "max_abs_qd_deg_s", "max_abs_qdd_deg_s2"}

CRANE_TABLE = """
[crane]
name = "slow"
w = [[0.0, 0.0, -1.0], [0.0, 1.0, 0.0], [0.0, 1.0, 0.0]]
p = [[0.0, 0.0, 0.0], [-0.35, 0.0, 0.83], [-0.35, 0.0, 1.99]]
tcp = [-2.62, 0.0, 2.24]
q_min_deg = [-180.0, -90.0, -160.0]
q_max_deg = [180.0, 110.0, 160.0]
qd_max_deg_s = [1.0, 1.0, 1.0]
qdd_max_deg_s2 = [600.0, 600.0, 600.0]
"""

# A horizontal line at z = 2.5 m straight over the slew axis, where J loses rank.
SINGULAR = """
name = "singular"
[start]
q_deg = [0.0, 77.84485082, -45.49811863]
[move]
direction = [1.0, 0.0, 0.0]
distance = 2.0
duration = 5.0
[planner]
method = "quintic"
"""


def run(argv: list[str], capsys: pytest.CaptureFixture[str]) -> tuple[int, str, str]:
    code = main(argv)
    out, err = capsys.readouterr()
    return code, out, err


def assert_clean_failure(code: int, err: str, out_dir: Path) -> None:
    assert code == 2
    lines = err.splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("antiswing: error: ")
    assert "Traceback" not in err
    assert not out_dir.exists() or not any(out_dir.iterdir())


# ----------------------------------------------------------------------------------------------
# fk, ik
# ----------------------------------------------------------------------------------------------


def test_fk_prints_the_papers_r_a(capsys: pytest.CaptureFixture[str]) -> None:
    code, out, err = run(["fk", "--crane", "paper", "--q-deg", "-50", "60", "-60"], capsys)
    assert code == 0
    assert err == ""
    doc = json.loads(out)
    assert set(doc) == {"r"}
    np.testing.assert_allclose(doc["r"], [-1.038, -1.237, 1.66], atol=1e-3)


def test_the_apis_fk_is_the_commands_and_ik_takes_it_back(
    capsys: pytest.CaptureFixture[str],
) -> None:
    """``antiswing.fk`` gives r as ``antiswing fk`` does (it gave the 4x4 pose, which ``ik``
    refused with a reshape error); the pose is ``antiswing.fk_pose``."""
    import antiswing

    crane = antiswing.paper_crane()
    q = np.radians([-50.0, 60.0, -60.0])
    code, out, _ = run(["fk", "--crane", "paper", "--q-deg", "-50", "60", "-60"], capsys)
    assert code == 0
    r = antiswing.fk(crane, q)
    np.testing.assert_allclose(r, json.loads(out)["r"], rtol=0, atol=1e-12)
    np.testing.assert_allclose(antiswing.ik(crane, r, q), q, rtol=0, atol=1e-9)
    pose = antiswing.fk_pose(crane, q)
    assert pose.shape == (4, 4)
    np.testing.assert_allclose(pose[:3, 3], r, rtol=0, atol=1e-15)


def test_ik_prints_the_papers_q_b(capsys: pytest.CaptureFixture[str]) -> None:
    r_a = tcp_position(paper_crane(), np.radians([-50.0, 60.0, -60.0]))
    r_b = r_a + np.array([-3.0, 6.0, 0.0]) / math.sqrt(5)
    argv = ["ik", "--r", *map(repr, r_b.tolist()), "--near-deg", "-50", "60", "-60"]
    code, out, _ = run(argv, capsys)
    assert code == 0
    q = json.loads(out)["q_deg"]
    np.testing.assert_allclose(q, [31.3, -8.62, -5.64], atol=0.06)  # Section IV.A
    np.testing.assert_allclose(tcp_position(paper_crane(), np.radians(q)), r_b, atol=1e-9)


@pytest.mark.parametrize(
    ("argv", "match"),
    [
        (["fk", "--q-deg", "1", "2"], "takes 3 numbers"),
        (["fk", "--q-deg", "1", "x", "3"], "takes 3 numbers"),
        (["fk", "--q-deg", "1", "nan", "3"], "finite"),
        (["fk", "--crane", "crawler", "--q-deg", "1", "2", "3"], "unknown crane"),
        (["ik", "--r", "40", "0", "1"], "outside the workspace"),
    ],
)
def test_fk_ik_errors(argv: list[str], match: str, capsys: pytest.CaptureFixture[str]) -> None:
    code, out, err = run(argv, capsys)
    assert code == 2
    assert out == ""
    assert len(err.splitlines()) == 1
    assert match in err


def test_argument_errors_exit_2_with_one_line(capsys: pytest.CaptureFixture[str]) -> None:
    for argv in (["plan"], ["frobnicate"], ["plan", PAPER, "--method", "bangbang"]):
        with pytest.raises(SystemExit) as info:
            main(argv)
        assert info.value.code == 2
        err = capsys.readouterr().err
        assert len(err.splitlines()) == 1, err
        assert "error" in err


# ----------------------------------------------------------------------------------------------
# plan: the files
# ----------------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def paper_out(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("cli") / "paper"
    assert main(["plan", PAPER, "--out", str(out), "--format", "csv", "ros", "--quiet"]) == 0
    return out


def _csv(path: Path) -> dict[str, np.ndarray]:
    header = path.read_text().splitlines()[0].split(",")
    data = np.loadtxt(path, delimiter=",", skiprows=1)
    return {c: data[:, i] for i, c in enumerate(header)}


def test_plan_writes_the_files(paper_out: Path) -> None:
    names = sorted(p.name for p in paper_out.iterdir())
    assert names == [
        "fig7_motion.png",
        "fig8_learning.png",
        "fig9_joints.png",
        "metrics.json",
        "trajectory.csv",
        "trajectory.ros.yaml",
    ]
    for png in ("fig7_motion.png", "fig8_learning.png", "fig9_joints.png"):
        assert (paper_out / png).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_metrics_json_has_every_key(paper_out: Path) -> None:
    m = json.loads((paper_out / "metrics.json").read_text())
    assert set(m) >= METRIC_KEYS
    assert m["method"] == "paper"
    assert (m["cable_length_m"], m["distance_m"], m["duration_s"]) == (1.0, 3.0, 3.0)
    assert set(m["learning"]) == {"errors_m", "p_r_m"}
    assert len(m["learning"]["errors_m"]) == 11
    assert len(m["learning"]["p_r_m"]) == 11
    assert m["learning"]["p_r_m"][0] == 3.0
    assert set(m["joints"]) == JOINT_KEYS
    for key in JOINT_KEYS:
        assert len(m["joints"][key]) == 3
    np.testing.assert_allclose(m["joints"]["q_start_deg"], [-50.0, 60.0, -60.0], atol=1e-9)
    for key in METRIC_KEYS - {"method", "learning", "joints"}:
        assert isinstance(m[key], float | int)
        assert math.isfinite(m[key])


def test_trajectory_csv(paper_out: Path) -> None:
    m = json.loads((paper_out / "metrics.json").read_text())
    header = (paper_out / "trajectory.csv").read_text().splitlines()[0]
    assert tuple(header.split(",")) == TRAJECTORY_COLUMNS
    col = _csv(paper_out / "trajectory.csv")
    t = col["t"]
    # 100 Hz from 0 to the end of motion; the end is appended where it is off the 100 Hz grid
    assert t[0] == 0.0
    assert t[-1] == pytest.approx(m["motion_end_s"], abs=1e-12)
    dt = np.diff(t)
    np.testing.assert_allclose(dt[:-1], 0.01, atol=1e-12)
    assert 0 < dt[-1] <= 0.01 + 1e-12
    # x, y, z is FK of q
    q = np.column_stack([col["q1"], col["q2"], col["q3"]])
    xyz = np.column_stack([col["x"], col["y"], col["z"]])
    np.testing.assert_allclose(tcp_position(paper_crane(), q), xyz, atol=1e-9)
    # qd is the time derivative of q (central differences on the uniform part)
    qd = np.column_stack([col["qd1"], col["qd2"], col["qd3"]])
    n = t.size - 1  # last uniform sample index + 1
    fd = (q[2:n] - q[: n - 2]) / 0.02
    np.testing.assert_allclose(fd, qd[1 : n - 1], atol=2e-3)
    assert np.abs(qd).max() > 0.5  # not trivially zero
    # the start and the joint summary agree with metrics.json
    np.testing.assert_allclose(np.degrees(q[-1]), m["joints"]["q_end_deg"], atol=1e-9)


def test_ros_yaml_parses_back_to_the_csv_samples(paper_out: Path) -> None:
    col = _csv(paper_out / "trajectory.csv")
    doc = yaml.safe_load((paper_out / "trajectory.ros.yaml").read_text())
    assert doc["joint_names"] == ["slew", "boom", "jib"]
    pts = doc["points"]
    assert len(pts) == col["t"].size
    t = np.array(
        [p["time_from_start"]["sec"] + 1e-9 * p["time_from_start"]["nanosec"] for p in pts]
    )
    np.testing.assert_allclose(t, col["t"], atol=1e-9, rtol=0)
    for field, names in (
        ("positions", ("q1", "q2", "q3")),
        ("velocities", ("qd1", "qd2", "qd3")),
        ("accelerations", ("qdd1", "qdd2", "qdd3")),
    ):
        arr = np.array([p[field] for p in pts])
        np.testing.assert_allclose(arr, np.column_stack([col[c] for c in names]), atol=1e-9, rtol=0)


def test_plan_prints_a_summary(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "o"
    code, text, err = run(
        ["plan", PAPER, "--out", str(out), "--method", "exact", "--no-figures"], capsys
    )
    assert code == 0
    assert err == ""
    assert "method exact" in text
    assert "meets the control objective" in text
    assert sorted(p.name for p in out.iterdir()) == ["metrics.json", "trajectory.csv"]
    m = json.loads((out / "metrics.json").read_text())
    assert m["learning"] is None
    assert m["final_position_error_m"] < 1e-3
    assert m["residual_swing_deg"] < 0.01


def test_set_overrides_work_or_fail_cleanly(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "o"
    argv = ["plan", PAPER, "--out", str(out), "--no-figures", "--quiet"]
    argv += ["--set", "payload.cable_length=4.5", "--set", "move.direction=[1,1,0]"]
    code, _, err = run(argv, capsys)
    if code == 0:
        m = json.loads((out / "metrics.json").read_text())
        assert m["cable_length_m"] == 4.5
    else:
        assert_clean_failure(code, err, out)
    # the cable length alone is a valid override of the paper's case
    code, _, err = run([*argv[:6], "--set", "payload.cable_length=4.5"], capsys)
    assert code == 0, err
    assert json.loads((out / "metrics.json").read_text())["cable_length_m"] == 4.5


def test_unset_removes_a_key_so_an_arc_becomes_waypoints(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """``--set`` could not remove the arc's keys; ``--unset`` does, in order with ``--set``."""
    out = tmp_path / "o"
    argv = ["plan", str(REPO / "examples" / "slew-and-lower.toml"), "--out", str(out)]
    argv += ["--no-figures", "--quiet", "--set", 'move.path="waypoints"']
    argv += ["--set", "move.waypoints=[[-12.0,3.0,8.0],[-12.0,5.0,6.0]]"]
    code, _, err = run(argv, capsys)
    assert code == 2
    assert "move.slew_deg is for move.path = 'arc'" in err  # why --unset is needed
    code, _, err = run([*argv, "--unset", "move.slew_deg", "--unset", "move.hoist_m"], capsys)
    assert code == 0, err
    assert json.loads((out / "metrics.json").read_text())["method"] == "payload"
    # in order: a key set after its --unset is set, one set before it is removed
    sc = load_scenario(PAPER, ["unset move.distance", "move.distance=2.5"])
    assert sc.distance == 2.5
    assert load_scenario(PAPER, ["move.distance=2.5", "unset move"]).distance == 3.0  # default
    for bad, match in (("move.bogus", "unknown key 'move.bogus'"), ("move.distance=3", "alone")):
        code, _, err = run(["plan", PAPER, "--out", str(tmp_path / "x"), "--unset", bad], capsys)
        assert_clean_failure(code, err, tmp_path / "x")
        assert match in err


# ----------------------------------------------------------------------------------------------
# plan: every error path
# ----------------------------------------------------------------------------------------------


def _files(tmp_path: Path) -> dict[str, Path]:
    bad = tmp_path / "bad.toml"
    bad.write_text("name = = 'x'\n[move\n")
    latin = tmp_path / "latin.toml"
    latin.write_bytes(b"name = '\xff\xfe'\n")
    unknown = tmp_path / "unknown.toml"
    unknown.write_text("[payload]\ncable = 2.0\n")
    slow = tmp_path / "slow.toml"
    slow.write_text('name = "slow"\n[planner]\nmethod = "quintic"\n' + CRANE_TABLE)
    singular = tmp_path / "singular.toml"
    singular.write_text(SINGULAR)
    misspelt = tmp_path / "misspelt.toml"
    misspelt.write_text("[planner]\nmetod = 'exact'\n")
    deep = tmp_path / "deep.toml"
    deep.write_text("name = " + "[" * 3000 + "1" + "]" * 3000 + "\n")
    deepcrane = tmp_path / "deepcrane.toml"
    deepcrane.write_text("crane = " + "{a=" * 50 + "1" + "}" * 50 + "\n")
    zerojib = tmp_path / "zerojib.toml"  # the TCP on the jib joint's axis
    zerojib.write_text(CRANE_TABLE.replace("[-2.62, 0.0, 2.24]", "[-0.35, 0.0, 1.99]"))
    return {
        "bad": bad,
        "latin": latin,
        "unknown": unknown,
        "slow": slow,
        "singular": singular,
        "misspelt": misspelt,
        "deep": deep,
        "deepcrane": deepcrane,
        "zerojib": zerojib,
    }


ERROR_CASES = [
    ("bad-toml", ["{bad}"], "not valid TOML"),
    ("missing-file", ["{missing}"], "does not exist"),
    ("non-utf8", ["{latin}"], "not UTF-8"),
    ("unknown-key-in-file", ["{unknown}"], "unknown key 'payload.cable'"),
    ("unknown-key-set", ["{paper}", "--set", "payload.foo=1"], "unknown key 'payload.foo'"),
    ("string-for-number", ["{paper}", "--set", 'move.distance="far"'], "move.distance must be"),
    ("bool-for-number", ["{paper}", "--set", "payload.cable_length=true"], "cable_length must be"),
    ("nan", ["{paper}", "--set", "payload.cable_length=nan"], "cable_length must be"),
    ("inf", ["{paper}", "--set", "move.duration=inf"], "move.duration must be"),
    ("negative-cable", ["{paper}", "--set", "payload.cable_length=-1"], "cable_length must be"),
    # the workspace is checked before planning: not "needs |s''| up to 145.8 m/s^2" (issue 8)
    ("distance-30", ["{paper}", "--set", "move.distance=30"], "puts the target B outside the"),
    ("distance-50", ["{paper}", "--set", "move.distance=50"], "outside the workspace"),
    ("line-leaves", ["{paper}", "--set", "move.direction=[1,1,0]"], "line from A to B leaves"),
    ("misspelt-key", ["{paper}", "--set", "payload.cable_lenght=2"], "did you mean"),
    ("misspelt-in-file", ["{misspelt}"], "did you mean 'planner.method'?"),
    ("deep-toml", ["{deep}"], "nests tables or arrays too deeply"),
    ("deep-crane-table", ["{deepcrane}"], "more than 8 levels deep"),
    ("deep-set", ["{paper}", "--set", "crane=" + "[" * 3000 + "]" * 3000], "levels deep"),
    ("deep-set-key", ["{paper}", "--set", ".".join(["a"] * 3000) + "=1"], "unknown key 'a.a"),
    ("zero-jib", ["{zerojib}"], "the jib (joint 3 to the TCP) is 0 m long"),
    ("crane-name", ["{paper}", "--set", 'crane.name="a<b"'], "crane.name must be"),
    ("both-forms", ["{paper}", "--set", "crane.tcp=[0,0,1]"], "either lengths or w, p, tcp"),
    ("short-lengths", ["{paper}", "--set", "crane.lengths=[1,2,3]"], "crane.lengths must be"),
    ("zero-jib-lengths", ["{paper}", "--set", "crane.lengths=[0,1,1,0,0]"], "jib l4 > 0"),
    ("joint-names", ["{paper}", "--set", 'crane.joint_names=["a","a","b"]'], "joint_names"),
    ("crane-speed", ["{paper}", "--set", "crane.qd_max_deg_s=[5,5,5]"], "limit 5.00 deg/s"),
    (
        "crane-range",
        ["{paper}", "--method", "quintic", "--set", "crane.q_max_deg=[180,60.5,160]"],
        "boom",
    ),
    (
        "unreachable",
        ["{paper}", "--method", "exact", "--set", "move.distance=50", "--set", "move.duration=100"],
        "outside the workspace",
    ),
    ("singular", ["{singular}"], "singular pose"),
    ("joint-limit", ["{slow}"], "above its limit 1.00 deg/s"),
    (
        "too-short",
        ["{paper}", "--method", "exact", "--set", "move.duration=1.0"],
        "the shortest feasible duration is 2.259 s",
    ),
    ("learning-diverges", ["{paper}", "--set", "planner.learning.eta=100"], "diverged"),
    ("set-without-equals", ["{paper}", "--set", "payload.cable_length"], "KEY=VALUE"),
    ("bad-method-in-set", ["{paper}", "--set", "planner.method=bangbang"], "planner.method"),
    ("steep-line", ["{paper}", "--set", "move.direction=[0,0,1]"], "planner.method = 'payload'"),
]


@pytest.mark.parametrize(
    ("argv", "match"), [c[1:] for c in ERROR_CASES], ids=[c[0] for c in ERROR_CASES]
)
def test_plan_errors_exit_2_with_one_line_and_write_nothing(
    argv: list[str], match: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    files = _files(tmp_path)
    subs = {k: str(v) for k, v in files.items()} | {
        "missing": str(tmp_path / "missing.toml"),
        "paper": PAPER,
    }
    out = tmp_path / "out"
    full = ["plan", *[a.format(**subs) for a in argv], "--out", str(out)]
    code, text, err = run(full, capsys)
    assert_clean_failure(code, err, out)
    assert text == ""
    assert match in err


def test_robustness_command(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "rob"
    code, text, err = run(["robustness", PAPER, "--out", str(out)], capsys)
    assert code == 0, err
    assert sorted(p.name for p in out.iterdir()) == [
        "robustness.csv",
        "robustness.json",
        "robustness.png",
    ]
    doc = json.loads((out / "robustness.json").read_text())
    assert doc["errors_pct"] == np.linspace(-20, 20, 9).tolist()
    lines = (out / "robustness.csv").read_text().splitlines()
    assert len(lines) == 10
    assert lines[0].startswith("error_pct,quintic_residual_swing_deg")
    assert "quintic" in text
    # and its error path
    bad = tmp_path / "bad"
    code, _, err = run(["robustness", PAPER, "--out", str(bad), "--set", "payload.x=1"], capsys)
    assert_clean_failure(code, err, bad)


# ----------------------------------------------------------------------------------------------
# The real process: exit code and stderr
# ----------------------------------------------------------------------------------------------


def test_subprocess_exit_code_and_stderr(tmp_path: Path) -> None:
    env = os.environ | {"PYTHONPATH": str(REPO / "src"), "MPLBACKEND": "Agg"}
    out = tmp_path / "out"
    proc = subprocess.run(
        [sys.executable, "-m", "antiswing.cli", "plan", PAPER, "--out", str(out),
         "--method", "exact", "--set", "move.duration=1.0"],
        capture_output=True, text=True, env=env, timeout=120, check=False,
    )  # fmt: skip
    assert proc.returncode == 2
    assert proc.stdout == ""
    lines = proc.stderr.splitlines()
    assert len(lines) == 1, proc.stderr
    assert lines[0].startswith("antiswing: error: duration 1 s is too short")
    assert "Traceback" not in proc.stderr
    assert not out.exists()


def test_python_dash_m_antiswing_and_version() -> None:
    import subprocess
    import sys

    proc = subprocess.run(
        [sys.executable, "-m", "antiswing", "--version"],
        capture_output=True,
        text=True,
        check=False,
        timeout=60,
    )
    assert proc.returncode == 0
    assert proc.stdout.startswith("antiswing ")


def test_plan_succeeds_when_only_the_figures_quintic_breaks_a_limit(tmp_path: Path) -> None:
    """The quintic drawn beside the plan in Fig. 7 is left out if it breaks a joint limit."""
    scen = tmp_path / "slow.toml"
    scen.write_text(
        "[crane]\n"
        "w = [[0, 0, -1], [0, 1, 0], [0, 1, 0]]\n"
        "p = [[0, 0, 0], [-0.35, 0, 0.83], [-0.35, 0, 1.99]]\n"
        "tcp = [-2.62, 0, 2.24]\n"
        "q_min_deg = [-180, -90, -160]\n"
        "q_max_deg = [180, 110, 160]\n"
        "qd_max_deg_s = [70, 70, 70]\n"  # the quintic needs 74.7 deg/s, exact 62.3
        "qdd_max_deg_s2 = [600, 600, 600]\n"
    )
    out = tmp_path / "out"
    assert main(["plan", str(scen), "--method", "quintic", "--out", str(out), "--quiet"]) == 2
    assert not out.exists()
    assert main(["plan", str(scen), "--method", "exact", "--out", str(out), "--quiet"]) == 0
    assert (out / "fig7_motion.png").exists()


def test_validate_refuses_a_directory_for_mjcf_and_writes_nothing(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "val"
    code = main(
        ["validate", PAPER, "--method", "exact", "--out", str(out), "--mjcf", str(tmp_path)]
    )
    assert code == 2
    assert "directory" in capsys.readouterr().err
    assert not out.exists()


# ----------------------------------------------------------------------------------------------
# --help, for the program and every subcommand (issue 8, user 1)
# ----------------------------------------------------------------------------------------------


def _subcommands() -> list[str]:
    from antiswing.cli import build_parser

    parser = build_parser()
    subs = [a for a in parser._actions if isinstance(a, argparse._SubParsersAction)]
    assert len(subs) == 1
    return sorted(subs[0].choices)


def test_every_subcommand_is_covered_by_the_help_test() -> None:
    assert {"fk", "ik", "plan", "robustness", "validate", "report"} <= set(_subcommands())


@pytest.mark.parametrize("flag", ["--help", "-h"])
@pytest.mark.parametrize("command", [None, *_subcommands()])
def test_help_prints_usage_and_exits_0(
    command: str | None, flag: str, capsys: pytest.CaptureFixture[str]
) -> None:
    with pytest.raises(SystemExit) as info:
        main([flag] if command is None else [command, flag])
    assert info.value.code == 0
    out, err = capsys.readouterr()
    assert out.startswith("usage: antiswing")
    assert err == ""


# ----------------------------------------------------------------------------------------------
# Real cranes: crane.lengths, --crane FILE, --set crane.*, crane.joint_names (issue 8, user 2)
# ----------------------------------------------------------------------------------------------

LENGTHS_CRANE = """
[crane]
name = "yard-crane"
lengths = [0.35, 0.83, 1.16, 0.25, 2.27]
q_min_deg = [-180.0, -90.0, -160.0]
q_max_deg = [180.0, 110.0, 160.0]
qd_max_deg_s = [120.0, 120.0, 120.0]
qdd_max_deg_s2 = [600.0, 600.0, 600.0]
joint_names = ["swing", "main_boom", "knuckle_jib"]
"""


def test_crane_by_lengths_is_the_screw_form_crane(tmp_path: Path) -> None:
    from antiswing.planning.scenario import load_scenario

    by_lengths = tmp_path / "lengths.toml"
    by_lengths.write_text(LENGTHS_CRANE)
    by_screws = tmp_path / "screws.toml"
    by_screws.write_text(CRANE_TABLE.replace("[1.0, 1.0, 1.0]", "[120.0, 120.0, 120.0]"))
    a, b = load_scenario(by_lengths).crane, load_scenario(by_screws).crane
    assert a.name == "yard-crane"
    assert a.joint_names == ("swing", "main_boom", "knuckle_jib")
    np.testing.assert_allclose(a.Slist, b.Slist, atol=1e-12)
    np.testing.assert_allclose(a.M, b.M, atol=1e-12)
    for key in ("q_min", "q_max", "qd_max", "qdd_max"):
        np.testing.assert_allclose(getattr(a, key), getattr(b, key), atol=1e-12)


def test_fk_and_ik_take_a_crane_file(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    table = tmp_path / "table.toml"  # a crane table on its own
    table.write_text(LENGTHS_CRANE.replace("[crane]\n", ""))
    scen = tmp_path / "scen.toml"  # a scenario with a crane table
    scen.write_text(LENGTHS_CRANE.replace("0.35, 0.83", "0.5, 1.0"))
    preset = tmp_path / "preset.toml"  # a scenario naming a preset
    preset.write_text('crane = "offshore"\n')
    expected = {
        table: tcp_position(paper_crane(), np.radians([10.0, 20.0, 30.0])),
        scen: None,
        preset: None,
    }
    rs = {}
    for path, want in expected.items():
        code, out, err = run(["fk", "--crane", str(path), "--q-deg", "10", "20", "30"], capsys)
        assert code == 0, err
        rs[path] = np.array(json.loads(out)["r"])
        if want is not None:
            np.testing.assert_allclose(rs[path], want, atol=1e-12)
        code, out, err = run(
            ["ik", "--crane", str(path), "--r", *map(repr, rs[path].tolist())], capsys
        )
        assert code == 0, err
        np.testing.assert_allclose(json.loads(out)["q_deg"], [10.0, 20.0, 30.0], atol=1e-9)
    assert np.linalg.norm(rs[preset]) > 10.0  # the offshore crane
    assert not np.allclose(rs[scen], rs[table])
    code, _, err = run(["fk", "--crane", str(tmp_path / "nope.toml"), "--q-deg", "0"], capsys)
    assert code == 2
    assert "does not exist" in err


def test_set_crane_keys_on_a_preset(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "o"
    argv = ["plan", PAPER, "--method", "exact", "--no-figures", "--format", "ros", "--out"]
    argv += [str(out), "--quiet", "--set", 'crane.joint_names=["s","b","j"]']
    argv += ["--set", "crane.qd_max_deg_s=[70,70,70]", "--set", "crane.q_max_deg=[180,100,160]"]
    code, _, err = run(argv, capsys)
    assert code == 0, err
    doc = yaml.safe_load((out / "trajectory.ros.yaml").read_text())
    assert doc["joint_names"] == ["s", "b", "j"]
    # the limit was applied: the same move breaks a 50 deg/s speed limit
    code, _, err = run([*argv, "--set", "crane.qd_max_deg_s=[50,50,50]"], capsys)
    assert code == 2
    assert "above its limit 50.00 deg/s" in err


# ----------------------------------------------------------------------------------------------
# ik: only branches within the joint ranges, angles wrapped into them (issue 8, adversarial 5)
# ----------------------------------------------------------------------------------------------


def test_ik_refuses_when_no_branch_is_within_the_ranges(
    capsys: pytest.CaptureFixture[str],
) -> None:
    code, out, err = run(["ik", "--r", "0", "0", "2.24"], capsys)
    assert code == 2
    assert out == ""
    assert len(err.splitlines()) == 1
    assert "no IK branch" in err
    assert "boom = 135.4 deg (range [-90, 110])" in err


def test_ik_wraps_into_the_joint_range(capsys: pytest.CaptureFixture[str]) -> None:
    r = tcp_position(paper_crane(), np.radians([135.0, 30.0, -40.0]))
    argv = ["ik", "--r", *map(repr, r.tolist()), "--near-deg", "1e6", "0", "0"]
    code, out, err = run(argv, capsys)
    assert code == 0, err
    q = np.array(json.loads(out)["q_deg"])
    np.testing.assert_allclose(q, [135.0, 30.0, -40.0], atol=1e-9)  # not 1000035 deg


# ----------------------------------------------------------------------------------------------
# plan --strict (issue 8, user 3)
# ----------------------------------------------------------------------------------------------


def test_strict_exits_3_on_a_missed_objective(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "o"
    base = ["plan", PAPER, "--no-figures", "--out", str(out), "--strict"]
    code, text, _ = run([*base, "--method", "paper"], capsys)  # the paper's case misses it
    assert code == 3
    assert "misses the control objective" in text
    assert (out / "metrics.json").exists()  # written all the same
    assert run([*base, "--method", "exact"], capsys)[0] == 0
    assert run([*base[:-1], "--method", "paper"], capsys)[0] == 0  # without --strict


# ----------------------------------------------------------------------------------------------
# Result directories: own default place, replaced as a whole, every file named (issue 8, user 5)
# ----------------------------------------------------------------------------------------------


def test_default_places_do_not_collide(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    monkeypatch.chdir(tmp_path)
    code, text, err = run(["plan", PAPER, "--method", "exact"], capsys)
    assert code == 0, err
    exact = tmp_path / "out" / "paper" / "exact"
    names = sorted(p.name for p in exact.iterdir())
    assert names == sorted(
        [
            "metrics.json",
            "trajectory.csv",
            "fig7_motion.png",
            "fig9_joints.png",
        ]
    )
    last = text.strip().splitlines()[-1]
    assert last.startswith(f"wrote {Path('out/paper/exact')}/: ")
    assert sorted(last.split(": ", 1)[1].split(", ")) == names  # every file, by name
    assert run(["plan", PAPER, "--method", "zv", "--quiet"], capsys)[0] == 0
    assert (tmp_path / "out" / "paper" / "zv" / "metrics.json").exists()
    assert json.loads((exact / "metrics.json").read_text())["method"] == "exact"
    # a second run with fewer files leaves none of the first run's
    assert run(["plan", PAPER, "--method", "exact", "--no-figures", "--quiet"], capsys)[0] == 0
    assert sorted(p.name for p in exact.iterdir()) == ["metrics.json", "trajectory.csv"]
    assert sorted(p.name for p in (tmp_path / "out" / "paper").iterdir()) == ["exact", "zv"]
    # robustness and validate have their own places too
    argv = ["robustness", PAPER, "--methods", "exact", "--errors-pct", "0", "--quiet"]
    assert run(argv, capsys)[0] == 0
    rob = tmp_path / "out" / "paper" / "robustness"
    assert sorted(p.name for p in rob.iterdir()) == [
        "robustness.csv",
        "robustness.json",
        "robustness.png",
    ]
    assert run(["validate", PAPER, "--method", "exact", "--quiet"], capsys)[0] == 0
    val = exact / "validation"
    assert sorted(p.name for p in val.iterdir()) == ["fig10_validation.png", "validation.json"]
    assert (exact / "metrics.json").exists()  # the plan beside it is untouched


def test_out_names_the_result_directory_and_refuses_foreign_files(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / "notes.txt").write_text("keep me")
    code, _, err = run(["plan", PAPER, "--method", "exact", "--out", str(mine)], capsys)
    assert code == 2
    assert "notes.txt" in err
    assert "did not write" in err
    assert [p.name for p in mine.iterdir()] == ["notes.txt"]
    assert [p.name for p in tmp_path.iterdir()] == ["mine"]  # no temporary left


def test_a_failure_after_the_first_file_leaves_the_old_result(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    from antiswing.outputs import export

    out = tmp_path / "o"
    argv = ["plan", PAPER, "--method", "exact", "--no-figures", "--out", str(out), "--quiet"]
    assert run(argv, capsys)[0] == 0
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    real = export._write_file
    for failure in (OSError(28, "No space left on device"), KeyboardInterrupt()):
        calls: list[Path] = []

        def failing(
            path: Path, data: bytes, failure: BaseException = failure, calls: list[Path] = calls
        ) -> None:
            calls.append(path)
            if len(calls) == 2:  # after the first file
                raise failure
            real(path, data)

        monkeypatch.setattr(export, "_write_file", failing)
        code, _, err = run([*argv[:-1], "--format", "csv", "json"], capsys)
        assert len(calls) == 2
        assert code == (2 if isinstance(failure, OSError) else 130)
        assert len(err.splitlines()) == 1
        assert "No space left" in err or "no partial files were left" in err
        assert {p.name: p.read_bytes() for p in out.iterdir()} == before
        assert [p.name for p in tmp_path.iterdir()] == ["o"]  # no temporary left


def test_validate_writes_the_mjcf_under_out(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "val"
    argv = ["validate", PAPER, "--method", "exact", "--out", str(out), "--mjcf", "crane.xml"]
    code, text, err = run(argv, capsys)
    assert code == 0, err
    names = sorted(p.name for p in out.iterdir())
    assert names == ["crane.xml", "fig10_validation.png", "validation.json"]
    assert (out / "crane.xml").read_text().lstrip().startswith("<mujoco")
    assert sorted(text.strip().splitlines()[-1].split(": ", 1)[1].split(", ")) == names
    assert [p.name for p in tmp_path.iterdir()] == ["val"]


# ----------------------------------------------------------------------------------------------
# robustness: methods, error range, a table with a title and units (issue 8, user 4 and 8)
# ----------------------------------------------------------------------------------------------


def test_robustness_methods_and_error_range(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "rob"
    argv = ["robustness", PAPER, "--out", str(out), "--methods", "robust", "zv"]
    argv += ["--set", "planner.robust.tolerance=0"]  # the first-order design needs 3.061 s
    code, text, err = run([*argv, "--errors-pct", "-10:10:3"], capsys)
    assert code == 0, err
    doc = json.loads((out / "robustness.json").read_text())
    assert doc["errors_pct"] == [-10.0, 0.0, 10.0]
    assert list(doc["residual_swing_deg"]) == ["robust", "zv"]
    assert doc["durations_s"]["robust"] == pytest.approx(3.061, abs=1e-3)
    assert doc["durations_s"]["zv"] == 3.0
    assert "shortest feasible duration" in doc["notes"]["robust"]
    lines = text.splitlines()
    assert lines[0].startswith("Residual swing (deg)")
    assert "robust*" in lines[1]
    assert "error %" in lines[1]
    assert any(line.startswith("* robust: planned at its shortest feasible") for line in lines)
    code, _, _ = run([*argv, "--errors-pct", "-10,0,10"], capsys)
    assert code == 0
    for bad in ("-10:10", "20:-20:3", "-10:10:0", "-150:0:3", "a,b", "-10:10:100000", "1e6"):
        code, _, err = run([*argv, "--errors-pct", bad], capsys)
        assert code == 2, bad
        assert "--errors-pct takes LO:HI:N" in err
        # issue 17 part 3.15: the bound said "each > -100 %" and hid the upper one
        assert "each in (-100, 1000] %" in err


# ----------------------------------------------------------------------------------------------
# Messages: long values shortened (issue 8, adversarial 4)
# ----------------------------------------------------------------------------------------------


def test_a_huge_value_is_shortened_in_the_message(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    big = tmp_path / "big.toml"
    big.write_text("[move]\ndistance = [" + "1," * 1_000_000 + "1]\n")
    out = tmp_path / "out"
    code, _, err = run(["plan", str(big), "--out", str(out)], capsys)
    assert_clean_failure(code, err, out)
    assert "move.distance must be" in err
    assert len(err) < 400
    assert "..." in err


def test_degenerate_crane_gives_no_numpy_warning(tmp_path: Path) -> None:
    """Run as a process: pytest turns warnings into errors, a user sees them printed."""
    scen = tmp_path / "zero.toml"
    scen.write_text(CRANE_TABLE.replace("[-2.62, 0.0, 2.24]", "[-0.35, 0.0, 1.99]"))
    env = os.environ | {"PYTHONPATH": str(REPO / "src"), "MPLBACKEND": "Agg"}
    plan_argv = ["plan", str(scen), "--out", str(tmp_path / "o")]
    for argv in (plan_argv, ["fk", "--crane", str(scen), "--q-deg", "0", "0", "0"]):
        proc = subprocess.run(
            [sys.executable, "-m", "antiswing", *argv],
            capture_output=True,
            text=True,
            env=env,
            timeout=120,
            check=False,
        )
        assert proc.returncode == 2, proc.stderr
        assert proc.stderr.count("\n") == 1, proc.stderr
        assert "Warning" not in proc.stderr


# ----------------------------------------------------------------------------------------------
# The package API (issue 8, user 9)
# ----------------------------------------------------------------------------------------------


def _python_c(code: str) -> subprocess.CompletedProcess[str]:
    """``python -c code`` in a fresh process with this checkout's antiswing."""
    env = os.environ | {"PYTHONPATH": str(REPO / "src")}
    return subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, env=env, timeout=120
    )


def test_import_antiswing_exposes_the_api_without_mujoco() -> None:
    proc = _python_c(
        "import sys, antiswing\n"
        "assert 'mujoco' not in sys.modules and 'numpy' not in sys.modules\n"
        "v = antiswing.validate\n"
        "assert 'mujoco' not in sys.modules, 'validate imported mujoco'\n"
        "sc = antiswing.scenario_from_dict({'planner': {'method': 'exact'}}, name='api')\n"
        "p = antiswing.plan(sc)\n"
        "assert p.success and antiswing.load_scenario and v\n"
        "print(sorted(set(antiswing.__all__) - set(dir(antiswing))))\n"
    )
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip() == "[]"


def test_the_command_line_freezes_the_heap_before_the_last_collections() -> None:
    """At exit Python's last collections would pass over every object for nothing (0.22 s of a
    cold ``plan`` with figures); ``main`` freezes them first, in an atexit call."""
    proc = _python_c(  # registered before main's, this atexit call runs after it
        "import atexit, gc, sys\n"
        "atexit.register(lambda: print('frozen' if gc.get_freeze_count() else 'not frozen'))\n"
        "from antiswing.cli import main\n"
        "sys.exit(main(['fk', '--q-deg', '0', '0', '0']))\n"
    )
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.splitlines()[-1] == "frozen"


def test_the_readme_crane_file_round_trips(capsys: pytest.CaptureFixture[str]) -> None:
    """README: `antiswing ik --crane examples/my-crane.toml --r 10 2 8`; fk gives the point back."""
    crane = str(REPO / "examples" / "my-crane.toml")
    code, out, err = run(["ik", "--crane", crane, "--r", "10", "2", "8"], capsys)
    assert code == 0, err
    q = json.loads(out)["q_deg"]
    code, out, err = run(["fk", "--crane", crane, "--q-deg", *map(repr, q)], capsys)
    assert code == 0, err
    np.testing.assert_allclose(json.loads(out)["r"], [10.0, 2.0, 8.0], atol=1e-9)
