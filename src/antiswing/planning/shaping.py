"""Input shaping: ZV and ZVD shapers convolved with a reference profile.

A shaper is a train of impulses ``A_i`` at times ``t_i`` with ``sum A_i = 1``; convolving the
reference acceleration with it cancels the residual vibration of a linear oscillator of
frequency ``w`` and damping ratio ``zeta`` (Singer & Seering, 1990). With
``K = exp(-zeta pi / sqrt(1 - zeta^2))`` and the damped half period ``Td / 2``:

* ZV: ``A = (1, K) / (1 + K)`` at ``t = (0, Td/2)``;
* ZVD: ``A = (1, 2K, K^2) / (1 + K)^2`` at ``t = (0, Td/2, Td)``.

The shaped move lasts the reference's duration plus the shaper's (``Td/2`` or ``Td``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from antiswing.planning.profiles import Cycloidal, ProfileSamples, Quintic

__all__ = ["ShapedProfile", "Shaper", "ShaperKind", "make_shaper"]

FloatArray = NDArray[np.float64]
ShaperKind = Literal["zv", "zvd"]


@dataclass(frozen=True, eq=False)
class Shaper:
    """An impulse train.

    Attributes
    ----------
    amplitudes : ndarray, shape (m,)
        Impulse amplitudes, dimensionless, summing to 1.
    times : ndarray, shape (m,)
        Impulse times, s, starting at 0.
    """

    amplitudes: FloatArray
    times: FloatArray

    def __post_init__(self) -> None:
        a = np.asarray(self.amplitudes, dtype=float)
        t = np.asarray(self.times, dtype=float)
        if a.shape != t.shape or a.ndim != 1 or a.size == 0:
            raise ValueError("amplitudes and times must be 1-D arrays of the same length")
        if abs(a.sum() - 1.0) > 1e-12 or np.any(t < 0):
            raise ValueError("amplitudes must sum to 1 and times must be >= 0")

    @property
    def duration(self) -> float:
        """Time added to the reference by the shaper, s."""
        return float(self.times.max())


def make_shaper(kind: ShaperKind, omega: float, damping_ratio: float = 0.0) -> Shaper:
    """ZV or ZVD shaper for natural frequency ``omega`` (rad/s) and damping ratio ``zeta``.

    Parameters
    ----------
    kind : {"zv", "zvd"}
    omega : float
        Undamped natural frequency of the mode to cancel, rad/s (> 0).
    damping_ratio : float
        Its damping ratio, in [0, 1).
    """
    if not (math.isfinite(omega) and omega > 0):
        raise ValueError(f"shaper frequency must be > 0 rad/s, got {omega}")
    if not (0 <= damping_ratio < 1):
        raise ValueError(f"shaper damping ratio must be in [0, 1), got {damping_ratio}")
    root = math.sqrt(1 - damping_ratio**2)
    K = math.exp(-damping_ratio * math.pi / root)
    half = math.pi / (omega * root)
    if kind == "zv":
        return Shaper(np.array([1.0, K]) / (1 + K), np.array([0.0, half]))
    if kind == "zvd":
        return Shaper(np.array([1.0, 2 * K, K * K]) / (1 + K) ** 2, np.array([0.0, half, 2 * half]))
    raise ValueError(f"unknown shaper {kind!r}; expected 'zv' or 'zvd'")


@dataclass(frozen=True, eq=False)
class ShapedProfile:
    """A reference profile convolved with a shaper: ``s(t) = sum_i A_i s_ref(t - t_i)``.

    Parameters
    ----------
    reference : Quintic or Cycloidal
    shaper : Shaper
    """

    reference: Quintic | Cycloidal
    shaper: Shaper

    @property
    def duration(self) -> float:
        """Total duration, reference plus shaper, s."""
        return self.reference.duration + self.shaper.duration

    @property
    def distance(self) -> float:
        """Displacement, m."""
        return self.reference.distance

    def evaluate(self, t: ArrayLike) -> ProfileSamples:
        """Sample the shaped profile at times ``t`` (s), shape (N,)."""
        ta = np.atleast_1d(np.asarray(t, dtype=float))
        acc = np.zeros((4, ta.size))
        for A, ti in zip(self.shaper.amplitudes, self.shaper.times, strict=True):
            p = self.reference.evaluate(ta - ti)
            acc += A * np.stack([p.s, p.sd, p.sdd, p.sddd])
        return ProfileSamples(t=ta, s=acc[0], sd=acc[1], sdd=acc[2], sddd=acc[3])
