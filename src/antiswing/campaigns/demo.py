"""``make demo``: the paper's case with every method, a comparison table, where the files are.

Run as ``python -m antiswing.campaigns.demo [SCENARIO] [--out DIR]``. A method for which the
scenario's duration is too short (``robust`` on the paper's 3 s) is planned at its shortest
feasible duration, marked ``*`` in the tables and explained below them.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from antiswing.errors import AntiswingError
from antiswing.outputs.export import figure_png, render_outputs, write_result
from antiswing.planning.planner import METHODS, Plan, plan_feasible
from antiswing.planning.scenario import Scenario, load_scenario

__all__ = ["DemoPlans", "comparison_table", "main", "plan_every_method", "poses_table"]

_COLUMNS = (
    ("method", "{:<8}", lambda p: p.method),
    ("T_f s", "{:>6.3f}", lambda p: p.scenario.duration),
    ("s(Tf) err m", "{:>11.4g}", lambda p: p.metrics.final_position_error_m),
    ("v(Tf) m/s", "{:>10.4g}", lambda p: p.metrics.tcp_speed_at_tf_m_s),
    ("end s", "{:>7.3f}", lambda p: p.metrics.motion_end_s),
    ("rest err m", "{:>10.4g}", lambda p: p.metrics.rest_position_error_m),
    ("max sw deg", "{:>10.3f}", lambda p: p.metrics.max_swing_deg),
    ("resid deg", "{:>10.4g}", lambda p: p.metrics.residual_swing_deg),
    ("min v m/s", "{:>10.4g}", lambda p: p.metrics.min_tcp_speed_m_s),
    ("peak a", "{:>7.3f}", lambda p: p.metrics.peak_tcp_accel_m_s2),
    ("objective", "{:<9}", lambda p: "met" if p.success else "missed"),
)


def comparison_table(plans: Sequence[Plan], notes: dict[str, str] | None = None) -> str:
    """Plain-text table of the key metrics, one row per plan; the methods in ``notes`` are
    marked ``*`` and their note printed below."""
    notes = notes or {}
    head = " ".join(
        f"{name:>{len(fmt.format(f(plans[0])))}}" if ">" in fmt else f"{name:<8}"
        for name, fmt, f in _COLUMNS
    )
    rows = [head]
    for p in plans:
        cells = [fmt.format(f(p)) for _, fmt, f in _COLUMNS]
        if p.method in notes:
            cells[0] = f"{p.method + '*':<8}"
        rows.append(" ".join(cells))
    rows += [f"* {m}: {note}" for m, note in notes.items()]
    return "\n".join(rows)


@dataclass(frozen=True)
class DemoPlans:
    """Every method's plan of one scenario.

    Attributes
    ----------
    plans : list of Plan
        In the order of :data:`METHODS`; a method whose scenario duration is too short is
        planned at its shortest feasible duration (its ``plan.scenario.duration``).
    notes : dict of str to str
        The methods planned at another duration, and why.
    failed : dict of str to str
        The methods that could not plan at all, with the reason.
    """

    plans: list[Plan]
    notes: dict[str, str] = field(default_factory=dict)
    failed: dict[str, str] = field(default_factory=dict)


def plan_every_method(sc: Scenario) -> DemoPlans:
    """Plan ``sc`` with every method; one too short is planned at its shortest duration."""
    plans: list[Plan] = []
    notes: dict[str, str] = {}
    failed: dict[str, str] = {}
    for m in METHODS:
        try:
            fp = plan_feasible(sc, m)
        except AntiswingError as err:
            failed[m] = str(err)
            continue
        plans.append(fp.plan)
        if fp.note is not None:
            notes[m] = fp.note
    return DemoPlans(plans, notes, failed)


def poses_table(p: Plan) -> str:
    """Kinematics of the start A and the end B of a plan: TCP (m) and joint angles (deg)."""
    jt = p.joints
    rows = ["pose  x [m]     y [m]     z [m]     q1 [deg]  q2 [deg]  q3 [deg]  |det J| [m^3]"]
    for label, k in (("A", 0), ("B", -1)):
        r, q = jt.r[k], np.degrees(jt.q[k])
        rows.append(
            f"{label:<5} {r[0]:<9.4f} {r[1]:<9.4f} {r[2]:<9.4f} {q[0]:<9.3f} {q[1]:<9.3f} "
            f"{q[2]:<9.3f} {abs(jt.det_J[k]):.3f}"
        )
    return "\n".join(rows)


def main(argv: Sequence[str] | None = None) -> int:
    """Plan the scenario with every method, write the outputs, print the comparison."""
    ap = argparse.ArgumentParser(prog="python -m antiswing.campaigns.demo")
    ap.add_argument("scenario", nargs="?", default="examples/paper.toml")
    ap.add_argument("--out", default="out/demo")
    args = ap.parse_args(argv)
    try:
        sc = load_scenario(args.scenario)
        every = plan_every_method(sc)
        plans = every.plans
        if not plans:
            raise AntiswingError("no method could plan the scenario")
        baseline = plans[0]
        rendered = {
            p.method: render_outputs(p, formats=("csv", "json", "ros"), baseline=baseline)
            for p in plans
        }
    except AntiswingError as e:
        print(f"antiswing demo: error: {e}", file=sys.stderr)
        return 2
    out = Path(args.out)
    print(poses_table(next((p for p in plans if p.success), plans[-1])))
    print()
    print(
        f"scenario {sc.name}: {sc.distance:g} m in {sc.duration:g} s along "
        f"({', '.join(f'{x:.3f}' for x in sc.direction)}), cable {sc.cable_length:g} m"
    )
    print(comparison_table(plans, every.notes))
    print()
    for p in plans:
        if not p.success:
            print(f"{p.method}: {p.message}")
    for m, why in every.failed.items():
        print(f"{m}: not planned: {why}")
    print("\nMuJoCo check (the paper's Fig. 10): joint references driven in a multibody model")
    print(validation_table(plans, out, rendered, every.notes))
    print(
        f"\noutputs: {out.resolve()}/<method>/ (metrics.json, trajectory.csv/.json/.ros.yaml, "
        "fig7_motion.png, fig8_learning.png (paper), fig9_joints.png, validation.json, "
        "fig10_validation.png)"
    )
    return 0


def validation_table(
    plans: Sequence[Plan],
    out: Path,
    rendered: dict[str, dict[str, bytes]] | None = None,
    notes: dict[str, str] | None = None,
) -> str:
    """Validate each plan in MuJoCo, write its result directory ``out/<method>`` (its
    ``rendered`` plan files and the validation's), tabulate (``*``: see ``notes``)."""
    from antiswing.checks.validation import validate

    rendered = rendered or {}
    notes = notes or {}
    rows = [
        f"{'method':<8} {'TCP err mm':>10} {'swing err deg':>13} {'out-of-plane deg':>16} "
        f"{'residual deg':>12} {'model resid deg':>15} {'wall s':>7}"
    ]
    winch: list[str] = []
    for p in plans:
        if p.payload_move is not None:  # a 3-D payload path on a winch: its own MuJoCo model
            winch.append(_payload_row(p, out, rendered.get(p.method, {})))
            continue
        v = validate(p)
        d = v.to_dict()
        write_result(
            {
                **rendered.get(p.method, {}),
                "validation.json": (json.dumps(d, indent=2) + "\n").encode(),
                "fig10_validation.png": figure_png(v.plot()),
            },
            out / p.method,
        )
        name = p.method + ("*" if p.method in notes else "")
        rows.append(
            f"{name:<8} {d['tcp_max_error_m'] * 1e3:>10.4f} {d['swing_max_error_deg']:>13.4f} "
            f"{d['out_of_plane_max_deg']:>16.4f} {d['residual_swing_deg']:>12.4g} "
            f"{d['model_residual_swing_deg']:>15.4g} {d['wall_time_s']:>7.2f}"
        )
    return "\n".join(rows + winch)


def _payload_row(p: Plan, out: Path, rendered: dict[str, bytes]) -> str:
    """The MuJoCo check of a ``payload`` plan (the cable on a winch), its result directory and
    its line of the table."""
    from antiswing.checks.payload_validation import validate_payload

    v = validate_payload(p)
    d = {
        "method": p.method,
        "path_max_error_m": v.path_max_error_m,
        "rest_max_error_m": v.rest_max_error_m,
        "residual_swing_deg": v.residual_swing_deg,
    }
    write_result(
        {**rendered, "validation.json": (json.dumps(d, indent=2) + "\n").encode()}, out / p.method
    )
    return (
        f"{p.method:<8} (MuJoCo winch) payload off its designed path by up to "
        f"{v.path_max_error_m * 1e3:.4f} mm during the move, {v.rest_max_error_m * 1e3:.4f} mm "
        f"after it; residual swing {v.residual_swing_deg:.4g} deg"
    )


if __name__ == "__main__":
    sys.exit(main())
