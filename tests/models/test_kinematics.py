"""Tests of antiswing.models.kinematics: FK, Jacobian, J'q', analytic IK and Eqs. (26)-(27).

The reference values come from the paper (Section IV.A) and shared/reference/geometry.md. The
property tests check the library against itself only where the check is independent (finite
differences of FK, IK composed with FK); modern_robotics is the independent implementation of
the product of exponentials and the space Jacobian.

The tests of the reach- branch, of unreachable branches and of an off-axis base origin pin
bugs that were found in ``src/antiswing/models/kinematics.py`` and fixed.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import modern_robotics as mr
import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st
from numpy.typing import NDArray

from antiswing import (
    Crane,
    LimitViolationError,
    SingularPoseError,
    UnreachableError,
    ik,
    ik_all,
    jacobian,
    jdot_qdot,
    joint_trajectory,
    offshore_crane,
    paper_crane,
    tcp_position,
)
from antiswing.models.cranes import knuckle_boom
from antiswing.models.kinematics import (
    SINGULAR_DET_TOL,
    JointTrajectory,
    exp_twist,
    fk,
    ik_path,
    refined_line_joint_trajectory,
    singular_threshold,
    skew,
)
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


# ----------------------------------------------------------------------------------------------
# helpers
# ----------------------------------------------------------------------------------------------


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


# ----------------------------------------------------------------------------------------------
# the paper's case, Section IV.A
# ----------------------------------------------------------------------------------------------


def test_fk_paper_point_a() -> None:
    r_a = tcp_position(PAPER, Q_A)
    np.testing.assert_allclose(r_a, R_A_PRINTED, atol=1e-3, rtol=0)
    # geometry.md's value to its 5 printed decimals
    np.testing.assert_allclose(r_a, [-1.03837, -1.23748, 1.66000], atol=6e-6, rtol=0)


@pytest.mark.parametrize("r_a_source", ["fk", "printed"])
def test_ik_paper_point_b_for_corrected_move(r_a_source: str) -> None:
    r_a = tcp_position(PAPER, Q_A) if r_a_source == "fk" else R_A_PRINTED
    q_b = ik(PAPER, r_a + MOVE_CORRECTED, q_near=Q_A)
    np.testing.assert_allclose(np.degrees(q_b), Q_B_PRINTED_DEG, atol=0.06, rtol=0)
    np.testing.assert_allclose(tcp_position(PAPER, q_b), r_a + MOVE_CORRECTED, atol=1e-12)


def test_ik_path_along_corrected_move_ends_at_q_b() -> None:
    r_a = tcp_position(PAPER, Q_A)
    s = np.linspace(0.0, 1.0, 401)[:, None]
    q = ik_path(PAPER, r_a + s * MOVE_CORRECTED, Q_A)
    np.testing.assert_allclose(q[0], Q_A, atol=1e-12)
    np.testing.assert_allclose(q[-1], ik(PAPER, r_a + MOVE_CORRECTED, Q_A), atol=1e-12)
    assert np.all(np.abs(np.diff(q, axis=0)) < np.radians(2.0))  # continuous, one branch
    # the motion geometry.md describes: q1 +81.3 deg, total travel q2 92.5 deg, q3 67 deg
    travel = np.degrees(np.abs(np.diff(q, axis=0)).sum(axis=0))
    np.testing.assert_allclose(np.degrees(q[-1, 0] - q[0, 0]), 81.3, atol=0.1)
    np.testing.assert_allclose(travel, [81.3, 92.5, 67.0], atol=0.2)
    np.testing.assert_allclose(np.degrees(q[:, 1].max()), 72.0, atol=0.1)


def test_det_j_along_corrected_move() -> None:
    r_a = tcp_position(PAPER, Q_A)
    jt = joint_trajectory(PAPER, *quintic_line(r_a, r_a + MOVE_CORRECTED, 3.0, 3001), Q_A)
    det = np.abs(jt.det_J)
    assert 1.9 < det.min() < 2.0  # geometry.md: 1.96
    assert 7.3 < det.max() < 7.5  # geometry.md: 7.4
    assert det.min() > 40 * singular_threshold(PAPER)


def test_printed_move_sign_is_not_the_papers_move() -> None:
    """With dx = +3/sqrt(5) as printed, the straight line leaves the workspace AND q_B differs.

    Measured: the line passes 0.375 m from the slew axis (at 52 % of the way); with the branch
    of q_A the targets from about 18 % to 87 % of the way are unreachable, and the IK at the end
    point, nearest q_A, gives (-78.15, 153.63, -34.85) deg, nowhere near the paper's q_B.
    """
    r_a = tcp_position(PAPER, Q_A)
    r_end = r_a + MOVE_PRINTED
    s = np.linspace(0.0, 1.0, 201)
    line = r_a + s[:, None] * MOVE_PRINTED

    # closest approach to the slew axis (the z axis) of the line, analytically
    d, p = MOVE_PRINTED[:2], r_a[:2]
    s_star = -(p @ d) / (d @ d)
    np.testing.assert_allclose(np.linalg.norm(p + s_star * d), 0.3753, atol=1e-4)

    unreachable = []
    for si, ri in zip(s, line, strict=True):
        try:
            ik(PAPER, ri, q_near=Q_A, within_limits=False)  # the geometry, not the limits
        except UnreachableError as err:
            unreachable.append((si, err.distance_outside))
    # 1. some point of the line is unreachable
    assert unreachable
    first, last = unreachable[0][0], unreachable[-1][0]
    assert 0.17 < first < s_star < last < 0.88
    assert max(dist for _, dist in unreachable) > 0.02
    # ... so no joint path exists and joint_trajectory refuses it
    with pytest.raises(UnreachableError, match="outside the workspace"):
        joint_trajectory(PAPER, *quintic_line(r_a, r_end, 3.0, 301), Q_A)

    # 2. and the end point, which is reachable, does not give the paper's q_B
    q_end = ik(PAPER, r_end, q_near=Q_A, within_limits=False)  # boom 153.6 deg > its limit
    np.testing.assert_allclose(tcp_position(PAPER, q_end), r_end, atol=1e-12)
    assert np.max(np.abs(np.degrees(q_end) - Q_B_PRINTED_DEG)) > 10.0
    np.testing.assert_allclose(np.degrees(q_end), [-78.153, 153.626, -34.847], atol=1e-3)
    assert all(
        np.max(np.abs(np.degrees(qb) - Q_B_PRINTED_DEG)) > 10.0
        for qb in ik_all(PAPER, r_end).q[:, 0]
    )


# ----------------------------------------------------------------------------------------------
# independent cross-check: modern_robotics
# ----------------------------------------------------------------------------------------------


@PROPERTY
@given(cq=crane_and_mr_q(st.sampled_from([PAPER, FOUR])))
def test_fk_and_jacobian_match_modern_robotics(cq: tuple[Crane, Arr]) -> None:
    crane, q = cq
    T_mr, J_mr = mr_fk_and_jacobian(crane, q)
    np.testing.assert_allclose(fk(crane, q), T_mr, atol=1e-10, rtol=0)
    np.testing.assert_allclose(jacobian(crane, q), J_mr, atol=1e-10, rtol=0)


@PROPERTY
@given(cq=crane_and_mr_q(serial_cranes()))
def test_fk_and_jacobian_match_modern_robotics_any_chain(cq: tuple[Crane, Arr]) -> None:
    crane, q = cq
    T_mr, J_mr = mr_fk_and_jacobian(crane, q)
    np.testing.assert_allclose(fk(crane, q), T_mr, atol=1e-10, rtol=0)
    np.testing.assert_allclose(jacobian(crane, q), J_mr, atol=1e-10, rtol=0)


def test_batched_calls_match_single_samples() -> None:
    rng = np.random.default_rng(7)
    for crane in (PAPER, FOUR):
        q = rng.uniform(-np.pi, np.pi, (5, crane.n_joints))
        qd = rng.uniform(-1.0, 1.0, (5, crane.n_joints))
        T, J, A = fk(crane, q), jacobian(crane, q), jdot_qdot(crane, q, qd)
        assert T.shape == (5, 4, 4)
        assert J.shape == (5, 3, crane.n_joints)
        assert A.shape == (5, 3)
        for i in range(5):
            np.testing.assert_allclose(T[i], fk(crane, q[i]), atol=1e-14)
            np.testing.assert_allclose(J[i], jacobian(crane, q[i]), atol=1e-14)
            np.testing.assert_allclose(A[i], jdot_qdot(crane, q[i], qd[i]), atol=1e-14)
    qs = Q_A + rng.uniform(-0.3, 0.3, (5, 3))  # around q_A: TCP on the reach+ side
    sols = ik_all(PAPER, tcp_position(PAPER, qs))
    assert sols.q.shape == (4, 5, 3)
    assert sols.branches == ("reach+/elbow+", "reach+/elbow-", "reach-/elbow+", "reach-/elbow-")
    for i in range(5):
        single = ik_all(PAPER, tcp_position(PAPER, qs[i])).q[:, 0]
        np.testing.assert_allclose(sols.q[:, i], single, atol=1e-14)
        np.testing.assert_allclose(sols.q[0, i], qs[i], atol=1e-9)  # q_A's branch is reach+/+
    assert np.all(np.abs(sols.q) <= np.pi)


def test_skew_and_exp_twist() -> None:
    rng = np.random.default_rng(3)
    w, x = rng.normal(size=3), rng.normal(size=3)
    np.testing.assert_allclose(skew(w) @ x, np.cross(w, x), atol=1e-15)
    np.testing.assert_allclose(skew(w), -skew(w).T, atol=0)
    S = PAPER.Slist[:, 1]
    th = np.array([0.0, 0.3, -2.0])
    T = exp_twist(S, th)
    assert T.shape == (3, 4, 4)
    np.testing.assert_allclose(T[0], np.eye(4), atol=0)
    for k in range(3):
        np.testing.assert_allclose(T[k], mr.MatrixExp6(mr.VecTose3(S) * th[k]), atol=1e-13)
        np.testing.assert_allclose(exp_twist(S, th[k]), T[k], atol=0)


# ----------------------------------------------------------------------------------------------
# properties: FK/IK, J and J'q' against finite differences, Eqs. (26)-(27)
# ----------------------------------------------------------------------------------------------


@PROPERTY
@given(cq=crane_and_q(PRESET_OR_KNUCKLE))
def test_ik_inverts_fk(cq: tuple[Crane, Arr]) -> None:
    """IK(FK(q)) = q on the branch of q, for poses with the TCP on the reach+ side (X > 0).

    The reach- side is in :func:`test_ik_inverts_fk_over_the_top` .
    """
    crane, q = cq
    pose = arm_pose(crane, q)
    assume(pose.safe())
    assume(pose.X > 0)
    r = tcp_position(crane, q)
    q_back = ik(crane, r, q_near=q, within_limits=False)  # q is any angle, not within limits
    np.testing.assert_allclose(q_back, q, atol=1e-9, rtol=0)
    # every branch ik_all returns for such a target reaches it, and q is among them
    sols = ik_all(crane, r).q[:, 0]
    if pose.mirror_reachable():
        np.testing.assert_allclose(tcp_position(crane, sols), np.tile(r, (4, 1)), atol=1e-9)
    d = np.abs((sols - q + np.pi) % (2 * np.pi) - np.pi).max(axis=1)
    assert np.nanmin(d) < 1e-9  # (a fix may mark branches that miss the target as NaN)


@PROPERTY
@given(cq=crane_and_q(PRESET_OR_KNUCKLE))
def test_ik_inverts_fk_over_the_top(cq: tuple[Crane, Arr]) -> None:
    crane, q = cq
    pose = arm_pose(crane, q)
    assume(pose.safe())
    assume(pose.X < 0)
    q_back = ik(crane, tcp_position(crane, q), q_near=q, within_limits=False)
    np.testing.assert_allclose(q_back, q, atol=1e-9, rtol=0)


def test_ik_of_a_reach_minus_pose_of_the_paper_crane() -> None:
    q = np.radians([0.0, -45.0, -100.0])  # within the paper crane's joint limits
    r = tcp_position(PAPER, q)  # (0.546, 0, 0.143): behind the slew axis, low
    np.testing.assert_allclose(ik(PAPER, r, q_near=q), q, atol=1e-9)


def test_ik_never_returns_a_branch_that_misses_the_target() -> None:
    """(-3.5, 0, 0.83) is reachable (reach+) but not with the arm slewed over the top.

    ``ik_all`` returns the reach- branches anyway (clipped arccos, 0.41 m off the target) and
    ``ik`` picks one of them when ``q_near`` is nearer to it.
    """
    r = np.array([-3.5, 0.0, 0.83])
    q = ik(PAPER, r, q_near=[np.pi, 0.0, 0.0])
    np.testing.assert_allclose(tcp_position(PAPER, q), r, atol=1e-9)


def test_ik_crane_shifted_along_boom_axis() -> None:
    crane = general_knuckle((L0, L1, L2, L3, L4), shift=np.array([0.0, 0.5, 0.0]))
    q = Q_A
    np.testing.assert_allclose(ik(crane, tcp_position(crane, q), q_near=q), q, atol=1e-9)


@PROPERTY
@given(cq=crane_and_q(ANY_CRANE))
def test_jacobian_matches_finite_differences(cq: tuple[Crane, Arr]) -> None:
    crane, q = cq
    J = jacobian(crane, q)
    J_fd = fd_jacobian(crane, q)
    assert np.linalg.norm(J - J_fd) <= 1e-6 * max(float(np.linalg.norm(J)), 1e-3)


@PROPERTY
@given(cq=crane_and_q(ANY_CRANE), qd_scale=st.floats(0.01, 3.0), data=st.data())
def test_jdot_qdot_matches_finite_differences(
    cq: tuple[Crane, Arr], qd_scale: float, data: st.DataObject
) -> None:
    """J'q' = d/dt J(q + t qd) qd at t = 0, compared with a central difference of J.

    Relative to the size of J'q' itself or, when that is small, to |J| |qd|^2.
    """
    crane, q = cq
    qd = qd_scale * data.draw(angles(crane.n_joints, -1.0, 1.0))
    h = 1e-6
    ref = (jacobian(crane, q + h * qd) - jacobian(crane, q - h * qd)) / (2 * h) @ qd
    got = jdot_qdot(crane, q, qd)
    scale = max(float(np.linalg.norm(ref)), float(np.linalg.norm(jacobian(crane, q)) * (qd @ qd)))
    assert np.linalg.norm(got - ref) <= 1e-6 * scale + 1e-12


@PROPERTY
@given(cq=crane_and_q(ANY_CRANE), data=st.data())
def test_tcp_acceleration_is_j_qdd_plus_jdot_qdot(
    cq: tuple[Crane, Arr], data: st.DataObject
) -> None:
    """Eq. (15) against the second difference of FK along q(t) = q + qd t + qdd t^2 / 2."""
    crane, q = cq
    qd = data.draw(angles(crane.n_joints, -1.0, 1.0))
    qdd = data.draw(angles(crane.n_joints, -1.0, 1.0))
    h = 1e-4

    def r(t: float) -> Arr:
        return tcp_position(crane, q + qd * t + 0.5 * qdd * t * t)

    a_fd = (r(h) - 2 * r(0.0) + r(-h)) / h**2
    a = jacobian(crane, q) @ qdd + jdot_qdot(crane, q, qd)
    scale = np.linalg.norm(jacobian(crane, q)) * (1.0 + qd @ qd + np.linalg.norm(qdd))
    # the second difference's own rounding error: about 4 eps |r| / h^2
    rounding = 4 * np.finfo(float).eps * (1.0 + np.linalg.norm(r(0.0))) / h**2
    assert np.linalg.norm(a - a_fd) <= 1e-6 * scale + rounding


@PROPERTY
@given(
    cq=crane_and_q(PRESET_OR_KNUCKLE),
    amp=st.lists(st.floats(0.002, 0.01), min_size=3, max_size=3),
    omega=st.lists(st.floats(1.0, 3.0), min_size=3, max_size=3),
    phase=st.lists(st.floats(-np.pi, np.pi), min_size=3, max_size=3),
)
def test_joint_trajectory_matches_finite_differences_of_ik(
    cq: tuple[Crane, Arr], amp: list[float], omega: list[float], phase: list[float]
) -> None:
    """Eqs. (26)-(27) against 4th-order central differences of IK on a fine grid.

    r(t) = r0 + A (sin(w t + phi) - sin(phi)) per axis, t in [0, 0.3] s, |A| <= 1 % of the reach
    (so |r - r0| <= 3.5 %), around a pose r0 = FK(q) at least 10 % of the reach away from the
    slew axis and the workspace boundary (either side of the slew axis).
    """
    crane, q = cq
    pose = arm_pose(crane, q)
    assume(pose.safe(0.1))
    A = np.array(amp) * pose.scale
    w, ph = np.array(omega), np.array(phase)
    dt = 1e-3
    t = np.arange(301) * dt
    arg = w * t[:, None] + ph
    r = tcp_position(crane, q) + A * (np.sin(arg) - np.sin(ph))
    v = A * w * np.cos(arg)
    a = -A * w**2 * np.sin(arg)
    jt = joint_trajectory(crane, t, r, v, a, q)

    qs = ik_path(crane, r, q)  # IK on the fine grid
    np.testing.assert_allclose(qs, jt.q, atol=0)
    np.testing.assert_allclose(qs[0], q, atol=1e-9)
    qd_fd = (-qs[4:] + 8 * qs[3:-1] - 8 * qs[1:-3] + qs[:-4]) / (12 * dt)
    qdd_fd = (-qs[4:] + 16 * qs[3:-1] - 30 * qs[2:-2] + 16 * qs[1:-3] - qs[:-4]) / (12 * dt**2)
    # the differences amplify the IK's own rounding (~1e-14 rad) by 18/12 / dt and 64/12 / dt^2
    ik_eps = 1e-14
    assert np.abs(jt.qd[2:-2] - qd_fd).max() <= 1e-6 * np.abs(jt.qd).max() + 1.5 * ik_eps / dt
    assert np.abs(jt.qdd[2:-2] - qdd_fd).max() <= (
        1e-6 * np.abs(jt.qdd).max() + 5.4 * ik_eps / dt**2
    )


def test_joint_trajectory_realises_the_cartesian_path() -> None:
    r_a = tcp_position(PAPER, Q_A)
    t, r, v, a = quintic_line(r_a, r_a + MOVE_CORRECTED, 3.0, 301)
    jt = joint_trajectory(PAPER, t, r, v, a, Q_A)
    assert jt.q.shape == jt.qd.shape == jt.qdd.shape == (301, 3)
    assert jt.joint_names == ("slew", "boom", "jib")
    np.testing.assert_allclose(tcp_position(PAPER, jt.q), r, atol=1e-12)
    J = jacobian(PAPER, jt.q)
    np.testing.assert_allclose(np.einsum("nij,nj->ni", J, jt.qd), v, atol=1e-12)
    acc = np.einsum("nij,nj->ni", J, jt.qdd) + jdot_qdot(PAPER, jt.q, jt.qd)
    np.testing.assert_allclose(acc, a, atol=1e-11)
    np.testing.assert_allclose(jt.qd[[0, -1]], 0.0, atol=1e-15)  # rest to rest
    np.testing.assert_allclose(jt.qdd[[0, -1]], 0.0, atol=1e-14)
    assert jt.limit_violations(PAPER) == []
    jt.check_limits(PAPER)


@pytest.mark.parametrize(
    ("crane", "q_deg", "direction"),
    [
        (PAPER, (-50.0, 60.0, -60.0), (-1.0, 2.0, 0.0)),
        (PAPER, (170.0, 50.0, 60.0), (-0.3, 0.2, -1.0)),  # the slew near pi, down
        (OFFSHORE, (-179.0, 30.0, -40.0), (0.0, 1.0, 0.0)),  # the slew crosses +-180 deg
    ],
)
def test_line_joint_trajectory_is_joint_trajectory_of_the_line(
    crane: Crane, q_deg: tuple[float, float, float], direction: tuple[float, float, float]
) -> None:
    """The compiled pass along a line gives joint_trajectory's values of the same line to the
    bit (the branch of q_start, unwrapped, shifted to q_start's turn)."""
    from antiswing.models.kinematics import line_joint_trajectory

    q0 = np.radians(q_deg)
    r0 = tcp_position(crane, q0)
    u = np.asarray(direction) / np.linalg.norm(direction)
    prof = Quintic(0.8, 2.0)
    t = np.linspace(0.0, 2.0, 257)
    ev = prof.evaluate(t)
    s, sd, sdd = ev.s, ev.sd, ev.sdd
    ref = joint_trajectory(crane, t, r0 + s[:, None] * u, sd[:, None] * u, sdd[:, None] * u, q0)
    got = line_joint_trajectory(crane, t, r0, u, s, sd, sdd, q0)
    for name in ("t", "q", "qd", "qdd", "r", "v", "a", "det_J"):
        np.testing.assert_array_equal(getattr(got, name), getattr(ref, name))
    turn = line_joint_trajectory(crane, t, r0, u, s, sd, sdd, q0 + 2 * np.pi)
    np.testing.assert_allclose(turn.q, ref.q + 2 * np.pi, rtol=0, atol=1e-12)  # q_start's turn
    with pytest.raises(UnreachableError, match="outside the workspace"):
        line_joint_trajectory(crane, t, r0, u, 100.0 * s, sd, sdd, q0)


def _two_passes(
    crane: Crane, path: tuple[Arr, ...], r0: Arr, u: Arr, q0: Arr, grid: tuple[Arr, ...],
    stride: int, half: float,
) -> tuple[JointTrajectory, JointTrajectory]:  # fmt: skip
    """The refined line's two passes as separate calls joined by numpy (as the planner had it)."""
    from antiswing.models.kinematics import line_joint_trajectory

    t, s, sd, sdd = path
    first = line_joint_trajectory(crane, t, r0, u, s, sd, sdd, q0)
    fine = _numpy_peak_windows(first.t, first.q, first.qd, first.qdd, grid[0], stride, half)
    if fine.size == 0:
        return first, first
    nearest = np.minimum(np.searchsorted(first.t, grid[0][fine]), first.t.size - 1)
    gt, gs, gsd, gsdd = (y[fine] for y in grid)
    second = line_joint_trajectory(crane, gt, r0, u, gs, gsd, gsdd, first.q[nearest[0]])
    turns = np.rint((first.q[nearest] - second.q) / (2 * np.pi))
    joined = {
        name: np.concatenate([getattr(first, name), getattr(second, name)])
        for name in ("t", "q", "qd", "qdd", "r", "v", "a", "det_J")
    }
    joined["q"] = np.concatenate([first.q, second.q + 2 * np.pi * turns])
    return first, JointTrajectory(**joined, joint_names=first.joint_names)


@pytest.mark.parametrize(
    ("crane", "q_deg", "direction", "every", "stride"),
    [
        (PAPER, (-50.0, 60.0, -60.0), (-1.0, 2.0, 0.0), 10, 10),
        (PAPER, (170.0, 50.0, 60.0), (-0.3, 0.2, -1.0), 7, 10),  # the slew near pi, down
        (OFFSHORE, (-179.0, 30.0, -40.0), (0.0, 1.0, 0.0), 10, 10),  # the slew crosses pi
        (PAPER, (-50.0, 60.0, -60.0), (-1.0, 2.0, 0.0), 1, 1),  # all coarse: no windows
    ],
)
def test_refined_line_is_its_two_passes_joined(
    crane: Crane, q_deg: tuple[float, float, float], direction: tuple[float, float, float],
    every: int, stride: int,
) -> None:  # fmt: skip
    """The limit check's compiled call along a line (both passes joined) gives the values of
    line_joint_trajectory along the samples, then along the grid around their peaks from the
    first pass's branch, joined by numpy, to the bit; and their errors in their order."""
    from antiswing.models.kinematics import refined_line_joint_trajectory

    q0 = np.radians(q_deg)
    r0 = tcp_position(crane, q0)
    u = np.asarray(direction) / np.linalg.norm(direction)
    tg = np.linspace(0.0, 2.0, 2001)
    ev = Quintic(0.8, 2.0).evaluate(tg)
    grid = (tg, ev.s, ev.sd, ev.sdd)
    k = np.unique(np.r_[np.arange(0, tg.size, every), tg.size - 1])
    path = tuple(np.ascontiguousarray(y[k]) for y in grid)
    half = stride * (tg[1] - tg[0]) * (1 + 1e-9)
    got = refined_line_joint_trajectory(crane, path, r0, u, q0, grid, stride, half)
    want = _two_passes(crane, path, r0, u, q0, grid, stride, half)
    assert (got.first is got.both) == (want[0] is want[1]) == (stride == 1)
    for g, w in zip(got, want, strict=True):
        for name in ("t", "q", "qd", "qdd", "r", "v", "a", "det_J"):
            np.testing.assert_array_equal(getattr(g, name), getattr(w, name))
    # the errors: of the first pass, then of the grid samples around its peaks
    far = (grid[0], 100.0 * grid[1], grid[2], grid[3])  # the grid leaves the workspace
    nan = tuple(y.copy() for y in grid)
    nan[3][:] = np.nan  # (a grid sample is not finite)
    bad_path = (path[0], 100.0 * path[1], path[2], path[3])
    for p, gr, err in ((path, far, UnreachableError), (path, nan, ValueError),
                       (bad_path, grid, UnreachableError)):  # fmt: skip
        if stride == 1 and p is path:
            continue  # (no grid sample is read)
        with pytest.raises(err) as want_err:
            _two_passes(crane, p, r0, u, q0, gr, stride, half)
        with pytest.raises(err) as got_err:
            refined_line_joint_trajectory(crane, p, r0, u, q0, gr, stride, half)
        assert str(got_err.value) == str(want_err.value)


def test_refined_line_raises_the_singular_pose_of_either_pass() -> None:
    """A singular pose is the first pass's error where the line's samples pass it, else that
    of the grid samples around their peaks (here a grid that reaches the slew axis there)."""
    from antiswing.models.kinematics import refined_line_joint_trajectory

    r0 = tcp_position(PAPER, Q_A)
    end = np.array([0.0, 0.0, 3.0])  # on the slew axis: singular
    u = (end - r0) / np.linalg.norm(end - r0)
    tg = np.linspace(0.0, 2.0, 2001)
    ev = Quintic(float(np.linalg.norm(end - r0)), 2.0).evaluate(tg)
    k = np.arange(0, 1501, 10)  # the line's samples up to t = 1.5 s: short of the axis
    path = (tg[k], ev.s[k], ev.sd[k], ev.sdd[k])
    c = ev.s[-1] / ev.s[1500]  # a grid that reaches the axis at t = 1.5 s
    half = 10 * (tg[1] - tg[0]) * (1 + 1e-9)
    for p, grid, when in (
        ((tg, ev.s, ev.sd, ev.sdd), (tg, ev.s, ev.sd, ev.sdd), r"t = 2\.000 s"),  # the line's
        (path, (tg, c * ev.s, c * ev.sd, c * ev.sdd), r"t = 1\.(499|501) s"),  # the grid's
    ):
        with pytest.raises(SingularPoseError, match=when) as got:
            refined_line_joint_trajectory(PAPER, p, r0, u, Q_A, grid, 10, half)
        with pytest.raises(SingularPoseError) as want:
            _two_passes(PAPER, p, r0, u, Q_A, grid, 10, half)
        assert str(got.value) == str(want.value)


# ----------------------------------------------------------------------------------------------
# error paths
# ----------------------------------------------------------------------------------------------


def test_compiled_unwrap_is_numpys() -> None:
    """The IK path's compiled unwrap gives np.unwrap's angles to the bit (jumps of every size,
    exact multiples of pi included)."""
    from antiswing.models.kinematics import _unwrap_rows

    rng = np.random.default_rng(5)
    q = np.cumsum(rng.normal(0.0, 2.5, (400, 3)), axis=0)
    q[::17] = np.pi * rng.integers(-3, 4, (q[::17].shape[0], 3))
    q = (q + np.pi) % (2 * np.pi) - np.pi
    q[200:210, 0] = 0.5 * np.pi * (-1.0) ** np.arange(10)  # steps of exactly +-pi
    got = q.copy()
    _unwrap_rows(got)
    np.testing.assert_array_equal(got, np.unwrap(q, axis=0))


def _numpy_peak_windows(
    t: Arr, q: Arr, qd: Arr, qdd: Arr, grid_t: Arr, stride: int, half: float
) -> NDArray[np.intp]:
    """The limit check's windows written with numpy (as the planner had them)."""
    n = grid_t.size
    peaks = sorted(
        {
            *np.argmax(q, axis=0).tolist(),
            *np.argmin(q, axis=0).tolist(),
            *np.argmax(np.abs(qd), axis=0).tolist(),
            *np.argmax(np.abs(qdd), axis=0).tolist(),
        }
    )
    t_peak = t[peaks][:, None]
    lo = np.searchsorted(grid_t, t_peak - half) - 1
    win = np.minimum(np.maximum(lo + np.arange(2 * stride + 4), 0), n - 1)
    take = np.zeros(n, dtype=bool)
    take[win[np.abs(grid_t[win] - t_peak) < half]] = True
    coarse = np.arange(0, n, stride)
    take[coarse] = False
    take[n - 1] = False
    return np.flatnonzero(take)


@pytest.mark.parametrize("seed", range(6))
def test_compiled_peak_windows_are_numpys(seed: int) -> None:
    """The limit check's compiled windows around each joint's peaks are numpy's argmax, argmin,
    searchsorted and masks: ties (the first peak), NaNs (the first NaN), peaks at the ends,
    off-grid peak times, strides from 1 up."""
    from antiswing.models.kinematics import _peak_windows

    rng = np.random.default_rng(seed)
    n, stride = int(rng.integers(5, 400)), int(rng.integers(1, 15))
    dt = float(rng.uniform(1e-4, 1e-2))
    grid_t = np.arange(n) * dt
    m = int(rng.integers(1, 60))
    t = np.sort(rng.uniform(0.0, grid_t[-1], m))
    if seed % 2:  # on the grid, the first and last included
        t = grid_t[np.unique(np.r_[0, rng.integers(0, n, m), n - 1])]
    q, qd, qdd = (rng.normal(size=(t.size, 3)).round(1) for _ in range(3))  # ties
    if seed == 3:
        q[t.size // 2, 1] = np.nan
        qdd[-1, 2] = np.nan
    if seed == 4:
        qd[:] = 0.0
    half = stride * dt * (1 + 1e-9)
    got = _peak_windows(t, q, qd, qdd, grid_t, stride, half)
    np.testing.assert_array_equal(got, _numpy_peak_windows(t, q, qd, qdd, grid_t, stride, half))


def test_unreachable_error_is_a_value_error() -> None:
    assert issubclass(UnreachableError, ValueError)
    assert issubclass(SingularPoseError, ValueError)
    assert issubclass(LimitViolationError, ValueError)


@settings(max_examples=200, deadline=None)
@given(
    crane=st.sampled_from([PAPER, OFFSHORE]),
    slew=st.floats(-np.pi, np.pi),
    elev=st.floats(np.radians(-60), np.radians(90)),
    beyond=st.floats(1e-3, 10.0),
)
def test_distance_outside_beyond_full_stretch(
    crane: Crane, slew: float, elev: float, beyond: float
) -> None:
    """A target ``beyond`` m past the fully stretched arm (pointing outward) is that far out.

    The reach of joint 2 is boom + effective jib, l2 + sqrt(l3^2 + l4^2), computed here from the
    preset's lengths; the workspace is the solid of revolution of an annulus about joint 2.
    """
    lengths = {"paper": (0.35, 0.83, 1.16, 0.25, 2.27), "offshore": (1.5, 6.0, 12.0, 1.0, 10.0)}
    l0, l1, l2, l3, l4 = lengths[crane.name]
    reach = l2 + np.hypot(l3, l4)
    rho = reach + beyond
    X, Z = l0 + rho * np.cos(elev), l1 + rho * np.sin(elev)  # outward from the slew axis
    target = np.array([-X * np.cos(slew), X * np.sin(slew), Z])
    with pytest.raises(UnreachableError, match="outside the workspace") as info:
        ik(crane, target)
    assert info.value.distance_outside == pytest.approx(beyond, abs=1e-9)
    assert f"{beyond:.4g} m outside" in str(info.value)
    # just inside full stretch is fine
    rho_in = reach - 1e-6
    X, Z = l0 + rho_in * np.cos(elev), l1 + rho_in * np.sin(elev)
    inside = np.array([-X * np.cos(slew), X * np.sin(slew), Z])
    q_in = ik(crane, inside, q_near=[slew, 0.0, 0.0], within_limits=False)  # reach+ side
    np.testing.assert_allclose(tcp_position(crane, q_in), inside, atol=1e-9)


def test_unreachable_message_and_distance_for_each_api() -> None:
    reach = L2 + np.hypot(L3, L4)
    target = np.array([-L0 - reach - 0.5, 0.0, L1])  # horizontal, 0.5 m past full stretch
    for call in (
        lambda: ik(PAPER, target),
        lambda: ik_all(PAPER, np.stack([tcp_position(PAPER, Q_A), target])),
        lambda: ik_path(PAPER, np.stack([tcp_position(PAPER, Q_A), target]), Q_A),
    ):
        with pytest.raises(UnreachableError, match=r"is 0\.5 m outside the workspace") as info:
            call()
        assert info.value.distance_outside == pytest.approx(0.5, abs=1e-12)
        assert "'paper'" in str(info.value)


def test_ik_rejects_bad_input() -> None:
    with pytest.raises(ValueError, match="finite"):
        ik(PAPER, [np.nan, 0.0, 1.0])
    with pytest.raises(ValueError, match="q_near"):
        ik(PAPER, tcp_position(PAPER, Q_A), q_near=[0.0, 0.0])
    with pytest.raises(ValueError, match="shape"):
        ik_all(PAPER, [1.0, 2.0])
    with pytest.raises(ValueError, match="3-joint"):
        ik(FOUR, tcp_position(PAPER, Q_A))
    not_knuckle = Crane.from_axes(
        "tilted",
        [[0, 0, 1], [0, 1, 0], [1, 0, 0]],
        [[0, 0, 0], [0, 0, 1], [0, 0, 2]],
        np.eye(4),
        q_min=[-1.0] * 3,
        q_max=[1.0] * 3,
        qd_max=[1.0] * 3,
        qdd_max=[1.0] * 3,
    )
    with pytest.raises(ValueError, match="knuckle-boom layout"):
        ik(not_knuckle, [1.0, 0.0, 1.0])
    with pytest.raises(ValueError, match="shape"):
        jdot_qdot(PAPER, Q_A, np.zeros((2, 3)))
    with pytest.raises(ValueError, match="shape"):
        fk(PAPER, [0.0, 1.0])


def test_ik_default_q_near_is_zero() -> None:
    r = tcp_position(PAPER, [0.1, 0.2, 0.3])
    np.testing.assert_allclose(ik(PAPER, r), [0.1, 0.2, 0.3], atol=1e-12)


def _path_to(end: Arr, n: int = 401) -> tuple[Arr, Arr, Arr, Arr]:
    r_a = tcp_position(PAPER, Q_A)
    return quintic_line(r_a, end, 3.0, n)


def test_path_onto_the_slew_axis_is_singular() -> None:
    end = np.array([0.0, 0.0, 3.0])  # on the slew axis, reachable: joint 2 is 2.2 m away
    tcp = tcp_position(PAPER, ik(PAPER, end, Q_A))
    np.testing.assert_allclose(tcp, end, atol=1e-12)
    t, r, v, a = _path_to(end)
    with pytest.raises(SingularPoseError, match=r"near a singular pose at t = 3\.000 s") as info:
        joint_trajectory(PAPER, t, r, v, a, Q_A)
    assert "|det J|" in str(info.value)
    # the part of the path short of the axis is fine
    keep = np.hypot(r[:, 0], r[:, 1]) > 0.1
    joint_trajectory(PAPER, t[keep], r[keep], v[keep], a[keep], Q_A)


def test_path_to_full_stretch_is_singular() -> None:
    reach = L2 + np.hypot(L3, L4)
    u = np.array([-np.cos(np.radians(30)), 0.0, np.sin(np.radians(30))])
    j2 = np.array([-L0, 0.0, L1])
    t, r, v, a = quintic_line(j2 + 3.0 * u, j2 + reach * u, 2.0, 201)
    q0 = ik(PAPER, r[0])
    assert abs(np.linalg.det(jacobian(PAPER, q0))) > 100 * singular_threshold(PAPER)
    with pytest.raises(SingularPoseError, match="singular pose"):
        joint_trajectory(PAPER, t, r, v, a, q0)


def test_singular_threshold() -> None:
    assert SINGULAR_DET_TOL == 1e-3
    reach = L2 + np.hypot(L3, L4)
    assert singular_threshold(PAPER) == pytest.approx(1e-3 * reach**3, rel=1e-12)
    assert singular_threshold(PAPER) == pytest.approx(0.0408, abs=1e-4)


def test_joint_trajectory_rejects_mismatched_samples() -> None:
    t, r, v, a = _path_to(tcp_position(PAPER, Q_A) + MOVE_CORRECTED, 11)
    with pytest.raises(ValueError, match="same number of samples"):
        joint_trajectory(PAPER, t[:-1], r, v, a, Q_A)


def test_limit_violations_speed_and_acceleration() -> None:
    r_a = tcp_position(PAPER, Q_A)
    jt = joint_trajectory(PAPER, *quintic_line(r_a, r_a + MOVE_CORRECTED, 0.5, 501), Q_A)
    bad = jt.limit_violations(PAPER)
    assert len(bad) == 6  # speed and acceleration of each of the three joints
    for name in ("slew", "boom", "jib"):
        assert any(f"joint {name} reaches speed" in b for b in bad)
        assert any(f"joint {name} reaches acceleration" in b for b in bad)
    peak = np.degrees(np.abs(jt.qd[:, 0]).max())
    assert f"reaches speed {peak:.2f} deg/s, above its limit 120.00 deg/s" in bad[0]
    with pytest.raises(LimitViolationError, match=r"joint slew .*\(and 5 more\)"):
        jt.check_limits(PAPER)


def test_limit_violations_position() -> None:
    narrow = knuckle_boom(
        "narrow",
        L0,
        L1,
        L2,
        L3,
        L4,
        q_min_deg=(-60.0, -90.0, -160.0),
        q_max_deg=(0.0, 110.0, 160.0),
        qd_max_deg_s=(120.0,) * 3,
        qdd_max_deg_s2=(600.0,) * 3,
    )
    r_a = tcp_position(narrow, Q_A)
    jt = joint_trajectory(narrow, *quintic_line(r_a, r_a + MOVE_CORRECTED, 3.0, 301), Q_A)
    bad = jt.limit_violations(narrow)
    assert len(bad) == 1
    assert bad[0].startswith("joint slew moves over [-50.00, 31.28] deg")
    assert "outside its range [-60.00, 0.00] deg" in bad[0]
    with pytest.raises(LimitViolationError, match="joint slew moves over") as info:
        jt.check_limits(narrow)
    assert "more)" not in str(info.value)


# ----------------------------------------------------------------------------------------------
# Crane validation
# ----------------------------------------------------------------------------------------------


def _crane_kwargs(**over: Any) -> dict[str, Any]:
    kw: dict[str, Any] = {
        "name": "c",
        "Slist": np.array(PAPER.Slist),
        "M": np.array(PAPER.M),
        "q_min": np.array(PAPER.q_min),
        "q_max": np.array(PAPER.q_max),
        "qd_max": np.array(PAPER.qd_max),
        "qdd_max": np.array(PAPER.qdd_max),
    }
    kw.update(over)
    return kw


def _with(key: str, fn: Callable[[Arr], None]) -> dict[str, Any]:
    kw = _crane_kwargs()
    arr = np.array(kw[key], dtype=float)
    fn(arr)
    kw[key] = arr
    return kw


def _set(idx: tuple[int, ...] | int, val: float) -> Callable[[Arr], None]:
    def f(a: Arr) -> None:
        a[idx] = val

    return f


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        (_with("Slist", _set((0, 1), 2.0)), "unit vector"),  # |w2| != 1
        (_crane_kwargs(Slist=np.array(PAPER.Slist) * 1.001), "unit vector"),
        (_crane_kwargs(Slist=np.zeros((5, 3))), r"shape \(6, n\)"),
        (_crane_kwargs(Slist=np.zeros((6, 0))), r"shape \(6, n\)"),
        (_crane_kwargs(Slist=np.zeros(6)), r"shape \(6, n\)"),
        (_with("Slist", _set((3, 0), np.nan)), "finite"),
        (_crane_kwargs(M=np.eye(3)), "4x4"),
        (_with("M", _set((0, 3), np.inf)), "finite 4x4"),
        (_with("M", _set((0, 0), 2.0)), "rotation matrix"),
        (_crane_kwargs(M=np.diag([1.0, 1.0, -1.0, 1.0])), "rotation matrix"),
        (_with("M", _set((3, 0), 1.0)), "last row"),
        (_crane_kwargs(q_min=np.zeros(2)), "q_min must have 3 entries"),
        (_crane_kwargs(qdd_max=np.ones(4)), "qdd_max must have 3 entries"),
        (_with("q_min", _set(1, np.nan)), "q_min must not contain NaN"),
        (_with("qd_max", _set(2, np.nan)), "qd_max must not contain NaN"),
        (_crane_kwargs(q_min=np.zeros(3), q_max=np.zeros(3)), "q_min must be smaller"),
        (_crane_kwargs(q_min=np.ones(3), q_max=np.zeros(3)), "q_min must be smaller"),
        (_crane_kwargs(qd_max=np.array([1.0, 0.0, 1.0])), "positive"),
        (_crane_kwargs(qdd_max=-np.ones(3)), "positive"),
        (_crane_kwargs(link_points=np.zeros((2, 3))), "link_points"),
        (_crane_kwargs(joint_names=("a", "a", "b")), "distinct"),
        (_crane_kwargs(joint_names=("a", "b")), "distinct"),
    ],
)
def test_crane_rejects_bad_input(kwargs: dict[str, Any], match: str) -> None:
    with pytest.raises(ValueError, match=match):
        Crane(**kwargs)


def test_crane_from_axes_rejects_mismatched_shapes() -> None:
    with pytest.raises(ValueError, match=r"shape \(n, 3\)"):
        Crane.from_axes(
            "x",
            np.zeros((3, 3)),
            np.zeros((2, 3)),
            np.eye(4),
            q_min=[-1.0] * 3,
            q_max=[1.0] * 3,
            qd_max=[1.0] * 3,
            qdd_max=[1.0] * 3,
        )


def test_crane_is_immutable_and_defaults() -> None:
    c = Crane(**_crane_kwargs())
    assert c.n_joints == 3
    assert c.joint_names == ("slew", "boom", "jib")
    assert FOUR.joint_names == ("slew", "boom", "jib", "wrist")
    # default link points: closest point of each axis to the origin, so on the axis
    np.testing.assert_allclose(np.cross(c.Slist[:3].T, c.link_points), -c.Slist[3:].T, atol=1e-15)
    with pytest.raises(ValueError, match="read-only"):
        c.Slist[0, 0] = 1.0
    with pytest.raises(ValueError, match="read-only"):
        c.q_max[0] = 1.0
    two = {"q_min": -np.ones(2), "q_max": np.ones(2), "qd_max": np.ones(2), "qdd_max": np.ones(2)}
    generic = Crane(**_crane_kwargs(Slist=np.array(FOUR.Slist)[:, :2], **two))
    assert generic.joint_names == ("joint1", "joint2")


def test_fused_joint_rates_match_the_vectorised_jacobian_and_jdot() -> None:
    """joint_trajectory's compiled pass agrees with jacobian() and jdot_qdot()."""
    from antiswing.models.kinematics import jdot_qdot

    rng = np.random.default_rng(7)
    q_a = np.radians([-50.0, 60.0, -60.0])
    q = q_a + rng.uniform(-0.3, 0.3, (200, 3))
    r = tcp_position(PAPER, q)
    v = rng.normal(size=(200, 3))
    a = rng.normal(size=(200, 3))
    jt = joint_trajectory(PAPER, np.arange(200.0), r, v, a, q[0])
    np.testing.assert_allclose(jt.q, q, atol=1e-9)
    J = jacobian(PAPER, jt.q)
    np.testing.assert_allclose(np.linalg.det(J), jt.det_J, rtol=1e-12)
    np.testing.assert_allclose(np.einsum("nij,nj->ni", J, jt.qd), v, atol=1e-10)
    acc = np.einsum("nij,nj->ni", J, jt.qdd) + jdot_qdot(PAPER, jt.q, jt.qd)
    np.testing.assert_allclose(acc, a, atol=1e-9)


# ----------------------------------------------------------------------------------------------
# ik keeps to the joint ranges; ik_all gives every branch (issue 8, adversarial 5)
# ----------------------------------------------------------------------------------------------


def test_ik_refuses_a_target_reached_only_outside_the_ranges() -> None:
    """(0, 0, 2.24) is reachable, but every branch needs the boom beyond [-90, 110] deg."""
    r = np.array([0.0, 0.0, 2.24])
    sols = ik_all(PAPER, r).q[:, 0]
    reach = np.all(np.isfinite(sols), axis=1)
    assert reach.any()
    np.testing.assert_allclose(
        tcp_position(PAPER, sols[reach]), np.tile(r, (reach.sum(), 1)), atol=1e-9
    )
    boom = np.degrees(sols[reach, 1])
    assert np.all((boom < -90.0) | (boom > 110.0))
    assert np.any(np.isclose(boom, 135.403, atol=1e-3))  # ik_all is unchanged: every branch
    with pytest.raises(LimitViolationError, match=r"no IK branch .* boom = 135\.4 deg"):
        ik(PAPER, r)
    q = ik(PAPER, r, within_limits=False)  # the old behaviour, on request
    np.testing.assert_allclose(tcp_position(PAPER, q), r, atol=1e-9)


def _within(crane: Crane, q: Arr) -> bool:
    return bool(np.all(q >= crane.q_min - 1e-9) and np.all(q <= crane.q_max + 1e-9))


@settings(max_examples=300, deadline=None)
@given(
    crane=st.sampled_from([PAPER, OFFSHORE]),
    u=st.lists(st.floats(0.0, 1.0), min_size=3, max_size=3),
    near=st.lists(st.floats(-1e3, 1e3), min_size=3, max_size=3),
)
def test_ik_answers_within_the_ranges_for_any_q_near(
    crane: Crane, u: list[float], near: list[float]
) -> None:
    """For q drawn within the ranges, ik(fk(q)) is within the ranges and reaches the target,
    whatever q_near (even 1e3 rad away: no unwrapped angles); with q_near = q it is q."""
    q = crane.q_min + np.array(u) * (crane.q_max - crane.q_min)
    r = tcp_position(crane, q)
    assume(np.hypot(r[0], r[1]) > 1e-3)  # off the slew axis, where q1 is undefined
    got = ik(crane, r, q_near=near)
    assert _within(crane, got)
    np.testing.assert_allclose(tcp_position(crane, got), r, atol=1e-8)
    np.testing.assert_allclose(ik(crane, r, q_near=q), q, atol=1e-8)


def test_tcp_motion_is_fk_jacobian_and_jdot_qdot() -> None:
    """The compiled forward pass against the numpy functions (and FK by finite differences)."""
    from antiswing.models.cranes import offshore_crane, paper_crane
    from antiswing.models.kinematics import jacobian, jdot_qdot, tcp_motion

    rng = np.random.default_rng(7)
    for crane in (paper_crane(), offshore_crane()):
        q = rng.uniform(-1.5, 1.5, (50, 3))
        qd, qdd = rng.normal(size=(50, 3)), rng.normal(size=(50, 3))
        m = tcp_motion(crane, q, qd, qdd)
        np.testing.assert_allclose(m.r, tcp_position(crane, q), atol=1e-12)
        J = jacobian(crane, q)
        np.testing.assert_allclose(m.v, np.einsum("nij,nj->ni", J, qd), atol=1e-11)
        a = np.einsum("nij,nj->ni", J, qdd) + jdot_qdot(crane, q, qd)
        np.testing.assert_allclose(m.a, a, atol=1e-10)
        h = 1e-6
        fd = (tcp_position(crane, q + h * qd) - tcp_position(crane, q - h * qd)) / (2 * h)
        np.testing.assert_allclose(m.v, fd, atol=1e-7)


def test_the_refined_line_refuses_a_grid_it_cannot_read() -> None:
    """Columns of different lengths, an empty grid, a stride < 1 or a window <= 0: one-line
    errors before the compiled pass reads anything."""
    crane = paper_crane()
    q = np.radians([[-50.0, 60.0, -60.0], [-49.0, 60.0, -60.0]])
    r = tcp_position(crane, q)
    t, zero = np.arange(2.0), np.zeros(2)
    line = (t, t, zero, zero)
    args = (crane, line, r[0], r[1] - r[0], q[0])
    refined_line_joint_trajectory(*args, line, 1, 0.5)  # fits
    with pytest.raises(ValueError, match="one length"):
        refined_line_joint_trajectory(*args, (t, t[:1], zero, zero), 1, 0.5)
    empty = np.zeros(0)
    with pytest.raises(ValueError, match="finite, at increasing times"):
        refined_line_joint_trajectory(*args, (empty, empty, empty, empty), 1, 0.5)
    with pytest.raises(ValueError, match="stride >= 1"):
        refined_line_joint_trajectory(*args, line, 0, 0.5)
    with pytest.raises(ValueError, match="half > 0"):
        refined_line_joint_trajectory(*args, line, 1, 0.0)
