"""Draw the Snake Monster in its nominal standing posture: ``snake_monster.png`` (top + side).

Run ``python robots/snake_monster/draw.py``; the picture is for the README, from the loaded
model (Pinocchio forward kinematics of the joint origins and foot points).
"""

from __future__ import annotations

import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pinocchio as pin  # noqa: E402
from matplotlib.patches import Circle, Rectangle  # noqa: E402

from hexopt.io.atomic import save_figure_atomic  # noqa: E402
from hexopt.robot import load_robot  # noqa: E402

HERE = Path(__file__).resolve().parent


def leg_points(robot, data) -> dict[str, np.ndarray]:  # noqa: ANN001
    """Joint origins, tibia elbow and foot point of every leg, world frame [m]."""
    points = {}
    for leg in robot.legs:
        chain = [data.oMi[j].translation for j in leg.joint_ids]
        elbow = data.oMi[leg.joint_ids[-1]].act(np.array([0.074, 0.0, 0.0]))
        points[leg.name] = np.array([*chain, elbow, data.oMf[leg.foot_frame_id].translation])
    return points


def _foot(ax, xy: np.ndarray, radius: float, color: str, lift: float) -> None:  # noqa: ANN001
    ax.add_patch(Circle((xy[0], xy[1] + lift), radius, fc="none", ec=color, lw=1.5))


def main() -> int:
    """Render the figure."""
    robot = load_robot("snake_monster")
    q = robot.standing_configuration()
    data = robot.data()
    pin.framesForwardKinematics(robot.model, data, q)
    points = leg_points(robot, data)
    h, r = q[2], robot.foot_radius
    fig, (top, side, front) = plt.subplots(
        1, 3, figsize=(14, 4.8), gridspec_kw={"width_ratios": [1.0, 1.25, 1.25]}
    )
    top.add_patch(Rectangle((-0.15, -0.0925), 0.30, 0.185, fc="0.85", ec="0.3"))
    side.add_patch(Rectangle((-0.15, h - 0.038), 0.30, 0.076, fc="0.85", ec="0.3"))
    front.add_patch(Rectangle((-0.0925, h - 0.038), 0.185, 0.076, fc="0.85", ec="0.3"))
    for name, p in points.items():
        color = "tab:blue" if name.startswith("left") else "tab:orange"
        top.plot(p[:, 0], p[:, 1], "-o", color=color, ms=3, lw=2)
        _foot(top, p[-1, :2], r, color, 0.0)
        top.annotate(
            name.replace("_", " "),
            p[-1, :2],
            textcoords="offset points",
            xytext=(0, 12 if p[-1, 1] > 0 else -18),
            ha="center",
            fontsize=7,
        )
        if name.startswith("left"):
            side.plot(p[:, 0], p[:, 2], "-o", color=color, ms=3, lw=2)
            _foot(side, p[-1, [0, 2]], r, color, r)
        if name.endswith("middle"):
            front.plot(p[:, 1], p[:, 2], "-o", color=color, ms=3, lw=2, label=name)
            _foot(front, p[-1, [1, 2]], r, color, r)
    for ax in (side, front):
        ax.axhline(0, color="0.4", lw=1)
        ax.annotate(
            f"body height {h:.4f} m",
            (0.0, h),
            xytext=(0.0, h + 0.07),
            ha="center",
            arrowprops={"arrowstyle": "->"},
            fontsize=8,
        )
        ax.set_ylim(-0.03, 0.33)
    top.set_title("top view: corner legs yawed 0.4 rad", fontsize=10)
    side.set_title("left legs from the side (x, z)", fontsize=10)
    front.set_title("middle legs in the lateral plane (y, z)", fontsize=10)
    front.legend(loc="upper right", fontsize=7)
    for ax, (xl, yl) in zip((top, side, front), (("x", "y"), ("x", "z"), ("y", "z"))):
        ax.set_aspect("equal")
        ax.set_xlabel(f"{xl} [m]")
        ax.set_ylabel(f"{yl} [m]")
        ax.grid(alpha=0.3)
    top.set_ylim(-0.44, 0.44)
    fig.suptitle(
        f"Snake Monster, nominal standing posture ({robot.mass:.2f} kg, feet r = {r} m)",
        fontsize=11,
    )
    fig.tight_layout()
    save_figure_atomic(fig, HERE / "snake_monster.png", dpi=110)
    plt.close(fig)
    return 0


if __name__ == "__main__":
    sys.exit(main())
