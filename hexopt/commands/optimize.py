"""``hexopt optimize PLAN.json --out DIR``: whole-body trajectory NLP, then verification.

Writes ``DIR/trajectory.npz`` only when the solver converged and the file's content passed every
verification check, otherwise ``DIR/trajectory.rejected.npz``; ``DIR/report.json`` always (the
same path and report format as ``hexopt plan``: :mod:`hexopt.pipeline.trajectory`). Exit
status: 0 success, 2 bad input, 4 not converged, 5 verification failed.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from hexopt.errors import NotConvergedError, VerificationError


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add ``hexopt optimize``."""
    parser = subparsers.add_parser(
        "optimize",
        help="optimise the whole-body trajectory of a footstep plan and verify it",
        description="Solve the whole-body trajectory NLP (CasADi + the robot's symbolic twin) "
        "for a footstep plan, write trajectory.npz and report.json, verify the written file.",
    )
    parser.add_argument("plan", type=Path, help="footstep plan (plan.json)")
    parser.add_argument("--out", type=Path, required=True, metavar="DIR", help="output folder")
    parser.add_argument(
        "--terrain", type=Path, metavar="FILE", help="terrain file (default: the plan's terrain)"
    )
    # No choices= here: they live in hexopt.trajopt.options, and building the command line must
    # not import the optimiser (hexopt verify never loads it); TrajoptOptions names a bad value.
    parser.add_argument("--solver", metavar="NAME", help="NLP solver (ipopt, fatrop, sqpmethod)")
    parser.add_argument(
        "--qp-solver", metavar="NAME", help="QP solver of sqpmethod (qpoases, osqp, hpipm)"
    )
    parser.add_argument("--knots-per-phase", type=int, metavar="N", help="knot intervals a phase")
    parser.add_argument("--max-iter", type=int, metavar="N", help="solver iteration limit")
    parser.add_argument(
        "--tau-scale", type=float, metavar="S", help="factor on the URDF torque limits"
    )
    parser.add_argument(
        "--window-phases",
        type=int,
        metavar="N",
        help="solve in overlapping receding-horizon windows of N phases, stitched (0: one NLP)",
    )
    parser.add_argument(
        "--overlap-phases", type=int, metavar="N", help="phases consecutive windows share (2)"
    )
    parser.add_argument(
        "--no-diagnose",
        action="store_true",
        help="skip the elastic re-solve that names the limits a failed solve cannot meet",
    )
    parser.add_argument("--verbose", action="store_true", help="print the solver's iterations")
    parser.set_defaults(func=run)


def _options(args: argparse.Namespace):  # noqa: ANN202 - TrajoptOptions, imported lazily
    from hexopt.trajopt.options import TrajoptOptions

    table = {
        "solver": args.solver,
        "qp_solver": args.qp_solver,
        "knots_per_phase": args.knots_per_phase,
        "max_iter": args.max_iter,
        "tau_scale": args.tau_scale,
        "window_phases": args.window_phases,
        "overlap_phases": args.overlap_phases,
        "print_level": 5 if args.verbose else None,
        "diagnose": False if args.no_diagnose else None,
    }
    return TrajoptOptions.from_dict(
        {k: v for k, v in table.items() if v is not None}, source="command line"
    )


def _terrain(args: argparse.Namespace, plan_terrain: str):  # noqa: ANN202 - HeightMap
    from hexopt.errors import InputFileError
    from hexopt.io.terrain_file import load_terrain

    path = args.terrain
    if path is None:
        path = Path(plan_terrain)
        if not path.is_absolute():
            path = args.plan.parent / path
    if not path.is_file():
        raise InputFileError(path, "no such terrain file", hint="pass the terrain with --terrain")
    return load_terrain(path)


def run(args: argparse.Namespace) -> int:
    """Run ``hexopt optimize``: the one optimise → verify → write path of ``hexopt plan``."""
    from hexopt.footsteps.plan import FootstepPlan
    from hexopt.pipeline.plausibility import check_heights
    from hexopt.pipeline.trajectory import optimize_to_folder
    from hexopt.robot import load_robot

    options = _options(args)
    plan = FootstepPlan.load(args.plan)
    terrain = _terrain(args, plan.terrain)
    robot = load_robot(plan.robot)
    check_heights(terrain, robot)
    written = optimize_to_folder(plan, terrain, robot, options, args.out)
    outcome, trajectory_path, report_path = (
        written.outcome,
        written.trajectory_path,
        written.report_path,
    )
    result = outcome.result
    print(result.summary())
    for violation in result.violations:
        print(f"  violated: {violation}")
    print(outcome.verification.format_table())
    print(f"wrote {trajectory_path} and {report_path}")
    sys.stdout.flush()
    if not result.converged:
        raise NotConvergedError(
            f"the trajectory NLP did not converge ({result.status})",
            result=result,
            hint=f"see {report_path}; the unconverged trajectory is {trajectory_path.name}",
        )
    if not outcome.verification.passed:
        failed = ", ".join(c.name for c in outcome.verification.failed)
        raise VerificationError(
            f"the trajectory failed verification: {failed}",
            report=outcome.verification,
            hint=f"see {report_path}",
        )
    return 0
