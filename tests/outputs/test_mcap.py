"""Tests of antiswing.outputs.mcap_log: the MCAP log, read back by the mcap library and its ROS 2
decoder (mcap_ros2.decoder), equals trajectory.csv."""

from __future__ import annotations

import io
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory
from scipy.spatial.transform import Rotation

from antiswing.cli import main
from antiswing.outputs.export import render_outputs, trajectory_columns
from antiswing.planning.planner import Plan, plan
from antiswing.planning.scenario import load_scenario

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


@pytest.fixture(scope="module")
def paper_plan() -> Plan:
    return plan(load_scenario(str(EXAMPLES / "paper.toml")), "paper")


@pytest.fixture(scope="module")
def hoisting_plan() -> Plan:
    return plan(load_scenario(str(EXAMPLES / "slew-and-lower.toml")))


@pytest.fixture(scope="module")
def vessel_plan() -> Plan:
    return plan(load_scenario(str(EXAMPLES / "north-sea.toml"), ["control.hold_s=2.0"]))


def _read_back(data: bytes) -> dict[str, list[tuple[Any, int, Any]]]:
    """topic -> [(schema name, log time ns, decoded message)], in log order."""
    reader = make_reader(io.BytesIO(data), decoder_factories=[DecoderFactory()])
    assert reader.get_header().profile == "ros2"
    out: dict[str, list[tuple[Any, int, Any]]] = {}
    for schema, channel, message, decoded in reader.iter_decoded_messages(log_time_order=True):
        assert channel.message_encoding == "cdr"
        assert schema is not None
        assert schema.encoding == "ros2msg"
        out.setdefault(channel.topic, []).append((schema.name, message.log_time, decoded))
    return out


def _csv(files: dict[str, bytes]) -> dict[str, np.ndarray[Any, np.dtype[np.float64]]]:
    text = files["trajectory.csv"]
    names = text.decode().splitlines()[0].split(",")
    table = np.loadtxt(io.BytesIO(text), delimiter=",", skiprows=1, ndmin=2)
    return {n: table[:, i] for i, n in enumerate(names)}


def _stamp(t: Any) -> float:
    return float(t.sec + t.nanosec * 1e-9)


def _check_equals_csv(p: Plan, joints: list[str], winch: bool) -> dict[str, Any]:
    files = render_outputs(p, formats=("csv", "mcap"), figures=False)
    col = _csv(files)
    topics = _read_back(files["trajectory.mcap"])
    assert set(topics) == {"/joint_trajectory", "/joint_states", "/tf"}
    k = col["t"].size
    q = [f"q{i}" for i in (1, 2, 3)] + (["l"] if winch else [])
    qd = [f"qd{i}" for i in (1, 2, 3)] + (["ld"] if winch else [])
    qdd = [f"qdd{i}" for i in (1, 2, 3)] + (["ldd"] if winch else [])
    expect = {n: np.column_stack([col[c] for c in cs]) for n, cs in (("q", q), ("qd", qd))}
    expect["qdd"] = np.column_stack([col[c] for c in qdd])

    ((name, log_time, traj),) = topics["/joint_trajectory"]
    assert name == "trajectory_msgs/msg/JointTrajectory"
    assert log_time == 0
    assert traj.header.frame_id == "base"
    assert list(traj.joint_names) == joints
    assert len(traj.points) == k
    for key, field in (("q", "positions"), ("qd", "velocities"), ("qdd", "accelerations")):
        got = np.array([list(getattr(pt, field)) for pt in traj.points])
        np.testing.assert_array_equal(got, expect[key])
    tfs = np.array([_stamp(pt.time_from_start) for pt in traj.points])
    np.testing.assert_allclose(tfs, col["t"], rtol=0, atol=1e-9)

    states = topics["/joint_states"]
    assert len(states) == k
    assert {s[0] for s in states} == {"sensor_msgs/msg/JointState"}
    for i, (_, log_time, js) in enumerate(states):
        assert list(js.name) == joints
        assert log_time == pytest.approx(col["t"][i] * 1e9, abs=1)
        assert _stamp(js.header.stamp) == pytest.approx(col["t"][i], abs=1e-9)
        np.testing.assert_array_equal(js.position, expect["q"][i])
        np.testing.assert_array_equal(js.velocity, expect["qd"][i])

    tf = topics["/tf"]
    assert len(tf) == k
    assert {s[0] for s in tf} == {"tf2_msgs/msg/TFMessage"}
    for i, (_, log_time, msg) in enumerate(tf):
        assert log_time == pytest.approx(col["t"][i] * 1e9, abs=1)
        frames = {(f.header.frame_id, f.child_frame_id): f.transform for f in msg.transforms}
        assert set(frames) == {("world", "base"), ("base", "tcp"), ("tcp", "payload")}
        tr = frames[("base", "tcp")].translation
        np.testing.assert_array_equal([tr.x, tr.y, tr.z], [col[c][i] for c in "xyz"])
    return {"col": col, "tf": tf}


def test_mcap_equals_trajectory_csv(paper_plan: Plan) -> None:
    got = _check_equals_csv(paper_plan, ["slew", "boom", "jib"], winch=False)
    col, tf = got["col"], got["tf"]
    sc = paper_plan.scenario
    for i in (0, 200, len(tf) - 1):  # the payload hangs on the cable at the planned swing
        frames = {f.child_frame_id: f.transform for f in tf[i][2].transforms}
        p = frames["payload"].translation
        assert np.hypot(np.hypot(p.x, p.y), p.z) == pytest.approx(sc.cable_length, rel=1e-12)
        assert np.arctan2(np.hypot(p.x, p.y), -p.z) == pytest.approx(abs(col["theta"][i]), abs=1e-9)


def test_mcap_of_a_hoisting_plan_has_the_winch(hoisting_plan: Plan) -> None:
    assert "l" in trajectory_columns(hoisting_plan)
    got = _check_equals_csv(hoisting_plan, ["slew", "boom", "jib", "winch"], winch=True)
    col, tf = got["col"], got["tf"]
    assert np.ptp(col["l"]) == pytest.approx(5.0, abs=1e-6)
    for i in (0, len(tf) // 2, len(tf) - 1):  # the payload at the cable's length below the TCP
        frames = {f.child_frame_id: f.transform for f in tf[i][2].transforms}
        p = frames["payload"].translation
        np.testing.assert_allclose(np.linalg.norm([p.x, p.y, p.z]), col["l"][i], rtol=1e-9)


def test_mcap_on_a_moving_vessel(vessel_plan: Plan) -> None:
    got = _check_equals_csv(vessel_plan, ["slew", "boom", "jib"], winch=False)
    col, tf = got["col"], got["tf"]
    for i in (0, len(tf) // 2, len(tf) - 1):  # world -> base -> tcp is the world TCP
        frames = {f.child_frame_id: f.transform for f in tf[i][2].transforms}
        b, r = frames["base"].translation, frames["base"].rotation
        tcp = frames["tcp"].translation
        rot = Rotation.from_quat([r.x, r.y, r.z, r.w])
        world = np.array([b.x, b.y, b.z]) + rot.apply([tcp.x, tcp.y, tcp.z])
        np.testing.assert_allclose(world, [col[c][i] for c in ("xw", "yw", "zw")], atol=1e-9)
        euler = rot.as_euler("ZYX")  # yaw, pitch, roll
        np.testing.assert_allclose(euler[::-1], [col[c][i] for c in ("roll", "pitch", "yaw")])


def test_plan_format_mcap_writes_the_log(tmp_path: Path) -> None:
    out = tmp_path / "res"
    argv = ["plan", str(EXAMPLES / "paper.toml"), "--method", "paper", "--no-figures"]
    assert main([*argv, "--format", "csv", "mcap", "--out", str(out), "--quiet"]) == 0
    assert sorted(f.name for f in out.iterdir()) == [
        "metrics.json",
        "trajectory.csv",
        "trajectory.mcap",
    ]
    topics = _read_back((out / "trajectory.mcap").read_bytes())
    assert (
        len(topics["/joint_states"])
        == _csv({"trajectory.csv": (out / "trajectory.csv").read_bytes()})["t"].size
    )
    # a second run replaces the result, the log included (antiswing wrote it)
    assert main([*argv, "--format", "mcap", "--out", str(out), "--quiet"]) == 0
    assert sorted(f.name for f in out.iterdir()) == ["metrics.json", "trajectory.mcap"]


def test_mcap_messages_decode_with_rosbags_typestore(hoisting_plan: Plan) -> None:
    """The CDR bytes are the standard messages: rosbags' own ROS 2 Jazzy types read them."""
    from rosbags.typesys import Stores, get_typestore

    store = get_typestore(Stores.ROS2_JAZZY)
    data = render_outputs(hoisting_plan, formats=("mcap",), figures=False)["trajectory.mcap"]
    seen = set()
    for schema, channel, message in make_reader(io.BytesIO(data)).iter_messages():
        assert schema is not None
        msg = store.deserialize_cdr(message.data, schema.name)
        if channel.topic == "/joint_states" and channel.topic not in seen:
            assert list(msg.name) == ["slew", "boom", "jib", "winch"]
            np.testing.assert_array_equal(msg.position[3], hoisting_plan.trajectory.cable_length[0])
        seen.add(channel.topic)
    assert seen == {"/joint_trajectory", "/joint_states", "/tf"}
