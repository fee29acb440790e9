"""The environment `make test` built is exactly the lock's (requirements-lock.txt; README, "The
lock").

Every distribution installed beside antiswing is pinned in the lock at the version installed,
and the lock names nothing this environment lacks (the lock is resolved for
``.[test,bench]``, which is what `make test` and `make bench` install). Skipped where the
package was installed otherwise (`pip install .` into an environment of the user's own).
"""

from __future__ import annotations

import re
import sys
from importlib import metadata
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
LOCK = REPO / "requirements-lock.txt"


def _canonical(name: str) -> str:
    return re.sub(r"[-_.]+", "-", name).lower()


def _locked() -> dict[str, str]:
    pins: dict[str, str] = {}
    for line in LOCK.read_text().splitlines():
        line = line.strip()
        if not line or line.startswith("#"):
            continue
        name, sep, version = line.partition("==")
        assert sep, f"{LOCK.name}: {line!r} is not name==version"
        pins[_canonical(name)] = version
    return pins


def _installed() -> dict[str, str]:
    out: dict[str, str] = {}
    for dist in metadata.distributions():
        name = dist.metadata["Name"]
        if name is not None and _canonical(name) != "antiswing":
            out.setdefault(_canonical(name), dist.version)
    return out


def test_lock_pins_every_line_once() -> None:
    names = [
        _canonical(line.partition("==")[0])
        for line in LOCK.read_text().splitlines()
        if line.strip() and not line.startswith("#")
    ]
    assert len(names) == len(set(names))
    assert {"numpy", "scipy", "mypy", "pip", "setuptools"} <= set(names)


@pytest.mark.skipif(
    Path(sys.prefix).resolve() != (REPO / ".venv").resolve(),
    reason="not the project's own .venv (make test builds it from the lock)",
)
def test_environment_is_exactly_the_lock() -> None:
    locked, installed = _locked(), _installed()
    wrong = {n: (v, locked.get(n)) for n, v in installed.items() if locked.get(n) != v}
    assert not wrong, f"installed (version, locked version) off the lock: {wrong}"
    missing = sorted(set(locked) - set(installed))
    assert not missing, f"locked but not installed: {missing}"
