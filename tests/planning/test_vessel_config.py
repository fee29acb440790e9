"""The [vessel] and [control] tables, and planned moves on a moving base."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from antiswing.errors import LimitViolationError, ScenarioError
from antiswing.models.vessel import FileMotion, HarmonicMotion, SeaMotion, StillMotion
from antiswing.outputs.export import TRAJECTORY_COLUMNS, VESSEL_COLUMNS, render_outputs
from antiswing.planning.planner import plan
from antiswing.planning.scenario import UNSET, load_scenario, scenario_from_dict
from antiswing.planning.trajectory import world_tcp

REPO = Path(__file__).resolve().parents[2]
PAPER = REPO / "examples" / "paper.toml"
STEWART = REPO / "examples" / "stewart.toml"
NORTH_SEA = REPO / "examples" / "north-sea.toml"


def test_examples_load() -> None:
    st = load_scenario(STEWART)
    assert isinstance(st.vessel.motion, HarmonicMotion)
    assert st.control.compensation == "feedforward"
    ns = load_scenario(NORTH_SEA)
    assert isinstance(ns.vessel.motion, SeaMotion)
    assert ns.vessel.motion.spectrum.hs_m == 2.5
    assert isinstance(load_scenario(PAPER).vessel.motion, StillMotion)


def test_still_vessel_changes_no_result() -> None:
    ref = plan(load_scenario(PAPER, ["planner.method=exact"]))
    for extra in (
        ['vessel.motion="none"', "vessel.crane_position=[3,2,1]", 'control.compensation="none"'],
        ['vessel.motion="harmonic"', "vessel.harmonic.period_s=[1,2,3,4,5,6]"],  # amplitudes 0
    ):
        p = plan(load_scenario(PAPER, ["planner.method=exact", *extra]))
        a, b = render_outputs(ref, figures=False), render_outputs(p, figures=False)
        assert a["trajectory.csv"] == b["trajectory.csv"]
        ma, mb = ref.metrics.to_dict(), p.metrics.to_dict()
        assert "tcp_world_max_error_m" not in mb
        ma.pop("plan_time_s"), mb.pop("plan_time_s")
        assert ma == mb


def _hermite_midpoints(t: np.ndarray, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
    h = np.diff(t)[:, None]
    return 0.5 * (q[:-1] + q[1:]) + h / 8 * (qd[:-1] - qd[1:])


def test_stewart_feedforward_holds_the_world_line_and_none_leaves_it() -> None:
    sc = load_scenario(STEWART)
    p = plan(sc)
    assert p.metrics.tcp_world_max_error_m is not None
    assert p.metrics.tcp_world_max_error_m < 1e-3
    # independent of IK at the samples: between them, q from the 100 Hz references (q and q'
    # by cubic Hermite) through FK and the base pose, against the planned world line at 200 Hz
    fine = p.joints_at(200.0)
    assert np.allclose(fine.t[::2], p.joints.t)
    mid_t = fine.t[1::2]
    q_mid = _hermite_midpoints(p.joints.t, p.joints.q, p.joints.qd)
    rw = world_tcp(sc.crane, q_mid, sc.vessel.base_state(mid_t))
    r_plan = world_tcp(sc.crane, fine.q[1::2], sc.vessel.base_state(mid_t))
    assert np.abs(rw - r_plan).max() < 1e-3
    line = sc.r_start_world + np.outer(
        np.interp(mid_t, p.samples["t"], p.samples["s"]), sc.direction
    )
    assert np.linalg.norm(r_plan - line, axis=1).max() < 2e-3  # linear interpolation of s
    # the same move without compensation: the platform carries the TCP off the line
    off = plan(load_scenario(STEWART, ['control.compensation="none"']))
    assert off.metrics.tcp_world_max_error_m is not None
    assert off.metrics.tcp_world_max_error_m > 0.1
    np.testing.assert_allclose(off.joints.q, plan(load_scenario(PAPER, _fixed())).joints.q)


def _fixed() -> list[str]:
    return ["planner.method=exact", "limits.max_accel=9.81"]


def test_trajectory_csv_gains_world_and_vessel_columns() -> None:
    p = plan(load_scenario(STEWART))
    text = render_outputs(p, figures=False)["trajectory.csv"].decode()
    assert text.splitlines()[0].split(",") == [*TRAJECTORY_COLUMNS, *VESSEL_COLUMNS]
    data = np.loadtxt(text.splitlines()[1:], delimiter=",")
    # the move and its hold (feedforward: the joints go on compensating)
    assert data[-1, 0] == pytest.approx(p.metrics.motion_end_s + p.scenario.control.hold_s)
    k = TRAJECTORY_COLUMNS.index("x")
    w = len(TRAJECTORY_COLUMNS)  # the world TCP and the DOFs follow trajectory.csv's own columns
    # world TCP = b + R (base-frame TCP)
    base = p.scenario.vessel.base_state(data[:, 0])
    np.testing.assert_allclose(base.to_world(data[:, k : k + 3]), data[:, w : w + 3], atol=1e-12)
    np.testing.assert_allclose(data[:, w + 3 : w + 9], base.dofs.x, atol=1e-12)


def test_compensation_beyond_the_joint_speed_is_an_error() -> None:
    big = ["vessel.harmonic.amplitude=[0,0,0,0,0,10]", "vessel.harmonic.period_s=[1,1,1,1,1,0.5]"]
    with pytest.raises(LimitViolationError, match=r"joint \w+ reaches speed .* above its limit"):
        plan(load_scenario(STEWART, big))


def _log(path: Path, t: np.ndarray, x: np.ndarray) -> None:
    rows = ["t,surge,sway,heave,roll,pitch,yaw"]
    xd = x.copy()
    xd[:, 3:] = np.degrees(xd[:, 3:])
    rows += [",".join(f"{v:.17g}" for v in (ti, *xi)) for ti, xi in zip(t, xd, strict=True)]
    path.write_text("\n".join(rows) + "\n")


def test_file_motion_relative_to_scenario_reproduces_harmonic(tmp_path: Path) -> None:
    st = load_scenario(STEWART)
    t = np.arange(0.0, 30.0, 0.02)
    _log(tmp_path / "log.csv", t, st.vessel.motion.dofs(t).x)
    scen = tmp_path / "s.toml"
    scen.write_text(
        STEWART.read_text()
        .replace('motion = "harmonic"', 'motion = "file"\nfile = "log.csv"')
        .split("[vessel.harmonic]")[0]  # the last table: a file motion reads none of it
    )
    sf = load_scenario(scen)
    assert isinstance(sf.vessel.motion, FileMotion)
    pf, ph = plan(sf), plan(st)
    assert pf.metrics.tcp_world_max_error_m is not None
    assert pf.metrics.tcp_world_max_error_m < 1e-3
    np.testing.assert_allclose(pf.joints.q, ph.joints.q, atol=1e-6)
    np.testing.assert_allclose(pf.joints.qd, ph.joints.qd, atol=1e-4)


HARMONIC = 'vessel.motion="harmonic"'


@pytest.mark.parametrize(
    ("overrides", "match"),
    [
        (['vessel.motion="sea"', "vessel.sea.hs_m=-1"], "vessel.sea.hs_m must be"),
        (['vessel.motion="sea"', "vessel.sea.tp_s=0"], "vessel.sea.tp_s must be"),
        # found by the fuzz test below in CI: Tp = 2e-121 s overflowed the spectrum
        (
            ['vessel.motion="sea"', "vessel.sea.tp_s=2e-121"],
            r"vessel.sea.tp_s must be a finite number >= 1 and <= 40 s",
        ),
        (
            [HARMONIC, "vessel.harmonic.period_s=[1,1,0,1,1,1]"],
            r"period_s\[2\] must be in 0.1..3600 s",
        ),
        # issue 17 part 3.11: 1e-300 s overflowed A w^2 (warnings, a non-finite trajectory)
        (
            [HARMONIC, "vessel.harmonic.period_s=[1e-300,1,1,1,1,1]"],
            r"period_s\[0\] must be in 0.1..3600 s, got 1e-300$",
        ),
        (
            [HARMONIC, "vessel.harmonic.period_s=[1,1,1,1,1,1e5]"],
            r"period_s\[5\] must be in 0.1..3600",
        ),
        (
            [HARMONIC, "vessel.harmonic.amplitude=[0,0,1e5,0,0,0]"],
            r"amplitude\[2\] must be at most 30 m in magnitude, got 100000$",
        ),
        (
            ["vessel.crane_position=[0,-1e5,0]"],
            r"crane_position\[1\] must be at most 500 m in magnitude \(from the motion's "
            r"reference point\), got -100000$",
        ),
        (
            [HARMONIC, "vessel.harmonic.amplitude=[0,0,0,-90,0,0]"],
            r"amplitude\[3\] must be at most 45 deg in magnitude, got -90$",
        ),
        (['vessel.motion="sea"', 'vessel.raos="tanker"'], "unknown RAO preset 'tanker'"),
        (['vessel.motion="sea"', 'vessel.raos="nowhere.csv"'], "does not exist"),
        (['vessel.motion="wobble"'], "vessel.motion must be one of"),
        (['vessel.motion="file"'], "vessel.file must be"),
        (['control.compensation="maybe"'], "control.compensation must be"),
        (["control.hold_s=-1"], "control.hold_s must be"),
        (['vessel.motion="sea"', "vessel.sea.seed=-1"], "vessel.sea.seed must be"),
        # issue 17 part 3.15: "must be an integer >= 0" hid the bound
        (
            ['vessel.motion="sea"', "vessel.sea.seed=100000000000000000000"],
            r"vessel.sea.seed must be an integer in 0..9223372036854775807 \(2\^63 - 1\)",
        ),
    ],
)
def test_bad_vessel_keys(overrides: list[str], match: str) -> None:
    with pytest.raises(ScenarioError, match=match):
        load_scenario(PAPER, overrides)


@pytest.mark.parametrize(
    ("scenario", "overrides", "match"),
    [
        # issue 17 part 3.13: keys of a motion kind the scenario does not use did nothing
        ("north-sea", ["vessel.harmonic.period_s=[5,5,5,5,5,5]"], r"^vessel.harmonic is read only "
         r"with vessel.motion = 'harmonic', and the motion is 'sea': remove it \(--unset "
         r"vessel.harmonic\)"),
        ("paper", ['vessel.file="log.csv"'], r"^vessel.file is read only with vessel.motion = "
         r"'file', and the motion is 'none'"),
        ("stewart", ['vessel.motion="sea"'], r"^vessel.harmonic is read only"),
        ("north-sea", ['vessel.motion="harmonic"'], r"^vessel.sea is read only"),
    ],
)  # fmt: skip
def test_keys_of_another_motion_kind_are_refused(
    scenario: str, overrides: list[str], match: str
) -> None:
    path = PAPER.parent / f"{scenario}.toml"
    with pytest.raises(ScenarioError, match=match):
        load_scenario(path, overrides)
    if scenario == "stewart":  # switched with --unset, the same scenario loads
        sc = load_scenario(path, [*overrides, UNSET + "vessel.harmonic"])
        assert isinstance(sc.vessel.motion, SeaMotion)


def test_short_motion_file_is_refused(tmp_path: Path) -> None:
    t = np.linspace(0.0, 10.0, 101)
    _log(tmp_path / "log.csv", t, np.zeros((t.size, 6)))
    over = ['vessel.motion="file"', f'vessel.file="{tmp_path / "log.csv"}"']
    with pytest.raises(ScenarioError, match=r"covers 10 s, shorter than the move and hold"):
        load_scenario(PAPER, over)
    assert load_scenario(PAPER, [*over, "control.hold_s=5"]).control.hold_s == 5


def test_north_sea_feedforward_and_without() -> None:
    ff = plan(load_scenario(NORTH_SEA))
    none = plan(load_scenario(NORTH_SEA, ['control.compensation="none"']))
    assert ff.metrics.tcp_world_max_error_m is not None
    assert none.metrics.tcp_world_max_error_m is not None
    assert ff.metrics.tcp_world_max_error_m < 1e-3
    assert none.metrics.tcp_world_max_error_m > 0.5
    assert math.isfinite(ff.metrics.residual_swing_deg)


_VESSEL_KEYS = [
    ("vessel", "motion"),
    ("vessel", "crane_position"),
    ("vessel", "harmonic", "amplitude"),
    ("vessel", "harmonic", "period_s"),
    ("vessel", "harmonic", "phase_deg"),
    ("vessel", "sea", "hs_m"),
    ("vessel", "sea", "tp_s"),
    ("vessel", "sea", "gamma"),
    ("vessel", "sea", "heading_deg"),
    ("vessel", "sea", "seed"),
    ("vessel", "raos"),
    ("vessel", "file"),
    ("control", "compensation"),
    ("control", "hold_s"),
    ("vessel", "bogus"),
]
_scalar = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.integers(-(10**20), 10**20),
    st.booleans(),
    st.text(max_size=8),
    st.sampled_from(["none", "harmonic", "sea", "file", "supply", "feedforward", "x.csv"]),
)
_value = st.one_of(
    _scalar,
    st.lists(_scalar, max_size=7),
    st.dictionaries(st.text(max_size=3), _scalar, max_size=2),
)


@settings(max_examples=400, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    st.sampled_from(["none", "harmonic", "sea"]),
    st.lists(st.tuples(st.sampled_from(_VESSEL_KEYS), _value), max_size=4),
)
def test_fuzz_vessel_keys_load_or_fail_with_a_scenario_error(
    motion: str, edits: list[tuple[tuple[str, ...], Any]]
) -> None:
    raw: dict[str, Any] = {"vessel": {"motion": motion}}
    for path, value in edits:
        node = raw
        for k in path[:-1]:
            node = node.setdefault(k, {}) if isinstance(node.get(k, {}), dict) else {}
        node[path[-1]] = value
    message = ""
    try:
        sc = scenario_from_dict(raw)
    except ScenarioError as e:
        message = str(e)
    if message:
        assert "\n" not in message
    else:
        assert sc.vessel.base_state([0.0, 1.0]).b.shape == (2, 3)
