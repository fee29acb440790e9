"""MuJoCo runs: computed-torque tracking of planned moves, swing angles, divergence."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from mujoco_cases import four_joint_crane
from mujoco_cases import paper_move as _paper_move
from scipy.integrate import solve_ivp

import antiswing.simulation.mujoco as mb
from antiswing.errors import SimulationDivergedError

G = mb.GRAVITY


def test_paper_move_tracks_tcp_and_swings_like_planar_pendulum() -> None:
    crane, jt, u, T = _paper_move()
    l, settle = 1.0, 2.0
    res = mb.simulate(
        crane, jt.t, jt.q, jt.qd, jt.qdd, cable_length=l, line_direction=u, settle_time=settle
    )
    assert res.success, res.message
    assert res.t[0] == 0.0
    assert res.t[-1] == pytest.approx(T + settle)
    assert res.tcp_max_error_m < 1e-3  # measured 3.1e-6 m
    # tighter: neglecting the payload's coupling in the computed torque gives 7e-5 m
    assert res.tcp_max_error_m < 2e-5
    # the reference TCP is the planned straight line, and the crane ends at its end
    off_line = np.cross(res.r_tcp_ref - jt.r[0], u)
    assert np.abs(off_line).max() < 1e-9
    assert np.abs(res.r_tcp_ref[-1] - jt.r[-1]).max() < 1e-9

    def sdd(t: float) -> float:
        tau = min(t / T, 1.0)
        return 3.0 * (60 * tau - 180 * tau**2 + 120 * tau**3) / T**2

    def rhs(t: float, y: np.ndarray) -> list[float]:
        return [y[1], -(sdd(t) * np.cos(y[0]) + G * np.sin(y[0])) / l]

    ref = solve_ivp(
        rhs, (0, res.t[-1]), [0.0, 0.0], t_eval=res.t, rtol=1e-10, atol=1e-12, max_step=1e-2
    )
    err = np.degrees(np.abs(res.theta_in_plane - ref.y[0]).max())
    assert err < 0.2, err
    assert res.out_of_plane_max_deg < 0.05
    assert res.in_plane_max_deg > 10.0  # a real swing was compared (measured ~28.6 deg)
    assert res.residual_swing_deg > 5.0  # the plain quintic leaves the payload swinging


def test_four_joint_crane_follows_joint_space_references() -> None:
    crane = four_joint_crane()
    T = 1.0
    t = np.linspace(0.0, T, 201)  # 200 Hz references, interpolated to the 1 ms timestep
    A = np.array([0.6, -0.3, 0.4, 0.5])
    q0 = np.array([0.2, 0.3, -0.2, 0.0])
    c, s = np.cos(np.pi * t / T), np.sin(np.pi * t / T)
    q = q0 + np.outer((1 - c) / 2, A)
    qd = np.outer(np.pi / T * s / 2, A)
    qdd = np.outer((np.pi / T) ** 2 * c / 2, A)
    res = mb.simulate(
        crane,
        t,
        q,
        qd,
        qdd,
        cable_length=0.7,
        payload_mass=5.0,
        damping_ratio=0.05,
        line_direction=[1, 0, 0],
        settle_time=0.5,
    )
    assert res.success, res.message
    assert res.tcp_max_error_m < 1e-3
    assert np.allclose(res.q[-1], q[-1], atol=1e-5)
    assert res.in_plane_max_deg > 1.0


def test_initial_swing_angle_and_convention() -> None:
    crane, jt, u, _ = _paper_move()
    q = np.tile(jt.q[0], (2, 1))
    res = mb.simulate(
        crane,
        [0.0, 0.1],
        q,
        np.zeros_like(q),
        np.zeros_like(q),
        cable_length=1.0,
        line_direction=u,
        settle_time=0.0,
        theta0=np.radians(10.0),
    )
    assert np.degrees(res.theta_in_plane[0]) == pytest.approx(10.0, abs=1e-9)
    d = res.r_payload[0] - res.r_tcp[0]
    assert d @ u > 0
    assert abs(d[2] + np.cos(np.radians(10.0))) < 1e-12
    assert res.out_of_plane_max_deg < 1e-5  # measured 1e-7 deg (tracking jitter)
    assert res.theta_in_plane[-1] < res.theta_in_plane[0]  # falling back towards vertical


def test_swing_angles_conventions() -> None:
    u = np.array([0.6, 0.8, 0.0])
    n = np.cross([0, 0, 1], u)
    th = np.radians(25.0)
    d = 2.0 * (np.sin(th) * u - np.cos(th) * np.array([0, 0, 1]))
    a_in, a_out, total = mb.swing_angles(d, u)
    assert a_in == pytest.approx(th)
    assert a_out == pytest.approx(0.0)
    assert total == pytest.approx(th)
    a_in, a_out, total = mb.swing_angles(np.array([0, 0, -1.0]) + np.tan(0.1) * n, u)
    assert a_in == pytest.approx(0.0)
    assert a_out == pytest.approx(0.1)
    assert total == pytest.approx(0.1)


# ----------------------------------------------------------------------------------------------
# Errors
# ----------------------------------------------------------------------------------------------


def test_huge_timestep_diverges() -> None:
    crane, jt, u, _ = _paper_move()
    with pytest.raises(SimulationDivergedError, match="diverged"):
        mb.simulate(
            crane,
            jt.t,
            jt.q,
            jt.qd,
            jt.qdd,
            cable_length=1.0,
            line_direction=u,
            settle_time=0.0,
            timestep=0.2,
        )


@pytest.mark.parametrize(
    ("qdd_value", "why"),
    [
        (1e9, "joint speed exceeds"),  # caught by the speed check
        (1e13, "MuJoCo reported a bad qacc"),  # |qacc| > 1e10: MuJoCo warns and resets
    ],
)
def test_absurd_references_diverge(
    qdd_value: float, why: str, monkeypatch: pytest.MonkeyPatch, tmp_path: Path
) -> None:
    monkeypatch.chdir(tmp_path)  # MuJoCo logs its warnings to ./MUJOCO_LOG.TXT
    crane, jt, u, _ = _paper_move(duration=0.5)
    qdd = np.full_like(jt.qdd, qdd_value)
    with pytest.raises(SimulationDivergedError, match=why):
        mb.simulate(
            crane, jt.t, jt.q, jt.qd, qdd, cable_length=1.0, line_direction=u, settle_time=0.0
        )


def test_non_finite_references_are_refused() -> None:
    crane, jt, u, _ = _paper_move()
    q = jt.q.copy()
    q[10, 1] = np.nan
    with pytest.raises(ValueError, match="finite"):
        mb.simulate(
            crane, jt.t, q, jt.qd, jt.qdd, cable_length=1.0, line_direction=u, settle_time=0.0
        )
    with pytest.raises(ValueError, match="horizontal"):
        mb.simulate(
            crane,
            jt.t,
            jt.q,
            jt.qd,
            jt.qdd,
            cable_length=1.0,
            line_direction=[0, 0, 1],
            settle_time=0.0,
        )
    with pytest.raises(ValueError, match="cable_length"):
        mb.build_mjcf(crane, cable_length=-1.0)
