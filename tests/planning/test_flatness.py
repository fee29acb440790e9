"""Tests of antiswing.planning.flatness: the swing designed first, the TCP acceleration derived
from it.

The designed acceleration is fed to the pendulum model integrated independently here (scipy);
the payload must follow the designed swing, and the TCP must stop at the target.
"""

from __future__ import annotations

import functools
import math

import numpy as np
import pytest
from numpy.typing import NDArray
from scipy.integrate import solve_ivp

from antiswing.models.payload import Pendulum
from antiswing.planning.flatness import solve_flat_move

FloatArray = NDArray[np.float64]

CASES = [
    (Pendulum(1.0), 3.0, 3.0),
    (Pendulum(4.5), 10.0, 6.0),
    (Pendulum(2.0, damping_ratio=0.05), 5.0, 4.0),
    (Pendulum(3.0, elevation=math.radians(20.0)), 6.0, 5.0),
    (Pendulum(0.7, damping_ratio=0.1, g=9.5, elevation=math.radians(-30.0)), 2.0, 2.5),
]
IDS = ["paper", "long", "damped", "inclined", "all"]


def _forward(pend: Pendulum, accel: object, T: float) -> object:
    l, g, phi = pend.cable_length, pend.g, pend.elevation
    c = 2 * pend.damping_ratio * math.sqrt(g / l)

    def rhs(t: float, x: FloatArray) -> list[float]:
        a = float(accel(t)[0])  # type: ignore[operator]
        return [x[1], a, x[3], -c * x[3] - (a * math.cos(x[2] - phi) + g * math.sin(x[2])) / l]

    sol = solve_ivp(
        rhs, (0.0, T), [0.0] * 4, method="DOP853", rtol=1e-11, atol=1e-13, dense_output=True
    )
    assert sol.success
    return sol


@pytest.mark.parametrize(("pend", "p", "T"), CASES, ids=IDS)
def test_designed_acceleration_produces_the_designed_swing_and_stops_at_the_target(
    pend: Pendulum, p: float, T: float
) -> None:
    move = solve_flat_move(pend, p, T)
    assert move.residual < 1e-12 * max(p, 1.0)
    sol = _forward(pend, move.acceleration, T)
    t = np.linspace(0.0, T, 301)
    s, sd, th, thd = sol.sol(t)  # type: ignore[attr-defined]
    th_d, thd_d, _ = move.swing(t)
    np.testing.assert_allclose(th, th_d, atol=1e-8)
    np.testing.assert_allclose(thd, thd_d, atol=1e-8)
    assert s[-1] == pytest.approx(p, abs=1e-8)
    assert abs(sd[-1]) < 1e-8
    # the payload hangs still at T: nothing left to swing
    assert abs(th[-1]) < 1e-9
    assert abs(thd[-1]) < 1e-8


@pytest.mark.parametrize(("pend", "p", "T"), CASES, ids=IDS)
def test_swing_and_acceleration_vanish_smoothly_at_both_ends(
    pend: Pendulum, p: float, T: float
) -> None:
    move = solve_flat_move(pend, p, T)
    for t0 in (0.0, T):
        th, thd, thdd = move.swing([t0])
        # zero to rounding (the basis polynomials summed at tau = 1)
        assert abs(th[0]) < 1e-13
        assert abs(thd[0]) < 1e-11
        assert abs(thdd[0]) < 1e-10
        assert abs(move.acceleration([t0])[0]) < 1e-10
    # the jerk vanishes at the ends too: s'' grows quadratically away from them (halving the
    # distance to an end quarters s''; with s''' != 0 it would only halve)
    h = 1e-3 * T
    for t0, sign in ((0.0, 1.0), (T, -1.0)):
        a1 = float(move.acceleration([t0 + sign * h])[0])
        a2 = float(move.acceleration([t0 + sign * h / 2])[0])
        assert a1 / a2 == pytest.approx(4.0, rel=1e-2)
    # zero outside the move (to rounding: the basis is clipped to tau = 1, not masked)
    np.testing.assert_allclose(move.acceleration([-1.0, T + 1.0]), [0.0, 0.0], atol=1e-10)


def test_undamped_horizontal_move_needs_only_the_odd_basis_function() -> None:
    move = solve_flat_move(Pendulum(2.0), 4.0, 3.5)
    assert abs(move.coefficients[1]) < 1e-12
    assert abs(move.coefficients[0]) > 1e-3
    # and s'' is odd about T/2
    t = np.linspace(0.0, 3.5, 201)
    a = move.acceleration(t)
    np.testing.assert_allclose(a, -a[::-1], atol=1e-10)


def test_inclined_move_uses_both_basis_functions() -> None:
    # cos(th - phi) breaks the symmetry about T/2 that makes b1 alone enough
    move = solve_flat_move(Pendulum(2.0, elevation=math.radians(30.0)), 4.0, 3.5)
    assert abs(move.coefficients[1]) > 1e-4
    assert move.residual < 1e-12 * 4.0


@pytest.mark.parametrize(("pend", "p", "T"), CASES, ids=IDS)
def test_newton_finds_scipys_root(pend: Pendulum, p: float, T: float) -> None:
    # the terminal conditions by adaptive quadrature and solved by scipy's root finder: the
    # design's Newton iteration (96 Gauss-Legendre nodes) must land on the same c
    from scipy.integrate import quad
    from scipy.optimize import root

    from antiswing.planning.flatness import FlatMove

    def conditions(c: FloatArray) -> list[float]:
        mv = FlatMove(pend, p, T, np.asarray(c, dtype=float), 0.0, 0)
        sdd = lambda t: float(mv.acceleration(t)[0])  # noqa: E731
        stop = quad(sdd, 0.0, T, epsabs=1e-12, epsrel=1e-11, limit=200)[0]
        at = quad(lambda t: (T - t) * sdd(t), 0.0, T, epsabs=1e-12, epsrel=1e-11, limit=200)[0]
        return [stop, at - p]

    move = solve_flat_move(pend, p, T)
    ref = root(conditions, np.zeros(2), tol=1e-13)
    assert ref.success
    np.testing.assert_allclose(move.coefficients, ref.x, rtol=0, atol=1e-9)
    assert move.iterations <= 20


def test_longer_moves_swing_less() -> None:
    pend = Pendulum(1.0)
    peaks = [
        float(np.abs(solve_flat_move(pend, 3.0, T).swing(np.linspace(0, T, 1001))[0]).max())
        for T in (3.0, 6.0, 12.0)
    ]
    assert peaks[0] > peaks[1] > peaks[2] > 0
    # linear theory: th = -y''/g scales as p / T^2
    assert peaks[1] / peaks[2] == pytest.approx(4.0, rel=0.02)


@pytest.mark.parametrize("T", [0.0, -1.0, math.nan])
def test_bad_duration_raises(T: float) -> None:
    with pytest.raises(ValueError, match="duration"):
        solve_flat_move(Pendulum(1.0), 3.0, T)


ROBUST_CASES = [
    (Pendulum(1.0), 3.0, 3.5),
    (Pendulum(2.0, damping_ratio=0.05), 5.0, 6.0),
    (Pendulum(3.0, elevation=math.radians(15.0)), 6.0, 7.0),
]


def _final_swing(pend: Pendulum, accel: object, T: float, length: float) -> FloatArray:
    """(th, th') at T of the nonlinear pendulum of another cable length, same TCP motion."""
    from dataclasses import replace

    sol = _forward(replace(pend, cable_length=length), accel, T)
    return np.asarray(sol.y[2:, -1])  # type: ignore[attr-defined]


@pytest.mark.parametrize(("pend", "p", "T"), ROBUST_CASES, ids=["paper", "damped", "inclined"])
def test_robust_design_meets_the_objective_and_is_insensitive_to_the_cable(
    pend: Pendulum, p: float, T: float
) -> None:
    robust = solve_flat_move(pend, p, T, robust=True)
    exact = solve_flat_move(pend, p, T)
    assert robust.robust
    assert not exact.robust
    assert robust.residual < 1e-9
    l = pend.cable_length
    sol = _forward(pend, robust.acceleration, T)
    s, sd, th, thd = sol.y[:, -1]  # type: ignore[attr-defined]
    assert abs(s - p) < 1e-6
    assert abs(sd) < 1e-6
    assert abs(th) < 1e-6
    assert abs(thd) < 1e-6
    # with a 5 % wrong cable the robust design's final swing state is far smaller, and it
    # shrinks quadratically (second order) where exact's shrinks linearly
    for eps in (0.05, -0.05):
        r_rob = np.abs(_final_swing(pend, robust.acceleration, T, l * (1 + eps))).max()
        r_ex = np.abs(_final_swing(pend, exact.acceleration, T, l * (1 + eps))).max()
        r_rob2 = np.abs(_final_swing(pend, robust.acceleration, T, l * (1 + eps / 2))).max()
        assert r_rob < 0.25 * r_ex
        assert r_rob / r_rob2 > 3.0  # about 4 for a second-order residual


def test_cable_length_sensitivity_matches_finite_differences() -> None:
    """The sensitivity equation of the robust design against a central difference in L."""
    from antiswing.planning.flatness import _BASIS, _SENSITIVITY_STEPS, _length_sensitivity

    pend, T = Pendulum(1.5, damping_ratio=0.03, elevation=math.radians(10.0)), 4.0
    move = solve_flat_move(pend, 4.0, T)  # exact: its final swing is sensitive to L
    tau = np.linspace(0.0, 1.0, 2 * _SENSITIVITY_STEPS + 1)
    grid = np.array([[poly(tau) / T**j for j, poly in enumerate(ps)] for ps in _BASIS[:2]])
    eta = _length_sensitivity(pend, move.coefficients, T, grid)
    l, h = pend.cable_length, 1e-4
    fd = (
        _final_swing(pend, move.acceleration, T, l + h)
        - _final_swing(pend, move.acceleration, T, l - h)
    ) / (2 * h)
    np.testing.assert_allclose(eta, [l * fd[0], l * T * fd[1]], rtol=1e-5, atol=1e-9)
    assert np.abs(eta).max() > 1e-2  # a real sensitivity, not zero


@pytest.mark.parametrize("robust", [False, True])
def test_compiled_acceleration_is_the_model_of_the_designed_swing(robust: bool) -> None:
    """FlatMove.acceleration (one compiled pass) is the pendulum model's s'' of the swing that
    FlatMove.swing samples (numpy), to the bit, on a damped inclined line and outside [0, T]."""
    from antiswing.planning.flatness import swing_sdd

    p = Pendulum(2.0, damping_ratio=0.05, elevation=0.3)
    mv = solve_flat_move(p, 3.0, 8.0 if robust else 4.0, robust=robust)
    t = np.concatenate([np.linspace(-1.0, mv.duration + 1.0, 2001), [0.0, mv.duration]])
    np.testing.assert_array_equal(mv.acceleration(t), swing_sdd(p, *mv.swing(t)))


# --- the compiled Newton iteration against a plain numpy one ----------------------------------

#: Pendulums and moves of the comparison: the paper's, damped, inclined lines (phi != 0) both
#: ways, long and short durations (at 0.3 s and 1.2 s the damping of the step acts, and Newton
#: takes 10 and more iterations), a tiny and a zero displacement.
NEWTON_CASES = [
    *CASES,
    (Pendulum(2.0, damping_ratio=0.05, elevation=0.3), 3.0, 4.0),
    (Pendulum(1.0), 3.0, 1.2),
    (Pendulum(1.0), 3.0, 0.3),
    (Pendulum(1.0, damping_ratio=0.02), 3.0, 60.0),
    (Pendulum(5.0, damping_ratio=0.2, elevation=math.radians(45.0)), 8.0, 9.0),
    (Pendulum(1.5, elevation=math.radians(-10.0)), 1e-4, 3.0),
    (Pendulum(1.5, elevation=math.radians(-10.0)), 0.0, 3.0),
]
NEWTON_IDS = [*IDS, "damped-inclined", "short", "very-short", "very-long", "steep", "tiny", "zero"]


@functools.cache
def _leggauss96() -> tuple[FloatArray, FloatArray]:
    """numpy's 96 Gauss-Legendre nodes and weights on [-1, 1] (about 10 ms: computed once)."""
    x, w = np.polynomial.legendre.leggauss(96)
    return x, w


class PlainDesign:
    """The terminal conditions of ``exact`` and their Jacobian, written plainly with numpy:
    the basis by ``numpy.polynomial`` at the 96 Gauss-Legendre nodes, ``s''`` of the pendulum
    model, the quadratures as matrix products (the library's numpy code before its Newton
    iteration was compiled)."""

    def __init__(self, pend: Pendulum, p: float, T: float) -> None:
        from antiswing.planning.flatness import _BASIS

        x, w = _leggauss96()
        t = 0.5 * T * (x + 1.0)
        self.B = np.array([[poly(t / T) / T**j for j, poly in enumerate(ps)] for ps in _BASIS[:2]])
        self.W = np.stack([0.5 * T * w, 0.5 * T * w * (T - t)])  # rows: s'(T), s(T)
        self.pend, self.p = pend, p

    def _parts(self, c: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
        pd = self.pend
        th, thd, thdd = np.tensordot(c, self.B, axes=1)
        cd = 2 * pd.damping_ratio * pd.omega0 * pd.cable_length
        num = pd.cable_length * thdd + cd * thd + pd.g * np.sin(th)
        return th, num, np.cos(th - pd.elevation)

    def sdd(self, c: FloatArray) -> FloatArray:
        """The TCP acceleration at the nodes, m/s^2."""
        _, num, den = self._parts(c)
        return np.asarray(-num / den)

    def conditions(self, c: FloatArray) -> FloatArray:
        """``(s'(T), s(T) - p)``, m/s and m."""
        return np.asarray(self.W @ self.sdd(c) - [0.0, self.p])

    def jacobian(self, c: FloatArray) -> FloatArray:
        """``d conditions / d c``, shape (2, 2)."""
        pd = self.pend
        th, num, den = self._parts(c)
        cd = 2 * pd.damping_ratio * pd.omega0 * pd.cable_length
        B0, B1, B2 = self.B[:, 0], self.B[:, 1], self.B[:, 2]
        dnum = pd.cable_length * B2 + cd * B1 + pd.g * np.cos(th) * B0
        dden = -np.sin(th - pd.elevation) * B0
        return np.asarray(self.W @ (-(dnum * den - num * dden) / den**2).T)

    def solve(self, tol: float = 1e-13) -> tuple[FloatArray, float, int]:
        """Newton from ``c = 0`` with numpy's least squares and the library's step rule: halve
        the step while ``sum |c + step| > 1.4`` and ``max |step| > 1e-12``; at most 50 steps."""
        c, resid, it = np.zeros(2), math.inf, 0
        for it in range(1, 51):  # noqa: B007 (it is returned)
            F = self.conditions(c)
            resid = float(np.abs(F).max())
            if resid <= tol * max(abs(self.p), 1.0) or not np.isfinite(F).all():
                break
            step = np.linalg.lstsq(self.jacobian(c), -F, rcond=None)[0]
            while np.abs(c + step).sum() > 1.4 and np.abs(step).max() > 1e-12:
                step = 0.5 * step
            c = c + step
        return c, resid, it


def _kernel_rows(pend: Pendulum, p: float, T: float, c: FloatArray) -> FloatArray:
    """The compiled conditions and Jacobian, ``[J | F]`` (2, 3), at the nodes of exact."""
    from antiswing.planning.flatness import _COEF2, _node_basis, flat_nodes, terminal_rows

    x, w = flat_nodes()
    t = 0.5 * T * (x + 1.0)
    l = pend.cable_length
    cd = 2 * pend.damping_ratio * pend.omega0 * l
    return np.asarray(
        terminal_rows(_node_basis(_COEF2, t, T), c, t, w, T, p, l, cd, pend.g, pend.elevation)
    )


@pytest.mark.parametrize(("pend", "p", "T"), NEWTON_CASES, ids=NEWTON_IDS)
def test_compiled_newton_lands_on_the_plain_numpy_newton(
    pend: Pendulum, p: float, T: float
) -> None:
    ref_c, ref_resid, ref_it = PlainDesign(pend, p, T).solve()
    move = solve_flat_move(pend, p, T)
    assert move.coefficients.shape == (2,)
    # the same root to rounding (the sums run in another order): relative to the larger
    # coefficient, as the smaller is rounding noise on an undamped horizontal line
    scale = max(float(np.abs(ref_c).max()), 1e-300)
    np.testing.assert_allclose(move.coefficients, ref_c, rtol=0, atol=2e-14 * scale)
    assert move.iterations == ref_it
    tol = 1e-13 * max(p, 1.0)
    assert ref_resid <= tol
    assert move.residual <= tol


@pytest.mark.parametrize(("pend", "p", "T"), NEWTON_CASES[:10], ids=NEWTON_IDS[:10])
def test_compiled_conditions_and_jacobian_match_numpy_and_finite_differences(
    pend: Pendulum, p: float, T: float
) -> None:
    plain = PlainDesign(pend, p, T)
    c_star = solve_flat_move(pend, p, T).coefficients
    rng = np.random.default_rng(8)
    for c in (np.zeros(2), c_star, c_star + rng.normal(0.0, 0.05, 2), rng.normal(0.0, 0.3, 2)):
        rows = _kernel_rows(pend, p, T, c)
        F, J = rows[:, 2], rows[:, :2]
        size = float(np.abs(plain.W @ np.abs(plain.sdd(c))).max())  # what F's terms add up to
        np.testing.assert_allclose(F, plain.conditions(c), rtol=0, atol=1e-14 * size)
        # (an entry that cancels to about zero, as d s'(T) / d c1 at c = 0 does, is held to
        # the size of the others)
        Jmax = float(np.abs(J).max())
        np.testing.assert_allclose(J, plain.jacobian(c), rtol=1e-12, atol=1e-14 * Jmax)
        # the Jacobian is the derivative of the conditions (central differences of the
        # compiled conditions themselves)
        h = 1e-6
        fd = np.array(
            [
                (
                    _kernel_rows(pend, p, T, c + h * e)[:, 2]
                    - _kernel_rows(pend, p, T, c - h * e)[:, 2]
                )
                / (2 * h)
                for e in np.eye(2)
            ]
        ).T
        np.testing.assert_allclose(J, fd, rtol=1e-7, atol=1e-7 * Jmax)


@pytest.mark.parametrize("T", [0.3, 1.0, 3.0, 4.0, 7.3, 60.0])
def test_compiled_basis_at_the_nodes_is_numpys_to_the_bit(T: float) -> None:
    from antiswing.planning.flatness import _COEF, _basis_values, _node_basis, flat_nodes

    t = 0.5 * T * (flat_nodes()[0] + 1.0)
    for nb in (2, 4):
        coef = np.ascontiguousarray(_COEF[:nb])
        np.testing.assert_array_equal(_node_basis(coef, t, T), _basis_values(nb, t / T))


def test_compiled_two_by_two_least_squares_is_numpys() -> None:
    from antiswing.planning.flatness import _lstsq2

    rng = np.random.default_rng(3)
    u = rng.normal(size=2)
    matrices = [rng.normal(size=(2, 2)) * 10.0 ** rng.uniform(-3, 3) for _ in range(50)]
    matrices += [
        np.outer(u, [2.0, -1.0]),  # rank 1
        np.array([[1.0, 1.0], [1.0, 1.0 + 2.0**-52]]),  # rank 1 to numpy's rcond (2 eps)
        np.array([[1.0, 1.0], [1.0, 1.0 + 2.0**-40]]),  # ill-conditioned, rank 2
        np.array([[0.0, 3.0], [0.0, -1.0]]),
        np.array([[1e-9, 2.0], [3.0, 4.0]]),  # needs the row exchange
        np.zeros((2, 2)),
    ]
    for A in matrices:
        f = rng.normal(size=2)
        ref = np.linalg.lstsq(A, f, rcond=None)[0]
        got = _lstsq2(A[0, 0], A[0, 1], A[1, 0], A[1, 1], f[0], f[1])
        # both solutions are as accurate as the condition number allows
        sv = np.linalg.svd(A, compute_uv=False)
        rank2 = sv[1] > 2 * np.finfo(float).eps * sv[0]
        rtol = max(1e-12, 10 * np.finfo(float).eps * sv[0] / sv[1]) if rank2 else 1e-12
        np.testing.assert_allclose(got, ref, rtol=rtol, atol=1e-12 * float(np.abs(ref).max()))
