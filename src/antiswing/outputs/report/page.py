"""A self-contained interactive HTML report of a scenario: every method side by side.

:func:`build_report` plans the scenario with every method of
:data:`~antiswing.planning.planner.METHODS`
and renders one HTML page that opens offline (plotly.js is embedded once, inline, compressed:
:func:`plotly_scripts`; the page loads nothing from the network):

* the scenario (every resolved key of ``scenario.raw``) and the crane's joint limits, deg;
* the metrics of every method in one table (a method that raises shows its error instead);
* interactive plots: TCP displacement, speed and acceleration; swing angle, with the hold
  after the motion; the joint references of the method shown (the scenario's by default) with
  its joint limits and the share of each it uses; the learning error of ``paper``; residual
  swing against cable-length error (:mod:`antiswing.checks.robustness`); the multibody check
  of the method shown, when given;
* a 3-D animation of the crane and its payload along the move, with a play button.

Every plot lives in a ``<div>`` with a stable id (:data:`PLOT_IDS`). Traces are thinned to at
most :data:`MAX_POINTS` points so that the page stays small (about 2.5 MB, 2 MB of it plotly.js).
Degrees appear here, at the edge, for the reader.
"""

from __future__ import annotations

import base64
import functools
import gzip
from pathlib import Path
from typing import TYPE_CHECKING

from antiswing.checks.robustness import RobustnessResult, robustness
from antiswing.errors import AntiswingError
from antiswing.outputs.export import atomic_write
from antiswing.outputs.plots import PlannedPath, planned_path
from antiswing.outputs.report.figures import (
    PLOT_SCRIPT_TYPE,
    div,
    empty,
    fig_animation,
    fig_joints,
    fig_learning,
    fig_motion,
    fig_robustness,
    fig_swing,
    fig_validation,
)
from antiswing.outputs.report.tables import (
    esc,
    fmt,
    joint_usage,
    joint_usage_table,
    label,
    metrics_table,
    scenario_tables,
    table,
    td,
    th,
    validation_table,
)
from antiswing.planning.planner import METHODS, Plan, plan_feasible
from antiswing.progress import check_interrupt

if TYPE_CHECKING:
    from antiswing.checks.payload_validation import PayloadValidation
    from antiswing.checks.validation import ValidationResult
    from antiswing.simulation.moving_base import MovingBaseResult

    #: A MuJoCo check the report shows: of a line plan on a still base, of a ``payload`` plan
    #: (its winch, on any base), or of a line plan on a moving base (the closed loop in MuJoCo).
    Check = ValidationResult | PayloadValidation | MovingBaseResult
    from antiswing.planning.problem import Method
    from antiswing.planning.scenario import Scenario

__all__ = [
    "PLOTLY_JS_ID",
    "PLOT_IDS",
    "REPORT_NAME",
    "build_report",
    "plotly_scripts",
    "write_report",
]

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
td.num { text-align: right; font-variant-numeric: tabular-nums; }
td.lines { white-space: pre-line; }
td.msg { font-size: 0.92em; }
td { overflow-wrap: anywhere; }
.scroll { max-width: 100%; overflow-x: auto; }
table#metrics { width: 100%; table-layout: fixed; }
table#metrics th:first-child { width: 11em; }
table#validation td:nth-child(4) { min-width: 20em; }
td.ok { color: #167a16; font-weight: 600; }
td.bad { color: #b22222; font-weight: 600; }
td.err { color: #b22222; }
th.selected, td.selected { background: #fff8dc; }
.tables { display: flex; flex-wrap: wrap; gap: 2em; align-items: flex-start; }
.plot { background: #fff; border: 1px solid #ddd; margin: 0.5em 0; }
.note { color: #555; font-size: 0.9em; }
"""


def checked_method(v: Check) -> str:
    """The method of the plan a MuJoCo check ran."""
    from antiswing.simulation.moving_base import MovingBaseResult

    if isinstance(v, MovingBaseResult):
        return str(v.model.metrics["method"])
    return v.plan.method


def _other_check_section(v: PayloadValidation | MovingBaseResult) -> str:
    """A ``payload`` plan's or a moving base's MuJoCo check: its numbers (``validation.json``'s,
    as ``antiswing validate`` writes them) and, on a moving base, its figure."""
    from antiswing.outputs.export import figure_png
    from antiswing.simulation.moving_base import MovingBaseResult

    img = ""
    if isinstance(v, MovingBaseResult):
        numbers = dict(v.metrics)
        note = (
            "MuJoCo on the moving base with the closed-loop controller in it, compared with the "
            "same run on the 3-D model (the vessel section's feedforward case)."
        )
        png = base64.b64encode(figure_png(v.plot())).decode("ascii")
        img = '<img alt="MuJoCo on the moving base" style="max-width: 100%" src="data:image/png;'
        img += f'base64,{png}">'
    else:
        numbers = v.to_dict()
        note = (
            "The payload plan's joint references drive the crane in MuJoCo and its winch the "
            "cable; the payload moves by physics only, compared with the designed path."
        )
    rows = [
        [td(label(k)), td(fmt(x), "num")]
        for k, x in numbers.items()
        if isinstance(x, (int, float)) and not isinstance(x, bool)
    ]
    head = [th("quantity"), th("value")]
    return "\n".join([f'<p class="note">{note}</p>', table(head, rows, "validation"), img])


def _validation_section(v: ValidationResult) -> str:
    note = (
        '<p class="note">The plan\'s joint references driven in a MuJoCo multibody model of the '
        "crane, the payload on a ball joint moving by physics only, compared with the planar "
        "pendulum model the plan was made with.</p>"
    )
    return "\n".join([note, validation_table(v), div(fig_validation(v), PLOT_IDS["validation"])])


def _plans(scenario: Scenario) -> tuple[dict[str, Plan | AntiswingError], dict[str, str]]:
    """Every method's plan (or its error), and the notes of those planned at another duration
    (a method for which the scenario's duration is too short is planned at its shortest)."""
    out: dict[str, Plan | AntiswingError] = {}
    notes: dict[str, str] = {}
    for m in METHODS:
        try:
            fp = plan_feasible(scenario, m)
        except AntiswingError as e:
            out[m] = e
            continue
        out[m] = fp.plan
        if fp.note is not None:
            notes[m] = fp.note.split(" (")[0]
    return out, notes


def _notes(notes: dict[str, str]) -> str:
    return "".join(f" {esc(m)}: {esc(n)}." for m, n in notes.items())


def _pareto_section(scenario: Scenario, plans: dict[str, Plan | AntiswingError]) -> str:
    """The shapers' and the robust family's total move time against their worst residual swing
    over +-10 % of cable (:func:`antiswing.checks.pareto.pareto`), as an inline figure; none
    where the line methods cannot plan the move (an arc, a payload path: the comparison would
    be of the scenario's default line)."""
    from antiswing.checks.pareto import DEFAULT_METHODS, pareto
    from antiswing.outputs.export import figure_png

    refused = [plans[m] for m in DEFAULT_METHODS if isinstance(plans.get(m), AntiswingError)]
    if len(refused) == len(DEFAULT_METHODS):
        return f'<p class="note">No comparison: {esc(str(refused[0]))}</p>'
    try:
        res = pareto(scenario, progress=_safe_point)
    except AntiswingError as e:
        return f'<p class="note">No comparison: {esc(str(e))}</p>'
    png = base64.b64encode(figure_png(res.plot())).decode("ascii")
    return (
        '<p class="note">Each move replayed open loop on cables 10 % shorter to 10 % longer than '
        "planned (the robustness replay); the input shapers as points, the robust design at "
        "durations from its shortest to the longest shaper's (docs/methods.md).</p>"
        f'<img alt="move time against worst residual swing" style="max-width: 100%" '
        f'src="data:image/png;base64,{png}">'
    )


def _safe_point(done: int, total: int) -> None:
    """Progress callback: lets a Ctrl-C of the CLI stop the report between simulations."""
    check_interrupt()


def _robustness(scenario: Scenario) -> tuple[RobustnessResult | None, dict[str, str]]:
    """Robustness of every method that can be planned; the others with their error."""
    try:
        res = robustness(scenario, progress=_safe_point)
    except AntiswingError as e:  # no method can plan the scenario
        return None, {m: str(e) for m in METHODS}
    return res, dict(res.failed)


def _robustness_note(scenario: Scenario) -> str:
    """What the robustness section shows: the line plan replayed in the plane, or along a TCP
    waypoint path in 3-D (:func:`antiswing.checks.robustness.robustness`)."""
    if scenario.move.path == "waypoints":
        return (
            "Each method's plan along the TCP waypoint path replayed open loop in 3-D on a "
            "cable off by the error; residual swing (the cable's angle from the vertical, in "
            "any direction) over ten periods after the motion."
        )
    return (
        "Each method's planned s''(t) replayed open loop on a cable off by the error; "
        "residual swing over ten periods after the motion."
    )


#: The id of the ``<script>`` element holding plotly.js, gzip-compressed and base64-encoded.
PLOTLY_JS_ID = "plotly-js-gzip"

_LOADER = """
(async () => {
  const packed = document.getElementById("%s").textContent.trim();
  const bytes = Uint8Array.from(atob(packed), (c) => c.charCodeAt(0));
  const stream = new Blob([bytes]).stream().pipeThrough(new DecompressionStream("gzip"));
  const lib = document.createElement("script");
  lib.textContent = await new Response(stream).text();
  document.head.appendChild(lib);
  for (const old of document.querySelectorAll('script[type="%s"]')) {
    const run = document.createElement("script");
    run.textContent = old.textContent;
    old.replaceWith(run);
  }
})();
"""


@functools.cache
def _packed_plotlyjs() -> str:
    from plotly.offline import get_plotlyjs

    packed = gzip.compress(get_plotlyjs().encode("utf-8"), compresslevel=9, mtime=0)
    return base64.b64encode(packed).decode("ascii")


def plotly_scripts() -> str:
    """plotly.js once, inline: gzip-compressed and base64-encoded (1.96 MB, not 4.8 MB), and the
    script that unpacks it in the browser (``DecompressionStream``: Chrome 80, Firefox 113,
    Safari 16.4 and later) and then draws each figure (:data:`PLOT_SCRIPT_TYPE`). Nothing is
    fetched: the page stays one self-contained file."""
    return (
        f'<script type="application/gzip;base64" id="{PLOTLY_JS_ID}">'
        f"{_packed_plotlyjs()}</script>\n"
        f'<script type="text/javascript">{_LOADER % (PLOTLY_JS_ID, PLOT_SCRIPT_TYPE)}</script>\n'
    )


def _move_text(sc: Scenario, path: PlannedPath | None) -> str:
    """The move for the page's lead: the path planned, or (no plan) the scenario's keys."""
    if path is not None:
        return path.describe()
    if sc.move.path != "line":
        return f"a {sc.move.path} move that no method could plan"
    along = ", ".join(f"{x:.3g}" for x in sc.direction)
    return f"{sc.distance:g} m in {sc.duration:g} s along ({along})"


def _section(key: str, title: str, body: str, note: str = "") -> str:
    n = f'<p class="note">{note}</p>' if note else ""
    return f'<section id="{key}">\n<h2>{esc(title)}</h2>\n{n}\n{body}\n</section>'


def build_report(
    scenario: Scenario,
    *,
    method: Method | None = None,
    validation: Check | None = None,
    robustness_result: RobustnessResult | None = None,
) -> str:
    """One self-contained HTML page comparing every planning method on a scenario.

    Plans the scenario with every method of :data:`~antiswing.planning.planner.METHODS`; a method
    that raises an :class:`~antiswing.errors.AntiswingError` shows the error in its column.
    plotly.js is embedded once, inline: the page opens offline.

    Parameters
    ----------
    scenario : Scenario
    method : str, optional
        The method whose joint references, animation and MuJoCo check are shown, marked ``*`` in
        the metrics table: default the validation's method if ``validation`` is given, else
        ``scenario.method``.
    validation : ValidationResult, optional
        The multibody check of ``method``'s plan
        (:func:`antiswing.checks.validation.validate`): shown in labelled rows with units, and
        plotted (model and MuJoCo swing on one plot, the errors below).
    robustness_result : RobustnessResult, optional
        The robustness study to show; computed with :func:`antiswing.checks.robustness.robustness`
        (default cable-length errors, every method that can be planned) if not given.

    Returns
    -------
    str
        The HTML page.

    Raises
    ------
    AntiswingError
        If ``method`` is unknown or is not the method of ``validation``.
    """
    checked = None if validation is None else checked_method(validation)
    default = scenario.method if checked is None else checked
    shown: str = default if method is None else method
    if shown not in METHODS:
        raise AntiswingError(f"unknown method {shown!r}; expected one of {', '.join(METHODS)}")
    if checked is not None and checked != shown:
        raise AntiswingError(
            f"the MuJoCo check is of method {checked}, the report shows {shown}: "
            "validate the plan of the method shown"
        )
    plans, notes = _plans(scenario)
    ok = {m: p for m, p in plans.items() if isinstance(p, Plan)}
    star = "the scenario's method (planner.method)" if shown == scenario.method else "shown below"
    check = " and MuJoCo check" if validation is not None else ""
    own = plans[shown]
    own_or_any = own if isinstance(own, Plan) else next(iter(ok.values()), None)
    path = None if own_or_any is None else planned_path(own_or_any)
    sections = [
        _section("scenario", "Scenario and limits", scenario_tables(scenario, path)),
        _section(
            "metrics",
            "Metrics of every method",
            metrics_table(scenario, plans, shown),
            f"* {shown}, {star}: its joint references, animation{check} are shown below. "
            "Definitions in docs/metrics.md." + _notes(notes),
        ),
    ]
    if ok:
        motion, swing = fig_motion(scenario, ok), fig_swing(scenario, ok)
    else:
        motion = empty("TCP along the line", "no method could plan this move")
        swing = empty("Swing angle", "no method could plan this move")
    sections.append(_section("motion", "TCP motion", div(motion, PLOT_IDS["motion"])))
    sections.append(_section("swing", "Swing angle", div(swing, PLOT_IDS["swing"])))

    if isinstance(own, Plan):
        usage = joint_usage(own)
        joints_html = div(fig_joints(own, usage), PLOT_IDS["joints"]) + joint_usage_table(usage)
        joints_note = (
            "Dotted: each joint's limits. Used: the peak speed and acceleration over the limit; "
            "position: the largest distance from the middle of the range over half the range "
            "(100 % touches a limit)."
        )
    else:
        joints_html = div(empty("Joint references", f"{shown}: {own}"), PLOT_IDS["joints"])
        joints_note = ""
    sections.append(_section("joints", f"Joint references ({shown})", joints_html, joints_note))

    pp = plans.get("paper")
    learning = fig_learning(pp) if isinstance(pp, Plan) else empty("Learning error", f"paper: {pp}")
    sections.append(_section("learning", "Learning (paper)", div(learning, PLOT_IDS["learning"])))

    rob = robustness_result
    rob_errors = {} if rob is None else dict(rob.failed)
    if rob is None:
        rob, rob_errors = _robustness(scenario)
    if rob is not None and rob.residual_swing_deg:
        rfig = fig_robustness(rob, rob_errors)
    else:
        why = next(iter(rob_errors.values()), "no method could be planned")
        rfig = empty("Robustness", why)  # e.g. a payload path, which no line method plans
    sections.append(
        _section(
            "robustness",
            "Robustness to the cable length",
            div(rfig, PLOT_IDS["robustness"]),
            _robustness_note(scenario) + ("" if rob is None else _notes(dict(rob.notes))),
        )
    )

    pareto_html = _pareto_section(scenario, plans)
    sections.append(_section("pareto", "Move time against robustness", pareto_html))
    if scenario.vessel.moves and shown == "payload":
        sections.append(
            _section(
                "vessel",
                "On the moving vessel",
                "<p>The closed-loop comparison runs a line method's straight TCP line. This "
                "payload plan was designed in the world frame on the moving vessel; its check "
                "is the 3-D replay of its joint references and winch (metrics above) and "
                "MuJoCo on the moving vessel (<code>antiswing validate</code>).</p>",
            )
        )
    elif scenario.vessel.moves:
        from antiswing.outputs.vessel_section import vessel_section

        own_plan = own if isinstance(own, Plan) else None
        sections.append(
            _section("vessel", "On the moving vessel", vessel_section(scenario, own_plan))
        )

    anim_plan = own if isinstance(own, Plan) else next(iter(ok.values()), None)
    if anim_plan is not None:
        afig = fig_animation(scenario, anim_plan)
        note = "Press play; drag to rotate. The crane is drawn through its joint points."
        if anim_plan is not own:
            note += f" {esc(shown)} failed; showing {esc(anim_plan.method)}."
    else:
        afig, note = empty("Animation", "no method could plan this move"), ""
    sections.append(_section("animation", "3-D animation", div(afig, PLOT_IDS["animation"]), note))

    if validation is not None:
        from antiswing.checks.validation import ValidationResult

        body = (
            _validation_section(validation)
            if isinstance(validation, ValidationResult)  # a line plan on a still base
            else _other_check_section(validation)
        )
        sections.append(_section("validation", f"MuJoCo check ({shown})", body))

    nav = " ".join(
        f'<a href="#{k}">{esc(k)}</a>'
        for k in ("scenario", "metrics", "motion", "swing", "joints", "learning", "robustness")
        + ("animation",)
        + (("validation",) if validation is not None else ())
    )
    sc = scenario
    lead = f"crane <code>{esc(sc.crane.name)}</code>, {esc(_move_text(sc, path))}, cable "
    lead += f"{sc.cable_length:g} m, method <b>{esc(shown)}</b>"
    title = f"antiswing report: {sc.name}"
    return (
        "<!DOCTYPE html>\n"
        '<html lang="en">\n<head>\n<meta charset="utf-8">\n'
        '<meta name="viewport" content="width=device-width, initial-scale=1">\n'
        f"<title>{esc(title)}</title>\n<style>{_CSS}</style>\n"
        "</head>\n<body>\n<main>\n"
        f'<h1>{esc(title)}</h1>\n<p class="lead">{lead}</p>\n<nav>{nav}</nav>\n'
        + "\n".join(sections)
        + "\n</main>\n"
        + plotly_scripts()
        + "</body>\n</html>\n"
    )


def write_report(
    scenario: Scenario,
    out_dir: str | Path,
    *,
    method: Method | None = None,
    validation: Check | None = None,
    robustness_result: RobustnessResult | None = None,
) -> Path:
    """Write :func:`build_report` to ``out_dir/report.html`` atomically.

    Parameters
    ----------
    scenario : Scenario
    out_dir : str or Path
        Created if missing.
    method, validation, robustness_result
        As for :func:`build_report`.

    Returns
    -------
    Path
        The written file.
    """
    page = build_report(
        scenario, method=method, validation=validation, robustness_result=robustness_result
    )
    path = Path(out_dir) / REPORT_NAME
    atomic_write(path, page.encode("utf-8"))
    return path
