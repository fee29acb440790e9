"""``antiswing validate`` for the ``payload`` method: the plan in MuJoCo with the cable on a winch.

The plan's joint references (on MuJoCo's step), their TCP through forward kinematics with its
derivatives, and the winch's ``l(t)`` drive :func:`antiswing.simulation.winch.simulate_winch`.
The payload in MuJoCo is compared with the designed path during the move and with the target
after it (held still for three swing periods). Goals (issue 10): within 1 cm during the move,
within 1 mm and 0.1 deg of residual swing after it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from antiswing.errors import AntiswingError
from antiswing.models.kinematics import tcp_motion
from antiswing.planning.payload_path import design_payload_move, references_of
from antiswing.planning.planner import Plan
from antiswing.simulation.winch import WinchResult, simulate_winch

__all__ = ["SETTLE_PERIODS", "PayloadValidation", "validate_payload"]

#: Swing periods (of the final cable) held still after the move.
SETTLE_PERIODS = 3.0


@dataclass(frozen=True, eq=False)
class PayloadValidation:
    """MuJoCo against the designed payload path (m, deg).

    Attributes
    ----------
    plan : Plan
    sim : WinchResult
    path_max_error_m : float
        Largest distance of MuJoCo's payload from the designed path during the move.
    rest_max_error_m : float
        Largest distance of MuJoCo's payload from the target after the move.
    residual_swing_deg : float
        Largest cable angle from the vertical after the move.
    """

    plan: Plan
    sim: WinchResult
    path_max_error_m: float
    rest_max_error_m: float
    residual_swing_deg: float

    def to_dict(self) -> dict[str, Any]:
        """The numbers of ``validation.json``."""
        return {
            "scenario": self.plan.scenario.name,
            "method": self.plan.method,
            "payload_path_max_error_m": self.path_max_error_m,
            "payload_rest_max_error_m": self.rest_max_error_m,
            "residual_swing_deg": self.residual_swing_deg,
            "winch": True,
        }


def validate_payload(plan: Plan, *, timestep: float = 1e-3) -> PayloadValidation:
    """Run a ``payload`` plan in MuJoCo with the cable on a winch (module docstring)."""
    mv = plan.payload_move
    if mv is None:
        raise AntiswingError("validate_payload takes a plan of the payload method")
    sc = plan.scenario
    n = max(2, math.ceil(mv.duration / timestep - 1e-9))
    t = np.arange(n + 1) * (mv.duration / n)
    d = design_payload_move(mv, t)
    jt = references_of(sc)(d.trajectory())
    m = tcp_motion(sc.crane, jt.q, jt.qd, jt.qdd)
    settle = SETTLE_PERIODS * 2 * math.pi * math.sqrt(float(d.l[-1]) / mv.gravity)
    sim = simulate_winch(
        t, m.r, m.v, m.a, d.l, d.ld, d.ldd, payload_mass=sc.payload_mass, gravity=mv.gravity,
        settle_time=settle,
    )  # fmt: skip
    k = t.size
    err = np.linalg.norm(sim.payload[:k] - d.y.p, axis=1)
    rest = np.linalg.norm(sim.payload[k:] - mv.path.end, axis=1)
    return PayloadValidation(
        plan=plan,
        sim=sim,
        path_max_error_m=float(err.max()),
        rest_max_error_m=float(rest.max()),
        residual_swing_deg=math.degrees(float(sim.swing[k:].max())),
    )
