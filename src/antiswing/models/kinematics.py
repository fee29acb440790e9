"""Screw-theory kinematics of a serial crane (paper Sections II and IV.A).

Symbols, stated once and used throughout the package (as in Lynch & Park, *Modern Robotics*):

``Slist``
    Space-frame screw axes, shape ``(6, n)``, one column per joint, each a twist ``[w; v]`` with
    ``w`` the unit axis direction and ``v = -w x p`` for a point ``p`` on the axis (Eq. 2).
``M``
    Home pose ``T(0)`` of the tool frame {4} in the base frame {0}, shape ``(4, 4)``.
``q``, ``qd``, ``qdd``
    Joint angles (rad), speeds (rad/s) and accelerations (rad/s^2), shape ``(n,)`` or ``(N, n)``.
``r``, ``v``, ``a``
    TCP position (m), velocity (m/s) and acceleration (m/s^2) in {0}, shape ``(3,)`` or ``(N, 3)``.

All functions take and return SI units; degrees exist only at the edges (CLI, files, plots).
Every function that accepts one sample also accepts ``N`` samples stacked along axis 0 and is
vectorised over them.
"""

from __future__ import annotations

import functools
import math
import weakref
from dataclasses import dataclass, field
from typing import Literal, NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from antiswing.compiled import kernel
from antiswing.errors import LimitViolationError, SingularPoseError, UnreachableError

__all__ = [
    "SINGULAR_DET_TOL",
    "Crane",
    "IKSolutions",
    "JointTrajectory",
    "RefinedLine",
    "TcpMotion",
    "crane_points",
    "exp_twist",
    "fk",
    "ik",
    "ik_all",
    "ik_path",
    "jacobian",
    "jdot_qdot",
    "joint_trajectory",
    "line_joint_trajectory",
    "refined_line_joint_trajectory",
    "singular_threshold",
    "skew",
    "tcp_motion",
    "tcp_position",
]

FloatArray = NDArray[np.float64]
#: The compiled IK's arguments before its targets (:func:`_ik_rows`): ``p1, a, b, ex, P2,
#: lengths``.
IkArgs = tuple[FloatArray, FloatArray, FloatArray, FloatArray, FloatArray, FloatArray]

#: A pose is *near-singular* when ``|det J| < SINGULAR_DET_TOL * L**3``, where ``L`` is the
#: crane's maximum planar reach ``L_a + L_b`` (m). For the paper's crane (L = 3.44 m) this is
#: |det J| < 0.041 m^3, against 1.96-7.4 m^3 along the paper's move.
SINGULAR_DET_TOL = 1e-3

_PLANAR_TOL = 1e-9


def skew(w: ArrayLike) -> FloatArray:
    """Skew-symmetric matrix of Eq. (5): ``skew(w) @ x == cross(w, x)``.

    Parameters
    ----------
    w : array_like, shape (..., 3)
        Vector(s).

    Returns
    -------
    ndarray, shape (..., 3, 3)
    """
    w = np.asarray(w, dtype=float)
    out = np.zeros((*w.shape[:-1], 3, 3))
    out[..., 0, 1] = -w[..., 2]
    out[..., 0, 2] = w[..., 1]
    out[..., 1, 0] = w[..., 2]
    out[..., 1, 2] = -w[..., 0]
    out[..., 2, 0] = -w[..., 1]
    out[..., 2, 1] = w[..., 0]
    return out


def exp_twist(S: ArrayLike, theta: ArrayLike) -> FloatArray:
    """Closed-form exponential ``exp([S] theta)`` of a revolute screw (Eq. 6, Rodrigues).

    Parameters
    ----------
    S : array_like, shape (6,)
        Screw axis ``[w; v]`` with ``|w| = 1``.
    theta : array_like, shape (N,) or scalar
        Joint angle(s), rad.

    Returns
    -------
    ndarray, shape (4, 4) or (N, 4, 4)
        Homogeneous transform(s) in SE(3).
    """
    S = np.asarray(S, dtype=float)
    th = np.asarray(theta, dtype=float)
    scalar = th.ndim == 0
    th = np.atleast_1d(th)
    W = skew(S[:3])
    W2 = W @ W
    s = np.sin(th)[:, None, None]
    c = np.cos(th)[:, None, None]
    R = np.eye(3) + s * W + (1.0 - c) * W2
    G = th[:, None, None] * np.eye(3) + (1.0 - c) * W + (th[:, None, None] - s) * W2
    T = np.zeros((th.shape[0], 4, 4))
    T[:, :3, :3] = R
    T[:, :3, 3] = G @ S[3:]
    T[:, 3, 3] = 1.0
    return T[0] if scalar else T


def _as_samples(x: ArrayLike, width: int, name: str) -> tuple[FloatArray, bool]:
    arr = np.asarray(x, dtype=float)
    single = arr.ndim == 1
    arr = np.atleast_2d(arr)
    if arr.ndim != 2 or arr.shape[1] != width:
        raise ValueError(f"{name} must have shape ({width},) or (N, {width}), got {arr.shape}")
    return arr, single


@dataclass(frozen=True, eq=False)
class Crane:
    """A serial crane of revolute joints: screw axes, home pose and joint limits.

    Parameters
    ----------
    name : str
        Short name, e.g. ``"paper"``.
    Slist : array_like, shape (6, n)
        Space-frame screw axes ``[w; v]`` as columns, ``|w| = 1``, ``v = -w x p``.
    M : array_like, shape (4, 4)
        Home pose ``T(0)`` of the tool frame in the base frame.
    q_min, q_max : array_like, shape (n,)
        Joint position limits, rad.
    qd_max : array_like, shape (n,)
        Joint speed limits (absolute), rad/s.
    qdd_max : array_like, shape (n,)
        Joint acceleration limits (absolute), rad/s^2.
    link_points : array_like, shape (n, 3), optional
        A point on each joint axis in the home configuration, m (used to draw the crane and to
        build its multibody model). Defaults to the points closest to the base origin.
    joint_names : tuple of str, optional
        Names of the joints, default ``("slew", "boom", "jib")`` for three joints.
    description : str
        Free text: where the numbers come from.
    """

    name: str
    Slist: FloatArray
    M: FloatArray
    q_min: FloatArray
    q_max: FloatArray
    qd_max: FloatArray
    qdd_max: FloatArray
    link_points: FloatArray = field(default_factory=lambda: np.zeros((0, 3)))
    joint_names: tuple[str, ...] = ()
    description: str = ""

    def __post_init__(self) -> None:
        S = np.array(self.Slist, dtype=float)
        if S.ndim != 2 or S.shape[0] != 6 or S.shape[1] < 1:
            raise ValueError(f"Slist must have shape (6, n) with n >= 1, got {S.shape}")
        n = S.shape[1]
        if not np.all(np.isfinite(S)):
            raise ValueError("Slist must be finite")
        wn = np.linalg.norm(S[:3], axis=0)
        if np.any(np.abs(wn - 1.0) > 1e-9):
            raise ValueError(f"every screw axis w must be a unit vector, got norms {wn.tolist()}")
        M = np.array(self.M, dtype=float)
        if M.shape != (4, 4) or not np.all(np.isfinite(M)):
            raise ValueError(f"M must be a finite 4x4 matrix, got shape {M.shape}")
        R = M[:3, :3]
        if not np.allclose(R.T @ R, np.eye(3), atol=1e-9) or np.linalg.det(R) < 0:
            raise ValueError("M[:3, :3] must be a rotation matrix")
        if not np.allclose(M[3], [0, 0, 0, 1]):
            raise ValueError("the last row of M must be [0, 0, 0, 1]")
        arrays = {}
        for key in ("q_min", "q_max", "qd_max", "qdd_max"):
            a = np.array(getattr(self, key), dtype=float).reshape(-1)
            if a.shape != (n,):
                raise ValueError(f"{key} must have {n} entries (one per joint), got {a.size}")
            if np.any(np.isnan(a)):
                raise ValueError(f"{key} must not contain NaN")
            arrays[key] = a
        if np.any(arrays["q_min"] >= arrays["q_max"]):
            raise ValueError("every q_min must be smaller than its q_max")
        if np.any(arrays["qd_max"] <= 0) or np.any(arrays["qdd_max"] <= 0):
            raise ValueError("qd_max and qdd_max must be positive")
        lp = np.array(self.link_points, dtype=float)
        if lp.size == 0:
            w, v = S[:3].T, S[3:].T
            lp = np.cross(w, v)  # the point of each axis closest to the origin
        if lp.shape != (n, 3):
            raise ValueError(f"link_points must have shape ({n}, 3), got {lp.shape}")
        names = tuple(self.joint_names) or (
            ("slew", "boom", "jib") if n == 3 else tuple(f"joint{i + 1}" for i in range(n))
        )
        if len(names) != n or len(set(names)) != n:
            raise ValueError(f"joint_names must be {n} distinct names, got {names}")
        for key, val in (("Slist", S), ("M", M), ("link_points", lp), *arrays.items()):
            val.setflags(write=False)
            object.__setattr__(self, key, val)
        object.__setattr__(self, "joint_names", names)

    @classmethod
    def from_axes(
        cls,
        name: str,
        w: ArrayLike,
        p: ArrayLike,
        M: ArrayLike,
        *,
        q_min: ArrayLike,
        q_max: ArrayLike,
        qd_max: ArrayLike,
        qdd_max: ArrayLike,
        joint_names: tuple[str, ...] = (),
        description: str = "",
    ) -> Crane:
        """Build a crane from axis directions ``w`` (n, 3) and axis points ``p`` (n, 3), m."""
        w = np.asarray(w, dtype=float)
        p = np.asarray(p, dtype=float)
        if w.ndim != 2 or w.shape[1] != 3 or p.shape != w.shape:
            raise ValueError(f"w and p must both have shape (n, 3), got {w.shape} and {p.shape}")
        v = -np.cross(w, p)
        return cls(
            name=name,
            Slist=np.vstack([w.T, v.T]),
            M=np.asarray(M, dtype=float),
            q_min=np.asarray(q_min, dtype=float),
            q_max=np.asarray(q_max, dtype=float),
            qd_max=np.asarray(qd_max, dtype=float),
            qdd_max=np.asarray(qdd_max, dtype=float),
            link_points=p,
            joint_names=joint_names,
            description=description,
        )

    @property
    def n_joints(self) -> int:
        """Number of joints ``n``."""
        return int(self.Slist.shape[1])


def _chain(crane: Crane, q: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Cumulative products ``E_i = exp([S1]q1)...exp([Si]qi)``, i = 0..n, and the final T."""
    N, n = q.shape
    E = np.empty((n + 1, N, 4, 4))
    E[0] = np.eye(4)
    for i in range(n):
        E[i + 1] = E[i] @ exp_twist(crane.Slist[:, i], q[:, i])
    return E, E[n] @ crane.M


def fk(crane: Crane, q: ArrayLike) -> FloatArray:
    """Forward kinematics by product of exponentials, Eq. (3).

    Parameters
    ----------
    crane : Crane
    q : array_like, shape (n,) or (N, n)
        Joint angles, rad.

    Returns
    -------
    ndarray, shape (4, 4) or (N, 4, 4)
        Pose ``T(q)`` of the tool frame in the base frame (m for the translation).
    """
    qa, single = _as_samples(q, crane.n_joints, "q")
    _, T = _chain(crane, qa)
    return T[0] if single else T


def tcp_position(crane: Crane, q: ArrayLike) -> FloatArray:
    """TCP position ``r = r_{4/0}``, m, shape (3,) or (N, 3), for ``q`` of shape (n,) or (N, n)."""
    T = fk(crane, q)
    return T[..., :3, 3]


def crane_points(crane: Crane, q: ArrayLike) -> FloatArray:
    """World positions of the crane's joint points and its TCP, for drawing the crane.

    Point ``i`` is ``crane.link_points[i]`` moved by the joints before it,
    ``exp([S_1] q_1) ... exp([S_{i-1}] q_{i-1}) p_i``; the last point is the TCP.

    Parameters
    ----------
    crane : Crane
    q : array_like, shape (n,) or (N, n)
        Joint angles, rad.

    Returns
    -------
    ndarray, shape (n + 1, 3) or (N, n + 1, 3)
        Joint points, then the TCP, m.
    """
    qa, single = _as_samples(q, crane.n_joints, "q")
    E, T = _chain(crane, qa)
    n = crane.n_joints
    pts = np.empty((qa.shape[0], n + 1, 3))
    for i in range(n):
        pts[:, i] = E[i, :, :3, :3] @ crane.link_points[i] + E[i, :, :3, 3]
    pts[:, n] = T[:, :3, 3]
    return pts[0] if single else pts


def _spatial_axes(E: FloatArray, Slist: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Current axes ``S_i' = Ad_{E_{i-1}} S_i`` as (w', v'), each shape (N, n, 3)."""
    R = E[:-1, :, :3, :3]  # (n, N, 3, 3)
    p = E[:-1, :, :3, 3]  # (n, N, 3)
    w = np.einsum("inab,ib->nia", R, Slist[:3].T)
    v = np.einsum("inab,ib->nia", R, Slist[3:].T) + np.cross(np.swapaxes(p, 0, 1), w)
    return w, v


def jacobian(crane: Crane, q: ArrayLike) -> FloatArray:
    """TCP Jacobian of Eqs. (12)-(14), ``v = J(q) qd``.

    Column i is ``w_i x (r - r_i)`` with the current axis direction ``w_i`` and a point ``r_i``
    on the current axis, both in the base frame.

    Parameters
    ----------
    crane : Crane
    q : array_like, shape (n,) or (N, n)
        Joint angles, rad.

    Returns
    -------
    ndarray, shape (3, n) or (N, 3, n)
        m/rad.
    """
    qa, single = _as_samples(q, crane.n_joints, "q")
    E, T = _chain(crane, qa)
    w, v = _spatial_axes(E, crane.Slist)
    r = T[:, :3, 3]
    J = np.cross(w, r[:, None, :]) + v  # (N, n, 3)
    J = np.swapaxes(J, 1, 2)
    return J[0] if single else J


def jdot_qdot(crane: Crane, q: ArrayLike, qd: ArrayLike) -> FloatArray:
    """Acceleration term of Eq. (15): ``J'(q, qd) qd``, the paper's ``J_q(q) qd^2``.

    The TCP acceleration is ``a = J(q) qdd + jdot_qdot(q, qd)``.

    Parameters
    ----------
    crane : Crane
    q : array_like, shape (n,) or (N, n)
        Joint angles, rad.
    qd : array_like, same shape as ``q``
        Joint speeds, rad/s.

    Returns
    -------
    ndarray, shape (3,) or (N, 3)
        m/s^2.
    """
    qa, single = _as_samples(q, crane.n_joints, "q")
    qda, _ = _as_samples(qd, crane.n_joints, "qd")
    if qda.shape != qa.shape:
        raise ValueError(f"qd must have the shape of q {qa.shape}, got {qda.shape}")
    E, T = _chain(crane, qa)
    w, v = _spatial_axes(E, crane.Slist)  # (N, n, 3)
    r = T[:, :3, 3]
    # twist of the links before joint i: V_{i-1} = sum_{j<i} S_j' qd_j (exclusive cumulative sum)
    ws = np.cumsum(w * qda[:, :, None], axis=1) - w * qda[:, :, None]
    vs = np.cumsum(v * qda[:, :, None], axis=1) - v * qda[:, :, None]
    w_dot = np.cross(ws, w)
    v_dot = np.cross(ws, v) + np.cross(vs, w)
    rd = np.einsum("nia,ni->na", np.cross(w, r[:, None, :]) + v, qda)
    Jd = np.cross(w_dot, r[:, None, :]) + np.cross(w, rd[:, None, :]) + v_dot
    out: FloatArray = np.einsum("nia,ni->na", Jd, qda)
    return out[0] if single else out


# ----------------------------------------------------------------------------------------------
# Analytic inverse kinematics of the knuckle-boom layout
# ----------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class _KnuckleGeometry:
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


#: :func:`_knuckle_geometry` per live crane (by id, checked against a weak reference): every
#: IK and joint-trajectory call needs it, and it costs more than IK along a short path.
_GEOMETRY: dict[int, tuple[weakref.ref[Crane], _KnuckleGeometry]] = {}


def _knuckle_geometry(crane: Crane) -> _KnuckleGeometry:
    hit = _GEOMETRY.get(id(crane))
    if hit is not None and hit[0]() is crane:
        return hit[1]
    g = _knuckle_geometry_of(crane)
    key = id(crane)
    _GEOMETRY[key] = (weakref.ref(crane, lambda _: _GEOMETRY.pop(key, None)), g)
    return g


def _knuckle_geometry_of(crane: Crane) -> _KnuckleGeometry:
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
    return _KnuckleGeometry(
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
_BRANCHES = ((1.0, 1.0), (1.0, -1.0), (-1.0, 1.0), (-1.0, -1.0))
BranchName = Literal["reach+/elbow+", "reach+/elbow-", "reach-/elbow+", "reach-/elbow-"]
_REACH = np.array([br[0] for br in _BRANCHES])
_ELBOW = np.array([br[1] for br in _BRANCHES])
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
def _wrap1(x: float) -> float:
    return (x + np.pi) % (2 * np.pi) - np.pi


@kernel(aot=True)
def _ik_rows(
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
        q[k, 0] = _wrap1(q1)
        q[k, 1] = _wrap1(phia - psia)
        q[k, 2] = _wrap1(s3 * (phib - phia - gam))
    return q, outside


@kernel
def _unwrap_rows(q: FloatArray) -> None:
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
    g: _KnuckleGeometry, r: FloatArray, reach: float | FloatArray, elbow: float | FloatArray
) -> tuple[FloatArray, FloatArray]:
    """IK of one branch; returns q (N, 3) and how far outside the workspace (m, <= 0 inside).

    ``reach`` and ``elbow`` may also be arrays of shape (N,): branch ``(reach[k], elbow[k])``
    for target ``r[k]``. The planar two-link solution per sample (:func:`_ik_rows`)."""
    n = r.shape[0]
    signs = [
        np.full(n, x) if isinstance(x, float) else np.ascontiguousarray(x, dtype=float)
        for x in (reach, elbow)
    ]
    return _ik_rows(
        g.p1, g.a, g.b, g.ex, g.P2, g.lengths, np.ascontiguousarray(r, dtype=float), *signs
    )


def _raise_unreachable(crane: Crane, r: FloatArray, outside: FloatArray) -> None:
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
    ra, _ = _as_samples(r, 3, "r")
    if not np.all(np.isfinite(ra)):
        raise ValueError("target r must be finite")
    g = _knuckle_geometry(crane)
    qs, outs = zip(*(_ik_planar(g, ra, *br) for br in _BRANCHES), strict=True)
    out = np.stack(outs)
    _raise_unreachable(crane, ra, out.min(axis=0))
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
    ra, _ = _as_samples(r, 3, "r")
    qs = np.asarray(q_start, dtype=float).reshape(-1)
    g = _knuckle_geometry(crane)
    # the four branches at r[0] in one call (row b is branch b: the same operations per row)
    q0, o0 = _ik_planar(g, np.repeat(ra[:1], len(_BRANCHES), axis=0), _REACH, _ELBOW)
    _raise_unreachable(crane, ra[:1], o0.min(keepdims=True))
    dist = np.where(o0 <= 1e-12, np.sqrt(np.sum(_wrap(q0 - qs) ** 2, axis=1)), np.inf)
    best = _BRANCHES[int(np.argmin(dist))]
    q, outside = _ik_planar(g, ra, *best)
    _raise_unreachable(crane, ra, outside)
    _unwrap_rows(q)
    return np.asarray(q + (_nearest(q[0], qs) - q[0]), dtype=float)


# ----------------------------------------------------------------------------------------------
# Joint trajectories from a Cartesian path, Eqs. (26)-(27)
# ----------------------------------------------------------------------------------------------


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
                out.append(
                    f"joint {name} moves over [{np.degrees(lo[i]):.2f}, "
                    f"{np.degrees(hi[i]):.2f}] deg, outside its range "
                    f"[{np.degrees(crane.q_min[i]):.2f}, {np.degrees(crane.q_max[i]):.2f}] deg"
                )
            for peak, lim, what, unit in (
                (peaks[0][i], crane.qd_max, "speed", "deg/s"),
                (peaks[1][i], crane.qdd_max, "acceleration", "deg/s^2"),
            ):
                if peak > lim[i]:
                    out.append(
                        f"joint {name} reaches {what} {np.degrees(peak):.2f} {unit}, "
                        f"above its limit {np.degrees(lim[i]):.2f} {unit}"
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
def _peak_windows(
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


@kernel
def _cross_into(out: FloatArray, a0: float, a1: float, a2: float, b: FloatArray) -> None:
    out[0] = a1 * b[2] - a2 * b[1]
    out[1] = a2 * b[0] - a0 * b[2]
    out[2] = a0 * b[1] - a1 * b[0]


@kernel
def _solve3_into(J: FloatArray, b0: float, b1: float, b2: float, out: FloatArray) -> float:
    """Solve ``J x = b`` for one 3 x 3 ``J`` by Cramer's rule into ``out``; return ``det J``."""
    c00 = J[1, 1] * J[2, 2] - J[2, 1] * J[1, 2]
    c01 = J[2, 1] * J[0, 2] - J[0, 1] * J[2, 2]
    c02 = J[0, 1] * J[1, 2] - J[1, 1] * J[0, 2]
    c10 = J[1, 2] * J[2, 0] - J[2, 2] * J[1, 0]
    c11 = J[2, 2] * J[0, 0] - J[0, 2] * J[2, 0]
    c12 = J[0, 2] * J[1, 0] - J[1, 2] * J[0, 0]
    c20 = J[1, 0] * J[2, 1] - J[2, 0] * J[1, 1]
    c21 = J[2, 0] * J[0, 1] - J[0, 0] * J[2, 1]
    c22 = J[0, 0] * J[1, 1] - J[1, 0] * J[0, 1]
    det = J[0, 0] * c00 + J[1, 0] * c01 + J[2, 0] * c02
    out[0] = (b0 * c00 + b1 * c01 + b2 * c02) / det
    out[1] = (b0 * c10 + b1 * c11 + b2 * c12) / det
    out[2] = (b0 * c20 + b1 * c21 + b2 * c22) / det
    return float(det)


@kernel(inline="always")
def _pose_jacobian_into(
    Slist: FloatArray, M: FloatArray, qk: FloatArray, W: FloatArray, V: FloatArray,
    J: FloatArray, r: FloatArray, work: FloatArray,
) -> None:  # fmt: skip
    """TCP position ``r`` (3,), current axes ``W``, ``V`` (n, 3) and Jacobian ``J`` (3, n) at
    one configuration ``qk`` (n,) (compiled; ``work`` (12, 3) is scratch space)."""
    n = qk.shape[0]
    R, R2, Ri = work[0:3], work[3:6], work[6:9]
    p, ti, tmp = work[9], work[10], work[11]
    p[:] = 0.0
    for u in range(3):
        for c in range(3):
            R[u, c] = 1.0 if u == c else 0.0
    for i in range(n):
        wx, wy, wz = Slist[0, i], Slist[1, i], Slist[2, i]
        vx, vy, vz = Slist[3, i], Slist[4, i], Slist[5, i]
        for u in range(3):
            W[i, u] = R[u, 0] * wx + R[u, 1] * wy + R[u, 2] * wz
            V[i, u] = R[u, 0] * vx + R[u, 1] * vy + R[u, 2] * vz
        # V_i' = R v_i + p x w_i'
        V[i, 0] += p[1] * W[i, 2] - p[2] * W[i, 1]
        V[i, 1] += p[2] * W[i, 0] - p[0] * W[i, 2]
        V[i, 2] += p[0] * W[i, 1] - p[1] * W[i, 0]
        # exp([S_i] q_i) by Rodrigues: Ri = I + s [w] + (1 - c) [w]^2,
        # ti = (th I + (1 - c) [w] + (th - s) [w]^2) v
        th = qk[i]
        s = np.sin(th)
        c1 = 1.0 - np.cos(th)
        ts = th - s
        # [w] v and [w]^2 v = w (w . v) - v |w|^2 (|w| = 1)
        wvx = wy * vz - wz * vy
        wvy = wz * vx - wx * vz
        wvz = wx * vy - wy * vx
        wdv = wx * vx + wy * vy + wz * vz
        ti[0] = th * vx + c1 * wvx + ts * (wx * wdv - vx)
        ti[1] = th * vy + c1 * wvy + ts * (wy * wdv - vy)
        ti[2] = th * vz + c1 * wvz + ts * (wz * wdv - vz)
        Ri[0, 0] = 1.0 + c1 * (wx * wx - 1.0)
        Ri[1, 1] = 1.0 + c1 * (wy * wy - 1.0)
        Ri[2, 2] = 1.0 + c1 * (wz * wz - 1.0)
        Ri[0, 1] = -s * wz + c1 * wx * wy
        Ri[1, 0] = s * wz + c1 * wx * wy
        Ri[0, 2] = s * wy + c1 * wx * wz
        Ri[2, 0] = -s * wy + c1 * wx * wz
        Ri[1, 2] = -s * wx + c1 * wy * wz
        Ri[2, 1] = s * wx + c1 * wy * wz
        for u in range(3):
            p[u] += R[u, 0] * ti[0] + R[u, 1] * ti[1] + R[u, 2] * ti[2]
            for cc in range(3):
                R2[u, cc] = R[u, 0] * Ri[0, cc] + R[u, 1] * Ri[1, cc] + R[u, 2] * Ri[2, cc]
        for u in range(3):
            for cc in range(3):
                R[u, cc] = R2[u, cc]
    for u in range(3):
        r[u] = R[u, 0] * M[0, 3] + R[u, 1] * M[1, 3] + R[u, 2] * M[2, 3] + p[u]
    for i in range(n):
        _cross_into(tmp, W[i, 0], W[i, 1], W[i, 2], r)
        for u in range(3):
            J[u, i] = tmp[u] + V[i, u]


@kernel(inline="always")
def _jdot_qdot_into(
    W: FloatArray, V: FloatArray, r: FloatArray, v: FloatArray, x: FloatArray, jdq: FloatArray
) -> None:
    """``J' q'`` (3,) into ``jdq`` from the current axes, TCP ``r`` and velocity ``v`` (3,) and
    joint rates ``x`` (n,): with d/dt S_i' = ad_{V_{i-1}} S_i', V_{i-1} = sum_{j<i} S_j' qd_j,
    d/dt J_i = w_i'_dot x r + w_i' x r_dot + v_i'_dot, r_dot = v."""
    n = x.shape[0]
    wsx = wsy = wsz = 0.0
    vsx = vsy = vsz = 0.0
    jdq[:] = 0.0
    for i in range(n):
        wix, wiy, wiz = W[i, 0], W[i, 1], W[i, 2]
        vix, viy, viz = V[i, 0], V[i, 1], V[i, 2]
        wdx = wsy * wiz - wsz * wiy
        wdy = wsz * wix - wsx * wiz
        wdz = wsx * wiy - wsy * wix
        vdx = wsy * viz - wsz * viy + vsy * wiz - vsz * wiy
        vdy = wsz * vix - wsx * viz + vsz * wix - vsx * wiz
        vdz = wsx * viy - wsy * vix + vsx * wiy - vsy * wix
        jx = wdy * r[2] - wdz * r[1] + wiy * v[2] - wiz * v[1] + vdx
        jy = wdz * r[0] - wdx * r[2] + wiz * v[0] - wix * v[2] + vdy
        jz = wdx * r[1] - wdy * r[0] + wix * v[1] - wiy * v[0] + vdz
        jdq[0] += jx * x[i]
        jdq[1] += jy * x[i]
        jdq[2] += jz * x[i]
        wsx += wix * x[i]
        wsy += wiy * x[i]
        wsz += wiz * x[i]
        vsx += vix * x[i]
        vsy += viy * x[i]
        vsz += viz * x[i]


@kernel(aot=True)
def _joint_rates(
    Slist: FloatArray, M: FloatArray, q: FloatArray, v: FloatArray, a: FloatArray
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Eqs. (26)-(27) sample by sample for a 3-joint crane (compiled).

    The same product of exponentials, Jacobian (Eq. 14) and ``J'q'`` term as :func:`jacobian`
    and :func:`jdot_qdot`, fused into one allocation-free pass per sample; the tests hold the
    two against each other. Returns ``qd`` (N, 3), ``qdd`` (N, 3) and ``det J`` (N,).
    """
    N, n = q.shape
    qd = np.empty((N, n))
    qdd = np.empty((N, n))
    det = np.empty(N)
    W = np.empty((n, 3))  # current axis directions w_i'
    V = np.empty((n, 3))  # current axis moments v_i'
    J = np.empty((3, n))
    r = np.empty(3)
    x = np.empty(3)
    jdq = np.empty(3)
    work = np.empty((12, 3))
    for k in range(N):
        _pose_jacobian_into(Slist, M, q[k], W, V, J, r, work)
        det[k] = _solve3_into(J, v[k, 0], v[k, 1], v[k, 2], x)
        for i in range(n):
            qd[k, i] = x[i]
        _jdot_qdot_into(W, V, r, v[k], x, jdq)
        _solve3_into(J, a[k, 0] - jdq[0], a[k, 1] - jdq[1], a[k, 2] - jdq[2], x)
        for i in range(n):
            qdd[k, i] = x[i]
    return qd, qdd, det


@kernel(aot=True)
def _tcp_motion(
    Slist: FloatArray, M: FloatArray, q: FloatArray, qd: FloatArray, qdd: FloatArray
) -> tuple[FloatArray, FloatArray, FloatArray]:
    N, n = q.shape
    r = np.empty((N, 3))
    v = np.empty((N, 3))
    a = np.empty((N, 3))
    W = np.empty((n, 3))
    V = np.empty((n, 3))
    J = np.empty((3, n))
    jdq = np.empty(3)
    work = np.empty((12, 3))
    for k in range(N):
        _pose_jacobian_into(Slist, M, q[k], W, V, J, r[k], work)
        for u in range(3):
            v[k, u] = 0.0
            for i in range(n):
                v[k, u] += J[u, i] * qd[k, i]
        _jdot_qdot_into(W, V, r[k], v[k], qd[k], jdq)
        for u in range(3):
            a[k, u] = jdq[u]
            for i in range(n):
                a[k, u] += J[u, i] * qdd[k, i]
    return r, v, a


class TcpMotion(NamedTuple):
    """TCP position (m), velocity (m/s), acceleration (m/s^2), shape (N, 3) each."""

    r: FloatArray
    v: FloatArray
    a: FloatArray


def tcp_motion(crane: Crane, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike) -> TcpMotion:
    """Forward kinematics with its derivatives: ``r = fk(q)``, ``v = J q'``,
    ``a = J q'' + J' q'`` (Eqs. 3, 12-15), compiled, for ``N`` samples of shape (N, n).

    The same quantities as :func:`tcp_position`, :func:`jacobian` and :func:`jdot_qdot` (the
    tests hold them against each other), in one pass per sample.
    """
    qa, _ = _as_samples(q, crane.n_joints, "q")
    qda, _ = _as_samples(qd, crane.n_joints, "qd")
    qdda, _ = _as_samples(qdd, crane.n_joints, "qdd")
    if not (qa.shape == qda.shape == qdda.shape):
        raise ValueError("q, qd, qdd must have the same shape")
    r, v, a = _tcp_motion(
        np.ascontiguousarray(crane.Slist), np.ascontiguousarray(crane.M),
        np.ascontiguousarray(qa), np.ascontiguousarray(qda), np.ascontiguousarray(qdda),
    )  # fmt: skip
    return TcpMotion(r, v, a)


def singular_threshold(crane: Crane) -> float:
    """``|det J|`` below which a pose of a knuckle-boom crane counts as near-singular, m^3."""
    return _knuckle_geometry(crane).singular_tol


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
    ra, _ = _as_samples(r, 3, "r")
    va, _ = _as_samples(v, 3, "v")
    aa, _ = _as_samples(a, 3, "a")
    if not (ra.shape == va.shape == aa.shape == (ta.size, 3)):
        raise ValueError("t, r, v, a must describe the same number of samples")
    q = ik_path(crane, ra, q_start)
    qd, qdd, det = _joint_rates(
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
    :func:`ik_path` picks at the first sample, :func:`_ik_rows` on it, :func:`_unwrap_rows`, the
    shift of :func:`ik_path` and :func:`_joint_rates`. Returns ``r, v, a, q, qd, qdd, det J,
    outside`` and how far outside the workspace of every branch the first sample is (m).
    ``geo`` holds the arguments of :func:`_ik_rows` before ``r``."""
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
    nbr = _REACH.shape[0]
    first = np.empty((nbr, 3))
    for i in range(nbr):
        first[i] = r[0]
    q0, o0 = _ik_rows(*geo, first, _REACH, _ELBOW)
    best, best_d, o_min = 0, math.inf, math.inf
    for i in range(nbr):
        o_min = o0[i] if (o0[i] <= o_min or o0[i] != o0[i]) else o_min
        if o0[i] <= 1e-12:
            d2 = 0.0
            for j in range(n):
                w = _wrap1(q0[i, j] - qs[j])
                d2 += w * w
            d = math.sqrt(d2)
            if d < best_d or (d != d and best_d == best_d):  # np.argmin: the first NaN or min
                best, best_d = i, d
    none = np.empty((0, n))
    if o_min > 1e-12:  # the caller raises: the first sample is out of reach
        return r, v, acc, none, none, none, np.empty(0), np.empty(0), o_min
    q, outside = _ik_rows(*geo, r, np.full(N, _REACH[best]), np.full(N, _ELBOW[best]))
    for k in range(N):
        if outside[k] > 1e-12:  # the caller raises (no joint rates of an unreachable path)
            return r, v, acc, q, none, none, np.empty(0), outside, o_min
    _unwrap_rows(q)
    shift = np.empty(n)
    for i in range(n):  # _nearest(q[0], qs) - q[0]
        shift[i] = (qs[i] + _wrap1(q[0, i] - qs[i])) - q[0, i]
    for k in range(N):
        for i in range(n):
            q[k, i] = q[k, i] + shift[i]
    qd, qdd, det = _joint_rates(Slist, M, q, v, acc)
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
    g = _knuckle_geometry(crane)
    r0a, ua, qs = _line_start(r0, u, q_start)
    r, v, a, q, qd, qdd, det, outside, o_first = _line_rates(
        g.ik_args, g.Slist, g.M, r0a, ua, sa, sda, sdda, qs
    )
    if o_first > 1e-12:
        _raise_unreachable(crane, r[:1], np.array([o_first]))
    if det.size != ta.size:  # the kernel stopped at a sample out of reach
        _raise_unreachable(crane, r, outside)
    _raise_singular(crane, ta, r, det)
    return JointTrajectory(
        t=ta, q=q, qd=qd, qdd=qdd, r=r, v=v, a=a, det_J=det, joint_names=crane.joint_names
    )


#: A joint trajectory's arrays ``t, q, qd, qdd, r, v, a, det_J`` (the compiled kernels' form).
Passes = tuple[
    FloatArray, FloatArray, FloatArray, FloatArray, FloatArray, FloatArray, FloatArray, FloatArray
]


@kernel(aot=True)
def _join_passes(first: Passes, second: Passes) -> Passes:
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
    ``grid`` (the same columns) that :func:`_peak_windows` picks around its peaks, joined by
    :func:`_join_passes` (compiled). Returns a status, the trajectory and the ``outside`` and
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
    fine = _peak_windows(t1, q, qd, qdd, grid[0], stride, half)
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
    return 0, _join_passes(first, second), outside, o_min


def _passes(jt: JointTrajectory) -> Passes:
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
    each joint's peaks there (:func:`_peak_windows`, ``stride`` grid steps per coarse step),
    each from the first pass's branch, in one compiled pass; the same values, and the same
    errors in the same order, as the two calls of :func:`line_joint_trajectory` and
    :func:`_join_passes` (``tests/models/test_kinematics.py``).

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
    g = _knuckle_geometry(crane)
    r0a, ua, qs = _line_start(r0, u, q_start)
    status, (t, q, qd, qdd, r, v, a, det), outside, o_first = _refined_line_rates(
        g.ik_args, g.Slist, g.M, r0a, ua, qs, cols, grid_cols, int(stride), half, g.singular_tol
    )
    if status in (1, 4):
        if o_first > 1e-12:
            _raise_unreachable(crane, r[:1], np.array([o_first]))
        _raise_unreachable(crane, r, outside)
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
