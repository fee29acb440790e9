"""``antiswing sweep``: every case as a single ``plan`` run, resumable, on a local cluster and
through a real ``dask scheduler`` with two ``dask worker`` processes; bad input refused whole."""

from __future__ import annotations

import contextlib
import csv
import json
import os
import socket
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest

from antiswing.campaigns.sweep import (
    Case,
    CaseResult,
    ScenarioSource,
    flatten_metrics,
    make_cases,
    parse_vary,
    run_case,
    sweep,
)
from antiswing.cli import main
from antiswing.errors import AntiswingError

REPO = Path(__file__).resolve().parents[2]
PAPER = str(REPO / "examples" / "paper.toml")
SRC = str(REPO / "src")
#: 3 cable lengths x 2 durations x 2 methods; T_f = 1.5 s is too short for `exact` (refused).
VARY = [
    "--vary",
    "payload.cable_length=0.5,1.0,2.0",
    "--vary",
    "move.duration=1.5:3:2",
    "--vary",
    "planner.method=exact,zv",
]
#: Metrics that differ between two runs of the same plan, and the row checksum over them.
WALL_CLOCK = {"plan_time_s", "startup_s", "row_sha256"}  # wall-clock times, every run its own


def _rows(path: Path) -> list[dict[str, str]]:
    with path.open(newline="") as f:
        return list(csv.DictReader(f))


def _lookup(doc: Any, dotted: str) -> Any:
    """``joints.max_abs_qd_deg_s.2`` in a metrics.json document (list entries from 1)."""
    for part in dotted.split("."):
        doc = doc[int(part) - 1] if isinstance(doc, list) else doc[part]
    return doc


def _same(a: str, b: Any) -> bool:
    if isinstance(b, bool):
        return a == ("true" if b else "false")
    if isinstance(b, str):
        return a == b
    return float(a) == pytest.approx(float(b), rel=1e-12, abs=1e-15)


@pytest.fixture(scope="module")
def local_sweep(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("sweep") / "local"
    assert main(["sweep", PAPER, *VARY, "--workers", "2", "--out", str(out), "--quiet"]) == 0
    return out


def test_sweep_matches_twelve_single_plans(local_sweep: Path, tmp_path: Path, capsys: Any) -> None:
    rows = _rows(local_sweep / "results.csv")
    assert len(rows) == 12
    assert [int(r["case_id"]) for r in rows] == list(range(12))
    summary = json.loads((local_sweep / "sweep.json").read_text())
    assert summary["cases"] == 12
    assert summary["complete"]
    assert summary["engine"] == "dask.distributed LocalCluster"
    assert summary["workers"] == 2
    statuses = [r["status"] for r in rows]
    assert summary["counts"] == {s: statuses.count(s) for s in ("ok", "missed", "refused")}
    assert list(rows[0])[-1] == "row_sha256"  # each row's checksum, last
    metric_cols = [c for c in rows[0] if c not in {"case_id", "status", "message", "row_sha256"}]
    metric_cols = [c for c in metric_cols if c.split(".")[0] not in {"payload", "move", "planner"}]
    assert "residual_swing_deg" in metric_cols
    assert "joints.max_abs_qd_deg_s.3" in metric_cols
    capsys.readouterr()
    for row in rows:
        sets = [
            f"payload.cable_length={row['payload.cable_length']}",
            f"move.duration={row['move.duration']}",
            f"planner.method={row['planner.method']}",
        ]
        d = tmp_path / f"plan{row['case_id']}"
        args = ["plan", PAPER, "--no-figures", "--quiet", "--out", str(d)]
        code = main([*args, *[x for s in sets for x in ("--set", s)]])
        err = capsys.readouterr().err
        if row["status"] == "refused":  # the single command refuses it too, with that message
            assert code == 2
            assert err.strip() == f"antiswing: error: {row['message']}"
            assert all(row[c] == "" for c in metric_cols)
            continue
        assert code == 0
        doc = json.loads((d / "metrics.json").read_text())
        assert row["status"] == ("ok" if doc["success"] else "missed")
        assert row["message"] == doc["message"]
        for c in metric_cols:
            if c in WALL_CLOCK:
                continue
            if row[c] == "":  # a metric this method does not have (learning of `paper`)
                with pytest.raises((KeyError, TypeError, IndexError)):
                    _lookup(doc, c)
                continue
            assert _same(row[c], _lookup(doc, c)), (row["case_id"], c)
        for k, v in flatten_metrics(doc).items():  # and no metric left out
            assert k in metric_cols, k
            assert v is not None
    assert "refused" in statuses
    assert "ok" in statuses
    assert "missed" in statuses


def test_second_run_skips_every_case(local_sweep: Path, capsys: Any) -> None:
    """A finished sweep run again computes nothing and rewrites nothing (an interrupt then
    cannot leave it changed): results.csv and sweep.json stay byte for byte."""
    before = (local_sweep / "results.csv").read_bytes()
    meta = (local_sweep / "sweep.json").read_bytes()
    capsys.readouterr()
    assert main(["sweep", PAPER, *VARY, "--workers", "2", "--out", str(local_sweep)]) == 0
    out = capsys.readouterr().out
    assert f"skipped 12 cases already done in {local_sweep}/" in out
    assert out.strip().splitlines()[-1].startswith(f"wrote {local_sweep}/: results.csv, sweep.json")
    assert (local_sweep / "results.csv").read_bytes() == before
    assert (local_sweep / "sweep.json").read_bytes() == meta


def test_interrupted_sweep_resumes(tmp_path: Path) -> None:
    """A results.csv holding only some rows (as after an interrupt): only the rest is run."""
    out = tmp_path / "s"
    vary = ["payload.cable_length=0.5:1.5:3", "planner.method=exact,quintic"]
    full = sweep(PAPER, vary, workers=1, out=out)
    assert full.skipped == 0
    assert len(full.results) == 6
    lines = (out / "results.csv").read_text().splitlines(keepends=True)
    (out / "results.csv").write_text("".join(lines[:3]))  # header and cases 0, 1
    again = sweep(PAPER, vary, workers=1, out=out)
    assert again.skipped == 2
    assert len(again.results) == 6
    a = {r["case_id"]: r for r in _rows(out / "results.csv")}
    assert sorted(a) == [str(i) for i in range(6)]
    for cid, r in full.results.items():
        assert a[str(cid)]["status"] == r.status
        assert float(a[str(cid)]["residual_swing_deg"]) == r.metrics["residual_swing_deg"]


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port: int = s.getsockname()[1]
        return port


@contextlib.contextmanager
def _dask_cluster(n_workers: int) -> Iterator[str]:
    """A real `dask scheduler` and `n_workers` `dask worker` processes on the loopback."""
    port = _free_port()
    addr = f"tcp://127.0.0.1:{port}"
    env = {**os.environ, "PYTHONPATH": SRC + os.pathsep + os.environ.get("PYTHONPATH", "")}
    dask = [sys.executable, "-m", "dask"]
    quiet = {"stdout": subprocess.DEVNULL, "stderr": subprocess.DEVNULL, "env": env}
    procs = [
        subprocess.Popen(
            [*dask, "scheduler", "--host", "127.0.0.1", "--port", str(port), "--no-dashboard"],
            **quiet,  # type: ignore[call-overload]
        )
    ]
    try:
        deadline = time.monotonic() + 60
        while True:  # the scheduler listens
            with contextlib.suppress(OSError), socket.create_connection(("127.0.0.1", port), 1):
                break
            assert procs[0].poll() is None, "dask scheduler exited"
            assert time.monotonic() < deadline, "dask scheduler did not start in 60 s"
            time.sleep(0.2)
        for _ in range(n_workers):
            worker = [*dask, "worker", addr, "--nthreads", "1", "--no-dashboard"]
            worker += ["--host", "127.0.0.1", "--no-nanny"]
            procs.append(subprocess.Popen(worker, **quiet))  # type: ignore[call-overload]
        from distributed import Client

        with Client(addr, timeout="30s") as c:
            c.wait_for_workers(n_workers, timeout=60)
        yield addr
    finally:
        for p in reversed(procs):
            p.terminate()
        for p in reversed(procs):
            try:
                p.wait(timeout=20)
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait(timeout=10)


def test_sweep_through_a_real_scheduler_and_two_workers(local_sweep: Path, tmp_path: Path) -> None:
    out = tmp_path / "remote"
    with _dask_cluster(2) as addr:
        code = main(["sweep", PAPER, *VARY, "--scheduler", addr, "--out", str(out), "--quiet"])
        assert code == 0
    summary = json.loads((out / "sweep.json").read_text())
    assert summary["engine"] == f"dask.distributed {addr}"
    assert summary["workers"] == 2
    remote, local = _rows(out / "results.csv"), _rows(local_sweep / "results.csv")
    assert len(remote) == len(local) == 12
    assert list(remote[0]) == list(local[0])
    for r, loc in zip(remote, local, strict=True):
        assert {k: v for k, v in r.items() if k not in WALL_CLOCK} == {
            k: v for k, v in loc.items() if k not in WALL_CLOCK
        }


# ----------------------------------------------------------------------------------------------
# The pieces
# ----------------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("text", "items"),
    [
        ("payload.cable_length=1,2.5,3", ("1", "2.5", "3")),
        ("payload.cable_length=[1, 2]", ("1", "2")),
        ("payload.cable_length=0.5:2:4", ("0.5", "1.0", "1.5", "2.0")),
        ("planner.learning.iterations=5:15:3", ("5", "10", "15")),
        ("planner.method=exact,paper", ("exact", "paper")),
        ('planner.method="exact"', ('"exact"',)),
        ("start.q_deg=[-50, 60, -60],[-40, 60, -60]", ("[-50, 60, -60]", "[-40, 60, -60]")),
        ("move.duration=3:3:1", ("3",)),
        ("vessel.raos=supply,/data/raos.csv,./r.csv", ("supply", "/data/raos.csv", "./r.csv")),
    ],
)
def test_parse_vary(text: str, items: tuple[str, ...]) -> None:
    v = parse_vary(text)
    assert v.items == items
    assert v.key == text.partition("=")[0]


def test_cases_are_the_cartesian_product() -> None:
    a, b = parse_vary("x.a=1,2,3"), parse_vary("x.b=p,q")
    cases = make_cases([a, b])
    assert [c.assignments for c in cases] == [
        (f"x.a={i}", f"x.b={j}") for i in ("1", "2", "3") for j in ("p", "q")
    ]
    assert [c.case_id for c in cases] == list(range(6))
    with pytest.raises(AntiswingError, match="twice"):
        make_cases([a, a])


def test_batches_keep_the_cases_that_differ_only_in_duration_together() -> None:
    from antiswing.campaigns.cases import batches as _batches

    cases = make_cases(
        [parse_vary("move.duration=2:3:5"), parse_vary("payload.cable_length=0.5,1,2")]
    )
    batches = _batches(cases, 7)  # groups of 5 (one cable length each): one group per batch
    assert [len(b) for b in batches] == [5, 5, 5]
    for b in batches:
        assert len({c.assignments[1] for c in b}) == 1
    assert sorted(c.case_id for b in batches for c in b) == list(range(15))
    assert [len(b) for b in _batches(cases, 10)] == [10, 5]
    assert [len(b) for b in _batches(cases, 3)] == [3, 2] * 3  # a group split where too big
    alone = make_cases([parse_vary("payload.cable_length=1:2:5")])  # no duration: in order
    assert [[c.case_id for c in b] for b in _batches(alone, 2)] == [[0, 1], [2, 3], [4]]


def test_a_batch_searches_once_per_group_with_the_rows_of_single_cases(
    searches: list[Any],
) -> None:
    from antiswing.campaigns.sweep import run_batch

    src = ScenarioSource.read(PAPER, ["planner.method=exact"])
    cases = make_cases(
        [parse_vary("payload.cable_length=1.8,2.0"), parse_vary("move.duration=2.4:2.7:3")]
    )
    alone = [run_case(src, c) for c in cases]  # no memory between them
    assert [r.status for r in alone] == ["refused"] * 6
    assert len({r.message for r in alone}) == 6  # each names its own duration and violation
    searches.clear()
    assert run_batch(src, cases) == alone
    assert [sc.cable_length for sc in searches] == [1.8, 2.0]


def test_a_bad_value_is_a_refused_row_not_a_crash() -> None:
    src = ScenarioSource.read(PAPER)
    r = run_case(src, Case(0, ("payload.cable_length=-1",)))
    assert r == CaseResult(0, "refused", r.message)
    assert "payload.cable_length must be" in r.message


# ----------------------------------------------------------------------------------------------
# Bad input: one line, exit 2, nothing written
# ----------------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("args", "needle"),
    [
        (["--vary", "payload.nope=1,2"], "unknown key 'payload.nope'"),
        (["--vary", "payload.cable_length=1:2:"], "the range is empty"),
        (["--vary", "payload.cable_length="], "has no values"),
        (["--vary", "payload.cable_length=[]"], "empty list"),
        (["--vary", "payload.cable_length=1:2:0"], "n must be >= 1"),
        (["--vary", "payload.cable_length=1:2:-3"], "n must be >= 1"),
        (["--vary", "payload.cable_length=1,,2"], "a value is empty"),
        (["--vary", "payload.cable_length=a:2:3"], "start must be a number"),
        (["--vary", "payload.cable_length=1,2", "--set", "payload.nope=1"], "unknown key"),
        (["--vary", "payload.cable_length=1,2", "--scheduler", "nowhere"], "tcp://HOST:PORT"),
        (["--vary", "payload.cable_length=1,2", "--workers", "0"], "--workers must be"),
        (
            ["--vary", "payload.cable_length=1,2", "--workers", "1", "--metric", "nope"],
            "unknown metric 'nope'",
        ),
        (  # a string metric: nothing to plot
            ["--vary", "payload.cable_length=1,2", "--workers", "1", "--metric", "method"],
            "--metric 'method' is not a number (it is 'paper')",
        ),
        # input no case could take: refused before any case runs
        (
            ["--vary", "move.duration=2,3", "--set", "payload.cable_length=-1"],
            "every case would be refused (no --vary changes it): payload.cable_length must be",
        ),
        (
            ["--vary", "payload.cable_length=-1,2", "--vary", "move.duration=2,3"],
            "payload.cable_length=-1 can be taken by no case: payload.cable_length must be",
        ),
        (["--vary", "payload.cable_length=0.5:3:2:4"], "'0.5:3:2:4' does not parse"),
        (["--vary", "payload.cable_length=0.5:3"], "'0.5:3' does not parse"),
        (["--vary", "payload.cable_length=0.5;1.0"], "'0.5;1.0' does not parse"),
        (["--vary", "payload.cable_length=1,2,1.0"], "the value 1 is given twice"),
        (["--vary", "move.duration=3:3:2"], "the value 3 is given twice"),
    ],
)
def test_bad_input_one_line_exit_2_nothing_written(
    args: list[str], needle: str, tmp_path: Path, capsys: Any
) -> None:
    out = tmp_path / "out"
    code = main(["sweep", PAPER, *args, "--out", str(out)])
    err = capsys.readouterr().err
    assert code == 2
    assert err.count("\n") == 1, err
    assert err.startswith("antiswing: error: "), err
    assert needle in err
    assert not out.exists()


def test_unreachable_scheduler(
    tmp_path: Path, capsys: Any, monkeypatch: pytest.MonkeyPatch
) -> None:
    from antiswing.campaigns import engine

    monkeypatch.setattr(engine, "CONNECT_TIMEOUT_S", 1.0)  # the test's time: 1 s, not 5
    out = tmp_path / "out"
    addr = f"tcp://127.0.0.1:{_free_port()}"  # nobody listens there
    t0 = time.monotonic()
    args = ["--vary", "payload.cable_length=1,2", "--scheduler", addr, "--out", str(out)]
    code = main(["sweep", PAPER, *args])
    err = capsys.readouterr().err
    assert code == 2
    assert err.count("\n") == 1
    assert f"cannot reach the Dask scheduler at {addr} within 1 s" in err
    assert time.monotonic() - t0 < 3
    assert not out.exists()


@contextlib.contextmanager
def _silent_server() -> Iterator[str]:
    """A TCP server on the loopback that takes connections and never answers."""
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        s.listen(16)  # the kernel completes the connections; nobody reads or writes
        yield f"tcp://127.0.0.1:{s.getsockname()[1]}"


def test_a_silent_scheduler_times_out_at_the_time_out(
    tmp_path: Path, capsys: Any, monkeypatch: pytest.MonkeyPatch
) -> None:
    """A server that accepts and never answers (Dask's own time-out waited for minutes):
    refused after the connect time-out, not long after."""
    from antiswing.campaigns import engine

    monkeypatch.setattr(engine, "CONNECT_TIMEOUT_S", 1.0)
    out = tmp_path / "out"
    with _silent_server() as addr:
        t0 = time.monotonic()
        code = main(["sweep", PAPER, "--vary", "payload.cable_length=1,2", "--scheduler", addr,
                     "--out", str(out)])  # fmt: skip
        took = time.monotonic() - t0
    err = capsys.readouterr().err
    assert code == 2
    assert err == (
        f"antiswing: error: cannot reach the Dask scheduler at {addr} within 1 s (TimeoutError); "
        "start one with `dask scheduler` (docs/campaigns.md)\n"
    )
    assert 1.0 <= took < 3.0
    assert not out.exists()


@contextlib.contextmanager
def _garbage_server() -> Iterator[str]:
    """A loopback server that answers every connection with 64 kB of (seeded) random bytes."""
    import random
    import threading

    junk = random.Random(17).randbytes(1 << 16)
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        s.listen(8)
        s.settimeout(0.2)
        stop = threading.Event()

        def serve() -> None:
            while not stop.is_set():
                try:
                    c, _ = s.accept()
                except OSError:
                    continue
                with c, contextlib.suppress(OSError):
                    c.sendall(junk)

        th = threading.Thread(target=serve, daemon=True)
        th.start()
        try:
            yield f"tcp://127.0.0.1:{s.getsockname()[1]}"
        finally:
            stop.set()
            th.join(5)


def test_a_scheduler_address_that_answers_garbage_is_one_true_line(
    tmp_path: Path, capsys: Any
) -> None:
    """Issue 17 part 3.16: a server that answers, but not in Dask's protocol, gave "Maximum
    allowed dimension exceeded" or a MemoryError traceback."""
    out = tmp_path / "out"
    with _garbage_server() as addr:
        code = main(["sweep", PAPER, "--vary", "payload.cable_length=1,2", "--scheduler", addr,
                     "--out", str(out)])  # fmt: skip
    err = capsys.readouterr().err
    assert code == 2, err
    assert err.startswith(f"antiswing: error: {addr} answered, but not as a Dask scheduler (")
    assert err.count("\n") == 1
    assert not out.exists()


def test_a_signal_ends_a_sweep_waiting_for_a_silent_scheduler(tmp_path: Path) -> None:
    out = tmp_path / "out"
    env = {**os.environ, "PYTHONPATH": SRC}
    with _silent_server() as addr:
        argv = ["sweep", PAPER, "--vary", "payload.cable_length=1,2", "--scheduler", addr]
        proc = subprocess.Popen(
            [sys.executable, "-m", "antiswing", *argv, "--out", str(out)],
            env=env,
            stderr=subprocess.PIPE,
            text=True,
        )
        time.sleep(2.0)  # started (about 0.6 s) and connecting (5 s)
        assert proc.poll() is None
        proc.terminate()
        t0 = time.monotonic()
        _, err = proc.communicate(timeout=30)
    assert time.monotonic() - t0 < 1.5
    assert proc.returncode == 143
    assert err == "antiswing: interrupted by SIGTERM; no case was done, nothing was written\n"
    assert not out.exists()


def test_a_sweep_whose_values_name_a_fifo_is_refused_at_once(tmp_path: Path) -> None:
    """Checking the values loads each one: a FIFO as the RAO file blocked that read (the sweep
    waited 608 s past a signal); the bounded reader (antiswing.inputs) refuses a file that is
    not a regular one before opening it, so the sweep says so at once, exit 2, nothing written."""
    fifo = tmp_path / "raos.csv"
    os.mkfifo(fifo)
    out = tmp_path / "out"
    north = str(REPO / "examples" / "north-sea.toml")
    argv = ["sweep", north, "--vary", f"vessel.raos=supply,{fifo}", "--workers", "1"]
    t0 = time.monotonic()
    proc = subprocess.run(
        [sys.executable, "-m", "antiswing", *argv, "--out", str(out)],
        env={**os.environ, "PYTHONPATH": SRC},
        capture_output=True,
        text=True,
        timeout=60,
        check=False,
    )
    assert time.monotonic() - t0 < 30
    assert proc.returncode == 2, proc.stderr
    assert proc.stderr.count("\n") == 1
    assert f"vessel.raos={fifo} can be taken by no case" in proc.stderr
    assert "is not a regular file" in proc.stderr
    assert not out.exists()


def test_a_batch_failing_on_the_engine_is_one_line_and_keeps_the_done_cases(
    tmp_path: Path,
) -> None:
    """A batch's task fails under the engine (as when the scheduler is lost:
    FutureCancelledError; here a simulation that raises what no case refusal is): one line,
    no traceback, saying the cases done are kept."""
    out = tmp_path / "s"
    with pytest.raises(AntiswingError) as info:
        sweep(
            PAPER, ["payload.cable_length=1,2"], run="simulate", simulate=_crash, workers=1,
            out=out, batch_size=1,
        )  # fmt: skip
    msg = str(info.value)
    assert msg.startswith("the sweep's engine (dask.distributed LocalCluster) failed under it ")
    assert "(RuntimeError: the engine broke)" in msg
    assert msg.endswith("the cases done are kept: run the same command to resume")


def _crash(sc: Any) -> Any:
    raise RuntimeError("the engine broke")


def test_a_folder_holding_another_sweep_is_refused(local_sweep: Path, capsys: Any) -> None:
    before = (local_sweep / "results.csv").read_bytes()
    code = main(["sweep", PAPER, "--vary", "payload.cable_length=1,2", "--out", str(local_sweep)])
    assert code == 2
    assert "holds another sweep" in capsys.readouterr().err
    assert (local_sweep / "results.csv").read_bytes() == before
