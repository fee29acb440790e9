"""An FMI 2.0 co-simulation FMU of a plan, for co-simulation with other tools (OSP, FMPy).

Built with PythonFMU (a maintained FMU builder for Python models, used by the Open Simulation
Platform community), rather than a hand-written FMI C library: the FMU carries

* ``resources/trajectory.csv``: the plan's table, the same bytes as ``antiswing plan``'s
  ``trajectory.csv`` (:func:`fmu_table`), so nothing of antiswing is needed at run time, and
  ``resources/variables.json``: each output's name, column, unit and derivative
  (:func:`fmu_variables`);
* ``resources/fmu_slave.py``: the model class (:mod:`antiswing.outputs.fmu_slave`), which
  imports only numpy and the copy of pythonfmu that the builder puts beside it;
* PythonFMU's compiled FMI wrapper (``binaries/linux64``, ``binaries/win64``), which embeds a
  Python 3 interpreter: at run time the host needs a CPython 3 shared library (libpython3.x)
  with numpy installed (docs/campaigns.md says exactly what).

Outputs (:func:`fmu_variables`): every column of ``trajectory.csv`` but ``t``, the joints'
named after the crane's ``joint_names`` (``q_slew``, ``qd_slew``, ``qdd_slew``, ...: rad,
rad/s, rad/s^2), each with its unit in ``modelDescription.xml``; parameter ``start_time`` (s,
finite): the simulation time at which the move starts. pythonfmu is imported inside
:func:`build_fmu` only.
"""

from __future__ import annotations

import importlib
import json
import re
import shutil
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from antiswing.errors import AntiswingError
from antiswing.outputs import export
from antiswing.outputs.export import atomic_write, table_csv, trajectory_table

if TYPE_CHECKING:
    from antiswing.planning.planner import Plan

__all__ = [
    "FMU_MODEL",
    "WINCH_COLUMNS",
    "FmuVariable",
    "build_fmu",
    "fmu_table",
    "fmu_variables",
    "is_antiswing_fmu",
]

#: The FMU's model identifier (its class in :mod:`antiswing.outputs.fmu_slave`).
FMU_MODEL = "AntiswingPlanner"
#: Winch columns, present where the plan hoists (the trajectory has a cable length).
WINCH_COLUMNS = ("l", "ld", "ldd")


def fmu_table(plan: Plan) -> tuple[tuple[str, ...], np.ndarray[Any, np.dtype[np.float64]]]:
    """The FMU's table: the columns and samples of ``trajectory.csv``, shape (K, C): the plan's
    whole compensated window (:func:`antiswing.outputs.export.exported_plan`).

    Those are :func:`antiswing.outputs.export.trajectory_columns`: the joint references, the
    planned TCP and swing, the winch ``l, ld, ldd`` (m, m/s, m/s^2), the payload where the plan
    designs it, and the world TCP and the vessel's DOFs where a vessel moves.
    """
    table = trajectory_table(export.exported_plan(plan))
    cols = export.trajectory_columns(plan)
    if len(cols) != table.shape[1]:
        raise AntiswingError(f"trajectory table has {table.shape[1]} columns, {len(cols)} names")
    missing = [c for c in WINCH_COLUMNS if c not in cols]
    if missing:  # every plan's table carries the winch: a safeguard for the FMU's outputs
        raise AntiswingError(f"trajectory table misses the winch columns {missing}")
    return cols, table


#: column -> the column holding its time derivative (the FMU interpolates by cubic Hermite)
_DERIVATIVE = {
    "s": "sd", "sd": "sdd", "theta": "thetad", "l": "ld", "ld": "ldd",
    "q1": "qd1", "q2": "qd2", "q3": "qd3", "qd1": "qdd1", "qd2": "qdd2", "qd3": "qdd3",
}  # fmt: skip
#: column -> unit (FMI 2.0 unit names); the joint columns by their prefix
_UNITS = {
    "s": "m", "sd": "m/s", "sdd": "m/s2", "theta": "rad", "thetad": "rad/s",
    "x": "m", "y": "m", "z": "m", "l": "m", "ld": "m/s", "ldd": "m/s2",
    "px": "m", "py": "m", "pz": "m", "xw": "m", "yw": "m", "zw": "m",
    "surge": "m", "sway": "m", "heave": "m", "roll": "rad", "pitch": "rad", "yaw": "rad",
}  # fmt: skip
_JOINT_COLUMN = re.compile(r"(qdd|qd|q)([1-9])")
_JOINT_UNITS = {"q": "rad", "qd": "rad/s", "qdd": "rad/s2"}
_JOINT_WHAT = {"q": "angle", "qd": "speed", "qdd": "acceleration"}


@dataclass(frozen=True)
class FmuVariable:
    """One output of the FMU.

    Attributes
    ----------
    name : str
        The FMI variable name (``q_slew`` for the column ``q1`` of joint ``slew``).
    column : str
        Its column of ``trajectory.csv``.
    unit : str
        FMI 2.0 unit (``m``, ``m/s``, ``m/s2``, ``rad``, ``rad/s``, ``rad/s2``).
    derivative : str or None
        The column holding its time derivative, if any.
    rate : bool
        True iff it is another column's derivative (zero outside the plan's window).
    description : str
    """

    name: str
    column: str
    unit: str
    derivative: str | None
    rate: bool
    description: str

    def __post_init__(self) -> None:
        if not re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]*", self.name):
            raise AntiswingError(f"FMU variable name {self.name!r} is not an FMI identifier")


def fmu_variables(plan: Plan) -> tuple[FmuVariable, ...]:
    """The FMU's outputs: every column of the plan's ``trajectory.csv`` but ``t``.

    A joint's columns are named after the crane's joint: ``q_<name>``, ``qd_<name>``,
    ``qdd_<name>``, any character of the name other than a letter, digit or ``_`` replaced by
    ``_`` (an FMI identifier).

    Raises
    ------
    AntiswingError
        If two joint names map to the same FMU name.
    """
    cols = export.trajectory_columns(plan)
    joints = plan.scenario.crane.joint_names
    rates = set(_DERIVATIVE.values())
    out = []
    for c in cols[1:]:
        m = _JOINT_COLUMN.fullmatch(c)
        if m is not None:
            kind, joint = m.group(1), joints[int(m.group(2)) - 1]
            name = f"{kind}_{re.sub(r'[^A-Za-z0-9_]', '_', joint)}"
            unit = _JOINT_UNITS[kind]
            what = f"planned {_JOINT_WHAT[kind]} of joint {joint} ({c}), {unit}"
        else:
            name, unit = c, _UNITS[c]
            what = f"planned {c}, {unit}"
        d = _DERIVATIVE.get(c)
        out.append(FmuVariable(name, c, unit, d if d in cols else None, c in rates, what))
    names = [v.name for v in out]
    if len(set(names)) != len(names):
        raise AntiswingError(
            f"the joint names {list(joints)} give FMU variables of the same name; make them "
            "differ in a letter, digit or '_'"
        )
    return tuple(out)


def is_antiswing_fmu(path: str | Path) -> bool:
    """True iff ``path`` is a regular file holding an FMU that :func:`build_fmu` wrote (a zip
    whose ``modelDescription.xml`` names the model :data:`FMU_MODEL`)."""
    import xml.etree.ElementTree as ET
    import zipfile

    p = Path(path)
    if p.is_symlink() or not p.is_file() or not zipfile.is_zipfile(p):
        return False
    try:
        with zipfile.ZipFile(p) as z:
            root = ET.fromstring(z.read("modelDescription.xml"))
    except (KeyError, OSError, zipfile.BadZipFile, ET.ParseError):
        return False
    cs = root.find("CoSimulation")
    return (
        root.get("modelName") == FMU_MODEL
        and cs is not None
        and cs.get("modelIdentifier") == FMU_MODEL
    )


def build_fmu(plan: Plan, path: str | Path) -> Path:
    """Write the plan as an FMI 2.0 co-simulation FMU to ``path`` (atomically).

    Returns
    -------
    Path
        ``path``.

    Raises
    ------
    AntiswingError
        If ``path`` does not end in ``.fmu``, is a folder, or is a file that is not an FMU
        antiswing wrote (:func:`is_antiswing_fmu`): only those are replaced.
    """
    out = Path(path)
    if out.suffix != ".fmu":
        raise AntiswingError(f"--out takes a file name ending in .fmu, got {str(out)!r}")
    if out.is_dir():
        raise AntiswingError(f"--out {str(out)!r} is a folder; give a file name ending in .fmu")
    if (out.exists() or out.is_symlink()) and not is_antiswing_fmu(out):
        raise AntiswingError(
            f"--out {str(out)!r} exists and is not an FMU antiswing wrote; it replaces only its "
            "own, so give a new name or remove that file"
        )
    builder: Any = importlib.import_module("pythonfmu.builder").FmuBuilder
    cols, table = fmu_table(plan)
    with tempfile.TemporaryDirectory(prefix="antiswing-fmu-") as tmp:
        d = Path(tmp)
        script = d / "fmu_slave.py"
        shutil.copyfile(Path(__file__).with_name("fmu_slave.py"), script)
        res = d / "res"
        res.mkdir()
        (res / "trajectory.csv").write_bytes(table_csv(table, cols))
        variables = [vars(v) for v in fmu_variables(plan)]
        (res / "variables.json").write_text(json.dumps(variables, indent=1), encoding="utf-8")
        files = [res / "trajectory.csv", res / "variables.json"]
        built = Path(builder.build_FMU(script, dest=d / f"{FMU_MODEL}.fmu", project_files=files))
        atomic_write(out, built.read_bytes())
    return out
