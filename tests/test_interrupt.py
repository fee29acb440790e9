"""Ctrl-C during a long command: exit code 130, one line on stderr, no traceback, no files."""

from __future__ import annotations

import io
import os
import signal
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path

import pytest

PAPER = Path(__file__).resolve().parents[1] / "examples" / "paper.toml"


@pytest.mark.parametrize("command", ["robustness", "report"])
def test_ctrl_c_leaves_no_traceback_and_no_files(command: str, tmp_path: Path) -> None:
    out = tmp_path / "out"
    # a long run: a 300 s move on a 0.5 ms grid makes every simulation long
    args = [sys.executable, "-m", "antiswing.cli", command, str(PAPER), "--out", str(out)]
    args += ["--set", "payload.cable_length=5", "--set", "move.duration=300"]
    args += ["--set", "output.rate_hz=2000"]
    with subprocess.Popen(
        args,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env={**os.environ, "MPLBACKEND": "Agg"},
    ) as proc:
        time.sleep(2.5)  # past start-up, inside the simulations
        assert proc.poll() is None, "the command ended before it could be interrupted"
        proc.send_signal(signal.SIGINT)
        _, err = proc.communicate(timeout=120)
    assert proc.returncode == 130, err
    assert "Traceback" not in err
    assert len(err.strip().splitlines()) == 1
    assert "interrupted" in err
    leftovers = list(out.rglob("*")) if out.exists() else []
    assert leftovers == []


ENV = {**os.environ, "MPLBACKEND": "Agg", "PYTHONPATH": str(PAPER.parents[1] / "src")}


def _wait_for(pred: Callable[[], bool], proc: subprocess.Popen[str], timeout: float) -> bool:
    end = time.monotonic() + timeout
    while time.monotonic() < end and proc.poll() is None:
        if pred():
            return True
        time.sleep(0.002)
    return False


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGHUP])
def test_sigterm_and_sighup_mid_write_leave_the_old_result(sig: int, tmp_path: Path) -> None:
    """The signal arrives while the files are being written (a temporary ``*.part`` exists):
    the earlier result stays as it was, no temporary is left, one line, exit 128 + sig."""
    out = tmp_path / "out"
    out.mkdir()
    (out / "metrics.json").write_text('{"earlier": true}\n')
    # large files: 90 s at 2000 Hz (within the output bound), CSV and JSON (~110 MB): writing
    # takes a while
    args = [sys.executable, "-m", "antiswing", "plan", str(PAPER), "--out", str(out)]
    args += ["--method", "exact", "--no-figures", "--format", "csv", "json"]
    args += ["--set", "move.duration=90", "--set", "output.rate_hz=2000"]
    args += ["--set", "payload.cable_length=5"]
    with subprocess.Popen(
        args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=ENV
    ) as proc:

        def writing_started() -> bool:  # a temporary file or directory (*.part) exists
            try:
                return any(p.name.endswith(".part") for p in tmp_path.rglob(".*"))
            except OSError:  # it vanished while listed
                return False

        writing = _wait_for(writing_started, proc, 240)
        assert writing, "the command ended before it wrote"
        proc.send_signal(sig)
        _, err = proc.communicate(timeout=120)
    assert proc.returncode == 128 + sig, err
    assert "Traceback" not in err
    assert err.strip().splitlines() == [
        f"antiswing: interrupted by {signal.Signals(sig).name}; no partial files were left"
    ]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]  # no temporary directory
    assert [p.name for p in out.iterdir()] == ["metrics.json"]
    assert (out / "metrics.json").read_text() == '{"earlier": true}\n'


def test_ctrl_c_during_start_up_prints_one_line(tmp_path: Path) -> None:
    """SIGINT while the command still imports numpy (seen in the process's memory maps)."""
    maps = Path("/proc/self/maps")
    if not maps.exists():
        pytest.skip("needs /proc (Linux)")
    out = tmp_path / "out"
    args = [sys.executable, "-m", "antiswing", "plan", str(PAPER), "--out", str(out)]
    with subprocess.Popen(
        args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=ENV
    ) as proc:
        proc_maps = Path(f"/proc/{proc.pid}/maps")

        def has_numpy() -> bool:
            try:
                return "numpy" in proc_maps.read_text()
            except OSError:  # the process just ended
                return False

        importing = _wait_for(has_numpy, proc, 60)
        assert importing, "the command ended before it imported numpy"
        proc.send_signal(signal.SIGINT)
        _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err
    assert "Traceback" not in err
    assert err.strip().splitlines() == ["antiswing: interrupted; no partial files were left"]
    assert not out.exists()


BLOCKED_READ = """
import os, sys
from antiswing.progress import deferred_interrupts
with deferred_interrupts():
    print("ready", flush=True)
    os.read(os.open(sys.argv[1], os.O_RDONLY), 1)  # a FIFO nobody writes: blocks
"""


def _ends_within(proc: subprocess.Popen[str], sig: int, seconds: float) -> tuple[float, str]:
    """Send ``sig``; the seconds until ``proc`` ended (fails beyond ``seconds``) and stderr."""
    t0 = time.monotonic()
    proc.send_signal(sig)
    try:
        _, err = proc.communicate(timeout=seconds)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.communicate()
        pytest.fail(f"{signal.Signals(sig).name} left the process running {seconds} s")
    return time.monotonic() - t0, err


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGINT, signal.SIGHUP])
def test_one_signal_ends_a_blocked_read(sig: int, tmp_path: Path) -> None:
    """Issue 17 part 3 #3: the first signal only set a flag, which a blocked read never checks."""
    fifo = tmp_path / "fifo"
    os.mkfifo(fifo)
    args = [sys.executable, "-c", BLOCKED_READ, str(fifo)]
    with subprocess.Popen(
        args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=ENV
    ) as proc:
        assert proc.stdout is not None
        assert proc.stdout.readline() == "ready\n"
        time.sleep(0.2)  # inside the read
        took, _ = _ends_within(proc, sig, 2.0)
    assert proc.returncode != 0
    assert took < 2.0


LONG = [
    ("simulate", "north-sea.toml", ["control.hold_s=3600", "control.rate_hz=300"]),
    ("validate", "north-sea.toml", ["control.hold_s=3600"]),
    ("plan", "slew-and-lower.toml", ["planner.timing='optimal'"]),
]


@pytest.mark.parametrize(("command", "example", "sets"), LONG, ids=[c[0] for c in LONG])
def test_one_sigterm_ends_a_long_command_within_2_s(
    command: str, example: str, sets: list[str], tmp_path: Path
) -> None:
    """Issue 17 part 3 #4, #6: SIGTERM waited 10-30 s for the closed loop or MuJoCo, and IPOPT
    ran on (CasADi catches the interrupt); one signal now ends each within 2 s, in one line."""
    out = tmp_path / "out"
    args = [sys.executable, "-m", "antiswing", command, str(PAPER.parent / example)]
    for s in sets:
        args += ["--set", s]
    with subprocess.Popen(
        [*args, "--out", str(out)], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
        env=ENV,
    ) as proc:  # fmt: skip
        time.sleep(5.0)  # past start-up, inside the computation
        assert proc.poll() is None, "the command ended before it could be interrupted"
        took, err = _ends_within(proc, signal.SIGTERM, 2.0)
    assert proc.returncode == 128 + signal.SIGTERM, err
    assert err.strip().splitlines() == [
        "antiswing: interrupted by SIGTERM; no partial files were left"
    ]
    assert took < 2.0
    assert not out.exists()


class _Tty(io.StringIO):
    def isatty(self) -> bool:
        return True


def test_a_lazy_bar_draws_only_once_something_reports(monkeypatch: pytest.MonkeyPatch) -> None:
    """The command line's bar around every command (issue 17 part 3 #7): silent until a long
    step calls progress.report, then drawn; after it, report reaches nothing."""
    from antiswing import progress

    monkeypatch.setattr(sys.stdout, "isatty", lambda: True, raising=False)
    tty = _Tty()
    with progress.Progress("simulate", stream=tty, lazy=True):
        assert tty.getvalue() == ""
        progress.report(3, 10, "vessel motion")
        assert "simulate" in tty.getvalue()
        assert "3/10" in tty.getvalue()
    drawn = tty.getvalue()
    progress.report(4, 10)
    assert tty.getvalue() == drawn
