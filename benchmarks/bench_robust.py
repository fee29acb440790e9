"""Benchmark: a ``robust`` plan (minimax over +-10 % cable length) against a plain reference.

Times ``antiswing.planning.planner.plan(scenario, "robust")`` (the minimax design, its line
plan, the joint references and the metrics), median over R repeats after one warm-up call, at
the scenario's duration and at the ZV and ZVD shapers' total times. Goal: under 50 ms warm.

In the same process, alternating with ours, it times the design with its LPs solved by
``scipy.optimize.linprog`` (the same HiGHS, each LP built from scratch: no rows added to a solved
LP, no basis carried over), as the design did before it called ``highspy`` directly; it prints
both medians, their ratio and each one's worst residual swing.

It also times a plain version of the same design: the same sequential linear
programs, but the band's pendulums integrated by ``scipy.integrate.solve_ivp`` (RK45, rtol 1e-9)
and their gradients by forward finite differences (one more integration per coefficient)
instead of the numba RK4 with its variational equations, run once (it takes minutes). It
prints the medians, the ratio plain / ours (the design alone) and the worst residual swing each
finds.

Run:  PYTHONPATH=src python benchmarks/bench_robust.py [--scenario FILE] [--repeats R]
      [--skip-plain] [--profile]

``--profile`` prints instead where a warm ``plan()`` spends its time (cProfile, R calls).

Timings are wall-clock medians and vary with the machine and its load.
"""

from __future__ import annotations

import argparse
import math
from collections.abc import Callable
from dataclasses import replace
from pathlib import Path
from types import SimpleNamespace
from unittest import mock

import numpy as np
from numpy.typing import NDArray
from scipy.integrate import solve_ivp
from timing import median_ms, median_times

import antiswing.planning.minimax as minimax
import antiswing.planning.minimax_slp as minimax_slp
from antiswing.planning.planner import LineProblem, plan, plan_line
from antiswing.planning.scenario import Scenario, load_scenario

Arr = NDArray[np.float64]
GOAL_MS = 50.0
DEFAULT_SCENARIO = Path(__file__).resolve().parents[1] / "examples" / "paper.toml"


def plain_band_end_states(
    u: Arr,
    du: Arr,
    lengths: Arr,
    zeta: float | Arr,
    g: float,
    phi: float,
    dt: float,
    gradient: bool = True,
) -> tuple[Arr, Arr]:
    """``minimax.band_end_states`` with solve_ivp and forward finite differences."""
    t_half = np.arange(u.size) * (dt / 2)
    T = float(t_half[-1])
    zetas = np.broadcast_to(np.asarray(zeta, dtype=float), lengths.shape)

    def final(acc: Arr, L: float, z: float) -> Arr:
        cw = 2 * z * math.sqrt(g / L)

        def rhs(t: float, x: Arr) -> list[float]:
            a = float(np.interp(t, t_half, acc))
            return [x[1], -cw * x[1] - (a * math.cos(x[0] - phi) + g * math.sin(x[0])) / L]

        sol = solve_ivp(rhs, (0.0, T), [0.0, 0.0], rtol=1e-9, atol=1e-12)
        return np.asarray(sol.y[:, -1])

    end = np.empty((lengths.size, 2))
    nk = du.shape[0] if gradient else 0
    jac = np.empty((lengths.size, 2, nk))
    h = 1e-6
    for j, L in enumerate(lengths):
        end[j] = final(u, float(L), float(zetas[j]))
        for k in range(nk):
            jac[j, :, k] = (final(u + h * du[k], float(L), float(zetas[j])) - end[j]) / h
    return end, jac


class LinprogLP:
    """``highs_lp.LinearProgram`` by ``scipy.optimize.linprog``: each solve from scratch."""

    def __init__(self, cost: Arr, lo: Arr, hi: Arr, M: Arr, row_lo: Arr, row_hi: Arr) -> None:
        self.cost, self.lo, self.hi = cost, lo, hi
        eq = row_lo == row_hi
        self.A_eq, self.b_eq = M[eq], row_hi[eq]
        self.A_ub, self.b_ub = M[~eq], row_hi[~eq]

    def add_rows(self, M: Arr, row_hi: Arr) -> None:
        self.A_ub = np.vstack([self.A_ub, M])
        self.b_ub = np.concatenate([self.b_ub, row_hi])

    def bounds(self, lo: Arr, hi: Arr) -> None:
        self.lo, self.hi = lo, hi

    def current(self) -> bool:
        return True

    def solve(self) -> Arr | None:
        from scipy.optimize import linprog

        bounds = [
            (None if math.isinf(a) else float(a), None if math.isinf(b) else float(b))
            for a, b in zip(self.lo, self.hi, strict=True)
        ]
        res = linprog(
            self.cost,
            A_ub=self.A_ub,
            b_ub=self.b_ub,
            A_eq=self.A_eq,
            b_eq=self.b_eq,
            bounds=bounds,
            method="highs",
            options={"presolve": False},
        )
        return None if res.status != 0 or res.x is None else np.asarray(res.x, dtype=float)

    def basis(self) -> tuple[list[object], list[object]]:
        rows = self.b_eq.size + self.b_ub.size
        return [None] * self.cost.size, [None] * rows

    def snapshot(self) -> SimpleNamespace:
        cols, rows = self.basis()
        return SimpleNamespace(col_status=cols, row_status=rows)

    def warm_start(self, cols: list[object], rows: list[object]) -> None:
        pass


def alternate_ms(
    fn: Callable[[], object], ref: Callable[[], object], repeats: int
) -> tuple[float, float, float, float]:
    """Medians (ms) of ``fn`` and ``ref`` timed in turn, ``repeats`` times each: wall-clock
    (``fn``, ``ref``), then CPU time of the process (``fn``, ``ref``; on a shared machine the
    steadier of the two, as waiting for a core does not count)."""
    a, b = median_times([fn, ref], repeats, cpu="process")
    return a.wall_ms, b.wall_ms, a.cpu_ms, b.cpu_ms


def profile(sc: Scenario, repeats: int) -> None:
    """cProfile of ``repeats`` warm ``plan(sc, "robust")`` calls: the 20 functions with the most
    time of their own."""
    import cProfile
    import pstats

    plan(sc, "robust")
    prof = cProfile.Profile()
    prof.enable()
    for _ in range(repeats):
        plan(sc, "robust")
    prof.disable()
    print(f"{sc.name}, robust at {sc.duration:.3f} s: cProfile of {repeats} warm plan() calls")
    pstats.Stats(prof).sort_stats("tottime").print_stats(20)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenario", default=str(DEFAULT_SCENARIO))
    ap.add_argument("--repeats", type=int, default=21)
    ap.add_argument("--skip-plain", action="store_true", help="skip the (minutes long) plain run")
    ap.add_argument(
        "--profile", action="store_true", help="only profile plan() at the scenario's T_f"
    )
    args = ap.parse_args()
    sc = load_scenario(args.scenario)
    if args.profile:
        profile(sc, args.repeats)
        return 0
    t_zv = plan_line(sc.line_problem(), "zv").motion_end_s
    t_zvd = plan_line(sc.line_problem(), "zvd").motion_end_s
    ok = True
    cases = (("scenario's T_f", sc.duration), ("ZV's total time", t_zv), ("ZVD's", t_zvd))
    for label, duration in cases:
        s = replace(sc, duration=duration)
        p = plan(s, "robust")  # warm-up (numba loads its cache)

        def plan_linprog(s: Scenario = s) -> object:
            with mock.patch.object(minimax_slp, "LinearProgram", LinprogLP):
                return plan(s, "robust")

        def plan_ours(s: Scenario = s) -> object:
            return plan(s, "robust")

        ours, ours_lp, ours_cpu, ours_lp_cpu = alternate_ms(plan_ours, plan_linprog, args.repeats)
        line = median_ms(
            lambda s=s: plan_line(s.line_problem(), "robust", rate_hz=s.rate_hz), args.repeats
        )
        pb = s.line_problem()

        def design(pb: LineProblem = pb) -> minimax.MinimaxMove:
            return minimax_slp.solve_minimax_move(
                pb.pendulum, pb.distance, pb.duration, pb.accel_limit, pb.robust
            )

        move = design()

        def design_linprog(
            design: Callable[[], minimax.MinimaxMove] = design,
        ) -> minimax.MinimaxMove:
            with mock.patch.object(minimax_slp, "LinearProgram", LinprogLP):
                return design()

        move_lp = design_linprog()
        ours_design, linprog_design, _, _ = alternate_ms(design, design_linprog, args.repeats)
        fast = ours < GOAL_MS
        ok &= fast
        print(
            f"{sc.name}, robust at {label} {duration:.3f} s (+-{100 * s.robust.tolerance:g} %): "
            f"plan() median {ours:7.2f} ms over {args.repeats} (with linprog {ours_lp:7.2f} ms, "
            f"alternating; CPU time {ours_cpu:7.2f} and {ours_lp_cpu:7.2f} ms) "
            f"(goal < {GOAL_MS:g} ms: {'ok' if fast else 'MISSED'}); line plan alone "
            f"{line:7.2f} ms; worst residual (design model) "
            f"{math.degrees(move.worst_residual_swing):.4g} deg, objective: {p.message}"
        )
        worst_lp = math.degrees(move_lp.worst_residual_swing)
        print(
            f"  the minimax design alone, alternating: ours (highspy) {ours_design:7.2f} ms, "
            f"with scipy's linprog {linprog_design:7.2f} ms (worst residual {worst_lp:.4g} deg); "
            f"ratio linprog / ours {linprog_design / ours_design:.2f}x"
        )
        if args.skip_plain:
            continue
        designed: list[minimax.MinimaxMove] = []

        def design_plain(
            out: list[minimax.MinimaxMove] = designed,
            design: Callable[[], minimax.MinimaxMove] = design,
        ) -> None:
            out.append(design())

        with mock.patch.object(minimax_slp, "band_end_states", plain_band_end_states):
            plain = median_ms(design_plain, 1)  # one run
        move_plain = designed[0]
        print(
            f"  the minimax design alone: ours {ours_design:7.2f} ms; plain (solve_ivp + finite "
            f"differences) {plain:9.1f} ms (one run), worst residual "
            f"{math.degrees(move_plain.worst_residual_swing):.4g} deg; ratio plain / ours "
            f"{plain / ours_design:.0f}x"
        )
    print(f"goal: {'met' if ok else 'NOT met'}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
