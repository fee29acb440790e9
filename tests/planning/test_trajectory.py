"""World to base frame on a moving base, and joint references that compensate it."""

from __future__ import annotations

import math
from dataclasses import fields
from pathlib import Path

import numpy as np
import pytest

from antiswing.models.cranes import get_crane
from antiswing.models.kinematics import tcp_position
from antiswing.models.vessel import HarmonicMotion, Vessel
from antiswing.planning.trajectory import (
    BaseFramePath,
    WorldTrajectory,
    joint_references,
    to_base_frame,
    to_world_frame,
    world_tcp,
)

VESSEL = Vessel(
    HarmonicMotion(
        np.array([0.05, 0.04, 0.08, math.radians(3), math.radians(2), math.radians(1.5)]),
        np.array([6.0, 7.0, 5.0, 8.0, 4.0, 9.0]),
        np.radians([0, 40, 80, 120, 160, 200]),
    ),
    crane_position=np.array([1.5, -0.5, 0.8]),
)


def _world_line(t: np.ndarray, r0: np.ndarray) -> WorldTrajectory:
    # a quintic of 1.5 m along (-1, 2, 0)/sqrt(5) over [0, 3] s
    u = np.array([-1.0, 2.0, 0.0]) / math.sqrt(5)
    x = np.clip(t / 3.0, 0, 1)
    s = 1.5 * (10 * x**3 - 15 * x**4 + 6 * x**5)
    sd = 1.5 / 3.0 * (30 * x**2 - 60 * x**3 + 30 * x**4)
    sdd = 1.5 / 9.0 * (60 * x - 180 * x**2 + 120 * x**3)
    return WorldTrajectory.along_line(t, r0, u, s, sd, sdd)


def test_base_frame_path_against_finite_differences() -> None:
    t = np.linspace(0.2, 2.8, 27)
    h = 1e-5
    r0 = np.array([1.0, 1.2, 0.9])
    paths = [to_base_frame(_world_line(tt, r0), VESSEL.base_state(tt)) for tt in (t, t + h, t - h)]
    p, pp, pm = paths
    np.testing.assert_allclose((pp.r - pm.r) / (2 * h), p.v, atol=1e-8)
    np.testing.assert_allclose((pp.v - pm.v) / (2 * h), p.a, atol=1e-6)
    # and back: b + R r_b is the world point
    np.testing.assert_allclose(VESSEL.base_state(t).to_world(p.r), _world_line(t, r0).r)


def test_still_base_changes_nothing() -> None:
    t = np.linspace(0.0, 3.0, 31)
    tr = _world_line(t, np.array([1.0, 1.2, 0.9]))
    p = to_base_frame(tr, Vessel().base_state(t))
    np.testing.assert_array_equal(p.r, tr.r)
    np.testing.assert_array_equal(p.v, tr.v)
    np.testing.assert_array_equal(p.a, tr.a)


def test_feedforward_references_hold_the_world_line() -> None:
    crane = get_crane("paper")
    q0 = np.radians([-50.0, 60.0, -60.0])
    t = np.linspace(0.0, 3.0, 3001)
    base = VESSEL.base_state(t)
    r_a = base.to_world(np.broadcast_to(tcp_position(crane, q0), (t.size, 3)))[0]
    tr = _world_line(t, r_a)
    jt = joint_references(crane, tr, q0, base=base)
    # independent check: forward kinematics and the base pose give back the world line
    rw = world_tcp(crane, jt.q, base)
    assert np.abs(rw - tr.r).max() < 1e-9
    # the joint speeds integrate to the joint angles, accelerations to the speeds
    dt = t[1] - t[0]
    np.testing.assert_allclose(np.gradient(jt.q, dt, axis=0)[1:-1], jt.qd[1:-1], atol=2e-5)
    np.testing.assert_allclose(np.gradient(jt.qd, dt, axis=0)[1:-1], jt.qdd[1:-1], atol=2e-4)
    # without the base, the same joints would carry the TCP off the line
    fixed = joint_references(crane, _world_line(t, tcp_position(crane, q0)), q0)
    off = np.linalg.norm(world_tcp(crane, fixed.q, base) - tr.r, axis=1).max()
    assert off > 0.05


def test_base_at_other_times_is_refused() -> None:
    t = np.linspace(0.0, 3.0, 31)
    with pytest.raises(ValueError, match="sampled at the trajectory"):
        to_base_frame(_world_line(t, np.ones(3)), VESSEL.base_state(t + 0.1))


def test_world_frame_inverts_the_base_frame() -> None:
    t = np.linspace(0.2, 2.8, 27)
    tr = _world_line(t, np.array([1.0, 1.2, 0.9]))
    base = VESSEL.base_state(t)
    back = to_world_frame(to_base_frame(tr, base), base)
    np.testing.assert_array_equal(back.t, tr.t)
    for a, b in ((back.r, tr.r), (back.v, tr.v), (back.a, tr.a)):
        np.testing.assert_allclose(a, b, rtol=0, atol=1e-12)


def test_world_frame_matches_finite_differences_of_the_world_tcp() -> None:
    # joints moving on their own (not compensating): the world TCP b + R FK(q), differenced
    crane = get_crane("paper")
    q0 = np.radians([-50.0, 60.0, -60.0])
    t = np.linspace(0.2, 2.8, 27)
    h = 1e-4

    def joints(tt: np.ndarray) -> BaseFramePath:
        jt = joint_references(crane, _world_line(tt, tcp_position(crane, q0)), q0)
        return BaseFramePath(jt.r, jt.v, jt.a)

    w = to_world_frame(joints(t), VESSEL.base_state(t))

    def tcp(tt: np.ndarray) -> np.ndarray:
        return world_tcp(
            crane,
            joint_references(crane, _world_line(tt, tcp_position(crane, q0)), q0).q,
            VESSEL.base_state(tt),
        )

    rp, rm, r = tcp(t + h), tcp(t - h), tcp(t)
    np.testing.assert_allclose(w.r, r, atol=1e-12)
    np.testing.assert_allclose((rp - rm) / (2 * h), w.v, atol=1e-7)
    np.testing.assert_allclose((rp - 2 * r + rm) / h**2, w.a, atol=2e-5)
    # the base's motion is in it: the world velocity differs from the base-frame one
    assert np.abs(w.v - joints(t).v).max() > 0.01


def test_world_frame_refuses_a_base_of_another_length() -> None:
    t = np.linspace(0.0, 3.0, 31)
    p = to_base_frame(_world_line(t, np.ones(3)), VESSEL.base_state(t))
    with pytest.raises(ValueError, match="one sample per row"):
        to_world_frame(p, VESSEL.base_state(t[:-1]))


def test_a_trajectory_checked_already_is_the_checked_one() -> None:
    # the planner's world trajectory of its joint references skips the checks they passed
    from antiswing.planning.planner import plan
    from antiswing.planning.scenario import load_scenario

    paper = Path(__file__).resolve().parents[2] / "examples" / "paper.toml"
    p = plan(load_scenario(paper), "exact")
    jt = p.joints
    checked = WorldTrajectory(t=jt.t, r=jt.r, v=jt.v, a=jt.a)
    for f in fields(WorldTrajectory):
        got, want = getattr(p.trajectory, f.name), getattr(checked, f.name)
        assert (got is None) == (want is None)
        if want is not None:
            np.testing.assert_array_equal(got, want)
            assert (got.dtype, got.shape) == (want.dtype, want.shape)
    assert p.trajectory.n_samples == checked.n_samples
