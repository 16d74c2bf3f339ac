"""Pictures of foothold costs: terrain beside its cost map, and several models side by side."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from hexopt.io.atomic import save_figure_atomic
from hexopt.learning.costmap import CostMap

COST_CMAP = "RdYlGn_r"  # green = good (0), red = bad (1)
HEIGHT_CMAP = "viridis"


def _pyplot() -> Any:
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    return plt


def _cost_image(ax: Any, cm: CostMap, title: str) -> Any:
    x0, x1, y0, y1 = cm.terrain.extent
    shown = np.ma.masked_where(~cm.valid, cm.cost)
    cmap = _pyplot().get_cmap(COST_CMAP).with_extremes(bad="0.75")  # invalid cells: grey
    image = ax.imshow(
        shown,
        origin="lower",
        extent=(x0, x1, y0, y1),
        cmap=cmap,
        vmin=0.0,
        vmax=1.0,
        interpolation="nearest",
    )
    ax.set(xlabel="x [m]", ylabel="y [m]", title=title, aspect="equal")
    return image


def plot_costmap(cm: CostMap, path: str | Path, title: str | None = None) -> Path:
    """Draw the terrain (heights) beside its cost map (grey: no whole patch), atomically.

    Args:
        cm: The cost map.
        path: Output image (``.png``, ``.pdf``, ``.svg``).
        title: Figure title; default: terrain and model names.

    Returns:
        The path written.

    """
    plt = _pyplot()
    hm = cm.terrain
    x0, x1, y0, y1 = hm.extent
    aspect = (x1 - x0) / max(y1 - y0, 1e-9)
    stacked = aspect > 1.6
    figsize = (
        (10.0, 2 * 10.0 / aspect / 1.6 + 1.5) if stacked else (12.0, 12.0 / 2.4 / aspect + 1.2)
    )
    fig, axes = plt.subplots(
        2 if stacked else 1, 1 if stacked else 2, figsize=figsize, layout="constrained"
    )
    heights = axes[0].imshow(
        hm.heights,
        origin="lower",
        extent=(x0, x1, y0, y1),
        cmap=HEIGHT_CMAP,
        interpolation="nearest",
    )
    axes[0].set(xlabel="x [m]", ylabel="y [m]", title="terrain", aspect="equal")
    fig.colorbar(heights, ax=axes[0], label="height [m]", shrink=0.9)
    image = _cost_image(axes[1], cm, f"foothold cost ({cm.model_name})")
    fig.colorbar(image, ax=axes[1], label="cost (0 good, 1 bad)", shrink=0.9)
    valid = cm.cost[cm.valid]
    good = float(np.mean(valid <= 0.5)) if valid.size else float("nan")
    short = (hm.name or "terrain").split("(")[0]
    fig.suptitle(
        title or f"{short} — {cm.model_name}: {100 * good:.0f} % of valid cells good (cost ≤ 0.5)",
        fontsize=11,
    )
    try:
        return save_figure_atomic(fig, path, dpi=110)
    finally:
        plt.close(fig)


def plot_costmap_grid(
    rows: Sequence[Sequence[CostMap]],
    path: str | Path,
    title: str = "foothold cost maps",
    split_x: Sequence[float | None] | None = None,
) -> Path:
    """Draw, per row, a terrain and the cost maps of several models (Figure-9-like), atomically.

    Args:
        rows: One sequence of cost maps per terrain (all maps of a row share the terrain).
        path: Output image.
        title: Figure title.
        split_x: Per row, the x [m] of a train/test boundary to draw as a dashed line.

    Returns:
        The path written.

    """
    plt = _pyplot()
    n_cols = max(len(r) for r in rows) + 1
    fig, axes = plt.subplots(
        len(rows),
        n_cols,
        figsize=(3.2 * n_cols + 1.0, 3.1 * len(rows) + 0.6),
        layout="constrained",
        squeeze=False,
    )
    image = None
    for axes_row, maps in zip(axes, rows):
        hm = maps[0].terrain
        x0, x1, y0, y1 = hm.extent
        heights = axes_row[0].imshow(
            hm.heights,
            origin="lower",
            extent=(x0, x1, y0, y1),
            cmap=HEIGHT_CMAP,
            interpolation="nearest",
        )
        axes_row[0].set(
            xlabel="x [m]",
            ylabel="y [m]",
            aspect="equal",
            title=(hm.name or "terrain").split("(")[0],
        )
        fig.colorbar(heights, ax=axes_row[0], label="height [m]", shrink=0.8)
        for ax, cm in zip(axes_row[1:], maps):
            image = _cost_image(ax, cm, cm.model_name)
            ax.set_ylabel("")
        for ax in axes_row[len(maps) + 1 :]:
            ax.axis("off")
        x_cut = split_x[list(rows).index(maps)] if split_x else None
        if x_cut is not None:
            for ax in axes_row[: len(maps) + 1]:
                ax.axvline(x_cut, color="k", linestyle="--", linewidth=1.0)
    if image is not None:
        fig.colorbar(
            image, ax=axes[:, 1:].ravel().tolist(), label="cost (0 good, 1 bad)", shrink=0.6
        )
    fig.suptitle(title, fontsize=11)
    try:
        return save_figure_atomic(fig, path, dpi=110)
    finally:
        plt.close(fig)
