"""``hexopt experiments rl``: the RL cost beside the supervised ones, on held-out terrains.

**Protocol.** Held-out terrains of the training families (``stones`` of 9–14 cm and
``trench`` of 4–12 cm, the ranges of issue 12's target; seeds
``HELD_OUT_SEED + k``, never drawn in training, whose seeds come from
``default_rng([seed, episode])``) and of a family absent from training (``blocks``), drawn by
:func:`~.terrains.draw_terrain`. On each, every cost model gives a cost map:

- ``rl``: the shipped RL model (``--model rl``) or ``--rl FILE``;
- ``l1lr``: the shipped default L1-LR model;
- ``forest``: a random forest on raw patch heights trained here on oracle labels of
  ``--forest-terrains`` terrains of the training families (seeds disjoint from both);
- ``oracle``: the oracle's cost;
- ``geometric``: :func:`hexopt.footsteps.geometric_cost` (edges and steep cells forbidden).

**Walk success**: the footstep search from (0, 0) to (``GOAL_X``, 0) over that cost map, then
the plan executed step by step in MuJoCo (:func:`.walks.plan_and_walk`): success = a plan was
found and every simulated step held (no fall, no lost contact, slip ≤ 2 cm). Rates carry
Wilson 95 % intervals.

**Cost-map accuracy** against the exact truth of stones and trenches (:func:`truth_masks`),
on the cells beyond the level start platform (``x > EVAL_FROM_X``: stone tops, and the ground
around the trench): accepted = fraction of safe cells with cost < 0.5, rejected = fraction of
hole cells with cost ≥ 0.5 (issue 10's measure); and the AUC of the cost between safe and hole
cells (1: every hole costs more than every safe cell, whatever the threshold).

Writes ``rl_experiment.csv`` (one row per terrain × model), ``rl_experiment.md`` (the tables),
``rl_experiment.png`` (success rates with intervals) and ``rl_experiment.json``.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy import ndimage

from hexopt.io.atomic import (
    ensure_output_dir,
    save_figure_atomic,
    write_json_atomic,
    write_text_atomic,
)
from hexopt.learning.experiments import wilson_interval
from hexopt.learning.reinforcement.terrains import draw_terrain
from hexopt.terrain.heightmap import HeightMap

HELD_OUT_SEED = 900_000
FAMILIES = ("stones", "trench", "blocks")
#: The held-out ranges of issue 12's target: stones ≥ 9 cm, trenches ≤ 12 cm [m].
HELD_OUT_SIZES = {"stones": (0.09, 0.14), "trench": (0.04, 0.12)}
TRAINING_FAMILIES = ("stones", "trench", "rubble")
MODELS = ("rl", "l1lr", "forest", "oracle", "geometric")
GOAL_X = 1.0
#: Foot radius + 1 cm placement error of the Snake Monster [m] (issue 10's safe definition).
SAFE_RADIUS = 0.0254 + 0.01
#: Cells this far [m] below the map's top are on the floor of a stone gap or a trench.
HOLE_DEPTH = 0.05
#: Accuracy is measured beyond the start platform (which ends at 0.45 m) [m].
EVAL_FROM_X = 0.5


def truth_masks(terrain: HeightMap) -> tuple[NDArray[np.bool_], NDArray[np.bool_]]:
    """``(safe, hole)`` of a stones or trench map (piecewise flat: tops and floors).

    Safe: every grid point within ``SAFE_RADIUS`` + one cell has the cell's height on a top
    face (so a foot of the robot's radius placed within 1 cm of the cell rests on a level
    top); hole: the cell lies more than ``HOLE_DEPTH`` below the map's highest level.
    """
    h = terrain.heights
    reach = (SAFE_RADIUS + terrain.resolution) / terrain.resolution
    r = int(np.ceil(reach))
    yy, xx = np.mgrid[-r : r + 1, -r : r + 1]
    footprint = xx**2 + yy**2 <= reach**2
    high = ndimage.maximum_filter(h, footprint=footprint, mode="nearest")
    low = ndimage.minimum_filter(h, footprint=footprint, mode="nearest")
    hole = h < h.max() - HOLE_DEPTH
    return (high - low < 1e-6) & ~hole, hole


def _forest(n_terrains: int, seed: int) -> Any:
    from hexopt.learning.datasets import sample_cells, terrain_patches
    from hexopt.learning.forest import ForestConfig, train_forest

    rng = np.random.default_rng(seed)
    parts = []
    for k in range(n_terrains):
        family = TRAINING_FAMILIES[k % len(TRAINING_FAMILIES)]
        hm = draw_terrain(family, HELD_OUT_SEED // 2 + k)
        parts.append(terrain_patches(hm, sample_cells(hm, 400, rng), f"{family}-{k}"))
    data = parts[0]
    for part in parts[1:]:
        data = data + part
    return train_forest(data, "classifier", ForestConfig(n_trees=100, seed=seed))


def _cost_maps(terrain: HeightMap, models: dict[str, Any]) -> dict[str, tuple[NDArray, NDArray]]:
    from hexopt.features import patch_valid_mask
    from hexopt.footsteps.geometric_cost import geometric_cost
    from hexopt.learning.costmap import compute_costmap

    out = {}
    for name, model in models.items():
        if name == "geometric":
            out[name] = (geometric_cost(terrain), patch_valid_mask(terrain))
        else:
            cm = compute_costmap(terrain, model, progress=False)
            out[name] = (cm.cost, cm.valid)
    return out


def run_rl_experiment(
    out: str | Path,
    *,
    seeds: int = 6,
    rl_model: str | Path = "rl",
    forest_terrains: int = 6,
    seed: int = 0,
    progress: bool = True,
    on_row: Callable[[dict[str, Any]], None] | None = None,
) -> dict[str, Any]:
    """Run the protocol of the module doc into folder ``out``; return the summary."""
    from hexopt.progress import progress_bar
    from hexopt.robot import load_robot

    folder = ensure_output_dir(out)
    robot = load_robot("snake_monster")
    t0 = time.perf_counter()
    models: dict[str, Any] = {"rl": rl_model, "l1lr": "default", "oracle": "oracle"}
    models["forest"] = _forest(forest_terrains, seed)
    models["geometric"] = "geometric"
    forest_time = time.perf_counter() - t0
    rows: list[dict[str, Any]] = []
    jobs = [(f, HELD_OUT_SEED + k) for f in FAMILIES for k in range(seeds)]
    for family, terrain_seed in progress_bar(jobs, desc="experiments rl", disable=not progress):
        terrain = draw_terrain(family, terrain_seed, size_range=HELD_OUT_SIZES.get(family))
        safe, hole = truth_masks(terrain)
        beyond = (terrain.x_coords > EVAL_FROM_X)[None, :]
        safe, hole = safe & beyond, hole & beyond
        for name, (cost, valid) in _cost_maps(terrain, models).items():
            t1 = time.perf_counter()
            from hexopt.learning.reinforcement.walks import plan_and_walk

            plan, outcome, reason = plan_and_walk(robot, terrain, cost, valid, GOAL_X)
            row = {
                "family": family,
                "seed": terrain_seed,
                "model": name,
                "planned": plan is not None,
                "success": bool(outcome is not None and outcome.success),
                "failure": reason,
                "steps": outcome.steps if outcome else 0,
                "safe_accepted": _fraction(cost < 0.5, safe & valid) if family != "blocks"
                else float("nan"),
                "holes_rejected": _fraction(cost >= 0.5, hole & valid) if family != "blocks"
                else float("nan"),
                "auc": _auc(cost, safe & valid, hole & valid) if family != "blocks"
                else float("nan"),
                "time_s": round(time.perf_counter() - t1, 2),
            }  # fmt: skip
            rows.append(row)
            if on_row is not None:
                on_row(row)
    summary = _summary(rows, seeds, forest_time, time.perf_counter() - t0, str(rl_model))
    _write(folder, rows, summary)
    return summary


def _auc(cost: NDArray, safe: NDArray[np.bool_], hole: NDArray[np.bool_]) -> float:
    """P(cost of a random hole cell > cost of a random safe cell), ties half."""
    if not safe.any() or not hole.any():
        return float("nan")
    from scipy.stats import mannwhitneyu

    statistic = mannwhitneyu(cost[hole], cost[safe], alternative="two-sided").statistic
    return float(statistic / (hole.sum() * safe.sum()))


def _fraction(hit: NDArray[np.bool_], mask: NDArray[np.bool_]) -> float:
    return float(hit[mask].mean()) if mask.any() else float("nan")


def _summary(
    rows: list[dict[str, Any]], seeds: int, forest_time: float, total: float, rl: str
) -> dict[str, Any]:
    table: dict[str, Any] = {}
    for model in MODELS:
        for family in FAMILIES:
            sel = [r for r in rows if r["model"] == model and r["family"] == family]
            k = sum(r["success"] for r in sel)
            lo, hi = wilson_interval(k, len(sel))
            acc = [r["safe_accepted"] for r in sel if np.isfinite(r["safe_accepted"])]
            rej = [r["holes_rejected"] for r in sel if np.isfinite(r["holes_rejected"])]
            auc = [r["auc"] for r in sel if np.isfinite(r["auc"])]
            table[f"{model}/{family}"] = {
                "walks": len(sel),
                "successes": k,
                "rate": k / len(sel) if sel else float("nan"),
                "wilson95": [lo, hi],
                "safe_accepted": float(np.mean(acc)) if acc else None,
                "holes_rejected": float(np.mean(rej)) if rej else None,
                "auc": float(np.mean(auc)) if auc else None,
            }
    return {
        "protocol": "hexopt experiments rl (hexopt.learning.reinforcement.experiment)",
        "rl_model": rl,
        "held_out_families": list(FAMILIES),
        "absent_from_training": "blocks",
        "seeds_per_family": seeds,
        "forest_training_time_s": round(forest_time, 1),
        "wall_time_s": round(total, 1),
        "table": table,
    }


def markdown_table(summary: dict[str, Any]) -> str:
    """The summary as a Markdown table: walk successes per family, cost-map accuracy."""
    lines = [
        "| cost model | " + " | ".join(f"{f} walks (95 % CI)" for f in FAMILIES)
        + " | stones: safe acc. / holes rej. / AUC | trench: safe acc. / holes rej. / AUC |",
        "|---" * (len(FAMILIES) + 3) + "|",
    ]  # fmt: skip
    for model in MODELS:
        cells = []
        for family in FAMILIES:
            t = summary["table"][f"{model}/{family}"]
            lo, hi = t["wilson95"]
            cells.append(f"{t['successes']}/{t['walks']} ({100 * lo:.0f}–{100 * hi:.0f} %)")
        for family in ("stones", "trench"):
            t = summary["table"][f"{model}/{family}"]
            acc, rej, auc = t["safe_accepted"], t["holes_rejected"], t["auc"]
            cells.append(
                "–"
                if acc is None or rej is None or auc is None
                else f"{100 * acc:.1f} % / {100 * rej:.1f} % / {auc:.2f}"
            )
        lines.append(f"| {model} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def _write(folder: Path, rows: list[dict[str, Any]], summary: dict[str, Any]) -> None:
    import csv
    import io

    stream = io.StringIO()
    writer = csv.DictWriter(stream, fieldnames=list(rows[0]), lineterminator="\n")
    writer.writeheader()
    writer.writerows(rows)
    write_text_atomic(folder / "rl_experiment.csv", stream.getvalue())
    write_text_atomic(folder / "rl_experiment.md", markdown_table(summary))
    write_json_atomic(folder / "rl_experiment.json", summary)
    plot_summary(summary, folder / "rl_experiment.png")


def plot_summary(summary: dict[str, Any], path: str | Path) -> Path:
    """Bar chart of the walk success rates per family and model, with Wilson intervals."""
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(8, 3.6), constrained_layout=True)
    width = 0.8 / len(MODELS)
    for m, model in enumerate(MODELS):
        for f, family in enumerate(FAMILIES):
            t = summary["table"][f"{model}/{family}"]
            lo, hi = t["wilson95"]
            x = f + (m - (len(MODELS) - 1) / 2) * width
            ax.bar(x, t["rate"], width, color=f"C{m}", label=model if f == 0 else None)
            low, high = max(0.0, t["rate"] - lo), max(0.0, hi - t["rate"])
            ax.errorbar(x, t["rate"], [[low], [high]], color="k", lw=1)
    ax.set_xticks(range(len(FAMILIES)))
    ax.set_xticklabels([f + (" (not trained on)" if f == "blocks" else "") for f in FAMILIES])
    ax.set_ylim(0, 1.05)
    ax.set_ylabel("walks that succeed in MuJoCo")
    ax.legend(ncol=len(MODELS), fontsize=8, loc="upper center", bbox_to_anchor=(0.5, 1.15))
    out = save_figure_atomic(fig, path, dpi=110)
    plt.close(fig)
    return out
