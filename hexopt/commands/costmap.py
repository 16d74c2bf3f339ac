"""``hexopt costmap TERRAIN --model MODEL --out DIR``: the foothold cost map of a terrain.

Writes ``DIR/costmap.npz`` (same grid as the terrain; see :mod:`hexopt.learning.costmap`) and
``DIR/costmap.png`` (terrain and cost side by side). ``MODEL`` is ``default`` (the shipped
L1-LR), ``oracle``, ``rl`` (the shipped model learned by ``hexopt learn rl``), or a model file
(``.json`` L1-LR, ``.joblib`` forest).
"""

from __future__ import annotations

import argparse
from pathlib import Path

from hexopt.commands._terrain_options import add_terrain_arguments


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add ``hexopt costmap``."""
    parser = subparsers.add_parser("costmap", help="foothold cost map of a terrain (npz + png)")
    add_terrain_arguments(parser, metavar="TERRAIN")
    parser.add_argument(
        "--model",
        default="default",
        metavar="MODEL",
        help="'default' (shipped L1-LR), 'oracle', 'rl' (shipped RL model), or a model file",
    )
    parser.add_argument("--out", type=Path, required=True, metavar="DIR", help="output folder")
    parser.add_argument(
        "--robot", default="snake_monster", help="robot whose foot the oracle uses [snake_monster]"
    )
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Compute, save and draw the cost map."""
    from hexopt.commands._terrain_options import terrain_from_args
    from hexopt.io.atomic import ensure_output_dir
    from hexopt.learning import compute_costmap
    from hexopt.learning.plot import plot_costmap

    heightmap = terrain_from_args(args)
    model = None if args.model == "default" else args.model
    oracle = None
    if args.model == "oracle":
        from hexopt.learning.oracle import robot_oracle_config

        oracle = robot_oracle_config(args.robot)
    # Every check happens before anything is written.
    cm = compute_costmap(heightmap, model, oracle_config=oracle)
    folder = ensure_output_dir(args.out)
    npz = cm.save(folder / "costmap.npz")
    png = plot_costmap(cm, folder / "costmap.png")
    good = float((cm.cost[cm.valid] <= 0.5).mean()) if cm.valid.any() else float("nan")
    print(
        f"wrote {npz} and {png}: {heightmap.ny} × {heightmap.nx} cells, model {cm.model_name}, "
        f"{100 * good:.1f} % of valid cells good (cost ≤ 0.5)"
    )
    return 0
