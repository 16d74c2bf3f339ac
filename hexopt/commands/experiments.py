"""``hexopt experiments``: the founding report's experiments and the default model.

- ``hexopt experiments seed-tables [--out DIR]``: Tables 1 and 2 and a Figure-9-like figure
  (see :mod:`hexopt.learning.experiments` for the protocol), printed and written as Markdown,
  CSV, PNG and JSON.
- ``hexopt experiments default-model [--out PATH]``: retrain the shipped default L1-LR model
  (:mod:`hexopt.learning.training`).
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
    tables.set_defaults(func=run_tables)

    default = sub.add_parser("default-model", help="retrain the shipped default L1-LR model")
    default.add_argument(
        "--out", type=Path, default=None, help="model file [hexopt/learning/models/default.json]"
    )
    default.add_argument("--seed", type=int, default=0, help="seed of the patch draw [0]")
    default.set_defaults(func=run_default)
    parser.set_defaults(func=lambda args: parser.print_help() or 2)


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
    record = run_seed_tables(config, args.out)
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
