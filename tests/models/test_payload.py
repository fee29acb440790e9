"""Tests of antiswing.models.payload: the pendulum model and its fixed-step RK4 integrator.

Every reference here is independent of the code under test: scipy's ``solve_ivp`` at
``rtol = 1e-12`` on the model written out in this file, the complete elliptic integral for the
large-amplitude period, the log decrement of a damped linear oscillator, and the equilibrium
of a pendulum in a uniformly accelerated frame.
"""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from numpy.typing import NDArray
from scipy.integrate import solve_ivp
from scipy.special import ellipk

from antiswing.errors import SimulationDivergedError
from antiswing.models.payload import (
    AVERAGED_MAX_AMPLITUDE,
    AVERAGED_MAX_DAMPING,
    AVERAGED_MAX_PERIODS,
    G,
    Pendulum,
    averaged_free_swing,
    simulate_line,
)
from antiswing.planning.profiles import Quintic

FloatArray = NDArray[np.float64]


def _zeros(n_steps: int) -> FloatArray:
    return np.zeros(2 * n_steps + 1)


def _crossings_up(t: FloatArray, y: FloatArray) -> FloatArray:
    """Times where ``y`` crosses zero upwards, by linear interpolation."""
    k = np.flatnonzero((y[:-1] < 0) & (y[1:] >= 0))
    return np.asarray(t[k] - y[k] * (t[k + 1] - t[k]) / (y[k + 1] - y[k]))


def _peaks(t: FloatArray, y: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Local maxima of a sampled signal, refined by a parabola through three samples."""
    k = np.flatnonzero((y[1:-1] > y[:-2]) & (y[1:-1] >= y[2:])) + 1
    y0, y1, y2 = y[k - 1], y[k], y[k + 1]
    den = y0 - 2 * y1 + y2
    off = 0.5 * (y0 - y2) / den
    h = t[1] - t[0]
    return t[k] + off * h, y1 - 0.25 * (y0 - y2) * off


# ----------------------------------------------------------------------------------------------
# Parameters
# ----------------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "kwargs",
    [
        {"cable_length": 0.0},
        {"cable_length": -1.0},
        {"cable_length": math.nan},
        {"cable_length": math.inf},
        {"cable_length": 1.0, "damping_ratio": 1.0},
        {"cable_length": 1.0, "damping_ratio": -0.1},
        {"cable_length": 1.0, "g": 0.0},
        {"cable_length": 1.0, "elevation": math.pi / 2},
    ],
)
def test_pendulum_rejects_bad_parameters(kwargs: dict[str, float]) -> None:
    with pytest.raises(ValueError, match=r"."):
        Pendulum(**kwargs)


def test_pendulum_periods() -> None:
    p = Pendulum(2.5, damping_ratio=0.2, g=9.81)
    assert p.omega0 == pytest.approx(math.sqrt(9.81 / 2.5), rel=1e-15)
    assert p.period == pytest.approx(2 * math.pi * math.sqrt(2.5 / 9.81), rel=1e-15)
    assert p.damped_period == pytest.approx(p.period / math.sqrt(1 - 0.04), rel=1e-15)


@pytest.mark.parametrize(
    ("sdd_half", "dt"),
    [(np.zeros(4), 0.01), (np.zeros(1), 0.01), (np.zeros(5), 0.0), (np.zeros(5), math.nan)],
)
def test_simulate_line_rejects_bad_grid(sdd_half: FloatArray, dt: float) -> None:
    with pytest.raises(ValueError, match=r"sdd_half|dt"):
        simulate_line(Pendulum(1.0), sdd_half, dt)


def test_simulate_line_raises_when_the_swing_blows_up() -> None:
    # 3 g of forward acceleration for a second flips a 1 m pendulum past 86 deg.
    with pytest.raises(SimulationDivergedError, match="diverged"):
        simulate_line(Pendulum(1.0), np.full(2001, 3 * G), 1e-3)


# ----------------------------------------------------------------------------------------------
# RK4 accuracy
# ----------------------------------------------------------------------------------------------


def _reference_solution(pend: Pendulum, prof: Quintic, t_end: float) -> FloatArray:
    """The model written out independently, integrated by solve_ivp at rtol 1e-12."""
    l, g, phi = pend.cable_length, pend.g, pend.elevation
    c = 2 * pend.damping_ratio * math.sqrt(g / l)
    T, p = prof.duration, prof.distance

    def sdd(t: float) -> float:
        tau = t / T
        return p / T**2 * 60 * tau * (1 - tau) * (1 - 2 * tau) if 0 < t < T else 0.0

    def rhs(t: float, x: FloatArray) -> list[float]:
        a = sdd(t)
        thdd = -c * x[3] - (a * math.cos(x[2] - phi) + g * math.sin(x[2])) / l
        return [x[1], a, x[3], thdd]

    sol = solve_ivp(
        rhs, (0.0, t_end), [0.0, 0.0, 0.0, 0.0], method="DOP853", rtol=1e-12, atol=1e-14
    )
    assert sol.success
    return np.asarray(sol.y[:, -1])


@pytest.mark.parametrize(
    "pend",
    [Pendulum(1.0), Pendulum(2.0, damping_ratio=0.1, elevation=math.radians(25.0))],
    ids=["paper-horizontal", "damped-inclined"],
)
def test_rk4_converges_at_fourth_order(pend: Pendulum) -> None:
    prof = Quintic(3.0, 3.0)
    T = prof.duration
    ref = _reference_solution(pend, prof, T)
    errs = []
    th_end = []
    for n in (150, 300, 600):
        dt = T / n
        sim = simulate_line(pend, prof.evaluate(np.arange(2 * n + 1) * (dt / 2)).sdd, dt)
        assert sim.t[-1] == pytest.approx(T, abs=1e-12)
        th_end.append(sim.theta[-1])
        errs.append(abs(sim.theta[-1] - ref[2]))
        # s is integrated alongside, from the same input
        assert sim.s[-1] == pytest.approx(ref[0], abs=1e-7)
        assert sim.sd[-1] == pytest.approx(ref[1], abs=1e-7)
    # halving dt from 10 ms to 5 ms changes theta(T_f) by less than 1e-7 rad
    assert abs(th_end[2] - th_end[1]) < 1e-7
    # 4th order: each halving divides the error by about 2^4 = 16
    for e_coarse, e_fine in itertools.pairwise(errs):
        assert 13.0 < e_coarse / e_fine < 19.0
    assert errs[-1] < 1e-8


# ----------------------------------------------------------------------------------------------
# Physics of the free and damped pendulum
# ----------------------------------------------------------------------------------------------


def test_free_pendulum_conserves_energy_at_large_amplitude() -> None:
    pend = Pendulum(1.0)
    dt = 1e-3
    n = math.ceil(100 * pend.period / dt)
    sim = simulate_line(pend, _zeros(n), dt, x0=(0.0, 0.0, math.radians(40.0), 0.0))
    E = pend.energy(sim.theta, sim.thetad)
    E0 = 9.81 * 1.0 * (1 - math.cos(math.radians(40.0)))
    assert E[0] == pytest.approx(E0, rel=1e-14)
    assert np.abs(E / E0 - 1).max() < 1e-6
    # the TCP did not move
    assert np.all(sim.s == 0.0)
    assert np.all(sim.sd == 0.0)


def test_energy_formula_is_kinetic_plus_potential() -> None:
    pend = Pendulum(2.0, g=9.5)
    # E = l^2 th'^2 / 2 + g l (1 - cos th): at th = 90 deg, th' = 1: 2 + 19
    assert float(pend.energy(math.pi / 2, 1.0)) == pytest.approx(2.0 + 19.0, rel=1e-14)


def test_small_amplitude_period_is_two_pi_sqrt_l_over_g() -> None:
    for length in (0.5, 4.0):
        pend = Pendulum(length)
        dt = 1e-3
        n = math.ceil(10.5 * pend.period / dt)
        sim = simulate_line(pend, _zeros(n), dt, x0=(0.0, 0.0, 1e-3, 0.0))
        up = _crossings_up(sim.t, sim.thetad)
        period = float(np.mean(np.diff(up)))
        assert period == pytest.approx(2 * math.pi * math.sqrt(length / 9.81), rel=1e-5)


def test_large_amplitude_period_matches_the_elliptic_integral() -> None:
    pend = Pendulum(1.0)
    th0 = math.radians(40.0)
    exact = 4 * ellipk(math.sin(th0 / 2) ** 2) / pend.omega0  # scipy's ellipk takes m = k^2
    dt = 1e-3
    n = math.ceil(10.5 * exact / dt)
    sim = simulate_line(pend, _zeros(n), dt, x0=(0.0, 0.0, th0, 0.0))
    period = float(np.mean(np.diff(_crossings_up(sim.t, sim.thetad))))
    assert period == pytest.approx(exact, rel=1e-5)
    # and it is measurably longer than the small-swing period (by about th0^2 / 16 = 3 %)
    assert period > 1.02 * pend.period


@pytest.mark.parametrize("zeta", [0.02, 0.1, 0.3])
def test_log_decrement_matches_damping_ratio(zeta: float) -> None:
    pend = Pendulum(1.5, damping_ratio=zeta)
    dt = 1e-3
    n = math.ceil(4.2 * pend.damped_period / dt)
    sim = simulate_line(pend, _zeros(n), dt, x0=(0.0, 0.0, math.radians(0.5), 0.0))
    tp, yp = _peaks(sim.t, sim.theta)
    tp, yp = tp[yp > 0], yp[yp > 0]
    assert yp.size >= 3
    delta = np.log(yp[:-1] / yp[1:])  # log decrement per damped period
    zeta_est = delta / np.sqrt(4 * math.pi**2 + delta**2)
    np.testing.assert_allclose(zeta_est, zeta, rtol=2e-4)
    np.testing.assert_allclose(np.diff(tp), pend.damped_period, rtol=1e-4)


# ----------------------------------------------------------------------------------------------
# The inclined-line model
# ----------------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("accel", "phi_deg"),
    [(2.0, 0.0), (2.0, 30.0), (-3.0, 30.0), (4.0, -45.0), (1.5, 60.0)],
)
def test_equilibrium_swing_under_constant_acceleration_on_an_inclined_line(
    accel: float, phi_deg: float
) -> None:
    """Steady swing under constant TCP acceleration ``a`` along a line of elevation ``phi``.

    In the frame of the TCP the payload feels gravity minus the frame's acceleration,
    ``g_eff = (0, -g) - a (cos phi, sin phi)`` (horizontal along the line's heading, vertical up).
    At equilibrium the cable lies along ``g_eff``: the payload sits at ``l (sin th, -cos th)``,
    so ``sin th / cos th = -a cos phi / (g + a sin phi)``. (Balancing the forces along the
    cable's normal gives the same: ``a cos(th - phi) + g sin th = 0``.)
    """
    g = 9.81
    phi = math.radians(phi_deg)
    pend = Pendulum(1.0, damping_ratio=0.9, g=g, elevation=phi)
    dt = 1e-3
    n = 15_000  # 15 s: about 40 time constants 1 / (zeta w0)
    sim = simulate_line(pend, np.full(2 * n + 1, accel), dt)
    th_eq = math.atan2(-accel * math.cos(phi), g + accel * math.sin(phi))
    assert sim.theta[-1] == pytest.approx(th_eq, abs=1e-9)
    assert abs(sim.thetad[-1]) < 1e-9
    # the TCP really accelerated at a along the line
    assert sim.sd[-1] == pytest.approx(accel * n * dt, rel=1e-12)
    # a forward acceleration swings the payload back
    assert np.sign(sim.theta[-1]) == -np.sign(accel)


def test_theta_ddot_is_the_model() -> None:
    pend = Pendulum(2.0, damping_ratio=0.1, g=9.81, elevation=0.3)
    th, thd, sdd = 0.2, -0.5, 1.7
    w0 = math.sqrt(9.81 / 2.0)
    expect = -2 * 0.1 * w0 * thd - (sdd * math.cos(th - 0.3) + 9.81 * math.sin(th)) / 2.0
    assert float(pend.theta_ddot(th, thd, sdd)) == pytest.approx(expect, rel=1e-14)


def test_the_hold_shortcut_is_the_free_pendulum() -> None:
    """With s'' = 0 and no antiswing term RK4 skips the zero s'' cos(th - phi) term: the swing
    is still the free damped pendulum l th'' + 2 zeta w0 l th' + g sin th = 0 (solve_ivp)."""
    p = Pendulum(1.5, damping_ratio=0.02, elevation=0.4)
    n, dt = 4000, 2.5e-3
    sim = simulate_line(p, np.zeros(2 * n + 1), dt, x0=(0.0, 0.0, 0.6, -0.3))
    c = 2 * p.damping_ratio * p.omega0

    def rhs(_: float, x: NDArray[np.float64]) -> list[float]:
        return [x[1], -c * x[1] - p.g * math.sin(x[0]) / p.cable_length]

    ref = solve_ivp(rhs, (0.0, n * dt), [0.6, -0.3], t_eval=sim.t, rtol=1e-11, atol=1e-12)
    np.testing.assert_allclose(sim.theta, ref.y[0], atol=1e-8)
    for col in (sim.s, sim.sd, sim.sdd):
        assert not np.any(col)


def _free_swing_dop853(p: Pendulum, theta: float, thetad: float, t: FloatArray) -> FloatArray:
    """The free damped pendulum ``th'' + 2 zeta w0 th' + w0^2 sin th = 0`` by DOP853, its
    tolerance scaled to the amplitude."""
    c, w2 = 2 * p.damping_ratio * p.omega0, p.omega0**2
    amp = math.hypot(theta, thetad / p.omega0)

    def rhs(_: float, x: FloatArray) -> list[float]:
        return [x[1], -c * x[1] - w2 * math.sin(x[0])]

    ref = solve_ivp(
        rhs, (0.0, float(t[-1])), [theta, thetad], method="DOP853", t_eval=t,
        rtol=1e-13, atol=1e-15 * amp,
    )  # fmt: skip
    return np.asarray(ref.y[0])


@pytest.mark.parametrize("zeta", [0.0, 0.03, AVERAGED_MAX_DAMPING])
@pytest.mark.parametrize("amplitude", [1e-12, 3e-4, AVERAGED_MAX_AMPLITUDE])
@pytest.mark.parametrize("length", [1.0, 25.0])
def test_the_averaged_free_swing_is_within_1e_7_of_the_amplitude(
    zeta: float, amplitude: float, length: float
) -> None:
    """The closed form against DOP853 over ten damped periods, from six phases of the swing
    (the swing at rest at its peak, at its fastest, and between): within 1e-7 of the
    amplitude, the error bound it is used under."""
    p = Pendulum(length, damping_ratio=zeta)
    t = np.linspace(0.0, AVERAGED_MAX_PERIODS * p.damped_period, 4001)
    worst = 0.0
    for phase in np.linspace(0.0, 2 * math.pi, 7)[:-1]:
        # an amplitude just inside the bound: the state's amplitude with its frequency shift
        a = amplitude * (1 - 1e-6)
        wd = 2 * math.pi / p.damped_period
        theta = a * math.cos(phase)
        thetad = -p.damping_ratio * p.omega0 * theta - a * wd * math.sin(phase)
        swing = averaged_free_swing(p, theta, thetad, t)
        assert swing is not None
        worst = max(worst, float(np.abs(swing - _free_swing_dop853(p, theta, thetad, t)).max()))
    assert worst < 1e-7 * amplitude


def test_the_averaged_free_swing_is_refused_beyond_its_bounds() -> None:
    p = Pendulum(1.0)
    t = np.linspace(0.0, AVERAGED_MAX_PERIODS * p.damped_period, 101)
    a = AVERAGED_MAX_AMPLITUDE
    assert averaged_free_swing(p, 0.9 * a, 0.0, t) is not None
    assert averaged_free_swing(p, 1.1 * a, 0.0, t) is None  # too large a swing
    assert averaged_free_swing(p, 0.0, 1.1 * a * p.omega0, t) is None
    assert averaged_free_swing(p, 0.5 * a, 0.0, 1.01 * t) is None  # too long a span
    damped = Pendulum(1.0, damping_ratio=1.01 * AVERAGED_MAX_DAMPING)
    assert averaged_free_swing(damped, 0.5 * a, 0.0, t) is None  # too much damping
    # beyond, the integrated model holds the error bound: 1.1e-3 rad, RK4 at 500 steps/period
    theta = 1.1 * a
    n = 5000
    h = AVERAGED_MAX_PERIODS * p.damped_period / n
    sim = simulate_line(p, np.zeros(2 * n + 1), h, x0=(0.0, 0.0, theta, 0.0))
    ref = _free_swing_dop853(p, theta, 0.0, sim.t)
    assert float(np.abs(sim.theta - ref).max()) < 1e-7 * theta


def test_the_averaged_free_swing_refuses_what_it_is_not_for() -> None:
    """Far beyond the amplitude bound (where the frequency's first-order estimate would reach
    zero), at negative times, on no times: None, for the caller to integrate instead."""
    p = Pendulum(1.0)
    t = np.linspace(0.0, p.period, 11)
    assert averaged_free_swing(p, 4.0, 0.0, t) is None
    assert averaged_free_swing(p, -4.0, 0.0, t) is None
    assert averaged_free_swing(p, 1e-4, 0.0, t - 0.1) is None
    assert averaged_free_swing(p, 1e-4, 0.0, np.zeros(0)) is None
