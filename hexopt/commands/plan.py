"""``hexopt plan``: run a problem end to end and write the trajectory, report, plan and pictures.

Exit status: 0 when the trajectory converged and passed verification; 2 for bad input (problem
file, terrain file, start or goal off the map, unwritable output folder); 3 when the footstep
search found no way; 4 when the NLP did not converge; 5 when verification failed; 6 when the
verified trajectory fails in simulation (the MuJoCo replay fell or left its bounds).
"""

from __future__ import annotations

import argparse
from pathlib import Path

from hexopt.errors import NotConvergedError, SimulationFailedError, VerificationError
from hexopt.terrain.arguments import add_terrain_file_options


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add ``hexopt plan``."""
    parser = subparsers.add_parser(
        "plan",
        help="terrain -> cost map -> footsteps -> trajectory -> verification, end to end",
        description="Plan and verify a whole-body trajectory for a problem file "
        "(default: problems/default.toml, the Snake Monster over 1.5 m of rough ground).",
    )
    parser.add_argument(
        "problem", nargs="?", type=Path, help="problem file (.toml); default problems/default.toml"
    )
    parser.add_argument(
        "--terrain",
        type=Path,
        metavar="FILE",
        help="terrain file replacing [terrain]: "
        ".npz (heights, resolution, origin), .npy or a grayscale image",
    )
    add_terrain_file_options(parser)
    parser.add_argument("--goal", type=float, nargs=2, metavar=("X", "Y"), help="goal [m]")
    parser.add_argument("--out", type=Path, metavar="DIR", help="output folder ([output] dir)")
    parser.add_argument(
        "--pictures",
        choices=("all", "static", "none"),
        default="all",
        help="all (PNGs, GIF, 3-D HTML; default), static (PNGs only) or none",
    )
    parser.add_argument(
        "--no-replay", action="store_true", help="skip the MuJoCo replay of the trajectory"
    )
    parser.add_argument("--quiet", action="store_true", help="no progress bars")
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Run ``hexopt plan``; returns the exit status."""
    from hexopt.io.problem import load_problem
    from hexopt.paths import problems_dir
    from hexopt.pipeline import customise_problem, format_summary, run_problem
    from hexopt.terrain.arguments import terrain_file_options

    path = args.problem if args.problem is not None else problems_dir() / "default.toml"
    options = terrain_file_options(args)
    problem = customise_problem(
        load_problem(path),
        terrain_file=args.terrain,
        terrain_options=options,
        goal=args.goal,
        out_dir=args.out,
    )
    result = run_problem(
        problem, pictures=args.pictures, progress=not args.quiet, replay=not args.no_replay
    )
    print(format_summary(result))
    if result.ok:
        return 0
    if result.verdict == "verified-fails-in-simulation":
        return SimulationFailedError.exit_code
    return NotConvergedError.exit_code if not result.converged else VerificationError.exit_code
