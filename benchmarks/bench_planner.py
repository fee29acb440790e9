"""Benchmark: plan the paper's case with every method, against a plain scipy ``paper`` method.

For each method, times ``antiswing.planning.planner.plan(scenario, method)``: the whole plan,
with its joint references at the scenario's 100 Hz and the limit check on the planning grid,
median over R repeats after one warm-up call per method (numba compiles or loads its cache
then; ``metrics.startup_s`` reports that once per process). Goals (issue 8): ``exact`` at most
1 ms, ``paper`` at most 2 ms, every other method under 10 ms but ``robust``, whose minimax design
has issue 12's 50 ms. It also times ``plan.joints_at(1000.0)``
(the 1 kHz references a controller would take) on top, and prints where the time of the
``exact`` and ``paper`` plans goes (cProfile, the largest entries).

In the same process it times a straightforward implementation of the ``paper`` method with
``scipy.integrate.solve_ivp`` (RK45, rtol = 1e-8, atol = 1e-10): the 11 learning iterations of
Eqs. (23)-(24), each integrating Eqs. (17)-(20) over [0, T_f] with the quintic reference of
``p_r(k)``, then the final run with the learnt ``p_r`` over [0, T_f + 10 s] sampled at 1 kHz
(the reference is zero after T_f, the antiswing term keeps acting). It checks that its learning
errors agree with the planner's and prints the median and the ratio plain / ours. Goal: ours
at least 50x faster. Beside it, the time of the ``paper`` plan's learning alone
(``planner.paper_learning``: its 11 compiled RK4 integrations over [0, T_f] on the learning's own
grid, step <= 5 ms), the part of the plan that no speed-up of the rest can remove.

Run:  PYTHONPATH=src python benchmarks/bench_planner.py [--scenario FILE] [--repeats R]
      [--profile]

Timings are wall-clock medians (with the thread's CPU time beside the whole plans' medians, which
the other work on a shared machine inflates less) and vary with the machine and its load (printed).
"""

from __future__ import annotations

import argparse
import cProfile
import functools
import io
import math
import os
import pstats
import sys
from collections.abc import Callable
from dataclasses import replace
from pathlib import Path

import numpy as np
from numpy.typing import NDArray
from scipy.integrate import solve_ivp

from antiswing.errors import InfeasibleDurationError
from antiswing.planning.line_plan import line_grid
from antiswing.planning.planner import (
    LEARNING_MAX_STEP,
    METHODS,
    Method,
    free_swing,
    paper_learning,
    plan,
    plan_line,
)
from antiswing.planning.scenario import Scenario, load_scenario

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_kinematics import reference_joint_trajectory
from bench_robust import GOAL_MS as ROBUST_GOAL_MS
from timing import median_ms, median_time

Arr = NDArray[np.float64]

GOAL_MS = 10.0
#: Whole plan with its 100 Hz joint references, warm (issue 8; ``robust``: its minimax design,
#: issue 12's goal, timed by ``benchmarks/bench_robust.py`` too).
GOAL_PLAN_MS: dict[Method, float] = {"exact": 1.0, "paper": 2.0, "robust": ROBUST_GOAL_MS}
GOAL_SPEEDUP = 50.0
SETTLE_S = 10.0
DEFAULT_SCENARIO = Path(__file__).resolve().parents[1] / "examples" / "paper.toml"


def plain_paper(sc: Scenario) -> tuple[Arr, Arr, Arr]:
    """The ``paper`` method with solve_ivp: learning errors, p_r per iteration, final samples."""
    l, g = sc.cable_length, sc.gravity
    a, b, gam = sc.gains.alpha, sc.gains.beta, sc.gains.gamma
    T, p_d = sc.duration, sc.distance

    def rhs_for(p_r: float) -> Callable[[float, Arr], list[float]]:
        k = p_r / T**2

        def rhs(t: float, x: Arr) -> list[float]:
            sd, th, thd = x[1], x[2], x[3]
            if 0.0 < t < T:
                tau = t / T
                sdd_ref = k * 60.0 * tau * (1.0 - tau) * (1.0 - 2.0 * tau)
            else:
                sdd_ref = 0.0
            sigma = thd + a * th
            sth, cth = math.sin(th), math.cos(th)
            sdd = sdd_ref + gam * (-g * sth + a * l * thd + b * sigma) / cth
            return [sd, sdd, thd, -(sdd * cth + g * sth) / l]

        return rhs

    errors, prs = [], []
    p_r = p_d
    for _ in range(sc.learning.iterations):
        sol = solve_ivp(rhs_for(p_r), (0.0, T), [0.0] * 4, method="RK45", rtol=1e-8, atol=1e-10)
        e = p_d - float(sol.y[0, -1])
        errors.append(e)
        prs.append(p_r)
        p_r = sc.learning.eta * e + p_r
    t_end = T + SETTLE_S
    t_eval = np.linspace(0.0, t_end, round(t_end * 1000) + 1)
    final = solve_ivp(
        rhs_for(prs[-1]), (0.0, t_end), [0.0] * 4, method="RK45", rtol=1e-8, atol=1e-10,
        t_eval=t_eval,
    )  # fmt: skip
    return np.array(errors), np.array(prs), np.asarray(final.y)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenario", default=str(DEFAULT_SCENARIO))
    ap.add_argument("--repeats", type=int, default=30)
    ap.add_argument("--plain-repeats", type=int, default=5)
    ap.add_argument("--profile", action="store_true", help="print where the time goes")
    args = ap.parse_args()
    sc = load_scenario(args.scenario)

    # a method that needs a longer move (robust) is timed at its shortest feasible duration
    scen: dict[str, Scenario] = {}
    for m in METHODS:
        try:
            plan(sc, m)
            scen[m] = sc
        except InfeasibleDurationError as e:
            scen[m] = replace(sc, duration=e.shortest_feasible_s)
            print(f"  ({m}: {sc.duration:g} s is too short; timed at {e.shortest_feasible_s:g} s)")

    def ours(method: Method) -> Callable[[], object]:
        def run() -> object:
            return plan(scen[method], method).joints_at(1000.0)

        return run

    print(
        f"scenario {sc.name}: {sc.distance:g} m in {sc.duration:g} s, cable {sc.cable_length:g} m, "
        f"joint references at {sc.rate_hz:g} Hz; load average "
        + ", ".join(f"{x:.2f}" for x in os.getloadavg())
        + f" on {os.cpu_count()} CPUs"
    )
    medians: dict[str, float] = {}
    plan_ms: dict[str, float] = {}
    for m in METHODS:
        ours(m)()  # warm-up: numba compiles or loads its cache
        whole = functools.partial(plan, scen[m], m)
        timed = median_time(whole, args.repeats)
        plan_ms[m] = timed.wall_ms
        medians[m] = median_ms(ours(m), args.repeats)
        goal = GOAL_PLAN_MS.get(m, GOAL_MS)
        ok = "ok" if plan_ms[m] <= goal else "MISSED"
        print(
            f"  {m:<8} whole plan: median {plan_ms[m]:7.3f} ms over {args.repeats} "
            f"(CPU {timed.cpu_ms:.3f} ms; goal <= {goal:g} ms: {ok}); "
            f"with joints_at(1 kHz) on top {medians[m]:7.3f} ms"
        )
    if args.profile:
        for m in ("exact", "paper"):
            print(f"  where the time of the {m} plan goes (cProfile, 50 plans, tottime):")
            pr = cProfile.Profile()
            pr.enable()
            for _ in range(50):
                plan(scen[m], m)
            pr.disable()
            out = io.StringIO()
            pstats.Stats(pr, stream=out).sort_stats("tottime").print_stats(8)
            rows = [ln for ln in out.getvalue().splitlines() if "(" in ln and "/" in ln]
            for ln in rows[:8]:
                print("    " + ln.strip())

    errors, prs, _ = plain_paper(sc)
    ours_paper = plan(sc, "paper")
    ref = ours_paper.line.learning
    assert ref is not None
    diff_e = float(np.abs(ref.errors_m - errors).max())
    diff_p = float(np.abs(ref.p_r_m - prs).max())
    plain = median_ms(lambda: plain_paper(sc), args.plain_repeats)
    line_only = median_ms(
        functools.partial(plan_line, sc.line_problem(), "paper", rate_hz=sc.rate_hz),
        args.repeats,
    )
    print(
        f"  plain solve_ivp paper method (RK45, rtol 1e-8, {sc.learning.iterations} iterations "
        f"+ final run): median {plain:8.1f} ms over {args.plain_repeats}"
    )
    print(
        f"  learning agrees: max |e(k) diff| = {diff_e:.2e} m, max |p_r(k) diff| = {diff_p:.2e} m"
    )
    ratio_line = plain / line_only
    print(
        f"  line planning only (the same work as the plain version): ours {line_only:.3f} ms, "
        f"speed-up {ratio_line:.1f}x"
    )
    problem = sc.line_problem()
    runs = functools.partial(paper_learning, problem)
    learning = median_time(runs, args.repeats)
    rk4 = learning.wall_ms
    _, n_learn = line_grid(problem, None, closed_loop=True, max_step=LEARNING_MAX_STEP)
    n_plan = round(sc.duration / ours_paper.line.dt)
    ln = ours_paper.line  # its hold again, from the plan's last sample
    small = free_swing(
        problem.pendulum, ln.dt, float(ln.theta[-1]), float(ln.thetad[-1]), sd=float(ln.sd[-1])
    ).closed_form
    print(
        f"  of which the learning alone ({sc.learning.iterations} compiled RK4 runs of Eqs. "
        f"17-20 over [0, T_f], {n_learn} steps each on its own grid): {rk4:.3f} ms "
        f"(CPU {learning.cpu_ms:.3f} ms); the plan then runs the learnt p_r from rest, "
        f"{n_plan} steps to T_f on its own grid and {ours_paper.line.t.size - n_plan - 1} of its "
        f"settling after T_f; the hold's {ours_paper.line.t_hold.size} samples are "
        + ("in closed form (the swing is small)" if small else "integrated too")
    )
    # like for like with the whole plan: the plain version also turns its final run into
    # joint references at 1 kHz, sample by sample (benchmarks/bench_kinematics.py's reference)
    jt = ours_paper.joints_at(1000.0)

    def plain_whole() -> object:
        plain_paper(sc)
        return reference_joint_trajectory(sc.crane, jt.r, jt.v, jt.a, sc.q_start)

    q_ref, _, _ = reference_joint_trajectory(sc.crane, jt.r, jt.v, jt.a, sc.q_start)
    plain_all = median_ms(plain_whole, max(1, args.plain_repeats // 2))
    ratio = plain_all / medians["paper"]
    fast = ratio >= GOAL_SPEEDUP
    print(
        f"  speed-up plain solve_ivp paper method / our whole paper plan (100 Hz joints): "
        f"{plain / plan_ms['paper']:6.1f}x"
    )
    print(
        f"  whole plan, plain (solve_ivp + per-sample kinematics at 1 kHz, joint angles agree to "
        f"{float(np.abs(q_ref - jt.q).max()):.1e} rad): median {plain_all:8.1f} ms; "
        f"ours {medians['paper']:.3f} ms"
    )
    print(
        f"  speed-up plain / ours (paper, whole plan): {ratio:6.1f}x "
        f"(goal >= {GOAL_SPEEDUP:g}x: {'ok' if fast else 'MISSED'}); "
        f"line planning alone: {ratio_line:.1f}x "
        f"({'ok' if ratio_line >= GOAL_SPEEDUP else 'MISSED'})"
    )
    all_ok = (
        fast
        and all(v < max(GOAL_MS, GOAL_PLAN_MS.get(m, 0.0)) for m, v in medians.items())
        and all(plan_ms[m] <= g for m, g in GOAL_PLAN_MS.items())
    )
    print(f"goals: {'all met' if all_ok else 'NOT all met'}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
