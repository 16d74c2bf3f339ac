"""``hexopt experiments rl``: the RL cost beside the supervised ones, on held-out terrains.

**Protocol.** Held-out maps (:func:`~.terrain_sets.evaluation_terrain`: seeds no training or
tuning run ever draws) of two families the RL model trained on — ``stones`` of side 9–16 cm
and ``trench`` of 4–12 cm width, issue 12's target (the ``"target"`` kind) — and of a family
absent from its training (``blocks``; the run refuses an RL model that trained on it). On each
map every cost model gives a cost map:

- ``rl``: the shipped RL model (``--model rl``) or ``--rl FILE``;
- ``l1lr``: the shipped default L1-LR model;
- ``forest``: a random forest on raw patch heights trained here on oracle labels of
  ``forest_terrains`` tuning maps of the RL model's training families;
- ``oracle``: the oracle's cost;
- ``geometric``: :func:`hexopt.footsteps.geometric_cost` (edges and steep cells forbidden).

**Walk success** on ``seeds`` maps per family: the footstep search from (0, 0) to
(``GOAL_X``, 0) — beyond every held-out trench — over that cost map, then the plan executed
step by step in MuJoCo (:func:`.walks.plan_and_walk`): success = a plan was found and every
simulated step held (no fall, no lost contact, slip ≤ 2 cm). Rates carry Wilson 95 %
intervals.

**Cost-map accuracy** (:mod:`.accuracy`) on ``accuracy_seeds`` maps of each of
:data:`ACCURACY_SETS` — target stones and trenches (the first ``seeds`` of them are the walked
ones) and stones over the family's whole range: safe cells accepted, hole cells rejected,
pooled with Wilson intervals, the worst map, the maps meeting the target by themselves, and
the AUC.

``maps="tuning"`` (``--maps tuning``) runs the same on the tuning maps instead: where the
calibration of the RL cost was chosen, never where it is reported.

Writes ``rl_experiment.csv`` (one row per walk), ``rl_accuracy.csv`` (one row per map ×
model), ``rl_experiment.md`` (the tables), ``rl_experiment.png`` (success rates with
intervals) and ``rl_experiment.json`` (everything, with the episodes and learning time of the
RL model and the wall time of the experiment).
"""

from __future__ import annotations

import csv
import io
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from hexopt.errors import ConfigError
from hexopt.io.atomic import (
    ensure_output_dir,
    save_figure_atomic,
    write_json_atomic,
    write_text_atomic,
)
from hexopt.learning.experiments import wilson_interval
from hexopt.learning.reinforcement.accuracy import map_accuracy, pooled
from hexopt.learning.reinforcement.terrain_sets import SEED_SETS, evaluation_terrain
from hexopt.terrain.heightmap import HeightMap

FAMILIES = ("stones", "trench", "blocks")
#: Map sets where the cost-map accuracy is measured: name → (family, kind of
#: :mod:`.terrain_sets`). Issue 12's target is judged on the first two.
ACCURACY_SETS = {
    "stones": ("stones", "target"),
    "trench": ("trench", "target"),
    "stones, family range": ("stones", "family"),
}
#: The family the RL model must not have trained on.
ABSENT_FAMILY = "blocks"
MODELS = ("rl", "l1lr", "forest", "oracle", "geometric")
#: Goal of the walks [m] (held-out trenches end by 1.12 m).
GOAL_X = 1.4
#: Tuning maps of the forest start at this index (the calibration's are 0, 1, ...).
FOREST_TUNING_INDEX = 1000


def _forest(n_terrains: int, families: tuple[str, ...], seed: int) -> Any:
    from hexopt.learning.datasets import sample_cells, terrain_patches
    from hexopt.learning.forest import ForestConfig, train_forest

    rng = np.random.default_rng(seed)
    parts = []
    for k in range(n_terrains):
        family = families[k % len(families)]
        hm = evaluation_terrain(family, FOREST_TUNING_INDEX + k, "tuning").heightmap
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


def _rl_info(rl_model: str | Path) -> dict[str, Any]:
    from hexopt.learning.model_io import SHIPPED_MODELS, load_model

    path = SHIPPED_MODELS.get(str(rl_model), rl_model)
    info = dict(load_model(path).info)
    if ABSENT_FAMILY in info.get("families", []):
        raise ConfigError(
            "rl", str(rl_model), f"the RL model trained on {ABSENT_FAMILY!r}, the held-out family"
        )
    return info


def run_rl_experiment(
    out: str | Path,
    *,
    seeds: int = 10,
    accuracy_seeds: int = 20,
    maps: str = "held-out",
    rl_model: str | Path = "rl",
    forest_terrains: int = 6,
    seed: int = 0,
    progress: bool = True,
    on_row: Callable[[dict[str, Any]], None] | None = None,
) -> dict[str, Any]:
    """Run the protocol of the module doc into folder ``out``; return the summary.

    Args:
        out: Output folder.
        seeds: Maps walked per family (0: accuracy only).
        accuracy_seeds: Maps of stones and trenches scored (at least ``seeds``).
        maps: ``"held-out"`` (the report) or ``"tuning"`` (where choices are made).
        rl_model: The RL model (name or file).
        forest_terrains: Tuning maps the forest trains on.
        seed: Seed of the forest.
        progress: Show a progress bar.
        on_row: Called with every walk row as it is measured.

    Raises:
        ConfigError: the RL model trained on the held-out family, bad counts or ``maps``.

    """
    from hexopt.learning.reinforcement.walks import plan_and_walk
    from hexopt.progress import progress_bar
    from hexopt.robot import load_robot

    if seeds < 0 or accuracy_seeds < max(1, seeds):
        raise ConfigError("seeds", (seeds, accuracy_seeds), "need seeds ≥ 0, accuracy ≥ seeds")
    if maps not in SEED_SETS:
        raise ConfigError("maps", maps, f"must be one of {', '.join(SEED_SETS)}")
    rl_info = _rl_info(rl_model)
    folder = ensure_output_dir(out)
    robot = load_robot("snake_monster")
    t0 = time.perf_counter()
    training = tuple(rl_info.get("families", ("stones", "trench", "rubble")))
    models: dict[str, Any] = {"rl": rl_model, "l1lr": "default", "oracle": "oracle"}
    models["forest"] = _forest(forest_terrains, training, seed)
    models["geometric"] = "geometric"
    forest_time = time.perf_counter() - t0
    walks: list[dict[str, Any]] = []
    scored: list[dict[str, Any]] = []
    jobs = [(f, "target", k) for f in FAMILIES for k in range(seeds)]
    jobs += [(family, kind, k) for family, kind in ACCURACY_SETS.values()
             for k in range(accuracy_seeds) if (family, kind, k) not in jobs]  # fmt: skip
    sets = {v: name for name, v in ACCURACY_SETS.items()}
    for family, kind, k in progress_bar(jobs, desc="experiments rl", disable=not progress):
        ft = evaluation_terrain(family, k, maps, kind=kind)
        for name, (cost, valid) in _cost_maps(ft.heightmap, models).items():
            if (family, kind) in sets and k < accuracy_seeds:
                scored.append({"set": sets[family, kind], "seed": ft.seed, "model": name,
                               **map_accuracy(ft, cost, valid)})  # fmt: skip
            if k >= seeds or kind != "target":
                continue
            t1 = time.perf_counter()
            plan, outcome, reason = plan_and_walk(robot, ft.heightmap, cost, valid, GOAL_X)
            row = {
                "family": family,
                "seed": ft.seed,
                "model": name,
                "planned": plan is not None,
                "success": bool(outcome is not None and outcome.success),
                "failure": reason,
                "steps": outcome.steps if outcome else 0,
                "time_s": round(time.perf_counter() - t1, 2),
            }
            walks.append(row)
            if on_row is not None:
                on_row(row)
    summary = _summary(walks, scored, seeds, accuracy_seeds, rl_info, str(rl_model))
    summary["maps"] = maps
    summary["forest_training_time_s"] = round(forest_time, 1)
    summary["wall_time_s"] = round(time.perf_counter() - t0, 1)
    _write(folder, walks, scored, summary)
    return summary


def _summary(
    walks: list[dict[str, Any]],
    maps: list[dict[str, Any]],
    seeds: int,
    accuracy_seeds: int,
    rl_info: dict[str, Any],
    rl: str,
) -> dict[str, Any]:
    table: dict[str, Any] = {}
    accuracy: dict[str, Any] = {}
    for model in MODELS:
        for family in FAMILIES:
            sel = [r for r in walks if r["model"] == model and r["family"] == family]
            k = sum(r["success"] for r in sel)
            table[f"{model}/{family}"] = {
                "walks": len(sel),
                "successes": k,
                "rate": k / len(sel) if sel else float("nan"),
                "wilson95": list(wilson_interval(k, len(sel))),
            }
        for name in ACCURACY_SETS:
            sel = [m for m in maps if m["model"] == model and m["set"] == name]
            accuracy[f"{model}/{name}"] = pooled(sel)
    return {
        "protocol": "hexopt experiments rl (hexopt.learning.reinforcement.experiment)",
        "rl_model": rl,
        "rl_trained_on": rl_info.get("families"),
        "rl_episodes": rl_info.get("episodes"),
        "rl_learning_wall_time_s": rl_info.get("wall_time_s"),
        "held_out_families": list(FAMILIES),
        "absent_from_training": ABSENT_FAMILY,
        "walk_maps_per_family": seeds,
        "accuracy_maps_per_family": accuracy_seeds,
        "table": table,
        "accuracy": accuracy,
    }


def _percent(low_high: list[float]) -> str:
    return f"{100 * low_high[0]:.0f}–{100 * low_high[1]:.0f} %"


def markdown_table(summary: dict[str, Any]) -> str:
    """The summary as two Markdown tables: walk successes per family, cost-map accuracy."""
    lines = [
        "| cost model | " + " | ".join(f"{f} walks (95 % CI)" for f in FAMILIES) + " |",
        "|---" * (len(FAMILIES) + 1) + "|",
    ]
    for model in MODELS:
        cells = []
        for family in FAMILIES:
            t = summary["table"][f"{model}/{family}"]
            cells.append(
                f"{t['successes']}/{t['walks']} ({_percent(t['wilson95'])})" if t["walks"] else "–"
            )
        lines.append(f"| {model} | " + " | ".join(cells) + " |")
    lines += [
        "",
        "| cost model | maps | safe accepted (95 % CI) | holes rejected (95 % CI) "
        "| worst map | maps meeting both targets | AUC |",
        "|---|---|---|---|---|---|---|",
    ]
    for model in MODELS:
        for name in ACCURACY_SETS:
            a = summary["accuracy"][f"{model}/{name}"]
            worst = (
                "–"
                if a["safe_accepted_worst_map"] is None
                else f"{100 * a['safe_accepted_worst_map']:.1f} % / "
                f"{100 * a['holes_rejected_worst_map']:.1f} %"
            )
            auc = "–" if a["auc_mean"] is None else f"{a['auc_mean']:.3f}"
            lines.append(
                f"| {model} | {name} | {100 * a['safe_accepted']:.1f} % "
                f"({_percent(a['safe_accepted_wilson95'])}) | {100 * a['holes_rejected']:.1f} % "
                f"({_percent(a['holes_rejected_wilson95'])}) | {worst} | "
                f"{a['maps_meeting_target']}/{a['maps']} | {auc} |"
            )
    return "\n".join(lines) + "\n"


def _csv(rows: list[dict[str, Any]]) -> str:
    stream = io.StringIO()
    writer = csv.DictWriter(stream, fieldnames=list(rows[0]), lineterminator="\n")
    writer.writeheader()
    writer.writerows(rows)
    return stream.getvalue()


def _write(
    folder: Path, walks: list[dict[str, Any]], maps: list[dict[str, Any]], summary: dict[str, Any]
) -> None:
    if walks:
        write_text_atomic(folder / "rl_experiment.csv", _csv(walks))
    write_text_atomic(folder / "rl_accuracy.csv", _csv(maps))
    write_text_atomic(folder / "rl_experiment.md", markdown_table(summary))
    write_json_atomic(folder / "rl_experiment.json", summary)
    if walks:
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
