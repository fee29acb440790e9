"""docs/reproduction.md is what `python -m antiswing.campaigns.reproduction` writes today."""

from __future__ import annotations

from pathlib import Path

from antiswing.campaigns.reproduction import build_reproduction

REPO = Path(__file__).resolve().parents[2]


def test_reproduction_page_is_regenerated() -> None:
    page = build_reproduction(str(REPO / "examples" / "paper.toml"))
    on_disk = (REPO / "docs" / "reproduction.md").read_text()
    assert page == on_disk, "docs/reproduction.md is stale: run `make docs`"
    # the page holds the paper's claims beside ours, with verdicts
    for claim in ("r_A = FK", "q_B = IK", "+-45 deg", "learning error", "joint trajectories"):
        assert claim in page
    assert "**disagrees**" in page
