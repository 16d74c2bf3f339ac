"""``hexopt bench crossings``: footstep-search success on stone fields and trenches.

Setup: for each family of :func:`hexopt.footsteps.crossings.random_crossing` (stones: 9–10 cm
stones, 12–13 cm pitch, 15–20 cm drops, 20–25 % missing; trench: 4–12 cm wide, 25 cm deep;
with ``--families ... detour``: a 50 cm trench with solid ground to one side)
and each of ``--seeds`` seeds, the terrain and its exact-geometry cost map (safe = every grid
point within 3 cm on one top face: the truth of :mod:`hexopt.terrain.families`), so a failure is
the search's, not the cost map's. The Snake Monster with a tripod gait plans from (0, 0) to
the far side with :func:`plan_footsteps`, once with the default planner options (adaptive step
length) and once with the **baseline**
in the same job: the search as it was before adaptive steps and routes (``stretch_levels =
0``, ``max_stride = stride``, ``route = false``) at the nominal stride or ``--baseline-stride``.
Reported per family and configuration: success rate, median and max search time, mean
phases, longest step taken, mean number of steps stretched beyond the stride (+1 cm), how many
plans followed a route; and the time ratio adaptive / baseline over the seeds both
solved. The machine may be shared: compare ratios from one job.
"""

from __future__ import annotations

import argparse
import statistics
import time
from typing import Any

DESCRIPTION = "footstep search success on stone fields and trenches (adaptive vs fixed stride)"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of the benchmark."""
    parser.add_argument("--seeds", type=int, default=20, help="seeds per family (>= 1)")
    parser.add_argument("--first-seed", type=int, default=0, help="first seed")
    parser.add_argument(
        "--families", nargs="+", default=["stones", "trench"], help="families to run"
    )
    parser.add_argument(
        "--baseline-stride", type=float, default=None,
        help="fixed stride [m] of the baseline (default: the robot's nominal stride)",
    )  # fmt: skip


def run(args: argparse.Namespace) -> dict[str, Any]:
    """Plan every crossing with both configurations; return the success rates and times."""
    from hexopt.errors import PlanningError
    from hexopt.footsteps.crossings import random_crossing
    from hexopt.footsteps.options import PlannerOptions
    from hexopt.footsteps.planner import plan_footsteps
    from hexopt.footsteps.walker import LegGeometry
    from hexopt.gait import GaitOptions, make_gait
    from hexopt.progress import progress_bar
    from hexopt.robot import load_robot

    if args.seeds < 1:
        raise SystemExit("--seeds must be at least 1")
    robot = load_robot("snake_monster")
    geom = LegGeometry.from_robot(robot)
    gait = make_gait(GaitOptions(type="tripod"), robot.leg_names, robot.hip_positions)
    fixed = args.baseline_stride if args.baseline_stride is not None else geom.default_stride()
    configs = {
        "adaptive": PlannerOptions(),
        "baseline": PlannerOptions(stride=fixed, max_stride=fixed, stretch_levels=0, route=False),
    }
    seeds = range(args.first_seed, args.first_seed + args.seeds)
    families: dict[str, Any] = {}
    with progress_bar(total=len(args.families) * len(seeds), desc="crossings") as bar:
        for family in args.families:
            runs: dict[str, list[dict[str, Any]]] = {name: [] for name in configs}
            for seed in seeds:
                crossing = random_crossing(family, seed)
                for name, options in configs.items():
                    t0 = time.perf_counter()
                    try:
                        plan = plan_footsteps(
                            crossing.terrain, crossing.cost, None, geom, gait, (0.0, 0.0, 0.0),
                            crossing.goal, options,
                        )  # fmt: skip
                        result = {
                            "seed": seed, "ok": True, "phases": len(plan.phases),
                            "longest_step_m": plan.meta["longest_step"],
                            "stretched_steps": plan.meta["stretched_steps"],
                            "routed": plan.meta["route"] is not None,
                        }  # fmt: skip
                    except PlanningError as error:
                        result = {"seed": seed, "ok": False, "error": error.message[:160]}
                    result["time_s"] = time.perf_counter() - t0
                    result |= {"params": crossing.params} if name == "adaptive" else {}
                    runs[name].append(result)
                bar.update(1)
            families[family] = _summary(runs)
    return {
        "benchmark": "crossings",
        "seeds": list(seeds),
        "baseline_stride_m": fixed,
        "families": families,
    }


def _summary(runs: dict[str, list[dict[str, Any]]]) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for name, results in runs.items():
        ok = [r for r in results if r["ok"]]
        times = [r["time_s"] for r in results]
        out[name] = {
            "success_rate": len(ok) / len(results),
            "solved": f"{len(ok)}/{len(results)}",
            "median_time_s": statistics.median(times),
            "max_time_s": max(times),
            "mean_phases": statistics.mean(r["phases"] for r in ok) if ok else None,
            "longest_step_m": max((r["longest_step_m"] for r in ok), default=None),
            "mean_stretched_steps": statistics.mean(r["stretched_steps"] for r in ok)
            if ok
            else None,
            "routed": sum(r["routed"] for r in ok),
            "failed_seeds": [r["seed"] for r in results if not r["ok"]],
        }
    both = [
        (a["time_s"], b["time_s"])
        for a, b in zip(runs["adaptive"], runs["baseline"])
        if a["ok"] and b["ok"]
    ]
    out["time_ratio_adaptive_over_baseline"] = (
        statistics.median(a / b for a, b in both) if both else None
    )
    out["runs"] = runs["adaptive"]
    return out
