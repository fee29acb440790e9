"""Tests of antiswing.models.kinematics: FK, the Jacobian, J'q' and their compiled pass, the
Crane's validation.

The property tests check the library against itself only where the check is independent
(finite differences of FK); modern_robotics is the independent implementation of the product
of exponentials and the space Jacobian. Shared cases: ``kinematics_cases.py``.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import modern_robotics as mr
import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from kinematics_cases import (
    ANY_CRANE,
    FOUR,
    PAPER,
    PROPERTY,
    Q_A,
    R_A_PRINTED,
    Arr,
    angles,
    crane_and_mr_q,
    crane_and_q,
    fd_jacobian,
    mr_fk_and_jacobian,
    serial_cranes,
)

from antiswing import (
    Crane,
    ik_all,
    jacobian,
    jdot_qdot,
    tcp_position,
)
from antiswing.models.kinematics import exp_twist, fk, skew


def test_fk_paper_point_a() -> None:
    r_a = tcp_position(PAPER, Q_A)
    np.testing.assert_allclose(r_a, R_A_PRINTED, atol=1e-3, rtol=0)
    # geometry.md's value to its 5 printed decimals
    np.testing.assert_allclose(r_a, [-1.03837, -1.23748, 1.66000], atol=6e-6, rtol=0)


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


def test_a_crane_refuses_a_winch_named_as_a_joint() -> None:
    """The winch (the exports' fourth joint where a plan hoists) is named apart from the joints."""
    from dataclasses import replace

    from antiswing.models.cranes import paper_crane

    crane = paper_crane()
    assert crane.winch_name == "winch"
    assert replace(crane, winch_name="hoist").winch_name == "hoist"
    for bad in ("boom", ""):
        with pytest.raises(ValueError, match="winch_name must be a name other than the joints'"):
            replace(crane, winch_name=bad)
