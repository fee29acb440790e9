"""The JONSWAP spectrum and its realisation against independent truths."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.ndimage import uniform_filter1d
from scipy.signal import welch

from antiswing.models.waves import MIN_TP_S, JonswapSpectrum, dnv_gamma, realise


@pytest.mark.parametrize("gamma", [1.0, 2.0, 3.3, 5.0, 7.0, None])
@pytest.mark.parametrize(("hs", "tp"), [(2.5, 8.0), (1.0, 5.0), (6.0, 12.0)])
def test_zeroth_moment_is_hs_squared_over_16(hs: float, tp: float, gamma: float | None) -> None:
    sp = JonswapSpectrum(hs, tp, gamma)
    assert sp.moment(0) == pytest.approx(hs**2 / 16, rel=0.01)


@pytest.mark.parametrize("gamma", [1.0, 3.3, 5.0])
def test_normalisation_matches_dnv_approximation(gamma: float) -> None:
    # DNV-RP-C205 3.5.5.2: A_gamma = 1 - 0.287 ln(gamma), good to well under 1 % up to 5
    sp = JonswapSpectrum(2.0, 9.0, gamma)
    assert sp.normalisation == pytest.approx(1 - 0.287 * math.log(gamma), rel=0.005)


def test_pierson_moskowitz_closed_form() -> None:
    # gamma = 1: S = (5/16) Hs^2 wp^4 w^-5 exp(-5/4 (w/wp)^-4) (DNV-RP-C205 3.5.5.1), whose
    # moments are closed-form: m_n = Hs^2/16 wp^n (5/4)^(n/4) Gamma(1 - n/4); the mean period
    # T1 = 2 pi m0/m1 = 0.7718 Tp and the zero-crossing period Tz = 0.7104 Tp (DNV 3.5.5.4)
    hs, tp = 3.0, 10.0
    sp = JonswapSpectrum(hs, tp, 1.0)
    wp = 2 * math.pi / tp
    w = np.array([0.4, 0.628, 1.0, 2.0])
    pm = 5 / 16 * hs**2 * wp**4 * w**-5 * np.exp(-1.25 * (w / wp) ** -4)
    np.testing.assert_allclose(sp.density(w), pm, rtol=1e-12)
    for n in (1, 2):
        mn = hs**2 / 16 * wp**n * 1.25 ** (n / 4) * math.gamma(1 - n / 4)
        assert sp.moment(n) == pytest.approx(mn, rel=2e-3)
    t1 = 2 * math.pi * sp.moment(0) / sp.moment(1)
    tz = 2 * math.pi * math.sqrt(sp.moment(0) / sp.moment(2))
    assert t1 / tp == pytest.approx(0.7718, abs=1e-3)
    assert tz / tp == pytest.approx(0.7104, abs=2e-3)


def test_peak_of_spectrum_is_at_tp() -> None:
    sp = JonswapSpectrum(2.5, 8.0)
    w = np.linspace(0.3, 3.0, 20001)
    assert 2 * math.pi / w[np.argmax(sp.density(w))] == pytest.approx(8.0, rel=1e-3)


def test_dnv_gamma() -> None:
    assert dnv_gamma(4.0, 7.0) == 5.0  # Tp/sqrt(Hs) = 3.5
    assert dnv_gamma(1.0, 6.0) == 1.0  # 6
    assert dnv_gamma(4.0, 9.0) == pytest.approx(math.exp(5.75 - 1.15 * 4.5))


@pytest.mark.parametrize(("gamma", "seed"), [(None, 3), (3.3, 1), (5.0, 7)])
def test_realisation_statistics(gamma: float | None, seed: int) -> None:
    hs, tp = 2.5, 8.0
    sp = JonswapSpectrum(hs, tp, gamma)
    comp = realise(sp, seed=seed)
    dt = 0.5
    t = np.arange(0.0, 6 * 3600.0, dt)
    eta = comp.elevation(t)
    assert np.var(eta) == pytest.approx(hs**2 / 16, rel=0.05)
    # peak of the Welch estimate, smoothed over +-10 bins (+-0.005 Hz) against its noise
    f, pxx = welch(eta, fs=1 / dt, nperseg=4096)
    assert 1 / f[np.argmax(uniform_filter1d(pxx, 21))] == pytest.approx(tp, rel=0.05)
    # the same seed, the same sea; another seed, another sea
    np.testing.assert_allclose(realise(sp, seed=seed).elevation(t[:50]), eta[:50], rtol=1e-12)
    assert not np.allclose(realise(sp, seed=seed + 1).elevation(t[:50]), eta[:50])


@pytest.mark.parametrize(
    ("hs", "tp", "gamma"), [(-1.0, 8.0, None), (2.0, 0.0, None), (2.0, 0.5, None), (2, 8, 9.0)]
)
def test_bad_parameters(hs: float, tp: float, gamma: float | None) -> None:
    with pytest.raises(ValueError, match="must be"):
        JonswapSpectrum(hs, tp, gamma)


def test_the_shortest_peak_period_has_a_finite_spectrum() -> None:
    """At MIN_TP_S the density and its moments are finite (below it the scenario refuses)."""
    sp = JonswapSpectrum(2.5, MIN_TP_S)
    w = np.linspace(0.1, 5 * sp.omega_p, 200)
    assert np.all(np.isfinite(sp.density(w)))
    assert sp.moment(0) == pytest.approx(2.5**2 / 16, rel=0.01)


@pytest.mark.parametrize(
    ("hs", "tp", "gamma"), [(2.5, 8.0, None), (1.0, 5.0, 1.0), (4.0, 12.0, 3.3), (6.0, 9.0, 7.0)]
)
def test_normalisation_and_moments_are_scipys_quadratures(
    hs: float, tp: float, gamma: float | None
) -> None:
    """The numpy Gauss-Legendre normalisation against scipy's adaptive quad, and the numpy
    Simpson moments against scipy's simpson on the same grid (both computed here)."""
    from scipy.integrate import quad, simpson

    sp = JonswapSpectrum(hs, tp, gamma)
    g = sp.peak_enhancement

    def shape(x: float) -> float:
        sigma = 0.07 if x <= 1.0 else 0.09
        return float(5.0 * x**-5.0 * math.exp(-1.25 * x**-4.0) * g ** math.exp(
            -0.5 * ((x - 1.0) / sigma) ** 2))  # fmt: skip

    m0 = quad(shape, 0.05, 1.0, epsabs=0, epsrel=1e-12)[0]
    m0 += quad(shape, 1.0, np.inf, epsabs=0, epsrel=1e-12)[0]
    assert sp.normalisation == pytest.approx(1.0 / m0, rel=1e-13)
    wp = sp.omega_p
    w = np.linspace(1e-6 * wp, 20.0 * wp, 20001)
    for n in range(4):
        tail = sp.normalisation * 5 / 16 * hs**2 * wp**4 * (20 * wp) ** (n - 4) / (4 - n)
        want = float(simpson(w**n * sp.density(w), x=w)) + tail
        assert sp.moment(n) == pytest.approx(want, rel=1e-13)
    with pytest.raises(ValueError, match="odd"):
        sp.moment(0, n_points=20000)
