"""The vessel section: docs/vessel.md's closed-loop table is what its command prints now, and
the report's HTML section holds the three cases and a figure."""

from __future__ import annotations

from pathlib import Path

from antiswing.outputs.vessel_section import closed_loop_table, limits_table, vessel_section
from antiswing.planning.scenario import load_scenario

REPO = Path(__file__).resolve().parents[2]


def test_docs_table_is_current() -> None:
    paths = [str(REPO / "examples" / f) for f in ("stewart.toml", "north-sea.toml")]
    docs = (REPO / "docs" / "vessel.md").read_text()
    assert closed_loop_table(paths) in docs
    limits = limits_table(paths[1])
    assert "slew" in limits
    assert all(line in docs for line in limits.splitlines())


def test_html_section_shows_the_three_cases() -> None:
    sc = load_scenario(REPO / "examples" / "stewart.toml", ["control.hold_s=2"])
    out = vessel_section(sc)
    for case in ("no compensation", "feedforward", "feedforward + feedback"):
        assert f"<td>{case}</td>" in out
    assert "data:image/png;base64," in out
    assert vessel_section(load_scenario(REPO / "examples" / "paper.toml")) == ""


def test_html_section_runs_the_scenarios_latency_under_the_reports_one_heading() -> None:
    """The section ran a fixed 50 ms whatever ``control.latency_s`` said, and brought its own
    heading ("On a moving vessel") under the report's ("On the moving vessel")."""
    sc = load_scenario(
        REPO / "examples" / "stewart.toml", ["control.hold_s=2", "control.latency_s=0.12"]
    )
    out = vessel_section(sc)
    assert out.count("<td>120 ms latency, noise 2 mm / 0.01 deg / 0.05 deg</td>") == 3
    assert "50 ms latency" not in out
    assert "<h2" not in out
    assert "<section" not in out


def test_report_of_a_payload_plan_on_a_vessel_says_where_it_is_checked() -> None:
    """The closed loop runs a straight TCP line: for a payload plan it showed 0.56 m of payload
    error and 32 deg of swing that the plan does not have; the report now says where a payload
    plan is checked instead (its replay and MuJoCo)."""
    from antiswing.outputs.report.page import build_report

    sc = load_scenario(
        REPO / "examples" / "stewart.toml",
        ["control.hold_s=2", 'planner.method="payload"', "move.duration=6"],
    )
    html = build_report(sc)
    vessel = html[html.index('<section id="vessel">') :]
    vessel = vessel[: vessel.index("</section>")]
    assert "antiswing validate" in vessel
    assert "<td>no compensation</td>" not in vessel
