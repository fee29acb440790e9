"""Tests of antiswing.planning.minimax: the robust method's minimax design over a cable band.

The judge is an independent replay: scipy's ``solve_ivp`` (DOP853) integrates the nonlinear
pendulum of the true cable length driven by the plan's ``s''`` (linear interpolation of its half
step samples), and the residual swing amplitude after the motion is read from the free
pendulum's energy. Neither the planner's RK4 nor its own residual figures are used.
"""

from __future__ import annotations

import math
import os
import subprocess
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from numpy.typing import NDArray
from scipy.integrate import solve_ivp
from scipy.interpolate import CubicSpline

from antiswing.cli import main
from antiswing.errors import InfeasibleDurationError
from antiswing.models.payload import Pendulum
from antiswing.planning.flatness import solve_flat_move
from antiswing.planning.highs_lp import LinearProgram
from antiswing.planning.minimax import (
    RobustParams,
    _legendre_series,
    _sdd_and_gradient,
    band_end_states,
    cut_rows,
    predict_rows,
    sample_basis,
)
from antiswing.planning.minimax_slp import _Design, solve_minimax_move
from antiswing.planning.planner import LinePlan, LineProblem, plan_line
from antiswing.planning.scenario import load_scenario

FloatArray = NDArray[np.float64]
EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
PAPER = str(EXAMPLES / "paper.toml")
OFFSHORE = str(EXAMPLES / "offshore.toml")
SHAPERS = ("zv", "zvd", "ei")
#: Cable lengths of the +-10 % band the independent judge replays on.
BAND = np.linspace(0.9, 1.1, 11)


def _ivp_final_states(
    lp: LinePlan, lengths: FloatArray, damping: FloatArray | None = None
) -> FloatArray:
    """``(s, s', th, th')`` at the end of the plan's motion for pendulums of each of ``lengths``
    (m) (and damping ratios ``damping``, default the plan's payload's) driven open loop by the
    plan's ``s''`` (a cubic spline through its half-step samples), all in one scipy DOP853
    integration; shape (J, 4)."""
    pend = lp.problem.pendulum
    g, phi = pend.g, pend.elevation
    L = np.asarray(lengths, dtype=float)
    zeta = pend.damping_ratio if damping is None else np.asarray(damping, dtype=float)
    c = 2 * zeta * np.sqrt(g / L)
    t_half = np.arange(lp.sdd_half.size) * (lp.dt / 2)
    accel = CubicSpline(t_half, lp.sdd_half)

    def rhs(t: float, x: FloatArray) -> FloatArray:
        a = float(accel(t))
        th, thd = x[2::4], x[3::4]
        out = np.empty_like(x)
        out[0::4] = x[1::4]
        out[1::4] = a
        out[2::4] = thd
        out[3::4] = -c * thd - (a * np.cos(th - phi) + g * np.sin(th)) / L
        return out

    sol = solve_ivp(
        rhs,
        (0.0, float(t_half[-1])),
        np.zeros(4 * L.size),
        method="DOP853",
        rtol=1e-9,
        atol=1e-12,
    )
    assert sol.success
    return np.asarray(sol.y[:, -1]).reshape(L.size, 4)


def _amplitude(cable_length: float, g: float, th: float, thd: float) -> float:
    """Amplitude (rad) of the free pendulum from its energy."""
    e = cable_length * thd**2 / (2 * g) + 1 - math.cos(th)
    return math.acos(max(-1.0, 1 - e))


def _worst_deg(lp: LinePlan) -> float:
    """The independent judge: the largest residual swing (deg) over the +-10 % band."""
    l0, g = lp.problem.pendulum.cable_length, lp.problem.pendulum.g
    lengths = BAND * l0
    x = _ivp_final_states(lp, lengths)
    return math.degrees(
        max(_amplitude(L, g, xi[2], xi[3]) for L, xi in zip(lengths, x, strict=True))
    )


def _check_robust_beats_shapers(problem: LineProblem) -> None:
    for kind in SHAPERS:
        shaped = plan_line(problem, kind)  # type: ignore[arg-type]
        total = shaped.motion_end_s
        robust = plan_line(replace(problem, duration=total), "robust")
        assert robust.motion_end_s <= total + 1e-12
        w_shaped, w_robust = _worst_deg(shaped), _worst_deg(robust)
        assert w_robust <= w_shaped, (kind, total, w_robust, w_shaped)
        _check_objective_and_limits(robust)


def _check_objective_and_limits(lp: LinePlan) -> None:
    """At nominal: position < 1 mm, speed < 1 mm/s at T_f, residual < 0.01 deg; the limits."""
    pb = lp.problem
    x = _ivp_final_states(lp, np.array([pb.pendulum.cable_length]))[0]
    assert abs(x[0] - pb.distance) < 1e-3
    assert abs(x[1]) < 1e-3
    assert math.degrees(_amplitude(pb.pendulum.cable_length, pb.pendulum.g, x[2], x[3])) < 0.01
    assert float(np.abs(lp.sdd_half).max()) <= pb.accel_limit
    assert float(lp.sd.min()) >= -1e-9


@pytest.mark.parametrize("path", [PAPER, OFFSHORE], ids=["paper", "offshore"])
def test_robust_beats_every_shaper_at_its_total_time(path: str) -> None:
    """For each of ZV, ZVD and EI, the robust plan of the shaper's total move time leaves at most
    the shaper's worst residual swing over +-10 % cable error (independent replay)."""
    _check_robust_beats_shapers(load_scenario(path).line_problem())


@settings(
    max_examples=4,
    deadline=None,
    derandomize=True,
    suppress_health_check=[HealthCheck.too_slow],
)
@given(
    cable=st.floats(0.5, 10.0),
    distance=st.floats(0.5, 10.0),
    periods=st.floats(0.6, 2.0),
)
def test_robust_beats_every_shaper_on_random_cases(
    cable: float, distance: float, periods: float
) -> None:
    """Random cables 0.5-10 m and moves the limits allow (the quintic within g / 2)."""
    pend = Pendulum(cable)
    duration = periods * pend.period
    duration = max(duration, math.sqrt(5.78 * distance / (0.5 * pend.g)))
    _check_robust_beats_shapers(LineProblem(pend, distance, duration))


def test_the_first_order_design_loses_to_zvd_where_the_minimax_wins() -> None:
    """The issue's case (1.7 m cable, 2.5 m in 3 s): with tolerance 0 (today's first-order
    design) the claim fails at ZVD's total time; the minimax meets it."""
    problem = LineProblem(Pendulum(1.7), 2.5, 3.0)
    zvd = plan_line(problem, "zvd")
    at = replace(problem, duration=zvd.motion_end_s)
    first = plan_line(replace(at, robust=RobustParams(tolerance=0.0)), "robust")
    mini = plan_line(at, "robust")
    w_zvd, w_first, w_mini = _worst_deg(zvd), _worst_deg(first), _worst_deg(mini)
    assert w_first > w_zvd
    assert w_mini < w_zvd


def test_tolerance_zero_is_todays_first_order_design() -> None:
    problem = LineProblem(Pendulum(1.0), 3.0, 3.2, robust=RobustParams(tolerance=0.0))
    lp = plan_line(problem, "robust")
    move = solve_flat_move(problem.pendulum, 3.0, 3.2, robust=True)
    t = np.arange(lp.sdd_half.size) * (lp.dt / 2)
    np.testing.assert_array_equal(lp.sdd_half, move.acceleration(t))


def test_minimax_lowers_the_worst_residual_of_the_first_order_design() -> None:
    pend = Pendulum(1.0)
    first = plan_line(LineProblem(pend, 3.0, 3.5, robust=RobustParams(tolerance=0.0)), "robust")
    mini = plan_line(LineProblem(pend, 3.0, 3.5), "robust")
    assert _worst_deg(mini) < 0.75 * _worst_deg(first)


def test_the_design_residuals_agree_with_the_independent_replay() -> None:
    pend = Pendulum(2.0, damping_ratio=0.02, elevation=math.radians(10.0))
    move = solve_minimax_move(pend, 4.0, 6.0, 9.81)
    assert move.success
    assert move.residual < 1e-9
    lp = plan_line(LineProblem(pend, 4.0, 6.0), "robust")
    states = _ivp_final_states(lp, move.cable_lengths)
    for L, amp, x in zip(move.cable_lengths, move.residual_swing, states, strict=True):
        # the design model's RK4 takes 200 steps; damping lowers the free swing's energy
        # amplitude only after the move, so at T both are the same amplitude
        w = math.sqrt(pend.g / L)
        assert math.hypot(x[2], x[3] / w) == pytest.approx(amp, rel=2e-2, abs=1e-7)


def test_variational_gradient_matches_central_differences() -> None:
    pend = Pendulum(1.3, damping_ratio=0.05, elevation=math.radians(-15.0))
    K, n, T = 6, 300, 4.0
    half = sample_basis(K, T, np.linspace(0.0, 1.0, 2 * n + 1))
    rng = np.random.default_rng(1)
    c = 0.2 * rng.standard_normal(K)
    lengths = np.array([1.1, 1.5])
    z, g, phi = pend.damping_ratio, pend.g, pend.elevation

    def end(c: FloatArray) -> FloatArray:
        u, du = _sdd_and_gradient(pend, c, half)
        return np.asarray(band_end_states(u, du, lengths, z, g, phi, T / n)[0])

    u, du = _sdd_and_gradient(pend, c, half)
    _, jac = band_end_states(u, du, lengths, z, g, phi, T / n)
    h = 1e-6
    for k in range(K):
        e = np.zeros(K)
        e[k] = h
        fd = (end(c + e) - end(c - e)) / (2 * h)
        np.testing.assert_allclose(jac[:, :, k], fd, rtol=1e-5, atol=1e-9)
    # and the sdd gradient against central differences too
    for k in range(K):
        e = np.zeros(K)
        e[k] = h
        fd = _sdd_and_gradient(pend, c + e, half)[0] - _sdd_and_gradient(pend, c - e, half)[0]
        np.testing.assert_allclose(du[k], fd / (2 * h), rtol=1e-6, atol=1e-8)


@pytest.mark.parametrize("tol", [-0.01, 0.51, math.nan])
def test_bad_tolerance_is_refused(tol: float) -> None:
    with pytest.raises(ValueError, match="tolerance must be in"):
        RobustParams(tolerance=tol)


def test_too_short_duration_says_the_shortest() -> None:
    problem = LineProblem(Pendulum(1.0), 3.0, 1.0)
    with pytest.raises(InfeasibleDurationError, match="shortest feasible duration is") as e:
        plan_line(problem, "robust")
    shortest = e.value.shortest_feasible_s
    assert 1.0 < shortest < 3.0
    plan_line(replace(problem, duration=shortest), "robust")  # and that one plans


@pytest.mark.parametrize(
    "argv",
    [
        ["plan", PAPER, "--method", "robust", "--set", "planner.robust.tolerance=0.6"],
        ["plan", PAPER, "--method", "robust", "--set", "planner.robust.tolerance=-0.1"],
        ["plan", PAPER, "--method", "robust", "--set", "move.duration=1.0"],
    ],
    ids=["tolerance-high", "tolerance-negative", "too-short"],
)
def test_cli_bad_robust_input_one_line_exit_2_nothing_written(
    argv: list[str], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "out"
    assert main([*argv, "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1
    assert not out.exists()
    if "move.duration=1.0" in argv:
        assert "shortest feasible duration is" in err
    else:
        assert "planner.robust.tolerance" in err


def _linprog_value(
    c: FloatArray,
    M: FloatArray,
    hi_rows: FloatArray,
    lo: FloatArray,
    hi: FloatArray,
    eq: FloatArray,
    beq: FloatArray,
) -> float:
    from scipy.optimize import linprog

    res = linprog(
        c,
        A_ub=M,
        b_ub=hi_rows,
        A_eq=eq,
        b_eq=beq,
        bounds=list(zip(lo, hi, strict=True)),
        method="highs",
    )
    assert res.status == 0
    return float(res.fun)


def test_the_lp_wrapper_agrees_with_scipy_linprog_through_rows_and_bounds() -> None:
    """The SLP's LP (highspy, rows added to a solved LP, new bounds, a carried-over basis) has
    the optimum scipy's ``linprog`` finds for the same LP built from scratch."""
    rng = np.random.default_rng(3)
    n = 6
    c = rng.normal(size=n)
    eq = rng.normal(size=(1, n))
    beq = np.array([0.1])
    M = rng.normal(size=(20, n))
    b = rng.uniform(0.5, 1.0, size=20)
    lo, hi = np.full(n, -1.0), np.full(n, 1.0)
    lp = LinearProgram(
        c,
        lo,
        hi,
        np.vstack([eq, M[:10]]),
        np.append(beq, np.full(10, -np.inf)),
        np.append(beq, b[:10]),
    )

    def value(x: FloatArray | None) -> float:
        assert x is not None
        return float(c @ x)

    ref = _linprog_value(c, M[:10], b[:10], lo, hi, eq, beq)
    assert value(lp.solve()) == pytest.approx(ref, abs=1e-9)
    lp.add_rows(M[10:], b[10:])
    ref = _linprog_value(c, M, b, lo, hi, eq, beq)
    assert value(lp.solve()) == pytest.approx(ref, abs=1e-9)
    cols, rows = lp.basis()
    lp.bounds(np.full(n, -0.3), np.full(n, 0.3))
    ref = _linprog_value(c, M, b, np.full(n, -0.3), np.full(n, 0.3), eq, beq)
    assert value(lp.solve()) == pytest.approx(ref, abs=1e-9)
    again = LinearProgram(
        c, lo, hi, np.vstack([eq, M]), np.append(beq, np.full(20, -np.inf)), np.append(beq, b)
    )
    assert not lp.current()
    again.warm_start(cols, rows)
    assert value(again.solve()) == pytest.approx(_linprog_value(c, M, b, lo, hi, eq, beq), abs=1e-9)


def test_highs_prints_nothing_on_stdout() -> None:
    """HiGHS's banner (printed by its constructor on the C level) stays out of a command's
    stdout (``--json``, CSV)."""
    src = str(Path(__file__).resolve().parents[2] / "src")
    env = {**os.environ, "PYTHONPATH": src}
    code = "from antiswing.planning.highs_lp import highs; highs(); print('done')"
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, env=env, check=True
    )
    assert out.stdout == "done\n"


def test_the_summed_series_is_the_sum_of_the_basis() -> None:
    """``MinimaxMove.swing`` (one Legendre series per derivative) equals ``sum c_k b_k`` sampled
    function by function, inside the move and (clipped) outside it."""
    pend = Pendulum(cable_length=1.0)
    move = solve_minimax_move(pend, 0.5, 4.0, 5.0)
    t = np.linspace(-0.5, 4.5, 2001)
    tau = np.clip(t / move.duration, 0.0, 1.0)
    ref = np.tensordot(
        move.coefficients, sample_basis(move.coefficients.size, move.duration, tau), 1
    )
    got = np.array(move.swing(t))
    np.testing.assert_allclose(got, ref, rtol=0, atol=1e-12 * float(np.abs(ref).max()))


def _cuts_reference(pred: FloatArray, tol: FloatArray, rows: NDArray[np.bool_]) -> FloatArray:
    """The cutting plane's row choice as numpy expressions: the broken rows outside the LP at a
    local peak of ``pred`` (both ends count), and the largest ``pred`` outside the LP."""
    bad = (pred > tol) & ~rows
    if not bad.any():
        return np.empty(0, dtype=np.int64)
    peak = np.zeros(pred.size, dtype=bool)
    peak[1:-1] = (pred[1:-1] >= pred[:-2]) & (pred[1:-1] >= pred[2:])
    peak[[0, -1]] = True
    new = bad & peak
    new[int(np.argmax(np.where(rows, -np.inf, pred)))] = True
    return np.flatnonzero(new)


def test_the_cuts_and_predicted_rows_are_the_numpy_expressions() -> None:
    """``predict_rows`` is ``g + G[:, :K] s`` (to rounding) and ``cut_rows`` picks the rows the
    numpy expressions pick, on random rows with plateaus (ties), runs of broken rows at both ends,
    and rows already in the LP."""
    rng = np.random.default_rng(7)
    for trial in range(40):
        m, ns, K = 37 + trial, 11 + trial % 5, 1 + trial % 12
        n = 2 * m + ns + 2
        G = rng.normal(size=(n, K + 1))
        G[m : 2 * m] = -G[:m]  # the lower acceleration rows: the upper rows negated
        G[:, K] = 0.0
        g, s = rng.normal(size=n), rng.normal(size=K)
        pred = predict_rows(g, G, s, m)
        np.testing.assert_allclose(pred, g + G[:, :K] @ s, rtol=0, atol=1e-13)
        pred = np.round(pred, 1)  # plateaus: equal neighbours
        tol = np.full(n, 0.3 * (trial % 4))
        rows = rng.random(n) < 0.3 * (trial % 3)
        if trial % 7 == 0:
            rows[:] = True  # nothing outside the LP: nothing to add
        got = cut_rows(pred, tol, rows)
        np.testing.assert_array_equal(got, _cuts_reference(pred, tol, rows))


@pytest.mark.parametrize("elevation_deg", [0.0, -15.0])
def test_values_alone_are_the_linearisation_s_values_and_its_gradients_differentiate_them(
    elevation_deg: float,
) -> None:
    """A trial step is judged by ``_Design.linearise(c, gradient=False)``: its final states,
    polygon rows and limit rows are the full linearisation's bit for bit. And the full one's
    limit-row gradients are central differences of the limit rows."""
    pend = Pendulum(1.3, damping_ratio=0.05, elevation=math.radians(elevation_deg))
    prm = RobustParams(steps=60)
    d = _Design(pend, 2.0, 4.0, 3.0, prm)
    c = 0.05 * np.random.default_rng(2).standard_normal(prm.basis)
    full, values = d.linearise(c), d.linearise(c, gradient=False)
    assert full.gradient
    assert not values.gradient
    for name in ("end", "e0", "gval"):
        np.testing.assert_array_equal(getattr(values, name), getattr(full, name))
    assert full.gjac.shape == (full.gval.size, prm.basis + 1)
    np.testing.assert_array_equal(full.gjac[:, -1], 0.0)
    h = 1e-6
    for k in range(prm.basis):
        e = np.zeros(prm.basis)
        e[k] = h
        fd = (d.linearise(c + e, False).gval - d.linearise(c - e, False).gval) / (2 * h)
        np.testing.assert_allclose(full.gjac[:, k], fd, rtol=1e-5, atol=1e-6)


def test_the_series_kernel_is_numpy_s_legendre_bit_for_bit() -> None:
    """``_legendre_series`` (the design's swing sampled in one pass) gives numpy's
    ``Legendre(c)(x)`` exactly, for every length of series and at the ends and zeros of x."""
    from numpy.polynomial import Legendre

    rng = np.random.default_rng(5)
    x = np.concatenate([[-1.0, -0.0, 0.0, 1.0], rng.uniform(-1.0, 1.0, 500)])
    for nc in (1, 2, 3, 9, 21):
        coef = rng.normal(size=(3, nc))
        coef[1, -2:] = 0.0  # zero-padded, as the derivatives' series are
        got = _legendre_series(coef, x)
        for r in range(3):
            np.testing.assert_array_equal(got[r], Legendre(coef[r])(x))


def _worst_over_deg(lp: LinePlan, lengths: FloatArray, damping: FloatArray) -> float:
    """The independent judge over payloads of ``lengths`` (m) and ``damping`` ratios (pairs):
    the largest residual swing (deg)."""
    g = lp.problem.pendulum.g
    x = _ivp_final_states(lp, lengths, damping)
    amps = [_amplitude(L, g, xi[2], xi[3]) for L, xi in zip(lengths, x, strict=True)]
    return math.degrees(max(amps))


def test_a_damping_band_is_the_minimax_over_lengths_and_damping_ratios() -> None:
    """``planner.robust.damping``: the plan is insensitive to the damping ratio over its range
    as well. Replayed independently on 11 lengths of the +-10 % band times 5 damping ratios of
    the range, its worst residual is well below the plain robust plan's (designed for the
    nominal ratio only); at the nominal payload it still meets the objective."""
    pend = Pendulum(1.0, damping_ratio=0.02)
    problem = LineProblem(pend, 3.0, 4.0)
    plain = plan_line(problem, "robust")
    aware = plan_line(replace(problem, robust=RobustParams(damping=(0.0, 0.1))), "robust")
    L = np.repeat(BAND, 5) * pend.cable_length
    Z = np.tile(np.linspace(0.0, 0.1, 5), BAND.size)
    w_plain, w_aware = _worst_over_deg(plain, L, Z), _worst_over_deg(aware, L, Z)
    assert w_aware < 0.7 * w_plain, (w_aware, w_plain)
    one, zeta0 = np.array([pend.cable_length]), np.array([pend.damping_ratio])
    assert _worst_over_deg(aware, one, zeta0) < 0.01
    move = solve_minimax_move(pend, 3.0, 4.0, problem.accel_limit, aware.problem.robust)
    assert move.cable_lengths.size == 9 * 3  # the nominal ratio 0.02 is not one of the range's
    assert set(np.round(move.damping_ratios, 12)) == {0.0, 0.05, 0.1}
    on_it = RobustParams(damping=(0.0, 0.04)).members(pend)  # 0, 0.02, 0.04: less (1 m, 0.02)
    assert on_it[0].size == 9 * 3 - 1
    assert not np.any((on_it[0] == 1.0) & (np.abs(on_it[1] - 0.02) < 1e-12))


@pytest.mark.parametrize(
    ("value", "message"),
    [
        ("[0.2, 0.1]", "0 <= zeta_min <= zeta_max < 1"),
        ("[0.0, 1.0]", "0 <= zeta_min <= zeta_max < 1"),
        ("[0.1]", "planner.robust.damping must be a list of 2"),
        ("[0.0, 0.1] --tol0", "needs planner.robust.tolerance > 0"),
    ],
    ids=["reversed", "one", "short", "tolerance-0"],
)
def test_cli_bad_damping_range_one_line_exit_2_nothing_written(
    value: str, message: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    extra = ["--set", "planner.robust.tolerance=0"] if value.endswith("--tol0") else []
    setting = f"planner.robust.damping={value.removesuffix(' --tol0')}"
    out = tmp_path / "out"
    argv = ["plan", PAPER, "--method", "robust", "--set", setting, *extra, "--out", str(out)]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1
    assert message in err
    assert not out.exists()


def test_the_damping_range_is_a_scenario_key() -> None:
    from antiswing.planning.scenario import apply_override, scenario_from_dict

    raw = apply_override({}, "planner.robust.damping=[0.01, 0.08]")
    sc = scenario_from_dict(raw)
    assert sc.robust.damping == (0.01, 0.08)
    assert load_scenario(PAPER).robust.damping is None
