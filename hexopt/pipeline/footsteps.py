"""The footstep stage of a run: the problem's start, goal, gait and planner options → a plan."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from hexopt.io.problem import Problem


def _tqdm_bar(progress: bool) -> Any:
    """The footstep search's progress bar (one tick per phase searched)."""
    from hexopt.progress import progress_bar

    return progress_bar(desc="footsteps", unit="phase", disable=not progress, leave=False)


def plan_problem_footsteps(
    problem: Problem, terrain: Any, costmap: Any, robot: Any, progress: bool, out_dir: Path
) -> Any:
    """Run the footstep search with the problem's start, goal, gait and planner options.

    When the search fails, its furthest state is drawn to ``out_dir/search_failed.png`` (one
    atomic file) and the error's hint names the picture.
    """
    from hexopt.errors import PlanningError
    from hexopt.footsteps.search import Goal
    from hexopt.footsteps.walker import LegGeometry
    from hexopt.gait import make_gait

    options = problem.planner
    body_height = problem.robot.body_height
    if body_height is None:
        body_height = options.body_height
    geom = LegGeometry.from_robot(robot, body_height, resolution=options.reach_resolution)
    gait = make_gait(problem.gait, tuple(robot.leg_names), robot.hip_positions)
    goal = Goal(problem.goal.x, problem.goal.y, problem.goal.tolerance, problem.goal.yaw)
    start = (problem.start.x, problem.start.y, problem.start.yaw)
    try:
        return _search(terrain, costmap, geom, gait, start, goal, options, problem, progress)
    except PlanningError as error:
        if error.furthest is not None:
            from hexopt.footsteps.plot import plot_failure
            from hexopt.io.atomic import ensure_output_dir

            picture = plot_failure(
                error.furthest,
                terrain,
                costmap.cost,
                ensure_output_dir(out_dir) / "search_failed.png",
                goal=goal,
                leg_names=geom.leg_names,
                message=error.message,
                valid=getattr(costmap, "valid", None),
            )
            error.hint = f"{error.hint}; furthest state drawn in {picture}"
        raise


def _search(
    terrain: Any,
    costmap: Any,
    geom: Any,
    gait: Any,
    start: tuple[float, float, float],
    goal: Any,
    options: Any,
    problem: Problem,
    progress: bool,
) -> Any:
    """Call :func:`hexopt.footsteps.planner.plan_footsteps` with a progress bar."""
    from hexopt.footsteps.planner import plan_footsteps

    with _tqdm_bar(progress) as bar:
        return plan_footsteps(
            terrain,
            costmap.cost,
            getattr(costmap, "valid", None),
            geom,
            gait,
            start,
            goal,
            options,
            robot=problem.robot.spec,
            terrain_file="terrain.npz",
            progress=bar,
        )
