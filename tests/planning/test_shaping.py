"""Tests of antiswing.planning.shaping and of the ``zv`` and ``zvd`` methods.

The linear pendulum ``th'' + 2 zeta w th' + w^2 th = -s''(t) / l`` at rest before the move
swings after it (``t > T``) with the amplitude of the complex number
``R = int_0^T s''(t) exp((zeta w + i w_d) t) dt``, ``w_d = w sqrt(1 - zeta^2)``, over ``l w_d``
(convolution with the impulse response ``exp(-zeta w t) sin(w_d t) / w_d``). A shaper that
cancels the mode makes ``R`` vanish; the tests evaluate ``R`` by quadrature of the shaped
profile's acceleration, and check it by integrating the linear model with scipy.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from numpy.typing import NDArray
from scipy.integrate import solve_ivp
from scipy.optimize import minimize_scalar

from antiswing.models.payload import Pendulum
from antiswing.planning.planner import LineProblem, plan, plan_line
from antiswing.planning.profiles import Cycloidal, Quintic
from antiswing.planning.scenario import load_scenario
from antiswing.planning.shaping import ShapedProfile, Shaper, make_shaper, residual_vibration

FloatArray = NDArray[np.float64]
PAPER = str(Path(__file__).resolve().parents[2] / "examples" / "paper.toml")


def test_zv_impulses_for_an_undamped_mode() -> None:
    w = 3.0
    sh = make_shaper("zv", w)
    np.testing.assert_allclose(sh.amplitudes, [0.5, 0.5], rtol=1e-15)
    np.testing.assert_allclose(sh.times, [0.0, math.pi / w], rtol=1e-15)  # 0 and Td / 2
    assert sh.duration == pytest.approx(math.pi / w)


def test_zvd_impulses_for_an_undamped_mode() -> None:
    w = 3.0
    sh = make_shaper("zvd", w)
    np.testing.assert_allclose(sh.amplitudes, [0.25, 0.5, 0.25], rtol=1e-15)
    np.testing.assert_allclose(sh.times, [0.0, math.pi / w, 2 * math.pi / w], rtol=1e-15)


def test_damped_shaper_impulses() -> None:
    w, z = 2.0, 0.1
    K = math.exp(-z * math.pi / math.sqrt(1 - z * z))
    wd = w * math.sqrt(1 - z * z)
    zv = make_shaper("zv", w, z)
    np.testing.assert_allclose(zv.amplitudes, [1 / (1 + K), K / (1 + K)], rtol=1e-14)
    np.testing.assert_allclose(zv.times, [0.0, math.pi / wd], rtol=1e-14)
    zvd = make_shaper("zvd", w, z)
    np.testing.assert_allclose(zvd.amplitudes, np.array([1, 2 * K, K * K]) / (1 + K) ** 2)
    np.testing.assert_allclose(zvd.times, [0.0, math.pi / wd, 2 * math.pi / wd], rtol=1e-14)


@pytest.mark.parametrize(
    ("args", "match"),
    [
        (("zv", 0.0), "frequency"),
        (("zv", math.nan), "frequency"),
        (("zv", 1.0, 1.0), "damping"),
        (("zv", 1.0, -0.1), "damping"),
        (("zvdd", 1.0), "unknown shaper"),
    ],
)
def test_make_shaper_rejects_bad_input(args: tuple[object, ...], match: str) -> None:
    with pytest.raises(ValueError, match=match):
        make_shaper(*args)  # type: ignore[arg-type]


def test_shaper_validates_its_impulses() -> None:
    with pytest.raises(ValueError, match="sum to 1"):
        Shaper(np.array([0.5, 0.6]), np.array([0.0, 1.0]))
    with pytest.raises(ValueError, match="same length"):
        Shaper(np.array([1.0]), np.array([0.0, 1.0]))


def _residual_integral(
    prof: ShapedProfile, w: float, zeta: float, points: int = 200_001
) -> complex:
    """R = int s''(t) exp((zeta w + i w_d) t) dt over the move, by composite Simpson."""
    wd = w * math.sqrt(1 - zeta**2)
    t = np.linspace(0.0, prof.duration, points)
    f = prof.evaluate(t).sdd * np.exp((zeta * w + 1j * wd) * t)
    h = t[1] - t[0]
    return complex(h / 3 * (f[0] + f[-1] + 4 * f[1:-1:2].sum() + 2 * f[2:-1:2].sum()))


@pytest.mark.parametrize("zeta", [0.0, 0.1])
@pytest.mark.parametrize("kind", ["zv", "zvd"])
@pytest.mark.parametrize("ref", [Quintic(3.0, 3.0), Cycloidal(2.0, 1.7)], ids=["quintic", "cyc"])
def test_shaped_acceleration_cancels_the_linear_mode(
    kind: str, zeta: float, ref: Quintic | Cycloidal
) -> None:
    w = math.sqrt(9.81 / 1.0)
    shaped = ShapedProfile(ref, make_shaper(kind, w, zeta))  # type: ignore[arg-type]
    unshaped = ShapedProfile(ref, Shaper(np.array([1.0]), np.array([0.0])))
    r_shaped = abs(_residual_integral(shaped, w, zeta))
    r_plain = abs(_residual_integral(unshaped, w, zeta))
    assert r_plain > 0.1
    assert r_shaped < 1e-8 * r_plain


def test_zvd_is_more_robust_to_a_frequency_error_than_zv() -> None:
    w = math.sqrt(9.81)
    ref = Quintic(3.0, 3.0)
    unshaped = abs(_residual_integral(ShapedProfile(ref, make_shaper("zv", 1e6)), 0.9 * w, 0.0))
    zv = abs(_residual_integral(ShapedProfile(ref, make_shaper("zv", w)), 0.9 * w, 0.0))
    zvd = abs(_residual_integral(ShapedProfile(ref, make_shaper("zvd", w)), 0.9 * w, 0.0))
    assert zvd < 0.25 * zv < 0.25 * unshaped


def test_shaped_profile_is_the_convolution() -> None:
    ref = Quintic(3.0, 3.0)
    sh = make_shaper("zvd", 2.0, 0.05)
    prof = ShapedProfile(ref, sh)
    assert prof.duration == pytest.approx(3.0 + 2 * math.pi / (2.0 * math.sqrt(1 - 0.05**2)))
    assert prof.distance == 3.0
    t = np.linspace(-0.5, prof.duration + 0.5, 777)
    out = prof.evaluate(t)
    expect = sum(A * ref.evaluate(t - ti).s for A, ti in zip(sh.amplitudes, sh.times, strict=True))
    np.testing.assert_allclose(out.s, expect, atol=1e-14)
    assert out.s[-1] == pytest.approx(3.0, abs=1e-14)
    assert out.s[0] == 0.0
    assert np.all(out.sd >= 0.0)


@pytest.mark.parametrize("kind", ["zv", "zvd"])
def test_linear_pendulum_driven_by_the_shaped_acceleration_stops_swinging(kind: str) -> None:
    """Integrate the linear model with scipy: the state after the move is at rest."""
    l, zeta = 2.0, 0.05
    w = math.sqrt(9.81 / l)
    prof = ShapedProfile(Quintic(3.0, 3.0), make_shaper(kind, w, zeta))  # type: ignore[arg-type]

    def rhs(t: float, x: FloatArray) -> list[float]:
        u = float(prof.evaluate(t).sdd[0])
        return [x[1], -2 * zeta * w * x[1] - w * w * x[0] - u / l]

    sol = solve_ivp(rhs, (0.0, prof.duration), [0.0, 0.0], rtol=1e-11, atol=1e-13, method="DOP853")
    th, thd = sol.y[:, -1]
    amplitude = math.hypot(th, thd / w)
    assert amplitude < 1e-7
    peak = float(np.abs(sol.y[0]).max())
    assert peak > 1e-2  # it did swing during the move


@pytest.mark.parametrize("kind", ["zv", "zvd"])
def test_zv_and_zvd_residual_swing_on_the_papers_case(kind: str) -> None:
    sc = load_scenario(PAPER)
    p = plan(sc, kind)  # type: ignore[arg-type]
    assert p.metrics.residual_swing_deg < 0.1
    # shaping lengthens the move by Td/2 (zv) or Td (zvd) of the 1 m pendulum
    Td = 2 * math.pi * math.sqrt(sc.cable_length / sc.gravity)
    extra = Td / 2 if kind == "zv" else Td
    assert p.metrics.motion_end_s == pytest.approx(sc.duration + extra, abs=1e-3)
    assert p.metrics.rest_position_error_m < 1e-6
    assert p.metrics.min_tcp_speed_m_s >= 0.0
    # the unshaped quintic leaves about 20 deg on the same case
    assert plan(sc, "quintic").metrics.residual_swing_deg > 100 * p.metrics.residual_swing_deg


def test_zvd_residual_swing_over_cable_lengths() -> None:
    """ZVD stays below 0.1 deg on the paper's move for shorter and longer cables too."""
    for length in (0.5, 2.0, 4.5):
        lp = plan_line(LineProblem(Pendulum(length), 3.0, 3.0), "zvd")
        assert math.degrees(lp.residual_swing) < 0.1


# --- the extra-insensitive (EI) shaper ------------------------------------------------------


@pytest.mark.parametrize("v", [0.05, 0.1])
def test_ei_impulses_are_singhoses_closed_form(v: float) -> None:
    """Undamped EI (Singhose, Seering & Singer 1994): A = ((1+V)/4, (1-V)/2, (1+V)/4) at
    0, T/2, T."""
    w = 2.5
    sh = make_shaper("ei", w, v=v)
    np.testing.assert_allclose(sh.amplitudes, [(1 + v) / 4, (1 - v) / 2, (1 + v) / 4], rtol=1e-15)
    period = 2 * math.pi / w
    np.testing.assert_allclose(sh.times, [0.0, period / 2, period], rtol=1e-15)


def test_ei_residual_vibration_curve_undamped() -> None:
    """V at the nominal frequency with zero slope there, zero at the two frequencies where
    cos(pi w / w0) = -(1 - V) / (1 + V), below V between them."""
    w0, v = 2.0, 0.05
    sh = make_shaper("ei", w0, v=v)
    assert residual_vibration(sh, [w0])[0] == pytest.approx(v, rel=1e-12)
    h = 1e-5
    slope = residual_vibration(sh, [w0 * (1 + h)]) - residual_vibration(sh, [w0 * (1 - h)])
    assert abs(float(slope[0])) / (2 * h) < 1e-6
    r = math.acos(-(1 - v) / (1 + v)) / math.pi
    for ratio in (r, 2 - r):
        assert residual_vibration(sh, [w0 * ratio])[0] < 1e-12
    inside = np.linspace(r, 2 - r, 201) * w0
    assert np.all(residual_vibration(sh, inside) <= v + 1e-12)
    # EI is below 5 % over a wider band than ZVD
    zvd = make_shaper("zvd", w0)
    wide = np.linspace(0.5, 1.5, 2001) * w0
    band_ei = wide[residual_vibration(sh, wide) <= v]
    band_zvd = wide[residual_vibration(zvd, wide) <= v]
    assert band_ei.max() - band_ei.min() > 1.3 * (band_zvd.max() - band_zvd.min())


@pytest.mark.parametrize("zeta", [0.0, 0.05, 0.15])
def test_ei_residual_vibration_against_quadrature_of_the_shaped_move(zeta: float) -> None:
    """The vibration left by the shaped quintic relative to the unshaped one, by quadrature of
    the profiles (independent of :func:`residual_vibration`): V at the nominal frequency, zero
    slope there, zero at two frequencies either side."""
    w0, v = math.sqrt(9.81), 0.05
    sh = make_shaper("ei", w0, zeta, v=v)
    ref = Quintic(3.0, 3.0)
    shaped = ShapedProfile(ref, sh)
    plain = ShapedProfile(ref, Shaper(np.array([1.0]), np.array([0.0])))

    def ratio(w: float) -> float:
        # both integrals run from t = 0; the shaped one ends t_n later, so scale it back
        return (
            abs(_residual_integral(shaped, w, zeta, 20_001))
            / abs(_residual_integral(plain, w, zeta, 20_001))
            * math.exp(-zeta * w * sh.times[-1])
        )

    assert ratio(w0) == pytest.approx(v, rel=1e-6)
    h = 1e-4
    assert abs(ratio(w0 * (1 + h)) - ratio(w0 * (1 - h))) / (2 * h) < 1e-4
    lo = minimize_scalar(ratio, bounds=(0.6 * w0, 0.98 * w0), method="bounded").x
    hi = minimize_scalar(ratio, bounds=(1.02 * w0, 1.5 * w0), method="bounded").x
    assert ratio(lo) < 2e-3
    assert ratio(hi) < 2e-3
    assert lo < 0.9 * w0
    assert hi > 1.1 * w0


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [({"v": 0.0}, "residual vibration"), ({"v": 0.6}, "residual vibration")],
)
def test_ei_rejects_bad_v(kwargs: dict[str, float], match: str) -> None:
    with pytest.raises(ValueError, match=match):
        make_shaper("ei", 1.0, **kwargs)


def test_ei_rejects_heavy_damping() -> None:
    with pytest.raises(ValueError, match="damping ratio up to"):
        make_shaper("ei", 1.0, 0.25)


def test_ei_on_the_papers_case_leaves_v_of_the_quintics_swing() -> None:
    """At the nominal cable the EI move leaves V = 5 % of the plain quintic's residual swing (to
    the nonlinearity of the model), and lasts as long as ZVD."""
    sc = load_scenario(PAPER)
    ei = plan(sc, "ei").metrics
    quintic = plan(sc, "quintic").metrics
    assert ei.residual_swing_deg == pytest.approx(0.05 * quintic.residual_swing_deg, rel=0.05)
    assert ei.motion_end_s == pytest.approx(plan(sc, "zvd").metrics.motion_end_s, abs=1e-9)
    assert ei.rest_position_error_m < 1e-6


def test_ei_v_from_the_scenario() -> None:
    sc = load_scenario(PAPER, ["planner.ei.v=0.1"])
    assert sc.ei_v == 0.1
    lp = plan_line(sc.line_problem(), "ei")
    lp5 = plan_line(load_scenario(PAPER).line_problem(), "ei")
    assert lp.residual_swing > 1.5 * lp5.residual_swing
