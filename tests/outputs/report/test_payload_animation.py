"""The report's 3-D animation shows a payload plan's designed 3-D path (with hoisting)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from antiswing.outputs.report.figures import _animation_states
from antiswing.planning.planner import plan
from antiswing.planning.scenario import load_scenario

REPO = Path(__file__).resolve().parents[3]


def test_animation_follows_the_designed_payload_path() -> None:
    sc = load_scenario(REPO / "examples" / "slew-and-lower.toml")
    p = plan(sc)
    t, _, tcp, load = _animation_states(sc, p)
    tr = p.trajectory
    assert tr.payload is not None
    assert tr.cable_length is not None
    during = t <= tr.t[-1]
    want = np.column_stack([np.interp(t[during], tr.t, tr.payload[:, i]) for i in range(3)])
    np.testing.assert_allclose(load[during], want, atol=1e-12)
    # lowered by the hoist: at the end the cable is 5 m longer
    np.testing.assert_allclose(tcp[-1] - load[-1], [0.0, 0.0, tr.cable_length[-1]], atol=1e-6)
    assert tr.cable_length[-1] - tr.cable_length[0] == 5.0
