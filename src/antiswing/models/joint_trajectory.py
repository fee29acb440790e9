"""Joint references along a Cartesian TCP path (the paper's Eqs. 26-27) and their compiled
kernels: IK along the path, ``J q' = v``, ``J q'' = a - J' q'``, along any path or, in one
compiled pass, along a straight line (with the refinement around each joint's peaks).

Symbols and units as :mod:`antiswing.models.kinematics`.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from antiswing.compiled import kernel
from antiswing.errors import LimitViolationError, SingularPoseError, fixed_apart
from antiswing.models.inverse_kinematics import (
    ELBOW,
    REACH,
    IkArgs,
    ik_path,
    ik_rows,
    knuckle_geometry,
    raise_unreachable,
    singular_threshold,
    unwrap_rows,
    wrap1,
)
from antiswing.models.kinematics import Crane, as_samples, joint_rates

__all__ = [
    "JointExtremes",
    "JointTrajectory",
    "Passes",
    "RefinedLine",
    "join_passes",
    "joint_trajectory",
    "line_joint_trajectory",
    "passes",
    "peak_windows",
    "refined_line_joint_trajectory",
]

FloatArray = NDArray[np.float64]


def _columns(a: FloatArray) -> FloatArray:
    """The columns of ``a`` (N, n) as the contiguous rows of an (n, N) copy: numpy reduces
    along them several times faster than down the columns of ``a`` (``axis=0``), to the same
    values (maxima, minima and their first indices are exact)."""
    return np.ascontiguousarray(a.T)


class JointExtremes(NamedTuple):
    """Each joint's extremes over a :class:`JointTrajectory`, shape (n,) each: smallest and
    largest angle (rad), largest ``|q'|`` (rad/s) and ``|q''|`` (rad/s^2)."""

    q_min: FloatArray
    q_max: FloatArray
    qd_peak: FloatArray
    qdd_peak: FloatArray


@dataclass(frozen=True, eq=False)
class JointTrajectory:
    """Joint references along a Cartesian TCP path.

    Attributes
    ----------
    t : ndarray, shape (N,)
        Sample times, s.
    q, qd, qdd : ndarray, shape (N, n)
        Joint angles (rad), speeds (rad/s, Eq. 26) and accelerations (rad/s^2, Eq. 27).
    r, v, a : ndarray, shape (N, 3)
        The TCP path they realise: position (m), velocity (m/s), acceleration (m/s^2).
    det_J : ndarray, shape (N,)
        Jacobian determinant along the path, m^3.
    joint_names : tuple of str
    """

    t: FloatArray
    q: FloatArray
    qd: FloatArray
    qdd: FloatArray
    r: FloatArray
    v: FloatArray
    a: FloatArray
    det_J: FloatArray
    joint_names: tuple[str, ...]

    @functools.cached_property
    def extremes(self) -> JointExtremes:
        """Each joint's extremes over the samples (computed once; the limit check and the
        metrics read them)."""
        q = _columns(self.q)
        return JointExtremes(
            q_min=q.min(axis=1),
            q_max=q.max(axis=1),
            qd_peak=np.abs(_columns(self.qd)).max(axis=1),
            qdd_peak=np.abs(_columns(self.qdd)).max(axis=1),
        )

    def limit_violations(self, crane: Crane) -> list[str]:
        """Describe every joint limit of ``crane`` this trajectory breaks (empty if none)."""
        ext = self.extremes
        lo, hi = ext.q_min, ext.q_max
        peaks = ext.qd_peak, ext.qdd_peak
        out: list[str] = []
        for i, name in enumerate(self.joint_names):
            if lo[i] < crane.q_min[i] or hi[i] > crane.q_max[i]:
                a, b, c, d = fixed_apart(
                    *(float(np.degrees(x)) for x in (lo[i], hi[i], crane.q_min[i], crane.q_max[i]))
                )
                out.append(
                    f"joint {name} moves over [{a}, {b}] deg, outside its range [{c}, {d}] deg"
                )
            for peak, lim, what, unit in (
                (peaks[0][i], crane.qd_max, "speed", "deg/s"),
                (peaks[1][i], crane.qdd_max, "acceleration", "deg/s^2"),
            ):
                if peak > lim[i]:
                    got, top = fixed_apart(float(np.degrees(peak)), float(np.degrees(lim[i])))
                    out.append(
                        f"joint {name} reaches {what} {got} {unit}, above its limit {top} {unit}"
                    )
        return out

    def check_limits(self, crane: Crane, violations: list[str] | None = None) -> None:
        """Raise :class:`LimitViolationError` naming the first broken joint limit
        (``violations``: this trajectory's :meth:`limit_violations`, where known already)."""
        bad = self.limit_violations(crane) if violations is None else violations
        if bad:
            more = f" (and {len(bad) - 1} more)" if len(bad) > 1 else ""
            raise LimitViolationError(bad[0] + more)


@kernel
def _arg_extreme(a: FloatArray, i: int, mode: int) -> int:
    """Row of the extreme of column ``i`` of ``a`` (N, n): ``np.argmax`` (``mode`` 0),
    ``np.argmin`` (1) or ``np.argmax`` of ``|a|`` (2): the first extreme, or the first NaN."""
    best = 0
    bv = abs(a[0, i]) if mode == 2 else a[0, i]
    if bv != bv:
        return 0
    for k in range(1, a.shape[0]):
        x = abs(a[k, i]) if mode == 2 else a[k, i]
        if x != x:
            return k
        if (x < bv) if mode == 1 else (x > bv):
            best, bv = k, x
    return best


@kernel(aot=True)
def peak_windows(
    t: FloatArray,
    q: FloatArray,
    qd: FloatArray,
    qdd: FloatArray,
    grid_t: FloatArray,
    stride: int,
    half: float,
) -> NDArray[np.int64]:
    """The grid samples that refine a coarse joint-limit check (compiled; see
    :func:`antiswing.planning.planner._checked_joints`).

    Around each joint's peaks over the samples ``t`` (N,), ``q, qd, qdd`` (N, n) (the first
    largest and smallest angle, largest ``|q'|`` and ``|q''|``, or the first NaN), every time
    of ``grid_t`` (M,) (a uniform grid of step ``dt``, increasing) within ``half`` (s, about
    ``stride dt``) of the peak, found among the ``2 stride + 4`` grid samples from just
    before ``t_peak - half``; less the coarse pass's samples, every ``stride``-th and the last.
    Returns their indices into ``grid_t``, increasing.
    """
    n = grid_t.shape[0]
    if n == 0 or t.shape[0] == 0:
        return np.empty(0, dtype=np.int64)
    take = np.zeros(n, dtype=np.bool_)
    for i in range(q.shape[1]):
        for a, mode in ((q, 0), (q, 1), (qd, 2), (qdd, 2)):
            tp = t[_arg_extreme(a, i, mode)]
            lo = np.searchsorted(grid_t, tp - half) - 1
            for w in range(2 * stride + 4):
                k = min(max(lo + w, 0), n - 1)
                if abs(grid_t[k] - tp) < half:
                    take[k] = True
    for k in range(0, n, stride):
        take[k] = False
    take[n - 1] = False
    return np.flatnonzero(take)


def joint_trajectory(
    crane: Crane,
    t: ArrayLike,
    r: ArrayLike,
    v: ArrayLike,
    a: ArrayLike,
    q_start: ArrayLike,
) -> JointTrajectory:
    """Joint references for a Cartesian TCP path: IK, Eq. (26) and Eq. (27), vectorised.

    Parameters
    ----------
    crane : Crane
        A 3-joint knuckle-boom crane.
    t : array_like, shape (N,)
        Sample times, s.
    r, v, a : array_like, shape (N, 3)
        TCP position (m), velocity (m/s) and acceleration (m/s^2) in the base frame.
    q_start : array_like, shape (3,)
        Configuration at ``r[0]``, rad; selects the IK branch.

    Returns
    -------
    JointTrajectory

    Raises
    ------
    UnreachableError
        If the path leaves the workspace.
    SingularPoseError
        If ``|det J|`` falls below :func:`singular_threshold` anywhere on the path.
    """
    ta = np.asarray(t, dtype=float).reshape(-1)
    ra, _ = as_samples(r, 3, "r")
    va, _ = as_samples(v, 3, "v")
    aa, _ = as_samples(a, 3, "a")
    if not (ra.shape == va.shape == aa.shape == (ta.size, 3)):
        raise ValueError("t, r, v, a must describe the same number of samples")
    q = ik_path(crane, ra, q_start)
    qd, qdd, det = joint_rates(
        np.ascontiguousarray(crane.Slist), np.ascontiguousarray(crane.M), q, va, aa
    )
    _raise_singular(crane, ta, ra, det)
    return JointTrajectory(
        t=ta, q=q, qd=qd, qdd=qdd, r=ra, v=va, a=aa, det_J=det, joint_names=crane.joint_names
    )


def _raise_singular(crane: Crane, t: FloatArray, r: FloatArray, det: FloatArray) -> None:
    tol = singular_threshold(crane)
    if (np.abs(det) < tol).any():
        i = int(np.argmin(np.abs(det)))
        raise SingularPoseError(
            f"the path passes near a singular pose at t = {t[i]:.3f} s, "
            f"r = ({r[i, 0]:.3f}, {r[i, 1]:.3f}, {r[i, 2]:.3f}) m: |det J| = "
            f"{abs(det[i]):.3g} m^3 < {tol:.3g} m^3"
        )


@kernel(aot=True)
def _line_rates(
    geo: IkArgs,
    Slist: FloatArray,
    M: FloatArray,
    r0: FloatArray,
    u: FloatArray,
    s: FloatArray,
    sd: FloatArray,
    sdd: FloatArray,
    qs: FloatArray,
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray, FloatArray, FloatArray, FloatArray,
           FloatArray, float]:  # fmt: skip
    """The line ``r = r0 + s u`` and :func:`joint_trajectory` along it in one compiled pass:
    per sample the operations of ``r0 + s u`` (and ``s' u``, ``s'' u``), the branch that
    :func:`ik_path` picks at the first sample, :func:`ik_rows` on it, :func:`unwrap_rows`, the
    shift of :func:`ik_path` and :func:`joint_rates`. Returns ``r, v, a, q, qd, qdd, det J,
    outside`` and how far outside the workspace of every branch the first sample is (m).
    ``geo`` holds the arguments of :func:`ik_rows` before ``r``."""
    N = s.shape[0]
    n = qs.shape[0]
    r = np.empty((N, 3))
    v = np.empty((N, 3))
    acc = np.empty((N, 3))
    for k in range(N):
        for j in range(3):
            r[k, j] = r0[j] + s[k] * u[j]
            v[k, j] = sd[k] * u[j]
            acc[k, j] = sdd[k] * u[j]
    nbr = REACH.shape[0]
    first = np.empty((nbr, 3))
    for i in range(nbr):
        first[i] = r[0]
    q0, o0 = ik_rows(*geo, first, REACH, ELBOW)
    best, best_d, o_min = 0, math.inf, math.inf
    for i in range(nbr):
        o_min = o0[i] if (o0[i] <= o_min or o0[i] != o0[i]) else o_min
        if o0[i] <= 1e-12:
            d2 = 0.0
            for j in range(n):
                w = wrap1(q0[i, j] - qs[j])
                d2 += w * w
            d = math.sqrt(d2)
            if d < best_d or (d != d and best_d == best_d):  # np.argmin: the first NaN or min
                best, best_d = i, d
    none = np.empty((0, n))
    if o_min > 1e-12:  # the caller raises: the first sample is out of reach
        return r, v, acc, none, none, none, np.empty(0), np.empty(0), o_min
    q, outside = ik_rows(*geo, r, np.full(N, REACH[best]), np.full(N, ELBOW[best]))
    for k in range(N):
        if outside[k] > 1e-12:  # the caller raises (no joint rates of an unreachable path)
            return r, v, acc, q, none, none, np.empty(0), outside, o_min
    unwrap_rows(q)
    shift = np.empty(n)
    for i in range(n):  # _nearest(q[0], qs) - q[0]
        shift[i] = (qs[i] + wrap1(q[0, i] - qs[i])) - q[0, i]
    for k in range(N):
        for i in range(n):
            q[k, i] = q[k, i] + shift[i]
    qd, qdd, det = joint_rates(Slist, M, q, v, acc)
    return r, v, acc, q, qd, qdd, det, outside, o_min


def line_joint_trajectory(
    crane: Crane,
    t: FloatArray,
    r0: FloatArray,
    u: FloatArray,
    s: FloatArray,
    sd: FloatArray,
    sdd: FloatArray,
    q_start: FloatArray,
) -> JointTrajectory:
    """:func:`joint_trajectory` of the straight line ``r = r0 + s u``, ``v = s' u``,
    ``a = s'' u`` (the same values, to the bit), in one compiled pass.

    Parameters
    ----------
    crane : Crane
        A 3-joint knuckle-boom crane.
    t : ndarray, shape (N,)
        Sample times, s, increasing.
    r0, u : ndarray, shape (3,)
        Start of the line (m) and its unit direction, base frame.
    s, sd, sdd : ndarray, shape (N,)
        Position (m), speed (m/s) and acceleration (m/s^2) along the line.
    q_start : ndarray, shape (3,)
        Configuration at the first sample, rad; selects the IK branch.

    Raises
    ------
    ValueError
        A sample is not finite or the times do not increase.
    UnreachableError, SingularPoseError
        As :func:`joint_trajectory`.
    """
    ta, sa, sda, sdda = _line_columns(t, s, sd, sdd)
    g = knuckle_geometry(crane)
    r0a, ua, qs = _line_start(r0, u, q_start)
    r, v, a, q, qd, qdd, det, outside, o_first = _line_rates(
        g.ik_args, g.Slist, g.M, r0a, ua, sa, sda, sdda, qs
    )
    if o_first > 1e-12:
        raise_unreachable(crane, r[:1], np.array([o_first]))
    if det.size != ta.size:  # the kernel stopped at a sample out of reach
        raise_unreachable(crane, r, outside)
    _raise_singular(crane, ta, r, det)
    return JointTrajectory(
        t=ta, q=q, qd=qd, qdd=qdd, r=r, v=v, a=a, det_J=det, joint_names=crane.joint_names
    )


#: A joint trajectory's arrays ``t, q, qd, qdd, r, v, a, det_J`` (the compiled kernels' form).
Passes = tuple[
    FloatArray, FloatArray, FloatArray, FloatArray, FloatArray, FloatArray, FloatArray, FloatArray
]


@kernel(aot=True)
def join_passes(first: Passes, second: Passes) -> Passes:
    """The samples of two passes along one path, ``first`` then ``second`` (each ``t, q, qd,
    qdd, r, v, a, det_J``), in one trajectory (compiled): each sample of ``second`` is a stretch
    of the path that ``first`` has too, so its angles are moved by whole turns onto the branch
    of ``first``'s sample at the next time (``np.rint`` of the difference over 2 pi)."""
    m, f = first[0].shape[0], second[0].shape[0]
    n = first[1].shape[1]
    t = np.empty(m + f)
    t[:m] = first[0]
    t[m:] = second[0]
    det = np.empty(m + f)
    det[:m] = first[7]
    det[m:] = second[7]
    q = np.empty((m + f, n))
    qd = np.empty((m + f, n))
    qdd = np.empty((m + f, n))
    q[:m] = first[1]
    qd[:m] = first[2]
    qd[m:] = second[2]
    qdd[:m] = first[3]
    qdd[m:] = second[3]
    q1, q2 = first[1], second[1]
    for k in range(f):
        near = min(np.searchsorted(first[0], second[0][k]), m - 1)
        for i in range(n):
            q[m + k, i] = q2[k, i] + 2 * np.pi * np.rint((q1[near, i] - q2[k, i]) / (2 * np.pi))
    r = np.empty((m + f, 3))
    v = np.empty((m + f, 3))
    a = np.empty((m + f, 3))
    r[:m] = first[4]
    r[m:] = second[4]
    v[:m] = first[5]
    v[m:] = second[5]
    a[:m] = first[6]
    a[m:] = second[6]
    return t, q, qd, qdd, r, v, a, det


@kernel
def _all_regular(det: FloatArray, tol: float) -> bool:
    """No ``|det J| < tol`` (a NaN is not below it, as ``(np.abs(det) < tol).any()``)."""
    for k in range(det.shape[0]):  # noqa: SIM110 (numba compiles no generator for all())
        if abs(det[k]) < tol:
            return False
    return True


@kernel(aot=True)
def _refined_line_rates(
    geo: IkArgs,
    Slist: FloatArray,
    M: FloatArray,
    r0: FloatArray,
    u: FloatArray,
    qs: FloatArray,
    path: tuple[FloatArray, FloatArray, FloatArray, FloatArray],
    grid: tuple[FloatArray, FloatArray, FloatArray, FloatArray],
    stride: int,
    half: float,
    singular_tol: float,
) -> tuple[int, Passes, FloatArray, float]:
    """:func:`_line_rates` along ``path`` (``t, s, sd, sdd``), then along the samples of
    ``grid`` (the same columns) that :func:`peak_windows` picks around its peaks, joined by
    :func:`join_passes` (compiled). Returns a status, the trajectory and the ``outside`` and
    first-sample distance of the pass it concerns: 0 done (both passes joined), 1 the path
    leaves the workspace, 2 it passes a singular pose (``|det J| < singular_tol``), 4 and 5 as
    1 and 2 for the grid samples (the trajectory and ``outside`` of the pass concerned). Both
    ``path`` and ``grid`` are finite at increasing times (:func:`_line_columns`)."""
    t1, s1, sd1, sdd1 = path
    r, v, a, q, qd, qdd, det, outside, o_min = _line_rates(geo, Slist, M, r0, u, s1, sd1, sdd1, qs)
    first = (t1, q, qd, qdd, r, v, a, det)
    if det.shape[0] != t1.shape[0]:
        return 1, first, outside, o_min
    if not _all_regular(det, singular_tol):
        return 2, first, outside, o_min
    fine = peak_windows(t1, q, qd, qdd, grid[0], stride, half)
    if fine.shape[0] == 0:
        return 0, first, outside, o_min
    t2 = grid[0][fine]
    s2, sd2, sdd2 = grid[1][fine], grid[2][fine], grid[3][fine]
    near = min(np.searchsorted(t1, t2[0]), t1.shape[0] - 1)
    r, v, a, q, qd, qdd, det, outside, o_min = _line_rates(
        geo, Slist, M, r0, u, s2, sd2, sdd2, q[near].copy()
    )
    second = (t2, q, qd, qdd, r, v, a, det)
    if det.shape[0] != t2.shape[0]:
        return 4, second, outside, o_min
    if not _all_regular(det, singular_tol):
        return 5, second, outside, o_min
    return 0, join_passes(first, second), outside, o_min


def passes(jt: JointTrajectory) -> Passes:
    """The arrays of ``jt`` in the kernels' order (:data:`Passes`)."""
    return (jt.t, jt.q, jt.qd, jt.qdd, jt.r, jt.v, jt.a, jt.det_J)


class RefinedLine(NamedTuple):
    """Joint references along a line at its samples, and with the grid samples around their
    peaks (:func:`refined_line_joint_trajectory`).

    Attributes
    ----------
    first : JointTrajectory
        At the line's samples.
    both : JointTrajectory
        At the line's samples, then at the grid samples around each joint's peaks (``first``
        itself where there are none).
    """

    first: JointTrajectory
    both: JointTrajectory


def refined_line_joint_trajectory(
    crane: Crane,
    path: tuple[FloatArray, FloatArray, FloatArray, FloatArray],
    r0: FloatArray,
    u: FloatArray,
    q_start: FloatArray,
    grid: tuple[FloatArray, FloatArray, FloatArray, FloatArray],
    stride: int,
    half: float,
) -> RefinedLine:
    """:func:`line_joint_trajectory` along the line's samples ``path = (t, s, sd, sdd)``, then
    along the samples of ``grid`` (the same columns on a uniform grid) within ``half`` (s) of
    each joint's peaks there (:func:`peak_windows`, ``stride`` grid steps per coarse step),
    each from the first pass's branch, in one compiled pass; the same values, and the same
    errors in the same order, as the two calls of :func:`line_joint_trajectory` and
    :func:`join_passes` (``tests/models/test_joint_trajectory.py``).

    Parameters
    ----------
    crane : Crane
    path : tuple of 4 ndarray, each shape (N,)
        The line's samples: times ``t`` (s, increasing), position along the line ``s`` (m),
        its speed ``sd`` (m/s) and acceleration ``sdd`` (m/s^2).
    r0 : ndarray, shape (3,)
        The line's start, m (base frame).
    u : ndarray, shape (3,)
        The line's unit direction.
    q_start : ndarray, shape (n,)
        The joint angles at the start, rad (they choose the IK branch).
    grid : tuple of 4 ndarray, each shape (M,)
        The same columns on the planning grid (uniform step ``dt``, s).
    stride : int
        Grid steps per step of the coarse pass, >= 1.
    half : float
        Half-width of the window around each peak, s (> 0; about ``stride dt``).

    Returns
    -------
    RefinedLine
        ``first`` at the ``N`` line samples; ``both`` those and then the ``K`` grid samples
        around the peaks (angles in rad, rates in rad/s and rad/s^2, TCP in m, m/s, m/s^2).

    Raises
    ------
    ValueError
        A sample is not finite, the times do not increase, the columns differ in length, or
        ``stride < 1`` or ``half <= 0``.
    UnreachableError, SingularPoseError
        As :func:`joint_trajectory`.
    """
    cols = _line_columns(*path)
    grid_cols = _line_columns(*grid)
    if not (stride >= 1 and half > 0):
        raise ValueError(f"the refinement takes stride >= 1 and half > 0 s, not {stride}, {half}")
    g = knuckle_geometry(crane)
    r0a, ua, qs = _line_start(r0, u, q_start)
    status, (t, q, qd, qdd, r, v, a, det), outside, o_first = _refined_line_rates(
        g.ik_args, g.Slist, g.M, r0a, ua, qs, cols, grid_cols, int(stride), half, g.singular_tol
    )
    if status in (1, 4):
        if o_first > 1e-12:
            raise_unreachable(crane, r[:1], np.array([o_first]))
        raise_unreachable(crane, r, outside)
    if status in (2, 5):
        _raise_singular(crane, t, r, det)
    m = cols[0].size
    both = JointTrajectory(
        t=t, q=q, qd=qd, qdd=qdd, r=r, v=v, a=a, det_J=det, joint_names=crane.joint_names
    )
    if t.size == m:
        return RefinedLine(both, both)
    first = JointTrajectory(
        t=t[:m], q=q[:m], qd=qd[:m], qdd=qdd[:m], r=r[:m], v=v[:m], a=a[:m], det_J=det[:m],
        joint_names=crane.joint_names,
    )  # fmt: skip
    return RefinedLine(first, both)


def _line_columns(
    t: FloatArray, s: FloatArray, sd: FloatArray, sdd: FloatArray
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """A line's samples as float64 C-contiguous columns of one length, checked finite at
    increasing times."""
    ta, sa, sda, sdda = (np.ascontiguousarray(x, dtype=float) for x in (t, s, sd, sdd))
    if not (ta.ndim == 1 and ta.shape == sa.shape == sda.shape == sdda.shape):
        raise ValueError(
            "a line's samples t, s, sd, sdd must be 1-D columns of one length, got shapes "
            f"{ta.shape}, {sa.shape}, {sda.shape}, {sdda.shape}"
        )
    finite = np.isfinite(np.concatenate((ta, sa, sda, sdda))).all()
    if ta.size < 1 or not finite or (ta[1:] <= ta[:-1]).any():
        raise ValueError("a line's samples must be finite, at increasing times")
    return ta, sa, sda, sdda


def _line_start(
    r0: FloatArray, u: FloatArray, q_start: FloatArray
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """A line's start (m), direction and start configuration (rad) as the kernels read them."""
    return (
        np.ascontiguousarray(r0, dtype=float).reshape(3),
        np.ascontiguousarray(u, dtype=float).reshape(3),
        np.ascontiguousarray(q_start, dtype=float).reshape(-1),
    )
