"""Tests of antiswing.models.joint_trajectory: Eqs. (26)-(27) along a path, the compiled pass
along a line and its refinement around the peaks, singular poses and joint limits.

Shared cases: ``kinematics_cases.py``.
"""

from __future__ import annotations

import re

import numpy as np
import pytest
from hypothesis import assume, given
from hypothesis import strategies as st
from kinematics_cases import (
    L0,
    L1,
    L2,
    L3,
    L4,
    MOVE_CORRECTED,
    OFFSHORE,
    PAPER,
    PRESET_OR_KNUCKLE,
    PROPERTY,
    Q_A,
    Arr,
    arm_pose,
    crane_and_q,
    quintic_line,
)
from numpy.typing import NDArray

from antiswing import (
    Crane,
    LimitViolationError,
    SingularPoseError,
    UnreachableError,
    ik,
    jacobian,
    jdot_qdot,
    joint_trajectory,
    paper_crane,
    tcp_position,
)
from antiswing.models.cranes import knuckle_boom
from antiswing.models.inverse_kinematics import ik_path, singular_threshold
from antiswing.models.joint_trajectory import JointTrajectory, refined_line_joint_trajectory
from antiswing.planning.profiles import Quintic


def test_det_j_along_corrected_move() -> None:
    r_a = tcp_position(PAPER, Q_A)
    jt = joint_trajectory(PAPER, *quintic_line(r_a, r_a + MOVE_CORRECTED, 3.0, 3001), Q_A)
    det = np.abs(jt.det_J)
    assert 1.9 < det.min() < 2.0  # geometry.md: 1.96
    assert 7.3 < det.max() < 7.5  # geometry.md: 7.4
    assert det.min() > 40 * singular_threshold(PAPER)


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
    from antiswing.models.joint_trajectory import line_joint_trajectory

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
    from antiswing.models.joint_trajectory import line_joint_trajectory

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
    from antiswing.models.joint_trajectory import refined_line_joint_trajectory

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
    from antiswing.models.joint_trajectory import refined_line_joint_trajectory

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
    from antiswing.models.joint_trajectory import peak_windows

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
    got = peak_windows(t, q, qd, qdd, grid_t, stride, half)
    np.testing.assert_array_equal(got, _numpy_peak_windows(t, q, qd, qdd, grid_t, stride, half))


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


def test_limit_violations_print_numbers_that_differ() -> None:
    """Issue 17 part 3.15: a limit of 0.001 deg/s was printed "0.00 deg/s", and a peak just past
    its limit as the limit itself."""
    import dataclasses

    r_a = tcp_position(PAPER, Q_A)
    jt = joint_trajectory(PAPER, *quintic_line(r_a, r_a + MOVE_CORRECTED, 5.0, 501), Q_A)
    peak = float(np.abs(jt.qd[:, 0]).max())
    tiny = dataclasses.replace(PAPER, qd_max=np.array([np.radians(0.001), 10.0, 10.0]))
    assert "above its limit 0.001 deg/s" in jt.limit_violations(tiny)[0]
    near = dataclasses.replace(PAPER, qd_max=np.array([peak * (1 - 1e-6), 10.0, 10.0]))
    got, limit = re.findall(
        r"speed (\S+) deg/s, above its limit (\S+) deg/s", jt.limit_violations(near)[0]
    )[0]
    assert got != limit
    assert float(got) > float(limit)
