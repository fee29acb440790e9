"""Rest-to-rest reference profiles ``s(t)`` along the TCP line, with three derivatives.

Each profile moves a distance ``p`` (m) in a time ``T`` (s), starts and ends at rest
(``s' = s'' = 0``), and holds still outside ``[0, T]``. Profiles are frozen dataclasses that
validate themselves; :meth:`evaluate` is vectorised over time.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = [
    "Cycloidal",
    "ProfileKind",
    "ProfileSamples",
    "Quintic",
    "make_profile",
    "quintic_coefficients",
]

FloatArray = NDArray[np.float64]
ProfileKind = Literal["quintic", "cycloidal"]


@dataclass(frozen=True, eq=False)
class ProfileSamples:
    """A profile sampled at times ``t``.

    Attributes
    ----------
    t : ndarray, shape (N,)
        Times, s.
    s, sd, sdd, sddd : ndarray, shape (N,)
        Position (m), speed (m/s), acceleration (m/s^2) and jerk (m/s^3) along the line.
    """

    t: FloatArray
    s: FloatArray
    sd: FloatArray
    sdd: FloatArray
    sddd: FloatArray


def _check(distance: float, duration: float) -> None:
    if not np.isfinite(distance):
        raise ValueError(f"distance must be finite, got {distance}")
    if not (np.isfinite(duration) and duration > 0):
        raise ValueError(f"duration must be a finite number of seconds > 0, got {duration}")


def quintic_coefficients(distance: float, duration: float) -> FloatArray:
    """Coefficients ``a0..a5`` of Eq. (25), rest to rest: ``s(0) = 0``, ``s(T) = p``.

    ``s'`` and ``s''`` vanish at both ends.

    Parameters
    ----------
    distance : float
        Displacement ``p``, m.
    duration : float
        Duration ``T``, s.

    Returns
    -------
    ndarray, shape (6,)
        ``a_k`` in m/s^k.
    """
    _check(distance, duration)
    p, T = float(distance), float(duration)
    return np.array([0.0, 0.0, 0.0, 10 * p / T**3, -15 * p / T**4, 6 * p / T**5])


@dataclass(frozen=True)
class _Profile:
    """A rest-to-rest profile of displacement ``distance`` (m) in ``duration`` (s)."""

    distance: float
    duration: float

    def __post_init__(self) -> None:
        _check(self.distance, self.duration)

    def _unit(self, tau: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
        raise NotImplementedError

    def _unit_acceleration(self, tau: FloatArray) -> FloatArray:
        raise NotImplementedError

    def acceleration(self, t: ArrayLike) -> FloatArray:
        """``evaluate(t).sdd`` (m/s^2, shape (N,)), the same values, without the other samples."""
        ta = np.atleast_1d(np.asarray(t, dtype=float))
        T, p = self.duration, self.distance
        udd = self._unit_acceleration(np.clip(ta / T, 0.0, 1.0))
        return np.where((ta > 0) & (ta < T), p / T**2 * udd, 0.0)

    def evaluate(self, t: ArrayLike) -> ProfileSamples:
        """Sample the profile at times ``t`` (s), shape (N,); constant outside ``[0, T]``."""
        ta = np.atleast_1d(np.asarray(t, dtype=float))
        T, p = self.duration, self.distance
        tau = np.clip(ta / T, 0.0, 1.0)
        u, ud, udd, uddd = self._unit(tau)
        inside = (ta > 0) & (ta < T)
        return ProfileSamples(
            t=ta,
            s=p * u,
            sd=np.where(inside, p / T * ud, 0.0),
            sdd=np.where(inside, p / T**2 * udd, 0.0),
            sddd=np.where(inside, p / T**3 * uddd, 0.0),
        )

    @property
    def peak_acceleration(self) -> float:
        """Largest ``|s''|`` over the move, m/s^2."""
        tau = np.linspace(0.0, 1.0, 2001)
        return float(np.abs(self._unit(tau)[2]).max() * abs(self.distance) / self.duration**2)


@dataclass(frozen=True)
class Quintic(_Profile):
    """The quintic of Eq. (25): ``s = p (10 tau^3 - 15 tau^4 + 6 tau^5)``, ``tau = t / T``.

    Parameters
    ----------
    distance : float
        Displacement ``p``, m.
    duration : float
        Duration ``T``, s.
    """

    def _unit(self, tau: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
        u = tau**3 * (10 - 15 * tau + 6 * tau**2)
        ud = 30 * tau**2 * (1 - tau) ** 2
        uddd = 60 * (1 - 6 * tau + 6 * tau**2)
        return u, ud, self._unit_acceleration(tau), uddd

    def _unit_acceleration(self, tau: FloatArray) -> FloatArray:
        return np.asarray(60 * tau * (1 - tau) * (1 - 2 * tau))


@dataclass(frozen=True)
class Cycloidal(_Profile):
    """The cycloidal profile ``s = p (tau - sin(2 pi tau) / (2 pi))``, ``tau = t/T``.

    Parameters
    ----------
    distance : float
        Displacement ``p``, m.
    duration : float
        Duration ``T``, s.
    """

    def _unit(self, tau: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
        w = 2 * np.pi
        u = tau - np.sin(w * tau) / w
        ud = 1 - np.cos(w * tau)
        uddd = w * w * np.cos(w * tau)
        return u, ud, self._unit_acceleration(tau), uddd

    def _unit_acceleration(self, tau: FloatArray) -> FloatArray:
        w = 2 * np.pi
        return np.asarray(w * np.sin(w * tau))


def make_profile(kind: ProfileKind, distance: float, duration: float) -> Quintic | Cycloidal:
    """Build a profile by name: ``"quintic"`` (Eq. 25) or ``"cycloidal"``."""
    if kind == "quintic":
        return Quintic(distance, duration)
    if kind == "cycloidal":
        return Cycloidal(distance, duration)
    raise ValueError(f"unknown profile {kind!r}; expected 'quintic' or 'cycloidal'")
