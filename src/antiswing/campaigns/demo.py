"""``make demo``: the paper's case with every method, a comparison table, where the files are.

Run as ``python -m antiswing.campaigns.demo [SCENARIO] [--out DIR]``.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from collections.abc import Sequence
from dataclasses import replace
from pathlib import Path

import numpy as np

from antiswing.errors import AntiswingError, InfeasibleDurationError
from antiswing.outputs.export import figure_png, render_outputs, write_outputs
from antiswing.planning.planner import METHODS, Plan, plan
from antiswing.planning.scenario import load_scenario

__all__ = ["comparison_table", "main", "poses_table"]

_COLUMNS = (
    ("method", "{:<8}", lambda p: p.method),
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


def comparison_table(plans: Sequence[Plan]) -> str:
    """Plain-text table of the key metrics, one row per plan."""
    head = " ".join(
        f"{name:>{len(fmt.format(f(plans[0])))}}" if ">" in fmt else f"{name:<8}"
        for name, fmt, f in _COLUMNS
    )
    rows = [head]
    for p in plans:
        rows.append(" ".join(fmt.format(f(p)) for _, fmt, f in _COLUMNS))
    return "\n".join(rows)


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
        plans, failed, longer = [], {}, []
        for m in METHODS:
            try:
                plans.append(plan(sc, m))
            except InfeasibleDurationError as err:  # e.g. robust needs a longer move
                failed[m] = str(err)
                if math.isfinite(err.shortest_feasible_s):
                    longer.append(plan(replace(sc, duration=err.shortest_feasible_s), m))
            except AntiswingError as err:
                failed[m] = str(err)
        if not plans:
            raise AntiswingError("no method could plan the scenario")
        baseline = plans[0]
        out = Path(args.out)
        for p in plans:
            files = render_outputs(p, formats=("csv", "json", "ros"), baseline=baseline)
            write_outputs(files, out / p.method)
    except AntiswingError as e:
        print(f"antiswing demo: error: {e}", file=sys.stderr)
        return 2
    print(poses_table(next((p for p in plans if p.success), plans[-1])))
    print()
    print(
        f"scenario {sc.name}: {sc.distance:g} m in {sc.duration:g} s along "
        f"({', '.join(f'{x:.3f}' for x in sc.direction)}), cable {sc.cable_length:g} m"
    )
    print(comparison_table(plans))
    print()
    for p in plans:
        if not p.success:
            print(f"{p.method}: {p.message}")
    for m, why in failed.items():
        print(f"{m}: not planned: {why}")
    for p in longer:
        print(f"\n{p.method} at its shortest feasible duration, {p.scenario.duration:g} s:")
        print(comparison_table([p]))
    print("\nMuJoCo check (the paper's Fig. 10): joint references driven in a multibody model")
    print(validation_table(plans, out))
    print(
        f"\noutputs: {out.resolve()}/<method>/ (metrics.json, trajectory.csv/.json/.ros.yaml, "
        "fig7_motion.png, fig8_learning.png, fig9_joints.png, validation.json, "
        "fig10_validation.png)"
    )
    return 0


def validation_table(plans: Sequence[Plan], out: Path) -> str:
    """Validate each plan in MuJoCo, write its files under ``out/<method>``, tabulate."""
    from antiswing.checks.validation import validate

    rows = [
        f"{'method':<8} {'TCP err mm':>10} {'swing err deg':>13} {'out-of-plane deg':>16} "
        f"{'residual deg':>12} {'model resid deg':>15} {'wall s':>7}"
    ]
    for p in plans:
        v = validate(p)
        d = v.to_dict()
        write_outputs(
            {
                "validation.json": (json.dumps(d, indent=2) + "\n").encode(),
                "fig10_validation.png": figure_png(v.plot()),
            },
            out / p.method,
        )
        rows.append(
            f"{p.method:<8} {d['tcp_max_error_m'] * 1e3:>10.4f} {d['swing_max_error_deg']:>13.4f} "
            f"{d['out_of_plane_max_deg']:>16.4f} {d['residual_swing_deg']:>12.4g} "
            f"{d['model_residual_swing_deg']:>15.4g} {d['wall_time_s']:>7.2f}"
        )
    return "\n".join(rows)


if __name__ == "__main__":
    sys.exit(main())
