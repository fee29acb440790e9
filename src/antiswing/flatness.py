"""The ``exact`` method: a swing trajectory designed first, the TCP motion derived from it.

The pendulum model (:mod:`antiswing.payload`) is solved for the TCP acceleration::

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

import math
from dataclasses import dataclass

import numpy as np
from numpy.polynomial import Polynomial
from numpy.typing import ArrayLike, NDArray

from antiswing.payload import Pendulum

__all__ = ["FlatMove", "solve_flat_move"]

FloatArray = NDArray[np.float64]

_TAU = Polynomial([0.0, 1.0])
_B1 = _TAU**4 * (1 - _TAU) ** 4 * (1 - 2 * _TAU)
_B2 = _TAU**5 * (1 - _TAU) ** 5
_GRID = np.linspace(0.0, 1.0, 10001)
_B1 = _B1 / float(np.abs(_B1(_GRID)).max())
_B2 = _B2 / float(np.abs(_B2(_GRID)).max())
_BASIS = ((_B1, _B1.deriv(1), _B1.deriv(2)), (_B2, _B2.deriv(1), _B2.deriv(2)))
_GL_X, _GL_W = np.polynomial.legendre.leggauss(96)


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
    coefficients : ndarray, shape (2,)
        ``(c1, c2)``, rad.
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

    def swing(self, t: ArrayLike) -> tuple[FloatArray, FloatArray, FloatArray]:
        """Designed ``th, th', th''`` (rad, rad/s, rad/s^2) at times ``t`` (s); zero outside."""
        ta = np.atleast_1d(np.asarray(t, dtype=float))
        return _swing(self.coefficients, self.duration, ta)

    def acceleration(self, t: ArrayLike) -> FloatArray:
        """TCP acceleration ``s''`` (m/s^2) at times ``t`` (s); zero outside ``[0, T]``."""
        th, thd, thdd = self.swing(t)
        return _sdd(self.pendulum, th, thd, thdd)


def _swing(c: FloatArray, T: float, t: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
    tau = np.clip(t / T, 0.0, 1.0)
    out = [np.zeros_like(tau) for _ in range(3)]
    for ck, polys in zip(c, _BASIS, strict=True):
        for j, poly in enumerate(polys):
            out[j] += ck * poly(tau) / T**j
    return out[0], out[1], out[2]


def _sdd(p: Pendulum, th: FloatArray, thd: FloatArray, thdd: FloatArray) -> FloatArray:
    l = p.cable_length
    num = l * thdd + 2 * p.damping_ratio * p.omega0 * l * thd + p.g * np.sin(th)
    return np.asarray(-num / np.cos(th - p.elevation))


def solve_flat_move(
    pendulum: Pendulum, distance: float, duration: float, *, tol: float = 1e-13
) -> FlatMove:
    """Find the swing coefficients that stop the TCP at ``distance`` after ``duration``.

    Parameters
    ----------
    pendulum : Pendulum
    distance : float
        Displacement ``p``, m.
    duration : float
        Duration ``T``, s (> 0).
    tol : float
        Convergence tolerance on the terminal conditions, relative to ``max(p, 1 m)``.

    Returns
    -------
    FlatMove
        Its ``residual`` says how well the terminal conditions hold; the caller checks it.
    """
    if not (math.isfinite(duration) and duration > 0):
        raise ValueError(f"duration must be > 0 s, got {duration}")
    T = float(duration)
    t = 0.5 * T * (_GL_X + 1.0)
    w = 0.5 * T * _GL_W
    tau = t / T
    basis = np.array([[poly(tau) / T**j for j, poly in enumerate(polys)] for polys in _BASIS])
    l, z, g, phi = pendulum.cable_length, pendulum.damping_ratio, pendulum.g, pendulum.elevation
    cdamp = 2 * z * pendulum.omega0 * l
    weights = np.stack([w, w * (T - t)])  # rows give s'(T) and s(T)
    target = np.array([0.0, float(distance)])
    c = np.zeros(2)
    scale = max(abs(distance), 1.0)
    resid = np.inf
    it = 0
    for _ in range(50):
        it += 1
        th, thd, thdd = np.tensordot(c, basis, axes=1)
        num = l * thdd + cdamp * thd + g * np.sin(th)
        den = np.cos(th - phi)
        sdd = -num / den
        F = weights @ sdd - target
        resid = float(np.abs(F).max())
        if resid <= tol * scale:
            break
        # d sdd / d c_k = -(dnum_k den - num dden_k) / den^2
        dnum = l * basis[:, 2] + cdamp * basis[:, 1] + g * np.cos(th) * basis[:, 0]
        dden = -np.sin(th - phi) * basis[:, 0]
        dsdd = -(dnum * den - num * dden) / den**2  # (2, n)
        Jm = weights @ dsdd.T
        step = np.linalg.lstsq(Jm, -F, rcond=None)[0]
        # damp the step so that the swing stays well inside (-pi/2, pi/2)
        while np.abs(c + step).sum() > 1.4 and np.abs(step).max() > 1e-12:
            step *= 0.5
        c = c + step
    return FlatMove(
        pendulum=pendulum,
        distance=float(distance),
        duration=T,
        coefficients=c,
        residual=resid,
        iterations=it,
    )
