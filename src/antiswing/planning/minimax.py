"""The ``robust`` method's minimax design: the least worst residual swing over a band of cables.

An open-loop plan never knows the cable length exactly. Given a relative band
``L in [l (1 - tol), l (1 + tol)]``, this design finds, at the move's duration ``T``, the
rest-to-rest move whose largest residual swing over the band is least, in the nonlinear model.
With a range of damping ratios (``RobustParams.damping``) the band is the lengths times
ratios over that range.

Basis. As in :mod:`antiswing.planning.flatness`, the swing for the *nominal* cable is designed
first and the TCP acceleration derived from the nonlinear model::

    th(t) = sum_k c_k b_k(t / T),   b_k(tau) = tau^4 (1 - tau)^4 P_k(2 tau - 1),  k = 0 .. K - 1
    s''   = -(l th'' + 2 zeta w0 l th' + g sin th) / cos(th - phi)

with ``P_k`` the Legendre polynomials (each ``b_k`` scaled to a peak of 1, evaluated as Legendre
series by Clenshaw's recurrence). Every ``b_k`` vanishes with its first three derivatives at both
ends, so ``s'' = s''' = 0`` at both ends and the residual swing at the nominal length is zero by
construction, for any ``c``. The span contains the ``exact`` design's two functions and the
first-order ``robust`` design's four.

Problem (the epigraph form of the minimax)::

    minimise   r
    subject to cos(psi) th_j(T) + sin(psi) th_j'(T) / w_j <= r   for the lengths L_j of the band
                                                              and 12 directions psi
               s'(T) = 0,  s(T) = p                           (the TCP stops at the target)
               |s''(t)| <= a_max,  s'(t) >= 0                 (the line limits, on the grid)

``(th_j, th_j')`` is the state at ``T`` of a pendulum of length ``L_j`` (``w_j = sqrt(g / L_j)``)
driven open loop by the planned ``s''``; the 12 directions bound the residual amplitude
``sqrt(th_j^2 + (th_j' / w_j)^2)`` by a polygon (within 3.5 %). Solver: the small-swing model
makes this one linear program (HiGHS's dual simplex through ``highspy``); the nonlinear model
is then met by sequential linear programming: the pendulums of the band are integrated by RK4
with their variational equations (the gradient in ``c`` in one pass per length), the LP step is
taken in a trust region, projected back onto the terminal conditions by Newton steps, and kept
if a merit (worst residual plus penalised limit violation) went down. HiGHS is the field's
well-kept LP solver (scipy's ``linprog`` wraps it, but cannot add rows to a solved LP nor start
from a basis: see :class:`_LinearProgram`); the model, its variational equations and the RK4
kernel are ours because they must be the planner's model (the judge replays the plan in it,
:mod:`antiswing.checks.robustness`).
"""

from __future__ import annotations

import math
import os
import sys
from dataclasses import dataclass
from functools import cached_property
from typing import Any, NamedTuple

import numpy as np
from numpy.polynomial import Legendre
from numpy.typing import ArrayLike, NDArray

from antiswing.compiled import kernel
from antiswing.errors import InfeasibleDurationError
from antiswing.models.payload import Pendulum
from antiswing.planning.flatness import Swing, _flat_nodes, _sdd, solve_flat_move

__all__ = ["MAX_TOLERANCE", "MinimaxMove", "RobustParams", "solve_minimax_move"]

FloatArray = NDArray[np.float64]

#: Largest relative band of cable length the design accepts (+-50 %).
MAX_TOLERANCE = 0.5
_PEAK_GRID = np.linspace(0.0, 1.0, 4001)


@dataclass(frozen=True)
class RobustParams:
    """Parameters of the ``robust`` method (scenario keys ``planner.robust.*``).

    Parameters
    ----------
    tolerance : float
        Relative band of cable length to be insensitive to, in [0, 0.5]: 0.1 means the true cable
        is within +-10 % of the planned one. 0 keeps the first-order design of
        :func:`antiswing.planning.flatness.solve_flat_move` (zero sensitivity at the nominal
        length only).
    lengths : int
        Number of cable lengths on the band (both ends included) at which the residual swing is
        minimised, >= 2.
    basis : int
        Number of basis functions ``K`` of the swing, 4..20.
    steps : int
        RK4 steps of the design's model over ``T``, 50..5000.
    damping : (float, float) or None
        A range ``[zeta_min, zeta_max]`` of the payload's damping ratio to be insensitive to as
        well (``planner.robust.damping``): the minimax is then over the band of cable lengths
        times ``damping_points`` damping ratios evenly over the range (0 <= zeta_min <= zeta_max
        < 1). None (default): the payload's own damping ratio only. Needs ``tolerance > 0``.
    damping_points : int
        Number of damping ratios over ``damping`` (both ends included), 2..11.
    """

    tolerance: float = 0.1
    lengths: int = 9
    basis: int = 12
    steps: int = 200
    damping: tuple[float, float] | None = None
    damping_points: int = 3

    def __post_init__(self) -> None:
        if not (math.isfinite(self.tolerance) and 0.0 <= self.tolerance <= MAX_TOLERANCE):
            raise ValueError(
                f"planner.robust.tolerance must be in [0, {MAX_TOLERANCE:g}] (a relative band of "
                f"cable length, 0.1 for +-10 %), got {self.tolerance}"
            )
        if not 2 <= self.lengths <= 101:
            raise ValueError(f"robust lengths must be 2..101, got {self.lengths}")
        if not 4 <= self.basis <= 20:
            raise ValueError(f"robust basis must be 4..20 functions, got {self.basis}")
        if not 50 <= self.steps <= 5000:
            raise ValueError(f"robust steps must be 50..5000, got {self.steps}")
        if not 2 <= self.damping_points <= 11:
            raise ValueError(f"robust damping_points must be 2..11, got {self.damping_points}")
        if self.damping is not None:
            lo, hi = self.damping
            if not (math.isfinite(lo) and math.isfinite(hi) and 0.0 <= lo <= hi < 1.0):
                raise ValueError(
                    "planner.robust.damping must be a range [zeta_min, zeta_max] of damping "
                    f"ratios with 0 <= zeta_min <= zeta_max < 1, got [{lo}, {hi}]"
                )
            if not self.tolerance > 0:
                raise ValueError(
                    "planner.robust.damping needs planner.robust.tolerance > 0 (the minimax "
                    "design); tolerance 0 is the first-order design, for the nominal payload"
                )

    def band(self, cable_length: float) -> FloatArray:
        """The cable lengths (m) of the band, shape (lengths,)."""
        return cable_length * (1.0 + np.linspace(-self.tolerance, self.tolerance, self.lengths))

    def members(self, pendulum: Pendulum) -> tuple[FloatArray, FloatArray]:
        """The payloads the design minimises over: cable lengths (m) and damping ratios, shape
        (J,) each: the band of lengths (times the damping ratios over ``damping``, if given),
        less the nominal payload (its residual is zero by construction)."""
        l0, z0 = pendulum.cable_length, pendulum.damping_ratio
        lengths = self.band(l0)
        if self.damping is None:
            keep = np.abs(lengths - l0) > 1e-12 * l0
            return lengths[keep], np.full(int(keep.sum()), z0)
        zetas = np.linspace(self.damping[0], self.damping[1], self.damping_points)
        L, Z = (a.ravel() for a in np.meshgrid(lengths, zetas, indexing="ij"))
        keep = (np.abs(L - l0) > 1e-12 * l0) | (np.abs(Z - z0) > 1e-12)
        return L[keep], Z[keep]


def _basis(k: int) -> tuple[Legendre, Legendre, Legendre]:
    """``b_k`` and its first two derivatives in ``tau``, as Legendre series in ``x = 2 tau - 1``
    (evaluated by Clenshaw's recurrence, stable at any degree)."""
    bump = Legendre.fromroots([-1.0] * 4 + [1.0] * 4) / 256.0  # tau^4 (1 - tau)^4
    b = bump * Legendre.basis(k)
    b = b / float(np.abs(b(2 * _PEAK_GRID - 1)).max())
    return b, 2.0 * b.deriv(1), 4.0 * b.deriv(2)


_BASES: dict[int, tuple[tuple[Legendre, Legendre, Legendre], ...]] = {}


def _bases(n: int) -> tuple[tuple[Legendre, Legendre, Legendre], ...]:
    if n not in _BASES:
        _BASES[n] = tuple(_basis(k) for k in range(n))
    return _BASES[n]


def _sample(n: int, T: float, tau: FloatArray) -> FloatArray:
    """Basis and its two derivatives at ``tau``, shape (n, 3, len(tau)), in rad, rad/s, rad/s^2."""
    x = 2.0 * tau - 1.0
    return np.array([[poly(x) / T**j for j, poly in enumerate(ps)] for ps in _bases(n)])


_END_ROWS: dict[int, FloatArray] = {}
_COEFFICIENTS: dict[int, FloatArray] = {}


def _basis_coefficients(n: int) -> FloatArray:
    """The Legendre coefficients of the basis and its two derivatives in ``tau``, shape
    (3, n, degree + 1) (zero-padded); cached per ``n``."""
    if n not in _COEFFICIENTS:
        bases = _bases(n)
        width = max(ps[0].coef.size for ps in bases)
        out = np.zeros((3, n, width))
        for k, ps in enumerate(bases):
            for j in range(3):
                out[j, k, : ps[j].coef.size] = ps[j].coef
        _COEFFICIENTS[n] = out
    return _COEFFICIENTS[n]


def _end_rows(n: int) -> FloatArray:
    """The fourth derivative in ``tau`` of each basis function at ``tau = 0`` and minus it at
    ``tau = 1``, over ``24 * 256``, shape (2, n); cached per ``n``."""
    if n not in _END_ROWS:
        d4 = np.array([[ps[0].deriv(4)(-1.0), ps[0].deriv(4)(1.0)] for ps in _bases(n)]) * 16.0
        _END_ROWS[n] = np.stack([d4[:, 0], -d4[:, 1]]) / (24.0 * 256.0)
    return _END_ROWS[n]


_GRIDS: dict[tuple[int, int], FloatArray] = {}
_GL_GRIDS: dict[int, FloatArray] = {}


def _by_point(samples: FloatArray) -> FloatArray:
    """:func:`_sample`'s (n, 3, M) point by point: (M, 3, n), contiguous."""
    return np.ascontiguousarray(samples.transpose(2, 1, 0))


def _gl_grid(n: int) -> FloatArray:
    """:func:`_sample` in ``tau`` at the Gauss-Legendre nodes mapped to ``[0, 1]``, point by
    point (shape (96, 3, n); cached per ``n``). Times :func:`_time_scale`: in ``t``."""
    if n not in _GL_GRIDS:
        _GL_GRIDS[n] = _by_point(_sample(n, 1.0, 0.5 * (_flat_nodes()[0] + 1.0)))
    return _GL_GRIDS[n]


def _uniform_grid(n: int, points: int) -> FloatArray:
    """:func:`_sample` in ``tau`` on ``points`` uniform points of ``[0, 1]``, point by point
    (shape (points, 3, n); cached per ``(n, points)``). Times :func:`_time_scale`: in ``t``."""
    key = (n, points)
    if key not in _GRIDS:
        _GRIDS[key] = _by_point(_sample(n, 1.0, np.linspace(0.0, 1.0, points)))
    return _GRIDS[key]


def _time_scale(T: float) -> FloatArray:
    """The factors ``(1, 1 / T, 1 / T^2)`` from the basis and its derivatives in ``tau`` to
    those in ``t`` (s), shape (3,); the kernels apply them sample by sample (the cached grids
    are shared by every duration)."""
    return np.array([1.0, 1.0 / T, 1.0 / T**2])


@dataclass(frozen=True, eq=False)
class MinimaxMove:
    """A minimax design: the swing ``th = sum c_k b_k`` and the TCP acceleration realising it.

    Attributes
    ----------
    pendulum : Pendulum
    distance, duration : float
        ``p`` (m) and ``T`` (s).
    coefficients : ndarray, shape (K,)
        ``c_k``, rad.
    cable_lengths : ndarray, shape (J,)
        The band's lengths the design minimises over, m.
    damping_ratios : ndarray, shape (J,)
        The damping ratio of each of those payloads (the nominal one without
        ``planner.robust.damping``).
    residual_swing : ndarray, shape (J,)
        The design model's residual swing amplitude at each of them, rad.
    residual : float
        ``max(|s'(T)| (m/s), |s(T) - p| (m))`` by quadrature.
    iterations : int
        Sequential-LP steps taken.
    success : bool
    message : str
    """

    pendulum: Pendulum
    distance: float
    duration: float
    coefficients: FloatArray
    cable_lengths: FloatArray
    damping_ratios: FloatArray
    residual_swing: FloatArray
    residual: float
    iterations: int
    success: bool
    message: str

    @property
    def worst_residual_swing(self) -> float:
        """Largest residual swing amplitude over the band in the design model, rad."""
        return float(self.residual_swing.max())

    @cached_property
    def _series(self) -> FloatArray:
        """The Legendre coefficients of ``th`` and its two derivatives in ``tau``, as single
        series in ``2 tau - 1``, shape (3, degree + 1) (the basis summed once, so that sampling
        costs three series, not ``3 K``)."""
        coef = _basis_coefficients(self.coefficients.size)
        return np.stack([self.coefficients @ coef[j] for j in range(3)])

    def swing(self, t: ArrayLike) -> Swing:
        """Designed ``th, th', th''`` (rad, rad/s, rad/s^2) at times ``t`` (s); zero outside."""
        ta = np.atleast_1d(np.asarray(t, dtype=float))
        x = 2.0 * np.clip(ta / self.duration, 0.0, 1.0) - 1.0
        th, thd, thdd = _legendre_series(self._series, x.ravel()).reshape((3, *x.shape))
        T = self.duration
        return Swing(th, thd / T, thdd / T**2)

    def acceleration(self, t: ArrayLike) -> FloatArray:
        """TCP acceleration ``s''`` (m/s^2) at times ``t`` (s); zero outside ``[0, T]``."""
        return _sdd(self.pendulum, *self.swing(t))


@kernel
def _legendre_series(coef: FloatArray, x: FloatArray) -> FloatArray:
    """Each row of ``coef`` (S, D) as a Legendre series at the points ``x`` (M,), shape (S, M).

    Clenshaw's recurrence in one pass over the points, operation for operation as numpy's
    ``Legendre(c)(x)`` (its default domain and window map ``x`` to ``0 + 1 x``), so that the
    numbers are the same bit for bit, without numpy's temporaries per degree."""
    ns, nc = coef.shape
    out = np.empty((ns, x.shape[0]))
    for r in range(ns):
        c = coef[r]
        for i in range(x.shape[0]):
            xi = 0.0 + 1.0 * x[i]
            if nc == 1:
                c0, c1 = c[0], 0.0
            elif nc == 2:
                c0, c1 = c[0], c[1]
            else:
                nd = nc
                c0 = c[nc - 2]
                c1 = c[nc - 1]
                for j in range(3, nc + 1):
                    tmp = c0
                    nd = nd - 1
                    c0 = c[nc - j] - c1 * ((nd - 1) / nd)
                    c1 = tmp + c1 * xi * ((2 * nd - 1) / nd)
            out[r, i] = c0 + c1 * xi
    return out


def _sdd_and_gradient(
    p: Pendulum, c: FloatArray, basis: FloatArray
) -> tuple[FloatArray, FloatArray]:
    """``s''`` (M,) and ``d s'' / d c`` (K, M) on the sample points of ``basis`` (K, 3, M)."""
    u, du = _sdd_by_point(p, c, _by_point(basis), np.ones(3))
    return u, du.T


def _sdd_by_point(
    p: Pendulum, c: FloatArray, basis: FloatArray, scale: FloatArray, gradient: bool = True
) -> tuple[FloatArray, FloatArray]:
    """``s''`` (M,) and ``d s'' / d c`` (M, K) at the points of ``basis`` (M, 3, K), the basis
    and its two derivatives point by point, each derivative ``j`` times ``scale[j]``; without
    ``gradient`` the gradient has no columns (shape (M, 0))."""
    cd = 2 * p.damping_ratio * p.omega0 * p.cable_length
    return _sdd_kernel(c, basis, scale, p.cable_length, cd, p.g, p.elevation, gradient)


@kernel
def _sdd_kernel(
    c: FloatArray,
    basis: FloatArray,
    scale: FloatArray,
    l: float,
    cd: float,
    g: float,
    phi: float,
    gradient: bool,
) -> tuple[FloatArray, FloatArray]:
    """:func:`_sdd_by_point`'s loop (numba: one pass over the points, no temporaries)."""
    m, _, nk = basis.shape
    u = np.empty(m)
    du = np.empty((m, nk if gradient else 0))
    b = np.empty((3, nk))  # the point's basis values, scaled
    for i in range(m):
        th = 0.0
        thd = 0.0
        thdd = 0.0
        for k in range(nk):
            for j in range(3):
                b[j, k] = basis[i, j, k] * scale[j]
            th += c[k] * b[0, k]
            thd += c[k] * b[1, k]
            thdd += c[k] * b[2, k]
        st = math.sin(th)
        cth = math.cos(th)
        if phi == 0.0:  # th - 0 is th: one sine and cosine, not two
            den, sd = cth, st
        else:
            den, sd = math.cos(th - phi), math.sin(th - phi)
        num = l * thdd + cd * thd + g * st
        ct = g * cth
        u[i] = -num / den
        if not gradient:
            continue
        for k in range(nk):
            dnum = l * b[2, k] + cd * b[1, k] + ct * b[0, k]
            dden = -sd * b[0, k]
            du[i, k] = -(dnum * den - num * dden) / (den * den)
    return u, du


def _band_end_states(
    u: FloatArray,
    du: FloatArray,
    lengths: FloatArray,
    zeta: float | FloatArray,
    g: float,
    phi: float,
    dt: float,
    gradient: bool = True,
) -> tuple[FloatArray, FloatArray]:
    """RK4 of the pendulum of each length driven by ``u`` (half steps, m/s^2), with sensitivities.

    ``th'' = -2 zeta w th' - (u cos(th - phi) + g sin th) / L``, ``w = sqrt(g / L)``, with one
    damping ratio ``zeta`` for all or one per length (shape (J,)); the variational equation for
    ``d th / d c_k`` is driven by ``du[k]`` (K, half steps). Returns the final ``(th, th')`` per
    length, shape (J, 2), and their derivatives in ``c``, shape (J, 2, K) (K = 0 without
    ``gradient``: the states alone, the same numbers).
    """
    zetas = np.asarray(zeta, dtype=float)
    if zetas.shape != lengths.shape:
        zetas = np.full(lengths.shape, float(zeta))  # one ratio for all
    return _band_kernel(u, du, lengths, zetas, g, phi, dt, gradient)


@kernel
def _band_kernel(
    u: FloatArray,
    du: FloatArray,
    lengths: FloatArray,
    zetas: FloatArray,
    g: float,
    phi: float,
    dt: float,
    gradient: bool,
) -> tuple[FloatArray, FloatArray]:
    """:func:`_band_end_states`'s RK4 (numba), one damping ratio per length."""
    n = (u.shape[0] - 1) // 2
    nk = du.shape[0] if gradient else 0
    nl = lengths.shape[0]
    end = np.empty((nl, 2))
    jac = np.empty((nl, 2, nk))
    duT = np.empty((u.shape[0], nk))  # contiguous in k at each half step
    for k in range(nk):
        for i in range(u.shape[0]):
            duT[i, k] = du[k, i]
    h2 = 0.5 * dt
    w6 = dt / 6.0
    cphi = math.cos(phi)
    sphi = math.sin(phi)
    # the sensitivities (rows d th / d c_k, d th' / d c_k) and their RK4 stages' derivatives
    e = np.empty((2, nk))
    es = np.empty((2, nk))
    kk = np.empty((4, 2, nk))
    kt = np.empty((4, 2))
    for j in range(nl):
        L = lengths[j]
        cw = 2.0 * zetas[j] * math.sqrt(g / L)
        th = 0.0
        thd = 0.0
        e[:] = 0.0
        for i in range(n):
            for stage in range(4):
                if stage == 0:
                    ths = th
                    thds = thd
                    for k in range(nk):
                        es[0, k] = e[0, k]
                        es[1, k] = e[1, k]
                    idx = 2 * i
                else:
                    hh = h2 if stage < 3 else dt
                    ths = th + hh * kt[stage - 1, 0]
                    thds = thd + hh * kt[stage - 1, 1]
                    for k in range(nk):
                        es[0, k] = e[0, k] + hh * kk[stage - 1, 0, k]
                        es[1, k] = e[1, k] + hh * kk[stage - 1, 1, k]
                    idx = 2 * i + 1 if stage < 3 else 2 * i + 2
                a = u[idx]
                ct = math.cos(ths)
                st = math.sin(ths)
                cdel = ct * cphi + st * sphi  # cos(th - phi)
                sdel = st * cphi - ct * sphi  # sin(th - phi)
                kt[stage, 0] = thds
                kt[stage, 1] = -cw * thds - (a * cdel + g * st) / L
                stiff = (g * ct - a * sdel) / L
                for k in range(nk):
                    kk[stage, 0, k] = es[1, k]
                    kk[stage, 1, k] = -cw * es[1, k] - stiff * es[0, k] - duT[idx, k] * cdel / L
            th += w6 * (kt[0, 0] + 2.0 * kt[1, 0] + 2.0 * kt[2, 0] + kt[3, 0])
            thd += w6 * (kt[0, 1] + 2.0 * kt[1, 1] + 2.0 * kt[2, 1] + kt[3, 1])
            for k in range(nk):
                e[0, k] += w6 * (kk[0, 0, k] + 2.0 * kk[1, 0, k] + 2.0 * kk[2, 0, k] + kk[3, 0, k])
                e[1, k] += w6 * (kk[0, 1, k] + 2.0 * kk[1, 1, k] + 2.0 * kk[2, 1, k] + kk[3, 1, k])
        end[j, 0] = th
        end[j, 1] = thd
        for k in range(nk):
            jac[j, 0, k] = e[0, k]
            jac[j, 1, k] = e[1, k]
    return end, jac


@kernel
def _limit_rows(
    uf: FloatArray,
    duf: FloatArray,
    a: float,
    dtf: float,
    vscale: float,
    floor: FloatArray,
    ends: FloatArray,
    end_rows: FloatArray,
) -> tuple[FloatArray, FloatArray]:
    """The limit rows ``g <= 0`` and their gradients in one pass (numba, no temporaries).

    Rows, in order: ``(s'' - a) / a`` and ``(-s'' - a) / a`` at the ``M`` fine points (``uf``,
    m/s^2, gradient ``duf`` (M, K), point by point), ``floor - s' / vscale`` at the
    ``(M - 1) / 2 - 1`` inner integer points (``s'`` from ``s''`` at the half steps by Simpson's
    rule step by step, steps ``dtf``), then the two end rows (values ``ends``, gradients
    ``end_rows`` (2, K)). Returns ``g`` (G,) and its gradient (G, K + 1) with a zero last column
    (the LP's bound ``r``); if ``duf`` has no columns (no gradient), the gradient has no rows.
    """
    m = uf.shape[0]
    nk = end_rows.shape[1]
    gradient = duf.shape[1] > 0
    ns = (m - 1) // 2 - 1
    ng = 2 * m + ns + 2
    gval = np.empty(ng)
    gjac = np.empty((ng if gradient else 0, nk + 1))
    w = dtf / 6.0
    for i in range(m):
        gval[i] = (uf[i] - a) / a
        gval[m + i] = (-uf[i] - a) / a
    acc = 0.0
    for j in range(ns):
        acc += w * (uf[2 * j] + 4.0 * uf[2 * j + 1] + uf[2 * j + 2])
        gval[2 * m + j] = floor[j] - acc / vscale
    gval[ng - 2] = ends[0]
    gval[ng - 1] = ends[1]
    if not gradient:
        return gval, gjac
    gjac[:, nk] = 0.0
    for i in range(m):
        for k in range(nk):
            v = duf[i, k] / a
            gjac[i, k] = v
            gjac[m + i, k] = -v
    sums = np.zeros(nk)  # s' of each gradient column, step by step
    for j in range(ns):
        for k in range(nk):
            sums[k] += w * (duf[2 * j, k] + 4.0 * duf[2 * j + 1, k] + duf[2 * j + 2, k])
            gjac[2 * m + j, k] = sums[k] / -vscale
    for r in range(2):
        for k in range(nk):
            gjac[ng - 2 + r, k] = end_rows[r, k]
    return gval, gjac


@kernel
def _dots(G: FloatArray, s: FloatArray, lo: int, hi: int, out: FloatArray) -> None:
    """``out[i - lo] = G[i, :K] s`` for the rows ``lo <= i < hi``, four rows at a time
    (independent sums, so that the products' latency overlaps)."""
    nk = s.shape[0]
    i = lo
    while i + 4 <= hi:
        v0 = v1 = v2 = v3 = 0.0
        for k in range(nk):
            sk = s[k]
            v0 += G[i, k] * sk
            v1 += G[i + 1, k] * sk
            v2 += G[i + 2, k] * sk
            v3 += G[i + 3, k] * sk
        out[i - lo] = v0
        out[i - lo + 1] = v1
        out[i - lo + 2] = v2
        out[i - lo + 3] = v3
        i += 4
    while i < hi:
        acc = 0.0
        for k in range(nk):
            acc += G[i, k] * s[k]
        out[i - lo] = acc
        i += 1


@kernel
def _predict(g: FloatArray, G: FloatArray, s: FloatArray, m: int) -> FloatArray:
    """The limit rows after the step ``s`` (K,) in the linearised model, ``g + G[:, :K] s``.

    The first ``m`` rows (``s'' <= a``) and the next ``m`` (``-s'' <= a``) have opposite
    gradients: one product serves both. No BLAS call (its threads only compete for the cores
    at this size)."""
    n = g.shape[0]
    pred = np.empty(n)
    dot = np.empty(max(m, n - 2 * m))
    _dots(G, s, 0, m, dot)
    for j in range(m):
        pred[j] = g[j] + dot[j]
        pred[m + j] = g[m + j] - dot[j]
    _dots(G, s, 2 * m, n, dot)
    for j in range(n - 2 * m):
        pred[2 * m + j] = g[2 * m + j] + dot[j]
    return pred


@kernel
def _cuts(pred: FloatArray, tol: FloatArray, rows: NDArray[np.bool_]) -> NDArray[np.int64]:
    """The limit rows to add to the step's LP (the cutting plane of :meth:`_Design.step`).

    ``pred`` (G,) are the linearised limit rows after the LP's step. If a row not in the LP
    (``rows`` false) is broken, ``pred > tol``, the cuts are the broken rows at a local peak of
    ``pred`` (the worst of each run of broken rows; both ends count as peaks) and the largest
    ``pred`` among the rows not in the LP; none otherwise. Returns their indices, ascending
    (empty: the step stands).
    """
    n = pred.shape[0]
    broken = False
    for i in range(n):
        if pred[i] > tol[i] and not rows[i]:
            broken = True
            break
    if not broken:
        return np.empty(0, dtype=np.int64)
    new = np.zeros(n, dtype=np.bool_)
    worst = -np.inf
    at = 0
    for i in range(n):
        if not rows[i] and pred[i] > tol[i]:
            inner = 0 < i < n - 1
            new[i] = not inner or (pred[i] >= pred[i - 1] and pred[i] >= pred[i + 1])
        if not rows[i]:
            v = pred[i]
            if v != v:  # NaN counts as the largest (as np.argmax)
                if worst == worst:
                    worst, at = v, i
            elif v > worst:
                worst, at = v, i
    new[at] = True
    return np.flatnonzero(new)


#: Directions of the polygon that bounds the 2-norm of each residual state in the LP: the LP's
#: bound is within 1 / cos(pi / 12) - 1 = 3.5 % of the norm.
_DIRECTIONS = 12
_PHI = np.linspace(0.0, 2 * np.pi, _DIRECTIONS, endpoint=False)
#: Refinement iterations in the nonlinear model after the linear design.
MAX_REFINEMENTS = 12
#: The refinement stops when a step lowers the worst residual by less than this fraction.
REFINE_RTOL = 1e-2
#: Weight of the limits' (scaled) violation against the residual swing (rad) in the merit.
PENALTY = 10.0
#: Bound on each coefficient ``|c_k|``, rad (each basis function peaks at 1): it keeps the
#: design away from large cancelling coefficients, whose swing the grid would not resolve.
COEFFICIENT_BOUND = 1.0
#: Margin of s' at mid-move, relative to the mean speed ``p / T``.
SPEED_MARGIN = 1e-3
#: Relative margin kept below the acceleration limit.
ACCEL_MARGIN = 1e-4
#: Every how many grid points a limit row always enters the LP.
_ROW_STRIDE = 32
#: The limits' grid is this many times finer than the model's.
_LIMIT_REFINE = 8


_SOLVER: list[object] = []


def _highs() -> Any:
    """One HiGHS instance for the process (``highspy``), silent.

    HiGHS's constructor prints its banner on the C level's stdout once per process, before any
    option can be set; that one construction runs with file descriptor 1 on ``/dev/null`` so that
    a command's output (``--json``, CSV on stdout) stays clean.
    """
    if not _SOLVER:
        import highspy

        sys.stdout.flush()
        saved = os.dup(1)
        try:
            with open(os.devnull, "w") as null:
                os.dup2(null.fileno(), 1)
                h = highspy.Highs()  # type: ignore[no-untyped-call]
        finally:
            os.dup2(saved, 1)
            os.close(saved)
        h.setOptionValue("output_flag", False)
        h.setOptionValue("presolve", "off")
        _SOLVER.append(h)
    return _SOLVER[0]


_INDEX: dict[int, NDArray[np.int32]] = {}


def _dense_index(n: int, m: int) -> NDArray[np.int32]:
    """The column indices of ``m`` dense rows of ``n`` entries, row by row (HiGHS's sparse
    format), ``(0 .. n - 1)`` repeated ``m`` times; one array per ``n``, grown as needed."""
    have = _INDEX.get(n)
    if have is None or have.size < n * m:
        have = _INDEX[n] = np.tile(np.arange(n, dtype=np.int32), max(m, 1024))
    return have[: n * m]


#: How many LPs the solver was given (a :class:`_LinearProgram` knows whether it is the last).
_MODELS = [0]


class _LinearProgram:
    """``min cost x`` s.t. ``row_lo <= M x <= row_hi``, ``lo <= x <= hi``, in HiGHS (``highspy``).

    scipy's ``linprog`` (the same HiGHS) re-validates and copies its whole problem on every call
    and cannot add rows to a solved LP nor start from a basis; the SLP solves some 30 small LPs
    per design, so their overhead was most of its time. Here rows are added to the solved LP
    (the dual simplex re-solves from its basis) and a basis is carried over between LPs.
    """

    def __init__(
        self,
        cost: FloatArray,
        lo: FloatArray,
        hi: FloatArray,
        M: FloatArray,
        row_lo: FloatArray,
        row_hi: FloatArray,
    ) -> None:
        import highspy

        self.h = h = _highs()
        n, m = cost.size, M.shape[0]
        # the arrays' overload: numpy arrays reach HiGHS as buffers (a HighsLp's fields would
        # be converted element by element)
        h.passModel(
            n,
            m,
            M.size,
            int(highspy.MatrixFormat.kRowwise),
            int(highspy.ObjSense.kMinimize),
            0.0,
            cost,
            lo,
            hi,
            row_lo,
            row_hi,
            np.arange(0, M.size + 1, n, dtype=np.int32),
            _dense_index(n, m),
            np.ascontiguousarray(M, dtype=float).ravel(),
            np.zeros(n, dtype=np.int32),  # all continuous (HiGHS reads n entries even if empty)
        )
        self.n = n
        _MODELS[0] += 1
        self.model = _MODELS[0]

    def current(self) -> bool:
        """Whether the solver still holds this LP (no other was passed since)."""
        return self.model == _MODELS[0]

    def bounds(self, lo: FloatArray, hi: FloatArray) -> None:
        """New bounds on all columns; the basis is kept."""
        self.h.changeColsBounds(self.n, np.arange(self.n, dtype=np.int32), lo, hi)

    def add_rows(self, M: FloatArray, row_hi: FloatArray) -> None:
        """Append the rows ``M x <= row_hi`` (dense, shape (m, n))."""
        m = M.shape[0]
        if m == 0:
            return
        starts = np.arange(0, M.size, self.n)
        index = _dense_index(self.n, m)
        self.h.addRows(m, np.full(m, -np.inf), row_hi, M.size, starts, index, M.ravel())

    def solve(self) -> FloatArray | None:
        """The optimal ``x``, or None if HiGHS finds none."""
        import highspy

        self.h.run()
        if self.h.getModelStatus() != highspy.HighsModelStatus.kOptimal:
            return None
        return np.asarray(self.h.getSolution().col_value, dtype=float)

    def snapshot(self) -> Any:
        """The optimal basis as HiGHS holds it (a ``HighsBasis``, a copy: its ``col_status``
        and ``row_status`` become Python lists only when read)."""
        return self.h.getBasis()

    def basis(self) -> tuple[list[Any], list[Any]]:
        """The optimal basis: column and row statuses."""
        b = self.snapshot()
        return list(b.col_status), list(b.row_status)

    def warm_start(self, cols: list[Any], rows: list[Any]) -> None:
        """Start the next solve from these statuses.

        They must be a consistent basis (as many basic variables as rows, as the previous LP's
        statuses with each new row basic are), passed as such: not 'alien', which HiGHS would
        first factor and repair (the same basis, one factorisation more per LP). HiGHS refuses
        an inconsistent one, and the solve then starts from the slack basis."""
        import highspy

        b = highspy.HighsBasis()
        b.col_status, b.row_status = cols, rows
        b.alien = False
        b.valid = True
        self.h.setBasis(b)


def _basic_status() -> Any:
    """HiGHS's status of a basic row (a new row enters the basis with its slack basic)."""
    import highspy

    return highspy.HighsBasisStatus.kBasic


class _LastLP(NamedTuple):
    """The last step's solved LP, kept to re-solve in a smaller trust region."""

    lin: _Linearised
    lp: _LinearProgram
    rows: NDArray[np.bool_]
    idx: NDArray[np.intp]


class _Linearised(NamedTuple):
    """The design model linearised at ``c`` (see :func:`solve_minimax_move`)."""

    c: FloatArray
    end: FloatArray  # (J, 2) final th, th' per cable length
    e0: FloatArray  # (J D,) the polygon rows' values, rad
    j0: FloatArray  # (J D, K) their gradients (these and the rest empty without gradients)
    gval: FloatArray  # (G,) limit rows, <= 0 when met
    gjac: FloatArray  # (G, K + 1): the last column (the LP's bound r) is zero
    F: FloatArray  # (2,) terminal conditions, scaled
    A: FloatArray  # (2, K)
    over: float  # the limits' violation beyond their tolerance (see _Design.violation)

    @property
    def worst(self) -> float:
        """The polygon's bound on the largest residual amplitude, rad."""
        return float(self.e0.max())

    @property
    def gradient(self) -> bool:
        """Whether the gradients are there (see :meth:`_Design.linearise`)."""
        return bool(self.gjac.shape[0] > 0)


class _Design:
    """The discretised design problem of one move (grids, scales, the model and its linearisation).

    Its own type rather than closures so that the pieces are named and testable.
    """

    def __init__(
        self,
        pendulum: Pendulum,
        distance: float,
        duration: float,
        max_accel: float,
        prm: RobustParams,
    ) -> None:
        T, p = float(duration), float(distance)
        K, n = prm.basis, prm.steps
        self.pendulum, self.T, self.p, self.K, self.n = pendulum, T, p, K, n
        self.dt = T / n
        # the limits on a grid _LIMIT_REFINE times finer than the model's (a sharp minimum of s'
        # can dip between the model's points); the model takes every _LIMIT_REFINE-th point
        self.fine = _uniform_grid(K, 2 * _LIMIT_REFINE * n + 1)
        self.scale = _time_scale(T)
        gl_x, gl_w = _flat_nodes()  # the same 96 nodes as exact's (computed at the first use)
        tq = 0.5 * T * (gl_x + 1.0)
        self.quad = _gl_grid(K)
        wq = 0.5 * T * gl_w
        self.terminal_w = np.stack([wq, wq * (T - tq)])  # rows: s'(T), s(T)
        l0 = pendulum.cable_length
        self.lengths, self.zetas = prm.members(pendulum)  # the nominal payload: zero anyway
        self.omegas = np.sqrt(pendulum.g / self.lengths)
        self.amax = float(max_accel) * (1.0 - ACCEL_MARGIN)
        self.vscale = p / T
        self.target = np.array([0.0, p])
        self.eq_scale = np.array([self.vscale, p])
        # s' >= a margin that vanishes like tau^3 at the ends (as s' does), so that sampling
        # cannot hide a reversal between the grid's points
        nf = _LIMIT_REFINE * n
        tin = np.arange(1, nf) / nf
        self.speed_floor = SPEED_MARGIN * (4 * tin * (1 - tin)) ** 3
        # near the ends s' = th''''(0) t^3 (-l / 6 cos phi) and (T - t)^3 th''''(T) (l / 6 cos phi):
        # rows that keep both signs right (s'' = s''' = 0 there, so a grid cannot see it)
        self.end_rows = _end_rows(K)
        # s' ~ (l |th''''| / (6 T cos phi)) tau^3 near the ends, th'''' in tau; ask twice the
        # floor's 64 SPEED_MARGIN (p / T) tau^3, in the rows' units
        cphi = math.cos(pendulum.elevation)
        self.rows: NDArray[np.bool_] | None = None
        # the last step's optimal basis (HiGHS's), its limit rows and how many rows precede them
        self.basis: tuple[Any, NDArray[np.intp], int] | None = None
        self.last: _LastLP | None = None
        self.end_margin = 2 * 64 * SPEED_MARGIN * self.vscale * 6 * T * cphi / (l0 * 6144.0)
        half_margin = np.full(2 * nf + 1, 0.5 * ACCEL_MARGIN)
        self.tolerance = np.concatenate(
            [half_margin, half_margin, 0.5 * self.speed_floor, np.full(2, 0.5 * self.end_margin)]
        )
        self.half_tolerance = 0.5 * self.tolerance  # a row the step breaks by more is a cut

    def terminal(self, c: FloatArray) -> tuple[FloatArray, FloatArray]:
        """``(s'(T), s(T) - p)`` scaled by ``(p / T, p)``, shape (2,), and its Jacobian (2, K)."""
        uq, duq = _sdd_by_point(self.pendulum, c, self.quad, self.scale)
        F = (self.terminal_w @ uq - self.target) / self.eq_scale
        duq = np.ascontiguousarray(duq.T)  # (K, 96): the layout BLAS saw, the same sums
        return F, (self.terminal_w @ duq.T) / self.eq_scale[:, None]

    def project(self, c: FloatArray) -> FloatArray:
        """``c`` moved (minimum-norm Newton steps) onto the terminal conditions."""
        for _ in range(8):
            F, A = self.terminal(c)
            f = F.tolist()  # two numbers: tested in Python, not by numpy calls
            if not all(map(math.isfinite, f)) or max(map(abs, f)) <= 1e-14:
                break
            c = c + np.linalg.lstsq(A, -F, rcond=None)[0]
        return c

    def linearise(self, c: FloatArray, gradient: bool = True) -> _Linearised:
        """The model and its gradient at ``c``.

        Without ``gradient``: the values alone (the final states, the polygon and limit rows,
        the same numbers bit for bit), enough for :meth:`merit`; the gradients and terminal
        conditions are empty. A trial step is judged so, and linearised only if it is kept.
        """
        pend = self.pendulum
        uf, duf = _sdd_by_point(pend, c, self.fine, self.scale, gradient)
        u, du = uf[::_LIMIT_REFINE], duf[::_LIMIT_REFINE].T
        g, phi = pend.g, pend.elevation
        end, jac = _band_end_states(u, du, self.lengths, self.zetas, g, phi, self.dt, gradient)
        om = self.omegas
        e0 = (np.outer(end[:, 0], _COS) + np.outer(end[:, 1] / om, _SIN)).ravel()
        ends = self.end_rows @ c + self.end_margin
        dtf = self.dt / _LIMIT_REFINE
        gval, gjac = _limit_rows(uf, duf, self.amax, dtf, self.vscale, self.speed_floor, ends,
                                 self.end_rows)  # fmt: skip
        over = max(0.0, float((gval - self.tolerance).max()))  # see violation()
        if not gradient:
            none = np.empty((0, self.K))
            return _Linearised(c, end, e0, none, gval, gjac, np.empty(0), none, over)
        j0 = (
            jac[:, 0, None, :] * _COS[None, :, None]
            + (jac[:, 1, :] / om[:, None])[:, None, :] * _SIN[None, :, None]
        ).reshape(-1, self.K)
        F, A = self.terminal(c)
        return _Linearised(c, end, e0, j0, gval, gjac, F, A, over)

    def amplitudes(self, end: FloatArray) -> FloatArray:
        """Residual amplitudes ``sqrt(th^2 + (th' / w)^2)`` (rad) of final states (J, 2)."""
        return np.asarray(np.hypot(end[:, 0], end[:, 1] / self.omegas))

    def violation(self, lin: _Linearised) -> float:
        """How far the limits are broken beyond their tolerance (scaled; 0 when met).

        The tolerance is half the margins: ``ACCEL_MARGIN / 2`` of the acceleration limit, half
        the speed floor."""
        return lin.over

    def merit(self, lin: _Linearised) -> float:
        """The refinement's merit: the polygon's worst residual (rad) plus the penalised
        violation of the limits."""
        return lin.worst + PENALTY * self.violation(lin)

    def predicted_worst(self, lin: _Linearised, s: FloatArray) -> float:
        """The linearised model's worst residual after the step ``s`` (rad)."""
        return float((lin.e0 + lin.j0 @ s).max())

    def step(self, lin: _Linearised, radius: float) -> FloatArray | None:
        """The LP step: least polygon bound subject to the linearised limits and terminal
        conditions, within ``|step_k| <= radius``; None if that LP is infeasible.

        The limit rows are many (every grid point) and mostly slack: the LP takes every
        ``_ROW_STRIDE``-th of them, the near-active local peaks, and any row the step would break
        (a cutting-plane loop: the rows are added to the solved LP, which HiGHS's dual simplex
        re-solves from its basis), so that it stays small. Each step's LP starts from the
        previous step's optimal basis (the rows are the same constraints, re-linearised).
        """
        K = self.K
        g, G = lin.gval, lin.gjac
        lo = np.append(np.maximum(-radius, -COEFFICIENT_BOUND - lin.c), -np.inf)
        hi = np.append(np.minimum(radius, COEFFICIENT_BOUND - lin.c), np.inf)
        nr = lin.e0.size
        last = self.last
        if last is not None and last.lin is lin and last.lp.current():
            # the same linearisation in a smaller trust region (the last step was rejected):
            # the solved LP with new bounds, from its optimal basis
            lp, rows, idx = last.lp, last.rows.copy(), last.idx
            lp.bounds(lo, hi)
        else:
            lp, rows, idx = self._new_lp(lin, lo, hi)
        self.last = None
        for _ in range(6):
            x = lp.solve()
            if x is None:
                return None
            s = x[:K]
            add = _cuts(_predict(g, G, s, self.fine.shape[0]), self.half_tolerance, rows)
            if add.size == 0:
                self.rows = rows  # the rows that mattered, kept for the next step
                self.basis = (lp.snapshot(), idx, nr + 2)
                self.last = _LastLP(lin, lp, rows, idx)
                return s
            lp.add_rows(G[add], -g[add])
            rows[add] = True
            idx = np.concatenate([idx, add])
        return None

    def _new_lp(
        self, lin: _Linearised, lo: FloatArray, hi: FloatArray
    ) -> tuple[_LinearProgram, NDArray[np.bool_], NDArray[np.intp]]:
        """The step's LP at ``lin`` with its first rows (see :meth:`step`), warm-started from the
        previous step's basis; returns it, the limit rows in it (mask) and their order."""
        K = self.K
        g, G = lin.gval, lin.gjac
        rows = self.rows.copy() if self.rows is not None else np.zeros(g.size, dtype=bool)
        rows[::_ROW_STRIDE] = True
        inner = np.zeros(g.size, dtype=bool)
        inner[1:-1] = (g[1:-1] >= g[:-2]) & (g[1:-1] >= g[2:])
        rows |= inner & (g > -0.3)
        cost = np.zeros(K + 1)
        cost[K] = 1.0
        nr = lin.e0.size
        idx = np.flatnonzero(rows)
        # the polygon rows, the terminal conditions, then the limit rows
        M = np.zeros((nr + 2 + idx.size, K + 1))
        M[:nr, :K] = lin.j0
        M[:nr, K] = -1.0
        M[nr : nr + 2, :K] = lin.A
        np.take(G, idx, axis=0, out=M[nr + 2 :])
        row_hi = np.concatenate([-lin.e0, -lin.F, -g[idx]])
        row_lo = np.full(row_hi.size, -np.inf)
        row_lo[nr : nr + 2] = row_hi[nr : nr + 2]
        lp = _LinearProgram(cost, lo, hi, M, row_lo, row_hi)
        if self.basis is not None:  # the previous step's basis, row by row; new rows basic
            snap, last_idx, nh = self.basis
            status = snap.row_status
            by_row = np.full(g.size, _basic_status(), dtype=object)
            by_row[last_idx] = status[nh:]
            lp.warm_start(snap.col_status, status[:nh] + by_row[idx].tolist())
        return lp, rows, idx


_COS, _SIN = np.cos(_PHI), np.sin(_PHI)


def _start(d: _Design, kind: str) -> _Linearised | None:
    """A start of the refinement: the linear model's LP solution (from ``c = 0``, where the
    linearisation is the small-swing model, no trust region needed), or the ``exact`` design
    projected on the basis (feasible wherever ``exact`` is). None if there is none."""
    if kind == "linear":
        c = d.step(d.linearise(np.zeros(d.K)), radius=1e3)
        if c is None:
            return None
    else:
        ex = solve_flat_move(d.pendulum, d.p, d.T)
        if not ex.residual < 1e-9 * max(d.p, 1.0):
            return None
        tgrid = np.linspace(0.0, 1.0, 4 * d.K + 1)
        B = _sample(d.K, d.T, tgrid)[:, 0, :]
        c = np.asarray(np.linalg.lstsq(B.T, ex.swing(tgrid * d.T).theta, rcond=None)[0], float)
        if not np.all(np.abs(c) <= COEFFICIENT_BOUND):
            return None
    lin = d.linearise(d.project(c))
    return lin if np.all(np.isfinite(lin.e0)) else None


def _refine(d: _Design, lin: _Linearised) -> tuple[_Linearised, int]:
    """Sequential linear programming in the nonlinear model from ``lin``, with a trust region
    and the merit ``worst + PENALTY * violation`` (the LP step meets the linearised limits; the
    nonlinear model may miss them a little, the next steps restore them). Returns the best
    design within the limits met on the way (or the last one if none) and the iterations."""
    best = lin if d.violation(lin) == 0.0 else None
    radius = 0.1 * max(float(np.abs(lin.c).max()), 1e-3)
    iterations = 0
    while iterations < MAX_REFINEMENTS:
        iterations += 1
        if not lin.gradient:
            lin = d.linearise(lin.c)
        s = d.step(lin, radius)
        if s is None:
            radius *= 0.5
            continue
        if float(np.abs(s).max()) < 1e-10:
            break
        trial = d.linearise(d.project(lin.c + s), gradient=False)  # judged by its values
        predicted = d.merit(lin) - d.predicted_worst(lin, s)
        actual = d.merit(lin) - d.merit(trial)
        if np.isfinite(actual) and actual > 0.1 * predicted and actual > 0:
            lin = trial  # linearised (with its gradients, the same values) if a step follows
            if d.violation(lin) == 0.0 and (best is None or lin.worst < best.worst):
                best = lin
            if actual < REFINE_RTOL * lin.worst and d.violation(lin) == 0.0:
                break
            if actual > 0.75 * predicted:
                radius = min(2.0 * radius, 1.0)
        else:
            radius *= 0.5
            if radius < 1e-7:
                break
    return (best if best is not None else lin), iterations


def solve_minimax_move(
    pendulum: Pendulum,
    distance: float,
    duration: float,
    max_accel: float,
    params: RobustParams | None = None,
) -> MinimaxMove:
    """The move of ``distance`` (m) in ``duration`` (s) least sensitive to the cable over a band.

    The minimax problem is solved first on the small-swing (linear) model, where it is one linear
    program, then refined in the nonlinear model by sequential linear programming: linearise at
    the current design, take the LP step within a trust region, project back onto the terminal
    conditions (Newton), keep the step if the largest residual swing went down and the limits
    hold, halve the trust region otherwise.

    Parameters
    ----------
    pendulum : Pendulum
        The nominal payload.
    distance : float
        Displacement ``p``, m (> 0).
    duration : float
        Duration ``T``, s (> 0).
    max_accel : float
        Limit on ``|s''|``, m/s^2.
    params : RobustParams, optional
        Band, number of lengths and basis functions; ``tolerance`` must be > 0.

    Returns
    -------
    MinimaxMove

    Raises
    ------
    InfeasibleDurationError
        If no move of this duration meets the limits (``shortest_feasible_s`` is NaN: the caller
        searches it).
    """
    prm = params or RobustParams()
    if not prm.tolerance > 0:
        raise ValueError("solve_minimax_move needs a tolerance > 0; 0 is the first-order design")
    if not (math.isfinite(duration) and duration > 0):
        raise ValueError(f"duration must be > 0 s, got {duration}")
    d = _Design(pendulum, distance, duration, max_accel, prm)
    T, p = d.T, d.p
    # 1. the linear model: one LP from c = 0, no trust region needed (it is exact there); the
    # exact design (feasible wherever `exact` is) is the other candidate start
    iterations = 0
    best: _Linearised | None = None
    for start in ("linear", "exact"):
        lin0 = _start(d, start)
        if lin0 is None:
            continue
        lin, n_it = _refine(d, lin0)
        iterations += n_it
        if d.violation(lin) == 0.0 and (best is None or lin.worst < best.worst):
            best = lin
        if best is not None:  # the exact design is only the fallback start
            break
    if best is None:
        raise InfeasibleDurationError(
            f"no robust move of {p:g} m in {T:g} s within the line limits", math.nan
        )
    lin = best
    c = lin.c
    resid = float(np.abs(d.terminal(c)[0] * d.eq_scale).max())
    if not (d.violation(lin) == 0.0 and np.all(np.isfinite(lin.e0)) and resid < 1e-9 * max(p, 1)):
        raise InfeasibleDurationError(
            f"no robust move of {p:g} m in {T:g} s within the line limits", math.nan
        )
    return MinimaxMove(
        pendulum=pendulum,
        distance=p,
        duration=T,
        coefficients=c,
        cable_lengths=d.lengths,
        damping_ratios=d.zetas,
        residual_swing=d.amplitudes(lin.end),
        residual=resid,
        iterations=iterations,
        success=True,
        message="converged",
    )
