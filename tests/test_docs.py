"""The tutorial's notebook cell runs as written (from the repository's root, as a user would)."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]


def test_the_tutorial_api_cell_runs(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    text = (REPO / "docs" / "tutorial.md").read_text()
    cells = re.findall(r"```python\n(.*?)```", text, flags=re.S)
    api = [c for c in cells if "import antiswing" in c]
    assert len(api) == 1
    monkeypatch.chdir(REPO)
    namespace: dict[str, object] = {}
    exec(compile(api[0], "docs/tutorial.md", "exec"), namespace)
    assert namespace["p"].success  # type: ignore[attr-defined]
    out = capsys.readouterr().out.splitlines()
    assert out[0].startswith("True meets the control objective")
    needs = next(line for line in out if line.startswith("exact needs"))
    assert float(needs.split()[2]) > 1.5  # the shortest feasible duration it names
