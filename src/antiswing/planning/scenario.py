"""Scenario files: a TOML description of one move, validated into a :class:`Scenario`.

Every key, its unit and its default are listed in :data:`DEFAULTS` and in
``docs/scenario.md``. Units are SI; angles in the file are in degrees (``*_deg`` keys) and are
converted to radians here, at the edge. Overrides use dotted keys with TOML values, as the CLI's
``--set payload.cable_length=4.5``.
"""

from __future__ import annotations

import copy
import math
import re
import tomllib
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, get_args

import numpy as np
from numpy.typing import NDArray

from antiswing.errors import ScenarioError
from antiswing.models.antiswing_law import AntiswingGains
from antiswing.models.cranes import PRESETS, get_crane
from antiswing.models.kinematics import Crane, tcp_position
from antiswing.models.payload import G, Pendulum
from antiswing.models.vessel import Vessel
from antiswing.planning.control import LOOP_DEFAULTS, control_settings
from antiswing.planning.learning import LearningParams
from antiswing.planning.problem import METHODS, LineProblem, Method
from antiswing.planning.profiles import ProfileKind
from antiswing.planning.vessel_config import (
    CONTROL_DEFAULTS,
    VESSEL_DEFAULTS,
    ControlConfig,
    control_from,
    vessel_from,
)

__all__ = ["DEFAULTS", "Scenario", "apply_override", "load_scenario", "scenario_from_dict"]

FloatArray = NDArray[np.float64]

#: Every key of a scenario with its default. ``crane`` may also be a table (see docs).
DEFAULTS: dict[str, Any] = {
    "name": "",
    "crane": "paper",
    "start": {"q_deg": [-50.0, 60.0, -60.0]},
    "move": {"direction": [-1.0, 2.0, 0.0], "distance": 3.0, "duration": 3.0},
    "payload": {"cable_length": 1.0, "damping": 0.0, "mass": 1.0, "gravity": G},
    "planner": {
        "method": "exact",
        "profile": "quintic",
        "antiswing": {"alpha": 20.0, "beta": 20.0, "gamma": 0.3},
        "learning": {"eta": 3.5, "iterations": 11},
    },
    "limits": {"max_accel": None, "deck_height": None},
    "output": {"rate_hz": 100.0},
    "vessel": VESSEL_DEFAULTS,  # docs/vessel.md
    "control": {**CONTROL_DEFAULTS, **LOOP_DEFAULTS},  # + the closed loop's (planning/control.py)
}
_CRANE_TABLE_KEYS = {
    "name",
    "w",
    "p",
    "tcp",
    "q_min_deg",
    "q_max_deg",
    "qd_max_deg_s",
    "qdd_max_deg_s2",
}
_NAME = re.compile(r"[A-Za-z0-9_-][A-Za-z0-9_.-]{0,63}")
#: Largest move duration (s), cable length (m) and output rate (Hz) a scenario may ask for.
MAX_DURATION_S = 600.0
MAX_CABLE_M = 200.0
#: Smallest move duration (s), cable length (m) and gravity (m/s^2): below them the fixed-step
#: swing model would need absurdly small steps (or, for gravity, absurdly long horizons).
MIN_DURATION_S = 0.05
MIN_CABLE_M = 0.01
MIN_GRAVITY = 0.5
MAX_RATE_HZ = 2000.0
#: Largest magnitude of an entry of a vector key (directions, angles, crane geometry).
MAX_VECTOR_ENTRY = 1e6
#: Steepest line the swing model accepts, deg.
MAX_ELEVATION_DEG = 60.0


def _flat_keys(d: dict[str, Any], prefix: str = "") -> list[str]:
    out = []
    for k, v in d.items():
        key = f"{prefix}{k}"
        if isinstance(v, dict):
            out += _flat_keys(v, key + ".")
        else:
            out.append(key)
    return out


_KNOWN = sorted(_flat_keys(DEFAULTS))


def _merge(base: dict[str, Any], over: dict[str, Any], prefix: str = "") -> dict[str, Any]:
    out = copy.deepcopy(base)
    for k, v in over.items():
        key = f"{prefix}{k}"
        if k not in base:
            raise ScenarioError(f"unknown key {key!r}; known keys: {', '.join(_KNOWN)}")
        if isinstance(base[k], dict):
            if not isinstance(v, dict):
                raise ScenarioError(f"{key!r} must be a table, got {type(v).__name__}")
            out[k] = _merge(base[k], v, key + ".")
        elif k == "crane" and not prefix:
            out[k] = v
        elif isinstance(v, dict):
            raise ScenarioError(f"{key!r} must be a value, not a table")
        else:
            out[k] = v
    return out


def _parse_value(text: str) -> Any:
    try:
        return tomllib.loads(f"v = {text}")["v"]
    except tomllib.TOMLDecodeError:
        return text  # a bare word such as a method name


def apply_override(raw: dict[str, Any], assignment: str) -> dict[str, Any]:
    """Apply one ``KEY=VALUE`` override (dotted key, TOML value) to a raw scenario dict.

    Raises
    ------
    ScenarioError
        If the assignment has no ``=`` or names an unknown key.
    """
    key, sep, value = assignment.partition("=")
    key = key.strip()
    if not sep or not key:
        raise ScenarioError(
            f"--set takes KEY=VALUE (e.g. payload.cable_length=4.5), got {assignment!r}"
        )
    if key not in _KNOWN:
        raise ScenarioError(f"unknown key {key!r}; known keys: {', '.join(_KNOWN)}")
    out = copy.deepcopy(raw)
    node = out
    parts = key.split(".")
    for p in parts[:-1]:
        nxt = node.get(p)
        if not isinstance(nxt, dict):
            nxt = {}
            node[p] = nxt
        node = nxt
    node[parts[-1]] = _parse_value(value.strip())
    return out


def _num(
    d: dict[str, Any],
    key: str,
    *,
    lo: float | None = None,
    lo_open: bool = True,
    hi: float | None = None,
    unit: str = "",
    allow_none: bool = False,
) -> float | None:
    parts = key.split(".")
    v: Any = d
    for p in parts:
        v = v[p]
    if v is None and allow_none:
        return None
    rng = ""
    if lo is not None:
        rng = f" {'>' if lo_open else '>='} {lo:g}"
    if hi is not None:
        rng += f"{' and' if rng else ''} <= {hi:g}"
    want = f"a finite number{rng}{' ' + unit if unit else ''}"
    if isinstance(v, bool) or not isinstance(v, int | float):
        raise ScenarioError(f"{key} must be {want}, got {v!r}")
    x = float(v)
    if (
        not math.isfinite(x)
        or (lo is not None and (x <= lo if lo_open else x < lo))
        or (hi is not None and x > hi)
    ):
        raise ScenarioError(f"{key} must be {want}, got {v!r}")
    return x


def _need(d: dict[str, Any], key: str, **kw: Any) -> float:
    x = _num(d, key, **kw)
    if x is None:  # only with allow_none
        raise ScenarioError(f"{key} must be set")
    return x


def _vec(v: Any, key: str, n: int) -> FloatArray:
    if not isinstance(v, list) or len(v) != n:
        raise ScenarioError(f"{key} must be a list of {n} numbers, got {v!r}")
    for x in v:
        if (
            isinstance(x, bool)
            or not isinstance(x, int | float)
            or not math.isfinite(x)
            or abs(x) > MAX_VECTOR_ENTRY
        ):
            raise ScenarioError(
                f"{key} must be a list of {n} finite numbers of magnitude at most "
                f"{MAX_VECTOR_ENTRY:g}, got {v!r}"
            )
    return np.array(v, dtype=float)


def _crane_from(v: Any) -> Crane:
    if isinstance(v, str):
        if v not in PRESETS:
            raise ScenarioError(f"unknown crane {v!r}; known presets: {', '.join(sorted(PRESETS))}")
        return get_crane(v)
    if not isinstance(v, dict):
        raise ScenarioError(f"crane must be a preset name or a table, got {v!r}")
    unknown = set(v) - _CRANE_TABLE_KEYS
    if unknown:
        raise ScenarioError(
            f"unknown crane key(s) {sorted(unknown)}; known: {', '.join(sorted(_CRANE_TABLE_KEYS))}"
        )
    missing = _CRANE_TABLE_KEYS - {"name"} - set(v)
    if missing:
        raise ScenarioError(f"crane table misses {sorted(missing)}")
    w, p = v["w"], v["p"]
    if not isinstance(w, list) or not isinstance(p, list) or len(w) != len(p) or not w:
        raise ScenarioError("crane.w and crane.p must be lists of the same number of 3-vectors")
    n = len(w)
    W = np.array([_vec(x, "crane.w[i]", 3) for x in w])
    P = np.array([_vec(x, "crane.p[i]", 3) for x in p])
    norms = np.linalg.norm(W, axis=1)
    if np.any(norms < 1e-12):
        raise ScenarioError("every crane.w axis must be a non-zero vector")
    M = np.eye(4)
    M[:3, 3] = _vec(v["tcp"], "crane.tcp", 3)
    try:
        return Crane.from_axes(
            str(v.get("name", "custom")),
            W / norms[:, None],
            P,
            M,
            q_min=np.radians(_vec(v["q_min_deg"], "crane.q_min_deg", n)),
            q_max=np.radians(_vec(v["q_max_deg"], "crane.q_max_deg", n)),
            qd_max=np.radians(_vec(v["qd_max_deg_s"], "crane.qd_max_deg_s", n)),
            qdd_max=np.radians(_vec(v["qdd_max_deg_s2"], "crane.qdd_max_deg_s2", n)),
        )
    except ScenarioError:
        raise
    except ValueError as e:
        raise ScenarioError(f"crane: {e}") from None


@dataclass(frozen=True, eq=False)
class Scenario:
    """One move, validated. SI units, radians.

    Attributes
    ----------
    name : str
    crane : Crane
    q_start : ndarray, shape (3,)
        Joint angles at the start (point A), rad.
    direction : ndarray, shape (3,)
        Unit direction of the straight TCP line in the base frame.
    distance, duration : float
        ``p_d`` (m) and ``T_f`` (s).
    cable_length, damping, payload_mass, gravity : float
        m, damping ratio (-), kg, m/s^2.
    method : str
    profile : str
    gains : AntiswingGains
    learning : LearningParams
    max_accel : float or None
        m/s^2; None means ``g``.
    deck_height : float or None
        z of the deck in the base frame, m; the payload must stay above it.
    rate_hz : float
        Output rate of the joint references, Hz.
    raw : dict
        The resolved scenario (defaults filled in), as read.
    vessel : Vessel
        The vessel carrying the crane (``docs/vessel.md``); still by default.
    control : ControlConfig
        Compensation of the vessel motion and the hold after the move.
    """

    name: str
    crane: Crane
    q_start: FloatArray
    direction: FloatArray
    distance: float
    duration: float
    cable_length: float
    damping: float
    payload_mass: float
    gravity: float
    method: Method
    profile: ProfileKind
    gains: AntiswingGains
    learning: LearningParams
    max_accel: float | None
    deck_height: float | None
    rate_hz: float
    raw: dict[str, Any] = field(default_factory=dict)
    vessel: Vessel = field(default_factory=Vessel)
    control: ControlConfig = field(default_factory=lambda: ControlConfig("none"))

    @property
    def r_start(self) -> FloatArray:
        """TCP at the start (point A), m, shape (3,)."""
        return np.asarray(tcp_position(self.crane, self.q_start))

    @property
    def r_start_world(self) -> FloatArray:
        """Point A in the world, ``b(0) + R(0) FK(q_A)``, m, shape (3,); ``r_start`` on a still
        vessel."""
        if not self.vessel.moves:
            return self.r_start
        return np.asarray(self.vessel.base_state([0.0]).to_world(self.r_start)[0], dtype=float)

    @property
    def r_end(self) -> FloatArray:
        """TCP target (point B), m, shape (3,)."""
        return self.r_start + self.distance * self.direction

    @property
    def elevation(self) -> float:
        """Elevation of the line above the horizontal, rad."""
        return math.asin(float(np.clip(self.direction[2], -1.0, 1.0)))

    @property
    def pendulum(self) -> Pendulum:
        """The payload model for this line."""
        return Pendulum(self.cable_length, self.damping, self.gravity, self.elevation)

    def line_problem(self) -> LineProblem:
        """The move along the line."""
        return LineProblem(
            pendulum=self.pendulum,
            distance=self.distance,
            duration=self.duration,
            max_accel=self.max_accel,
            gains=self.gains,
            learning=self.learning,
            profile=self.profile,
        )

    def with_method(self, method: Method) -> Scenario:
        """A copy with another planning method."""
        return replace(self, method=method)


def scenario_from_dict(
    data: dict[str, Any], name: str = "scenario", base_dir: Path | None = None
) -> Scenario:
    """Validate a raw scenario dict (as from TOML) into a :class:`Scenario`.

    ``base_dir`` is where relative file paths of the scenario (``vessel.file``, ``vessel.raos``)
    start: the scenario file's folder.

    Raises
    ------
    ScenarioError
        With a one-line message naming the key, what it must be, and what it got.
    """
    if not isinstance(data, dict):
        raise ScenarioError("a scenario must be a table of keys")
    d = _merge(DEFAULTS, data)
    nm = d["name"] or (re.sub(r"[^A-Za-z0-9_.-]", "_", name).lstrip(".")[:64] or "scenario")
    if not isinstance(nm, str) or not _NAME.fullmatch(nm):
        raise ScenarioError(
            f"name must be 1-64 letters, digits, '_', '-' or '.', not starting with '.', got {nm!r}"
        )
    crane = _crane_from(d["crane"])
    n = crane.n_joints
    if n != 3:
        raise ScenarioError(f"planning needs a 3-joint knuckle-boom crane, got {n} joints")
    q_start = np.radians(_vec(d["start"]["q_deg"], "start.q_deg", n))
    u = _vec(d["move"]["direction"], "move.direction", 3)
    norm = float(np.linalg.norm(u))
    if norm < 1e-12:
        raise ScenarioError("move.direction must be a non-zero vector")
    u = u / norm
    elev = math.degrees(math.asin(float(np.clip(u[2], -1, 1))))
    if abs(elev) > MAX_ELEVATION_DEG:
        raise ScenarioError(
            f"move.direction is {elev:.1f} deg from the horizontal; the swing model takes lines "
            f"up to {MAX_ELEVATION_DEG:g} deg (hoisting is not modelled)"
        )
    distance = _need(d, "move.distance", lo=0.0, hi=1e4, unit="m")
    duration = _need(
        d, "move.duration", lo=MIN_DURATION_S, lo_open=False, hi=MAX_DURATION_S, unit="s"
    )
    cable = _need(
        d, "payload.cable_length", lo=MIN_CABLE_M, lo_open=False, hi=MAX_CABLE_M, unit="m"
    )
    damping = _need(d, "payload.damping", lo=0.0, lo_open=False, hi=0.99)
    mass = _need(d, "payload.mass", lo=0.0, hi=1e7, unit="kg")
    gravity = _need(d, "payload.gravity", lo=MIN_GRAVITY, lo_open=False, hi=100.0, unit="m/s^2")
    method = d["planner"]["method"]
    if method not in METHODS:
        raise ScenarioError(f"planner.method must be one of {', '.join(METHODS)}, got {method!r}")
    profile = d["planner"]["profile"]
    if profile not in get_args(ProfileKind):
        raise ScenarioError(f"planner.profile must be 'quintic' or 'cycloidal', got {profile!r}")
    bound: dict[str, Any] = {"lo": -MAX_VECTOR_ENTRY, "lo_open": False, "hi": MAX_VECTOR_ENTRY}
    a = {k: _need(d, f"planner.antiswing.{k}", **bound) for k in ("alpha", "beta", "gamma")}
    eta = _need(d, "planner.learning.eta", **bound)
    iters = d["planner"]["learning"]["iterations"]
    if isinstance(iters, bool) or not isinstance(iters, int) or not 1 <= iters <= 1000:
        raise ScenarioError(
            f"planner.learning.iterations must be an integer 1..1000, got {iters!r}"
        )
    max_accel = _num(d, "limits.max_accel", lo=0.0, hi=1e3, unit="m/s^2", allow_none=True)
    deck = _num(d, "limits.deck_height", unit="m", allow_none=True, **bound)
    rate = _need(d, "output.rate_hz", lo=0.0, hi=MAX_RATE_HZ, unit="Hz")
    vessel = vessel_from(d, _need, _vec, base_dir)
    sc = Scenario(
        name=nm,
        crane=crane,
        q_start=q_start,
        direction=u,
        distance=distance,
        duration=duration,
        cable_length=cable,
        damping=damping,
        payload_mass=mass,
        gravity=gravity,
        method=method,
        profile=profile,
        gains=AntiswingGains(a["alpha"], a["beta"], a["gamma"]),
        learning=LearningParams(eta, iters),
        max_accel=max_accel,
        deck_height=deck,
        rate_hz=rate,
        raw=d,
        vessel=vessel,
        control=control_from(d, _need, vessel, duration),
    )
    _check_physics(sc)
    control_settings(d)  # validates the [control] table
    return sc


def _check_physics(sc: Scenario) -> None:
    crane = sc.crane
    bad = (sc.q_start < crane.q_min) | (sc.q_start > crane.q_max)
    if np.any(bad):
        i = int(np.argmax(bad))
        raise ScenarioError(
            f"start.q_deg[{i}] = {math.degrees(sc.q_start[i]):.2f} is outside joint "
            f"{crane.joint_names[i]}'s range [{math.degrees(crane.q_min[i]):.2f}, "
            f"{math.degrees(crane.q_max[i]):.2f}] deg"
        )
    if sc.deck_height is not None:
        clearance = min(float(sc.r_start[2]), float(sc.r_end[2])) - sc.deck_height
        if sc.cable_length >= clearance:
            raise ScenarioError(
                f"payload.cable_length {sc.cable_length:g} m is longer than the TCP's lowest "
                f"height above the deck on this move, {clearance:.3f} m"
            )


def load_scenario(path: str | Path, overrides: list[str] | tuple[str, ...] = ()) -> Scenario:
    """Read a TOML scenario file, apply ``KEY=VALUE`` overrides, validate.

    Parameters
    ----------
    path : str or Path
    overrides : list of str
        Dotted-key assignments with TOML values, applied in order.

    Raises
    ------
    ScenarioError
        If the file cannot be read or parsed, or any key is unknown or invalid.
    """
    p = Path(path)
    try:
        data = tomllib.loads(p.read_bytes().decode("utf-8"))
    except FileNotFoundError:
        raise ScenarioError(f"scenario file {str(p)!r} does not exist") from None
    except IsADirectoryError:
        raise ScenarioError(f"scenario {str(p)!r} is a directory, not a TOML file") from None
    except UnicodeDecodeError as e:
        raise ScenarioError(f"scenario file {str(p)!r} is not UTF-8 text ({e.reason})") from None
    except tomllib.TOMLDecodeError as e:
        raise ScenarioError(f"scenario file {str(p)!r} is not valid TOML: {e}") from None
    except OSError as e:
        raise ScenarioError(f"cannot read scenario file {str(p)!r}: {e.strerror}") from None
    for ov in overrides:
        data = apply_override(data, ov)
    return scenario_from_dict(data, name=p.stem, base_dir=p.parent)
