"""CoM height and body orientation over time."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.figure import Figure

from hexopt.viz.data import TrajectoryData, quaternion_to_rpy
from hexopt.viz.style import JOINT_COLOURS, new_figure, paper_style, save_figure


def plot_body_motion(trajectory: TrajectoryData, *, title: str | None = None) -> Figure:
    """CoM and base height, forward progress and base roll/pitch/yaw against time.

    Panels: (a) CoM height and base-origin height [m], with the terrain height under the CoM
    when the trajectory carries its height map, and the CoM's height above that terrain;
    (b) CoM x, y [m]; (c) base roll, pitch, yaw [deg] (ZYX, from the free-flyer quaternion).

    Args:
        trajectory: Knot (or dense) arrays of the trajectory.
        title: Figure title.

    """
    t = trajectory.t
    com = trajectory.com
    rpy = np.degrees(quaternion_to_rpy(trajectory.q[:, 3:7]))
    rpy[:, 2] = np.degrees(np.unwrap(np.radians(rpy[:, 2])))
    with paper_style():
        fig = new_figure(6.0, 4.6)
        ax_z, ax_xy, ax_rpy = fig.subplots(3, 1, sharex=True)
        ax_z.plot(t, com[:, 2], color=JOINT_COLOURS[0], label="CoM")
        ax_z.plot(t, trajectory.q[:, 2], color=JOINT_COLOURS[1], ls="--", label="base origin")
        terrain = trajectory.terrain
        if terrain is not None and np.all(terrain.contains(com[:, 0], com[:, 1])):
            ground = terrain.height(com[:, 0], com[:, 1])
            ax_z.plot(t, ground, color="0.35", lw=1.0, label="terrain under CoM")
            ax_z.fill_between(t, ground, ground.min() - 0.01, color="0.85", zorder=0)
            clearance = com[:, 2] - ground
            ax_z.text(
                0.99,
                0.05,
                f"CoM above terrain {clearance.min():.3f}–{clearance.max():.3f} m",
                transform=ax_z.transAxes,
                ha="right",
                va="bottom",
                fontsize=6.5,
                color="0.3",
            )
        ax_z.set_ylabel("height [m]")
        ax_z.legend(loc="upper left", bbox_to_anchor=(1.0, 1.0), frameon=False)
        ax_xy.plot(t, com[:, 0], color=JOINT_COLOURS[0], label="CoM x")
        ax_xy.plot(t, com[:, 1], color=JOINT_COLOURS[2], label="CoM y")
        ax_xy.set_ylabel("position [m]")
        ax_xy.legend(loc="upper left", bbox_to_anchor=(1.0, 1.0), frameon=False)
        for k, name in enumerate(("roll", "pitch", "yaw")):
            ax_rpy.plot(t, rpy[:, k], color=JOINT_COLOURS[k], label=name)
        ax_rpy.set_ylabel("base angle [deg]")
        ax_rpy.set_xlabel("time [s]")
        ax_rpy.legend(loc="upper left", bbox_to_anchor=(1.0, 1.0), frameon=False)
        ax_rpy.set_xlim(t[0], t[-1])
        if title:
            fig.suptitle(title)
        return fig


def save_body_motion(path: str | Path, trajectory: TrajectoryData, **kwargs: Any) -> Path:
    """Draw :func:`plot_body_motion` and write it to ``path`` atomically."""
    return save_figure(plot_body_motion(trajectory, **kwargs), path)
