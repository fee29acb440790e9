"""Benchmark: a 2000-case plan sweep of the paper's crane, Dask with 2 local workers against a
serial in-process loop of the same plans.

The cases: ``payload.cable_length`` 0.5..2 m (40 values) x ``move.duration`` 2.5..4 s (50
values) on ``examples/paper.toml``, with ``--method`` (default ``exact``, the planner's
default). Each case does what a sweep case does: load the scenario with its overrides, plan,
flatten the metrics (no figures, no trajectory files).

* Serial reference: ``antiswing.campaigns.sweep.run_batch`` over every case in this process,
  after a warm-up (numba loads its cache then); its rate is the in-process plan rate.
  Goal: at least 300 plans per second.
* Dask: ``antiswing.campaigns.sweep.sweep(..., workers=2)``: a ``LocalCluster`` of two worker
  processes, cases in batches; the wall time includes starting the cluster and warming each
  worker. Goal: at least 1.6x faster than the serial loop on 2 cores. The cluster start-up
  alone (a one-case sweep) is timed too and printed, so the speedup of the planning itself
can be read off.

Both produce the same rows (checked). Wall-clock medians over R repeats; they vary with the
machine and its load (on a machine shared with other jobs, the 2-worker speedup is bounded by
the cores actually free).

Run:  PYTHONPATH=src python benchmarks/bench_sweep.py [--method M] [--cases N] [--repeats R]

``--store N`` times the result directory instead (no planning): N made-up rows of 40 metrics
recorded in batches of 200 as a sweep records them (rows appended to results.csv, sweep.json
rewritten), the time per batch at the start and at the end (flat: the cost per case does not
grow with the cases done), the one rewrite in case order at the end, and what rewriting the
whole file after a batch (as the sweep did before) costs at the end.
"""

from __future__ import annotations

import argparse
import math
import os
import resource
import statistics
import time
from pathlib import Path

from antiswing.campaigns.sweep import (
    ScenarioSource,
    make_cases,
    parse_vary,
    run_batch,
    sweep,
)

GOAL_RATE = 300.0
GOAL_SPEEDUP = 1.6
WORKERS = 2
SCENARIO = Path(__file__).resolve().parents[1] / "examples" / "paper.toml"


def _cpu(who: int) -> float:
    r = resource.getrusage(who)
    return r.ru_utime + r.ru_stime


def store_cost(n: int, batch: int = 200) -> None:
    """Print what recording ``n`` rows costs per batch, at the start and at the end."""
    import tempfile

    from antiswing.campaigns.cases import CaseResult
    from antiswing.campaigns.store import ResultStore, results_csv
    from antiswing.outputs.export import atomic_write

    varies = [parse_vary(f"payload.cable_length=1:2:{n}")]
    cases = make_cases(varies)
    metrics = {f"m{i}": 1.2345 * i for i in range(40)}
    rows = [CaseResult(i, "ok", "fine", metrics) for i in range(n)]
    with tempfile.TemporaryDirectory() as d:
        store = ResultStore(Path(d), varies, cases, {"bench": n})
        times = []
        for k in range(0, n, batch):
            t0 = time.perf_counter()
            store.add(rows[k : k + batch], {"done": k + batch})
            times.append(time.perf_counter() - t0)
        size = (Path(d) / "results.csv").stat().st_size / 1e6
        t0 = time.perf_counter()
        store.finish({"done": n})
        t_finish = time.perf_counter() - t0
        t0 = time.perf_counter()
        done = {r.case_id: r for r in rows}
        atomic_write(Path(d) / "whole.csv", results_csv(varies, cases, done).encode())
        t_whole = time.perf_counter() - t0
    first, last = (statistics.median(x) * 1e3 for x in (times[:10], times[-10:]))
    print(
        f"{n} rows of 40 metrics in batches of {batch} ({size:.0f} MB): a batch recorded in "
        f"{first:.1f} ms at the start, {last:.1f} ms at the end; the rewrite in case order at "
        f"the end {t_finish:.2f} s; rewriting the whole file after the last batch instead: "
        f"{t_whole:.2f} s"
    )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--method", default="exact", help="planning method (default exact)")
    ap.add_argument("--cases", type=int, default=2000, help="about this many cases (40 x n)")
    ap.add_argument("--repeats", type=int, default=3, help="repeats for the medians")
    ap.add_argument("--store", type=int, metavar="N", help="time the result store with N rows")
    args = ap.parse_args()
    if args.store:
        store_cost(args.store)
        return
    n_len = 40
    n_dur = max(1, math.ceil(args.cases / n_len))
    varies = [
        parse_vary(f"payload.cable_length=0.5:2:{n_len}"),
        parse_vary(f"move.duration=2.5:4:{n_dur}"),
    ]
    source = ScenarioSource.read(SCENARIO, [f"planner.method={args.method}"])
    cases = make_cases(varies)
    n = len(cases)
    print(f"{n} plan cases of {SCENARIO.name}, method {args.method}; {os.cpu_count()} cores")
    print(f"load average before: {os.getloadavg()[0]:.1f}")

    run_batch(source, cases[:20])  # warm-up: imports, numba cache
    serial, dask_times, startup, ratios = [], [], [], []
    cpu_serial, cpu_workers, cpu_parent = [], [], []
    rows: list = []
    res = None
    for _ in range(args.repeats):  # serial and Dask alternate, so a drifting load hits both
        c0, t0 = _cpu(resource.RUSAGE_SELF), time.perf_counter()
        rows = run_batch(source, cases)
        serial.append(time.perf_counter() - t0)
        cpu_serial.append(_cpu(resource.RUSAGE_SELF) - c0)

        t0 = time.perf_counter()  # a one-case sweep: the cluster's start, warm-up and close
        sweep(source, ["payload.cable_length=1.0"], workers=WORKERS)
        startup.append(time.perf_counter() - t0)

        c0, k0, t0 = _cpu(resource.RUSAGE_SELF), _cpu(resource.RUSAGE_CHILDREN), time.perf_counter()
        res = sweep(source, varies, workers=WORKERS)
        dask_times.append(time.perf_counter() - t0)
        cpu_parent.append(_cpu(resource.RUSAGE_SELF) - c0)
        cpu_workers.append(_cpu(resource.RUSAGE_CHILDREN) - k0)  # the reaped worker processes
        ratios.append(serial[-1] / dask_times[-1])
    assert res is not None
    by_id = {r.case_id: r for r in rows}
    for cid, b in res.results.items():  # the same rows (but the wall-clock plan_time_s)
        a = by_id[cid]
        assert (a.status, a.message) == (b.status, b.message), cid
        assert {k: v for k, v in a.metrics.items() if k != "plan_time_s"} == {
            k: v for k, v in b.metrics.items() if k != "plan_time_s"
        }, cid
    t_serial, t_dask = statistics.median(serial), statistics.median(dask_times)
    t_start = statistics.median(startup)
    rate = n / t_serial
    speedup = statistics.median(ratios)
    statuses = {s: sum(r.status == s for r in rows) for s in ("ok", "missed", "refused")}
    cs, cw, cp = (statistics.median(x) / n * 1e3 for x in (cpu_serial, cpu_workers, cpu_parent))
    # a bound: 2 free cores running nothing but the workers (their CPU time, start-up included,
    # shared by 2), the client and scheduler for free
    projected = statistics.median(cpu_serial) / (statistics.median(cpu_workers) / WORKERS)
    # and with the client and scheduler process's CPU time on the same 2 cores
    everything = statistics.median(cpu_workers) + statistics.median(cpu_parent)
    projected_all = statistics.median(cpu_serial) / (everything / WORKERS)
    cpu_rate = n / statistics.median(cpu_serial)
    print(f"statuses: {statuses}")
    print(
        f"serial in-process loop: median {t_serial:.2f} s, {rate:.0f} plans/s "
        f"({n / statistics.median(cpu_serial):.0f} plans per CPU-second)"
    )
    print(
        f"dask LocalCluster, {WORKERS} workers: median {t_dask:.2f} s "
        f"(a one-case sweep, i.e. start-up + warm-up + close: {t_start:.2f} s)"
    )
    print(f"measured speedup (median of serial/dask pairs, wall clock): {speedup:.2f}x")
    print(
        f"CPU time per plan: in-process {cs:.2f} ms; in the workers {cw:.2f} ms, plus "
        f"{cp:.2f} ms in the client and scheduler process"
    )
    print(
        f"bound on the speedup with {WORKERS} free cores (serial CPU / workers' CPU per core): "
        f"{projected:.2f}x; with the client and scheduler's CPU too: {projected_all:.2f}x "
        "(projections from CPU times, not measurements)"
    )
    print(f"load average after: {os.getloadavg()[0]:.1f}")
    ok_rate = rate >= GOAL_RATE
    ok_speed = speedup >= GOAL_SPEEDUP
    print(
        f"goal in-process rate >= {GOAL_RATE:.0f} plans/s: {'MET' if ok_rate else 'NOT MET'} "
        f"({rate:.0f}; on a free core, by CPU time: {cpu_rate:.0f}, "
        f"{'MET' if cpu_rate >= GOAL_RATE else 'NOT MET'})"
    )
    print(
        f"goal speedup >= {GOAL_SPEEDUP}x on {WORKERS} cores: {'MET' if ok_speed else 'NOT MET'} "
        f"(measured {speedup:.2f}x; the CPU-time bound {projected_all:.2f}x leaves out start-up "
        "and the last batch's wait)"
    )


if __name__ == "__main__":
    main()
