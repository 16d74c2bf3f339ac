"""``hexopt learn rl``: learn the terrain cost by reinforcement from simulated walks.

``hexopt learn rl [--variant goal|wander] [--episodes N] [--terrains FAMILIES] [--seed S]
--out DIR`` runs :func:`hexopt.learning.reinforcement.learn` and writes ``DIR/model.json``
(a foothold model for ``hexopt costmap --model FILE`` and a problem's ``[costmap] model``),
``DIR/curve.csv``, ``DIR/curve.png`` and ``DIR/checkpoint.npz`` (run it again to continue).
"""

from __future__ import annotations

import argparse
from pathlib import Path


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add ``hexopt learn`` and its sub-command ``rl``."""
    parser = subparsers.add_parser("learn", help="learn the foothold cost from simulated walks")
    sub = parser.add_subparsers(dest="learner", metavar="LEARNER")
    rl = sub.add_parser("rl", help="reinforcement learning in MuJoCo (model.json + curve)")
    rl.add_argument("--variant", choices=("goal", "wander"), default="wander", help="[wander]")
    rl.add_argument("--episodes", type=int, default=20, help="episodes [20]")
    rl.add_argument(
        "--terrains",
        default="stones,trench,rubble",
        metavar="FAMILIES",
        help="comma-separated families of hexopt.terrain.families "
        "(stones, trench, stairs, rubble, slope, blocks, dem) [stones,trench,rubble]",
    )
    rl.add_argument("--seed", type=int, default=0, help="seed of the run [0]")
    rl.add_argument("--parallel", type=int, default=2, help="environments stepped together [2]")
    rl.add_argument("--robot", default="snake_monster", help="robot [snake_monster]")
    rl.add_argument(
        "--calibration",
        choices=("truth", "held"),
        default="truth",
        help="what the model's 0.5 line is fitted to: the training maps' exact safe/hole cells "
        "or which simulated feet held [truth]",
    )
    rl.add_argument(
        "--credit",
        choices=("foot", "state"),
        default="foot",
        help="what the terrain weights learn from: each landed foot's own return, or the "
        "states' returns shared by their feet [foot]",
    )
    rl.add_argument("--out", type=Path, required=True, metavar="DIR", help="output folder")
    rl.set_defaults(func=run_rl)

    def no_learner(args: argparse.Namespace) -> int:
        parser.print_help()
        return 2

    parser.set_defaults(func=no_learner)


def run_rl(args: argparse.Namespace) -> int:
    """Run (or continue) an RL run and summarise it."""
    from hexopt.learning.reinforcement import LearnerConfig, learn

    families = tuple(f.strip() for f in args.terrains.split(",") if f.strip())
    config = LearnerConfig(
        variant=args.variant, episodes=args.episodes, families=families, seed=args.seed,
        parallel=args.parallel, robot=args.robot, calibration=args.calibration,
        credit=args.credit,
    )  # fmt: skip
    state, model = learn(config, args.out)
    rows = state.rows
    reached = sum(r["success"] for r in rows)
    falls = sum(r["fell"] for r in rows)
    print(
        f"wrote {model}, curve.csv and curve.png in {args.out}: {len(rows)} episodes "
        f"({reached} successful, {falls} fell), success rate of the last 10 "
        f"{rows[-1]['success_rate']:.0%}, {state.wall_time:.0f} s of learning"
    )
    return 0
