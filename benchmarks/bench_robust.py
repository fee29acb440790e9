"""Benchmark: a ``robust`` plan (minimax over +-10 % cable length) against a plain reference.

Times ``antiswing.planning.planner.plan(scenario, "robust")`` (the minimax design, its line
plan, the joint references and the metrics), median over R repeats after one warm-up call, at
the scenario's duration and at the ZV and ZVD shapers' total times. Goal: under 50 ms warm.

In the same process it times a plain version of the same design: the same sequential linear
programs, but the band's pendulums integrated by ``scipy.integrate.solve_ivp`` (RK45, rtol 1e-9)
and their gradients by forward finite differences (one more integration per coefficient)
instead of the numba RK4 with its variational equations, run once (it takes minutes). It
prints the medians, the ratio plain / ours (the design alone) and the worst residual swing each
finds.

Run:  PYTHONPATH=src python benchmarks/bench_robust.py [--scenario FILE] [--repeats R]
      [--skip-plain]

Timings are wall-clock medians and vary with the machine and its load.
"""

from __future__ import annotations

import argparse
import math
import statistics
import time
from collections.abc import Callable
from dataclasses import replace
from pathlib import Path
from unittest import mock

import numpy as np
from numpy.typing import NDArray
from scipy.integrate import solve_ivp

import antiswing.planning.minimax as minimax
from antiswing.planning.planner import LineProblem, plan, plan_line
from antiswing.planning.scenario import load_scenario

Arr = NDArray[np.float64]
GOAL_MS = 50.0
DEFAULT_SCENARIO = Path(__file__).resolve().parents[1] / "examples" / "paper.toml"


def plain_band_end_states(
    u: Arr, du: Arr, lengths: Arr, zeta: float, g: float, phi: float, dt: float
) -> tuple[Arr, Arr]:
    """``minimax._band_end_states`` with solve_ivp and forward finite differences."""
    t_half = np.arange(u.size) * (dt / 2)
    T = float(t_half[-1])

    def final(acc: Arr, L: float) -> Arr:
        cw = 2 * zeta * math.sqrt(g / L)

        def rhs(t: float, x: Arr) -> list[float]:
            a = float(np.interp(t, t_half, acc))
            return [x[1], -cw * x[1] - (a * math.cos(x[0] - phi) + g * math.sin(x[0])) / L]

        sol = solve_ivp(rhs, (0.0, T), [0.0, 0.0], rtol=1e-9, atol=1e-12)
        return np.asarray(sol.y[:, -1])

    end = np.empty((lengths.size, 2))
    jac = np.empty((lengths.size, 2, du.shape[0]))
    h = 1e-6
    for j, L in enumerate(lengths):
        end[j] = final(u, float(L))
        for k in range(du.shape[0]):
            jac[j, :, k] = (final(u + h * du[k], float(L)) - end[j]) / h
    return end, jac


def median_ms(fn: Callable[[], object], repeats: int) -> float:
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return 1e3 * statistics.median(times)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenario", default=str(DEFAULT_SCENARIO))
    ap.add_argument("--repeats", type=int, default=21)
    ap.add_argument("--skip-plain", action="store_true", help="skip the (minutes long) plain run")
    args = ap.parse_args()
    sc = load_scenario(args.scenario)
    t_zv = plan_line(sc.line_problem(), "zv").motion_end_s
    t_zvd = plan_line(sc.line_problem(), "zvd").motion_end_s
    ok = True
    cases = (("scenario's T_f", sc.duration), ("ZV's total time", t_zv), ("ZVD's", t_zvd))
    for label, duration in cases:
        s = replace(sc, duration=duration)
        p = plan(s, "robust")  # warm-up (numba loads its cache)
        ours = median_ms(lambda s=s: plan(s, "robust"), args.repeats)
        line = median_ms(
            lambda s=s: plan_line(s.line_problem(), "robust", rate_hz=s.rate_hz), args.repeats
        )
        pb = s.line_problem()

        def design(pb: LineProblem = pb) -> minimax.MinimaxMove:
            return minimax.solve_minimax_move(
                pb.pendulum, pb.distance, pb.duration, pb.accel_limit, pb.robust
            )

        move = design()
        ours_design = median_ms(design, args.repeats)
        fast = ours < GOAL_MS
        ok &= fast
        print(
            f"{sc.name}, robust at {label} {duration:.3f} s (+-{100 * s.robust.tolerance:g} %): "
            f"plan() median {ours:7.2f} ms over {args.repeats} "
            f"(goal < {GOAL_MS:g} ms: {'ok' if fast else 'MISSED'}); line plan alone "
            f"{line:7.2f} ms; worst residual (design model) "
            f"{math.degrees(move.worst_residual_swing):.4g} deg, objective: {p.message}"
        )
        if args.skip_plain:
            print(f"  the minimax design alone: ours {ours_design:7.2f} ms")
            continue
        with mock.patch.object(minimax, "_band_end_states", plain_band_end_states):
            t0 = time.perf_counter()
            move_plain = design()
            plain = 1e3 * (time.perf_counter() - t0)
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
