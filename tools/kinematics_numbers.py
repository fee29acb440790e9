"""Print every number of ``docs/kinematics.md`` that is computed, as the page writes it.

Each line is ``what: value`` with the value formatted as the page prints it;
``tests/test_docs_numbers.py`` runs this and checks that the page shows each value. The
workspace distances are computed here from the crane's lengths (the planar two-link annulus
about joint 2), independently of ``ik_all``, whose branches must agree with them.

Run: ``PYTHONPATH=src python tools/kinematics_numbers.py``.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from antiswing.models.cranes import get_crane, preset_table
from antiswing.models.inverse_kinematics import ik, ik_all, ik_path, singular_threshold
from antiswing.models.kinematics import jacobian, tcp_position

Arr = NDArray[np.float64]
PAPER = get_crane("paper")
L0, L1, L2, L3, L4 = preset_table("paper")["lengths"]
Q_A = np.radians([-50.0, 60.0, -60.0])
DIRECTION = np.array([-1.0, 2.0, 0.0]) / math.sqrt(5.0)  # the corrected move, 3 m
PRINTED = np.array([1.0, 2.0, 0.0]) / math.sqrt(5.0)  # the move as printed
S = np.linspace(0.0, 1.0, 200_001)  # fraction of the way along a line


def _v(x: Arr, fmt: str) -> str:
    return "(" + ", ".join(format(float(v), fmt) for v in x) + ")"


def outside(r: Arr, reach: float) -> Arr:
    """Distance (m) of TCP targets ``r`` (N, 3) outside the workspace of one reach branch.

    In the arm plane joint 2 sits ``l0`` out from the slew axis at height ``l1``; a target at
    horizontal distance ``h`` lies at ``reach * h`` on the arm's side, and a branch reaches it
    when its distance ``rho`` from joint 2 is within ``[|La - Lb|, La + Lb]``.
    """
    la, lb = L2, math.hypot(L3, L4)
    h = np.hypot(r[:, 0], r[:, 1])
    rho = np.hypot(reach * h - L0, r[:, 2] - L1)
    return np.asarray(np.maximum(rho - (la + lb), abs(la - lb) - rho))


def _span(s: Arr, out: Arr) -> tuple[str, str]:
    """Where along the line (fraction ``s``) targets are outside, and by how much at most."""
    bad = out > 0
    k = int(np.argmax(out))
    return f"from s = {s[bad][0]:.4f} to s = {s[bad][-1]:.4f}", f"by up to {out[k]:.4f} m"


def numbers() -> list[tuple[str, str]]:
    """The page's computed numbers: (what, value as printed), in the page's order."""
    rows: list[tuple[str, str]] = []
    r_a = tcp_position(PAPER, Q_A)
    rows.append(
        ("q1 at r_A", f"atan2({r_a[1]:.3f}, {-r_a[0]:.3f}) = {math.degrees(Q_A[0]):.0f} deg")
    )
    lb = math.hypot(L3, L4)
    rows.append(("effective jib", f"Lb = sqrt(l4^2 + l3^2) = {lb:.4f} m"))
    delta = math.degrees(math.atan2(L3, L4))
    rows.append(("its angle", f"delta = atan2(l3, l4) = {delta:.3f} deg"))
    rows.append(("boom", f"La = |P3 - P2| = l2 = {L2:g} m"))

    r_b = r_a + 3.0 * DIRECTION
    branches = np.degrees(ik_all(PAPER, r_b).q[:, 0])
    rows.append(("branches at r_B", ", ".join(_v(q, ".3f") for q in branches)))
    rows.append(("annulus", f"{abs(L2 - lb):.4f} m <= rho <= {L2 + lb:.4f} m"))

    line = r_a + 3.0 * S[:, None] * DIRECTION
    det = np.abs(np.linalg.det(jacobian(PAPER, _joint_path(line, Q_A))))
    thr = singular_threshold(PAPER)
    rows.append(("threshold", f"{thr:.4f} m^3 for the paper's crane, L = {L2 + lb:.4f} m"))
    rows.append(("|det J| along the move", f"[{det.min():.3f}, {det.max():.3f}] m^3"))
    rows.append(("margin", f"{det.min() / thr:.0f} times the threshold"))

    rows.append(("r_A", _v(r_a, ".5f") + " m"))
    q_b = ik(PAPER, r_b, q_near=Q_A)
    rows.append(("r_B", _v(r_b, ".5f").replace("1.66000", "1.66") + " m"))
    rows.append(("q_B", _v(np.degrees(q_b), ".3f") + " deg"))
    r_a_rounded = np.round(r_a, 3)
    q_b_rounded = ik(PAPER, r_a_rounded + 3.0 * DIRECTION, q_near=Q_A)
    rows.append(("q_B from the rounded r_A", _v(np.degrees(q_b_rounded), ".3f") + " deg"))
    r_p = r_a + 3.0 * PRINTED
    rows.append(("printed r_B", _v(r_p, ".5f").replace("1.66000", "1.66") + " m"))
    q_p = ik(PAPER, r_p, q_near=Q_A, within_limits=False)
    rows.append(("q at the printed r_B", _v(np.degrees(q_p), ".3f") + " deg"))
    paper_q_b = np.array([31.3, -8.62, -5.64])
    rows.append(("to the paper's q_B", f"{np.max(np.abs(np.degrees(q_b) - paper_q_b)):.3f} deg"))

    d, p = 3.0 * PRINTED[:2], r_a[:2]
    s_star = -(p @ d) / (d @ d)
    h_min = float(np.linalg.norm(p + s_star * d))
    rows.append(("printed line", f"{h_min:.4f} m from the slew axis, at s = {s_star:.4f}"))
    rows.append(("along it", f"({3.0 * s_star:.2f} m along it)"))
    rows.append(("from joint 2", f"{math.hypot(h_min - L0, r_a[2] - L1):.2f} m from joint 2"))
    rows.append(("fold", f"|l2 - Lb| = {abs(L2 - lb):.4f} m"))
    printed_line = r_a + 3.0 * S[:, None] * PRINTED
    where, by = _span(S, outside(printed_line, +1.0))
    k = int(np.argmax(outside(printed_line, +1.0)))
    rows += [("reach+ outside", where), ("by", f"{by} (at s = {S[k]:.4f})")]
    both = np.minimum(outside(printed_line, +1.0), outside(printed_line, -1.0))
    where, by = _span(S, both)
    rows += [("both branches outside", where), ("by", by)]

    h = np.hypot(line[:, 0], line[:, 1])
    k = int(np.argmin(h))
    rows.append(("corrected line", f"{h[k]:.4f} m from the slew axis (at s = {S[k]:.4f})"))
    rows.append(("inside", f"{-outside(line, +1.0).max():.4f} m inside"))
    q = np.degrees(_joint_path(line, Q_A))
    rows.append(("q1 moves", f"q1 moves {q[-1, 0] - q[0, 0]:+.2f} deg"))
    travel = np.abs(np.diff(q, axis=0)).sum(axis=0)
    rows.append(("travel", f"{travel[0]:.2f}, {travel[1]:.2f} and {travel[2]:.2f} deg"))
    rows.append(("q2 peak", f"q2 peaking at {q[:, 1].max():.2f} deg"))
    return rows


def _joint_path(line: Arr, q0: Arr) -> Arr:
    return np.asarray(ik_path(PAPER, line, q0))


def main() -> None:
    for what, value in numbers():
        print(f"{what}: {value}")


if __name__ == "__main__":
    main()
