"""The ``exact`` method: a swing trajectory designed first, the TCP motion derived from it.

The pendulum model (:mod:`antiswing.models.payload`) is solved for the TCP acceleration::

    s'' = -(l th'' + 2 zeta w0 l th' + g sin th) / cos(th - phi)

so any smooth swing history ``th(t)`` defines the one TCP acceleration that produces it, in the
*nonlinear* model, with no approximation. We choose

    th(t) = c1 b1(t / T) + c2 b2(t / T),
    b1(tau) = tau^4 (1 - tau)^4 (1 - 2 tau),   b2(tau) = tau^5 (1 - tau)^5  (both scaled to peak 1)

whose values and first three derivatives vanish at both ends. Then at ``t = 0`` and ``t = T``:
``th = th' = th'' = 0`` and ``s'' = s''' = 0``, so the payload hangs still when the TCP stops:
zero residual swing. The two coefficients are found by Newton's method so that the TCP stops
(``s'(T) = int s'' dt = 0``) at the target (``s(T) = int (T - t) s'' dt = p``); the integrals are
Gauss-Legendre quadratures of smooth integrands, exact to rounding. For the paper's undamped
horizontal line ``b1`` alone suffices (``s''`` is then odd about ``T/2``), and ``c2 = 0``.

The linearised solution is the well-known flat-output design: with the payload position
``y = s + l th`` the linear model gives ``th = -y'' / g``; ``b1`` is ``y''`` of the degree-11
rest-to-rest polynomial whose first five derivatives vanish at both ends.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from numpy.polynomial import Polynomial
from numpy.typing import ArrayLike, NDArray

from antiswing.compiled import kernel
from antiswing.models.payload import Pendulum

__all__ = [
    "FlatMove",
    "Swing",
    "basis_sdd",
    "flat_nodes",
    "sensitivity_end",
    "solve_flat_move",
    "swing_sdd",
    "terminal_rows",
]

FloatArray = NDArray[np.float64]

_TAU = Polynomial([0.0, 1.0])
_GRID = np.linspace(0.0, 1.0, 10001)


def _scaled(poly: Polynomial) -> tuple[Polynomial, Polynomial, Polynomial]:
    p = poly / float(np.abs(poly(_GRID)).max())
    return p, p.deriv(1), p.deriv(2)


_BUMP4 = _TAU**4 * (1 - _TAU) ** 4
#: b1 (odd about 1/2), b2 (even); the robust design adds b3 (odd) and b4 (even).
_BASIS = (
    _scaled(_BUMP4 * (1 - 2 * _TAU)),
    _scaled(_TAU**5 * (1 - _TAU) ** 5),
    _scaled(_BUMP4 * (1 - 2 * _TAU) ** 3),
    _scaled(_TAU**5 * (1 - _TAU) ** 5 * (1 - 2 * _TAU) ** 2),
)


@functools.cache
def flat_nodes() -> tuple[FloatArray, FloatArray]:
    """The 96 Gauss-Legendre nodes and weights on [-1, 1] of the terminal conditions (computed
    at the first design: numpy takes about 15 ms for them)."""
    x, w = np.polynomial.legendre.leggauss(96)
    return x, w


#: The power-series coefficients (ascending in tau) of each basis function and its first two
#: derivatives, zero-padded at the top to one length: shape (4, 3, 13).
_COEF = np.array([[np.pad(p.coef, (0, 13 - p.coef.size)) for p in ps] for ps in _BASIS])
#: ``exact``'s two (C-contiguous, for :func:`_newton2`).
_COEF2 = np.ascontiguousarray(_COEF[:2])
#: ``_TOP[nb]``: the highest power of tau with a nonzero coefficient among the first ``nb``.
_TOP = {nb: int(np.flatnonzero(_COEF[:nb].any(axis=(0, 1))).max()) for nb in (1, 2, 3, 4)}
#: RK4 steps of the cable-length sensitivity equation (robust design).
_SENSITIVITY_STEPS = 1000


@dataclass(frozen=True, eq=False)
class FlatMove:
    """A designed swing ``th(t) = c1 b1 + c2 b2`` and the TCP acceleration that realises it.

    Attributes
    ----------
    pendulum : Pendulum
    distance : float
        Displacement ``p``, m.
    duration : float
        Duration ``T``, s.
    coefficients : ndarray, shape (2,) or (4,)
        ``(c1, c2)``, rad, or ``(c1, .., c4)`` for the robust design.
    residual : float
        ``max(|s'(T)| (m/s), |s(T) - p| (m))`` from the quadrature at the solution.
    iterations : int
        Newton iterations used.
    """

    pendulum: Pendulum
    distance: float
    duration: float
    coefficients: FloatArray
    residual: float
    iterations: int

    @property
    def robust(self) -> bool:
        """True for the design that also zeroes the residual swing's sensitivity to ``l``."""
        return bool(self.coefficients.size == 4)

    def swing(self, t: ArrayLike) -> Swing:
        """Designed ``th, th', th''`` (rad, rad/s, rad/s^2) at times ``t`` (s); zero outside."""
        ta = np.atleast_1d(np.asarray(t, dtype=float))
        return _swing(self.coefficients, self.duration, ta)

    def acceleration(self, t: ArrayLike) -> FloatArray:
        """TCP acceleration ``s''`` (m/s^2) at times ``t`` (s); zero outside ``[0, T]``.

        ``swing_sdd(pendulum, *swing(t))`` sample by sample in one compiled pass (the same
        operations in the same order; a plan samples it at every half step)."""
        ta = np.ascontiguousarray(np.atleast_1d(np.asarray(t, dtype=float)))
        p, T = self.pendulum, self.duration
        l = p.cable_length
        return basis_sdd(
            _COEF[: self.coefficients.size],
            np.ascontiguousarray(self.coefficients, dtype=float),
            np.array([T**j for j in range(3)]),
            ta,
            l,
            2 * p.damping_ratio * p.omega0 * l,
            p.g,
            p.elevation,
        )


class Swing(NamedTuple):
    """A designed swing sampled at times ``t``: ``theta`` (rad), ``thetad`` (rad/s),
    ``thetadd`` (rad/s^2), each shape (N,)."""

    theta: FloatArray
    thetad: FloatArray
    thetadd: FloatArray


def _basis_values(nb: int, tau: FloatArray) -> FloatArray:
    """The first ``nb`` basis functions and their first two derivatives (in tau) at ``tau``,
    shape (nb, 3, N): every polynomial by Horner's rule at once, with the operations of
    numpy's ``polyval`` (so the values are the same to the bit), in one pass."""
    coef = _COEF[:nb]
    hi = _TOP[nb]  # Horner from the highest nonzero coefficient (the padding above carries +0)
    y = np.empty((*coef.shape[:2], tau.size))
    y[...] = coef[:, :, hi, None]
    for e in range(hi - 1, -1, -1):
        y *= tau
        y += coef[:, :, e, None]
    return y


def _combine(c: FloatArray, basis: FloatArray) -> FloatArray:
    """``np.tensordot(c, basis, axes=1)`` (shape ``basis.shape[1:]``) by the one ``np.dot`` that
    it makes, without its generic set-up (a Newton iteration makes several)."""
    return np.asarray(np.dot(c.reshape(1, -1), basis.reshape(c.size, -1)).reshape(basis.shape[1:]))


def _swing(c: FloatArray, T: float, t: FloatArray) -> Swing:
    tau = np.clip(t / T, 0.0, 1.0)
    y = _basis_values(c.size, tau)
    out = [np.zeros_like(tau) for _ in range(3)]
    for k, ck in enumerate(c):
        for j in range(3):
            out[j] += ck * y[k, j] / T**j
    return Swing(out[0], out[1], out[2])


def swing_sdd(p: Pendulum, th: FloatArray, thd: FloatArray, thdd: FloatArray) -> FloatArray:
    """The TCP acceleration ``s''`` (m/s^2) that makes the pendulum ``p`` swing by ``th`` (rad),
    ``thd`` (rad/s), ``thdd`` (rad/s^2) (arrays of one shape; the result has it): the model
    solved for ``s''``, ``-(l th'' + 2 zeta w0 l th' + g sin th) / cos(th - phi)``."""
    l = p.cable_length
    num = l * thdd + 2 * p.damping_ratio * p.omega0 * l * thd + p.g * np.sin(th)
    return np.asarray(-num / np.cos(th - p.elevation))


@kernel
def _tops(coef: FloatArray) -> NDArray[np.int64]:
    """The highest power with a nonzero coefficient of each polynomial ``coef[k, j]`` (shape
    (nb, 3, ne) ascending): Horner's rule starts there, as :func:`_basis_values` does (the zero
    padding above it would only carry ``y = +0`` for ``tau >= 0``: the same values)."""
    nb, nd, ne = coef.shape
    top = np.empty((nb, nd), dtype=np.int64)
    for k in range(nb):
        for j in range(nd):
            hi = ne - 1
            while hi > 0 and coef[k, j, hi] == 0.0:
                hi -= 1
            top[k, j] = hi
    return top


@kernel
def _horner(coef: FloatArray, hi: int, tau: FloatArray, n: int, y: FloatArray) -> None:
    """``y[:n]`` = the polynomial ``coef`` (ascending, highest nonzero power ``hi``) at
    ``tau[:n]``, by Horner's rule with the operations of numpy's ``polyval``."""
    lead = coef[hi]
    for m in range(n):
        y[m] = lead
    for e in range(hi - 1, -1, -1):
        ce = coef[e]
        for m in range(n):  # independent samples: the loop vectorises
            y[m] = y[m] * tau[m] + ce


@kernel
def _node_basis(coef: FloatArray, t: FloatArray, T: float) -> FloatArray:
    """:func:`_basis_values` of the polynomials ``coef`` (shape (nb, 3, ne)) at
    ``tau = t / T`` (``t`` in [0, T], shape (N,)), compiled, to the bit: shape (nb, 3, N)."""
    nb, nd, _ = coef.shape
    top = _tops(coef)
    tau = t / T
    out = np.empty((nb, nd, t.shape[0]))
    for k in range(nb):
        for j in range(nd):
            _horner(coef[k, j], top[k, j], tau, t.shape[0], out[k, j])
    return out


@kernel(aot=True)
def basis_sdd(
    coef: FloatArray,
    c: FloatArray,
    Tj: FloatArray,
    t: FloatArray,
    l: float,
    cd: float,
    g: float,
    phi: float,
) -> FloatArray:
    """``s''`` of the swing ``sum_k c_k b_k(t / T)`` at times ``t`` (compiled): per sample the
    operations of :func:`_basis_values` (Horner), :func:`_swing` (``Tj = T**j``) and
    :func:`swing_sdd` (``cd = 2 zeta w0 l``)."""
    nb, nd, _ = coef.shape
    N = t.shape[0]
    top = _tops(coef)
    out = np.empty(N)
    B = 256  # samples per block: its work arrays stay in the L1 cache
    tau = np.empty(B)
    sw = np.empty((nd, B))
    y = np.empty(B)
    for m0 in range(0, N, B):
        nm = min(B, N - m0)
        for m in range(nm):
            tau[m] = min(max(t[m0 + m] / Tj[1], 0.0), 1.0)
        sw[:, :nm] = 0.0
        for k in range(nb):
            for j in range(nd):
                ck = c[k]
                _horner(coef[k, j], top[k, j], tau, nm, y)
                for m in range(nm):
                    sw[j, m] += ck * y[m] / Tj[j]
        for m in range(nm):
            th = sw[0, m]
            num = l * sw[2, m] + cd * sw[1, m] + g * math.sin(th)
            out[m0 + m] = -num / math.cos(th - phi)
    return out


@kernel(aot=True)
def sensitivity_end(a: FloatArray, f: FloatArray, b: FloatArray, dt: float) -> tuple[float, float]:
    """RK4 of ``eta'' = f - a eta - b eta'`` from rest; ``a, f, b`` at half steps.

    Returns ``(eta(T), eta'(T))``.
    """
    n = (a.shape[0] - 1) // 2
    e = 0.0
    ed = 0.0
    h2 = 0.5 * dt
    for k in range(n):
        i = 2 * k
        k1x = ed
        k1v = f[i] - a[i] * e - b[i] * ed
        k2x = ed + h2 * k1v
        k2v = f[i + 1] - a[i + 1] * (e + h2 * k1x) - b[i + 1] * k2x
        k3x = ed + h2 * k2v
        k3v = f[i + 1] - a[i + 1] * (e + h2 * k2x) - b[i + 1] * k3x
        k4x = ed + dt * k3v
        k4v = f[i + 2] - a[i + 2] * (e + dt * k3x) - b[i + 2] * k4x
        e += dt / 6.0 * (k1x + 2 * k2x + 2 * k3x + k4x)
        ed += dt / 6.0 * (k1v + 2 * k2v + 2 * k3v + k4v)
    return e, ed


@kernel(aot=True)
def terminal_rows(
    basis: FloatArray,
    c: FloatArray,
    t: FloatArray,
    wq: FloatArray,
    T: float,
    p: float,
    l: float,
    cd: float,
    g: float,
    phi: float,
) -> FloatArray:
    """The terminal conditions of the swing ``sum_k c_k b_k(t / T)`` and their Jacobian
    (compiled, one pass over the quadrature nodes).

    Parameters
    ----------
    basis : ndarray, shape (nb, 3, N)
        ``b_k, b_k', b_k''`` (derivatives in tau) at ``tau = t / T``.
    c : ndarray, shape (nb,)
        Coefficients, rad.
    t : ndarray, shape (N,)
        The Gauss-Legendre nodes on [0, T], s; ``wq`` (N,) their weights on [-1, 1].
    T, p : float
        Duration (s) and displacement (m).
    l, cd, g, phi : float
        Cable length (m), ``2 zeta w0 l`` (m/s), gravity (m/s^2), line elevation (rad).

    Returns
    -------
    ndarray, shape (2, nb + 1)
        Column ``nb``: ``F = (s'(T), s(T) - p)`` (m/s, m) with ``s'(T) = int s'' dt`` and
        ``s(T) = int (T - t) s'' dt``; columns ``0 .. nb - 1``: ``dF / dc_k``, with
        ``d s'' / d c_k = -(dnum_k den - num dden_k) / den^2`` for ``s'' = -num / den``,
        ``num = l th'' + cd th' + g sin th``, ``den = cos(th - phi)``.
    """
    nb = c.shape[0]
    T2 = T * T
    cphi, sphi = math.cos(phi), math.sin(phi)
    out = np.zeros((2, nb + 1))
    for m in range(t.shape[0]):
        th = 0.0
        thd = 0.0
        thdd = 0.0
        for k in range(nb):
            th += c[k] * basis[k, 0, m]
            thd += c[k] * basis[k, 1, m]
            thdd += c[k] * basis[k, 2, m]
        thd /= T
        thdd /= T2
        sth, cth = math.sin(th), math.cos(th)
        den = cth * cphi + sth * sphi  # cos(th - phi) (cos th itself where phi = 0)
        sd = sth * cphi - cth * sphi  # sin(th - phi)
        num = l * thdd + cd * thd + g * sth
        wa = 0.5 * T * wq[m]  # the weight of s'(T); (T - t) times it that of s(T)
        wb = wa * (T - t[m])
        sdd = -num / den
        out[0, nb] += wa * sdd
        out[1, nb] += wb * sdd
        for k in range(nb):
            b0 = basis[k, 0, m]
            dnum = l * basis[k, 2, m] / T2 + cd * basis[k, 1, m] / T + g * cth * b0
            dsdd = -(dnum * den + num * sd * b0) / (den * den)  # dden_k = -sd b0
            out[0, k] += wa * dsdd
            out[1, k] += wb * dsdd
    out[1, nb] -= p
    return out


@kernel
def _lstsq2(a: float, b: float, c: float, d: float, f0: float, f1: float) -> tuple[float, float]:
    """``np.linalg.lstsq([[a, b], [c, d]], [f0, f1], rcond=None)[0]`` of a 2 x 2 system: the
    solution where the smaller singular value exceeds ``2 eps`` times the larger (Gaussian
    elimination with partial pivoting), else the minimum-norm least-squares solution of the
    rank-1 (or zero) matrix, ``A^T f / |A|_F^2``."""
    s1 = math.hypot(0.5 * (a + d), 0.5 * (c - b)) + math.hypot(0.5 * (a - d), 0.5 * (c + b))
    if s1 == 0.0:  # s1 the larger singular value, s2 the smaller (s1 s2 = |det|)
        return 0.0, 0.0
    s2 = abs(a * d - b * c) / s1
    if s2 <= 2.0 * 2.220446049250313e-16 * s1:
        n2 = a * a + b * b + c * c + d * d
        return (a * f0 + c * f1) / n2, (b * f0 + d * f1) / n2
    if abs(c) > abs(a):  # pivot on the larger of the first column
        a, b, c, d, f0, f1 = c, d, a, b, f1, f0
    m = c / a
    x1 = (f1 - m * f0) / (d - m * b)
    return (f0 - b * x1) / a, x1


@kernel(aot=True)
def _newton2(
    coef: FloatArray,
    x: FloatArray,
    wq: FloatArray,
    T: float,
    p: float,
    l: float,
    cd: float,
    g: float,
    phi: float,
    tol: float,
) -> tuple[FloatArray, float, int]:
    """Newton's method on the two terminal conditions of :func:`terminal_rows` from ``c = 0``
    (compiled): at most 50 iterations, converged when ``max |F| <= tol`` (m/s, m), each step
    halved while ``sum |c + step| > 1.4`` (the swing stays well inside (-pi/2, pi/2)) and the
    step's largest entry exceeds 1e-12. ``coef`` (shape (2, 3, ne)) are the two basis
    polynomials (:data:`_COEF`), ``x`` and ``wq`` (N,) the Gauss-Legendre nodes and weights on
    [-1, 1]; the rest as for :func:`terminal_rows`.

    Returns
    -------
    c : ndarray, shape (2,)
        Coefficients, rad.
    residual : float
        ``max |F|`` at ``c`` (NaN if a condition is NaN; inf if the Jacobian is not finite).
    iterations : int
    """
    c0 = 0.0
    c1 = 0.0
    resid = math.inf
    it = 0
    c = np.zeros(2)
    t = 0.5 * T * (x + 1.0)
    basis = _node_basis(coef, t, T)
    for _ in range(50):
        it += 1
        c[0] = c0
        c[1] = c1
        R = terminal_rows(basis, c, t, wq, T, p, l, cd, g, phi)
        f0, f1 = R[0, 2], R[1, 2]
        resid = math.nan if f0 != f0 or f1 != f1 else max(abs(f0), abs(f1))
        if resid <= tol or not (math.isfinite(f0) and math.isfinite(f1)):
            break
        if not (
            math.isfinite(R[0, 0])
            and math.isfinite(R[0, 1])
            and math.isfinite(R[1, 0])
            and math.isfinite(R[1, 1])
        ):
            resid = math.inf
            break
        x0, x1 = _lstsq2(R[0, 0], R[0, 1], R[1, 0], R[1, 1], -f0, -f1)
        # damp the step so that the swing stays well inside (-pi/2, pi/2)
        while abs(c0 + x0) + abs(c1 + x1) > 1.4 and max(abs(x0), abs(x1)) > 1e-12:
            x0 *= 0.5
            x1 *= 0.5
        c0 += x0
        c1 += x1
    c[0] = c0
    c[1] = c1
    return c, resid, it


def _length_sensitivity(p: Pendulum, c: FloatArray, T: float, grid: FloatArray) -> FloatArray:
    """``(l eta(T), l T eta'(T))`` with ``eta = d th / d l`` for the TCP motion held fixed.

    Differentiating ``L th'' + 2 zeta sqrt(g L) th' + s'' cos(th - phi) + g sin th = 0`` in the
    true cable length ``L`` at ``L = l`` gives the sensitivity equation::

        l eta'' + c eta' + (g cos th - s'' sin(th - phi)) eta = -(th'' + (c / 2l) th')

    with ``c = 2 zeta sqrt(g l)`` and ``eta(0) = eta'(0) = 0``; both results in radians.
    ``grid`` holds the basis and its derivatives at the half steps, shape (nb, 3, 2 n + 1).
    """
    l, g, phi = p.cable_length, p.g, p.elevation
    n = (grid.shape[2] - 1) // 2
    th, thd, thdd = _combine(c, grid)
    sdd = swing_sdd(p, th, thd, thdd)
    cd = 2 * p.damping_ratio * math.sqrt(g * l)
    a = (g * np.cos(th) - sdd * np.sin(th - phi)) / l
    f = -(thdd + cd / (2 * l) * thd) / l
    e, ed = sensitivity_end(a, f, np.full_like(a, cd / l), T / n)
    return np.array([l * e, l * T * ed])


def _abs_max(values: list[float]) -> float:
    """``float(np.abs(values).max())`` of a few numbers: NaN if any is NaN."""
    out = max(abs(x) for x in values)
    return math.nan if any(x != x for x in values) else out


def _abs_sum(a: list[float], b: list[float]) -> float:
    """``float(np.abs(np.add(a, b)).sum())`` of a few numbers (under 8: numpy adds them in
    order, as here)."""
    return sum(abs(x + y) for x, y in zip(a, b, strict=True))


def solve_flat_move(
    pendulum: Pendulum,
    distance: float,
    duration: float,
    *,
    robust: bool = False,
    tol: float = 1e-13,
) -> FlatMove:
    """Find the swing coefficients that stop the TCP at ``distance`` after ``duration``.

    Parameters
    ----------
    pendulum : Pendulum
    distance : float
        Displacement ``p``, m.
    duration : float
        Duration ``T``, s (> 0).
    robust : bool
        Also zero the first-order sensitivity of the final swing state to the cable length
        (two more basis functions and two more conditions; see ``docs/methods.md``).
    tol : float
        Convergence tolerance on the terminal conditions, relative to ``max(p, 1 m)``.

    Returns
    -------
    FlatMove
        Its ``residual`` says how well the terminal conditions hold; the caller checks it.
    """
    if not (math.isfinite(duration) and duration > 0):
        raise ValueError(f"duration must be > 0 s, got {duration}")
    T, p = float(duration), float(distance)
    gl_x, gl_w = flat_nodes()
    l, g, phi = pendulum.cable_length, pendulum.g, pendulum.elevation
    cdamp = 2 * pendulum.damping_ratio * pendulum.omega0 * l
    tol_abs = tol * max(abs(distance), 1.0)
    if not robust:  # the whole iteration compiled
        c, resid, it = _newton2(_COEF2, gl_x, gl_w, T, p, l, cdamp, g, phi, tol_abs)
        return FlatMove(pendulum, p, T, c, resid, it)
    nb = 4
    t = 0.5 * T * (gl_x + 1.0)
    basis = _basis_values(nb, t / T)
    grid = _basis_values(nb, np.linspace(0.0, 1.0, 2 * _SENSITIVITY_STEPS + 1))
    grid /= np.array([T**j for j in range(3)])[:, None]
    c = np.zeros(nb)
    resid = math.inf
    it = 0
    sens_rows: FloatArray | None = None
    for _ in range(50):
        it += 1
        rows = terminal_rows(basis, c, t, gl_w, T, p, l, cdamp, g, phi)
        F = np.concatenate([rows[:, nb], _length_sensitivity(pendulum, c, T, grid)])
        Fl = F.tolist()  # a few numbers: Python's arithmetic, numpy's values
        resid = _abs_max(Fl)
        if resid <= tol_abs or not all(map(math.isfinite, Fl)):
            break
        # the sensitivity rows by forward differences; once the steps are small they change
        # little, so they are kept (a chord iteration: fewer model evaluations)
        if sens_rows is None or it <= 3:
            h = 1e-7
            cols = [
                (_length_sensitivity(pendulum, c + h * np.eye(nb)[j], T, grid) - F[2:]) / h
                for j in range(nb)
            ]
            sens_rows = np.array(cols).T
        Jm = np.vstack([rows[:, :nb], sens_rows])
        if not np.isfinite(Jm).all():
            resid = math.inf
            break
        step = np.linalg.lstsq(Jm, -F, rcond=None)[0].tolist()
        cl = c.tolist()
        # damp the step as _newton2 does
        while _abs_sum(cl, step) > 1.4 and _abs_max(step) > 1e-12:
            step = [0.5 * x for x in step]
        c = np.array([a + b for a, b in zip(cl, step, strict=True)])
    return FlatMove(pendulum, p, T, c, resid, it)
