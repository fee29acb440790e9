"""The crane figure of docs/kinematics.md: its arcs turn the way the joints do."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from antiswing.models.cranes import offshore_crane, paper_crane
from antiswing.models.kinematics import Crane, tcp_position
from antiswing.outputs.crane_figure import VIEWS, crane_axes_figure, main, rotation_arc

REPO = Path(__file__).resolve().parents[2]


@pytest.mark.parametrize("crane", [paper_crane(), offshore_crane()], ids=["paper", "offshore"])
def test_each_arc_turns_like_a_positive_joint_angle(crane: Crane) -> None:
    """The arcs (Rodrigues about w_i through p_i) against the product of exponentials."""
    tcp0 = tcp_position(crane, np.zeros(crane.n_joints))
    for i in range(crane.n_joints):
        for angle in (0.05, 0.7):
            q = np.zeros(crane.n_joints)
            q[i] = angle
            moved = rotation_arc(crane.Slist[:3, i], crane.link_points[i], tcp0, angle, n=2)[-1]
            np.testing.assert_allclose(moved, tcp_position(crane, q), atol=1e-12)


def test_the_paper_cranes_signs_are_as_the_page_says() -> None:
    """docs/kinematics.md: q1 > 0 slews clockwise seen from above, q2 > 0 tilts the boom
    towards +x, q3 > 0 raises the jib (which points along -x at q = 0)."""
    c = paper_crane()
    r0 = tcp_position(c, np.zeros(3))
    assert r0[0] < 0  # the TCP is on the -x side at q = 0
    r1 = tcp_position(c, [0.1, 0, 0])
    assert r1[1] > 0  # from -x towards +y: clockwise with x right, y up
    boom_top = c.link_points[2]
    assert boom_top[0] == pytest.approx(c.link_points[1][0])  # the boom is vertical at q = 0
    w2, p2 = c.Slist[:3, 1], c.link_points[1]
    assert rotation_arc(w2, p2, boom_top, 0.1, n=2)[-1][0] > boom_top[0]
    assert tcp_position(c, [0, 0, 0.1])[2] > r0[2]


def test_figure_has_a_side_and_a_top_view_with_an_arc_per_joint() -> None:
    fig = crane_axes_figure(paper_crane())
    assert len(fig.axes) == len(VIEWS) == 2
    labels = [t.get_text() for ax in fig.axes for t in ax.texts]
    for name in ("q1 slew > 0", "q2 boom > 0", "q3 jib > 0"):
        assert labels.count(name) == 1, (name, labels)  # each arc in one view only


def test_command_writes_the_png_and_refuses_an_unknown_crane(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "axes.png"
    assert main([str(out)]) == 0
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert main([str(tmp_path / "x.png"), "--crane", "nope"]) == 2
    assert "unknown" in capsys.readouterr().err
    assert not (tmp_path / "x.png").exists()


def test_docs_show_the_figure_and_the_command_that_draws_it() -> None:
    page = (REPO / "docs" / "kinematics.md").read_text()
    assert "(crane-axes.png)" in page
    assert "python -m antiswing.outputs.crane_figure docs/crane-axes.png" in page
    assert (REPO / "docs" / "crane-axes.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.parametrize("crane", [paper_crane(), offshore_crane()], ids=["paper", "offshore"])
def test_the_joint_signs_of_docs_scenario_hold_for_both_presets(crane: Crane) -> None:
    """docs/scenario.md, "Angles: zero and sign": q1 > 0 clockwise seen from above, q2 > 0 the
    boom towards +x, q3 > 0 the jib's tip up; at q = 0 the boom vertical, the jib along -x."""
    pts = crane.link_points
    r0 = tcp_position(crane, np.zeros(3))
    assert r0[0] < pts[1][0]  # the jib towards -x
    assert r0[1] == pytest.approx(0.0, abs=1e-12)  # in the x-z plane
    assert tcp_position(crane, [0.1, 0.0, 0.0])[1] > 0  # clockwise: from -x towards +y
    boom_top = pts[2]
    assert boom_top[0] == pytest.approx(pts[1][0])  # vertical at q2 = 0
    assert rotation_arc(crane.Slist[:3, 1], pts[1], boom_top, 0.1, n=2)[-1][0] > boom_top[0]
    assert tcp_position(crane, [0.0, 0.0, 0.1])[2] > r0[2]  # q3 > 0 raises the jib's tip


def test_the_arc_slews_against_q1_and_the_swing_trails_an_acceleration() -> None:
    """docs/scenario.md: ``move.slew_deg = 90`` takes q1 from -40 to -130 deg (the arc is
    counter-clockwise seen from above, q1 clockwise); an accelerating line move swings the
    payload negative (it trails)."""
    from antiswing.planning.planner import plan
    from antiswing.planning.scenario import load_scenario

    arc = plan(load_scenario(REPO / "examples" / "slew-and-lower.toml"))
    q1 = np.degrees(arc.joints.q[[0, -1], 0])
    np.testing.assert_allclose(q1, [-40.0, -130.0], atol=1e-6)
    assert arc.payload_move is not None
    start, end = arc.payload_move.path.start, arc.payload_move.path.end
    assert start[0] * end[1] - start[1] * end[0] > 0  # counter-clockwise about +z
    line = plan(load_scenario(REPO / "examples" / "paper.toml"), "quintic").line
    accelerating = (line.sdd > 0.1) & (line.t < 0.5)
    assert accelerating.any()
    assert np.all(line.theta[accelerating] < 0)


def test_the_vessel_rotations_turn_as_docs_scenario_says() -> None:
    """Roll > 0 port (+y) up, pitch > 0 bow (+x) down, yaw > 0 bow to port."""
    from antiswing.models.vessel import rotation_zyx

    a = 0.1
    assert (rotation_zyx(a, 0.0, 0.0)[0] @ [0.0, 1.0, 0.0])[2] > 0
    assert (rotation_zyx(0.0, a, 0.0)[0] @ [1.0, 0.0, 0.0])[2] < 0
    assert (rotation_zyx(0.0, 0.0, a)[0] @ [1.0, 0.0, 0.0])[1] > 0


def test_docs_scenario_lists_the_presets_lengths_and_limits() -> None:
    """The presets' rows of docs/scenario.md, from PRESET_TABLES."""
    from antiswing.models.cranes import PRESET_TABLES

    page = (REPO / "docs" / "scenario.md").read_text()
    for name, t in PRESET_TABLES.items():
        lengths = "".join(f" {v:g} |" for v in t["lengths"])
        bounds = zip(t["q_min_deg"], t["q_max_deg"], strict=True)
        ranges = " / ".join(f"[{a:g}, {b:g}]" for a, b in bounds)
        speed = ", ".join(f"{v:g}" for v in t["qd_max_deg_s"])
        accel = ", ".join(f"{v:g}" for v in t["qdd_max_deg_s2"])
        row = f"| `{name}` |{lengths} {ranges} | {speed} | {accel} |"
        assert row in page, f"docs/scenario.md is stale: {row}"
