"""The FMU's model class (copied into the FMU by PythonFMU; imports only numpy and pythonfmu).

It reads the table ``resources/trajectory.csv`` that :func:`antiswing.outputs.fmu.build_fmu`
puts beside it (the plan's ``trajectory.csv``) and ``resources/variables.json`` (each output's
name, column, unit, and the column of its time derivative) and outputs every column at the
communication time ``t``: the row at ``tau = t - start_time`` exactly at a sample, cubic
Hermite between samples where the table holds the derivative (``q``/``qd``, ``qd``/``qdd``,
``s``/``sd``, ``sd``/``sdd``, ``theta``/``thetad``, ``l``/``ld``, ``ld``/``ldd``), linear
otherwise. Outside the plan's window (before ``start_time``, after its end) the first or last
row is held, and the rates (every column that is another's derivative) are zero.

pythonfmu 0.7 writes neither units nor ``ModelStructure/InitialUnknowns``: :meth:`to_xml` adds
them (FMI 2.0: the outputs, all ``initial="calculated"``, are the initial unknowns).
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any
from xml.etree.ElementTree import Element, SubElement

import numpy as np
from pythonfmu import DefaultExperiment, Fmi2Causality, Fmi2Slave, Fmi2Variability, Real

#: unit -> its SI base-unit exponents (FMI 2.0 ``BaseUnit``)
_BASE_UNITS = {
    "s": {"s": "1"},
    "m": {"m": "1"},
    "m/s": {"m": "1", "s": "-1"},
    "m/s2": {"m": "1", "s": "-2"},
    "rad": {"rad": "1"},
    "rad/s": {"rad": "1", "s": "-1"},
    "rad/s2": {"rad": "1", "s": "-2"},
}


class AntiswingPlanner(Fmi2Slave):  # type: ignore[misc]
    """Planned joint references, TCP and swing of an antiswing plan, as FMI 2.0 outputs."""

    author = "antiswing"
    description = "antiswing plan: joint references q, qd, qdd, planned TCP x, y, z and swing"

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        res = Path(self.resources)
        path = res / "trajectory.csv"
        with path.open(encoding="utf-8") as f:
            header = f.readline().strip().split(",")
        table = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
        col = {n: table[:, i] for i, n in enumerate(header)}
        self._variables: list[dict[str, Any]] = json.loads(
            (res / "variables.json").read_text(encoding="utf-8")
        )
        self._t = col["t"]
        self._y = [col[v["column"]] for v in self._variables]
        self._yd = [
            None if v["derivative"] is None else col[v["derivative"]] for v in self._variables
        ]
        self._rate = [bool(v["rate"]) for v in self._variables]
        self._values = [float(y[0]) for y in self._y]
        self._start_time = 0.0
        rate = 1.0 / float(np.median(np.diff(self._t))) if self._t.size > 1 else 100.0
        self.default_experiment = DefaultExperiment(0.0, float(self._t[-1]), 1.0 / rate)
        self.register_variable(
            Real(
                "start_time",
                causality=Fmi2Causality.parameter,
                variability=Fmi2Variability.tunable,
                description="simulation time (s) at which the planned move starts",
                getter=lambda: self._start_time,
                setter=self._set_start_time,
            )
        )
        for i, v in enumerate(self._variables):
            self.register_variable(
                Real(
                    v["name"],
                    causality=Fmi2Causality.output,
                    description=v["description"],
                    getter=lambda i=i: self._values[i],
                )
            )
        self._time = 0.0

    def _set_start_time(self, value: float) -> None:
        if not math.isfinite(value):
            raise ValueError(f"start_time must be a finite time in s, got {value!r}")
        self._start_time = float(value)

    def to_xml(self, model_options: dict[str, str] | None = None) -> Element:
        """The model description, with the units and the initial unknowns added."""
        root: Element = super().to_xml(model_options or {})
        units = {"s"} | {v["unit"] for v in self._variables if v["unit"]}
        defs = Element("UnitDefinitions")
        for u in sorted(units):
            SubElement(SubElement(defs, "Unit", name=u), "BaseUnit", _BASE_UNITS[u])
        at = [c.tag for c in root].index("CoSimulation") + 1  # the schema's order
        root.insert(at, defs)
        index = {}
        for i, sv in enumerate(root.iter("ScalarVariable")):
            index[sv.get("name")] = i + 1
            real = sv.find("Real")
            unit = "s" if sv.get("name") == "start_time" else None
            unit = next((v["unit"] for v in self._variables if v["name"] == sv.get("name")), unit)
            if real is not None and unit:
                real.set("unit", unit)
        structure = root.find("ModelStructure")
        if structure is not None:
            initial = SubElement(structure, "InitialUnknowns")
            for v in self._variables:
                SubElement(initial, "Unknown", index=str(index[v["name"]]))
        return root

    def _update(self, time: float) -> None:
        t = self._t
        tau = time - self._start_time
        if t.size == 1 or tau < t[0] or tau > t[-1]:  # outside the window: held, at rest
            k = 0 if tau <= t[0] else t.size - 1
            for j, y in enumerate(self._y):
                self._values[j] = 0.0 if self._rate[j] and tau != t[k] else float(y[k])
            return
        i = int(np.clip(np.searchsorted(t, tau, side="right") - 1, 0, t.size - 2))
        h = float(t[i + 1] - t[i])
        u = (tau - float(t[i])) / h
        h00, h10 = 2 * u**3 - 3 * u**2 + 1, u**3 - 2 * u**2 + u
        h01, h11 = -2 * u**3 + 3 * u**2, u**3 - u**2
        for j, y in enumerate(self._y):
            yd = self._yd[j]
            if u == 0.0:
                v = float(y[i])
            elif yd is not None:
                v = float(h00 * y[i] + h10 * h * yd[i] + h01 * y[i + 1] + h11 * h * yd[i + 1])
            else:
                v = float((1 - u) * y[i] + u * y[i + 1])
            self._values[j] = v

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
