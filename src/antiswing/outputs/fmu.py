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
import shutil
import tempfile
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from antiswing.errors import AntiswingError
from antiswing.outputs import export
from antiswing.outputs.export import atomic_write, table_csv, trajectory_table

if TYPE_CHECKING:
    from antiswing.planning.planner import Plan

__all__ = ["FMU_MODEL", "build_fmu", "fmu_table"]

#: The FMU's model identifier (its class in :mod:`antiswing.outputs.fmu_slave`).
FMU_MODEL = "AntiswingPlanner"
#: Winch columns, present where the plan hoists (the trajectory has a cable length).
WINCH_COLUMNS = ("l", "ld", "ldd")


def fmu_table(plan: Plan) -> tuple[tuple[str, ...], np.ndarray[Any, np.dtype[np.float64]]]:
    """The FMU's table: the columns and samples of ``trajectory.csv``, shape (K, C).

    Those are :func:`antiswing.outputs.export.trajectory_columns`: the joint references, the
    planned TCP and swing, the winch ``l, ld, ldd`` (m, m/s, m/s^2), the payload where the plan
    designs it, and the world TCP and the vessel's DOFs where a vessel moves.
    """
    table = trajectory_table(plan)
    cols = export.trajectory_columns(plan)
    if len(cols) != table.shape[1]:
        raise AntiswingError(f"trajectory table has {table.shape[1]} columns, {len(cols)} names")
    missing = [c for c in WINCH_COLUMNS if c not in cols]
    if missing:  # every plan's table carries the winch: a safeguard for the FMU's outputs
        raise AntiswingError(f"trajectory table misses the winch columns {missing}")
    return cols, table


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
        (res / "trajectory.csv").write_bytes(table_csv(table, cols))
        built = Path(
            builder.build_FMU(
                script, dest=d / f"{FMU_MODEL}.fmu", project_files=[res / "trajectory.csv"]
            )
        )
        atomic_write(out, built.read_bytes())
    return out
