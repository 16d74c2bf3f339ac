"""A GIF of a replay: MuJoCo's own offscreen renderer when a GL backend exists, else matplotlib.

MuJoCo renders offscreen through EGL (``MUJOCO_GL=egl``, set by :mod:`hexopt.sim.model` unless
the environment says otherwise) or OSMesa. Where neither works, the GIF is hexopt's
matplotlib stick figure (:func:`hexopt.viz.animation.render_animation`) of the simulated
states. :func:`render_replay_video` says which one it made.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import mujoco
import numpy as np

from hexopt.io.atomic import write_atomic
from hexopt.sim.model import SimModel

FPS = 12.0
MAX_FRAMES = 90
SIZE = (320, 480)  # (height, width) [px]
#: Multisample anti-aliasing off: under the 256-colour GIF palette the edges look the same, and
#: on a software GL (EGL without a GPU) a frame takes 88 ms instead of 136 ms.
OFFSCREEN_SAMPLES = 0


def _frame_indices(t: np.ndarray, fps: float, max_frames: int) -> np.ndarray:
    n = int(min(max_frames, max(2, (t[-1] - t[0]) * fps + 1)))
    return np.unique(np.searchsorted(t, np.linspace(t[0], t[-1], n)).clip(0, len(t) - 1))


def _mujoco_frames(sim: SimModel, result: Any, indices: np.ndarray) -> list[Any]:
    from PIL import Image

    height, width = SIZE
    quality = sim.model.vis.quality
    samples, quality.offsamples = quality.offsamples, OFFSCREEN_SAMPLES
    try:
        renderer = mujoco.Renderer(sim.model, height=height, width=width)
    finally:
        quality.offsamples = samples
    try:
        data = sim.make_data()
        camera = mujoco.MjvCamera()
        camera.distance, camera.elevation, camera.azimuth = 1.4, -25.0, 135.0
        frames = []
        for k in indices:
            sim.set_state(data, result.q[k], result.v[k])
            camera.lookat[:] = data.xpos[sim.base_body]
            renderer.update_scene(data, camera)
            frames.append(Image.fromarray(renderer.render()))
        return frames
    finally:
        renderer.close()


def render_replay_video(path: str | Path, sim: SimModel, result: Any) -> str:
    """Write ``path`` (a GIF of the simulated walk); return ``"mujoco"`` or ``"matplotlib"``."""
    indices = _frame_indices(result.t, FPS, MAX_FRAMES)
    speedup = max(1.0, (result.t[-1] - result.t[0]) / max(len(indices) / FPS, 1e-9))
    try:
        frames = _mujoco_frames(sim, result, indices)
    except Exception:  # no EGL/OSMesa: MuJoCo raises a plain Exception from its GL context
        frames = None
    if frames:
        duration_ms = int(1000 / FPS)

        def write(tmp: Path) -> None:
            frames[0].save(
                tmp, format="GIF", save_all=True, append_images=frames[1:], duration=duration_ms,
                loop=0, comment=f"hexopt MuJoCo replay, {speedup:.1f}x real time".encode(),
            )  # fmt: skip

        write_atomic(path, write)
        return "mujoco"
    _matplotlib_video(path, sim, result)
    return "matplotlib"


def _matplotlib_video(path: str | Path, sim: SimModel, result: Any) -> None:
    from hexopt.viz.animation import render_animation
    from hexopt.viz.data import TrajectoryData

    robot = sim.robot
    com = np.array([robot.com(q) for q in result.q])
    data = TrajectoryData(
        t=result.t, q=result.q, v=result.v, tau=result.tau, forces=result.forces,
        contact=result.touching, feet=result.feet, com=com,
        joint_names=tuple(robot.joint_names), foot_names=tuple(robot.foot_frames),
        mu=float(robot.mu), terrain=sim.terrain,
    )  # fmt: skip
    render_animation(
        path, data, robot.model, robot.foot_frames, terrain=sim.terrain, fps=FPS,
        max_frames=MAX_FRAMES, progress=False,
    )  # fmt: skip
