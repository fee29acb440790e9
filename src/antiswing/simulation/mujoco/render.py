"""Offscreen rendering of a simulated move (``MUJOCO_GL=egl`` or ``osmesa``) and its mp4 video
(with the optional ``imageio``).
"""

from __future__ import annotations

import math
import os
from collections.abc import Generator, Sequence
from pathlib import Path
from typing import Any, cast

import mujoco
import numpy as np
from numpy.typing import NDArray

from antiswing.errors import AntiswingError
from antiswing.models.kinematics import Crane
from antiswing.simulation.mujoco.model import PAYLOAD_JOINT, build_mjcf, load_model
from antiswing.simulation.mujoco.run import MultibodyResult

__all__ = ["RenderingUnavailableError", "render_frames", "render_video"]


class RenderingUnavailableError(AntiswingError, RuntimeError):
    """Offscreen rendering is not possible here: no OpenGL backend, or no ``imageio``.

    An :class:`~antiswing.errors.AntiswingError`, so the CLI reports it in one line (exit 2).
    """


def render_frames(
    crane: Crane,
    result: MultibodyResult,
    *,
    fps: float = 30.0,
    width: int = 640,
    height: int = 480,
    camera: str = "overview",
    until: float | None = None,
) -> Generator[NDArray[np.uint8], None, None]:
    """Render the frames of a simulated move offscreen, one every ``1 / fps`` seconds.

    Needs an offscreen OpenGL backend: set the environment variable ``MUJOCO_GL=egl`` (GPU or
    Mesa EGL) or ``MUJOCO_GL=osmesa`` (software) before Python imports ``mujoco``.

    Parameters
    ----------
    crane : Crane
        The crane ``result`` was simulated with.
    result : MultibodyResult
    fps : float
        Frames per second; each frame shows the nearest simulation sample at or after its time.
    width, height : int
        Frame size, pixels (at most 1280 x 720).
    camera : str
        Name of the MJCF camera.
    until : float, optional
        Last time to render, s (default: the whole result).

    Yields
    ------
    ndarray of uint8, shape (height, width, 3)
        RGB frames.

    Raises
    ------
    RenderingUnavailableError
        If no OpenGL context can be created (raised before the first frame).
    """
    if not (0 < width <= 1280 and 0 < height <= 720):
        raise ValueError(f"frame size must be at most 1280 x 720, got {width} x {height}")
    if not (math.isfinite(fps) and fps > 0):
        raise ValueError(f"fps must be > 0, got {fps}")
    model = load_model(
        build_mjcf(
            crane,
            cable_length=result.cable_length_m,
            payload_mass=result.payload_mass_kg,
            damping_ratio=result.damping_ratio,
            payload_radius=result.payload_radius_m,
            timestep=result.timestep_s,
        )
    )
    data = mujoco.MjData(model)
    try:
        renderer = mujoco.Renderer(model, height=height, width=width)
    except Exception as exc:
        backend = os.environ.get("MUJOCO_GL", "<unset>")
        raise RenderingUnavailableError(
            f"no OpenGL context for offscreen rendering (MUJOCO_GL={backend}): set "
            f"MUJOCO_GL=egl or MUJOCO_GL=osmesa before importing mujoco ({exc})"
        ) from exc
    return _frames(crane, result, model, data, renderer, fps, camera, until)


def _frames(
    crane: Crane,
    result: MultibodyResult,
    model: mujoco.MjModel,
    data: mujoco.MjData,
    renderer: mujoco.Renderer,
    fps: float,
    camera: str,
    until: float | None,
) -> Generator[NDArray[np.uint8], None, None]:
    qadr = [int(model.joint(nm).qposadr[0]) for nm in crane.joint_names]
    pq = int(model.joint(PAYLOAD_JOINT).qposadr[0])
    t_end = float(result.t[-1]) if until is None else min(float(result.t[-1]), until)
    times = np.arange(result.t[0], t_end + 1e-12, 1.0 / fps)
    idx = np.clip(np.searchsorted(result.t, times - 1e-9), 0, result.t.size - 1)
    try:
        for i in idx:
            data.qpos[qadr] = result.q[i]
            data.qpos[pq : pq + 4] = result.payload_quat[i]
            mujoco.mj_forward(model, data)
            renderer.update_scene(data, camera=camera)
            yield np.asarray(renderer.render(), dtype=np.uint8)
    finally:
        renderer.close()


def render_video(
    crane: Crane,
    result: MultibodyResult | Sequence[MultibodyResult],
    path: str | os.PathLike[str],
    *,
    fps: float = 30.0,
    width: int = 640,
    height: int = 480,
    camera: str = "overview",
    tail: float | None = None,
) -> Path:
    """Write an mp4 of simulated moves, one after the other: the crane and its swinging payload.

    Needs an offscreen OpenGL backend (see :func:`render_frames`) and ``imageio`` with its ffmpeg
    plugin (``pip install imageio imageio-ffmpeg``). Software EGL renders ~5 frames/s at
    640 x 480, so a 5 s move at 30 fps takes about 30 s.

    Parameters
    ----------
    crane : Crane
        The crane ``result`` was simulated with.
    result : MultibodyResult or sequence of them
        Several results (e.g. without and with antiswing) play one after the other.
    path : str or path-like
        Output file, ``.mp4``; written to a temporary name first, then renamed.
    fps, width, height, camera
        As in :func:`render_frames`.
    tail : float, optional
        Seconds shown after each result's motion end (default: all of it).

    Returns
    -------
    Path
        ``path``.

    Raises
    ------
    RenderingUnavailableError
        If ``imageio`` (or its ffmpeg plugin) is missing or no OpenGL context can be created.
    """
    try:
        import imageio.v2 as imageio  # optional dependency, imported only here
    except ImportError as exc:
        raise RenderingUnavailableError(
            "render_video needs imageio to write the mp4: pip install imageio imageio-ffmpeg"
        ) from exc
    results = [result] if isinstance(result, MultibodyResult) else list(result)
    out = Path(path)
    tmp = out.with_name(f".{out.stem}.part{out.suffix}")
    try:
        writer = cast(Any, imageio).get_writer(str(tmp), fps=fps, macro_block_size=1)
    except Exception as exc:
        raise RenderingUnavailableError(
            f"imageio cannot write {out.name}; install its ffmpeg plugin: "
            f"pip install imageio-ffmpeg ({exc})"
        ) from exc
    try:
        for res in results:
            until = None if tail is None else res.motion_end_s + tail
            frames = render_frames(
                crane, res, fps=fps, width=width, height=height, camera=camera, until=until
            )
            try:
                for frame in frames:
                    writer.append_data(frame)
            finally:
                frames.close()
        writer.close()
        tmp.replace(out)
    except BaseException:
        writer.close()
        tmp.unlink(missing_ok=True)
        raise
    return out
