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
"""

from __future__ import annotations

import argparse
import math
import os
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


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--method", default="exact", help="planning method (default exact)")
    ap.add_argument("--cases", type=int, default=2000, help="number of cases (default 2000)")
    ap.add_argument("--repeats", type=int, default=3, help="repeats for the medians")
    args = ap.parse_args()
    n_len = 40
    n_dur = max(1, math.ceil(args.cases / n_len))
    varies = [
        parse_vary(f"payload.cable_length=0.5:2:{n_len}"),
        parse_vary(f"move.duration=2.5:4:{n_dur}"),
    ]
    source = ScenarioSource.read(SCENARIO, [f"planner.method={args.method}"])
    cases = make_cases(varies)[: args.cases]
    n = len(cases)
    print(f"{n} plan cases of {SCENARIO.name}, method {args.method}; {os.cpu_count()} cores")

    run_batch(source, cases[:20])  # warm-up: imports, numba cache
    serial, rows = [], []
    for _ in range(args.repeats):
        t0 = time.perf_counter()
        rows = run_batch(source, cases)
        serial.append(time.perf_counter() - t0)
    t_serial = statistics.median(serial)
    rate = n / t_serial

    startup = []  # a one-case sweep: the cluster's start, warm-up and close
    for _ in range(args.repeats):
        t0 = time.perf_counter()
        sweep(source, ["payload.cable_length=1.0"], workers=WORKERS)
        startup.append(time.perf_counter() - t0)
    t_start = statistics.median(startup)

    dask_times = []
    res = None
    ids = {c.case_id for c in cases}
    for _ in range(args.repeats):
        t0 = time.perf_counter()
        res = sweep(source, varies, workers=WORKERS)
        dask_times.append(time.perf_counter() - t0)
    t_dask = statistics.median(dask_times)
    assert res is not None
    by_id = {r.case_id: r for r in rows}
    for cid in ids:  # the same rows (but the wall-clock plan_time_s)
        a, b = by_id[cid], res.results[cid]
        assert (a.status, a.message) == (b.status, b.message), cid
        assert {k: v for k, v in a.metrics.items() if k != "plan_time_s"} == {
            k: v for k, v in b.metrics.items() if k != "plan_time_s"
        }, cid
    n_dask = len(res.cases)
    t_dask_same = t_dask * n / n_dask  # if the grid holds more cases than asked
    speedup = t_serial / t_dask_same
    speedup_run = t_serial / max(t_dask_same - t_start, 1e-9)
    statuses = {s: sum(r.status == s for r in rows) for s in ("ok", "missed", "refused")}
    # plan() wall time per case, as each case measured it (metrics.plan_time_s): inside the
    # workers against in-process; equal values mean the workers run plans as fast as one
    # process does, and the speedup is bounded by the free cores only.
    pt_serial = statistics.median(r.metrics["plan_time_s"] for r in rows if r.metrics)
    pt_dask = statistics.median(r.metrics["plan_time_s"] for r in res.results.values() if r.metrics)
    print(f"statuses: {statuses}")
    print(f"serial in-process loop: median {t_serial:.2f} s, {rate:.0f} plans/s")
    print(
        f"dask LocalCluster, {WORKERS} workers: median {t_dask_same:.2f} s "
        f"(cluster start + warm-up {t_start:.2f} s of it)"
    )
    print(
        f"median plan() time per case: in-process {pt_serial * 1e3:.2f} ms, "
        f"in the workers {pt_dask * 1e3:.2f} ms"
    )
    print(f"speedup (wall, including start-up): {speedup:.2f}x")
    print(f"speedup of the planning alone (start-up subtracted): {speedup_run:.2f}x")
    ok_rate = rate >= GOAL_RATE
    ok_speed = speedup >= GOAL_SPEEDUP
    print(
        f"goal in-process rate >= {GOAL_RATE:.0f} plans/s: {'MET' if ok_rate else 'NOT MET'} "
        f"({rate:.0f})"
    )
    print(
        f"goal speedup >= {GOAL_SPEEDUP}x on {WORKERS} cores: {'MET' if ok_speed else 'NOT MET'} "
        f"({speedup:.2f}x)"
    )


if __name__ == "__main__":
    main()
