"""``hexopt label TERRAIN --n 50 --out labels.csv``: label patches good / bad / skip.

Opens the interactive labeller (:mod:`hexopt.learning.labeller`): 3-D surface and top view of
each patch, keys g / b / s or the buttons; every label is appended to ``--out`` as it is given,
and running the same command again resumes the session. ``--oracle`` labels the same cells with
the oracle instead, without a window (for scripts, or a baseline to compare the expert with).
"""

from __future__ import annotations

import argparse
from pathlib import Path

from hexopt.errors import HexoptError

NON_INTERACTIVE = {"agg", "pdf", "ps", "svg", "cairo", "template", "pgf"}


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add ``hexopt label``."""
    from hexopt.commands._terrain_options import add_terrain_arguments

    parser = subparsers.add_parser("label", help="label terrain patches good / bad (expert tool)")
    add_terrain_arguments(parser, metavar="TERRAIN")
    parser.add_argument("--n", type=int, default=50, help="patches in the session [50]")
    parser.add_argument("--out", type=Path, required=True, metavar="CSV", help="label file")
    parser.add_argument("--seed", type=int, default=0, help="seed of the cell draw [0]")
    parser.add_argument("--patch-size", type=int, default=11, help="patch side [cells] [11]")
    parser.add_argument("--show-oracle", action="store_true", help="show the oracle's opinion")
    parser.add_argument(
        "--oracle", action="store_true", help="label with the oracle, no window (scripted)"
    )
    parser.add_argument(
        "--robot", default="snake_monster", help="robot whose foot the oracle uses [snake_monster]"
    )
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Run a labelling session (interactive, or by the oracle)."""
    from hexopt.commands._terrain_options import terrain_from_args
    from hexopt.learning.labeller import Labeller
    from hexopt.learning.oracle import robot_oracle_config

    heightmap = terrain_from_args(args)
    labeller = Labeller(
        heightmap,
        args.n,
        args.out,
        seed=args.seed,
        patch_size=args.patch_size,
        show_oracle=args.show_oracle,
        oracle_config=robot_oracle_config(args.robot),
    )
    if args.oracle:
        while not labeller.done:
            labeller.label(labeller.oracle_label())
    else:
        import matplotlib
        import matplotlib.pyplot as plt

        if matplotlib.get_backend().lower() in NON_INTERACTIVE:
            raise HexoptError(
                f"matplotlib backend {matplotlib.get_backend()!r} cannot open a window",
                hint="run with a display (e.g. MPLBACKEND=TkAgg) or use --oracle",
            )
        if labeller.done:
            print(f"nothing to label: all {args.n} cells are already in {args.out}")
            return 0
        labeller.build_figure()
        plt.show()
    good = labeller.given.count(1)
    bad = labeller.given.count(-1)
    print(
        f"{args.out}: {len(labeller.given)} new labels ({good} good, {bad} bad, "
        f"{len(labeller.given) - good - bad} skipped), {labeller.already} from earlier sessions, "
        f"{len(labeller.queue) - len(labeller.given)} left"
    )
    return 0
