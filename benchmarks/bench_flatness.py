"""Benchmark: the ``exact`` swing design (``solve_flat_move``, its Newton iteration compiled)
against a plain numpy Newton iteration in the same process.

Times ``antiswing.planning.flatness.solve_flat_move(pendulum, p, T)`` (the non-robust design:
two coefficients, 96 Gauss-Legendre nodes), median over R calls after one warm-up call, on the
paper's pendulum and move (``examples/paper.toml``: 1 m cable, 3 m in 3 s) and on a damped
pendulum on an inclined line. Goal (issue 8, its part of the 1 ms ``exact`` plan): at most
0.03 ms warm.

In the same process, alternating with ours, it times the plain reference of
``tests/planning/test_flatness.py`` (``PlainDesign``: the basis by ``numpy.polynomial``, the
conditions and their Jacobian as numpy matrix products, ``numpy.linalg.lstsq``, the same
step rule; the check of the compiled iteration uses the same code), prints both medians, the
ratio plain / ours and the largest difference of the coefficients, relative to the larger.

Run:  PYTHONPATH=src python benchmarks/bench_flatness.py [--repeats R]

Timings are wall-clock medians and vary with the machine and its load.
"""

from __future__ import annotations

import argparse
import functools
import importlib.util
import math
from pathlib import Path
from typing import Any

import numpy as np
from timing import median_time

from antiswing.models.payload import Pendulum
from antiswing.planning.flatness import solve_flat_move

GOAL_MS = 0.03
TESTS = Path(__file__).resolve().parents[1] / "tests" / "planning" / "test_flatness.py"
CASES = {
    "paper (1 m, 3 m in 3 s)": (Pendulum(1.0), 3.0, 3.0),
    "damped, inclined 17 deg": (Pendulum(2.0, damping_ratio=0.05, elevation=0.3), 3.0, 4.0),
}


def plain_design() -> Any:
    """The class ``PlainDesign`` of the tests (loaded from its file: one plain reference)."""
    spec = importlib.util.spec_from_file_location("_flatness_tests", TESTS)
    assert spec is not None
    assert spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module.PlainDesign


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    ap.add_argument("--repeats", type=int, default=2000)
    args = ap.parse_args(argv)
    plain = plain_design()
    worst = 0.0
    for name, (pend, p, T) in CASES.items():
        move = solve_flat_move(pend, p, T)  # warm: the kernels loaded
        ref_c, _, ref_it = plain(pend, p, T).solve()
        diff = float(np.abs(move.coefficients - ref_c).max() / np.abs(ref_c).max())
        run_ours = functools.partial(solve_flat_move, pend, p, T)
        run_plain = functools.partial(lambda *a: plain(*a).solve(), pend, p, T)
        # ours before and after the reference: the better of the two medians
        ours = [median_time(run_ours, args.repeats)]
        ref = median_time(run_plain, max(args.repeats // 10, 1))
        ours.append(median_time(run_ours, args.repeats))
        ours_ms = min(t.wall_ms for t in ours)
        ref_ms = ref.wall_ms
        worst = max(worst, ours_ms)
        print(
            f"{name}: solve_flat_move {ours_ms:.4f} ms (cpu {min(t.cpu_ms for t in ours):.4f}), "
            f"{move.iterations} iterations; plain numpy {ref_ms:.3f} ms, {ref_it} iterations; "
            f"plain / ours {ref_ms / ours_ms:.0f}x; coefficients differ by {diff:.1e} (relative)"
        )
    verdict = "met" if worst <= GOAL_MS else "MISSED"
    print(f"goal: at most {GOAL_MS} ms warm: {verdict} (worst {worst:.4f} ms)")
    return 0 if math.isfinite(worst) else 1


if __name__ == "__main__":
    raise SystemExit(main())
