"""Tests of antiswing.inputs: input files are regular files of bounded size, refused in one line.

Independent truths: the kind of file (``os.mkfifo``, ``/dev/zero``) and its size (a sparse file
made by ``truncate``), whatever its contents; a refused FIFO must not block (a subprocess with a
timeout, nobody writing to the FIFO).
"""

from __future__ import annotations

import os
import resource
import subprocess
import sys
from pathlib import Path

import pytest

from antiswing import inputs
from antiswing.errors import ScenarioError
from antiswing.models.vessel import FileMotion, RaoTable

REPO = Path(__file__).resolve().parents[1]
PAPER = REPO / "examples" / "paper.toml"
ENV = {**os.environ, "MPLBACKEND": "Agg", "PYTHONPATH": str(REPO / "src")}


def test_a_small_regular_file_reads_whole(tmp_path: Path) -> None:
    p = tmp_path / "a.txt"
    p.write_bytes(b"x" * 1000)
    assert inputs.read_bytes(p, "file", 1000) == b"x" * 1000
    with pytest.raises(ScenarioError, match="larger than"):
        inputs.read_bytes(p, "file", 999)


def test_a_file_over_its_limit_is_refused_unread(tmp_path: Path) -> None:
    huge = tmp_path / "huge.csv"
    with huge.open("wb") as f:
        f.truncate(inputs.MAX_MOTION_BYTES + 1)  # sparse: no disk, no time
    with pytest.raises(ScenarioError, match="larger than 128 MiB, the limit"):
        FileMotion.from_csv(huge)
    with pytest.raises(ScenarioError, match="larger than 4 MiB, the limit"):
        RaoTable.from_csv(huge)
    with pytest.raises(IsADirectoryError):
        inputs.read_bytes(tmp_path, "file", 10)


def _limited() -> None:  # without the bound, /dev/zero ends in a MemoryError, not in a hang
    resource.setrlimit(resource.RLIMIT_AS, (2 << 30, 2 << 30))


@pytest.mark.parametrize(
    ("where", "what"), [("scenario", "fifo"), ("scenario", "zero"), ("vessel.file", "fifo"),
                        ("vessel.file", "zero"), ("vessel.raos", "fifo")],
)  # fmt: skip
def test_a_fifo_or_a_device_as_input_ends_the_command_at_once_in_one_line(
    where: str, what: str, tmp_path: Path
) -> None:
    path = tmp_path / "in.csv"
    if what == "fifo":
        os.mkfifo(path)
    else:
        path.symlink_to("/dev/zero")
    args = [sys.executable, "-m", "antiswing", "plan"]
    if where == "scenario":
        args += [str(path)]
    elif where == "vessel.file":
        args += [str(PAPER), "--set", 'vessel.motion="file"', "--set", f'vessel.file="{path}"']
    else:
        args += [str(PAPER), "--set", 'vessel.motion="sea"', "--set", f'vessel.raos="{path}"']
    res = subprocess.run(
        [*args, "--out", str(tmp_path / "out")],
        capture_output=True, text=True, env=ENV, timeout=30, preexec_fn=_limited,
    )  # fmt: skip
    assert res.returncode == 2, res.stderr
    assert res.stderr.strip().splitlines() == [res.stderr.strip()]
    assert "is not a regular file" in res.stderr
    assert not (tmp_path / "out").exists()
