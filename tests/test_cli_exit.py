"""The command line's exit: the heap is frozen before Python's last garbage collections."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]


def test_the_heap_is_frozen_before_the_last_collections() -> None:
    # registered before main(), this atexit call runs after main's (last in, first out)
    code = (
        "import atexit, gc, sys\n"
        "atexit.register(lambda: print('frozen' if gc.get_freeze_count() else 'not frozen'))\n"
        "from antiswing.cli import main\n"
        "sys.exit(main(['fk', '--q-deg', '0', '0', '0']))\n"
    )
    env = os.environ | {"PYTHONPATH": str(REPO / "src")}
    proc = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, env=env, timeout=120
    )
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.splitlines()[-1] == "frozen"
