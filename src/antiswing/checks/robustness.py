"""Robustness to a wrong cable length: plan for the nominal length, run on the true one.

Each method's planned TCP acceleration ``s''(t)`` is replayed open loop (the paper's method is
an open-loop method too: its antiswing term and learning run on the model, offline) on a payload
whose cable is ``(1 + error)`` times the planned length; the residual swing is the largest
``|th|`` over ten periods of the true pendulum after the motion, the TCP held still.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from antiswing.errors import AntiswingError
from antiswing.models.payload import simulate_line
from antiswing.planning.planner import LinePlan, Method, free_swing, plan_line
from antiswing.planning.problem import LINE_METHODS

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from antiswing.planning.scenario import Scenario

__all__ = ["RobustnessResult", "replay_residual_swing", "robustness"]


def replay_residual_swing(lp: LinePlan, cable_length: float) -> float:
    """Residual swing (rad) of a line plan replayed open loop with another cable length (m)."""
    pend = replace(lp.problem.pendulum, cable_length=cable_length)
    sim = simulate_line(pend, lp.sdd_half, lp.dt)
    hold = free_swing(pend, lp.dt, float(sim.theta[-1]), float(sim.thetad[-1]))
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
        The methods that could not plan the scenario, with the reason.
    """

    nominal_cable_length_m: float
    errors_pct: NDArray[np.float64]
    residual_swing_deg: dict[str, NDArray[np.float64]]
    failed: dict[str, str] = field(default_factory=dict)

    def to_dict(self) -> dict[str, object]:
        """JSON-ready dict."""
        return {
            "nominal_cable_length_m": self.nominal_cable_length_m,
            "errors_pct": self.errors_pct.tolist(),
            "residual_swing_deg": {m: v.tolist() for m, v in self.residual_swing_deg.items()},
            "failed": dict(self.failed),
        }

    def table(self) -> str:
        """A plain-text table: one row per error, one column per method (deg)."""
        methods = list(self.residual_swing_deg)
        head = f"{'error %':>8} " + " ".join(f"{m:>10}" for m in methods)
        rows = [head]
        for i, e in enumerate(self.errors_pct):
            vals = " ".join(f"{self.residual_swing_deg[m][i]:10.4f}" for m in methods)
            rows.append(f"{e:8.1f} {vals}")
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

    A method that cannot plan the scenario (e.g. ``robust`` with too short a duration) is left
    out and listed in ``failed``; if none can, this raises the reasons.
    """
    errs = np.asarray(errors_pct, dtype=float)
    if errs.ndim != 1 or errs.size == 0 or np.any(~np.isfinite(errs)) or np.any(errs <= -100):
        raise ValueError("errors_pct must be finite percentages > -100")
    l0 = scenario.cable_length
    total, done = len(methods) * errs.size, 0
    out: dict[str, NDArray[np.float64]] = {}
    failed: dict[str, str] = {}
    for m in methods:
        try:
            lp = plan_line(scenario.line_problem(), m, rate_hz=scenario.rate_hz)
        except AntiswingError as why:
            failed[m] = str(why)
            done += errs.size
            if progress is not None:
                progress(done, total)
            continue
        vals = []
        for e in errs:
            vals.append(math.degrees(replay_residual_swing(lp, l0 * (1 + e / 100.0))))
            done += 1
            if progress is not None:
                progress(done, total)
        out[m] = np.array(vals)
    if not out:
        raise AntiswingError("no method could plan this scenario: " + "; ".join(failed.values()))
    return RobustnessResult(
        nominal_cable_length_m=l0, errors_pct=errs, residual_swing_deg=out, failed=failed
    )
