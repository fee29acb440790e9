"""The report's figures and the kinematics they draw."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from antiswing.models.kinematics import crane_points, tcp_position
from antiswing.planning.scenario import Scenario, load_scenario

PAPER = Path(__file__).resolve().parents[3] / "examples" / "paper.toml"


@pytest.fixture(scope="module")
def paper() -> Scenario:
    return load_scenario(PAPER)


def test_crane_points_follow_the_product_of_exponentials(paper: Scenario) -> None:
    crane = paper.crane
    rng = np.random.default_rng(1)
    q = rng.uniform(crane.q_min, crane.q_max, size=(50, crane.n_joints))
    pts = crane_points(crane, q)
    assert pts.shape == (50, crane.n_joints + 1, 3)
    np.testing.assert_allclose(pts[:, -1], tcp_position(crane, q), atol=1e-12)
    # the first joint point lies on the first axis: it does not move
    np.testing.assert_allclose(pts[:, 0], np.broadcast_to(crane.link_points[0], (50, 3)))
    # link lengths are rigid
    lengths = np.linalg.norm(np.diff(pts, axis=1), axis=2)
    home = np.linalg.norm(np.diff(crane_points(crane, np.zeros(crane.n_joints)), axis=0), axis=1)
    np.testing.assert_allclose(lengths, np.broadcast_to(home, lengths.shape), atol=1e-12)
    with pytest.raises(ValueError, match="shape"):
        crane_points(crane, np.zeros(crane.n_joints + 1))


# ----------------------------------------------------------------------------------------------
