"""The interactive plotly figures of the report; plotly is imported inside the functions.

Traces are thinned to at most :data:`MAX_POINTS` points so that the page stays small. Degrees
appear here, at the edge, for the reader.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from antiswing.checks.robustness import RobustnessResult
from antiswing.models.kinematics import crane_points
from antiswing.outputs.plots import planned_path
from antiswing.outputs.report.tables import JointUsage, esc, shorten
from antiswing.planning.planner import Plan

if TYPE_CHECKING:
    from antiswing.checks.validation import ValidationResult
    from antiswing.planning.scenario import Scenario

__all__ = [
    "ANIMATION_FRAMES",
    "ANIMATION_HOLD_PERIODS",
    "MAX_POINTS",
    "PLOT_SCRIPT_TYPE",
    "div",
    "empty",
    "fig_animation",
    "fig_joints",
    "fig_learning",
    "fig_motion",
    "fig_robustness",
    "fig_swing",
    "fig_validation",
    "thin",
]

FloatArray = NDArray[np.float64]

#: Largest number of points of one trace.
MAX_POINTS = 1000
#: The ``type`` of each figure's script: run by the page once plotly.js is unpacked.
PLOT_SCRIPT_TYPE = "text/x-antiswing-plot"
_SCRIPT_TAG = re.compile(r"<script\b[^>]*>")
#: Largest number of frames of the 3-D animation.
ANIMATION_FRAMES = 60
#: Swing periods of the hold after the motion shown in the animation.
ANIMATION_HOLD_PERIODS = 2.0

_COLORS = {
    "quintic": "#7f7f7f",
    "paper": "#d62728",
    "zv": "#1f77b4",
    "zvd": "#2ca02c",
    "exact": "#9467bd",
}
JOINT_COLORS = ("#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b")
_CONFIG = {"displaylogo": False, "responsive": True}


def _horizontal_unit(direction: FloatArray) -> FloatArray:
    h = np.array([direction[0], direction[1], 0.0])
    nh = float(np.linalg.norm(h))
    if nh < 1e-9:
        return np.array([1.0, 0.0, 0.0])
    unit: FloatArray = h / nh
    return unit


def _payload(scenario: Scenario, r_tcp: FloatArray, theta: FloatArray) -> FloatArray:
    """Payload positions, m, (N, 3): ``r + l (sin th e_h - cos th z)``."""
    e_h = _horizontal_unit(scenario.direction)
    z = np.array([0.0, 0.0, 1.0])
    l = scenario.cable_length
    return np.asarray(
        r_tcp + l * (np.sin(theta)[:, None] * e_h[None, :] - np.cos(theta)[:, None] * z[None, :])
    )


def _payload_of(
    scenario: Scenario, p: Plan, t: FloatArray, tcp: FloatArray, theta: FloatArray
) -> FloatArray:
    """Payload positions (N, 3), m, at times ``t``: the designed 3-D path where the plan has
    one (method ``payload``; after the move it hangs still at the target), else the planar
    swing below ``tcp``."""
    tr = p.trajectory
    if tr.payload is None:
        return _payload(scenario, tcp, theta)
    tt = np.minimum(t, tr.t[-1])
    return np.column_stack([np.interp(tt, tr.t, tr.payload[:, i]) for i in range(3)])


def thin(n: int, max_points: int = MAX_POINTS) -> NDArray[np.intp]:
    """Indices of at most ``max_points`` samples out of ``n``, evenly spread, first and last."""
    if n <= max_points:
        return np.arange(n, dtype=np.intp)
    return np.unique(np.linspace(0, n - 1, max_points).round().astype(np.intp))


def _go() -> Any:
    import plotly.graph_objects as go

    return go


def _layout(fig: Any, title: str, height: int) -> None:
    fig.update_layout(
        title={"text": title, "x": 0.01, "xanchor": "left"},
        height=height,
        template="plotly_white",
        margin={"l": 70, "r": 30, "t": 60, "b": 50},
        legend={"orientation": "h", "y": 1.02, "yanchor": "bottom", "x": 1.0, "xanchor": "right"},
        hovermode="x unified",
    )


def _legend_below(fig: Any, vertical: bool = False) -> None:
    """Put the legend under the time axis, where a long title cannot collide with it."""
    fig.update_layout(
        legend={
            "orientation": "v" if vertical else "h",
            "y": -0.09,
            "yanchor": "top",
            "x": 0.0,
            "xanchor": "left",
        },
        margin={"b": 150 if vertical else 110},
    )


def _axis_titles(fig: Any, *y_titles: str) -> None:
    """Title the y axis of each row of a one-column figure, and the shared time axis below."""
    for row, text in enumerate(y_titles, start=1):
        fig.update_yaxes(title_text=text, row=row, col=1)
    fig.update_xaxes(title_text="time [s]", row=len(y_titles), col=1)


def empty(title: str, note: str) -> Any:
    go = _go()
    fig = go.Figure()
    _layout(fig, title, 260)
    fig.add_annotation(text=esc(note), showarrow=False, x=0.5, y=0.5, xref="paper", yref="paper")
    fig.update_xaxes(visible=False)
    fig.update_yaxes(visible=False)
    return fig


def _line_style(method: str) -> dict[str, Any]:
    return {"color": _COLORS.get(method), "dash": "dash" if method == "quintic" else "solid"}


def fig_motion(scenario: Scenario, ok: dict[str, Plan]) -> Any:
    from plotly.subplots import make_subplots

    fig = make_subplots(
        rows=3,
        cols=1,
        shared_xaxes=True,
        vertical_spacing=0.05,
        subplot_titles=("displacement s", "speed s'", "acceleration s''"),
    )
    for m, p in ok.items():
        smp = p.samples
        idx = thin(smp["t"].size)
        for row, key in enumerate(("s", "sd", "sdd"), start=1):
            fig.add_scatter(
                x=smp["t"][idx],
                y=smp[key][idx],
                name=m,
                legendgroup=m,
                showlegend=row == 1,
                line=_line_style(m),
                row=row,
                col=1,
            )
    path = planned_path(next(iter(ok.values())))
    for row in (1, 2, 3):
        fig.add_vline(x=path.duration_s, line={"color": "#aaa", "width": 1}, row=row, col=1)
    fig.add_hline(y=path.length_m, line={"color": "#aaa", "width": 1}, row=1, col=1)
    _axis_titles(fig, "s [m]", "s' [m/s]", "s'' [m/s^2]")
    what = f"{path.subject} along the {path.kind}"
    _layout(fig, f"{what} (grey: T_f = {path.duration_s:.4g} s and its {path.length_m:.4g} m)", 760)
    return fig


def fig_swing(scenario: Scenario, ok: dict[str, Plan]) -> Any:
    go = _go()
    fig = go.Figure()
    for m, p in ok.items():
        ln = p.line
        t = np.concatenate([ln.t, ln.t_hold[1:]])
        th = np.degrees(np.concatenate([ln.theta, ln.theta_hold[1:]]))
        idx = thin(t.size)
        fig.add_scatter(x=t[idx], y=th[idx], name=m, line=_line_style(m))
    tf = planned_path(next(iter(ok.values()))).duration_s
    fig.add_vline(x=tf, line={"color": "#aaa", "width": 1})
    fig.update_xaxes(title_text="time [s]")
    fig.update_yaxes(title_text="swing angle th [deg]")
    _layout(fig, "Swing angle, during the motion and the hold after it (grey: T_f)", 420)
    return fig


def fig_joints(p: Plan, usage: Sequence[JointUsage]) -> Any:
    """Joint angle, speed and acceleration references with each joint's limits (dotted, in the
    joint's colour) and, in the legend, the share of each limit the plan uses."""
    from plotly.subplots import make_subplots

    jt = p.joints
    fig = make_subplots(
        rows=3,
        cols=1,
        shared_xaxes=True,
        vertical_spacing=0.05,
        subplot_titles=("angle q", "speed q'", "acceleration q''"),
    )
    idx = thin(jt.t.size)
    for j, (name, u) in enumerate(zip(jt.joint_names, usage, strict=True)):
        color = JOINT_COLORS[j % len(JOINT_COLORS)]
        used = (
            f"{j + 1} {name}: position {_pct_text(u.position_pct)}, speed "
            f"{_pct_text(u.speed_pct)}, acceleration {_pct_text(u.accel_pct)} of the limit"
        )
        limits = ((u.q_min_deg, u.q_max_deg), (u.qd_limit_deg_s,), (u.qdd_limit_deg_s2,))
        for row, (arr, lims) in enumerate(zip((jt.q, jt.qd, jt.qdd), limits, strict=True), 1):
            fig.add_scatter(
                x=jt.t[idx],
                y=np.degrees(arr[idx, j]),
                name=used,
                legendgroup=name,
                showlegend=row == 1,
                line={"color": color},
                row=row,
                col=1,
            )
            bounds = lims if row == 1 else (-lims[0], lims[0])
            for y in bounds:
                if np.isfinite(y):
                    dotted = {"color": color, "width": 1, "dash": "dot"}
                    fig.add_hline(y=y, line=dotted, row=row, col=1)
    _axis_titles(fig, "q [deg]", "q' [deg/s]", "q'' [deg/s^2]")
    _layout(
        fig,
        f"Joint references of <b>{esc(p.method)}</b> (Eqs. 26-27); dotted: each joint's limits",
        820,
    )
    _legend_below(fig, vertical=True)
    return fig


def _pct_text(x: float) -> str:
    return f"{x:.3g} %" if np.isfinite(x) else "(no limit)"


def fig_learning(p: Plan) -> Any:
    go = _go()
    if p.line.learning is None:
        return empty("Learning error", f"{p.method} does not learn")
    e = np.asarray(p.line.learning.errors_m, dtype=float)
    k = np.arange(1, e.size + 1)  # k = 1..K as in the paper
    fig = go.Figure()
    fig.add_scatter(x=k, y=e, name="e(k)", mode="lines+markers", line={"color": _COLORS["paper"]})
    fig.add_hline(y=0.0, line={"color": "#aaa", "width": 1})
    fig.update_xaxes(title_text="iteration k", dtick=1)
    fig.update_yaxes(title_text="e(k) = p_d - s_k(T_f) [m]")
    _layout(fig, "Learning error of <b>paper</b> (Eqs. 23-24)", 380)
    return fig


def fig_robustness(res: RobustnessResult, errors: dict[str, str]) -> Any:
    go = _go()
    fig = go.Figure()
    x = np.asarray(res.errors_pct, dtype=float)
    for m, vals in res.residual_swing_deg.items():
        fig.add_scatter(
            x=x,
            y=np.asarray(vals, dtype=float),
            name=m,
            mode="lines+markers",
            line=_line_style(m),
        )
    fig.update_xaxes(title_text="cable-length error [%] (true length vs. planned)")
    fig.update_yaxes(title_text="residual swing [deg]")
    title = f"Robustness: planned for l = {res.nominal_cable_length_m:g} m, replayed open loop"
    if errors:
        why = "; ".join(f"{m} ({shorten(e, 80)})" for m, e in errors.items())
        title += f"<br><sup>not shown: {esc(why)}</sup>"
    _layout(fig, title, 440)
    fig.update_layout(
        hovermode="closest",
        updatemenus=[
            {
                "type": "buttons",
                "direction": "right",
                "x": 0.0,
                "xanchor": "left",
                "y": -0.22,
                "yanchor": "top",
                "buttons": [
                    {"label": "linear", "method": "relayout", "args": [{"yaxis.type": "linear"}]},
                    {"label": "log", "method": "relayout", "args": [{"yaxis.type": "log"}]},
                ],
            }
        ],
        margin={"b": 100},
    )
    return fig


def _animation_states(
    scenario: Scenario, p: Plan
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """Frame times (F,), crane points (F, n+1, 3), TCP (F, 3) and payload (F, 3)."""
    jt, ln = p.joints, p.line
    t_end = float(jt.t[-1])
    hold = min(
        ANIMATION_HOLD_PERIODS * scenario.pendulum.damped_period,
        float(ln.t_hold[-1] - ln.t_hold[0]),
    )
    t = np.linspace(0.0, t_end + hold, ANIMATION_FRAMES)
    tm = np.minimum(t, t_end)
    q = np.column_stack([np.interp(tm, jt.t, jt.q[:, j]) for j in range(jt.q.shape[1])])
    th_line = np.interp(t, ln.t, ln.theta)
    th_hold = np.interp(t, ln.t_hold, ln.theta_hold)
    theta = np.where(t <= ln.t[-1], th_line, th_hold)
    pts = crane_points(scenario.crane, q)
    tcp = pts[:, -1]
    return t, pts, tcp, _payload_of(scenario, p, t, tcp, theta)


def _play_controls(names: Sequence[str], step_ms: float) -> dict[str, Any]:
    """Layout of a play / pause button and a time slider over the frames ``names``."""

    def animate(frames: list[str] | list[None] | None, ms: float, redraw: bool) -> list[Any]:
        opts = {
            "frame": {"duration": ms, "redraw": redraw},
            "transition": {"duration": 0},
            "mode": "immediate",
        }
        if frames is None:
            opts["fromcurrent"] = True
        return [frames, opts]

    buttons = [
        {"label": "\u25b6 play", "method": "animate", "args": animate(None, step_ms, True)},
        {"label": "\u275a\u275a pause", "method": "animate", "args": animate([None], 0, False)},
    ]
    steps = [{"label": nm, "method": "animate", "args": animate([nm], 0, True)} for nm in names]
    return {
        "updatemenus": [
            {
                "type": "buttons",
                "direction": "left",
                "x": 0.0,
                "y": 0.0,
                "xanchor": "left",
                "yanchor": "top",
                "pad": {"r": 10, "t": 10},
                "buttons": buttons,
            }
        ],
        "sliders": [
            {
                "active": 0,
                "x": 0.18,
                "len": 0.82,
                "y": 0.0,
                "yanchor": "top",
                "currentvalue": {"prefix": "t = ", "suffix": " s"},
                "pad": {"t": 10},
                "steps": steps,
            }
        ],
    }


def fig_animation(scenario: Scenario, p: Plan) -> Any:
    go = _go()
    t, pts, tcp, load = _animation_states(scenario, p)
    jt = p.joints
    idx = thin(jt.t.size)
    path = jt.r[idx]
    ln = p.line
    th = np.interp(jt.t[idx], ln.t, ln.theta)
    load_path = np.vstack([_payload_of(scenario, p, jt.t[idx], path, th), load[t > jt.t[-1]]])
    planned = planned_path(p)  # A and B of the path planned: the payload's for ``payload``
    rA, rB = planned.start, planned.end

    def crane_trace(k: int) -> Any:
        return go.Scatter3d(
            x=pts[k, :, 0],
            y=pts[k, :, 1],
            z=pts[k, :, 2],
            mode="lines+markers",
            name="crane",
            line={"color": "#ff7f0e", "width": 9},
            marker={"size": 4, "color": "#333"},
        )

    def cable_trace(k: int) -> Any:
        return go.Scatter3d(
            x=[tcp[k, 0], load[k, 0]],
            y=[tcp[k, 1], load[k, 1]],
            z=[tcp[k, 2], load[k, 2]],
            mode="lines",
            name="cable",
            line={"color": "#444", "width": 3},
        )

    def load_trace(k: int) -> Any:
        return go.Scatter3d(
            x=[load[k, 0]],
            y=[load[k, 1]],
            z=[load[k, 2]],
            mode="markers",
            name="payload",
            marker={"size": 9, "color": _COLORS.get(p.method, "#d62728")},
        )

    static = [
        go.Scatter3d(
            x=path[:, 0],
            y=path[:, 1],
            z=path[:, 2],
            mode="lines",
            name="TCP path",
            line={"color": "#1f77b4", "width": 3, "dash": "dash"},
        ),
        go.Scatter3d(
            x=load_path[:, 0],
            y=load_path[:, 1],
            z=load_path[:, 2],
            mode="lines",
            name="payload path",
            line={"color": "#bbb", "width": 2},
        ),
        go.Scatter3d(
            x=[rA[0], rB[0]],
            y=[rA[1], rB[1]],
            z=[rA[2], rB[2]],
            mode="markers+text",
            text=["A", "B"],
            name=f"A, B ({planned.subject})",
            marker={"size": 4, "color": "#1f77b4"},
        ),
    ]
    allp = np.vstack([pts.reshape(-1, 3), load_path, path, np.zeros((1, 3))])
    if scenario.deck_height is not None:
        allp = np.vstack([allp, [[allp[0, 0], allp[0, 1], scenario.deck_height]]])
    lo, hi = allp.min(axis=0), allp.max(axis=0)
    pad = 0.08 * float(np.max(hi - lo)) + 0.1
    lo, hi = lo - pad, hi + pad
    if scenario.deck_height is not None:
        d = scenario.deck_height
        static.append(
            go.Mesh3d(
                x=[lo[0], hi[0], hi[0], lo[0]],
                y=[lo[1], lo[1], hi[1], hi[1]],
                z=[d, d, d, d],
                i=[0, 0],
                j=[1, 2],
                k=[2, 3],
                color="#8fbc8f",
                opacity=0.3,
                name="deck",
                hoverinfo="skip",
            )
        )
    ns = len(static)
    fig = go.Figure(data=[*static, crane_trace(0), cable_trace(0), load_trace(0)])
    names = [f"{x:.2f}" for x in t]
    fig.frames = [
        go.Frame(
            data=[crane_trace(k), cable_trace(k), load_trace(k)],
            traces=[ns, ns + 1, ns + 2],
            name=names[k],
        )
        for k in range(t.size)
    ]
    step_ms = 1000.0 * float(t[1] - t[0]) if t.size > 1 else 100.0
    span = hi - lo
    ratio = span / float(span.max())
    fig.update_layout(
        scene={
            "xaxis": {"range": [lo[0], hi[0]], "title": {"text": "x [m]"}},
            "yaxis": {"range": [lo[1], hi[1]], "title": {"text": "y [m]"}},
            "zaxis": {"range": [lo[2], hi[2]], "title": {"text": "z [m]"}},
            "aspectmode": "manual",
            "aspectratio": {"x": ratio[0], "y": ratio[1], "z": ratio[2]},
            "camera": {
                "eye": {"x": 1.05, "y": -1.25, "z": 0.6},
                "center": {"x": 0, "y": 0, "z": -0.15},
            },
        },
        **_play_controls(names, step_ms),
    )
    _layout(
        fig,
        f"Crane and payload, <b>{esc(p.method)}</b>, in real time: the motion to "
        f"{float(jt.t[-1]):.2f} s, then the hold to {float(t[-1]):.2f} s",
        720,
    )
    fig.update_layout(hovermode="closest", margin={"b": 90})
    return fig


def fig_validation(v: ValidationResult) -> Any:
    """The MuJoCo check: model and MuJoCo swing on one plot, and the error panels below it.

    Upper: in-plane swing of the planar model and of MuJoCo, and MuJoCo's out-of-plane swing
    (deg). Middle: in-plane swing, MuJoCo minus model (deg). Lower: distance of MuJoCo's TCP
    from the planned TCP (mm). The time axis first shows the move and a few swing periods
    (:attr:`~antiswing.checks.validation.ValidationResult.window_end_s`); zoom out for the rest.
    """
    from plotly.subplots import make_subplots

    fig = make_subplots(
        rows=3,
        cols=1,
        shared_xaxes=True,
        vertical_spacing=0.07,
        row_heights=[0.5, 0.25, 0.25],
        subplot_titles=(
            "swing angle: planar model and MuJoCo",
            "in-plane swing error, MuJoCo minus model",
            "TCP error, |MuJoCo - plan|",
        ),
    )
    t = v.sim.t
    keep = np.flatnonzero(t <= v.window_end_s + 1e-9)
    idx = keep[thin(keep.size)]
    series = (
        (1, np.degrees(v.theta_model), "in-plane, model", {"color": "#7f7f7f", "width": 4}),
        (
            1,
            np.degrees(v.sim.theta_in_plane),
            "in-plane, MuJoCo",
            {"color": "#d62728", "dash": "dash"},
        ),
        (
            1,
            np.degrees(v.sim.theta_out_of_plane),
            "out-of-plane, MuJoCo",
            {"color": "#1f77b4", "dash": "dot"},
        ),
        (2, np.degrees(v.swing_error), "swing error, MuJoCo - model", {"color": "#9467bd"}),
        (3, 1e3 * v.tcp_error_m, "TCP error", {"color": "#2ca02c"}),
    )
    for row, y, name, line in series:
        fig.add_scatter(x=t[idx], y=y[idx], name=name, line=line, row=row, col=1)
    for row in (1, 2, 3):
        fig.add_vline(x=v.sim.motion_end_s, line={"color": "#aaa", "width": 1}, row=row, col=1)
    _axis_titles(fig, "swing [deg]", "error [deg]", "error [mm]")
    _layout(
        fig,
        f"MuJoCo check of <b>{esc(v.plan.method)}</b>: the move and "
        f"{v.window_end_s - v.sim.motion_end_s:.3g} s after it (grey: end of the motion)",
        760,
    )
    _legend_below(fig)
    return fig


def div(fig: Any, div_id: str) -> str:
    import plotly.io as pio

    body: str = pio.to_html(
        fig,
        full_html=False,
        include_plotlyjs=False,
        div_id=div_id,
        config=_CONFIG,
        auto_play=False,
    )
    # the figure's script runs once the page has unpacked plotly.js (report.page's loader)
    deferred = f'<script type="{PLOT_SCRIPT_TYPE}">'
    return f'<div class="plot">{_SCRIPT_TAG.sub(deferred, body)}</div>'
