"""Cranes and moves shared by the MuJoCo tests (imported as a plain module next to them)."""

from __future__ import annotations

import numpy as np

from antiswing.models.cranes import paper_crane
from antiswing.models.joint_trajectory import JointTrajectory, joint_trajectory
from antiswing.models.kinematics import Crane, tcp_position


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


def paper_move(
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
