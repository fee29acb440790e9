"""The hanging payload: a planar pendulum driven by the TCP's motion along a straight line.

Eq. (17) of the paper, ``l th'' + s'' cos th + g sin th = 0``, holds for a horizontal line. This
module uses its generalisation to a line of elevation ``phi`` (gravity resolved along and across
the line) and adds optional viscous damping of ratio ``zeta``::

    l th'' + 2 zeta w0 l th' + s'' cos(th - phi) + g sin th = 0,    w0 = sqrt(g / l)

which is Eq. (17) exactly for ``phi = 0``, ``zeta = 0``. ``th`` is the cable's angle from the
downward vertical in the vertical plane that contains the line, positive towards the direction
of travel; a forward acceleration (``s'' > 0``) swings the payload back (``th < 0``).

The integrator is a fixed-step classical Runge-Kutta scheme (RK4) compiled with numba; the
acceleration ``s''`` is either given (sampled at half steps) or, for the paper's method, the
reference plus the antiswing feedback of Eq. (20), evaluated inside each stage.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from antiswing.compiled import kernel
from antiswing.errors import AntiswingError, SimulationDivergedError
from antiswing.models.antiswing_law import AntiswingGains, sdd_a

__all__ = ["G", "LineRun", "LineSimulation", "Pendulum", "averaged_free_swing", "simulate_line"]

FloatArray = NDArray[np.float64]

#: Standard gravity used unless a scenario sets another, m/s^2.
G = 9.81
#: Most RK4 steps one simulation may take (its state history then takes 200 MB).
MAX_STEPS = 5_000_000


@dataclass(frozen=True)
class Pendulum:
    """Parameters of the payload pendulum.

    Parameters
    ----------
    cable_length : float
        Pendulum length ``l`` from the TCP to the payload's centre of mass, m (> 0).
    damping_ratio : float
        Viscous damping ratio ``zeta`` of small swings, dimensionless, in [0, 1). Default 0.
    g : float
        Gravitational acceleration, m/s^2 (> 0). Default 9.81.
    elevation : float
        Elevation ``phi`` of the TCP line above the horizontal, rad, in (-pi/2, pi/2).
        Default 0 (the paper's horizontal line).
    """

    cable_length: float
    damping_ratio: float = 0.0
    g: float = G
    elevation: float = 0.0

    def __post_init__(self) -> None:
        if not (math.isfinite(self.cable_length) and self.cable_length > 0):
            raise ValueError(f"cable length must be a finite length > 0 m, got {self.cable_length}")
        if not (math.isfinite(self.damping_ratio) and 0 <= self.damping_ratio < 1):
            raise ValueError(f"damping ratio must be in [0, 1), got {self.damping_ratio}")
        if not (math.isfinite(self.g) and self.g > 0):
            raise ValueError(f"g must be a finite acceleration > 0 m/s^2, got {self.g}")
        if not (math.isfinite(self.elevation) and abs(self.elevation) < math.pi / 2):
            raise ValueError(f"line elevation must be in (-90, 90) deg, got {self.elevation} rad")

    @property
    def omega0(self) -> float:
        """Small-swing natural frequency ``sqrt(g / l)``, rad/s."""
        return math.sqrt(self.g / self.cable_length)

    @property
    def period(self) -> float:
        """Small-swing period ``2 pi sqrt(l / g)``, s."""
        return 2 * math.pi / self.omega0

    @property
    def damped_period(self) -> float:
        """Period of damped small swings ``period / sqrt(1 - zeta^2)``, s."""
        return self.period / math.sqrt(1 - self.damping_ratio**2)

    def theta_ddot(self, theta: ArrayLike, thetad: ArrayLike, sdd: ArrayLike) -> FloatArray:
        """Swing acceleration ``th''`` (rad/s^2) from the model, vectorised."""
        th = np.asarray(theta, dtype=float)
        l, z = self.cable_length, self.damping_ratio
        return np.asarray(
            -2 * z * self.omega0 * np.asarray(thetad)
            - (np.asarray(sdd) * np.cos(th - self.elevation) + self.g * np.sin(th)) / l
        )

    def energy(self, theta: ArrayLike, thetad: ArrayLike) -> FloatArray:
        """Energy per unit mass of the free pendulum (TCP at rest), J/kg.

        ``E = l^2 th'^2 / 2 + g l (1 - cos th)``; constant when ``zeta = 0`` and ``s'' = 0``.
        """
        th = np.asarray(theta, dtype=float)
        l = self.cable_length
        return np.asarray(0.5 * l * l * np.asarray(thetad) ** 2 + self.g * l * (1 - np.cos(th)))


#: Largest amplitude (rad) and damping ratio, and longest span (damped periods), for which
#: :func:`averaged_free_swing` is used: its error there is below 1e-7 of the amplitude
#: (``tests/models/test_payload.py`` holds it to DOP853).
AVERAGED_MAX_AMPLITUDE = 1e-3
AVERAGED_MAX_DAMPING = 0.5
AVERAGED_MAX_PERIODS = 10.0


def averaged_free_swing(
    pendulum: Pendulum, theta: float, thetad: float, t: FloatArray
) -> FloatArray | None:
    """The free swing (TCP at rest) in closed form where it is small, else None.

    The model with the TCP at rest, ``th'' + 2 zeta w0 th' + w0^2 sin th = 0``, by first-order
    averaging (Krylov-Bogoliubov) of its cubic term: ``th = a(t) cos(psi(t))`` with
    ``a = a0 exp(-zeta w0 t)`` and ``psi' = w_d - w0^2 a^2 / (16 w_d)``, ``w_d = w0 sqrt(1 -
    zeta^2)`` (the small-swing frequency less the pendulum's amplitude-dependent shift). Its
    error is of order ``a0^3``: below ``1e-7 a0`` for ``a0 <= AVERAGED_MAX_AMPLITUDE``,
    ``zeta <= AVERAGED_MAX_DAMPING`` and ``t`` within ``AVERAGED_MAX_PERIODS`` damped periods,
    where it is used (RK4 at 500 steps per period has an error of the same order, at about five
    times the cost).

    Parameters
    ----------
    pendulum : Pendulum
    theta, thetad : float
        Swing (rad) and its rate (rad/s) at ``t = 0``.
    t : ndarray, shape (M,)
        Times from that state, s, increasing, in ``[0, AVERAGED_MAX_PERIODS * damped_period]``.

    Returns
    -------
    ndarray, shape (M,), or None
        The swing, rad; None where the amplitude, the damping or the span is beyond the bounds
        above, or ``t`` is empty (the caller integrates the model instead).
    """
    w0, z = pendulum.omega0, pendulum.damping_ratio
    span_max = AVERAGED_MAX_PERIODS * pendulum.damped_period * (1 + 1e-9)
    if z > AVERAGED_MAX_DAMPING or t.size == 0 or not (t[0] >= 0.0 and t[-1] <= span_max):
        return None
    sigma = z * w0
    wd = w0 * math.sqrt(1 - z * z)
    u = thetad + sigma * theta  # = -a0 w sin(psi0), w the frequency at t = 0
    w, a2 = wd, theta * theta + (u / wd) ** 2
    if not a2 <= 4 * AVERAGED_MAX_AMPLITUDE**2:  # far beyond the bound (and w kept > 0)
        return None
    for _ in range(3):  # w depends on a0 by a term of order a0^2: three passes fix it
        w = wd - w0 * w0 * a2 / (16 * wd)
        a2 = theta * theta + (u / w) ** 2
    if not a2 <= AVERAGED_MAX_AMPLITUDE**2:
        return None
    # psi - w_d t = psi0 - (w0^2 a0^2 / 16 w_d) int_0^t exp(-2 sigma t') dt'
    psi0, shift = math.atan2(-u / w, theta), w0 * w0 * a2 / (16 * wd)
    if sigma == 0.0:  # psi = (w_d - shift) t + psi0, a = a0: in place
        out = np.multiply(t, wd - shift)
        out += psi0
        np.cos(out, out=out)
        out *= math.sqrt(a2)
        return out
    psi = wd * t + psi0 - shift * (-np.expm1(-2 * sigma * t) / (2 * sigma))
    return np.asarray(math.sqrt(a2) * np.exp(-sigma * t) * np.cos(psi))


@dataclass(frozen=True, eq=False)
class LineSimulation:
    """States of a simulated move along the line, on a uniform grid.

    Attributes
    ----------
    t : ndarray, shape (N,)
        Times ``k dt``, s.
    s, sd, sdd : ndarray, shape (N,)
        TCP position (m), speed (m/s) and acceleration (m/s^2) along the line.
    theta, thetad : ndarray, shape (N,)
        Swing angle (rad) and rate (rad/s).
    """

    t: FloatArray
    s: FloatArray
    sd: FloatArray
    sdd: FloatArray
    theta: FloatArray
    thetad: FloatArray


@kernel
def _accel(
    sddr: float,
    th: float,
    thd: float,
    length: float,
    c: float,
    g: float,
    cphi: float,
    sphi: float,
    alpha: float,
    beta: float,
    gamma: float,
) -> tuple[float, float]:
    sth = math.sin(th)
    if gamma == 0.0 and sddr == 0.0:  # the TCP at rest (the hold): s'' cos(th - phi) adds 0
        return sddr, -c * thd - (g * sth) / length
    cth = math.cos(th)
    sdd = sddr
    if gamma != 0.0:
        sdd += gamma * sdd_a(th, sth, cth, thd, length, g, alpha, beta)
    # cos(th - phi) = cos th cos phi + sin th sin phi
    thdd = -c * thd - (sdd * (cth * cphi + sth * sphi) + g * sth) / length
    return sdd, thdd


@kernel(aot=True)
def _rk4(
    sdd_half: FloatArray,
    dt: float,
    length: float,
    c: float,
    g: float,
    phi: float,
    alpha: float,
    beta: float,
    gamma: float,
    x0: FloatArray,
    steps: int,
    swing_only: int,
) -> tuple[FloatArray, int]:
    """``steps`` RK4 steps (``steps < 0``: those of ``sdd_half``), the reference ``sdd_half``
    and 0 after its samples; the states as rows s, s', th, th', s'' or (``swing_only`` 1, an
    integer flag) the row th alone, the same numbers as with the zeros written out."""
    nh = sdd_half.shape[0]
    n = steps if steps >= 0 else (nh - 1) // 2
    out = np.empty((1 if swing_only != 0 else 5, n + 1))  # each row a contiguous column
    cphi = math.cos(phi)
    sphi = math.sin(phi)
    s, sd, th, thd = x0[0], x0[1], x0[2], x0[3]
    h2 = 0.5 * dt
    last = n
    for k in range(n + 1):
        r0 = sdd_half[2 * k] if 2 * k < nh else 0.0
        a0, b0 = _accel(r0, th, thd, length, c, g, cphi, sphi, alpha, beta, gamma)
        if swing_only != 0:
            out[0, k] = th
        else:
            out[0, k] = s
            out[1, k] = sd
            out[2, k] = th
            out[3, k] = thd
            out[4, k] = a0
        if not (math.isfinite(s + sd + th + thd + a0) and abs(th) < 1.5):
            return out, k
        if k == last:
            break
        m = sdd_half[2 * k + 1] if 2 * k + 1 < nh else 0.0
        e = sdd_half[2 * k + 2] if 2 * k + 2 < nh else 0.0
        # stage 1: (sd, a0, thd, b0)
        a1, b1 = _accel(
            m, th + h2 * thd, thd + h2 * b0, length, c, g, cphi, sphi, alpha, beta, gamma
        )
        sd1 = sd + h2 * a0
        thd1 = thd + h2 * b0
        a2, b2 = _accel(
            m, th + h2 * thd1, thd + h2 * b1, length, c, g, cphi, sphi, alpha, beta, gamma
        )
        sd2 = sd + h2 * a1
        thd2 = thd + h2 * b1
        a3, b3 = _accel(
            e, th + dt * thd2, thd + dt * b2, length, c, g, cphi, sphi, alpha, beta, gamma
        )
        sd3 = sd + dt * a2
        thd3 = thd + dt * b2
        s += dt / 6.0 * (sd + 2 * sd1 + 2 * sd2 + sd3)
        sd += dt / 6.0 * (a0 + 2 * a1 + 2 * a2 + a3)
        th += dt / 6.0 * (thd + 2 * thd1 + 2 * thd2 + thd3)
        thd += dt / 6.0 * (b0 + 2 * b1 + 2 * b2 + b3)
    return out, -1


def simulate_line(
    pendulum: Pendulum,
    sdd_half: ArrayLike,
    dt: float,
    *,
    gains: AntiswingGains | None = None,
    x0: ArrayLike = (0.0, 0.0, 0.0, 0.0),
    t_start: float = 0.0,
) -> LineSimulation:
    """Integrate the TCP line motion and the payload swing with fixed-step RK4.

    Parameters
    ----------
    pendulum : Pendulum
    sdd_half : array_like, shape (2 n + 1,)
        Reference acceleration ``s_ref''`` (m/s^2) at the half steps ``t = j dt / 2``.
    dt : float
        Step, s.
    gains : AntiswingGains, optional
        If given, the paper's antiswing term (Eqs. 18-20) is added inside the integration:
        ``s'' = s_ref'' + gamma s_a''(th, th')``. If None, ``s'' = s_ref''`` (open loop).
    x0 : array_like, shape (4,)
        Initial ``(s, s', th, th')`` in m, m/s, rad, rad/s.
    t_start : float
        Time of ``x0`` on the caller's clock, s (e.g. the end of the motion for the free swing
        after it); only the message of a divergence uses it. Default 0.

    Returns
    -------
    LineSimulation
        ``n + 1`` samples at ``t = k dt``.

    Raises
    ------
    SimulationDivergedError
        If the state becomes non-finite or the swing exceeds 1.5 rad (86 deg), where the model
        of a taut cable and Eq. (19)'s division by ``cos th`` break down.
    """
    return LineRun(pendulum, dt, gains).simulate(sdd_half, x0=x0, t_start=t_start)


_REST = np.zeros(4)


class LineRun:
    """The checked, compiled RK4 of :func:`simulate_line` for one pendulum, step and gains,
    for callers that run it many times (the learning of the ``paper`` method), need only some
    of the states, or a reference that is zero after its samples.

    Parameters
    ----------
    pendulum, dt, gains
        As :func:`simulate_line`.
    """

    __slots__ = ("_args", "dt")

    def __init__(self, pendulum: Pendulum, dt: float, gains: AntiswingGains | None = None):
        if not (math.isfinite(dt) and dt > 0):
            raise ValueError(f"dt must be a finite step > 0 s, got {dt}")
        self.dt = float(dt)
        gn = gains if gains is not None else _NO_GAINS
        c = 2 * pendulum.damping_ratio * pendulum.omega0
        self._args = (
            float(pendulum.cable_length),
            float(c),
            float(pendulum.g),
            float(pendulum.elevation),
            float(gn.alpha),
            float(gn.beta),
            float(gn.gamma if gains is not None else 0.0),
        )

    def simulate(
        self,
        sdd_half: ArrayLike,
        steps: int | None = None,
        *,
        x0: ArrayLike = _REST,
        t_start: float = 0.0,
    ) -> LineSimulation:
        """:func:`simulate_line`; with ``steps``, that many steps, the reference 0 after the
        samples of ``sdd_half`` (then of any odd length up to ``2 steps + 1``)."""
        out = self.states(sdd_half, steps, x0=x0, t_start=t_start)
        t = np.arange(out.shape[1], dtype=float) * self.dt
        return LineSimulation(t=t, s=out[0], sd=out[1], sdd=out[4], theta=out[2], thetad=out[3])

    def states(
        self,
        sdd_half: ArrayLike,
        steps: int | None = None,
        *,
        x0: ArrayLike = _REST,
        t_start: float = 0.0,
    ) -> FloatArray:
        """The states ``s, s', th, th', s''`` of :meth:`simulate`, rows of shape (5, n + 1).

        Raises
        ------
        SimulationDivergedError
            As :func:`simulate_line`.
        """
        sh = np.ascontiguousarray(sdd_half, dtype=float)
        if sh.ndim != 1 or sh.size < 3 or sh.size % 2 == 0:
            raise ValueError("sdd_half must be a 1-D array of odd length >= 3 (samples at dt/2)")
        n = (sh.size - 1) // 2 if steps is None else steps
        if n > MAX_STEPS:
            raise AntiswingError(
                f"the swing simulation would need {n:,} steps, more than "
                f"{MAX_STEPS:,}: the move is too long for its cable's swing period or output rate"
            )
        if not (sh.size - 1) // 2 <= n:
            raise ValueError(f"sdd_half holds more than the {n} steps to take")
        return self._run(sh, x0, t_start, n, swing_only=False)

    def swing_at_rest(self, steps: int, x0: ArrayLike, t_start: float = 0.0) -> FloatArray:
        """The swing ``th`` (rad, shape (steps + 1,)) of ``steps`` steps with the TCP at rest
        (the reference 0, no gains): :meth:`states` of a zero ``sdd_half``, its row ``th``
        alone (nothing else computed or stored).

        Raises
        ------
        SimulationDivergedError
            As :func:`simulate_line`.
        """
        if not 1 <= steps <= MAX_STEPS:
            raise AntiswingError(f"a swing simulation takes 1 to {MAX_STEPS:,} steps, not {steps}")
        if self._args[-1] != 0.0:
            raise ValueError("the swing at rest is for a run without antiswing gains")
        return np.asarray(self._run(_REST[:0], x0, t_start, steps, swing_only=True)[0])

    def _run(
        self, sh: FloatArray, x0: ArrayLike, t_start: float, steps: int, swing_only: bool
    ) -> FloatArray:
        x = np.ascontiguousarray(x0, dtype=float).reshape(4)
        out, bad = _rk4(sh, self.dt, *self._args, x, steps, int(swing_only))
        if bad >= 0:
            th = out[0 if swing_only else 2, bad]
            raise SimulationDivergedError(
                f"the swing simulation diverged at t = {t_start + bad * self.dt:.3f} s "
                f"(swing {math.degrees(th):.1f} deg): the payload model is not valid there"
            )
        return out


_NO_GAINS = AntiswingGains(0.0, 0.0, 0.0)
