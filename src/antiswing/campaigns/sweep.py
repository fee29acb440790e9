"""Parameter sweeps: the Cartesian product of scenario overrides, planned or simulated on Dask.

A sweep takes a scenario file and one or more ``KEY=VALUES`` (a TOML list ``a,b,c`` or a range
``start:stop:n``). Every case is the scenario loaded exactly as ``antiswing plan`` loads it
(the file, then ``--set``, then the case's values, each through
:func:`antiswing.planning.scenario.apply_override`) and planned with
:func:`antiswing.planning.planner.plan` (``run="plan"``) or run through the closed-loop
simulation ``antiswing.simulation.closedloop.simulate_scenario`` (``run="simulate"``). A case
that is refused (an :class:`~antiswing.errors.AntiswingError`, as the single command's exit 2)
or misses its objective is a row with its status and one-line message, never a crash.

The engine is ``dask.distributed``: a ``LocalCluster`` of worker processes, or an existing
cluster (``dask scheduler`` / ``dask worker``) by its address. Cases travel in batches, so the
per-case overhead of the scheduler stays small; each worker is warmed (numba, imports) once.
Dask is imported inside the functions that need it, so ``import antiswing`` stays light.

Results go to ``DIR/results.csv`` and ``DIR/sweep.json``, rewritten atomically after every
batch; a second run with the same arguments reads them and skips the cases already done.
"""

from __future__ import annotations

import contextlib
import copy
import csv
import functools
import hashlib
import importlib
import io
import itertools
import json
import math
import multiprocessing
import os
import re
import sys
import time
import tomllib
import warnings
from collections.abc import Callable, Collection, Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal, Protocol, get_args

import numpy as np
from numpy.typing import NDArray

from antiswing.errors import AntiswingError
from antiswing.outputs.export import atomic_write
from antiswing.planning.scenario import Scenario, apply_override, scenario_from_dict

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = [
    "STATUSES",
    "Case",
    "CaseResult",
    "CaseStatus",
    "ProgressFn",
    "ScenarioSource",
    "SimulateFn",
    "SimulationLike",
    "SweepResult",
    "SweepRun",
    "Vary",
    "flatten_metrics",
    "load_closed_loop",
    "make_cases",
    "parse_vary",
    "run_batch",
    "run_case",
    "sweep",
]

SweepRun = Literal["plan", "simulate"]
CaseStatus = Literal["ok", "missed", "refused"]
STATUSES: tuple[CaseStatus, ...] = get_args(CaseStatus)
#: Most values one ``--vary`` may take, and most cases one sweep may hold.
MAX_VALUES = 100_000
MAX_CASES = 1_000_000
#: Tasks per worker a sweep is cut into by default (the last ones balance the load), and the
#: most cases of one task.
TASKS_PER_WORKER = 16
MAX_BATCH = 200
#: The key whose values a batch's cases share one shortest-duration search over.
SEARCHED_KEY = "move.duration"
#: Seconds to wait for an existing scheduler before giving up.
CONNECT_TIMEOUT_S = 5.0
#: Columns of results.csv before the metrics (the varied keys come between).
_LEAD = ("case_id",)
_TAIL = ("status", "message")
_RANGE = re.compile(r"^\s*([^:,\[\]\"']+):([^:,\[\]\"']+):([^:,\[\]\"']*)\s*$")
_ADDRESS = re.compile(r"^(tcp|tls|inproc|ws|wss)://[^\s/]+$")


class SimulationLike(Protocol):
    """What a closed-loop simulation returns: scalar ``metrics``, ``success``, ``message``."""

    @property
    def metrics(self) -> dict[str, Any]: ...

    @property
    def success(self) -> bool: ...

    @property
    def message(self) -> str: ...


SimulateFn = Callable[[Scenario], SimulationLike]
ProgressFn = Callable[[int, int, int, int], None]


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


def _toml_value(text: str) -> Any:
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

    @property
    def values(self) -> tuple[Any, ...]:
        """The parsed values (TOML; a bare word is a string)."""
        return tuple(_toml_value(it) for it in self.items)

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
                data = tomllib.loads(p.read_bytes().decode("utf-8"))
                for a in overrides:
                    data = apply_override(data, a)
            except (OSError, ValueError):
                raise err from None
            # else a bad *value*: left to the cases, where a varied key may override it
        return cls(str(p), p.read_bytes().decode("utf-8"), tuple(overrides))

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


def _one_line(text: str) -> str:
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
        return CaseResult(case.case_id, "refused", _one_line(str(e)) or type(e).__name__)
    return CaseResult(case.case_id, "ok" if ok else "missed", _one_line(msg), flatten_metrics(doc))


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


def _warm() -> float:
    """Import and JIT-compile the planner in a worker once; return the seconds it took."""
    from antiswing.planning.planner import plan

    t0 = time.perf_counter()
    for method in ("exact", "paper"):
        with contextlib.suppress(AntiswingError):
            plan(scenario_from_dict({"name": "warm", "planner": {"method": method}}))
    return time.perf_counter() - t0


# ----------------------------------------------------------------------------------------------
# The result
# ----------------------------------------------------------------------------------------------


def _cell(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        return repr(v)
    return str(v)


def _value_cell(item: str) -> str:
    """A varied value in results.csv: a string as itself, anything else as its TOML text."""
    v = _toml_value(item)
    return v if isinstance(v, str) else item


def _uncell(text: str) -> Any:
    if text == "":
        return None
    if text in ("true", "false"):
        return text == "true"
    try:
        return float(text)
    except ValueError:
        return text


@dataclass(frozen=True, eq=False)
class SweepResult:
    """A sweep's cases and their outcomes, like ``solve_ivp``'s result.

    Attributes
    ----------
    varies : tuple of Vary
    cases : tuple of Case
        Every case, in ``case_id`` order.
    results : dict of int to CaseResult
        The outcome of every case done (this run or a previous one), by ``case_id``.
    run : {"plan", "simulate"}
    counts : dict of str to int
        Cases by status (ok, missed, refused).
    skipped : int
        Cases already done by a previous run (read from ``results.csv``), not run again.
    wall_time_s : float
        Wall time of this run, s.
    engine : str
        ``dask.distributed LocalCluster`` or ``dask.distributed <scheduler address>``.
    workers : int
        Worker processes (threads) the engine had.
    out_dir : Path or None
    success : bool
        True iff every case was done (whatever its status).
    message : str
    """

    varies: tuple[Vary, ...]
    cases: tuple[Case, ...]
    results: dict[int, CaseResult]
    run: SweepRun
    counts: dict[str, int]
    skipped: int
    wall_time_s: float
    engine: str
    workers: int
    out_dir: Path | None
    success: bool
    message: str

    @property
    def shape(self) -> tuple[int, ...]:
        """Number of values of each varied key."""
        return tuple(len(v.items) for v in self.varies)

    @property
    def metric_names(self) -> list[str]:
        """Every metric any case returned, in first-seen order."""
        return _metric_columns(self.results.values())

    def metric(self, name: str) -> NDArray[np.float64]:
        """A numeric metric over the grid, shape :attr:`shape`; NaN where a case has none."""
        if name not in self.metric_names:
            raise AntiswingError(
                f"unknown metric {name!r}; known: {', '.join(self.metric_names) or 'none'}"
            )
        out = np.full(len(self.cases), np.nan)
        for cid, r in self.results.items():
            v = r.metrics.get(name)
            if isinstance(v, int | float):
                out[cid] = float(v)
        return out.reshape(self.shape)

    def to_csv(self) -> str:
        """``results.csv``: case_id, each varied key, status, message, every metric."""
        return _results_csv(self.varies, self.cases, self.results)

    def summary(self) -> str:
        """One line: counts, skipped, wall time, engine."""
        c = self.counts
        return (
            f"{len(self.results)} of {len(self.cases)} cases: {c['ok']} ok, {c['missed']} missed, "
            f"{c['refused']} refused; {self.skipped} skipped (already done); "
            f"{self.wall_time_s:.1f} s on {self.engine} with {self.workers} workers"
        )

    def plot(self, metrics: Sequence[str]) -> Figure:
        """Each metric against the varied key (one key) or as a heat map (two keys).

        Raises
        ------
        AntiswingError
            With more than two varied keys, or an unknown metric.
        """
        return _plot_sweep(self, metrics)


def _metric_columns(results: Iterable[CaseResult]) -> list[str]:
    names: dict[str, None] = {}
    for r in results:
        names.update(dict.fromkeys(r.metrics))
    return list(names)


def _results_csv(
    varies: Sequence[Vary], cases: Sequence[Case], results: dict[int, CaseResult]
) -> str:
    metrics = _metric_columns(results[c.case_id] for c in cases if c.case_id in results)
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow([*_LEAD, *(v.key for v in varies), *_TAIL, *metrics])
    for c in cases:
        r = results.get(c.case_id)
        if r is None:
            continue
        vals = [_value_cell(a.partition("=")[2]) for a in c.assignments]
        w.writerow(
            [c.case_id, *vals, r.status, r.message, *(_cell(r.metrics.get(m, "")) for m in metrics)]
        )
    return buf.getvalue()


def _read_results(path: Path, varies: Sequence[Vary], n_cases: int) -> dict[int, CaseResult]:
    """The rows of an earlier run's results.csv."""
    if not path.exists():
        return {}
    rows = list(csv.reader(io.StringIO(path.read_text(encoding="utf-8"))))
    head = [*_LEAD, *(v.key for v in varies), *_TAIL]
    if not rows or rows[0][: len(head)] != head:
        raise AntiswingError(
            f"{path} does not hold this sweep's columns; choose another --out or remove it"
        )
    names = rows[0][len(head) :]
    out = {}
    for row in rows[1:]:
        cid, status = int(row[0]), row[len(head) - 2]
        if not 0 <= cid < n_cases or status not in STATUSES:
            raise AntiswingError(f"{path} holds a row this sweep cannot have (case {cid})")
        metrics = {n: _uncell(x) for n, x in zip(names, row[len(head) :], strict=True)}
        out[cid] = CaseResult(
            cid,
            STATUSES[STATUSES.index(status)],  # type: ignore[arg-type, unused-ignore]
            row[len(head) - 1],
            {n: v for n, v in metrics.items() if v is not None},
        )
    return out


def _counts(results: dict[int, CaseResult]) -> dict[str, int]:
    counts: dict[str, int] = dict.fromkeys(STATUSES, 0)
    for r in results.values():
        counts[r.status] += 1
    return counts


# ----------------------------------------------------------------------------------------------
# The engine
# ----------------------------------------------------------------------------------------------


@dataclass
class _Engine:
    client: Any
    cluster: Any
    name: str
    workers: int

    def close(self) -> None:
        self.client.close()
        if self.cluster is not None:
            self.cluster.close()


#: A local cluster's housekeeping, made rarer: each of its processes otherwise wakes every 20 ms
#: (the event loop's health tick), 100 ms (the memory monitor), 500 ms (the system monitor) and
#: samples its stack every 10 ms (the profiler); idle, the cluster took 9 % of a core
#: (measured with psutil over 6 s: 0.27 s in the client and scheduler process, 0.15 s in each
#: worker), 1.5 % with these. None of them changes what a task computes.
_QUIET: dict[str, Any] = {
    "distributed.worker.profile.enabled": False,
    "distributed.admin.tick.interval": "1s",
    "distributed.admin.system-monitor.interval": "2s",
    "distributed.admin.system-monitor.gil.enabled": False,
    "distributed.worker.memory.monitor-interval": "500ms",
    "distributed.scheduler.work-stealing": False,  # the tasks wait on the scheduler's queue
}


def _start_engine(workers: int | None, scheduler: str | None) -> _Engine:
    import logging

    dist: Any = importlib.import_module("dask.distributed")  # untyped; imported only here
    Client, LocalCluster = dist.Client, dist.LocalCluster

    if scheduler is not None:
        if not _ADDRESS.match(scheduler):
            raise AntiswingError(
                f"--scheduler takes an address such as tcp://HOST:PORT, got {scheduler!r}"
            )
        try:
            client = Client(scheduler, timeout=f"{CONNECT_TIMEOUT_S}s", set_as_default=False)
        except (OSError, TimeoutError) as e:
            raise AntiswingError(
                f"cannot reach the Dask scheduler at {scheduler} within {CONNECT_TIMEOUT_S:g} s "
                f"({type(e).__name__}); start one with `dask scheduler` (docs/campaigns.md)"
            ) from None
        try:
            client.wait_for_workers(1, timeout=CONNECT_TIMEOUT_S * 6)
        except (OSError, TimeoutError):
            client.close()
            raise AntiswingError(
                f"the Dask scheduler at {scheduler} has no workers; start some with "
                f"`dask worker {scheduler}`"
            ) from None
        n = sum(w["nthreads"] for w in client.scheduler_info()["workers"].values())
        return _Engine(client, None, f"dask.distributed {scheduler}", n)
    n = (os.cpu_count() or 1) if workers is None else workers
    # On Linux the worker processes are forked from this one once its planner is warm: they
    # start in about 0.1 s instead of the 2-5 s of a fresh interpreter importing numpy, numba
    # and antiswing (measured in benchmarks/bench_sweep.py's start-up line).
    fork = sys.platform == "linux" and "fork" in multiprocessing.get_all_start_methods()
    if fork:
        _warm()
    config = {
        "distributed.worker.multiprocessing-method": "fork" if fork else "spawn",
        **_QUIET,
    }
    with importlib.import_module("dask").config.set(config), warnings.catch_warnings():
        warnings.filterwarnings("ignore", message=".*fork.*", category=DeprecationWarning)
        cluster = LocalCluster(
            n_workers=n,
            threads_per_worker=1,
            processes=True,
            dashboard_address=":0",  # a free port: never the default 8787 another cluster holds
            silence_logs=logging.ERROR,
        )
    client = Client(cluster, set_as_default=False)
    return _Engine(client, cluster, "dask.distributed LocalCluster", n)


def _spec(source: ScenarioSource, varies: Sequence[Vary], run: SweepRun) -> dict[str, Any]:
    return {
        "scenario": source.path,
        "scenario_sha256": source.sha256,
        "set": list(source.overrides),
        "vary": [{"key": v.key, "values": list(v.items)} for v in varies],
        "run": run,
    }


def _batches(cases: Sequence[Case], size: int) -> list[list[Case]]:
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


def _check_keys(source: ScenarioSource, varies: Sequence[Vary]) -> None:
    raw = tomllib.loads(source.text)
    for v in varies:
        apply_override(raw, v.assignment(0))  # an unknown key: ScenarioError


def _check_metrics(required: Collection[str], results: Iterable[CaseResult], what: str) -> bool:
    """True once a case with metrics is seen and every required name is among them."""
    for r in results:
        if r.metrics:
            missing = [m for m in required if m not in r.metrics]
            if missing:
                names = ", ".join(k for k, v in r.metrics.items() if not isinstance(v, str))
                raise AntiswingError(f"{what} names unknown metric {missing[0]!r}; known: {names}")
            return True
    return False


def sweep(
    scenario: str | Path | ScenarioSource,
    varies: Sequence[Vary | str],
    *,
    overrides: Sequence[str] = (),
    run: SweepRun = "plan",
    workers: int | None = None,
    scheduler: str | None = None,
    out: str | Path | None = None,
    batch_size: int | None = None,
    require_metrics: Collection[str] = (),
    require_what: str = "--metric",
    progress: ProgressFn | None = None,
    simulate: SimulateFn | None = None,
) -> SweepResult:
    """Run every case of the Cartesian product of ``varies`` on Dask.

    Parameters
    ----------
    scenario : str, Path or ScenarioSource
        The scenario file.
    varies : sequence of Vary or str
        ``KEY=VALUES`` each (see :func:`parse_vary`).
    overrides : sequence of str
        ``--set`` assignments applied to every case first.
    run : {"plan", "simulate"}
    workers : int, optional
        Worker processes of the local cluster (default: the number of cores).
    scheduler : str, optional
        Address of an existing scheduler, ``tcp://HOST:PORT``; then ``workers`` is ignored.
    out : str or Path, optional
        Folder for ``results.csv`` and ``sweep.json`` (rewritten after each batch); with an
        earlier run of the same sweep in it, its done cases are skipped.
    batch_size : int, optional
        Cases per task (default: about ``TASKS_PER_WORKER`` tasks per worker, at most
        ``MAX_BATCH`` cases each). The cases that differ only in ``move.duration`` go to one
        task where they fit: they share its shortest-duration search.
    require_metrics : collection of str
        Metric names the caller needs (plots, criteria): checked on the first case that
        returns metrics, before anything is written.
    require_what : str
        How the error names who required them (``--metric``, ``--criterion``).
    progress : callable, optional
        ``progress(done, total, missed, refused)`` after each batch, over this run's cases
        (those not skipped).
    simulate : callable, optional
        ``simulate(scenario) -> result`` with ``.metrics``, ``.success``, ``.message``, for
        ``run="simulate"``; default the closed-loop simulation of issue 9.

    Returns
    -------
    SweepResult

    Raises
    ------
    AntiswingError
        Bad input (an unknown key, an empty range, a bad address, an unreachable scheduler, a
        required metric no case has, a folder holding another sweep); nothing is written then.
    """
    t0 = time.perf_counter()
    if run not in get_args(SweepRun):
        raise AntiswingError(f"--run must be plan or simulate, got {run!r}")
    if workers is not None and not 1 <= workers <= 1024:
        raise AntiswingError(f"--workers must be 1..1024, got {workers}")
    if batch_size is not None and batch_size < 1:
        raise AntiswingError(f"batch size must be >= 1, got {batch_size}")
    source = (
        scenario
        if isinstance(scenario, ScenarioSource)
        else ScenarioSource.read(scenario, overrides)
    )
    vs = tuple(v if isinstance(v, Vary) else parse_vary(v) for v in varies)
    if not vs:
        raise AntiswingError("a sweep needs at least one --vary KEY=VALUES")
    if run == "simulate" and simulate is None:
        load_closed_loop()  # refuse now, with the reason, if issue 9 is not there
    _check_keys(source, vs)
    cases = make_cases(vs)
    out_dir = None if out is None else Path(out)
    spec = _spec(source, vs, run)
    done: dict[int, CaseResult] = {}
    if out_dir is not None:
        if out_dir.exists() and not out_dir.is_dir():
            raise AntiswingError(f"--out {str(out_dir)!r} is a file, not a folder")
        meta = out_dir / "sweep.json"
        if meta.exists():
            try:
                old = json.loads(meta.read_text(encoding="utf-8"))
            except (ValueError, OSError):
                old = {}
            if old.get("spec") != spec:
                raise AntiswingError(
                    f"{str(out_dir)!r} holds another sweep (other scenario, values or --run); "
                    "choose another --out, or remove it to start again"
                )
            done = _read_results(out_dir / "results.csv", vs, len(cases))
    skipped = len(done)
    todo = [c for c in cases if c.case_id not in done]
    checked = not require_metrics or _check_metrics(require_metrics, done.values(), require_what)

    engine = _start_engine(workers, scheduler) if todo else None
    results = dict(done)
    n_workers = engine.workers if engine else (workers or 0)
    name = engine.name if engine else "none (every case already done)"

    def write(complete: bool) -> None:
        if out_dir is None or not checked:
            return
        counts = _counts(results)
        doc = {
            "spec": spec,
            "cases": len(cases),
            "done": len(results),
            "complete": complete,
            "counts": counts,
            "skipped": skipped,
            "wall_time_s": time.perf_counter() - t0,
            "engine": name,
            "workers": n_workers,
        }
        atomic_write(out_dir / "results.csv", _results_csv(vs, cases, results).encode())
        atomic_write(out_dir / "sweep.json", (json.dumps(doc, indent=2) + "\n").encode())

    try:
        if engine is not None:
            as_completed: Any = importlib.import_module("dask.distributed").as_completed
            try:
                engine.client.run(_warm)
            except Exception as e:  # a remote worker without (this) antiswing
                raise AntiswingError(
                    f"the Dask workers cannot run antiswing's planner ({type(e).__name__}: "
                    f"{_one_line(str(e))}); install the same antiswing on every worker"
                ) from None
            per_task = math.ceil(len(todo) / (TASKS_PER_WORKER * engine.workers))
            batches = _batches(todo, batch_size or max(1, min(MAX_BATCH, per_task)))
            futures = [  # the source is a few kB: sent with each batch
                engine.client.submit(run_batch, source, b, run, simulate, pure=False)
                for b in batches
            ]
            with engine.client.as_current():
                finished = as_completed(futures)
            for fut in finished:
                batch = fut.result()
                results.update((r.case_id, r) for r in batch)
                if not checked:
                    checked = _check_metrics(require_metrics, batch, require_what)
                write(complete=False)
                if progress is not None:
                    fresh = {k: r for k, r in results.items() if k not in done}
                    c = _counts(fresh)
                    progress(len(fresh), len(todo), c["missed"], c["refused"])
        if not checked and require_metrics and results:
            checked = True  # every case refused: no metric to check against
        write(complete=True)
    finally:
        if engine is not None:
            engine.close()
    counts = _counts(results)
    return SweepResult(
        varies=vs,
        cases=tuple(cases),
        results=results,
        run=run,
        counts=counts,
        skipped=skipped,
        wall_time_s=time.perf_counter() - t0,
        engine=name,
        workers=n_workers,
        out_dir=out_dir,
        success=len(results) == len(cases),
        message=f"{counts['ok']} ok, {counts['missed']} missed, {counts['refused']} refused",
    )


# ----------------------------------------------------------------------------------------------
# The figure
# ----------------------------------------------------------------------------------------------


def _axis(v: Vary) -> tuple[NDArray[np.float64], list[str], bool]:
    """Positions, tick labels and whether the values are numbers."""
    vals = v.values
    numeric = all(isinstance(x, int | float) and not isinstance(x, bool) for x in vals)
    if numeric:
        return np.array(vals, dtype=float), [f"{x:g}" for x in vals], True
    return np.arange(len(vals), dtype=float), [str(x) for x in vals], False


def _plot_sweep(res: SweepResult, metrics: Sequence[str]) -> Figure:
    from matplotlib.figure import Figure

    if not metrics:
        raise AntiswingError("plot needs at least one metric")
    if len(res.varies) > 2:
        raise AntiswingError("a sweep plot shows one or two varied keys; this sweep has more")
    grids = [res.metric(m) for m in metrics]
    fig = Figure(figsize=(8.0, 2.8 * len(metrics) if len(res.varies) == 1 else 4.2 * len(metrics)))
    fig.set_layout_engine("constrained")
    xs, xl, xnum = _axis(res.varies[0])
    for k, (m, g) in enumerate(zip(metrics, grids, strict=True)):
        ax = fig.add_subplot(len(metrics), 1, k + 1)
        if len(res.varies) == 1:
            ax.plot(xs, g, "o-")
            if not xnum:
                ax.set_xticks(xs, xl)
            ax.set_xlabel(res.varies[0].key)
            ax.set_ylabel(m)
            ax.grid(True, alpha=0.3)
        else:
            _, yl, _ = _axis(res.varies[1])
            im = ax.imshow(np.ma.masked_invalid(g.T), origin="lower", aspect="auto", cmap="viridis")
            im.cmap.set_bad("0.85")
            ax.set_xticks(np.arange(len(xl)), xl)
            ax.set_yticks(np.arange(len(yl)), yl)
            ax.set_xlabel(res.varies[0].key)
            ax.set_ylabel(res.varies[1].key)
            fig.colorbar(im, ax=ax, label=m)
        ax.set_title(f"{m} (grey / gaps: refused or no value)", fontsize=9)
    return fig
