"""Scenario keys of the path, hoisting and shortest-duration moves (issue 10), parsed apart.

:func:`resolve_move_keys` reads ``move.path``, ``move.slew_deg``, ``move.waypoints``,
``move.to``, ``move.hoist_m``, ``move.duration = "shortest"``, ``start.r``,
``limits.winch_speed_m_s``, ``limits.winch_accel_m_s2`` and ``limits.max_swing_deg`` from a
scenario, resolves ``start.r`` to joint angles and ``move.to`` to a direction and a distance, and
returns the rest as a :class:`MoveSpec`. :mod:`antiswing.planning.scenario` calls it and keeps
the result as ``Scenario.move``. Units: SI, angles in rad (``*_deg`` in the file).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Literal, get_args

import numpy as np
from numpy.typing import NDArray

from antiswing.errors import AntiswingError, ScenarioError
from antiswing.models.inverse_kinematics import ik_all
from antiswing.models.kinematics import Crane, tcp_position

__all__ = [
    "MAX_CABLE_M",
    "MOVE_DEFAULTS",
    "MoveSpec",
    "PathKind",
    "ResolvedMove",
    "resolve_move_keys",
]

FloatArray = NDArray[np.float64]
PathKind = Literal["line", "arc", "waypoints"]
TimingKind = Literal["smooth", "cruise", "optimal"]

#: The defaults of these keys, merged into :data:`antiswing.planning.scenario.DEFAULTS`.
MOVE_DEFAULTS: dict[str, dict[str, Any]] = {
    "start": {"r": None},
    "move": {"path": "line", "slew_deg": None, "waypoints": None, "to": None, "hoist_m": 0.0},
    "limits": {"winch_speed_m_s": 1.0, "winch_accel_m_s2": 1.0, "max_swing_deg": None},
    "planner": {"timing": "smooth"},
}
#: The starting guess of the search when ``move.duration = "shortest"``, s.
SHORTEST_GUESS_S = 3.0
_BIG = 1e6
#: Longest cable a scenario may have (m): ``payload.cable_length``, and after ``move.hoist_m``.
MAX_CABLE_M = 200.0


@dataclass(frozen=True, eq=False)
class MoveSpec:
    """The path and hoisting part of a scenario (SI units, rad).

    Attributes
    ----------
    path : {"line", "arc", "waypoints"}
    slew : float
        Slew of an arc, rad, counter-clockwise seen from above (about world +z).
    waypoints : ndarray, shape (K, 3), or None
        Points after the start, world frame, m (payload positions for ``payload``, TCP for the
        line methods).
    to : ndarray, shape (3,), or None
        The line's target point, m, if given instead of direction and distance.
    hoist : float
        Change of cable length over the move, m (positive pays out, lowering the payload).
    winch_speed, winch_accel : float
        m/s and m/s^2, > 0.
    max_swing : float or None
        Bound on the cable angle from the vertical, rad.
    shortest : bool
        ``move.duration = "shortest"``.
    start_branch : str or None
        The IK branch picked for ``start.r``.
    timing : {"smooth", "cruise", "optimal"}
        ``payload``'s timing law along the path (``docs/methods.md``).
    """

    path: PathKind = "line"
    slew: float = 0.0
    waypoints: FloatArray | None = None
    to: FloatArray | None = None
    hoist: float = 0.0
    winch_speed: float = 1.0
    winch_accel: float = 1.0
    max_swing: float | None = None
    shortest: bool = False
    start_branch: str | None = None
    timing: TimingKind = "smooth"

    def line_method_refusal(self) -> str | None:
        """Why a line method cannot plan this move, or None if it can."""
        if self.path == "arc":
            return (
                "move.path = 'arc' needs planner.method = 'payload' (the line methods move the "
                "TCP along one straight line, or through move.waypoints)"
            )
        if self.hoist != 0.0:
            return "move.hoist_m needs planner.method = 'payload' (the line methods keep the cable)"
        return None


class ResolvedMove:
    """What :func:`resolve_move_keys` returns: the merged dict with ``start.q_deg``,
    ``move.direction`` and ``move.distance`` filled in from ``start.r`` and ``move.to``, and the
    :class:`MoveSpec`."""

    def __init__(self, d: dict[str, Any], spec: MoveSpec) -> None:
        self.d = d
        self.spec = spec


def _given(data: dict[str, Any], table: str, key: str) -> bool:
    t = data.get(table)
    return isinstance(t, dict) and key in t


def _vector(v: Any, key: str) -> FloatArray:
    ok = isinstance(v, list) and len(v) == 3
    if ok:
        for x in v:
            bad = isinstance(x, bool) or not isinstance(x, int | float)
            if bad or not math.isfinite(x) or abs(x) > _BIG:
                ok = False
    if not ok:
        raise ScenarioError(f"{key} must be a list of 3 finite numbers (m), got {v!r}")
    return np.array(v, dtype=float)


def _number(v: Any, key: str, what: str, *, positive: bool = False) -> float:
    if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v):
        raise ScenarioError(f"{key} must be {what}, got {v!r}")
    x = float(v)
    if positive and not x > 0:
        raise ScenarioError(f"{key} must be {what}, got {v!r}")
    if abs(x) > _BIG:
        raise ScenarioError(f"{key} must be {what}, got {v!r}")
    return x


def start_from_tcp(crane: Crane, r: FloatArray, q_default: FloatArray) -> tuple[FloatArray, str]:
    """The IK branch within the joint limits nearest (Euclidean, rad) the default posture.

    Each branch's angles are shifted by multiples of 2 pi to lie within pi of ``q_default``
    first. Returns the angles (rad) and the branch's name.
    """
    try:
        sols = ik_all(crane, r.reshape(1, 3))
    except AntiswingError as e:
        raise ScenarioError(f"start.r: {e}") from None
    q = sols.q[:, 0, :]
    q = q_default + (q - q_default + np.pi) % (2 * np.pi) - np.pi
    ok = np.all(np.isfinite(q), axis=1)
    ok &= np.all((q >= crane.q_min) & (q <= crane.q_max), axis=1)
    if not np.any(ok):
        raise ScenarioError(
            f"start.r = {r.tolist()} m is reached by no IK branch within the joint limits"
        )
    dist = np.where(ok, np.linalg.norm(np.nan_to_num(q - q_default, nan=1e9), axis=1), np.inf)
    i = int(np.argmin(dist))
    return np.asarray(q[i]), sols.branches[i]


def resolve_move_keys(
    data: dict[str, Any], d: dict[str, Any], crane: Crane, q_default_deg: list[float]
) -> ResolvedMove:
    """Parse this module's keys from the merged scenario ``d`` (``data``: as the user wrote it).

    Raises
    ------
    ScenarioError
        Both ``start.q_deg`` and ``start.r``; ``move.to`` with ``move.direction`` or
        ``move.distance``; an unknown path; an empty waypoint list, a waypoint equal to the one
        before it (or the first equal to the start); a winch limit <= 0; a hoist leaving less
        than 0.1 m of cable; a bad value of any of the keys.
    """
    d = {**d, "move": dict(d["move"]), "start": dict(d["start"])}  # the two tables written to
    mv, st, lim = d["move"], d["start"], d["limits"]
    branch = None
    if st["r"] is not None:
        if _given(data, "start", "q_deg"):
            raise ScenarioError("give start.q_deg or start.r, not both")
        r = _vector(st["r"], "start.r")
        q, branch = start_from_tcp(crane, r, np.radians(np.array(q_default_deg, dtype=float)))
        st["q_deg"] = np.degrees(q).tolist()
    path = mv["path"]
    if not _given(data, "move", "path"):
        path = (
            "waypoints"
            if mv["waypoints"] is not None
            else "arc"
            if mv["slew_deg"] is not None
            else "line"
        )
    if path not in get_args(PathKind):
        raise ScenarioError(f"move.path must be 'line', 'arc' or 'waypoints', got {path!r}")
    mv["path"] = path
    slew = 0.0
    if path == "arc":
        if mv["slew_deg"] is None:
            raise ScenarioError("move.path = 'arc' needs move.slew_deg (deg, CCW seen from above)")
        slew_deg = _number(mv["slew_deg"], "move.slew_deg", "a finite angle in deg, not 0")
        if slew_deg == 0.0 or abs(slew_deg) > 360.0:
            raise ScenarioError(
                f"move.slew_deg must be a non-zero angle of at most 360 deg, got {slew_deg:g}"
            )
        slew = math.radians(slew_deg)
    elif mv["slew_deg"] is not None:
        raise ScenarioError(f"move.slew_deg is for move.path = 'arc', not {path!r}")
    wps = None
    if path == "waypoints":
        w = mv["waypoints"]
        if not isinstance(w, list) or not w:
            raise ScenarioError(
                f"move.waypoints must be a non-empty list of [x, y, z] points (m), got {w!r}"
            )
        wps = np.array([_vector(p, f"move.waypoints[{i}]") for i, p in enumerate(w)])
    elif mv["waypoints"] is not None:
        raise ScenarioError(f"move.waypoints is for move.path = 'waypoints', not {path!r}")
    to = None
    if mv["to"] is not None:
        if path != "line":
            raise ScenarioError(f"move.to is for move.path = 'line', not {path!r}")
        if _given(data, "move", "direction") or _given(data, "move", "distance"):
            raise ScenarioError("give move.to or move.direction and move.distance, not both")
        to = _vector(mv["to"], "move.to")
    hoist = _number(mv["hoist_m"], "move.hoist_m", "a finite length in m")
    speed = _number(
        lim["winch_speed_m_s"], "limits.winch_speed_m_s", "a speed > 0 m/s", positive=True
    )
    accel = _number(
        lim["winch_accel_m_s2"], "limits.winch_accel_m_s2", "an acceleration > 0 m/s^2",
        positive=True,
    )  # fmt: skip
    max_swing = None
    if lim["max_swing_deg"] is not None:
        ms = _number(lim["max_swing_deg"], "limits.max_swing_deg", "an angle in (0, 89] deg",
                     positive=True)  # fmt: skip
        if ms > 89.0:
            raise ScenarioError(f"limits.max_swing_deg must be an angle in (0, 89] deg, got {ms:g}")
        max_swing = math.radians(ms)
    cable = d["payload"]["cable_length"]
    valid_cable = isinstance(cable, int | float) and not isinstance(cable, bool) and cable > 0
    if hoist != 0.0 and valid_cable and cable + hoist < 0.1:
        raise ScenarioError(
            f"move.hoist_m = {hoist:g} m would leave a cable of {cable + hoist:.3g} m; it must "
            "stay at least 0.1 m long"
        )
    if hoist > 0.0 and valid_cable and cable <= MAX_CABLE_M < cable + hoist:
        raise ScenarioError(
            f"move.hoist_m = {hoist:g} m would pay out a cable of {cable + hoist:.6g} m; it must "
            f"stay at most {MAX_CABLE_M:g} m long"
        )
    shortest = mv["duration"] == "shortest"
    timing = d["planner"]["timing"]
    if timing not in get_args(TimingKind):
        raise ScenarioError(
            f"planner.timing must be 'smooth', 'cruise' or 'optimal', got {timing!r}"
        )
    q_start = np.radians(np.asarray(st["q_deg"], dtype=float)) if _ok_q(st["q_deg"]) else None
    if q_start is not None and (to is not None or wps is not None):
        r_tcp = np.asarray(tcp_position(crane, q_start), dtype=float)
        cable_f = float(cable) if isinstance(cable, int | float) else 0.0
        start_pt = r_tcp - np.array([0.0, 0.0, cable_f])  # the payload's start
        if to is not None:  # the TCP target of the line methods; payload takes ``to`` itself
            delta = to - r_tcp
            dist = float(np.linalg.norm(delta))
            if dist < 1e-6:
                raise ScenarioError(f"move.to = {to.tolist()} is the start point; nothing to move")
            mv["direction"] = (delta / dist).tolist()
            mv["distance"] = dist
        if wps is not None:
            pts = np.vstack([start_pt, wps])
            seg = np.linalg.norm(np.diff(pts, axis=0), axis=1)
            if np.any(seg < 1e-6):
                i = int(np.argmax(seg < 1e-6))
                before = "the start point" if i == 0 else f"move.waypoints[{i - 1}]"
                raise ScenarioError(
                    f"move.waypoints[{i}] = {wps[i].tolist()} equals {before}; each waypoint "
                    "must differ from the point before it"
                )
    spec = MoveSpec(
        path=path,
        slew=slew,
        waypoints=wps,
        to=to,
        hoist=hoist,
        winch_speed=speed,
        winch_accel=accel,
        max_swing=max_swing,
        shortest=shortest,
        start_branch=branch,
        timing=timing,
    )
    return ResolvedMove(d, spec)


def _ok_q(q: Any) -> bool:
    return (
        isinstance(q, list)
        and len(q) == 3
        and all(isinstance(x, int | float) and not isinstance(x, bool) for x in q)
        and all(math.isfinite(x) for x in q)
    )
