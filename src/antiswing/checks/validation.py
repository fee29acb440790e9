"""The paper's Simscape check (Fig. 10), done in MuJoCo: drive the crane with the plan's joint
references, let the payload move by physics, compare with the planar model.

:func:`validate` runs :func:`antiswing.simulation.multibody.simulate` on a
:class:`~antiswing.planning.planner.Plan`
through the motion and ``RESIDUAL_PERIODS`` pendulum periods after it, and compares the TCP with
the planned TCP and the in-plane swing with the planar model's swing (the TCP held still after
the motion in both).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from antiswing.errors import AntiswingError
from antiswing.planning.planner import RESIDUAL_PERIODS, Plan

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from antiswing.simulation.multibody import MultibodyResult

__all__ = ["ValidationResult", "validate"]

FloatArray = NDArray[np.float64]


@dataclass(frozen=True, eq=False)
class ValidationResult:
    """MuJoCo against the plan.

    Attributes
    ----------
    plan : Plan
    sim : MultibodyResult
        MuJoCo's trajectories (times ``sim.t``, shape (M,)).
    theta_model : ndarray, shape (M,)
        The planar model's swing at ``sim.t``, rad.
    r_plan : ndarray, shape (M, 3)
        The planned TCP at ``sim.t``, m.
    """

    plan: Plan
    sim: MultibodyResult
    theta_model: FloatArray
    r_plan: FloatArray

    @property
    def tcp_max_error_m(self) -> float:
        """Largest distance between MuJoCo's TCP and the planned TCP, m."""
        return float(np.linalg.norm(self.sim.r_tcp - self.r_plan, axis=1).max())

    @property
    def swing_max_error_deg(self) -> float:
        """Largest difference of MuJoCo's in-plane swing and the planar model's, deg.

        Over the times both cover (MuJoCo's last step may pass the model's hold by < 1 step).
        """
        ln = self.plan.line
        both = self.sim.t <= ln.t_hold[-1] + 1e-12
        diff = self.sim.theta_in_plane[both] - self.theta_model[both]
        return math.degrees(float(np.abs(diff).max()))

    def to_dict(self) -> dict[str, Any]:
        """The numbers of ``validation.json``."""
        sim = self.sim
        model_resid = math.degrees(self.plan.line.residual_swing)
        return {
            "scenario": self.plan.scenario.name,
            "method": self.plan.method,
            "tcp_max_error_m": self.tcp_max_error_m,
            "tracking_max_error_m": sim.tcp_max_error_m,
            "swing_max_error_deg": self.swing_max_error_deg,
            "out_of_plane_max_deg": sim.out_of_plane_max_deg,
            "residual_swing_deg": sim.residual_swing_deg,
            "model_residual_swing_deg": model_resid,
            "residual_swing_relative_difference": (
                abs(sim.residual_swing_deg - model_resid) / model_resid
                if model_resid > 1e-9
                else None
            ),
            "motion_end_s": sim.motion_end_s,
            "timestep_s": sim.timestep_s,
            "sim_time_s": float(sim.t[-1]),
            "wall_time_s": sim.wall_time_s,
            "cable_length_m": sim.cable_length_m,
            "payload_mass_kg": sim.payload_mass_kg,
            "how_motion_is_imposed": (
                "computed torque on the crane joints (mass-matrix partition with zero force on "
                "the payload's ball joint), PD correction at 50 rad/s"
            ),
        }

    def report_dict(self, max_points: int = 1000) -> dict[str, Any]:
        """:meth:`to_dict` plus time series for the report, thinned to ``max_points``."""
        k = np.unique(np.linspace(0, self.sim.t.size - 1, max_points).astype(int))
        err = np.linalg.norm(self.sim.r_tcp - self.r_plan, axis=1)
        return {
            **self.to_dict(),
            "t": self.sim.t[k].tolist(),
            "tcp_error_mm": (1e3 * err[k]).tolist(),
            "swing_model_deg": np.degrees(self.theta_model[k]).tolist(),
            "swing_mujoco_deg": np.degrees(self.sim.theta_in_plane[k]).tolist(),
            "out_of_plane_mujoco_deg": np.degrees(self.sim.theta_out_of_plane[k]).tolist(),
        }

    def plot(self) -> Figure:
        """Fig. 10: TCP x, y, z (upper) and swing angles (lower), model against MuJoCo."""
        from matplotlib.figure import Figure

        fig = Figure(figsize=(8.0, 5.6), layout="constrained")
        ax1, ax2 = fig.add_subplot(2, 1, 1), fig.add_subplot(2, 1, 2)
        t = self.sim.t
        for i, c in enumerate("xyz"):
            ax1.plot(t, self.r_plan[:, i], "-", lw=2.2, alpha=0.5, label=f"{c} model")
            ax1.plot(t, self.sim.r_tcp[:, i], "--", label=f"{c} MuJoCo")
        ax2.plot(t, np.degrees(self.theta_model), "-", lw=2.2, alpha=0.5, label="in-plane model")
        ax2.plot(t, np.degrees(self.sim.theta_in_plane), "--", label="in-plane MuJoCo")
        ax2.plot(t, np.degrees(self.sim.theta_out_of_plane), ":", label="out-of-plane MuJoCo")
        ax1.set_ylabel("TCP position [m]")
        ax2.set_ylabel("swing angle [deg]")
        ax2.set_xlabel("time [s]")
        for ax in (ax1, ax2):
            ax.grid(True, alpha=0.3)
            ax.legend(fontsize=7, ncol=3)
        ax1.set_title(f"MuJoCo check, method {self.plan.method}")
        return fig


def validate(
    plan: Plan, *, timestep: float = 1e-3, settle_periods: float = RESIDUAL_PERIODS
) -> ValidationResult:
    """Run the plan's joint references in MuJoCo and compare with the plan.

    Parameters
    ----------
    plan : Plan
    timestep : float
        MuJoCo's step, s; the joint references are sampled at ``1 / timestep``.
    settle_periods : float
        Pendulum periods simulated after the motion, the crane held still.

    Returns
    -------
    ValidationResult

    Raises
    ------
    SimulationDivergedError
        If MuJoCo's state blows up.
    """
    from antiswing.simulation.multibody import simulate

    if plan.payload_move is not None:  # its TCP leaves the line and its cable may hoist
        raise AntiswingError(
            "validate checks the line methods in MuJoCo; a payload plan (a 3-D path, a winch) "
            "is checked by antiswing.checks.payload_validation.validate_payload"
        )
    sc = plan.scenario
    jt = plan.joints_at(1.0 / timestep)
    settle = settle_periods * sc.pendulum.damped_period
    sim = simulate(
        sc.crane,
        jt.t,
        jt.q,
        jt.qd,
        jt.qdd,
        cable_length=sc.cable_length,
        payload_mass=sc.payload_mass,
        damping_ratio=sc.damping,
        line_direction=sc.direction,
        settle_time=settle,
        timestep=timestep,
        gravity=sc.gravity,
    )
    ln = plan.line
    t_model = np.concatenate([ln.t, ln.t_hold[1:]])
    th_model = np.concatenate([ln.theta, ln.theta_hold[1:]])
    theta_model = np.interp(sim.t, t_model, th_model)
    s_plan = np.interp(sim.t, ln.t, ln.s)
    r_plan = sc.r_start + s_plan[:, None] * sc.direction
    return ValidationResult(plan=plan, sim=sim, theta_model=theta_model, r_plan=r_plan)
