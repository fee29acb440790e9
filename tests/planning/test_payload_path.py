"""Tests of the ``payload`` method: the payload's 3-D path designed first, with hoisting.

The derivatives (paths, timing law, the TCP's ``v`` and ``a``) are held against finite
differences. Each plan is checked by the library's replay (joint references -> FK and Jacobian
-> the variable-length 3-D pendulum) and, for a few, by a second replay written out here: the
plan's joint references at 1 kHz, their TCP from forward kinematics, its acceleration from a
cubic spline of it, and the constrained pendulum integrated by scipy's ``solve_ivp``.
"""

from __future__ import annotations

import itertools
import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from numpy.typing import NDArray
from scipy.integrate import solve_ivp
from scipy.interpolate import CubicSpline

from antiswing.errors import AntiswingError, InfeasibleDurationError
from antiswing.models.kinematics import tcp_position
from antiswing.planning.paths import ArcPath, LinePath, TimingLaw, WaypointPath, compose
from antiswing.planning.payload_path import (
    PayloadMove,
    design_payload_move,
    references_of,
    replay_payload,
    tcp_from_payload,
)
from antiswing.planning.planner import Plan, plan
from antiswing.planning.scenario import scenario_from_dict
from antiswing.planning.trajectory import world_tcp

FloatArray = NDArray[np.float64]
REPO = Path(__file__).resolve().parents[2]
MM = 1e-3
SWING_DEG = 0.01


def payload_scenario(**move: Any) -> dict[str, Any]:
    """A ``payload`` scenario on the paper's crane (or ``crane="offshore"``, 8 m cable)."""
    crane = move.pop("crane", "paper")
    d: dict[str, Any] = {"crane": crane, "planner": {"method": "payload"}, "move": move}
    if crane == "offshore":
        d["start"] = {"q_deg": [-40.0, -20.0, 30.0]}
        d["payload"] = {"cable_length": 8.0}
    return d


def plan_of(**move: Any) -> Plan:
    return plan(scenario_from_dict(payload_scenario(**move)))


def assert_meets_objective(p: Plan) -> None:
    m = p.metrics
    assert m.payload_path_max_error_m is not None
    assert m.payload_path_max_error_m < MM
    assert m.final_position_error_m < MM
    assert m.residual_swing_deg < SWING_DEG
    assert p.success, p.message


# ----------------------------------------------------------------------------------------------
# Derivatives against finite differences
# ----------------------------------------------------------------------------------------------


def fd(y: FloatArray, h: float) -> FloatArray:
    return np.asarray((y[2:] - y[:-2]) / (2 * h))


PATHS = {
    "line": LinePath([0.0, 0.0, 0.0], [2.0, -1.0, 0.5]),
    "arc": ArcPath([2.0, 1.0, 1.0], [0.0, 0.0, 0.0], math.radians(135.0), -0.8),
    "waypoints": WaypointPath([0.0, 0.0, 0.0], [[0.0, 0.0, 1.0], [2.0, 0.5, 1.0], [2.0, 1.0, 0.0]]),
}


@pytest.mark.parametrize("name", list(PATHS))
def test_path_derivatives_match_finite_differences(name: str) -> None:
    path = PATHS[name]
    h = 1e-4
    u = np.linspace(0.0, path.length, 2001)[1:-1]
    P = path.evaluate(u)
    Pm, Pp = path.evaluate(u - h), path.evaluate(u + h)
    for lo, hi, d in ((Pm.p, Pp.p, P.d1), (Pm.d1, Pp.d1, P.d2), (Pm.d2, Pp.d2, P.d3)):
        np.testing.assert_allclose((hi - lo) / (2 * h), d, atol=1e-5 * max(1.0, np.abs(d).max()))
    np.testing.assert_allclose(
        (Pp.d3 - Pm.d3) / (2 * h), P.d4, atol=1e-4 * np.abs(P.d4).max() + 1e-6
    )


def test_arc_keeps_its_radius_and_its_height_monotonic() -> None:
    arc = PATHS["arc"]
    assert isinstance(arc, ArcPath)
    P = arc.evaluate(np.linspace(0.0, arc.length, 501))
    np.testing.assert_allclose(np.hypot(P.p[:, 0], P.p[:, 1]), math.hypot(2.0, 1.0), rtol=1e-12)
    assert np.all(np.diff(P.p[:, 2]) < 0)
    np.testing.assert_allclose(np.linalg.norm(P.d1, axis=1), 1.0, rtol=1e-12)  # arc length
    # counter-clockwise seen from above: the angle grows
    ang = np.unwrap(np.arctan2(P.p[:, 1], P.p[:, 0]))
    assert ang[-1] - ang[0] == pytest.approx(math.radians(135.0))


def test_waypoint_path_passes_through_every_point() -> None:
    wp = PATHS["waypoints"]
    assert isinstance(wp, WaypointPath)
    P = wp.evaluate(np.linspace(0.0, wp.length, 20001)).p
    for q in wp.points:
        assert np.linalg.norm(P - q, axis=1).min() < 2e-4
    np.testing.assert_allclose(P[-1], wp.points[-1], atol=1e-12)
    speed = np.linalg.norm(wp.evaluate(np.linspace(0.0, wp.length, 501)).d1, axis=1)
    assert speed.min() > 0.8
    assert speed.max() < 1.2  # close to arc length


@pytest.mark.parametrize("blend", [1.0, 0.6, 0.3])
def test_timing_law_rests_at_both_ends_to_the_fourth_derivative(blend: float) -> None:
    law = TimingLaw(3.0, 2.0, blend)
    ends = law.evaluate([0.0, 2.0])
    np.testing.assert_allclose(ends.u, [0.0, 3.0], atol=1e-12)
    for d in ends[1:]:
        np.testing.assert_allclose(d, 0.0, atol=1e-9)
    t = np.linspace(0.0, 2.0, 4001)
    tm = law.evaluate(t)
    h = t[1]
    for lo, hi in itertools.pairwise(tm):
        np.testing.assert_allclose(fd(lo, h), hi[1:-1], atol=1e-4 * np.abs(hi).max())
    assert np.all(tm.u1 >= 0)


@pytest.mark.parametrize("name", list(PATHS))
def test_tcp_velocity_and_acceleration_match_finite_differences(name: str) -> None:
    move = PayloadMove(PATHS[name], 6.0, 1.5, hoist=0.7)
    t = np.linspace(0.0, 6.0, 12001)
    d = design_payload_move(move, t)
    h = t[1]
    v_peak, a_peak = np.abs(d.tcp.v).max(), np.abs(d.tcp.a).max()
    np.testing.assert_allclose(fd(d.tcp.r, h), d.tcp.v[1:-1], atol=1e-5 * v_peak)
    # a is continuous, its rate (the jerk, from y^(5)) jumps at a spline's knots: there the
    # central difference is off by O(h) of the jump
    err = np.abs(fd(d.tcp.v, h) - d.tcp.a[1:-1]).max(axis=1)
    assert np.quantile(err, 0.999) < 1e-5 * a_peak
    assert err.max() < 1e-2 * a_peak
    assert np.abs(np.diff(d.tcp.a, axis=0)).max() < 1e-2 * a_peak
    np.testing.assert_allclose(fd(d.l, h), d.ld[1:-1], atol=1e-6)
    # rest at both ends, hanging straight below the TCP
    for k in (0, -1):
        np.testing.assert_allclose(d.tcp.r[k] - d.y.p[k], [0, 0, d.l[k]], atol=1e-12)
        np.testing.assert_allclose(d.tcp.v[k], 0.0, atol=1e-12)
        np.testing.assert_allclose(d.tcp.a[k], 0.0, atol=1e-9)


def test_tcp_from_payload_is_the_pendulum_balance() -> None:
    """Newton for the payload: y'' = g_vec + (tension) e with e along r - y, exactly."""
    move = PayloadMove(PATHS["arc"], 3.0, 1.0, hoist=0.4)
    d = design_payload_move(move, np.linspace(0.0, 3.0, 301))
    e = d.tcp.r - d.y.p
    np.testing.assert_allclose(np.linalg.norm(e, axis=1), d.l, rtol=1e-12)
    acc = d.y.d2 + np.array([0.0, 0.0, 9.81])
    np.testing.assert_allclose(np.cross(acc, e), 0.0, atol=1e-10)
    # the composed derivatives are the time derivatives of y
    tm = move.timing.evaluate(d.t)
    np.testing.assert_allclose(compose(move.path, tm).d2, d.y.d2)
    y = d.y._replace(d2=np.tile([0.0, 0.0, -10.0], (d.t.size, 1)))
    with pytest.raises(AntiswingError, match="downward acceleration"):
        tcp_from_payload(y, d.l, d.ld, d.ldd, 9.81)


# ----------------------------------------------------------------------------------------------
# Plans: lines, arcs, waypoints, with and without hoisting, both presets
# ----------------------------------------------------------------------------------------------

CASES: dict[str, dict[str, Any]] = {
    "paper-line": {"duration": 3.0},
    "paper-line-hoist": {"duration": 4.0, "hoist_m": 0.4},
    "paper-arc-30": {"slew_deg": 30.0, "duration": 3.0},
    "paper-arc-90-lower": {"slew_deg": 90.0, "hoist_m": 0.3, "duration": 4.0},
    "paper-arc-180-raise": {"slew_deg": -180.0, "hoist_m": -0.5, "duration": "shortest"},
    "paper-waypoints": {
        "waypoints": [[-1.1, -1.0, 0.85], [-1.4, -0.3, 0.85], [-1.5, 0.1, 0.6]],
        "duration": 5.0,
    },
    "offshore-line-hoist": {"crane": "offshore", "hoist_m": 3.0, "duration": "shortest"},
    "offshore-arc-90-lower": {
        "crane": "offshore", "slew_deg": 90.0, "hoist_m": 5.0, "duration": "shortest",
    },
    "offshore-arc-180": {"crane": "offshore", "slew_deg": -180.0, "duration": "shortest"},
    "offshore-waypoints": {
        "crane": "offshore",
        "waypoints": [[-11.0, -8.0, 14.0], [-8.0, -11.0, 14.0], [-7.0, -12.5, 11.0]],
        "hoist_m": 1.0,
        "duration": "shortest",
    },
}  # fmt: skip


@pytest.mark.parametrize("case", list(CASES))
def test_payload_follows_its_path_and_stops_still(case: str) -> None:
    p = plan_of(**CASES[case])
    assert_meets_objective(p)
    sc, jt = p.scenario, p.joints
    assert not jt.limit_violations(sc.crane)
    if sc.move.shortest:
        assert p.metrics.binding_limit not in (None, "none")
    # the trajectory ends with the move, at rest, the payload below the TCP
    tr = p.trajectory
    assert tr.payload is not None
    assert tr.cable_length is not None
    assert tr.t[-1] == pytest.approx(p.metrics.duration_s)
    np.testing.assert_allclose(tr.r[-1] - tr.payload[-1], [0, 0, tr.cable_length[-1]], atol=1e-9)
    assert tr.cable_length[-1] - tr.cable_length[0] == pytest.approx(sc.move.hoist, abs=1e-12)
    if sc.move.path == "arc":
        c = sc.crane.link_points[0]
        rad = np.hypot(tr.payload[:, 0] - c[0], tr.payload[:, 1] - c[1])
        np.testing.assert_allclose(rad, rad[0], rtol=1e-12)
        dz = np.diff(tr.payload[:, 2])
        assert np.all(dz <= 1e-12) if sc.move.hoist >= 0 else np.all(dz >= -1e-12)
        np.testing.assert_allclose(tr.r[-1, 2], tr.r[0, 2], atol=1e-9)  # only the cable hoists


def second_replay(p: Plan) -> float:
    """Largest distance (m) of an independently replayed payload from the designed one (the
    pendulum hung from the world TCP, its acceleration from a cubic spline of it)."""
    assert p.payload_move is not None
    jt = p.joints_at(1000.0)
    vessel = p.scenario.vessel  # on a moving vessel, the world TCP b + R FK(q)
    r = world_tcp(p.scenario.crane, jt.q, vessel.base_state(jt.t) if vessel.moves else None)
    acc = CubicSpline(jt.t, r, axis=0).derivative(2)
    mv = p.payload_move
    d = design_payload_move(mv, jt.t)
    ls = CubicSpline(jt.t, d.l)
    lds, ldds = CubicSpline(jt.t, d.ld), CubicSpline(jt.t, d.ldd)
    g = np.array([0.0, 0.0, -mv.gravity])

    def rhs(t: float, x: FloatArray) -> FloatArray:
        rho, rd = x[:3], x[3:]
        f = g - acc(t)
        lam = (rho @ f + rd @ rd - float(ls(t)) * float(ldds(t)) - float(lds(t)) ** 2) / (rho @ rho)
        return np.concatenate([rd, f - lam * rho])

    sol = solve_ivp(rhs, (0.0, float(jt.t[-1])), [0, 0, -d.l[0], 0, 0, 0], t_eval=jt.t,
                    rtol=1e-10, atol=1e-12, method="DOP853")  # fmt: skip
    pay = r + sol.y[:3].T
    return float(np.linalg.norm(pay - d.y.p, axis=1).max())


@pytest.mark.parametrize("case", ["paper-arc-90-lower", "offshore-arc-90-lower"])
def test_a_second_independent_replay_agrees(case: str) -> None:
    p = plan_of(**CASES[case])
    assert second_replay(p) < MM


@settings(max_examples=4, deadline=None, derandomize=True)  # fixed examples in CI
@given(
    slew=st.floats(30.0, 125.0),  # the slew joint starts at -50 deg of its +-180 deg
    sign=st.sampled_from([-1.0, 1.0]),
    hoist=st.floats(-0.4, 0.4),
)
def test_random_arcs_meet_the_objective(slew: float, sign: float, hoist: float) -> None:
    assert_meets_objective(plan_of(slew_deg=sign * slew, hoist_m=hoist, duration="shortest"))


#: One-line refusals of a path no duration can fly (the test draws again): a joint's range,
#: the workspace, or a payload asked to fall faster than g.
REFUSALS = ("outside its range", "outside the workspace", "downward acceleration of g")


# derandomized: a fresh clone's run found the miss pinned below, so CI runs fixed examples
@settings(max_examples=3, deadline=None, derandomize=True)
@given(pts=st.lists(st.tuples(st.floats(-0.3, 0.3), st.floats(-0.3, 0.3), st.floats(-0.2, 0.2)),
                    min_size=1, max_size=3))  # fmt: skip
def test_random_waypoint_paths_meet_the_objective(pts: list[tuple[float, float, float]]) -> None:
    r0 = tcp_position(scenario_from_dict({}).crane, np.radians([-50.0, 60.0, -60.0]))
    p0 = r0 - [0.0, 0.0, 1.0]
    wps, cur = [], p0.copy()
    for dx in pts:
        step = np.asarray(dx)
        if np.linalg.norm(step) < 0.05:
            step = step + np.array([0.1, 0.1, 0.0])
        cur = cur + step
        wps.append(cur.tolist())
    try:
        p = plan_of(waypoints=wps, duration="shortest")
    except AntiswingError as e:  # a path refused at any duration is no move the limits allow
        assume(not any(why in str(e) for why in REFUSALS))
        raise
    assert_meets_objective(p)


def test_a_short_vertical_waypoint_path_at_its_shortest_duration() -> None:
    """Up 6.25 cm, then down 12.5 cm, at the shortest duration (2.604 s, the boom's acceleration
    binds), found by the property test above. The TCP's acceleration reaches 8 m/s^2 and changes
    at up to 160 m/s^3 where the path turns back: a replay at a fixed 13 ms step left 0.013 deg of
    residual swing, 0.0056 deg at 10 ms, 7e-5 deg at 2 ms, 1.4e-5 deg at 0.5 ms, i.e. the
    integrator's error, not the design's. The replay now halves its step until halving it
    changes the result by less than a tenth of the objective."""
    r0 = tcp_position(scenario_from_dict({}).crane, np.radians([-50.0, 60.0, -60.0]))
    p0 = r0 - [0.0, 0.0, 1.0]
    a = p0 + np.array([0.1, 0.1, 0.0])  # the test above lifts a step under 5 cm to (0.1, 0.1, 0)
    up, down = np.array([0.0, 0.0, 0.0625]), np.array([0.0, 0.0, -0.0625])
    wps = [a.tolist(), (a + up).tolist(), (a + down).tolist()]
    p = plan_of(waypoints=wps, duration="shortest")
    assert_meets_objective(p)
    # the replay's step control: a replay at a fixed 0.5 ms step agrees to its tolerance
    sc, mv = p.scenario, p.payload_move
    assert mv is not None
    fine = replay_payload(sc.crane, mv, sc.q_start, max_step=5e-4, joints=references_of(sc))
    assert abs(p.metrics.residual_swing_deg - math.degrees(fine.residual_swing)) < 1e-3
    assert math.degrees(fine.residual_swing) < 1e-4


# ----------------------------------------------------------------------------------------------
# exact vs payload
# ----------------------------------------------------------------------------------------------


def test_exact_and_payload_differ_where_they_should() -> None:
    """Fixed cable, horizontal line: ``exact`` keeps the TCP straight and lets the payload
    leave the line; ``payload`` keeps the payload straight and moves the TCP off it (the cable
    tilts, so the TCP dips by ``l (1 - cos th)``). Both end at the same TCP point, at rest."""
    d = {"crane": "paper", "move": {"direction": [-1.0, 2.0, 0.0], "distance": 2.0,
                                    "duration": 3.0}}  # fmt: skip
    sc = scenario_from_dict(d)
    ex, pa = plan(sc, "exact"), plan(sc, "payload")
    u, r_a = sc.direction, sc.r_start

    def off_line(pts: FloatArray, origin: FloatArray) -> FloatArray:
        rel = pts - origin
        return np.asarray(np.linalg.norm(rel - np.outer(rel @ u, u), axis=1))

    assert off_line(ex.trajectory.r, r_a).max() < 1e-9
    assert pa.trajectory.payload is not None
    p0 = r_a - [0.0, 0.0, sc.cable_length]
    assert off_line(pa.trajectory.payload, p0).max() < 1e-9
    tcp_off = off_line(pa.trajectory.r, r_a)
    assert tcp_off.max() > 5e-3  # the payload method's TCP is not straight
    # its deviation is the cable's tilt: vertical, l (1 - cos th), below the line
    dz = pa.trajectory.r[:, 2] - r_a[2]
    assert dz.max() < 1e-12
    assert -dz.min() == pytest.approx(tcp_off.max(), rel=1e-9)
    th = pa.samples["theta"]  # the designed swing in the vertical plane of the line, rad
    np.testing.assert_allclose(dz, -sc.cable_length * (1 - np.cos(th)), atol=1e-12)
    np.testing.assert_allclose(ex.trajectory.r[-1], pa.trajectory.r[-1], atol=1e-9)
    assert pa.metrics.residual_swing_deg < SWING_DEG
    assert ex.metrics.residual_swing_deg < SWING_DEG


# ----------------------------------------------------------------------------------------------
# Errors
# ----------------------------------------------------------------------------------------------


def test_too_short_names_the_true_shortest_duration_and_its_binding_limit() -> None:
    best = plan_of(slew_deg=90.0, hoist_m=0.3, duration="shortest")
    T, limit = best.metrics.duration_s, best.metrics.binding_limit
    assert limit is not None
    with pytest.raises(InfeasibleDurationError) as e:
        plan_of(slew_deg=90.0, hoist_m=0.3, duration=0.8 * T)
    assert e.value.shortest_feasible_s == pytest.approx(T)
    assert f"{T:.3f} s" in str(e.value)
    assert limit in str(e.value)
    # and it is the shortest: a little less breaks a limit, the duration itself plans
    with pytest.raises(InfeasibleDurationError):
        plan_of(slew_deg=90.0, hoist_m=0.3, duration=T - 0.01)
    assert plan_of(slew_deg=90.0, hoist_m=0.3, duration=T).success


def test_line_methods_refuse_paths_and_hoisting() -> None:
    sc = scenario_from_dict(payload_scenario(slew_deg=45.0))
    with pytest.raises(AntiswingError, match=r"needs planner\.method = 'payload'"):
        plan(sc, "exact")
    sc = scenario_from_dict(payload_scenario(hoist_m=0.2))
    with pytest.raises(AntiswingError, match=r"move\.hoist_m needs"):
        plan(sc, "quintic")


def test_payload_refuses_swing_damping() -> None:
    d = payload_scenario(duration=3.0)
    d["payload"] = {"damping": 0.05}
    with pytest.raises(AntiswingError, match=r"payload\.damping = 0"):
        plan(scenario_from_dict(d))


def test_cruise_timing_is_no_slower_and_meets_the_objective() -> None:
    """``planner.timing = "cruise"`` (constant speed between C^4 ramps) on the offshore slew,
    bound by the slew joint's speed: shorter than the smooth law, as exact on the path."""
    smooth = plan_of(crane="offshore", slew_deg=90.0, hoist_m=5.0, duration="shortest")
    d = payload_scenario(crane="offshore", slew_deg=90.0, hoist_m=5.0, duration="shortest")
    d["planner"]["timing"] = "cruise"
    cruise = plan(scenario_from_dict(d))
    assert_meets_objective(cruise)
    assert cruise.payload_move is not None
    assert cruise.payload_move.blend < 1.0
    assert cruise.metrics.duration_s < 0.9 * smooth.metrics.duration_s
