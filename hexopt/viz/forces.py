"""Contact forces of every foot: normal force and the friction-cone margin."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Patch
from numpy.typing import NDArray

from hexopt.errors import OutOfMapError
from hexopt.verify.verify import loaded_feet
from hexopt.viz.data import TrajectoryData, swing_intervals
from hexopt.viz.style import SWING_SHADE, leg_colours, new_figure, paper_style, save_figure


def contact_normals(trajectory: TrajectoryData) -> NDArray[np.float64]:
    """``[N, nfeet, 3]`` unit terrain normals under each foot (``+z`` without a stored terrain)."""
    n = np.zeros_like(trajectory.feet)
    n[..., 2] = 1.0
    terrain = trajectory.terrain
    if terrain is None:
        return n
    x, y = trajectory.feet[..., 0], trajectory.feet[..., 1]
    inside = terrain.contains(x, y)
    if inside.any():
        try:
            n[inside] = terrain.normal(x[inside], y[inside])
        except OutOfMapError:  # pragma: no cover - guarded by contains()
            pass
    return n


def force_decomposition(
    trajectory: TrajectoryData,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Split the forces into normal and tangential magnitudes ``[N, nfeet]`` [N]."""
    normals = contact_normals(trajectory)
    fn = np.einsum("kij,kij->ki", trajectory.forces, normals)
    ft = np.linalg.norm(trajectory.forces - fn[..., None] * normals, axis=-1)
    return fn, ft


def plot_contact_forces(
    trajectory: TrajectoryData,
    *,
    mu: float | None = None,
    foot_labels: Sequence[str] | None = None,
    title: str | None = None,
) -> Figure:
    r"""Plot the normal contact force and friction-cone use of every foot over time.

    Left column: normal force :math:`f_n = f \cdot n` [N] about the terrain normal under the
    foot. Right column: cone use :math:`\|f_t\| / (\mu f_n)` — 0 is a purely normal push,
    1 (red line) is the edge of the friction cone; the panel states the smallest friction
    margin :math:`\mu f_n - \|f_t\|` [N] over the knots where the foot is loaded (in contact
    there and at the next knot: at its lift-off knot a foot carries no force by construction,
    :func:`hexopt.verify.verify.loaded_feet`). Swing phases are shaded.

    Args:
        trajectory: Knot arrays of the trajectory (forces in the world frame).
        mu: Friction coefficient; default the trajectory's ``mu``.
        foot_labels: Row labels; default the trajectory's foot names.
        title: Figure title.

    """
    mu = trajectory.mu if mu is None else float(mu)
    t = trajectory.t
    fn, ft = force_decomposition(trajectory)
    loaded = loaded_feet(trajectory.contact)
    labels = list(foot_labels or trajectory.foot_names or [f"foot {i}" for i in range(fn.shape[1])])
    colours = leg_colours(len(labels))
    with paper_style():
        n_feet = fn.shape[1]
        fig = new_figure(6.0, 0.95 * n_feet + 1.0)
        axes = fig.subplots(n_feet, 2, sharex=True, squeeze=False)
        f_top = max(float(np.max(fn)) * 1.1, 1.0)
        for i in range(n_feet):
            stance = trajectory.contact[:, i]
            for ax in axes[i]:
                for start, end in swing_intervals(t, stance):
                    ax.axvspan(start, end, color=SWING_SHADE, alpha=0.15, lw=0, zorder=0)
            axes[i, 0].plot(t, fn[:, i], color=colours[i])
            axes[i, 0].set_ylim(min(0.0, float(fn[:, i].min()) * 1.1), f_top)
            axes[i, 0].set_ylabel(f"{labels[i]}\nnormal [N]", fontsize=7)
            use = np.where(
                stance & (fn[:, i] > 1e-9), ft[:, i] / np.maximum(mu * fn[:, i], 1e-12), np.nan
            )
            axes[i, 1].plot(t, use, color=colours[i])
            axes[i, 1].axhline(1.0, color="#B00020", lw=0.8)
            axes[i, 1].set_ylim(0.0, 1.4)
            axes[i, 1].set_ylabel("cone use", fontsize=7)
            if loaded[:, i].any() and np.isfinite(mu):
                margin = float(np.min(mu * fn[loaded[:, i], i] - ft[loaded[:, i], i]))
                axes[i, 1].text(
                    0.99,
                    0.95,
                    f"min margin {margin:.1f} N",
                    ha="right",
                    va="top",
                    transform=axes[i, 1].transAxes,
                    fontsize=6.5,
                    color="#B00020" if margin < 0 else "0.3",
                )
        axes[0, 0].set_title("normal force")
        axes[0, 1].set_title(f"friction cone use (μ = {mu:g})")
        for ax in axes[-1]:
            ax.set_xlabel("time [s]")
        axes[0, 0].set_xlim(t[0], t[-1])
        fig.legend(
            handles=[
                Patch(color=SWING_SHADE, alpha=0.3, label="swing"),
                Line2D([], [], color="#B00020", lw=0.8, label="cone edge"),
            ],
            loc="outside lower center",
            ncols=2,
            frameon=False,
        )
        if title:
            fig.suptitle(title)
        return fig


def save_contact_forces(path: str | Path, trajectory: TrajectoryData, **kwargs: Any) -> Path:
    """Draw :func:`plot_contact_forces` and write it to ``path`` atomically."""
    return save_figure(plot_contact_forces(trajectory, **kwargs), path)
