"""MuJoCo rendering: offscreen frames and the mp4 video."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest
from mujoco_cases import paper_move as _paper_move

import antiswing
import antiswing.simulation.mujoco as mb


def test_render_video_without_imageio_says_what_is_missing(
    monkeypatch: pytest.MonkeyPatch, tmp_path: Path
) -> None:
    crane, jt, u, _ = _paper_move(duration=0.2)
    res = mb.simulate(
        crane, jt.t, jt.q, jt.qd, jt.qdd, cable_length=1.0, line_direction=u, settle_time=0.0
    )
    monkeypatch.setitem(sys.modules, "imageio", None)
    monkeypatch.setitem(sys.modules, "imageio.v2", None)
    with pytest.raises(mb.RenderingUnavailableError, match="imageio"):
        mb.render_video(crane, res, tmp_path / "move.mp4")


_RENDER_SCRIPT = """
import os
import subprocess
import sys
import numpy as np
import antiswing.simulation.mujoco as mb
from antiswing.models.cranes import paper_crane
crane = paper_crane()
q = np.tile(np.radians([-50.0, 60.0, -60.0]), (2, 1))
res = mb.simulate(crane, [0.0, 0.1], q, 0 * q, 0 * q, cable_length=1.0,
                  line_direction=[1, 0, 0], settle_time=0.0, theta0=0.3)
try:
    frames = np.stack(list(mb.render_frames(crane, res, fps=10, width=160, height=120)))
except mb.RenderingUnavailableError as exc:
    print(exc)
    sys.exit(3)
assert frames.shape == (2, 120, 160, 3), frames.shape
assert frames.dtype == np.uint8
assert frames.std() > 10.0  # not a blank image
if len(sys.argv) > 1:  # also an mp4 of two results, one after the other
    import imageio.v2 as imageio
    out = mb.render_video(crane, [res, res], sys.argv[1], fps=10, width=160, height=120)
    n = imageio.get_reader(str(out)).count_frames()
    assert n == 4, n
    assert not list(out.parent.glob(".*part*")), "no temporary file left"
"""


def test_render_frames_and_video_offscreen(tmp_path: Path) -> None:
    """Offscreen frames and an mp4 with MUJOCO_GL=egl, in a subprocess (the backend is fixed at
    import); skipped, saying why, where no EGL exists."""
    env = {**os.environ, "MUJOCO_GL": "egl"}
    env["PYTHONPATH"] = os.pathsep.join(
        [str(Path(antiswing.__file__).parents[1]), env.get("PYTHONPATH", "")]
    )
    proc = subprocess.run(
        [sys.executable, "-c", _RENDER_SCRIPT, str(tmp_path / "move.mp4")],
        env=env,
        capture_output=True,
        text=True,
        timeout=60,
        check=False,
    )
    if proc.returncode == 3:
        pytest.skip(f"no EGL here: {proc.stdout.strip()}")
    assert proc.returncode == 0, proc.stderr
