"""All pictures of one run, written into a folder: what ``hexopt plan`` puts next to its files."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from hexopt.viz.animation import render_animation
from hexopt.viz.body import plot_body_motion
from hexopt.viz.data import trajectory_data
from hexopt.viz.forces import plot_contact_forces
from hexopt.viz.joints import JointLimits, plot_joints
from hexopt.viz.skeleton import leg_joint_groups
from hexopt.viz.style import save_figure
from hexopt.viz.topview import plot_top_view
from hexopt.viz.view3d import build_view3d, write_view3d

if TYPE_CHECKING:
    from hexopt.robot.robot import Robot


def plan_footholds(plan: Any) -> np.ndarray:
    """``[n, 3]`` every foothold of a plan [m]: the initial ones, then each new one in order."""
    points = [np.asarray(plan.initial_footholds, dtype=float)]
    for phase in plan.phases:
        idx = [plan.leg_names.index(leg) for leg in phase.swing_legs]
        points.append(np.asarray(phase.footholds, dtype=float)[idx])
    return np.vstack(points)


def render_pictures(
    folder: str | Path,
    terrain: Any,
    costmap: Any,
    plan: Any,
    trajectory: Any,
    robot: Robot,
    problem: Any = None,
    *,
    animated: bool = True,
    progress: bool = True,
) -> list[str]:
    """Write every picture of a run into ``folder``; returns the file names written.

    ``top_view.png`` always; with a trajectory also ``joints.png``, ``forces.png``,
    ``body.png`` and, when ``animated``, ``walk.gif`` and ``view3d.html``.

    Args:
        folder: Existing output folder.
        terrain: The :class:`~hexopt.terrain.HeightMap`.
        costmap: The cost map (``.cost [ny, nx]``) or None.
        plan: The :class:`~hexopt.footsteps.plan.FootstepPlan`.
        trajectory: The optimised trajectory (any form :func:`trajectory_data` reads) or None.
        robot: The :class:`hexopt.robot.Robot` (model, feet, legs, limits).
        problem: The problem, for titles and the goal marker.
        animated: Also write the GIF and the interactive 3-D view.
        progress: Show a progress bar while rendering the GIF.

    """
    folder = Path(folder)
    name = getattr(problem, "name", "") or getattr(terrain, "name", "")
    goal = (problem.goal.x, problem.goal.y) if problem is not None else None
    data = trajectory_data(trajectory) if trajectory is not None else None
    cost = None if costmap is None else np.asarray(getattr(costmap, "cost", costmap), dtype=float)
    written = []
    top = plot_top_view(
        terrain,
        plan=plan,
        costmap=cost,
        trajectory=data,
        goal=goal,
        title=f"{name}: {len(plan.phases)} phases",
    )
    save_figure(top, folder / "top_view.png")
    written.append("top_view.png")
    if data is None:
        return written
    feet = list(robot.foot_frames)
    groups = leg_joint_groups(robot.model, feet)
    limits = JointLimits.from_robot(robot)
    legs = list(robot.leg_names)
    save_figure(
        plot_joints(data, limits, groups, legs, title=f"{name}: joints vs limits"),
        folder / "joints.png",
    )
    save_figure(
        plot_contact_forces(data, foot_labels=legs, title=f"{name}: contact forces"),
        folder / "forces.png",
    )
    save_figure(plot_body_motion(data, title=f"{name}: body motion"), folder / "body.png")
    written += ["joints.png", "forces.png", "body.png"]
    if animated:
        dense = trajectory_data(trajectory, dense=True)
        render_animation(
            folder / "walk.gif", dense, robot.model, feet, terrain=terrain, progress=progress
        )
        view = build_view3d(
            dense,
            robot.model,
            feet,
            terrain=terrain,
            footholds=plan_footholds(plan),
            title=f"hexopt: {name}",
        )
        write_view3d(folder / "view3d.html", view)
        written += ["walk.gif", "view3d.html"]
    return written
