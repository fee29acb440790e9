"""Tests of antiswing.planning.control: the closed loop's ``[control]`` keys and their messages."""

from __future__ import annotations

from pathlib import Path

import pytest

from antiswing.errors import ScenarioError
from antiswing.planning.control import control_settings
from antiswing.planning.scenario import load_scenario

PAPER = str(Path(__file__).resolve().parents[2] / "examples" / "paper.toml")


@pytest.mark.parametrize(
    ("override", "match"),
    [
        # issue 17 part 3.15: the bound and the value were printed in radians (0..0.174533,
        # got 0.87266) for a key in degrees
        ("control.noise.motion_deg=50", r"^control.noise.motion_deg must be in 0..10 deg, got 50$"),
        ("control.noise.swing_deg=12", r"^control.noise.swing_deg must be in 0..10 deg, got 12$"),
        ("control.noise.motion_m=2", r"^control.noise.motion_m must be in 0..1 m, got 2$"),
        ("control.latency_s=-1", r"^control.latency_s must be in 0..1 s, got -1$"),
        # issue 17 part 3.11: 1e-300 Hz was accepted (a 300-digit number of steps)
        ("control.rate_hz=1e-300", r"^control.rate_hz must be in 1..2000 Hz, got 1e-300$"),
        # the seed's real bound was hidden ("must be an integer >= 0" for 10^20)
        (
            "control.noise.seed=100000000000000000000",
            r"^control.noise.seed must be an integer in 0..9223372036854775807 \(2\^63 - 1\), "
            r"got 100000000000000000000$",
        ),
    ],
)
def test_control_messages_say_the_keys_units_and_bounds(override: str, match: str) -> None:
    with pytest.raises(ScenarioError, match=match):
        load_scenario(PAPER, [override])


def test_the_largest_noise_and_seed_are_accepted() -> None:
    """The bounds printed are the bounds: 10 deg and 2^63 - 1 load."""
    sc = load_scenario(PAPER, ["control.noise.motion_deg=10", "control.noise.swing_deg=10"])
    cs = control_settings(sc.raw)
    assert cs.noise_motion_rad == cs.noise_swing_rad
    raw = load_scenario(PAPER, [f"control.noise.seed={2**63 - 1}"]).raw
    assert control_settings(raw).seed == 2**63 - 1
