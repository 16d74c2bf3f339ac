"""Pictures of a height map: top view (heights in colour) beside a 3-D surface."""

from __future__ import annotations

import textwrap
from pathlib import Path

import numpy as np

from hexopt.io.atomic import save_figure_atomic
from hexopt.terrain.heightmap import HeightMap

#: The 3-D view is drawn from at most this many grid points per side (subsampled).
SURFACE_POINTS = 120

#: Colour map of heights.
CMAP = "viridis"


def plot_terrain(heightmap: HeightMap, path: str | Path, title: str | None = None) -> Path:
    """Draw ``heightmap`` (top view + 3-D view) to an image file, atomically.

    The top view shows heights [m] in colour on world x, y [m] (the robot's start (0, 0) is
    marked if it is on the map); the 3-D view subsamples the map to at most
    :data:`SURFACE_POINTS` points a side with true x/y proportions and exaggerated z.

    Args:
        heightmap: The terrain.
        path: Output image (``.png``, ``.pdf``, ``.svg``).
        title: Figure title; default: the map's name.

    Returns:
        The path written.

    """
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt
    from matplotlib.ticker import MaxNLocator

    heights = heightmap.heights
    x0, x1, y0, y1 = heightmap.extent
    low, high = float(heights.min()), float(heights.max())
    if high - low < 1e-9:
        low, high = low - 0.01, high + 0.01
    aspect = (x1 - x0) / max(y1 - y0, 1e-9)
    if aspect > 1.6:  # long map: top view above the 3-D view
        fig = plt.figure(figsize=(11.0, min(4.0, 9.0 / aspect) + 5.5), layout="constrained")
        grid = fig.add_gridspec(2, 1, height_ratios=[min(4.0, 9.0 / aspect), 5.0])
        top, surface_slot = fig.add_subplot(grid[0, 0]), grid[1, 0]
    else:
        fig = plt.figure(figsize=(5.0 * max(aspect, 0.6) + 6.5, 5.5), layout="constrained")
        grid = fig.add_gridspec(1, 2, width_ratios=[max(aspect, 0.6), 1.3])
        top, surface_slot = fig.add_subplot(grid[0, 0]), grid[0, 1]
    image = top.imshow(
        heights,
        origin="lower",
        extent=(x0, x1, y0, y1),
        cmap=CMAP,
        vmin=low,
        vmax=high,
        interpolation="nearest",
    )
    if heightmap.contains(0.0, 0.0):
        top.plot(0.0, 0.0, marker="+", color="red", markersize=12, mew=2, label="start (0, 0)")
        top.legend(loc="upper right", fontsize=8)
    top.set(xlabel="x [m]", ylabel="y [m]", title="top view", aspect="equal")
    fig.colorbar(image, ax=top, label="height [m]", shrink=0.85)

    surface = fig.add_subplot(surface_slot, projection="3d")
    step = max(1, int(np.ceil(max(heightmap.shape) / SURFACE_POINTS)))
    X, Y = np.meshgrid(heightmap.x_coords[::step], heightmap.y_coords[::step])
    Z = heights[::step, ::step]
    surface.plot_surface(X, Y, Z, cmap=CMAP, vmin=low, vmax=high, linewidth=0, antialiased=False)
    span = max(x1 - x0, y1 - y0)
    exaggeration = max(1.0, 0.12 * span / (high - low))
    surface.set_box_aspect((x1 - x0, y1 - y0, (high - low) * exaggeration), zoom=1.2)
    surface.set(xlabel="x [m]", ylabel="y [m]", zlabel="z [m]")
    surface.zaxis.set_major_locator(MaxNLocator(3))
    surface.set_title(f"3-D view (z × {exaggeration:.0f})", fontsize=10)
    surface.view_init(elev=35, azim=-115)
    summary = (
        f"{heightmap.ny} × {heightmap.nx} cells, {heightmap.resolution:g} m/cell, "
        f"z ∈ [{heights.min():.3f}, {heights.max():.3f}] m"
    )
    name = title if title is not None else (heightmap.name or "height map")
    fig.suptitle("\n".join(textwrap.wrap(name, 110)) + "\n" + summary, fontsize=9)
    try:
        return save_figure_atomic(fig, path, dpi=110)
    finally:
        plt.close(fig)
