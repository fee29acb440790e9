"""Analytic inverse kinematics of a knuckle-boom crane (the paper's lost Eqs. 7-11, derived) and
its compiled kernels: slew + two parallel axes, four branches (``docs/kinematics.md``).

Symbols and units as :mod:`antiswing.models.kinematics`.
"""

from __future__ import annotations

import math
import weakref
from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from antiswing.compiled import kernel
from antiswing.errors import LimitViolationError, UnreachableError
from antiswing.models.kinematics import Crane, as_samples

__all__ = [
    "BRANCHES",
    "ELBOW",
    "REACH",
    "SINGULAR_DET_TOL",
    "BranchName",
    "IKSolutions",
    "IkArgs",
    "KnuckleGeometry",
    "ik",
    "ik_all",
    "ik_path",
    "ik_rows",
    "knuckle_geometry",
    "raise_unreachable",
    "singular_threshold",
    "unwrap_rows",
    "wrap1",
]

FloatArray = NDArray[np.float64]
#: The compiled IK's arguments before its targets (:func:`ik_rows`): ``p1, a, b, ex, P2,
#: lengths``.
IkArgs = tuple[FloatArray, FloatArray, FloatArray, FloatArray, FloatArray, FloatArray]

#: A pose is *near-singular* when ``|det J| < SINGULAR_DET_TOL * L**3``, where ``L`` is the
#: crane's maximum planar reach ``L_a + L_b`` (m). For the paper's crane (L = 3.44 m) this is
#: |det J| < 0.041 m^3, against 1.96-7.4 m^3 along the paper's move.
SINGULAR_DET_TOL = 1e-3

_PLANAR_TOL = 1e-9


@dataclass(frozen=True)
class KnuckleGeometry:
    """Planar data of a slew + two parallel-axis crane, from its screws (see :func:`ik_all`)."""

    p1: FloatArray  # point on the slew axis
    a: FloatArray  # slew axis direction w1
    b: FloatArray  # boom axis direction w2
    ex: FloatArray  # b x a: horizontal direction of the arm plane at q1 = 0
    y_off: float  # constant TCP offset along b
    P2: FloatArray  # joint 2 in plane coordinates (X, Z)
    La: float
    phia: float
    Lb: float
    phib: float
    s3: float  # w3 = s3 * b
    lengths: FloatArray  # (y_off, La, phia, Lb, phib, s3), for the compiled IK
    #: What the compiled joint trajectory along a line reads of the crane (each array
    #: C-contiguous): the IK's arguments before the targets, ``Slist`` and ``M``.
    ik_args: IkArgs
    Slist: FloatArray
    M: FloatArray
    singular_tol: float  # singular_threshold(crane), m^3


#: :func:`knuckle_geometry` per live crane (by id, checked against a weak reference): every
#: IK and joint-trajectory call needs it, and it costs more than IK along a short path.
_GEOMETRY: dict[int, tuple[weakref.ref[Crane], KnuckleGeometry]] = {}


def knuckle_geometry(crane: Crane) -> KnuckleGeometry:
    """The planar data of ``crane``'s knuckle-boom layout (made once per live crane).

    Raises
    ------
    ValueError
        If the crane does not have the knuckle-boom layout (see :func:`ik_all`).
    """
    hit = _GEOMETRY.get(id(crane))
    if hit is not None and hit[0]() is crane:
        return hit[1]
    g = _knuckle_geometry_of(crane)
    key = id(crane)
    _GEOMETRY[key] = (weakref.ref(crane, lambda _: _GEOMETRY.pop(key, None)), g)
    return g


def _knuckle_geometry_of(crane: Crane) -> KnuckleGeometry:
    S = crane.Slist
    if crane.n_joints != 3:
        raise ValueError(f"analytic IK needs a 3-joint crane, {crane.name!r} has {crane.n_joints}")
    w = S[:3].T
    pts = np.cross(w, S[3:].T)  # closest point of each axis to the origin
    a, b = w[0], w[1]
    s3 = float(np.dot(w[2], b))
    if abs(np.dot(a, b)) > _PLANAR_TOL or abs(abs(s3) - 1.0) > _PLANAR_TOL:
        raise ValueError(
            "analytic IK needs the knuckle-boom layout: w2 perpendicular to the slew axis w1, "
            "and w3 parallel to w2"
        )
    ex = np.cross(b, a)
    p1 = pts[0]

    def plane(P: FloatArray) -> FloatArray:
        d = P - p1
        return np.array([np.dot(d, ex), np.dot(d, a)])

    P2, P3, P4 = plane(pts[1]), plane(pts[2]), plane(crane.M[:3, 3])
    # the axes' own offsets along b drop out; only the TCP's offset along b from the slew axis
    y_off = float(np.dot(crane.M[:3, 3] - p1, b))
    dA, dB = P3 - P2, P4 - P3
    for what, d in (("boom (joint 2 to joint 3)", dA), ("jib (joint 3 to the TCP)", dB)):
        if np.hypot(*d) < 1e-9:  # the law of cosines would divide by it
            raise ValueError(f"crane {crane.name!r}: the {what} has no length in the arm plane")
    La, phia = float(np.hypot(*dA)), float(np.arctan2(dA[1], dA[0]))
    Lb, phib = float(np.hypot(*dB)), float(np.arctan2(dB[1], dB[0]))
    p1, a, b, ex = (np.ascontiguousarray(x) for x in (p1, a, b, ex))
    lengths = np.array([y_off, La, phia, Lb, phib, s3])
    return KnuckleGeometry(
        p1=p1,
        a=a,
        b=b,
        ex=ex,
        y_off=y_off,
        P2=P2,
        La=La,
        phia=phia,
        Lb=Lb,
        phib=phib,
        s3=s3,
        lengths=lengths,
        ik_args=(p1, a, b, ex, np.ascontiguousarray(P2), lengths),
        Slist=np.ascontiguousarray(S, dtype=float),
        M=np.ascontiguousarray(crane.M, dtype=float),
        singular_tol=SINGULAR_DET_TOL * (La + Lb) ** 3,
    )


def _wrap(x: FloatArray) -> FloatArray:
    return (x + np.pi) % (2 * np.pi) - np.pi


#: The four IK branches: (reach sign, elbow sign). ``reach`` +1 keeps the arm plane's X > 0
#: (the TCP on the side of the slew axis it has at q1 = 0), -1 slews over the top.
BRANCHES = ((1.0, 1.0), (1.0, -1.0), (-1.0, 1.0), (-1.0, -1.0))
BranchName = Literal["reach+/elbow+", "reach+/elbow-", "reach-/elbow+", "reach-/elbow-"]
#: Each branch's reach and elbow sign, in the order of :data:`BRANCHES` (the compiled IK's).
REACH = np.array([br[0] for br in BRANCHES])
ELBOW = np.array([br[1] for br in BRANCHES])
_BRANCH_NAMES: tuple[BranchName, ...] = (
    "reach+/elbow+",
    "reach+/elbow-",
    "reach-/elbow+",
    "reach-/elbow-",
)


@dataclass(frozen=True)
class IKSolutions:
    """Every inverse-kinematics branch for a batch of targets.

    Attributes
    ----------
    q : ndarray, shape (4, N, 3)
        Joint angles of each branch, rad, wrapped to [-pi, pi); NaN where a branch does not
        reach the target (e.g. the other reach branch of a target near the slew axis).
    branches : tuple of str
        Branch names, in the order of axis 0 of ``q``.
    """

    q: FloatArray
    branches: tuple[BranchName, ...]


@kernel
def _max_nan(x: float, y: float) -> float:
    """``np.maximum`` of two floats (NaN if either is)."""
    return x if (x >= y or x != x) else y


@kernel
def wrap1(x: float) -> float:
    """An angle (rad) wrapped to [-pi, pi) (compiled)."""
    return (x + np.pi) % (2 * np.pi) - np.pi


@kernel(aot=True)
def ik_rows(
    p1: FloatArray,
    a: FloatArray,
    b: FloatArray,
    ex: FloatArray,
    P2: FloatArray,
    lengths: FloatArray,
    r: FloatArray,
    reach: FloatArray,
    elbow: FloatArray,
) -> tuple[FloatArray, FloatArray]:
    """:func:`_ik_planar` sample by sample (compiled); ``lengths`` holds ``y_off, La, phia,
    Lb, phib, s3``, ``reach`` and ``elbow`` one sign per sample."""
    y_off, La, phia, Lb, phib, s3 = (
        lengths[0],
        lengths[1],
        lengths[2],
        lengths[3],
        lengths[4],
        lengths[5],
    )
    N = r.shape[0]
    q = np.empty((N, 3))
    outside = np.empty(N)
    for k in range(N):
        d0, d1, d2 = r[k, 0] - p1[0], r[k, 1] - p1[1], r[k, 2] - p1[2]
        Z = d0 * a[0] + d1 * a[1] + d2 * a[2]
        hx = d0 * ex[0] + d1 * ex[1] + d2 * ex[2]
        hb = d0 * b[0] + d1 * b[1] + d2 * b[2]
        h2 = hx * hx + hb * hb
        X = reach[k] * math.sqrt(_max_nan(h2 - y_off**2, 0.0))
        outside_axis = abs(y_off) - math.sqrt(h2)
        q1 = math.atan2(hb, hx) - math.atan2(y_off, X)
        Dx, Dz = X - P2[0], Z - P2[1]
        rho = math.hypot(Dx, Dz)
        out = _max_nan(rho - (La + Lb), abs(La - Lb) - rho)
        outside[k] = _max_nan(out, outside_axis)
        cg = min(max((rho * rho - La**2 - Lb**2) / (2 * La * Lb), -1.0), 1.0)
        gam = elbow[k] * math.acos(cg)
        psia = math.atan2(Dz, Dx) - math.atan2(Lb * math.sin(gam), La + Lb * math.cos(gam))
        q[k, 0] = wrap1(q1)
        q[k, 1] = wrap1(phia - psia)
        q[k, 2] = wrap1(s3 * (phib - phia - gam))
    return q, outside


@kernel(aot=True)
def unwrap_rows(q: FloatArray) -> None:
    """``np.unwrap(q, axis=0)`` in place (compiled; the same operations, column by column)."""
    N, n = q.shape
    for i in range(n):
        corr = 0.0
        prev = q[0, i]
        for k in range(1, N):
            cur = q[k, i]
            dd = cur - prev
            ddmod = (dd + np.pi) % (2 * np.pi) - np.pi
            if ddmod == -np.pi and dd > 0:
                ddmod = np.pi
            ph = ddmod - dd
            if abs(dd) < np.pi:
                ph = 0.0
            corr += ph
            q[k, i] = cur + corr
            prev = cur


def _ik_planar(
    g: KnuckleGeometry, r: FloatArray, reach: float | FloatArray, elbow: float | FloatArray
) -> tuple[FloatArray, FloatArray]:
    """IK of one branch; returns q (N, 3) and how far outside the workspace (m, <= 0 inside).

    ``reach`` and ``elbow`` may also be arrays of shape (N,): branch ``(reach[k], elbow[k])``
    for target ``r[k]``. The planar two-link solution per sample (:func:`ik_rows`)."""
    n = r.shape[0]
    signs = [
        np.full(n, x) if isinstance(x, float) else np.ascontiguousarray(x, dtype=float)
        for x in (reach, elbow)
    ]
    return ik_rows(
        g.p1, g.a, g.b, g.ex, g.P2, g.lengths, np.ascontiguousarray(r, dtype=float), *signs
    )


def raise_unreachable(crane: Crane, r: FloatArray, outside: FloatArray) -> None:
    """Raise :class:`UnreachableError` for the target of ``r`` (N, 3), m, farthest outside the
    workspace, if ``outside`` (N,), m, is positive anywhere."""
    if (outside > 1e-12).any():
        i = int(np.argmax(outside))
        raise UnreachableError(
            f"target r = ({r[i, 0]:.4g}, {r[i, 1]:.4g}, {r[i, 2]:.4g}) m is "
            f"{outside[i]:.4g} m outside the workspace of crane {crane.name!r}",
            float(outside[i]),
        )


def ik_all(crane: Crane, r: ArrayLike) -> IKSolutions:
    """All analytic IK branches of a knuckle-boom crane (the paper's Eqs. 7-11, derived).

    The slew angle puts the target in the arm plane; the knuckle offset ``l3`` is folded into
    one effective jib from joint 3 to the TCP (the paper's "small trick"), which leaves a planar
    two-link problem solved by the law of cosines. See ``docs/kinematics.md``.

    Parameters
    ----------
    crane : Crane
        A 3-joint crane with ``w2`` perpendicular to ``w1`` and ``w3`` parallel to ``w2``.
    r : array_like, shape (3,) or (N, 3)
        TCP target(s), m.

    Returns
    -------
    IKSolutions
        ``q`` of shape (4, N, 3).

    Raises
    ------
    UnreachableError
        If a target is outside the workspace; the message says by how many metres.
    """
    ra, _ = as_samples(r, 3, "r")
    if not np.all(np.isfinite(ra)):
        raise ValueError("target r must be finite")
    g = knuckle_geometry(crane)
    qs, outs = zip(*(_ik_planar(g, ra, *br) for br in BRANCHES), strict=True)
    out = np.stack(outs)
    raise_unreachable(crane, ra, out.min(axis=0))
    q = np.stack(qs)
    q[out > 1e-12] = np.nan  # branches that do not reach the target
    return IKSolutions(q=q, branches=_BRANCH_NAMES)


def _nearest(q: FloatArray, q_near: FloatArray) -> FloatArray:
    """Shift each angle by multiples of 2 pi to lie within pi of ``q_near``."""
    return q_near + _wrap(q - q_near)


def _within_range(q: FloatArray, q_near: FloatArray, crane: Crane) -> FloatArray:
    """Each angle of ``q`` (shape (B, n)) shifted by whole turns into ``[q_min, q_max]``, the
    representative nearest ``q_near``; NaN where no representative lies in the range."""
    tol = 1e-9
    turn = 2.0 * np.pi
    k_lo = np.ceil((crane.q_min - tol - q) / turn)
    k_hi = np.floor((crane.q_max + tol - q) / turn)
    k = np.clip(np.round((q_near - q) / turn), k_lo, k_hi)
    out = q + k * turn
    out[~(k_lo <= k_hi)] = np.nan
    return np.asarray(out, dtype=float)


def ik(
    crane: Crane, r: ArrayLike, q_near: ArrayLike | None = None, *, within_limits: bool = True
) -> FloatArray:
    """Inverse kinematics: the branch nearest ``q_near`` (within the joint ranges by default).

    Parameters
    ----------
    crane : Crane
    r : array_like, shape (3,)
        TCP target, m.
    q_near : array_like, shape (3,), optional
        Reference configuration, rad (default zeros).
    within_limits : bool
        True (default): only branches with every angle inside the crane's joint range
        ``[q_min, q_max]`` count, each angle the representative (modulo whole turns) inside the
        range nearest ``q_near``. False: every branch that reaches the target counts, each angle
        the representative nearest ``q_near`` (not wrapped). :func:`ik_all` gives all branches.

    Returns
    -------
    ndarray, shape (3,)
        Joint angles, rad.

    Raises
    ------
    UnreachableError
        The target is outside the workspace.
    LimitViolationError
        ``within_limits`` and every branch that reaches the target breaks a joint range; the
        message lists each branch's first joint outside its range.
    """
    qn = np.zeros(3) if q_near is None else np.asarray(q_near, dtype=float).reshape(-1)
    if qn.shape != (3,) or not np.all(np.isfinite(qn)):
        raise ValueError(f"q_near must be 3 finite angles, got {qn.tolist()}")
    ra = np.asarray(r, dtype=float).reshape(1, 3)
    sols = ik_all(crane, ra).q[:, 0, :]
    cand = _within_range(sols, qn, crane) if within_limits else _nearest(sols, qn)
    ok = np.all(np.isfinite(cand), axis=1)
    if not np.any(ok):
        raise LimitViolationError(_no_branch_within_limits(crane, ra[0], sols))
    dist = np.where(ok, np.linalg.norm(np.where(ok[:, None], cand - qn, 0.0), axis=1), np.inf)
    return np.asarray(cand[int(np.argmin(dist))])


def _no_branch_within_limits(crane: Crane, r: FloatArray, sols: FloatArray) -> str:
    why = []
    for name, q in zip(_BRANCH_NAMES, sols, strict=True):
        if not np.all(np.isfinite(q)):
            continue  # this branch does not reach the target
        lo, hi = np.degrees(crane.q_min), np.degrees(crane.q_max)
        qd = np.degrees(q)
        i = int(np.argmax((qd < lo - 1e-7) | (qd > hi + 1e-7)))
        why.append(
            f"{name} needs {crane.joint_names[i]} = {qd[i]:.1f} deg (range "
            f"[{lo[i]:.4g}, {hi[i]:.4g}])"
        )
    return (
        f"no IK branch to r = ({r[0]:.4g}, {r[1]:.4g}, {r[2]:.4g}) m is within the joint ranges "
        f"of crane {crane.name!r}: " + "; ".join(why)
    )


def ik_path(crane: Crane, r: ArrayLike, q_start: ArrayLike) -> FloatArray:
    """IK along a continuous path: the branch of ``q_start`` kept throughout, angles unwrapped.

    Parameters
    ----------
    crane : Crane
    r : array_like, shape (N, 3)
        TCP positions along the path, m; ``r[0]`` is reached from ``q_start``.
    q_start : array_like, shape (3,)
        Configuration at the start of the path, rad; picks the branch.

    Returns
    -------
    ndarray, shape (N, 3)
        Joint angles, rad, continuous along the path and equal to ``q_start`` at ``r[0]``
        (to the accuracy of the IK).
    """
    ra, _ = as_samples(r, 3, "r")
    qs = np.asarray(q_start, dtype=float).reshape(-1)
    g = knuckle_geometry(crane)
    # the four branches at r[0] in one call (row b is branch b: the same operations per row)
    q0, o0 = _ik_planar(g, np.repeat(ra[:1], len(BRANCHES), axis=0), REACH, ELBOW)
    raise_unreachable(crane, ra[:1], o0.min(keepdims=True))
    dist = np.where(o0 <= 1e-12, np.sqrt(np.sum(_wrap(q0 - qs) ** 2, axis=1)), np.inf)
    best = BRANCHES[int(np.argmin(dist))]
    q, outside = _ik_planar(g, ra, *best)
    raise_unreachable(crane, ra, outside)
    unwrap_rows(q)
    return np.asarray(q + (_nearest(q[0], qs) - q[0]), dtype=float)


# ----------------------------------------------------------------------------------------------


def singular_threshold(crane: Crane) -> float:
    """``|det J|`` below which a pose of a knuckle-boom crane counts as near-singular, m^3."""
    return knuckle_geometry(crane).singular_tol
