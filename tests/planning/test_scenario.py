"""Tests of antiswing.planning.scenario: the paper's scenario file, overrides, and every validation
path."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from antiswing.errors import ScenarioError, UnreachableError
from antiswing.models.cranes import paper_crane
from antiswing.models.kinematics import tcp_position
from antiswing.planning.scenario import apply_override, load_scenario, scenario_from_dict

PAPER = str(Path(__file__).resolve().parents[2] / "examples" / "paper.toml")

#: The paper's crane written out as a crane table (geometry.md), to compare with the preset.
PAPER_CRANE_TABLE: dict[str, Any] = {
    "name": "paper-table",
    "w": [[0.0, 0.0, -1.0], [0.0, 1.0, 0.0], [0.0, 1.0, 0.0]],
    "p": [[0.0, 0.0, 0.0], [-0.35, 0.0, 0.83], [-0.35, 0.0, 1.99]],
    "tcp": [-2.62, 0.0, 2.24],
    "q_min_deg": [-180.0, -90.0, -160.0],
    "q_max_deg": [180.0, 110.0, 160.0],
    "qd_max_deg_s": [120.0, 120.0, 120.0],
    "qdd_max_deg_s2": [600.0, 600.0, 600.0],
}


def test_paper_scenario_values() -> None:
    sc = load_scenario(PAPER)
    assert sc.name == "paper"
    assert sc.crane.name == "paper"
    np.testing.assert_allclose(np.degrees(sc.q_start), [-50.0, 60.0, -60.0], rtol=1e-15)
    np.testing.assert_allclose(sc.direction, np.array([-1.0, 2.0, 0.0]) / math.sqrt(5), rtol=1e-15)
    assert (sc.distance, sc.duration, sc.cable_length) == (3.0, 3.0, 1.0)
    assert (sc.damping, sc.payload_mass, sc.gravity) == (0.0, 1.0, 9.81)
    assert sc.method == "paper"
    assert sc.profile == "quintic"
    assert (sc.gains.alpha, sc.gains.beta, sc.gains.gamma) == (20.0, 20.0, 0.3)
    assert (sc.learning.eta, sc.learning.iterations) == (3.5, 11)
    assert sc.max_accel == 9.81
    assert sc.deck_height is None
    assert sc.rate_hz == 100.0
    # Section IV.A: r_A printed to 1 mm, r_B = r_A + (dx, 2 dx, 0) with |dx| = 3 / sqrt(5)
    np.testing.assert_allclose(sc.r_start, [-1.038, -1.237, 1.66], atol=5e-4)
    np.testing.assert_allclose(sc.r_end - sc.r_start, [-3 / 5**0.5, 6 / 5**0.5, 0.0], atol=1e-12)
    assert sc.elevation == 0.0
    pb = sc.line_problem()
    assert (pb.distance, pb.duration, pb.accel_limit) == (3.0, 3.0, 9.81)
    assert pb.pendulum.cable_length == 1.0
    assert sc.with_method("exact").method == "exact"


def test_overrides_parse_toml_values() -> None:
    sc = load_scenario(
        PAPER,
        [
            "payload.cable_length=4.5",
            "move.direction=[1, 1, 0]",
            "move.distance=0.5",  # the line stays in the workspace
            "planner.method=exact",  # a bare word
            'planner.profile="cycloidal"',
            "planner.learning.iterations=3",
            "limits.deck_height=-10",
        ],
    )
    assert sc.cable_length == 4.5
    np.testing.assert_allclose(sc.direction, [2**-0.5, 2**-0.5, 0.0])
    assert sc.method == "exact"
    assert sc.profile == "cycloidal"
    assert sc.learning.iterations == 3
    assert sc.deck_height == -10.0


def test_override_does_not_touch_its_input() -> None:
    raw: dict[str, Any] = {"payload": {"cable_length": 1.0}}
    out = apply_override(raw, "payload.cable_length=2.0")
    assert raw == {"payload": {"cable_length": 1.0}}
    assert out == {"payload": {"cable_length": 2.0}}


def test_inclined_line_sets_the_pendulum_elevation() -> None:
    sc = load_scenario(PAPER, ["move.direction=[1, 0, 1]", "move.distance=0.5"])
    assert sc.elevation == pytest.approx(math.pi / 4)
    assert sc.pendulum.elevation == pytest.approx(math.pi / 4)


def test_defaults_fill_an_empty_scenario() -> None:
    sc = scenario_from_dict({}, name="empty")
    assert sc.name == "empty"
    assert sc.method == "exact"
    assert sc.max_accel is None
    assert sc.line_problem().accel_limit == pytest.approx(9.81)


def test_crane_table_matches_the_preset() -> None:
    sc = scenario_from_dict({"crane": PAPER_CRANE_TABLE})
    assert sc.crane.name == "paper-table"
    preset = paper_crane()
    for q in ([-50.0, 60.0, -60.0], [10.0, -20.0, 30.0], [170.0, 100.0, -150.0]):
        qr = np.radians(q)
        np.testing.assert_allclose(tcp_position(sc.crane, qr), tcp_position(preset, qr), atol=1e-12)
    np.testing.assert_allclose(sc.crane.qd_max, np.radians(120.0))


@pytest.mark.parametrize(
    ("overrides", "match"),
    [
        (["payload.foo=1"], "unknown key 'payload.foo'"),
        (["payload.cable_length"], "KEY=VALUE"),
        (["=3"], "KEY=VALUE"),
        (['payload.cable_length="abc"'], "payload.cable_length must be a finite number"),
        (["payload.cable_length=true"], "payload.cable_length must be a finite number"),
        (["payload.cable_length=nan"], "payload.cable_length"),
        (["payload.cable_length=inf"], "payload.cable_length"),
        (["payload.cable_length=-1.0"], "payload.cable_length"),
        (["payload.cable_length=0"], "payload.cable_length"),
        (["payload.damping=1.0"], "payload.damping"),
        (["payload.damping=-0.1"], "payload.damping"),
        (["payload.gravity=0"], "payload.gravity"),
        (["move.distance=-3"], "move.distance"),
        (["move.duration=0"], "move.duration"),
        (["move.duration=-inf"], "move.duration"),
        (["move.direction=[0, 0, 0]"], "non-zero"),
        (["move.direction=[1, 0]"], "list of 3"),
        (['move.direction=[1, "a", 0]'], "finite numbers"),
        (["move.direction=[1, nan, 0]"], "finite numbers"),
        (["move.direction=[1, 0, 2]"], "planner.method = .payload. moves the payload"),
        (["start.q_deg=[0, 0]"], "start.q_deg"),
        (["start.q_deg=[0, 120, 0]"], "outside joint boom"),
        (["planner.method=bangbang"], "planner.method"),
        (["planner.profile=trapezoid"], "planner.profile"),
        (["planner.learning.iterations=2.5"], "iterations"),
        (["planner.learning.iterations=true"], "iterations"),
        (["planner.learning.iterations=0"], "iterations"),
        (["planner.learning.eta=nan"], "planner.learning.eta"),
        (["planner.antiswing.alpha=inf"], "planner.antiswing.alpha"),
        (["limits.max_accel=0"], "limits.max_accel"),
        (["limits.max_accel=false"], "limits.max_accel"),
        (["output.rate_hz=0"], "output.rate_hz"),
        # issue 17 part 3.11: 1e-300 Hz was accepted (a trajectory of two rows)
        (["output.rate_hz=1e-300"], r"output.rate_hz must be a finite number >= 0.1 and <= 2000"),
        (["crane=crawler"], "unknown crane"),
        (["crane=3"], "crane must be a preset name or a table"),
        (["limits.deck_height=1.0"], "is not shorter than the TCP's lowest height above the deck"),
        (["move=3"], "'move' is a table: set one of its keys"),
    ],
)
def test_bad_overrides_raise_scenario_error(overrides: list[str], match: str) -> None:
    with pytest.raises(ScenarioError, match=match):
        load_scenario(PAPER, overrides)


@pytest.mark.parametrize(
    ("data", "match"),
    [
        ({"move": 3}, "'move' must be a table"),
        ({"payload": {"cable_length": {"a": 1}}}, "must be a value, not a table"),
        ({"bogus": 1}, "unknown key 'bogus'"),
        ({"crane": PAPER_CRANE_TABLE | {"color": "red"}}, "unknown key 'crane.color'"),
        ({"crane": {k: v for k, v in PAPER_CRANE_TABLE.items() if k != "tcp"}}, "misses"),
        ({"crane": PAPER_CRANE_TABLE | {"w": [[0, 0, 0], [0, 1, 0], [0, 1, 0]]}}, "non-zero"),
        ({"crane": PAPER_CRANE_TABLE | {"w": [[0, 0, 1]]}}, "same number"),
        ({"crane": PAPER_CRANE_TABLE | {"qd_max_deg_s": [1.0, 1.0]}}, "qd_max_deg_s"),
    ],
)
def test_bad_tables_raise_scenario_error(data: dict[str, Any], match: str) -> None:
    with pytest.raises(ScenarioError, match=match):
        scenario_from_dict(data)


def test_scenario_must_be_a_table() -> None:
    with pytest.raises(ScenarioError, match="table"):
        scenario_from_dict([1, 2])  # type: ignore[arg-type]


def test_unreadable_files(tmp_path: Path) -> None:
    with pytest.raises(ScenarioError, match="does not exist"):
        load_scenario(tmp_path / "missing.toml")
    with pytest.raises(ScenarioError, match="is a directory"):
        load_scenario(tmp_path)
    bad = tmp_path / "bad.toml"
    bad.write_text("name = = 'x'\n")
    with pytest.raises(ScenarioError, match="not valid TOML"):
        load_scenario(bad)
    latin = tmp_path / "latin.toml"
    latin.write_bytes("name = 'Bjørn'\n".encode("latin-1"))
    with pytest.raises(ScenarioError, match="not UTF-8"):
        load_scenario(latin)
    unknown = tmp_path / "unknown.toml"
    unknown.write_text("[payload]\ncable = 1.0\n")
    with pytest.raises(ScenarioError, match=r"unknown key 'payload\.cable'"):
        load_scenario(unknown)


def test_file_name_is_the_default_name(tmp_path: Path) -> None:
    f = tmp_path / "my_move.toml"
    f.write_text("[move]\ndistance = 2.0\n")
    sc = load_scenario(f)
    assert sc.name == "my_move"
    assert sc.distance == 2.0


def test_a_crane_off_the_knuckle_boom_layout_is_refused_at_load() -> None:
    tilted = {
        "w": [[0, 0, 1], [0, 1, 0], [1, 0, 0]],  # joint 3 not parallel to joint 2
        "p": [[0, 0, 0], [0, 0, 1], [0, 0, 2]],
        "tcp": [1, 0, 2],
        "q_min_deg": [-90] * 3,
        "q_max_deg": [90] * 3,
        "qd_max_deg_s": [10] * 3,
        "qdd_max_deg_s2": [10] * 3,
    }
    data = {"crane": tilted, "start": {"q_deg": [0, 0, 0]}, "move": {"distance": 0.1}}
    with pytest.raises(ScenarioError, match="crane: analytic IK needs the knuckle-boom layout"):
        scenario_from_dict(data)


def test_the_workspace_is_checked_before_planning() -> None:
    """A 30 m move of the paper crane: its target is outside the workspace, said at load."""
    with pytest.raises(UnreachableError, match="puts the target B outside the workspace") as e:
        load_scenario(PAPER, ["move.distance=30"])
    assert e.value.distance_outside > 20.0
    # the end reachable, the line not: it passes the slew axis, inside the inner radius
    with pytest.raises(UnreachableError, match="line from A to B leaves the workspace"):
        load_scenario(PAPER, ["move.direction=[1,1,0]"])


# ----------------------------------------------------------------------------------------------
# Loading fast without sharing state (a sweep loads thousands of cases)
# ----------------------------------------------------------------------------------------------


def test_apply_override_copies_only_the_touched_tables_and_leaves_its_input() -> None:
    raw = {"payload": {"cable_length": 1.0}, "start": {"q_deg": [-50.0, 60.0, -60.0]}}
    out = apply_override(raw, "payload.cable_length=2.5")
    assert raw == {"payload": {"cable_length": 1.0}, "start": {"q_deg": [-50.0, 60.0, -60.0]}}
    assert out["payload"] == {"cable_length": 2.5}
    assert out["payload"] is not raw["payload"]
    assert out["start"] is raw["start"]  # untouched: shared, not copied
    out2 = apply_override(out, "crane.qd_max_deg_s=[5, 5, 5]")  # from the preset's table
    assert out2["crane"]["qd_max_deg_s"] == [5, 5, 5]
    assert "crane" not in out


def test_a_loaded_scenario_shares_no_table_with_its_input_or_the_defaults() -> None:
    from antiswing.planning.scenario import DEFAULTS

    data = {"start": {"q_deg": [-50.0, 60.0, -60.0]}, "crane": {"name": "x", **PAPER_CRANE_TABLE}}
    before = repr(DEFAULTS)
    sc = scenario_from_dict(data)
    sc.raw["start"]["q_deg"][0] = 99.0
    sc.raw["move"]["direction"][0] = 99.0
    sc.raw["crane"]["q_min_deg"][0] = 99.0
    assert data["start"]["q_deg"][0] == -50.0
    assert data["crane"]["q_min_deg"][0] == -180.0
    assert repr(DEFAULTS) == before
    assert scenario_from_dict({}).raw["move"]["direction"] == [-1.0, 2.0, 0.0]


def test_remembered_crane_and_workspace_check_give_what_a_fresh_build_gives() -> None:
    from antiswing.planning.scenario import crane_from_value

    a, b = load_scenario(PAPER), load_scenario(PAPER, ["payload.cable_length=2.0"])
    assert a.crane is b.crane  # the preset built once (a Crane's arrays are read-only)
    fresh = paper_crane()
    for name in ("Slist", "M", "q_min", "q_max", "qd_max", "qdd_max", "link_points"):
        np.testing.assert_array_equal(getattr(a.crane, name), getattr(fresh, name))
    assert crane_from_value(dict(PAPER_CRANE_TABLE)) is crane_from_value(dict(PAPER_CRANE_TABLE))
    other = {**PAPER_CRANE_TABLE, "qd_max_deg_s": [60.0, 120.0, 120.0]}
    assert crane_from_value(other).qd_max[0] == pytest.approx(math.radians(60.0))
    # a line that passed the workspace check does not let a longer one through
    with pytest.raises(UnreachableError, match="outside the workspace"):
        load_scenario(PAPER, ["move.distance=30"])
    with pytest.raises(UnreachableError, match="outside the workspace"):
        load_scenario(PAPER, ["move.distance=30"])  # refused again, not remembered as passed
    assert load_scenario(PAPER).distance == 3.0


def test_a_table_takes_an_inline_table() -> None:
    """Issue 17 part 3.16: ``--set 'payload={cable_length=2}'`` was "unknown key 'payload'".
    Each key of the inline table is set as if given on its own (the others kept)."""
    one = load_scenario(PAPER, ["payload={cable_length=2, damping=0.05}"])
    keys = load_scenario(PAPER, ["payload.cable_length=2", "payload.damping=0.05"])
    assert (one.cable_length, one.damping) == (keys.cable_length, keys.damping) == (2.0, 0.05)
    assert one.payload_mass == keys.payload_mass
    nested = load_scenario(PAPER, ["planner={robust={tolerance=0.2}, method='robust'}"])
    assert (nested.robust.tolerance, nested.method) == (0.2, "robust")
    with pytest.raises(ScenarioError, match=r"unknown key 'payload.cable'; did you mean"):
        load_scenario(PAPER, ["payload={cable=2}"])
    with pytest.raises(ScenarioError, match=r"^'payload' is a table: set one of its keys"):
        load_scenario(PAPER, ["payload=2"])


def test_a_byte_order_mark_starts_a_scenario_file(tmp_path: Path) -> None:
    """Issue 17 part 3.16: a UTF-8 byte-order mark gave "Invalid statement (line 1, col 1)"."""
    p = tmp_path / "paper.toml"
    p.write_bytes(b"\xef\xbb\xbf" + Path(PAPER).read_bytes())
    sc, ref = load_scenario(p), load_scenario(PAPER)
    assert (sc.name, sc.distance, sc.duration, sc.method) == (
        ref.name,
        ref.distance,
        ref.duration,
        ref.method,
    )


def test_a_number_of_too_many_digits_is_refused_in_one_line(tmp_path: Path) -> None:
    """Issue 17 part 3.16: a 5000-digit number gave Python's int_max_str_digits text."""
    p = tmp_path / "big.toml"
    p.write_text(f"[payload]\ncable_length = {'1' * 5000}\n")
    with pytest.raises(ScenarioError, match=r"big.toml' holds a number of more than \d+ digits$"):
        load_scenario(p)
    with pytest.raises(ScenarioError, match=r"^--set value '1+\.\.\.1+' holds a number of more"):
        load_scenario(PAPER, [f"payload.cable_length={'1' * 5000}"])


def test_a_start_just_past_its_limit_is_printed_past_it() -> None:
    """Issue 17 part 3.15: the start's check printed -180.004 deg as "-180.00" against a range
    "[-180.00, 180.00]" (two decimals); now with as many digits as tell them apart."""
    with pytest.raises(
        ScenarioError,
        match=r"^start.q_deg\[0\] = -180.004 is outside joint slew's range \[-180, 180\] deg$",
    ):
        load_scenario(PAPER, ["start.q_deg=[-180.004, 60, -60]"])
