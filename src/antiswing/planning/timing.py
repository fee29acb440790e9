"""The ``optimal`` timing of a ``payload`` move: minimum time along the designed path.

The payload keeps its designed path ``P(u)`` (line, arc, waypoints; the same path as the timing
law's, :mod:`antiswing.planning.payload_path`); only the timing changes. ``u(t)`` is a chain of
five integrators whose fifth derivative is constant on each of ``N`` equal intervals of the
free duration ``T`` (so ``u..u''''`` are continuous: the order the joint accelerations need,
``docs/methods.md``); with a hoist, the cable ``l(t)`` is a chain of three (``l''`` continuous,
``l'''`` piecewise constant), independent of ``u``. A direct method (CasADi's ``Opti``, IPOPT)
minimises ``T`` subject to, at ``M`` points per interval and at the end:

* the flat output: ``y = P(u)`` and its derivatives (Faa di Bruno), the TCP
  ``r = y + l e``, ``e = w / |w|``, ``w = y'' + g e_z``, with ``r'`` and ``r''``
  (:func:`~antiswing.planning.payload_path.tcp_terms`, symbolically);
* the joints: ``q`` a decision variable with ``FK(q) = r`` (the product of exponentials,
  Eq. 3, :func:`casadi_tcp`), ``q' = J^-1 r'``, ``q'' = J^-1 (r'' - J' q')``, within the
  crane's ranges, speeds and accelerations;
* ``|r''| <= limits.max_accel``, the cable within ``limits.max_swing_deg`` of the vertical,
  ``|l'|`` and ``|l''|`` within the winch's limits, ``l`` between its end values, ``u' >= 0``;
* rest to rest: ``u(0) = 0``, ``u(T) = L``, ``u'..u''''`` zero at both ends; ``l`` from
  ``l0`` to ``l0 + h`` with ``l' = l'' = 0`` at both ends.

The limits are tightened by a margin (0.1 %, then 1 %, 3 % if the output grid still finds a
violation between the points); the result is checked by the planner's own
:func:`~antiswing.planning.payload_path.limit_violations` at the output rate, and any
violation is an error there. The initial guess is the smooth timing law's shortest move.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from antiswing.errors import AntiswingError
from antiswing.models.joint_trajectory import JointTrajectory
from antiswing.models.kinematics import Crane
from antiswing.planning.paths import (
    ArcPath,
    LinePath,
    PathDerivatives,
    PathGeometry,
    PiecewiseTiming,
    WaypointPath,
    faa_di_bruno,
)
from antiswing.planning.payload_path import (
    PayloadDesign,
    PayloadLimits,
    PayloadMove,
    References,
    design_payload_move,
    limit_violations,
    tcp_terms,
)

__all__ = [
    "MinimumTime",
    "OptimalTiming",
    "casadi_path",
    "casadi_tcp",
    "limit_usage",
    "optimal_timing",
    "solve_minimum_time",
    "timed_move",
]

FloatArray = NDArray[np.float64]
#: Intervals ``N`` and check points per interval ``M`` of the optimal control problem.
INTERVALS = 40
POINTS = 4
#: Margins by which the limits are tightened, tried in turn.
MARGINS = (1e-3, 1e-2, 3e-2)
PATH_ORDER = 5
CABLE_ORDER = 3


def _casadi() -> Any:
    try:
        import casadi
    except ImportError:
        raise AntiswingError(
            "planner.timing = 'optimal' needs CasADi: pip install antiswing[optimal]"
        ) from None
    return casadi


def casadi_tcp(crane: Crane, q: Any) -> Any:
    """TCP position by the product of exponentials (Eq. 3), CasADi symbols ``q`` (3,)."""
    ca = _casadi()
    T = ca.SX.eye(4) if isinstance(q, ca.SX) else ca.MX.eye(4)
    for i in range(crane.n_joints):
        w, v = crane.Slist[:3, i], crane.Slist[3:, i]
        W = ca.DM(np.array([[0, -w[2], w[1]], [w[2], 0, -w[0]], [-w[1], w[0], 0]]))
        s, c = ca.sin(q[i]), ca.cos(q[i])
        R = ca.DM.eye(3) + s * W + (1 - c) * (W @ W)
        G = q[i] * ca.DM.eye(3) + (1 - c) * W + (q[i] - s) * (W @ W)
        E = ca.vertcat(ca.horzcat(R, G @ ca.DM(v)), ca.DM([[0, 0, 0, 1]]))
        T = T @ E
    return (T @ ca.DM(crane.M))[:3, 3]


def casadi_path(path: PathGeometry, u: Any) -> PathDerivatives:
    """``P(u)`` and its first four derivatives in ``u`` as CasADi column vectors (3, 1): the
    same curves as the paths' ``evaluate`` (a waypoint path's B-spline as its piecewise
    polynomials, ``scipy.interpolate.PPoly.from_spline``, the span picked by ``if_else``)."""
    ca = _casadi()
    if isinstance(path, LinePath):
        d = ca.DM((path.end - path.start) / path.length)
        z = ca.DM.zeros(3)
        return PathDerivatives(ca.DM(path.start) + u * d, d, z, z, z)
    if isinstance(path, ArcPath):
        L, R = path.length, path.radius
        w = path.slew / L
        d0 = path.start - path.axis_point
        psi = math.atan2(d0[1], d0[0]) + w * u
        c, s = ca.cos(psi), ca.sin(psi)
        cs = [(c, s), (-s, c), (-c, -s), (s, -c)]
        out = [R * w**k * ca.vertcat(cs[k % 4][0], cs[k % 4][1], 0) for k in range(5)]
        ap = path.axis_point
        out[0] = out[0] + ca.vertcat(ap[0], ap[1], path.start[2] + path.dz * u / L)
        out[1] = out[1] + ca.DM([0.0, 0.0, path.dz / L])
        return PathDerivatives(*out)
    if isinstance(path, WaypointPath):
        spl = path._spline  # type: ignore[attr-defined]
        deg = int(spl.k)
        x = np.unique(np.asarray(spl.t[deg : len(spl.t) - deg], dtype=float))  # the spans
        # Taylor coefficients on each span from its left end: D^j P(x_i), j = 0..deg
        taylor = np.stack([np.asarray(spl(x[:-1], nu=j)) for j in range(deg + 1)])
        parts: list[Any] = []
        for k in range(5):
            span: Any = None
            for i in range(x.size - 2, -1, -1):  # the span of u, by nested if_else
                du = u - x[i]
                val: Any = 0
                for j in range(deg, k - 1, -1):  # Horner: sum_j D^j P du^(j - k) / (j - k)!
                    val = val * du / (j - k + 1) + ca.DM(taylor[j, i])
                span = val if span is None else ca.if_else(u < x[i + 1], val, span)
            parts.append(span)
        return PathDerivatives(*parts)
    raise AntiswingError(f"planner.timing = 'optimal' has no path of type {type(path).__name__}")


def limit_usage(
    crane: Crane, design: PayloadDesign, q: FloatArray, qd: FloatArray, qdd: FloatArray,
    limits: PayloadLimits, hoist: bool,
) -> dict[str, float]:  # fmt: skip
    """Each limit's peak use (peak over bound) on a design and its joint references, by the
    names of ``binding_limit`` (joint ranges as the larger fraction of the way to an end)."""
    out: dict[str, float] = {}
    if hoist:
        out["winch_speed"] = float(np.abs(design.ld).max()) / limits.winch_speed
        out["winch_accel"] = float(np.abs(design.ldd).max()) / limits.winch_accel
    out["max_accel"] = float(np.linalg.norm(design.tcp.a, axis=1).max()) / limits.max_accel
    out["max_swing"] = float(design.swing.max()) / limits.max_swing
    for i, name in enumerate(crane.joint_names):
        out[f"joint_{name}_speed"] = float(np.abs(qd[:, i]).max()) / crane.qd_max[i]
        out[f"joint_{name}_acceleration"] = float(np.abs(qdd[:, i]).max()) / crane.qdd_max[i]
    return out


@dataclass(frozen=True, eq=False)
class OptimalTiming:
    """The result of :func:`optimal_timing` (as scipy's ``OptimizeResult``).

    Attributes
    ----------
    move : PayloadMove
        The move with its optimal ``path_timing`` (and ``cable_timing``), duration ``T`` (s).
    design : PayloadDesign
        Its design at the output rate.
    joints : JointTrajectory
        Its joint references at the output rate (every limit met there).
    status : str
        IPOPT's return status of the last solve.
    message : str
        What happened (the broken limit, if any).
    margin : float
        The margin by which the limits were tightened in the accepted solve.
    binding_limit : str
        The limit most used over the move (several bind at a minimum-time solution).
    usage : dict of str to float
        Peak use of each limit (1 = at the bound) on the output grid.
    intervals, points : int
        ``N`` and ``M``.
    """

    move: PayloadMove
    design: PayloadDesign
    joints: JointTrajectory
    status: str
    message: str
    margin: float
    binding_limit: str
    usage: dict[str, float]
    intervals: int
    points: int


def _taylor(x: Any, c: Any, dt: Any, order: int) -> list[Any]:
    """State ``x`` (u^(0..order-1)) after ``dt`` under the constant ``u^(order) = c``."""
    full = [x[i] for i in range(order)] + [c]
    out = []
    for k in range(order):
        acc: Any = 0
        for j in range(order, k - 1, -1):
            acc = acc * dt / (j - k + 1) + full[j]
        out.append(acc)
    return out


def _propagate(x0: FloatArray, top: FloatArray, h: float) -> FloatArray:
    """Node states of a chain of integrators from ``x0`` under ``top``, shape (N + 1, n)."""
    xs = [np.asarray(x0, dtype=float)]
    for c in top:
        xs.append(np.array(_taylor(xs[-1], float(c), h, x0.size)))
    return np.vstack(xs)


class MinimumTime(NamedTuple):
    """One solve of :func:`solve_minimum_time`.

    Attributes
    ----------
    duration : float
        ``T``, s (IPOPT's last iterate if it failed).
    status : str
        IPOPT's return status.
    success : bool
        IPOPT converged.
    path_timing : PiecewiseTiming
        ``u(t)``, m, integrated from rest under the solved top derivatives.
    cable_timing : PiecewiseTiming or None
        ``l(t) - l0``, m; None without a hoist.
    """

    duration: float
    status: str
    success: bool
    path_timing: PiecewiseTiming
    cable_timing: PiecewiseTiming | None


def solve_minimum_time(
    crane: Crane,
    guess: PayloadMove,
    q_start: ArrayLike,
    limits: PayloadLimits,
    *,
    joints: References | None = None,
    intervals: int = INTERVALS,
    points: int = POINTS,
    margin: float = 0.0,
    path_order: int = PATH_ORDER,
    cable_order: int = CABLE_ORDER,
) -> MinimumTime:
    """Minimise the duration of ``guess``'s path and hoist under ``limits`` once (module
    docstring).

    Parameters
    ----------
    crane : Crane
    guess : PayloadMove
        A move along the path that meets every limit: the initial guess and the scale of the
        problem.
    q_start : array_like, shape (3,)
        rad; the IK branch of the guess.
    limits : PayloadLimits
    joints : callable, optional
        Joint references of a world trajectory, as in
        :func:`~antiswing.planning.payload_path.limit_violations` (for the guess).
    intervals, points : int
        ``N`` intervals, ``M`` check points on each.
    margin : float
        The limits are tightened by this fraction.
    path_order, cable_order : int
        The orders ``n`` of the chains of integrators: 5 and 3 for a plan (``u^(4)`` and
        ``l^(2)`` continuous, so the joint accelerations are); 4 and 2 for a relaxation whose
        joint and winch accelerations may jump (``benchmarks/bench_payload.py``'s path bound).
        The state (derivatives 0 to ``n - 1``) is at rest at both ends.
    """
    ca = _casadi()
    from antiswing.planning.trajectory import joint_references

    if intervals < 2 or points < 1 or not 3 <= path_order <= 5 or not 2 <= cable_order <= 3:
        raise ValueError("need intervals >= 2, points >= 1, path_order 3-5, cable_order 2-3")
    path, N, M = guess.path, intervals, points
    L, T0, g = path.length, guess.duration, guess.gravity
    l0, hoist = guess.cable_start, guess.hoist
    sh = abs(hoist)
    q0 = np.asarray(q_start, dtype=float)
    po, co = path_order, cable_order

    # The symbolic model of one check point: scaled path state z, its top derivative, cable
    # state lz and its top derivative, the time since the node (in units of T0), q (3).
    Sym = ca.SX
    z, cz = Sym.sym("z", po), Sym.sym("cz")
    lz, cl = Sym.sym("lz", co), Sym.sym("cl")
    dt, q = Sym.sym("dt"), Sym.sym("q", 3)
    zs = [*_taylor(z, cz, dt, po), cz, 0, 0][:5]
    ls = [*_taylor(lz, cl, dt, co), cl][:3]
    u = [L * zs[k] / T0**k for k in range(5)]
    lp = [sh * ls[k] / T0**k for k in range(3)]
    y = faa_di_bruno(casadi_path(path, u[0]), u[1], u[2], u[3], u[4])
    w = y.d2 + ca.DM([0.0, 0.0, g])
    r, v, a, _, _ = tcp_terms(y, l0 + lp[0], lp[1], lp[2], w, ca.dot, ca.norm_2)
    rq = casadi_tcp(crane, q)
    J = ca.jacobian(rq, q)
    qd = ca.solve(J, v)
    qd_s = Sym.sym("qd", 3)
    jd = ca.substitute(ca.jacobian(J @ qd_s, q) @ qd_s, qd_s, qd)
    qdd = ca.solve(J, a - jd)
    point = ca.Function(
        "point", [z, cz, lz, cl, dt, q],
        [rq - r, qd, qdd, ca.dot(a, a), w, zs[1], ls[0], ls[1], ls[2]],
    )  # fmt: skip

    # The initial guess: the guess's move on the check-point grid
    tk = T0 * np.arange(N * M + 1) / (N * M)
    tmg = guess.timing.evaluate(tk)
    zg = np.vstack([np.asarray(tmg[k]) * T0**k / L for k in range(5)])
    lg = np.zeros((3, tk.size))
    if sh > 0:
        cab = guess.cable(tk)
        lg = np.vstack([(cab[0] - l0) / sh, cab[1] * T0 / sh, cab[2] * T0**2 / sh])
        lg *= math.copysign(1.0, hoist)
    traj = design_payload_move(guess, tk).trajectory()
    qg = (joint_references(crane, traj, q0) if joints is None else joints(traj)).q

    opti = ca.Opti()
    Tv = opti.variable()
    Z, CZ = opti.variable(po, N + 1), opti.variable(1, N)
    if sh > 0:
        LZ, CL = opti.variable(co, N + 1), opti.variable(1, N)
    else:  # a fixed cable
        LZ, CL = ca.DM.zeros(co, N + 1), ca.DM.zeros(1, N)
    Q = opti.variable(3, N * M + 1)
    rho = Tv / (N * T0)  # one interval in units of T0
    keep = 1.0 - margin
    tan_sw = math.tan(limits.max_swing * keep)
    sgn = math.copysign(1.0, hoist)
    vb = keep * limits.winch_speed * T0 / max(sh, 1e-300)
    ab = keep * limits.winch_accel * T0**2 / max(sh, 1e-300)
    for k in range(N):
        opti.subject_to(Z[:, k + 1] == ca.vertcat(*_taylor(Z[:, k], CZ[k], rho, po)))
        if sh > 0:
            opti.subject_to(LZ[:, k + 1] == ca.vertcat(*_taylor(LZ[:, k], CL[k], rho, co)))
    for j in range(N * M + 1):
        k = min(j // M, N - 1)
        res, qdj, qddj, a2, wj, z1, l_0, l_1, l_2 = point(
            Z[:, k], CZ[k], LZ[:, k], CL[k], (j - k * M) * rho / M, Q[:, j]
        )
        opti.subject_to(res == 0)
        opti.subject_to(opti.bounded(-keep * crane.qd_max, qdj, keep * crane.qd_max))
        opti.subject_to(opti.bounded(-keep * crane.qdd_max, qddj, keep * crane.qdd_max))
        opti.subject_to(opti.bounded(crane.q_min, Q[:, j], crane.q_max))
        opti.subject_to(a2 <= (keep * limits.max_accel) ** 2)
        opti.subject_to(wj[0] ** 2 + wj[1] ** 2 <= tan_sw**2 * wj[2] ** 2)
        opti.subject_to(wj[2] >= 0.05 * g)
        opti.subject_to(z1 >= 0)
        if sh > 0:  # the scaled cable runs from 0 to 1 (the hoist's sign taken out)
            opti.subject_to(opti.bounded(0.0, l_0, 1.0))
            opti.subject_to(opti.bounded(-vb, l_1, vb))
            opti.subject_to(opti.bounded(-ab, l_2, ab))
    opti.subject_to(Z[:, 0] == 0)
    opti.subject_to(Z[:, N] == ca.DM([1.0] + [0.0] * (po - 1)))
    if sh > 0:
        opti.subject_to(LZ[:, 0] == 0)
        opti.subject_to(LZ[:, N] == ca.DM([1.0] + [0.0] * (co - 1)))
        opti.set_initial(LZ, lg[:co, ::M])
        opti.set_initial(CL, np.diff(lg[co - 1, ::M]) * N)
    opti.subject_to(opti.bounded(0.1 * T0, Tv, 2.0 * T0))
    opti.set_initial(Tv, T0)
    opti.set_initial(Z, zg[:po, ::M])
    opti.set_initial(Q, qg.T)
    opti.set_initial(CZ, np.diff(zg[po - 1, ::M]) * N)  # the top derivative by differences
    opti.minimize(Tv / T0 + 1e-10 * (ca.sumsqr(CZ) + ca.sumsqr(CL)) / N)
    opti.solver(
        "ipopt", {"print_time": False},
        {"print_level": 0, "sb": "yes", "max_iter": 3000, "tol": 1e-9},
    )  # fmt: skip
    try:
        opti.solve()
        ok = True
    except RuntimeError:
        ok = False
    T = float(opti.debug.value(Tv))
    h = T / N
    tn = np.linspace(0.0, T, N + 1)
    cz_v = np.asarray(opti.debug.value(CZ), dtype=float).reshape(-1) * L / T0**po
    pt = PiecewiseTiming(tn, _propagate(np.zeros(po), cz_v, h), cz_v)
    ct = None
    if sh > 0:
        cl_v = sgn * np.asarray(opti.debug.value(CL), dtype=float).reshape(-1) * sh / T0**co
        ct = PiecewiseTiming(tn, _propagate(np.zeros(co), cl_v, h), cl_v)
    return MinimumTime(T, str(opti.stats()["return_status"]), ok, pt, ct)


def optimal_timing(
    crane: Crane,
    guess: PayloadMove,
    q_start: ArrayLike,
    limits: PayloadLimits,
    rate_hz: float,
    *,
    joints: References | None = None,
    intervals: int = INTERVALS,
    points: int = POINTS,
) -> OptimalTiming:
    """The minimum-time timing of ``guess``'s path and hoist under ``limits`` (module
    docstring).

    First the relaxation (``path_order = 4``, ``cable_order = 2``: joint and winch
    accelerations may jump) from ``guess``; then the plan's problem (orders 5 and 3) from the
    relaxation's solution, with the margins of :data:`MARGINS` in turn, until the planner's
    limit check at the output rate finds nothing broken (from ``guess`` itself if that fails;
    the problem is not convex, and the relaxation leads to a better local optimum than the
    guess on the offshore slew: 11.16 s against 11.71 s).

    Parameters
    ----------
    crane, guess, q_start, limits, joints, intervals, points
        As :func:`solve_minimum_time`.
    rate_hz : float
        The output rate at which the result is checked, Hz.

    Raises
    ------
    AntiswingError
        Without CasADi (``pip install antiswing[optimal]``), or if no margin gives a timing
        that meets every limit.
    """
    q0 = np.asarray(q_start, dtype=float)
    kw: dict[str, Any] = {"joints": joints, "intervals": intervals, "points": points}
    relaxed = solve_minimum_time(crane, guess, q0, limits, path_order=4, cable_order=2, **kw)
    starts = ([timed_move(guess, relaxed)] if relaxed.success else []) + [guess]
    last = ""
    for start in starts:
        for margin in MARGINS:
            sol = solve_minimum_time(crane, start, q0, limits, margin=margin, **kw)
            if not sol.success:
                last = f"IPOPT did not converge ({sol.status})"
                continue
            move = timed_move(guess, sol)
            bad, d, jt = limit_violations(crane, move, q0, limits, rate_hz, joints)
            if bad or d is None or jt is None:
                last = bad[0].message if bad else "no joint references"
                continue
            if sol.duration > guess.duration:  # a worse local optimum than the guess
                last = f"a local optimum ({sol.duration:.3f} s) slower than the guess"
                break
            use = limit_usage(crane, d, jt.q, jt.qd, jt.qdd, limits, guess.hoist != 0.0)
            return OptimalTiming(
                move, d, jt, sol.status, "minimum time found", margin,
                max(use, key=lambda k: use[k]), use, intervals, points,
            )  # fmt: skip
    raise AntiswingError(
        f"planner.timing = 'optimal' found no timing that meets every limit: {last}"
    )


def timed_move(move: PayloadMove, sol: MinimumTime) -> PayloadMove:
    """``move``'s path and hoist with the timing of a :func:`solve_minimum_time` solve."""
    return PayloadMove(
        move.path, sol.duration, move.cable_start, move.hoist, move.gravity, 1.0,
        sol.path_timing, sol.cable_timing,
    )  # fmt: skip
