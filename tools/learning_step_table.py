"""Print the table of ``docs/methods.md``, "Numerics of the learning" (markdown): how far the
``paper`` method's learning, Eqs. (23)-(24), with its runs integrated by RK4 at a largest step
of 1, 2, 5 and 10 ms (``planner.paper_learning``), is from the same learning with every run
integrated by scipy's DOP853 at rtol 1e-12 (an independent integration of Eqs. 17-20 written
here), on the paper's case: the largest difference of ``e(k)`` and of ``p_r(k)`` over
``k = 1..11``.

Run: ``PYTHONPATH=src python tools/learning_step_table.py``.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
from numpy.typing import NDArray
from scipy.integrate import solve_ivp

from antiswing.planning.line_plan import line_grid
from antiswing.planning.planner import LEARNING_MAX_STEP, LineProblem, paper_learning
from antiswing.planning.scenario import load_scenario

PAPER = Path(__file__).resolve().parents[1] / "examples" / "paper.toml"
STEPS_MS = (1.0, 2.0, 5.0, 10.0)


def dop853_learning(pb: LineProblem) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """e(k) and p_r(k), m, with each run over [0, T_f] integrated by DOP853 at rtol 1e-12."""
    l, g, T = pb.pendulum.cable_length, pb.pendulum.g, pb.duration
    a, b, gam = pb.gains.alpha, pb.gains.beta, pb.gains.gamma
    c = 2 * pb.pendulum.damping_ratio * pb.pendulum.omega0
    errors, prs = [], []
    p_r = pb.distance
    for _ in range(pb.learning.iterations):
        k = p_r / T**2

        def rhs(t: float, x: NDArray[np.float64], k: float = k) -> list[float]:
            sd, th, thd = x[1], x[2], x[3]
            tau = t / T
            sdd = k * 60.0 * tau * (1 - tau) * (1 - 2 * tau)  # Eq. (25), twice derived
            sdd += gam * (-g * math.sin(th) + a * l * thd + b * (thd + a * th)) / math.cos(th)
            return [sd, sdd, thd, -c * thd - (sdd * math.cos(th) + g * math.sin(th)) / l]

        sol = solve_ivp(rhs, (0.0, T), [0.0] * 4, method="DOP853", rtol=1e-12, atol=1e-14)
        e = pb.distance - float(sol.y[0, -1])
        errors.append(e)
        prs.append(p_r)
        p_r = pb.learning.eta * e + p_r
    return np.array(errors), np.array(prs)


def learning_step_table(scenario: str | Path = PAPER) -> str:
    """The markdown table."""
    pb = load_scenario(scenario).line_problem()
    errors, prs = dop853_learning(pb)
    rows = [
        "| largest RK4 step | steps over T_f | max abs e(k) difference, m | "
        "max abs p_r(k) difference, m |",
        "| --- | --- | --- | --- |",
    ]
    for ms in STEPS_MS:
        hist = paper_learning(pb, max_step=ms * 1e-3)
        de = float(np.abs(hist.errors_m - errors).max())
        dp = float(np.abs(hist.p_r_m - prs).max())
        _, n = line_grid(pb, None, closed_loop=True, max_step=ms * 1e-3)
        mark = " (the learning's)" if ms * 1e-3 == LEARNING_MAX_STEP else ""
        rows.append(f"| {ms:g} ms{mark} | {n} | {de:.1e} | {dp:.1e} |")
    return "\n".join(rows)


if __name__ == "__main__":
    print(learning_step_table())
