"""Tests of antiswing.planning.control: the closed loop's ``[control]`` keys and their messages."""

from __future__ import annotations

from pathlib import Path

import numpy as np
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


@pytest.mark.parametrize("cable_length", [0.5, 1.0, 8.0, 60.0])
def test_the_loop_gain_is_scipys_pole_placement(cable_length: float) -> None:
    """Ackermann's formula (control.single_input_gain) against scipy.signal.place_poles on the
    loop's own system, and the closed loop's eigenvalues at the poles asked for."""
    from scipy.signal import place_poles

    from antiswing.planning.control import LOOP_POLES, single_input_gain

    g, l = 9.81, cable_length
    A = np.array([[0, 1, 0, 0], [0, 0, 0, 0], [0, 0, 0, 1], [0, 0, -g / l, 0]], dtype=float)
    B = np.array([[0.0], [1.0], [0.0], [-1.0 / l]])
    poles = -np.sqrt(g / l) * np.array(LOOP_POLES)
    K = single_input_gain(A, B, poles)
    want = place_poles(A, B, poles).gain_matrix[0]
    np.testing.assert_allclose(K, want, rtol=1e-9, atol=1e-12 * np.abs(want).max())
    eig = np.sort(np.linalg.eigvals(A - B @ K[None, :]).real)
    np.testing.assert_allclose(eig, np.sort(poles), rtol=1e-7)


def test_an_uncontrollable_pair_has_no_gain() -> None:
    from antiswing.planning.control import single_input_gain

    A = np.diag([1.0, 2.0])
    with pytest.raises(ValueError, match="not controllable"):
        single_input_gain(A, np.array([[1.0], [0.0]]), np.array([-1.0, -2.0]))
