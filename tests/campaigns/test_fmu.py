"""``antiswing fmu``: an FMI 2.0 co-simulation FMU that FMPy loads and replays at 100 Hz to
match ``trajectory.csv`` to 1e-6, honours ``start_time``, interpolates between samples to the
planner's own finer resampling, and carries the winch columns where a plan hoists."""

from __future__ import annotations

import math
import zipfile
from dataclasses import replace
from pathlib import Path
from typing import Any

import fmpy
import fmpy.fmi1
import numpy as np
import pytest
from fmpy.validation import validate_fmu

from antiswing.cli import main
from antiswing.errors import AntiswingError
from antiswing.outputs.export import TRAJECTORY_COLUMNS
from antiswing.outputs.fmu import WINCH_COLUMNS, build_fmu, fmu_table, fmu_variables
from antiswing.planning.planner import plan
from antiswing.planning.scenario import load_scenario

REPO = Path(__file__).resolve().parents[2]
PAPER = str(REPO / "examples" / "paper.toml")
RATE = 100.0
#: trajectory.csv's column -> the FMU's output of the paper crane (slew, boom, jib)
NAME = {
    **{c: c for c in TRAJECTORY_COLUMNS[1:]},
    **{
        f"{k}{i + 1}": f"{k}_{j}"
        for k in ("q", "qd", "qdd")
        for i, j in enumerate(("slew", "boom", "jib"))
    },
}


def _reference(path: Path) -> np.ndarray[Any, Any]:
    return np.genfromtxt(path, delimiter=",", names=True)


def _simulate(fmu: Path, stop: float, interval: float, start_time: float = 0.0) -> Any:
    return fmpy.simulate_fmu(
        str(fmu),
        stop_time=stop,
        step_size=interval,
        output_interval=interval,
        start_values={"start_time": start_time},
    )


@pytest.fixture(scope="module", params=["paper", "exact"])
def built(request: pytest.FixtureRequest, tmp_path_factory: pytest.TempPathFactory) -> Any:
    d = tmp_path_factory.mktemp(f"fmu-{request.param}")
    common = ["--set", f"planner.method={request.param}", "--quiet"]
    assert main(["plan", PAPER, "--no-figures", "--out", str(d / "plan"), *common]) == 0
    assert main(["fmu", PAPER, "--out", str(d / "planner.fmu"), *common]) == 0
    return d / "planner.fmu", _reference(d / "plan" / "trajectory.csv")


def test_model_description(built: Any) -> None:
    fmu, _ = built
    md = fmpy.read_model_description(str(fmu))
    assert md.fmiVersion == "2.0"
    assert md.coSimulation is not None
    assert md.modelExchange is None
    outputs = [v.name for v in md.modelVariables if v.causality == "output"]
    assert outputs == [NAME[c] for c in TRAJECTORY_COLUMNS[1:]]
    assert outputs[8:11] == ["q_slew", "q_boom", "q_jib"]  # the joints' names, not q1..q3
    units = {v.name: v.unit for v in md.modelVariables}
    assert units["q_boom"] == "rad"
    assert units["qd_jib"] == "rad/s"
    assert units["qdd_slew"] == "rad/s2"
    assert units["x"] == "m"
    assert units["ld"] == "m/s"
    assert units["start_time"] == "s"
    assert {u.name for u in md.unitDefinitions} == set(units.values())
    (start,) = [v for v in md.modelVariables if v.name == "start_time"]
    assert start.causality == "parameter"
    names = zipfile.ZipFile(fmu).namelist()
    assert "resources/trajectory.csv" in names
    assert "binaries/linux64/AntiswingPlanner.so" in names


def test_fmpy_replay_at_100_hz_matches_trajectory_csv(built: Any) -> None:
    fmu, ref = built
    n = int(np.floor(ref["t"][-1] * RATE + 1e-9))  # the 100 Hz rows (the last may be off-grid)
    res = _simulate(fmu, n / RATE, 1.0 / RATE)
    assert len(res) == n + 1
    assert np.allclose(res["time"], ref["t"][: n + 1], atol=1e-9)
    for name in TRAJECTORY_COLUMNS[1:]:
        err = np.abs(res[NAME[name]] - ref[name][: n + 1]).max()
        assert err <= 1e-6, (name, err)


def test_start_time_delays_the_move(built: Any) -> None:
    fmu, ref = built
    delay = 1.5
    res = _simulate(fmu, delay + 2.0, 1.0 / RATE, start_time=delay)
    before = res["time"] < delay - 1e-9
    assert before.any()
    for name in ("q1", "q2", "q3", "x", "theta"):
        assert np.allclose(res[NAME[name]][before], ref[name][0], atol=1e-12)
        k = np.round((res["time"][~before] - delay) * RATE).astype(int)
        assert np.abs(res[NAME[name]][~before] - ref[name][k]).max() <= 1e-6


def test_fmpy_validates_the_fmu(built: Any) -> None:
    """FMPy's checks of modelDescription.xml (schema, ModelStructure with its
    InitialUnknowns, start values, units) find nothing."""
    fmu, _ = built
    assert validate_fmu(str(fmu)) == []


@pytest.mark.parametrize("value", [math.nan, math.inf, -math.inf])
def test_a_non_finite_start_time_is_refused(built: Any, value: float) -> None:
    fmu, _ = built
    with pytest.raises(fmpy.fmi1.FMICallException, match="fmi2SetReal"):
        _simulate(fmu, 1.0, 0.1, start_time=value)


def test_outside_its_window_the_fmu_holds_at_rest(tmp_path: Path) -> None:
    """Before start_time and after the end: q held, every rate zero, even where the plan's
    first or last row moves (a plan cut short here, mid-motion)."""
    p = plan(load_scenario(PAPER, ["planner.method=exact"]))
    k = p.joints.t.size // 2
    cut = replace(
        p,
        samples={n: a[: k + 1] for n, a in p.samples.items()},
        trajectory=replace(
            p.trajectory,
            t=p.trajectory.t[: k + 1],
            r=p.trajectory.r[: k + 1],
            v=p.trajectory.v[: k + 1],
            a=p.trajectory.a[: k + 1],
        ),
        joints=replace(
            p.joints,
            **{
                n: getattr(p.joints, n)[: k + 1]
                for n in ("t", "q", "qd", "qdd", "r", "v", "a", "det_J")
            },
        ),
    )
    assert abs(cut.joints.qd[-1, 0]) > 0.1  # the last row moves
    fmu = build_fmu(cut, tmp_path / "cut.fmu")
    t_end = float(cut.joints.t[-1])
    res = _simulate(fmu, 1.0 + t_end + 1.0, 0.01, start_time=1.0)
    before, after = res["time"] < 1.0 - 1e-9, res["time"] > 1.0 + t_end + 1e-9
    assert before.any()
    assert after.any()
    for v in fmu_variables(cut):
        y = res[v.name]
        if v.rate:
            assert np.all(y[before] == 0.0), v.name
            assert np.all(y[after] == 0.0), v.name
        else:
            assert np.all(y[after] == y[after][0]), v.name
    assert res["q_slew"][after][0] == pytest.approx(cut.joints.q[-1, 0], abs=1e-12)
    inside = ~before & ~after
    assert np.abs(res["qd_slew"][inside]).max() > 0.1


def test_between_samples_the_fmu_follows_the_plan(tmp_path: Path) -> None:
    """At 1 kHz the FMU (Hermite between 100 Hz rows) agrees with the planner's own 1 kHz
    resampling of its fine grid, an independent interpolation."""
    p = plan(load_scenario(PAPER, ["planner.method=exact"]))
    fmu = build_fmu(p, tmp_path / "p.fmu")
    fine = p.joints_at(1000.0)
    stop = float(np.floor(fine.t[-1] * 1000) / 1000)
    res = _simulate(fmu, stop, 1e-3)
    k = len(res)
    assert np.abs(res["q_boom"] - fine.q[:k, 1]).max() < 1e-5  # rad
    assert np.abs(res["qd_boom"] - fine.qd[:k, 1]).max() < 1e-3  # rad/s
    # and the linear interpolation alone would be worse: the Hermite matters
    lin = np.interp(fine.t[:k], p.joints.t, p.joints.q[:, 1])
    assert np.abs(lin - fine.q[:k, 1]).max() > 10 * np.abs(res["q_boom"] - fine.q[:k, 1]).max()


def test_a_hoisting_plan_carries_the_winch(tmp_path: Path) -> None:
    """The extension point for hoisting: a trajectory with a cable length adds l, ld, ldd."""
    p = plan(load_scenario(PAPER, ["planner.method=exact"]))
    t = p.trajectory.t
    T = float(t[-1])
    length = 1.0 + 0.2 * (t / T) ** 2
    hoisting = replace(
        p,
        trajectory=replace(
            p.trajectory,
            cable_length=length,
            cable_rate=0.4 * t / T**2,
            cable_accel=np.full_like(t, 0.4 / T**2),
        ),
    )
    cols, table = fmu_table(hoisting)
    assert cols == TRAJECTORY_COLUMNS  # trajectory.csv's columns, the winch among them
    il = cols.index("l")
    assert cols[il : il + 3] == WINCH_COLUMNS
    assert np.array_equal(table[:, il], length)
    fmu = build_fmu(hoisting, tmp_path / "h.fmu")
    n = int(np.floor(T * RATE + 1e-9))
    res = _simulate(fmu, n / RATE, 1.0 / RATE)
    assert validate_fmu(str(fmu)) == []
    assert np.abs(res["l"] - length[: n + 1]).max() <= 1e-6
    assert np.abs(res["ld"] - 0.4 * t[: n + 1] / T**2).max() <= 1e-6
    _, plain = fmu_table(p)  # a fixed cable: l is the cable length, l' = l'' = 0
    assert np.all(plain[:, il] == p.scenario.cable_length)
    assert np.all(plain[:, il + 1 : il + 3] == 0.0)


@pytest.mark.parametrize(
    ("args", "needle"),
    [
        (["--out", "{d}/planner.zip"], "ending in .fmu"),
        (["--out", "{d}/x.fmu", "--set", "move.duration=0.5", "--set", "planner.method=exact"], ""),
        (["--out", "{d}/x.fmu", "--set", "payload.nope=1"], "unknown key"),
    ],
)
def test_bad_input_one_line_exit_2_nothing_written(
    args: list[str], needle: str, tmp_path: Path, capsys: Any
) -> None:
    d = tmp_path / "out"
    code = main(["fmu", PAPER, *[a.format(d=d) for a in args]])
    err = capsys.readouterr().err
    assert code == 2
    assert err.count("\n") == 1
    assert needle in err
    assert not d.exists()


def test_out_replaces_only_an_fmu_antiswing_wrote(tmp_path: Path, capsys: Any) -> None:
    out = tmp_path / "planner.fmu"
    out.write_bytes(b"a file of someone else's")
    assert main(["fmu", PAPER, "--out", str(out), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1
    assert "not an FMU antiswing wrote" in err
    assert out.read_bytes() == b"a file of someone else's"
    other = tmp_path / "other.fmu"  # an FMU, but another model's
    with zipfile.ZipFile(other, "w") as z:
        z.writestr("modelDescription.xml", '<fmiModelDescription modelName="Servo"/>')
    before = other.read_bytes()
    assert main(["fmu", PAPER, "--out", str(other), "--quiet"]) == 2
    assert other.read_bytes() == before
    mine = tmp_path / "mine.fmu"
    common = ["--quiet", "--set", "planner.method=exact"]
    assert main(["fmu", PAPER, "--out", str(mine), *common]) == 0
    first = fmpy.read_model_description(str(mine)).guid
    assert main(["fmu", PAPER, "--out", str(mine), *common]) == 0  # its own: replaced
    assert fmpy.read_model_description(str(mine)).guid != first


def test_joint_names_become_fmi_identifiers() -> None:
    p = plan(load_scenario(PAPER, ["planner.method=exact"]))
    crane = replace(p.scenario.crane, joint_names=("main-slew", "boom.1", "jib"))
    names = [v.name for v in fmu_variables(replace(p, scenario=replace(p.scenario, crane=crane)))]
    assert names[8:11] == ["q_main_slew", "q_boom_1", "q_jib"]
    clash = replace(p.scenario.crane, joint_names=("a-b", "a_b", "jib"))
    with pytest.raises(AntiswingError, match="same name"):
        fmu_variables(replace(p, scenario=replace(p.scenario, crane=clash)))
