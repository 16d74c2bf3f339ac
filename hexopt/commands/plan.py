"""``hexopt plan``: run a problem end to end and write the trajectory, report, plan and pictures.

Exit status: 0 when the trajectory converged and passed verification; 2 for bad input (problem
file, terrain file, start or goal off the map, unwritable output folder); 3 when the footstep
search found no way; 4 when the NLP did not converge; 5 when verification failed; 6 when the
verified trajectory fails in simulation (the MuJoCo replay fell or left its bounds).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from hexopt.commands._exit_codes import VERDICT_CODES
from hexopt.commands._terrain_options import add_terrain_file_options
from hexopt.errors import PlanningError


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
    """Run ``hexopt plan``: :func:`hexopt.plan`, then :meth:`~hexopt.PlanResult.write`."""
    import hexopt
    from hexopt.commands._terrain_options import terrain_file_options
    from hexopt.paths import problems_dir
    from hexopt.pipeline import customise_problem, format_summary, prepare_output
    from hexopt.pipeline.result import write_stage_count

    path = args.problem if args.problem is not None else problems_dir() / "default.toml"
    problem = customise_problem(
        hexopt.load_problem(path),
        terrain_file=args.terrain,
        terrain_options=terrain_file_options(args),
        goal=args.goal,
        out_dir=args.out,
    )
    out_dir = prepare_output(problem.output_dir)  # before any work, creating nothing
    try:
        result = hexopt.plan(
            problem,
            replay=not args.no_replay,
            progress=not args.quiet,
            echo=_stderr,
            stages_after=write_stage_count(args.pictures),
        )
    except PlanningError as error:
        if error.draw_failure is not None:
            picture = error.draw_failure(out_dir)
            error.hint = f"{error.hint}; furthest state drawn in {picture}"
        raise
    written = result.write(out_dir, pictures=args.pictures, progress=not args.quiet, echo=_stderr)
    print(format_summary(result, written))
    return VERDICT_CODES[result.verdict]


def _stderr(line: str) -> None:
    print(line, file=sys.stderr, flush=True)
