"""Print the table of ``docs/methods.md``, "The line methods through TCP waypoints" (markdown):
each line method on the paper's crane through three TCP waypoints (up, across, down), its
residual swing in the 3-D replay at 5 s, 10 s and its shortest duration, against the same
method on a straight horizontal line of the same length.

Run: ``PYTHONPATH=src python tools/tcp_waypoints_table.py``.
"""

from __future__ import annotations

from typing import Any

from antiswing.errors import AntiswingError
from antiswing.planning.planner import plan
from antiswing.planning.scenario import scenario_from_dict

#: TCP positions (m) from the TCP at q = (-50, 60, -60) deg, (-1.038, -1.237, 1.66) m: up 0.24 m,
#: across 0.76 m, down 0.3 m (examples/waypoints.toml's payload points, 1 m higher).
WAYPOINTS = [[-1.10, -1.00, 1.90], [-1.40, -0.30, 1.90], [-1.50, 0.10, 1.60]]
METHODS = ("quintic", "zv", "zvd", "exact", "robust", "paper")


def _cell(move: dict[str, Any], method: str) -> str:
    try:
        p = plan(scenario_from_dict({"move": move, "planner": {"method": method}}))
    except AntiswingError as e:
        return f"refused ({str(e).split(' (')[0]})"
    m = p.metrics
    cell = f"{m.residual_swing_deg:.3g}"
    if move["duration"] == "shortest":
        cell = f"{m.duration_s:.3f} s ({m.binding_limit}): {cell}"
    return cell


def waypoints_table() -> str:
    length = plan(
        scenario_from_dict({"move": {"path": "waypoints", "waypoints": WAYPOINTS,
                                     "duration": 5.0}, "planner": {"method": "quintic"}})
    ).metrics.distance_m  # fmt: skip
    rows = [
        f"| method | straight line of {length:.3f} m, 5 s | waypoints, 5 s | waypoints, 10 s | "
        "waypoints, shortest duration (binding limit): residual |",
        "| --- | --- | --- | --- | --- |",
    ]
    for method in METHODS:
        line = {"distance": length, "duration": 5.0}
        cells = [_cell(line, method)] + [
            _cell({"path": "waypoints", "waypoints": WAYPOINTS, "duration": d}, method)
            for d in (5.0, 10.0, "shortest")
        ]
        rows.append(f"| `{method}` | " + " | ".join(cells) + " |")
    return "\n".join(rows)


if __name__ == "__main__":
    print(waypoints_table())
