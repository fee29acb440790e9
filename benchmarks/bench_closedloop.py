"""Benchmark: the closed-loop 3-D simulation (``antiswing simulate``), against plain solve_ivp.

Times :func:`antiswing.simulation.closedloop.simulate_scenario` on a given plan (the move and
the 20 s hold; a 100 Hz controller with latency, noise, feedforward compensation and antiswing
feedback; the compiled plant), median over R repeats after one warm-up call (numba compiles or
loads its cache then), the whole call timed (set-up, compiled loop, joint references, metrics).
Prints the median, the simulated time over it (the real-time factor; goal at least 1000x) and
the loop's own factor (``metrics["realtime_factor"]``).

In the same process it times a plain reference of the same plant: ``scipy.integrate.solve_ivp``
(RK45, rtol 1e-8, atol 1e-10) of the spherical pendulum (the Cartesian equations of
:mod:`antiswing.models.spherical`) hung from the world TCP of the planned move on the moving
base, the pivot acceleration evaluated at each call from the plan and the vessel's base state
(no controller: the plain model alone). It prints its median and the ratio plain / ours, and
the largest distance between the two payloads on a run without noise or latency (they differ
by what the controller's estimation leaves).

Run:  PYTHONPATH=src python benchmarks/bench_closedloop.py [--repeats R]

Timings are wall-clock medians and vary with the machine and its load.
"""

from __future__ import annotations

import argparse
import math
import statistics
from pathlib import Path

import numpy as np
from numpy.typing import NDArray
from scipy.integrate import solve_ivp
from timing import median_time

from antiswing.models.vessel import HarmonicMotion, Vessel
from antiswing.planning.control import ControlSettings
from antiswing.planning.planner import Plan, plan
from antiswing.planning.scenario import load_scenario
from antiswing.simulation.closedloop import simulate_scenario

Arr = NDArray[np.float64]
GOAL_FACTOR = 1000.0
PAPER = Path(__file__).resolve().parents[1] / "examples" / "paper.toml"


def stewart() -> Vessel:
    """The laboratory platform of the tests: 3 cm heave, 3 / 2 deg roll / pitch, 5-8 s."""
    amp = np.array([0.0, 0.0, 0.03, math.radians(3.0), math.radians(2.0), 0.0])
    return Vessel(
        HarmonicMotion(amp, np.array([1.0, 1.0, 5.0, 6.0, 8.0, 1.0])), np.array([0.3, 0.2, 0.5])
    )


def plain(p: Plan, vessel: Vessel, t_end: float, t_out: Arr) -> Arr:
    """The payload (len(t_out), 3) by solve_ivp: the world TCP follows the planned line
    ``r_A + s(t) u`` exactly (ideal compensation), the payload hangs still at t = 0."""
    sc = p.scenario
    l, g, zeta = sc.cable_length, sc.gravity, sc.damping
    ln = p.line
    u = sc.direction
    r_a = vessel.base_state(np.array([0.0])).to_world(p.trajectory.r[0])[0]

    def accel(t: float) -> Arr:
        sdd = float(np.interp(t, ln.t, ln.sdd)) if t <= ln.t[-1] else 0.0
        return np.asarray(sdd * u)

    def rhs(t: float, y: Arr) -> Arr:
        r, v = y[:3], y[3:]
        gv = np.array([0.0, 0.0, -g]) - accel(t)
        lam = (r @ gv + v @ v) / (r @ r)
        c = 2.0 * zeta * math.sqrt(g / l)
        perp = v - (r @ v) / (r @ r) * r
        return np.concatenate([v, gv - lam * r - c * perp])

    sol = solve_ivp(
        rhs, (0.0, t_end), [0.0, 0.0, -l, 0.0, 0.0, 0.0], t_eval=t_out, rtol=1e-8, atol=1e-10
    )
    s = np.interp(t_out, ln.t, ln.s)
    return np.asarray(r_a + s[:, None] * u + sol.y[:3].T)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=7)
    args = ap.parse_args()
    sc = load_scenario(PAPER, ["planner.method=exact"])
    p = plan(sc)
    ves = stewart()
    full = ControlSettings(feedback="antiswing", latency_s=0.05)
    simulate_scenario(sc, the_plan=p, vessel=ves, settings=full)  # warm-up (compile / cache)
    runs: list[float] = []

    def ours() -> None:
        res = simulate_scenario(sc, the_plan=p, vessel=ves, settings=full)
        runs.append(res.metrics["realtime_factor"])

    t_ours = median_time(ours, args.repeats, cpu="process")
    sim_s = p.line.motion_end_s + full.hold_s
    quiet = ControlSettings(noise_motion_m=0.0, noise_motion_rad=0.0, noise_swing_rad=0.0)
    ref = simulate_scenario(sc, the_plan=p, vessel=ves, settings=quiet)
    t_out = ref.t[:: max(1, (ref.t.size - 1) // 2000)]
    t_plain = median_time(
        lambda: plain(p, ves, sim_s, t_out), max(1, args.repeats // 3), cpu="process"
    )
    pay = plain(p, ves, sim_s, t_out)
    idx = np.searchsorted(ref.t, t_out)
    diff = float(np.abs(ref.payload[idx] - pay).max())
    f_wall, f_cpu = sim_s / t_ours.wall, sim_s / t_ours.cpu
    verdict = (
        f"{'met' if f_cpu >= GOAL_FACTOR else 'MISSED'} on CPU time, "
        f"{'met' if f_wall >= GOAL_FACTOR else 'MISSED'} on wall time"
    )
    print(f"closed loop, paper crane on a harmonic platform, {sim_s:.1f} s simulated, 100 Hz")
    print(
        f"  ours  (simulate_scenario, whole call): median {t_ours.wall * 1e3:.2f} ms wall = "
        f"{f_wall:.0f}x real time, {t_ours.cpu * 1e3:.2f} ms CPU = {f_cpu:.0f}x "
        f"(goal {GOAL_FACTOR:.0f}x: {verdict}); the compiled loop alone (wall): "
        f"{statistics.median(runs):.0f}x"
    )
    print(
        f"  plain (solve_ivp RK45, same plant, no controller): median {t_plain.wall * 1e3:.1f} ms"
        f" wall, {t_plain.cpu * 1e3:.1f} ms CPU"
    )
    print(
        f"  ratio plain / ours: {t_plain.wall / t_ours.wall:.1f}x wall, "
        f"{t_plain.cpu / t_ours.cpu:.1f}x CPU"
    )
    print(f"  payload, ours (no noise, no latency) vs plain: max {diff * 1e3:.4f} mm")


if __name__ == "__main__":
    main()
