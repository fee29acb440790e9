"""MuJoCo check of a hoisting move: the payload on a winch under a TCP driven along a plan.

A second, independent library for the 3-D variable-length pendulum (``models.spherical``): a
MuJoCo model of the TCP (three prescribed slide joints, x, y, z), the cable (a ball joint at the
TCP) and the winch (a prescribed slide joint along the cable, ``qpos = l``), the payload a point
mass at its end. The prescribed joints are driven by computed torque (MuJoCo's joint-space mass
matrix and bias forces, partitioned so that the free ball joint is left to the dynamics) towards
the references: the TCP from the crane's joint references through forward kinematics with
``J q'`` and ``J q'' + J' q'`` (``models.kinematics.tcp_motion``), the cable length ``l(t)``
the winch's reference. The crane's links are not modelled here (their motion only enters as
the TCP's, which computed torque tracks); ``antiswing.simulation.mujoco`` models them with a
fixed cable.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from antiswing.errors import SimulationDivergedError

__all__ = ["WinchResult", "simulate_winch", "winch_mjcf"]

FloatArray = NDArray[np.float64]


def winch_mjcf(payload_mass: float, timestep: float, gravity: float) -> str:
    """The MJCF text of the TCP-cable-winch-payload model (SI units)."""
    m = float(payload_mass)
    tiny = 1e-9 * max(m, 1.0)
    return f"""<mujoco model="antiswing-winch">
  <option timestep="{timestep:.9g}" gravity="0 0 {-gravity:.9g}" integrator="RK4"/>
  <worldbody>
    <body name="tcp">
      <joint name="tcp_x" type="slide" axis="1 0 0"/>
      <joint name="tcp_y" type="slide" axis="0 1 0"/>
      <joint name="tcp_z" type="slide" axis="0 0 1"/>
      <inertial pos="0 0 0" mass="{m:.9g}" diaginertia="{m:.9g} {m:.9g} {m:.9g}"/>
      <body name="cable">
        <joint name="cable" type="ball"/>
        <inertial pos="0 0 0" mass="{1e-6 * m:.9g}" diaginertia="{tiny:.3g} {tiny:.3g} {tiny:.3g}"/>
        <body name="payload">
          <joint name="winch" type="slide" axis="0 0 -1"/>
          <inertial pos="0 0 0" mass="{m:.9g}" diaginertia="{tiny:.3g} {tiny:.3g} {tiny:.3g}"/>
        </body>
      </body>
    </body>
  </worldbody>
</mujoco>
"""


@dataclass(frozen=True, eq=False)
class WinchResult:
    """A MuJoCo run of the winch model, ``K`` samples at the MuJoCo step.

    Attributes
    ----------
    t : ndarray, shape (K,)
        s.
    tcp, payload : ndarray, shape (K, 3)
        TCP and payload positions, m, world frame.
    cable_length : ndarray, shape (K,)
        The winch joint's position, m.
    swing : ndarray, shape (K,)
        Cable angle from the vertical, rad.
    """

    t: FloatArray
    tcp: FloatArray
    payload: FloatArray
    cable_length: FloatArray
    swing: FloatArray


def simulate_winch(
    t: ArrayLike,
    r: ArrayLike,
    v: ArrayLike,
    a: ArrayLike,
    l: ArrayLike,
    ld: ArrayLike,
    ldd: ArrayLike,
    *,
    payload_mass: float,
    gravity: float,
    settle_time: float,
    bandwidth: float = 50.0,
) -> WinchResult:
    """Drive the winch model along TCP and cable references sampled at its step.

    Parameters
    ----------
    t : array_like, shape (N,)
        Uniform times from 0, s; their step is MuJoCo's.
    r, v, a : array_like, shape (N, 3)
        TCP references, m, m/s, m/s^2.
    l, ld, ldd : array_like, shape (N,)
        Cable length references, m, m/s, m/s^2.
    payload_mass, gravity : float
        kg, m/s^2.
    settle_time : float
        Time held still after the references end, s.
    bandwidth : float
        Feedback of the computed torque, rad/s (``Kp = w^2``, ``Kd = 2 w``).
    """
    import mujoco

    ta = np.asarray(t, dtype=float)
    dt = float(ta[1] - ta[0])
    ra, va, aa = (np.asarray(x, dtype=float) for x in (r, v, a))
    la, lda, ldda = (np.asarray(x, dtype=float) for x in (l, ld, ldd))
    n_hold = math.ceil(settle_time / dt)
    n = ta.size + n_hold
    ref_q = np.zeros((n, 4))
    ref_v = np.zeros((n, 4))
    ref_a = np.zeros((n, 4))
    ref_q[: ta.size, :3], ref_q[: ta.size, 3] = ra, la
    ref_v[: ta.size, :3], ref_v[: ta.size, 3] = va, lda
    ref_a[: ta.size, :3], ref_a[: ta.size, 3] = aa, ldda
    ref_q[ta.size :] = ref_q[ta.size - 1]
    model = mujoco.MjModel.from_xml_string(winch_mjcf(payload_mass, dt, gravity))
    data = mujoco.MjData(model)
    data.qpos[:3] = ra[0]
    data.qpos[3:7] = (1.0, 0.0, 0.0, 0.0)
    data.qpos[7] = la[0]
    p_dof, f_dof = np.array([0, 1, 2, 6]), np.array([3, 4, 5])
    p_qpos = np.array([0, 1, 2, 7])
    kp, kd = bandwidth**2, 2.0 * bandwidth
    M = np.zeros((model.nv, model.nv))
    body = model.body("payload").id
    tcp_body = model.body("tcp").id
    tcp, pay, cab = np.empty((n, 3)), np.empty((n, 3)), np.empty(n)
    mujoco.mj_forward(model, data)
    for k in range(n):
        tcp[k], pay[k], cab[k] = data.xpos[tcp_body], data.xpos[body], data.qpos[7]
        if k == n - 1:
            break
        mujoco.mj_fullM(model, data, M)
        qp, vp = data.qpos[p_qpos], data.qvel[p_dof]
        acc_p = ref_a[k] + kd * (ref_v[k] - vp) + kp * (ref_q[k] - qp)
        bias = data.qfrc_bias
        acc_f = np.linalg.solve(
            M[np.ix_(f_dof, f_dof)], -bias[f_dof] - M[np.ix_(f_dof, p_dof)] @ acc_p
        )
        tau = M[np.ix_(p_dof, p_dof)] @ acc_p + M[np.ix_(p_dof, f_dof)] @ acc_f + bias[p_dof]
        data.qfrc_applied[:] = 0.0
        data.qfrc_applied[p_dof] = tau
        mujoco.mj_step(model, data)
        if not np.all(np.isfinite(data.qpos)):
            raise SimulationDivergedError(f"the MuJoCo winch model diverged at t = {k * dt:.3f} s")
    d = pay - tcp
    swing = np.arctan2(np.hypot(d[:, 0], d[:, 1]), -d[:, 2])
    times = np.arange(n, dtype=np.float64) * dt
    return WinchResult(t=times, tcp=tcp, payload=pay, cable_length=cab, swing=swing)
