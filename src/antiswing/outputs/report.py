"""A self-contained interactive HTML report of a scenario: every method side by side.

:func:`build_report` plans the scenario with every method of
:data:`~antiswing.planning.planner.METHODS`
and renders one HTML page that opens offline (plotly.js is embedded once, inline; the page
loads nothing from the network):

* the scenario (every resolved key of ``scenario.raw``) and the crane's joint limits, deg;
* the metrics of every method in one table (a method that raises shows its error instead);
* interactive plots: TCP displacement, speed and acceleration; swing angle, with the hold
  after the motion; the joint references of the scenario's method; the learning error of
  ``paper``; residual swing against cable-length error (:mod:`antiswing.checks.robustness`); the
  multibody check, when its results are given;
* a 3-D animation of the crane and its payload along the move, with a play button.

Every plot lives in a ``<div>`` with a stable id (:data:`PLOT_IDS`). Traces are thinned to at
most :data:`MAX_POINTS` points so that the page stays small (about 5 MB, most of it plotly.js).
Degrees appear here, at the edge, for the reader.
"""

from __future__ import annotations

import html
import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from antiswing.checks.robustness import RobustnessResult, robustness
from antiswing.errors import AntiswingError
from antiswing.models.kinematics import crane_points
from antiswing.outputs.export import atomic_write
from antiswing.planning.planner import METHODS, Plan, PlanMetrics, plan
from antiswing.progress import check_interrupt

if TYPE_CHECKING:
    from antiswing.planning.scenario import Scenario

__all__ = [
    "ANIMATION_FRAMES",
    "MAX_POINTS",
    "PLOT_IDS",
    "REPORT_NAME",
    "build_report",
    "write_report",
]

FloatArray = NDArray[np.float64]

#: Largest number of points of one trace.
MAX_POINTS = 1000
#: Largest number of frames of the 3-D animation.
ANIMATION_FRAMES = 60
#: File name written by :func:`write_report`.
REPORT_NAME = "report.html"
#: The id of each plot's ``<div>``; ``validation`` appears only with validation results.
PLOT_IDS: dict[str, str] = {
    "motion": "plot-motion",
    "swing": "plot-swing",
    "joints": "plot-joints",
    "learning": "plot-learning",
    "robustness": "plot-robustness",
    "animation": "plot-animation",
    "validation": "plot-validation",
}
#: Swing periods of the hold after the motion shown in the animation.
ANIMATION_HOLD_PERIODS = 2.0

_COLORS = {
    "quintic": "#7f7f7f",
    "paper": "#d62728",
    "zv": "#1f77b4",
    "zvd": "#2ca02c",
    "exact": "#9467bd",
}
_JOINT_COLORS = ("#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b")
_CONFIG = {"displaylogo": False, "responsive": True}
_TIME_KEYS = ("t", "t_s", "time", "time_s")
_MAX_VALIDATION_SERIES = 8

_CSS = """
body { font-family: system-ui, -apple-system, "Segoe UI", Roboto, sans-serif; margin: 0;
       color: #222; background: #fafafa; }
main { max-width: 1200px; margin: 0 auto; padding: 1em 2em 3em; }
h1 { font-size: 1.6em; margin-bottom: 0.2em; }
h2 { font-size: 1.25em; margin-top: 1.8em; border-bottom: 1px solid #ccc; }
p.lead { color: #555; margin-top: 0; }
nav a { margin-right: 1em; }
table { border-collapse: collapse; font-size: 0.88em; margin: 0.5em 0; background: #fff; }
th, td { border: 1px solid #ddd; padding: 0.25em 0.6em; text-align: left; vertical-align: top; }
thead th { background: #eee; }
td.num { text-align: right; font-variant-numeric: tabular-nums; white-space: nowrap; }
td.msg { max-width: 16em; font-size: 0.92em; }
td.ok { color: #167a16; font-weight: 600; }
td.bad { color: #b22222; font-weight: 600; }
td.err { color: #b22222; }
th.selected, td.selected { background: #fff8dc; }
.tables { display: flex; flex-wrap: wrap; gap: 2em; align-items: flex-start; }
.plot { background: #fff; border: 1px solid #ddd; margin: 0.5em 0; }
.note { color: #555; font-size: 0.9em; }
"""


# ----------------------------------------------------------------------------------------------
# Kinematics for the animation
# ----------------------------------------------------------------------------------------------


def _horizontal_unit(direction: FloatArray) -> FloatArray:
    h = np.array([direction[0], direction[1], 0.0])
    nh = float(np.linalg.norm(h))
    if nh < 1e-9:
        return np.array([1.0, 0.0, 0.0])
    return h / nh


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


# ----------------------------------------------------------------------------------------------
# Formatting
# ----------------------------------------------------------------------------------------------


def _esc(x: object) -> str:
    return html.escape(str(x), quote=True)


def _fmt(v: Any) -> str:
    """A short human-readable form of a scalar, list or array."""
    if v is None:
        return "none"
    if isinstance(v, bool | np.bool_):
        return "yes" if v else "no"
    if isinstance(v, int | np.integer):
        return str(int(v))
    if isinstance(v, float | np.floating):
        return f"{float(v):.6g}"
    if isinstance(v, str):
        return v
    if isinstance(v, Mapping):
        return "{" + ", ".join(f"{k}: {_fmt(x)}" for k, x in v.items()) + "}"
    if isinstance(v, Sequence | np.ndarray):
        try:
            arr = np.asarray(v)
        except ValueError:  # ragged
            arr = np.asarray([], dtype=object)
        if arr.dtype.kind in "biuf" and arr.size > 8:
            fin = arr[np.isfinite(arr)]
            rng = f", min {fin.min():.6g}, max {fin.max():.6g}" if fin.size else ", no finite value"
            return f"array {tuple(arr.shape)}{rng}"
        return "[" + ", ".join(_fmt(x) for x in list(v)) + "]"
    return str(v)


def _flatten(d: Mapping[str, Any], prefix: str = "") -> list[tuple[str, Any]]:
    out: list[tuple[str, Any]] = []
    for k, v in d.items():
        key = f"{prefix}{k}"
        if isinstance(v, Mapping):
            out += _flatten(v, key + ".")
        else:
            out.append((key, v))
    return out


def _table(head: Sequence[str], rows: Sequence[Sequence[str]]) -> str:
    """An HTML table; ``head`` and the cells of ``rows`` are already HTML (``<th>``, ``<td>``)."""
    body = "\n".join("<tr>" + "".join(r) + "</tr>" for r in rows)
    return f"<table><thead><tr>{''.join(head)}</tr></thead>\n<tbody>\n{body}\n</tbody></table>"


def _th(text: str, cls: str = "") -> str:
    c = f' class="{cls}"' if cls else ""
    return f"<th{c}>{_esc(text)}</th>"


def _td(text: str, cls: str = "") -> str:
    c = f' class="{cls}"' if cls else ""
    return f"<td{c}>{_esc(text)}</td>"


def _shorten(text: str, n: int) -> str:
    return text if len(text) <= n else text[: n - 1] + "\u2026"


def _thin(n: int, max_points: int = MAX_POINTS) -> NDArray[np.intp]:
    """Indices of at most ``max_points`` samples out of ``n``, evenly spread, first and last."""
    if n <= max_points:
        return np.arange(n, dtype=np.intp)
    return np.unique(np.linspace(0, n - 1, max_points).round().astype(np.intp))


# ----------------------------------------------------------------------------------------------
# Tables
# ----------------------------------------------------------------------------------------------


def _scenario_tables(scenario: Scenario) -> str:
    rows = [
        [_td(k), _td(_fmt(v), "num" if not isinstance(v, str) else "")]
        for k, v in _flatten(scenario.raw)
    ]
    rA, rB = scenario.r_start, scenario.r_end
    pend = scenario.pendulum
    derived = [
        ("TCP at start A, m", _fmt([round(float(x), 4) for x in rA])),
        ("TCP target B, m", _fmt([round(float(x), 4) for x in rB])),
        ("line elevation, deg", _fmt(math.degrees(scenario.elevation))),
        ("swing period, s", _fmt(pend.damped_period)),
        ("acceleration limit, m/s^2", _fmt(scenario.line_problem().accel_limit)),
    ]
    rows += [[_td(k, "derived"), _td(v, "num")] for k, v in derived]
    left = _table([_th("key"), _th("value")], rows)
    c = scenario.crane
    jrows = []
    for i, name in enumerate(c.joint_names):
        vals = (
            math.degrees(c.q_min[i]),
            math.degrees(c.q_max[i]),
            math.degrees(c.qd_max[i]),
            math.degrees(c.qdd_max[i]),
            math.degrees(scenario.q_start[i]),
        )
        jrows.append([_td(f"{i + 1} {name}")] + [_td(f"{v:.4g}", "num") for v in vals])
    head = ["joint", "q min, deg", "q max, deg", "|q'| max, deg/s", "|q''| max, deg/s^2", "q at A"]
    right = _table([_th(h) for h in head], jrows)
    desc = f'<p class="note">{_esc(c.description)}</p>' if c.description else ""
    crane_html = f"<div><h3>Crane <code>{_esc(c.name)}</code>: joint limits</h3>{right}{desc}</div>"
    return f'<div class="tables"><div><h3>Resolved scenario</h3>{left}</div>\n{crane_html}</div>'


_METRIC_LABELS = {
    "cable_length_m": "cable length, m",
    "distance_m": "distance p_d, m",
    "duration_s": "duration T_f, s",
    "motion_end_s": "motion ends, s",
    "final_position_error_m": "|s(T_f) - p_d|, m",
    "rest_position_error_m": "|s(end) - p_d|, m",
    "tcp_speed_at_tf_m_s": "|s'(T_f)|, m/s",
    "swing_at_tf_deg": "|th(T_f)|, deg",
    "max_swing_deg": "max |th|, deg",
    "residual_swing_deg": "residual swing, deg",
    "peak_tcp_accel_m_s2": "max |s''|, m/s^2",
    "overshoot_m": "overshoot, m",
    "min_tcp_speed_m_s": "min s', m/s",
    "plan_time_s": "planning time, s",
}


def _metric_rows(m: PlanMetrics) -> list[tuple[str, str, str]]:
    """(key, label, value) of every metric of one plan, in the order of :class:`PlanMetrics`."""
    out: list[tuple[str, str, str]] = []
    for k, v in m.to_dict().items():
        if k == "method":
            continue
        if k == "success":
            out.append((k, "meets the objective", _fmt(v)))
        elif k == "message":
            out.append((k, "message", str(v)))
        elif k == "learning":
            e = v["errors_m"] if v else []
            out.append(("learning.iterations", "learning iterations", str(len(e)) if e else "-"))
            last = _fmt(e[-1]) if e else "-"
            out.append(("learning.final_error_m", "learning e(k) last, m", last))
        elif isinstance(v, Mapping):
            for kk, vv in v.items():
                val = _fmt([round(float(x), 3) for x in vv]) if isinstance(vv, list) else _fmt(vv)
                out.append((f"{k}.{kk}", f"{k} {kk}", val))
        else:
            out.append((k, _METRIC_LABELS.get(k, k), _fmt(v)))
    return out


def _metrics_table(scenario: Scenario, plans: dict[str, Plan | AntiswingError]) -> str:
    cols: dict[str, list[tuple[str, str, str]]] = {}
    for m, p in plans.items():
        if isinstance(p, Plan):
            cols[m] = _metric_rows(p.metrics)
    template = next(iter(cols.values()), None)
    if template:
        keys = [(k, lab) for k, lab, _ in template]
    else:
        keys = [("success", "meets the objective"), ("message", "message")]
    head = [_th("metric")] + [
        _th(f"{m} *", "selected") if m == scenario.method else _th(m) for m in plans
    ]
    rows = []
    for k, label in keys:
        row = [_td(label)]
        for m, p in plans.items():
            sel = " selected" if m == scenario.method else ""
            if isinstance(p, AntiswingError):
                if k == "message":
                    row.append(_td(f"{type(p).__name__}: {p}", "msg err" + sel))
                elif k == "success":
                    row.append(_td("error", "bad" + sel))
                else:
                    row.append(_td("-", "num" + sel))
                continue
            val = next((v for kk, _, v in cols[m] if kk == k), "-")
            if k == "success":
                cls = "ok" if p.success else "bad"
            elif k == "message":
                cls = "msg"
            else:
                cls = "num"
            row.append(_td(val, cls + sel))
        rows.append(row)
    return _table(head, rows)


# ----------------------------------------------------------------------------------------------
# Figures
# ----------------------------------------------------------------------------------------------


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


def _empty(title: str, note: str) -> Any:
    go = _go()
    fig = go.Figure()
    _layout(fig, title, 260)
    fig.add_annotation(text=_esc(note), showarrow=False, x=0.5, y=0.5, xref="paper", yref="paper")
    fig.update_xaxes(visible=False)
    fig.update_yaxes(visible=False)
    return fig


def _line_style(method: str) -> dict[str, Any]:
    return {"color": _COLORS.get(method), "dash": "dash" if method == "quintic" else "solid"}


def _fig_motion(scenario: Scenario, ok: dict[str, Plan]) -> Any:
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
        idx = _thin(smp["t"].size)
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
    for row in (1, 2, 3):
        fig.add_vline(x=scenario.duration, line={"color": "#aaa", "width": 1}, row=row, col=1)
    fig.add_hline(y=scenario.distance, line={"color": "#aaa", "width": 1}, row=1, col=1)
    fig.update_yaxes(title_text="s [m]", row=1, col=1)
    fig.update_yaxes(title_text="s' [m/s]", row=2, col=1)
    fig.update_yaxes(title_text="s'' [m/s^2]", row=3, col=1)
    fig.update_xaxes(title_text="time [s]", row=3, col=1)
    _layout(fig, "TCP along the line (grey: T_f and p_d)", 760)
    return fig


def _fig_swing(scenario: Scenario, ok: dict[str, Plan]) -> Any:
    go = _go()
    fig = go.Figure()
    for m, p in ok.items():
        ln = p.line
        t = np.concatenate([ln.t, ln.t_hold[1:]])
        th = np.degrees(np.concatenate([ln.theta, ln.theta_hold[1:]]))
        idx = _thin(t.size)
        fig.add_scatter(x=t[idx], y=th[idx], name=m, line=_line_style(m))
    fig.add_vline(x=scenario.duration, line={"color": "#aaa", "width": 1})
    fig.update_xaxes(title_text="time [s]")
    fig.update_yaxes(title_text="swing angle th [deg]")
    _layout(fig, "Swing angle, during the motion and the hold after it (grey: T_f)", 420)
    return fig


def _fig_joints(scenario: Scenario, p: Plan) -> Any:
    from plotly.subplots import make_subplots

    jt = p.joints
    fig = make_subplots(
        rows=3,
        cols=1,
        shared_xaxes=True,
        vertical_spacing=0.05,
        subplot_titles=("angle q", "speed q'", "acceleration q''"),
    )
    idx = _thin(jt.t.size)
    for j, name in enumerate(jt.joint_names):
        color = _JOINT_COLORS[j % len(_JOINT_COLORS)]
        for row, arr in enumerate((jt.q, jt.qd, jt.qdd), start=1):
            fig.add_scatter(
                x=jt.t[idx],
                y=np.degrees(arr[idx, j]),
                name=f"{j + 1} {name}",
                legendgroup=name,
                showlegend=row == 1,
                line={"color": color},
                row=row,
                col=1,
            )
    fig.update_yaxes(title_text="q [deg]", row=1, col=1)
    fig.update_yaxes(title_text="q' [deg/s]", row=2, col=1)
    fig.update_yaxes(title_text="q'' [deg/s^2]", row=3, col=1)
    fig.update_xaxes(title_text="time [s]", row=3, col=1)
    _layout(fig, f"Joint references of <b>{_esc(p.method)}</b> (Eqs. 26-27)", 760)
    return fig


def _fig_learning(p: Plan) -> Any:
    go = _go()
    if p.line.learning is None:
        return _empty("Learning error", f"{p.method} does not learn")
    e = np.asarray(p.line.learning.errors_m, dtype=float)
    k = np.arange(1, e.size + 1)  # k = 1..K as in the paper
    fig = go.Figure()
    fig.add_scatter(x=k, y=e, name="e(k)", mode="lines+markers", line={"color": _COLORS["paper"]})
    fig.add_hline(y=0.0, line={"color": "#aaa", "width": 1})
    fig.update_xaxes(title_text="iteration k", dtick=1)
    fig.update_yaxes(title_text="e(k) = p_d - s_k(T_f) [m]")
    _layout(fig, "Learning error of <b>paper</b> (Eqs. 23-24)", 380)
    return fig


def _fig_robustness(res: RobustnessResult, errors: dict[str, str]) -> Any:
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
        why = "; ".join(f"{m} ({_shorten(e, 80)})" for m, e in errors.items())
        title += f"<br><sup>not shown: {_esc(why)}</sup>"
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


def _fig_animation(scenario: Scenario, p: Plan) -> Any:
    go = _go()
    t, pts, tcp, load = _animation_states(scenario, p)
    jt = p.joints
    idx = _thin(jt.t.size)
    path = jt.r[idx]
    ln = p.line
    th = np.interp(jt.t[idx], ln.t, ln.theta)
    load_path = np.vstack([_payload_of(scenario, p, jt.t[idx], path, th), load[t > jt.t[-1]]])
    rA, rB = scenario.r_start, scenario.r_end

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
            name="A, B",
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
        f"Crane and payload, <b>{_esc(p.method)}</b>, in real time: the motion to "
        f"{float(jt.t[-1]):.2f} s, then the hold to {float(t[-1]):.2f} s",
        720,
    )
    fig.update_layout(hovermode="closest", margin={"b": 90})
    return fig


def _as_series(v: Any, n: int) -> FloatArray | None:
    """``v`` as a float array of shape (n,) or (n, k) with k <= 6, else None."""
    if isinstance(v, str | bytes | Mapping) or v is None or isinstance(v, bool):
        return None
    try:
        arr = np.asarray(v, dtype=float)
    except (TypeError, ValueError):
        return None
    if arr.ndim == 0 or arr.shape[0] != n or arr.ndim > 2:
        return None
    if arr.ndim == 2 and arr.shape[1] > 6:
        return None
    return arr


def _validation_time(items: list[tuple[str, Any]]) -> tuple[str, FloatArray] | None:
    d = dict(items)
    for k in _TIME_KEYS:
        if k in d:
            try:
                t = np.asarray(d[k], dtype=float)
            except (TypeError, ValueError):
                continue
            if t.ndim == 1 and t.size > 1:
                return k, t
    return None


def _fig_validation(items: list[tuple[str, Any]]) -> Any | None:
    tk = _validation_time(items)
    if tk is None:
        return None
    tkey, t = tk
    series = [(k, a) for k, v in items if k != tkey and (a := _as_series(v, t.size)) is not None]
    series = series[:_MAX_VALIDATION_SERIES]
    if not series:
        return None
    from plotly.subplots import make_subplots

    fig = make_subplots(
        rows=len(series),
        cols=1,
        shared_xaxes=True,
        vertical_spacing=min(0.06, 0.3 / len(series)),
        subplot_titles=[k for k, _ in series],
    )
    idx = _thin(t.size)
    n_traces = 0
    for row, (k, a) in enumerate(series, start=1):
        cols = a[:, None] if a.ndim == 1 else a
        for j in range(cols.shape[1]):
            color = _JOINT_COLORS[n_traces % len(_JOINT_COLORS)]
            n_traces += 1
            fig.add_scatter(
                x=t[idx],
                y=cols[idx, j],
                name=k if cols.shape[1] == 1 else f"{k}[{j}]",
                line={"color": color},
                row=row,
                col=1,
            )
        fig.update_yaxes(title_text=k, row=row, col=1)
    fig.update_xaxes(title_text=f"{tkey} [s]", row=len(series), col=1)
    _layout(fig, "Multibody (MuJoCo) check", 180 + 200 * len(series))
    fig.update_layout(showlegend=True)
    return fig


def _validation_section(validation: Mapping[str, Any]) -> str:
    items = _flatten(validation)
    rows = [[_td(k), _td(_fmt(v), "num" if not isinstance(v, str) else "msg")] for k, v in items]
    parts = [_table([_th("key"), _th("value")], rows)]
    fig = _fig_validation(items)
    if fig is not None:
        parts.append(_div(fig, PLOT_IDS["validation"]))
    else:
        parts.append('<p class="note">No time series to plot (no array under "t").</p>')
    return "\n".join(parts)


def _div(fig: Any, div_id: str) -> str:
    import plotly.io as pio

    body: str = pio.to_html(
        fig,
        full_html=False,
        include_plotlyjs=False,
        div_id=div_id,
        config=_CONFIG,
        auto_play=False,
    )
    return f'<div class="plot">{body}</div>'


# ----------------------------------------------------------------------------------------------
# The page
# ----------------------------------------------------------------------------------------------


def _plans(scenario: Scenario) -> dict[str, Plan | AntiswingError]:
    out: dict[str, Plan | AntiswingError] = {}
    for m in METHODS:
        try:
            out[m] = plan(scenario, m)
        except AntiswingError as e:
            out[m] = e
    return out


def _safe_point(done: int, total: int) -> None:
    """Progress callback: lets a Ctrl-C of the CLI stop the report between simulations."""
    check_interrupt()


def _robustness(scenario: Scenario) -> tuple[RobustnessResult | None, dict[str, str]]:
    """Robustness of every method that can be planned; the others with their error."""
    try:
        res = robustness(scenario, progress=_safe_point)
    except AntiswingError as e:  # no method can plan the scenario
        return None, {m: f"{type(e).__name__}: {e}" for m in METHODS}
    return res, dict(res.failed)


def _section(key: str, title: str, body: str, note: str = "") -> str:
    n = f'<p class="note">{note}</p>' if note else ""
    return f'<section id="{key}">\n<h2>{_esc(title)}</h2>\n{n}\n{body}\n</section>'


def build_report(
    scenario: Scenario,
    *,
    validation: dict[str, Any] | None = None,
    robustness_result: RobustnessResult | None = None,
) -> str:
    """One self-contained HTML page comparing every planning method on a scenario.

    Plans the scenario with every method of :data:`~antiswing.planning.planner.METHODS`; a method
    that
    raises an :class:`~antiswing.errors.AntiswingError` shows the error in its column.
    plotly.js is embedded once, inline: the page opens offline.

    Parameters
    ----------
    scenario : Scenario
    validation : dict, optional
        Results of a multibody check (any keys): shown as a table, and the values that are
        arrays as long as the array under ``"t"`` (or ``"t_s"``, ``"time"``) are plotted
        against it. Nested dicts are flattened to dotted keys.
    robustness_result : RobustnessResult, optional
        The robustness study to show; computed with :func:`antiswing.checks.robustness.robustness`
        (default cable-length errors, every method that can be planned) if not given.

    Returns
    -------
    str
        The HTML page.
    """
    from plotly.offline import get_plotlyjs

    plans = _plans(scenario)
    ok = {m: p for m, p in plans.items() if isinstance(p, Plan)}
    sections = [
        _section("scenario", "Scenario and limits", _scenario_tables(scenario)),
        _section(
            "metrics",
            "Metrics of every method",
            _metrics_table(scenario, plans),
            "* the scenario's method (planner.method). Definitions in docs/metrics.md.",
        ),
    ]
    if ok:
        motion, swing = _fig_motion(scenario, ok), _fig_swing(scenario, ok)
    else:
        motion = _empty("TCP along the line", "no method could plan this move")
        swing = _empty("Swing angle", "no method could plan this move")
    sections.append(_section("motion", "TCP motion", _div(motion, PLOT_IDS["motion"])))
    sections.append(_section("swing", "Swing angle", _div(swing, PLOT_IDS["swing"])))

    own = plans[scenario.method]
    if isinstance(own, Plan):
        joints = _fig_joints(scenario, own)
    else:
        joints = _empty("Joint references", f"{scenario.method}: {own}")
    sections.append(
        _section(
            "joints",
            f"Joint references ({scenario.method})",
            _div(joints, PLOT_IDS["joints"]),
        )
    )

    pp = plans.get("paper")
    if isinstance(pp, Plan):
        learning = _fig_learning(pp)
    else:
        learning = _empty("Learning error", f"paper: {pp}")
    sections.append(_section("learning", "Learning (paper)", _div(learning, PLOT_IDS["learning"])))

    rob = robustness_result
    rob_errors = {} if rob is None else dict(rob.failed)
    if rob is None:
        rob, rob_errors = _robustness(scenario)
    if rob is not None and rob.residual_swing_deg:
        rfig = _fig_robustness(rob, rob_errors)
    else:
        rfig = _empty("Robustness", "no method could be planned")
    sections.append(
        _section(
            "robustness",
            "Robustness to the cable length",
            _div(rfig, PLOT_IDS["robustness"]),
            "Each method's planned s''(t) replayed open loop on a cable off by the error; "
            "residual swing over ten periods after the motion.",
        )
    )

    anim_plan = own if isinstance(own, Plan) else next(iter(ok.values()), None)
    if anim_plan is not None:
        afig = _fig_animation(scenario, anim_plan)
        note = "Press play; drag to rotate. The crane is drawn through its joint points."
        if anim_plan is not own:
            note += f" The scenario's method failed; showing {_esc(anim_plan.method)}."
    else:
        afig, note = _empty("Animation", "no method could plan this move"), ""
    sections.append(_section("animation", "3-D animation", _div(afig, PLOT_IDS["animation"]), note))

    if validation is not None:
        sections.append(_section("validation", "MuJoCo check", _validation_section(validation)))

    nav = " ".join(
        f'<a href="#{k}">{_esc(k)}</a>'
        for k in ("scenario", "metrics", "motion", "swing", "joints", "learning", "robustness")
        + ("animation",)
        + (("validation",) if validation is not None else ())
    )
    sc = scenario
    lead = (
        f"crane <code>{_esc(sc.crane.name)}</code>, {sc.distance:g} m in {sc.duration:g} s "
        f"along ({', '.join(f'{x:.3g}' for x in sc.direction)}), cable {sc.cable_length:g} m, "
        f"method <b>{_esc(sc.method)}</b>"
    )
    title = f"antiswing report: {sc.name}"
    return (
        "<!DOCTYPE html>\n"
        '<html lang="en">\n<head>\n<meta charset="utf-8">\n'
        '<meta name="viewport" content="width=device-width, initial-scale=1">\n'
        f"<title>{_esc(title)}</title>\n<style>{_CSS}</style>\n"
        f'<script type="text/javascript">{get_plotlyjs()}</script>\n'
        "</head>\n<body>\n<main>\n"
        f'<h1>{_esc(title)}</h1>\n<p class="lead">{lead}</p>\n<nav>{nav}</nav>\n'
        + "\n".join(sections)
        + "\n</main>\n</body>\n</html>\n"
    )


def write_report(
    scenario: Scenario,
    out_dir: str | Path,
    *,
    validation: dict[str, Any] | None = None,
    robustness_result: RobustnessResult | None = None,
) -> Path:
    """Write :func:`build_report` to ``out_dir/report.html`` atomically.

    Parameters
    ----------
    scenario : Scenario
    out_dir : str or Path
        Created if missing.
    validation, robustness_result
        As for :func:`build_report`.

    Returns
    -------
    Path
        The written file.
    """
    page = build_report(scenario, validation=validation, robustness_result=robustness_result)
    path = Path(out_dir) / REPORT_NAME
    atomic_write(path, page.encode("utf-8"))
    return path
