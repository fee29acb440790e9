"""The report's vessel section and ``docs/vessel.md``'s closed-loop table.

The same move on the same vessel three ways: without compensation, with feedforward
compensation, with feedforward compensation and the antiswing feedback, each in closed loop
(:func:`antiswing.simulation.closedloop.simulate_scenario`, move and hold), side by side:
world payload error, swing, joint speed usage. :func:`vessel_section` gives the HTML (with an
embedded figure of the motion and the three runs) that the report includes, for an ideal
measurement and the scenario's own (``control.latency_s``, ``control.noise.*``);
:func:`closed_loop_table` the Markdown table, for an ideal measurement (no latency, no noise)
and for 50 ms latency with the default noise.

Regenerate ``docs/vessel.md``'s tables:
``PYTHONPATH=src python -m antiswing.outputs.vessel_section examples/stewart.toml
examples/north-sea.toml`` (the three cases) and ``PYTHONPATH=src python -m
antiswing.outputs.vessel_section --limits examples/north-sea.toml`` (:func:`limits_table`: the
sea states where the closed loop needs more than the crane's joint limits).
"""

from __future__ import annotations

import base64
import html
import math
import sys
from dataclasses import replace
from typing import TYPE_CHECKING, NamedTuple

import numpy as np

from antiswing.errors import AntiswingError
from antiswing.planning.control import ControlSettings
from antiswing.planning.planner import Plan, plan
from antiswing.planning.scenario import Scenario, load_scenario
from antiswing.simulation.closedloop import ClosedLoopResult, loop_settings, simulate_scenario

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = [
    "CASES",
    "SEA_STATES",
    "VesselComparison",
    "closed_loop_table",
    "compare",
    "limits_table",
    "vessel_section",
]

#: Sea states (Hs m, Tp s) of :func:`limits_table`.
SEA_STATES = ((2.5, 8.0), (3.5, 8.0), (4.5, 8.0), (5.5, 8.0), (2.5, 11.0), (3.5, 11.0))

#: The three cases: label, compensation, feedback.
CASES = (
    ("no compensation", "none", "none"),
    ("feedforward", "feedforward", "none"),
    ("feedforward + feedback", "feedforward", "antiswing"),
)
#: The latency of the realistic measurement, s.
LATENCY_S = 0.05


class VesselComparison(NamedTuple):
    """The three closed-loop runs of one scenario under one measurement."""

    scenario: Scenario
    measurement: str
    runs: tuple[ClosedLoopResult, ...]


def compare(
    sc: Scenario, *, ideal: bool, the_plan: Plan | None = None, latency_s: float | None = None
) -> VesselComparison:
    """The three :data:`CASES` of ``sc``: ``ideal`` (no latency, no noise) or with the
    scenario's noise and ``latency_s`` (s; default the scenario's ``control.latency_s``)."""
    p = plan(sc) if the_plan is None else the_plan
    base = loop_settings(sc)
    if ideal:
        cs = replace(base, latency_s=0.0, noise_motion_m=0.0, noise_motion_rad=0.0,
                     noise_swing_rad=0.0)  # fmt: skip
        what = "ideal (no latency, no noise)"
    else:
        cs = base if latency_s is None else replace(base, latency_s=latency_s)
        what = (
            f"{cs.latency_s * 1e3:.0f} ms latency, noise {cs.noise_motion_m * 1e3:g} mm / "
            f"{math.degrees(cs.noise_motion_rad):g} deg / {math.degrees(cs.noise_swing_rad):g} deg"
        )
    runs = tuple(
        simulate_scenario(sc, the_plan=p, settings=_case(cs, comp, fb)) for _, comp, fb in CASES
    )
    return VesselComparison(sc, what, runs)


def _case(cs: ControlSettings, comp: str, fb: str) -> ControlSettings:
    return replace(cs, compensation=comp, feedback=fb)  # type: ignore[arg-type]


def _motion(sc: Scenario) -> str:
    t = np.linspace(0.0, 3600.0, 36001)
    x = sc.vessel.motion.dofs(t).x
    sd = x.std(axis=0)
    return (
        f"heave {sd[2]:.3g} m, roll {math.degrees(sd[3]):.3g} deg, pitch "
        f"{math.degrees(sd[4]):.3g} deg (std over 1 h)"
    )


def _rows(cmp: VesselComparison) -> list[list[str]]:
    rows = []
    for (label, _, _), r in zip(CASES, cmp.runs, strict=True):
        m = r.metrics
        use = ", ".join(f"{u:.2f}" for u in m["joint_speed_usage"])
        rows.append(
            [
                cmp.scenario.name,
                cmp.measurement,
                label,
                f"{m['payload_max_error_m'] * 1e3:.3g}",
                f"{m['payload_rms_error_m'] * 1e3:.3g}",
                f"{m['hold_swing_max_deg']:.3g}",
                f"{m['tcp_world_max_error_m'] * 1e3:.3g}",
                use + (" (saturated)" if m["saturated"] else ""),
            ]
        )
    return rows


HEADER = (
    "example", "measurement", "case", "payload error max (mm)", "payload error rms (mm)",
    "hold swing max (deg)", "world TCP error max (mm)", "joint speed usage",
)  # fmt: skip


def closed_loop_table(paths: list[str]) -> str:
    """The Markdown table of ``docs/vessel.md`` for the scenario files ``paths``."""
    lines = ["| " + " | ".join(HEADER) + " |", "|" + " --- |" * len(HEADER)]
    for path in paths:
        sc = load_scenario(path)
        p = plan(sc)
        for ideal in (True, False):
            cmp = compare(sc, ideal=ideal, the_plan=p, latency_s=LATENCY_S)
            lines += ["| " + " | ".join(r) + " |" for r in _rows(cmp)]
    return "\n".join(lines) + "\n"


def _figure(sc: Scenario, cmp: VesselComparison) -> Figure:
    from matplotlib.figure import Figure

    fig = Figure(figsize=(8.0, 7.5), layout="constrained")
    ax0, ax1, ax2 = (fig.add_subplot(3, 1, i + 1) for i in range(3))
    t = cmp.runs[0].t
    d = sc.vessel.motion.dofs(t)
    ax0.plot(t, sc.vessel.motion.elevation(t), label="wave elevation [m]")
    ax0.plot(t, d.x[:, 2], label="heave [m]")
    ax0.plot(t, np.degrees(d.x[:, 3]), label="roll [deg]")
    ax0.plot(t, np.degrees(d.x[:, 4]), label="pitch [deg]")
    ax0.set_ylabel("vessel")
    for (label, _, _), r in zip(CASES, cmp.runs, strict=True):
        ax1.semilogy(r.t, 1e3 * np.linalg.norm(r.payload - r.payload_ref, axis=1) + 1e-6,
                     label=label)  # fmt: skip
        ax2.plot(r.t, np.degrees(r.swing_total), label=label)
    ax1.set_ylabel("payload error [mm]")
    ax2.set_ylabel("swing [deg]")
    ax2.set_xlabel("t [s]")
    for ax in (ax0, ax1, ax2):
        ax.axvline(cmp.runs[0].motion_end_s, color="0.6", lw=0.8)
        ax.grid(True, alpha=0.3)
        ax.legend(loc="best", fontsize=8)
    return fig


def vessel_section(sc: Scenario, the_plan: Plan | None = None) -> str:
    """The body of the report's vessel section of ``sc`` (HTML, self-contained; empty if the
    vessel does not move): the sea state and motion, and the three cases side by side under an
    ideal measurement and the scenario's (its latency and noise). The report gives it its
    heading."""
    if not sc.vessel.moves:
        return ""
    from antiswing.outputs.export import figure_png

    p = plan(sc) if the_plan is None else the_plan
    cmps = [compare(sc, ideal=ideal, the_plan=p) for ideal in (True, False)]
    esc = html.escape
    out = [
        f"<p>{esc(_motion(sc))}. The three cases under an ideal measurement and under the "
        "scenario's (its <code>control.latency_s</code> and <code>control.noise.*</code>).</p>"
    ]
    out.append("<table><tr>" + "".join(f"<th>{esc(h)}</th>" for h in HEADER[1:]) + "</tr>")
    for cmp in cmps:
        for r in _rows(cmp):
            out.append("<tr>" + "".join(f"<td>{esc(c)}</td>" for c in r[1:]) + "</tr>")
    out.append("</table>")
    png = base64.b64encode(figure_png(_figure(sc, cmps[1]))).decode()
    out.append(f"<img alt='vessel motion and the three cases' src='data:image/png;base64,{png}'>")
    return "\n".join(out)


def limits_table(path: str) -> str:
    """Markdown: the scenario at :data:`SEA_STATES`, compensation and feedback, 50 ms latency
    and the default noise, move and hold: the payload error, or the joint limit the plan or
    the closed loop needs more than."""
    lines = [
        "| Hs (m) | Tp (s) | payload error max (mm) | limits |",
        "| --- | --- | --- | --- |",
    ]
    for hs, tp in SEA_STATES:
        sc = load_scenario(path, [f"vessel.sea.hs_m={hs}", f"vessel.sea.tp_s={tp}"])
        cs = replace(loop_settings(sc), latency_s=LATENCY_S, feedback="antiswing")
        try:
            r = simulate_scenario(sc, settings=cs)
        except AntiswingError as e:  # the plan itself breaks a limit
            lines.append(f"| {hs:g} | {tp:g} | - | plan refused: {e} |")
            continue
        lim = "within them" if r.success else r.message
        lines.append(f"| {hs:g} | {tp:g} | {r.metrics['payload_max_error_m'] * 1e3:.3g} | {lim} |")
    return "\n".join(lines) + "\n"


if __name__ == "__main__":  # pragma: no cover
    if sys.argv[1:2] == ["--limits"]:
        sys.stdout.write("".join(limits_table(p) for p in sys.argv[2:]))
    else:
        sys.stdout.write(closed_loop_table(sys.argv[1:]))
