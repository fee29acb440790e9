"""Regenerate ``docs/reproduction.md``: every number of the paper's Section IV beside ours.

Run ``python -m antiswing.campaigns.reproduction [--out docs/reproduction.md]`` (``make docs``).
Nothing
in the page is typed by hand: each number comes from the library, computed here.
"""

from __future__ import annotations

import argparse
import math
import sys
from collections.abc import Sequence
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np

from antiswing.checks.robustness import robustness
from antiswing.errors import AntiswingError, UnreachableError
from antiswing.models.cranes import paper_crane
from antiswing.models.inverse_kinematics import ik, ik_all, ik_path
from antiswing.models.kinematics import tcp_position
from antiswing.models.payload import Pendulum
from antiswing.outputs.export import atomic_write
from antiswing.planning.minimax import RobustParams
from antiswing.planning.planner import (
    METHODS,
    LineProblem,
    plan,
    plan_line,
    shortest_feasible_duration,
)
from antiswing.planning.scenario import load_scenario

__all__ = ["build_reproduction", "main"]

PAPER_R_A = (-1.038, -1.237, 1.66)
PAPER_Q_B_DEG = (31.3, -8.62, -5.64)
Q_A_DEG = (-50.0, 60.0, -60.0)


def _fmt(v: Sequence[float] | np.ndarray[Any, Any], nd: int = 3) -> str:
    return "(" + ", ".join(f"{x:.{nd}f}" for x in v) + ")"


def _line_reach(direction: Sequence[float]) -> tuple[float, float, float, float]:
    """The line r_A + s u, 0 <= s <= 3 m: its closest approach to the slew axis (m); how far
    outside the workspace it gets on the IK branch of q_A (m, 0 if never); where (s, m); and
    how far outside the workspace of every branch together it gets (m, 0 if never)."""
    crane = paper_crane()
    q_a = np.radians(Q_A_DEG)
    r_a = tcp_position(crane, q_a)
    u = np.asarray(direction, dtype=float)
    u = u / np.linalg.norm(u)
    s = np.linspace(0.0, 3.0, 3001)
    pts = r_a + s[:, None] * u
    rho = np.hypot(pts[:, 0], pts[:, 1])
    branch, where = 0.0, 0.0
    for k in range(1, s.size):
        try:
            ik_path(crane, pts[: k + 1], q_a)
        except UnreachableError as e:
            if e.distance_outside > branch:
                branch, where = e.distance_outside, float(s[k])
    anywhere = 0.0
    for k in range(s.size):
        try:
            ik_all(crane, pts[k])
        except UnreachableError as e:
            anywhere = max(anywhere, e.distance_outside)
    return float(rho.min()), branch, where, anywhere


def _q_close(q_deg: Sequence[float]) -> bool:
    """Within 0.06 deg per joint of the paper's q_B (its printed rounding plus r_A's)."""
    return bool(np.abs(np.asarray(q_deg) - np.array(PAPER_Q_B_DEG)).max() < 0.06)


def build_reproduction(scenario_path: str = "examples/paper.toml") -> str:
    """The Markdown page comparing the paper's Section IV with this project's numbers."""
    crane = paper_crane()
    q_a = np.radians(Q_A_DEG)
    r_a = tcp_position(crane, q_a)
    du = np.array([-3.0, 6.0, 0.0]) / math.sqrt(5)
    q_b = np.degrees(ik(crane, r_a + du, q_a))
    q_b_err = np.abs(q_b - np.array(PAPER_Q_B_DEG))
    rho_p, out_p, where_p, any_p = _line_reach((3.0, 6.0, 0.0))
    rho_c, out_c, _, _ = _line_reach((-3.0, 6.0, 0.0))
    try:
        q_b_printed = _fmt(
            # the branch nearest q_A, whatever the joint ranges (its boom is out of range)
            np.degrees(
                ik(crane, r_a + np.array([3.0, 6.0, 0.0]) / math.sqrt(5), q_a, within_limits=False)
            ),
            2,
        )
    except AntiswingError as e:
        q_b_printed = f"unreachable ({e})"

    sc = load_scenario(scenario_path)
    plans, failed = {}, {}
    for m in METHODS:
        try:
            plans[m] = plan(sc, m)
        except AntiswingError as why:
            failed[m] = str(why)
    pq, pp = plans["quintic"].metrics, plans["paper"].metrics
    hist = plans["paper"].line.learning
    assert hist is not None
    l0 = sc.cable_length

    # the +-45 deg claim: residual swing of the plain quintic over cable lengths
    lengths = np.round(np.concatenate([np.arange(0.1, 1.0, 0.1), np.arange(1.0, 10.01, 0.25)]), 3)
    resid = []
    for cl in lengths:
        lp = plan_line(LineProblem(Pendulum(float(cl)), sc.distance, sc.duration), "quintic")
        resid.append(math.degrees(lp.residual_swing))
    resid_a = np.array(resid)
    i_max = int(np.argmax(resid_a))
    slope = (hist.errors_m[-1] / hist.errors_m[-2]) if hist.errors_m.size > 1 else math.nan

    def yes(ok: bool) -> str:
        return "agrees" if ok else "**disagrees**"

    rows = [
        (
            "r_A = FK(q_A), q_A = (-50, 60, -60) deg",
            _fmt(PAPER_R_A) + " m",
            _fmt(r_a, 5) + " m",
            yes(bool(np.abs(r_a - np.array(PAPER_R_A)).max() < 1e-3)),
        ),
        (
            "q_B = IK(r_A + (dx, 6/sqrt 5, 0))",
            _fmt(PAPER_Q_B_DEG, 2) + " deg with dx = +3/sqrt 5",
            f"{_fmt(q_b, 3)} deg with dx = -3/sqrt 5 (max diff {q_b_err.max():.3f} deg); "
            f"with dx = +3/sqrt 5: {q_b_printed}",
            ("agrees only with dx = -3/sqrt 5" if q_b_err.max() < 0.06 else "**disagrees**"),
        ),
        (
            "plain quintic: +-45 deg swing lasting forever",
            "+-45 deg (cable length not given)",
            f"{pq.residual_swing_deg:.2f} deg residual at l = {l0:g} m; the largest residual over "
            f"l = 0.1-10 m is {resid_a[i_max]:.2f} deg at l = {lengths[i_max]:g} m",
            yes(bool(resid_a.max() >= 44.0)),
        ),
        (
            "antiswing: residual swing effectively eliminated",
            "eliminated",
            f"{pp.residual_swing_deg:.2g} deg after the motion (max {pp.max_swing_deg:.2f} deg "
            "during it)",
            yes(pp.residual_swing_deg < 0.1),
        ),
        (
            "final position at t = 3.0 s",
            "s(3.0) = p_d = 3 m, at rest",
            f"s(T_f) = {sc.distance - pp.final_position_error_m:.4f} m "
            f"(error {pp.final_position_error_m:.4f} m), "
            f"moving at {pp.tcp_speed_at_tf_m_s:.3f} m/s; "
            f"the antiswing term keeps acting until {pp.motion_end_s:.2f} s and leaves the TCP "
            f"drifting at {float(plans['paper'].line.sd[-1]) * 1e3:.2f} mm/s",
            yes(pp.final_position_error_m < 1e-3 and pp.tcp_speed_at_tf_m_s < 1e-3),
        ),
        (
            "learning error e(k), k = 1..11, eta = 3.5",
            "decreases to about 0 (Fig. 8)",
            "e = " + ", ".join(f"{e:.3f}" for e in hist.errors_m) + f" m; ratio e(11)/e(10) = "
            f"{slope:.3f}; p_r grows from {hist.p_r_m[0]:.1f} m to {hist.p_r_m[-1]:.2f} m",
            yes(abs(hist.errors_m[-1]) < 1e-3),
        ),
        (
            "joint trajectories end at q_B (Fig. 9)",
            _fmt(PAPER_Q_B_DEG, 2) + " deg",
            "paper method ends at "
            + _fmt(pp.joints["q_end_deg"], 2)
            + " deg; exact method ends at "
            + _fmt(plans["exact"].metrics.joints["q_end_deg"], 2)
            + " deg",
            "; ".join(
                f"{m} {yes(_q_close(plans[m].metrics.joints['q_end_deg']))}"
                for m in ("exact", "paper")
            ),
        ),
    ]
    lines = [
        "# The paper's Section IV, reproduced",
        "",
        "Generated by `python -m antiswing.campaigns.reproduction --out docs/reproduction.md` "
        "(`make docs`) from `examples/paper.toml`; do not edit by hand.",
        "",
        f"Cable length: the paper gives none; the default is l = {l0:g} m "
        "(see `examples/paper.toml`).",
        "",
        "| claim | paper | antiswing | verdict |",
        "| --- | --- | --- | --- |",
    ]
    lines += [f"| {a} | {b} | {c} | {d} |" for a, b, c, d in rows]
    lines += [
        "",
        "## Notes",
        "",
        "- **The sign of the move.** The printed move is (+3, 6, 0)/sqrt(5). Its straight line "
        f"passes {rho_p:.3f} m from the slew axis; followed from q_A it leaves the workspace by "
        f"up to {out_p:.3f} m (at s = {where_p:.2f} m), and even a slew over the top to the "
        f"other IK branch leaves {any_p:.3f} m unreachable. The corrected line "
        f"(-3, 6, 0)/sqrt(5) stays {rho_c:.3f} m or more from the axis, "
        + ("never leaves the workspace" if out_c <= 0 else f"leaves it by {out_c:.3g} m")
        + " and ends at the paper's q_B.",
        "- **The +-45 deg swing.** No cable length from 0.1 m to 10 m gives a +-45 deg residual "
        f"swing for this quintic ({sc.distance:g} m in {sc.duration:g} s, peak "
        f"{pq.peak_tcp_accel_m_s2:.2f} m/s^2); the most is "
        f"{resid_a[i_max]:.2f} deg at l = {lengths[i_max]:g} m (of the lengths in the table "
        "below); "
        f"the largest swing during the motion at l = {l0:g} m is {pq.max_swing_deg:.2f} deg.",
        f"- **Why the paper's method misses the target.** With gamma = {sc.gains.gamma:g} the "
        "antiswing term "
        "cancels most of the reference's motion, so the learning must raise p_r far above p_d "
        f"(to {hist.p_r_m[-1]:.1f} m for a {sc.distance:g} m move). The error shrinks by a "
        f"factor of about {slope:.2f} per iteration at eta = {sc.learning.eta:g}, so "
        f"{sc.learning.iterations} iterations leave "
        f"{hist.errors_m[-1]:.3f} m. The TCP is still moving at T_f, reverses (s' down to "
        f"{pp.min_tcp_speed_m_s:.3f} m/s), and the antiswing term keeps acting after T_f. "
        "The identity sigma = C exp(-beta t / l) that the paper uses holds only for gamma = 1 "
        "and no reference; the Lyapunov function of Eq. (21) as printed, "
        "l th'^2 / 2 - g (1 - cos th), is not positive definite (the sign of the second term).",
        "",
        "## Every method on the paper's case",
        "",
        "| method | s(T_f) error m | speed at T_f m/s | motion end s | rest error m | "
        "max swing deg | residual swing deg | min speed m/s | peak accel m/s^2 | objective |",
        "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    for m, p in plans.items():
        x = p.metrics
        lines.append(
            f"| {m} | {x.final_position_error_m:.3g} | {x.tcp_speed_at_tf_m_s:.3g} | "
            f"{x.motion_end_s:.3f} | {x.rest_position_error_m:.3g} | {x.max_swing_deg:.2f} | "
            f"{x.residual_swing_deg:.3g} | {x.min_tcp_speed_m_s:.3g} | "
            f"{x.peak_tcp_accel_m_s2:.3f} | {'met' if x.success else 'missed'} |"
        )
    lines += [f"| {m} | not planned: {why} |" + " |" * 9 for m, why in failed.items()]
    rob = robustness(sc)
    first_order = replace(sc, robust=RobustParams(tolerance=0.0)).line_problem()
    t_robust = math.ceil(shortest_feasible_duration(first_order, method="robust") * 10 + 1e-9) / 10
    rob_long = robustness(replace(sc, duration=max(t_robust, sc.duration)))
    lines += [
        "",
        "## Robustness to the cable length",
        "",
        "Each method's planned move replayed open loop on a cable 20 % shorter to 20 % longer "
        "than planned (`antiswing robustness`); residual swing in deg.",
        "",
        f"At the paper's T_f = {sc.duration:g} s:",
        "",
        "```",
        rob.table(),
        "```",
        "",
        f"At T_f = {max(t_robust, sc.duration):g} s, the shortest duration (to 0.1 s) at which "
        "the first-order `robust` design (`planner.robust.tolerance = 0`) is feasible here "
        "(`robust` below is the default minimax design over +-10 %):",
        "",
        "```",
        rob_long.table(),
        "```",
    ]
    lines += [
        "",
        "## Residual swing of the plain quintic against cable length",
        "",
        "| cable length l, m | residual swing, deg |",
        "| --- | --- |",
        *(f"| {x:g} | {r:.2f} |" for x, r in zip(lengths, resid_a, strict=True)),
        "",
    ]
    return "\n".join(lines)


def main(argv: Sequence[str] | None = None) -> int:
    """Write the reproduction page."""
    ap = argparse.ArgumentParser(prog="python -m antiswing.campaigns.reproduction")
    ap.add_argument("--scenario", default="examples/paper.toml")
    ap.add_argument("--out", default="docs/reproduction.md")
    args = ap.parse_args(argv)
    text = build_reproduction(args.scenario)
    atomic_write(Path(args.out), text.encode())
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
