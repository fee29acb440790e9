"""The cases of a sweep: what varies (``--vary KEY=VALUES``), the Cartesian product, and one
case planned or simulated as the single command would (the unit of work of a Dask worker).

Every case is the scenario loaded exactly as ``antiswing plan`` loads it (the file, then
``--set``, then the case's values, each through
:func:`antiswing.planning.scenario.apply_override`) and planned with
:func:`antiswing.planning.planner.plan` (``run="plan"``) or run through the closed-loop
simulation ``antiswing.simulation.closedloop.simulate_scenario`` (``run="simulate"``). A case
that is refused (an :class:`~antiswing.errors.AntiswingError`, as the single command's exit 2)
or misses its objective is a row with its status and one-line message, never a crash.
"""

from __future__ import annotations

import contextlib
import copy
import functools
import hashlib
import itertools
import math
import re
import time
import tomllib
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal, Protocol, get_args

import numpy as np

from antiswing.errors import AntiswingError
from antiswing.planning.config_values import toml_text
from antiswing.planning.scenario import Scenario, apply_override, scenario_from_dict

__all__ = [
    "MAX_CASES",
    "MAX_VALUES",
    "SEARCHED_KEY",
    "STATUSES",
    "Case",
    "CaseResult",
    "CaseStatus",
    "ScenarioSource",
    "SimulateFn",
    "SimulationLike",
    "SweepRun",
    "Vary",
    "batches",
    "check_takeable",
    "flatten_metrics",
    "load_closed_loop",
    "make_cases",
    "one_line",
    "parse_vary",
    "run_batch",
    "run_case",
    "toml_value",
    "warm_worker",
]

SweepRun = Literal["plan", "simulate"]
CaseStatus = Literal["ok", "missed", "refused"]
STATUSES: tuple[CaseStatus, ...] = get_args(CaseStatus)
#: Most values one ``--vary`` may take, and most cases one sweep may hold.
MAX_VALUES = 100_000
MAX_CASES = 1_000_000
#: The key whose values a batch's cases share one shortest-duration search over.
SEARCHED_KEY = "move.duration"
_RANGE = re.compile(r"^\s*([^:,\[\]\"']+):([^:,\[\]\"']+):([^:,\[\]\"']*)\s*$")
#: A value that is not TOML but a bare word (a method name, a preset, a file path): a string.
_WORD = re.compile(r"^(?:[A-Za-z_/]|\.{1,2}/)[A-Za-z0-9_./+-]*$")


class SimulationLike(Protocol):
    """What a closed-loop simulation returns: scalar ``metrics``, ``success``, ``message``."""

    @property
    def metrics(self) -> dict[str, Any]: ...

    @property
    def success(self) -> bool: ...

    @property
    def message(self) -> str: ...


SimulateFn = Callable[[Scenario], SimulationLike]


# ----------------------------------------------------------------------------------------------
# What varies
# ----------------------------------------------------------------------------------------------


def _split_items(text: str) -> list[str]:
    """Split a TOML list body at top-level commas (not inside brackets, braces or quotes)."""
    items, depth, quote, start = [], 0, "", 0
    for i, ch in enumerate(text):
        if quote:
            if ch == quote and text[i - 1] != "\\":
                quote = ""
        elif ch in "\"'":
            quote = ch
        elif ch in "[{":
            depth += 1
        elif ch in "]}":
            depth -= 1
        elif ch == "," and depth == 0:
            items.append(text[start:i].strip())
            start = i + 1
    items.append(text[start:].strip())
    return items


def toml_value(text: str) -> Any:
    """A TOML value, or a bare word (such as a method name) as a string, as ``--set`` reads it."""
    try:
        return tomllib.loads(f"v = {text}")["v"]
    except tomllib.TOMLDecodeError:
        return text


def _number(text: str, what: str) -> float:
    try:
        x = float(text)
    except ValueError:
        raise AntiswingError(f"{what} must be a number, got {text.strip()!r}") from None
    if not math.isfinite(x):
        raise AntiswingError(f"{what} must be a finite number, got {text.strip()!r}")
    return x


@dataclass(frozen=True)
class Vary:
    """One varied scenario key and its values.

    Attributes
    ----------
    key : str
        Dotted scenario key, as ``--set`` takes it (``payload.cable_length``).
    items : tuple of str
        Each value as TOML text (what goes after ``KEY=`` in an override).
    """

    key: str
    items: tuple[str, ...]

    def __post_init__(self) -> None:
        if not self.key:
            raise AntiswingError("--vary takes KEY=VALUES, the key is empty")
        if not self.items:
            raise AntiswingError(f"--vary {self.key}= has no values")
        if any(not it for it in self.items):
            raise AntiswingError(
                f"--vary {self.key}: a value is empty in {','.join(self.items)!r} "
                "(VALUES is a,b,c or start:stop:n)"
            )
        if len(self.items) > MAX_VALUES:
            raise AntiswingError(f"--vary {self.key}: at most {MAX_VALUES} values")
        seen: dict[str, str] = {}
        for it in self.items:
            try:
                v = tomllib.loads(f"v = {it}")["v"]
            except tomllib.TOMLDecodeError:
                if not _WORD.match(it):
                    raise AntiswingError(
                        f"--vary {self.key}: {it!r} does not parse: VALUES is a TOML list a,b,c "
                        "(numbers, quoted strings or bare words) or a range start:stop:n"
                    ) from None
                v = it
            same = repr(float(v)) if isinstance(v, int | float) and not isinstance(v, bool) else v
            text = same if isinstance(same, str) else repr(same)
            if text in seen:
                raise AntiswingError(
                    f"--vary {self.key}: the value {seen[text]} is given twice; give each once"
                )
            seen[text] = it

    @property
    def values(self) -> tuple[Any, ...]:
        """The parsed values (TOML; a bare word is a string)."""
        return tuple(toml_value(it) for it in self.items)

    def assignment(self, i: int) -> str:
        """The override ``KEY=VALUE`` of the ``i``-th value."""
        return f"{self.key}={self.items[i]}"


def _range_items(key: str, start: str, stop: str, count: str) -> tuple[str, ...]:
    what = f"--vary {key}={start}:{stop}:{count}"
    if not count.strip():
        raise AntiswingError(f"{what}: the range is empty; write start:stop:n with n >= 1")
    try:
        n = int(count)
    except ValueError:
        raise AntiswingError(f"{what}: n must be a whole number >= 1, got {count!r}") from None
    if n < 1:
        raise AntiswingError(f"{what}: n must be >= 1, got {n} (an empty range)")
    if n > MAX_VALUES:
        raise AntiswingError(f"{what}: n must be at most {MAX_VALUES}, got {n}")
    a, b = _number(start, f"{what}: start"), _number(stop, f"{what}: stop")
    if n == 1 and a != b:
        raise AntiswingError(f"{what}: one value cannot include both ends; use n >= 2 or a == b")
    xs = np.linspace(a, b, n)
    ints = all(re.fullmatch(r"\s*[+-]?\d+\s*", s) for s in (start, stop))
    if ints and np.all(xs == np.round(xs)):
        return tuple(str(int(x)) for x in xs)
    return tuple(repr(float(x)) for x in xs)


def parse_vary(text: str) -> Vary:
    """Parse ``KEY=VALUES``: a TOML list ``a,b,c`` (brackets optional) or a range
    ``start:stop:n`` (``n`` evenly spaced values, both ends included).

    Raises
    ------
    AntiswingError
        No ``=``, an empty key or list, a malformed range, ``n < 1``.
    """
    key, sep, values = text.partition("=")
    key, values = key.strip(), values.strip()
    if not sep or not key:
        raise AntiswingError(
            f"--vary takes KEY=VALUES (e.g. payload.cable_length=1,2,3 or "
            f"payload.cable_length=0.5:2:4), got {text!r}"
        )
    if not values:
        raise AntiswingError(f"--vary {key}= has no values (write a,b,c or start:stop:n)")
    m = _RANGE.match(values)
    if m:
        return Vary(key, _range_items(key, *m.groups()))
    if values.startswith("[") and values.endswith("]") and _split_items(values) == [values]:
        values = values[1:-1].strip()  # one bracketed list: its items
        if not values:
            raise AntiswingError(f"--vary {key}=[] is an empty list")
    return Vary(key, tuple(_split_items(values)))


@dataclass(frozen=True)
class Case:
    """One case of a sweep.

    Attributes
    ----------
    case_id : int
        Position in the Cartesian product (row-major: the last ``--vary`` varies fastest).
    assignments : tuple of str
        The case's ``KEY=VALUE`` overrides, applied after the sweep's ``--set``.
    """

    case_id: int
    assignments: tuple[str, ...]


def make_cases(varies: Sequence[Vary]) -> list[Case]:
    """The Cartesian product of every :class:`Vary`, as cases in row-major order."""
    keys = [v.key for v in varies]
    if len(set(keys)) != len(keys):
        dup = next(k for k in keys if keys.count(k) > 1)
        raise AntiswingError(f"--vary {dup} is given twice; give each key once")
    n = math.prod(len(v.items) for v in varies)
    if n > MAX_CASES:
        raise AntiswingError(f"the sweep has {n} cases, more than {MAX_CASES:,}")
    grids = [range(len(v.items)) for v in varies]
    return [
        Case(i, tuple(v.assignment(j) for v, j in zip(varies, idx, strict=True)))
        for i, idx in enumerate(itertools.product(*grids))
    ]


# ----------------------------------------------------------------------------------------------
# One case
# ----------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class ScenarioSource:
    """A scenario file's text and the sweep's ``--set`` overrides, shipped to the workers.

    Attributes
    ----------
    path : str
        The file, as given (its stem names the scenario, as ``load_scenario`` does).
    text : str
        The file's TOML text (read once, so remote workers need no shared file system).
    overrides : tuple of str
        ``--set`` assignments, applied before each case's own.
    """

    path: str
    text: str
    overrides: tuple[str, ...] = ()

    @classmethod
    def read(cls, path: str | Path, overrides: Sequence[str] = ()) -> ScenarioSource:
        """Read and parse a scenario file; check its overrides' keys.

        Raises
        ------
        AntiswingError
            As :func:`~antiswing.planning.scenario.load_scenario` for a bad file or key.
        """
        from antiswing.planning.scenario import load_scenario

        p = Path(path)
        try:
            load_scenario(p, list(overrides))
        except AntiswingError as err:
            try:  # a file that does not read or parse, or an unknown key: as `plan` says it
                data = tomllib.loads(toml_text(p))
                for a in overrides:
                    data = apply_override(data, a)
            except (OSError, ValueError):
                raise err from None
            # else a bad *value*: left to the cases, where a varied key may override it
        return cls(str(p), toml_text(p), tuple(overrides))

    @functools.cached_property
    def _base(self) -> dict[str, Any]:
        """The file parsed and ``--set`` applied, once per process (never modified: each case
        lays its overrides on it copy-on-write)."""
        data = tomllib.loads(self.text)
        for a in self.overrides:
            data = apply_override(data, a)
        return data

    def _raw_shared(self, assignments: Sequence[str]) -> dict[str, Any]:
        """:meth:`raw`, sharing the tables the assignments do not touch with ``_base``."""
        data = self._base
        for a in assignments:
            data = apply_override(data, a)
        return data

    def raw(self, assignments: Sequence[str] = ()) -> dict[str, Any]:
        """The raw scenario dict with ``--set`` and ``assignments`` applied (a copy of its own)."""
        return copy.deepcopy(self._raw_shared(assignments))

    def load(self, assignments: Sequence[str] = ()) -> Scenario:
        """The case's scenario, exactly as ``load_scenario(path, [*set, *assignments])``.

        Relative file paths in the scenario (issue 9's ``vessel.file``, ``vessel.raos``) start
        at the scenario file's folder, as ``load_scenario`` has them: on a remote worker that
        folder must exist at the same path (a shared file system).
        """
        p = Path(self.path)  # (scenario_from_dict reads its input and copies what it keeps)
        return scenario_from_dict(self._raw_shared(assignments), name=p.stem, base_dir=p.parent)

    @property
    def sha256(self) -> str:
        """Digest of the file's text, to recognise the same sweep when resuming."""
        return hashlib.sha256(self.text.encode()).hexdigest()


@dataclass(frozen=True)
class CaseResult:
    """The outcome of one case.

    Attributes
    ----------
    case_id : int
    status : {"ok", "missed", "refused"}
        ``ok``: planned (or simulated) and meets its objective; ``missed``: valid but misses it;
        ``refused``: an error that the single command would report with exit code 2.
    message : str
        One line: the plan's message or the error.
    metrics : dict of str to float, bool or str
        Every scalar metric, named as in ``metrics.json`` (nested names joined by dots, list
        entries numbered from 1); empty when refused.
    """

    case_id: int
    status: CaseStatus
    message: str
    metrics: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if self.status not in STATUSES:
            raise AntiswingError(f"status must be one of {', '.join(STATUSES)}")


def flatten_metrics(doc: dict[str, Any], prefix: str = "") -> dict[str, Any]:
    """Scalar metrics of a ``metrics.json``-like dict: nested names joined by dots, list
    entries numbered from 1 (``joints.max_abs_qd_deg_s.2``); ``message`` and ``None`` left out.
    """
    out: dict[str, Any] = {}
    for k, v in doc.items():
        name = f"{prefix}{k}"
        if name == "message" or v is None:
            continue
        if isinstance(v, dict):
            out.update(flatten_metrics(v, name + "."))
        elif isinstance(v, list | tuple | np.ndarray):
            out.update(flatten_metrics({str(i + 1): x for i, x in enumerate(v)}, name + "."))
        elif isinstance(v, bool | np.bool_):
            out[name] = bool(v)
        elif isinstance(v, str):
            out[name] = v
        elif isinstance(v, int | float | np.number):
            out[name] = float(v)
    return out


def one_line(text: str) -> str:
    """``text`` with every run of whitespace one space (a message on one line)."""
    return " ".join(str(text).split())


def load_closed_loop() -> SimulateFn:
    """``antiswing.simulation.closedloop.simulate_scenario`` (issue 9), imported lazily.

    Raises
    ------
    AntiswingError
        If this installation has no closed-loop simulation yet.
    """
    from antiswing.simulation import closedloop

    fn = getattr(closedloop, "simulate_scenario", None)
    if fn is None:
        raise AntiswingError(
            "sweep --run simulate and operability need the closed-loop simulation of issue 9 "
            "(antiswing.simulation.closedloop.simulate_scenario), which this installation lacks"
        )
    return fn  # type: ignore[no-any-return]


def run_case(
    source: ScenarioSource,
    case: Case,
    run: SweepRun = "plan",
    simulate: SimulateFn | None = None,
) -> CaseResult:
    """Plan (or simulate) one case as the single command would; errors become a refused row."""
    from antiswing.planning.planner import plan

    try:
        sc = source.load(case.assignments)
        if run == "plan":
            p = plan(sc)
            doc = p.metrics.to_dict()
            ok, msg = p.success, p.message
        else:
            res = (simulate or load_closed_loop())(sc)
            doc, ok, msg = dict(res.metrics), bool(res.success), str(res.message)
    except (ValueError, OSError) as e:  # AntiswingError is a ValueError: `plan` exits 2 on both
        return CaseResult(case.case_id, "refused", one_line(str(e)) or type(e).__name__)
    return CaseResult(case.case_id, "ok" if ok else "missed", one_line(msg), flatten_metrics(doc))


def run_batch(
    source: ScenarioSource,
    cases: Sequence[Case],
    run: SweepRun = "plan",
    simulate: SimulateFn | None = None,
) -> list[CaseResult]:
    """:func:`run_case` over a batch (the unit of work sent to a Dask worker).

    The batch's cases share their shortest-duration searches
    (:func:`antiswing.planning.shortest.remembered_searches`): the cases that differ only in
    ``move.duration`` and are too short for it search once, with the same result.
    """
    from antiswing.planning.shortest import remembered_searches

    with remembered_searches():
        return [run_case(source, c, run, simulate) for c in cases]


def warm_worker() -> float:
    """Import and JIT-compile the planner in a worker once; return the seconds it took."""
    from antiswing.planning.planner import plan

    t0 = time.perf_counter()
    for method in ("exact", "paper"):
        with contextlib.suppress(AntiswingError):
            plan(scenario_from_dict({"name": "warm", "planner": {"method": method}}))
    return time.perf_counter() - t0


def batches(cases: Sequence[Case], size: int) -> list[list[Case]]:
    """The cases in batches of at most ``size``, those that differ only in ``move.duration``
    (:data:`SEARCHED_KEY`) kept together where they fit: a batch searches the shortest duration
    once per such group (:func:`run_batch`)."""
    groups: dict[tuple[str, ...], list[Case]] = {}
    for c in cases:
        rest = tuple(a for a in c.assignments if a.partition("=")[0] != SEARCHED_KEY)
        groups.setdefault(rest, []).append(c)
    out: list[list[Case]] = []
    batch: list[Case] = []
    for g in groups.values():
        for i in range(0, len(g), size):
            chunk = g[i : i + size]
            if len(batch) + len(chunk) > size:
                out.append(batch)
                batch = []
            batch += chunk
    if batch:
        out.append(batch)
    return out


def check_takeable(source: ScenarioSource, varies: Sequence[Vary]) -> None:
    """Refuse input that no case could ever take, before any case runs.

    Each varied value is loaded with the other keys at their first values (the file, then
    ``--set``, then the values). If every one of these fails with the same error, no --vary
    changes it: every case would be refused (``--set payload.cable_length=-1``). A value
    that fails where the first case loads (``--vary payload.cable_length=-1,2``), or whose
    error names its key and no other varied one, can be taken by no case. Planning is not
    tried: a case that loads but cannot be planned is a refused row, as before. Costs one
    scenario load per varied value (about 0.5 ms each).

    Raises
    ------
    AntiswingError
        The ``--set`` or file value every case would be refused for, or the varied value.
    """
    first = [v.assignment(0) for v in varies]
    keys = [v.key for v in varies]

    def failure(assignments: Sequence[str]) -> str | None:
        try:
            source.load(assignments)
        except (ValueError, OSError) as e:  # as run_case refuses a case
            return one_line(str(e)) or type(e).__name__
        return None

    msg = failure(first)
    tries = [
        (v, j, failure([*first[:i], v.assignment(j), *first[i + 1 :]]) if j else msg)
        for i, v in enumerate(varies)
        for j in range(len(v.items))
    ]
    if msg is not None and all(m == msg for _, _, m in tries):
        named = [v for v in varies if v.key in msg]
        if len(named) == 1:  # a key whose every value is refused (--headings 1000)
            raise AntiswingError(f"{named[0].assignment(0)} can be taken by no case: {msg}")
        raise AntiswingError(f"every case would be refused (no --vary changes it): {msg}")
    for v, j, m in tries:
        if m is None:
            continue
        # the value broke a case that loads with the key's first value, or its error names
        # the key and no other varied one
        alone = msg is None or (v.key in m and not any(k in m for k in keys if k != v.key))
        if alone:
            raise AntiswingError(f"{v.assignment(j)} can be taken by no case: {m}")
