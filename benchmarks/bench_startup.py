"""Benchmark: cold start of the command line against importing numpy and scipy.integrate.

Each repeat starts fresh Python processes, in turn (interleaved, so that a change in the
machine's load hits every command alike), and takes their wall time:

* the reference ``python -c "import numpy, scipy.integrate"``, the least a numerical tool
  built on them pays;
* ``python -m antiswing plan examples/paper.toml --no-figures`` (goal: within 1.5x the
  reference);
* the same with its figures (goal: within 2.5x the reference);
* ``python -m antiswing simulate examples/north-sea.toml`` (the plan run in closed loop on the
  moving vessel, with its figures) and ``python -m antiswing motion examples/north-sea.toml``
  (the sea state and the vessel motion, with its plot), each the first command of a process
  (goal: within 2.5x the reference, issue 17 part 2.13);
* for the breakdown, ``python -c "import antiswing.planning.planner"`` (the import alone), and
  then, in as many fresh processes, the clock at each stage of a plan with figures (numpy,
  antiswing, the scenario, the plan, matplotlib, the figures), and whether the kernels built
  ahead of time were used (``make`` builds them; see ``antiswing.compiled``: without them numba's
  import and set-up cost about 0.5 s) and numba was imported.

The numba cache (``cache=True`` on every kernel) and Python's bytecode cache are warmed by one
untimed run first, as they are after the first use on a machine (``PYTHONDONTWRITEBYTECODE`` is
unset for the runs: with it, antiswing's modules would be compiled from source every time,
while numpy's and scipy's come compiled with their install). Prints medians over R repeats
and the ratios against the goals (the goals are judged on the wall times).

Run:  PYTHONPATH=src python benchmarks/bench_startup.py [--repeats R]

Timings are wall-clock medians and vary with the machine and its load (printed).
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
SCENARIO = REPO / "examples" / "paper.toml"
VESSEL_SCENARIO = REPO / "examples" / "north-sea.toml"
GOAL_NO_FIGURES = 1.5
GOAL_FIGURES = 2.5
#: The first ``simulate`` and ``motion`` of a process, against the reference.
GOAL_VESSEL = 2.5


#: Run in a fresh process: the clock at each stage of ``antiswing plan`` (JSON on stdout).
BREAKDOWN = """
import json, sys, time
t = [time.perf_counter()]
import numpy
t.append(time.perf_counter())
import antiswing.cli
antiswing.cli.build_parser()
from antiswing.outputs.export import render_outputs
from antiswing.planning.planner import plan
from antiswing.planning.scenario import load_scenario
t.append(time.perf_counter())
sc = load_scenario(sys.argv[1])
t.append(time.perf_counter())
p = plan(sc)
t.append(time.perf_counter())
render_outputs(p, figures=False)
t.append(time.perf_counter())
numba_before_figures = "numba" in sys.modules
base = plan(sc, "quintic")
t.append(time.perf_counter())
import gc
gc.disable()  # as in the command: render_outputs imports matplotlib with the collector held back
import matplotlib.figure, matplotlib.backends.backend_agg
gc.enable()
t.append(time.perf_counter())
render_outputs(p, baseline=base, figures=True)
t.append(time.perf_counter())
from antiswing.compiled import aot_status
import atexit
atexit.register(gc.freeze)  # as antiswing.cli.main does, before Python's last collections
print(json.dumps({"stages": [b - a for a, b in zip(t, t[1:])], "aot": aot_status(),
                  "numba": numba_before_figures}))
print(time.time(), flush=True)  # the parent takes the exit from here to the process's end
"""
STAGES = (
    "import numpy",
    "import antiswing (cli, planner, scenario, export)",
    "load the scenario",
    "plan (start-up: the kernels loaded; the plan)",
    "outputs without figures",
    "the baseline plan (the quintic beside it in Fig. 7)",
    "import matplotlib (figure, Agg)",
    "outputs with the three figures (built, drawn, PNG)",
    "exit (Python's shutdown, its heap frozen first)",
)


def wall_s(cmd: list[str], env: dict[str, str]) -> tuple[float, float]:
    """Wall time and CPU time (user + system), s, of one run of ``cmd``; it must succeed."""
    r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    subprocess.run(cmd, check=True, env=env, cwd=REPO, stdout=subprocess.DEVNULL)
    wall = time.perf_counter() - t0
    r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    return wall, (r1.ru_utime - r0.ru_utime) + (r1.ru_stime - r0.ru_stime)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=9)
    args = ap.parse_args()
    env = dict(os.environ)
    # as after `pip install` (which compiles the package's .pyc files) or any earlier run:
    # let Python cache the bytecode of antiswing's modules (numpy's and scipy's is installed)
    env.pop("PYTHONDONTWRITEBYTECODE", None)
    env["PYTHONPATH"] = str(REPO / "src") + os.pathsep + env.get("PYTHONPATH", "")
    py = sys.executable
    with tempfile.TemporaryDirectory() as tmp:
        plan = [py, "-m", "antiswing", "plan", str(SCENARIO), "--quiet"]
        cmds = {
            "import numpy, scipy.integrate": [py, "-c", "import numpy, scipy.integrate"],
            "import antiswing.planning.planner": [
                py, "-c", "import antiswing.planning.planner",
            ],
            "antiswing plan --no-figures": [*plan, "--no-figures", "--out", f"{tmp}/a"],
            "antiswing plan (figures)": [*plan, "--out", f"{tmp}/b"],
            "antiswing simulate north-sea": [
                py, "-m", "antiswing", "simulate", str(VESSEL_SCENARIO), "--quiet",
                "--out", f"{tmp}/c",
            ],
            "antiswing motion north-sea": [
                py, "-m", "antiswing", "motion", str(VESSEL_SCENARIO), "--quiet",
                "--out", f"{tmp}/d",
            ],
        }  # fmt: skip
        for cmd in cmds.values():  # warm the numba cache and the OS file cache
            wall_s(cmd, env)
        times: dict[str, list[float]] = {k: [] for k in cmds}
        cpu: dict[str, list[float]] = {k: [] for k in cmds}
        for _ in range(args.repeats):
            for name, cmd in cmds.items():
                w, c = wall_s(cmd, env)
                times[name].append(w)
                cpu[name].append(c)
    med = {k: statistics.median(v) for k, v in times.items()}
    med_cpu = {k: statistics.median(v) for k, v in cpu.items()}
    ref = med["import numpy, scipy.integrate"]
    ref_cpu = med_cpu["import numpy, scipy.integrate"]
    load = ", ".join(f"{x:.2f}" for x in os.getloadavg())
    print(
        f"cold start, median wall time over {args.repeats} interleaved repeats "
        f"(load average {load} on {os.cpu_count()} CPUs); beside it the median CPU time "
        "(user + system), which other work on a shared machine inflates less:"
    )
    for name, m in med.items():
        c = med_cpu[name]
        print(
            f"  {name:<36} {m:7.3f} s  ({m / ref:4.2f}x the numpy + scipy import); "
            f"CPU {c:6.3f} s ({c / ref_cpu:4.2f}x)"
        )
    stages: list[list[float]] = []
    for _ in range(args.repeats):
        run = subprocess.run(
            [py, "-c", BREAKDOWN, str(SCENARIO)], check=True, env=env, cwd=REPO,
            capture_output=True, text=True,
        )  # fmt: skip
        end = time.time()
        lines = run.stdout.splitlines()
        info = json.loads(lines[-2])
        stages.append([*info["stages"], end - float(lines[-1])])
    (used, why), numba_loaded = info["aot"], info["numba"]
    print(
        "  where a cold plan's time goes (median of as many fresh processes, their own clocks); "
        f"kernels {'built ahead of time' if used else 'compiled by numba: ' + why}, numba "
        f"{'imported' if numba_loaded else 'not imported'} before the figures:"
    )
    for name, col in zip(STAGES, zip(*stages, strict=True), strict=True):
        print(f"    {name:<52} {statistics.median(col):6.3f} s")
    ok_a = med["antiswing plan --no-figures"] / ref <= GOAL_NO_FIGURES
    ok_b = med["antiswing plan (figures)"] / ref <= GOAL_FIGURES
    ok_c = med["antiswing simulate north-sea"] / ref <= GOAL_VESSEL
    ok_d = med["antiswing motion north-sea"] / ref <= GOAL_VESSEL
    print(
        f"  goals: plan --no-figures <= {GOAL_NO_FIGURES:g}x: {'ok' if ok_a else 'MISSED'}; "
        f"plan with figures <= {GOAL_FIGURES:g}x: {'ok' if ok_b else 'MISSED'}; "
        f"simulate <= {GOAL_VESSEL:g}x: {'ok' if ok_c else 'MISSED'}; "
        f"motion <= {GOAL_VESSEL:g}x: {'ok' if ok_d else 'MISSED'}"
    )
    print(f"goals: {'all met' if ok_a and ok_b and ok_c and ok_d else 'NOT all met'}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
