"""Fixtures of the report tests: the paper's scenario, its MuJoCo check and its page."""

from __future__ import annotations

from pathlib import Path

import pytest

from antiswing.checks.validation import ValidationResult, validate
from antiswing.outputs.report import build_report
from antiswing.planning.planner import plan
from antiswing.planning.scenario import Scenario, load_scenario

PAPER = Path(__file__).resolve().parents[3] / "examples" / "paper.toml"


@pytest.fixture(scope="session")
def paper() -> Scenario:
    return load_scenario(PAPER)


@pytest.fixture(scope="session")
def paper_validation(paper: Scenario) -> ValidationResult:
    """MuJoCo check of the scenario's own method (paper), the one the report shows."""
    return validate(plan(paper))


@pytest.fixture(scope="session")
def page(paper: Scenario, paper_validation: ValidationResult) -> str:
    return build_report(paper, validation=paper_validation)
