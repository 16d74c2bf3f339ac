"""``hexopt experiments``: the founding report's experiments and the default model.

- ``hexopt experiments seed-tables [--out DIR]``: Tables 1 and 2 and a Figure-9-like figure
  (see :mod:`hexopt.learning.experiments` for the protocol), printed and written as Markdown,
  CSV, PNG and JSON.
- ``hexopt experiments default-model [--out PATH]``: retrain the shipped default L1-LR model
  (:mod:`hexopt.learning.training`).
- ``hexopt experiments rl [--seeds N] [--rl MODEL] [--out DIR]``: the RL cost beside L1-LR,
  forest, oracle and geometric costs on held-out terrains: walk success in MuJoCo and cost-map
  accuracy (:mod:`hexopt.learning.reinforcement.experiment`).
- ``hexopt experiments train --labels CSV ... --learner l1lr|forest|forest-regressor --out
  FILE``: train a model on label files (from ``hexopt label``) and/or ``--oracle-terrain NAME``
  patches labelled by the oracle; ``.json`` for L1-LR, ``.joblib`` for forests; use it with
  ``hexopt costmap TERRAIN --model FILE``.
- ``hexopt experiments solvers [--problems FILES|GLOB] [--solvers LIST] [--repeats N]
  [--scheduler ADDRESS] [--cpu-limit S] [--timeout S] --out DIR``: every problem × solver
  configuration on Dask (:mod:`hexopt.comparison`): ``results.csv`` (resumable), ``runs/``,
  ``profiles.png``, ``summary.md``.
"""

from __future__ import annotations

import argparse
from pathlib import Path


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add ``hexopt experiments`` and its sub-commands."""
    parser = subparsers.add_parser("experiments", help="the report's tables; the default model")
    sub = parser.add_subparsers(dest="experiment", metavar="EXPERIMENT")

    tables = sub.add_parser("seed-tables", help="Tables 1 and 2 + Figure 9 (Markdown, CSV, PNG)")
    tables.add_argument("--out", type=Path, default=Path("seed_tables"), help="output folder")
    tables.add_argument("--seed", type=int, default=0, help="seed of draws and forests [0]")
    tables.add_argument("--n-trees", type=int, default=1000, help="trees per forest [1000]")
    tables.add_argument(
        "--test-large", type=int, default=1000, help="large test set size, even [1000]"
    )
    tables.add_argument("--jobs", type=int, default=1, help="scikit-learn jobs [1]")
    tables.add_argument("--no-figure", action="store_true", help="skip Figure 9")
    tables.add_argument(
        "--repeat-seeds",
        type=int,
        default=1,
        metavar="N",
        help="also rerun the tables for N seeds and report the spread [1: no]",
    )
    tables.set_defaults(func=run_tables)

    default = sub.add_parser("default-model", help="retrain the shipped default L1-LR model")
    default.add_argument(
        "--out", type=Path, default=None, help="model file [hexopt/learning/models/default.json]"
    )
    default.add_argument("--seed", type=int, default=0, help="seed of the patch draw [0]")
    default.set_defaults(func=run_default)

    train = sub.add_parser("train", help="train a foothold model on label files / oracle labels")
    train.add_argument("--labels", type=Path, nargs="*", default=[], help="label CSV files")
    train.add_argument(
        "--oracle-terrain", nargs="*", default=[], metavar="NAME", help="terrains to sample"
    )
    train.add_argument("--n", type=int, default=500, help="oracle patches per terrain [500]")
    train.add_argument("--learner", choices=("l1lr", "forest", "forest-regressor"), default="l1lr")
    train.add_argument("--bank", choices=("115", "51"), default="115", help="L1-LR features")
    train.add_argument("--h", type=float, default=50.0, help="kernel bandwidth [1/m²] [50]")
    train.add_argument("--lam", type=float, default=0.05, help="L1 weight λ [0.05]")
    train.add_argument("--trees", type=int, default=1000, help="forest trees [1000]")
    train.add_argument("--node-size", type=int, default=5, help="forest min_samples_leaf [5]")
    train.add_argument("--with-templates", action="store_true", help="add the bank's templates")
    train.add_argument("--seed", type=int, default=0)
    train.add_argument("--out", type=Path, required=True, help="model file (.json / .joblib)")
    train.set_defaults(func=run_train)
    _register_solvers(sub)
    rl = sub.add_parser("rl", help="RL cost vs L1-LR, forest, oracle, geometric: walks in MuJoCo")
    rl.add_argument("--out", type=Path, default=Path("rl_experiment"), help="output folder")
    rl.add_argument("--seeds", type=int, default=10, help="maps walked per family [10]")
    rl.add_argument("--accuracy-seeds", type=int, default=20, help="maps scored per family [20]")
    rl.add_argument(
        "--maps", choices=("held-out", "tuning"), default="held-out", help="map set [held-out]"
    )
    rl.add_argument("--rl", default="rl", help="RL model: 'rl' (shipped) or a file [rl]")
    rl.set_defaults(func=run_rl)
    parser.set_defaults(func=lambda args: parser.print_help() or 2)


def run_rl(args: argparse.Namespace) -> int:
    """Compare the RL cost with the others on held-out terrains (walks in MuJoCo)."""
    from hexopt.learning.reinforcement.experiment import markdown_table, run_rl_experiment

    summary = run_rl_experiment(
        args.out,
        seeds=args.seeds,
        accuracy_seeds=args.accuracy_seeds,
        maps=args.maps,
        rl_model=args.rl,
    )
    print(markdown_table(summary))
    print(f"wrote rl_experiment.csv/.md/.png/.json in {args.out} ({summary['wall_time_s']} s)")
    return 0


def run_tables(args: argparse.Namespace) -> int:
    """Run the seed tables and print them."""
    from hexopt.learning.experiments import ExperimentConfig
    from hexopt.learning.seed_tables import run_seed_tables

    config = ExperimentConfig(
        seed=args.seed,
        n_trees=args.n_trees,
        test_large=args.test_large,
        n_jobs=args.jobs,
        figure=not args.no_figure,
    )
    record = run_seed_tables(config, args.out, repeat_seeds=args.repeat_seeds)
    print(record["markdown"])
    print(f"wrote {', '.join(record['files'])} and seed_tables.json to {args.out}")
    return 0


def run_default(args: argparse.Namespace) -> int:
    """Retrain and save the default model."""
    from hexopt.learning import save_model
    from hexopt.learning.model_io import DEFAULT_MODEL
    from hexopt.learning.training import build_default_model

    model = build_default_model(seed=args.seed)
    path = save_model(model, args.out or DEFAULT_MODEL)
    info = model.info
    print(
        f"wrote {path}: {model.name}, {info['n_train']} patches ({info['n_bad']} bad), "
        f"training accuracy {100 * info['train_accuracy']:.1f} %, "
        f"{info['n_nonzero']} non-zero weights of {model.weights.size}"
    )
    return 0


def _training_set(args: argparse.Namespace):  # noqa: ANN202 - returns a PatchSet
    import numpy as np

    from hexopt.commands._terrain_options import open_terrain
    from hexopt.errors import ConfigError
    from hexopt.learning.datasets import sample_cells, template_patches, terrain_patches
    from hexopt.learning.labels import labels_to_patchset, read_labels

    parts = []
    for path in args.labels:
        if not path.is_file():
            from hexopt.errors import InputFileError

            raise InputFileError(path, "label file not found")
        parts.append(labels_to_patchset(read_labels(path)))
    rng = np.random.default_rng(args.seed)
    for name in args.oracle_terrain:
        hm = open_terrain(name)
        parts.append(terrain_patches(hm, sample_cells(hm, args.n, rng), name))
    if args.with_templates:
        parts.append(template_patches(args.bank))
    if not parts:
        raise ConfigError(
            "--labels/--oracle-terrain",
            None,
            "no training data",
            hint="give label files or terrains",
        )
    data = parts[0]
    for part in parts[1:]:
        data = data + part
    return data


def run_train(args: argparse.Namespace) -> int:
    """Train and save a model."""
    from hexopt.learning import save_model
    from hexopt.learning.forest import ForestConfig, train_forest
    from hexopt.learning.training import accuracy, train_l1_model

    suffix = ".json" if args.learner == "l1lr" else ".joblib"
    if args.out.suffix != suffix:
        from hexopt.errors import ConfigError

        raise ConfigError("--out", str(args.out), f"a {args.learner} model is saved as {suffix}")
    from hexopt.learning import FootholdModel

    data = _training_set(args)
    model: FootholdModel
    if args.learner == "l1lr":
        model = train_l1_model(data, args.bank, args.h, args.lam)
    else:
        task = "classifier" if args.learner == "forest" else "regressor"
        config = ForestConfig(n_trees=args.trees, min_samples_leaf=args.node_size, seed=args.seed)
        model = train_forest(data, task, config)
    path = save_model(model, args.out)
    train_acc = accuracy(model.predict(data.patches), data.labels)
    print(
        f"wrote {path}: {model.name} on {len(data)} patches ({int((data.labels == -1).sum())} "
        f"bad), training accuracy {100 * train_acc:.1f} %"
    )
    return 0


def _register_solvers(sub: argparse._SubParsersAction) -> None:
    solvers = sub.add_parser("solvers", help="compare solver configurations on problems (Dask)")
    solvers.add_argument(
        "--problems", nargs="*", default=[], metavar="FILE|GLOB",
        help="problem files, globs or shipped names [all shipped problems]",
    )  # fmt: skip
    solvers.add_argument(
        "--solvers", default=None, metavar="LIST",
        help="comma-separated configurations [the default set of "
        "hexopt.comparison.configurations]; `--solvers list` prints them all",
    )  # fmt: skip
    solvers.add_argument("--repeats", type=int, default=1, help="runs of each pair [1]")
    solvers.add_argument(
        "--scheduler", default=None, metavar="ADDRESS",
        help="an existing Dask scheduler, tcp://HOST:PORT [a local cluster]",
    )  # fmt: skip
    solvers.add_argument("--workers", type=int, default=2, help="local cluster workers [2]")
    solvers.add_argument(
        "--cpu-limit", type=float, default=600.0, metavar="S",
        help="CPU-time limit of a run (fair on a shared machine) [600]",
    )  # fmt: skip
    solvers.add_argument(
        "--timeout", type=float, default=3600.0, metavar="S",
        help="wall-time limit of a run (a backstop) [3600]",
    )  # fmt: skip
    solvers.add_argument("--out", type=Path, required=True, help="output folder")
    solvers.add_argument("--no-progress", action="store_true", help="no progress bar")
    solvers.set_defaults(func=run_solvers)


def run_solvers(args: argparse.Namespace) -> int:
    """Run a solver-comparison sweep and print where its files are."""
    from hexopt.comparison.configurations import all_configurations, select_configurations
    from hexopt.comparison.problem_files import select_problem_files
    from hexopt.comparison.sweep import SweepOptions, run_sweep

    if args.solvers == "list":
        for config in all_configurations().values():
            extra = f"  [unavailable: {config.unavailable}]" if config.unavailable else ""
            print(f"{config.name:20s} {config.description}{extra}")
        return 0
    options = SweepOptions(
        problems=select_problem_files(args.problems),
        configurations=select_configurations(args.solvers),
        out=args.out,
        repeats=args.repeats,
        cpu_limit_s=args.cpu_limit,
        timeout_s=args.timeout,
        scheduler=args.scheduler,
        n_workers=args.workers,
    )
    records = run_sweep(options, progress=not args.no_progress)
    verified = sum(r.verified for r in records)
    print(
        f"{len(records)} runs, {verified} verified; wrote results.csv, runs/, profiles.png and "
        f"summary.md to {args.out}"
    )
    return 0
