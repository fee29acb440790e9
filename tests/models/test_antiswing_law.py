"""Tests of antiswing.models.antiswing_law: the filter of Eq. (18), the antiswing signal of Eq.
(19), and
the paper's claim that with Eq. (20) the filter decays as ``sigma = C exp(-beta t / l)``.

The claim is derived for ``gamma = 1``: with ``s'' = s_a''`` Eq. (17) becomes
``l (th'' + alpha th') = -beta sigma``, i.e. ``l sigma' = -beta sigma``. It is checked here on
the library's integrator and on an independent scipy integration of the equations written out
in this file; with the paper's ``gamma = 0.3`` it does not hold, and a test shows that too.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from numpy.typing import NDArray
from scipy.integrate import solve_ivp

from antiswing.models.antiswing_law import AntiswingGains, antiswing_acceleration, filter_sigma
from antiswing.models.payload import Pendulum, simulate_line

FloatArray = NDArray[np.float64]
G = 9.81


def test_default_gains_are_the_papers() -> None:
    gains = AntiswingGains()
    assert (gains.alpha, gains.beta, gains.gamma) == (20.0, 20.0, 0.3)


@pytest.mark.parametrize("bad", [math.nan, math.inf, "1.0", None])
def test_gains_must_be_finite_numbers(bad: object) -> None:
    with pytest.raises(ValueError, match="alpha"):
        AntiswingGains(alpha=bad)  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="gamma"):
        AntiswingGains(gamma=bad)  # type: ignore[arg-type]


def test_filter_and_signal_are_eqs_18_and_19() -> None:
    th = np.array([0.0, 0.1, -0.4, 1.2])
    thd = np.array([0.0, -0.7, 0.3, 2.0])
    l, a, b = 2.0, 3.0, 5.0
    gains = AntiswingGains(a, b, 0.3)
    sigma = thd + a * th
    np.testing.assert_allclose(filter_sigma(th, thd, a), sigma, rtol=1e-15)
    expect = (-G * np.sin(th) + a * l * thd + b * sigma) / np.cos(th)
    np.testing.assert_allclose(antiswing_acceleration(th, thd, l, gains, g=G), expect, rtol=1e-14)
    # at rest the signal vanishes
    assert float(antiswing_acceleration(0.0, 0.0, l, gains)) == 0.0


def _closed_loop_sigma(
    length: float, alpha: float, beta: float, gamma: float, x0: tuple[float, float], t: FloatArray
) -> FloatArray:
    """Eqs. (17)-(20) with no reference, written out and integrated by solve_ivp."""

    def rhs(_t: float, x: FloatArray) -> list[float]:
        th, thd = x
        sig = thd + alpha * th
        sdd = gamma * (-G * math.sin(th) + alpha * length * thd + beta * sig) / math.cos(th)
        return [thd, -(sdd * math.cos(th) + G * math.sin(th)) / length]

    sol = solve_ivp(rhs, (0.0, t[-1]), list(x0), t_eval=t, method="DOP853", rtol=1e-12, atol=1e-14)
    assert sol.success
    return np.asarray(sol.y[1] + alpha * sol.y[0])


@pytest.mark.parametrize(
    ("length", "alpha", "beta"),
    [(1.0, 20.0, 20.0), (2.0, 3.0, 5.0), (6.0, 1.0, 4.0)],
)
def test_sigma_decays_as_c_exp_minus_beta_t_over_l_for_gamma_one(
    length: float, alpha: float, beta: float
) -> None:
    x0 = (0.3, 0.5)
    t_end = min(2.0, 15 * length / beta)  # sigma falls by e^-15 at most, well above rounding
    dt = 1e-3
    n = round(t_end / dt)
    sim = simulate_line(
        Pendulum(length),
        np.zeros(2 * n + 1),
        dt,
        gains=AntiswingGains(alpha, beta, 1.0),
        x0=(0.0, 0.0, *x0),
    )
    sigma = filter_sigma(sim.theta, sim.thetad, alpha)
    C = x0[1] + alpha * x0[0]
    predicted = C * np.exp(-beta * sim.t / length)
    np.testing.assert_allclose(sigma, predicted, rtol=1e-6, atol=1e-12)
    # the same from the equations integrated independently
    ref = _closed_loop_sigma(length, alpha, beta, 1.0, x0, sim.t)
    np.testing.assert_allclose(ref, predicted, rtol=1e-8, atol=1e-13)
    # the decay rate read off the log of sigma is beta / l
    rate = -np.polyfit(sim.t, np.log(sigma), 1)[0]
    assert rate == pytest.approx(beta / length, rel=1e-6)
    # then th' + alpha th = C exp(-k t), k = beta / l, fixes the swing itself
    k, t = beta / length, sim.t
    if math.isclose(alpha, k):
        theta = (x0[0] + C * t) * np.exp(-alpha * t)
    else:
        theta = x0[0] * np.exp(-alpha * t) + C * (np.exp(-k * t) - np.exp(-alpha * t)) / (alpha - k)
    np.testing.assert_allclose(sim.theta, theta, rtol=1e-6, atol=1e-12)


def test_sigma_is_not_a_pure_exponential_with_the_papers_gamma() -> None:
    """With ``gamma = 0.3`` the identity ``l sigma' = -beta sigma`` does not hold."""
    length, alpha, beta = 2.0, 3.0, 5.0
    t = np.linspace(0.0, 2.0, 201)
    sigma = _closed_loop_sigma(length, alpha, beta, 0.3, (0.3, 0.5), t)
    predicted = (0.5 + alpha * 0.3) * np.exp(-beta * t / length)
    assert np.abs(sigma - predicted).max() > 0.1
    # the library integrates the same equations
    dt = 1e-3
    sim = simulate_line(
        Pendulum(length),
        np.zeros(4001),
        dt,
        gains=AntiswingGains(alpha, beta, 0.3),
        x0=(0.0, 0.0, 0.3, 0.5),
    )
    np.testing.assert_allclose(filter_sigma(sim.theta, sim.thetad, alpha)[::10], sigma, atol=1e-9)


def test_closed_loop_acceleration_is_reference_plus_gamma_times_signal() -> None:
    """Eq. (20) inside the integrator: the recorded s'' equals s_ref'' + gamma s_a''."""
    gains = AntiswingGains(20.0, 20.0, 0.3)
    dt = 1e-3
    n = 2000
    ref = np.sin(np.arange(2 * n + 1) * (dt / 2))  # any smooth reference
    sim = simulate_line(Pendulum(1.5), ref, dt, gains=gains, x0=(0.0, 0.0, 0.1, 0.0))
    expect = ref[0::2] + 0.3 * antiswing_acceleration(sim.theta, sim.thetad, 1.5, gains)
    np.testing.assert_allclose(sim.sdd, expect, rtol=1e-12, atol=1e-12)
