"""Tests of antiswing.checks.pareto and ``antiswing pareto``: move time against worst residual
swing over the band, the shapers against the robust family."""

from __future__ import annotations

import csv
import io
import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from antiswing.checks.pareto import CSV_COLUMNS, ParetoResult, pareto
from antiswing.checks.robustness import replay_residual_swing
from antiswing.cli import main as cli_main
from antiswing.errors import AntiswingError
from antiswing.planning.planner import plan, plan_line
from antiswing.planning.scenario import load_scenario
from antiswing.planning.shortest import shortest_line_duration

PAPER = str(Path(__file__).resolve().parents[2] / "examples" / "paper.toml")


@pytest.fixture(scope="module")
def result() -> ParetoResult:
    return pareto(load_scenario(PAPER), family_points=3)


def test_every_shaper_is_dominated_by_a_robust_point(result: ParetoResult) -> None:
    shapers = [p for p in result.points if p.method in ("zv", "zvd", "ei")]
    assert [p.method for p in shapers] == ["zv", "zvd", "ei"]
    for p in shapers:
        best = result.best_robust_within(p.motion_end_s)
        assert best is not None
        assert best.motion_end_s <= p.motion_end_s
        assert best.worst_residual_deg <= p.worst_residual_deg


def test_points_are_the_robustness_replay(result: ParetoResult) -> None:
    """The worst residual is the robustness study's replay over the band, here recomputed."""
    sc = load_scenario(PAPER)
    zv = next(p for p in result.points if p.method == "zv")
    lp = plan_line(sc.line_problem(), "zv")
    lengths = np.linspace(0.9, 1.1, 21)
    res = [math.degrees(replay_residual_swing(lp, float(L))) for L in lengths]
    assert zv.worst_residual_deg == pytest.approx(max(res), rel=1e-12)
    assert zv.residual_short_deg == pytest.approx(res[0], rel=1e-12)
    assert zv.residual_long_deg == pytest.approx(res[-1], rel=1e-12)
    assert zv.motion_end_s == pytest.approx(lp.motion_end_s)


def test_family_spans_shortest_to_longest_shaper(result: ParetoResult) -> None:
    fam = result.family()
    times = [p.motion_end_s for p in fam]
    assert times == sorted(times)
    assert times[0] == pytest.approx(result.shortest_robust_s)
    longest = max(p.motion_end_s for p in result.points if p.method in ("zv", "zvd", "ei"))
    assert times[-1] == pytest.approx(longest)
    for p in fam:  # at nominal the robust plans meet the objective's swing
        assert p.residual_nominal_deg < 0.01


def test_csv_markdown_and_plot(result: ParetoResult) -> None:
    rows = list(csv.reader(io.StringIO(result.to_csv())))
    assert tuple(rows[0]) == CSV_COLUMNS
    assert len(rows) == 1 + len(result.points)
    assert {r[0] for r in rows[1:]} == {"zv", "zvd", "ei", "exact", "quintic", "robust"}
    md = result.to_markdown().splitlines()
    assert md[0].startswith("| method | T_f s | total time s | worst over +-10 % deg")
    assert len(md) == 2 + len(result.points)
    fig = result.plot()
    ax = fig.axes[0]
    assert ax.get_yscale() == "log"
    assert "robust (minimax)" in [t.get_text() for t in ax.get_legend().get_texts()]


@pytest.mark.parametrize("tol", [-0.1, 0.6, math.nan])
def test_bad_tolerance(tol: float) -> None:
    with pytest.raises(AntiswingError, match="tolerance must be in"):
        pareto(load_scenario(PAPER), tolerance=tol)


def test_unknown_method() -> None:
    with pytest.raises(AntiswingError, match="pareto compares"):
        pareto(load_scenario(PAPER), methods=["paper"])


def test_cli_writes_csv_and_png(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "p"
    code = cli_main(["pareto", PAPER, "--methods", "zv", "--tolerance", "0.05", "--out", str(out)])
    assert code == 0
    assert sorted(f.name for f in out.iterdir()) == ["pareto.csv", "pareto.png"]
    text = (out / "pareto.csv").read_text()
    assert text.splitlines()[0] == ",".join(CSV_COLUMNS)
    assert ": pareto.csv, pareto.png" in capsys.readouterr().out  # every file, by name


@pytest.mark.parametrize("tol", ["-0.1", "0.51"])
def test_cli_bad_tolerance_exit_2_nothing_written(
    tol: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "p"
    assert cli_main(["pareto", PAPER, "--tolerance", tol, "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1
    assert "--tolerance must be in [0, 0.5]" in err
    assert not out.exists()


def test_the_robust_family_keeps_the_scenarios_damping_range(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """pareto sets the band's tolerance and keeps the rest of ``planner.robust`` (the damping
    range of the design): it rebuilt the parameters from the tolerance alone."""
    import antiswing.checks.pareto as mod

    seen = []

    def spy(scenario, method):  # type: ignore[no-untyped-def]
        seen.append((method, scenario.robust))
        return plan(scenario, method)

    monkeypatch.setattr(mod, "plan", spy)
    sc = load_scenario(PAPER, ["planner.robust.damping=[0.0, 0.05]", "move.duration=4.0"])
    pareto(sc, tolerance=0.05, methods=["zv"], family_points=2)
    robust = [p for m, p in seen if m == "robust"]
    assert robust
    assert all(p.tolerance == 0.05 and p.damping == (0.0, 0.05) for p in robust)


def test_every_point_of_the_front_plans() -> None:
    """offshore: robust on the line alone would start at 5.35 s, which breaks the crane's joint
    limits; the front starts at the shortest duration within every limit, 14.41 s, and each
    point's duration plans with its method."""
    sc = load_scenario(str(Path(PAPER).with_name("offshore.toml")))
    res = pareto(sc, methods=["zv", "quintic"], family_points=2)
    assert res.shortest_robust_s == pytest.approx(14.41, abs=0.01)
    assert res.shortest_robust_s == shortest_line_duration(sc, "robust")[0]
    fam = res.family()
    assert fam[0].duration_s == res.shortest_robust_s
    assert [p.method for p in res.points] == ["zv", "quintic"] + ["robust"] * len(fam)
    for p in res.points:
        at = replace(sc, duration=p.duration_s, robust=replace(sc.robust, tolerance=0.1))
        assert plan(at, p.method).line.motion_end_s == pytest.approx(p.motion_end_s)
    with pytest.raises(AntiswingError, match="joint"):  # the line's shortest: not plannable
        plan(replace(sc, duration=5.35), "robust")


def test_a_design_that_breaks_a_limit_is_not_on_the_front() -> None:
    """paper with a slow slew: quintic at 3 s breaks its speed limit; it is reported as failed
    and is not a point."""
    sc = load_scenario(PAPER, ["crane.qd_max_deg_s=[50, 120, 120]"])
    with pytest.raises(AntiswingError, match="slew"):
        plan(sc, "quintic")
    res = pareto(sc, methods=["quintic", "zvd"], family_points=2)
    assert "quintic" in res.failed
    assert "quintic" not in {p.method for p in res.points}
    for p in res.points:
        plan(replace(sc, duration=p.duration_s, robust=replace(sc.robust, tolerance=0.1)), p.method)
