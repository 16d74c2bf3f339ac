"""Joint angles, velocities and torques against their limits, one row per leg."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import pinocchio as pin
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Patch
from numpy.typing import NDArray

from hexopt.errors import ConfigError
from hexopt.viz.data import TrajectoryData, swing_intervals
from hexopt.viz.style import JOINT_COLOURS, SWING_SHADE, new_figure, paper_style, save_figure

if TYPE_CHECKING:
    from hexopt.robot.robot import Robot


@dataclass(frozen=True, eq=False)
class JointLimits:
    """Limits of the actuated joints, in ``q[7:]`` order.

    Attributes:
        q_lower: Lower position limits [rad].
        q_upper: Upper position limits [rad].
        v_max: Velocity limits (symmetric) [rad/s].
        tau_max: Effort limits (symmetric) [N·m].

    """

    q_lower: NDArray[np.float64]
    q_upper: NDArray[np.float64]
    v_max: NDArray[np.float64]
    tau_max: NDArray[np.float64]

    def __post_init__(self) -> None:
        sizes = {len(np.ravel(a)) for a in (self.q_lower, self.q_upper, self.v_max, self.tau_max)}
        if len(sizes) != 1:
            raise ConfigError("JointLimits", sorted(sizes), "limit arrays differ in length")

    @staticmethod
    def from_model(model: pin.Model) -> JointLimits:
        """Read the URDF limits stored in a free-flyer Pinocchio model."""
        return JointLimits(
            np.array(model.lowerPositionLimit[7:]),
            np.array(model.upperPositionLimit[7:]),
            np.array(model.velocityLimit[6:]),
            np.array(model.effortLimit[6:]),
        )

    @staticmethod
    def from_robot(robot: Robot) -> JointLimits:
        """Read ``q_lower``, ``q_upper``, ``v_max``, ``tau_max`` of a hexopt Robot."""
        return JointLimits(
            np.asarray(robot.q_lower, dtype=float),
            np.asarray(robot.q_upper, dtype=float),
            np.asarray(robot.v_max, dtype=float),
            np.asarray(robot.tau_max, dtype=float),
        )


def _shade_swings(ax: Axes, t: NDArray[np.float64], contact: NDArray[np.bool_] | None) -> None:
    if contact is None:
        return
    for start, end in swing_intervals(t, contact):
        ax.axvspan(start, end, color=SWING_SHADE, alpha=0.15, lw=0, zorder=0)


def _usage(
    values: NDArray[np.float64], lower: NDArray[np.float64], upper: NDArray[np.float64]
) -> float:
    """Largest fraction of the limit range used, 1 = on a limit (distance from the midpoint)."""
    mid, half = (upper + lower) / 2, np.maximum((upper - lower) / 2, 1e-12)
    return float(np.max(np.abs(values - mid) / half)) if values.size else 0.0


def _fit_limits(
    ax: Axes, values: NDArray[np.float64], lower: NDArray[np.float64], upper: NDArray[np.float64]
) -> None:
    """Show the limits when they are near the data; else zoom on the data and say so."""
    lo, hi = float(values.min()), float(values.max())
    span = max(hi - lo, 1e-3)
    l_near, u_near = float(lower.min()), float(upper.max())
    if u_near - l_near <= 6 * span + 1e-9:
        lo, hi = min(lo, l_near), max(hi, u_near)
        span = hi - lo
    else:
        ax.text(
            0.01,
            0.97,
            "limits off scale",
            transform=ax.transAxes,
            ha="left",
            va="top",
            fontsize=6,
            color="0.45",
        )
    ax.set_ylim(lo - 0.08 * span, hi + 0.18 * span)


def plot_joints(
    trajectory: TrajectoryData,
    limits: JointLimits,
    groups: Sequence[Sequence[int]],
    leg_names: Sequence[str],
    *,
    title: str | None = None,
) -> Figure:
    """Joint angles, velocities and torques of every leg against the URDF limits.

    Rows are legs (foot ``i``'s swing phases shaded grey), columns are angle [rad], velocity
    [rad/s] and torque [N·m]. Lines are the joints of the leg from proximal (blue) to distal;
    dashed lines of the same colour are their limits. Each panel states the peak fraction of
    the limit used (distance from the range's midpoint; 100 % = on the limit).

    Args:
        trajectory: Knot arrays of the trajectory; ``v`` missing → finite differences of ``q``.
        limits: Joint limits.
        groups: For each leg, indices into ``q[7:]`` of its joints, proximal first
            (:func:`hexopt.viz.skeleton.leg_joint_groups`).
        leg_names: Names of the legs, in ``groups`` and foot order.
        title: Figure title.

    """
    t = trajectory.t
    angles = trajectory.q[:, 7:]
    velocity = trajectory.v[:, 6:] if trajectory.v is not None else np.gradient(angles, t, axis=0)
    columns: list[tuple[str, NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]] = [
        ("angle [rad]", angles, limits.q_lower, limits.q_upper),
        ("velocity [rad/s]", velocity, -limits.v_max, limits.v_max),
    ]
    if trajectory.tau is not None:
        columns.append(("torque [N·m]", trajectory.tau, -limits.tau_max, limits.tau_max))
    with paper_style():
        n_legs = len(groups)
        fig = new_figure(2.4 * len(columns), 1.15 * n_legs + 0.9)
        axes = fig.subplots(n_legs, len(columns), sharex=True, squeeze=False)
        for row, (joints, leg) in enumerate(zip(groups, leg_names)):
            contact = trajectory.contact[:, row] if row < trajectory.n_feet else None
            for col, (label, values, lower, upper) in enumerate(columns):
                ax = axes[row, col]
                _shade_swings(ax, t, contact)
                for j, joint in enumerate(joints):
                    colour = JOINT_COLOURS[j % len(JOINT_COLOURS)]
                    ax.plot(t, values[:, joint], color=colour)
                    ax.axhline(lower[joint], color=colour, ls="--", lw=0.7, alpha=0.8)
                    ax.axhline(upper[joint], color=colour, ls="--", lw=0.7, alpha=0.8)
                _fit_limits(ax, values[:, joints], lower[joints], upper[joints])
                used = _usage(values[:, joints], lower[joints], upper[joints])
                ax.text(
                    0.99,
                    0.97,
                    f"peak {100 * used:.0f} %",
                    transform=ax.transAxes,
                    ha="right",
                    va="top",
                    fontsize=6.5,
                    color="#B00020" if used > 1.0 + 1e-6 else "0.3",
                )
                if row == 0:
                    ax.set_title(label.split(" [")[0])
                ax.set_ylabel(f"{leg}\n{label}" if col == 0 else label, fontsize=7)
                if row == n_legs - 1:
                    ax.set_xlabel("time [s]")
            axes[row, 0].set_xlim(t[0], t[-1])
        n_max = max((len(g) for g in groups), default=0)
        handles: list[Any] = [
            Line2D(
                [],
                [],
                color=JOINT_COLOURS[j % len(JOINT_COLOURS)],
                label=f"joint {j + 1}" + (" (proximal)" if j == 0 else ""),
            )
            for j in range(n_max)
        ]
        handles += [
            Line2D([], [], color="0.3", ls="--", lw=0.7, label="limit"),
            Patch(color=SWING_SHADE, alpha=0.3, label="swing"),
        ]
        fig.legend(handles=handles, loc="outside lower center", ncols=len(handles), frameon=False)
        if title:
            fig.suptitle(title)
        return fig


def save_joints(path: str | Path, trajectory: TrajectoryData, *args: Any, **kwargs: Any) -> Path:
    """Draw :func:`plot_joints` and write it to ``path`` atomically."""
    return save_figure(plot_joints(trajectory, *args, **kwargs), path)
