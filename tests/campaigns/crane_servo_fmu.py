"""A crane model for the co-simulation test: three joints that follow their references.

Each joint is a second-order servo with feedforward, ``q'' = qdd_ref + w^2 (q_ref - q) +
2 z w (qd_ref - qd)`` (w = 20 rad/s, z = 1), integrated with semi-implicit Euler sub-steps of
at most 0.1 ms. It stands in for a real crane FMU (the OSP demo cases' PalfingerCrane, a
vendor's model) in docs/campaigns.md's OspSystemStructure.xml. Built with PythonFMU.
"""

from __future__ import annotations

import math
from typing import Any

from pythonfmu import Fmi2Causality, Fmi2Slave, Fmi2Variability, Real


class CraneServo(Fmi2Slave):  # type: ignore[misc]
    author = "antiswing tests"
    description = "three servo joints following q, qd, qdd references"

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        self.omega = 20.0
        self.zeta = 1.0
        for i in (1, 2, 3):
            for name in (f"q_ref{i}", f"qd_ref{i}", f"qdd_ref{i}"):
                setattr(self, name, 0.0)
                self.register_variable(Real(name, causality=Fmi2Causality.input))
        for i in (1, 2, 3):
            setattr(self, f"q0_{i}", 0.0)
            self.register_variable(
                Real(f"q0_{i}", causality=Fmi2Causality.parameter,
                     variability=Fmi2Variability.tunable, description="initial angle, rad")
            )  # fmt: skip
        for i in (1, 2, 3):
            setattr(self, f"q{i}", 0.0)
            setattr(self, f"qd{i}", 0.0)
            self.register_variable(Real(f"q{i}", causality=Fmi2Causality.output))
            self.register_variable(Real(f"qd{i}", causality=Fmi2Causality.output))

    def exit_initialization_mode(self) -> None:
        for i in (1, 2, 3):
            setattr(self, f"q{i}", getattr(self, f"q0_{i}"))
            setattr(self, f"qd{i}", 0.0)

    def do_step(self, current_time: float, step_size: float) -> bool:
        n = max(1, math.ceil(step_size / 1e-4))
        h = step_size / n
        w, z = self.omega, self.zeta
        for i in (1, 2, 3):
            q, qd = getattr(self, f"q{i}"), getattr(self, f"qd{i}")
            qr, qdr = getattr(self, f"q_ref{i}"), getattr(self, f"qd_ref{i}")
            qddr = getattr(self, f"qdd_ref{i}")
            for _ in range(n):
                qdd = qddr + w * w * (qr - q) + 2.0 * z * w * (qdr - qd)
                qd += h * qdd
                q += h * qd
            setattr(self, f"q{i}", q)
            setattr(self, f"qd{i}", qd)
        return True
