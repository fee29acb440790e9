"""Tests of antiswing.planning.profiles: the quintic of Eq. (25) and the cycloidal profile.

The quintic's coefficients are checked against the 6x6 linear system of its boundary conditions
(solved here), the derivatives against finite differences, the peaks against their closed forms.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from antiswing.planning.profiles import Cycloidal, Quintic, make_profile, quintic_coefficients


def _boundary_system(p: float, T: float) -> np.ndarray:
    """Solve Eq. (25)'s s(0)=s'(0)=s''(0)=0, s(T)=p, s'(T)=s''(T)=0 for a0..a5."""
    rows = []
    for t in (0.0, T):
        rows.append([t**k for k in range(6)])
        rows.append([k * t ** (k - 1) if k >= 1 else 0.0 for k in range(6)])
        rows.append([k * (k - 1) * t ** (k - 2) if k >= 2 else 0.0 for k in range(6)])
    A = np.array(rows)
    b = np.array([0.0, 0.0, 0.0, p, 0.0, 0.0])
    return np.linalg.solve(A, b)


@pytest.mark.parametrize(("p", "T"), [(3.0, 3.0), (0.5, 10.0), (20.0, 4.2)])
def test_quintic_coefficients_solve_the_boundary_conditions(p: float, T: float) -> None:
    np.testing.assert_allclose(quintic_coefficients(p, T), _boundary_system(p, T), atol=1e-12)


def test_quintic_matches_its_polynomial_and_the_papers_case() -> None:
    q = Quintic(3.0, 3.0)
    a = quintic_coefficients(3.0, 3.0)
    t = np.linspace(0.0, 3.0, 301)
    smp = q.evaluate(t)
    np.testing.assert_allclose(smp.s, np.polynomial.polynomial.polyval(t, a), atol=1e-12)
    # Eq. (25) with s(3) = p_d = 3: a3 = 10 p / T^3 = 10/9
    assert a[3] == pytest.approx(10 / 9, rel=1e-15)
    assert smp.s[-1] == pytest.approx(3.0, abs=1e-14)
    assert smp.s[150] == pytest.approx(1.5, abs=1e-14)  # symmetric about T/2


@pytest.mark.parametrize("kind", ["quintic", "cycloidal"])
def test_derivatives_match_finite_differences(kind: str) -> None:
    prof = make_profile(kind, 4.0, 2.5)  # type: ignore[arg-type]
    h = 1e-5
    t = np.linspace(0.05, 2.45, 97)
    mid, lo, hi = prof.evaluate(t), prof.evaluate(t - h), prof.evaluate(t + h)
    np.testing.assert_allclose((hi.s - lo.s) / (2 * h), mid.sd, atol=1e-8)
    np.testing.assert_allclose((hi.sd - lo.sd) / (2 * h), mid.sdd, atol=1e-7)
    np.testing.assert_allclose((hi.sdd - lo.sdd) / (2 * h), mid.sddd, atol=1e-6)


@pytest.mark.parametrize("kind", ["quintic", "cycloidal"])
def test_rest_to_rest_and_constant_outside(kind: str) -> None:
    prof = make_profile(kind, 2.0, 1.5)  # type: ignore[arg-type]
    out = prof.evaluate([-1.0, 0.0, 1.5, 3.0])
    np.testing.assert_allclose(out.s, [0.0, 0.0, 2.0, 2.0], atol=1e-14)
    for arr in (out.sd, out.sdd):
        np.testing.assert_allclose(arr, 0.0, atol=1e-14)
    # the quintic's jerk jumps at the ends; outside it is zero
    assert out.sddd[0] == 0.0
    assert out.sddd[-1] == 0.0


def test_peak_accelerations_have_their_closed_forms() -> None:
    p, T = 3.0, 3.0
    # quintic: 60 tau (1 - tau)(1 - 2 tau) peaks at tau = (3 - sqrt 3) / 6 with 10 / sqrt(3)
    assert Quintic(p, T).peak_acceleration == pytest.approx(10 / math.sqrt(3) * p / T**2, rel=1e-6)
    # cycloidal: 2 pi sin(2 pi tau) peaks at 2 pi
    assert Cycloidal(p, T).peak_acceleration == pytest.approx(2 * math.pi * p / T**2, rel=1e-6)


@given(
    p=st.floats(0.1, 50.0),
    T=st.floats(0.2, 100.0),
    kind=st.sampled_from(["quintic", "cycloidal"]),
)
@settings(max_examples=40, deadline=None)
def test_monotone_forward_motion(p: float, T: float, kind: str) -> None:
    prof = make_profile(kind, p, T)  # type: ignore[arg-type]
    smp = prof.evaluate(np.linspace(0.0, T, 401))
    assert smp.sd.min() >= 0.0
    assert np.all(np.diff(smp.s) >= -1e-12 * p)
    assert smp.s[-1] == pytest.approx(p, rel=1e-12)
    # mean speed p / T: the integral of s' is p
    assert np.trapezoid(smp.sd, smp.t) == pytest.approx(p, rel=1e-4)


@pytest.mark.parametrize(("p", "T"), [(math.nan, 1.0), (1.0, 0.0), (1.0, -2.0), (1.0, math.inf)])
def test_bad_profile_parameters_raise(p: float, T: float) -> None:
    with pytest.raises(ValueError, match=r"distance|duration"):
        Quintic(p, T)
    with pytest.raises(ValueError, match=r"distance|duration"):
        Cycloidal(p, T)


def test_unknown_profile_kind() -> None:
    with pytest.raises(ValueError, match="unknown profile"):
        make_profile("trapezoid", 1.0, 1.0)  # type: ignore[arg-type]


@pytest.mark.parametrize("kind", ["quintic", "cycloidal"])
def test_acceleration_alone_is_evaluates_to_the_bit(kind: str) -> None:
    prof = make_profile(kind, 2.5, 3.7)  # type: ignore[arg-type]
    t = np.concatenate([[-1.0, 0.0], np.linspace(0.0, 3.7, 1001), [3.7, 5.0]])
    np.testing.assert_array_equal(prof.acceleration(t), prof.evaluate(t).sdd)
