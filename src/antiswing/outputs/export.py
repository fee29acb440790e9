"""Writing a plan to disk: metrics, trajectories (CSV, JSON, ROS 2 YAML) and figures.

Everything is rendered in memory first; each file is then written atomically (to a temporary
name in the same folder, flushed, then renamed), so an interrupted run never leaves a
half-written file that looks whole, and a failed plan writes nothing.
"""

from __future__ import annotations

import io
import json
import math
import os
import tempfile
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal

import numpy as np

from antiswing.progress import check_interrupt

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from antiswing.planning.planner import Plan

__all__ = [
    "TRAJECTORY_COLUMNS",
    "VESSEL_COLUMNS",
    "ExportFormat",
    "atomic_write",
    "figure_png",
    "render_outputs",
    "ros_trajectory",
    "trajectory_columns",
    "trajectory_table",
    "write_outputs",
]

ExportFormat = Literal["csv", "json", "ros"]

#: Columns of ``trajectory.csv`` (SI units, radians).
TRAJECTORY_COLUMNS = (
    "t", "s", "sd", "sdd", "theta", "thetad", "x", "y", "z",
    "q1", "q2", "q3", "qd1", "qd2", "qd3", "qdd1", "qdd2", "qdd3",
)  # fmt: skip
#: Columns added where a vessel moves: world TCP (m) and the six DOFs (m, rad); ``x, y, z`` are
#: then the TCP in the base frame (docs/vessel.md).
VESSEL_COLUMNS = ("xw", "yw", "zw", "surge", "sway", "heave", "roll", "pitch", "yaw")


def trajectory_columns(plan: Plan) -> tuple[str, ...]:
    """The columns of this plan's ``trajectory.csv``."""
    return TRAJECTORY_COLUMNS + (VESSEL_COLUMNS if plan.scenario.vessel.moves else ())


def atomic_write(path: Path, data: bytes) -> None:
    """Write ``data`` to ``path`` atomically (temporary file in the same folder, then rename).

    A safe point for Ctrl-C (:func:`antiswing.progress.check_interrupt`): an interrupted command
    stops before its first file.
    """
    check_interrupt()
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".part", dir=path.parent)
    umask = os.umask(0)
    os.umask(umask)
    try:
        os.chmod(tmp, 0o666 & ~umask)
        with os.fdopen(fd, "wb") as f:
            f.write(data)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def trajectory_table(plan: Plan) -> np.ndarray[Any, np.dtype[np.float64]]:
    """The samples of ``trajectory.csv``, shape (K, C), columns :func:`trajectory_columns`."""
    s, jt, tr = plan.samples, plan.joints, plan.trajectory
    cols = [tr.t, s["s"], s["sd"], s["sdd"], s["theta"], s["thetad"]]
    cols += [jt.r[:, i] for i in range(3)]
    cols += [jt.q[:, i] for i in range(3)] + [jt.qd[:, i] for i in range(3)]
    cols += [jt.qdd[:, i] for i in range(3)]
    vessel = plan.scenario.vessel
    if vessel.moves:
        from antiswing.planning.trajectory import world_tcp

        base = vessel.base_state(tr.t)
        cols += list(world_tcp(plan.scenario.crane, jt.q, base).T) + list(base.dofs.x.T)
    table = np.column_stack(cols)
    if not np.all(np.isfinite(table)):
        raise ValueError("the trajectory holds a non-finite value; nothing written")
    return table


def _csv(table: np.ndarray[Any, np.dtype[np.float64]], columns: Sequence[str]) -> bytes:
    buf = io.StringIO()
    buf.write(",".join(columns) + "\n")
    np.savetxt(buf, table, delimiter=",", fmt="%.17g")
    return buf.getvalue().encode()


def _json_trajectory(plan: Plan, table: np.ndarray[Any, np.dtype[np.float64]]) -> bytes:
    doc = {
        "scenario": plan.scenario.name,
        "method": plan.method,
        "units": "SI; angles in rad",
        "joint_names": list(plan.joints.joint_names),
        "columns": list(trajectory_columns(plan)),
        "samples": {c: table[:, i].tolist() for i, c in enumerate(trajectory_columns(plan))},
    }
    return (json.dumps(doc, indent=1, allow_nan=False) + "\n").encode()


def ros_trajectory(plan: Plan) -> dict[str, Any]:
    """The joint references as a ROS 2 ``trajectory_msgs/msg/JointTrajectory`` message (a dict).

    Fields: ``header`` (``frame_id`` "base"), ``joint_names``, and ``points``, each with
    ``positions`` (rad), ``velocities`` (rad/s), ``accelerations`` (rad/s^2), ``effort`` (empty)
    and ``time_from_start`` (``sec``, ``nanosec``).
    """
    jt = plan.joints
    points = []
    for k in range(jt.t.size):
        sec = math.floor(jt.t[k])
        nsec = round((float(jt.t[k]) - sec) * 1e9)
        if nsec >= 1_000_000_000:
            sec, nsec = sec + 1, nsec - 1_000_000_000
        points.append(
            {
                "positions": jt.q[k].tolist(),
                "velocities": jt.qd[k].tolist(),
                "accelerations": jt.qdd[k].tolist(),
                "effort": [],
                "time_from_start": {"sec": int(sec), "nanosec": int(nsec)},
            }
        )
    return {
        "header": {"stamp": {"sec": 0, "nanosec": 0}, "frame_id": "base"},
        "joint_names": list(jt.joint_names),
        "points": points,
    }


def _ros_yaml(plan: Plan) -> bytes:
    import yaml

    text: str = yaml.safe_dump(ros_trajectory(plan), sort_keys=False, default_flow_style=None)
    return text.encode()


def figure_png(fig: Figure) -> bytes:
    """A matplotlib figure rendered to PNG bytes."""
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=110)
    return buf.getvalue()


def render_outputs(
    plan: Plan,
    *,
    formats: Sequence[ExportFormat] = ("csv",),
    baseline: Plan | None = None,
    figures: bool = True,
) -> dict[str, bytes]:
    """Render every output file of a plan in memory: file name -> bytes.

    Parameters
    ----------
    plan : Plan
    formats : sequence of {"csv", "json", "ros"}
        Trajectory formats: ``trajectory.csv``, ``trajectory.json``, ``trajectory.ros.yaml``.
    baseline : Plan, optional
        The plain quintic, drawn beside ``plan`` in the Fig. 7 plot (with and without antiswing).
    figures : bool
        Render the PNG figures (Figs. 7, 8, 9).
    """
    table = trajectory_table(plan)
    metrics = plan.metrics.to_dict()
    out: dict[str, bytes] = {
        "metrics.json": (json.dumps(metrics, indent=2, allow_nan=False) + "\n").encode()
    }
    for fmt in dict.fromkeys(formats):
        if fmt == "csv":
            out["trajectory.csv"] = _csv(table, trajectory_columns(plan))
        elif fmt == "json":
            out["trajectory.json"] = _json_trajectory(plan, table)
        elif fmt == "ros":
            out["trajectory.ros.yaml"] = _ros_yaml(plan)
        else:
            raise ValueError(f"unknown format {fmt!r}; expected csv, json or ros")
    if figures:
        from antiswing.outputs import plots

        shown = [plan] if baseline is None or baseline.method == plan.method else [plan, baseline]
        out["fig7_motion.png"] = figure_png(plots.plot_motion(shown))
        out["fig8_learning.png"] = figure_png(plots.plot_learning(plan))
        out["fig9_joints.png"] = figure_png(plots.plot_joints(plan))
    return out


def write_outputs(files: dict[str, bytes], out_dir: str | Path) -> list[Path]:
    """Write rendered files into ``out_dir`` atomically; return their paths."""
    d = Path(out_dir)
    paths = []
    for name, data in files.items():
        p = d / name
        atomic_write(p, data)
        paths.append(p)
    return paths
