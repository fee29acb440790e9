"""Tests of the ``antiswing`` command line: fk, ik, plan (its files) and every error path.

Every error caused by the input must give exit code 2, exactly one line on stderr, no traceback,
and write nothing into ``--out``.
"""

from __future__ import annotations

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
    return {"bad": bad, "latin": latin, "unknown": unknown, "slow": slow, "singular": singular}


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
    ("distance-50", ["{paper}", "--set", "move.distance=50"], "diverged"),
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
