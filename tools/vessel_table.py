"""Print the vessel tables of ``docs/vessel.md`` (markdown): the examples with and without
feedforward compensation, and the sea states where the offshore crane's limits stop it.

Run: ``PYTHONPATH=src python tools/vessel_table.py``.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from antiswing.errors import AntiswingError
from antiswing.planning.planner import plan
from antiswing.planning.scenario import load_scenario

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def _motion_std(sc_path: Path) -> str:
    sc = load_scenario(sc_path)
    x = sc.vessel.motion.dofs(np.arange(0.0, 3600.0, 0.25)).x
    std = x.std(axis=0)
    return (
        f"heave {std[2]:.3f} m, roll {math.degrees(std[3]):.2f} deg, "
        f"pitch {math.degrees(std[4]):.2f} deg (standard deviations over 1 h)"
    )


def _metres(x: float | None) -> str:
    return "< 1e-9 (round-off)" if x is not None and x < 1e-9 else f"{x:.3g}"


def examples_table() -> str:
    rows = [
        "| example | motion | compensation | world TCP off the line, max (m) | "
        "joint speed usage max abs(q')/limit |",
        "| --- | --- | --- | --- | --- |",
    ]
    for name in ("stewart", "north-sea"):
        path = EXAMPLES / f"{name}.toml"
        for comp in ("feedforward", "none"):
            sc = load_scenario(path, [f'control.compensation="{comp}"'])
            p = plan(sc)
            use = np.abs(p.joints.qd).max(axis=0) / sc.crane.qd_max
            err = p.metrics.tcp_world_max_error_m
            rows.append(
                f"| {name} | {_motion_std(path)} | {comp} | {_metres(err)} | "
                + ", ".join(f"{u:.2f}" for u in use)
                + " |"
            )
    return "\n".join(rows)


def limits_table() -> str:
    rows = [
        "| Hs (m) | Tp (s) | feedforward on the north-sea move |",
        "| --- | --- | --- |",
    ]
    path = EXAMPLES / "north-sea.toml"
    for hs in (2.5, 3.5, 4.5, 5.5, 6.5):
        for tp in (8.0, 11.0):
            sc = load_scenario(path, [f"vessel.sea.hs_m={hs}", f"vessel.sea.tp_s={tp}"])
            try:
                p = plan(sc)
                use = np.abs(p.joints.qd).max(axis=0) / sc.crane.qd_max
                i = int(np.argmax(use))
                res = f"feasible; highest speed usage {use[i]:.2f} ({sc.crane.joint_names[i]})"
            except AntiswingError as e:
                res = f"impossible: {e}"
            rows.append(f"| {hs:g} | {tp:g} | {res} |")
    return "\n".join(rows)


if __name__ == "__main__":
    print(examples_table())
    print()
    print(limits_table())
