"""The footstep stage of a run: the problem's start, goal, gait and planner options → a plan."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any

from hexopt.errors import PlanningError
from hexopt.footsteps.planner import plan_footsteps
from hexopt.footsteps.search import Goal
from hexopt.footsteps.walker import LegGeometry
from hexopt.gait import make_gait
from hexopt.io.atomic import ensure_output_dir
from hexopt.pipeline.problem import Problem
from hexopt.progress import progress_bar

if TYPE_CHECKING:
    from hexopt.footsteps.options import PlannerOptions
    from hexopt.footsteps.plan import FootstepPlan
    from hexopt.gait.schedule import Gait
    from hexopt.learning.costmap import CostMap
    from hexopt.robot.robot import Robot
    from hexopt.terrain.heightmap import HeightMap


def _tqdm_bar(progress: bool) -> Any:
    """The footstep search's progress bar (one tick per phase searched)."""
    return progress_bar(desc="footsteps", unit="phase", disable=not progress, leave=False)


def plan_problem_footsteps(
    problem: Problem, terrain: HeightMap, costmap: CostMap, robot: Robot, progress: bool
) -> FootstepPlan:
    """Run the footstep search with the problem's start, goal, gait and planner options.

    Raises:
        PlanningError: the search found no way; its ``draw_failure(folder)`` draws the
            furthest state into ``folder/search_failed.png`` (one atomic file) and returns
            the picture's path (nothing is drawn unless it is called).

    """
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
            furthest, message = error.furthest, error.message

            def draw_failure(folder: Path) -> Path:
                from hexopt.footsteps.plot import plot_failure  # matplotlib: only on failure

                return Path(
                    plot_failure(
                        furthest,
                        terrain,
                        costmap.cost,
                        ensure_output_dir(folder) / "search_failed.png",
                        goal=goal,
                        leg_names=geom.leg_names,
                        message=message,
                        valid=costmap.valid,
                    )
                )

            error.draw_failure = draw_failure
        raise


def _search(
    terrain: HeightMap,
    costmap: CostMap,
    geom: LegGeometry,
    gait: Gait,
    start: tuple[float, float, float],
    goal: Goal,
    options: PlannerOptions,
    problem: Problem,
    progress: bool,
) -> FootstepPlan:
    """Call :func:`hexopt.footsteps.planner.plan_footsteps` with a progress bar."""
    with _tqdm_bar(progress) as bar:
        return plan_footsteps(
            terrain,
            costmap.cost,
            costmap.valid,
            geom,
            gait,
            start,
            goal,
            options,
            robot=problem.robot.spec,
            terrain_file="terrain.npz",
            progress=bar,
        )
