"""docs/campaigns.md's OspSystemStructure.xml runs in the Open Simulation Platform's libcosim:
the planner FMU drives a crane model FMU, whose joints end up following the plan."""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

import numpy as np
from libcosimpy.CosimExecution import CosimExecution
from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
from libcosimpy.CosimObserver import CosimObserver
from pythonfmu.builder import FmuBuilder

from antiswing.cli import main

REPO = Path(__file__).resolve().parents[2]
PAPER = str(REPO / "examples" / "paper.toml")
DOC = REPO / "docs" / "campaigns.md"
SERVO = Path(__file__).with_name("crane_servo_fmu.py")
START = 0.5  # the doc's start_time


def _doc_xml() -> str:
    blocks = re.findall(r"```xml\n(.*?)```", DOC.read_text(encoding="utf-8"), flags=re.S)
    (xml,) = [b for b in blocks if "OspSystemStructure" in b]
    return xml


def test_the_doc_system_structure_drives_a_crane_model(tmp_path: Path) -> None:
    log_output_level(CosimLogLevel.ERROR)
    plan_dir = tmp_path / "plan"
    common = ["--set", "planner.method=exact", "--quiet"]
    assert main(["plan", PAPER, "--no-figures", "--out", str(plan_dir), *common]) == 0
    assert main(["fmu", PAPER, "--out", str(tmp_path / "planner.fmu"), *common]) == 0
    FmuBuilder.build_FMU(SERVO, dest=tmp_path / "CraneServo.fmu")
    (tmp_path / "OspSystemStructure.xml").write_text(_doc_xml(), encoding="utf-8")
    ref: Any = np.genfromtxt(plan_dir / "trajectory.csv", delimiter=",", names=True)

    ex = CosimExecution.from_osp_config_file(str(tmp_path))
    assert ex.num_slaves() == 2
    crane = ex.slave_index_from_instance_name("crane")
    refs = {v.name.decode(): v.reference for v in ex.slave_variables(crane)}
    obs = CosimObserver.create_last_value()
    ex.add_observer(obs)
    q_ids = [refs["q1"], refs["q2"], refs["q3"]]
    t_end = START + float(ref["t"][-1])
    times, qs = [], []
    for k in range(1, int((t_end + 1.0) / 0.01) + 1):  # sample the crane every 10 ms
        ex.step(10)  # 10 base steps of 1 ms
        times.append(k * 0.01)
        qs.append(obs.last_real_values(crane, q_ids))
    t = np.array(times)
    q = np.array(qs)
    planned = np.column_stack(
        [np.interp(t - START, ref["t"], ref[f"q{i}"]) for i in (1, 2, 3)]
    )  # at rest at the start before START, at the end after the move
    err = np.abs(q - planned).max(axis=0)
    moved = np.abs(planned[-1] - planned[0])
    assert np.all(moved > 0.2)  # the move turns every joint by more than 0.2 rad
    assert np.all(err < 2e-3), err  # rad: the servo lags the references by about one 1 ms step
    assert np.abs(q[-1] - planned[-1]).max() < 1e-5  # and ends on the plan's final pose
    assert np.abs(q[t < START - 0.02] - planned[0]).max() < 1e-12  # still before start_time
