"""Parameter sweeps: the Cartesian product of scenario overrides, planned or simulated on Dask.

A sweep takes a scenario file and one or more ``KEY=VALUES`` (a TOML list ``a,b,c`` or a range
``start:stop:n``). Every case is the scenario loaded exactly as ``antiswing plan`` loads it and
planned (``run="plan"``) or simulated in closed loop (``run="simulate"``), as
:mod:`antiswing.campaigns.cases` describes; a refused or missed case is a row, never a crash.

The engine is ``dask.distributed`` (:mod:`antiswing.campaigns.engine`): a ``LocalCluster`` of
worker processes, or an existing cluster by its address. Cases travel in batches, so the
per-case overhead of the scheduler stays small; each worker is warmed (numba, imports) once.

Results go to ``DIR/results.csv`` (each batch's rows appended, each with a checksum) and
``DIR/sweep.json`` (rewritten atomically), in a folder of their own locked while written
(:mod:`antiswing.campaigns.store`); a second run with the same arguments reads them and skips
the cases already done.
"""

from __future__ import annotations

import contextlib
import importlib
import math
import time
import tomllib
from collections.abc import Callable, Collection, Iterable, Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any, get_args

import numpy as np
from numpy.typing import NDArray

from antiswing.campaigns.cases import (
    STATUSES,
    Case,
    CaseResult,
    CaseStatus,
    ScenarioSource,
    SimulateFn,
    SimulationLike,
    SweepRun,
    Vary,
    batches,
    check_takeable,
    flatten_metrics,
    load_closed_loop,
    make_cases,
    one_line,
    parse_vary,
    run_batch,
    run_case,
    warm_worker,
)
from antiswing.campaigns.engine import POLL_S, Engine, call_bounded, start_engine
from antiswing.campaigns.store import (
    ResultStore,
    StoredRows,
    count_statuses,
    metric_columns,
    results_csv,
    sweep_dir,
)
from antiswing.errors import AntiswingError
from antiswing.planning.scenario import apply_override
from antiswing.progress import check_interrupt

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

ProgressFn = Callable[[int, int, int, int], None]
#: Tasks per worker a sweep is cut into by default (the last ones balance the load), and the
#: most cases of one task.
TASKS_PER_WORKER = 16
MAX_BATCH = 200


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
    untrusted : int
        Rows of an earlier run's results.csv that were cut short or edited (their checksum
        does not match): their cases ran again.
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
    untrusted: int = 0

    @property
    def shape(self) -> tuple[int, ...]:
        """Number of values of each varied key."""
        return tuple(len(v.items) for v in self.varies)

    @property
    def metric_names(self) -> list[str]:
        """Every metric any case returned, in first-seen order."""
        return metric_columns(self.results.values())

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
        return results_csv(self.varies, self.cases, self.results)

    def summary(self) -> str:
        """One line: counts, skipped, wall time, engine."""
        c = self.counts
        again = f"; {self.untrusted} damaged rows run again" if self.untrusted else ""
        return (
            f"{len(self.results)} of {len(self.cases)} cases: {c['ok']} ok, {c['missed']} missed, "
            f"{c['refused']} refused; {self.skipped} skipped (already done{again}); "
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


def _spec(source: ScenarioSource, varies: Sequence[Vary], run: SweepRun) -> dict[str, Any]:
    return {
        "scenario": source.path,
        "scenario_sha256": source.sha256,
        "set": list(source.overrides),
        "vary": [{"key": v.key, "values": list(v.items)} for v in varies],
        "run": run,
    }


def _check_keys(source: ScenarioSource, varies: Sequence[Vary]) -> None:
    raw = tomllib.loads(source.text)
    for v in varies:
        apply_override(raw, v.assignment(0))  # an unknown key: ScenarioError


def _check_metrics(required: Collection[str], results: Iterable[CaseResult], what: str) -> bool:
    """True once a case with metrics is seen and every required name is among them."""
    for r in results:
        if r.metrics:
            names = ", ".join(k for k, v in r.metrics.items() if not isinstance(v, str))
            missing = [m for m in required if m not in r.metrics]
            if missing:
                raise AntiswingError(f"{what} names unknown metric {missing[0]!r}; known: {names}")
            words = [m for m in required if isinstance(r.metrics[m], str)]
            if words:
                raise AntiswingError(
                    f"{what} {words[0]!r} is not a number (it is {r.metrics[words[0]]!r}); "
                    f"the numeric metrics: {names}"
                )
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
        Folder for ``results.csv`` and ``sweep.json`` (recorded after each batch), holding
        nothing else, locked while the sweep runs; with an earlier run of the same sweep in
        it, its done cases are skipped (and its damaged rows run again).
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
        required metric no case has or that is not a number, a value no case could take, a
        folder holding other files, another sweep or its lock); nothing is written then. The
        engine failing under the sweep (the scheduler lost); the results recorded are kept.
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
    # (a scenario load per value: it may read a file that blocks, as a FIFO does)
    call_bounded(lambda: check_takeable(source, vs), None, "checking the values")
    cases = make_cases(vs)
    out_dir = None if out is None else Path(out)
    with contextlib.ExitStack() as held:
        store = None
        stored = StoredRows({})
        if out_dir is not None:
            held.enter_context(sweep_dir(out_dir))
            store = ResultStore(out_dir, vs, cases, _spec(source, vs, run))
            stored = store.resume()
        return _run(
            source, vs, cases, stored, store, run, workers, scheduler, batch_size,
            require_metrics, require_what, progress, simulate, t0,
        )  # fmt: skip


def _run(
    source: ScenarioSource,
    vs: tuple[Vary, ...],
    cases: list[Case],
    stored: StoredRows,
    store: ResultStore | None,
    run: SweepRun,
    workers: int | None,
    scheduler: str | None,
    batch_size: int | None,
    require_metrics: Collection[str],
    require_what: str,
    progress: ProgressFn | None,
    simulate: SimulateFn | None,
    t0: float,
) -> SweepResult:
    """:func:`sweep` once its input is checked and its directory held."""
    done = stored.results
    skipped = len(done)
    todo = [c for c in cases if c.case_id not in done]
    checked = not require_metrics or _check_metrics(require_metrics, done.values(), require_what)
    engine = start_engine(workers, scheduler) if todo else None
    results = dict(done)
    n_workers = engine.workers if engine else (workers or 0)
    name = engine.name if engine else "none (every case already done)"
    fresh: dict[str, int] = dict.fromkeys(STATUSES, 0)  # this run's cases by status
    unwritten: list[CaseResult] = []  # results not yet in results.csv

    def meta(complete: bool) -> dict[str, Any]:
        return {
            "cases": len(cases),
            "done": len(results),
            "complete": complete,
            "counts": count_statuses(results) if complete else _add(stored_counts, fresh),
            "skipped": skipped,
            "untrusted_rows_rerun": stored.untrusted,
            "wall_time_s": time.perf_counter() - t0,
            "engine": name,
            "workers": n_workers,
        }

    stored_counts = count_statuses(done)
    try:
        if engine is not None:
            for batch in _batches_done(engine, source, todo, run, simulate, batch_size):
                results.update((r.case_id, r) for r in batch)
                for r in batch:
                    fresh[r.status] += 1
                unwritten += batch
                if not checked:
                    checked = _check_metrics(require_metrics, batch, require_what)
                if store is not None and checked:
                    store.add(unwritten, meta(complete=False))
                    unwritten = []
                if progress is not None:
                    progress(sum(fresh.values()), len(todo), fresh["missed"], fresh["refused"])
            if not checked and require_metrics and results:
                checked = True  # every case refused: no metric to check against
            if store is not None and checked:
                store.results.update((r.case_id, r) for r in unwritten)
                store.finish(meta(complete=True))
        elif store is not None and not store.was_complete:  # cut off as it finished
            store.finish(meta(complete=True))
    finally:
        if engine is not None:
            engine.close()
    counts = count_statuses(results)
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
        out_dir=None if store is None else store.out_dir,
        success=len(results) == len(cases),
        message=f"{counts['ok']} ok, {counts['missed']} missed, {counts['refused']} refused",
        untrusted=stored.untrusted,
    )


def _add(a: dict[str, int], b: dict[str, int]) -> dict[str, int]:
    return {k: a[k] + b[k] for k in a}


def _batches_done(
    engine: Engine,
    source: ScenarioSource,
    todo: Sequence[Case],
    run: SweepRun,
    simulate: SimulateFn | None,
    batch_size: int | None,
) -> Iterator[list[CaseResult]]:
    """Each batch's results as it finishes, the wait never past a signal (it looks every
    :data:`~antiswing.campaigns.engine.POLL_S`).

    Raises
    ------
    AntiswingError
        The workers cannot run antiswing, or the engine failed under the sweep (the scheduler
        lost, a worker killed): the results already recorded are kept, to resume.
    """
    dist: Any = importlib.import_module("dask.distributed")
    try:
        call_bounded(lambda: engine.client.run(warm_worker), None, "warming the Dask workers")
    except Exception as e:  # a remote worker without (this) antiswing
        raise AntiswingError(
            f"the Dask workers cannot run antiswing's planner ({type(e).__name__}: "
            f"{one_line(str(e))}); install the same antiswing on every worker"
        ) from None
    per_task = math.ceil(len(todo) / (TASKS_PER_WORKER * engine.workers))
    tasks = batches(todo, batch_size or max(1, min(MAX_BATCH, per_task)))
    pending = {  # the source is a few kB: sent with each batch
        engine.client.submit(run_batch, source, b, run, simulate, pure=False) for b in tasks
    }
    while pending:
        check_interrupt()
        try:
            with engine.client.as_current():
                finished, pending = dist.wait(
                    pending, timeout=POLL_S, return_when="FIRST_COMPLETED"
                )
        except TimeoutError:
            continue
        except Exception as e:  # the scheduler lost, the client closed
            raise _engine_failed(engine, e) from None
        for fut in finished:
            try:
                batch = fut.result()
            except Exception as e:  # FutureCancelledError (the scheduler lost), KilledWorker
                raise _engine_failed(engine, e) from None
            yield batch


def _short(text: str, n: int = 160) -> str:
    return text if len(text) <= n else text[: n - 3].rsplit(" ", 1)[0] + "..."


def _engine_failed(engine: Engine, e: BaseException) -> AntiswingError:
    return AntiswingError(
        f"the sweep's engine ({engine.name}) failed under it ({type(e).__name__}: "
        f"{_short(one_line(str(e)))}); the cases done are kept: run the same command to resume"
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
    from matplotlib import colormaps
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
            cmap = colormaps["viridis"].with_extremes(bad="0.85")  # grey: no value
            im = ax.imshow(np.ma.masked_invalid(g.T), origin="lower", aspect="auto", cmap=cmap)
            ax.set_xticks(np.arange(len(xl)), xl)
            ax.set_yticks(np.arange(len(yl)), yl)
            ax.set_xlabel(res.varies[0].key)
            ax.set_ylabel(res.varies[1].key)
            fig.colorbar(im, ax=ax, label=m)
        ax.set_title(f"{m} (grey / gaps: refused or no value)", fontsize=9)
    return fig
