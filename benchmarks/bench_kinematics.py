"""Benchmark: IK + Eqs. (26)-(27) for the paper's move, against a plain per-sample reference.

Times ``antiswing.models.kinematics.joint_trajectory`` (IK along the path, J q' = v, J q'' = a -
J'q')
for N = 10,000 samples of the paper's move (a rest-to-rest quintic along the corrected straight
line A -> A + (-3, 6, 0)/sqrt(5) m in 3 s), median over 50 repeats; goal: under 5 ms. In the same
process it times a straightforward reference on the same samples: a Python loop over samples with
a closed-form scalar IK, modern_robotics-style FK and space Jacobian (Rodrigues per joint,
adjoints), ``np.linalg.solve`` per sample and J'q' from d/dt S_i' = ad_{V_{i-1}} S_i' (no
numerical differences). It checks that the two agree and prints one line per measurement.

Run:  PYTHONPATH=src python benchmarks/bench_kinematics.py [--samples N] [--repeats R]

Timings are wall-clock medians and vary with the machine and its load. For steadier numbers pin
the process to one core (e.g. ``taskset -c 0 python benchmarks/bench_kinematics.py``); this is
not needed for the goal check, and the script does not pin itself.
"""

from __future__ import annotations

import argparse
import math

import numpy as np
from numpy.typing import NDArray
from timing import median_ms

from antiswing import joint_trajectory, paper_crane, tcp_position
from antiswing.models.kinematics import Crane
from antiswing.planning.profiles import Quintic

Arr = NDArray[np.float64]

GOAL_MS = 5.0
L0, L1, L2, L3, L4 = 0.35, 0.83, 1.16, 0.25, 2.27  # the paper's lengths, m
Q_A = np.radians([-50.0, 60.0, -60.0])
MOVE = np.array([-3.0, 6.0, 0.0]) / math.sqrt(5.0)  # the corrected move (see docs/kinematics.md)


def quintic_line(r0: Arr, d: Arr, duration: float, n: int) -> tuple[Arr, Arr, Arr, Arr]:
    """t, r, v, a of the rest-to-rest quintic r0 -> r0 + d in ``duration`` s, n samples."""
    prof = Quintic(1.0, duration).evaluate(np.linspace(0.0, duration, n))
    return prof.t, r0 + prof.s[:, None] * d, prof.sd[:, None] * d, prof.sdd[:, None] * d


# ----------------------------------------------------------------------------------------------
# the plain reference: one sample at a time, modern_robotics style
# ----------------------------------------------------------------------------------------------


def vec_to_so3(w: Arr) -> Arr:
    return np.array([[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]])


def matrix_exp6(S: Arr, theta: float) -> Arr:
    """exp([S] theta) of a revolute screw (|w| = 1), Rodrigues, as MatrixExp6."""
    W = vec_to_so3(S[:3])
    W2 = W @ W
    s, c = math.sin(theta), math.cos(theta)
    T = np.eye(4)
    T[:3, :3] = np.eye(3) + s * W + (1.0 - c) * W2
    T[:3, 3] = (theta * np.eye(3) + (1.0 - c) * W + (theta - s) * W2) @ S[3:]
    return T


def adjoint(T: Arr) -> Arr:
    R, p = T[:3, :3], T[:3, 3]
    Ad = np.zeros((6, 6))
    Ad[:3, :3] = R
    Ad[3:, 3:] = R
    Ad[3:, :3] = vec_to_so3(p) @ R
    return Ad


def ad(V: Arr) -> Arr:
    out = np.zeros((6, 6))
    W = vec_to_so3(V[:3])
    out[:3, :3] = W
    out[3:, 3:] = W
    out[3:, :3] = vec_to_so3(V[3:])
    return out


def ik_reference(r: Arr, q1_prev: float) -> Arr:
    """Closed-form IK of the paper's crane, the branch of q_A (docs/kinematics.md)."""
    x, y, z = r
    h = math.hypot(x, y)
    q1 = math.atan2(y, -x)
    q1 = q1_prev + (q1 - q1_prev + math.pi) % (2 * math.pi) - math.pi
    u, w = -h + L0, z - L1  # the TCP from joint 2 in the arm plane (x outward negative)
    lb, delta = math.hypot(L3, L4), math.atan2(L3, L4)
    beta = math.asin((u * u + w * w - L2 * L2 - lb * lb) / (2 * L2 * lb))  # q3 + delta
    A, B = L2 + lb * math.sin(beta), lb * math.cos(beta)
    q2 = math.atan2(A * u + B * w, A * w - B * u)
    return np.array([q1, q2, beta - delta])


def reference_joint_trajectory(
    crane: Crane, r: Arr, v: Arr, a: Arr, q_start: Arr
) -> tuple[Arr, Arr, Arr]:
    S = np.array(crane.Slist)
    M = np.array(crane.M)
    n = S.shape[1]
    N = r.shape[0]
    q_out, qd_out, qdd_out = np.empty((N, n)), np.empty((N, n)), np.empty((N, n))
    q1_prev = float(q_start[0])
    for k in range(N):
        q = ik_reference(r[k], q1_prev)
        q1_prev = q[0]
        T = np.eye(4)
        Js = np.empty((6, n))
        for i in range(n):
            Js[:, i] = adjoint(T) @ S[:, i]
            T = T @ matrix_exp6(S[:, i], q[i])
        p = (T @ M)[:3, 3]
        Jv = Js[3:] + np.cross(Js[:3].T, p).T  # TCP velocity v_s + w_s x r
        qd = np.linalg.solve(Jv, v[k])
        V = np.zeros(6)
        Jsdot_qd = np.zeros(6)
        for i in range(n):
            Jsdot_qd += (ad(V) @ Js[:, i]) * qd[i]
            V += Js[:, i] * qd[i]
        rdot = V[3:] + np.cross(V[:3], p)
        c = Jsdot_qd[3:] + np.cross(Jsdot_qd[:3], p) + np.cross(V[:3], rdot)
        qdd = np.linalg.solve(Jv, a[k] - c)
        q_out[k], qd_out[k], qdd_out[k] = q, qd, qdd
    return q_out, qd_out, qdd_out


# ----------------------------------------------------------------------------------------------


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--samples", type=int, default=10_000)
    parser.add_argument("--repeats", type=int, default=50, help="repeats of the vectorised code")
    parser.add_argument("--ref-repeats", type=int, default=5, help="repeats of the reference")
    args = parser.parse_args()

    crane = paper_crane()
    r_a = tcp_position(crane, Q_A)
    t, r, v, a = quintic_line(r_a, MOVE, 3.0, args.samples)
    n = args.samples
    print(
        f"# paper crane, A -> A + (-3, 6, 0)/sqrt(5) m, quintic in 3 s, {n} samples; "
        f"numpy {np.__version__}"
    )

    jt = joint_trajectory(crane, t, r, v, a, Q_A)
    q_ref, qd_ref, qdd_ref = reference_joint_trajectory(crane, r, v, a, Q_A)
    dq = float(np.abs(jt.q - q_ref).max())
    dqd = float(np.abs(jt.qd - qd_ref).max())
    dqdd = float(np.abs(jt.qdd - qdd_ref).max())
    print(
        f"agreement vectorised vs reference: max |dq| = {dq:.1e} rad, max |dqd| = {dqd:.1e} "
        f"rad/s, max |dqdd| = {dqdd:.1e} rad/s^2"
    )
    if max(dq, dqd, dqdd) > 1e-9:
        raise SystemExit("vectorised and reference results disagree")

    fast = median_ms(lambda: joint_trajectory(crane, t, r, v, a, Q_A), args.repeats, warm_up=True)
    verdict = "met" if fast < GOAL_MS else "MISSED"
    print(
        f"joint_trajectory (vectorised IK + Eqs. 26-27), {n} samples: median {fast:.2f} ms "
        f"over {args.repeats} repeats (goal < {GOAL_MS:g} ms: {verdict})"
    )
    slow = median_ms(
        lambda: reference_joint_trajectory(crane, r, v, a, Q_A), args.ref_repeats, warm_up=True
    )
    print(
        f"reference per-sample loop (mr-style FK/Jacobian, np.linalg.solve), {n} samples: "
        f"median {slow:.1f} ms over {args.ref_repeats} repeats"
    )
    print(f"speed ratio reference / vectorised: {slow / fast:.1f}x")


if __name__ == "__main__":
    main()
