"""The cranes, poses and hypothesis strategies that the kinematics tests share
(``test_kinematics.py``, ``test_inverse_kinematics.py``, ``test_joint_trajectory.py``).

The reference values come from the paper (Section IV.A) and shared/reference/geometry.md;
modern_robotics is the independent implementation of the product of exponentials and the
space Jacobian.
"""

from __future__ import annotations

from dataclasses import dataclass

import modern_robotics as mr
import numpy as np
from hypothesis import HealthCheck, assume, settings
from hypothesis import strategies as st
from numpy.typing import NDArray

from antiswing import (
    Crane,
    jacobian,
    offshore_crane,
    paper_crane,
    tcp_position,
)
from antiswing.models.kinematics import exp_twist
from antiswing.planning.profiles import Quintic

Arr = NDArray[np.float64]

PAPER = paper_crane()
OFFSHORE = offshore_crane()
L0, L1, L2, L3, L4 = 0.35, 0.83, 1.16, 0.25, 2.27  # the paper's lengths, m

Q_A = np.radians([-50.0, 60.0, -60.0])
R_A_PRINTED = np.array([-1.038, -1.237, 1.66])
Q_B_PRINTED_DEG = np.array([31.3, -8.62, -5.64])
MOVE_CORRECTED = np.array([-3.0, 6.0, 0.0]) / np.sqrt(5.0)  # reproduces the paper's q_B
MOVE_PRINTED = np.array([3.0, 6.0, 0.0]) / np.sqrt(5.0)  # the move as printed

#: Every property test: at least 1000 examples, no per-example deadline.
PROPERTY = settings(
    max_examples=1000, deadline=None, suppress_health_check=[HealthCheck.filter_too_much]
)


def quintic_line(r0: Arr, r1: Arr, duration: float, n: int) -> tuple[Arr, Arr, Arr, Arr]:
    """t, r, v, a of a rest-to-rest quintic along the straight line r0 -> r1."""
    prof = Quintic(1.0, duration).evaluate(np.linspace(0.0, duration, n))
    d = np.asarray(r1, dtype=float) - np.asarray(r0, dtype=float)
    return prof.t, r0 + prof.s[:, None] * d, prof.sd[:, None] * d, prof.sdd[:, None] * d


def four_joint_crane() -> Crane:
    """The paper's crane with a 4th revolute wrist at the jib tip, tilted axis, offset TCP."""
    w4 = np.array([-1.0, 0.3, 0.2]) / np.linalg.norm([-1.0, 0.3, 0.2])
    w = np.array([[0, 0, -1], [0, 1, 0], [0, 1, 0], w4], dtype=float)
    p = np.array([[0, 0, 0], [-L0, 0, L1], [-L0, 0, L1 + L2], [-L0 - L4, 0, L1 + L2 + L3]])
    M = np.eye(4)
    c, s = np.cos(0.5), np.sin(0.5)
    M[:3, :3] = [[c, -s, 0], [s, c, 0], [0, 0, 1]]
    M[:3, 3] = (-L0 - L4 - 0.3, 0.1, L1 + L2 + L3 - 0.4)
    return Crane.from_axes(
        "wrist4",
        w,
        p,
        M,
        q_min=[-np.pi] * 4,
        q_max=[np.pi] * 4,
        qd_max=[1.0] * 4,
        qdd_max=[1.0] * 4,
        joint_names=("slew", "boom", "jib", "wrist"),
    )


FOUR = four_joint_crane()


def _rotation(quat: Arr) -> Arr:
    x, y, z, w = quat / np.linalg.norm(quat)
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )


def general_knuckle(
    lengths: tuple[float, float, float, float, float],
    *,
    y_tcp: float = 0.0,
    y_axes: tuple[float, float] = (0.0, 0.0),
    s3: float = 1.0,
    R: Arr | None = None,
    shift: Arr | None = None,
) -> Crane:
    """A knuckle-boom crane of the paper's layout, placed anywhere.

    ``y_tcp`` offsets the TCP along the boom axis, ``y_axes`` slide the points of joints 2 and 3
    along their own axes (which must not matter), ``s3 = -1`` flips the jib axis, ``R`` rotates
    and ``shift`` translates the whole crane.
    """
    l0, l1, l2, l3, l4 = lengths
    w = np.array([[0, 0, -1], [0, 1, 0], [0, s3, 0]], dtype=float)
    p = np.array([[0, 0, 0], [-l0, y_axes[0], l1], [-l0, y_axes[1], l1 + l2]], dtype=float)
    M = np.eye(4)
    M[:3, 3] = (-l0 - l4, y_tcp, l1 + l2 + l3)
    Rm = np.eye(3) if R is None else R
    o = np.zeros(3) if shift is None else np.asarray(shift, dtype=float)
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = Rm, o
    return Crane.from_axes(
        "general",
        w @ Rm.T,
        p @ Rm.T + o,
        T @ M,
        q_min=[-2 * np.pi] * 3,
        q_max=[2 * np.pi] * 3,
        qd_max=[1.0] * 3,
        qdd_max=[1.0] * 3,
    )


@st.composite
def knuckle_cranes(draw: st.DrawFn) -> Crane:
    """Random knuckle-boom cranes: random lengths, lateral TCP offset, pose of the base.

    The base is translated only along the slew axis and the arm plane's horizontal direction
    (keeping the base origin's projection on the slew axis off the boom axis direction), see
    :func:`test_ik_crane_shifted_along_boom_axis` for the other direction.
    """
    lengths = (
        draw(st.floats(0.0, 2.0)),
        draw(st.floats(0.0, 2.0)),
        draw(st.floats(0.3, 3.0)),
        draw(st.floats(0.0, 1.0)),
        draw(st.floats(0.3, 3.0)),
    )
    quat = np.array([draw(st.floats(-1.0, 1.0)) for _ in range(4)])
    assume(np.linalg.norm(quat) > 0.2)
    R = _rotation(quat)
    a, ex = R @ [0.0, 0.0, -1.0], R @ [-1.0, 0.0, 0.0]
    shift = draw(st.floats(-2.0, 2.0)) * a + draw(st.floats(-2.0, 2.0)) * ex
    return general_knuckle(
        lengths,
        y_tcp=draw(st.floats(-0.5, 0.5)),
        y_axes=(draw(st.floats(-1.0, 1.0)), draw(st.floats(-1.0, 1.0))),
        s3=draw(st.sampled_from([1.0, -1.0])),
        R=R,
        shift=shift,
    )


@st.composite
def serial_cranes(draw: st.DrawFn) -> Crane:
    """Random serial chains of 1-6 revolute joints with arbitrary axes and home pose."""
    n = draw(st.integers(1, 6))
    w = np.array([[draw(st.floats(-1.0, 1.0)) for _ in range(3)] for _ in range(n)])
    assume(np.all(np.linalg.norm(w, axis=1) > 0.2))
    w /= np.linalg.norm(w, axis=1, keepdims=True)
    p = np.array([[draw(st.floats(-2.0, 2.0)) for _ in range(3)] for _ in range(n)])
    quat = np.array([draw(st.floats(-1.0, 1.0)) for _ in range(4)])
    assume(np.linalg.norm(quat) > 0.2)
    M = np.eye(4)
    M[:3, :3] = _rotation(quat)
    M[:3, 3] = [draw(st.floats(-3.0, 3.0)) for _ in range(3)]
    return Crane.from_axes(
        "serial",
        w,
        p,
        M,
        q_min=[-np.pi] * n,
        q_max=[np.pi] * n,
        qd_max=[1.0] * n,
        qdd_max=[1.0] * n,
    )


def angles(n: int, lo: float = -np.pi, hi: float = np.pi) -> st.SearchStrategy[Arr]:
    return st.lists(st.floats(lo, hi), min_size=n, max_size=n).map(np.array)


def crane_and_q(cranes: st.SearchStrategy[Crane]) -> st.SearchStrategy[tuple[Crane, Arr]]:
    return cranes.flatmap(lambda c: st.tuples(st.just(c), angles(c.n_joints)))


def mr_angles(n: int) -> st.SearchStrategy[Arr]:
    """Angles for modern_robotics, which treats |theta| < 1e-6 as 0 (``NearZero`` in MatrixExp6,
    an O(theta) shortcut): exclude 0 < |theta| < 1e-5, keep exact zeros."""
    a = st.floats(-np.pi, np.pi).filter(lambda x: x == 0.0 or abs(x) >= 1e-5)
    return st.lists(a, min_size=n, max_size=n).map(np.array)


def crane_and_mr_q(cranes: st.SearchStrategy[Crane]) -> st.SearchStrategy[tuple[Crane, Arr]]:
    return cranes.flatmap(lambda c: st.tuples(st.just(c), mr_angles(c.n_joints)))


PRESET_OR_KNUCKLE = st.one_of(st.sampled_from([PAPER, OFFSHORE]), knuckle_cranes())
ANY_CRANE = st.one_of(st.sampled_from([PAPER, OFFSHORE, FOUR]), knuckle_cranes(), serial_cranes())


@dataclass(frozen=True)
class ArmPose:
    """Geometry of a knuckle-boom pose, computed here from FK (not from the IK's internals)."""

    X: float  # signed reach: TCP along the slewed arm plane's horizontal axis (w2 x w1)
    Z: float  # TCP height along w1 from the slew axis point
    X2: float  # joint 2 in the same plane coordinates
    Z2: float
    La: float  # boom: joint 2 to joint 3 in the arm plane
    Lb: float  # effective jib: joint 3 to the TCP in the arm plane
    sin_elbow: float  # |sin| of the angle between boom and effective jib
    det_J: float

    @property
    def scale(self) -> float:
        return self.La + self.Lb

    @property
    def clearance(self) -> float:
        """Distance of the TCP from the boundary of its own branch's workspace, m."""
        rho = np.hypot(self.X - self.X2, self.Z - self.Z2)
        return float(min(self.La + self.Lb - rho, rho - abs(self.La - self.Lb), abs(self.X)))

    def safe(self, margin: float = 0.05) -> bool:
        """Away from the slew-axis singularity, a straight or folded elbow and small |det J|:
        |X|, and the distance to the workspace boundary, above ``margin`` times the reach,
        |sin(elbow)| above ``margin`` and |det J| above ``margin / 5`` times the reach cubed."""
        L = self.scale
        return (
            self.clearance > margin * L
            and self.sin_elbow > margin
            and abs(self.det_J) > 0.2 * margin * L**3
        )

    def mirror_reachable(self, margin: float = 0.02) -> bool:
        """Whether the same target is reachable with the arm slewed over the top (X -> -X)."""
        rho = np.hypot(-self.X - self.X2, self.Z - self.Z2)
        pad = margin * self.scale
        return bool(abs(self.La - self.Lb) + pad < rho < self.La + self.Lb - pad)


def arm_pose(crane: Crane, q: Arr) -> ArmPose:
    S = crane.Slist
    a, b0 = S[:3, 0], S[:3, 1]
    p1 = np.cross(a, S[3:, 0])  # a point on the slew axis
    E1 = exp_twist(S[:, 0], q[0])
    E12 = E1 @ exp_twist(S[:, 1], q[1])
    r = tcp_position(crane, q)
    ex = E1[:3, :3] @ np.cross(b0, a)
    b = E1[:3, :3] @ b0
    j2 = (E1 @ np.append(crane.link_points[1], 1.0))[:3]
    j3 = (E12 @ np.append(crane.link_points[2], 1.0))[:3]
    u, v = j3 - j2, r - j3
    u, v = u - (u @ b) * b, v - (v @ b) * b
    return ArmPose(
        X=float((r - p1) @ ex),
        Z=float((r - p1) @ a),
        X2=float((j2 - p1) @ ex),
        Z2=float((j2 - p1) @ a),
        La=float(np.linalg.norm(u)),
        Lb=float(np.linalg.norm(v)),
        sin_elbow=float(np.linalg.norm(np.cross(u, v)) / (np.linalg.norm(u) * np.linalg.norm(v))),
        det_J=float(np.linalg.det(jacobian(crane, q))),
    )


def fd_jacobian(crane: Crane, q: Arr, h: float = 1e-6) -> Arr:
    cols = []
    for i in range(crane.n_joints):
        dq = np.zeros(crane.n_joints)
        dq[i] = h
        cols.append((tcp_position(crane, q + dq) - tcp_position(crane, q - dq)) / (2 * h))
    return np.stack(cols, axis=1)


def mr_fk_and_jacobian(crane: Crane, q: Arr) -> tuple[Arr, Arr]:
    """modern_robotics: T(q) and the 3xn TCP Jacobian v_s + w_s x r from the space Jacobian."""
    T = np.asarray(mr.FKinSpace(np.array(crane.M), np.array(crane.Slist), q))
    Js = np.asarray(mr.JacobianSpace(np.array(crane.Slist), q))
    r = T[:3, 3]
    Jv = Js[3:] + np.cross(Js[:3].T, r).T
    return T, Jv
