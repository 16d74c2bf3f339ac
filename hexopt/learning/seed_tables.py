"""Run the seed tables and write them: Markdown + CSV per table, Figure 9, and a JSON record.

:func:`run_seed_tables` computes everything first and only then writes the files (each one
atomically), so a failure leaves no partial set of outputs.
"""

from __future__ import annotations

import csv
import io
import time
from pathlib import Path
from typing import Any

import numpy as np

from hexopt.io.atomic import ensure_output_dir, write_json_atomic, write_text_atomic
from hexopt.learning.experiments import (
    ExperimentConfig,
    baselines,
    config_dict,
    make_split,
    table1,
    table1_robust,
    table2,
)

TABLE1_COLUMNS = (
    ("features", "features"),
    ("incoming", "incoming"),
    ("n_train", "training patches"),
    ("template_acc", "template acc."),
    ("incoming_acc", "incoming acc."),
    ("train_acc", "total training acc."),
    ("test20", "test acc. (20)"),
    ("test_large", "test acc. (large)"),
    ("nonzero_weights", "non-zero w"),
)
TABLE1B_COLUMNS = (
    ("features", "features"),
    ("incoming", "incoming"),
    ("train_acc", "training acc."),
    ("test20", "test acc. (20)"),
    ("test_large", "test acc. (large)"),
    ("nonzero_weights", "non-zero w"),
)
TABLE2_COLUMNS = (
    ("task", "forest"),
    ("node_size", "node size"),
    ("templates", "training templates"),
    ("incoming", "+ incoming"),
    ("n_train", "training patches"),
    ("train_acc", "training acc."),
    ("test20", "test acc. (20)"),
    ("test_large", "test acc. (large)"),
    ("test_large_cost_corr", "cost corr. (large)"),
)


def _cell(row: dict[str, Any], key: str) -> str:
    if f"{key}_ci_low" in row:  # a test accuracy with its 95 % interval
        return (
            f"{100 * row[f'{key}_acc']:.1f} % [{100 * row[f'{key}_ci_low']:.0f}, "
            f"{100 * row[f'{key}_ci_high']:.0f}]"
        )
    if key not in row:
        return "—"
    value = row[key]
    if key.endswith("_corr"):
        return f"{value:.2f}"
    if key.endswith("_acc"):
        return f"{100 * value:.1f} %"
    return str(value)


def markdown_table(rows: list[dict[str, Any]], columns: tuple[tuple[str, str], ...]) -> str:
    """Format ``rows`` as a Markdown table with the given ``(key, heading)`` columns."""
    lines = [
        "| " + " | ".join(h for _, h in columns) + " |",
        "|" + "|".join("---:" for _ in columns) + "|",
    ]
    lines += ["| " + " | ".join(_cell(r, k) for k, _ in columns) + " |" for r in rows]
    return "\n".join(lines) + "\n"


def csv_table(rows: list[dict[str, Any]]) -> str:
    """Format ``rows`` as CSV with every field (accuracies as fractions, CI bounds apart)."""
    buffer = io.StringIO()
    fields = list(dict.fromkeys(key for row in rows for key in row))
    writer = csv.DictWriter(buffer, fieldnames=fields, lineterminator="\n", restval="")
    writer.writeheader()
    writer.writerows(rows)
    return buffer.getvalue()


def _notes(config: ExperimentConfig, base: dict[str, Any], seconds: float) -> str:
    big, small = base["test_large"], base["test20"]
    sets = [
        f"{d['n']} patches ({100 * d['bad_fraction']:.0f} % bad, majority-class accuracy "
        f"{100 * d['majority_acc']:.0f} %)"
        for d in (small, big)
    ]
    return (
        "\nProtocol: labels from the hexopt oracle (spherical foot r = 0.0254 m, μ = 0.9), not "
        "from a human expert; training and test patches come from disjoint halves of each DEM "
        "(no shared height), checked before every fit. Test accuracies show Wilson 95 % "
        f"intervals in brackets. Seed {config.seed}; h = {config.h:g} m⁻², λ = {config.lam:g}; "
        f"forests of {config.n_trees} trees, max_features = 1/3. Test sets: {sets[0]} and "
        f"{sets[1]}. Computed in {seconds:.0f} s.\n"
    )


def _overlap(a: dict[str, Any], b: dict[str, Any], key: str) -> bool:
    return a[f"{key}_ci_low"] <= b[f"{key}_ci_high"] and b[f"{key}_ci_low"] <= a[f"{key}_ci_high"]


def observations(rows1: list[dict], rows2: list[dict], base: dict[str, Any]) -> str:
    """Plain-language findings read off the numbers (not written by hand)."""
    labelled = [(f"L1-LR {r['features']} + {r['incoming']}", r) for r in rows1] + [
        (
            f"forest {r['task']} node {r['node_size']}, {r['templates']} templates + "
            f"{r['incoming']}",
            r,
        )
        for r in rows2
    ]
    ranked = sorted(labelled, key=lambda item: -item[1]["test_large_acc"])
    lines = ["", "Findings (computed from the tables above):", ""]
    if len(ranked) > 1:
        (best, b), (second, s2) = ranked[0], ranked[1]
        separated = "overlap" if _overlap(b, s2, "test_large") else "do not overlap"
        lines.append(
            f"- Best on the large test set: {best} ({100 * b['test_large_acc']:.1f} %); "
            f"its 95 % interval and that of the runner-up ({second}, "
            f"{100 * s2['test_large_acc']:.1f} %) {separated}."
        )
    everyone = [r for _, r in labelled]
    all_overlap = all(_overlap(a, b, "test20") for a in everyone for b in everyone)
    lines.append(
        "- On the 20-patch test set the 95 % intervals of "
        + ("all methods overlap: it cannot rank them." if all_overlap else "some methods differ.")
    )
    majority = base["test_large"]["majority_acc"]
    at_chance = [n for n, r in labelled if r["test_large_acc"] <= majority + 0.01]
    if at_chance:
        lines.append(
            f"- At or below the majority-class accuracy ({100 * majority:.0f} %) on the large "
            f"set: {'; '.join(at_chance)}."
        )
    lines.append(
        "- Differences from the founding report are expected: our labels come from a physical "
        "oracle, not a human; train and test patches come from disjoint map halves; and the "
        "large test set has intervals narrow enough to rank methods, which 20 patches do not."
    )
    return "\n".join(lines) + "\n"


def _row_label(row: dict[str, Any]) -> str:
    if "features" in row:
        return f"L1-LR {row['features']} features + {row['incoming']} incoming"
    return (
        f"forest {row['task']} node {row['node_size']}, {row['templates']} templates + "
        f"{row['incoming']} incoming"
    )


def seed_variation(
    config: ExperimentConfig, seeds: list[int], progress: bool = False
) -> list[dict[str, Any]]:
    """Rerun both tables for each seed (new split and draws); large-test accuracy per row.

    Returns:
        One row per table row: its label, the mean, standard deviation, minimum and maximum of
        the large-test-set accuracy over ``seeds``, and the seeds.

    """
    from dataclasses import replace

    by_label: dict[str, list[float]] = {}
    for seed in seeds:
        run = replace(config, seed=seed, figure=False)
        split = make_split(run)
        rows = table1(split, run)[0] + table2(split, run, progress)[0]
        for row in rows:
            by_label.setdefault(_row_label(row), []).append(row["test_large_acc"])
    return [
        {
            "method": label,
            "mean_acc": float(np.mean(accs)),
            "sd_acc": float(np.std(accs, ddof=1)) if len(accs) > 1 else 0.0,
            "min_acc": float(np.min(accs)),
            "max_acc": float(np.max(accs)),
            "seeds": len(accs),
        }
        for label, accs in by_label.items()
    ]


def seeds_markdown(rows: list[dict[str, Any]]) -> str:
    """Format :func:`seed_variation` rows as a Markdown table."""
    lines = [
        "| method | mean test acc. (large) | sd | min | max | seeds |",
        "|---|---:|---:|---:|---:|---:|",
    ]
    lines += [
        f"| {r['method']} | {100 * r['mean_acc']:.1f} % | {100 * r['sd_acc']:.1f} | "
        f"{100 * r['min_acc']:.1f} % | {100 * r['max_acc']:.1f} % | {r['seeds']} |"
        for r in rows
    ]
    return "\n".join(lines) + "\n"


def run_seed_tables(
    config: ExperimentConfig,
    out_dir: str | Path,
    progress: bool = True,
    repeat_seeds: int = 1,
) -> dict[str, Any]:
    """Compute Tables 1 and 2 and Figure 9, then write them to ``out_dir``.

    Writes ``table1.md``, ``table1.csv``, ``table2.md``, ``table2.csv``, ``figure9.png``,
    ``tables.md`` (both tables with the protocol notes) and ``seed_tables.json`` (Figure 9 only
    with ``config.figure``). With ``repeat_seeds > 1`` the tables are rerun for the seeds
    ``seed … seed + repeat_seeds − 1`` (new split, draws and forests each time) and
    ``seeds.md`` / ``seeds.csv`` give the spread of the large-test accuracy of every row.

    Returns:
        The JSON record (settings, baselines, rows, file names, time).

    Raises:
        OutputError: ``out_dir`` cannot be written.
        HexoptError: a test patch leaked into training (never expected).

    """
    from hexopt.learning.costmap import compute_costmap
    from hexopt.learning.model import oracle_model

    start = time.perf_counter()
    split = make_split(config)
    rows1, l1_models = table1(split, config)
    rows2, forests = table2(split, config, progress)
    rows1b = table1_robust(split, config) if config.robust else []
    base = baselines(split)
    figure_models = [oracle_model()] if config.figure else []
    bank = config.banks[-1]
    if config.figure and (bank, max(config.incoming)) in l1_models:
        figure_models.append(l1_models[(bank, max(config.incoming))])
    key = (bank, config.node_sizes[0], config.forest_incoming)
    if config.figure and key in forests:
        figure_models.append(forests[key])
    heightmaps = split.heightmaps.values() if figure_models else []
    maps = [[compute_costmap(hm, m) for m in figure_models] for hm in heightmaps]
    seeds = list(range(config.seed, config.seed + max(1, repeat_seeds)))
    variation = seed_variation(config, seeds, progress) if len(seeds) > 1 else []
    seconds = time.perf_counter() - start

    folder = ensure_output_dir(out_dir)
    md1 = markdown_table(rows1, TABLE1_COLUMNS)
    md2 = markdown_table(rows2, TABLE2_COLUMNS)
    notes = _notes(config, base, seconds)
    from hexopt.learning.plot import plot_costmap_grid

    files = ["table1.md", "table1.csv", "table2.md", "table2.csv", "tables.md"]
    if maps:
        title = (
            "Figure 9 (like the report's): foothold cost. Dashed line: train | test halves "
            "(jacksboro trained on the left, topobathy on the right)"
        )
        cuts = [hm.origin[0] + (hm.nx // 2 - 0.5) * hm.resolution for hm in heightmaps]
        plot_costmap_grid(maps, folder / "figure9.png", title, cuts)
        files.append("figure9.png")
    write_text_atomic(folder / "table1.md", md1)
    write_text_atomic(folder / "table1.csv", csv_table(rows1))
    write_text_atomic(folder / "table2.md", md2)
    write_text_atomic(folder / "table2.csv", csv_table(rows2))
    md1b = ""
    if rows1b:
        md1b = (
            "\n## Table 1b: seed features vs robust features (L1-LR, incoming patches only)\n\n"
            + markdown_table(rows1b, TABLE1B_COLUMNS)
        )
        write_text_atomic(folder / "table1b.md", md1b)
        write_text_atomic(folder / "table1b.csv", csv_table(rows1b))
        files += ["table1b.md", "table1b.csv"]
    tables = (
        "# Seed tables\n\n## Table 1: L1-LR (h = "
        f"{config.h:g}, λ = {config.lam:g})\n\n{md1}{md1b}\n## Table 2: random forest\n\n"
        f"{md2}{notes}{observations(rows1, rows2, base)}"
    )
    if variation:
        md_seeds = seeds_markdown(variation)
        write_text_atomic(folder / "seeds.md", md_seeds)
        write_text_atomic(folder / "seeds.csv", csv_table(variation))
        files += ["seeds.md", "seeds.csv"]
        tables += (
            f"\n## Over seeds {seeds[0]}–{seeds[-1]} (new split, draws and forests each)\n\n"
            f"{md_seeds}"
        )
    write_text_atomic(folder / "tables.md", tables)
    record = {
        "config": config_dict(config),
        "baselines": base,
        "table1": rows1,
        "table1_robust": rows1b,
        "table2": rows2,
        "seed_variation": variation,
        "seconds": seconds,
        "files": sorted(files),
    }
    write_json_atomic(folder / "seed_tables.json", record)
    record["markdown"] = tables
    return record
