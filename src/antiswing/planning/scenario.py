"""Scenario files: a TOML description of one move, validated into a :class:`Scenario`.

Every key, its unit and its default are listed in :data:`DEFAULTS` and in
``docs/scenario.md``. Units are SI; angles in the file are in degrees (``*_deg`` keys) and are
converted to radians here, at the edge. Overrides use dotted keys with TOML values, as the CLI's
``--set payload.cable_length=4.5``.
"""

from __future__ import annotations

import copy
import datetime
import difflib
import functools
import math
import re
import reprlib
import threading
import tomllib
from collections.abc import Hashable
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, get_args

import numpy as np
from numpy.typing import NDArray

from antiswing.errors import AntiswingError, ScenarioError, UnreachableError
from antiswing.models.antiswing_law import AntiswingGains
from antiswing.models.cranes import PRESETS, get_crane, knuckle_boom, preset_table
from antiswing.models.inverse_kinematics import ik_all
from antiswing.models.kinematics import Crane, tcp_position
from antiswing.models.payload import G, Pendulum
from antiswing.models.vessel import Vessel
from antiswing.planning.control import LOOP_DEFAULTS, control_settings
from antiswing.planning.learning import LearningParams
from antiswing.planning.minimax import MAX_TOLERANCE, RobustParams
from antiswing.planning.move_spec import (
    MOVE_DEFAULTS,
    SHORTEST_GUESS_S,
    MoveSpec,
    resolve_move_keys,
)
from antiswing.planning.problem import METHODS, LineProblem, Method
from antiswing.planning.profiles import ProfileKind
from antiswing.planning.shaping import EI_DEFAULT_V
from antiswing.planning.vessel_config import (
    CONTROL_DEFAULTS,
    VESSEL_DEFAULTS,
    ControlConfig,
    control_from,
    vessel_from,
)

__all__ = [
    "DEFAULTS",
    "UNSET",
    "Scenario",
    "apply_override",
    "crane_from_value",
    "load_crane",
    "load_scenario",
    "scenario_from_dict",
]

FloatArray = NDArray[np.float64]
#: An override ``UNSET + KEY`` removes ``KEY`` (``--unset KEY``): see :func:`apply_override`.
UNSET = "unset "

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
        "robust": {"tolerance": 0.1, "damping": None},
        "ei": {"v": EI_DEFAULT_V},
    },
    "limits": {"max_accel": None, "deck_height": None},
    "output": {"rate_hz": 100.0},
    "vessel": VESSEL_DEFAULTS,  # docs/vessel.md
    "control": {**CONTROL_DEFAULTS, **LOOP_DEFAULTS},  # + the closed loop's (planning/control.py)
}
for _table, _keys in MOVE_DEFAULTS.items():  # paths, hoisting, shortest duration (move_spec)
    DEFAULTS[_table].update(_keys)
_CRANE_LIMIT_KEYS = ("q_min_deg", "q_max_deg", "qd_max_deg_s", "qdd_max_deg_s2")
_CRANE_SCREW_KEYS = ("w", "p", "tcp")
#: Keys of a crane table: the lengths form (``lengths``, as :func:`knuckle_boom`) or the screw
#: form (``w``, ``p``, ``tcp``), the four limits, and optionally ``name`` and ``joint_names``.
_CRANE_TABLE_KEYS = {"name", "joint_names", "lengths", *_CRANE_SCREW_KEYS, *_CRANE_LIMIT_KEYS}
_NAME = re.compile(r"[A-Za-z0-9_-][A-Za-z0-9_.-]{0,63}")
_NAME_RULE = "1-64 letters, digits, '_', '-' or '.', not starting with '.'"
#: Deepest nesting of tables and arrays a scenario may have (the deepest legal key is 3 levels,
#: a crane's axis list 3).
MAX_NESTING = 8
#: Longest rendering of a bad value in an error message, characters.
MAX_SHOWN = 200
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
#: Keys ``--set`` accepts: the scenario's keys and every crane table key.
_SETTABLE = sorted({*_KNOWN, *(f"crane.{k}" for k in _CRANE_TABLE_KEYS)})

_REPR = reprlib.Repr()
_REPR.maxlevel, _REPR.maxlist, _REPR.maxdict, _REPR.maxstring, _REPR.maxother = 3, 8, 8, 60, 60


def _show(v: Any) -> str:
    """``repr(v)`` shortened to at most :data:`MAX_SHOWN` characters (an ellipsis marks a cut)."""
    text = _REPR.repr(v)
    return text if len(text) <= MAX_SHOWN else text[: MAX_SHOWN - 3] + "..."


class _Memo:
    """A small cache of pure functions' results, the oldest entry dropped first when full
    (thread-safe). The scenario's expensive parts that do not change between the cases of a
    sweep (the crane, the workspace check) are kept here."""

    def __init__(self, size: int) -> None:
        self._size = size
        self._data: dict[Hashable, Any] = {}
        self._lock = threading.Lock()

    def get(self, key: Hashable) -> Any:
        with self._lock:
            return self._data.get(key)

    def put(self, key: Hashable, value: Any) -> None:
        with self._lock:
            if key not in self._data and len(self._data) >= self._size:
                del self._data[next(iter(self._data))]
            self._data[key] = value


#: Cranes by their ``crane`` value; passed workspace checks by crane, start and line.
_CRANES = _Memo(64)
_WORKSPACE_OK = _Memo(256)


def _frozen(v: Any) -> Hashable | None:
    """A hashable key that tells TOML values apart (type and exact value), or None for a value
    of another kind (then nothing is cached)."""
    if isinstance(v, dict):
        items = tuple((k, _frozen(x)) for k, x in v.items())
        return None if any(x is None for _, x in items) else ("table", items)
    if isinstance(v, list):
        xs = tuple(_frozen(x) for x in v)
        return None if any(x is None for x in xs) else ("array", xs)
    if isinstance(v, bool | int | float | str):
        return (type(v).__name__, repr(v))
    return None


def _array_key(a: FloatArray) -> Hashable:
    return (a.dtype.str, a.shape, a.tobytes())


def _unknown(key: str, known: list[str]) -> ScenarioError:
    """An unknown-key error with a "did you mean" suggestion (difflib) or the known keys."""
    close = difflib.get_close_matches(key, known, n=3, cutoff=0.8)
    close = close or difflib.get_close_matches(key, known, n=1, cutoff=0.6)
    if not close:  # a misspelt last part: compare it with the last parts of the known keys
        tail = key.rsplit(".", 1)[-1]
        close = [k for k in known if difflib.get_close_matches(tail, [k.rsplit(".", 1)[-1]])]
    if close:
        return ScenarioError(
            f"unknown key {_show(key)}; did you mean {' or '.join(map(repr, close[:3]))}?"
        )
    return ScenarioError(f"unknown key {_show(key)}; known keys: {', '.join(known)}")


def _check_nesting(data: Any, what: str) -> None:
    """Refuse tables or arrays nested deeper than :data:`MAX_NESTING` (iteratively: no
    recursion limit to hit)."""
    stack: list[tuple[Any, int]] = [(data, 0)] if isinstance(data, dict | list) else []
    while stack:  # tables and arrays only (the leaves need no visit)
        v, depth = stack.pop()
        if depth >= MAX_NESTING:
            raise ScenarioError(
                f"{what} nests tables or arrays more than {MAX_NESTING} levels deep; "
                "a scenario needs at most 3"
            )
        for c in v.values() if isinstance(v, dict) else v:
            if isinstance(c, dict | list):
                stack.append((c, depth + 1))


#: Leaves of a TOML tree that need no copy (immutable).
_IMMUTABLE = (str, int, float, type(None), datetime.date, datetime.time)


def _copy_tree(v: Any) -> Any:
    """A copy of a TOML-like tree: new tables and arrays, the same immutable leaves (anything
    else deep-copied). What ``copy.deepcopy`` gives for TOML values, at a tenth of its cost."""
    if isinstance(v, dict):
        return {k: _copy_tree(x) for k, x in v.items()}
    if isinstance(v, list):
        return [_copy_tree(x) for x in v]
    if isinstance(v, _IMMUTABLE):
        return v
    return copy.deepcopy(v)


def _merge(base: dict[str, Any], over: dict[str, Any], prefix: str = "") -> dict[str, Any]:
    """``over`` laid on ``base``, in a new tree (the keys in ``base``'s order) that shares no
    table or array with either."""
    merged: dict[str, Any] = {}
    for k, v in over.items():
        key = f"{prefix}{k}"
        if k not in base:
            raise _unknown(key, _KNOWN)
        if isinstance(base[k], dict):
            if not isinstance(v, dict):
                raise ScenarioError(f"{key!r} must be a table, got {type(v).__name__}")
            merged[k] = _merge(base[k], v, key + ".")
        elif k == "crane" and not prefix:
            merged[k] = _copy_tree(v)
        elif isinstance(v, dict):
            raise ScenarioError(f"{key!r} must be a value, not a table")
        else:
            merged[k] = _copy_tree(v)
    return {k: merged[k] if k in merged else _copy_tree(b) for k, b in base.items()}


def _parse_value(text: str) -> Any:
    try:
        return tomllib.loads(f"v = {text}")["v"]
    except tomllib.TOMLDecodeError:
        return text  # a bare word such as a method name
    except RecursionError:
        raise ScenarioError(
            f"--set value nests arrays or tables more than {MAX_NESTING} levels deep"
        ) from None


def apply_override(raw: dict[str, Any], assignment: str) -> dict[str, Any]:
    """Apply one ``KEY=VALUE`` override (dotted key, TOML value) to a raw scenario dict.

    A ``crane.KEY`` override of a scenario that names a preset starts from the preset's table
    (:func:`antiswing.models.cranes.preset_table`), so ``--set crane.qd_max_deg_s=[5,5,5]``
    changes one limit of ``paper`` and keeps the rest.

    ``raw`` is left as it is; the result is a new dict that shares with ``raw`` the tables and
    values the override does not touch (copy-on-write: a new table along the key's path only).

    ``UNSET + KEY`` (``--unset KEY``) removes the key (a table's whole table) instead: its
    default applies again.

    Raises
    ------
    ScenarioError
        If the assignment has no ``=`` or names an unknown key.
    """
    unset = assignment.startswith(UNSET)
    key, sep, value = assignment.removeprefix(UNSET).partition("=")
    key = key.strip()
    if unset:  # a key or a table
        if sep:
            got = _show(assignment.removeprefix(UNSET))
            raise ScenarioError(f"--unset takes a KEY alone, got {got}")
        if not any(k == key or k.startswith(key + ".") for k in _SETTABLE):
            raise _unknown(key, _SETTABLE)
    elif not sep or not key:
        raise ScenarioError(
            f"--set takes KEY=VALUE (e.g. payload.cable_length=4.5), got {_show(assignment)}"
        )
    elif key not in _SETTABLE:
        raise _unknown(key, _SETTABLE)
    _check_nesting(raw, "the scenario")
    out = dict(raw)
    if key.startswith("crane."):
        crane = out.get("crane", DEFAULTS["crane"])
        out["crane"] = preset_table(crane) if isinstance(crane, str) else crane
    node = out
    parts = key.split(".")
    for p in parts[:-1]:
        nxt = node.get(p)
        nxt = dict(nxt) if isinstance(nxt, dict) else {}  # copied: raw's own table stays as is
        node[p] = nxt
        node = nxt
    if unset:
        node.pop(parts[-1], None)
    else:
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
        raise ScenarioError(f"{key} must be {want}, got {_show(v)}")
    x = float(v)
    if (
        not math.isfinite(x)
        or (lo is not None and (x <= lo if lo_open else x < lo))
        or (hi is not None and x > hi)
    ):
        raise ScenarioError(f"{key} must be {want}, got {_show(v)}")
    return x


def _need(d: dict[str, Any], key: str, **kw: Any) -> float:
    x = _num(d, key, **kw)
    if x is None:  # only with allow_none
        raise ScenarioError(f"{key} must be set")
    return x


def _vec(v: Any, key: str, n: int) -> FloatArray:
    if not isinstance(v, list) or len(v) != n:
        raise ScenarioError(f"{key} must be a list of {n} numbers, got {_show(v)}")
    for x in v:
        if (
            isinstance(x, bool)
            or not isinstance(x, int | float)
            or not math.isfinite(x)
            or abs(x) > MAX_VECTOR_ENTRY
        ):
            raise ScenarioError(
                f"{key} must be a list of {n} finite numbers of magnitude at most "
                f"{MAX_VECTOR_ENTRY:g}, got {_show(v)}"
            )
    return np.array(v, dtype=float)


def crane_from_value(v: Any) -> Crane:
    """The crane of a scenario's ``crane`` value: a preset name or a crane table.

    A table has either ``lengths = [l0, l1, l2, l3, l4]`` (m, the knuckle-boom layout of
    :func:`antiswing.models.cranes.knuckle_boom`) or the screw form ``w``, ``p``, ``tcp``; the
    four limits ``q_min_deg``, ``q_max_deg``, ``qd_max_deg_s``, ``qdd_max_deg_s2``; and
    optionally ``name`` and ``joint_names`` (see ``docs/scenario.md``).

    Raises
    ------
    ScenarioError
        One line naming the key at fault.
    """
    if isinstance(v, dict):
        _check_nesting(v, "crane")  # before the key, which recurses
    key = ("preset", v, PRESETS.get(v)) if isinstance(v, str) else _frozen(v)
    crane = None if key is None else _CRANES.get(key)
    if crane is None:
        crane = _crane_from_value(v)  # a Crane is immutable (read-only arrays): shared
        if key is not None:
            _CRANES.put(key, crane)
    return crane


def _crane_from_value(v: Any) -> Crane:
    if isinstance(v, str):
        if v not in PRESETS:
            raise ScenarioError(
                f"unknown crane {_show(v)}; known presets: {', '.join(sorted(PRESETS))}"
            )
        return get_crane(v)
    if not isinstance(v, dict):
        raise ScenarioError(f"crane must be a preset name or a table, got {_show(v)}")
    _check_nesting(v, "crane")
    unknown = sorted(set(v) - _CRANE_TABLE_KEYS)
    if unknown:
        raise _unknown(f"crane.{unknown[0]}", sorted(f"crane.{k}" for k in _CRANE_TABLE_KEYS))
    name = v.get("name", "custom")
    if not isinstance(name, str) or not _NAME.fullmatch(name):
        raise ScenarioError(f"crane.name must be {_NAME_RULE}, got {_show(name)}")
    screw = [k for k in _CRANE_SCREW_KEYS if k in v]
    if "lengths" in v and screw:
        raise ScenarioError(
            f"crane takes either lengths or w, p, tcp, not both (got lengths and {screw[0]})"
        )
    shape = ["lengths"] if "lengths" in v or not screw else list(_CRANE_SCREW_KEYS)
    missing = sorted(set(shape) - set(v)) + [k for k in _CRANE_LIMIT_KEYS if k not in v]
    if missing:
        raise ScenarioError(
            f"crane table misses {', '.join(missing)} (a table needs lengths = [l0, l1, l2, l3, "
            "l4] or w, p, tcp, and the four limits)"
        )
    n = 3 if "lengths" in v else len(v["w"]) if isinstance(v["w"], list) else 0
    names = v.get("joint_names", ["slew", "boom", "jib"] if n == 3 else None)
    if names is not None and (
        not isinstance(names, list)
        or len(names) != n
        or not all(isinstance(x, str) and _NAME.fullmatch(x) for x in names)
        or len(set(names)) != n
    ):
        raise ScenarioError(
            f"crane.joint_names must be {n} distinct names of {_NAME_RULE}, got {_show(names)}"
        )
    joint_names = tuple(names) if names is not None else ()
    try:
        with np.errstate(all="raise"):
            if "lengths" in v:
                return _knuckle_from_lengths(name, v, joint_names)
            return _crane_from_screws(name, v, joint_names)
    except ScenarioError:
        raise
    except (ValueError, FloatingPointError) as e:
        raise ScenarioError(f"crane: {_one_line_short(str(e))}") from None


def _one_line_short(text: str) -> str:
    text = " ".join(text.split())
    return text if len(text) <= 2 * MAX_SHOWN else text[: 2 * MAX_SHOWN - 3] + "..."


def _limits(v: dict[str, Any], n: int) -> dict[str, FloatArray]:
    keys = {"q_min_deg": "q_min", "q_max_deg": "q_max", "qd_max_deg_s": "qd_max"}
    keys["qdd_max_deg_s2"] = "qdd_max"
    return {arg: np.radians(_vec(v[k], f"crane.{k}", n)) for k, arg in keys.items()}


def _knuckle_from_lengths(name: str, v: dict[str, Any], joint_names: tuple[str, ...]) -> Crane:
    ls = _vec(v["lengths"], "crane.lengths", 5)
    if np.any(ls < 0) or ls[2] <= 0 or ls[4] <= 0:
        raise ScenarioError(
            "crane.lengths [l0, l1, l2, l3, l4] must be >= 0 m with the boom l2 and the jib l4 "
            f"> 0, got {_show(v['lengths'])}"
        )
    lim = {k: np.degrees(a) for k, a in _limits(v, 3).items()}
    return knuckle_boom(
        name,
        *(float(x) for x in ls),
        q_min_deg=lim["q_min"],
        q_max_deg=lim["q_max"],
        qd_max_deg_s=lim["qd_max"],
        qdd_max_deg_s2=lim["qdd_max"],
        joint_names=joint_names,
    )


def _crane_from_screws(name: str, v: dict[str, Any], joint_names: tuple[str, ...]) -> Crane:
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
    lim = _limits(v, n)
    crane = Crane.from_axes(
        name,
        W / norms[:, None],
        P,
        M,
        q_min=lim["q_min"],
        q_max=lim["q_max"],
        qd_max=lim["qd_max"],
        qdd_max=lim["qdd_max"],
        joint_names=joint_names,
    )
    if n == 3:
        _check_links(crane)
    return crane


def _check_links(crane: Crane) -> None:
    """Refuse a 3-joint crane whose boom or jib has (almost) no length: its IK divides by it."""
    pts = np.vstack([crane.link_points, crane.M[:3, 3]])
    boom, jib = np.linalg.norm(pts[2] - pts[1]), np.linalg.norm(pts[3] - pts[2])
    for what, length in (("boom (joint 2 to joint 3)", boom), ("jib (joint 3 to the TCP)", jib)):
        if length < 1e-6:
            raise ScenarioError(
                f"crane: the {what} is {length:.3g} m long; a crane needs a boom and a jib"
            )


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
    move : MoveSpec
        Path, hoisting, winch and swing limits, shortest duration
        (:mod:`antiswing.planning.move_spec`). With ``move.shortest``, ``duration`` is only the
        search's starting guess; the plan holds the duration found.
    raw : dict
        The resolved scenario (defaults filled in), as read.
    vessel : Vessel
        The vessel carrying the crane (``docs/vessel.md``); still by default.
    control : ControlConfig
        Compensation of the vessel motion and the hold after the move.
    robust : RobustParams
        ``planner.robust.*``: the band of the ``robust`` method's minimax design.
    ei_v : float
        ``planner.ei.v``: the EI shaper's residual vibration at the nominal frequency (fraction).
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
    move: MoveSpec = field(default_factory=MoveSpec)
    robust: RobustParams = field(default_factory=RobustParams)
    ei_v: float = EI_DEFAULT_V

    @functools.cached_property
    def r_start(self) -> FloatArray:
        """TCP at the start (point A), m, shape (3,), read-only.

        Computed once per scenario (a forward kinematics; a plan reads it several times). The
        array itself is kept, not a copy: its layout (a view of the pose) is part of the
        result, since the vessel's transforms of a contiguous copy differ from it in the last
        bit."""
        r = np.asarray(tcp_position(self.crane, self.q_start))
        r.flags.writeable = False
        return r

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
            robust=self.robust,
            ei_v=self.ei_v,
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
    _check_nesting(data, "the scenario")
    d = _merge(DEFAULTS, data)
    nm = d["name"] or (re.sub(r"[^A-Za-z0-9_.-]", "_", name).lstrip(".")[:64] or "scenario")
    if not isinstance(nm, str) or not _NAME.fullmatch(nm):
        raise ScenarioError(f"name must be {_NAME_RULE}, got {_show(nm)}")
    crane = crane_from_value(d["crane"])
    n = crane.n_joints
    if n != 3:
        raise ScenarioError(f"planning needs a 3-joint knuckle-boom crane, got {n} joints")
    resolved = resolve_move_keys(data, d, crane, DEFAULTS["start"]["q_deg"])
    d, spec = resolved.d, resolved.spec
    q_start = np.radians(_vec(d["start"]["q_deg"], "start.q_deg", n))
    u = _vec(d["move"]["direction"], "move.direction", 3)
    norm = float(np.linalg.norm(u))
    if norm < 1e-12:
        raise ScenarioError("move.direction must be a non-zero vector")
    u = u / norm
    elev = math.degrees(math.asin(float(np.clip(u[2], -1, 1))))
    if abs(elev) > MAX_ELEVATION_DEG and d["planner"]["method"] != "payload":
        raise ScenarioError(
            f"move.direction is {elev:.1f} deg from the horizontal; the swing model takes lines "
            f"up to {MAX_ELEVATION_DEG:g} deg; planner.method = 'payload' moves the payload "
            "along any line and hoists with move.hoist_m"
        )
    distance = _need(d, "move.distance", lo=0.0, hi=1e4, unit="m")
    duration = (
        SHORTEST_GUESS_S
        if spec.shortest
        else _need(
            d, "move.duration", lo=MIN_DURATION_S, lo_open=False, hi=MAX_DURATION_S, unit="s"
        )
    )
    cable = _need(
        d, "payload.cable_length", lo=MIN_CABLE_M, lo_open=False, hi=MAX_CABLE_M, unit="m"
    )
    damping = _need(d, "payload.damping", lo=0.0, lo_open=False, hi=0.99)
    mass = _need(d, "payload.mass", lo=0.0, hi=1e7, unit="kg")
    gravity = _need(d, "payload.gravity", lo=MIN_GRAVITY, lo_open=False, hi=100.0, unit="m/s^2")
    method = d["planner"]["method"]
    if method not in METHODS:
        raise ScenarioError(
            f"planner.method must be one of {', '.join(METHODS)}, got {_show(method)}"
        )
    profile = d["planner"]["profile"]
    if profile not in get_args(ProfileKind):
        raise ScenarioError(
            f"planner.profile must be 'quintic' or 'cycloidal', got {_show(profile)}"
        )
    bound: dict[str, Any] = {"lo": -MAX_VECTOR_ENTRY, "lo_open": False, "hi": MAX_VECTOR_ENTRY}
    a = {k: _need(d, f"planner.antiswing.{k}", **bound) for k in ("alpha", "beta", "gamma")}
    eta = _need(d, "planner.learning.eta", **bound)
    iters = d["planner"]["learning"]["iterations"]
    if isinstance(iters, bool) or not isinstance(iters, int) or not 1 <= iters <= 1000:
        raise ScenarioError(
            f"planner.learning.iterations must be an integer 1..1000, got {_show(iters)}"
        )
    max_accel = _num(d, "limits.max_accel", lo=0.0, hi=1e3, unit="m/s^2", allow_none=True)
    deck = _num(d, "limits.deck_height", unit="m", allow_none=True, **bound)
    rate = _need(d, "output.rate_hz", lo=0.0, hi=MAX_RATE_HZ, unit="Hz")
    vessel = vessel_from(d, _need, _vec, base_dir)
    tol = _need(d, "planner.robust.tolerance", lo=0.0, lo_open=False, hi=MAX_TOLERANCE)
    zr = d["planner"]["robust"]["damping"]  # [zeta_min, zeta_max] to be insensitive to, or none
    try:
        zv = None if zr is None else _vec(zr, "planner.robust.damping", 2)
        robust = RobustParams(tol, damping=None if zv is None else (float(zv[0]), float(zv[1])))
    except ValueError as e:  # the range's rule, in one line
        raise ScenarioError(str(e)) from None
    ei_v = _need(d, "planner.ei.v", lo=0.0, hi=0.5)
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
        move=spec,
        robust=robust,
        ei_v=ei_v,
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
    if sc.move.path == "line":  # arcs and waypoints: their path is checked as it is planned
        _check_workspace(sc)
    if sc.deck_height is not None:
        clearance = min(float(sc.r_start[2]), float(sc.r_end[2])) - sc.deck_height
        if sc.cable_length >= clearance:
            raise ScenarioError(
                f"payload.cable_length {sc.cable_length:g} m is longer than the TCP's lowest "
                f"height above the deck on this move, {clearance:.3f} m"
            )


#: Points checked along the line A-B for reachability (before any planning).
_WORKSPACE_SAMPLES = 201


def _check_workspace(sc: Scenario) -> None:
    """Refuse a move whose end B, or a point of the straight line A-B, the crane cannot reach.

    Checked here, before planning, so that an unreachable target is reported as such and not as
    the acceleration or swing that planning a long move would need first. A line that passed
    is remembered (by crane, start, direction and distance): a sweep checks it once.
    """
    key = (id(sc.crane), _array_key(sc.q_start), _array_key(sc.direction), repr(sc.distance))
    if _WORKSPACE_OK.get(key) is sc.crane:
        return
    s = np.linspace(0.0, sc.distance, _WORKSPACE_SAMPLES)
    r = sc.r_start + s[:, None] * sc.direction
    try:
        ik_all(sc.crane, r[[-1]])
    except UnreachableError as e:
        raise UnreachableError(
            f"move.distance {sc.distance:g} m along move.direction puts the target B outside the "
            f"workspace: {e}",
            e.distance_outside,
        ) from None
    except ValueError:
        pass  # said below
    try:
        ik_all(sc.crane, r)
    except UnreachableError as e:
        raise UnreachableError(
            f"the straight line from A to B leaves the workspace: {e}", e.distance_outside
        ) from None
    except AntiswingError:
        raise
    except ValueError as e:  # not the knuckle-boom layout that planning needs
        raise ScenarioError(f"crane: {e}") from None
    _WORKSPACE_OK.put(key, sc.crane)


def _read_toml(p: Path, what: str) -> dict[str, Any]:
    try:
        return tomllib.loads(p.read_bytes().decode("utf-8"))
    except FileNotFoundError:
        raise ScenarioError(f"{what} file {str(p)!r} does not exist") from None
    except IsADirectoryError:
        raise ScenarioError(f"{what} {str(p)!r} is a directory, not a TOML file") from None
    except UnicodeDecodeError as e:
        raise ScenarioError(f"{what} file {str(p)!r} is not UTF-8 text ({e.reason})") from None
    except tomllib.TOMLDecodeError as e:
        raise ScenarioError(f"{what} file {str(p)!r} is not valid TOML: {e}") from None
    except RecursionError:
        raise ScenarioError(
            f"{what} file {str(p)!r} nests tables or arrays too deeply (at most {MAX_NESTING})"
        ) from None
    except OSError as e:
        raise ScenarioError(f"cannot read {what} file {str(p)!r}: {e.strerror}") from None


def load_crane(spec: str | Path) -> Crane:
    """A crane from a preset name, a crane table file, or a scenario file (its ``crane``).

    Parameters
    ----------
    spec : str or Path
        ``"paper"``, ``"offshore"``, or the path of a TOML file: either a scenario (its
        ``crane`` key, a preset name or a table; default ``"paper"``) or a crane table on its
        own (the keys of ``[crane]`` at the top level).

    Raises
    ------
    ScenarioError
        If the preset is unknown, the file cannot be read, or the crane is invalid.
    """
    text = str(spec)
    if text in PRESETS:
        return get_crane(text)
    p = Path(text)
    if not p.suffix == ".toml" and not p.exists():
        raise ScenarioError(
            f"unknown crane {_show(text)}; give a preset ({', '.join(sorted(PRESETS))}) or a "
            "TOML file (a crane table or a scenario)"
        )
    data = _read_toml(p, "crane")
    _check_nesting(data, "the crane file")
    if set(data) & (_CRANE_TABLE_KEYS - {"name"}):  # a crane table on its own
        return crane_from_value(data)
    if "crane" not in data:
        _merge(DEFAULTS, data)  # an unknown key is an error, as in a scenario
    return crane_from_value(data.get("crane", DEFAULTS["crane"]))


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
    data = _read_toml(p, "scenario")
    for ov in overrides:
        data = apply_override(data, ov)
    return scenario_from_dict(data, name=p.stem, base_dir=p.parent)
