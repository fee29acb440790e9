"""The ``robust`` method's solver: the minimax design by sequential linear programming.

The problem is :mod:`antiswing.planning.minimax`'s (the least worst residual swing over a band of
cables, at the move's duration, within the line limits). The small-swing model makes it one
linear program (HiGHS's dual simplex through ``highspy``); the nonlinear model is then met by
sequential linear programming: the pendulums of the band are integrated by RK4 with their
variational equations (the gradient in ``c`` in one pass per length), the LP step is taken in a
trust region, projected back onto the terminal conditions by Newton steps, and kept if a merit
(worst residual plus penalised limit violation) went down. HiGHS is the field's well-kept LP
solver (scipy's ``linprog`` wraps it, but cannot add rows to a solved LP nor start from a basis:
see :class:`antiswing.planning.highs_lp.LinearProgram`); the model, its variational equations
and the RK4 kernel are ours because they must be the planner's model (the judge replays the plan
in it, :mod:`antiswing.checks.robustness`).
"""

from __future__ import annotations

import math
from typing import Any, NamedTuple

import numpy as np
from numpy.typing import NDArray

from antiswing.errors import InfeasibleDurationError
from antiswing.models.payload import Pendulum
from antiswing.planning.flatness import flat_nodes, solve_flat_move
from antiswing.planning.highs_lp import LinearProgram, basic_status
from antiswing.planning.minimax import (
    MinimaxMove,
    RobustParams,
    band_end_states,
    basis_end_rows,
    cut_rows,
    gl_grid,
    limit_rows,
    predict_rows,
    sample_basis,
    sdd_by_point,
    time_scale,
    uniform_grid,
)

__all__ = ["solve_minimax_move"]

FloatArray = NDArray[np.float64]

#: Directions of the polygon that bounds the 2-norm of each residual state in the LP: the LP's
#: bound is within 1 / cos(pi / 12) - 1 = 3.5 % of the norm.
_DIRECTIONS = 12
_PHI = np.linspace(0.0, 2 * np.pi, _DIRECTIONS, endpoint=False)
#: Refinement iterations in the nonlinear model after the linear design.
MAX_REFINEMENTS = 12
#: The refinement stops when a step lowers the worst residual by less than this fraction.
REFINE_RTOL = 1e-2
#: Weight of the limits' (scaled) violation against the residual swing (rad) in the merit.
PENALTY = 10.0
#: Bound on each coefficient ``|c_k|``, rad (each basis function peaks at 1): it keeps the
#: design away from large cancelling coefficients, whose swing the grid would not resolve.
COEFFICIENT_BOUND = 1.0
#: Margin of s' at mid-move, relative to the mean speed ``p / T``.
SPEED_MARGIN = 1e-3
#: Relative margin kept below the acceleration limit.
ACCEL_MARGIN = 1e-4
#: Every how many grid points a limit row always enters the LP.
_ROW_STRIDE = 32
#: The limits' grid is this many times finer than the model's.
_LIMIT_REFINE = 8


class _LastLP(NamedTuple):
    """The last step's solved LP, kept to re-solve in a smaller trust region."""

    lin: _Linearised
    lp: LinearProgram
    rows: NDArray[np.bool_]
    idx: NDArray[np.intp]


class _Linearised(NamedTuple):
    """The design model linearised at ``c`` (see :func:`solve_minimax_move`)."""

    c: FloatArray
    end: FloatArray  # (J, 2) final th, th' per cable length
    e0: FloatArray  # (J D,) the polygon rows' values, rad
    j0: FloatArray  # (J D, K) their gradients (these and the rest empty without gradients)
    gval: FloatArray  # (G,) limit rows, <= 0 when met
    gjac: FloatArray  # (G, K + 1): the last column (the LP's bound r) is zero
    F: FloatArray  # (2,) terminal conditions, scaled
    A: FloatArray  # (2, K)
    over: float  # the limits' violation beyond their tolerance (see _Design.violation)

    @property
    def worst(self) -> float:
        """The polygon's bound on the largest residual amplitude, rad."""
        return float(self.e0.max())

    @property
    def gradient(self) -> bool:
        """Whether the gradients are there (see :meth:`_Design.linearise`)."""
        return bool(self.gjac.shape[0] > 0)


class _Design:
    """The discretised design problem of one move (grids, scales, the model and its linearisation).

    Its own type rather than closures so that the pieces are named and testable.
    """

    def __init__(
        self,
        pendulum: Pendulum,
        distance: float,
        duration: float,
        max_accel: float,
        prm: RobustParams,
    ) -> None:
        T, p = float(duration), float(distance)
        K, n = prm.basis, prm.steps
        self.pendulum, self.T, self.p, self.K, self.n = pendulum, T, p, K, n
        self.dt = T / n
        # the limits on a grid _LIMIT_REFINE times finer than the model's (a sharp minimum of s'
        # can dip between the model's points); the model takes every _LIMIT_REFINE-th point
        self.fine = uniform_grid(K, 2 * _LIMIT_REFINE * n + 1)
        self.scale = time_scale(T)
        gl_x, gl_w = flat_nodes()  # the same 96 nodes as exact's (computed at the first use)
        tq = 0.5 * T * (gl_x + 1.0)
        self.quad = gl_grid(K)
        wq = 0.5 * T * gl_w
        self.terminal_w = np.stack([wq, wq * (T - tq)])  # rows: s'(T), s(T)
        l0 = pendulum.cable_length
        self.lengths, self.zetas = prm.members(pendulum)  # the nominal payload: zero anyway
        self.omegas = np.sqrt(pendulum.g / self.lengths)
        self.amax = float(max_accel) * (1.0 - ACCEL_MARGIN)
        self.vscale = p / T
        self.target = np.array([0.0, p])
        self.eq_scale = np.array([self.vscale, p])
        # s' >= a margin that vanishes like tau^3 at the ends (as s' does), so that sampling
        # cannot hide a reversal between the grid's points
        nf = _LIMIT_REFINE * n
        tin = np.arange(1, nf) / nf
        self.speed_floor = SPEED_MARGIN * (4 * tin * (1 - tin)) ** 3
        # near the ends s' = th''''(0) t^3 (-l / 6 cos phi) and (T - t)^3 th''''(T) (l / 6 cos phi):
        # rows that keep both signs right (s'' = s''' = 0 there, so a grid cannot see it)
        self.end_rows = basis_end_rows(K)
        # s' ~ (l |th''''| / (6 T cos phi)) tau^3 near the ends, th'''' in tau; ask twice the
        # floor's 64 SPEED_MARGIN (p / T) tau^3, in the rows' units
        cphi = math.cos(pendulum.elevation)
        self.rows: NDArray[np.bool_] | None = None
        # the last step's optimal basis (HiGHS's), its limit rows and how many rows precede them
        self.basis: tuple[Any, NDArray[np.intp], int] | None = None
        self.last: _LastLP | None = None
        self.end_margin = 2 * 64 * SPEED_MARGIN * self.vscale * 6 * T * cphi / (l0 * 6144.0)
        half_margin = np.full(2 * nf + 1, 0.5 * ACCEL_MARGIN)
        self.tolerance = np.concatenate(
            [half_margin, half_margin, 0.5 * self.speed_floor, np.full(2, 0.5 * self.end_margin)]
        )
        self.half_tolerance = 0.5 * self.tolerance  # a row the step breaks by more is a cut

    def terminal(self, c: FloatArray) -> tuple[FloatArray, FloatArray]:
        """``(s'(T), s(T) - p)`` scaled by ``(p / T, p)``, shape (2,), and its Jacobian (2, K)."""
        uq, duq = sdd_by_point(self.pendulum, c, self.quad, self.scale)
        F = (self.terminal_w @ uq - self.target) / self.eq_scale
        duq = np.ascontiguousarray(duq.T)  # (K, 96): the layout BLAS saw, the same sums
        return F, (self.terminal_w @ duq.T) / self.eq_scale[:, None]

    def project(self, c: FloatArray) -> FloatArray:
        """``c`` moved (minimum-norm Newton steps) onto the terminal conditions."""
        for _ in range(8):
            F, A = self.terminal(c)
            f = F.tolist()  # two numbers: tested in Python, not by numpy calls
            if not all(map(math.isfinite, f)) or max(map(abs, f)) <= 1e-14:
                break
            c = c + np.linalg.lstsq(A, -F, rcond=None)[0]
        return c

    def linearise(self, c: FloatArray, gradient: bool = True) -> _Linearised:
        """The model and its gradient at ``c``.

        Without ``gradient``: the values alone (the final states, the polygon and limit rows,
        the same numbers bit for bit), enough for :meth:`merit`; the gradients and terminal
        conditions are empty. A trial step is judged so, and linearised only if it is kept.
        """
        pend = self.pendulum
        uf, duf = sdd_by_point(pend, c, self.fine, self.scale, gradient)
        u, du = uf[::_LIMIT_REFINE], duf[::_LIMIT_REFINE].T
        g, phi = pend.g, pend.elevation
        end, jac = band_end_states(u, du, self.lengths, self.zetas, g, phi, self.dt, gradient)
        om = self.omegas
        e0 = (np.outer(end[:, 0], _COS) + np.outer(end[:, 1] / om, _SIN)).ravel()
        ends = self.end_rows @ c + self.end_margin
        dtf = self.dt / _LIMIT_REFINE
        gval, gjac = limit_rows(uf, duf, self.amax, dtf, self.vscale, self.speed_floor, ends,
                                 self.end_rows)  # fmt: skip
        over = max(0.0, float((gval - self.tolerance).max()))  # see violation()
        if not gradient:
            none = np.empty((0, self.K))
            return _Linearised(c, end, e0, none, gval, gjac, np.empty(0), none, over)
        j0 = (
            jac[:, 0, None, :] * _COS[None, :, None]
            + (jac[:, 1, :] / om[:, None])[:, None, :] * _SIN[None, :, None]
        ).reshape(-1, self.K)
        F, A = self.terminal(c)
        return _Linearised(c, end, e0, j0, gval, gjac, F, A, over)

    def amplitudes(self, end: FloatArray) -> FloatArray:
        """Residual amplitudes ``sqrt(th^2 + (th' / w)^2)`` (rad) of final states (J, 2)."""
        return np.asarray(np.hypot(end[:, 0], end[:, 1] / self.omegas))

    def violation(self, lin: _Linearised) -> float:
        """How far the limits are broken beyond their tolerance (scaled; 0 when met).

        The tolerance is half the margins: ``ACCEL_MARGIN / 2`` of the acceleration limit, half
        the speed floor."""
        return lin.over

    def merit(self, lin: _Linearised) -> float:
        """The refinement's merit: the polygon's worst residual (rad) plus the penalised
        violation of the limits."""
        return lin.worst + PENALTY * self.violation(lin)

    def predicted_worst(self, lin: _Linearised, s: FloatArray) -> float:
        """The linearised model's worst residual after the step ``s`` (rad)."""
        return float((lin.e0 + lin.j0 @ s).max())

    def step(self, lin: _Linearised, radius: float) -> FloatArray | None:
        """The LP step: least polygon bound subject to the linearised limits and terminal
        conditions, within ``|step_k| <= radius``; None if that LP is infeasible.

        The limit rows are many (every grid point) and mostly slack: the LP takes every
        ``_ROW_STRIDE``-th of them, the near-active local peaks, and any row the step would break
        (a cutting-plane loop: the rows are added to the solved LP, which HiGHS's dual simplex
        re-solves from its basis), so that it stays small. Each step's LP starts from the
        previous step's optimal basis (the rows are the same constraints, re-linearised).
        """
        K = self.K
        g, G = lin.gval, lin.gjac
        lo = np.append(np.maximum(-radius, -COEFFICIENT_BOUND - lin.c), -np.inf)
        hi = np.append(np.minimum(radius, COEFFICIENT_BOUND - lin.c), np.inf)
        nr = lin.e0.size
        last = self.last
        if last is not None and last.lin is lin and last.lp.current():
            # the same linearisation in a smaller trust region (the last step was rejected):
            # the solved LP with new bounds, from its optimal basis
            lp, rows, idx = last.lp, last.rows.copy(), last.idx
            lp.bounds(lo, hi)
        else:
            lp, rows, idx = self._new_lp(lin, lo, hi)
        self.last = None
        for _ in range(6):
            x = lp.solve()
            if x is None:
                return None
            s = x[:K]
            add = cut_rows(predict_rows(g, G, s, self.fine.shape[0]), self.half_tolerance, rows)
            if add.size == 0:
                self.rows = rows  # the rows that mattered, kept for the next step
                self.basis = (lp.snapshot(), idx, nr + 2)
                self.last = _LastLP(lin, lp, rows, idx)
                return s
            lp.add_rows(G[add], -g[add])
            rows[add] = True
            idx = np.concatenate([idx, add])
        return None

    def _new_lp(
        self, lin: _Linearised, lo: FloatArray, hi: FloatArray
    ) -> tuple[LinearProgram, NDArray[np.bool_], NDArray[np.intp]]:
        """The step's LP at ``lin`` with its first rows (see :meth:`step`), warm-started from the
        previous step's basis; returns it, the limit rows in it (mask) and their order."""
        K = self.K
        g, G = lin.gval, lin.gjac
        rows = self.rows.copy() if self.rows is not None else np.zeros(g.size, dtype=bool)
        rows[::_ROW_STRIDE] = True
        inner = np.zeros(g.size, dtype=bool)
        inner[1:-1] = (g[1:-1] >= g[:-2]) & (g[1:-1] >= g[2:])
        rows |= inner & (g > -0.3)
        cost = np.zeros(K + 1)
        cost[K] = 1.0
        nr = lin.e0.size
        idx = np.flatnonzero(rows)
        # the polygon rows, the terminal conditions, then the limit rows
        M = np.zeros((nr + 2 + idx.size, K + 1))
        M[:nr, :K] = lin.j0
        M[:nr, K] = -1.0
        M[nr : nr + 2, :K] = lin.A
        np.take(G, idx, axis=0, out=M[nr + 2 :])
        row_hi = np.concatenate([-lin.e0, -lin.F, -g[idx]])
        row_lo = np.full(row_hi.size, -np.inf)
        row_lo[nr : nr + 2] = row_hi[nr : nr + 2]
        lp = LinearProgram(cost, lo, hi, M, row_lo, row_hi)
        if self.basis is not None:  # the previous step's basis, row by row; new rows basic
            snap, last_idx, nh = self.basis
            status = snap.row_status
            by_row = np.full(g.size, basic_status(), dtype=object)
            by_row[last_idx] = status[nh:]
            lp.warm_start(snap.col_status, status[:nh] + by_row[idx].tolist())
        return lp, rows, idx


_COS, _SIN = np.cos(_PHI), np.sin(_PHI)


def _start(d: _Design, kind: str) -> _Linearised | None:
    """A start of the refinement: the linear model's LP solution (from ``c = 0``, where the
    linearisation is the small-swing model, no trust region needed), or the ``exact`` design
    projected on the basis (feasible wherever ``exact`` is). None if there is none."""
    if kind == "linear":
        c = d.step(d.linearise(np.zeros(d.K)), radius=1e3)
        if c is None:
            return None
    else:
        ex = solve_flat_move(d.pendulum, d.p, d.T)
        if not ex.residual < 1e-9 * max(d.p, 1.0):
            return None
        tgrid = np.linspace(0.0, 1.0, 4 * d.K + 1)
        B = sample_basis(d.K, d.T, tgrid)[:, 0, :]
        c = np.asarray(np.linalg.lstsq(B.T, ex.swing(tgrid * d.T).theta, rcond=None)[0], float)
        if not np.all(np.abs(c) <= COEFFICIENT_BOUND):
            return None
    lin = d.linearise(d.project(c))
    return lin if np.all(np.isfinite(lin.e0)) else None


def _refine(d: _Design, lin: _Linearised) -> tuple[_Linearised, int]:
    """Sequential linear programming in the nonlinear model from ``lin``, with a trust region
    and the merit ``worst + PENALTY * violation`` (the LP step meets the linearised limits; the
    nonlinear model may miss them a little, the next steps restore them). Returns the best
    design within the limits met on the way (or the last one if none) and the iterations."""
    best = lin if d.violation(lin) == 0.0 else None
    radius = 0.1 * max(float(np.abs(lin.c).max()), 1e-3)
    iterations = 0
    while iterations < MAX_REFINEMENTS:
        iterations += 1
        if not lin.gradient:
            lin = d.linearise(lin.c)
        s = d.step(lin, radius)
        if s is None:
            radius *= 0.5
            continue
        if float(np.abs(s).max()) < 1e-10:
            break
        trial = d.linearise(d.project(lin.c + s), gradient=False)  # judged by its values
        predicted = d.merit(lin) - d.predicted_worst(lin, s)
        actual = d.merit(lin) - d.merit(trial)
        if np.isfinite(actual) and actual > 0.1 * predicted and actual > 0:
            lin = trial  # linearised (with its gradients, the same values) if a step follows
            if d.violation(lin) == 0.0 and (best is None or lin.worst < best.worst):
                best = lin
            if actual < REFINE_RTOL * lin.worst and d.violation(lin) == 0.0:
                break
            if actual > 0.75 * predicted:
                radius = min(2.0 * radius, 1.0)
        else:
            radius *= 0.5
            if radius < 1e-7:
                break
    return (best if best is not None else lin), iterations


def solve_minimax_move(
    pendulum: Pendulum,
    distance: float,
    duration: float,
    max_accel: float,
    params: RobustParams | None = None,
) -> MinimaxMove:
    """The move of ``distance`` (m) in ``duration`` (s) least sensitive to the cable over a band.

    The minimax problem is solved first on the small-swing (linear) model, where it is one linear
    program, then refined in the nonlinear model by sequential linear programming: linearise at
    the current design, take the LP step within a trust region, project back onto the terminal
    conditions (Newton), keep the step if the largest residual swing went down and the limits
    hold, halve the trust region otherwise.

    Parameters
    ----------
    pendulum : Pendulum
        The nominal payload.
    distance : float
        Displacement ``p``, m (> 0).
    duration : float
        Duration ``T``, s (> 0).
    max_accel : float
        Limit on ``|s''|``, m/s^2.
    params : RobustParams, optional
        Band, number of lengths and basis functions; ``tolerance`` must be > 0.

    Returns
    -------
    MinimaxMove

    Raises
    ------
    InfeasibleDurationError
        If no move of this duration meets the limits (``shortest_feasible_s`` is NaN: the caller
        searches it).
    """
    prm = params or RobustParams()
    if not prm.tolerance > 0:
        raise ValueError("solve_minimax_move needs a tolerance > 0; 0 is the first-order design")
    if not (math.isfinite(duration) and duration > 0):
        raise ValueError(f"duration must be > 0 s, got {duration}")
    d = _Design(pendulum, distance, duration, max_accel, prm)
    T, p = d.T, d.p
    # 1. the linear model: one LP from c = 0, no trust region needed (it is exact there); the
    # exact design (feasible wherever `exact` is) is the other candidate start
    iterations = 0
    best: _Linearised | None = None
    for start in ("linear", "exact"):
        lin0 = _start(d, start)
        if lin0 is None:
            continue
        lin, n_it = _refine(d, lin0)
        iterations += n_it
        if d.violation(lin) == 0.0 and (best is None or lin.worst < best.worst):
            best = lin
        if best is not None:  # the exact design is only the fallback start
            break
    if best is None:
        raise InfeasibleDurationError(
            f"no robust move of {p:g} m in {T:g} s within the line limits", math.nan
        )
    lin = best
    c = lin.c
    resid = float(np.abs(d.terminal(c)[0] * d.eq_scale).max())
    if not (d.violation(lin) == 0.0 and np.all(np.isfinite(lin.e0)) and resid < 1e-9 * max(p, 1)):
        raise InfeasibleDurationError(
            f"no robust move of {p:g} m in {T:g} s within the line limits", math.nan
        )
    return MinimaxMove(
        pendulum=pendulum,
        distance=p,
        duration=T,
        coefficients=c,
        cable_lengths=d.lengths,
        damping_ratios=d.zetas,
        residual_swing=d.amplitudes(lin.end),
        residual=resid,
        iterations=iterations,
        success=True,
        message="converged",
    )
