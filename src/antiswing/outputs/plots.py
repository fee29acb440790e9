"""Figures of plans (the paper's Figs. 7-9) and of the robustness study, with matplotlib.

matplotlib is imported inside each function, so importing antiswing stays light. Degrees appear
here, at the edge, for the reader.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Literal

import numpy as np

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

    from antiswing.planning.planner import Plan

__all__ = ["plot_joints", "plot_learning", "plot_motion", "plot_plan", "plot_robustness"]


#: Margins of every figure, inches: fixed, where matplotlib's constrained layout would solve
#: for them at each draw (about half the time of drawing these figures; ``plan`` draws three).
_MARGIN_IN = {"left": 0.85, "right": 0.2, "top": 0.4, "bottom": 0.5, "gap": 0.45}


def _figure(rows: int, height: float = 2.6) -> tuple[Figure, list[Axes]]:
    from matplotlib.figure import Figure

    w, h, m = 8.0, height * rows, _MARGIN_IN
    fig = Figure(figsize=(w, h))
    fig.subplots_adjust(
        left=m["left"] / w,
        right=1 - m["right"] / w,
        top=1 - m["top"] / h,
        bottom=m["bottom"] / h,
        hspace=m["gap"] * rows / (h - m["top"] - m["bottom"] - m["gap"] * (rows - 1)),
    )
    axes = [fig.add_subplot(rows, 1, i + 1) for i in range(rows)]
    return fig, axes


def plot_motion(plans: Sequence[Plan]) -> Figure:
    """Fig. 7: TCP displacement ``s(t)`` (upper) and swing angle (lower), one line per plan."""
    fig, (ax1, ax2) = _figure(2)
    for p in plans:
        ln = p.line
        t = np.concatenate([ln.t, ln.t_hold[1:]])
        s = np.concatenate([ln.s, np.full(ln.t_hold.size - 1, ln.s[-1])])
        th = np.degrees(np.concatenate([ln.theta, ln.theta_hold[1:]]))
        style = "--" if p.method == "quintic" else "-"
        ax1.plot(t, s, style, label=p.method)
        ax2.plot(t, th, style, label=p.method)
    pd = plans[0].scenario.distance
    tf = plans[0].scenario.duration
    ax1.axhline(pd, color="0.6", lw=0.8)
    # legends at fixed places: "best" searches the lines' ~10^4 vertices at every draw
    for ax in (ax1, ax2):
        ax.axvline(tf, color="0.6", lw=0.8)
        ax.set_xlim(0, max(2.5 * tf, max(p.line.motion_end_s for p in plans) + 1))
        ax.grid(True, alpha=0.3)
    ax1.legend(loc="lower right", fontsize=8)
    ax2.legend(loc="upper right", fontsize=8)
    ax1.set_ylabel("TCP displacement s [m]")
    ax2.set_ylabel("swing angle [deg]")
    ax2.set_xlabel("time [s]")
    sc = plans[0].scenario
    ax1.set_title(f"{sc.name}: {sc.distance:g} m in {sc.duration:g} s, cable {sc.cable_length:g} m")
    return fig


def plot_learning(plan: Plan) -> Figure:
    """Fig. 8: the learning error ``e(k)`` per iteration (m)."""
    fig, (ax,) = _figure(1, 3.2)
    hist = plan.line.learning
    if hist is None:
        ax.text(0.5, 0.5, f"method {plan.method!r} does not learn", ha="center")
        return fig
    k = np.arange(1, hist.errors_m.size + 1)
    ax.plot(k, hist.errors_m, "o-")
    ax.set_xlabel("iteration k")
    ax.set_ylabel("e(k) = p_d - s(k, T_f) [m]")
    ax.grid(True, alpha=0.3)
    eta = plan.scenario.learning.eta
    ax.set_title(f"learning error, eta = {eta:g}")
    return fig


def plot_joints(plan: Plan) -> Figure:
    """Fig. 9: joint positions, speeds and accelerations (deg, deg/s, deg/s^2)."""
    fig, axes = _figure(3)
    jt = plan.joints
    for ax, arr, lab in zip(
        axes, (jt.q, jt.qd, jt.qdd), ("q [deg]", "q' [deg/s]", "q'' [deg/s^2]"), strict=True
    ):
        for i, name in enumerate(jt.joint_names):
            ax.plot(jt.t, np.degrees(arr[:, i]), label=name)
        ax.set_ylabel(lab)
        ax.grid(True, alpha=0.3)
        ax.legend(loc="upper right", fontsize=8)
    axes[-1].set_xlabel("time [s]")
    axes[0].set_title(f"joint references, method {plan.method}")
    return fig


def plot_plan(plan: Plan, kind: Literal["motion", "joints", "learning"] = "motion") -> Figure:
    """One figure of a plan by kind."""
    if kind == "motion":
        return plot_motion([plan])
    if kind == "joints":
        return plot_joints(plan)
    if kind == "learning":
        return plot_learning(plan)
    raise ValueError(f"unknown plot kind {kind!r}; expected 'motion', 'joints' or 'learning'")


def plot_robustness(
    errors_pct: Sequence[float], residual_deg: dict[str, Sequence[float]], nominal_m: float
) -> Figure:
    """Residual swing (deg) against cable-length error (%), one line per method."""
    fig, (ax,) = _figure(1, 3.6)
    for m, vals in residual_deg.items():
        ax.plot(errors_pct, vals, "o-", label=m, ms=3)
    ax.set_yscale("log")
    ax.set_xlabel("cable-length error [%] (true length vs. planned)")
    ax.set_ylabel("residual swing [deg]")
    ax.set_title(f"robustness, planned for l = {nominal_m:g} m")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    return fig
