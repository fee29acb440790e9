"""An FMI 2.0 co-simulation FMU of a plan, for co-simulation with other tools (OSP, FMPy).

Built with PythonFMU (a maintained FMU builder for Python models, used by the Open Simulation
Platform community), rather than a hand-written FMI C library: the FMU carries

* ``resources/trajectory.csv``: the plan's table, the same bytes as ``antiswing plan``'s
  ``trajectory.csv`` (plus ``l, ld, ldd`` columns where the plan hoists: see
  :func:`fmu_table`, the one place to extend), so nothing of antiswing is needed at run time;
* ``resources/fmu_slave.py``: the model class (:mod:`antiswing.outputs.fmu_slave`), which
  imports only numpy and the copy of pythonfmu that the builder puts beside it;
* PythonFMU's compiled FMI wrapper (``binaries/linux64``, ``binaries/win64``), which embeds a
  Python 3 interpreter: at run time the host needs a CPython 3 shared library (libpython3.x)
  with numpy installed (docs/campaigns.md says exactly what).

Outputs: every column of ``trajectory.csv`` but ``t`` (``q1..q3`` rad, ``qd1..qd3`` rad/s,
``qdd1..qdd3`` rad/s^2, the planned TCP ``x, y, z`` m, the line ``s, sd, sdd``, the planned
swing ``theta`` rad and ``thetad`` rad/s); parameter ``start_time`` (s): the simulation time at
which the move starts. pythonfmu is imported inside :func:`build_fmu` only.
"""

from __future__ import annotations

import importlib
import io
import shutil
import tempfile
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from antiswing.errors import AntiswingError
from antiswing.outputs import export
from antiswing.outputs.export import TRAJECTORY_COLUMNS, atomic_write, trajectory_table

if TYPE_CHECKING:
    from antiswing.planning.planner import Plan

__all__ = ["FMU_MODEL", "build_fmu", "fmu_table"]

#: The FMU's model identifier (its class in :mod:`antiswing.outputs.fmu_slave`).
FMU_MODEL = "AntiswingPlanner"
#: Winch columns, present where the plan hoists (the trajectory has a cable length).
WINCH_COLUMNS = ("l", "ld", "ldd")


def fmu_table(plan: Plan) -> tuple[tuple[str, ...], np.ndarray[Any, np.dtype[np.float64]]]:
    """The FMU's table: columns and samples, shape (K, C).

    The columns of ``trajectory.csv`` (:data:`TRAJECTORY_COLUMNS`), then ``l, ld, ldd`` (m,
    m/s, m/s^2) when ``plan.trajectory`` carries a cable length (a hoisting plan).
    """
    table = trajectory_table(plan)
    # the columns of trajectory.csv: since issue 9, export.trajectory_columns(plan) adds the
    # world TCP and the vessel's DOFs when a vessel moves; before it, TRAJECTORY_COLUMNS
    named: Any = getattr(export, "trajectory_columns", None)
    cols: tuple[str, ...] = tuple(named(plan)) if named is not None else TRAJECTORY_COLUMNS
    if len(cols) != table.shape[1]:
        raise AntiswingError(f"trajectory table has {table.shape[1]} columns, {len(cols)} names")
    tr = plan.trajectory
    if tr.cable_length is not None:  # hoisting: the winch references ride along
        zero = np.zeros_like(tr.cable_length)
        rate = tr.cable_rate if tr.cable_rate is not None else zero
        accel = tr.cable_accel if tr.cable_accel is not None else zero
        table = np.column_stack([table, tr.cable_length, rate, accel])
        cols = cols + WINCH_COLUMNS
    return cols, table


def _csv(cols: tuple[str, ...], table: np.ndarray[Any, np.dtype[np.float64]]) -> bytes:
    buf = io.StringIO()
    buf.write(",".join(cols) + "\n")
    np.savetxt(buf, table, delimiter=",", fmt="%.17g")
    return buf.getvalue().encode()


def build_fmu(plan: Plan, path: str | Path) -> Path:
    """Write the plan as an FMI 2.0 co-simulation FMU to ``path`` (atomically).

    Returns
    -------
    Path
        ``path``.

    Raises
    ------
    AntiswingError
        If ``path`` does not end in ``.fmu`` or is a folder.
    """
    out = Path(path)
    if out.suffix != ".fmu":
        raise AntiswingError(f"--out takes a file name ending in .fmu, got {str(out)!r}")
    if out.is_dir():
        raise AntiswingError(f"--out {str(out)!r} is a folder; give a file name ending in .fmu")
    builder: Any = importlib.import_module("pythonfmu.builder").FmuBuilder
    cols, table = fmu_table(plan)
    with tempfile.TemporaryDirectory(prefix="antiswing-fmu-") as tmp:
        d = Path(tmp)
        script = d / "fmu_slave.py"
        shutil.copyfile(Path(__file__).with_name("fmu_slave.py"), script)
        res = d / "res"
        res.mkdir()
        (res / "trajectory.csv").write_bytes(_csv(cols, table))
        built = Path(
            builder.build_FMU(
                script, dest=d / f"{FMU_MODEL}.fmu", project_files=[res / "trajectory.csv"]
            )
        )
        atomic_write(out, built.read_bytes())
    return out
