"""The report's tables: every method's metrics or its error, in one table."""

from __future__ import annotations

import html
from pathlib import Path

from antiswing.errors import AntiswingError
from antiswing.outputs.report import PLOT_IDS, build_report
from antiswing.planning.planner import METHODS, plan
from antiswing.planning.scenario import load_scenario

PAPER = Path(__file__).resolve().parents[3] / "examples" / "paper.toml"


def test_method_errors_are_shown_in_their_column() -> None:
    # 3 m in 2 s: paper breaks the acceleration limit, exact and robust are infeasible
    sc = load_scenario(PAPER, ["move.duration=2.0"])
    errors: dict[str, AntiswingError] = {}
    for m in METHODS:
        try:
            plan(sc, m)
        except AntiswingError as e:
            errors[m] = e
    assert set(errors) == {"paper", "exact", "robust"}
    page = build_report(sc)
    metrics = page[page.index('<section id="metrics">') :]
    metrics = metrics[: metrics.index("</section>")]
    for name, err in errors.items():
        assert html.escape(f"{type(err).__name__}: {err}") in metrics, name
    assert metrics.count(">error</td>") == len(errors)
    assert '<th class="selected">paper *</th>' in metrics
    # the scenario's method (paper) failed: its sections say so, every plot div is still there
    for key in ("motion", "swing", "joints", "learning", "robustness", "animation"):
        assert f'id="{PLOT_IDS[key]}"' in page
    assert "showing quintic" in page
