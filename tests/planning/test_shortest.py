"""``move.duration = "shortest"`` for the line methods: every limit at once, and which binds."""

from __future__ import annotations

import re
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from antiswing.errors import AntiswingError, InfeasibleDurationError
from antiswing.planning.planner import plan, shortest_feasible_duration
from antiswing.planning.scenario import load_scenario
from antiswing.planning.shortest import line_violations

PAPER = str(Path(__file__).resolve().parents[2] / "examples" / "paper.toml")
OFFSHORE = str(Path(__file__).resolve().parents[2] / "examples" / "offshore.toml")


def test_exact_shortest_is_the_line_bound_on_the_papers_case() -> None:
    sc = load_scenario(PAPER, ["move.duration='shortest'", "planner.method='exact'"])
    p = plan(sc)
    assert p.metrics.duration_s == pytest.approx(shortest_feasible_duration(sc.line_problem()))
    assert p.metrics.binding_limit == "no_reversal"
    assert p.success


@pytest.mark.parametrize("method", ["quintic", "zvd", "exact"])
def test_shortest_meets_every_limit_and_a_little_less_does_not(method: str) -> None:
    sc = load_scenario(OFFSHORE, ["move.duration='shortest'", f"planner.method='{method}'"])
    p = plan(sc)
    best, limit = p.metrics.duration_s, p.metrics.binding_limit
    assert limit is not None
    assert limit.startswith("joint_")  # the offshore crane's slow joints bind
    assert not line_violations(replace(sc, duration=best), method)
    short = line_violations(replace(sc, duration=best - 0.01), method)
    assert limit in [v.limit for v in short]
    fixed = load_scenario(OFFSHORE, [f"move.duration={0.8 * best}", f"planner.method='{method}'"])
    with pytest.raises(InfeasibleDurationError) as e:
        plan(fixed)
    assert e.value.shortest_feasible_s == pytest.approx(best)
    assert f"bound by {limit}" in str(e.value)


def test_max_swing_limit_binds() -> None:
    sc = load_scenario(
        PAPER, ["move.duration='shortest'", "planner.method='exact'", "limits.max_swing_deg=5"]
    )
    p = plan(sc)
    assert p.metrics.binding_limit == "max_swing"
    assert p.metrics.max_swing_deg <= 5.0
    assert p.metrics.duration_s > 2.259


def test_paper_has_no_shortest_duration() -> None:
    sc = load_scenario(PAPER, ["move.duration='shortest'"])
    with pytest.raises(AntiswingError, match="not defined for the paper method"):
        plan(sc)


def test_remembered_searches_once_per_scenario_but_its_duration(searches: list[Any]) -> None:
    from antiswing.planning.shortest import remembered_searches, shortest_line_duration

    calls = searches
    sc = load_scenario(PAPER, ["planner.method='exact'", "payload.cable_length=2.0"])
    alone = [shortest_line_duration(replace(sc, duration=T), "exact") for T in (2.5, 2.6)]
    assert len(calls) == 2  # outside the block: nothing remembered
    calls.clear()
    with remembered_searches():
        inside = [shortest_line_duration(replace(sc, duration=T), "exact") for T in (2.5, 2.6)]
        other = shortest_line_duration(replace(sc, cable_length=1.5), "exact")
        finer = shortest_line_duration(sc, "exact", resolution=1e-2)
    assert inside == alone  # the same result, searched once
    assert [sc.duration for sc in calls] == [2.5, 3.0, 3.0]  # other cable, resolution: own
    assert other[0] < alone[0][0]  # a shorter cable swings faster: a shorter move
    assert finer[0] == pytest.approx(round(finer[0], 2), abs=1e-12)  # its own resolution
    calls.clear()
    shortest_line_duration(sc, "exact")
    assert [sc.duration for sc in calls] == [3.0]  # the block's memory is gone with it


def test_value_key_tells_apart_what_plans_differently() -> None:
    from antiswing.planning.memo import _NoKey, value_key

    keys = [value_key(v) for v in (1, 1.0, True, 0.0, -0.0, "1", None, np.float64(1.0))]
    assert len(set(keys)) == len(keys)
    a = np.array([1.0, 2.0])
    assert value_key(a) == value_key(a.copy()) != value_key(np.array([1.0, 2.0 + 1e-16 * 4]))
    assert value_key(a) != value_key(a.astype(np.float32))
    sc = load_scenario(PAPER)
    assert value_key(sc, ("duration", "raw")) == value_key(
        replace(sc, duration=9.0), ("duration", "raw")
    )
    assert value_key(sc, ("duration", "raw")) != value_key(
        replace(sc, damping=1e-12), ("duration", "raw")
    )
    with pytest.raises(_NoKey):
        value_key(object())
    with pytest.raises(_NoKey):
        value_key(np.array([object()]))


def test_a_search_tries_each_duration_once(monkeypatch: Any) -> None:
    import antiswing.planning.shortest as shortest_mod
    from antiswing.planning.shortest import shortest_line_duration

    tried: list[float] = []
    check = shortest_mod.line_violations

    def counted(sc: Any, method: Any) -> Any:
        tried.append(sc.duration)
        return check(sc, method)

    monkeypatch.setattr(shortest_mod, "line_violations", counted)
    sc = load_scenario(PAPER, ["planner.method='exact'"])
    assert shortest_line_duration(sc, "exact")[0] == pytest.approx(2.259)  # the paper, 1 m
    assert len(tried) == len(set(tried)) > 10  # halving began where doubling had been


@pytest.mark.parametrize("method", ["quintic", "payload"])
def test_a_signal_stops_a_shortest_duration_search_at_its_next_try(
    method: str, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Each duration a search tries is a safe point: one SIGTERM (as from `timeout`) stopped a
    `robust` search only after it had tried every duration up to 600 s (over 10 minutes)."""
    import os
    import signal

    import antiswing.planning.payload_path as pp
    import antiswing.planning.shortest as sh
    from antiswing.progress import Interrupted, deferred_interrupts

    tries: list[float] = []
    monkeypatch.setattr(sh, "line_violations", lambda sc, m: tries.append(sc.duration) or [])
    real = pp.limit_violations
    monkeypatch.setattr(pp, "limit_violations", lambda *a: tries.append(1.0) or real(*a))
    sc = load_scenario(PAPER, [f'planner.method="{method}"', 'move.duration="shortest"'])

    def signalled_plan() -> None:
        with deferred_interrupts():
            os.kill(os.getpid(), signal.SIGTERM)
            plan(sc)

    with pytest.raises(Interrupted):
        signalled_plan()
    assert tries == []


def test_the_shortest_duration_holds_where_feasibility_is_not_monotone_at_its_edge(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """robust through TCP waypoints met its limits between 2.003 and 2.004 s but not at 2.004 s,
    the bisection's result rounded up, so `move.duration = "shortest"` was refused as too short;
    the result is now checked and stepped up to the next duration that holds."""
    import antiswing.planning.shortest as sh
    from antiswing.planning.memo import Violation

    def fake(sc: Any, method: str) -> list[Violation]:
        T = sc.duration
        on_grid = abs(T * 1e3 - round(T * 1e3)) < 1e-6  # a whole number of ms
        fails = T < 1.9985 or (on_grid and 1.9995 < T < 2.0035)  # 2.000-2.003 s fail
        return [Violation("max_accel", f"too short at {T}")] if fails else []

    monkeypatch.setattr(sh, "line_violations", fake)
    best, limit = sh.shortest_line_duration(load_scenario(PAPER), "quintic")
    assert best == pytest.approx(2.004)
    assert not fake(replace(load_scenario(PAPER), duration=best), "quintic")
    assert limit == "max_accel"


def test_the_bisection_checks_its_rounded_result() -> None:
    """Every shortest-duration search (line methods, TCP waypoints, payload paths) ends in
    :func:`bisect_shortest`: where feasibility is not monotone at its edge, or the rounding
    lands below the bisection's feasible end, the rounded result is stepped up until it holds."""
    from antiswing.planning.memo import bisect_shortest

    def feasible(T: float) -> bool:  # above 1.2345 s, but not at 1.235 s and 1.236 s
        k = round(T / 1e-3)
        return T > 1.2345 and not (k in (1235, 1236) and abs(T - k * 1e-3) < 1e-12)

    got, infeasible = bisect_shortest(feasible, 1.0, 2.0, 1e-3)
    assert feasible(got)
    assert got == pytest.approx(1.237, abs=1e-12)
    assert infeasible == pytest.approx(1.236, abs=1e-12)  # where the binding limit shows
    assert not feasible(infeasible)
    shortest, infeasible = bisect_shortest(lambda T: T >= 1.5, 1.0, 2.0, 1e-3)
    assert shortest == pytest.approx(1.5, abs=1e-12)
    assert 1.499 <= infeasible < 1.5


def test_a_too_short_plan_searches_once(monkeypatch: pytest.MonkeyPatch) -> None:
    """plan() answers a too-short ``exact`` or ``robust`` plan with one search, with every
    limit; the line's own search (without the joint limits), whose result it did not use, is
    not run as well."""
    import antiswing.planning.line_plan as line_plan
    import antiswing.planning.planner as planner

    line_searches = []
    original = line_plan.shortest_feasible_duration

    def counted(*args: Any, **kwargs: Any) -> float:
        line_searches.append(args)
        return original(*args, **kwargs)

    monkeypatch.setattr(line_plan, "shortest_feasible_duration", counted)
    sc = load_scenario(PAPER, ["move.duration=2"])
    with pytest.raises(InfeasibleDurationError, match=r"shortest feasible duration is 2\.259 s"):
        planner.plan(sc, "exact")
    assert line_searches == []
    # plan_line alone still names the line's shortest duration
    with pytest.raises(InfeasibleDurationError, match=r"the shortest feasible duration is 2\.259"):
        planner.plan_line(sc.line_problem(), "exact", rate_hz=sc.rate_hz)
    assert len(line_searches) == 1


NORTH_SEA = str(Path(__file__).resolve().parents[2] / "examples" / "north-sea.toml")


def north_sea_lift(hs_m: float, duration: str) -> Any:
    """The newcomer's lift: ``examples/north-sea.toml``'s 15 m move as a ``payload`` plan,
    compensated (feedforward), in a sea of ``hs_m`` (20 Hz output, to keep the test short)."""
    return load_scenario(
        NORTH_SEA,
        [f"vessel.sea.hs_m={hs_m}", "planner.method='payload'", "output.rate_hz=20",
         f"move.duration={duration}"],
    )  # fmt: skip


def test_the_shortest_move_at_sea_plans_and_097_of_it_is_refused_naming_it() -> None:
    """In a sea of Hs 3.5 m the 600 s try meets a wave peak that drives the jib above its speed
    limit, and the search that began there refused a move that 15, 20 and 30 s plan ("no
    duration up to 600 s meets the limits: joint jib reaches speed 14.72 deg/s"). It searches
    up from the lower bound now: the shortest move plans, and 0.97 of it is refused as too short
    with its own numbers."""
    from antiswing.planning.payload_path import limit_violations, payload_limits_of, references_of

    best = plan(north_sea_lift(3.5, "'shortest'"))
    T, limit = best.metrics.duration_s, best.metrics.binding_limit
    assert limit is not None
    assert limit.startswith("joint_")
    assert best.success
    short = north_sea_lift(3.5, f"{0.97 * T}")
    with pytest.raises(InfeasibleDurationError) as e:
        plan(short)
    assert e.value.shortest_feasible_s == pytest.approx(T)
    assert f"duration {0.97 * T:g} s is too short for the payload method (" in str(e.value)
    assert f"the shortest feasible duration is {T:.3f} s, bound by {limit}" in str(e.value)
    assert best.payload_move is not None
    there = limit_violations(
        short.crane, best.payload_move.with_duration(short.duration), short.q_start,
        payload_limits_of(short), short.rate_hz, references_of(short),
    )[0]  # fmt: skip
    assert limit in [v.limit for v in there]
    assert there[0].message in str(e.value)  # the numbers of 0.97 T*, not of another try


def test_a_refusal_names_the_numbers_of_the_duration_asked_for() -> None:
    """In a sea of Hs 4.5 m the 20 s lift breaks the slew's speed limit (the vessel's motion
    sets it); it was refused quoting the 600 s try's boom acceleration ("no duration up to 600 s
    meets the limits: joint boom reaches acceleration 10.07 deg/s^2")."""
    from antiswing.errors import LimitViolationError
    from antiswing.planning.payload_path import (
        PayloadMove,
        limit_violations,
        payload_limits_of,
        payload_path_of,
        references_of,
    )

    sc = north_sea_lift(4.5, "20.0")
    move = PayloadMove(payload_path_of(sc), sc.duration, sc.cable_length, 0.0, sc.gravity)
    lim, refs = payload_limits_of(sc), references_of(sc)
    there = limit_violations(sc.crane, move, sc.q_start, lim, sc.rate_hz, refs)[0]
    assert there  # the 20 s move breaks a limit
    with pytest.raises(LimitViolationError) as e:
        plan(sc)
    assert str(e.value).startswith(there[0].message)
    assert "600 s" not in str(e.value)


@pytest.mark.parametrize("method", ["exact", "payload"])
def test_the_line_methods_and_payload_word_a_too_short_move_alike(method: str) -> None:
    sc = load_scenario(PAPER, [f"planner.method='{method}'", "move.duration=1.0"])
    with pytest.raises(InfeasibleDurationError) as e:
        plan(sc)
    assert re.fullmatch(
        rf"duration 1 s is too short for the {method} method \(.+\); the shortest feasible "
        r"duration is \d+\.\d{3} s, bound by [a-z_]+",
        str(e.value),
    ), str(e.value)


def test_the_payload_search_is_the_line_methods_search(monkeypatch: pytest.MonkeyPatch) -> None:
    """``payload`` searches as the line methods do (memo.search_shortest): up from its lower
    bound, each duration tried once; it no longer starts with a 600 s try, nor tries the
    durations next to its result twice."""
    import antiswing.planning.payload_path as pp

    tried: list[float] = []
    real = pp.limit_violations

    def counted(crane: Any, move: Any, *args: Any) -> Any:
        tried.append(move.duration)
        return real(crane, move, *args)

    monkeypatch.setattr(pp, "limit_violations", counted)
    p = plan(load_scenario(PAPER, ["planner.method='payload'", "move.duration='shortest'"]))
    assert tried
    assert len(tried) == len(set(tried))
    assert max(tried) < 600.0
    assert p.metrics.duration_s in tried


def test_a_geometry_error_says_what_it_is_without_a_duration_prefix() -> None:
    """A 170 deg payload slew from -50 deg takes the slew joint out of its range at any
    duration: it was refused as "no duration up to 600 s meets the limits: joint slew moves
    over ..."; it is the joint's range, said as the asked duration's check says it."""
    from antiswing.errors import LimitViolationError
    from antiswing.planning.payload_path import (
        PayloadMove,
        limit_violations,
        payload_limits_of,
        payload_path_of,
        references_of,
    )

    sc = load_scenario(
        PAPER,
        ["planner.method='payload'", "move.path='arc'", "move.slew_deg=170", "move.duration=6"],
    )
    move = PayloadMove(payload_path_of(sc), sc.duration, sc.cable_length, 0.0, sc.gravity)
    there = limit_violations(
        sc.crane, move, sc.q_start, payload_limits_of(sc), sc.rate_hz, references_of(sc)
    )[0]
    assert [v.limit for v in there] == ["joint_slew_range"]
    with pytest.raises(LimitViolationError) as e:
        plan(sc)
    assert str(e.value) == there[0].message
    assert "outside its range" in str(e.value)
