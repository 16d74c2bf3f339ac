"""``hexopt bench terrains``: terrain families × difficulty levels, scored against exact geometry.

For every level (a family of :mod:`hexopt.terrain.families` with some parameters pinned) and
every seed (``--first-seed`` on, held out of the default model's training), the benchmark
draws a 2.3 m × 1.2 m map at 1 cm, computes the cost map of ``--model`` and scores it against
the family's truth (:func:`hexopt.learning.family_data.costmap_accuracy`: safe cells accepted,
cost < 0.5; hole cells rejected, cost ≥ 0.5; DEM crops against the oracle), then runs the
footstep search from (0, 0) to x = 1.4 m (±0.1 m) with the default planner options (or
``--stride``). Reported per level: the accuracies pooled over the seeds' cells, the share of
seeds whose search reached the goal (and how many planned footholds lie on hole cells of the
truth, over all seeds), and the median cost-map and search wall times (the machine
may be shared: compare times within one run). ``--markdown PATH`` also writes the table.
``--leave-out FAMILY`` trains the default recipe without that family first (seeded, a few
minutes) and scores that model instead: generalisation to a family never seen.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from typing import Any

import numpy as np

DESCRIPTION = "terrain families x levels: cost-map accuracy vs exact geometry, search success"
STONES = {"gap": 0.035, "depth": 0.18}
LEVELS: dict[str, tuple[str, dict[str, Any]]] = {
    "stones 6 cm, 20 % missing": ("stones", {"stone_size": 0.06, "missing": 0.2, **STONES}),
    "stones 9 cm, 0 % missing": ("stones", {"stone_size": 0.09, "missing": 0.0, **STONES}),
    "stones 9 cm, 20 % missing": ("stones", {"stone_size": 0.09, "missing": 0.2, **STONES}),
    "stones 9 cm, 40 % missing": ("stones", {"stone_size": 0.09, "missing": 0.4, **STONES}),
    "stones 12 cm, 20 % missing": ("stones", {"stone_size": 0.12, "missing": 0.2, **STONES}),
    "stones 14 cm, 20 % missing": ("stones", {"stone_size": 0.14, "missing": 0.2, **STONES}),
    "trench 4 cm": ("trench", {"gap_width": 0.04, "depth": 0.25}),
    "trench 8 cm": ("trench", {"gap_width": 0.08, "depth": 0.25}),
    "trench 12 cm": ("trench", {"gap_width": 0.12, "depth": 0.25}),
    "trench 16 cm": ("trench", {"gap_width": 0.16, "depth": 0.25}),
    "stairs, 2 cm risers": ("stairs", {"riser": 0.02}),
    "stairs, 4 cm risers": ("stairs", {"riser": 0.04}),
    "stairs, 6 cm risers": ("stairs", {"riser": 0.06}),
    "rubble, rocks to 4 cm": ("rubble", {"rock_height": 0.04}),
    "rubble, rocks to 8 cm": ("rubble", {"rock_height": 0.08}),
    "slope 5°": ("slope", {"angle": float(np.radians(5.0))}),
    "slope 10°": ("slope", {"angle": float(np.radians(10.0))}),
    "slope 15°": ("slope", {"angle": float(np.radians(15.0))}),
    "blocks": ("blocks", {}),
    "DEM crops (vs oracle)": ("dem", {}),
}
QUICK = ("stones 9 cm, 20 % missing", "trench 12 cm", "stairs, 4 cm risers", "slope 10°")
GOAL_X = 1.4


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of the benchmark."""
    parser.add_argument("--seeds", type=int, default=20, help="random seeds per level [20]")
    from hexopt.learning.training import HELD_OUT_SEED

    parser.add_argument(
        "--first-seed",
        type=int,
        default=HELD_OUT_SEED,
        help=f"first seed [{HELD_OUT_SEED}: the first never trained on]",
    )
    parser.add_argument("--quick", action="store_true", help="4 levels, 3 seeds")
    parser.add_argument("--levels", nargs="*", default=None, help="only levels containing these")
    parser.add_argument("--model", default="default", help="'default', 'oracle' or a model file")
    parser.add_argument("--leave-out", default=None, metavar="FAMILY", help="train without it")
    parser.add_argument("--no-search", action="store_true", help="cost maps only")
    parser.add_argument("--stride", type=float, default=None, help="planner stride [m]")
    parser.add_argument("--markdown", default=None, metavar="PATH", help="write the table here")


def _model(args: argparse.Namespace) -> Any:
    from hexopt.learning.costmap import resolve_model
    from hexopt.terrain import make_terrain

    if args.leave_out:
        from hexopt.learning.training import build_default_model

        return build_default_model(0, progress=True, leave_out=(args.leave_out,))
    return resolve_model(None if args.model == "default" else args.model, make_terrain("flat"))


def _search(
    terrain: Any, costmap: Any, hole: Any, args: argparse.Namespace
) -> tuple[bool, float, str, int]:
    """Plan from (0, 0) to the goal; success, time, why not, footholds on hole cells."""
    from hexopt.errors import HexoptError
    from hexopt.footsteps.options import PlannerOptions
    from hexopt.footsteps.planner import plan_footsteps
    from hexopt.footsteps.search import Goal
    from hexopt.footsteps.walker import LegGeometry
    from hexopt.gait import GaitOptions, make_gait
    from hexopt.robot import load_robot

    robot = load_robot("snake_monster")
    geom = LegGeometry.from_robot(robot)
    gait = make_gait(GaitOptions(type="tripod"), robot.leg_names, robot.hip_positions)
    options = PlannerOptions(stride=args.stride) if args.stride else PlannerOptions()
    start = time.perf_counter()
    try:
        plan = plan_footsteps(
            terrain, costmap.cost, costmap.valid, geom, gait, (0.0, 0.0, 0.0),
            Goal(GOAL_X, 0.0, 0.1), options,
        )  # fmt: skip
    except HexoptError as error:
        return False, time.perf_counter() - start, str(error.message)[:80], 0
    seconds = time.perf_counter() - start
    feet = np.concatenate([phase.footholds for phase in plan.phases])
    iy, ix = terrain.cell_of(feet[:, 0], feet[:, 1])
    return True, seconds, "", int(hole[iy, ix].sum())


def run_level(name: str, model: Any, seeds: list[int], args: argparse.Namespace) -> dict:
    """Score one level over ``seeds``; return its row."""
    from hexopt.learning.costmap import compute_costmap
    from hexopt.learning.family_data import truth_masks
    from hexopt.terrain.families import make_family

    family, pinned = LEVELS[name]
    counts = {"safe": 0, "safe_ok": 0, "hole": 0, "hole_ok": 0}
    successes, t_map, t_search, failures, on_holes = 0, [], [], [], 0
    for seed in seeds:
        terrain = make_family(family, seed, **pinned)
        start = time.perf_counter()
        costmap = compute_costmap(terrain.heightmap, model)
        t_map.append(time.perf_counter() - start)
        safe, hole = (m & costmap.valid for m in truth_masks(terrain))
        accepted = costmap.cost < 0.5
        counts["safe"] += int(safe.sum())
        counts["safe_ok"] += int((accepted & safe).sum())
        counts["hole"] += int(hole.sum())
        counts["hole_ok"] += int((~accepted & hole).sum())
        if not args.no_search:
            ok, seconds, why, wrong = _search(terrain.heightmap, costmap, hole, args)
            successes += ok
            on_holes += wrong
            t_search.append(seconds)
            if not ok:
                failures.append(f"{seed}: {why}")
    row = {
        "level": name,
        "family": family,
        "reference": "oracle" if family == "dem" else "exact",
        "seeds": len(seeds),
        "safe_cells": counts["safe"],
        "safe_accepted": counts["safe_ok"] / counts["safe"] if counts["safe"] else None,
        "hole_cells": counts["hole"],
        "hole_rejected": counts["hole_ok"] / counts["hole"] if counts["hole"] else None,
        "costmap_s_median": statistics.median(t_map),
    }
    if not args.no_search:
        row |= {
            "search_success": successes / len(seeds),
            "footholds_on_holes": on_holes,
            "search_s_median": statistics.median(t_search),
            "search_failures": failures[:5],
        }
    return row


def markdown(rows: list[dict], model_name: str) -> str:
    """The benchmark table in Markdown."""

    def pct(value: float | None) -> str:
        return "—" if value is None else f"{100 * value:.1f} %"

    lines = [
        f"Model: `{model_name}`.",
        "",
        "| level | seeds | safe cells accepted | hole cells rejected | search success "
        "| cost map [s] | search [s] |",
        "|---|---:|---:|---:|---:|---:|---:|",
    ]
    for r in rows:
        search = pct(r.get("search_success")) if "search_success" in r else "—"
        t_search = f"{r['search_s_median']:.1f}" if "search_s_median" in r else "—"
        lines.append(
            f"| {r['level']} | {r['seeds']} | {pct(r['safe_accepted'])} "
            f"| {pct(r['hole_rejected'])} | {search} | {r['costmap_s_median']:.1f} | {t_search} |"
        )
    return "\n".join(lines) + "\n"


def run(args: argparse.Namespace) -> dict[str, Any]:
    """Run every level; return the rows (and write the Markdown table if asked)."""
    from hexopt.progress import progress_bar

    n_seeds = 3 if args.quick else args.seeds
    names = list(QUICK if args.quick else LEVELS)
    if args.levels:
        names = [n for n in names if any(part in n for part in args.levels)]
    if args.leave_out:
        names = [n for n in names if LEVELS[n][0] == args.leave_out]
    from hexopt.learning.training import HELD_OUT_SEED

    seeds = list(range(args.first_seed, args.first_seed + n_seeds))
    held_out = args.first_seed >= HELD_OUT_SEED
    if not held_out:
        warning = (
            f"warning: seeds below {HELD_OUT_SEED} are not held out: the default model "
            "trains on seeds 0 ... n - 1 of every family (FAMILY_MAPS)"
        )
        print(warning, file=sys.stderr)
    model = _model(args)
    start = time.perf_counter()
    rows = [run_level(n, model, seeds, args) for n in progress_bar(names, desc="levels")]
    table = markdown(rows, model.name)
    if args.markdown:
        from hexopt.io.atomic import write_text_atomic

        write_text_atomic(args.markdown, table)
    return {
        "model": model.name,
        "seeds": seeds,
        "seeds_held_out": held_out,
        "stride": args.stride,
        "seconds": time.perf_counter() - start,
        "rows": rows,
        "markdown": table,
    }
