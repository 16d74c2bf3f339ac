"""``hexopt footsteps PROBLEM.toml [--terrain FILE] --out DIR``: plan footsteps only.

Writes ``terrain.npz`` (the height map), ``plan.json`` (the :class:`FootstepPlan`, whose
``terrain`` points at ``terrain.npz``) and ``plan.png`` (the plan over the cost map). When the
search finds no plan it writes ``search_failed.png`` (the furthest state it reached) instead,
prints how far it got and why, and exits with status 3.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path
from typing import TYPE_CHECKING, Any

from hexopt.commands._terrain_options import add_terrain_file_options

if TYPE_CHECKING:
    from hexopt.robot.robot import Robot


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add ``hexopt footsteps``."""
    parser = subparsers.add_parser(
        "footsteps",
        help="plan a footstep sequence for a problem file (terrain -> cost map -> search)",
        description="Plan the footholds, gait phases and body poses of a problem file and write "
        "plan.json, terrain.npz and plan.png to --out.",
    )
    parser.add_argument("problem", type=Path, help="problem file (.toml)")
    parser.add_argument(
        "--terrain",
        type=Path,
        metavar="FILE",
        help="terrain file (.npz/.npy/image) replacing [terrain]",
    )
    add_terrain_file_options(parser)
    parser.add_argument(
        "--costmap", metavar="MODEL", help="'default', 'oracle' or a model file ([costmap] model)"
    )
    parser.add_argument("--out", type=Path, metavar="DIR", help="output folder ([output] dir)")
    parser.add_argument("--quiet", action="store_true", help="no progress bar")
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Run ``hexopt footsteps``; returns the exit status (PlanningError exits 3 via the CLI)."""
    from dataclasses import replace

    from hexopt.commands._terrain_options import terrain_file_options
    from hexopt.errors import PlanningError
    from hexopt.footsteps.plot import plot_failure, plot_plan
    from hexopt.io.atomic import ensure_output_dir
    from hexopt.io.terrain_file import save_terrain
    from hexopt.learning import compute_costmap
    from hexopt.pipeline import customise_problem
    from hexopt.pipeline.problem import load_problem
    from hexopt.progress import progress_bar
    from hexopt.robot import load_robot

    problem = customise_problem(
        load_problem(args.problem),
        terrain_file=args.terrain,
        terrain_options=terrain_file_options(args),
        out_dir=args.out,
    )
    if args.costmap:
        problem = replace(problem, costmap_model=args.costmap)
    out = ensure_output_dir(problem.output_dir)
    t0 = time.perf_counter()
    terrain = problem.build_terrain()
    robot = load_robot(problem.robot.spec)
    costmap = compute_costmap(terrain, model=problem.costmap_model)
    t1 = time.perf_counter()
    geom, gait, goal, start = _setup(problem, robot)
    try:
        with progress_bar(desc="footsteps", unit="phase", disable=args.quiet, leave=False) as bar:
            from hexopt.footsteps.planner import plan_footsteps

            plan = plan_footsteps(
                terrain, costmap.cost, costmap.valid, geom, gait, start, goal, problem.planner,
                robot=problem.robot.spec, terrain_file="terrain.npz", progress=bar,
            )  # fmt: skip
    except PlanningError as error:
        if error.furthest is not None:
            picture = plot_failure(
                error.furthest, terrain, costmap.cost, out / "search_failed.png", goal=goal,
                leg_names=geom.leg_names, message=error.message, valid=costmap.valid,
            )  # fmt: skip
            error.hint = f"{error.hint}; furthest state drawn in {picture}"
        raise
    save_terrain(terrain, out / "terrain.npz")
    plan.save(out / "plan.json")
    plot_plan(plan, terrain, costmap.cost, out / "plan.png", valid=costmap.valid, goal=goal)
    meta = plan.meta
    print(
        f"{problem.name}: {len(plan.phases)} phases ({gait.name}), {plan.duration:.2f} s of "
        f"walking; search {meta['time_search']:.3f} s, {meta['nodes_expanded']} nodes expanded, "
        f"{meta['backtracks']} backtracks; min stability margin "
        f"{meta['min_stability_margin']:.3f} m; longest step {meta['longest_step']:.3f} m "
        f"(stride {meta['stride']:.3f} m{', routed round blocked ground' if meta['route'] else ''}"
        f"); terrain + cost map {t1 - t0:.1f} s\n"
        f"wrote {out / 'plan.json'}, {out / 'terrain.npz'}, {out / 'plan.png'}"
    )
    return 0


def _setup(problem: Any, robot: Robot) -> tuple[Any, Any, Any, tuple[float, float, float]]:
    """Search geometry, gait, goal and start of a problem."""
    from hexopt.footsteps.search import Goal
    from hexopt.footsteps.walker import LegGeometry
    from hexopt.gait import make_gait

    body_height = problem.robot.body_height
    if body_height is None:
        body_height = problem.planner.body_height
    geom = LegGeometry.from_robot(robot, body_height, resolution=problem.planner.reach_resolution)
    gait = make_gait(problem.gait, tuple(robot.leg_names), robot.hip_positions)
    goal = Goal(problem.goal.x, problem.goal.y, problem.goal.tolerance, problem.goal.yaw)
    return geom, gait, goal, (problem.start.x, problem.start.y, problem.start.yaw)
