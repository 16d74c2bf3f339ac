"""A self-contained interactive 3-D view (one HTML file, works offline) of a walk.

Built with plotly, whose wheel ships ``plotly.min.js``; the script is embedded in the HTML, so
the file opens in any browser without a network or a server (about 5 MB). Drag to orbit,
scroll to zoom, press Play or drag the slider to step through the walk.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from hexopt.io.atomic import write_atomic
from hexopt.terrain.heightmap import HeightMap
from hexopt.viz.animation import frame_times, interpolate_configurations
from hexopt.viz.data import TrajectoryData
from hexopt.viz.skeleton import Skeleton, SkeletonModel


def _polyline(segments: NDArray[np.float64]) -> tuple[list[float | None], ...]:
    """x, y, z lists of ``[n, 2, 3]`` segments separated by ``None`` (one plotly trace)."""
    xs: list[float | None] = []
    ys: list[float | None] = []
    zs: list[float | None] = []
    for a, b in segments:
        xs += [float(a[0]), float(b[0]), None]
        ys += [float(a[1]), float(b[1]), None]
        zs += [float(a[2]), float(b[2]), None]
    return xs, ys, zs


def _robot_traces(shape: Skeleton, down: NDArray[np.bool_]) -> list[dict[str, Any]]:
    lx, ly, lz = _polyline(shape.links)
    return [
        {
            "type": "scatter3d",
            "mode": "lines",
            "x": shape.base[:, 0],
            "y": shape.base[:, 1],
            "z": shape.base[:, 2],
            "line": {"color": "#222222", "width": 8},
            "name": "base",
        },
        {
            "type": "scatter3d",
            "mode": "lines",
            "x": lx,
            "y": ly,
            "z": lz,
            "line": {"color": "#0072B2", "width": 6},
            "name": "legs",
        },
        {
            "type": "scatter3d",
            "mode": "markers",
            "x": shape.feet[:, 0],
            "y": shape.feet[:, 1],
            "z": shape.feet[:, 2],
            "name": "feet (red: stance)",
            "marker": {
                "size": 4,
                "color": ["#D55E00" if d else "white" for d in down],
                "line": {"color": "#D55E00", "width": 2},
            },
        },
    ]


def build_view3d(
    trajectory: TrajectoryData,
    model: pin.Model,
    foot_frames: Sequence[str],
    *,
    terrain: HeightMap | None = None,
    footholds: NDArray[np.float64] | None = None,
    max_frames: int = 60,
    max_cells: int = 120,
    title: str = "hexopt walk",
) -> Any:
    """Build a plotly figure: terrain surface, footholds, CoM path and the animated stick figure.

    Args:
        trajectory: Trajectory arrays.
        model: Free-flyer Pinocchio model of the robot.
        foot_frames: Foot frame names in the trajectory's foot order.
        terrain: Height map; default the trajectory's.
        footholds: ``[n, 3]`` planned footholds [m] to mark.
        max_frames: Most animation frames.
        max_cells: Terrain surface thinned to at most this many cells a side.
        title: Title shown above the view.

    """
    import plotly.graph_objects as go

    terrain = terrain if terrain is not None else trajectory.terrain
    times = frame_times(trajectory.t, 10.0, max_frames)
    qs = interpolate_configurations(trajectory.t, trajectory.q, times)
    index = np.clip(np.searchsorted(trajectory.t, times), 0, len(trajectory.t) - 1)
    skeleton = SkeletonModel(model, foot_frames)
    shapes = [skeleton(q) for q in qs]
    static: list[Any] = []
    if terrain is not None:
        step = max(1, int(np.ceil(max(terrain.nx, terrain.ny) / max_cells)))
        static.append(
            go.Surface(
                x=terrain.x_coords[::step],
                y=terrain.y_coords[::step],
                z=terrain.heights[::step, ::step],
                colorscale="Earth",
                showscale=False,
                opacity=0.95,
                name="terrain",
                hoverinfo="skip",
            )
        )
    static.append(
        go.Scatter3d(
            x=trajectory.com[:, 0],
            y=trajectory.com[:, 1],
            z=trajectory.com[:, 2],
            mode="lines",
            name="CoM path",
            line={"color": "#00BFFF", "width": 4},
        )
    )
    if footholds is not None and len(footholds):
        f = np.asarray(footholds, dtype=float).reshape(-1, 3)
        static.append(
            go.Scatter3d(
                x=f[:, 0],
                y=f[:, 1],
                z=f[:, 2],
                mode="markers",
                name="planned footholds",
                marker={"size": 2.5, "color": "black"},
            )
        )
    first = _robot_traces(shapes[0], trajectory.contact[index[0]])
    fig = go.Figure(data=static + [go.Scatter3d(**tr) for tr in first])
    moving = list(range(len(static), len(static) + len(first)))
    fig.frames = [
        go.Frame(
            name=f"{s:.2f}",
            traces=moving,
            data=[go.Scatter3d(**tr) for tr in _robot_traces(shape, trajectory.contact[i])],
        )
        for s, shape, i in zip(times, shapes, index)
    ]
    points = np.vstack([trajectory.feet.reshape(-1, 3), trajectory.com])
    lo, hi = points.min(axis=0) - 0.15, points.max(axis=0) + 0.15
    if terrain is not None:
        lo[2] = min(lo[2], float(terrain.heights.min()))
    span = hi - lo
    ratio = span / span[:2].max()
    ratio[2] = max(ratio[2], 0.25)
    slider_steps = [
        {
            "method": "animate",
            "label": fr.name,
            "args": [
                [fr.name],
                {"mode": "immediate", "frame": {"duration": 0}, "transition": {"duration": 0}},
            ],
        }
        for fr in fig.frames
    ]
    fig.update_layout(
        title=title,
        scene={
            "xaxis": {"title": "x [m]", "range": [lo[0], hi[0]]},
            "yaxis": {"title": "y [m]", "range": [lo[1], hi[1]]},
            "zaxis": {"title": "z [m]", "range": [lo[2], hi[2]]},
            "aspectmode": "manual",
            "aspectratio": {"x": ratio[0], "y": ratio[1], "z": ratio[2]},
        },
        margin={"l": 0, "r": 0, "t": 40, "b": 0},
        legend={"x": 0.01, "y": 0.99},
        updatemenus=[
            {
                "type": "buttons",
                "x": 0.05,
                "y": 0.05,
                "showactive": False,
                "buttons": [
                    {
                        "label": "Play",
                        "method": "animate",
                        "args": [
                            None,
                            {"frame": {"duration": 100, "redraw": True}, "fromcurrent": True},
                        ],
                    },
                    {
                        "label": "Pause",
                        "method": "animate",
                        "args": [[None], {"mode": "immediate", "frame": {"duration": 0}}],
                    },
                ],
            }
        ],
        sliders=[
            {
                "steps": slider_steps,
                "x": 0.15,
                "len": 0.8,
                "y": 0.02,
                "currentvalue": {"prefix": "t = ", "suffix": " s"},
            }
        ],
    )
    return fig


def write_view3d(path: str | Path, figure: Any) -> Path:
    """Write a plotly figure to a self-contained HTML file at ``path`` atomically."""

    def write(tmp: Path) -> None:
        figure.write_html(str(tmp), include_plotlyjs=True, full_html=True, auto_play=False)

    return write_atomic(path, write)
