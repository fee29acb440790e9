"""Vessel motion and base kinematics against finite differences and closed forms."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from antiswing.errors import AntiswingError, ScenarioError
from antiswing.models import vessel
from antiswing.models.kinematics import skew
from antiswing.models.vessel import (
    BaseState,
    FileMotion,
    HarmonicMotion,
    RaoTable,
    SeaMotion,
    StillMotion,
    Vessel,
    VesselMotion,
    rotation_zyx,
)
from antiswing.models.waves import JonswapSpectrum

AMP = np.array([0.3, 0.2, 0.5, math.radians(4), math.radians(3), math.radians(2)])
PER = np.array([9.0, 7.0, 6.0, 8.0, 5.0, 10.0])
PHASE = np.radians([0, 30, 60, 90, 120, 150])


def _motions() -> list[VesselMotion]:
    t = np.linspace(0.0, 40.0, 401)
    log = HarmonicMotion(AMP, PER, PHASE).dofs(t).x
    return [
        HarmonicMotion(AMP, PER, PHASE),
        SeaMotion(JonswapSpectrum(2.5, 8.0), math.radians(150), 3, RaoTable.preset("supply")),
        FileMotion(t, log),
    ]


def _rot_x(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])


def _rot_y(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])


def _rot_z(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def test_rotation_is_rz_ry_rx() -> None:
    r, p, y = 0.3, -0.2, 1.1
    np.testing.assert_allclose(
        rotation_zyx(r, p, y)[0], _rot_z(y) @ _rot_y(p) @ _rot_x(r), atol=1e-15
    )


@pytest.mark.parametrize("k", range(3))
def test_dof_derivatives_against_finite_differences(k: int) -> None:
    m = _motions()[k]
    t = np.linspace(2.0, 30.0, 57)
    h = 1e-4
    d, dp, dm = m.dofs(t), m.dofs(t + h), m.dofs(t - h)
    scale = np.abs(d.x).max(axis=0) + 1e-12
    np.testing.assert_allclose((dp.x - dm.x) / (2 * h) / scale, d.xd / scale, atol=1e-6)
    np.testing.assert_allclose((dp.xd - dm.xd) / (2 * h) / scale, d.xdd / scale, atol=1e-5)


@pytest.mark.parametrize("k", range(3))
def test_base_twist_against_finite_differences(k: int) -> None:
    v = Vessel(_motions()[k], crane_position=np.array([-20.0, 5.0, 8.0]))
    t = np.linspace(2.0, 30.0, 29)
    h = 1e-5
    s, sp, sm = v.base_state(t), v.base_state(t + h), v.base_state(t - h)
    np.testing.assert_allclose((sp.b - sm.b) / (2 * h), s.bd, rtol=1e-6, atol=1e-8)
    np.testing.assert_allclose((sp.bd - sm.bd) / (2 * h), s.bdd, rtol=1e-5, atol=1e-7)
    # omega from R' R^T (skew-symmetric), alpha from omega'
    Rd = (sp.R - sm.R) / (2 * h)
    W = np.einsum("nij,nkj->nik", Rd, s.R)
    np.testing.assert_allclose(W, -np.swapaxes(W, 1, 2), atol=1e-8)
    np.testing.assert_allclose(skew(s.omega), W, atol=1e-8)
    np.testing.assert_allclose((sp.omega - sm.omega) / (2 * h), s.alpha, atol=1e-7)
    # b = d + (R - I) c, and the crane base maps through b + R p
    c = v.crane_position
    np.testing.assert_allclose(s.to_world(np.zeros(3)), s.b)
    np.testing.assert_allclose(s.to_world(-c), s.dofs.x[:, :3] - c, atol=1e-12)
    # to_base inverts to_world, and keeps distances (R is a rotation)
    p = np.random.default_rng(k).normal(size=(t.size, 3)) * 10
    np.testing.assert_allclose(s.to_base(s.to_world(p)), p, atol=1e-12)
    np.testing.assert_allclose(s.to_world(s.to_base(p)), p, atol=1e-12)
    np.testing.assert_allclose(
        np.linalg.norm(s.to_base(p) - s.to_base(np.zeros(3)), axis=1),
        np.linalg.norm(p, axis=1),
        rtol=1e-12,
    )


def test_harmonic_closed_form_and_still_dof() -> None:
    amp = np.array([0.0, 0.0, 0.05, math.radians(2), 0.0, 0.0])
    m = HarmonicMotion(amp, np.array([1e-3, 7, 6, 8, 5, 1e-3]), np.radians([90, 0, 30, 0, 0, 0]))
    t = np.linspace(0, 20, 101)
    x = m.dofs(t).x
    np.testing.assert_array_equal(x[:, [0, 1, 4, 5]], 0.0)
    np.testing.assert_allclose(x[:, 2], 0.05 * np.sin(2 * np.pi * t / 6 + np.pi / 6))
    assert not HarmonicMotion(np.zeros(6), np.ones(6)).moves
    assert not StillMotion().moves
    assert m.moves


def test_still_base_is_identity() -> None:
    s = Vessel(crane_position=np.array([3.0, 1.0, 2.0])).base_state(np.linspace(0, 1, 5))
    assert isinstance(s, BaseState)
    np.testing.assert_array_equal(s.b, 0.0)
    np.testing.assert_array_equal(s.R, np.broadcast_to(np.eye(3), (5, 3, 3)))


def test_sea_elevation_and_heave_follow_long_waves() -> None:
    # long waves (low frequencies): the hull follows the surface, heave RAO -> 1, phase 0
    raos = RaoTable.preset("supply")
    h = raos.transfer([0.2], math.pi)[0]
    assert abs(h[2]) == pytest.approx(1.0, abs=0.01)
    assert abs(h[4]) == pytest.approx(0.2**2 / 9.81, rel=0.02)  # pitch = wave slope k a
    sea = SeaMotion(JonswapSpectrum(2.5, 8.0), math.pi, 11, raos)
    t = np.arange(0.0, 1800.0, 0.5)
    x, eta = sea.dofs(t).x, sea.elevation(t)
    assert 0.3 < np.std(x[:, 2]) / np.std(eta) < 1.0
    # head seas: no sway, roll, yaw by symmetry
    assert np.abs(x[:, [1, 3, 5]]).max() < 1e-9


def test_rao_port_starboard_symmetry() -> None:
    raos = RaoTable.preset("supply")
    w = np.linspace(0.3, 1.3, 7)
    a, b = raos.transfer(w, math.radians(60)), raos.transfer(w, math.radians(300))
    np.testing.assert_allclose(b, a * np.array([1, -1, 1, -1, 1, -1]), atol=1e-12)


def _write(tmp: Path, name: str, text: str) -> Path:
    p = tmp / name
    p.write_text(text)
    return p


def test_file_motion_reads_degrees_and_is_c2(tmp_path: Path) -> None:
    t = np.linspace(0, 10, 51)
    rows = ["t,surge,sway,heave,roll,pitch,yaw"]
    rows += [f"{ti},0,0,{0.1 * math.sin(ti)},{2 * math.sin(ti)},0,0" for ti in t]
    m = FileMotion.from_csv(_write(tmp_path, "m.csv", "\n".join(rows)))
    tt = np.linspace(1, 9, 33)
    d = m.dofs(tt)
    np.testing.assert_allclose(d.x[:, 3], math.radians(2) * np.sin(tt), atol=2e-5)
    np.testing.assert_allclose(d.xdd[:, 2], -0.1 * np.sin(tt), atol=2e-3)
    assert m.t_end == 10.0
    with pytest.raises(AntiswingError, match=r"covers 0\.\.10"):
        m.dofs([11.0])


@pytest.mark.parametrize(
    ("text", "match"),
    [
        ("t,surge\n0,1\n", "header"),
        ("t,surge,sway,heave,roll,pitch,yaw\n0,0,0,0,0,0,x\n", "number"),
        ("t,surge,sway,heave,roll,pitch,yaw\n0,0,0,0,0,0,0\n1,0,0,0,0,0,0\n", "at least 4"),
        (
            "t,surge,sway,heave,roll,pitch,yaw\n"
            + "\n".join(f"{t},0,0,0,0,0,0" for t in [0, 1, 1, 2]),
            "increase strictly",
        ),
        # issue 17 part 3: 1_0 read as 10; 1e300 a false "outside the workspace"; times 1e-300
        # apart a "singular matrix"
        ("t,surge,sway,heave,roll,pitch,yaw\n" + "0,0,0,0,0,0,0\n" * 3 + "1_0,0,0,0,0,0,0\n",
         "number"),
        ("t,surge,sway,heave,roll,pitch,yaw\n"
         + "".join(f"{t},0,0,{h},0,0,0\n" for t, h in [(0, 0), (1, 1e300), (2, 0), (3, 0)]),
         "heave on row 2 is 1e\\+300 m, beyond \\+-1000"),
        ("t,surge,sway,heave,roll,pitch,yaw\n"
         + "".join(f"{t},0,0,0,{r},0,0\n" for t, r in [(0, 0), (1, 0), (2, 91), (3, 0)]),
         "roll on row 3 is 91 deg, beyond \\+-90"),
        ("t,surge,sway,heave,roll,pitch,yaw\n"
         + "".join(f"{k}e-300,0,0,0,0,0,0\n" for k in range(4)),
         "at least 1e-06 s; row 2"),
    ],
)  # fmt: skip
def test_bad_motion_file(tmp_path: Path, text: str, match: str) -> None:
    with pytest.raises(ScenarioError, match=match):
        FileMotion.from_csv(_write(tmp_path, "m.csv", text))


def test_rao_csv_roundtrip_and_errors(tmp_path: Path) -> None:
    head = "omega_rad_s,heading_deg," + ",".join(
        f"{d}_amp,{d}_phase_deg" for d in ("surge", "sway", "heave", "roll", "pitch", "yaw")
    )
    rows = [head]
    for w in (0.5, 1.0):
        for h in (0, 180):
            rows.append(f"{w},{h},0,0,0,0,1,{-90 if h else 0},0,0,2,45,0,0")
    tab = RaoTable.from_csv(_write(tmp_path, "r.csv", "# my source\n" + "\n".join(rows)))
    assert tab.source == "my source"
    h = tab.transfer([0.75], math.pi)[0]
    assert h[2] == pytest.approx(-1j)
    assert h[4] == pytest.approx(math.radians(2) * np.exp(1j * math.pi / 4))
    with pytest.raises(ScenarioError, match="grid"):
        RaoTable.from_csv(_write(tmp_path, "r2.csv", "\n".join(rows[:-1])))
    with pytest.raises(ScenarioError, match="header"):
        RaoTable.from_csv(_write(tmp_path, "r3.csv", "omega,heading\n1,2\n"))
    with pytest.raises(ScenarioError, match="unknown RAO preset 'tanker'"):
        RaoTable.preset("tanker")
    huge = [head] + [r.replace(",1,", ",1e300,", 1) for r in rows[1:]]  # heave 1e300 m/m
    with pytest.raises(ScenarioError, match="a heave amplitude beyond 20 m/m"):
        RaoTable.from_csv(_write(tmp_path, "r4.csv", "\n".join(huge)))


def test_a_motion_log_over_its_row_limit_is_refused(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setattr(vessel, "MAX_MOTION_ROWS", 10)
    rows = "t,surge,sway,heave,roll,pitch,yaw\n"
    assert FileMotion.from_csv(_write(tmp_path, "ok.csv", rows + "".join(
        f"{t},0,0,0,0,0,0\n" for t in range(10)))).t_end == 9.0  # fmt: skip
    with pytest.raises(ScenarioError, match="more than 10 rows, the limit"):
        FileMotion.from_csv(
            _write(tmp_path, "m.csv", rows + "".join(f"{t},0,0,0,0,0,0\n" for t in range(11)))
        )


@pytest.mark.parametrize("bad", [0.0, -3.0])
def test_harmonic_period_must_be_positive(bad: float) -> None:
    with pytest.raises(AntiswingError, match="period of heave must be > 0"):
        HarmonicMotion(AMP, np.array([1, 1, bad, 1, 1, 1.0]))


def test_a_long_sea_record_reports_its_progress(monkeypatch: pytest.MonkeyPatch) -> None:
    """Issue 17 part 3 #7: an hour at 300 Hz ran a minute with no progress line (nor a safe
    point for a signal)."""
    calls: list[tuple[int, int, str]] = []
    monkeypatch.setattr(vessel, "report", lambda d, t, n="": calls.append((d, t, n)))
    sea = SeaMotion(JonswapSpectrum(2.5, 8.0), math.pi, 3, RaoTable.preset("supply"))
    n = 3 * vessel.REPORT_EVERY + 1
    sea.dofs(np.linspace(0.0, 3600.0, n))
    assert [c[0] for c in calls] == [k * vessel.REPORT_EVERY for k in range(4)]
    assert {c[1] for c in calls} == {n}
    calls.clear()
    sea.dofs(np.linspace(0.0, 10.0, 1001))  # a short one: no bar
    assert calls == []
