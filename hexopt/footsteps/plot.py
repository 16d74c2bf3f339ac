"""Pictures of footstep plans over the cost map: the plan, or where a failed search got to."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from hexopt.footsteps.plan import FootstepPlan
from hexopt.footsteps.search import Goal, SearchFailure
from hexopt.io.atomic import save_figure_atomic
from hexopt.terrain.heightmap import HeightMap

_LEG_COLOURS = ("#e41a1c", "#ff7f00", "#984ea3", "#377eb8", "#4daf4a", "#00a6a6", "#a65628")


def _axes(terrain: HeightMap, cost: NDArray[np.float64], valid: NDArray[np.bool_] | None) -> Any:
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    x0, x1, y0, y1 = terrain.extent
    width = 11.0
    height = float(np.clip(width * (y1 - y0) / (x1 - x0) + 1.6, 3.5, 9.0))
    fig, ax = plt.subplots(figsize=(width, height), dpi=110)
    shown = np.ma.masked_where(~valid, cost) if valid is not None else cost
    image = ax.imshow(
        shown,
        origin="lower",
        extent=(x0, x1, y0, y1),
        cmap="RdYlGn_r",
        vmin=0.0,
        vmax=1.0,
        interpolation="nearest",
    )
    ax.set_facecolor("#bbbbbb")
    heights = terrain.heights
    if np.ptp(heights) > 1e-6:  # height contours, so steps, gaps and hills show through
        ax.contour(
            terrain.x_coords, terrain.y_coords, heights, levels=8, colors="black",
            linewidths=0.4, alpha=0.35,
        )  # fmt: skip
    fig.colorbar(image, ax=ax, fraction=0.025, pad=0.01, label="foothold cost (0 good, 1 bad)")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_aspect("equal")
    return fig, ax


def _polygon(ax: Any, feet: NDArray[np.float64], colour: str, alpha: float) -> None:
    from scipy.spatial import ConvexHull, QhullError

    try:
        hull = ConvexHull(feet[:, :2])
    except QhullError:
        return
    ring = feet[hull.vertices, :2]
    ax.fill(ring[:, 0], ring[:, 1], facecolor=colour, edgecolor=colour, alpha=alpha, lw=0.8)


def _goal(ax: Any, goal: Goal) -> None:
    import matplotlib.patches as patches

    ax.add_patch(
        patches.Circle(
            (goal.x, goal.y), goal.tolerance, fill=False, ec="black", lw=1.5, ls="--", zorder=5
        )
    )
    ax.plot(goal.x, goal.y, "k*", ms=12, zorder=6, label="goal")


def plot_plan(
    plan: FootstepPlan,
    terrain: HeightMap,
    cost: NDArray[np.float64],
    path: str | Path,
    *,
    valid: NDArray[np.bool_] | None = None,
    goal: Goal | None = None,
    title: str = "",
) -> Path:
    """Draw the plan's footholds (one colour per leg), body path and support polygons.

    Returns:
        The PNG written (atomically).

    """
    fig, ax = _axes(terrain, cost, valid)
    legs = plan.leg_names
    for k, leg in enumerate(legs):
        track = np.array([plan.initial_footholds[k]] + [p.footholds[k] for p in plan.phases])
        colour = _LEG_COLOURS[k % len(_LEG_COLOURS)]
        ax.plot(track[:, 0], track[:, 1], "-", color=colour, lw=0.6, alpha=0.7)
        ax.plot(track[:, 0], track[:, 1], "o", color=colour, ms=4.5, mec="black", mew=0.4,
                label=leg)  # fmt: skip
    body = np.array([plan.initial_body.position] + [p.body.position for p in plan.phases])
    ax.plot(body[:, 0], body[:, 1], "k.-", lw=1.0, ms=3, label="body")
    yaw = np.array([plan.initial_body.rpy[2]] + [p.body.rpy[2] for p in plan.phases])
    ax.quiver(body[::4, 0], body[::4, 1], np.cos(yaw[::4]), np.sin(yaw[::4]), scale=35,
              width=0.003, color="black")  # fmt: skip
    stride = max(1, len(plan.phases) // 6)
    for k in range(0, len(plan.phases), stride):
        phase = plan.phases[k]
        stance = np.array([leg not in phase.swing_legs for leg in legs])
        _polygon(ax, plan.footholds_before(k)[stance], "#1f3b73", 0.12)
    if goal is not None:
        _goal(ax, goal)
    meta = plan.meta
    ax.set_title(
        title
        or f"{len(plan.phases)} phases ({meta.get('gait', '?')}), "
        f"{meta.get('nodes_expanded', '?')} nodes expanded, "
        f"min stability margin {meta.get('min_stability_margin', float('nan')):.3f} m"
    )
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.13), fontsize=7, ncol=9, frameon=False)
    fig.tight_layout()
    out = save_figure_atomic(fig, path)
    _close(fig)
    return out


def plot_failure(
    failure: SearchFailure,
    terrain: HeightMap,
    cost: NDArray[np.float64],
    path: str | Path,
    *,
    goal: Goal,
    leg_names: tuple[str, ...],
    message: str = "",
    valid: NDArray[np.bool_] | None = None,
) -> Path:
    """Draw how far a failed search got: its furthest state, the way there, and the goal."""
    fig, ax = _axes(terrain, cost, valid)
    node = failure.furthest
    if node is not None:
        states = node.path()
        body = np.array([s.body[:2] for s in states])
        ax.plot(body[:, 0], body[:, 1], "k.-", lw=1.0, ms=3, label="body (furthest branch)")
        for k, leg in enumerate(leg_names):
            track = np.array([s.feet[k] for s in states])
            colour = _LEG_COLOURS[k % len(_LEG_COLOURS)]
            ax.plot(track[:, 0], track[:, 1], "-", color=colour, lw=0.6, alpha=0.6)
            ax.plot(*node.feet[k, :2], "o", color=colour, ms=7, mec="black", label=leg)
        _polygon(ax, node.feet, "#d62728", 0.25)
        ax.plot(*node.body[:2], "kX", ms=10, label="furthest body")
    _goal(ax, goal)
    ax.set_title("footstep search failed: " + failure.reason, fontsize=10)
    if message:
        import textwrap

        fig.text(0.01, 0.01, textwrap.fill(message, 180), fontsize=6.5, va="bottom")
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.13), fontsize=7, ncol=9, frameon=False)
    fig.tight_layout(rect=(0, 0.07 if message else 0, 1, 1))
    out = save_figure_atomic(fig, path)
    _close(fig)
    return out


def _close(fig: Any) -> None:
    import matplotlib.pyplot as plt

    plt.close(fig)
