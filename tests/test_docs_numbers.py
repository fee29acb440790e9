"""docs/kinematics.md shows the numbers that ``tools/kinematics_numbers.py`` computes."""

from __future__ import annotations

import importlib.util
import re
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]


def test_docs_kinematics_numbers_are_current() -> None:
    spec = importlib.util.spec_from_file_location(
        "kinematics_numbers", REPO / "tools" / "kinematics_numbers.py"
    )
    assert spec is not None
    assert spec.loader is not None
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    page = re.sub(r"\s+", " ", (REPO / "docs" / "kinematics.md").read_text())
    rows = mod.numbers()
    assert len(rows) >= 29
    stale = [f"{what}: {value}" for what, value in rows if value not in page]
    assert not stale, "docs/kinematics.md is stale (run tools/kinematics_numbers.py): " + "; ".join(
        stale
    )
