"""Write the lock file: every distribution installed in this Python environment, pinned.

``make lock`` runs it in a fresh venv that holds the newest releases pyproject.toml's ranges
admit (``pip install -e '.[test,bench]'``, pip and setuptools upgraded); the project itself
(antiswing, installed editable) is left out. The file is written whole or not at all.

Run: ``python tools/write_lock.py requirements-lock.txt`` (with the venv's python).
"""

from __future__ import annotations

import os
import platform
import sys
from importlib import metadata
from pathlib import Path

PROJECT = "antiswing"


def pinned() -> list[str]:
    """``name==version`` of every installed distribution but the project, sorted by name."""
    seen: dict[str, str] = {}
    for dist in metadata.distributions():
        name = dist.metadata["Name"]
        if name is None or name.lower() == PROJECT:
            continue
        seen.setdefault(name, dist.version)
    return [f"{n}=={v}" for n, v in sorted(seen.items(), key=lambda kv: kv[0].lower())]


def main(argv: list[str]) -> int:
    if len(argv) != 1:
        print("usage: write_lock.py LOCK_FILE", file=sys.stderr)
        return 2
    target = Path(argv[0])
    header = [
        "# The lock: every distribution `make demo`, `make test` and `make bench` install, pinned.",
        "# pip installs it as a constraints file (Makefile); regenerate with `make lock`.",
        f"# Resolved on Python {platform.python_version()}, {sys.platform} {platform.machine()}.",
    ]
    part = target.with_name(target.name + ".part")
    part.write_text("\n".join([*header, *pinned()]) + "\n")
    os.replace(part, target)
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
