"""``hexopt bench footsteps``: the footstep search over 3 m of rough terrain (1 cm cells).

Setup (not timed): a fractal map (``--amplitude`` peak to peak, 1 cm cells) with the robot's
path ``--distance`` m long plus a margin, its geometric foothold cost (or the learned default
cost map with ``--costmap default``), the Snake Monster's reach maps and a tripod gait with
``--stride`` so that the path takes about 30 phases. Timed: :func:`plan_footsteps` end to end
(candidates + beam search + one OSQP body QP per phase), ``--repeats`` runs after one warm-up,
for each ``--beam-widths``; reported per width: median and min wall time, median CPU time
(``process_time``: less sensitive to other jobs on a shared machine), the search alone, the
time per 30 phases, phases planned, nodes expanded, children generated, backtracks. With the
default stride the body advances ~6 cm per phase on this terrain (stability at full stride
needs sway), so 3 m take ~45 phases; ``ms_per_30_phases`` is the figure to compare. The
target (issue 4) is ≤ 125 ms for 30 steps, a published planner's figure; the machine may be
shared, so compare medians taken in the same process.
"""

from __future__ import annotations

import argparse
import statistics
import time
from typing import Any

DESCRIPTION = "footstep search: 30 steps over 3 m of rough terrain, median time and nodes"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of the benchmark."""
    parser.add_argument("--distance", type=float, default=3.0, help="path length [m]")
    parser.add_argument("--stride", type=float, default=0.2, help="planner stride [m]")
    parser.add_argument("--amplitude", type=float, default=0.04, help="terrain peak to peak [m]")
    parser.add_argument("--seed", type=int, default=0, help="terrain seed")
    parser.add_argument("--repeats", type=int, default=7, help="timed runs per width (>= 5)")
    parser.add_argument(
        "--beam-widths", type=int, nargs="+", default=[1, 2, 4], help="beam widths to time"
    )
    parser.add_argument(
        "--costmap", default="geometric", help="'geometric' (default), 'default' or 'oracle'"
    )


def run(args: argparse.Namespace) -> dict[str, Any]:
    """Time the search; return the figures."""
    import numpy as np

    from hexopt.footsteps.geometric_cost import geometric_cost
    from hexopt.footsteps.options import PlannerOptions
    from hexopt.footsteps.planner import plan_footsteps
    from hexopt.footsteps.search import Goal
    from hexopt.footsteps.walker import LegGeometry
    from hexopt.gait import GaitOptions, make_gait
    from hexopt.robot import load_robot
    from hexopt.terrain import make_terrain

    if args.repeats < 5:
        raise SystemExit("--repeats must be at least 5")
    t0 = time.perf_counter()
    terrain = make_terrain(
        "fractal", length=args.distance + 1.0, width=1.2, resolution=0.01,
        amplitude=args.amplitude, seed=args.seed,
    )  # fmt: skip
    if args.costmap == "geometric":
        cost, valid = geometric_cost(terrain), None
    else:
        from hexopt.learning import compute_costmap

        costmap = compute_costmap(terrain, model=args.costmap)
        cost, valid = costmap.cost, costmap.valid
    robot = load_robot("snake_monster")
    geom = LegGeometry.from_robot(robot)
    gait = make_gait(GaitOptions(type="tripod"), robot.leg_names, robot.hip_positions)
    goal = Goal(args.distance, 0.0, 0.05)
    setup = time.perf_counter() - t0
    results = []
    for width in args.beam_widths:
        options = PlannerOptions(beam_width=width, stride=args.stride)

        def once() -> Any:
            return plan_footsteps(terrain, cost, valid, geom, gait, (0.0, 0.0, 0.0), goal, options)

        plan = once()  # warm-up, and the plan whose counters we report
        walls, cpus, searches = [], [], []
        for _ in range(args.repeats):
            start, cpu = time.perf_counter(), time.process_time()
            timed = once()
            walls.append(time.perf_counter() - start)
            cpus.append(time.process_time() - cpu)
            searches.append(timed.meta["time_search"])
        feet = np.concatenate([p.footholds for p in plan.phases])
        iy, ix = terrain.cell_of(feet[:, 0], feet[:, 1])
        results.append(
            {
                "beam_width": width,
                "phases": len(plan.phases),
                "swing_steps": sum(len(p.swing_legs) for p in plan.phases),
                "median_ms": 1e3 * statistics.median(walls),
                "min_ms": 1e3 * min(walls),
                "cpu_median_ms": 1e3 * statistics.median(cpus),
                "search_median_ms": 1e3 * statistics.median(searches),
                "ms_per_phase": 1e3 * statistics.median(walls) / len(plan.phases),
                "ms_per_30_phases": 30e3 * statistics.median(walls) / len(plan.phases),
                "cpu_ms_per_30_phases": 30e3 * statistics.median(cpus) / len(plan.phases),
                "nodes_expanded": plan.meta["nodes_expanded"],
                "children_generated": plan.meta["children_generated"],
                "backtracks": plan.meta["backtracks"],
                "candidates": plan.meta["candidates"],
                "mean_foothold_cost": float(np.mean(cost[iy, ix])),
                "min_stability_margin_m": plan.meta["min_stability_margin"],
                "target_125ms_met_for_the_whole_path": bool(statistics.median(walls) <= 0.125),
                "target_125ms_met_per_30_phases": bool(
                    30 * statistics.median(walls) / len(plan.phases) <= 0.125
                ),
            }
        )
    return {
        "benchmark": "footsteps",
        "terrain": terrain.name,
        "cells": terrain.nx * terrain.ny,
        "costmap": args.costmap,
        "distance_m": args.distance,
        "stride_m": args.stride,
        "repeats": args.repeats,
        "setup_s (terrain, cost, robot, reach maps; not timed)": setup,
        "results": results,
    }
