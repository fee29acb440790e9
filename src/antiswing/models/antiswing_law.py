"""The paper's antiswing signal, Eqs. (18)-(20), exactly as written.

Linear filter (Eq. 18) and antiswing acceleration (Eq. 19)::

    sigma  = th' + alpha th
    s_a''  = (-g sin th + alpha l th' + beta sigma) / cos th

combined with a smooth reference (Eq. 20) as ``s'' = s_ref'' + gamma s_a''``.

With ``gamma = 1`` and the pendulum of Eq. (17) this gives ``sigma' = -(beta / l) sigma``, the
paper's ``sigma = C exp(-beta t / l)``. With the paper's ``gamma = 0.3`` that identity does not
hold (see ``docs/methods.md``); the code implements the equations as printed, not the claim.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from antiswing.compiled import kernel

__all__ = ["AntiswingGains", "antiswing_acceleration", "filter_sigma", "sdd_a"]


@dataclass(frozen=True)
class AntiswingGains:
    """Gains of Eqs. (18)-(20); defaults are the paper's ``alpha = beta = 20``, ``gamma = 0.3``.

    Parameters
    ----------
    alpha : float
        Filter gain of Eq. (18), 1/s.
    beta : float
        Gain of Eq. (19), m/s (it multiplies ``sigma`` in rad/s to give m/s^2).
    gamma : float
        Weight of the antiswing term in Eq. (20), dimensionless.
    """

    alpha: float = 20.0
    beta: float = 20.0
    gamma: float = 0.3

    def __post_init__(self) -> None:
        for key in ("alpha", "beta", "gamma"):
            val = getattr(self, key)
            if not (isinstance(val, int | float) and math.isfinite(val)):
                raise ValueError(f"antiswing {key} must be a finite number, got {val!r}")


@kernel
def sdd_a(
    th: float,
    sth: float,
    cth: float,
    thd: float,
    length: float,
    g: float,
    alpha: float,
    beta: float,
) -> float:
    """Eq. (19) with ``sth = sin th`` and ``cth = cos th`` given (compiled, scalar)."""
    sigma = thd + alpha * th
    return (-g * sth + alpha * length * thd + beta * sigma) / cth


def filter_sigma(theta: ArrayLike, thetad: ArrayLike, alpha: float) -> NDArray[np.float64]:
    """Eq. (18): ``sigma = th' + alpha th``, rad/s, for ``theta`` (rad) and ``thetad`` (rad/s)."""
    sigma: NDArray[np.float64] = np.asarray(thetad, dtype=float) + alpha * np.asarray(
        theta, dtype=float
    )
    return sigma


def antiswing_acceleration(
    theta: ArrayLike,
    thetad: ArrayLike,
    cable_length: float,
    gains: AntiswingGains,
    g: float = 9.81,
) -> NDArray[np.float64]:
    """Eq. (19): the antiswing acceleration ``s_a''``, m/s^2.

    Parameters
    ----------
    theta, thetad : array_like, shape (N,)
        Swing angle (rad) and rate (rad/s), the paper's sign convention (Eq. 17).
    cable_length : float
        Pendulum length ``l``, m.
    gains : AntiswingGains
    g : float
        Gravity, m/s^2.
    """
    th = np.asarray(theta, dtype=float)
    thd = np.asarray(thetad, dtype=float)
    sigma = filter_sigma(th, thd, gains.alpha)
    return np.asarray(
        (-g * np.sin(th) + gains.alpha * cable_length * thd + gains.beta * sigma) / np.cos(th)
    )
