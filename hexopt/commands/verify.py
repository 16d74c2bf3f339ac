"""``hexopt verify TRAJECTORY.npz``: independent checks of a trajectory file.

Prints whether the solver converged (as the file records it), where the physical parameters
came from (robot, problem; never the file alone), each check with its value, tolerance and
PASS/FAIL; exit status 0 only if all pass (5 when a check fails, 2 for an unreadable or
malformed file or a robot that does not match it).
"""

from __future__ import annotations

import argparse
from pathlib import Path

from hexopt.errors import VerificationError


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add ``hexopt verify``."""
    parser = subparsers.add_parser(
        "verify",
        help="check a trajectory file with Pinocchio and an OSQP force QP",
        description="Recompute the dynamics of a trajectory.npz with numeric Pinocchio, check "
        "contacts, limits, clearance, the integration rule and a contact-force QP.",
    )
    parser.add_argument("trajectory", type=Path, help="trajectory file (.npz)")
    parser.add_argument(
        "--dense", type=int, default=20, metavar="N", help="samples per knot interval (20)"
    )
    parser.add_argument(
        "--problem",
        type=Path,
        metavar="FILE",
        help="problem file (.toml) whose [trajopt] settings the checks use (default: the "
        "problem the file records, if its content hash matches; else the robot's own values)",
    )
    parser.add_argument(
        "--robot", metavar="NAME", help="robot name or URDF (default: the file's robot)"
    )
    parser.add_argument("--json", type=Path, metavar="FILE", help="also write the checks as JSON")
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Run ``hexopt verify``."""
    from hexopt.errors import ConfigError
    from hexopt.io.atomic import write_json_atomic
    from hexopt.verify import verify_trajectory

    if args.dense < 1:
        raise ConfigError("--dense", args.dense, "must be >= 1")
    robot = None
    if args.robot is not None:
        from hexopt.robot import load_robot

        robot = load_robot(args.robot)
    report = verify_trajectory(
        args.trajectory, robot=robot, problem=args.problem, dense_per_interval=args.dense
    )
    print(report.format_table())
    if args.json:
        write_json_atomic(args.json, report.to_dict())
    if not report.passed:
        raise VerificationError(
            f"{len(report.failed)} check(s) failed: {', '.join(c.name for c in report.failed)}",
            report=report,
        )
    return 0
