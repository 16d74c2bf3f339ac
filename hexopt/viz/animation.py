"""An animated GIF of the robot walking: a stick figure from forward kinematics over the terrain."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin
from matplotlib.animation import PillowWriter
from matplotlib.backends.backend_agg import FigureCanvasAgg
from numpy.typing import NDArray

from hexopt.errors import ConfigError
from hexopt.io.atomic import write_atomic
from hexopt.progress import progress_bar
from hexopt.terrain.heightmap import HeightMap
from hexopt.viz.data import TrajectoryData
from hexopt.viz.skeleton import SkeletonModel
from hexopt.viz.style import land_colormap, new_figure, paper_style


def frame_times(t: NDArray[np.float64], fps: float, max_frames: int) -> NDArray[np.float64]:
    """Sample times [s] of the frames: real time at ``fps``, thinned to at most ``max_frames``."""
    if fps <= 0 or max_frames < 2:
        raise ConfigError("fps/max_frames", (fps, max_frames), "need fps > 0 and >= 2 frames")
    n = int(min(max_frames, max(2, np.floor((t[-1] - t[0]) * fps) + 1)))
    return np.linspace(t[0], t[-1], n)


def interpolate_configurations(
    t: NDArray[np.float64], q: NDArray[np.float64], times: NDArray[np.float64]
) -> NDArray[np.float64]:
    """``q`` linearly interpolated at ``times``, base quaternions renormalised."""
    out = np.stack([np.interp(times, t, q[:, j]) for j in range(q.shape[1])], axis=1)
    out[:, 3:7] /= np.linalg.norm(out[:, 3:7], axis=1, keepdims=True)
    return out


def _crop(terrain: HeightMap, box: tuple[float, float, float, float], max_cells: int):  # noqa: ANN202
    x0, x1, y0, y1 = box
    xs, ys = terrain.x_coords, terrain.y_coords
    ix = np.flatnonzero((xs >= x0) & (xs <= x1))
    iy = np.flatnonzero((ys >= y0) & (ys <= y1))
    step = max(1, int(np.ceil(max(len(ix), len(iy)) / max_cells)))
    ix, iy = ix[::step], iy[::step]
    gx, gy = np.meshgrid(xs[ix], ys[iy])
    return gx, gy, terrain.heights[np.ix_(iy, ix)]


def render_animation(
    path: str | Path,
    trajectory: TrajectoryData,
    model: pin.Model,
    foot_frames: Sequence[str],
    *,
    terrain: HeightMap | None = None,
    fps: float = 12.0,
    max_frames: int = 48,
    window: float = 0.9,
    max_cells: int = 90,
    dpi: int = 85,
    progress: bool = True,
) -> Path:
    """Write a GIF of the robot walking over the terrain surface.

    The robot is drawn as a stick figure from Pinocchio forward kinematics of ``model``: the
    base polygon through the hips, links between joint origins, feet as dots (filled red while
    in stance). The camera follows the base inside a ``window`` × ``window`` [m] patch of the
    terrain; the CoM's ground projection is a cross. Frames are sampled in real time at ``fps``
    and thinned to ``max_frames`` (the title then states the speed-up).

    Args:
        path: Output ``.gif``; written atomically.
        trajectory: Trajectory arrays (the dense copy gives smoother motion).
        model: Free-flyer Pinocchio model of the robot.
        foot_frames: Names of the foot frames, in the trajectory's foot order.
        terrain: Height map to draw; default the trajectory's.
        fps: Frames per second of the GIF.
        max_frames: Most frames written.
        window: Side of the terrain patch around the robot [m].
        max_cells: Terrain surface thinned to at most this many cells a side.
        dpi: Resolution of the frames.
        progress: Show a progress bar.

    Raises:
        ConfigError: bad ``fps``/``max_frames``/``window``.

    """
    if window <= 0:
        raise ConfigError("window", window, "must be a positive length in metres")
    terrain = terrain if terrain is not None else trajectory.terrain
    times = frame_times(trajectory.t, fps, max_frames)
    speedup = (trajectory.t[-1] - trajectory.t[0]) / max(len(times) / fps, 1e-9)
    qs = interpolate_configurations(trajectory.t, trajectory.q, times)
    contact = np.array(
        [
            trajectory.contact[np.clip(np.searchsorted(trajectory.t, s), 0, len(trajectory.t) - 1)]
            for s in times
        ]
    )
    skeleton = SkeletonModel(model, foot_frames)
    shapes = [skeleton(q) for q in qs]
    top = max(float(s.base[:, 2].max()) for s in shapes)
    bottom = min(float(s.feet[:, 2].min()) for s in shapes)
    if terrain is not None:
        bottom = min(bottom, float(terrain.heights.min()))
    with paper_style():
        fig = new_figure(5.0, 3.8)
        FigureCanvasAgg(fig)
        ax = fig.add_subplot(projection="3d")
        ax.view_init(elev=24, azim=-58)
        half = window / 2
        ax.set_box_aspect((1.0, 1.0, max((top - bottom) / window, 0.2)), zoom=1.25)
        engine: Any = fig.get_layout_engine()
        if engine is not None:
            engine.set(w_pad=0, h_pad=0)
        ax.set_xlabel("x [m]", labelpad=-6)
        ax.set_ylabel("y [m]", labelpad=-6)
        ax.set_zlabel("z [m]", labelpad=-6)
        ax.tick_params(pad=-3, labelsize=6)
        (base_line,) = ax.plot([], [], [], color="#222222", lw=2.0, zorder=10)
        link_lines = [
            ax.plot([], [], [], color="#0072B2", lw=1.8, zorder=10)[0]
            for _ in range(len(shapes[0].links))
        ]
        (feet_down,) = ax.plot([], [], [], ls="none", marker="o", ms=4, color="#D55E00", zorder=11)
        (feet_up,) = ax.plot(
            [], [], [], ls="none", marker="o", ms=4, mfc="white", mec="#D55E00", zorder=11
        )
        (com_mark,) = ax.plot([], [], [], ls="none", marker="x", ms=5, color="black", zorder=11)
        if terrain is not None:
            path_x, path_y = qs[:, 0], qs[:, 1]
            region = (
                path_x.min() - half,
                path_x.max() + half,
                path_y.min() - half,
                path_y.max() + half,
            )
            gx, gy, gz = _crop(terrain, region, max_cells)
            ax.plot_surface(
                gx,
                gy,
                gz,
                cmap=land_colormap(),
                linewidth=0,
                antialiased=False,
                alpha=0.85,
                zorder=1,
                axlim_clip=True,
                vmin=float(terrain.heights.min()),
                vmax=float(terrain.heights.max()) + 0.05,
            )
        writer = PillowWriter(fps=max(1, round(fps)))

        def write(tmp: Path) -> None:
            with writer.saving(fig, str(tmp), dpi):
                frames = progress_bar(
                    range(len(times)),
                    desc="animation",
                    unit="frame",
                    disable=not progress,
                    leave=False,
                )
                for k in frames:
                    shape = shapes[k]
                    cx, cy = qs[k, 0], qs[k, 1]
                    box = (cx - half, cx + half, cy - half, cy + half)
                    base_line.set_data_3d(shape.base[:, 0], shape.base[:, 1], shape.base[:, 2])
                    for line, (a, b) in zip(link_lines, shape.links):
                        line.set_data_3d([a[0], b[0]], [a[1], b[1]], [a[2], b[2]])
                    down = contact[k]
                    feet_down.set_data_3d(*shape.feet[down].T)
                    feet_up.set_data_3d(*shape.feet[~down].T)
                    ground = bottom
                    if terrain is not None and terrain.contains(cx, cy):
                        ground = float(terrain.height(cx, cy))
                    com = (
                        np.interp(times[k], trajectory.t, trajectory.com[:, 0]),
                        np.interp(times[k], trajectory.t, trajectory.com[:, 1]),
                    )
                    com_mark.set_data_3d([com[0]], [com[1]], [ground])
                    ax.set_xlim(*box[:2])
                    ax.set_ylim(*box[2:])
                    ax.set_zlim(bottom, top + 0.02)
                    ax.set_title(
                        f"t = {times[k]:.2f} s" + (f"  (×{speedup:.1f})" if speedup > 1.05 else "")
                    )
                    writer.grab_frame()
                    if k == 0:  # the layout of the first frame for all: a steady picture, and
                        fig.set_layout_engine("none")  # 3-D axes drawn once a frame, not twice

        result = write_atomic(path, write)
    return result
