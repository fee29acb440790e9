"""Multibody check of planned crane moves in MuJoCo (the paper's Simscape check, Sec. IV.B).

The paper verifies its joint references by feeding them to a Simscape multibody model of the
crane with the payload hung from the TCP on a spherical joint (Figs. 10-11). This module does the
same in MuJoCo, for any :class:`~antiswing.models.kinematics.Crane`:

:func:`build_mjcf`
    Generates the MJCF model from the crane's screw axes, home pose and link points: one body per
    joint, each with a hinge about ``w_i`` through ``p_i``; steel-tube links; a TCP site; and the
    payload, a point-like mass on a massless rigid cable hung from the TCP on a ball joint.
:func:`simulate`
    Drives the crane joints along planned ``q(t), qd(t), qdd(t)`` while the payload moves only by
    physics, and measures the TCP path and the swing angles.
:func:`render_frames`, :func:`render_video`
    Render a simulated move offscreen (``MUJOCO_GL=egl`` or ``osmesa``) and write it as an mp4
    (with the optional ``imageio``).

How the motion is imposed
-------------------------
By computed torque (inverse dynamics of the coupled crane + payload system), never by writing
``qpos``/``qvel`` of the crane joints, which would move the pivot of the pendulum without the
accelerations that swing it. With the joint-space equations of motion
``M(x) xdd + c(x, xd) = tau`` (``c`` = MuJoCo's ``qfrc_bias`` minus ``qfrc_passive``), split into
crane DOFs ``c`` and payload DOFs ``p`` with ``tau_p = 0`` (the ball joint is unactuated), each
step sets the crane torques (``qfrc_applied``) to

    a_c   = qdd_ref + Kp (q_ref - q) + Kd (qd_ref - qd)
    a_p   = M_pp^-1 (-c_p - M_pc a_c)
    tau_c = M_cc a_c + M_cp a_p + c_c

so that the crane accelerates as ``a_c`` whatever the payload does, and the payload feels the
crane only through the joint it hangs on. ``Kp = wc^2`` and ``Kd = 2 wc`` (critically damped,
``wc`` = ``tracking_bandwidth``) remove the small drift of a torque held constant over each RK4
step. The resulting TCP tracking error is reported (:attr:`MultibodyResult.tcp_max_error_m`);
for the paper's 3 s move (1 ms steps, ``wc = 50`` rad/s) it is 3 micrometres, and the in-plane
swing agrees with the planar pendulum driven by the planned ``s''(t)`` to 2e-4 deg.

The payload is a point mass (a tiny isotropic inertia keeps MuJoCo's mass matrix regular) on a
rigid massless cable, so it responds only to the motion of the TCP; its viscous swing damping
acts on the two ball-joint DOFs perpendicular to the cable (:func:`load_model`).

Swing-angle convention
----------------------
With ``u`` the unit horizontal direction of the planned TCP line, ``z`` the vertical and
``n = z x u`` (so that ``(u, n, z)`` is right-handed), and ``d`` the cable vector from the TCP to
the payload:

* in-plane swing ``theta = atan2(d.u, -d.z)``, i.e. ``d = l (sin theta u - cos theta z)`` in the
  plane; positive when the payload is ahead of the TCP along ``u`` (it trails behind, negative,
  while the TCP accelerates along ``u``), as in the planar model ``l th'' + s'' cos th +
  g sin th = 0``;
* out-of-plane swing ``atan2(d.n, sqrt((d.u)^2 + (d.z)^2))``;
* total swing, the angle of the cable from the downward vertical in any direction,
  ``atan2(|d_horizontal|, -d.z)``.

Units are SI throughout (m, kg, s, rad); degrees appear only in the ``*_deg`` summaries.
"""

from __future__ import annotations

import math
import os
import time
from collections.abc import Generator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, NamedTuple, cast

import mujoco
import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.interpolate import CubicHermiteSpline

from antiswing.errors import AntiswingError, SimulationDivergedError
from antiswing.models.kinematics import Crane, tcp_position
from antiswing.progress import check_interrupt

__all__ = [
    "GRAVITY",
    "PAYLOAD_JOINT",
    "SWING_DAMPING_NUMERIC",
    "MultibodyResult",
    "RenderingUnavailableError",
    "SwingAngles",
    "build_mjcf",
    "load_model",
    "render_frames",
    "render_video",
    "simulate",
    "swing_angles",
    "swing_damping",
]

FloatArray = NDArray[np.float64]

#: Gravitational acceleration, m/s^2 (along -z of the base frame).
GRAVITY = 9.81

#: Name of the ball joint, body and site of the payload.
PAYLOAD_JOINT = "payload"

#: Name of the MJCF custom numeric that carries the swing damping, N m s/rad (see
#: :func:`load_model` for why it is not the ball joint's ``damping`` attribute).
SWING_DAMPING_NUMERIC = "antiswing_swing_damping"

_STEEL_DENSITY = 7850.0  # kg/m^3
_LINK_RADIUS_PER_LENGTH = 0.015  # link tube radius / total chain length
_WALL_PER_RADIUS = 0.1  # tube wall thickness / tube radius
_POINT_RADIUS_PER_LENGTH = 1e-3  # gyration sphere of the point-like payload / cable length
_SERVO_HZ = 3.0  # bandwidth of the viewer's position servos, Hz
_QVEL_LIMIT = 1e4  # |qvel| above this (rad/s) counts as divergence
_BAD_WARNINGS = (
    mujoco.mjtWarning.mjWARN_BADQACC,
    mujoco.mjtWarning.mjWARN_BADQPOS,
    mujoco.mjtWarning.mjWARN_BADQVEL,
    mujoco.mjtWarning.mjWARN_INERTIA,
)


class RenderingUnavailableError(AntiswingError, RuntimeError):
    """Offscreen rendering is not possible here: no OpenGL backend, or no ``imageio``.

    An :class:`~antiswing.errors.AntiswingError`, so the CLI reports it in one line (exit 2).
    """


# ----------------------------------------------------------------------------------------------
# MJCF generation
# ----------------------------------------------------------------------------------------------


def _f(x: float) -> str:
    return f"{float(x) + 0.0:.12g}"  # + 0.0 turns -0.0 into 0.0


def _v(x: ArrayLike) -> str:
    return " ".join(_f(c) for c in np.asarray(x, dtype=float).reshape(-1))


def _unit(x: FloatArray) -> FloatArray:
    return np.asarray(x / np.linalg.norm(x))


def swing_damping(
    cable_length: float, payload_mass: float, damping_ratio: float, gravity: float = GRAVITY
) -> float:
    """Viscous swing damping of the ball joint, N m s/rad.

    The planar model ``l th'' + 2 zeta w0 l th' + s'' cos th + g sin th = 0`` with
    ``w0 = sqrt(g / l)``, multiplied by ``m l``, has the joint torque ``-2 zeta w0 m l^2 th'``.

    Parameters
    ----------
    cable_length : float
        ``l``, m.
    payload_mass : float
        ``m``, kg.
    damping_ratio : float
        ``zeta`` of the small-swing pendulum, dimensionless.
    gravity : float
        ``g``, m/s^2.

    Returns
    -------
    float
        ``2 zeta w0 m l^2``, N m s/rad.
    """
    w0 = math.sqrt(gravity / cable_length)
    return 2.0 * damping_ratio * w0 * payload_mass * cable_length**2


def _check_payload(
    cable_length: float, payload_mass: float, damping_ratio: float, payload_radius: float | None
) -> None:
    if not (math.isfinite(cable_length) and cable_length > 0):
        raise ValueError(f"cable_length must be a finite length > 0 m, got {cable_length}")
    if not (math.isfinite(payload_mass) and payload_mass > 0):
        raise ValueError(f"payload_mass must be a finite mass > 0 kg, got {payload_mass}")
    if not (math.isfinite(damping_ratio) and damping_ratio >= 0):
        raise ValueError(f"damping_ratio must be finite and >= 0, got {damping_ratio}")
    if payload_radius is not None and not (0 < payload_radius < cable_length):
        raise ValueError(
            f"payload_radius must lie in (0, cable_length = {cable_length}) m, got {payload_radius}"
        )


def _chain_points(crane: Crane) -> FloatArray:
    """Joint points ``p_1..p_n`` followed by the TCP, shape (n + 1, 3), m."""
    return np.vstack([crane.link_points, crane.M[:3, 3]])


def _look_at(pos: FloatArray, target: FloatArray) -> str:
    """MJCF ``xyaxes`` of a camera at ``pos`` looking at ``target`` with +z up on screen."""
    f = _unit(target - pos)
    right = np.cross(f, [0.0, 0.0, 1.0])
    if np.linalg.norm(right) < 1e-9:
        right = np.array([1.0, 0.0, 0.0])
    right = _unit(right)
    up = np.cross(right, f)
    return _v(np.concatenate([right, up]))


def _mjcf(
    crane: Crane,
    *,
    cable_length: float,
    payload_mass: float,
    damping_ratio: float,
    payload_radius: float | None,
    timestep: float,
    fixed_crane: bool,
    servo_kp: FloatArray | None,
    gravity: float,
) -> str:
    n = crane.n_joints
    P = _chain_points(crane)
    w = crane.Slist[:3].T
    seg = np.linalg.norm(np.diff(P, axis=0), axis=1)
    chain = float(seg.sum())
    scale = max(chain, cable_length, 1e-3)
    r_link = _LINK_RADIUS_PER_LENGTH * scale
    r_hub = 1.4 * r_link
    sigma = _STEEL_DENSITY * _WALL_PER_RADIUS * r_link  # surface density of the tube, kg/m^2
    reach = chain + cable_length  # no point of the model is farther than this from p_1
    l = cable_length
    r_vis = payload_radius if payload_radius is not None else min(0.05 * l, 2.0 * r_link)
    r_gyr = payload_radius if payload_radius is not None else _POINT_RADIUS_PER_LENGTH * l
    inertia = 0.4 * payload_mass * r_gyr**2  # solid sphere about its centre, kg m^2
    r_cable = min(0.2 * r_link, 0.1 * r_vis)
    b = swing_damping(l, payload_mass, damping_ratio, gravity)

    z_floor = min(0.0, float(P[:, 2].min()))
    base = P[0]
    # overview camera: frames the upper half of the sphere of radius `reach` about p_1 (the
    # links rarely point below their base), seen obliquely from above
    fovy = 45.0
    target = base + np.array([0.0, 0.0, 0.35 * reach])
    dist = 0.8 * reach / math.sin(math.radians(fovy / 2))
    cam_pos = target + dist * _unit(np.array([1.0, -1.3, 0.75]))
    cam_pos[2] = max(cam_pos[2], z_floor + 0.1 * reach)

    out: list[str] = []
    add = out.append
    add(f'<mujoco model="antiswing_{crane.name}">')
    add(
        "  <!-- Generated by antiswing.simulation.multibody.build_mjcf from the crane's screw "
        "axes. "
        "Units: m, kg, s, rad. -->"
    )
    add('  <compiler angle="radian" autolimits="true"/>')
    add(
        "  <!-- Integrator RK4: on the free payload pendulum (30 deg, 100 periods, dt = 1 ms) it "
        "keeps the energy to 2e-12 of the swing energy, where the semi-implicit Euler of "
        "implicitfast (or Euler) lets it oscillate by 1.5e-3 (tests/test_multibody.py). No "
        "stiff mode needs implicit damping: the swing damping acts on the two swing DOFs "
        "only. -->"
    )
    add(f'  <option timestep="{_f(timestep)}" integrator="RK4" gravity="0 0 {_f(-gravity)}">')
    add('    <flag contact="disable" energy="enable"/>')
    add("  </option>")
    add("  <visual>")
    add('    <global offwidth="1280" offheight="720"/>')
    add(f'    <map znear="0.01" zfar="{_f(50 * reach)}"/>')
    add("  </visual>")
    add("  <custom>")
    add(
        f"    <!-- swing damping 2 zeta w0 m l^2 = {_f(b)} N m s/rad (zeta = "
        f"{_f(damping_ratio)}); antiswing.simulation.multibody.load_model puts it on the two "
        "swing DOFs "
        "of the ball joint (a ball joint's damping attribute would also damp the spin about "
        "the cable, a stiff mode of the point-like payload). -->"
    )
    add(f'    <numeric name="{SWING_DAMPING_NUMERIC}" data="{_f(b)}"/>')
    add("  </custom>")
    add("  <asset>")
    add(
        '    <texture name="grid" type="2d" builtin="checker" width="512" height="512" '
        'rgb1="0.82 0.85 0.88" rgb2="0.70 0.74 0.78"/>'
    )
    add(f'    <material name="grid" texture="grid" texrepeat="{_f(reach)} {_f(reach)}"/>')
    add(
        '    <texture name="sky" type="skybox" builtin="gradient" width="256" height="256" '
        'rgb1="0.55 0.70 0.90" rgb2="0.95 0.97 1.0"/>'
    )
    add('    <material name="steel" rgba="0.95 0.70 0.10 1"/>')
    add('    <material name="hub" rgba="0.25 0.25 0.28 1"/>')
    add('    <material name="cable" rgba="0.10 0.10 0.10 1"/>')
    add('    <material name="payload" rgba="0.80 0.15 0.10 1"/>')
    add("  </asset>")
    add("  <default>")
    add('    <geom contype="0" conaffinity="0"/>')
    add("  </default>")
    add("  <worldbody>")
    add(
        f'    <geom name="floor" type="plane" pos="{_v([base[0], base[1], z_floor])}" '
        f'size="{_f(1.5 * reach)} {_f(1.5 * reach)} 0.1" material="grid"/>'
    )
    sun = base + np.array([0.0, 0.0, 2 * reach])
    add(
        f'    <light name="sun" directional="true" pos="{_v(sun)}" '
        'dir="0 -0.3 -1" diffuse="0.8 0.8 0.8"/>'
    )
    add(
        f'    <camera name="overview" pos="{_v(cam_pos)}" '
        f'xyaxes="{_look_at(cam_pos, target)}" fovy="{_f(fovy)}"/>'
    )
    if base[2] - z_floor > 1e-9:
        add(
            f'    <geom name="pedestal" type="cylinder" '
            f'fromto="{_v([base[0], base[1], z_floor])} {_v(base)}" size="{_f(r_hub)}" '
            'material="hub"/>'
        )
    indent = "    "
    for i in range(n):
        name = crane.joint_names[i]
        rel = P[i] - (P[i - 1] if i > 0 else np.zeros(3))
        add(f'{indent}<body name="{name}_link" pos="{_v(rel)}">')
        ind = indent + "  "
        if not fixed_crane:
            add(f'{ind}<joint name="{name}" type="hinge" axis="{_v(w[i])}"/>')
        add(
            f'{ind}<geom name="{name}_hub" type="cylinder" '
            f'fromto="{_v(-1.5 * r_hub * w[i])} {_v(1.5 * r_hub * w[i])}" size="{_f(r_hub)}" '
            f'shellinertia="true" density="{_f(sigma)}" material="hub"/>'
        )
        if seg[i] > 1e-9:
            add(
                f'{ind}<geom name="{name}_tube" type="capsule" '
                f'fromto="0 0 0 {_v(P[i + 1] - P[i])}" size="{_f(r_link)}" '
                f'shellinertia="true" density="{_f(sigma)}" material="steel"/>'
            )
        indent = ind
    tcp_rel = P[n] - P[n - 1]
    Rm = crane.M[:3, :3]
    tcp_axes = _v(np.concatenate([Rm[:, 0], Rm[:, 1]]))
    add(
        f'{indent}<site name="tcp" pos="{_v(tcp_rel)}" xyaxes="{tcp_axes}" '
        f'size="{_f(0.6 * r_link)}" rgba="0.1 0.3 0.9 1"/>'
    )
    add(f'{indent}<body name="{PAYLOAD_JOINT}" pos="{_v(tcp_rel)}">')
    ind = indent + "  "
    add(f'{ind}<joint name="{PAYLOAD_JOINT}" type="ball"/>')
    add(
        f'{ind}<inertial pos="0 0 {_f(-l)}" mass="{_f(payload_mass)}" '
        f'diaginertia="{_v([inertia] * 3)}"/>'
    )
    add(
        f'{ind}<geom name="cable" type="capsule" fromto="0 0 0 0 0 {_f(-l)}" '
        f'size="{_f(r_cable)}" mass="0" material="cable"/>'
    )
    add(
        f'{ind}<geom name="payload" type="sphere" pos="0 0 {_f(-l)}" size="{_f(r_vis)}" '
        'mass="0" material="payload"/>'
    )
    add(f'{ind}<site name="{PAYLOAD_JOINT}" pos="0 0 {_f(-l)}" size="{_f(0.5 * r_vis)}"/>')
    add(f"{indent}</body>")
    for i in range(n - 1, -1, -1):
        add("    " + "  " * i + "</body>")
    add("  </worldbody>")
    if servo_kp is not None:
        add(
            "  <!-- Position servos so that the crane holds its pose in MuJoCo's viewer; "
            "antiswing.simulation.multibody.simulate disables them and imposes the motion by "
            "computed "
            "torque. -->"
        )
        add("  <actuator>")
        for i, name in enumerate(crane.joint_names):
            lo, hi = float(crane.q_min[i]), float(crane.q_max[i])
            rng = f' ctrlrange="{_f(lo)} {_f(hi)}"' if math.isfinite(lo + hi) else ""
            add(
                f'    <position name="{name}_servo" joint="{name}" kp="{_f(servo_kp[i])}" '
                f'dampratio="1"{rng}/>'
            )
        add("  </actuator>")
    add("</mujoco>")
    return "\n".join(out) + "\n"


def build_mjcf(
    crane: Crane,
    *,
    cable_length: float,
    payload_mass: float = 1.0,
    damping_ratio: float = 0.0,
    payload_radius: float | None = None,
    timestep: float = 1e-3,
    fixed_crane: bool = False,
    gravity: float = GRAVITY,
) -> str:
    """MJCF model of ``crane`` with a payload hung from its TCP, generated from its screws.

    The chain has one body per joint, all with identity orientation at the home configuration
    ``q = 0``, so that the world-frame axes ``w_i`` and points ``p_i`` (``crane.link_points``)
    serve directly: body ``i`` sits at ``p_i``, relative to its parent, with a hinge named
    ``crane.joint_names[i]`` about ``w_i`` through its origin. Each body carries a steel tube
    (capsule, shell inertia of a wall one tenth of the tube radius, radius 1.5 % of the chain
    length) from ``p_i`` to ``p_{i+1}`` (to the TCP for the last) and a joint hub, so every link
    has a plausible mass and inertia. The site ``"tcp"`` is at the pose ``crane.M``.

    The payload body ``"payload"`` hangs from the TCP on the ball joint ``"payload"``: a point-like
    mass ``payload_mass`` at ``cable_length`` below the TCP (site ``"payload"``) on a massless
    rigid cable (a visual geom). Nothing collides (``contype = conaffinity = 0``, contacts
    disabled). Gravity is ``-gravity z``; the integrator is RK4 (see the comment in the MJCF).

    For MuJoCo's viewer (``python -m mujoco.viewer --mjcf=crane.xml``) the model has a floor, a
    light, a camera ``"overview"`` that frames the upper half of the sphere of radius (chain
    length + cable length) about ``p_1``, which holds every reachable point, and a position servo
    per crane joint (3 Hz, critically damped) that holds the crane at ``ctrl`` (rad);
    :func:`simulate` disables the servos. The hinges have no range limits (they would add
    constraint forces); the servos' ``ctrlrange`` is the crane's joint range. A file compiled by
    plain MuJoCo, as in the viewer, has no swing damping (see :func:`load_model`).

    Parameters
    ----------
    crane : Crane
        Any serial crane of revolute joints.
    cable_length : float
        Distance from the TCP to the payload's centre of mass, m.
    payload_mass : float
        kg.
    damping_ratio : float
        Damping ratio ``zeta`` of the small-swing pendulum; the swing DOFs get the viscous
        damping :func:`swing_damping` ``= 2 zeta w0 m l^2`` (N m s/rad), ``w0 = sqrt(g / l)``.
        It is stored as the custom numeric :data:`SWING_DAMPING_NUMERIC`; compile the string with
        :func:`load_model` to apply it.
    payload_radius : float or None
        None (default): a point mass (its rotational inertia is that of a solid sphere of radius
        ``1e-3 cable_length``, ``(2/5) m r^2``, only to keep MuJoCo's mass matrix regular; it
        lengthens the equivalent pendulum by 4e-7 of ``l``). A value: the payload is a solid
        sphere of that radius, m (a compound pendulum).
    timestep : float
        Integration step, s.
    fixed_crane : bool
        If True, the crane bodies get no joints: the crane is welded at its home configuration
        and the payload's ball joint is the only joint (a pendulum on a crane held still).
    gravity : float
        ``g``, m/s^2 (default 9.81).

    Returns
    -------
    str
        MJCF XML, ready to write to a file or to compile with :func:`load_model`.
    """
    _check_payload(cable_length, payload_mass, damping_ratio, payload_radius)
    for name in (crane.name, *crane.joint_names):
        if not name or any(ch in name for ch in "\"'<>&"):
            raise ValueError(f"crane and joint names must be plain, non-empty text, got {name!r}")
    if PAYLOAD_JOINT in crane.joint_names:
        raise ValueError(f"the crane joint name {PAYLOAD_JOINT!r} is taken by the payload")
    if not (math.isfinite(timestep) and timestep > 0):
        raise ValueError(f"timestep must be a finite time > 0 s, got {timestep}")
    if not (math.isfinite(gravity) and gravity > 0):
        raise ValueError(f"gravity must be a finite acceleration > 0 m/s^2, got {gravity}")
    kwargs: dict[str, Any] = dict(
        gravity=gravity,
        cable_length=cable_length,
        payload_mass=payload_mass,
        damping_ratio=damping_ratio,
        payload_radius=payload_radius,
        timestep=timestep,
        fixed_crane=fixed_crane,
    )
    if fixed_crane:
        return _mjcf(crane, servo_kp=None, **kwargs)
    # servo gains from the joint-space inertia at the home configuration (payload included)
    model = mujoco.MjModel.from_xml_string(_mjcf(crane, servo_kp=None, **kwargs))
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    Mfull = np.zeros((model.nv, model.nv))
    mujoco.mj_fullM(model, data, Mfull)
    dofs = [int(model.joint(name).dofadr[0]) for name in crane.joint_names]
    kp = np.diag(Mfull)[dofs] * (2 * math.pi * _SERVO_HZ) ** 2
    return _mjcf(crane, servo_kp=kp, **kwargs)


def load_model(xml: str) -> mujoco.MjModel:
    """Compile an MJCF string from :func:`build_mjcf`, applying the swing damping.

    MJCF's ``damping`` of a ball joint acts on all three of its DOFs, including the spin about
    the cable. The point-like payload has almost no inertia about the cable, so that damped spin
    would be a stiff mode (time constant ~1e-7 s) that RK4 cannot integrate. The damping is
    therefore carried by the custom numeric :data:`SWING_DAMPING_NUMERIC` and put here on the two
    DOFs of the ball joint perpendicular to the cable (local x and y of the payload body, whose
    local z is along the cable), leaving the spin free. Like any joint damping it acts on the
    payload's angular velocity relative to the last link.

    Parameters
    ----------
    xml : str
        MJCF text.

    Returns
    -------
    mujoco.MjModel
    """
    model = mujoco.MjModel.from_xml_string(xml)
    try:
        b = float(model.numeric(SWING_DAMPING_NUMERIC).data[0])
        adr = int(model.joint(PAYLOAD_JOINT).dofadr[0])
    except KeyError:
        return model
    model.dof_damping[adr : adr + 2] = b
    model.dof_damping[adr + 2] = 0.0
    return model


# ----------------------------------------------------------------------------------------------
# Simulation
# ----------------------------------------------------------------------------------------------


class SwingAngles(NamedTuple):
    """Swing angles of cable vectors, rad, shape () or (M,) each."""

    theta_in_plane: FloatArray
    theta_out_of_plane: FloatArray
    swing_total: FloatArray


def swing_angles(d: ArrayLike, line_direction: ArrayLike) -> SwingAngles:
    """Swing angles of cable vectors ``d`` for the swing plane of ``line_direction``.

    Parameters
    ----------
    d : array_like, shape (3,) or (M, 3)
        Cable vector(s), payload minus TCP, m.
    line_direction : array_like, shape (3,)
        Direction of the TCP line; only its horizontal part counts (normalised here).

    Returns
    -------
    SwingAngles
        ``theta_in_plane``, ``theta_out_of_plane``, ``swing_total``, rad; see the module
        docstring for the definitions (``n = z x u``).
    """
    u = _horizontal_unit(line_direction)
    z = np.array([0.0, 0.0, 1.0])
    nvec = np.cross(z, u)
    da = np.asarray(d, dtype=float)
    du, dn, dz = da @ u, da @ nvec, da @ z
    th_in = np.arctan2(du, -dz)
    th_out = np.arctan2(dn, np.hypot(du, dz))
    total = np.arctan2(np.hypot(du, dn), -dz)
    return SwingAngles(np.asarray(th_in), np.asarray(th_out), np.asarray(total))


def _horizontal_unit(line_direction: ArrayLike) -> FloatArray:
    u = np.asarray(line_direction, dtype=float).reshape(-1)
    if u.shape != (3,) or not np.all(np.isfinite(u)):
        raise ValueError(f"line_direction must be a finite 3-vector, got {u.tolist()}")
    h = np.array([u[0], u[1], 0.0])
    nh = float(np.linalg.norm(h))
    if nh < 1e-9 or nh < 1e-3 * float(np.linalg.norm(u)):
        raise ValueError(f"line_direction must have a horizontal part, got {u.tolist()}")
    return h / nh


@dataclass(frozen=True, eq=False)
class MultibodyResult:
    """Outcome of :func:`simulate`: the TCP path and payload swing, sampled every timestep.

    Attributes
    ----------
    t : ndarray, shape (M,)
        Time, s (starting at the reference's ``t[0]``).
    r_tcp : ndarray, shape (M, 3)
        Simulated TCP position, m.
    r_tcp_ref : ndarray, shape (M, 3)
        TCP position of the reference joint angles (forward kinematics), m.
    q : ndarray, shape (M, n)
        Simulated crane joint angles, rad.
    q_ref : ndarray, shape (M, n)
        Reference joint angles at the simulation times, rad.
    theta_in_plane, theta_out_of_plane, swing_total : ndarray, shape (M,)
        Swing angles, rad (module docstring).
    r_payload : ndarray, shape (M, 3)
        Payload position, m.
    payload_quat : ndarray, shape (M, 4)
        Ball-joint quaternion ``(w, x, y, z)`` of the payload relative to the last link.
    motion_end_s : float
        End of the reference ``t[-1]``, s; afterwards the crane holds ``q[-1]``.
    timestep_s : float
    wall_time_s : float
        Wall-clock time of the integration, s.
    success : bool
        Whether the TCP followed its reference within ``tcp_tolerance`` throughout.
    message : str
    cable_length_m, payload_mass_kg, damping_ratio : float
        The payload the model was built with.
    payload_radius_m : float or None
    line_direction : ndarray, shape (3,)
        Unit horizontal ``u`` defining the swing plane.
    crane_name : str
    """

    t: FloatArray
    r_tcp: FloatArray
    r_tcp_ref: FloatArray
    q: FloatArray
    q_ref: FloatArray
    theta_in_plane: FloatArray
    theta_out_of_plane: FloatArray
    swing_total: FloatArray
    r_payload: FloatArray
    payload_quat: FloatArray
    motion_end_s: float
    timestep_s: float
    wall_time_s: float
    success: bool
    message: str
    cable_length_m: float
    payload_mass_kg: float
    damping_ratio: float
    payload_radius_m: float | None
    line_direction: FloatArray
    crane_name: str

    @property
    def tcp_error_m(self) -> FloatArray:
        """``|r_tcp - r_tcp_ref|``, m, shape (M,)."""
        return np.asarray(np.linalg.norm(self.r_tcp - self.r_tcp_ref, axis=1))

    @property
    def tcp_max_error_m(self) -> float:
        """Largest TCP tracking error over the whole run, m."""
        return float(self.tcp_error_m.max())

    @property
    def residual_swing_deg(self) -> float:
        """Largest total swing after the end of the motion, deg."""
        after = self.t >= self.motion_end_s - 0.5 * self.timestep_s
        return float(np.degrees(self.swing_total[after].max())) if after.any() else 0.0

    @property
    def out_of_plane_max_deg(self) -> float:
        """Largest out-of-plane swing over the whole run, deg."""
        return float(np.degrees(np.abs(self.theta_out_of_plane).max()))

    @property
    def in_plane_max_deg(self) -> float:
        """Largest in-plane swing over the whole run, deg."""
        return float(np.degrees(np.abs(self.theta_in_plane).max()))


def _references(
    t: FloatArray, q: FloatArray, qd: FloatArray, qdd: FloatArray, ts: FloatArray
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """References at the simulation times ``ts``; held at ``q[-1]`` (at rest) after ``t[-1]``."""
    n = q.shape[1]
    q_ref = np.tile(q[-1], (ts.size, 1))
    qd_ref = np.zeros((ts.size, n))
    qdd_ref = np.zeros((ts.size, n))
    inside = ts <= t[-1] + 1e-9 * (t[-1] - t[0])
    ti = np.clip(ts[inside], t[0], t[-1])
    spline = CubicHermiteSpline(t, q, qd, axis=0)
    q_ref[inside] = spline(ti)
    qd_ref[inside] = spline.derivative()(ti)
    for j in range(n):
        qdd_ref[inside, j] = np.interp(ti, t, qdd[:, j])
    return q_ref, qd_ref, qdd_ref


def _warnings(data: mujoco.MjData) -> int:
    return sum(int(data.warning[w].number) for w in _BAD_WARNINGS)


def _dashpot(
    model: mujoco.MjModel,
    data: mujoco.MjData,
    b: float,
    tcp_site: int,
    pay_site: int,
    buf: tuple[FloatArray, FloatArray, FloatArray, FloatArray],
) -> FloatArray:
    """Generalized force (nv,) of the swing dashpot ``F = -b (v_pay - v_tcp)_perp`` on the
    payload and ``-F`` on the TCP (the planar model's ``2 zeta w0 l th'`` term, times ``m``)."""
    jp, jt, vp, vt = buf
    mujoco.mj_objectVelocity(model, data, mujoco.mjtObj.mjOBJ_SITE, pay_site, vp, 0)
    mujoco.mj_objectVelocity(model, data, mujoco.mjtObj.mjOBJ_SITE, tcp_site, vt, 0)
    d = data.site_xpos[pay_site] - data.site_xpos[tcp_site]
    dv = vp[3:] - vt[3:]
    dv_perp = dv - d * (d @ dv) / (d @ d)
    F = -b * dv_perp
    mujoco.mj_jacSite(model, data, jp, None, pay_site)
    mujoco.mj_jacSite(model, data, jt, None, tcp_site)
    return np.asarray((jp - jt).T @ F)


def simulate(
    crane: Crane,
    t: ArrayLike,
    q: ArrayLike,
    qd: ArrayLike,
    qdd: ArrayLike,
    *,
    cable_length: float,
    payload_mass: float = 1.0,
    damping_ratio: float = 0.0,
    line_direction: ArrayLike,
    settle_time: float,
    timestep: float = 1e-3,
    theta0: float = 0.0,
    payload_radius: float | None = None,
    tracking_bandwidth: float = 50.0,
    tcp_tolerance: float = 1e-3,
    gravity: float = GRAVITY,
) -> MultibodyResult:
    """Drive the MuJoCo model of ``crane`` along joint references; the payload swings freely.

    The crane joints are driven by computed torque (module docstring) towards references
    interpolated to the simulation times ``t[0] + k timestep``: positions by the cubic Hermite
    spline through ``(q, qd)``, speeds by its derivative, accelerations linearly. References
    sampled at the timestep are used as they are. After ``t[-1]`` the crane holds still at
    ``q[-1]`` for ``settle_time`` seconds. The payload starts at rest (zero angular velocity in
    the world) at the in-plane angle ``theta0`` (0: hanging straight down).

    Parameters
    ----------
    crane : Crane
    t : array_like, shape (N,)
        Reference times, s, strictly increasing, N >= 2.
    q, qd, qdd : array_like, shape (N, n)
        Joint angle (rad), speed (rad/s) and acceleration (rad/s^2) references.
    cable_length : float
        m.
    payload_mass : float
        kg.
    damping_ratio : float
        Swing damping ratio (see :func:`build_mjcf`).
    line_direction : array_like, shape (3,)
        Direction of the planned TCP line; its horizontal part, normalised, is the ``u`` of the
        swing angles.
    settle_time : float
        Time simulated after the end of the motion, s, >= 0.
    timestep : float
        Integration step, s.
    theta0 : float
        Initial in-plane swing angle, rad.
    payload_radius : float or None
        See :func:`build_mjcf`.
    tracking_bandwidth : float
        ``wc`` of the feedback in the computed torque (``Kp = wc^2``, ``Kd = 2 wc``), rad/s.
    tcp_tolerance : float
        TCP tracking error up to which the run counts as a success, m.

    Returns
    -------
    MultibodyResult

    Raises
    ------
    ValueError
        If the arguments are malformed or the references are not finite.
    SimulationDivergedError
        If the state becomes non-finite or explodes (``|qvel| > 1e4`` rad/s), or MuJoCo warns
        of a bad state (``mjWARN_BADQACC``, ``mjWARN_BADQPOS``, ``mjWARN_BADQVEL``,
        ``mjWARN_INERTIA``).
    """
    n = crane.n_joints
    ta = np.asarray(t, dtype=float).reshape(-1)
    arrays = []
    for name, x in (("q", q), ("qd", qd), ("qdd", qdd)):
        a = np.asarray(x, dtype=float)
        if a.shape != (ta.size, n):
            raise ValueError(f"{name} must have shape ({ta.size}, {n}), got {a.shape}")
        if not np.all(np.isfinite(a)):
            raise ValueError(f"{name} must be finite (the reference contains NaN or inf)")
        arrays.append(a)
    qa, qda, qdda = arrays
    if ta.size < 2 or not np.all(np.isfinite(ta)) or np.any(np.diff(ta) <= 0):
        raise ValueError("t must be finite and strictly increasing, with at least 2 samples")
    if not (math.isfinite(settle_time) and settle_time >= 0):
        raise ValueError(f"settle_time must be a finite time >= 0 s, got {settle_time}")
    if not (math.isfinite(tracking_bandwidth) and tracking_bandwidth >= 0):
        raise ValueError(f"tracking_bandwidth must be >= 0 rad/s, got {tracking_bandwidth}")
    if not math.isfinite(theta0):
        raise ValueError(f"theta0 must be finite, got {theta0}")
    u = _horizontal_unit(line_direction)

    model = load_model(
        build_mjcf(
            crane,
            cable_length=cable_length,
            payload_mass=payload_mass,
            damping_ratio=damping_ratio,
            payload_radius=payload_radius,
            timestep=timestep,
            gravity=gravity,
        )
    )
    model.opt.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_ACTUATION)
    # The planar model's damping acts on the cable's angle from the vertical (its world rate),
    # not on the ball joint's rate relative to the moving jib: apply it as a dashpot force pair
    # F = -2 zeta w0 m (v_payload - v_tcp)_perp on the payload and -F on the TCP, each step.
    b_lin = 2.0 * damping_ratio * math.sqrt(gravity / cable_length) * payload_mass
    model.dof_damping[:] = 0.0
    data = mujoco.MjData(model)

    qadr = np.array([int(model.joint(nm).qposadr[0]) for nm in crane.joint_names])
    cdof = np.array([int(model.joint(nm).dofadr[0]) for nm in crane.joint_names])
    pj = model.joint(PAYLOAD_JOINT)
    pq, pdof0 = int(pj.qposadr[0]), int(pj.dofadr[0])
    pdof = np.arange(pdof0, pdof0 + 3)
    tcp_site = int(model.site("tcp").id)
    pay_site = int(model.site(PAYLOAD_JOINT).id)
    parent = int(model.body_parentid[model.body(PAYLOAD_JOINT).id])

    # time grid and references
    t_end = float(ta[-1]) + settle_time
    K = math.ceil((t_end - ta[0]) / timestep - 1e-9)
    ts = ta[0] + timestep * np.arange(K + 1)
    q_ref, qd_ref, qdd_ref = _references(ta, qa, qda, qdda, ts)

    # initial state: crane on its reference; payload at rest at theta0 in the swing plane
    data.qpos[qadr] = q_ref[0]
    data.qvel[cdof] = qd_ref[0]
    mujoco.mj_forward(model, data)
    k_axis = np.cross(u, [0.0, 0.0, 1.0])  # rotating -z about u x z by theta0 gives the angle
    q_world = np.zeros(4)
    mujoco.mju_axisAngle2Quat(q_world, k_axis, theta0)
    q_parent_inv = np.zeros(4)
    mujoco.mju_negQuat(q_parent_inv, data.xquat[parent])
    q_ball = np.zeros(4)
    mujoco.mju_mulQuat(q_ball, q_parent_inv, q_world)
    data.qpos[pq : pq + 4] = q_ball
    mujoco.mj_forward(model, data)
    omega_parent = np.array(data.cvel[parent][:3])  # world angular velocity of the last link
    R_world = np.zeros(9)
    mujoco.mju_quat2Mat(R_world, q_world)
    data.qvel[pdof] = -R_world.reshape(3, 3).T @ omega_parent
    mujoco.mj_forward(model, data)

    kp = tracking_bandwidth**2
    kd = 2.0 * tracking_bandwidth
    nv = model.nv
    jac_buf = (np.zeros((3, nv)), np.zeros((3, nv)), np.zeros(6), np.zeros(6))
    Mfull = np.zeros((nv, nv))
    ix_cc = np.ix_(cdof, cdof)
    ix_cp = np.ix_(cdof, pdof)
    ix_pc = np.ix_(pdof, cdof)
    ix_pp = np.ix_(pdof, pdof)
    q_sim = np.empty((K + 1, n))
    r_tcp = np.empty((K + 1, 3))
    r_pay = np.empty((K + 1, 3))
    quat = np.empty((K + 1, 4))
    warn0 = _warnings(data)

    def diverged(k: int, why: str) -> SimulationDivergedError:
        return SimulationDivergedError(
            f"the multibody simulation diverged at t = {ts[k]:.4f} s ({why}); "
            f"timestep {timestep:g} s, tracking bandwidth {tracking_bandwidth:g} rad/s"
        )

    wall0 = time.perf_counter()
    for k in range(K + 1):
        # positions and velocities of step k (mj_step leaves data at its last RK4 stage)
        mujoco.mj_fwdPosition(model, data)
        mujoco.mj_fwdVelocity(model, data)
        q_sim[k] = data.qpos[qadr]
        r_tcp[k] = data.site_xpos[tcp_site]
        r_pay[k] = data.site_xpos[pay_site]
        quat[k] = data.qpos[pq : pq + 4]
        if k == K:
            break
        if k % 1000 == 0:
            check_interrupt()  # a safe point for the CLI's Ctrl-C
        mujoco.mj_fullM(model, data, Mfull)
        c = data.qfrc_bias - data.qfrc_passive
        # the payload gets the dashpot force; the crane's prescribed motion absorbs the rest
        tau_p = _dashpot(model, data, b_lin, tcp_site, pay_site, jac_buf)[pdof] if b_lin else 0.0
        a_c = qdd_ref[k] + kp * (q_ref[k] - data.qpos[qadr]) + kd * (qd_ref[k] - data.qvel[cdof])
        a_p = np.linalg.solve(Mfull[ix_pp], tau_p - c[pdof] - Mfull[ix_pc] @ a_c)
        data.qfrc_applied[cdof] = Mfull[ix_cc] @ a_c + Mfull[ix_cp] @ a_p + c[cdof]
        data.qfrc_applied[pdof] = tau_p
        mujoco.mj_step(model, data)
        if _warnings(data) > warn0:
            raise diverged(k + 1, "MuJoCo reported a bad qacc, qpos or qvel and reset the state")
        if not (np.all(np.isfinite(data.qpos)) and np.all(np.isfinite(data.qvel))):
            raise diverged(k + 1, "non-finite state")
        if float(np.abs(data.qvel).max()) > _QVEL_LIMIT:
            raise diverged(k + 1, f"a joint speed exceeds {_QVEL_LIMIT:g} rad/s")
    wall = time.perf_counter() - wall0

    r_ref = tcp_position(crane, q_ref)
    th_in, th_out, total = swing_angles(r_pay - r_tcp, u)
    err = float(np.linalg.norm(r_tcp - r_ref, axis=1).max())
    success = err <= tcp_tolerance
    message = (
        f"TCP tracking error up to {err * 1e3:.4g} mm "
        f"({'within' if success else 'above'} the tolerance {tcp_tolerance * 1e3:g} mm); "
        f"{K} steps of {timestep:g} s in {wall:.2f} s"
    )
    return MultibodyResult(
        t=ts,
        r_tcp=r_tcp,
        r_tcp_ref=np.asarray(r_ref),
        q=q_sim,
        q_ref=q_ref,
        theta_in_plane=th_in,
        theta_out_of_plane=th_out,
        swing_total=total,
        r_payload=r_pay,
        payload_quat=quat,
        motion_end_s=float(ta[-1]),
        timestep_s=float(timestep),
        wall_time_s=wall,
        success=success,
        message=message,
        cable_length_m=float(cable_length),
        payload_mass_kg=float(payload_mass),
        damping_ratio=float(damping_ratio),
        payload_radius_m=payload_radius,
        line_direction=u,
        crane_name=crane.name,
    )


# ----------------------------------------------------------------------------------------------
# Video
# ----------------------------------------------------------------------------------------------


def render_frames(
    crane: Crane,
    result: MultibodyResult,
    *,
    fps: float = 30.0,
    width: int = 640,
    height: int = 480,
    camera: str = "overview",
    until: float | None = None,
) -> Generator[NDArray[np.uint8], None, None]:
    """Render the frames of a simulated move offscreen, one every ``1 / fps`` seconds.

    Needs an offscreen OpenGL backend: set the environment variable ``MUJOCO_GL=egl`` (GPU or
    Mesa EGL) or ``MUJOCO_GL=osmesa`` (software) before Python imports ``mujoco``.

    Parameters
    ----------
    crane : Crane
        The crane ``result`` was simulated with.
    result : MultibodyResult
    fps : float
        Frames per second; each frame shows the nearest simulation sample at or after its time.
    width, height : int
        Frame size, pixels (at most 1280 x 720).
    camera : str
        Name of the MJCF camera.
    until : float, optional
        Last time to render, s (default: the whole result).

    Yields
    ------
    ndarray of uint8, shape (height, width, 3)
        RGB frames.

    Raises
    ------
    RenderingUnavailableError
        If no OpenGL context can be created (raised before the first frame).
    """
    if not (0 < width <= 1280 and 0 < height <= 720):
        raise ValueError(f"frame size must be at most 1280 x 720, got {width} x {height}")
    if not (math.isfinite(fps) and fps > 0):
        raise ValueError(f"fps must be > 0, got {fps}")
    model = load_model(
        build_mjcf(
            crane,
            cable_length=result.cable_length_m,
            payload_mass=result.payload_mass_kg,
            damping_ratio=result.damping_ratio,
            payload_radius=result.payload_radius_m,
            timestep=result.timestep_s,
        )
    )
    data = mujoco.MjData(model)
    try:
        renderer = mujoco.Renderer(model, height=height, width=width)
    except Exception as exc:
        backend = os.environ.get("MUJOCO_GL", "<unset>")
        raise RenderingUnavailableError(
            f"no OpenGL context for offscreen rendering (MUJOCO_GL={backend}): set "
            f"MUJOCO_GL=egl or MUJOCO_GL=osmesa before importing mujoco ({exc})"
        ) from exc
    return _frames(crane, result, model, data, renderer, fps, camera, until)


def _frames(
    crane: Crane,
    result: MultibodyResult,
    model: mujoco.MjModel,
    data: mujoco.MjData,
    renderer: mujoco.Renderer,
    fps: float,
    camera: str,
    until: float | None,
) -> Generator[NDArray[np.uint8], None, None]:
    qadr = [int(model.joint(nm).qposadr[0]) for nm in crane.joint_names]
    pq = int(model.joint(PAYLOAD_JOINT).qposadr[0])
    t_end = float(result.t[-1]) if until is None else min(float(result.t[-1]), until)
    times = np.arange(result.t[0], t_end + 1e-12, 1.0 / fps)
    idx = np.clip(np.searchsorted(result.t, times - 1e-9), 0, result.t.size - 1)
    try:
        for i in idx:
            data.qpos[qadr] = result.q[i]
            data.qpos[pq : pq + 4] = result.payload_quat[i]
            mujoco.mj_forward(model, data)
            renderer.update_scene(data, camera=camera)
            yield np.asarray(renderer.render(), dtype=np.uint8)
    finally:
        renderer.close()


def render_video(
    crane: Crane,
    result: MultibodyResult | Sequence[MultibodyResult],
    path: str | os.PathLike[str],
    *,
    fps: float = 30.0,
    width: int = 640,
    height: int = 480,
    camera: str = "overview",
    tail: float | None = None,
) -> Path:
    """Write an mp4 of simulated moves, one after the other: the crane and its swinging payload.

    Needs an offscreen OpenGL backend (see :func:`render_frames`) and ``imageio`` with its ffmpeg
    plugin (``pip install imageio imageio-ffmpeg``). Software EGL renders ~5 frames/s at
    640 x 480, so a 5 s move at 30 fps takes about 30 s.

    Parameters
    ----------
    crane : Crane
        The crane ``result`` was simulated with.
    result : MultibodyResult or sequence of them
        Several results (e.g. without and with antiswing) play one after the other.
    path : str or path-like
        Output file, ``.mp4``; written to a temporary name first, then renamed.
    fps, width, height, camera
        As in :func:`render_frames`.
    tail : float, optional
        Seconds shown after each result's motion end (default: all of it).

    Returns
    -------
    Path
        ``path``.

    Raises
    ------
    RenderingUnavailableError
        If ``imageio`` (or its ffmpeg plugin) is missing or no OpenGL context can be created.
    """
    try:
        import imageio.v2 as imageio  # optional dependency, imported only here
    except ImportError as exc:
        raise RenderingUnavailableError(
            "render_video needs imageio to write the mp4: pip install imageio imageio-ffmpeg"
        ) from exc
    results = [result] if isinstance(result, MultibodyResult) else list(result)
    out = Path(path)
    tmp = out.with_name(f".{out.stem}.part{out.suffix}")
    try:
        writer = cast(Any, imageio).get_writer(str(tmp), fps=fps, macro_block_size=1)
    except Exception as exc:
        raise RenderingUnavailableError(
            f"imageio cannot write {out.name}; install its ffmpeg plugin: "
            f"pip install imageio-ffmpeg ({exc})"
        ) from exc
    try:
        for res in results:
            until = None if tail is None else res.motion_end_s + tail
            frames = render_frames(
                crane, res, fps=fps, width=width, height=height, camera=camera, until=until
            )
            try:
                for frame in frames:
                    writer.append_data(frame)
            finally:
                frames.close()
        writer.close()
        tmp.replace(out)
    except BaseException:
        writer.close()
        tmp.unlink(missing_ok=True)
        raise
    return out
