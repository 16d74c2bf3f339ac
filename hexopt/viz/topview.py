"""Top view of a plan: terrain, cost map, numbered footholds, CoM path, support polygons."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Polygon
from numpy.typing import NDArray
from scipy.spatial import ConvexHull, QhullError

from hexopt.footsteps.plan import FootstepPlan
from hexopt.terrain.heightmap import HeightMap
from hexopt.viz.data import TrajectoryData
from hexopt.viz.style import land_colormap, leg_colours, new_figure, paper_style, save_figure


def support_polygon(points: NDArray[np.float64]) -> NDArray[np.float64]:
    """Counter-clockwise convex hull ``[m, 2]`` of ``[n, 2+]`` stance feet (x, y) [m].

    Fewer than three points, or collinear ones, give the points themselves (a segment).
    """
    xy = np.asarray(points, dtype=float)[:, :2]
    if len(xy) < 3:
        return xy
    try:
        hull = ConvexHull(xy)
    except QhullError:
        return xy
    return xy[hull.vertices]


def polygon_phases(plan: FootstepPlan, max_polygons: int) -> list[int]:
    """Phases whose support polygon is drawn: swing phases, thinned evenly to ``max_polygons``."""
    swings = [k for k, phase in enumerate(plan.phases) if phase.swing_legs]
    if len(swings) <= max_polygons:
        return swings
    picks = np.unique(np.round(np.linspace(0, len(swings) - 1, max_polygons)).astype(int))
    return [swings[i] for i in picks]


def _draw_plan(
    ax: Axes, plan: FootstepPlan, colours: list[Any], numbers: bool, max_polygons: int
) -> None:
    legs = plan.leg_names
    for k in polygon_phases(plan, max_polygons):
        phase = plan.phases[k]
        before = plan.footholds_before(k)
        stance = [i for i, leg in enumerate(legs) if leg not in phase.swing_legs]
        if len(stance) >= 2:
            hull = support_polygon(before[stance])
            ax.add_patch(
                Polygon(
                    hull,
                    closed=True,
                    facecolor="none",
                    edgecolor="0.1",
                    alpha=0.55,
                    linewidth=0.6,
                    zorder=2,
                )
            )
    initial = np.asarray(plan.initial_footholds)
    for i in range(len(legs)):
        ax.plot(*initial[i, :2], marker="o", ms=4.5, mfc="none", mec=colours[i], mew=1.0, zorder=4)
    for k, phase in enumerate(plan.phases):
        for leg in phase.swing_legs:
            i = legs.index(leg)
            x, y = phase.footholds[i, :2]
            ax.plot(x, y, marker="o", ms=4.5, color=colours[i], mec="black", mew=0.4, zorder=5)
            if numbers:
                ax.annotate(
                    str(k + 1),
                    (x, y),
                    xytext=(2.5, 2.5),
                    textcoords="offset points",
                    fontsize=5.5,
                    color="black",
                    zorder=6,
                    bbox={"boxstyle": "round,pad=0.1", "fc": "white", "ec": "none", "alpha": 0.7},
                )
    body = np.array([plan.initial_body.position] + [p.body.position for p in plan.phases])
    ax.plot(body[:, 0], body[:, 1], ls="none", marker="+", ms=4, color="black", zorder=5)


def _draw_panel(
    ax: Axes,
    image: NDArray[np.float64],
    terrain: HeightMap,
    cmap: Any,
    label: str,
    vmin: float | None,
    vmax: float | None,
) -> Any:
    x0, x1, y0, y1 = terrain.extent
    half = terrain.resolution / 2
    im = ax.imshow(
        image,
        origin="lower",
        extent=(x0 - half, x1 + half, y0 - half, y1 + half),
        cmap=cmap,
        vmin=vmin,
        vmax=vmax,
        interpolation="nearest",
        zorder=1,
    )
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_aspect("equal")
    ax.grid(False)
    ax.set_title(label)
    return im


def view_box(
    terrain: HeightMap,
    plan: FootstepPlan | None,
    trajectory: TrajectoryData | None,
    goal: tuple[float, float] | None,
    zoom: float | None,
) -> tuple[float, float, float, float]:
    """``(x0, x1, y0, y1)`` [m] around everything drawn, ``zoom`` [m] wider, within the map."""
    extent = terrain.extent
    points = []
    if plan is not None:
        points += [np.asarray(plan.initial_footholds)[:, :2]]
        points += [np.asarray(p.footholds)[:, :2] for p in plan.phases]
    if trajectory is not None:
        points.append(trajectory.com[:, :2])
    if goal is not None:
        points.append(np.asarray(goal, dtype=float).reshape(1, 2))
    if zoom is None or not points:
        return extent
    xy = np.vstack(points)
    lo, hi = xy.min(axis=0) - zoom, xy.max(axis=0) + zoom
    return (
        max(extent[0], float(lo[0])),
        min(extent[1], float(hi[0])),
        max(extent[2], float(lo[1])),
        min(extent[3], float(hi[1])),
    )


def plot_top_view(
    terrain: HeightMap,
    *,
    plan: FootstepPlan | None = None,
    costmap: NDArray[np.float64] | None = None,
    trajectory: TrajectoryData | None = None,
    goal: tuple[float, float] | None = None,
    numbers: bool = True,
    max_polygons: int = 8,
    zoom: float | None = 0.25,
    title: str | None = None,
) -> Figure:
    """Terrain (and cost map) seen from above with the plan drawn over it.

    Args:
        terrain: Height map; drawn in cm relative to its lowest point.
        plan: Footstep plan: each new foothold is a filled dot in its leg's colour numbered by
            the phase (1-based) that places it; initial footholds are hollow; the support
            polygon of the stance feet of (up to ``max_polygons``) swing phases is a grey
            outline; ``+`` marks the planned base position at the end of each phase.
        costmap: ``[ny, nx]`` foothold cost (0 good … 1 bad) on the terrain's grid; when given
            it gets a panel of its own with the same overlay.
        trajectory: Optimised trajectory: its CoM path is drawn as a line.
        goal: Goal position (x, y) [m], drawn as a star.
        numbers: Write the step numbers next to the footholds.
        max_polygons: Most support polygons drawn (evenly spread over the swing phases), so
            long plans stay readable.
        zoom: Show only the plan's footholds, CoM path and goal plus this margin [m] (inside
            the map); None shows the whole map.
        title: Figure title.

    """
    with paper_style():
        x0, x1, y0, y1 = view_box(terrain, plan, trajectory, goal, zoom)
        wide = (x1 - x0) / max(y1 - y0, 1e-9) > 1.6
        panels = 1 if costmap is None else 2
        rows, cols = (panels, 1) if wide else (1, panels)
        aspect = (y1 - y0) / max(x1 - x0, 1e-9)
        width = 7.0 if wide else 3.6 * panels
        height = (width * aspect + 0.8) * rows if wide else 3.6 * aspect + 1.0
        fig = new_figure(width, max(height, 2.5))
        axes = fig.subplots(rows, cols, squeeze=False).ravel()
        heights_cm = (terrain.heights - terrain.heights.min()) * 100
        top = max(float(heights_cm.max()), 1.0)
        layers = [(heights_cm, land_colormap(), "terrain height [cm]", 0.0, top)]
        if costmap is not None:
            layers.append((np.asarray(costmap, dtype=float), "magma_r", "foothold cost", 0.0, 1.0))
        legs = plan.leg_names if plan is not None else ()
        colours = leg_colours(len(legs))
        for ax, (image, cmap, label, vmin, vmax) in zip(axes, layers):
            im = _draw_panel(ax, image, terrain, cmap, label, vmin, vmax)
            fig.colorbar(im, ax=ax, shrink=0.85, pad=0.01, label=label)
            if plan is not None:
                _draw_plan(ax, plan, colours, numbers, max_polygons)
            if trajectory is not None:
                ax.plot(
                    trajectory.com[:, 0], trajectory.com[:, 1], color="#00BFFF", lw=1.3, zorder=4
                )
            if goal is not None:
                ax.plot(*goal, marker="*", ms=10, color="gold", mec="black", mew=0.6, zorder=6)
            ax.set_xlim(x0, x1)
            ax.set_ylim(y0, y1)
        handles = [
            Line2D([], [], ls="none", marker="o", color=c, mec="black", mew=0.4, label=leg)
            for leg, c in zip(legs, colours)
        ]
        if trajectory is not None:
            handles.append(Line2D([], [], color="#00BFFF", label="CoM path"))
        if plan is not None:
            handles.append(
                Line2D([], [], ls="none", marker="+", color="black", label="planned base")
            )
            handles.append(
                Line2D(
                    [], [], ls="none", marker="o", mfc="none", mec="grey", label="initial foothold"
                )
            )
        if handles:
            fig.legend(
                handles=handles,
                loc="outside lower center",
                ncols=min(len(handles), 5),
                frameon=False,
            )
        if title:
            fig.suptitle(title)
        return fig


def save_top_view(path: str | Path, terrain: HeightMap, **kwargs: Any) -> Path:
    """Draw :func:`plot_top_view` and write it to ``path`` atomically."""
    return save_figure(plot_top_view(terrain, **kwargs), path)
