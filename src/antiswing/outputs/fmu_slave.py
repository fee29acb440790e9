"""The FMU's model class (copied into the FMU by PythonFMU; imports only numpy and pythonfmu).

It reads the table ``resources/trajectory.csv`` that :func:`antiswing.outputs.fmu.build_fmu`
puts beside it (the plan's ``trajectory.csv``, plus ``l, ld, ldd`` where the plan hoists) and
outputs every column at the communication time ``t``: the row at ``tau = t - start_time``
exactly at a sample, cubic Hermite between samples where the table holds the derivative
(``q``/``qd``, ``qd``/``qdd``, ``s``/``sd``, ``sd``/``sdd``, ``theta``/``thetad``, ``l``/``ld``,
``ld``/``ldd``), linear otherwise; before ``start_time`` the first row, after the end the last.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
from pythonfmu import DefaultExperiment, Fmi2Causality, Fmi2Slave, Fmi2Variability, Real

#: column -> the column holding its time derivative
_DERIVATIVE = {
    "s": "sd", "sd": "sdd", "theta": "thetad", "l": "ld", "ld": "ldd",
    "q1": "qd1", "q2": "qd2", "q3": "qd3", "qd1": "qdd1", "qd2": "qdd2", "qd3": "qdd3",
}  # fmt: skip
_UNITS = {
    "s": "m", "sd": "m/s", "sdd": "m/s2", "theta": "rad", "thetad": "rad/s",
    "x": "m", "y": "m", "z": "m", "l": "m", "ld": "m/s", "ldd": "m/s2",
}  # fmt: skip


def _unit(name: str) -> str:
    if name.startswith("qdd"):
        return "rad/s2"
    if name.startswith("qd"):
        return "rad/s"
    return "rad" if name.startswith("q") else _UNITS.get(name, "")


class AntiswingPlanner(Fmi2Slave):  # type: ignore[misc]
    """Planned joint references, TCP and swing of an antiswing plan, as FMI 2.0 outputs."""

    author = "antiswing"
    description = "antiswing plan: joint references q, qd, qdd, planned TCP x, y, z and swing"

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        path = Path(self.resources) / "trajectory.csv"
        with path.open(encoding="utf-8") as f:
            self._names = f.readline().strip().split(",")
        table = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
        self._t = table[:, 0]
        self._cols = {n: table[:, i] for i, n in enumerate(self._names)}
        self.start_time = 0.0
        rate = 1.0 / float(np.median(np.diff(self._t))) if self._t.size > 1 else 100.0
        self.default_experiment = DefaultExperiment(0.0, float(self._t[-1]), 1.0 / rate)
        self.register_variable(
            Real(
                "start_time",
                causality=Fmi2Causality.parameter,
                variability=Fmi2Variability.tunable,
                description="simulation time (s) at which the planned move starts",
            )
        )
        for name in self._names[1:]:
            setattr(self, name, float(self._cols[name][0]))
            desc = f"planned {name}" + (f", {_unit(name)}" if _unit(name) else "")
            self.register_variable(Real(name, causality=Fmi2Causality.output, description=desc))
        self._time = 0.0

    def _update(self, time: float) -> None:
        t = self._t
        tau = min(max(time - self.start_time, float(t[0])), float(t[-1]))
        i = int(np.clip(np.searchsorted(t, tau, side="right") - 1, 0, max(t.size - 2, 0)))
        if t.size == 1:
            for name in self._names[1:]:
                setattr(self, name, float(self._cols[name][0]))
            return
        h = float(t[i + 1] - t[i])
        u = (tau - float(t[i])) / h
        for name in self._names[1:]:
            y = self._cols[name]
            d = _DERIVATIVE.get(name)
            if u == 0.0:
                v = float(y[i])
            elif u == 1.0:
                v = float(y[i + 1])
            elif d in self._cols:
                yd = self._cols[d]
                h00, h10 = 2 * u**3 - 3 * u**2 + 1, u**3 - 2 * u**2 + u
                h01, h11 = -2 * u**3 + 3 * u**2, u**3 - u**2
                v = float(h00 * y[i] + h10 * h * yd[i] + h01 * y[i + 1] + h11 * h * yd[i + 1])
            else:
                v = float((1 - u) * y[i] + u * y[i + 1])
            setattr(self, name, v)

    def setup_experiment(
        self, start_time: float, stop_time: float | None, tolerance: float | None
    ) -> None:
        self._time = float(start_time)

    def exit_initialization_mode(self) -> None:
        self._update(self._time)

    def do_step(self, current_time: float, step_size: float) -> bool:
        self._time = current_time + step_size
        self._update(self._time)
        return True
