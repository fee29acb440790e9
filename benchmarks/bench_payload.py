"""Benchmark: the ``payload`` method's planning time, and its shortest moves against the
minimum-time swing-free moves found by direct optimal control.

1. Planning time: ``plan()`` of a 100 Hz ``payload`` move on the paper's crane, a 90 deg slewing
   arc while paying out 0.3 m of cable in 5 s (the independent replay, which gives
   ``payload_path_max_error_m``, inside the timed region), median over R warm repeats; beside
   it, in the same process, the plain reference: ``exact`` on the paper's line (paper.toml).
   Goal: under 5 ms.
2. Time-optimal bounds, for the same move and the same limits (joint ranges, speeds and
   accelerations; winch speed and acceleration; ``|a_TCP| <= limits.max_accel``; the cable
   within ``limits.max_swing_deg`` (default 60 deg) of the vertical), two of them:

   * the free-path bound (as before): the minimum-time move that ends with the payload at the
     target, at rest, hanging still, by direct multiple shooting (CasADi, IPOPT; RK4 on N
     intervals, piecewise-constant joint and winch accelerations; the TCP's acceleration
     ``J q'' + J' q'`` from CasADi's derivatives of the product-of-exponentials FK; the payload
     the 3-D variable-length pendulum of ``antiswing.models.spherical``). The payload's path
     is free.
   * the path bound: the minimum time with the payload on the move's designed path (the
     paper's straight line; the arc at constant radius about the slew axis, its height in
     proportion to the angle), by :func:`path_bound`: ``planner.timing = "optimal"``'s problem
     relaxed to ``u''''`` and ``l''`` piecewise constant (the joint and winch accelerations
     may jump, as the free-path bound's do), on ``--path-intervals`` intervals, no margin.

   The goal (``optimal`` within 10 %) is judged against the path bound: the path is a
   requirement of the move (``move.path``: the payload on the line, the arc at constant radius,
   through the waypoints), and a move that leaves it (which the free-path bound may) does not
   do what was asked. The free-path bound shows what the path itself costs. Both are local
   optima of non-convex problems, so "bound" means the best found, not a proof. The script
   prints, for each case, both bounds and the ratios to each of the shortest ``payload``
   durations with the smooth timing law, with ``planner.timing = "cruise"`` and ``"optimal"``,
   and (on the line) of ``exact``.

Run:  PYTHONPATH=src python benchmarks/bench_payload.py [--repeats R] [--intervals N]
      [--path-intervals N]
(needs CasADi: ``pip install antiswing[optimal]``). Timings vary with the machine and its load.
"""

from __future__ import annotations

import argparse
import math
from dataclasses import replace
from pathlib import Path

import numpy as np
from timing import median_ms

from antiswing.planning.payload_path import payload_limits_of, references_of
from antiswing.planning.planner import Plan, plan
from antiswing.planning.scenario import Scenario, load_scenario, scenario_from_dict
from antiswing.planning.timing import casadi_tcp, solve_minimum_time

GOAL_MS = 5.0
GOAL_RATIO = 1.10
PAPER = Path(__file__).resolve().parents[1] / "examples" / "paper.toml"
SLEW = Path(__file__).resolve().parents[1] / "examples" / "slew-and-lower.toml"


def minimum_time(
    sc: Scenario, target: np.ndarray, hoist: float, guess_s: float, n: int
) -> tuple[float, str]:
    """The minimum duration (s) of a swing-free rest-to-rest move of the payload to ``target``
    under the scenario's limits, by direct multiple shooting; and IPOPT's status."""
    import casadi as ca

    crane, g = sc.crane, sc.gravity
    l0, l1 = sc.cable_length, sc.cable_length + hoist
    amax = g if sc.max_accel is None else sc.max_accel
    tan_sw = math.tan(math.radians(60.0) if sc.move.max_swing is None else sc.move.max_swing)
    q_s = ca.SX.sym("q", 3)
    qd_s = ca.SX.sym("qd", 3)
    qdd_s = ca.SX.sym("qdd", 3)
    r = casadi_tcp(crane, q_s)
    J = ca.jacobian(r, q_s)
    v = J @ qd_s
    a = J @ qdd_s + ca.jacobian(v, q_s) @ qd_s
    tcp_acc = ca.Function("a", [q_s, qd_s, qdd_s], [a])
    tcp_pos = ca.Function("r", [q_s], [r])
    x = ca.SX.sym("x", 14)  # q, qd, rho, rhod, l, ld
    u = ca.SX.sym("u", 4)  # qdd, ldd
    rho, rhod, l, ld = x[6:9], x[9:12], x[12], x[13]
    f = ca.vertcat(0, 0, -g) - tcp_acc(x[:3], x[3:6], u[:3])
    lam = (ca.dot(rho, f) + ca.dot(rhod, rhod) - l * u[3] - ld**2) / ca.dot(rho, rho)
    xdot = ca.vertcat(x[3:6], u[:3], rhod, f - lam * rho, ld, u[3])
    ode = ca.Function("f", [x, u], [xdot])
    opti = ca.Opti()
    X = opti.variable(14, n + 1)
    U = opti.variable(4, n)
    T = opti.variable()
    h = T / n
    for k in range(n):
        xk, uk = X[:, k], U[:, k]
        k1 = ode(xk, uk)
        k2 = ode(xk + h / 2 * k1, uk)
        k3 = ode(xk + h / 2 * k2, uk)
        k4 = ode(xk + h * k3, uk)
        opti.subject_to(X[:, k + 1] == xk + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4))
        acc = tcp_acc(xk[:3], xk[3:6], uk[:3])
        opti.subject_to(ca.dot(acc, acc) <= amax**2)
        opti.subject_to(opti.bounded(-crane.qdd_max, uk[:3], crane.qdd_max))
        opti.subject_to(opti.bounded(-sc.move.winch_accel, uk[3], sc.move.winch_accel))
    for k in range(n + 1):
        xk = X[:, k]
        opti.subject_to(opti.bounded(crane.q_min, xk[:3], crane.q_max))
        opti.subject_to(opti.bounded(-crane.qd_max, xk[3:6], crane.qd_max))
        opti.subject_to(opti.bounded(-sc.move.winch_speed, xk[13], sc.move.winch_speed))
        opti.subject_to(xk[6] ** 2 + xk[7] ** 2 <= tan_sw**2 * xk[8] ** 2)
        opti.subject_to(xk[8] < 0)
    x0 = np.concatenate([sc.q_start, np.zeros(3), [0, 0, -l0], np.zeros(3), [l0, 0]])
    opti.subject_to(X[:, 0] == x0)
    xe = X[:, n]
    opti.subject_to(xe[3:6] == 0)
    opti.subject_to(xe[6:9] == ca.vertcat(0, 0, -l1))
    opti.subject_to(xe[9:12] == 0)
    opti.subject_to(xe[12] == l1)
    opti.subject_to(xe[13] == 0)
    opti.subject_to(tcp_pos(xe[:3]) + xe[6:9] == target)
    opti.subject_to(opti.bounded(0.05, T, 10 * guess_s))
    # initial guess: the payload plan's joints, the cable hanging
    p = plan(sc)
    tk = np.linspace(0.0, p.metrics.duration_s, n + 1)
    qg = np.column_stack([np.interp(tk, p.joints.t, p.joints.q[:, i]) for i in range(3)])
    lg = np.interp(tk, p.joints.t, p.trajectory.cable_length)
    guess = np.zeros((14, n + 1))
    guess[:3], guess[8], guess[12] = qg.T, -lg, lg
    opti.set_initial(X, guess)
    opti.set_initial(T, guess_s)
    opti.minimize(T)
    opti.solver("ipopt", {"print_time": False}, {"print_level": 0, "max_iter": 3000, "tol": 1e-8})
    try:
        sol = opti.solve()
        return float(sol.value(T)), "solved"
    except RuntimeError:
        return float(opti.debug.value(T)), str(opti.stats()["return_status"])


def path_bound(sc: Scenario, guesses: list[Plan], n: int) -> tuple[float, str]:
    """The minimum duration (s) along the scenario's payload path, and IPOPT's status there:
    the relaxation of ``planner.timing = "optimal"``
    (:func:`antiswing.planning.timing.solve_minimum_time`, ``path_order = 4``,
    ``cable_order = 2``: ``u''''`` and ``l''`` piecewise constant on ``n`` intervals, so the
    joint and winch accelerations may jump, as the free-path bound's do; every limit at 2
    points per interval, no margin), the least over the guesses' moves as starting points (the
    problem is not convex)."""
    best = (math.inf, "no solve converged")
    for p in guesses:
        assert p.payload_move is not None
        r = solve_minimum_time(
            sc.crane, p.payload_move, sc.q_start, payload_limits_of(sc),
            joints=references_of(sc), intervals=n, points=2, path_order=4, cable_order=2,
        )  # fmt: skip
        if r.success and r.duration < best[0]:
            best = (r.duration, r.status)
    return best


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeats", type=int, default=30)
    ap.add_argument("--intervals", type=int, default=25)
    ap.add_argument("--path-intervals", type=int, default=80)
    args = ap.parse_args()

    arc = scenario_from_dict(
        {
            "planner": {"method": "payload"},
            "move": {"slew_deg": 90.0, "hoist_m": 0.3, "duration": 5.0},
        }
    )
    line = load_scenario(PAPER, ["planner.method='exact'"])
    ms_payload = median_ms(lambda: plan(arc), args.repeats, warm_up=True)
    ms_exact = median_ms(lambda: plan(line), args.repeats, warm_up=True)
    print("planning time, 100 Hz, warm, median of", args.repeats)
    print(f"  payload, 90 deg arc + 0.3 m hoist, 5 s: {ms_payload:8.2f} ms (goal {GOAL_MS:g} ms)")
    print(f"  exact, the paper's 3 m line (reference): {ms_exact:8.2f} ms")
    print(f"  ratio payload / exact: {ms_payload / ms_exact:.2f}")
    print()
    print(f"time-optimal bounds (CasADi + IPOPT, {args.intervals} intervals), same limits")
    cases = [
        ("paper line 3 m, 1 m cable", load_scenario(PAPER, ["planner.method='payload'",
                                                           "move.duration='shortest'"]), True),
        ("offshore slew 90 deg, lower 5 m", load_scenario(SLEW), False),
    ]  # fmt: skip
    for name, sc, with_exact in cases:
        p = plan(sc)
        assert p.trajectory.payload is not None
        target = p.trajectory.payload[-1]
        t_pay = p.metrics.duration_s
        rows = [("payload (smooth) shortest", p)]
        for timing in ("cruise", "optimal"):
            rows.append((f"payload, timing '{timing}'", plan(replace(sc, move=replace(sc.move,
                                                                 timing=timing)))))  # fmt: skip
        t_free, st_free = minimum_time(sc, target, sc.move.hoist, t_pay, args.intervals)
        t_path, st_path = path_bound(sc, [pr for _, pr in rows], args.path_intervals)
        print(f"  {name}:")
        print(f"    free-path bound {t_free:.3f} s ({st_free}, {args.intervals} intervals)")
        print(f"    path bound {t_path:.3f} s ({st_path}, {args.path_intervals} intervals)")
        if with_exact:
            rows.append(("exact shortest", plan(load_scenario(
                PAPER, ["planner.method='exact'", "move.duration='shortest'"]))))  # fmt: skip
        for label, pr in rows:
            t = pr.metrics.duration_s
            goal = f"  (goal <= {GOAL_RATIO:.2f})" if "optimal" in label else ""
            print(f"    {label}: {t:.3f} s, / free {t / t_free:.3f}, / path {t / t_path:.3f}"
                  f"{goal}, bound by {pr.metrics.binding_limit}")  # fmt: skip


if __name__ == "__main__":
    main()
