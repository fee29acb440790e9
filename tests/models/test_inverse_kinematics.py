"""Tests of antiswing.models.inverse_kinematics: the analytic IK of the knuckle-boom layout
(the paper's q_B, IK composed with FK, every branch, the joint ranges, unreachable targets).

The tests of the reach- branch, of unreachable branches and of an off-axis base origin pin
bugs that were found in the IK and fixed. Shared cases: ``kinematics_cases.py``.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from kinematics_cases import (
    FOUR,
    L0,
    L1,
    L2,
    L3,
    L4,
    MOVE_CORRECTED,
    MOVE_PRINTED,
    OFFSHORE,
    PAPER,
    PRESET_OR_KNUCKLE,
    PROPERTY,
    Q_A,
    Q_B_PRINTED_DEG,
    R_A_PRINTED,
    Arr,
    arm_pose,
    crane_and_q,
    general_knuckle,
    quintic_line,
)

from antiswing import (
    Crane,
    LimitViolationError,
    SingularPoseError,
    UnreachableError,
    ik,
    ik_all,
    jdot_qdot,
    joint_trajectory,
    tcp_position,
)
from antiswing.models.inverse_kinematics import SINGULAR_DET_TOL, ik_path, singular_threshold
from antiswing.models.kinematics import fk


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


def test_compiled_unwrap_is_numpys() -> None:
    """The IK path's compiled unwrap gives np.unwrap's angles to the bit (jumps of every size,
    exact multiples of pi included)."""
    from antiswing.models.inverse_kinematics import unwrap_rows

    rng = np.random.default_rng(5)
    q = np.cumsum(rng.normal(0.0, 2.5, (400, 3)), axis=0)
    q[::17] = np.pi * rng.integers(-3, 4, (q[::17].shape[0], 3))
    q = (q + np.pi) % (2 * np.pi) - np.pi
    q[200:210, 0] = 0.5 * np.pi * (-1.0) ** np.arange(10)  # steps of exactly +-pi
    got = q.copy()
    unwrap_rows(got)
    np.testing.assert_array_equal(got, np.unwrap(q, axis=0))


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


def test_singular_threshold() -> None:
    assert SINGULAR_DET_TOL == 1e-3
    reach = L2 + np.hypot(L3, L4)
    assert singular_threshold(PAPER) == pytest.approx(1e-3 * reach**3, rel=1e-12)
    assert singular_threshold(PAPER) == pytest.approx(0.0408, abs=1e-4)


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
