"""Plan a swing-suppressing TCP move along a straight line and its joint references.

Two layers, like the rest of the package:

* :func:`plan_line` works on the line alone: a :class:`LineProblem` (payload pendulum,
  distance, duration, limits, method parameters) in, a :class:`LinePlan` out (``s(t)`` and the
  swing ``th(t)`` on a uniform grid, the residual swing after the move, the learning history).
* :func:`plan` takes a :class:`~antiswing.planning.scenario.Scenario` (crane, start pose, line),
plans
  the line and turns it into joint references with Eqs. (26)-(27), checked against the crane's
  limits. It returns a :class:`Plan` with its :class:`PlanMetrics`.

Methods (``Literal`` names, see ``docs/methods.md``):

``quintic``
    The reference of Eq. (25) alone, no antiswing (the paper's dashed line).
``paper``
    Eqs. (18)-(24) exactly as written: quintic reference of displacement ``p_r(k)`` on
    ``[0, T_f]``, at rest after ``T_f`` while the antiswing term keeps acting; the learning of
    ``p_r``. The model decides when the motion ends (the TCP comes to rest).
``zv``, ``zvd``, ``ei``
    The quintic's acceleration convolved with a ZV, ZVD or EI shaper at the pendulum's frequency.
``exact``
    Swing designed first and the TCP motion derived from the nonlinear model
    (:mod:`antiswing.planning.flatness`): the paper's objective met exactly.
``robust``
    The least worst residual swing over a band of cable lengths (``planner.robust.tolerance``,
    default +-10 %), a minimax design (:mod:`antiswing.planning.minimax`); with tolerance 0,
    ``exact`` that also zeroes the first-order sensitivity of the residual swing to the cable
    length (it needs a longer duration).

Raising is for bad input and broken hard constraints (workspace, singularity, joint limits, the
acceleration limit, a duration that is too short for ``exact``). A move that is valid but misses
the control objective (the baselines) is returned with ``success = False`` and a ``message``
that says what it misses.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, fields, replace
from types import MappingProxyType
from typing import TYPE_CHECKING, Any, Literal, NamedTuple, Protocol, TypeVar

import numpy as np
from numpy.typing import NDArray

from antiswing.compiled import loading_time
from antiswing.errors import (
    IMPORT_STARTED,
    AntiswingError,
    InfeasibleDurationError,
    LimitViolationError,
)
from antiswing.models.antiswing_law import AntiswingGains
from antiswing.models.cranes import paper_crane
from antiswing.models.kinematics import (
    JointTrajectory,
    _join_passes,
    _passes,
    _peak_windows,
    line_joint_trajectory,
    refined_line_joint_trajectory,
    tcp_position,
)
from antiswing.models.payload import (
    MAX_STEPS,
    LineRun,
    LineSimulation,
    Pendulum,
    averaged_free_swing,
    simulate_line,
)
from antiswing.planning.flatness import (
    FlatMove,
    _sensitivity_end,
    solve_flat_move,
)
from antiswing.planning.learning import LearningHistory, learn_displacement
from antiswing.planning.memo import Violation, bisect_shortest, refusal, remembered
from antiswing.planning.minimax import MinimaxMove, solve_minimax_move
from antiswing.planning.payload_path import (
    PayloadMove,
    design_payload_move,
    payload_metrics,
    plan_payload,
    references_of,
    sample_times,
)
from antiswing.planning.problem import (
    FLAT_METHODS,
    LINE_METHODS,
    METHODS,
    SHAPER_METHODS,
    LineProblem,
    Method,
)
from antiswing.planning.profiles import make_profile
from antiswing.planning.scenario import MAX_ELEVATION_DEG, Scenario
from antiswing.planning.shaping import ShapedProfile, make_shaper
from antiswing.planning.trajectory import WorldTrajectory, joint_references, world_tcp

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from antiswing.planning.tcp_path import TcpPathReplay

_IMPORTED = time.perf_counter()

__all__ = [
    "FLAT_METHODS",
    "METHODS",
    "PLANNERS",
    "HeldSwing",
    "LineMethod",
    "LinePlan",
    "LineProblem",
    "LineState",
    "Method",
    "Plan",
    "PlanMetrics",
    "PlanSize",
    "Planner",
    "free_swing",
    "held_swing",
    "paper_learning",
    "plan",
    "plan_line",
    "plan_size",
    "shortest_feasible_duration",
    "startup_time",
]

FloatArray = NDArray[np.float64]

#: The TCP counts as at rest when |s'| <= REST_SPEED (m/s) and |s''| <= REST_ACCEL (m/s^2).
REST_SPEED = 1e-4
REST_ACCEL = 1e-3
#: The swing counts as settled (for the end of the paper's closed-loop motion) below this, rad.
SETTLED_SWING = 1e-6
#: Tolerances of the control objective used for ``success``.
OBJECTIVE_POSITION_M = 1e-3
OBJECTIVE_SPEED_M_S = 1e-3
OBJECTIVE_SWING_DEG = 0.01
#: Swing periods simulated after the motion, TCP held still, for the residual swing.
RESIDUAL_PERIODS = 10
#: Longest the paper's method may take to come to rest after T_f: max(20 s, 20 periods).
PAPER_SETTLE_PERIODS = 20
PAPER_SETTLE_MIN_S = 20.0
#: Largest internal step, s.
MAX_STEP = 1e-3
#: Largest step of the paper method's learning runs, s (:func:`paper_learning`).
LEARNING_MAX_STEP = 5e-3
#: Most output samples one plan may hold (600 s at 333 Hz, 100 s at 2000 Hz): each becomes a
#: row of every trajectory file written.
MAX_OUTPUT_SAMPLES = 200_000
#: Most memory one plan may take, bytes, estimated before anything is allocated from
#: ``PLAN_BYTES_PER_STEP`` per planning-grid step and ``PLAN_BYTES_PER_SAMPLE`` per output
#: sample (the peak measured with tracemalloc: about 460 and 140 bytes; ``docs/metrics.md``).
MAX_PLAN_BYTES = 2**30
PLAN_BYTES_PER_STEP = 600
PLAN_BYTES_PER_SAMPLE = 200


@dataclass(frozen=True)
class LineState:
    """One sample of a line plan: time ``t`` (s), TCP position ``s`` (m) and speed ``sd``
    (m/s) along the line, swing ``theta`` (rad)."""

    t: float
    s: float
    sd: float
    theta: float


@dataclass(frozen=True, eq=False)
class LinePlan:
    """A planned move along the line (shapes: ``N`` grid samples from 0 to ``motion_end_s``).

    Attributes
    ----------
    method : str
    problem : LineProblem
    dt : float
        Grid step, s.
    t, s, sd, sdd : ndarray, shape (N,)
        Time (s), TCP position (m), speed (m/s), acceleration (m/s^2) along the line.
    theta, thetad : ndarray, shape (N,)
        Swing angle (rad) and rate (rad/s) in the nonlinear model.
    motion_end_s : float
        Time after which the planned TCP is at rest, s.
    t_hold, theta_hold : ndarray, shape (M,)
        After ``motion_end_s``, the TCP stopped and held still: time (s) and swing (rad)
        (:func:`free_swing`).
    learning : LearningHistory or None
        Eqs. (23)-(24), where the method learns.
    sdd_half : ndarray, shape (2 N - 1,)
        ``s''`` at the half steps, m/s^2, to replay the move open loop on another payload
        (for ``paper``, whose ``s''`` is closed loop, the midpoints are interpolated).
    came_to_rest : bool
        False if the TCP was still moving at the end of the simulated horizon.
    """

    method: Method
    problem: LineProblem
    dt: float
    t: FloatArray
    s: FloatArray
    sd: FloatArray
    sdd: FloatArray
    theta: FloatArray
    thetad: FloatArray
    motion_end_s: float
    t_hold: FloatArray
    theta_hold: FloatArray
    learning: LearningHistory | None
    sdd_half: FloatArray
    came_to_rest: bool = True

    def at(self, time_s: float) -> LineState:
        """The state at a grid-aligned time (nearest grid sample, clipped to the plan)."""
        k = min(max(round(time_s / self.dt), 0), self.t.size - 1)  # clipped, as an int
        return LineState(
            float(self.t[k]), float(self.s[k]), float(self.sd[k]), float(self.theta[k])
        )

    @property
    def residual_swing(self) -> float:
        """Largest ``|th|`` (rad) over the hold after the motion."""
        return float(np.abs(self.theta_hold).max())


def _steps(x: float) -> int:
    """``ceil(x)`` steps, refused (before anything is allocated) above ``MAX_STEPS``."""
    if not x <= MAX_STEPS:
        raise AntiswingError(
            f"the swing simulation would need {x:.3g} steps, more than {MAX_STEPS:,}: the move "
            "is too long for its cable's swing period, its output rate or its antiswing gains"
        )
    return max(1, math.ceil(x))


def _grid(
    problem: LineProblem,
    rate_hz: float | None,
    closed_loop: bool = False,
    max_step: float = MAX_STEP,
) -> tuple[float, int]:
    """Step (s) and number of steps over ``T_f``: at most ``max_step`` (1 ms), the output period,
    ``T_f / 200`` and a pendulum period / 200; for ``paper`` also within RK4's stability for its
    closed loop."""
    duration = problem.duration
    step = min(max_step, duration / 200.0, problem.pendulum.damped_period / 200.0)
    if rate_hz is not None:
        step = min(step, 1.0 / rate_hz)
    if closed_loop:  # the paper's antiswing feedback inside the integration
        gn, p = problem.gains, problem.pendulum
        stiff = abs(gn.gamma) * (abs(gn.alpha) + abs(gn.beta) / p.cable_length) + p.omega0
        step = min(step, 0.5 / stiff)
    n = _steps(duration / step - 1e-9)
    return duration / n, n


def _half_times(dt: float, n: int) -> FloatArray:
    return np.arange(2 * n + 1, dtype=float) * (0.5 * dt)


def _midpoints(y: FloatArray) -> FloatArray:
    out = np.empty(2 * y.size - 1)
    out[0::2] = y
    out[1::2] = 0.5 * (y[:-1] + y[1:])
    return out


#: Steps per pendulum period of the hold after the motion (at least the plan's own step).
HOLD_STEPS_PER_PERIOD = 500


class HeldSwing(NamedTuple):
    """The free swing after the motion: times (s, from the hold's start) and swing (rad),
    shape (M,); ``closed_form`` whether it is the averaged closed form (else RK4)."""

    t: FloatArray
    theta: FloatArray
    closed_form: bool = False


def free_swing(
    pendulum: Pendulum,
    dt: float,
    theta: float,
    thetad: float,
    t_start: float = 0.0,
    sd: float = 0.0,
) -> HeldSwing:
    """The free swing after the motion, the TCP brought to rest and held, ``RESIDUAL_PERIODS``.

    Parameters
    ----------
    pendulum : Pendulum
    dt : float
        The plan's step, s. The hold's step is this, or ``period / HOLD_STEPS_PER_PERIOD``
        where that is longer. A small swing (up to 1e-3 rad on a pendulum damped up to
        ``zeta = 0.5``) is the model's averaged closed form there
        (:func:`~antiswing.models.payload.averaged_free_swing`), a larger one the model
        integrated by RK4 at that step; either within 1e-7 of the amplitude
        (``tests/models/test_payload.py``, ``tests/planning/test_planner.py``).
    theta, thetad : float
        Swing (rad) and its rate (rad/s) at the end of the motion.
    t_start : float
        When the hold begins (the end of the motion), s: the result's times still count from
        the hold's start, but a divergence is reported on the move's clock.
    sd : float
        TCP speed along the line at the end of the motion, m/s. The TCP is stopped there, as
        the joint references (which end at that sample) stop it: a step of ``-sd`` in its
        speed, whose impulse in ``l th'' = -s'' cos(th - phi) - ...`` changes the swing rate
        by ``sd cos(th - phi) / l`` (``docs/metrics.md``).

    Returns
    -------
    HeldSwing
        The swing alone (the TCP at rest: its rows are neither computed nor stored).
    """
    span = RESIDUAL_PERIODS * pendulum.damped_period
    h = max(dt, pendulum.damped_period / HOLD_STEPS_PER_PERIOD)
    n = _steps(span / h)
    h = span / n
    if sd != 0.0:
        thetad += sd * math.cos(theta - pendulum.elevation) / pendulum.cable_length
    t = np.arange(n + 1, dtype=float) * h
    swing = averaged_free_swing(pendulum, theta, thetad, t)
    if swing is not None:
        return HeldSwing(t, swing, closed_form=True)
    # a larger swing: the model integrated
    return HeldSwing(t, LineRun(pendulum, h).swing_at_rest(n, (0.0, 0.0, theta, thetad), t_start))


def held_swing(pendulum: Pendulum, dt: float, sim: LineSimulation, k: int) -> HeldSwing:
    """:func:`free_swing` from sample ``k`` of ``sim``, the TCP stopped there."""
    return free_swing(
        pendulum,
        dt,
        float(sim.theta[k]),
        float(sim.thetad[k]),
        float(sim.t[k]),
        float(sim.sd[k]),
    )


def _open_loop(
    method: Method, problem: LineProblem, sdd_half: FloatArray, dt: float, end: float
) -> LinePlan:
    sim = simulate_line(problem.pendulum, sdd_half, dt)
    hold = held_swing(problem.pendulum, dt, sim, -1)
    return LinePlan(
        method=method,
        problem=problem,
        dt=dt,
        t=sim.t,
        s=sim.s,
        sd=sim.sd,
        sdd=sim.sdd,
        theta=sim.theta,
        thetad=sim.thetad,
        motion_end_s=end,
        t_hold=hold.t + sim.t[-1],
        theta_hold=hold.theta,
        learning=None,
        sdd_half=sdd_half,
    )


def _plan_profile(method: Method, problem: LineProblem, rate_hz: float | None) -> LinePlan:
    ref = make_profile(problem.profile, problem.distance, problem.duration)
    prof: Any = ref
    if method in SHAPER_METHODS:
        p = problem.pendulum
        shaper = make_shaper(method, p.omega0, p.damping_ratio, v=problem.ei_v)  # type: ignore[arg-type]
        prof = ShapedProfile(ref, shaper)
    end = float(prof.duration)
    dt, _ = _grid(problem, rate_hz)
    n = _steps(end / dt - 1e-9)
    times = _half_times(dt, n)
    sdd = ref.acceleration(times) if prof is ref else prof.evaluate(times).sdd
    return _open_loop(method, problem, sdd, dt, end)


def paper_learning(problem: LineProblem, max_step: float = LEARNING_MAX_STEP) -> LearningHistory:
    """The learning of the ``paper`` method, Eqs. (23)-(24), on its own grid.

    Each iteration integrates Eqs. (17)-(20) over ``[0, T_f]`` from rest with the reference of
    its ``p_r(k)`` by RK4 and takes ``s(k, T_f)``. The grid is the plan's rule without the output
    rate's cap and with the step at most ``max_step`` instead of 1 ms (``T_f / 200``, a period /
    200 and the closed loop's stability stay): the learning needs only ``s(k, T_f)``, within
    1e-9 m of the exact one on the paper's case at 5 ms (``docs/methods.md``).

    Parameters
    ----------
    problem : LineProblem
    max_step : float
        Largest step, s. Default ``LEARNING_MAX_STEP`` (5 ms), what :func:`plan_line` uses.

    Returns
    -------
    LearningHistory

    Raises
    ------
    LearningDivergedError, SimulationDivergedError
        The learning or the closed loop blew up.
    """
    pend, T = problem.pendulum, problem.duration
    dt, n = _grid(problem, None, closed_loop=True, max_step=max_step)
    # the reference is linear in its displacement: sample the unit profile once
    unit = make_profile(problem.profile, 1.0, T).acceleration(_half_times(dt, n))

    run = LineRun(pend, dt, problem.gains)

    def final_position(p_r: float) -> float:
        return float(run.states(p_r * unit)[0, -1])

    return learn_displacement(final_position, problem.distance, problem.learning)


def _plan_paper(problem: LineProblem, rate_hz: float | None) -> LinePlan:
    pend, T = problem.pendulum, problem.duration
    hist = paper_learning(problem)
    # The plan is the run of the learnt p_r(K) from rest on the plan's own grid: the reference
    # of p_r(K) on [0, T_f], zero after it, the antiswing term acting throughout.
    dt, n = _grid(problem, rate_hz, closed_loop=True)
    p_r = float(hist.p_r_m[-1])
    head = p_r * make_profile(problem.profile, 1.0, T).acceleration(_half_times(dt, n))
    final = LineRun(pend, dt, problem.gains)

    # After T_f the antiswing term keeps acting. The motion ends when the TCP acceleration and
    # the swing have died out; the TCP speed left then stays for ever (the TCP drifts).
    settle_max = max(PAPER_SETTLE_MIN_S, PAPER_SETTLE_PERIODS * pend.damped_period)
    chunk = min(settle_max, max(2.0, 2 * pend.damped_period))
    while True:
        m = _steps(n + chunk / dt)
        sim = final.simulate(head, m)  # the reference zero after T_f
        # the last sample still active; the motion lasts at least until T_f (sample n - 1 on)
        active = (np.abs(sim.sdd[n:]) > REST_ACCEL) | (np.abs(sim.theta[n:]) > SETTLED_SWING)
        last = n + active.size - 1 - int(np.argmax(active[::-1])) if active.any() else n - 1
        if last < m or chunk >= settle_max:
            break
        chunk = min(2 * chunk, settle_max)
    k_end = min(last + 1, m)
    came_to_rest = last < m and abs(float(sim.sd[k_end])) <= REST_SPEED
    hold = held_swing(pend, dt, sim, k_end)
    sl = slice(0, k_end + 1)
    return LinePlan(
        method="paper",
        problem=problem,
        dt=dt,
        t=sim.t[sl],
        s=sim.s[sl],
        sd=sim.sd[sl],
        sdd=sim.sdd[sl],
        theta=sim.theta[sl],
        thetad=sim.thetad[sl],
        motion_end_s=float(sim.t[k_end]),
        t_hold=hold.t + sim.t[k_end],
        theta_hold=hold.theta,
        learning=hist,
        sdd_half=_midpoints(sim.sdd[sl]),
        came_to_rest=came_to_rest,
    )


def _exact_violations(lp: LinePlan) -> list[str]:
    out = []
    if lp.sd.min() < -1e-9:
        out.append(f"the TCP reverses (s' = {lp.sd.min():.4g} m/s)")
    peak = float(np.abs(lp.sdd).max())
    if peak > lp.problem.accel_limit:
        out.append(f"|s''| reaches {peak:.4g} m/s^2 > limit {lp.problem.accel_limit:.4g} m/s^2")
    if np.abs(lp.theta).max() > math.radians(60.0):
        out.append("the designed swing exceeds 60 deg")
    return out


def _plan_exact_unchecked(
    problem: LineProblem, rate_hz: float | None, method: Method = "exact"
) -> LinePlan:
    robust = method == "robust"
    move: FlatMove | MinimaxMove
    if robust and problem.robust.tolerance > 0:  # the minimax design over the band
        pb = problem
        move = solve_minimax_move(pb.pendulum, pb.distance, pb.duration, pb.accel_limit, pb.robust)
    else:
        move = solve_flat_move(problem.pendulum, problem.distance, problem.duration, robust=robust)
    if not move.residual < 1e-9 * max(problem.distance, 1.0):
        raise InfeasibleDurationError(
            f"no {method} move of {problem.distance:g} m in {problem.duration:g} s: the swing "
            f"design did not converge (residual {move.residual:.3g})",
            math.nan,
        )
    dt, n = _grid(problem, rate_hz)
    sdd = move.acceleration(_half_times(dt, n))
    return _open_loop(method, problem, sdd, dt, problem.duration)


def _exact_feasible(problem: LineProblem, duration: float, method: Method) -> bool:
    try:
        lp = _plan_exact_unchecked(replace(problem, duration=duration), 200.0, method)
    except (InfeasibleDurationError, ArithmeticError, ValueError):
        return False
    return not _exact_violations(lp)


def shortest_feasible_duration(
    problem: LineProblem, *, method: Method = "exact", resolution: float = 1e-3
) -> float:
    """Shortest duration (s) for which ``exact`` (or ``robust``) meets the line limits.

    Found by bisection.

    Raises
    ------
    ValueError
        If ``method`` is not one of :data:`FLAT_METHODS` (the others take any duration).

    Feasible means: no reversal (``s' >= 0``), ``|s''|`` within the limit, swing below 60 deg.
    Joint limits are checked by :func:`plan` on top of this.
    """
    if method not in FLAT_METHODS:
        raise ValueError(f"shortest_feasible_duration is for {FLAT_METHODS}, not {method!r}")
    hi = max(problem.duration, 0.1)
    while not _exact_feasible(problem, hi, method):
        hi *= 2.0
        if hi > 1e5:
            raise InfeasibleDurationError("no feasible duration below 1e5 s", math.inf)
    lo = hi / 2.0
    while lo > 1e-3 and _exact_feasible(problem, lo, method):
        hi, lo = lo, lo / 2.0
    return bisect_shortest(
        lambda T: _exact_feasible(problem, T, method), lo, hi, resolution
    ).shortest


def plan_line(
    problem: LineProblem,
    method: Method,
    *,
    rate_hz: float | None = None,
    search_shortest: bool = True,
) -> LinePlan:
    """Plan the move along the line with one method.

    Parameters
    ----------
    problem : LineProblem
    method : {"quintic", "paper", "zv", "zvd", "ei", "exact", "robust"}
    rate_hz : float, optional
        Output rate the grid must resolve; the grid step is at most ``min(1 ms, 1 / rate_hz)``
        and divides ``T_f``.
    search_shortest : bool
        Where ``exact`` or ``robust`` is refused, search the shortest feasible duration along
        the line for the error (default). :func:`plan` turns it off where it searches the
        shortest duration with the joint limits itself: the error then names the limit broken
        and no duration (``shortest_feasible_s`` NaN).

    Returns
    -------
    LinePlan

    Raises
    ------
    InfeasibleDurationError
        ``exact`` and ``robust`` only: the duration is too short for the limits (the message
        gives the shortest feasible one).
    LimitViolationError
        ``|s''|`` exceeds the acceleration limit.
    LearningDivergedError, SimulationDivergedError
        ``paper`` only: the learning or the closed loop blew up.
    """
    if method in FLAT_METHODS:
        try:
            lp = _plan_exact_unchecked(problem, rate_hz, method)
            bad = _exact_violations(lp)
        except InfeasibleDurationError as e:  # the swing design did not converge
            bad = [str(e)]
        if bad and not search_shortest:
            raise InfeasibleDurationError(bad[0], math.nan)
        if bad:
            shortest = remembered(  # a sweep's batch searches once per group of durations
                "shortest_feasible_duration",
                problem,
                method,
                lambda: shortest_feasible_duration(problem, method=method),
                exclude=("duration",),
            )
            if shortest <= problem.duration:  # the failure is not for lack of time
                raise InfeasibleDurationError(bad[0], shortest)
            raise InfeasibleDurationError(
                f"duration {problem.duration:g} s is too short for the {method} method's move of "
                f"{problem.distance:g} m with a {problem.pendulum.cable_length:g} m cable "
                f"({bad[0]}); the shortest feasible duration is {shortest:.3f} s",
                shortest,
            )
    elif method == "paper":
        lp = _plan_paper(problem, rate_hz)
    elif method == "quintic" or method in SHAPER_METHODS:
        lp = _plan_profile(method, problem, rate_hz)
    elif method == "payload":
        raise AntiswingError(
            "the payload method designs a 3-D path, not a line; plan it with plan()"
        )
    else:
        raise ValueError(f"unknown method {method!r}; expected one of {', '.join(METHODS)}")
    peak = float(np.abs(lp.sdd).max())
    if peak > problem.accel_limit:
        raise LimitViolationError(
            f"method {method!r} needs |s''| up to {peak:.4g} m/s^2, above the limit "
            f"{problem.accel_limit:.4g} m/s^2 (limits.max_accel); lengthen move.duration"
        )
    return lp


# ----------------------------------------------------------------------------------------------
# Cartesian plan and joint references
# ----------------------------------------------------------------------------------------------

_startup_s: float | None = None
#: :func:`antiswing.compiled.loading_time` when the start-up was last added up, s.
_counted_s = 0.0


def _load_kernels() -> None:
    """Run each compiled kernel every line plan uses once on a tiny input (the first call loads
    its ahead-of-time build, or has numba compile it or load it from its cache: see
    :mod:`antiswing.compiled`): the swing simulation and the joint references along the line."""
    pend = Pendulum(1.0)
    simulate_line(pend, np.zeros(3), 1e-3, gains=AntiswingGains())
    crane = paper_crane()
    q = np.radians([[-50.0, 60.0, -60.0], [-49.0, 60.0, -60.0]])
    r = tcp_position(crane, q)
    t, zero = np.arange(2.0), np.zeros(2)
    jt = line_joint_trajectory(crane, t, r[0], r[1] - r[0], t, zero, zero, q[0])
    line = (t, t, zero, zero)  # and the limit check's (along the line, and elsewhere)
    refined_line_joint_trajectory(crane, line, r[0], r[1] - r[0], q[0], line, 1, 0.5)
    _peak_windows(jt.t, jt.q, jt.qd, jt.qdd, t, 1, 0.5)
    _join_passes(_passes(jt), _passes(jt))


def _load_flat_kernels() -> None:
    """:func:`_load_kernels` for the kernels of ``exact`` and ``robust`` alone."""
    from antiswing.planning.flatness import _acceleration, _terminal_rows

    _sensitivity_end(np.zeros(3), np.zeros(3), np.zeros(3), 1e-3)  # robust's kernel
    _acceleration(np.zeros((1, 3, 2)), np.zeros(1), np.ones(3), np.zeros(1), 1.0, 0.0, 1.0, 0.0)
    _terminal_rows(np.zeros((1, 3, 1)), np.zeros(1), np.ones(1), np.ones(1), 1.0, 0.0, 1.0, 0.0,
                   1.0, 0.0)  # fmt: skip
    solve_flat_move(Pendulum(1.0), 0.0, 1.0)  # the Newton iteration's (_flat_nodes' too)


#: Kernels that only some methods use, loaded at the first plan of such a method.
_METHOD_KERNELS: dict[str, Callable[[], None]] = {
    "exact": _load_flat_kernels,
    "robust": _load_flat_kernels,
}
_loaded: set[Callable[[], None]] = set()


def startup_time(method: Method | None = None) -> float:
    """This process's one-time start-up before its plans can compute, s.

    The import of the package (from the start of ``import antiswing`` to the end of this
    module's import: numpy, the models), plus loading the compiled kernels: those of every line
    plan at the first call in a process (:func:`plan` makes it), and those that only ``method``
    uses (``exact`` and ``robust``: the swing design's) at the first call with it, each run
    once on a tiny input; plus the first calls of kernels made before, elsewhere (e.g. in
    :func:`~antiswing.planning.scenario.load_scenario`'s workspace check). A kernel's first
    call loads its ahead-of-time build, or imports numba and compiles the kernel or loads it
    from numba's cache (:func:`antiswing.compiled.loading_time`). Without ``method``, or with
    a method whose kernels are loaded, it returns the number so far.
    """
    global _startup_s, _counted_s
    if _startup_s is None:
        before = loading_time()  # first calls before this one, outside the loading below
        t0 = time.perf_counter()
        _load_kernels()
        _startup_s = (_IMPORTED - IMPORT_STARTED) + (time.perf_counter() - t0) + before
        _counted_s = loading_time()
    more = _METHOD_KERNELS.get(method or "")
    if more is not None and more not in _loaded:
        before = loading_time()
        t0 = time.perf_counter()
        more()
        _loaded.add(more)
        _startup_s += (time.perf_counter() - t0) + (before - _counted_s)
        _counted_s = loading_time()
    return _startup_s


@dataclass(frozen=True)
class PlanMetrics:
    """What a plan achieves; the definitions are in ``docs/metrics.md``. SI units, angles in deg."""

    method: Method
    success: bool
    message: str
    cable_length_m: float
    distance_m: float
    duration_s: float
    motion_end_s: float
    final_position_error_m: float
    rest_position_error_m: float
    tcp_speed_at_tf_m_s: float
    swing_at_tf_deg: float
    max_swing_deg: float
    residual_swing_deg: float
    peak_tcp_accel_m_s2: float
    overshoot_m: float
    min_tcp_speed_m_s: float
    plan_time_s: float
    startup_s: float
    learning: dict[str, list[float]] | None
    joints: dict[str, list[float]]
    tcp_world_max_error_m: float | None = None  # only with a moving vessel (docs/vessel.md)
    payload_path_max_error_m: float | None = None
    binding_limit: str | None = None

    def to_dict(self) -> dict[str, Any]:
        """A JSON-ready dict of every metric (``tcp_world_max_error_m`` only where a vessel
        moves)."""
        from dataclasses import asdict

        d = asdict(self)
        if d["tcp_world_max_error_m"] is None:
            del d["tcp_world_max_error_m"]
        return d


#: An output time counts as a planning-grid time within this fraction of the grid's step.
ON_GRID = 1e-9


def _on_grid(lp: LinePlan, t: FloatArray) -> NDArray[np.intp] | None:
    """The planning-grid sample at each of the increasing times ``t`` (s) where every one of
    them is within ``ON_GRID`` grid steps of one, else None."""
    j = np.rint(t * (1.0 / lp.dt)).astype(np.intp)
    if j[0] < 0 or j[-1] >= lp.t.size:
        return None
    if not float(np.abs(lp.t[j] - t).max()) <= ON_GRID * lp.dt:
        return None
    return j


def _sample(lp: LinePlan, rate_hz: float) -> dict[str, FloatArray]:
    """Resample the grid at ``rate_hz`` from 0 to ``motion_end_s`` (cubic Hermite).

    Where every output time is a grid time (to ``ON_GRID`` steps: 100 Hz on the 1 ms grid,
    every 10th sample), the Hermite's value there is the grid sample's (to the last bits: its
    weights at ``u`` within ``ON_GRID`` of 0 or 1), which is taken instead."""
    t_end = lp.motion_end_s
    k = np.arange(math.floor(t_end * rate_hz + 1e-9) + 1)
    t = k / rate_hz
    if t_end - t[-1] > 1e-9:
        t = np.append(t, t_end)
    t = np.minimum(t, lp.t[-1])
    j = _on_grid(lp, t)
    if j is not None:
        return {
            "t": t,
            "s": lp.s[j],
            "sd": lp.sd[j],
            "sdd": lp.sdd[j],
            "theta": lp.theta[j],
            "thetad": lp.thetad[j],
        }
    return _hermite(lp, t)


def _hermite(lp: LinePlan, t: FloatArray) -> dict[str, FloatArray]:
    """The grid's cubic Hermite interpolation at the times ``t`` (s, within the plan)."""
    x = t / lp.dt
    i = np.minimum(np.maximum(np.floor(x).astype(int), 0), lp.t.size - 2)
    u = x - i
    h = lp.dt

    u2, u3 = u**2, u**3
    h00 = 2 * u3 - 3 * u2 + 1
    h10h = (u3 - 2 * u2 + u) * h
    h01 = -2 * u3 + 3 * u2
    h11h = (u3 - u2) * h
    i1 = i + 1
    # each column at the two ends of its sample's step, gathered once
    s0, s1, sd0, sd1, sdd0, sdd1 = lp.s[i], lp.s[i1], lp.sd[i], lp.sd[i1], lp.sdd[i], lp.sdd[i1]
    th0, th1, thd0, thd1 = lp.theta[i], lp.theta[i1], lp.thetad[i], lp.thetad[i1]

    def herm(y0: FloatArray, y1: FloatArray, yd0: FloatArray, yd1: FloatArray) -> FloatArray:
        return np.asarray(h00 * y0 + h10h * yd0 + h01 * y1 + h11h * yd1)

    # th'' only where the interpolation reads it
    thdd = lp.problem.pendulum.theta_ddot(
        np.concatenate([th0, th1]), np.concatenate([thd0, thd1]), np.concatenate([sdd0, sdd1])
    )
    return {
        "t": t,
        "s": herm(s0, s1, sd0, sd1),
        "sd": herm(sd0, sd1, sdd0, sdd1),
        "sdd": np.asarray((1 - u) * sdd0 + u * sdd1),
        "theta": herm(th0, th1, thd0, thd1),
        "thetad": herm(thd0, thd1, thdd[: i.size], thdd[i.size :]),
    }


@dataclass(frozen=True, eq=False)
class Plan:
    """A planned, checked move: the line plan, its joint references and its metrics.

    Attributes
    ----------
    scenario : Scenario
    line : LinePlan
        The move along the line on the planner's grid (step ``line.dt`` <= 1 ms).
    samples : dict of str to ndarray, shape (K,)
        ``t, s, sd, sdd, theta, thetad`` at ``scenario.rate_hz`` from 0 to ``motion_end_s``.
    trajectory : WorldTrajectory
        The planned TCP motion in the world frame at the same ``K`` times.
    joints : JointTrajectory
        TCP path and joint references at the same ``K`` times.
    metrics : PlanMetrics
    payload_move : PayloadMove or None
        For ``payload``: the designed move (at its final duration). Then ``line`` is a neutral
        :class:`LinePlan` on the replay's grid: ``s`` is the position along the payload's path,
        ``theta`` the replayed cable angle in the vertical plane through the path's chord, and
        ``theta_hold`` the cable's angle from the vertical in any direction after the move.
    success : bool
        True iff the move meets the control objective (see ``docs/metrics.md``).
    message : str
        What the move misses, or ``"meets the control objective"``.
    """

    scenario: Scenario
    line: LinePlan
    samples: dict[str, FloatArray]
    trajectory: WorldTrajectory
    joints: JointTrajectory
    metrics: PlanMetrics
    payload_move: PayloadMove | None = None

    @property
    def success(self) -> bool:
        """True iff the move meets the control objective."""
        return self.metrics.success

    @property
    def message(self) -> str:
        """What the move misses, or that it meets the objective."""
        return self.metrics.message

    @property
    def method(self) -> str:
        """The planning method."""
        return self.line.method

    def joints_at(
        self, rate_hz: float, *, max_samples: int = MAX_OUTPUT_SAMPLES
    ) -> JointTrajectory:
        """Joint references resampled at another rate (e.g. 1 kHz for a controller).

        Raises
        ------
        AntiswingError
            If ``rate_hz`` is not a finite rate > 0 Hz, or the references would hold more
            than ``max_samples`` samples (refused before they are allocated).
        """
        if not (math.isfinite(rate_hz) and rate_hz > 0):
            raise AntiswingError(f"the rate must be a finite rate > 0 Hz, got {rate_hz}")
        _check_output_samples(self.line.motion_end_s, rate_hz, max_samples)
        if self.payload_move is not None:
            t = sample_times(self.payload_move.duration, rate_hz)
            traj = design_payload_move(self.payload_move, t).trajectory()
            return references_of(self.scenario)(traj)
        return _joints(self.scenario, _sample(self.line, rate_hz))

    def plot(self, kind: Literal["motion", "joints", "learning"] = "motion") -> Figure:
        """A matplotlib figure of this plan (imported lazily); see
        :mod:`antiswing.outputs.plots`."""
        from antiswing.outputs import plots

        return plots.plot_plan(self, kind)


def _world(
    scenario: Scenario,
    smp: dict[str, FloatArray],
    r0: FloatArray | None = None,
    joints: JointTrajectory | None = None,
) -> WorldTrajectory:
    """The line plan's samples as the world-frame TCP trajectory ``r_A + s(t) u`` (``r0`` is
    ``scenario.r_start`` where the caller has it already; ``joints`` the joint references at
    the same samples, whose TCP path on a still base is this line, the same numbers)."""
    if joints is not None and scenario.move.path != "waypoints" and not scenario.vessel.moves:
        # the joint references' samples: finite, (N, 3), at their checked increasing times
        return WorldTrajectory._checked_already(smp["t"], joints.r, joints.v, joints.a)
    if scenario.move.path == "waypoints":
        from antiswing.planning.tcp_path import along_path, tcp_path_of

        return along_path(tcp_path_of(scenario), smp["t"], smp["s"], smp["sd"], smp["sdd"])
    if scenario.vessel.moves:  # the world line starts at b(0) + R(0) FK(q_A)
        start = scenario.r_start_world
    else:
        start = scenario.r_start if r0 is None else r0
    return WorldTrajectory.along_line(
        smp["t"], start, scenario.direction, smp["s"], smp["sd"], smp["sdd"]
    )


def _joints(scenario: Scenario, smp: dict[str, FloatArray]) -> JointTrajectory:
    """Joint references of the line plan's samples ``smp`` (see :func:`_line_joints`)."""
    cols = (smp["t"], smp["s"], smp["sd"], smp["sdd"])
    return _line_joints(scenario, cols, scenario.q_start, scenario.r_start)


class CheckedJoints(NamedTuple):
    """The joint references at the output rate and the samples the limit check used.

    Attributes
    ----------
    joints : JointTrajectory
        At the output samples (``K`` of them).
    checked : JointTrajectory
        At the output samples and the planning grid every ``CHECK_STEP`` (time-sorted), then
        the planning grid around each peak (time-sorted): what the joint limits and the
        metrics' maxima are taken over, whatever the output rate.
    """

    joints: JointTrajectory
    checked: JointTrajectory


#: Step of the first pass of the joint-limit check, s (on the planning grid, whatever the
#: output rate); each peak it finds is then refined on every planning-grid sample around it.
CHECK_STEP = 0.01


def _take(jt: JointTrajectory, k: NDArray[np.intp]) -> JointTrajectory:
    """The samples ``k`` of ``jt``."""
    arrays = {f.name: getattr(jt, f.name)[k] for f in fields(jt) if f.name != "joint_names"}
    return replace(jt, **arrays)


def _line_joints(
    scenario: Scenario, cols: tuple[FloatArray, ...], q_start: FloatArray, r0: FloatArray
) -> JointTrajectory:
    """Joint references along the line at samples ``cols = (t, s, sd, sdd)``.

    On a still base, the line from ``r0`` (``scenario.r_start``). On a moving vessel with
    feedforward compensation, the world line from ``b(0) + R(0) FK(q_A)`` taken into the base
    frame (:func:`~antiswing.planning.trajectory.joint_references` with the base state);
    without compensation, the same line as on a still base (its base axes), which the vessel
    then carries through the world.
    """
    if scenario.move.path == "waypoints":  # along the TCP path (planning/tcp_path.py)
        from antiswing.planning.tcp_path import along_path, path_references, tcp_path_of

        return path_references(scenario, along_path(tcp_path_of(scenario), *cols), q_start)
    if _base_line(scenario):  # the base frame's line: one compiled pass
        t, s, sd, sdd = cols
        return line_joint_trajectory(scenario.crane, t, r0, scenario.direction, s, sd, sdd, q_start)
    w = WorldTrajectory.along_line(cols[0], scenario.r_start_world, scenario.direction, *cols[1:])
    return joint_references(scenario.crane, w, q_start, scenario.vessel.base_state(w.t))


def _base_line(scenario: Scenario) -> bool:
    """Whether the joint references follow the line in the base frame: a line move (not TCP
    waypoints) without feedforward compensation of a moving vessel."""
    ff = scenario.vessel.moves and scenario.control.compensation == "feedforward"
    return scenario.move.path != "waypoints" and not ff


def _merged_columns(
    lp: LinePlan, smp: dict[str, FloatArray], grid: NDArray[np.intp]
) -> tuple[tuple[FloatArray, FloatArray, FloatArray, FloatArray], NDArray[np.intp] | None]:
    """The columns ``t, s, sd, sdd`` of the output samples and the grid samples ``grid`` merged
    in time (a grid sample within 1 ns of an output sample left out), and where the output
    samples are among them (None: they are all of them)."""
    t_out = smp["t"]
    on = _on_grid(lp, t_out)
    if on is not None:  # the output times are grid times: those grid samples are left out
        out_of_grid = np.ones(lp.t.size, dtype=bool)
        out_of_grid[on] = False
        grid = grid[out_of_grid[grid]]
    else:
        t_grid = lp.t[grid]
        near = np.searchsorted(t_out, t_grid)  # in [0, t_out.size]
        lo = np.abs(t_grid - t_out[np.maximum(near - 1, 0)])
        hi = np.abs(t_grid - t_out[np.minimum(near, t_out.size - 1)])
        grid = grid[np.minimum(lo, hi) > 1e-9]
    if grid.size == 0:  # every grid sample is an output sample (an output step of CHECK_STEP)
        return (t_out, smp["s"], smp["sd"], smp["sdd"]), None
    order = np.argsort(np.concatenate([t_out, lp.t[grid]]), kind="stable")
    t, s, sd, sdd = (
        np.concatenate([smp[key], y[grid]])[order]
        for key, y in (("t", lp.t), ("s", lp.s), ("sd", lp.sd), ("sdd", lp.sdd))
    )
    out = np.empty(t_out.size, dtype=np.intp)
    out_pos = np.flatnonzero(order < t_out.size)
    out[order[out_pos]] = out_pos
    return (t, s, sd, sdd), out


def _checked_joints(
    scenario: Scenario, lp: LinePlan, smp: dict[str, FloatArray], r0: FloatArray | None = None
) -> CheckedJoints:
    """Joint references at the output samples ``smp``, and the limit check on the planning grid.

    The limits must hold between the output samples too, whatever the output rate. A first
    pass runs the IK and Eqs. (26)-(27) along the output samples merged with the planning grid
    (step ``lp.dt`` <= 1 ms, fixed by the move and the pendulum) every ``CHECK_STEP``; around
    each joint's peak there (largest and smallest angle, largest ``|q'|`` and ``|q''|``) a
    second pass takes every planning-grid sample within ``CHECK_STEP``. The maxima are thus the
    planning grid's unless two peaks of a joint differ by less than what the first pass can
    resolve (``tests/planning/test_planner.py`` holds them to the whole grid's). The output
    samples' values are those of the output path alone. Along the line in the base frame, both
    passes are one compiled call
    (:func:`~antiswing.models.kinematics.refined_line_joint_trajectory`).
    """
    r0 = scenario.r_start if r0 is None else r0
    n = int(np.searchsorted(lp.t, smp["t"][-1] + 1e-12))  # grid samples up to the last output
    stride = max(1, int(CHECK_STEP / lp.dt + 1e-9))
    coarse = np.arange(0, n, stride)
    if coarse[-1] != n - 1:
        coarse = np.append(coarse, n - 1)
    cols, out = _merged_columns(lp, smp, coarse)
    # every grid sample within ``half`` of a peak of the first pass, less the first pass's
    half = stride * lp.dt * (1 + 1e-9)
    grid = (lp.t[:n], lp.s[:n], lp.sd[:n], lp.sdd[:n])
    if _base_line(scenario):
        first, both = refined_line_joint_trajectory(
            scenario.crane, cols, r0, scenario.direction, scenario.q_start, grid, stride, half
        )
    else:
        first = both = _line_joints(scenario, cols, scenario.q_start, r0)
        fine = _peak_windows(first.t, first.q, first.qd, first.qdd, grid[0], stride, half)
        if fine.size:  # each window from the first pass's branch at its next sample
            near = min(int(np.searchsorted(first.t, grid[0][fine[0]])), first.t.size - 1)
            second = _line_joints(scenario, tuple(y[fine] for y in grid), first.q[near], r0)
            joined = _join_passes(_passes(first), _passes(second))
            both = JointTrajectory(*joined, joint_names=first.joint_names)
    # the output samples: all of the first pass where no grid sample was merged in
    return CheckedJoints(first if out is None else _take(first, out), both)


def _objective(lp: LinePlan, metrics: dict[str, float]) -> tuple[bool, str]:
    misses = []
    if not lp.came_to_rest:
        misses.append(
            f"the TCP never comes to rest: {lp.motion_end_s - lp.problem.duration:.2f} s after "
            f"T_f it still moves at {float(lp.sd[-1]):.3g} m/s"
        )
    if metrics["final_position_error_m"] > OBJECTIVE_POSITION_M:
        misses.append(f"s(T_f) is {metrics['final_position_error_m']:.4g} m from the target")
    if metrics["tcp_speed_at_tf_m_s"] > OBJECTIVE_SPEED_M_S:
        misses.append(f"the TCP still moves at {metrics['tcp_speed_at_tf_m_s']:.4g} m/s at T_f")
    if metrics["residual_swing_deg"] > OBJECTIVE_SWING_DEG:
        misses.append(f"residual swing {metrics['residual_swing_deg']:.4g} deg")
    if metrics["min_tcp_speed_m_s"] < -1e-9:
        misses.append(f"the TCP reverses (s' down to {metrics['min_tcp_speed_m_s']:.4g} m/s)")
    if metrics["overshoot_m"] > OBJECTIVE_POSITION_M:
        misses.append(f"overshoot {metrics['overshoot_m']:.4g} m")
    if not misses:
        return True, "meets the control objective"
    return False, "misses the control objective: " + "; ".join(misses)


def line_metrics(lp: LinePlan) -> dict[str, float]:
    """Scalar metrics of a line plan (see ``docs/metrics.md``)."""
    pb = lp.problem
    at_tf = lp.at(pb.duration)
    s_tf, sd_tf, th_tf = at_tf.s, at_tf.sd, at_tf.theta
    return {
        "motion_end_s": lp.motion_end_s,
        "final_position_error_m": abs(s_tf - pb.distance),
        "rest_position_error_m": abs(float(lp.s[-1]) - pb.distance),
        "tcp_speed_at_tf_m_s": abs(sd_tf),
        "swing_at_tf_deg": math.degrees(abs(th_tf)),
        "max_swing_deg": math.degrees(float(np.abs(lp.theta).max())),
        "residual_swing_deg": math.degrees(lp.residual_swing),
        "peak_tcp_accel_m_s2": float(np.abs(lp.sdd).max()),
        "overshoot_m": max(0.0, float(lp.s.max()) - pb.distance),
        "min_tcp_speed_m_s": float(lp.sd.min()),
    }


def _world_error(scenario: Scenario, traj: WorldTrajectory, jt: JointTrajectory) -> float | None:
    """Largest distance (m) of the world TCP ``b + R FK(q)`` from the planned world line at
    equal times; None on a still vessel."""
    if not scenario.vessel.moves:
        return None
    rw = world_tcp(scenario.crane, jt.q, scenario.vessel.base_state(traj.t))
    return float(np.linalg.norm(rw - traj.r, axis=1).max())


class PlanSize(NamedTuple):
    """Upper bounds of a plan's sizes, known before it is computed.

    Attributes
    ----------
    motion_s : float
        Longest the motion may last, s (``paper``: ``T_f`` plus its longest settling time).
    grid_steps : int
        Planning-grid steps over ``motion_s``.
    output_samples : int
        Output samples over ``motion_s`` at the output rate.
    bytes : int
        Estimated peak memory of :func:`plan`, bytes.
    """

    motion_s: float
    grid_steps: int
    output_samples: int
    bytes: int


def plan_size(
    scenario: Scenario, method: Method | None = None, problem: LineProblem | None = None
) -> PlanSize:
    """Bounds of the sizes :func:`plan` would allocate, computed without allocating them
    (``problem`` is ``scenario.line_problem()`` where the caller has it already)."""
    m: Method = method or scenario.method
    problem = scenario.line_problem() if problem is None else problem
    p = problem.pendulum
    motion = problem.duration
    if m == "paper":
        motion += max(PAPER_SETTLE_MIN_S, PAPER_SETTLE_PERIODS * p.damped_period)
    elif m in SHAPER_METHODS:  # the shaper's length: ZV half a period, ZVD and EI one
        motion += (0.5 if m == "zv" else 1.0) * p.damped_period
    dt, _ = _grid(problem, scenario.rate_hz, closed_loop=m == "paper")
    steps = math.ceil(motion / dt) + math.ceil(
        RESIDUAL_PERIODS * p.damped_period / max(dt, p.damped_period / HOLD_STEPS_PER_PERIOD)
    )
    samples = math.floor(motion * scenario.rate_hz) + 2
    size = steps * PLAN_BYTES_PER_STEP + samples * PLAN_BYTES_PER_SAMPLE
    return PlanSize(motion, steps, samples, size)


def _check_output_samples(
    motion_s: float, rate_hz: float, max_samples: int = MAX_OUTPUT_SAMPLES
) -> None:
    samples = motion_s * rate_hz + 2
    if not samples <= max_samples:
        raise AntiswingError(
            f"the plan would hold {samples:,.0f} output samples ({motion_s:.4g} s at "
            f"{rate_hz:g} Hz), more than {max_samples:,}: lower output.rate_hz to "
            f"{math.floor((max_samples - 2) / motion_s):g} Hz or less, or shorten the move"
        )


def _check_size(scenario: Scenario, method: Method, problem: LineProblem) -> None:
    """Refuse, before allocating, a plan whose memory bound exceeds ``MAX_PLAN_BYTES``."""
    size = plan_size(scenario, method, problem)
    if size.bytes > MAX_PLAN_BYTES:
        raise AntiswingError(
            f"the {method} plan would take about {size.bytes / 2**30:.3g} GiB "
            f"({size.grid_steps:,} planning steps, {size.output_samples:,} output samples over "
            f"up to {size.motion_s:.4g} s), more than {MAX_PLAN_BYTES / 2**30:g} GiB: lower "
            "output.rate_hz, shorten the move or lengthen the cable"
        )
    if method != "paper":  # the paper's motion end is known after the plan (checked then)
        _check_output_samples(size.motion_s, scenario.rate_hz)


def _joint_metrics(
    jt: JointTrajectory, checked: JointTrajectory | None = None
) -> dict[str, list[float]]:
    """Start and end angles of ``jt``; peak speeds and accelerations over ``checked`` (the
    samples the limit check used), or over ``jt``."""
    ext = (jt if checked is None else checked).extremes
    return {
        "q_start_deg": np.degrees(jt.q[0]).tolist(),
        "q_end_deg": np.degrees(jt.q[-1]).tolist(),
        "max_abs_qd_deg_s": np.degrees(ext.qd_peak).tolist(),
        "max_abs_qdd_deg_s2": np.degrees(ext.qdd_peak).tolist(),
    }


class Planner(Protocol):
    """One method's planner (an entry of :data:`PLANNERS`): a scenario in, a checked
    :class:`Plan` with its world trajectory (``Plan.trajectory``) out; a hard constraint broken
    raises an :class:`~antiswing.errors.AntiswingError`."""

    def __call__(self, scenario: Scenario, /) -> Plan: ...


@dataclass(frozen=True)
class LineMethod:
    """The planner of a line method (``quintic``, ``paper``, ``zv``, ``zvd``, ``ei``,
    ``exact``, ``robust``): the line, or the arc of TCP waypoints, planned with
    :func:`plan_line`, turned into joint references and checked. A move too short for the
    joint limits is refused naming its numbers and the shortest feasible duration
    (:func:`antiswing.planning.memo.refusal`); ``move.duration = "shortest"`` searches it
    first (:func:`antiswing.planning.shortest.shortest_line_duration`)."""

    method: Method

    def __call__(self, scenario: Scenario, /) -> Plan:
        return _plan_line_scenario(scenario, self.method)


def _plan_payload_scenario(scenario: Scenario, /) -> Plan:
    """The planner of the ``payload`` method."""
    return _plan_payload(scenario, time.perf_counter())


#: The planner of each method by name, as ``scipy.integrate.solve_ivp``'s ``METHODS``: a new
#: method is a new entry (``docs/architecture.md``), not a branch of :func:`plan`.
PLANNERS: Mapping[str, Planner] = MappingProxyType(
    {**{m: LineMethod(m) for m in LINE_METHODS}, "payload": _plan_payload_scenario}
)


def plan(scenario: Scenario, method: Method | None = None) -> Plan:
    """Plan the scenario's move with its method (or ``method``) and check it.

    The method's planner is ``PLANNERS[method]`` (:data:`PLANNERS`).

    Parameters
    ----------
    scenario : Scenario
    method : str, optional
        Overrides ``scenario.method``.

    Returns
    -------
    Plan

    Raises
    ------
    AntiswingError
        An unknown method, or any hard constraint broken: unreachable or singular path, a joint
        limit, the acceleration limit, an infeasible duration, diverging learning.
    """
    m: Method = method or scenario.method
    planner = PLANNERS.get(m)
    if planner is None:
        raise AntiswingError(f"unknown method {m!r}; expected one of {', '.join(PLANNERS)}")
    startup_time(m)  # once per process (and method), not part of the plan's own time
    t0 = time.perf_counter()
    p = planner(scenario)
    return replace(p, metrics=replace(p.metrics, plan_time_s=time.perf_counter() - t0))


def _plan_line_scenario(scenario: Scenario, m: Method) -> Plan:
    """:class:`LineMethod`'s plan: TCP waypoints as the line of their arc, the refusals of the
    line methods, the shortest duration searched or a too-short one refused."""
    t0 = time.perf_counter()
    if scenario.move.path == "waypoints":  # TCP waypoints: the profile along the path's arc
        from antiswing.planning.tcp_path import check_reachable, line_scenario

        check_reachable(scenario)
        scenario = line_scenario(scenario)
    why_not = scenario.move.line_method_refusal()
    if why_not is None and abs(scenario.elevation) > math.radians(MAX_ELEVATION_DEG):
        why_not = f"the line methods take lines up to {MAX_ELEVATION_DEG:g} deg from horizontal"
    if why_not is not None:
        raise AntiswingError(why_not)
    from antiswing.planning.shortest import (
        line_violations,
        shortest_line_duration,
    )

    binding = None
    if scenario.move.shortest:
        best, binding = shortest_line_duration(scenario, m)
        scenario = replace(scenario, duration=best)
    try:
        p = _plan_line_method(scenario, m, t0)
    except LimitViolationError as e:
        if not _searches(scenario, m):
            raise  # (compensating: the vessel sets the joint speeds, not the move's duration)
        now = line_violations(scenario, m) or [Violation("", str(e))]
        raise refusal(
            f"the {m} method", scenario.duration, now, lambda: shortest_line_duration(scenario, m)
        ) from None
    if binding is None:
        return p
    return replace(p, metrics=replace(p.metrics, binding_limit=binding))


def replay_on_path(scenario: Scenario, lp: LinePlan) -> TcpPathReplay:
    """The 3-D replay of a line plan along the scenario's TCP waypoint path
    (:func:`antiswing.planning.tcp_path.replay_tcp_path`), on the pendulum of
    ``scenario.cable_length`` (the planned one, or another for a robustness study)."""
    from antiswing.planning.tcp_path import replay_tcp_path

    h = lp.dt  # the grid's half steps: s and s' by their cubic Hermite midpoints
    s_half, sd_half = _midpoints(lp.s), _midpoints(lp.sd)
    s_half[1::2] += 0.125 * h * (lp.sd[:-1] - lp.sd[1:])
    sd_half[1::2] += 0.125 * h * (lp.sdd[:-1] - lp.sdd[1:])
    return replay_tcp_path(
        scenario, _half_times(h, lp.t.size - 1), s_half, sd_half, lp.sdd_half, h,
        residual_periods=RESIDUAL_PERIODS, hold_steps_per_period=HOLD_STEPS_PER_PERIOD,
    )  # fmt: skip


def _replayed_on_path(scenario: Scenario, lp: LinePlan) -> tuple[LinePlan, dict[str, float]]:
    """A line plan along a TCP waypoint path with the swing of its 3-D replay
    (:func:`antiswing.planning.tcp_path.replay_tcp_path`): ``theta`` and ``theta_hold`` the
    cable's angle in the vertical plane through ``scenario.direction``; the metrics' swings
    (``swing_at_tf_deg``, ``max_swing_deg``, ``residual_swing_deg``) its angle from the
    vertical in any direction."""
    rp = replay_on_path(scenario, lp)
    lp = replace(lp, theta=rp.theta, thetad=rp.thetad, t_hold=rp.t_hold, theta_hold=rp.theta_hold)
    lm = line_metrics(lp)
    lm["residual_swing_deg"] = math.degrees(float(rp.total_hold.max()))
    k = int(np.clip(round(lp.problem.duration / lp.dt), 0, lp.t.size - 1))
    lm["swing_at_tf_deg"] = math.degrees(float(rp.total[k]))
    lm["max_swing_deg"] = math.degrees(float(rp.total.max()))
    return lp, lm


def _searches(scenario: Scenario, method: Method) -> bool:
    """Whether :func:`plan` answers a refused line plan with a search for the shortest feasible
    duration with every limit (not where the vessel's compensation sets the joint speeds, or
    the duration is the shortest already)."""
    from antiswing.planning.shortest import SHORTEST_METHODS

    compensating = scenario.vessel.moves and scenario.control.compensation == "feedforward"
    return method in SHORTEST_METHODS and not scenario.move.shortest and not compensating


def _check_moving_deck(scenario: Scenario, jt: JointTrajectory) -> None:
    """With feedforward compensation on a moving vessel the TCP heaves and rolls in the base
    frame (the deck's) as it holds its world path: the payload, at most a cable length below
    it, must clear ``limits.deck_height`` at every sample ``jt`` (base frame), not only at A
    and B, which the scenario checks."""
    deck = scenario.deck_height
    if deck is None or not (
        scenario.vessel.moves and scenario.control.compensation == "feedforward"
    ):
        return
    zmin = float(jt.r[:, 2].min())
    if zmin - scenario.cable_length <= deck:
        raise LimitViolationError(
            f"compensating the vessel motion, the TCP comes down to z = {zmin:.3f} m in the "
            f"moving base frame: the payload on its {scenario.cable_length:g} m cable would "
            f"reach the deck at limits.deck_height = {deck:g} m"
        )


def _plan_line_method(scenario: Scenario, m: Method, t0: float) -> Plan:
    """:func:`plan` for a line method."""
    problem = scenario.line_problem()
    _check_size(scenario, m, problem)
    lp = plan_line(problem, m, rate_hz=scenario.rate_hz, search_shortest=not _searches(scenario, m))
    _check_output_samples(lp.motion_end_s, scenario.rate_hz)
    smp = _sample(lp, scenario.rate_hz)
    r0 = scenario.r_start
    jt, checked = _checked_joints(scenario, lp, smp, r0)
    traj = _world(scenario, smp, r0, jt)
    bad = checked.limit_violations(scenario.crane)
    if bad and scenario.vessel.moves and scenario.control.compensation == "feedforward":
        raise LimitViolationError(  # a longer move does not help: the vessel sets the speed
            f"compensating the vessel motion (feedforward), {bad[0]}"
            + (f" (and {len(bad) - 1} more)" if len(bad) > 1 else "")
        )
    checked.check_limits(scenario.crane, bad)  # plan() makes it the shortest feasible duration
    _check_moving_deck(scenario, checked)
    lm = line_metrics(lp)
    max_swing = scenario.move.max_swing
    if max_swing is not None and lm["max_swing_deg"] > math.degrees(max_swing):
        raise LimitViolationError(
            f"the swing reaches {lm['max_swing_deg']:.3g} deg, above limits.max_swing_deg = "
            f"{math.degrees(max_swing):g}"
        )
    if scenario.move.path == "waypoints":  # the swing of the 3-D replay, not the planar model's
        lp, lm = _replayed_on_path(scenario, lp)
        smp = _sample(lp, scenario.rate_hz)
    ok, msg = _objective(lp, lm)
    metrics = PlanMetrics(
        method=m,
        success=ok,
        message=msg,
        cable_length_m=problem.pendulum.cable_length,
        distance_m=problem.distance,
        duration_s=problem.duration,
        plan_time_s=time.perf_counter() - t0,
        startup_s=startup_time(),
        learning=None
        if lp.learning is None
        else {
            "errors_m": lp.learning.errors_m.tolist(),
            "p_r_m": lp.learning.p_r_m.tolist(),
        },
        joints=_joint_metrics(jt, checked),
        tcp_world_max_error_m=_world_error(scenario, traj, jt),
        binding_limit=None,
        **lm,
    )
    return Plan(
        scenario=scenario, line=lp, samples=smp, trajectory=traj, joints=jt, metrics=metrics
    )


@dataclass(frozen=True, eq=False)
class FeasiblePlan:
    """A plan at the scenario's duration or, where that is too short, at the shortest feasible.

    Attributes
    ----------
    plan : Plan
        Its ``plan.scenario.duration`` is the duration planned for.
    note : str or None
        Why another duration was used (None when the scenario's was).
    """

    plan: Plan
    note: str | None = None


def shortest_note(shortest_s: float, duration_s: float) -> str:
    """The note of a method planned at its shortest feasible duration instead of the scenario's."""
    return (
        f"planned at its shortest feasible duration, {shortest_s:.3f} s; the scenario's "
        f"{duration_s:g} s is too short for it"
    )


_R = TypeVar("_R")


def at_shortest_if_too_short(
    run: Callable[[float | None], _R], duration: float
) -> tuple[_R, InfeasibleDurationError | None]:
    """``run(None)`` (at the given ``duration``, s), or where that is refused as too short for
    the method, ``run(t_min)`` at the shortest feasible duration the refusal names, with the
    refusal.

    Raises
    ------
    InfeasibleDurationError
        The refusal, where it names no longer feasible duration.
    """
    try:
        return run(None), None
    except InfeasibleDurationError as err:
        t_min = err.shortest_feasible_s
        if not (math.isfinite(t_min) and t_min > duration):
            raise
        return run(t_min), err


def plan_feasible(scenario: Scenario, method: Method | None = None) -> FeasiblePlan:
    """:func:`plan`, or where the duration is too short for the method (``robust`` on the paper's
    3 s), the same move at its shortest feasible duration, saying so.

    Raises
    ------
    AntiswingError
        As :func:`plan`, for any other reason than a too-short duration.
    """
    p, short = at_shortest_if_too_short(
        lambda T: plan(scenario if T is None else replace(scenario, duration=T), method),
        scenario.duration,
    )
    if short is None:
        return FeasiblePlan(p)
    note = shortest_note(short.shortest_feasible_s, scenario.duration)
    return FeasiblePlan(p, f"{note} ({short})")


def _plan_payload(scenario: Scenario, t0: float) -> Plan:
    """The ``payload`` method (:mod:`antiswing.planning.payload_path`) as a :class:`Plan`."""
    res = plan_payload(scenario)
    mv, d, jt, rp = res.move, res.design, res.joints, res.replay
    sc = replace(scenario, duration=mv.duration)
    pm = payload_metrics(res)
    problem = LineProblem(
        pendulum=Pendulum(mv.cable_start, 0.0, mv.gravity, 0.0),
        distance=mv.path.length,
        duration=mv.duration,
        max_accel=scenario.max_accel,
    )
    lp = LinePlan(
        method="payload", problem=problem, dt=rp.dt, t=rp.t, s=rp.u, sd=rp.ud, sdd=rp.udd,
        theta=pm.replay_theta, thetad=pm.replay_thetad, motion_end_s=mv.duration,
        t_hold=rp.t_hold, theta_hold=rp.swing_hold, learning=None, sdd_half=rp.udd_half,
    )  # fmt: skip
    smp = {"t": d.t, "s": d.u, "sd": d.ud, "sdd": d.udd, "theta": pm.theta, "thetad": pm.thetad}
    metrics = PlanMetrics(
        method="payload",
        cable_length_m=mv.cable_start,
        distance_m=mv.path.length,
        duration_s=mv.duration,
        plan_time_s=time.perf_counter() - t0,
        startup_s=startup_time(),
        learning=None,
        joints=_joint_metrics(jt),
        binding_limit=res.binding_limit,
        success=pm.success,
        message=pm.message,
        **pm.values,
    )
    return Plan(
        scenario=sc, line=lp, samples=smp, trajectory=d.trajectory(), joints=jt, metrics=metrics,
        payload_move=mv,
    )  # fmt: skip
