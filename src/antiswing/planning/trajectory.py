"""One world-frame trajectory type that every planning method produces.

A :class:`WorldTrajectory` is the planned motion of the crane tip (TCP) in the world frame,
sampled at times ``t``: position, velocity and acceleration, and where the method knows them the
payload's position and the cable length with its rate and acceleration (hoisting). Inverse
kinematics (:func:`joint_references`), the checks and the exports read this type only; the line
methods produce it through :meth:`WorldTrajectory.along_line` (their special case).

The world frame is the crane's base frame with the base at rest (z up). Where the base moves (a
vessel), the motion of the base enters here, in :func:`joint_references`, and nowhere else:
world to base frame before IK.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from antiswing.models.kinematics import Crane, JointTrajectory, joint_trajectory

__all__ = ["WorldTrajectory", "joint_references"]

FloatArray = NDArray[np.float64]


def _rows(x: ArrayLike | None, n: int, width: int, name: str) -> FloatArray | None:
    if x is None:
        return None
    a = np.asarray(x, dtype=float)
    want = (n,) if width == 0 else (n, width)
    if a.shape != want:
        raise ValueError(f"{name} must have shape {want}, got {a.shape}")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{name} holds a non-finite value")
    return a


@dataclass(frozen=True, eq=False)
class WorldTrajectory:
    """A planned TCP motion in the world frame (SI units), ``N`` samples.

    Attributes
    ----------
    t : ndarray, shape (N,)
        Sample times, s, increasing.
    r, v, a : ndarray, shape (N, 3)
        TCP position (m), velocity (m/s) and acceleration (m/s^2), world frame.
    payload : ndarray, shape (N, 3), or None
        Payload position, m, world frame, where the method designs or models it.
    cable_length, cable_rate, cable_accel : ndarray, shape (N,), or None
        Cable length ``l`` (m) and its derivatives ``l'`` (m/s), ``l''`` (m/s^2); None for a
        method that does not model the cable (then the scenario's fixed cable applies).
    """

    t: FloatArray
    r: FloatArray
    v: FloatArray
    a: FloatArray
    payload: FloatArray | None = None
    cable_length: FloatArray | None = None
    cable_rate: FloatArray | None = None
    cable_accel: FloatArray | None = None

    def __post_init__(self) -> None:
        t = np.asarray(self.t, dtype=float).reshape(-1)
        if t.size < 1 or not np.all(np.isfinite(t)) or np.any(np.diff(t) <= 0):
            raise ValueError("t must be a non-empty array of finite, increasing times")
        n = t.size
        object.__setattr__(self, "t", t)
        for name in ("r", "v", "a"):
            object.__setattr__(self, name, _rows(getattr(self, name), n, 3, name))
        object.__setattr__(self, "payload", _rows(self.payload, n, 3, "payload"))
        for name in ("cable_length", "cable_rate", "cable_accel"):
            object.__setattr__(self, name, _rows(getattr(self, name), n, 0, name))

    @property
    def n_samples(self) -> int:
        """Number of samples ``N``."""
        return int(self.t.size)

    @classmethod
    def along_line(
        cls,
        t: ArrayLike,
        r_start: ArrayLike,
        direction: ArrayLike,
        s: ArrayLike,
        sd: ArrayLike,
        sdd: ArrayLike,
    ) -> WorldTrajectory:
        """The straight line ``r = r_start + s u`` (the line methods' special case).

        Parameters
        ----------
        t : array_like, shape (N,)
            Times, s.
        r_start : array_like, shape (3,)
            TCP at ``s = 0``, m, world frame.
        direction : array_like, shape (3,)
            Unit direction ``u`` of the line, world frame.
        s, sd, sdd : array_like, shape (N,)
            Position (m), speed (m/s), acceleration (m/s^2) along the line.
        """
        u = np.asarray(direction, dtype=float).reshape(3)
        r0 = np.asarray(r_start, dtype=float).reshape(3)
        s_, sd_, sdd_ = (np.asarray(x, dtype=float).reshape(-1, 1) for x in (s, sd, sdd))
        return cls(t=np.asarray(t, dtype=float), r=r0 + s_ * u, v=sd_ * u, a=sdd_ * u)


def joint_references(crane: Crane, traj: WorldTrajectory, q_start: ArrayLike) -> JointTrajectory:
    """Joint references ``q, q', q''`` (Eqs. 26-27) that realise a world-frame TCP trajectory.

    Parameters
    ----------
    crane : Crane
        A 3-joint knuckle-boom crane.
    traj : WorldTrajectory
        The TCP motion, world frame (the base frame with the base at rest).
    q_start : array_like, shape (3,)
        Configuration at ``traj.r[0]``, rad; selects the IK branch.

    Returns
    -------
    JointTrajectory

    Raises
    ------
    UnreachableError, SingularPoseError
        As :func:`antiswing.models.kinematics.joint_trajectory`.
    """
    return joint_trajectory(crane, traj.t, traj.r, traj.v, traj.a, q_start)
