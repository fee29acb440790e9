"""MuJoCo model: generated MJCF, and the payload pendulum against analytic answers."""

from __future__ import annotations

import xml.etree.ElementTree as ET
from collections.abc import Callable

import mujoco
import numpy as np
import pytest
from mujoco_cases import four_joint_crane
from scipy.integrate import solve_ivp
from scipy.special import ellipk

import antiswing.simulation.mujoco as mb
from antiswing.models.cranes import offshore_crane, paper_crane
from antiswing.models.kinematics import Crane, fk

G = mb.GRAVITY


# ----------------------------------------------------------------------------------------------
# Generated MJCF
# ----------------------------------------------------------------------------------------------


@pytest.mark.parametrize("make", [paper_crane, offshore_crane, four_joint_crane])
def test_tcp_site_matches_product_of_exponentials(make: Callable[[], Crane]) -> None:
    crane = make()
    model = mb.load_model(mb.build_mjcf(crane, cable_length=1.0))
    data = mujoco.MjData(model)
    qadr = [model.joint(n).qposadr[0] for n in crane.joint_names]
    rng = np.random.default_rng(1)
    for q in rng.uniform(-2.5, 2.5, size=(20, crane.n_joints)):
        data.qpos[qadr] = q
        mujoco.mj_kinematics(model, data)
        T = fk(crane, q)
        assert np.allclose(data.site("tcp").xpos, T[:3, 3], atol=1e-12)
        assert np.allclose(data.site("tcp").xmat.reshape(3, 3), T[:3, :3], atol=1e-12)


def test_four_joint_crane_compiles_with_named_joints() -> None:
    crane = four_joint_crane()
    xml = mb.build_mjcf(crane, cable_length=0.8, payload_mass=2.0, damping_ratio=0.1)
    root = ET.fromstring(xml)
    assert root.find("option").get("integrator") == "RK4"  # type: ignore[union-attr]
    assert root.find(".//camera[@name='overview']") is not None
    model = mb.load_model(xml)
    assert model.njnt == 5
    assert model.nv == 4 + 3
    for name in crane.joint_names:
        assert model.joint(name).type[0] == mujoco.mjtJoint.mjJNT_HINGE
    assert model.joint("payload").type[0] == mujoco.mjtJoint.mjJNT_BALL
    assert model.body("payload").mass[0] == pytest.approx(2.0)
    assert model.site("tcp").id >= 0
    assert model.site("payload").id >= 0
    assert model.nu == 4  # one viewer servo per crane joint
    # damping 2 zeta w0 m l^2 on the two swing DOFs, none on the spin about the cable
    b = 2 * 0.1 * np.sqrt(G / 0.8) * 2.0 * 0.8**2
    adr = model.joint("payload").dofadr[0]
    assert np.allclose(model.dof_damping[adr : adr + 3], [b, b, 0.0])
    assert np.all(model.geom_contype == 0)
    assert np.all(model.geom_conaffinity == 0)
    # the payload hangs cable_length below the TCP
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    d = data.site("payload").xpos - data.site("tcp").xpos
    assert np.allclose(d, [0, 0, -0.8], atol=1e-12)


def test_viewer_servos_hold_the_crane() -> None:
    """The MJCF as written to disk (plain MuJoCo, servos on) keeps the crane near ctrl."""
    crane = paper_crane()
    model = mujoco.MjModel.from_xml_string(mb.build_mjcf(crane, cable_length=1.0))
    data = mujoco.MjData(model)
    q = np.radians([-50.0, 60.0, -60.0])
    data.qpos[:3] = q
    data.ctrl[:] = q
    mujoco.mj_step(model, data, 3000)
    assert np.all(np.isfinite(data.qpos))
    assert np.abs(data.qpos[:3] - q).max() < np.radians(2.0)


# ----------------------------------------------------------------------------------------------
# The payload pendulum against analytic answers (crane held still)
# ----------------------------------------------------------------------------------------------


def _pendulum(
    l: float, theta0: float, *, damping_ratio: float = 0.0, integrator: str = "RK4"
) -> tuple[mujoco.MjModel, mujoco.MjData]:
    """The payload on the paper crane welded at q = 0, released at rest at ``theta0`` (rad)."""
    xml = mb.build_mjcf(
        paper_crane(), cable_length=l, damping_ratio=damping_ratio, fixed_crane=True
    )
    model = mb.load_model(xml.replace('integrator="RK4"', f'integrator="{integrator}"'))
    data = mujoco.MjData(model)
    assert model.nq == 4  # the ball joint only
    data.qpos[:] = [np.cos(theta0 / 2), np.sin(theta0 / 2), 0.0, 0.0]  # about x: swings in y-z
    mujoco.mj_forward(model, data)
    return model, data


def _theta(qpos: np.ndarray) -> np.ndarray:
    """In-plane angle (plane y-z) of the payload from ball-joint quaternions (N, 4)."""
    w, x, y, z = qpos.T
    d = -np.stack([2 * (x * z + w * y), 2 * (y * z - w * x), 1 - 2 * (x * x + y * y)], axis=1)
    return mb.swing_angles(d, [0.0, 1.0, 0.0])[0]


def _equivalent_length(model: mujoco.MjModel, l: float) -> float:
    """Length of the simple pendulum equivalent to the compound one, (m l^2 + I) / (m l)."""
    m, inertia = model.body("payload").mass[0], model.body("payload").inertia[0]
    return float((m * l**2 + inertia) / (m * l))


def test_small_amplitude_period() -> None:
    l, th0 = 1.0, np.radians(2.0)
    model, data = _pendulum(l, th0)
    dt = model.opt.timestep
    T0 = 2 * np.pi * np.sqrt(l / G)
    n = int(20.5 * T0 / dt)
    qpos = np.empty((n + 1, 4))
    qpos[0] = data.qpos
    for k in range(n):
        mujoco.mj_step(model, data)
        qpos[k + 1] = data.qpos
    th = _theta(qpos)
    t = dt * np.arange(n + 1)
    i = np.flatnonzero((th[:-1] < 0) & (th[1:] >= 0))  # upward zero crossings
    tc = t[i] - th[i] * dt / (th[i + 1] - th[i])
    period = (tc[-1] - tc[0]) / (tc.size - 1)
    assert tc.size == 20
    assert abs(period / T0 - 1) < 1e-3  # the brief's check: the small-angle period
    # exact: the finite-amplitude period 4 sqrt(l_eq/g) K(sin^2(th0/2)) of the compound pendulum
    exact = 4 * np.sqrt(_equivalent_length(model, l) / G) * ellipk(np.sin(th0 / 2) ** 2)
    assert abs(period / exact - 1) < 1e-9  # measured 5e-14


@pytest.mark.parametrize(("integrator", "conserved"), [("RK4", True), ("implicitfast", False)])
def test_free_pendulum_energy_over_100_periods(integrator: str, conserved: bool) -> None:
    """RK4 keeps the energy of a 30 deg swing to 1e-8 of m g l (1 - cos 30 deg) (measured
    2.4e-12); implicitfast's semi-implicit Euler does not (1.5e-3), which is why RK4 is used."""
    l, th0 = 1.0, np.radians(30.0)
    model, data = _pendulum(l, th0, integrator=integrator)
    swing_energy = model.body("payload").mass[0] * G * l * (1 - np.cos(th0))
    E0 = data.energy.sum()
    T0 = 2 * np.pi * np.sqrt(l / G)
    chunk = 100
    dev = 0.0
    for _ in range(int(100 * T0 / model.opt.timestep) // chunk):
        mujoco.mj_step(model, data, chunk)
        mujoco.mj_forward(model, data)
        dev = max(dev, abs(data.energy.sum() - E0) / swing_energy)
    assert (dev < 1e-8) == conserved, dev
    # it is still swinging at full amplitude (not a frozen model that trivially conserves)
    assert data.time > 200.0


def test_swing_damping_matches_damped_pendulum_ode() -> None:
    l, th0, zeta = 1.5, np.radians(10.0), 0.1
    model, data = _pendulum(l, th0, damping_ratio=zeta)
    m, inertia = model.body("payload").mass[0], model.body("payload").inertia[0]
    b = mb.swing_damping(l, m, zeta)
    n = 5000
    qpos = np.empty((n + 1, 4))
    qpos[0] = data.qpos
    for k in range(n):
        mujoco.mj_step(model, data)
        qpos[k + 1] = data.qpos
    t = model.opt.timestep * np.arange(n + 1)

    def rhs(_t: float, y: np.ndarray) -> list[float]:
        return [y[1], -(b * y[1] + m * G * l * np.sin(y[0])) / (m * l**2 + inertia)]

    ref = solve_ivp(rhs, (0, t[-1]), [th0, 0.0], t_eval=t, rtol=1e-11, atol=1e-13)
    assert np.abs(_theta(qpos) - ref.y[0]).max() < 1e-9  # rad; measured 9e-13
    assert abs(ref.y[0][-1]) < 0.5 * th0  # decayed: the check is not on an undamped swing
