"""HTML tables of the report and the short, human-readable formatting of their cells."""

from __future__ import annotations

import html
import math
from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from antiswing.errors import AntiswingError
from antiswing.planning.planner import Plan, PlanMetrics

if TYPE_CHECKING:
    from antiswing.planning.scenario import Scenario

__all__ = [
    "esc",
    "flatten",
    "fmt",
    "metrics_table",
    "scenario_tables",
    "shorten",
    "table",
    "td",
    "th",
]


def esc(x: object) -> str:
    return html.escape(str(x), quote=True)


def fmt(v: Any) -> str:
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
        return "{" + ", ".join(f"{k}: {fmt(x)}" for k, x in v.items()) + "}"
    if isinstance(v, Sequence | np.ndarray):
        try:
            arr = np.asarray(v)
        except ValueError:  # ragged
            arr = np.asarray([], dtype=object)
        if arr.dtype.kind in "biuf" and arr.size > 8:
            fin = arr[np.isfinite(arr)]
            rng = f", min {fin.min():.6g}, max {fin.max():.6g}" if fin.size else ", no finite value"
            return f"array {tuple(arr.shape)}{rng}"
        return "[" + ", ".join(fmt(x) for x in list(v)) + "]"
    return str(v)


def flatten(d: Mapping[str, Any], prefix: str = "") -> list[tuple[str, Any]]:
    out: list[tuple[str, Any]] = []
    for k, v in d.items():
        key = f"{prefix}{k}"
        if isinstance(v, Mapping):
            out += flatten(v, key + ".")
        else:
            out.append((key, v))
    return out


def table(head: Sequence[str], rows: Sequence[Sequence[str]]) -> str:
    """An HTML table; ``head`` and the cells of ``rows`` are already HTML (``<th>``, ``<td>``)."""
    body = "\n".join("<tr>" + "".join(r) + "</tr>" for r in rows)
    return f"<table><thead><tr>{''.join(head)}</tr></thead>\n<tbody>\n{body}\n</tbody></table>"


def th(text: str, cls: str = "") -> str:
    c = f' class="{cls}"' if cls else ""
    return f"<th{c}>{esc(text)}</th>"


def td(text: str, cls: str = "") -> str:
    c = f' class="{cls}"' if cls else ""
    return f"<td{c}>{esc(text)}</td>"


def shorten(text: str, n: int) -> str:
    return text if len(text) <= n else text[: n - 1] + "\u2026"


def scenario_tables(scenario: Scenario) -> str:
    rows = [
        [td(k), td(fmt(v), "num" if not isinstance(v, str) else "")]
        for k, v in flatten(scenario.raw)
    ]
    rA, rB = scenario.r_start, scenario.r_end
    pend = scenario.pendulum
    derived = [
        ("TCP at start A, m", fmt([round(float(x), 4) for x in rA])),
        ("TCP target B, m", fmt([round(float(x), 4) for x in rB])),
        ("line elevation, deg", fmt(math.degrees(scenario.elevation))),
        ("swing period, s", fmt(pend.damped_period)),
        ("acceleration limit, m/s^2", fmt(scenario.line_problem().accel_limit)),
    ]
    rows += [[td(k, "derived"), td(v, "num")] for k, v in derived]
    left = table([th("key"), th("value")], rows)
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
        jrows.append([td(f"{i + 1} {name}")] + [td(f"{v:.4g}", "num") for v in vals])
    head = ["joint", "q min, deg", "q max, deg", "|q'| max, deg/s", "|q''| max, deg/s^2", "q at A"]
    right = table([th(h) for h in head], jrows)
    desc = f'<p class="note">{esc(c.description)}</p>' if c.description else ""
    crane_html = f"<div><h3>Crane <code>{esc(c.name)}</code>: joint limits</h3>{right}{desc}</div>"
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
            out.append((k, "meets the objective", fmt(v)))
        elif k == "message":
            out.append((k, "message", str(v)))
        elif k == "learning":
            e = v["errors_m"] if v else []
            out.append(("learning.iterations", "learning iterations", str(len(e)) if e else "-"))
            last = fmt(e[-1]) if e else "-"
            out.append(("learning.final_error_m", "learning e(k) last, m", last))
        elif isinstance(v, Mapping):
            for kk, vv in v.items():
                val = fmt([round(float(x), 3) for x in vv]) if isinstance(vv, list) else fmt(vv)
                out.append((f"{k}.{kk}", f"{k} {kk}", val))
        else:
            out.append((k, _METRIC_LABELS.get(k, k), fmt(v)))
    return out


def metrics_table(scenario: Scenario, plans: dict[str, Plan | AntiswingError]) -> str:
    cols: dict[str, list[tuple[str, str, str]]] = {}
    for m, p in plans.items():
        if isinstance(p, Plan):
            cols[m] = _metric_rows(p.metrics)
    template = next(iter(cols.values()), None)
    if template:
        keys = [(k, lab) for k, lab, _ in template]
    else:
        keys = [("success", "meets the objective"), ("message", "message")]
    head = [th("metric")] + [
        th(f"{m} *", "selected") if m == scenario.method else th(m) for m in plans
    ]
    rows = []
    for k, label in keys:
        row = [td(label)]
        for m, p in plans.items():
            sel = " selected" if m == scenario.method else ""
            if isinstance(p, AntiswingError):
                if k == "message":
                    row.append(td(f"{type(p).__name__}: {p}", "msg err" + sel))
                elif k == "success":
                    row.append(td("error", "bad" + sel))
                else:
                    row.append(td("-", "num" + sel))
                continue
            val = next((v for kk, _, v in cols[m] if kk == k), "-")
            if k == "success":
                cls = "ok" if p.success else "bad"
            elif k == "message":
                cls = "msg"
            else:
                cls = "num"
            row.append(td(val, cls + sel))
        rows.append(row)
    return table(head, rows)
