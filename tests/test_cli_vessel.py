"""The command line with a moving vessel: ``antiswing motion``, ``plan`` and every bad input
of the vessel (exit 2, one line, nothing written)."""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path
from types import ModuleType

import numpy as np
import pytest
from scipy.ndimage import uniform_filter1d
from scipy.signal import welch

from antiswing.cli import main
from antiswing.outputs.vessel_motion import MOTION_COLUMNS

REPO = Path(__file__).resolve().parents[1]
PAPER = str(REPO / "examples" / "paper.toml")
STEWART = str(REPO / "examples" / "stewart.toml")
NORTH_SEA = str(REPO / "examples" / "north-sea.toml")


def _run(argv: list[str], capsys: pytest.CaptureFixture[str]) -> tuple[int, str, str]:
    code = main(argv)
    out, err = capsys.readouterr()
    return code, out, err


def test_motion_writes_csv_and_plot_with_sea_statistics(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "m"
    argv = ["motion", NORTH_SEA, "--duration", "10800", "--set", "output.rate_hz=2"]
    code, _, err = _run([*argv, "--out", str(out), "--quiet"], capsys)
    assert code == 0, err
    assert (out / "motion.png").stat().st_size > 1000
    lines = (out / "motion.csv").read_text().splitlines()
    assert lines[0].split(",") == list(MOTION_COLUMNS)
    data = np.loadtxt(lines[1:], delimiter=",")
    assert data[-1, 0] == pytest.approx(10800.0)
    eta = data[:, 1]
    assert np.var(eta) == pytest.approx(2.5**2 / 16, rel=0.05)
    f, pxx = welch(eta, fs=2.0, nperseg=2048)
    assert 1 / f[np.argmax(uniform_filter1d(pxx, 11))] == pytest.approx(8.0, rel=0.05)
    # base = d + (R - I) c, here with yaw, pitch, roll small: b - d = (R - I) c is small
    assert np.abs(data[:, 8:11] - data[:, 2:5]).max() < 3.0


def test_plan_with_vessel_writes_world_error(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    for comp in ("feedforward", "none"):
        out = tmp_path / comp
        argv = ["plan", STEWART, "--set", f'control.compensation="{comp}"', "--no-figures"]
        code, text, err = _run([*argv, "--out", str(out)], capsys)
        assert code == 0, err
        assert f"compensation {comp}: the world TCP leaves the planned line by up to" in text
        m = json.loads((out / "metrics.json").read_text())
        if comp == "feedforward":
            assert m["tcp_world_max_error_m"] < 1e-3
        else:
            assert m["tcp_world_max_error_m"] > 0.1
        head = (out / "trajectory.csv").read_text().splitlines()[0].split(",")
        assert head[-9:] == ["xw", "yw", "zw", "surge", "sway", "heave", "roll", "pitch", "yaw"]


def _files(tmp_path: Path) -> dict[str, str]:
    hdr = "t,surge,sway,heave,roll,pitch,yaw\n"
    (tmp_path / "short.csv").write_text(
        hdr + "".join(f"{t},0,0,0,0,0,0\n" for t in np.linspace(0, 5, 11))
    )
    (tmp_path / "back.csv").write_text(hdr + "".join(f"{t},0,0,0,0,0,0\n" for t in [0, 2, 1, 3]))
    (tmp_path / "text.csv").write_text(hdr + "0,0,0,0,a,0,0\n" * 5)
    (tmp_path / "rao.csv").write_text("omega_rad_s,heading_deg,heave_amp\n0.5,0,1\n")
    return {k: str(tmp_path / f"{k}.csv") for k in ("short", "back", "text", "rao")}


SEA = 'vessel.motion="sea"'
FILE = 'vessel.motion="file"'
BAD = [
    ("negative-hs", [SEA, "vessel.sea.hs_m=-2.5"], "vessel.sea.hs_m must be"),
    ("zero-tp", [SEA, "vessel.sea.tp_s=0"], "vessel.sea.tp_s must be"),
    (
        "zero-period",
        ['vessel.motion="harmonic"', "vessel.harmonic.period_s=[5,5,0,5,5,5]"],
        "period_s[2] must be in 0.1..3600 s",
    ),
    ("unknown-rao", [SEA, 'vessel.raos="tanker"'], "unknown RAO preset 'tanker'"),
    ("malformed-rao", [SEA, 'vessel.raos="{rao}"'], "the header must be"),
    ("malformed-motion", [FILE, 'vessel.file="{text}"'], "every value must be a number"),
    ("short-motion", [FILE, 'vessel.file="{short}"'], "shorter than the move and hold"),
    ("time-backwards", [FILE, 'vessel.file="{back}"'], "must increase strictly"),
]


@pytest.mark.parametrize("command", ["plan", "motion"])
@pytest.mark.parametrize(("sets", "match"), [c[1:] for c in BAD], ids=[c[0] for c in BAD])
def test_bad_vessel_input_exits_2_in_one_line_and_writes_nothing(
    command: str,
    sets: list[str],
    match: str,
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
) -> None:
    files = _files(tmp_path)
    out = tmp_path / "out"
    argv = [command, PAPER]
    for s in sets:
        argv += ["--set", s.format(**files)]
    code, text, err = _run([*argv, "--out", str(out)], capsys)
    assert code == 2
    assert text == ""
    lines = err.splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("antiswing: error: ")
    assert match in err
    assert not out.exists()


def test_docs_vessel_tables_are_current(tool: Callable[[str], ModuleType]) -> None:
    mod = tool("vessel_table.py")
    page = (REPO / "docs" / "vessel.md").read_text()
    assert mod.examples_table() in page, "docs/vessel.md is stale: run tools/vessel_table.py"
    assert mod.limits_table() in page, "docs/vessel.md is stale: run tools/vessel_table.py"
