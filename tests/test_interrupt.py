"""Ctrl-C during a long command: exit code 130, one line on stderr, no traceback, no files."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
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
