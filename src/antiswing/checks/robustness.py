"""Robustness to a wrong cable length: plan for the nominal length, run on the true one.

Each method's planned TCP acceleration ``s''(t)`` is replayed open loop (the paper's method is
an open-loop method too: its antiswing term and learning run on the model, offline) on a payload
whose cable is ``(1 + error)`` times the planned length; the residual swing is the largest
``|th|`` over ten periods of the true pendulum after the motion, the TCP held still.

A method that needs a longer move than the scenario's (``robust`` on the paper's 3 s) is planned
at its shortest feasible duration instead of being left out; the result says so
(:attr:`RobustnessResult.durations_s`, :attr:`RobustnessResult.notes`, the table).
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from antiswing.errors import AntiswingError
from antiswing.models.payload import simulate_line
from antiswing.planning.planner import (
    LinePlan,
    Method,
    at_shortest_if_too_short,
    held_swing,
    plan_line,
    replay_on_path,
    shortest_note,
)
from antiswing.planning.problem import LINE_METHODS, LineProblem

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from antiswing.planning.scenario import Scenario

__all__ = ["RobustnessResult", "replay_residual_swing", "robustness"]


def replay_residual_swing(lp: LinePlan, cable_length: float) -> float:
    """Residual swing (rad) of a line plan replayed open loop with another cable length (m)."""
    pend = replace(lp.problem.pendulum, cable_length=cable_length)
    sim = simulate_line(pend, lp.sdd_half, lp.dt)
    hold = held_swing(pend, lp.dt, sim, -1)
    return float(np.abs(hold.theta).max())


@dataclass(frozen=True, eq=False)
class RobustnessResult:
    """Residual swing against cable-length error.

    Attributes
    ----------
    nominal_cable_length_m : float
    errors_pct : ndarray, shape (E,)
        True length minus planned, in percent of the planned length.
    residual_swing_deg : dict of str to ndarray, shape (E,)
        Per method that could plan the scenario, deg.
    failed : dict of str to str
        The methods that could not plan the scenario at all, with the reason.
    durations_s : dict of str to float
        The move duration each method of ``residual_swing_deg`` was planned for, s: the
        scenario's, or the method's shortest feasible one where the scenario's is too short.
    notes : dict of str to str
        For each method not planned at the scenario's duration: what was done and why (one
        line, for tables and reports).
    """

    nominal_cable_length_m: float
    errors_pct: NDArray[np.float64]
    residual_swing_deg: dict[str, NDArray[np.float64]]
    failed: dict[str, str] = field(default_factory=dict)
    durations_s: dict[str, float] = field(default_factory=dict)
    notes: dict[str, str] = field(default_factory=dict)

    def to_dict(self) -> dict[str, object]:
        """JSON-ready dict."""
        return {
            "nominal_cable_length_m": self.nominal_cable_length_m,
            "errors_pct": self.errors_pct.tolist(),
            "residual_swing_deg": {m: v.tolist() for m, v in self.residual_swing_deg.items()},
            "failed": dict(self.failed),
            "durations_s": dict(self.durations_s),
            "notes": dict(self.notes),
        }

    def table(self) -> str:
        """A plain-text table with a title: one row per cable-length error (%), one column per
        method (residual swing, deg); a method marked ``*`` is explained below the table."""
        methods = list(self.residual_swing_deg)
        names = [f"{m}*" if m in self.notes else m for m in methods]
        width = max([10, *(len(n) for n in names)])
        title = (
            f"Residual swing (deg) after the move, planned for a {self.nominal_cable_length_m:g}"
            " m cable and replayed on a cable off by the error (% of the planned length)"
        )
        head = f"{'error %':>8} " + " ".join(f"{n:>{width}}" for n in names)
        rows = [title, head]
        for i, e in enumerate(self.errors_pct):
            vals = " ".join(f"{self.residual_swing_deg[m][i]:{width}.4f}" for m in methods)
            rows.append(f"{e:8.1f} {vals}")
        rows += [f"* {m}: {note}" for m, note in self.notes.items()]
        rows += [f"{m}: not planned: {why}" for m, why in self.failed.items()]
        return "\n".join(rows)

    def plot(self) -> Figure:
        """Residual swing against error, log scale (matplotlib, imported lazily)."""
        from antiswing.outputs.plots import plot_robustness

        return plot_robustness(
            self.errors_pct.tolist(),
            {m: v.tolist() for m, v in self.residual_swing_deg.items()},
            self.nominal_cable_length_m,
        )


def _plan_at(
    problem: LineProblem, method: Method, rate_hz: float, duration: float | None
) -> LinePlan:
    """``plan_line`` of ``problem``, at ``duration`` where one is given."""
    pb = problem if duration is None else replace(problem, duration=duration)
    return plan_line(pb, method, rate_hz=rate_hz)


def robustness(
    scenario: Scenario,
    *,
    errors_pct: Sequence[float] = tuple(np.linspace(-20.0, 20.0, 9)),
    methods: Sequence[Method] = LINE_METHODS,
    progress: Callable[[int, int], None] | None = None,
) -> RobustnessResult:
    """Plan with each method for the nominal cable, replay on lengths off by ``errors_pct``.

    Parameters
    ----------
    scenario : Scenario
    errors_pct : sequence of float
        Cable-length errors, percent, each > -100.
    methods : sequence of str
    progress : callable, optional
        Called as ``progress(done, total)`` after each simulation.

    Through TCP waypoints (``move.path = "waypoints"``) each plan is the line method's along
    the path (as :func:`~antiswing.planning.planner.plan` makes it) and its replay the 3-D one
    along the path, the swing taken from the vertical in any direction; the payload's own
    paths (``arc``, hoisting) are refused, as the line methods cannot plan them.

    A method for which the scenario's duration is too short (e.g. ``robust`` on the paper's
    case) is planned at its shortest feasible duration, recorded in ``durations_s`` and
    ``notes``. A method that cannot plan the scenario otherwise is left out and listed in
    ``failed``; if none can, this raises the reasons.
    """
    errs = np.asarray(errors_pct, dtype=float)
    if errs.ndim != 1 or errs.size == 0 or np.any(~np.isfinite(errs)) or np.any(errs <= -100):
        raise ValueError("errors_pct must be finite percentages > -100")
    refusal = scenario.move.line_method_refusal()
    if refusal is not None:
        raise AntiswingError(f"the robustness study replays the line methods' plans: {refusal}")
    on_path = scenario.move.path == "waypoints"  # the line methods through TCP waypoints
    if on_path:
        from antiswing.planning.tcp_path import check_reachable, line_scenario

        check_reachable(scenario)
        scenario = line_scenario(scenario)

    def residual(lp: LinePlan, length: float) -> float:
        """The residual swing (rad) of ``lp`` replayed on a cable of ``length`` m: in 3-D
        along a waypoint path (from the vertical, in any direction), else in the plane."""
        if on_path:
            rp = replay_on_path(replace(scenario, cable_length=length), lp)
            return float(rp.total_hold.max())
        return replay_residual_swing(lp, length)

    l0 = scenario.cable_length
    total, done = len(methods) * errs.size, 0
    out: dict[str, NDArray[np.float64]] = {}
    failed: dict[str, str] = {}
    durations: dict[str, float] = {}
    notes: dict[str, str] = {}
    for m in methods:
        problem = scenario.line_problem()
        try:
            lp, short = at_shortest_if_too_short(
                functools.partial(_plan_at, problem, m, scenario.rate_hz), problem.duration
            )
            if short is not None:
                notes[m] = shortest_note(short.shortest_feasible_s, problem.duration)
        except AntiswingError as why:
            failed[m] = str(why)
            done += errs.size
            if progress is not None:
                progress(done, total)
            continue
        vals = []
        for e in errs:
            vals.append(math.degrees(residual(lp, l0 * (1 + e / 100.0))))
            done += 1
            if progress is not None:
                progress(done, total)
        out[m] = np.array(vals)
        durations[m] = lp.problem.duration
    if not out:
        raise AntiswingError("no method could plan this scenario: " + "; ".join(failed.values()))
    return RobustnessResult(
        nominal_cable_length_m=l0,
        errors_pct=errs,
        residual_swing_deg=out,
        failed=failed,
        durations_s=durations,
        notes=notes,
    )
