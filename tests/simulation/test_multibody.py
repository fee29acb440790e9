"""MuJoCo multibody model: generated MJCF, pendulum physics, computed-torque tracking."""

from __future__ import annotations

import os
import subprocess
import sys
import xml.etree.ElementTree as ET
from collections.abc import Callable
from pathlib import Path

import mujoco
import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.special import ellipk

from antiswing.errors import SimulationDivergedError
from antiswing.models.cranes import offshore_crane, paper_crane
from antiswing.models.kinematics import Crane, JointTrajectory, fk, joint_trajectory, tcp_position
from antiswing.simulation import multibody as mb

G = mb.GRAVITY


def four_joint_crane() -> Crane:
    """A crane that is not the paper's: slew, boom, jib and a wrist about the jib's axis."""
    w = [[0, 0, 1], [0, 1, 0], [0, 1, 0], [1, 0, 0]]
    p = [[0.0, 0.0, 0.0], [0.2, 0.0, 1.0], [0.2, 0.0, 2.5], [2.2, 0.1, 2.5]]
    M = np.eye(4)
    M[:3, :3] = [[0, -1, 0], [1, 0, 0], [0, 0, 1]]  # tool frame turned 90 deg about z
    M[:3, 3] = [3.0, 0.1, 2.3]
    return Crane.from_axes(
        "four",
        w,
        p,
        M,
        q_min=[-np.pi] * 4,
        q_max=[np.pi] * 4,
        qd_max=[1.0] * 4,
        qdd_max=[5.0] * 4,
        joint_names=("slew", "boom", "jib", "wrist"),
    )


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


# ----------------------------------------------------------------------------------------------
# Tracking the paper's move
# ----------------------------------------------------------------------------------------------


def _paper_move(
    duration: float = 3.0, rate: float = 1000.0
) -> tuple[Crane, JointTrajectory, np.ndarray, float]:
    crane = paper_crane()
    qA = np.radians([-50.0, 60.0, -60.0])
    rA = tcp_position(crane, qA)
    u = np.array([-3.0, 6.0, 0.0]) / np.sqrt(5) / 3.0  # unit direction of the 3 m line
    t = np.linspace(0.0, duration, round(duration * rate) + 1)
    tau = t / duration
    s = 3.0 * (10 * tau**3 - 15 * tau**4 + 6 * tau**5)
    sd = 3.0 * (30 * tau**2 - 60 * tau**3 + 30 * tau**4) / duration
    sdd = 3.0 * (60 * tau - 180 * tau**2 + 120 * tau**3) / duration**2
    jt = joint_trajectory(crane, t, rA + np.outer(s, u), np.outer(sd, u), np.outer(sdd, u), qA)
    return crane, jt, u, duration


def test_paper_move_tracks_tcp_and_swings_like_planar_pendulum() -> None:
    crane, jt, u, T = _paper_move()
    l, settle = 1.0, 2.0
    res = mb.simulate(
        crane, jt.t, jt.q, jt.qd, jt.qdd, cable_length=l, line_direction=u, settle_time=settle
    )
    assert res.success, res.message
    assert res.t[0] == 0.0
    assert res.t[-1] == pytest.approx(T + settle)
    assert res.tcp_max_error_m < 1e-3  # measured 3.1e-6 m
    # tighter: neglecting the payload's coupling in the computed torque gives 7e-5 m
    assert res.tcp_max_error_m < 2e-5
    # the reference TCP is the planned straight line, and the crane ends at its end
    off_line = np.cross(res.r_tcp_ref - jt.r[0], u)
    assert np.abs(off_line).max() < 1e-9
    assert np.abs(res.r_tcp_ref[-1] - jt.r[-1]).max() < 1e-9

    def sdd(t: float) -> float:
        tau = min(t / T, 1.0)
        return 3.0 * (60 * tau - 180 * tau**2 + 120 * tau**3) / T**2

    def rhs(t: float, y: np.ndarray) -> list[float]:
        return [y[1], -(sdd(t) * np.cos(y[0]) + G * np.sin(y[0])) / l]

    ref = solve_ivp(
        rhs, (0, res.t[-1]), [0.0, 0.0], t_eval=res.t, rtol=1e-10, atol=1e-12, max_step=1e-2
    )
    err = np.degrees(np.abs(res.theta_in_plane - ref.y[0]).max())
    assert err < 0.2, err
    assert res.out_of_plane_max_deg < 0.05
    assert res.in_plane_max_deg > 10.0  # a real swing was compared (measured ~28.6 deg)
    assert res.residual_swing_deg > 5.0  # the plain quintic leaves the payload swinging


def test_four_joint_crane_follows_joint_space_references() -> None:
    crane = four_joint_crane()
    T = 1.0
    t = np.linspace(0.0, T, 201)  # 200 Hz references, interpolated to the 1 ms timestep
    A = np.array([0.6, -0.3, 0.4, 0.5])
    q0 = np.array([0.2, 0.3, -0.2, 0.0])
    c, s = np.cos(np.pi * t / T), np.sin(np.pi * t / T)
    q = q0 + np.outer((1 - c) / 2, A)
    qd = np.outer(np.pi / T * s / 2, A)
    qdd = np.outer((np.pi / T) ** 2 * c / 2, A)
    res = mb.simulate(
        crane,
        t,
        q,
        qd,
        qdd,
        cable_length=0.7,
        payload_mass=5.0,
        damping_ratio=0.05,
        line_direction=[1, 0, 0],
        settle_time=0.5,
    )
    assert res.success, res.message
    assert res.tcp_max_error_m < 1e-3
    assert np.allclose(res.q[-1], q[-1], atol=1e-5)
    assert res.in_plane_max_deg > 1.0


def test_initial_swing_angle_and_convention() -> None:
    crane, jt, u, _ = _paper_move()
    q = np.tile(jt.q[0], (2, 1))
    res = mb.simulate(
        crane,
        [0.0, 0.1],
        q,
        np.zeros_like(q),
        np.zeros_like(q),
        cable_length=1.0,
        line_direction=u,
        settle_time=0.0,
        theta0=np.radians(10.0),
    )
    assert np.degrees(res.theta_in_plane[0]) == pytest.approx(10.0, abs=1e-9)
    d = res.r_payload[0] - res.r_tcp[0]
    assert d @ u > 0
    assert abs(d[2] + np.cos(np.radians(10.0))) < 1e-12
    assert res.out_of_plane_max_deg < 1e-5  # measured 1e-7 deg (tracking jitter)
    assert res.theta_in_plane[-1] < res.theta_in_plane[0]  # falling back towards vertical


def test_swing_angles_conventions() -> None:
    u = np.array([0.6, 0.8, 0.0])
    n = np.cross([0, 0, 1], u)
    th = np.radians(25.0)
    d = 2.0 * (np.sin(th) * u - np.cos(th) * np.array([0, 0, 1]))
    a_in, a_out, total = mb.swing_angles(d, u)
    assert a_in == pytest.approx(th)
    assert a_out == pytest.approx(0.0)
    assert total == pytest.approx(th)
    a_in, a_out, total = mb.swing_angles(np.array([0, 0, -1.0]) + np.tan(0.1) * n, u)
    assert a_in == pytest.approx(0.0)
    assert a_out == pytest.approx(0.1)
    assert total == pytest.approx(0.1)


# ----------------------------------------------------------------------------------------------
# Errors
# ----------------------------------------------------------------------------------------------


def test_huge_timestep_diverges() -> None:
    crane, jt, u, _ = _paper_move()
    with pytest.raises(SimulationDivergedError, match="diverged"):
        mb.simulate(
            crane,
            jt.t,
            jt.q,
            jt.qd,
            jt.qdd,
            cable_length=1.0,
            line_direction=u,
            settle_time=0.0,
            timestep=0.2,
        )


@pytest.mark.parametrize(
    ("qdd_value", "why"),
    [
        (1e9, "joint speed exceeds"),  # caught by the speed check
        (1e13, "MuJoCo reported a bad qacc"),  # |qacc| > 1e10: MuJoCo warns and resets
    ],
)
def test_absurd_references_diverge(
    qdd_value: float, why: str, monkeypatch: pytest.MonkeyPatch, tmp_path: Path
) -> None:
    monkeypatch.chdir(tmp_path)  # MuJoCo logs its warnings to ./MUJOCO_LOG.TXT
    crane, jt, u, _ = _paper_move(duration=0.5)
    qdd = np.full_like(jt.qdd, qdd_value)
    with pytest.raises(SimulationDivergedError, match=why):
        mb.simulate(
            crane, jt.t, jt.q, jt.qd, qdd, cable_length=1.0, line_direction=u, settle_time=0.0
        )


def test_non_finite_references_are_refused() -> None:
    crane, jt, u, _ = _paper_move()
    q = jt.q.copy()
    q[10, 1] = np.nan
    with pytest.raises(ValueError, match="finite"):
        mb.simulate(
            crane, jt.t, q, jt.qd, jt.qdd, cable_length=1.0, line_direction=u, settle_time=0.0
        )
    with pytest.raises(ValueError, match="horizontal"):
        mb.simulate(
            crane,
            jt.t,
            jt.q,
            jt.qd,
            jt.qdd,
            cable_length=1.0,
            line_direction=[0, 0, 1],
            settle_time=0.0,
        )
    with pytest.raises(ValueError, match="cable_length"):
        mb.build_mjcf(crane, cable_length=-1.0)


def test_render_video_without_imageio_says_what_is_missing(
    monkeypatch: pytest.MonkeyPatch, tmp_path: Path
) -> None:
    crane, jt, u, _ = _paper_move(duration=0.2)
    res = mb.simulate(
        crane, jt.t, jt.q, jt.qd, jt.qdd, cable_length=1.0, line_direction=u, settle_time=0.0
    )
    monkeypatch.setitem(sys.modules, "imageio", None)
    monkeypatch.setitem(sys.modules, "imageio.v2", None)
    with pytest.raises(mb.RenderingUnavailableError, match="imageio"):
        mb.render_video(crane, res, tmp_path / "move.mp4")


_RENDER_SCRIPT = """
import os
import subprocess
import sys
import numpy as np
from antiswing.simulation import multibody as mb
from antiswing.models.cranes import paper_crane
crane = paper_crane()
q = np.tile(np.radians([-50.0, 60.0, -60.0]), (2, 1))
res = mb.simulate(crane, [0.0, 0.1], q, 0 * q, 0 * q, cable_length=1.0,
                  line_direction=[1, 0, 0], settle_time=0.0, theta0=0.3)
try:
    frames = np.stack(list(mb.render_frames(crane, res, fps=10, width=160, height=120)))
except mb.RenderingUnavailableError as exc:
    print(exc)
    sys.exit(3)
assert frames.shape == (2, 120, 160, 3), frames.shape
assert frames.dtype == np.uint8
assert frames.std() > 10.0  # not a blank image
if len(sys.argv) > 1:  # also an mp4 of two results, one after the other
    import imageio.v2 as imageio
    out = mb.render_video(crane, [res, res], sys.argv[1], fps=10, width=160, height=120)
    n = imageio.get_reader(str(out)).count_frames()
    assert n == 4, n
    assert not list(out.parent.glob(".*part*")), "no temporary file left"
"""


def test_render_frames_and_video_offscreen(tmp_path: Path) -> None:
    """Offscreen frames and an mp4 with MUJOCO_GL=egl, in a subprocess (the backend is fixed at
    import); skipped, saying why, where no EGL exists."""
    env = {**os.environ, "MUJOCO_GL": "egl"}
    env["PYTHONPATH"] = os.pathsep.join(
        [str(Path(mb.__file__).parents[2]), env.get("PYTHONPATH", "")]
    )
    proc = subprocess.run(
        [sys.executable, "-c", _RENDER_SCRIPT, str(tmp_path / "move.mp4")],
        env=env,
        capture_output=True,
        text=True,
        timeout=60,
        check=False,
    )
    if proc.returncode == 3:
        pytest.skip(f"no EGL here: {proc.stdout.strip()}")
    assert proc.returncode == 0, proc.stderr
