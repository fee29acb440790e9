"""``--out``: an empty name, a control character, a symlink to a folder, a read-only parent
(issue 17 part 3 #16, #20). Each bad one is one line, exit 2, nothing written."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from antiswing.cli import main

PAPER = str(Path(__file__).resolve().parents[1] / "examples" / "paper.toml")
FAST = ["plan", PAPER, "--method", "exact", "--no-figures", "--format", "json"]


def _refused(argv: list[str], capsys: pytest.CaptureFixture[str]) -> str:
    code = main(argv)
    out, err = capsys.readouterr()
    assert code == 2
    assert out == ""
    assert len(err.splitlines()) == 1, err
    return err


@pytest.mark.parametrize(("out", "match"), [("", "empty name"), ("  ", "empty name"),
                                            ("a\nb", "newline"), ("a\tb", "control")])  # fmt: skip
def test_an_empty_or_control_character_out_is_refused(
    out: str, match: str, tmp_path: Path, capsys: pytest.CaptureFixture[str],
    monkeypatch: pytest.MonkeyPatch,
) -> None:  # fmt: skip
    monkeypatch.chdir(tmp_path)
    assert match in _refused([*FAST, "--out", out], capsys)
    assert list(tmp_path.iterdir()) == []  # not even the default out/


def test_out_a_symlink_to_an_empty_folder_writes_there(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    target = tmp_path / "target"
    target.mkdir()
    link = tmp_path / "link"
    link.symlink_to(target)
    assert main([*FAST, "--out", str(link)]) == 0
    assert capsys.readouterr().out.splitlines()[-1].startswith(f"wrote {target}/: ")
    assert link.is_symlink()
    assert sorted(p.name for p in target.iterdir()) == ["metrics.json", "trajectory.json"]


def test_a_sweeps_out_a_symlink_to_an_empty_folder_writes_there(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """The campaigns take --out as the other commands do (a sweep said "exists and is not a
    folder")."""
    target = tmp_path / "target"
    target.mkdir()
    link = tmp_path / "link"
    link.symlink_to(target)
    paper = str(Path(__file__).resolve().parents[1] / "examples" / "paper.toml")
    argv = ["sweep", paper, "--vary", "payload.cable_length=1,2", "--workers", "1"]
    assert main([*argv, "--out", str(link), "--quiet"]) == 0
    assert "results.csv" in {p.name for p in target.iterdir()}
    assert link.is_symlink()


def test_a_read_only_parent_is_named_not_the_temporary(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    ro = tmp_path / "ro"
    ro.mkdir()
    real = os.access
    monkeypatch.setattr(os, "access", lambda p, m: False if Path(p) == ro else real(p, m))
    err = _refused([*FAST, "--out", str(ro / "res")], capsys)
    assert f"cannot write the output {str(ro / 'res')!r}" in err
    assert ".part" not in err
    assert list(ro.iterdir()) == []
